"""C1: the Lyapunov kinematic tracking controller (book Sec. 5.4.1) and its Remark-2 generalization."""
from __future__ import annotations

from typing import Literal

import numpy as np

from pydantic import Field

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


def c1_law(err, vd: float, wd: float, K_x: float, K_phi: float, K_y: float = 1.0) -> np.ndarray:
    """(5.57a,b)/(5.58a): (v_c, omega_c) for the robot-frame error ``err`` = (x~_r, y~_r, phi~_r)."""
    ex, ey, ephi = err
    return np.array([K_x * ex + vd * np.cos(ephi), wd + K_y * vd * ey + K_phi * np.sin(ephi)])


def c1_law_rate(err, ref_twist, ref_accel, vel, K_x: float, K_phi: float, K_y: float = 1.0) -> np.ndarray:
    """Exact time derivative (v_c', omega_c') of :func:`c1_law` along the error dynamics (5.53)
    x~_r' = v_d cos phi~_r - v + y~_r omega, y~_r' = v_d sin phi~_r - x~_r omega, phi~_r' = omega_d - omega,
    for the robot's actual ``vel`` = (v, omega) (needed by the backstepping stages C2, C17)."""
    ex, ey, ephi = err
    vd, wd = ref_twist
    dvd, dwd = ref_accel
    v, w = vel
    dex = vd * np.cos(ephi) - v + ey * w
    dey = vd * np.sin(ephi) - ex * w
    dephi = wd - w
    return np.array([K_x * dex + dvd * np.cos(ephi) - vd * np.sin(ephi) * dephi,
                     dwd + K_y * (dvd * ey + vd * dey) + K_phi * np.cos(ephi) * dephi])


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
        s = self.spec
        v, w = c1_law(robot_frame_error(belief.pose, ref.pose), *ref.twist, s.K_x, s.K_phi,
                      1.0 if s.K_y is None else s.K_y)
        return self.robot.twist_to_input(v, w, state=belief.state)


class LyapunovGeneralSpec(ControllerSpec):
    type: Literal["lyapunov_tracking_general"]
    K_p: PositiveFloat = 1.0
    K_q: PositiveFloat = 2.0
    mu: float = Field(1.5, gt=1.0, allow_inf_nan=False)
    F_gain: PositiveFloat = 1.0     # the functions F, G >= M > 0 of Remark 2, taken constant
    G_gain: PositiveFloat = 1.0


@register_controller
class LyapunovTrackingGeneral(Controller):
    """Remark 2 (5.58c-e): V = K_p P^mu + K_q (1 - cos phi~_r), P = x~_r^2 + y~_r^2, mu > 1.

    u1 = v_d cos phi~_r - v = -mu K_p x~_r F, and with the corrected sign of (5.58d)
    (u2 = omega_d - omega, so that phi~_r' = u2; the book prints omega - omega_d):
    omega = omega_d + (2 K_p / K_q) mu P^(mu-1) v_d y~_r + K_q G sin phi~_r,
    giving V' = -2 mu^2 K_p^2 F P^(mu-1) x~_r^2 - K_q^2 G sin^2 phi~_r <= 0.
    """

    type_name = "lyapunov_tracking_general"
    spec_model = LyapunovGeneralSpec

    def command(self, belief, reference, t):
        ref = reference.sample(t)
        ex, ey, ephi = robot_frame_error(belief.pose, ref.pose)
        vd, wd = ref.twist
        s = self.spec
        P = ex * ex + ey * ey
        v = vd * np.cos(ephi) + s.mu * s.K_p * ex * s.F_gain
        w = wd + (2.0 * s.K_p / s.K_q) * s.mu * P ** (s.mu - 1.0) * vd * ey + s.K_q * s.G_gain * np.sin(ephi)
        return self.robot.twist_to_input(v, w, state=belief.state)
