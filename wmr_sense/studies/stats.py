"""Per-point statistics of a metric over its trials: mean, sample standard deviation and a 95 %
confidence interval of the mean.

Two intervals:

- ``"t"``: Student t with n - 1 degrees of freedom (symmetric about the mean);
- ``"bootstrap"``: the percentile bootstrap of the mean (Efron & Tibshirani, *An Introduction
  to the Bootstrap*, 1993, ch. 13).  It stays inside [min, max] of the values, so the interval
  of a metric that cannot be negative (an RMSE, a count, a share) never reaches below zero,
  which the t interval does for few, skewed trials.  With n^n <= 200 000 every resample is
  enumerated (the exact bootstrap distribution, no random numbers); beyond that 20 000 resamples
  are drawn from a fixed seed, so a report is the same every time it is rebuilt.

:func:`summarize` with ``method=None`` (the study report) picks ``"bootstrap"`` for values that
are all >= 0 and ``"t"`` otherwise.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: Largest n^n enumerated exactly; the seed and count of drawn resamples beyond it.
EXACT_LIMIT = 200_000
RESAMPLES = 20_000
SEED = 20_140_101


@dataclass(frozen=True)
class Summary:
    n: int                 # trials with a value
    mean: float
    std: float             # sample standard deviation (ddof = 1); nan for n < 2
    ci_low: float
    ci_high: float
    method: str = "t"      # "t" or "bootstrap"

    @property
    def half_width(self) -> float:
        return (self.ci_high - self.ci_low) / 2


def bootstrap_means(x: np.ndarray) -> np.ndarray:
    """The means of the bootstrap resamples of ``x`` (all n^n of them when that is small)."""
    n = x.size
    if n ** n <= EXACT_LIMIT:
        idx = np.indices((n,) * n).reshape(n, -1).T          # every resample, each once
    else:
        idx = np.random.default_rng(SEED).integers(0, n, size=(RESAMPLES, n))
    return x[idx].mean(axis=1)


def summarize(values, level: float = 0.95, method: str | None = "t") -> Summary:
    """Statistics of the finite values in ``values`` (None / NaN are skipped).  ``method``:
    ``"t"``, ``"bootstrap"`` or None (bootstrap when every value is >= 0, else t; what the
    study report uses)."""
    x = np.array([v for v in values if v is not None and math.isfinite(v)], dtype=float)
    n = x.size
    if method is None:
        method = "bootstrap" if n and bool(np.all(x >= 0.0)) else "t"
    if n == 0:
        return Summary(0, math.nan, math.nan, math.nan, math.nan, method)
    mean = float(np.mean(x))
    if n == 1:
        return Summary(1, mean, math.nan, math.nan, math.nan, method)
    std = float(np.std(x, ddof=1))
    if method == "bootstrap":
        lo, hi = np.quantile(bootstrap_means(x), [0.5 - level / 2, 0.5 + level / 2])
        return Summary(n, mean, std, float(min(lo, mean)), float(max(hi, mean)), method)
    from scipy import stats      # here, not at the top: scipy.stats takes ~3 s to import (workers need none)

    half = float(stats.t.ppf(0.5 + level / 2, n - 1)) * std / math.sqrt(n)
    return Summary(n, mean, std, mean - half, mean + half, method)
