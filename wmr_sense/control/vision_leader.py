"""Leader-follower with a camera that sees four marks on a square (book 9.5.3, Example 9.2 and the
experiment of 13.7; vision.md §3.8).

The feature camera reads the leader's pattern: the distance l of its centre, its bearing varphi
and the relative orientation phi (9.59)-(9.61), with theta = phi + varphi.  With
e_l = l_d - l and e_varphi = varphi_d - varphi the error dynamics (9.63a, b) are

    e_l' = -v_0 cos(theta) + v cos(e_varphi),
    e_varphi' = omega + (v_0 / l) sin(theta) + (v / l) sin(e_varphi)

(varphi counter-clockwise, i.e. the image bearing with x to the right, negated).  The saturated
law (9.75a-c) gives

    v = [-F_l(e_l) + v0_hat cos(theta)] / cos(e_varphi),
    omega = -F_varphi(e_varphi) - (v0_hat / l) sin(theta) - (v / l) sin(e_varphi),
    F_l = K_l tanh(mu_l e_l),   F_varphi = K_varphi tanh(mu_varphi e_varphi)

(with mu = 0 the linear law (9.65)), and the leader's speed is estimated from successive frames
by (9.66) with the sign (9.63a) implies: v0_hat = [v cos(e_varphi) + (l_k - l_{k-1}) / T] / cos(theta)
(the book prints "-": for a standing leader, l' = -v cos(e_varphi), that would give 2 v / cos(theta),
not 0).  Book N7's gains
(K_l = 200, mu_l = 0.005, K_varphi = 10, mu_varphi = 0.1) are read in the units of the Pioneer's
own interface: e_l in mm with v in mm/s, e_varphi in degrees with omega in deg/s (an inference:
K_l = 200 m/s would be absurd; K_l mu_l = K_varphi mu_varphi = 1 /s either way).
"""
from __future__ import annotations

import numpy as np
from pydantic import Field

from ..config import Finite, NonNegFloat, PositiveFloat
from .base import register_controller
from .vision_base import VisionController, VisionControllerSpec


class LeaderFollowerSpec(VisionControllerSpec):
    l_d_m: PositiveFloat = 0.5
    varphi_d_deg: Finite = 0.0
    K_l_mm_s: PositiveFloat = 200.0
    mu_l_per_mm: NonNegFloat = 0.005
    K_varphi_deg_s: PositiveFloat = 10.0
    mu_varphi_per_deg: NonNegFloat = 0.1
    estimate_v0: bool = True
    v0_filter: float = Field(0.1, gt=0.0, le=1.0)     # weight of a new (9.66) sample in v0_hat


def _gain(K: float, mu: float, e: float) -> float:
    """(9.75c): K tanh(mu e), or the linear K e of (9.65) for mu = 0."""
    return K * e if mu == 0.0 else K * np.tanh(mu * e)


@register_controller
class LeaderFollower(VisionController):
    type_name = "leader_follower"
    spec_model = LeaderFollowerSpec
    drives = ("diff_drive",)

    def reset(self) -> None:
        super().reset()
        self.v0_hat = 0.0
        self.last_v = 0.0
        self._last = None                # (frame time, l) of the previous frame
        self.max_command = np.zeros(2)   # the largest |v|, |omega| commanded (saturation check)

    def _estimate(self, frame, l: float, theta: float, e_phi: float) -> None:
        """(9.66) once per new frame, smoothed (the frame differences carry the pixel noise)."""
        if self._last is not None and frame.time_s > self._last[0] and abs(np.cos(theta)) > 0.2:
            T = frame.time_s - self._last[0]
            sample = (self.last_v * np.cos(e_phi) + (l - self._last[1]) / T) / np.cos(theta)
            a = self.spec.v0_filter
            self.v0_hat = (1.0 - a) * self.v0_hat + a * sample
        if self._last is None or frame.time_s > self._last[0]:
            self._last = (frame.time_s, l)

    def command_from(self, value, frame, belief, t):
        sp = self.spec
        l, varphi, phi = float(value[0]), -float(value[1]), float(value[2])   # varphi counter-clockwise
        theta = phi + varphi
        e_l = sp.l_d_m - l
        e_phi = np.radians(sp.varphi_d_deg) - varphi
        if sp.estimate_v0:
            self._estimate(frame, l, theta, e_phi)
        F_l = _gain(sp.K_l_mm_s, sp.mu_l_per_mm, 1000.0 * e_l) / 1000.0                      # m/s
        F_phi = np.radians(_gain(sp.K_varphi_deg_s, sp.mu_varphi_per_deg, np.degrees(e_phi)))  # rad/s
        v = (-F_l + self.v0_hat * np.cos(theta)) / np.cos(e_phi)
        omega = -F_phi - (self.v0_hat / l) * np.sin(theta) - (v / l) * np.sin(e_phi)
        self.last_v = v
        self.max_command = np.maximum(self.max_command, np.abs([v, omega]))
        return np.array([v, omega])
