"""Wall following with an omnidirectional camera, car-like robot (book 9.5.2, vision.md §3.7).

The feature camera finds the wall's floor edge along a sector of azimuths (a Sobel gradient of
the omnidirectional image; on a planar floor the edge's depression angle gives its range) and
reports [d, beta]: the perpendicular distance of the wall and the heading relative to it.
With the wall on the ``side`` given (s = +1 right, -1 left) the geometry (9.55) reads
d' = s v_1 sin(beta), beta' = v_1 tan(psi) / D, so d'' = s (v_1^2 / D) cos(beta) tan(psi) = u (9.56),
u = K_p (d_0 - d) - K_v d' (9.57, a constant d_0), and

    psi = atan[ s D / (v_1^2 cos(beta)) {K_p (d_0 - d) - K_v s v_1 sin(beta)} ]     (9.58)

(d' from the image's beta, not from differentiated ranges).  The car takes the steering rate:
psi' = k_steer (psi_d - psi), psi the steering joint from the belief.
"""
from __future__ import annotations

from typing import Literal

import numpy as np

from ..config import PositiveFloat
from .base import register_controller
from .vision_base import VisionController, VisionControllerSpec


class WallFollowSpec(VisionControllerSpec):
    v_m_s: PositiveFloat = 0.4
    d0_m: PositiveFloat = 1.0
    side: Literal["right", "left"] = "right"
    K_p: PositiveFloat = 1.0
    K_v: PositiveFloat = 1.6
    k_steer: PositiveFloat = 8.0


@register_controller
class OmniWallFollowing(VisionController):
    type_name = "omni_wall_following"
    spec_model = WallFollowSpec
    drives = ("car_rear",)

    def steering_angle(self, d: float, beta: float) -> float:
        sp = self.spec
        s = 1.0 if sp.side == "right" else -1.0
        v, D = sp.v_m_s, self.robot.wheelbase
        u = sp.K_p * (sp.d0_m - d) - sp.K_v * s * v * np.sin(beta)
        m = self.robot.limits.steer_angle
        return float(np.clip(np.arctan(s * D * u / (v * v * np.cos(beta))), -m, m))

    def command_from(self, value, frame, belief, t):
        psi_d = self.steering_angle(float(value[0]), float(value[1]))
        return np.array([self.spec.v_m_s, self.spec.k_steer * (psi_d - belief.state[3])])
