"""Figures of an identification: the Allan plot with its fitted asymptotes, the range-noise plot."""
from __future__ import annotations

import math

import numpy as np

from .allan import FLAT_FACTOR, Identification, flicker_avar, model_avar
from .units import fmt_term


def allan_figure(idn: Identification, title: str, unit: str = "rad/s"):
    """Log-log Allan deviation with its 68 % band, each visible term's asymptote (labelled with
    its value) and the noise-library model fitted to the whole curve."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    c = idn.curve
    fig, ax = plt.subplots(figsize=(7.5, 5.2), dpi=110)
    ax.fill_between(c.tau_s, c.lo, c.hi, color="C0", alpha=0.25, lw=0, label="68 % confidence")
    ax.loglog(c.tau_s, c.adev, "o", ms=3, color="C0", label="overlapping Allan deviation")
    tau = np.geomspace(c.tau_s[0], c.tau_s[-1], 200)
    t = idn.terms
    if t["Q"].visible:
        ax.loglog(tau, math.sqrt(3.0) * t["Q"].value / tau, ":", color="C4", label=f"slope -1: {fmt_term(t['Q'], unit)}")
    if t["N"].visible:
        ax.loglog(tau, t["N"].value / np.sqrt(tau), "--", color="C1", label=f"slope -1/2: {fmt_term(t['N'], unit)}")
        ax.plot([1.0], [t["N"].value], "s", color="C1", ms=6)
    if t["B"].visible:
        ax.loglog(tau, np.full_like(tau, FLAT_FACTOR * t["B"].value), "--", color="C2",
                  label=f"flat 0.664 B: {fmt_term(t['B'], unit)}")
        ax.plot([t["B"].tau_s], [FLAT_FACTOR * t["B"].value], "s", color="C2", ms=6)
    if t["K"].visible:
        ax.loglog(tau, t["K"].value * np.sqrt(tau / 3.0), "--", color="C3", label=f"slope +1/2: {fmt_term(t['K'], unit)}")
        ax.plot([3.0], [t["K"].value], "s", color="C3", ms=6)
    f, fl = idn.fit, idn.flicker
    best = {"flicker": " (spec)", "gauss_markov": ""}[idn.form]
    ax.loglog(tau, np.sqrt(fl.arw ** 2 / tau + flicker_avar(tau, fl.instability, fl.tau_min_s, fl.tau_max_s)
                           + fl.rrw ** 2 * tau / 3.0), "-", color="k", lw=1.4,
              label=f"fit: white + bias instability (flat {fl.tau_min_s:.3g}-{fl.tau_max_s:.3g} s)"
                    + (" + random walk" if fl.rrw > 0 else "") + best)
    ax.loglog(tau, np.sqrt(model_avar(tau, f.arw, f.gm_sigma, f.gm_tau_s, f.rrw)), "-.", color="0.45", lw=1.1,
              label=f"fit: white + Gauss-Markov (tau_c {f.gm_tau_s:.3g} s)" + (" + random walk" if f.rrw > 0 else "")
                    + ("" if best else " (spec)"))
    lo, hi = float(np.min(c.lo)), float(np.max(c.hi))
    ax.set_ylim(lo / 2.0, hi * 2.0)
    ax.set_xlabel("averaging time tau (s)")
    ax.set_ylabel(f"Allan deviation sigma(tau) ({unit})")
    ax.set_title(title, fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7.5, loc="best")
    fig.tight_layout()
    return fig


def range_figure(fit, title: str):
    """Bias and sigma of the readings against the true distance, with the fitted sigma(d) and the
    dropout rate against incidence where the log gives it."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    has_inc = fit.dropout is not None and len(fit.dropout) > 1
    fig, axes = plt.subplots(1, 3 if has_inc else 2, figsize=(12 if has_inc else 9, 4.2), dpi=110)
    d = np.array([r.distance_m for r in fit.rows])
    ax = axes[0]
    ax.errorbar(d, [1e3 * r.bias_m for r in fit.rows], yerr=[1e3 * r.sigma_m / math.sqrt(max(r.n, 1)) for r in fit.rows],
                fmt="o", label="mean reading - distance")
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xlabel("true distance d (m)")
    ax.set_ylabel("bias (mm)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    ax = axes[1]
    ax.errorbar(d, [1e3 * r.sigma_m for r in fit.rows], yerr=[1e3 * r.sigma_m / math.sqrt(2 * max(r.n - 1, 1)) for r in fit.rows],
                fmt="o", label="std of the readings")
    dd = np.linspace(0.0, d.max() * 1.05, 100)
    ax.plot(dd, 1e3 * fit.sigma_at(dd), "-", color="k",
            label=f"fit: white {1e3 * fit.white_m:.3g} mm, {100 * fit.sigma_fraction:.3g} % of d, "
                  f"resolution {1e3 * fit.resolution_m:.3g} mm" if fit.resolution_m else
                  f"fit: white {1e3 * fit.white_m:.3g} mm, {100 * fit.sigma_fraction:.3g} % of d")
    ax.set_xlabel("true distance d (m)")
    ax.set_ylabel("sigma (mm)")
    ax.set_ylim(bottom=0.0)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    if has_inc:
        ax = axes[2]
        inc = [r[0] for r in fit.dropout]
        ax.plot(inc, [100 * r[1] for r in fit.dropout], "o-", label="share of readings without a return")
        ax.set_xlabel("incidence angle (deg)")
        ax.set_ylabel("dropout (%)")
        ax.set_ylim(-2, 102)
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def compass_figure(fit, title: str, zone_d=None, zone_e=None):
    """Mean error and spread against the true heading with the harmonic fit; the zone's deflection
    against the distance from its centre where a zone was fitted."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    has_zone = fit.zone is not None and zone_d is not None
    fig, axes = plt.subplots(1, 2 if has_zone else 1, figsize=(11 if has_zone else 6.5, 4.2), dpi=110, squeeze=False)
    ax = axes[0, 0]
    h = np.array([r[0] for r in fit.headings])
    ax.errorbar(h, [r[2] for r in fit.headings], yerr=[r[3] for r in fit.headings], fmt="o", ms=3,
                label="mean error +- std at each heading")
    if fit.harmonics_deg:
        c = fit.harmonics_deg
        hh = np.linspace(h.min(), h.max(), 300)
        r = np.radians(hh)
        ax.plot(hh, c["mean"] + c["cos1"] * np.cos(r) + c["sin1"] * np.sin(r) + c["cos2"] * np.cos(2 * r)
                + c["sin2"] * np.sin(2 * r), "k-", label="1st + 2nd harmonic fit (hard / soft iron)")
    res = f", resolution {fit.resolution_deg:.3g} deg" if fit.resolution_deg else ""
    ax.set_title(f"noise sigma {fit.noise_sigma_deg:.3g} deg{res}", fontsize=9)
    ax.set_xlabel("true heading (deg)")
    ax.set_ylabel("reading - true heading (deg)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    if has_zone:
        ax = axes[0, 1]
        z = fit.zone
        ax.plot(zone_d, zone_e, ".", ms=2, alpha=0.4, label="reading errors")
        dd = np.linspace(0.0, float(np.max(zone_d)), 300)
        ax.plot(dd, z["offset_deg"] - z["deflection_deg"] * np.where(dd < z["radius_m"], (1 - (dd / z["radius_m"]) ** 2) ** 2, 0.0),
                "k-", label=f"fit: D = {z['deflection_deg']:.3g} deg, r = {z['radius_m']:.3g} m")
        ax.set_xlabel("distance from the zone centre (m)")
        ax.set_ylabel("reading - true heading (deg)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def encoder_figure(wheels, title: str):
    """Variance of the travel error over windows of L metres against L, per wheel, with the fitted
    slip^2 L + q^2/6."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.5, 4.2), dpi=110)
    for i, w in enumerate(wheels):
        L = np.array([x[0] for x in w.windows])
        v = np.array([x[1] for x in w.windows])
        ax.loglog(L, 1e6 * v, "o", color=f"C{i}", label=f"{w.name}: error variance over windows of L")
        ll = np.geomspace(L.min(), L.max(), 100)
        ax.loglog(ll, 1e6 * (w.intercept_m2 + w.slip_m_per_sqrt_m ** 2 * ll), "-", color=f"C{i}",
                  label=f"{w.name}: slip {1e3 * w.slip_m_per_sqrt_m:.3g} mm/sqrt(m), one count {1e3 * w.resolution_m:.3g} mm")
    ax.set_xlabel("window of travel L (m)")
    ax.set_ylabel("variance of the travel error (mm^2)")
    ax.set_title(f"{title}: wheel encoders", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7.5)
    fig.tight_layout()
    return fig


__all__ = ["allan_figure", "range_figure", "compass_figure", "encoder_figure"]
