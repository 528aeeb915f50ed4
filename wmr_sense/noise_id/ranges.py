"""Range-noise identification from static readings at known distances.

Per true distance d: the bias (mean reading - d) and the standard deviation of the valid
readings.  The deviation is fitted to the noise library's range pieces,

    sigma(d)^2 = w^2 + (f d)^2 + q^2 / 12,

white noise ``w`` (a ``white`` piece), ``sigma_fraction`` f (proportional white noise) and the
quantization step ``q`` (a ``quantization`` piece), the variance of a rounded reading being
the noise variance plus q^2/12 (Sheppard's correction; exact for a uniform rounding error).  q is
read from the readings themselves (the step of the grid they all lie on); w^2 and f^2 by
non-negative least squares weighted by the variance of a sample variance, 2 sigma^4/(n-1).
With an incidence column, the share of readings without a return is given per incidence angle.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError

MIN_READINGS = 10            # per distance
MIN_DISTANCES = 2


@dataclass
class DistanceRow:
    distance_m: float
    n: int                   # valid readings
    bias_m: float
    sigma_m: float
    dropout: float           # share of readings without a return


@dataclass
class RangeFit:
    rows: list[DistanceRow]
    white_m: float
    sigma_fraction: float
    resolution_m: float | None
    dropout: list[tuple[float, float, int]] | None    # (incidence deg, dropout share, readings)
    max_rel_error: float = 0.0    # max |sigma_fit / sigma_measured - 1| over the distances

    def sigma_at(self, d) -> np.ndarray:
        d = np.asarray(d, dtype=float)
        q = (self.resolution_m ** 2 / 12.0) if self.resolution_m else 0.0
        return np.sqrt(self.white_m ** 2 + (self.sigma_fraction * d) ** 2 + q)


def grid_step(values: np.ndarray, rel_tol: float = 1e-3) -> float | None:
    """The step of the grid every value lies on (quantized readings), else None."""
    v = np.unique(np.asarray(values, dtype=float))
    if v.size < 3:
        return None
    steps = np.diff(v)
    q = float(np.min(steps))
    if q <= 0:
        return None
    k = (v - v[0]) / q                        # a grid through the smallest value (any offset)
    if np.all(np.abs(k - np.round(k)) <= rel_tol * np.maximum(1.0, 1e-6 * np.abs(k))) and v.size < 0.5 * np.size(values):
        return q
    return None


def fit_ranges(file: str, distance: np.ndarray, reading: np.ndarray, valid: np.ndarray | None = None,
               incidence_deg: np.ndarray | None = None) -> RangeFit:
    """Bias and sigma per distance and their fit; ConfigError for too few distances or readings."""
    distance = np.asarray(distance, dtype=float)
    reading = np.asarray(reading, dtype=float)
    ok = np.ones(distance.size, bool) if valid is None else np.asarray(valid, dtype=float) != 0
    bad = np.flatnonzero(ok & ~np.isfinite(reading))
    if bad.size:
        raise ConfigError(file, "range_m", f"NaN or missing reading at row {int(bad[0]) + 1} of a valid row "
                                           f"(mark a reading without a return with valid = 0)")
    if np.any(distance <= 0):
        raise ConfigError(file, "distance_m", f"row {int(np.flatnonzero(distance <= 0)[0]) + 1}: distances must be > 0")
    rows = []
    use_inc = incidence_deg is not None
    if use_inc:
        at_normal = np.abs(np.asarray(incidence_deg, dtype=float)) < 1e-9
    for d in np.unique(distance):
        sel = (distance == d) & (at_normal if use_inc and np.any(at_normal & (distance == d)) else True)
        r = reading[sel & ok]
        if r.size < MIN_READINGS:
            raise ConfigError(file, "range_m", f"{r.size} valid readings at d = {d:g} m: at least {MIN_READINGS} "
                                               f"a distance are needed for a sigma")
        rows.append(DistanceRow(float(d), int(r.size), float(np.mean(r) - d), float(np.std(r, ddof=1)),
                                float(1.0 - r.size / np.count_nonzero(sel))))
    if len(rows) < MIN_DISTANCES:
        raise ConfigError(file, "distance_m", f"{len(rows)} distinct distance(s): at least {MIN_DISTANCES} are needed "
                                              f"to tell white from proportional noise")
    q = grid_step(reading[ok])
    d = np.array([r.distance_m for r in rows])
    s2 = np.array([r.sigma_m ** 2 for r in rows]) - (q * q / 12.0 if q else 0.0)
    n = np.array([r.n for r in rows])
    w = 1.0 / (np.array([r.sigma_m for r in rows]) ** 2 * np.sqrt(2.0 / (n - 1)) + 1e-30)
    from scipy.optimize import nnls
    a = np.column_stack([np.ones_like(d), d * d]) * w[:, None]
    coef, _ = nnls(a, s2 * w)
    fit = RangeFit(rows, math.sqrt(coef[0]), math.sqrt(coef[1]), q, None)
    meas = np.array([r.sigma_m for r in rows])
    fit.max_rel_error = float(np.max(np.abs(fit.sigma_at(d) / np.maximum(meas, 1e-300) - 1.0)))
    if use_inc:
        inc = np.abs(np.asarray(incidence_deg, dtype=float))
        fit.dropout = [(float(a_), float(1.0 - np.count_nonzero(ok & (inc == a_)) / np.count_nonzero(inc == a_)),
                        int(np.count_nonzero(inc == a_))) for a_ in np.unique(inc)]
    return fit


__all__ = ["DistanceRow", "RangeFit", "fit_ranges", "grid_step"]
