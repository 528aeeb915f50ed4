"""C18: model-reference adaptive control of the omnidirectional robot (book Sec 7.3.3, (7.56)-(7.63))
combined with the resolved-acceleration law C7 of Sec 5.7, as the book proposes.

The plant is (3.77) (:mod:`wmr_sense.robots.dynamic_omni3`): the world-frame accelerations are
linear in the parameters theta = (a1, a2, a3, b1, b2),

    w' = Phi(x, tau) theta,   w = (x', y', phi'),
    Phi = [[x', -phi' y', 0, (R(phi) N tau)_x, 0],
           [y',  phi' x', 0, (R(phi) N tau)_y, 0],
           [0,   0,     phi', 0,              tau1 + tau2 + tau3]],   N = [[-1, -1, 2], [sqrt 3, -sqrt 3, 0]],

so the unknown entries of A(x) and B(x) in (7.56) are these five numbers (the mass and the
inertia the book names enter through them).  The adaptation is (7.57)-(7.63) for them:

- the model w_m' = A_m (w_m - w) + Phi theta^ (A_m = -a_m I, Hurwitz; (7.62) with Q = 2 a_m P,
  P = I), error e = w_m - w, so e' = A_m e + Phi (theta^ - theta) (7.59);
- V = e^T P e / 2 + (theta^ - theta)^T Gamma^-1 (theta^ - theta) / 2 (7.60) falls when
  theta^' = -Gamma Phi^T P e, the structured form of (7.63a, b); here divided by the
  normalization 1 + |Phi|^2 (not in the book), so that Euler steps at the control rate stay
  stable whatever the torques' size (gamma dt < 2);
- the estimates stay in [``theta_min``, ``theta_max``] (b1, b2 > 0 keeps B^ invertible; not in
  the book).

The torques are C7's: the outer loop (5.111a-c), then tau = B^(phi)^-1 (p0'' - f^(p')) (5.110)
with the current estimates.  ``adapt: false`` keeps theta^(0) (the non-adaptive comparison).
theta^(0) is computed from the robot's geometry with ``model_mass_kg`` and
``model_inertia_kg_m2`` in place of the plant's (a deliberate mismatch).  The model and the
estimates are integrated by Euler steps at the control rate.
"""
from __future__ import annotations

import math
from typing import Literal, Optional

import numpy as np
from pydantic import Field

from ..config import PositiveFloat
from ..geometry import rot2
from ..robots.dynamic_omni3 import omni_constants
from .base import register_controller
from .omni_control import OmniResolvedAcceleration, ResolvedAccelerationSpec

PARAMS = ("a1", "a2", "a3", "b1", "b2")
N_BODY = np.array([[-1.0, -1.0, 2.0], [math.sqrt(3.0), -math.sqrt(3.0), 0.0]])


def regressor(state, tau) -> np.ndarray:
    """Phi(x, tau) with w' = Phi theta for the (3.77) plant, theta = (a1, a2, a3, b1, b2)."""
    vx, vy, w = state[3], state[4], state[5]
    tau = np.asarray(tau, dtype=float)
    tr = rot2(state[2]) @ (N_BODY @ tau)
    return np.array([[vx, -w * vy, 0.0, tr[0], 0.0],
                     [vy, w * vx, 0.0, tr[1], 0.0],
                     [0.0, 0.0, w, 0.0, float(tau.sum())]])


class OmniMracSpec(ResolvedAccelerationSpec):
    type: Literal["omni_mrac"]
    model_mass_kg: Optional[PositiveFloat] = None         # theta^(0) from these (default: the plant's)
    model_inertia_kg_m2: Optional[PositiveFloat] = None
    a_m: PositiveFloat = 20.0                              # A_m = -a_m I
    gamma: tuple[PositiveFloat, PositiveFloat, PositiveFloat, PositiveFloat, PositiveFloat] = (1.0, 1.0, 1.0, 1.0, 1.0)
    theta_min: tuple[float, float, float, float, float] = (-10.0, -10.0, -10.0, 1e-3, 1e-3)
    theta_max: tuple[float, float, float, float, float] = (10.0, 10.0, 10.0, 10.0, 10.0)
    adapt: bool = True
    rate_hz: PositiveFloat = Field(100.0)


@register_controller
class OmniMrac(OmniResolvedAcceleration):
    type_name = "omni_mrac"
    spec_model = OmniMracSpec

    def initial_theta(self) -> np.ndarray:
        s, g = self.spec, self.robot.geometry
        upd = {}
        if s.model_mass_kg is not None:
            upd["mass_kg"] = s.model_mass_kg
        if s.model_inertia_kg_m2 is not None:
            upd["inertia_kg_m2"] = s.model_inertia_kg_m2
        c = omni_constants(g.model_copy(update=upd))
        return np.array([c[k] for k in PARAMS])

    def reset(self) -> None:
        super().reset()
        self.theta = self.initial_theta()
        self.w_m: Optional[np.ndarray] = None
        self._last: Optional[tuple[float, np.ndarray, np.ndarray]] = None   # (t, state, tau)

    def model_drift(self, state) -> np.ndarray:
        return regressor(state, np.zeros(3)) @ self.theta

    def model_input_matrix(self, phi: float) -> np.ndarray:
        b1, b2 = self.theta[3], self.theta[4]
        return np.vstack([b1 * (rot2(phi) @ N_BODY), [b2, b2, b2]])

    def torques(self, accel, state) -> np.ndarray:
        """(5.110) with the estimated model."""
        return np.linalg.solve(self.model_input_matrix(state[2]), accel - self.model_drift(state))

    def adapt(self, state, t: float) -> None:
        """Advance the model (7.57) and the estimates (7.63) over the last control period, with the
        torques applied during it."""
        w = np.asarray(state[3:6], dtype=float)
        if self.w_m is None or self._last is None:
            self.w_m = w.copy()
            return
        t0, x0, tau0 = self._last
        dt = t - t0
        if dt <= 0.0:
            return
        s = self.spec
        phi = regressor(x0, tau0)
        e = self.w_m - np.asarray(x0[3:6], dtype=float)
        self.w_m = self.w_m + dt * (-s.a_m * e + phi @ self.theta)
        if s.adapt:
            norm = 1.0 + float((phi * phi).sum())
            self.theta = np.clip(self.theta - dt * np.asarray(s.gamma) * (phi.T @ e) / norm,
                                 np.asarray(s.theta_min), np.asarray(s.theta_max))

    def command(self, belief, reference, t):
        x = np.asarray(belief.state, dtype=float)
        self.adapt(x, t)
        tau = super().command(belief, reference, t)
        self._last = (t, x.copy(), np.asarray(tau, dtype=float).copy())
        return tau
