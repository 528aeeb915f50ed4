"""Overlapping Allan deviation of a rate log and the standard noise terms read from it.

Conventions of IEEE Std 952-1997 (Annex C) for a rate signal Omega(t) sampled at ``rate_hz``:

=====================  ==============================  ========================  =================
term                   Allan deviation sigma(tau)      slope (log-log)           read
=====================  ==============================  ========================  =================
quantization Q         sqrt(3) Q / tau                 -1                        Q = sigma tau / sqrt(3)
angle random walk N    N / sqrt(tau)                   -1/2                      N = line at tau = 1 s
bias instability B     sqrt(2 ln 2 / pi) B = 0.664 B   0 (flat)                  B = flat minimum / 0.664
rate random walk K     K sqrt(tau / 3)                 +1/2                      K = line at tau = 3 s
=====================  ==============================  ========================  =================

A term is read only where its slope is visible: a run of at least ``MIN_POINTS`` taus whose
local slope is within ``SLOPE_TOL`` of the term's; the line of that slope is fitted through the
run (weighted by the equivalent degrees of freedom) and read at the table's tau.  Confidence
intervals (68.3 %) are chi-squared intervals of the Allan deviation at the run's point nearest the
reading tau, with the degrees of freedom of Stein's approximation (``allantools.edf_simple``)
for white frequency noise, carried to the term.

The same curve is also fitted by weighted least squares (in log space) with the closed-form
Allan variance of the noise library's pieces - white N, Gauss-Markov (sigma, tau_c) and random
walk K - whose sum :func:`model_avar` gives: those are the values a gyro spec needs to reproduce
the log.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import ConfigError

SLOPE_TOL = 0.15
MIN_POINTS = 3
PER_DECADE = 10
CI = 0.682689492137086          # one sigma
FLAT_FACTOR = math.sqrt(2.0 * math.log(2.0) / math.pi)       # 0.664


@dataclass
class Term:
    """One identified noise term: value and its confidence interval in ``unit``, the tau (s) it
    was read at and the tau range (s) of the slope it was read from; None where not visible."""

    name: str
    unit: str
    value: float | None = None
    lo: float | None = None
    hi: float | None = None
    tau_s: float | None = None
    region_s: tuple[float, float] | None = None

    @property
    def visible(self) -> bool:
        return self.value is not None


@dataclass
class AllanCurve:
    tau_s: np.ndarray
    adev: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    edf: np.ndarray
    rate_hz: float
    duration_s: float


@dataclass
class ModelFit:
    """Least-squares fit of white + Gauss-Markov + random walk to the Allan variance."""

    arw: float                 # N (unit sqrt(s) of the rate)
    gm_sigma: float            # Gauss-Markov stationary std (rate unit)
    gm_tau_s: float            # its correlation time
    rrw: float                 # K (rate unit / sqrt(s))
    ci: dict[str, tuple[float, float]] = field(default_factory=dict)
    rms_log: float = 0.0       # rms of log(adev / model adev) over the fitted taus


@dataclass
class Identification:
    curve: AllanCurve
    terms: dict[str, Term]
    fit: ModelFit


def tau_grid(rate_hz: float, n: int, tau_max_s: float) -> np.ndarray:
    """Taus (s) of whole sample counts, ``PER_DECADE`` a decade, from one sample to ``tau_max_s``."""
    m_max = int(math.floor(tau_max_s * rate_hz))
    m = np.unique(np.round(np.logspace(0, math.log10(max(m_max, 1)), int(PER_DECADE * math.log10(max(m_max, 10))) + 1)))
    return m[(m >= 1) & (m <= m_max)] / rate_hz


def allan_curve(x: np.ndarray, rate_hz: float, tau_max_s: float) -> AllanCurve:
    """Overlapping Allan deviation of the rate samples ``x`` (``allantools.oadev``, frequency data)."""
    import allantools

    x = np.asarray(x, dtype=float)
    taus = tau_grid(rate_hz, x.size, tau_max_s)
    tau, adev, _err, _ns = allantools.oadev(x, rate=rate_hz, data_type="freq", taus=taus)
    tau, adev = np.asarray(tau, dtype=float), np.asarray(adev, dtype=float)
    keep = adev > 0
    tau, adev = tau[keep], adev[keep]
    m = np.round(tau * rate_hz)
    edf = np.array([allantools.edf_simple(x.size, int(mi), 0) for mi in m], dtype=float)
    bounds = np.array([allantools.confidence_interval(a, e, ci=CI) for a, e in zip(adev, edf)])
    return AllanCurve(tau, adev, bounds[:, 0], bounds[:, 1], edf, float(rate_hz), x.size / rate_hz)


def local_slopes(curve: AllanCurve) -> np.ndarray:
    return np.gradient(np.log(curve.adev), np.log(curve.tau_s))


def _runs(mask: np.ndarray) -> list[np.ndarray]:
    idx = np.flatnonzero(mask)
    if idx.size == 0:
        return []
    return [r for r in np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1) if r.size >= MIN_POINTS]


def _slope_term(curve: AllanCurve, slopes: np.ndarray, name: str, unit: str, slope: float,
                read_at: float, coef: float) -> Term:
    """Fit a line of the given slope through the best visible run; value = coef * line(read_at)."""
    term = Term(name, unit)
    runs = _runs(np.abs(slopes - slope) <= SLOPE_TOL)
    if not runs:
        return term
    run = max(runs, key=lambda r: (r.size, -abs(math.log(read_at) - np.mean(np.log(curve.tau_s[r])))))
    w = curve.edf[run]
    c = float(np.sum(w * (np.log(curve.adev[run]) - slope * np.log(curve.tau_s[run]))) / np.sum(w))
    line_at = math.exp(c) * read_at ** slope
    j = run[int(np.argmin(np.abs(np.log(curve.tau_s[run] / read_at))))]
    term.value = coef * line_at
    term.lo = term.value * curve.lo[j] / curve.adev[j]
    term.hi = term.value * curve.hi[j] / curve.adev[j]
    term.tau_s = read_at
    term.region_s = (float(curve.tau_s[run[0]]), float(curve.tau_s[run[-1]]))
    return term


def _flat_term(curve: AllanCurve, slopes: np.ndarray, unit: str) -> Term:
    """B = the minimum of the flat part (|slope| <= SLOPE_TOL) / 0.664; without a flat run the
    curve shows no bias floor in its tau range and B is not read."""
    term = Term("B", unit)
    runs = _runs(np.abs(slopes) <= SLOPE_TOL)
    if not runs:
        return term
    run = np.concatenate(runs)
    j = run[int(np.argmin(curve.adev[run]))]
    term.value = curve.adev[j] / FLAT_FACTOR
    term.lo, term.hi = curve.lo[j] / FLAT_FACTOR, curve.hi[j] / FLAT_FACTOR
    term.tau_s = float(curve.tau_s[j])
    term.region_s = (float(curve.tau_s[run[0]]), float(curve.tau_s[run[-1]]))
    return term


def gm_avar(tau, sigma: float, tau_c: float):
    """Allan variance of a first-order Gauss-Markov rate of stationary std ``sigma`` and correlation
    time ``tau_c``: (2 sigma^2 tau_c / tau) [1 - tau_c/(2 tau) (3 - 4 e^(-tau/tau_c) + e^(-2 tau/tau_c))]."""
    tau = np.asarray(tau, dtype=float)
    r = tau / tau_c
    return 2.0 * sigma ** 2 * tau_c / tau * (1.0 - (3.0 - 4.0 * np.exp(-r) + np.exp(-2.0 * r)) / (2.0 * r))


def model_avar(tau, arw: float, gm_sigma: float, gm_tau_s: float, rrw: float):
    """Allan variance of white rate noise (N^2/tau) + Gauss-Markov + random walk (K^2 tau/3)."""
    tau = np.asarray(tau, dtype=float)
    return arw ** 2 / tau + gm_avar(tau, gm_sigma, gm_tau_s) + rrw ** 2 * tau / 3.0


def fit_model(curve: AllanCurve, arw0: float, with_rrw: bool = True) -> ModelFit:
    """Weighted least squares of log sigma(tau) against the closed form, from several starts; the
    random walk only ``with_rrw`` (where its +1/2 slope is visible: it trades off against a
    Gauss-Markov bias whose correlation time is near the end of the curve)."""
    from scipy.optimize import least_squares

    tau, y, w = curve.tau_s, np.log(curve.adev), np.sqrt(2.0 * curve.edf)
    floor = float(np.min(curve.adev))
    tiny = 1e-12 * floor

    def resid(p):
        n, s, tc, k = np.exp(p)
        k = k if with_rrw else 0.0
        return w * (y - 0.5 * np.log(model_avar(tau, n, s, tc, k) + tiny ** 2))

    lo = np.log([tiny, tiny, tau[0] / 10, tiny])
    hi = np.log([1e6 * arw0 + 1.0, 1e3 * floor, tau[-1] * 100, 1e3 * floor])
    best = None
    for tc0 in np.geomspace(max(tau[0], tau[-1] / 1e4), tau[-1] * 3, 7):
        for k0 in (floor * 1e-3, floor / math.sqrt(tau[-1])):
            p0 = np.clip(np.log([arw0, floor, tc0, k0]), lo + 1e-9, hi - 1e-9)
            sol = least_squares(resid, p0, bounds=(lo, hi), method="trf", x_scale=1.0)
            if best is None or sol.cost < best.cost:
                best = sol
    n, s, tc, k = (float(v) for v in np.exp(best.x))
    k = k if with_rrw else 0.0
    ci = {}
    free = (best.x > lo + 1e-6) & (best.x < hi - 1e-6) & np.array([True, True, True, with_rrw])   # none at a bound
    if np.any(free):
        j = best.jac[:, free]
        sd = np.sqrt(np.clip(np.diag(np.linalg.pinv(j.T @ j)), 0.0, None))
        for name, p, e in zip(np.array(["arw", "gm_sigma", "gm_tau_s", "rrw"])[free], best.x[free], sd):
            ci[str(name)] = (float(math.exp(p - e)), float(math.exp(min(p + e, 700.0))))
    rms = float(np.sqrt(np.mean((best.fun / w) ** 2)))
    return ModelFit(n, s, tc, k, ci, rms)


def identify(x: np.ndarray, rate_hz: float, unit: str = "rad/s", tau_max_s: float | None = None,
             file: str = "<log>", field_name: str = "-") -> Identification:
    """The Allan curve of rate samples ``x``, its terms N, B, K, Q and the model fit.

    ``tau_max_s`` defaults to a tenth of the log (the longest tau with ~20 degrees of freedom);
    a log shorter than 10 tau_max, or too short to show tau = 3 s, is a ConfigError."""
    x = np.asarray(x, dtype=float)
    duration = x.size / rate_hz
    if tau_max_s is None:
        tau_max_s = duration / 10.0
    if not (math.isfinite(tau_max_s) and tau_max_s > 0):
        raise ConfigError(file, "--tau-max", "must be a positive number of seconds")
    if duration < 10.0 * tau_max_s:
        raise ConfigError(file, field_name, f"{duration:.6g} s of samples is too short for tau up to {tau_max_s:g} s "
                                            f"(needs at least 10 tau_max = {10 * tau_max_s:g} s)")
    if tau_max_s < 3.0 or tau_max_s * rate_hz < 10:
        raise ConfigError(file, field_name, f"{duration:.6g} s at {rate_hz:g} Hz is too short: the Allan curve must "
                                            f"reach tau = 3 s (needs at least 30 s of samples and tau_max >= 3 s)")
    if float(np.ptp(x)) == 0.0:
        raise ConfigError(file, field_name, "the column is constant: no noise to identify")
    curve = allan_curve(x, rate_hz, tau_max_s)
    s = local_slopes(curve)
    terms = {
        "Q": _slope_term(curve, s, "Q", f"{unit} s", -1.0, 1.0, 1.0 / math.sqrt(3.0)),
        "N": _slope_term(curve, s, "N", f"{unit} sqrt(s)", -0.5, 1.0, 1.0),
        "B": _flat_term(curve, s, unit),
        "K": _slope_term(curve, s, "K", f"{unit}/sqrt(s)", 0.5, 3.0, 1.0),
    }
    arw0 = terms["N"].value if terms["N"].visible else float(curve.adev[0] * math.sqrt(curve.tau_s[0]))
    return Identification(curve, terms, fit_model(curve, arw0, terms["K"].visible))


__all__ = ["Term", "AllanCurve", "ModelFit", "Identification", "identify", "allan_curve", "model_avar",
           "gm_avar", "tau_grid", "FLAT_FACTOR"]
