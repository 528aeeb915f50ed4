"""Wheel-encoder errors from a logged drive with ground truth: counts per turn, diameter error,
tick quantization and slip (docs/sensors.md, Wheel encoders).

Per wheel the log has the tick count and the true distance the wheel rolled on the floor
(ground truth, e.g. from a motion-capture system or the simulator).  With the nominal radius R
and the encoder's counts per revolution CPR (datasheet: lines x quadrature), the ticks follow

    ticks = travel CPR / (2 pi R f) + slip + quantization,

f the wheel's actual/nominal diameter (least-squares slope).  The travel the ticks give,
ticks 2 pi R f / CPR, minus the true travel is the error e(s).  Slip adds N(0, slip^2 |ds|) to the
wheel's travel, quantization an error uniform over one count q = 2 pi R f / CPR, so over windows
of L metres var(e(s + L) - e(s)) = slip^2 L + q^2 / 6: slip^2 is the slope of that variance
against L (non-overlapping windows of several lengths, weighted least squares), q^2/6 its
intercept.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError

MIN_WINDOWS = 8


@dataclass
class WheelFit:
    name: str
    diameter_factor: float            # actual / nominal
    resolution_m: float               # one count of travel
    slip_m_per_sqrt_m: float
    intercept_m2: float               # fitted q^2/6 (compare with resolution^2 / 6)
    travel_m: float
    windows: list[tuple[float, float, int]]   # (L m, var m^2, windows)


def fit_wheel(file: str, name: str, ticks: np.ndarray, travel_m: np.ndarray, radius_m: float, cpr: int) -> WheelFit:
    ticks = np.asarray(ticks, dtype=float)
    travel = np.asarray(travel_m, dtype=float)
    if np.any(np.abs(ticks - np.round(ticks)) > 1e-9):
        raise ConfigError(file, f"ticks_{name}", "tick counts must be whole numbers")
    s = np.concatenate([[0.0], np.cumsum(np.abs(np.diff(travel)))])          # distance rolled
    total = float(s[-1])
    if total <= 0:
        raise ConfigError(file, f"true_travel_{name}_m", "the wheel does not move: a drive is needed")
    slope, icpt = np.polyfit(travel, ticks, 1)
    factor = cpr / (2.0 * math.pi * radius_m * slope)
    q = 2.0 * math.pi * radius_m * factor / cpr
    e = (ticks - icpt) * q - travel
    lengths, vars_, counts = [], [], []
    for L in np.geomspace(max(20 * q, total / 2000), total / MIN_WINDOWS, 12):
        edges = np.searchsorted(s, np.arange(0.0, total, L))
        if edges.size < MIN_WINDOWS + 1:
            continue
        de = np.diff(e[edges])
        ds = np.diff(s[edges])
        lengths.append(float(np.mean(ds)))
        vars_.append(float(np.mean(de ** 2) - np.mean(de) ** 2))
        counts.append(int(de.size))
    if len(lengths) < 3:
        raise ConfigError(file, f"true_travel_{name}_m", f"{total:.3g} m of travel is too short for slip statistics "
                                                         f"(needs {MIN_WINDOWS} windows of several lengths)")
    L, v, n = np.array(lengths), np.array(vars_), np.array(counts)
    w = np.sqrt(n / 2.0) / np.maximum(v, 1e-30)          # 1 / std of a sample variance
    from scipy.optimize import nnls
    c, _ = nnls(np.column_stack([np.ones_like(L), L]) * w[:, None], v * w)
    return WheelFit(name, float(factor), float(q), float(math.sqrt(c[1])), float(c[0]), total,
                    list(zip(L.tolist(), v.tolist(), n.tolist())))


__all__ = ["WheelFit", "fit_wheel"]
