"""EKF-SLAM (book Sec 12.8.2, eqs 12.32-12.40; Example 12.4; the anchor of 12.66; observability 12.47).

State (12.33) ``[x, y, phi, x_f1, y_f1, ...]``; stationary landmarks, so the augmented model is
``A = diag(F_r, I)``, ``B = [G_r; 0]`` (12.36-12.38) and the covariance sequence (12.39).

Example 12.4 functions are given in the book's form - motion with the sensor offset ``l`` (12.61-
12.62) and the range-bearing measurement with its **+pi/2** bearing offset (12.64) - with the
errata of estimation.md Sec 2.10 corrected: ``A_r(1,3) = -(v sin phi + l omega cos phi) dt`` (the book
prints ``- l omega cos phi`` inside) and the landmark block of H without the spurious columns.
``book_jacobian=True`` gives the printed ``A_r`` for comparison.

The ``ekf_slam`` estimator predicts like the EKF localizer (odometry increments, the same noise
model), observes ``laser_landmarks`` rows (range, bearing, id) with known correspondence,
initializes a landmark at its first sighting from range-bearing (inverse observation with its
Jacobians), and treats the ids listed in ``anchors`` as known map points (the global reference of
12.66), which makes the absolute map observable.
"""
from __future__ import annotations

import math
from typing import Literal, Optional

import numpy as np
from pydantic import Field

from ..geometry import wrap_angle
from ..sensors.base import PlanarMount
from .base import UpdateReport, register_estimator
from .ekf import EKFCore
from .kalman import symmetrize
from .localization import PoseFilter, PoseFilterSpec, scaled

HALF_PI = 0.5 * math.pi


# --------------------------------------------------------------------------- Example 12.4
def ex124_motion(x, u, dt: float, l: float) -> np.ndarray:
    """(12.61)-(12.62) without noise: u = (v, omega), l the axle-to-sensor distance."""
    v, w = float(u[0]), float(u[1])
    c, s = math.cos(x[2]), math.sin(x[2])
    return np.array([x[0] + (v * c - l * w * s) * dt, x[1] + (v * s + l * w * c) * dt, x[2] + w * dt])


def ex124_jacobians(x, u, dt: float, l: float, book_jacobian: bool = False):
    """(12.63): A_r = df/dx and G_r = df/dw (w = (w_v, w_omega)); corrected A_r(1,3) by default."""
    v, w = float(u[0]), float(u[1])
    c, s = math.cos(x[2]), math.sin(x[2])
    a13 = -(v * s - l * w * c) * dt if book_jacobian else -(v * s + l * w * c) * dt
    A = np.array([[1.0, 0.0, a13], [0.0, 1.0, (v * c - l * w * s) * dt], [0.0, 0.0, 1.0]])
    G = np.array([[c * dt, -l * s * dt], [s * dt, l * c * dt], [0.0, dt]])
    return A, G


def range_bearing(pose, landmark, offset: float = HALF_PI) -> np.ndarray:
    """(12.64): range and bearing ``atan2(dy, dx) - phi + offset`` of a landmark."""
    dx, dy = landmark[0] - pose[0], landmark[1] - pose[1]
    return np.array([math.hypot(dx, dy), float(wrap_angle(math.atan2(dy, dx) - pose[2] + offset))])


def range_bearing_jacobians(pose, landmark):
    """(12.65a,b) corrected: (H_r 2x3, H_f 2x2) with dx = x_f - x, dy = y_f - y, d = |(dx, dy)|."""
    dx, dy = landmark[0] - pose[0], landmark[1] - pose[1]
    q = dx * dx + dy * dy
    d = math.sqrt(q)
    Hr = np.array([[-dx / d, -dy / d, 0.0], [dy / q, -dx / q, -1.0]])
    Hf = np.array([[dx / d, dy / d], [-dy / q, dx / q]])
    return Hr, Hf


def anchor_jacobian(pose, anchor=(0.0, 0.0)) -> np.ndarray:
    """(12.66) H_0 of the global reference: for the origin ``[[x/q, y/q, 0], [-y/q^2, x/q^2, -1]]``."""
    return range_bearing_jacobians(pose, anchor)[0]


