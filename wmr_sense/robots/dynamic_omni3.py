"""Three-wheel omnidirectional robot with its dynamics (book Sec 3.5, Watanabe et al.), the truth
plant of the omni controllers C7/C8.

Wheels in the Watanabe layout (drive directions 120, 240, 360 deg in the body frame, (3.75)).
State ``(x, y, phi, x', y', phi')`` in the world frame, inputs the motor torques (tau1, tau2, tau3).
World-frame model (3.77a,b)::

    x''   = a1 x' - a2 phi' y' + b1 (beta1 tau1 + beta2 tau2 + 2 cos(phi) tau3)
    y''   = a1 y' + a2 phi' x' + b1 (beta3 tau1 + beta4 tau2 + 2 sin(phi) tau3)
    phi'' = a3 phi' + b2 (tau1 + tau2 + tau3)

with the corrected constants (notes Sec 2.4; the book prints a1 = -3 beta (3 I_o + 2 m r^2) and
b2 without the factor D)::

    a1 = -3 beta / (3 I_o + 2 m r^2),  a2 = 3 I_o / (3 I_o + 2 m r^2) (= 1 - a2* of (3.76)),
    a3 = -3 beta D^2 / (3 I_o D^2 + I_Q r^2),
    b1 = K r / (3 I_o + 2 m r^2),      b2 = K r D / (3 I_o D^2 + I_Q r^2).

The lower block of B is R(phi) times the body-frame block of (3.76a-c).  Steps are RK4.
"""
from __future__ import annotations

import math

import numpy as np

from ..config import NonNegFloat, PositiveFloat, StrictModel
from ..geometry import rot2, wrap_angle
from .base import Footprint, Limits, register_robot, rk4
from .omni3 import LAYOUTS_DEG, Omni3


class DynamicOmni3Geometry(StrictModel):
    """YAML ``geometry`` of ``model: omni3_dynamic`` (defaults: the T7 robot, L5046)."""

    wheel_radius_m: PositiveFloat = 0.0245
    wheel_distance_m: PositiveFloat = 0.178          # D (the book's L)
    mass_kg: PositiveFloat = 9.4                     # M
    inertia_kg_m2: PositiveFloat = 11.25             # I_Q
    wheel_inertia_kg_m2: NonNegFloat = 0.02108       # I_o
    wheel_friction_kg_m2_s: NonNegFloat = 5.983e-6   # beta
    torque_gain: PositiveFloat = 1.0                 # K
    torque_limit_N_m: PositiveFloat | None = None


def omni_constants(g: DynamicOmni3Geometry) -> dict[str, float]:
    """a1, a2, a3, b1, b2 of (3.76)/(3.77) with the a1 and b2 corrections."""
    r, D, m, IQ, Io, beta, K = (g.wheel_radius_m, g.wheel_distance_m, g.mass_kg, g.inertia_kg_m2,
                                g.wheel_inertia_kg_m2, g.wheel_friction_kg_m2_s, g.torque_gain)
    den = 3 * Io + 2 * m * r * r
    den_phi = 3 * Io * D * D + IQ * r * r
    return {"a1": -3 * beta / den, "a2": 3 * Io / den, "a3": -3 * beta * D * D / den_phi,
            "b1": K * r / den, "b2": K * r * D / den_phi}


@register_robot
class DynamicOmni3(Omni3):
    """(3.77) truth plant; wheel maps and footprint as :class:`Omni3` (Watanabe layout)."""

    name = "omni3_dynamic"
    dynamic = True
    state_names = ("x", "y", "phi", "vx_world", "vy_world", "omega")
    input_names = ("tau1", "tau2", "tau3")
    Geometry = DynamicOmni3Geometry

    def __init__(self, g: DynamicOmni3Geometry, footprint: Footprint, limits: Limits):
        super().__init__(g.wheel_radius_m, g.wheel_distance_m, np.radians(LAYOUTS_DEG["watanabe"]),
                         footprint, limits)
        self.geometry = g
        self.c = omni_constants(g)
        self.torque_limit = g.torque_limit_N_m or math.inf

    @classmethod
    def from_geometry(cls, g: DynamicOmni3Geometry, footprint: Footprint, limits: Limits):
        return cls(g, footprint, limits)

    def drift(self, state) -> np.ndarray:
        """The torque-free accelerations f = (a1 x' - a2 phi' y', a1 y' + a2 phi' x', a3 phi')."""
        c = self.c
        vx, vy, w = state[3], state[4], state[5]
        return np.array([c["a1"] * vx - c["a2"] * w * vy, c["a1"] * vy + c["a2"] * w * vx, c["a3"] * w])

    def input_matrix_world(self, phi: float) -> np.ndarray:
        """Lower block of B(phi) in (3.77b): R(phi) [[-b1, -b1, 2 b1], [sqrt3 b1, -sqrt3 b1, 0]]
        on the translation, b2 (1, 1, 1) on the yaw."""
        b1, b2 = self.c["b1"], self.c["b2"]
        body = np.array([[-b1, -b1, 2 * b1], [math.sqrt(3) * b1, -math.sqrt(3) * b1, 0.0]])
        return np.vstack([rot2(phi) @ body, [b2, b2, b2]])

    def initial_state(self, x: float, y: float, phi: float) -> np.ndarray:
        return np.array([x, y, phi, 0.0, 0.0, 0.0])

    def input_to_twist(self, u, state=None) -> np.ndarray:
        """Body twist of the state's world velocity (the input sets accelerations)."""
        if state is None:
            raise ValueError(f"{self.name}: the twist is part of the state; pass the state")
        return np.concatenate([rot2(state[2]).T @ np.asarray(state[3:5]), [state[5]]])

    def state_derivative(self, state, u) -> np.ndarray:
        state = np.asarray(state, dtype=float)
        acc = self.drift(state) + self.input_matrix_world(state[2]) @ np.asarray(u, dtype=float)
        return np.concatenate([state[3:6], acc])

    def twist_to_input(self, v, omega, vy=0.0, state=None, dt=0.1):
        raise ValueError(f"{self.name} takes torques: use omni_resolved_acceleration or omni_computed_torque")

    def saturate(self, u, prev_u=None, dt=None, state=None) -> np.ndarray:
        return np.clip(self._input_array(u), -self.torque_limit, self.torque_limit)

    def applied_input(self, state, u, prev_u=None, dt=None) -> np.ndarray:
        return self.saturate(u)

    def step(self, state, u, dt: float, prev_u=None) -> np.ndarray:
        if dt < 0:
            raise ValueError("dt must be >= 0")
        u = self.applied_input(state, u)
        out = rk4(lambda s: self.state_derivative(s, u), np.asarray(state, dtype=float), dt)
        out[2] = float(wrap_angle(out[2]))
        return out

