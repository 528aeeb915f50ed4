"""The car-like robot's bicycle dynamics (book Sec 3.4, (3.53)-(3.64)), the plant of the car-like
leader-follower law C6 (Sec 5.6.2).

State ``(x_G, y_G, phi, v, psi)`` (3.61): the centre of gravity G (``b_m`` ahead of the
rear axle point Q, ``d_m`` behind the front wheel P, D = b + d), the heading, the body-frame speed
v = x_g' of G and the steering angle psi; inputs ``(tau_d, u_s)``: the rear-wheel motor torque
(F_d = tau_d / r) and the steering servo's command.  The model is (3.64)::

    x_G' = (cos phi - (b/D) tan psi sin phi) v,   y_G' = (sin phi + (b/D) tan psi cos phi) v,
    phi' = (tan psi / D) v,
    v'   = [-(m b^2 + J) tan(psi) psi' v + D^2 cos^2(psi) F_d] / a,   a = cos^2 psi (m D^2 + (m b^2 + J) tan^2 psi),
    psi' = -psi / T + (K / T) u_s                                        (3.60d)

with the sign of the psi' term in v' corrected (the book prints +; kinematics-controllers notes
2.3, sympy-verified).  The body frame is at G: the body twist is (v, y_g', phi') with
y_g' = b phi' (3.57).  Steps are RK4.
"""
from __future__ import annotations

import math

import numpy as np

from ..config import PositiveFloat, StrictModel
from ..geometry import rot2, wrap_angle
from .base import Footprint, Limits, RobotModel, register_robot, rk4


class BicycleGeometry(StrictModel):
    wheel_radius_m: PositiveFloat = 0.1       # r of the rear (driven) wheel
    b_m: PositiveFloat = 0.2                  # G ahead of the rear axle Q
    d_m: PositiveFloat = 0.2                  # the front wheel P ahead of G (D = b + d)
    mass_kg: PositiveFloat = 10.0
    inertia_kg_m2: PositiveFloat = 1.0        # J about G
    steer_time_constant_s: PositiveFloat = 0.1    # T of (3.60d)
    steer_gain: PositiveFloat = 1.0               # K of (3.60d)
    max_steer_deg: float = 60.0                   # |psi| kept below (tan psi finite)


@register_robot
class BicycleDynamic(RobotModel):
    name = "car_bicycle_dynamic"
    dynamic = True
    state_names = ("x", "y", "phi", "v", "psi")
    input_names = ("tau_d", "u_s")
    wheel_names = ("rear",)
    Geometry = BicycleGeometry

    def __init__(self, g: BicycleGeometry, footprint: Footprint, limits: Limits):
        super().__init__(footprint, limits)
        self.geometry = g
        self.r, self.b, self.d = g.wheel_radius_m, g.b_m, g.d_m
        self.D = self.b + self.d
        self.m, self.J = g.mass_kg, g.inertia_kg_m2
        self.T, self.K = g.steer_time_constant_s, g.steer_gain
        self.max_steer = math.radians(g.max_steer_deg)

    @classmethod
    def from_geometry(cls, g: BicycleGeometry, footprint: Footprint, limits: Limits):
        return cls(g, footprint, limits)

    def initial_state(self, x: float, y: float, phi: float, v: float = 0.0, psi: float = 0.0) -> np.ndarray:
        return np.array([x, y, float(wrap_angle(phi)), v, psi], dtype=float)

    def steer_rate(self, state, u) -> float:
        """(3.60d)."""
        return -state[4] / self.T + self.K / self.T * float(u[1])

    def speed_coefficients(self, psi: float) -> tuple[float, float, float]:
        """(m b^2 + J, a of (3.63b), D^2 cos^2 psi): v' = [-(m b^2 + J) tan(psi) psi' v + D^2 cos^2(psi) F_d] / a."""
        tp, c2 = math.tan(psi), math.cos(psi) ** 2
        mbj = self.m * self.b ** 2 + self.J
        return mbj, c2 * (self.m * self.D ** 2 + mbj * tp * tp), self.D ** 2 * c2

    def accel(self, state, u, psi_dot: float) -> float:
        """v' of (3.64), the psi' term's sign corrected."""
        v, psi = state[3], state[4]
        mbj, a, gain = self.speed_coefficients(psi)
        return (-mbj * math.tan(psi) * psi_dot * v + gain * float(u[0]) / self.r) / a

    def input_to_twist(self, u, state=None) -> np.ndarray:
        if state is None:
            raise ValueError(f"{self.name}: the twist is part of the state; pass the state")
        w = math.tan(state[4]) / self.D * state[3]
        return np.array([state[3], self.b * w, w])

    def state_derivative(self, state, u) -> np.ndarray:
        state = np.asarray(state, dtype=float)
        tw = self.input_to_twist(u, state)
        psi_dot = self.steer_rate(state, u)
        return np.concatenate([rot2(state[2]) @ tw[:2], [tw[2], self.accel(state, u, psi_dot), psi_dot]])

    def wheel_speeds(self, body_twist) -> np.ndarray:
        """The rear wheel rolls with Q, whose speed is v (the body-frame x speed of G)."""
        return np.atleast_1d(np.asarray(body_twist, dtype=float)[..., 0] / self.r)

    def body_twist(self, wheel_speeds, state=None) -> np.ndarray:
        v = float(np.asarray(wheel_speeds)[0]) * self.r
        w = 0.0 if state is None else math.tan(state[4]) / self.D * v
        return np.array([v, self.b * w, w])

    def twist_to_input(self, v, omega, vy=0.0, state=None, dt=0.1):
        raise ValueError(f"{self.name} takes a torque and a steering command: use car_leader_follower")

    def saturate(self, u, prev_u=None, dt=None, state=None) -> np.ndarray:
        return self._input_array(u)

    def applied_input(self, state, u, prev_u=None, dt=None) -> np.ndarray:
        return self.saturate(u)

    def _integrate(self, state: np.ndarray, u: np.ndarray, dt: float) -> np.ndarray:
        """RK4 (the base class's ``step`` applies the input, integrates with this, wraps phi)."""
        out = rk4(lambda s: self.state_derivative(s, u), state, dt)
        out[4] = float(np.clip(out[4], -self.max_steer, self.max_steer))
        return out
