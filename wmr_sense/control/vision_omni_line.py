"""Omnidirectional line following with a car-like robot (book 13.7.3, vision.md §3.14).

The feature camera fits the catadioptric image of a 3-D line (the conic of 13.7.3) and reports
its normalised coefficients (h3, h4) with the lateral position y_c = h / sqrt(h3^2 + h4^2)
(signed: left of the line positive) and the heading phi relative to the line.  In the chained
form z_1 = x_c, z_2 = y_c - y_c,d, z_3 = tan(phi), u_3 = -K_d z_3 - K_p z_2 gives
z_2'' + K_d z_2' + K_p z_2 = 0 (the erratum of 13.7.3) and the steering law

    tan(psi) = -D cos^3(phi) [K_d tan(phi) + K_p (y_c - y_c,d)]

(as printed it regulates y_c to 0; here to y_c,d).  The steering rate follows
:class:`~.vision_base.SteeredVisionController`.
"""
from __future__ import annotations

import numpy as np

from ..config import Finite, PositiveFloat
from .base import register_controller
from .vision_base import SteeredVisionController, SteeredVisionSpec


class OmniLineSpec(SteeredVisionSpec):
    y_cd_m: Finite = 0.5
    K_p: PositiveFloat = 1.0
    K_d: PositiveFloat = 1.6


@register_controller
class OmniLineFollowing(SteeredVisionController):
    type_name = "omni_line_following"
    spec_model = OmniLineSpec

    def tan_steering(self, value) -> float:
        sp = self.spec
        y_c, phi = float(value[2]), float(value[3])
        return -self.robot.wheelbase * np.cos(phi) ** 3 * (sp.K_d * np.tan(phi) + sp.K_p * (y_c - sp.y_cd_m))
