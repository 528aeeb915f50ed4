"""Differential drive with its dynamics, the truth plant for torque-level controllers.

State ``(x, y, phi, v, omega)``; inputs the wheel torques ``(tau_r, tau_l)`` (N m), or the motor
voltages ``(volt_r, volt_l)`` when ``motors`` are given.  The model is (3.30a,b) with the friction
and disturbance terms of (7.88a,b)/(7.98)::

    m v'     = (tau_r + tau_l) / r - (c1 / r) v              + F_ext
    I omega' = (k a / r) (tau_r - tau_l) - (k a c2 / r) omega + N_ext
    x' = v cos phi,  y' = v sin phi,  phi' = omega            (3.31)

``k`` is the yaw factor: the book writes 2a/(I r) (``yaw_gain: book``, k = 2, used to reproduce the
book's examples); the physically right gain for a half-track ``a`` is a/(I r) (``physical``, k = 1;
notes Sec 2.1, also Example 3.1 with the corrected (3.38)).  Motors (Example 5.1 with L_a = 0, the
gear ratio N of (5.67)): ``tau = (N K_a / R_a)(V - N K_b theta')`` at each wheel.  ``F_ext``,
``N_ext`` are an external push on the body (force along body x, yaw torque) within a time window
(T3's F = -200 N); a windowed push needs the time, passed as ``step(..., t=...)``.
"""
from __future__ import annotations

import math
from typing import Literal, Optional

import numpy as np

from ..config import Finite, NonNegFloat, PositiveFloat, StrictModel
from ..geometry import wrap_angle
from .base import Footprint, Limits, register_robot, rk4
from .diff_drive import DiffDrive

YAW_FACTORS = {"book": 2.0, "physical": 1.0}