def inverse_range_bearing(pose, z, offset: float = HALF_PI):
    """Landmark position from an observation and its Jacobians (G_x 2x3, G_z 2x2): the
    initialisation of a new landmark ``x_f = x + r cos(phi + beta - offset)``, likewise y."""
    r, b = float(z[0]), float(z[1])
    a = pose[2] + b - offset
    c, s = math.cos(a), math.sin(a)
    lm = np.array([pose[0] + r * c, pose[1] + r * s])
    Gx = np.array([[1.0, 0.0, -r * s], [0.0, 1.0, r * c]])
    Gz = np.array([[c, -r * s], [s, r * c]])
    return lm, Gx, Gz


def example_12_3_gain(sigma_w: float, sigma_v: float) -> np.ndarray:
    """The book's closed-form gain (12.51)-(12.52) of the anchored 1-D SLAM of Example 12.3, as
    printed.  estimation.md Sec 3.2: it is *not* what the KF (12.6)-(12.8) converges to on that
    model; it is kept as an evaluator of the book's formula (its A' = I - K C is stable)."""
    w2, v2 = sigma_w ** 2, sigma_v ** 2
    mu = v2 ** 3 + 2 * w2 * v2 ** 2 + 6 * v2 ** 2 + 7 * w2 * v2 + 4 * v2 + 4 * w2
    k11 = -(v2 ** 2 + w2 * v2 ** 2 + 4 * sigma_w * v2 + 2 * v2 + 3 * w2) / mu
    k12 = -(v2 ** 2 + w2 + 3 * w2 * v2 + w2 * v2 ** 2) / mu
    k21 = -(v2 + w2 * v2 + 2 * w2) / mu
    k22 = (v2 ** 2 + 2 * v2 + w2 * v2 + 2 * w2) / mu
    return np.array([[k11, k12], [k21, k22]])


def observability_matrix(A, C) -> np.ndarray:
    """(12.47) P = [C; CA; ...; CA^(n-1)], n = dim A."""
    A, C = np.atleast_2d(A), np.atleast_2d(C)
    blocks, M = [], np.eye(A.shape[0])
    for _ in range(A.shape[0]):
        blocks.append(C @ M)
        M = A @ M
    return np.vstack(blocks)


def is_observable(A, C, tol: float = 1e-9) -> bool:
    return int(np.linalg.matrix_rank(observability_matrix(A, C), tol)) == np.atleast_2d(A).shape[0]


def steady_state_covariance(A, C, Q, R, tol: float = 1e-12, max_iter: int = 100000) -> np.ndarray:
    """(12.40) Sigma = A [Sigma - Sigma C^T (C Sigma C^T + R)^-1 C Sigma] A^T + Q by iteration
    (the prior covariance of the steady-state filter); raises if it does not settle."""
    A, C, Q, R = (np.atleast_2d(np.asarray(m, dtype=float)) for m in (A, C, Q, R))
    S = Q.copy()
    for _ in range(max_iter):
        post = S - S @ C.T @ np.linalg.solve(C @ S @ C.T + R, C @ S)
        new = symmetrize(A @ post @ A.T + Q)
        if np.max(np.abs(new - S)) < tol * max(1.0, np.max(np.abs(S))):
            return new
        S = new
    from ..errors import NumericalError
    raise NumericalError("the Riccati iteration (12.40) did not converge: (A, C) not observable?")


