"""Adaptive robust tracking from a ceiling camera with an unknown scale lambda (book Example 9.7,
C22; Table 13.5 / N11; vision.md §3.15 with its errata).

The camera (``ceiling_camera``, fixed in the world) reads f = [x_Q,im, y_Q,im, phi] (9.137).  The
desired trajectory is an image trajectory f_d (9.140a): the reference drawn in the image with the
scale of the image (``reference_scale``); the law itself never uses lambda, it estimates it.

- image error (9.141), (9.142): eps = E (f_d - f), E the rotation by phi - phi_0;
- kinematic stage (9.158a, b): v_m = K1 eps1 + v_d cos eps3,
  omega_m = omega_d + K3 eps3 + eps2 v_d sin(eps3) / eps3;
- torques (9.158c) with the errata: tau = Ebar^-1 (M beta^ + lambda^ [eps1; eps3] - K_a v~ - u_r),
  v~ = (v - v_m, omega - omega_m) (9.148), M = diag(v_m', omega_m') (the regressor of
  Dbar v_m' = M beta, beta = (m, I); the book prints v_m, omega_m), Ebar of (9.147b) (the book
  prints E^-1), and [eps1; eps3] (printed [eps1; eps2]) as the Lyapunov algebra (9.152)-(9.156)
  needs;
- adaptation (9.154), (9.155): beta^' = -Gamma M^T v~ (printed -I M^T v~),
  lambda^' = -gamma3 [eps1, eps3] v~, lambda^ kept in [lambda_min, lambda_max];
- robust term: u_r = d_max sgn(v~) (``robust: sgn``) or the boundary layer of width
  U(t) = U0 / (1 + t)^p (``robust: sat``): v~ / U when |v~| <= U, else sgn(v~).

The rates v_m', omega_m' are backward differences between control ticks (zero at the first);
the adaptation is integrated by Euler steps at the control rate.  The measured (v, omega) come
from the belief (the dynamic state, or the estimated twist).
"""
from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field, model_validator

from ..config import Finite, NonNegFloat, PositiveFloat, deg
from ..geometry import wrap_angle
from ..vision.ceiling import ceiling_image
from .base import register_controller
from .common import measured_velocity
from .vision_base import VisionController, VisionControllerSpec


class CeilingAdaptiveSpec(VisionControllerSpec):
    type: Literal["ceiling_adaptive_robust"]
    rate_hz: PositiveFloat = 100.0
    phi0_deg: Finite = -90.0                          # phi_0 (Table 13.5: -pi/2)
    reference_scale: PositiveFloat = 1.0              # the scale the image trajectory f_d is drawn with
    center_world: tuple[Finite, Finite] = (0.0, 0.0)  # c_w, c_im of the image the reference is drawn in
    center_image: tuple[Finite, Finite] = (0.0, 0.0)
    K1: PositiveFloat = 2.0                           # Table 13.5: k1
    K3: PositiveFloat = 2.0                           # k3
    K_a: tuple[PositiveFloat, PositiveFloat] = (20.0, 20.0)   # k_a1, k_a2
    gamma: tuple[PositiveFloat, PositiveFloat] = (1.0, 1.0)   # gamma1, gamma2
    gamma3: PositiveFloat = 5.0
    d_max: NonNegFloat = 2.0
    lambda_min: PositiveFloat = 0.5
    lambda_max: PositiveFloat = 2.0
    lambda0: PositiveFloat = 1.0                      # lambda^(0)
    beta0: tuple[NonNegFloat, NonNegFloat] = (5.0, 2.5)   # (m^, I^)(0)
    robust: Literal["sgn", "sat"] = "sat"
    boundary_U0: PositiveFloat = 1.0                  # U(t) = U0 / (1 + t)^p (Table 13.5: 1, 3)
    boundary_power: NonNegFloat = 3.0
    max_frame_age_s: float = Field(0.5, gt=0.0)

    @model_validator(mode="after")
    def _bounds(self):
        if not self.lambda_min < self.lambda_max:
            raise ValueError("lambda_min must be below lambda_max")
        if not self.lambda_min <= self.lambda0 <= self.lambda_max:
            raise ValueError("lambda0 must lie in [lambda_min, lambda_max]")
        return self


