"""The image-based laws of book 9.4 and 13.7.3 (vision.md §3.5, §3.13).

- :func:`generalized_inverse`: (9.31a) (J^T J)^-1 J^T for more features than inputs (k > m),
  (9.31b) J^T (J J^T)^-1 for fewer, the inverse for a square J.
- :func:`ibvs_command`: the resolved-rate law u = J^+ K e, e = f_d - f (9.33, 9.34).
- :class:`PDImageLaw`: u = J^+ [K_p e + K_d e'] (13.7.3), e' by a backward difference of the
  image error between frames.
- :func:`transpose_jacobian_torque`: tau = J_0^T K_p e - K_v q' + g(q) (9.41).

Convention.  (9.15) gives f' = J r' for a point moving as p' = v + omega x p in the camera frame:
that is a *fixed camera watching a moving target* (``Convention.FIXED_CAMERA``).  An onboard
camera moving with twist r' over a static scene (``Convention.MOVING_CAMERA``) sees
p' = -(v + omega x p), so f' = -J r'.  With the true sign the law gives e' = -K e (9.37) in both
cases; :func:`interaction_matrix` applies it.
"""
from __future__ import annotations

from enum import Enum

import numpy as np


class Convention(str, Enum):
    MOVING_CAMERA = "moving_camera"     # onboard camera, static scene: f' = -J r'
    FIXED_CAMERA = "fixed_camera"       # fixed camera, moving target: f' = +J r'


def interaction_matrix(J: np.ndarray, convention: Convention | str) -> np.ndarray:
    """The matrix L with f' = L u for the (9.15)-convention Jacobian ``J``."""
    return -np.asarray(J, dtype=float) if Convention(convention) is Convention.MOVING_CAMERA else np.asarray(J, dtype=float)


def generalized_inverse(J: np.ndarray) -> np.ndarray:
    """(9.31a) for k > m rows, (9.31b) for k < m, the inverse for a square J (full rank)."""
    J = np.asarray(J, dtype=float)
    k, m = J.shape
    if k > m:
        return np.linalg.solve(J.T @ J, J.T)
    if k < m:
        return J.T @ np.linalg.inv(J @ J.T)
    return np.linalg.inv(J)


def ibvs_command(L: np.ndarray, f: np.ndarray, f_d: np.ndarray, K) -> np.ndarray:
    """(9.34): u = L^+ K (f_d - f); ``K`` a scalar or a (k x k) gain matrix."""
    e = np.asarray(f_d, dtype=float) - np.asarray(f, dtype=float)
    Ke = K @ e if np.ndim(K) == 2 else float(K) * e
    return generalized_inverse(L) @ Ke


class PDImageLaw:
    """(13.7.3): u = L^+ [K_p e + K_d (e_k - e_{k-1}) / (t_k - t_{k-1})], the derivative taken
    between successive *frames* (a new image error), zero at the first frame."""

    def __init__(self, Kp: float, Kd: float):
        self.Kp, self.Kd = float(Kp), float(Kd)
        self.reset()

    def reset(self) -> None:
        self._last = None        # (frame time, error)
        self._rate = None

    def __call__(self, L: np.ndarray, f: np.ndarray, f_d: np.ndarray, frame_time: float) -> np.ndarray:
        e = np.asarray(f_d, dtype=float) - np.asarray(f, dtype=float)
        if self._last is None or self._last[1].shape != e.shape:
            self._rate = np.zeros_like(e)
        elif frame_time > self._last[0]:
            self._rate = (e - self._last[1]) / (frame_time - self._last[0])
        if self._last is None or frame_time > self._last[0]:
            self._last = (frame_time, e)
        return generalized_inverse(L) @ (self.Kp * e + self.Kd * self._rate)


def transpose_jacobian_torque(J0: np.ndarray, e: np.ndarray, qdot: np.ndarray, Kp, Kv, g=None) -> np.ndarray:
    """(9.41): tau = J_0^T(q) K_p e(f) - K_v q' + g(q), for f' = J_0(q) q' (9.40) and the
    dynamics D q'' + C q' + g = tau (9.39); V = q'^T D q' / 2 + e^T K_p e / 2 gives
    V' = -q'^T K_v q' (9.42)."""
    e, qdot = np.asarray(e, dtype=float), np.asarray(qdot, dtype=float)
    Kp_e = Kp @ e if np.ndim(Kp) == 2 else float(Kp) * e
    Kv_q = Kv @ qdot if np.ndim(Kv) == 2 else float(Kv) * qdot
    tau = np.asarray(J0, dtype=float).T @ Kp_e - Kv_q
    return tau if g is None else tau + np.asarray(g, dtype=float)
