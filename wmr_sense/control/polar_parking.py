"""C4: polar-coordinate (Aicardi-type) parking of a unicycle / diff drive (Example 5.4, Sec 13.4)."""
from __future__ import annotations

from typing import Literal

import numpy as np

from ..config import PositiveFloat
from ..geometry import wrap_angle
from .base import Controller, ControllerSpec, register_controller
from .common import goal_frame_pose, sinc


class PolarParkingSpec(ControllerSpec):
    type: Literal["polar_parking"]
    K1: PositiveFloat = 3.0
    K2: PositiveFloat = 6.0
    q2: PositiveFloat = 1.0
    stop_distance_m: PositiveFloat = 1e-4   # below it the polar angles are undefined: stand still


def polar_error(pose_in_goal) -> tuple[float, float, float]:
    """(l, zeta, psi) of a pose in the goal frame: l the distance, psi = atan2(-y, -x) the direction
    from the robot to the goal (the convention that gives (5.73a-c) and T4's (sqrt 2, -pi, -pi/4)),
    zeta = psi - phi, wrapped only when it leaves [-pi, pi] (so T4's zeta = -pi stays -pi)."""
    x, y, phi = pose_in_goal
    psi = float(np.arctan2(-y, -x))
    zeta = psi - float(phi)
    if abs(zeta) > np.pi + 1e-9:
        zeta = float(wrap_angle(zeta))
    return float(np.hypot(x, y)), zeta, psi


@register_controller
class PolarParking(Controller):
    """(5.77) v = K1 cos(zeta) l;  (5.79) omega = K2 zeta + K1 cos(zeta) (sin(zeta)/zeta)(zeta + q2 psi).

    Lyapunov V = (q1 l^2 + zeta^2 + q2 psi^2)/2 (5.75) with V' = -K1 q1 cos^2(zeta) l^2 - K2 zeta^2
    (5.81); closed loop (5.82a-c).  Gains K1, K2, q2 > 0 (q1 does not enter the law).

    Angle caution (notes C4): zeta and psi are followed continuously from one call to the next
    (each new value is the 2 pi branch nearest the previous one), so a trajectory that passes
    zeta = -pi (T4 starts exactly there) or psi = +-pi does not flip the sign of omega.  The first
    call takes the principal values of :func:`polar_error`.  The reference is a goal pose.
    """

    type_name = "polar_parking"
    spec_model = PolarParkingSpec

    def reset(self) -> None:
        self._prev: tuple[float, float] | None = None

    def __init__(self, spec, robot, file="<inline>"):
        super().__init__(spec, robot, file)
        self.reset()

    def polar_state(self, belief, reference, t) -> tuple[float, float, float]:
        """(l, zeta, psi), continued from the previous call."""
        l, zeta, psi = polar_error(goal_frame_pose(belief.pose, reference.sample(t).pose))
        if self._prev is not None:
            pz, pp = self._prev
            zeta = pz + float(wrap_angle(zeta - pz))
            psi = pp + float(wrap_angle(psi - pp))
        self._prev = (zeta, psi)
        return l, zeta, psi

    def command(self, belief, reference, t):
        s = self.spec
        l, zeta, psi = self.polar_state(belief, reference, t)
        if l < s.stop_distance_m:
            return self.robot.twist_to_input(0.0, 0.0, state=belief.state)
        v = s.K1 * np.cos(zeta) * l
        w = s.K2 * zeta + s.K1 * np.cos(zeta) * sinc(zeta) * (zeta + s.q2 * psi)
        return self.robot.twist_to_input(v, w, state=belief.state)