@register_controller
class CeilingAdaptiveRobust(VisionController):
    type_name = "ceiling_adaptive_robust"
    spec_model = CeilingAdaptiveSpec
    drives = ("diff_drive_dynamic", "diff_drive_dynamic_disturbed")
    torque_capable = True

    def reset(self) -> None:
        super().reset()
        s = self.spec
        self.beta_hat = np.array(s.beta0, dtype=float)
        self.lambda_hat = float(s.lambda0)
        self._last = None          # (t, v_m, omega_m)
        self.last_terms: dict = {}

    def image_error(self, f, f_d) -> np.ndarray:
        """(9.141)-(9.142): eps = E (f_d - f), E the rotation by phi - phi_0 (phi = f_3)."""
        a = f[2] - deg(self.spec.phi0_deg)
        c, s = np.cos(a), np.sin(a)
        d = np.asarray(f_d, dtype=float) - np.asarray(f, dtype=float)
        d[2] = float(wrap_angle(d[2]))
        return np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1], d[2]])

    def boundary(self, t: float) -> float:
        s = self.spec
        return s.boundary_U0 / (1.0 + t) ** s.boundary_power

    def robust_term(self, v_tilde: np.ndarray, t: float) -> np.ndarray:
        s = self.spec
        if s.robust == "sat":
            U = self.boundary(t)
            if np.linalg.norm(v_tilde) <= U:
                return s.d_max * v_tilde / U
        return s.d_max * np.sign(v_tilde)

    def command(self, belief, reference, t):
        self.desired = reference.sample(t)
        return super().command(belief, reference, t)

    def command_from(self, value, frame, belief, t):
        s = self.spec
        ref = self.desired
        f_d = ceiling_image(ref.pose, s.reference_scale, deg(s.phi0_deg), s.center_world, s.center_image)
        v_d, w_d = float(ref.twist[0]), float(ref.twist[-1])
        e1, e2, e3 = self.image_error(value, f_d)
        v_m = s.K1 * e1 + v_d * np.cos(e3)                                       # (9.158a)
        w_m = w_d + s.K3 * e3 + e2 * v_d * (np.sinc(e3 / np.pi))                  # (9.158b)
        if self._last is None or t <= self._last[0]:
            dv_m = dw_m = 0.0
            dt = 0.0
        else:
            dt = t - self._last[0]
            dv_m, dw_m = (v_m - self._last[1]) / dt, (w_m - self._last[2]) / dt
        self._last = (t, v_m, w_m)
        v, w = measured_velocity(belief)
        v_tilde = np.array([v - v_m, w - w_m])                                     # (9.148)
        M = np.diag([dv_m, dw_m])
        coupling = np.array([e1, e3])
        u_r = self.robust_term(v_tilde, t)
        _, _, E = self.robot.reduced_dynamics(belief.state)
        rhs = M @ self.beta_hat + self.lambda_hat * coupling - np.asarray(s.K_a) * v_tilde - u_r
        tau = np.linalg.solve(E, rhs)                                               # (9.158c)
        if dt > 0.0:                                                                # (9.154), (9.155)
            self.beta_hat = self.beta_hat - dt * np.asarray(s.gamma) * (M.T @ v_tilde)
            self.lambda_hat = float(np.clip(self.lambda_hat - dt * s.gamma3 * coupling @ v_tilde,
                                            s.lambda_min, s.lambda_max))
        self.last_terms = {"eps": np.array([e1, e2, e3]), "v_tilde": v_tilde, "u_robust": u_r}
        return self.robot.torque_to_input(tau, belief.state)
