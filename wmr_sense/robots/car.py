"""Steered drives with one (bicycle-equivalent) steered front wheel: the car-like (Ackerman) WMR of
Sec 2.3.4 and, in tricycle.py, the tricycle of Sec 2.3.3.

State ``(x, y, phi, psi)``: Q is the rear-axle midpoint, ``psi`` the steering angle, ``D`` the
wheelbase (Q to the front wheel).  Inputs are a drive speed and the steering rate ``psi'``.  Both
drives obey the constraints (2.51b).  The book restricts |psi| < pi/2 (singular (2.55)); the
enforced steering-angle limit is never above :data:`PSI_MAX_RAD` and is the one in ``limits``.
Steps use RK4 (the twist changes with psi during the step).
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..config import PositiveFloat, StrictModel
from .base import Footprint, Limits, RobotModel, STEER_HORIZON_S, register_robot, rk4
from .diff_drive import axle_constraint, axle_matrix

#: Largest steering angle any steered model allows (rad): just inside the pi/2 singularity of (2.55).
PSI_MAX_RAD = math.radians(89.0)


def pure_pursuit_steering(wheelbase: float, lookahead: float, bearing: float) -> float:
    """Example 2.3, (2.57b): steering angle ``psi = atan((2 D / L) sin eps)`` that puts a goal at
    distance ``L`` and bearing ``eps`` (from the heading) on the rear axle's circular path."""
    return math.atan(2.0 * wheelbase * math.sin(bearing) / lookahead)


class FrontDriveGeometry(StrictModel):
    """YAML ``geometry`` of a front-wheel drive (car_front, tricycle)."""

    wheel_radius_m: PositiveFloat
    wheelbase_m: PositiveFloat


class CarRearGeometry(FrontDriveGeometry):
    """YAML ``geometry`` of a rear-wheel-drive car (the rear wheels are ``2 half_track_m`` apart)."""

    half_track_m: PositiveFloat


class BicycleModel(RobotModel):
    """What every steered drive shares: state, constraints (2.51b), steering limits, RK4."""

    state_names = ("x", "y", "phi", "psi")
    drive_inputs = (0,)
    steered = True

    def __init__(self, wheel_radius: float, wheelbase: float, footprint: Footprint, limits: Limits):
        super().__init__(footprint, replace(limits, steer_angle=min(limits.steer_angle, PSI_MAX_RAD)))
        self.wheel_radius = wheel_radius
        self.wheelbase = wheelbase

    def _drive_for(self, v: float, psi: float) -> float:
        """The drive input that gives forward speed ``v`` of Q at steering angle ``psi``."""
        raise NotImplementedError

    def constraint_matrix(self, state) -> np.ndarray:
        """(2.51b): no sideways slip of the rear axle and of the steered front wheel."""
        phi, psi = state[2], state[3]
        m = np.zeros((2, 4))
        m[0] = axle_constraint(phi, 4)[0]
        m[1, :3] = (-np.sin(phi + psi), np.cos(phi + psi), self.wheelbase * np.cos(psi))
        return m

    def _internal_rates(self, state, u) -> np.ndarray:
        return np.array([u[1]], dtype=float)  # psi' = v2

    def saturate(self, u, prev_u=None, dt=None, state=None) -> np.ndarray:
        """Wheel limits (see :meth:`RobotModel.saturate`) and ``|psi'| <= limits.steer_rate``."""
        u = super().saturate(u, prev_u, dt, state)
        u[1] = np.clip(u[1], -self.limits.steer_rate, self.limits.steer_rate)
        return u

    def applied_input(self, state, u, prev_u=None, dt=None) -> np.ndarray:
        """Also keeps ``|psi| <= limits.steer_angle`` at the end of the step (the angle limit wins
        over the rate limit when a state starts outside it)."""
        u = super().applied_input(state, u, prev_u, dt)
        if dt:
            m, psi = self.limits.steer_angle, state[3]
            u[1] = np.clip(u[1], (-m - psi) / dt, (m - psi) / dt)
        return u

    def _integrate(self, state: np.ndarray, u: np.ndarray, dt: float) -> np.ndarray:
        out = rk4(lambda s: self.state_derivative(s, u), state, dt)
        m = self.limits.steer_angle
        out[3] = np.clip(out[3], -m, m)  # psi is linear in t; this only removes rounding
        return out

    def twist_to_input(self, v: float, omega: float, vy: float = 0.0, state=None,
                       dt: float = STEER_HORIZON_S) -> np.ndarray:
        """Steering angle from (2.47a) ``tan psi = D omega / v`` (clipped to the limit), steering
        rate that reaches it in ``dt``, drive speed that gives ``v``.  Needs ``state``."""
        if state is None:
            raise ValueError(f"{self.name}: twist_to_input needs the state (steering angle)")
        sign = 1.0 if v >= 0 else -1.0
        m = self.limits.steer_angle
        psi = float(np.clip(math.atan2(self.wheelbase * omega * sign, abs(v)), -m, m))
        return np.array([self._drive_for(v, psi), (psi - state[3]) / dt])


