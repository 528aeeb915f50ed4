"""Compass noise from readings at known headings: noise sigma, resolution, heading-dependent bias,
and the deflection of a magnetic disturbance zone against the distance from its centre.

Errors e = wrap(reading - true heading), in degrees.  The resolution is the step of the grid the
readings lie on.  Without one, sigma is the pooled standard deviation of e about each true
heading's mean.  With one, the readings at each true heading are rounded noise, so sigma and the
per-heading means are fitted by maximum likelihood of the rounded normal,
P(reading = k res) = Phi((k res + res/2 - mu)/sigma) - Phi((k res - res/2 - mu)/sigma):
information on sigma comes from the headings near a bin edge (a 45 deg compass at rest far from an
edge always reads the same bin).  The mean error against heading is fitted with a first and a
second harmonic (hard iron and soft iron leave those, docs/sensors.md Compass).  A zone
(the world's ``magnetic_disturbances``: deflection D (1 - (d/r)^2)^2 inside r, the reading
decreasing by it) is fitted from the errors against the distance d to a given centre: r by a
grid search, the offset and D by least squares.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from .ranges import grid_step

MIN_READINGS = 10


@dataclass
class CompassFit:
    headings: list[tuple[float, int, float, float]]      # (true deg, readings, mean error deg, std deg)
    bias_deg: float
    noise_sigma_deg: float
    resolution_deg: float | None
    harmonics_deg: dict                                  # {"cos1", "sin1", "cos2", "sin2"} amplitudes
    zone: dict | None = None                             # {"deflection_deg", "radius_m", "offset_deg", "centre"}


def _wrap_deg(a):
    return (np.asarray(a, dtype=float) + 180.0) % 360.0 - 180.0


def _rounded_normal_ml(groups, res, sigma0):
    """ML sigma of rounded normal readings.  ``groups`` = [(steps k, counts, offset, heading rad)]:
    the readings of one true heading as whole steps from a grid point, the true heading's offset
    from that grid point (steps) and the heading.  The unrounded mean at a heading is the true
    heading plus an error of the form c0 + c1 cos h + s1 sin h + c2 cos 2h + s2 sin 2h (a fixed
    offset, hard and soft iron), fitted with the shared sigma."""
    from scipy.optimize import minimize
    from scipy.special import ndtr

    ks = np.concatenate([g[0] for g in groups])
    counts = np.concatenate([g[1] for g in groups])
    off = np.concatenate([np.full(g[0].size, g[2]) for g in groups])
    h = np.concatenate([np.full(g[0].size, g[3]) for g in groups])
    basis = np.column_stack([np.ones_like(h), np.cos(h), np.sin(h), np.cos(2 * h), np.sin(2 * h)])

    def nll(p):
        mu, s = off + basis @ p[:5], math.exp(p[5])
        prob = ndtr((ks + 0.5 - mu) / s) - ndtr((ks - 0.5 - mu) / s)
        return -float(np.sum(counts * np.log(np.maximum(prob, 1e-300))))

    best = None
    for ls in np.log(np.array([0.03, 0.3])):
        for c0 in (0.0,):
            sol = minimize(nll, np.array([c0, 0, 0, 0, 0, ls]), method="Nelder-Mead",
                           options={"maxiter": 4000, "xatol": 1e-6, "fatol": 1e-9})
            if best is None or sol.fun < best.fun:
                best = sol
    return math.exp(best.x[5]) * res


def fit_compass(file: str, reading_deg, true_deg, xy=None, centre=None) -> CompassFit:
    reading_deg = np.asarray(reading_deg, dtype=float)
    true_deg = np.asarray(true_deg, dtype=float)
    e = _wrap_deg(reading_deg - true_deg)
    heads = np.unique(np.round(true_deg, 6))
    rows = []
    for h in heads:
        sel = np.round(true_deg, 6) == h
        if np.count_nonzero(sel) < MIN_READINGS:
            raise ConfigError(file, "true_heading", f"{np.count_nonzero(sel)} readings at {h:g} deg: at least "
                                                    f"{MIN_READINGS} a heading are needed")
        eh = e[sel]
        mean = float(np.angle(np.mean(np.exp(1j * np.radians(eh))), deg=True))
        rows.append((float(h), int(eh.size), mean, float(np.std(_wrap_deg(eh - mean), ddof=1))))
    res = grid_step(_wrap_deg(reading_deg - reading_deg[0]) % 360.0)
    resid = np.concatenate([_wrap_deg(e[np.round(true_deg, 6) == h] - m) for h, _, m, _ in rows])
    sigma = float(np.sqrt(np.sum(resid ** 2) / max(resid.size - len(rows), 1)))
    if res:                       # readings as whole steps k from the first one's grid point
        groups = []
        for h, _, _, _ in rows:
            r = reading_deg[np.round(true_deg, 6) == h]
            mid = float(np.angle(np.mean(np.exp(1j * np.radians(r))), deg=True))
            ref = reading_deg[0] + res * round(float(_wrap_deg(mid - reading_deg[0])) / res)
            k = np.round(_wrap_deg(r - ref) / res)          # steps from the grid point nearest the group's mean
            ks, counts = np.unique(k, return_counts=True)
            groups.append((ks, counts, float(_wrap_deg(h - ref)) / res, math.radians(h)))
        sigma = _rounded_normal_ml(groups, res, max(sigma, res / 10))
    h = np.radians([r[0] for r in rows])
    m = np.array([r[2] for r in rows])
    harm = {}
    if len(rows) >= 5:
        a = np.column_stack([np.ones_like(h), np.cos(h), np.sin(h), np.cos(2 * h), np.sin(2 * h)])
        c, *_ = np.linalg.lstsq(a, m, rcond=None)
        harm = dict(zip(("mean", "cos1", "sin1", "cos2", "sin2"), (float(v) for v in c)))
    fit = CompassFit(rows, float(np.mean(m)), sigma, res, harm)
    if xy is not None and centre is not None:
        fit.zone = fit_zone(np.hypot(xy[:, 0] - centre[0], xy[:, 1] - centre[1]), e, centre)
    return fit


def fit_zone(d, e_deg, centre) -> dict:
    """e = offset - D (1 - (d/r)^2)^2 for d < r, offset beyond: r by a grid search, then least squares."""
    best = None
    for r in np.geomspace(max(np.min(d), 1e-3) * 1.01, np.max(d) * 2.0, 400):
        shape = np.where(d < r, (1.0 - (d / r) ** 2) ** 2, 0.0)
        a = np.column_stack([np.ones_like(d), -shape])
        c, *_ = np.linalg.lstsq(a, e_deg, rcond=None)
        sse = float(np.sum((a @ c - e_deg) ** 2))
        if best is None or sse < best[0]:
            best = (sse, r, c)
    _, r, c = best
    return {"deflection_deg": float(c[1]), "radius_m": float(r), "offset_deg": float(c[0]), "centre": list(centre)}


__all__ = ["CompassFit", "fit_compass", "fit_zone"]
