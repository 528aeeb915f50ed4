"""Omnidirectional line following with a car-like robot (book 13.7.3, vision.md §3.14).

The feature camera fits the catadioptric image of a 3-D line (the conic of 13.7.3) and reports
its normalised coefficients (h3, h4) with the lateral position y_c = h / sqrt(h3^2 + h4^2)
(signed: left of the line positive) and the heading phi relative to the line.  In the chained
form z_1 = x_c, z_2 = y_c - y_c,d, z_3 = tan(phi), u_3 = -K_d z_3 - K_p z_2 gives
z_2'' + K_d z_2' + K_p z_2 = 0 (the erratum of 13.7.3) and the steering law

    tan(psi) = -D cos^3(phi) [K_d tan(phi) + K_p (y_c - y_c,d)]

(as printed it regulates y_c to 0; here to y_c,d).  The car takes the steering *rate*: it turns
the wheel toward that angle with psi' = k_steer (psi_d - psi) (psi, the steering joint, from the
belief).
"""
from __future__ import annotations

import numpy as np

from ..config import Finite, PositiveFloat
from .base import register_controller
from .vision_base import VisionController, VisionControllerSpec


class OmniLineSpec(VisionControllerSpec):
    v_m_s: Finite = 0.4
    y_cd_m: Finite = 0.5
    K_p: PositiveFloat = 1.0
    K_d: PositiveFloat = 1.6
    k_steer: PositiveFloat = 8.0


@register_controller
class OmniLineFollowing(VisionController):
    type_name = "omni_line_following"
    spec_model = OmniLineSpec
    drives = ("car_rear",)

    def steering_angle(self, y_c: float, phi: float) -> float:
        sp = self.spec
        D = self.robot.wheelbase
        tan_psi = -D * np.cos(phi) ** 3 * (sp.K_d * np.tan(phi) + sp.K_p * (y_c - sp.y_cd_m))
        m = self.robot.limits.steer_angle
        return float(np.clip(np.arctan(tan_psi), -m, m))

    def command_from(self, value, frame, belief, t):
        psi_d = self.steering_angle(float(value[2]), float(value[3]))
        return np.array([self.spec.v_m_s, self.spec.k_steer * (psi_d - belief.state[3])])
