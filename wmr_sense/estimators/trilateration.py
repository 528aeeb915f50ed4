"""Trilateration and triangulation (book Sec 12.6.2-12.6.3), as solvers and filter initialisers.

Ranges ``R_i`` to beacons at ``(x_i, y_i)``:

- linear least squares: subtracting circle 1 from circle j (j = 2..N) gives
  ``2(x_1 - x_j) x + 2(y_1 - y_j) y = R_j^2 - R_1^2 + (x_1^2 + y_1^2) - (x_j^2 + y_j^2)``
  (L13561-13581, with the pairs (j, 1) as estimation.md Sec 4.2 recommends);
- Gauss-Newton on ``F_i = (x_i - x)^2 + (y_i - y)^2 - R_i^2`` with ``A = 2[x - x_i, y - y_i]``,
  ``x_{q+1} = x_q - A^+ F`` (L13583-13605);
- the cluster procedure on the pairwise circle intersections (L13607-13615).

Bearings ``theta_i`` of beacons relative to the robot axis: Gauss-Newton on
``wrap(atan2(y_i - y, x_i - x) - phi - theta_i)`` with rows ``[dy/rho^2, -dx/rho^2, -1]`` (L13633-13637).
"""
from __future__ import annotations

import itertools

import numpy as np

from ..errors import NumericalError
from ..geometry import wrap_angle


def _beacons(b) -> np.ndarray:
    b = np.atleast_2d(np.asarray(b, dtype=float))[:, :2]
    return b


def trilaterate_linear(beacons, ranges) -> np.ndarray:
    """Linear least-squares position from N >= 3 ranges."""
    b = _beacons(beacons)
    r = np.asarray(ranges, dtype=float)
    if len(b) < 3:
        raise NumericalError("trilateration needs at least 3 beacons")
    A = 2.0 * (b[0] - b[1:])
    rhs = r[1:] ** 2 - r[0] ** 2 + np.sum(b[0] ** 2) - np.sum(b[1:] ** 2, axis=1)
    if np.linalg.matrix_rank(A) < 2:
        raise NumericalError("trilateration: the beacons are collinear")
    return np.linalg.lstsq(A, rhs, rcond=None)[0]


def trilaterate_gauss_newton(beacons, ranges, x0, tol: float = 1e-10, max_iter: int = 50):
    """Iterative LS of L13583-13605 from ``x0``; returns (position, iterations)."""
    b = _beacons(beacons)
    r = np.asarray(ranges, dtype=float)
    x = np.asarray(x0, dtype=float)[:2].copy()
    for q in range(1, max_iter + 1):
        d = x - b
        F = np.sum(d * d, axis=1) - r ** 2
        A = 2.0 * d
        step = np.linalg.lstsq(A, F, rcond=None)[0]
        x = x - step
        if not np.all(np.isfinite(x)):
            raise NumericalError("trilateration Gauss-Newton diverged")
        if np.linalg.norm(step) < tol:
            return x, q
    return x, max_iter


def circle_intersections(c1, r1: float, c2, r2: float) -> np.ndarray:
    """The 0, 1 or 2 intersection points of two circles (rows of a (k, 2) array)."""
    c1, c2 = np.asarray(c1, dtype=float)[:2], np.asarray(c2, dtype=float)[:2]
    dc = float(np.linalg.norm(c2 - c1))
    if dc == 0.0 or dc > r1 + r2 or dc < abs(r1 - r2):
        return np.zeros((0, 2))
    a = (r1 * r1 - r2 * r2 + dc * dc) / (2.0 * dc)
    h = np.sqrt(max(r1 * r1 - a * a, 0.0))
    e = (c2 - c1) / dc
    p = c1 + a * e
    perp = np.array([-e[1], e[0]])
    if h == 0.0:
        return p[None]
    return np.stack([p + h * perp, p - h * perp])


def trilaterate_cluster(beacons, ranges) -> np.ndarray:
    """The cluster procedure: start from the two closest intersection points, add the point
    nearest the centroid until N points (N = number of beacons) are in; return the centroid."""
    b = _beacons(beacons)
    r = np.asarray(ranges, dtype=float)
    pts = [p for i, j in itertools.combinations(range(len(b)), 2) for p in circle_intersections(b[i], r[i], b[j], r[j])]
    if len(pts) < 2:
        raise NumericalError("cluster trilateration: fewer than two circle intersections")
    pts = np.asarray(pts)
    d = np.linalg.norm(pts[:, None] - pts[None], axis=2)
    np.fill_diagonal(d, np.inf)
    i, j = np.unravel_index(np.argmin(d), d.shape)
    members = [int(i), int(j)]
    while len(members) < min(len(b), len(pts)):
        c = pts[members].mean(axis=0)
        rest = [k for k in range(len(pts)) if k not in members]
        members.append(min(rest, key=lambda k: np.linalg.norm(pts[k] - c)))
    return pts[members].mean(axis=0)