def _frozen(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


class MotorSpec(StrictModel):
    """Armature-controlled DC motor with negligible inductance (Example 5.1, 5.7-5.9)."""

    torque_constant_N_m_A: PositiveFloat      # K_a
    back_emf_V_s_rad: PositiveFloat           # K_b
    resistance_ohm: PositiveFloat             # R_a
    gear_ratio: PositiveFloat = 1.0           # N, motor turns per wheel turn
    voltage_limit_V: Optional[PositiveFloat] = None


class PushSpec(StrictModel):
    """External force / torque on the body during [start_s, end_s)."""

    force_N: Finite = 0.0            # along body x
    torque_N_m: Finite = 0.0
    start_s: NonNegFloat = 0.0
    end_s: float = math.inf


class DynamicDiffDriveGeometry(StrictModel):
    """YAML ``geometry`` of ``model: diff_drive_dynamic``."""

    wheel_radius_m: PositiveFloat
    half_track_m: PositiveFloat
    mass_kg: PositiveFloat
    inertia_kg_m2: PositiveFloat
    yaw_gain: Literal["book", "physical"] = "book"
    c1_N_s: NonNegFloat = 0.0          # (7.88a) viscous friction on v, in the u1 = tau_r + tau_l equation
    c2_N_m_s: NonNegFloat = 0.0        # (7.88b) viscous friction on omega
    torque_limit_N_m: Optional[PositiveFloat] = None
    motors: Optional[MotorSpec] = None
    push: Optional[PushSpec] = None


@register_robot
class DynamicDiffDrive(DiffDrive):
    """(3.30)/(7.88) truth plant; kinematics, wheel maps and footprint as :class:`DiffDrive`."""

    name = "diff_drive_dynamic"
    dynamic = True
    has_reduced_dynamics = True
    state_names = ("x", "y", "phi", "v", "omega")
    Geometry = DynamicDiffDriveGeometry
    #: ``step`` takes the time ``t=`` (for a push in a time window): the simulator should pass it
    step_takes_time = True

    def __init__(self, g: DynamicDiffDriveGeometry, footprint: Footprint, limits: Limits):
        super().__init__(g.wheel_radius_m, g.half_track_m, footprint, limits)
        self.mass, self.inertia = g.mass_kg, g.inertia_kg_m2
        self.yaw_factor = YAW_FACTORS[g.yaw_gain]
        self.c1, self.c2 = g.c1_N_s, g.c2_N_m_s
        self.motors, self.push = g.motors, g.push
        self.input_names = ("volt_r", "volt_l") if g.motors else ("tau_r", "tau_l")
        if g.motors:
            self.input_limit = g.motors.voltage_limit_V or math.inf
        else:
            self.input_limit = g.torque_limit_N_m or math.inf
        r, ka = self.wheel_radius, self.yaw_factor * self.half_track
        self._reduced = tuple(_frozen(m) for m in (
            np.diag([self.mass, self.inertia]), np.diag([self.c1 / r, ka * self.c2 / r]),
            np.array([[1.0, 1.0], [ka, -ka]]) / r))

    @classmethod
    def from_geometry(cls, g: DynamicDiffDriveGeometry, footprint: Footprint, limits: Limits):
        return cls(g, footprint, limits)

    # -- the reduced model D v' + C v = E tau (5.66, 5.69) --------------------------------------
    def reduced_dynamics(self, state=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(D, C, E) with D v' + C v = E tau: D = diag(m, I), C = diag(c1/r, k a c2/r),
        E = (1/r)[[1, 1], [k a, -k a]] (constant, read-only)."""
        return self._reduced

    def wheel_rates(self, state) -> np.ndarray:
        """(2.41): wheel angular speeds (right, left) of the state's (v, omega)."""
        return self.wheel_speeds(np.array([state[3], 0.0, state[4]]))

    def torques(self, state, u) -> np.ndarray:
        """Wheel torques the input produces (the motor law when motors are modelled)."""
        u = np.asarray(u, dtype=float)
        if self.motors is None:
            return u
        m = self.motors
        return (m.gear_ratio * m.torque_constant_N_m_A / m.resistance_ohm) * (
            u - m.gear_ratio * m.back_emf_V_s_rad * self.wheel_rates(state))

    def torque_to_input(self, tau, state) -> np.ndarray:
        """The input that produces wheel torques ``tau`` (inverse motor law, else ``tau``)."""
        tau = np.asarray(tau, dtype=float)
        if self.motors is None:
            return tau
        m = self.motors
        return (m.resistance_ohm / (m.gear_ratio * m.torque_constant_N_m_A)) * tau + \
            m.gear_ratio * m.back_emf_V_s_rad * self.wheel_rates(state)

    def _push(self, t: Optional[float]) -> np.ndarray:
        p = self.push
        if p is None:
            return np.zeros(2)
        if t is None:       # a caller that wants the pose rates only (they do not depend on a push)
            return np.array([p.force_N, p.torque_N_m]) if self._push_always_on() else np.zeros(2)
        return np.array([p.force_N, p.torque_N_m]) if p.start_s <= t < p.end_s else np.zeros(2)

    def _push_always_on(self) -> bool:
        return self.push.start_s == 0.0 and self.push.end_s == math.inf

    # -- RobotModel interface ------------------------------------------------------------------
    def initial_state(self, x: float, y: float, phi: float, v: float = 0.0, omega: float = 0.0) -> np.ndarray:
        return np.array([x, y, phi, v, omega], dtype=float)

    def input_to_twist(self, u, state=None) -> np.ndarray:
        """The body twist is part of the state (the input sets accelerations, not speeds)."""
        if state is None:
            raise ValueError(f"{self.name}: the twist is part of the state; pass the state")
        return np.array([state[3], 0.0, state[4]], dtype=float)

    def state_derivative(self, state, u, t: Optional[float] = None) -> np.ndarray:
        """(3.30) with the push of time ``t``; without the time (a caller that wants only the pose
        rates) a push in a time window is left out of the accelerations."""
        phi, v, w = float(state[2]), float(state[3]), float(state[4])
        tr, tl = self.torques(state, u)
        r, ka = self.wheel_radius, self.yaw_factor * self.half_track
        fx, nz = self._push(t) if self.push is not None else (0.0, 0.0)
        dv = ((tr + tl) / r - self.c1 / r * v + fx) / self.mass
        dw = (ka / r * (tr - tl - self.c2 * w) + nz) / self.inertia
        return np.array([v * math.cos(phi), v * math.sin(phi), w, dv, dw])

    def twist_to_input(self, v, omega, vy=0.0, state=None, dt=0.1):
        raise ValueError(f"{self.name} takes torques: use a torque-level controller "
                         "(e.g. lyapunov_backstepping, point_linearization with dynamics)")

    def saturate(self, u, prev_u=None, dt=None, state=None) -> np.ndarray:
        """Clip each torque (or voltage) to its limit."""
        u = self._input_array(u)
        return np.clip(u, -self.input_limit, self.input_limit)

    def applied_input(self, state, u, prev_u=None, dt=None) -> np.ndarray:
        return self.saturate(u)

    def step(self, state, u, dt: float, prev_u=None, t: Optional[float] = None) -> np.ndarray:
        """RK4 over ``dt`` with the input held; the push window is read at the step's start."""
        if dt < 0:
            raise ValueError("dt must be >= 0")
        if t is None and self.push is not None and not self._push_always_on():
            raise ValueError(f"{self.name}: a push in a time window needs the time: step(..., t=...)")
        u = self.applied_input(state, u)
        out = rk4(lambda s: self.state_derivative(s, u, t), np.asarray(state, dtype=float), dt)
        out[2] = float(wrap_angle(out[2]))
        return out

