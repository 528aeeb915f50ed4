"""Datasheet units of the gyro noise terms (IEEE Std 952): conversions and labels."""
from __future__ import annotations

import math

DEG = math.pi / 180.0

#: rate units a log may be in -> factor to rad/s
RATE_UNITS = {"rad/s": 1.0, "deg/s": DEG, "deg/h": DEG / 3600.0}


def arw_deg_per_sqrt_h(n_rad_per_sqrt_s: float) -> float:
    """N in deg/sqrt(h) (= 60 x deg/sqrt(s))."""
    return n_rad_per_sqrt_s / DEG * 60.0


def rate_deg_per_h(x_rad_s: float) -> float:
    return x_rad_s / DEG * 3600.0


def fmt_term(term, unit: str = "rad/s") -> str:
    """'N = 8.7e-05 rad/sqrt(s) (0.30 deg/sqrt(h))'-style label of a term in a rate unit."""
    if term.value is None:
        return f"{term.name}: not visible"
    base = unit.split("/")[0]
    if term.name == "N":
        text = f"N = {term.value:.3g} {base}/sqrt(s)"
        if unit == "rad/s":
            text += f" ({arw_deg_per_sqrt_h(term.value):.3g} deg/sqrt(h))"
    elif term.name == "B":
        text = f"B = {term.value:.3g} {unit}"
        if unit == "rad/s":
            text += f" ({rate_deg_per_h(term.value):.3g} deg/h)"
    elif term.name == "K":
        text = f"K = {term.value:.3g} {unit}/sqrt(s)"
    else:
        text = f"Q = {term.value:.3g} {base}"
    return text


__all__ = ["RATE_UNITS", "DEG", "arw_deg_per_sqrt_h", "rate_deg_per_h", "fmt_term"]
