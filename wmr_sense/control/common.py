"""Helpers the controllers share: goal-frame poses, sinc, measured velocities, gain warnings,
steering commands for car-like drives, and the nominal torque model of the dynamic diff drive."""
from __future__ import annotations

import warnings

import numpy as np

from ..errors import NumericalError
from ..geometry import se2_relative


class GainConditionWarning(UserWarning):
    """A controller's gains violate a condition the book states (the law may still work)."""


def warn_gain(controller: str, condition: str, detail: str) -> None:
    """Warn at load time that ``condition`` does not hold (e.g. the book's own T5a gains)."""
    warnings.warn(f"{controller}: gain condition {condition} does not hold ({detail})",
                  GainConditionWarning, stacklevel=3)


def sinc(x: float) -> float:
    """sin(x)/x with its limit 1 at 0 (C4's (5.79), C5's (5.85))."""
    return float(np.sinc(x / np.pi))


def goal_frame_pose(pose, goal_pose) -> np.ndarray:
    """The robot pose in the goal frame, so every parking law can park at (0, 0, 0)."""
    return se2_relative(np.asarray(goal_pose, dtype=float), np.asarray(pose, dtype=float))


def measured_velocity(belief) -> tuple[float, float]:
    """(v, omega) the belief holds: the dynamic state (x, y, phi, v, omega) or the twist."""
    s = np.asarray(belief.state, dtype=float)
    if s.shape[0] >= 5:
        return float(s[3]), float(s[4])
    if belief.twist is not None:
        return float(belief.twist[0]), float(belief.twist[-1])
    raise NumericalError("this controller needs the velocities (v, omega): use a dynamic robot "
                         "state or an estimator that provides the twist")


def steering_input(robot, v1: float, psi_cmd: float, state, horizon_s: float = 0.1) -> np.ndarray:
    """Rear-drive car input (v1, psi'): reach ``psi_cmd`` (clipped to the steering-angle limit) in
    ``horizon_s``, the rate clipped to its limit."""
    lim = robot.limits
    psi_cmd = float(np.clip(psi_cmd, -lim.steer_angle, lim.steer_angle))
    rate = float(np.clip((psi_cmd - state[3]) / horizon_s, -lim.steer_rate, lim.steer_rate))
    return np.array([v1, rate])


class TorqueModel:
    """The nominal reduced dynamics a torque-level law inverts: D v' + C v = E tau (5.66, 5.69;
    with D = diag(m, I), C = diag(c1/r, k a c2 / r), E = (1/r)[[1, 1], [k a, -k a]], k the yaw
    factor of the plant).  ``mass_kg``/``inertia_kg_m2`` override the plant's values (a model
    mismatch, as T1's m = 4, I = 2)."""

    def __init__(self, robot, mass_kg: float | None = None, inertia_kg_m2: float | None = None):
        if not robot.has_reduced_dynamics:
            raise NumericalError(f"robot '{robot.name}' has no torque dynamics")
        self.robot = robot
        self.m = robot.mass if mass_kg is None else mass_kg
        self.I = robot.inertia if inertia_kg_m2 is None else inertia_kg_m2

    def matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        D, C, E = self.robot.reduced_dynamics()
        return np.diag([self.m, self.I]), C, E

    def input_for(self, accel, belief) -> np.ndarray:
        """(5.69)/(5.71): tau = E^-1 (D a + C v) for the wanted (v', omega') = ``accel``, then
        the plant's input (torques, or motor voltages)."""
        D, C, _ = self.matrices()
        vel = np.array(measured_velocity(belief))
        return self.generalized_input(D @ np.asarray(accel, dtype=float) + C @ vel, belief)

    def generalized_input(self, tau_ab, belief) -> np.ndarray:
        """(5.49a,b) inverted: the plant input giving (tau_a, tau_b) = E (tau_r, tau_l)."""
        return self.wheel_input(np.linalg.solve(self.matrices()[2], np.asarray(tau_ab, dtype=float)), belief)

    def wheel_input(self, tau, belief) -> np.ndarray:
        """The plant input for wheel torques (tau_r, tau_l); the motor law uses the believed speeds
        (a pose-only belief, e.g. odometry, supplies them through its twist)."""
        state = np.concatenate([np.asarray(belief.state[:3], dtype=float), measured_velocity(belief)])
        return self.robot.torque_to_input(np.asarray(tau, dtype=float), state)

    def force_input(self, force: float, torque: float, belief) -> np.ndarray:
        """The plant input that applies push force F and yaw torque N (the inputs of (6.85))."""
        return self.input_for([force / self.m, torque / self.I], belief)


def sat(x, width: float):
    """(7.17) saturation sat(x / width) in [-1, 1]; ``width`` = 0 gives sgn(x)."""
    return np.sign(x) if width == 0.0 else np.clip(np.asarray(x, dtype=float) / width, -1.0, 1.0)
