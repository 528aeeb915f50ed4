"""The odometry motion model the localization filters predict with (book Sec 12.5).

The control input is the body-frame pose increment ``u = (dx, dy, dphi)`` over one step, applied
at the midpoint heading by :func:`wmr_sense.kinematics.odometry_step` (the update the odometry
sensor integrates too); this module adds its process noise and the filter-facing motion models.
"""
from __future__ import annotations

from typing import Optional

import numpy as np

from ..config import NonNegFloat, PositiveFloat, StrictModel
from ..kinematics import odometry_jacobians, odometry_step


class OdometryNoise(StrictModel):
    """Process noise of one increment, growing with the motion (variances add along the path).

    var(dx)   = slip_sigma_m_per_sqrt_m^2 |d|
    var(dy)   = lateral_sigma_m_per_sqrt_m^2 |d|          (holonomic drives / side slip)
    var(dphi) = turn_sigma_rad_per_sqrt_rad^2 |dphi| + drift_sigma_rad_per_sqrt_m^2 |d|
    plus time floors pose_sigma_m_per_sqrt_s^2 dt on x, y and heading_sigma_rad_per_sqrt_s^2 dt
    on phi (in world coordinates), where ``d = hypot(dx, dy)``.  With a gyro driving the heading,
    var(dphi) is the gyro's instead: its rate variance times dt^2 per sample, plus
    gyro_sigma_rad_per_sqrt_s^2 dt for its unmodelled bias, plus gyro_scale_sigma_rad_per_sqrt_rad^2
    |dphi| for its scale-factor error (a scale error s turns a turn of Phi into a heading error
    s Phi: modelled, as the turn term of the odometry, as a random walk in the angle turned).

    Slip detection (``slip_detection_sigma`` k, with a gyro): a wheel that spins or skids by s
    turns the odometry's heading increment by s / (2a) (a the half track) while the gyro does not
    see it.  When the disagreement d = dphi_odometry - dphi_gyro exceeds k standard deviations of
    its no-slip spread (turn and drift terms plus the gyro's variance), the increment is taken as
    slipped: var(dx) grows by (a d)^2, the distance error of a one-wheel slip s = 2 a d.
    """

    slip_sigma_m_per_sqrt_m: NonNegFloat = 0.02
    slip_detection_sigma: Optional[PositiveFloat] = None      # k; None: no slip detection
    slip_lever_m: Optional[PositiveFloat] = None              # a; default: the robot's half track
    lateral_sigma_m_per_sqrt_m: NonNegFloat = 0.005
    turn_sigma_rad_per_sqrt_rad: NonNegFloat = 0.03
    drift_sigma_rad_per_sqrt_m: NonNegFloat = 0.01
    pose_sigma_m_per_sqrt_s: NonNegFloat = 0.002
    heading_sigma_rad_per_sqrt_s: NonNegFloat = 0.001
    gyro_sigma_rad_per_sqrt_s: NonNegFloat = 0.002
    gyro_scale_sigma_rad_per_sqrt_rad: NonNegFloat = 0.0

    def increment_cov(self, u, gyro_var: float | None = None) -> np.ndarray:
        """Covariance of the increment ``u`` (3x3, diagonal)."""
        d = float(np.hypot(u[0], u[1]))
        var_phi = (self.turn_sigma_rad_per_sqrt_rad ** 2 * abs(float(u[2]))
                   + self.drift_sigma_rad_per_sqrt_m ** 2 * d) if gyro_var is None else gyro_var
        return np.diag([self.slip_sigma_m_per_sqrt_m ** 2 * d, self.lateral_sigma_m_per_sqrt_m ** 2 * d, var_phi])

    def slip_variance(self, odometry_dphi: float, inc, gyro_var: float, lever_m: float) -> float:
        """The extra var(dx) of a detected slip (0 when the odometry and the gyro agree)."""
        d = float(odometry_dphi) - float(inc[2])
        spread = (self.turn_sigma_rad_per_sqrt_rad ** 2 * abs(float(odometry_dphi))
                  + self.drift_sigma_rad_per_sqrt_m ** 2 * float(np.hypot(inc[0], inc[1])) + gyro_var)
        return (lever_m * d) ** 2 if d * d > self.slip_detection_sigma ** 2 * spread else 0.0

    def gyro_increment_var(self, rate_var_dt2: float, dphi: float, dt: float) -> float:
        """var(dphi) of a gyro-driven heading increment ``dphi`` over ``dt`` (see the class)."""
        var = rate_var_dt2 + self.gyro_sigma_rad_per_sqrt_s ** 2 * dt
        if self.gyro_scale_sigma_rad_per_sqrt_rad > 0.0:
            var += self.gyro_scale_sigma_rad_per_sqrt_rad ** 2 * abs(float(dphi))
        return var

    def time_cov(self, dt: float) -> np.ndarray:
        """Additive pose covariance over ``dt`` seconds."""
        return np.diag([self.pose_sigma_m_per_sqrt_s ** 2, self.pose_sigma_m_per_sqrt_s ** 2,
                        self.heading_sigma_rad_per_sqrt_s ** 2]) * max(float(dt), 0.0)


class OdometryMotion:
    """f(x, u), F, G of the odometry model, in the interface the filter cores take."""

    angular = (False, False, True)

    def f(self, x, u):
        return odometry_step(x, u)

    def jacobians(self, x, u):
        return odometry_jacobians(x, u)


class LinearMotion:
    """x' = A x + B u (12.2a): the linear-Gaussian case the EKF and UKF must reproduce exactly."""

    def __init__(self, A, B):
        self.A = np.atleast_2d(np.asarray(A, dtype=float))
        self.B = np.atleast_2d(np.asarray(B, dtype=float))
        self.angular = (False,) * self.A.shape[0]

    def f(self, x, u):
        return self.A @ np.asarray(x, dtype=float) + self.B @ np.asarray(u, dtype=float)

    def jacobians(self, x, u):
        return self.A, self.B
