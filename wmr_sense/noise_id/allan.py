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
Allan variances of the noise library's pieces, in two forms: white N + bias instability B (flat
from tau_min to tau_max, :func:`flicker_avar`) + random walk K (:func:`fit_flicker`), the
datasheet's form; and white N + one Gauss-Markov bias (sigma, tau_c) + random walk K
(:func:`fit_model`, :func:`model_avar`), for a drift with one correlation time.  The form with the
smaller misfit is what a gyro spec needs to reproduce the log.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import ConfigError
from ..sensors.noise import FLAT_FACTOR, flicker_components, gauss_markov_avar

SLOPE_TOL = 0.15
MIN_POINTS = 3
PER_DECADE = 10
CI = 0.682689492137086          # one sigma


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
class FlickerFit:
    """Least-squares fit of white + bias instability (flat over [tau_min, tau_max]) + random walk."""

    arw: float                 # N (unit sqrt(s) of the rate)
    instability: float         # B (rate unit): the flat part is 0.664 B
    tau_min_s: float           # the flat part's range
    tau_max_s: float
    rrw: float                 # K (rate unit / sqrt(s))
    ci: dict[str, tuple[float, float]] = field(default_factory=dict)
    rms_log: float = 0.0


@dataclass
class Identification:
    curve: AllanCurve
    terms: dict[str, Term]
    fit: ModelFit
    flicker: FlickerFit

    @property
    def form(self) -> str:
        """``flicker`` or ``gauss_markov``: the fitted form with the smaller misfit."""
        return "flicker" if self.flicker.rms_log <= self.fit.rms_log else "gauss_markov"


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


def flicker_avar(tau, instability: float, tau_min_s: float, tau_max_s: float):
    """Allan variance of the noise library's bias instability: the sum of its Gauss-Markov
    components' closed forms, (0.664 B)^2 over [tau_min_s, tau_max_s]."""
    tau = np.asarray(tau, dtype=float)
    sig, tc = flicker_components(instability, tau_min_s, tau_max_s)
    return sum(gauss_markov_avar(tau, a, b) for a, b in zip(sig, tc))


def model_avar(tau, arw: float, gm_sigma: float, gm_tau_s: float, rrw: float):
    """Allan variance of white rate noise (N^2/tau) + Gauss-Markov + random walk (K^2 tau/3)."""
    tau = np.asarray(tau, dtype=float)
    return arw ** 2 / tau + gauss_markov_avar(tau, gm_sigma, gm_tau_s) + rrw ** 2 * tau / 3.0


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
    ci = _intervals(best, lo, hi, ["arw", "gm_sigma", "gm_tau_s", "rrw"], np.array([True, True, True, with_rrw]))
    rms = float(np.sqrt(np.mean((best.fun / w) ** 2)))
    return ModelFit(n, s, tc, k, ci, rms)


def _intervals(best, lo, hi, names, free_mask) -> dict:
    """68 % intervals exp(p -+ sd) of the free log parameters (none at a bound) from the Jacobian."""
    ci = {}
    free = (best.x > lo + 1e-6) & (best.x < hi - 1e-6) & free_mask
    if np.any(free):
        j = best.jac[:, free]
        sd = np.sqrt(np.clip(np.diag(np.linalg.pinv(j.T @ j)), 0.0, None))
        for name, p, e in zip(np.array(names)[free], best.x[free], sd):
            ci[str(name)] = (float(math.exp(p - e)), float(math.exp(min(p + e, 700.0))))
    return ci


#: Grid of the flat part's ends in :func:`fit_flicker`: steps of a fifth of a decade.
FLAT_GRID_PER_DECADE = 5


def fit_flicker(curve: AllanCurve, with_rrw: bool = True) -> FlickerFit:
    """Least squares of sigma(tau) against white + bias instability + random walk.

    For each pair of flat-part ends (tau_min, tau_max) on a grid of a fifth of a decade (tau_min
    from a tenth of the first tau to the last, tau_max / tau_min from 10^0.2 to 10^5 times the
    curve's span) the model N^2/tau + B^2 f(tau) + K^2 tau/3 is linear in N^2, B^2, K^2: their
    non-negative least squares on the relative variance misfit, weighted by the degrees of freedom
    (the log misfit to first order), is solved exactly; the pair of smallest misfit wins.  Ends
    hidden under the white or random-walk slopes are not determined by the curve: any of the
    equally good pairs is returned.  Intervals: the 68 % spread of N, B, K from the Jacobian of the
    log misfit at the solution."""
    from scipy.optimize import nnls

    tau, obs, w = curve.tau_s, curve.adev ** 2, np.sqrt(2.0 * curve.edf)
    step = 1.0 / FLAT_GRID_PER_DECADE
    lows = 10.0 ** np.arange(math.log10(tau[0] / 10.0), math.log10(tau[-1]) + 1e-9, step)
    span = math.log10(tau[-1] / tau[0])
    ratios = 10.0 ** np.arange(step, span + 5.0 + 1e-9, step)
    rows = (w / obs)[:, None]
    white, walk = 1.0 / tau, tau / 3.0 if with_rrw else np.zeros_like(tau)
    best = None
    for ratio in ratios:
        for lo in lows:
            flat = flicker_avar(tau, 1.0, lo, lo * ratio)
            a = rows * np.column_stack([white, flat, walk])
            coef, _ = nnls(a, w)
            cost = float(np.sum((a @ coef - w) ** 2))
            if best is None or cost < best[0]:
                best = (cost, coef, lo, lo * ratio, flat)
    _, (n2, b2, k2), lo, hi, flat = best
    terms = np.column_stack([n2 * white, b2 * flat, k2 * walk])
    model = terms.sum(axis=1)
    jac = -w[:, None] * terms / model[:, None]                  # d(w log sigma_model)/d(log N, log B, log K)
    values = np.sqrt([n2, b2, k2])
    ci = {}
    free = values > 0
    if np.any(free):
        sd = np.sqrt(np.clip(np.diag(np.linalg.pinv(jac[:, free].T @ jac[:, free])), 0.0, None))
        for name, v, e in zip(np.array(["arw", "instability", "rrw"])[free], values[free], sd):
            ci[str(name)] = (float(v * math.exp(-e)), float(v * math.exp(min(e, 700.0))))
    rms = float(np.sqrt(np.mean((0.5 * np.log(obs / np.maximum(model, 1e-300 * obs))) ** 2)))
    return FlickerFit(float(values[0]), float(values[1]), float(lo), float(hi), float(values[2]), ci, rms)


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
    k = terms["K"].visible
    return Identification(curve, terms, fit_model(curve, arw0, k), fit_flicker(curve, k))


__all__ = ["Term", "AllanCurve", "ModelFit", "FlickerFit", "Identification", "identify", "allan_curve", "model_avar",
           "flicker_avar", "fit_model", "fit_flicker", "tau_grid", "FLAT_FACTOR"]
