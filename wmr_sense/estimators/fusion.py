"""Sensor fusion (book Sec 12.7.3, Example 12.2).

- Inverse-variance (ML) fusion of independent Gaussian readings: ``x = sum(x_k/s_k^2) / sum(1/s_k^2)``,
  ``1/s^2 = sum(1/s_k^2)``; and its sequential (static KF) form ``x = x_1 + s_1^2/(s_1^2+s_2^2)(x_2-x_1)``.
- Track-to-track fusion of local posteriors with a common prior (12.31a,b) and the general form
  with separate local priors (L13774-13780, the printed ``Sigma(k+1|1)`` read as ``Sigma(k+1|k)``).
"""
from __future__ import annotations

import numpy as np


def inverse_variance(values, variances) -> tuple[float, float]:
    """ML fusion of independent scalar readings (Example 12.2): (estimate, variance)."""
    x = np.asarray(values, dtype=float)
    v = np.asarray(variances, dtype=float)
    if np.any(v <= 0):
        raise ValueError("variances must be positive")
    info = np.sum(1.0 / v)
    return float(np.sum(x / v) / info), float(1.0 / info)


def sequential_fusion(x1: float, var1: float, x2: float, var2: float) -> tuple[float, float]:
    """The sequential form of Example 12.2 (L13850-13856): a static Kalman update."""
    gain = var1 / (var1 + var2)
    return x1 + gain * (x2 - x1), var1 - gain * var1


def track_fusion(posteriors, local_priors, prior) -> tuple[np.ndarray, np.ndarray]:
    """General track-to-track fusion (L13774-13780).

    ``posteriors`` and ``local_priors`` are lists of (x, P) of the local filters i; ``prior`` is
    the fusion node's own prior (x, P).  Information form::

        P^-1 = sum_i (P_i(k+1|k+1)^-1 - P_i(k+1|k)^-1) + P(k+1|k)^-1
        P^-1 x = sum_i (P_i^-1 x_i |post - P_i^-1 x_i |prior) + P(k+1|k)^-1 x(k+1|k)
    """
    x0, P0 = (np.asarray(a, dtype=float) for a in prior)
    Y = np.linalg.inv(P0)
    y = Y @ x0
    for (xp, Pp), (xq, Pq) in zip(posteriors, local_priors):
        Yp, Yq = np.linalg.inv(np.asarray(Pp, float)), np.linalg.inv(np.asarray(Pq, float))
        Y = Y + Yp - Yq
        y = y + Yp @ np.asarray(xp, float) - Yq @ np.asarray(xq, float)
    P = np.linalg.inv(Y)
    return P @ y, 0.5 * (P + P.T)


def common_prior_fusion(posteriors, prior) -> tuple[np.ndarray, np.ndarray]:
    """(12.31a,b) for N local filters that share the prior (x(k+1|k), Sigma(k+1|k)) of the node:
    the redundant prior is counted once (subtracted N-1 times; the book's N = 2 case subtracts it once)."""
    return track_fusion(posteriors, [prior] * len(posteriors), prior)