@register_robot
class CarRear(BicycleModel):
    """Rear-wheel-drive car (2.52): ``x' = v1 cos phi, y' = v1 sin phi, phi' = v1 tan(psi)/D,
    psi' = v2``; ``v1`` is the speed of Q (m/s).  Wheel speeds are the two driven rear wheels
    (right, left), related to the twist like a differential drive (2.41)."""

    name = "car_rear"
    odometry_drive = "car_rear"
    input_names = ("v1", "psi_dot")
    wheel_names = ("rear_right", "rear_left")
    Geometry = CarRearGeometry

    def __init__(self, wheel_radius: float, wheelbase: float, half_track: float,
                 footprint: Footprint, limits: Limits):
        super().__init__(wheel_radius, wheelbase, footprint, limits)
        self.half_track = half_track
        self._axle = axle_matrix(wheel_radius, half_track)
        self._axle_inv = np.linalg.pinv(self._axle)

    @classmethod
    def from_geometry(cls, g: CarRearGeometry, footprint: Footprint, limits: Limits) -> "CarRear":
        return cls(g.wheel_radius_m, g.wheelbase_m, g.half_track_m, footprint, limits)

    def input_to_twist(self, u, state=None) -> np.ndarray:
        psi = 0.0 if state is None else state[3]
        return np.array([u[0], 0.0, u[0] * math.tan(psi) / self.wheelbase])

    def wheel_speeds(self, body_twist) -> np.ndarray:
        return np.asarray(body_twist, dtype=float) @ self._axle.T

    def body_twist(self, wheel_speeds, state=None) -> np.ndarray:
        return np.asarray(wheel_speeds, dtype=float) @ self._axle_inv.T

    def _drive_for(self, v: float, psi: float) -> float:
        return v


class FrontDriveBicycle(BicycleModel):
    """Driven and steered front wheel, (2.45) = (2.56a): with front-wheel speed ``v_w``,
    ``x' = v_w cos psi cos phi, y' = v_w cos psi sin phi, phi' = (v_w/D) sin psi``.  The single
    wheel speed is that front wheel's ``theta_w' = v_w / r``; ``speed_per_input`` is ``v_w / u[0]``.
    """

    wheel_names = ("front",)
    Geometry = FrontDriveGeometry

    @property
    def speed_per_input(self) -> float:
        raise NotImplementedError

    @classmethod
    def from_geometry(cls, g: FrontDriveGeometry, footprint: Footprint, limits: Limits) -> "FrontDriveBicycle":
        return cls(g.wheel_radius_m, g.wheelbase_m, footprint, limits)

    def input_to_twist(self, u, state=None) -> np.ndarray:
        psi = 0.0 if state is None else state[3]
        vw = self.speed_per_input * u[0]
        return np.array([vw * math.cos(psi), 0.0, vw * math.sin(psi) / self.wheelbase])

    def wheel_speeds(self, body_twist) -> np.ndarray:
        """(2.47b), signed by the direction of travel: ``theta_w' = +-sqrt(v^2 + (D phi')^2) / r``."""
        t = np.asarray(body_twist, dtype=float)
        w = np.copysign(np.hypot(t[..., 0], self.wheelbase * t[..., 2]), t[..., 0]) / self.wheel_radius
        return w[..., None]

    def body_twist(self, wheel_speeds, state=None) -> np.ndarray:
        """(2.45) with ``v_w = r theta_w'``; needs the steering angle from ``state``."""
        if state is None:
            raise ValueError(f"{self.name}: body_twist needs the state (steering angle)")
        vw = self.wheel_radius * np.asarray(wheel_speeds, dtype=float)[..., 0]
        psi = state[3]
        return np.stack([vw * np.cos(psi), np.zeros_like(vw), vw * np.sin(psi) / self.wheelbase], axis=-1)

    def _drive_for(self, v: float, psi: float) -> float:
        return v / math.cos(psi) / self.speed_per_input


@register_robot
class CarFront(FrontDriveBicycle):
    """Front-wheel-drive car (2.56a); ``v1`` is the (bicycle-equivalent) front-wheel speed, m/s."""

    name = "car_front"
    odometry_drive = "car_front"
    input_names = ("v1", "psi_dot")

    @property
    def speed_per_input(self) -> float:
        return 1.0
