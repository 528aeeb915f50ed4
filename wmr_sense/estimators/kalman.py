"""Linear Kalman filter, n-step predictor and least squares (book Sec 12.2, Example 12.1, Sec 3).

Model (12.2a,b): ``x(k+1) = A x(k) + B' u(k) + B w(k)``, ``z(k) = C x(k) + v(k)`` with
``w ~ N(0, Q)``, ``v ~ N(0, R)`` (12.3).  Every matrix may change from step to step; the control
term ``B' u`` is the one Example 12.3 and 12.5 add.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import NumericalError


def _mat(a, rows: int | None = None) -> np.ndarray:
    a = np.atleast_2d(np.asarray(a, dtype=float))
    if rows is not None and a.shape == (1, 1) and rows > 1:
        a = a * np.eye(rows)
    return a


def symmetrize(p: np.ndarray) -> np.ndarray:
    """(P + P^T)/2: keeps round-off from making a covariance unsymmetric."""
    return 0.5 * (p + p.T)


def is_spd(p: np.ndarray) -> bool:
    """True if ``p`` is finite, symmetric and positive definite (a Cholesky succeeds)."""
    if not np.isfinite(p).all():
        return False
    try:
        np.linalg.cholesky(symmetrize(p))
    except np.linalg.LinAlgError:
        return False
    return True


@dataclass
class KFStep:
    """What one update computed: the gain, the innovation z~ (12.26) and its covariance S (12.27)."""

    K: np.ndarray
    innovation: np.ndarray
    S: np.ndarray

    @property
    def nis(self) -> float:
        """z~^T S^-1 z~ (Sec 12.7.1)."""
        return float(self.innovation @ np.linalg.solve(self.S, self.innovation))


class LinearKalmanFilter:
    """The discrete Kalman filter (12.5)-(12.11) with separate predict and update steps.

    ``gain_form`` selects the gain: ``"12.6"`` ``K = Sigma(k+1|k) C^T (C Sigma(k+1|k) C^T + R)^-1``
    or ``"12.10"`` ``K = Sigma(k+1|k+1) C^T R^-1`` with the posterior covariance computed first in
    information form ``(Sigma(k+1|k)^-1 + C^T R^-1 C)^-1`` (the only non-circular reading of 12.10).
    ``joseph`` replaces (12.7) by the Joseph form, which stays symmetric PD for any gain.
    """

    def __init__(self, x0, sigma0, gain_form: str = "12.6", joseph: bool = False):
        if gain_form not in ("12.6", "12.10"):
            raise ValueError("gain_form must be '12.6' or '12.10'")
        self.x = np.asarray(x0, dtype=float).reshape(-1).copy()       # (12.11)
        self.P = _mat(sigma0, self.x.size).copy()
        self.gain_form = gain_form
        self.joseph = joseph

    def predict(self, A, Q, B=None, Bu=None, u=None) -> None:
        """(12.12a) x(k+1|k) = A x(k|k) [+ B' u] and (12.8) Sigma(k+1|k) = A Sigma A^T + B Q B^T."""
        n = self.x.size
        A = _mat(A, n)
        Q = _mat(Q)
        B = np.eye(n) if B is None else _mat(B)
        self.x = A @ self.x
        if Bu is not None and u is not None:
            self.x = self.x + _mat(Bu) @ np.atleast_1d(np.asarray(u, dtype=float))
        self.P = symmetrize(A @ self.P @ A.T + B @ Q @ B.T)

    def innovation(self, z, C, R) -> KFStep:
        """(12.26)-(12.27): innovation and its covariance, before the gain (for gating)."""
        z = np.atleast_1d(np.asarray(z, dtype=float))
        C = _mat(C)
        R = _mat(R, z.size)
        nu = z - C @ self.x
        S = symmetrize(C @ self.P @ C.T + R)
        return KFStep(np.zeros((self.x.size, z.size)), nu, S)

    def update(self, z, C, R) -> KFStep:
        """(12.5)/(12.29) with gain (12.6) or (12.10) and covariance (12.7)/(12.30)."""
        step = self.innovation(z, C, R)
        C = _mat(C)
        R = _mat(R, step.innovation.size)
        prior = self.P
        if self.gain_form == "12.6":
            K = np.linalg.solve(step.S, C @ prior).T
            post = prior - K @ C @ prior
        else:
            Rinv = np.linalg.inv(R)
            post = np.linalg.inv(np.linalg.inv(prior) + C.T @ Rinv @ C)
            K = post @ C.T @ Rinv
        if self.joseph:
            ikc = np.eye(self.x.size) - K @ C
            post = ikc @ prior @ ikc.T + K @ R @ K.T
        self.x = self.x + K @ step.innovation
        self.P = symmetrize(post)
        if not is_spd(self.P):
            raise NumericalError("Kalman update produced a covariance that is not positive definite")
        step.K = K
        return step

    def predict_ahead(self, As) -> np.ndarray:
        """(12.13) x(j|k) = A(j-1) ... A(k) x(k|k) for the sequence ``As = [A(k), ..., A(j-1)]``;
        the filter itself is not changed."""
        x = self.x.copy()
        for A in As:
            x = _mat(A, x.size) @ x
        return x


def scalar_kf_table(A: float, Q: float, R: float, sigma0: float, steps: int) -> list[dict]:
    """The scalar recursion of Table 12.1 (L13374-13384): Sigma(k|k-1), K(k), Sigma(k|k), k=1..steps."""
    rows = []
    s = float(sigma0)
    for k in range(1, steps + 1):
        prior = A * A * s + Q
        gain = prior / (prior + R)
        s = R * prior / (prior + R)
        rows.append({"k": k, "prior": prior, "gain": gain, "posterior": s})
    return rows


def scalar_steady_state(A: float, Q: float, R: float) -> tuple[float, float]:
    """Positive root of the steady-state Riccati equation of the scalar filter and its gain.

    From ``s = R (A^2 s + Q)/(A^2 s + Q + R)``: ``A^2 s^2 + (Q + R - A^2 R) s - R Q = 0``
    (for A = 1 this is the book's ``s^2 + Q s - R Q = 0``, L13388)."""
    a2 = A * A
    b = Q + R - a2 * R
    s = (-b + np.sqrt(b * b + 4.0 * a2 * R * Q)) / (2.0 * a2)
    prior = a2 * s + Q
    return float(s), float(prior / (prior + R))


def batch_least_squares(M, y) -> np.ndarray:
    """(3.103) xi = (M^T M)^-1 M^T y; raises if M does not have full column rank."""
    M = np.atleast_2d(np.asarray(M, dtype=float))
    y = np.asarray(y, dtype=float).reshape(-1)
    if np.linalg.matrix_rank(M) < M.shape[1]:
        raise NumericalError("least squares: the regressor matrix does not have full column rank")
    return np.linalg.solve(M.T @ M, M.T @ y)


class RecursiveLeastSquares:
    """RLS (12.17a,b).  Start either from a chosen (xi0, Sigma0) or, with :meth:`from_batch`,
    from the first n rows (Sigma_n = (M_n^T M_n)^-1, xi_n = Sigma_n M_n^T y_n, L13358)."""

    def __init__(self, xi0, sigma0):
        self.xi = np.asarray(xi0, dtype=float).reshape(-1).copy()
        self.sigma = _mat(sigma0, self.xi.size).copy()

    @classmethod
    def from_batch(cls, M, y) -> "RecursiveLeastSquares":
        M = np.atleast_2d(np.asarray(M, dtype=float))
        sigma = np.linalg.inv(M.T @ M)
        return cls(sigma @ M.T @ np.asarray(y, dtype=float).reshape(-1), sigma)

    def update(self, mu, y: float) -> float:
        """Add one row mu^T with observation y; returns the innovation y - mu^T xi."""
        mu = np.asarray(mu, dtype=float).reshape(-1)
        sm = self.sigma @ mu
        self.sigma = symmetrize(self.sigma - np.outer(sm, sm) / (1.0 + mu @ sm))   # (12.17b)
        innovation = float(y - mu @ self.xi)
        self.xi = self.xi + self.sigma @ mu * innovation                             # (12.17a)
        return innovation
