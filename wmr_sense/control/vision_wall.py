"""Wall following with an omnidirectional camera, car-like robot (book 9.5.2, vision.md §3.7).

The feature camera finds the wall's floor edge along a sector of azimuths (a Sobel gradient of
the omnidirectional image; on a planar floor the edge's depression angle gives its range) and
reports [d, beta]: the perpendicular distance of the wall and the heading relative to it.
With the wall on the ``side`` given (s = +1 right, -1 left) the geometry (9.55) reads
d' = s v_1 sin(beta), beta' = v_1 tan(psi) / D, so d'' = s (v_1^2 / D) cos(beta) tan(psi) = u (9.56),
u = K_p (d_0 - d) - K_v d' (9.57, a constant d_0), and

    psi = atan[ s D / (v_1^2 cos(beta)) {K_p (d_0 - d) - K_v s v_1 sin(beta)} ]     (9.58)

(d' from the image's beta, not from differentiated ranges).  The steering rate follows
:class:`~.vision_base.SteeredVisionController`.
"""
from __future__ import annotations

from typing import Literal

import numpy as np

from ..config import PositiveFloat
from .base import register_controller
from .vision_base import SteeredVisionController, SteeredVisionSpec


class WallFollowSpec(SteeredVisionSpec):
    d0_m: PositiveFloat = 1.0
    side: Literal["right", "left"] = "right"
    K_p: PositiveFloat = 1.0
    K_v: PositiveFloat = 1.6


@register_controller
class OmniWallFollowing(SteeredVisionController):
    type_name = "omni_wall_following"
    spec_model = WallFollowSpec

    def tan_steering(self, value) -> float:
        sp = self.spec
        d, beta = float(value[0]), float(value[1])
        s = 1.0 if sp.side == "right" else -1.0
        v = sp.v_m_s
        u = sp.K_p * (sp.d0_m - d) - sp.K_v * s * v * np.sin(beta)
        return s * self.robot.wheelbase * u / (v * v * np.cos(beta))
