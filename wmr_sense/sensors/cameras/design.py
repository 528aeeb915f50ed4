"""The hyperbolic mirror design procedure of book Example 4.1, (4.1)-(4.4), misprints corrected
(vision.md §2.2): from the camera (l_f, t_pixel), the rim radius r_top, its image radius r_pixel
and a chosen p/q, find h, p, q and the vertical angle of view alpha_max.  SI units (metres)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class HyperbolicDesign:
    h: float            # rim (mirror top) to camera focus, m
    p: float            # mirror parameters of (4.1), m
    q: float
    c: float            # sqrt(p^2 + q^2): half the focus distance
    y_top: float        # rim height above the mirror focus F_m, m
    alpha_max: float    # vertical angle of view from the downward axis, rad (4.2)


def design_hyperbolic(l_f_m: float, r_top_m: float, r_pixel: float, t_pixel_m: float,
                      p_over_q: float) -> HyperbolicDesign:
    """(4.4) h = l_f r_top / (r_pixel t_pixel); (4.3) solved for q with k = p/q:
    q = h sqrt(1 + k^2) - k sqrt(h^2 + r_top^2), p = k q; (4.2) alpha_max."""
    for name, val in (("l_f_m", l_f_m), ("r_top_m", r_top_m), ("r_pixel", r_pixel),
                      ("t_pixel_m", t_pixel_m), ("p_over_q", p_over_q)):
        if not (np.isfinite(val) and val > 0):
            raise ValueError(f"{name} must be a positive number, got {val!r}")
    h = l_f_m * r_top_m / (r_pixel * t_pixel_m)
    k = p_over_q
    q = h * np.sqrt(1.0 + k * k) - k * np.hypot(h, r_top_m)
    if q <= 0.0:
        raise ValueError(f"no mirror: p/q = {k:g} gives q <= 0 for h = {h:g} m, r_top = {r_top_m:g} m")
    p = k * q
    c = float(np.hypot(p, q))
    y_top = h - 2.0 * c
    alpha_max = 0.5 * np.pi + np.arctan2(y_top, r_top_m)
    return HyperbolicDesign(float(h), float(p), float(q), c, float(y_top), float(alpha_max))


def mirror_height(p: float, q: float, x):
    """(4.1): the mirror's height above its focus at radius x: sqrt(p^2 (1 + x^2/q^2)) - c."""
    return np.sqrt(p * p * (1.0 + np.asarray(x, dtype=float) ** 2 / (q * q))) - np.hypot(p, q)
