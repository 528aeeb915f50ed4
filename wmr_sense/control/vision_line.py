"""Straight-line following with a downward-looking camera (book 9.7, vision.md §3.10).

Features from the image: the line's (rho, theta) (9.81) in the normalised ground image
x_im = mu x_w (mu = l_f / h, l_f = 1): rho = mu times the signed distance of the line to the
robot's left, theta the line's direction in the body frame; (9.84b) rho' = mu sin(theta) v,
theta' = -omega.  Kinematic law at a constant speed v:

    psi(rho) = -sign(v) tanh(k_psi rho) theta_a            (9.86, the approach angle)
    omega = K_theta (theta - psi) - psi'                    (9.88)
    psi' = (d psi / d rho) mu sin(theta) v = s_1 mu          (9.96a)

so that (theta - psi)' = -K_theta (theta - psi) and, on theta = psi, rho' = -mu |v| sin(...)
drives rho to 0.  With ``adaptive_mu`` the aspect ratio is unknown and psi' uses its estimate
(9.99); the book leaves the update to the form of (7.40); here mu_hat follows a normalised
gradient on the frame-to-frame change of rho, mu_hat' = gamma s (rho' - mu_hat s) / (eps + s^2),
s = sin(theta) v, eps = ``mu_eps`` (m^2/s^2), projected onto [mu_min, mu_max] (an assumption,
labelled as such in docs/controllers.md).  It learns only while the robot approaches the line
(s != 0).
"""
from __future__ import annotations

import numpy as np
from pydantic import Field

from ..config import Finite, PositiveFloat
from .base import register_controller
from .vision_base import VisionController, VisionControllerSpec


class VisionLineSpec(VisionControllerSpec):
    v_m_s: Finite = 0.3
    k_psi: PositiveFloat = 2.0
    theta_a_deg: float = Field(60.0, gt=0.0, le=90.0)
    K_theta: PositiveFloat = 2.0
    mu: PositiveFloat = 2.5                    # l_f / h of the camera (the initial guess when adaptive)
    adaptive_mu: bool = False
    gamma_mu: PositiveFloat = 5.0
    mu_eps: PositiveFloat = 1.0e-3
    mu_min: PositiveFloat = 0.1
    mu_max: PositiveFloat = 100.0


@register_controller
class VisionLineFollowing(VisionController):
    type_name = "vision_line_following"
    spec_model = VisionLineSpec
    drives = ("diff_drive",)

    def reset(self) -> None:
        super().reset()
        self.mu_hat = float(self.spec.mu)
        self._last = None           # (time, rho, s) of the previous frame

    def approach_angle(self, rho: float) -> tuple[float, float]:
        """(9.86) psi(rho) and d psi / d rho."""
        sp = self.spec
        sign = 1.0 if sp.v_m_s >= 0 else -1.0
        ta = np.radians(sp.theta_a_deg)
        th = np.tanh(sp.k_psi * rho)
        return -sign * th * ta, -sign * ta * sp.k_psi * (1.0 - th * th)

    def _adapt(self, frame, rho: float, s: float) -> None:
        sp = self.spec
        if self._last is not None and frame.time_s > self._last[0]:
            t0, rho0, s0 = self._last
            dt = frame.time_s - t0
            rate = (rho - rho0) / dt
            s_mid = 0.5 * (s + s0)
            self.mu_hat += dt * sp.gamma_mu * s_mid * (rate - self.mu_hat * s_mid) / (sp.mu_eps + s_mid * s_mid)
            self.mu_hat = float(np.clip(self.mu_hat, sp.mu_min, sp.mu_max))
        if self._last is None or frame.time_s > self._last[0]:
            self._last = (frame.time_s, rho, s)

    def command_from(self, value, frame, belief, t):
        rho, theta = float(value[0]), float(value[1])
        v = self.spec.v_m_s
        s = np.sin(theta) * v
        if self.spec.adaptive_mu:
            self._adapt(frame, rho, s)
        psi, dpsi = self.approach_angle(rho)
        psi_dot = dpsi * s * self.mu_hat               # (9.96a) / (9.99)
        omega = self.spec.K_theta * (theta - psi) - psi_dot
        return np.array([v, omega])
