"""Pose kinematics shared by the sensors and the estimators (book Sec 12.5).

A body-frame pose increment ``u = (dx, dy, dphi)`` over one step - from wheel-encoder odometry
(12.18a,b: ``dx = (dl_1 + dl_2)/2``, ``dphi = (dl_2 - dl_1)/2a``, ``dy = 0`` for a differential
drive), from the commanded twist times dt, or with ``dphi`` from a gyro - is applied at the
midpoint heading of the general dead-reckoning update (L13456-13460)::

    x' = x + R(phi + dphi/2) [dx, dy]^T,   phi' = phi + dphi

The odometry sensor integrates its pose with it and the localization filters predict with it, so
there is one copy of that update; ``F = df/dx`` and ``G = df/du`` are its exact Jacobians (tested
against finite differences).
"""
from __future__ import annotations

import numpy as np

from .geometry import wrap_angle


def odometry_step(x, u) -> np.ndarray:
    """Pose after the body increment ``u = (dx, dy, dphi)`` at the midpoint heading."""
    x = np.asarray(x, dtype=float)
    dx, dy, dphi = (float(c) for c in u)
    m = x[2] + 0.5 * dphi
    c, s = np.cos(m), np.sin(m)
    out = x.copy()
    out[0] += c * dx - s * dy
    out[1] += s * dx + c * dy
    out[2] = float(wrap_angle(x[2] + dphi))
    return out


def odometry_jacobians(x, u) -> tuple[np.ndarray, np.ndarray]:
    """(F, G): Jacobians of :func:`odometry_step` with respect to the pose and the increment."""
    dx, dy, dphi = (float(c) for c in u)
    m = float(x[2]) + 0.5 * dphi
    c, s = np.cos(m), np.sin(m)
    wx = -s * dx - c * dy          # d(x')/d(phi)
    wy = c * dx - s * dy           # d(y')/d(phi)
    F = np.array([[1.0, 0.0, wx], [0.0, 1.0, wy], [0.0, 0.0, 1.0]])
    G = np.array([[c, -s, 0.5 * wx], [s, c, 0.5 * wy], [0.0, 0.0, 1.0]])
    return F, G


def odometry_step_many(X, U) -> np.ndarray:
    """:func:`odometry_step` for (M, 3) poses and (M, 3) increments at once (particle filters)."""
    X = np.asarray(X, dtype=float)
    U = np.asarray(U, dtype=float)
    m = X[:, 2] + 0.5 * U[:, 2]
    c, s = np.cos(m), np.sin(m)
    out = X.copy()
    out[:, 0] += c * U[:, 0] - s * U[:, 1]
    out[:, 1] += s * U[:, 0] + c * U[:, 1]
    out[:, 2] = wrap_angle(X[:, 2] + U[:, 2])
    return out
