"""NIS gating (book Sec 12.7.1, L13730-13746).

A measurement is used only if its normalized innovation squared
``z~^T S^-1 z~`` is at most the ``probability`` quantile of the chi-square distribution with
``dof = measurement dimension``.  The book gives no confidence level; 0.99 is this project's
default (configurable).  Counts of accepted and rejected measurements are kept per sensor.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np
from scipy.special import gammaincinv


def chi2_quantile(probability: float, dof: float) -> float:
    """The ``probability`` quantile of chi-square(dof): 2 P^-1(dof/2, p), the formula
    ``scipy.stats.chi2.ppf`` evaluates (same bits) without importing scipy.stats (~3 s)."""
    return float(2 * gammaincinv(np.float64(dof) / 2, probability))


@lru_cache(maxsize=256)
def chi2_threshold(probability: float, dof: int) -> float:
    """The ``probability`` quantile of chi-square(dof)."""
    return chi2_quantile(probability, dof)


def nis(innovation: np.ndarray, S: np.ndarray) -> float:
    """Normalized innovation squared z~^T S^-1 z~ (solved, not inverted)."""
    nu = np.atleast_1d(np.asarray(innovation, dtype=float))
    return float(nu @ np.linalg.solve(np.atleast_2d(S), nu))


class NISGate:
    """Chi-square gate at ``probability``; ``None`` (or 1.0) accepts everything but still counts."""

    def __init__(self, probability: float | None = 0.99):
        if probability is not None and not 0.0 < probability <= 1.0:
            raise ValueError("gate probability must be in (0, 1]")
        self.probability = probability
        self.accepted: dict[str, int] = {}
        self.rejected: dict[str, int] = {}

    def threshold(self, dof: int) -> float:
        if self.probability is None or self.probability >= 1.0:
            return float("inf")
        return chi2_threshold(float(self.probability), int(dof))

    def check(self, sensor: str, value: float, dof: int) -> bool:
        """True if ``value`` (an NIS) passes; counts the outcome for ``sensor``."""
        ok = bool(np.isfinite(value) and value <= self.threshold(dof))
        book = self.accepted if ok else self.rejected
        book[sensor] = book.get(sensor, 0) + 1
        return ok

    def check_rows(self, sensor: str, values) -> np.ndarray:
        """Each of ``values`` (one row's NIS each) against chi-square(1); every row is counted."""
        v = np.asarray(values, dtype=float)
        ok = np.isfinite(v) & (v <= self.threshold(1))
        n_ok = int(ok.sum())
        if n_ok:
            self.accepted[sensor] = self.accepted.get(sensor, 0) + n_ok
        if n_ok < v.size:
            self.rejected[sensor] = self.rejected.get(sensor, 0) + v.size - n_ok
        return ok

    def counts(self) -> dict[str, dict[str, int]]:
        names = sorted(set(self.accepted) | set(self.rejected))
        return {n: {"accepted": self.accepted.get(n, 0), "rejected": self.rejected.get(n, 0)} for n in names}
