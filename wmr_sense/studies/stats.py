"""Per-point statistics of a metric over its trials: mean, sample standard deviation and the
95 % confidence interval of the mean (Student t, n - 1 degrees of freedom)."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Summary:
    n: int                 # trials with a value
    mean: float
    std: float             # sample standard deviation (ddof = 1); nan for n < 2
    ci_low: float
    ci_high: float

    @property
    def half_width(self) -> float:
        return (self.ci_high - self.ci_low) / 2


def summarize(values, level: float = 0.95) -> Summary:
    """Statistics of the finite values in ``values`` (None / NaN are skipped)."""
    x = np.array([v for v in values if v is not None and math.isfinite(v)], dtype=float)
    n = x.size
    if n == 0:
        return Summary(0, math.nan, math.nan, math.nan, math.nan)
    mean = float(np.mean(x))
    if n == 1:
        return Summary(1, mean, math.nan, math.nan, math.nan)
    std = float(np.std(x, ddof=1))
    from scipy import stats      # here, not at the top: scipy.stats takes ~3 s to import (workers need none)

    half = float(stats.t.ppf(0.5 + level / 2, n - 1)) * std / math.sqrt(n)
    return Summary(n, mean, std, mean - half, mean + half)
