"""C5: two-step parking of the rear-drive car (2.52) = (5.83) (Sec 5.6.1, Lee, Kim, Youm, Chung)."""
from __future__ import annotations

from typing import Literal

import numpy as np

from ..config import PositiveFloat
from .base import Controller, ControllerSpec, register_controller
from .common import goal_frame_pose, sinc, steering_input, warn_gain


class CarParkingSpec(ControllerSpec):
    type: Literal["car_parking"]
    speed_m_s: PositiveFloat = 0.3          # |V1| of step 1
    q1: PositiveFloat = 1.0
    K1: PositiveFloat = 1.0
    K2: PositiveFloat = 1.0
    y_tol_m: PositiveFloat = 0.01           # step 1 ends when |y| and |phi| are below these
    phi_tol_rad: PositiveFloat = 0.01
    steer_horizon_s: PositiveFloat = 0.05   # time to reach the commanded steering angle


@register_controller
class CarParking(Controller):
    """Step 1 on (y, phi), V = (q1 y^2 + phi^2)/2: (5.85) v1 = +-|V1|,
    tan psi = -(D/v1)(q1 v1 (sin phi/phi) y + K1 phi), so V' = -K1 phi^2 (5.86) and
    phi' = -K1 phi - q1 v1 (sin phi/phi) y (5.87, corrected sign).  The direction: with
    eps = atan2(y, x) (the book's "tg(y/x)"), v1 < 0 if cos(eps - phi) > 0, else v1 > 0; it is
    chosen when step 1 starts and kept (a fixed v1 is what (5.85) assumes).

    Step 2 on (x, phi), V = (q1 x^2 + phi^2)/2: (5.88) v1 = -K2 x, tan psi = -v1 phi (psi = 0
    once |phi| < phi_tol).  (5.89) V' = -K2 x^2 [q1 cos phi + (K2/D) phi^2]; the book's condition
    K2 > D q1 is warned at load.  Drive: ``car_rear``; steering limits apply.
    """

    type_name = "car_parking"
    spec_model = CarParkingSpec
    drives = ("car_rear",)

    def __init__(self, spec, robot, file="<inline>"):
        super().__init__(spec, robot, file)
        if not spec.K2 > robot.wheelbase * spec.q1:
            warn_gain(self.type_name, "K2 > D q1 (5.89)", f"K2 = {spec.K2}, D q1 = {robot.wheelbase * spec.q1}")
        self.reset()

    def reset(self) -> None:
        self.step = 1
        self.v1: float | None = None

    def command(self, belief, reference, t):
        s, D = self.spec, self.robot.wheelbase
        state = np.array(belief.state, dtype=float)
        x, y, phi = goal_frame_pose(belief.pose, reference.sample(t).pose)
        if self.step == 1 and abs(y) < s.y_tol_m and abs(phi) < s.phi_tol_rad:
            self.step = 2
        if self.step == 1:
            if self.v1 is None:
                eps = np.arctan2(y, x)
                self.v1 = -s.speed_m_s if np.cos(eps - phi) > 0 else s.speed_m_s
            v1 = self.v1
            tan_psi = -(D / v1) * (s.q1 * v1 * sinc(phi) * y + s.K1 * phi)
        else:
            v1 = -s.K2 * x
            tan_psi = 0.0 if abs(phi) < s.phi_tol_rad else -v1 * phi
        return steering_input(self.robot, v1, float(np.arctan(tan_psi)), state, s.steer_horizon_s)