def bearing_residuals(pose, beacons, bearings) -> np.ndarray:
    b = _beacons(beacons)
    return wrap_angle(np.arctan2(b[:, 1] - pose[1], b[:, 0] - pose[0]) - pose[2] - np.asarray(bearings, dtype=float))


def bearing_jacobian(pose, beacons) -> np.ndarray:
    """d(atan2(y_i - y, x_i - x) - phi)/d(x, y, phi)."""
    b = _beacons(beacons)
    dx, dy = b[:, 0] - pose[0], b[:, 1] - pose[1]
    rho2 = dx * dx + dy * dy
    return np.stack([dy / rho2, -dx / rho2, -np.ones_like(dx)], axis=1)


def triangulate_gauss_newton(beacons, bearings, x0, tol: float = 1e-12, max_iter: int = 100):
    """Pose (x, y, phi) from N >= 3 bearings by Gauss-Newton from ``x0``; returns (pose, iterations).

    Each step is halved until the squared residual falls (a backtracking line search): the
    undamped Newton-Raphson of the book diverges from guesses outside a bound (L13639)."""
    if len(_beacons(beacons)) < 3:
        raise NumericalError("triangulation needs at least 3 beacons")
    p = np.asarray(x0, dtype=float)[:3].copy()
    cost = float(np.sum(bearing_residuals(p, beacons, bearings) ** 2))
    for q in range(1, max_iter + 1):
        J = bearing_jacobian(p, beacons)
        res = bearing_residuals(p, beacons, bearings)
        step = np.linalg.lstsq(J, -res, rcond=None)[0]
        for _ in range(30):
            trial = p + step
            trial[2] = float(wrap_angle(trial[2]))
            new = float(np.sum(bearing_residuals(trial, beacons, bearings) ** 2))
            if np.isfinite(new) and new <= cost:
                break
            step = 0.5 * step
        else:
            return p, q
        p, cost = trial, new
        if np.linalg.norm(step) < tol:
            return p, q
    return p, max_iter


def range_fix_covariance(beacons, position, sigma_m: float) -> np.ndarray:
    """Covariance (J^T J)^-1 sigma^2 of a range fix, J the unit vectors to the beacons."""
    d = np.asarray(position, dtype=float)[:2] - _beacons(beacons)
    J = d / np.linalg.norm(d, axis=1)[:, None]
    return sigma_m ** 2 * np.linalg.inv(J.T @ J)


def bearing_fix_covariance(beacons, pose, sigma_rad: float) -> np.ndarray:
    """Covariance (J^T J)^-1 sigma^2 of a bearing fix."""
    J = bearing_jacobian(pose, beacons)
    return sigma_rad ** 2 * np.linalg.inv(J.T @ J)


def initial_pose_from_ranges(beacons, ranges, sigma_m: float, heading: float = 0.0,
                             heading_sigma_rad: float = np.pi):
    """A filter initialiser: (pose, covariance) from ranges - linear LS refined by Gauss-Newton;
    the heading is unknown to ranges, so it gets ``heading_sigma_rad``."""
    xy = trilaterate_gauss_newton(beacons, ranges, trilaterate_linear(beacons, ranges))[0]
    P = np.zeros((3, 3))
    P[:2, :2] = range_fix_covariance(beacons, xy, sigma_m)
    P[2, 2] = heading_sigma_rad ** 2
    return np.array([xy[0], xy[1], heading]), P


def initial_pose_from_bearings(beacons, bearings, sigma_rad: float, x0):
    """A filter initialiser: (pose, covariance) from bearings by Gauss-Newton, started from ``x0``
    and from the beacons' centroid (the best fit of the two is kept)."""
    b = _beacons(beacons)
    starts = [np.asarray(x0, dtype=float)[:3], np.array([*b.mean(axis=0), float(np.asarray(x0)[2])])]
    fits = [triangulate_gauss_newton(beacons, bearings, s)[0] for s in starts]
    pose = min(fits, key=lambda p: float(np.sum(bearing_residuals(p, beacons, bearings) ** 2)))
    return pose, bearing_fix_covariance(beacons, pose, sigma_rad)
