"""The odometry motion model the localization filters predict with (book Sec 12.5).

The control input is the body-frame pose increment ``u = (dx, dy, dphi)`` over one step, applied
at the midpoint heading by :func:`wmr_sense.kinematics.odometry_step` (the update the odometry
sensor integrates too); this module adds its process noise and the filter-facing motion models.
"""
from __future__ import annotations

from dataclasses import dataclass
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
    on phi (in world coordinates), where ``d = hypot(dx, dy)``.

    Wheel slip (``wheel_slip_sigma_m_per_sqrt_m`` s, differential drives of half track a): each
    wheel's distance errs on its own by N(0, s^2 |ds_i|), ds_R,L = dx +- a dphi the distances the
    wheels rolled (the encoders' slip model), which adds to the increment's covariance through the
    differential drive's odometry (12.18a,b), dx = (ds_R + ds_L)/2, dphi = (ds_R - ds_L)/(2a):

        var(dx) += s^2 (|ds_R| + |ds_L|) / 4,   var(dphi) += s^2 (|ds_R| + |ds_L|) / (4 a^2),
        cov(dx, dphi) += s^2 (|ds_R| - |ds_L|) / (4 a).

    On a straight line this is slip s / sqrt(2) along the track and drift s / (sqrt(2) a) in the
    heading; on a turn |ds_R| + |ds_L| = 2 max(|dx|, a |dphi|), not |dx| + a |dphi|, and the wheel
    on the outside of the turn, rolling farther, makes the distance and heading errors correlate.

    With a gyro driving the heading, var(dphi) is the gyro's instead (and the wheel slip adds to
    var(dx) only): its rate variance times dt^2 per sample, plus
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
    wheel_slip_sigma_m_per_sqrt_m: NonNegFloat = 0.0
    turn_sigma_rad_per_sqrt_rad: NonNegFloat = 0.03
    drift_sigma_rad_per_sqrt_m: NonNegFloat = 0.01
    pose_sigma_m_per_sqrt_s: NonNegFloat = 0.002
    heading_sigma_rad_per_sqrt_s: NonNegFloat = 0.001
    gyro_sigma_rad_per_sqrt_s: NonNegFloat = 0.002
    gyro_scale_sigma_rad_per_sqrt_rad: NonNegFloat = 0.0

    def increment_cov(self, u, gyro_var: float | None = None, half_track: float | None = None) -> np.ndarray:
        """Covariance of the increment ``u`` (3x3; diagonal without wheel slip).  ``half_track``
        a is needed for the wheel slip; with ``gyro_var`` the heading is the gyro's alone."""
        d = float(np.hypot(u[0], u[1]))
        var_phi = (self.turn_sigma_rad_per_sqrt_rad ** 2 * abs(float(u[2]))
                   + self.drift_sigma_rad_per_sqrt_m ** 2 * d) if gyro_var is None else gyro_var
        Q = np.diag([self.slip_sigma_m_per_sqrt_m ** 2 * d, self.lateral_sigma_m_per_sqrt_m ** 2 * d, var_phi])
        if self.wheel_slip_sigma_m_per_sqrt_m > 0.0:
            var_x, var_phi, cov = (float(v[0]) for v in self.wheel_slip_cov(np.atleast_2d(u), half_track))
            Q[0, 0] += var_x
            if gyro_var is None:
                Q[2, 2] += var_phi
                Q[0, 2] = Q[2, 0] = cov
        return Q

    def wheel_slip_cov(self, U, half_track: float | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(var(dx), var(dphi), cov(dx, dphi)) of the wheel slip for (n, 3) increments ``U``."""
        if half_track is None:
            raise ValueError("wheel_slip_sigma_m_per_sqrt_m needs the half track of a differential drive")
        U = np.asarray(U, dtype=float)
        a, v = float(half_track), self.wheel_slip_sigma_m_per_sqrt_m ** 2
        right, left = np.abs(U[:, 0] + a * U[:, 2]), np.abs(U[:, 0] - a * U[:, 2])
        return v * (right + left) / 4.0, v * (right + left) / (4.0 * a * a), v * (right - left) / (4.0 * a)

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


@dataclass(frozen=True)
class GyroErrorPrior:
    """What a filter assumes of a gyro's errors, read off its spec (IEEE Std 952 terms).

    The reading is ``m = (1 + s) w + b + n``.  The bias b starts at the spec's fixed bias with
    variance turn-on^2 plus the stationary variance of its drifting pieces (each Gauss-Markov
    component sigma^2, the bias instability's summed components); it drifts as a random walk of
    intensity ``bias_walk_var_per_s`` = K^2 (rate random walk) + sum 2 sigma_k^2 / tau_k over the
    Gauss-Markov components (the short-time increment variance of each, exact for steps much
    shorter than tau_k and an upper bound beyond).  The scale-factor error s starts at the spec's
    fixed scale factor with variance scale_factor_sigma^2 and is constant."""

    bias: float
    bias_var: float
    bias_walk_var_per_s: float
    scale: float
    scale_var: float

    @classmethod
    def of(cls, spec) -> "GyroErrorPrior":
        from ..sensors.noise import flicker_components

        var, walk = 0.0, spec.rrw_rad_s_per_sqrt_s ** 2
        if spec.gauss_markov_sigma_rad_s > 0:
            var += spec.gauss_markov_sigma_rad_s ** 2
            walk += 2.0 * spec.gauss_markov_sigma_rad_s ** 2 / spec.gauss_markov_tau_s
        if spec.bias_instability_rad_s > 0:
            sigmas, taus = flicker_components(spec.bias_instability_rad_s, *spec.bias_instability_tau_s)
            var += float(np.sum(sigmas ** 2))
            walk += float(np.sum(2.0 * sigmas ** 2 / taus))
        return cls(float(spec.bias_rad_s), spec.turn_on_bias_sigma_rad_s ** 2 + var, walk,
                   float(spec.scale_factor), spec.scale_factor_sigma ** 2)


class GyroErrorMotion:
    """The odometry model with the gyro's errors as states after the pose (``bias`` b in rad/s,
    ``scale_factor`` s), x = [x, y, phi, b?, s?] - the book's EKF prediction (12.34a)/(12.39)
    (Sec 12.8.2) on the augmented state.

    The input is ``u = (dx, dy, D, T)``: the odometry's body translation and the gyro's measured
    rate integrated over T seconds, D = sum m dt.  With m = (1 + s) w + b + n the heading
    increment is dphi = (D - b T) / (1 + s); the pose moves by
    :func:`~wmr_sense.kinematics.odometry_step` with (dx, dy, dphi) and the error states keep
    their mean (a random walk and a constant: their process noise is the filter's Q_x).
    ``jacobians`` gives F = df/dx (n x n) and G = df/d(dx, dy, D) (n x 3)."""

    def __init__(self, bias: bool, scale: bool):
        self.n = 3 + int(bias) + int(scale)
        self.bias_index = 3 if bias else None
        self.scale_index = (4 if bias else 3) if scale else None
        self.angular = (False, False, True) + (False,) * (self.n - 3)

    def errors(self, x) -> tuple[float, float]:
        """(b, s) of the state (0 for an error not estimated)."""
        b = float(x[self.bias_index]) if self.bias_index is not None else 0.0
        s = float(x[self.scale_index]) if self.scale_index is not None else 0.0
        return b, s

    def heading_increment(self, x, D: float, T: float) -> float:
        """dphi = (D - b T) / (1 + s) at the state's gyro errors."""
        b, s = self.errors(x)
        return (float(D) - b * float(T)) / (1.0 + s)

    def f(self, x, u):
        x = np.asarray(x, dtype=float)
        out = x.copy()
        out[:3] = odometry_step(x[:3], (u[0], u[1], self.heading_increment(x, u[2], u[3])))
        return out

    def jacobians(self, x, u):
        x = np.asarray(x, dtype=float)
        b, s = self.errors(x)
        dphi = self.heading_increment(x, u[2], u[3])
        Fp, Gp = odometry_jacobians(x[:3], (u[0], u[1], dphi))
        F = np.eye(self.n)
        F[:3, :3] = Fp
        if self.bias_index is not None:
            F[:3, self.bias_index] = Gp[:, 2] * (-float(u[3]) / (1.0 + s))     # d dphi / db = -T / (1 + s)
        if self.scale_index is not None:
            F[:3, self.scale_index] = Gp[:, 2] * (-dphi / (1.0 + s))           # d dphi / ds = -dphi / (1 + s)
        G = np.zeros((self.n, 3))
        G[:3, :3] = Gp
        G[:3, 2] /= 1.0 + s                                                     # d dphi / dD = 1 / (1 + s)
        return F, G


class PaddedMotion:
    """Another motion model on the pose, the states after it left as they are (F = I there):
    the increments the gyro did not drive, for a filter whose state carries gyro errors."""

    def __init__(self, motion, n: int):
        self.motion = motion
        self.n = int(n)
        self.angular = tuple(motion.angular) + (False,) * (self.n - len(motion.angular))

    def f(self, x, u):
        x = np.asarray(x, dtype=float)
        out = x.copy()
        out[:3] = self.motion.f(x[:3], u)
        return out

    def jacobians(self, x, u):
        Fp, Gp = self.motion.jacobians(np.asarray(x, dtype=float)[:3], u)
        F = np.eye(self.n)
        F[:3, :3] = Fp
        G = np.zeros((self.n, Gp.shape[1]))
        G[:3] = Gp
        return F, G
