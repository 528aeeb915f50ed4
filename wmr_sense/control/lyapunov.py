"""C1: the Lyapunov kinematic tracking controller (book Sec. 5.4.1)."""
from __future__ import annotations

from typing import Literal

import numpy as np

from ..config import PositiveFloat
from ..geometry import wrap_angle
from .base import Controller, ControllerSpec, register_controller


class LyapunovSpec(ControllerSpec):
    type: Literal["lyapunov_tracking"]
    K_x: PositiveFloat = 1.0
    K_phi: PositiveFloat = 2.0
    K_y: PositiveFloat | None = None   # set: the Remark-1 variant (5.58a)


def robot_frame_error(pose, ref_pose) -> np.ndarray:
    """(5.52a,b): the error x_d - x rotated into the robot frame; phi error wrapped."""
    dx, dy = ref_pose[0] - pose[0], ref_pose[1] - pose[1]
    c, s = np.cos(pose[2]), np.sin(pose[2])
    return np.array([c * dx + s * dy, -s * dx + c * dy, float(wrap_angle(ref_pose[2] - pose[2]))])


@register_controller
class LyapunovTracking(Controller):
    """(5.57a,b): v = K_x x~_r + v_d cos phi~_r,  omega = K_phi sin phi~_r + v_d y~_r + omega_d.

    With ``K_y`` set, (5.58a): omega = omega_d + K_y v_d y~_r + K_phi sin phi~_r.
    Lyapunov function (5.54); V' = -(K_x x~_r^2 + K_phi sin^2 phi~_r) (5.56).
    Drives any model through its ``twist_to_input`` (a unicycle command).
    """

    type_name = "lyapunov_tracking"
    spec_model = LyapunovSpec

    def command(self, belief, reference, t):
        ref = reference.sample(t)
        ex, ey, ephi = robot_frame_error(belief.pose, ref.pose)
        vd, wd = ref.twist
        s = self.spec
        v = s.K_x * ex + vd * np.cos(ephi)
        ky = 1.0 if s.K_y is None else s.K_y
        w = wd + ky * vd * ey + s.K_phi * np.sin(ephi)
        return self.robot.twist_to_input(v, w)