# --------------------------------------------------------------------------- the filter
class SLAMCore(EKFCore):
    """EKF on the augmented state; only the robot block moves (12.36-12.39)."""

    def predict(self, motion, u, Q_u, Q_x) -> None:
        x, P = self.x, self.P
        F, G = motion.jacobians(x[:3], u)
        x = x.copy()
        x[:3] = motion.f(x[:3], u)
        x[2] = wrap_angle(x[2])
        P = P.copy()
        P[:3, :3] = F @ P[:3, :3] @ F.T + G @ Q_u @ G.T + Q_x
        P[:3, 3:] = F @ P[:3, 3:]
        P[3:, :3] = P[:3, 3:].T
        self.x, self.P = x, symmetrize(P)

    def augment(self, lm, Gx, Gz, R) -> int:
        """Append a landmark initialized from one observation; returns its state index."""
        n = self.x.size
        P = self.P
        Pfx = Gx @ P[:3, :]                                            # cross terms with everything
        Pff = Gx @ P[:3, :3] @ Gx.T + Gz @ R @ Gz.T
        big = np.zeros((n + 2, n + 2))
        big[:n, :n] = P
        big[n:, :n] = Pfx
        big[:n, n:] = Pfx.T
        big[n:, n:] = Pff
        self.set(np.concatenate([self.x, lm]), symmetrize(big))
        self.angular = np.concatenate([self.angular, [False, False]])
        return n


class SLAMSpec(PoseFilterSpec):
    type: Literal["ekf_slam"]
    landmark_sensor: str                                  # a mounted laser_landmarks sensor
    anchors: list[int] = Field(default_factory=list)      # landmark ids known on the map (12.66)


@register_estimator
class EKFSLAMEstimator(PoseFilter):
    """EKF-SLAM with known correspondence; the belief is the robot block, the map in ``extra``."""

    type_name = "ekf_slam"
    spec_model = SLAMSpec

    def __init__(self, spec, robot, sensors, world, initial, file="<inline>", field="estimator"):
        if spec.landmark_sensor not in [e if isinstance(e, str) else e.sensor for e in spec.updates]:
            spec = spec.model_copy(update={"updates": list(spec.updates) + [spec.landmark_sensor]})
        super().__init__(spec, robot, sensors, world, initial, file, field)
        self.slots: dict[int, int] = {}

    def reset(self, rng: np.random.Generator) -> None:
        """Start of a run: the prior, and no landmark in the map yet."""
        super().reset(rng)
        self.slots = {}

    def make_core(self, x0, P0):
        return SLAMCore(x0, P0, (False, False, True))

    def parts_update(self, m, obs, entry) -> Optional[UpdateReport]:
        """The landmark sensor's rows: anchors against their map point, known landmarks against
        their state slot (the shared range-bearing model, :meth:`in_state`), new ones augmented."""
        if m.sensor != self.spec.landmark_sensor:
            return super().parts_update(m, obs, entry)
        known, new = [], []
        for lid, (z, model) in zip(obs.keys, obs.parts):
            if lid in self.spec.anchors and self.world is not None:
                known.append((z, scaled(model.in_state(None), entry)))
            elif lid in self.slots:
                known.append((z, scaled(model.in_state(self.slots[lid]), entry)))
            else:
                new.append((lid, z, model))
        report = self.apply_rows(m.sensor, known, m.time_s) if known else None
        for lid, z, model in new:
            self._initialize(lid, z, model.mount, scaled(model, entry).R())
        return report

    def _initialize(self, lid: int, z, mount: PlanarMount, R) -> None:
        """A new landmark from range-bearing: sensor origin = pose (+) lever, bearing + mount yaw."""
        x = self.core.x
        origin = np.array([*mount.origin(x), x[2]])
        lm, Gx, Gz = inverse_range_bearing(origin, z, offset=-mount.yaw)
        Gx = Gx.copy()
        Gx[:, 2] += mount.dlever_dphi(x[2])
        self.slots[lid] = self.core.augment(lm, Gx, Gz, R)

    def landmarks(self) -> dict[int, tuple[np.ndarray, np.ndarray]]:
        """Estimated landmark positions and their 2x2 covariances by landmark id."""
        x, P = self.core.x, self.core.P
        return {lid: (x[i:i + 2].copy(), P[i:i + 2, i:i + 2].copy()) for lid, i in self.slots.items()}

    def belief(self, t):
        b = super().belief(t)
        b.extra["landmarks"] = {lid: xy.tolist() for lid, (xy, _) in self.landmarks().items()}
        return b
