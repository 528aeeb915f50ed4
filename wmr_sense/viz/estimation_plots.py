"""Estimation figures (PNG): the trajectory with covariance ellipses, errors against time with
their +-3 sigma bounds, and NEES / NIS with their 95 % chi-square bands.

Every function takes the run log's signal columns (``true_*``, ``est_*``, ``est_cov_*`` or
``est_var_*``) and, for NIS, the ``(t, UpdateReport)`` list; it writes one PNG and returns its path.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.patches import Ellipse

from ..estimators.metrics import chi2_band, covariances_from_signals, nees, pose_errors
from . import style
from .scale import length_text, magnification
from .style import ROLE, plt



def _arrays(signals):
    truth = np.stack([signals[f"true_{c}"] for c in ("x", "y", "phi")], axis=1)
    est = np.stack([signals[f"est_{c}"] for c in ("x", "y", "phi")], axis=1)
    P, _ = covariances_from_signals(signals)
    return np.asarray(signals["time_s"]), truth, est, P


def covariance_ellipse(mean, cov, n_sigma: float = 2.0, **kw) -> Ellipse:
    """The n-sigma ellipse of a 2x2 covariance (axes from its eigen-decomposition)."""
    vals, vecs = np.linalg.eigh(np.asarray(cov, dtype=float))
    vals = np.maximum(vals, 0.0)
    angle = np.degrees(np.arctan2(vecs[1, 1], vecs[0, 1]))
    return Ellipse(mean, 2 * n_sigma * np.sqrt(vals[1]), 2 * n_sigma * np.sqrt(vals[0]), angle=angle, **kw)


def plot_trajectory_with_ellipses(path, signals, world=None, every_s: float = 2.0, n_sigma: float = 2.0,
                                  title: str = "", fmt: str | None = None) -> Path:
    """The paths with the estimate's n-sigma position ellipses every ``every_s`` seconds, drawn
    magnified so that they are visible; the magnification and the ellipses' true size (median
    semi-major axis) are in the legend."""
    t, truth, est, P = _arrays(signals)
    fig, ax = plt.subplots(figsize=(8, 6))
    if world is not None:
        from .trajectory import draw_world
        draw_world(ax, world)
    ax.plot(truth[:, 0], truth[:, 1], "-", color=ROLE["truth"], lw=1.4, label="truth")
    ax.plot(est[:, 0], est[:, 1], "-", color=ROLE["estimate"], lw=1.0, label="estimate")
    picks, last = [], -np.inf
    for k in range(len(t)):
        if t[k] - last >= every_s and np.all(np.isfinite(P[k, :2, :2])):
            picks.append(k)
            last = t[k]
    semi = np.array([n_sigma * np.sqrt(max(np.linalg.eigvalsh(P[k, :2, :2])[-1], 0.0)) for k in picks])
    pad = 1.0
    lo = np.minimum(truth[:, :2].min(0), est[:, :2].min(0)) - pad
    hi = np.maximum(truth[:, :2].max(0), est[:, :2].max(0)) + pad
    mag = magnification(semi, float(np.max(hi - lo)))
    for k in picks:
        ax.add_patch(covariance_ellipse(est[k, :2], P[k, :2, :2] * mag**2, n_sigma, fill=False,
                                        color=ROLE["ellipse"], lw=0.9))
    size = f"median semi-major axis {length_text(float(np.median(semi)))}" if len(semi) else "none finite"
    scale = f" drawn x{mag}" if mag > 1 else " at true size"
    ax.plot([], [], color=ROLE["ellipse"], lw=0.9, label=f"{n_sigma:g}$\\sigma$ ellipse every {every_s:g} s,"
                                                         f"{scale} ({size})")
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_xlabel("$x$ (m)")
    ax.set_ylabel("$y$ (m)")
    ax.set_title(f"trajectory and covariance: {title}" if title else "trajectory and covariance")
    ax.legend(loc="best")
    return _save(fig, path, fmt)


def plot_errors(path, signals, title: str = "", fmt: str | None = None) -> Path:
    """x, y and heading errors of the estimate with the filter's +-3 sigma bounds."""
    t, truth, est, P = _arrays(signals)
    e = pose_errors(truth, est)
    fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    for i, (ax, label) in enumerate(zip(axes, ("$x$ error (m)", "$y$ error (m)", r"$\phi$ error (rad)"))):
        s = 3.0 * np.sqrt(np.maximum(P[:, i, i], 0.0))
        ax.fill_between(t, -s, s, color=ROLE["bound"], alpha=0.2, lw=0, label=r"$\pm 3\sigma$ of the filter")
        ax.plot(t, e[:, i], color=ROLE["estimate"], lw=0.9, label="estimate - truth")
        ax.set_ylabel(label)
    axes[0].legend(loc="upper right")
    axes[0].set_title(f"estimation errors: {title}" if title else "estimation errors")
    axes[-1].set_xlabel("$t$ (s)")
    fig.align_ylabels(axes)
    return _save(fig, path, fmt)


def plot_nees_nis(path, signals, updates=(), probability: float = 0.95, title: str = "",
                  fmt: str | None = None) -> Path:
    """NEES over time with the chi-square(3) band; NIS per sensor with the band of its dimension."""
    t, truth, est, P = _arrays(signals)
    v = nees(pose_errors(truth, est), P)
    sensors = sorted({rep.sensor for _, rep in updates if rep.nis is not None})
    fig, axes = plt.subplots(1 + len(sensors), 1, figsize=(8, 1.2 + 2.0 * (1 + len(sensors))), sharex=True,
                             squeeze=False)
    axes = axes[:, 0]
    lo, hi = chi2_band(3, probability)
    axes[0].semilogy(t, np.maximum(v, 1e-6), lw=0.8, color=ROLE["estimate"], label="pose NEES")
    axes[0].axhspan(lo, hi, color=ROLE["band"], alpha=0.2, label=f"{probability:.0%} $\\chi^2$ band, 3 dof")
    axes[0].set_ylabel("NEES (-)")
    axes[0].legend(loc="upper right")
    axes[0].set_title(f"consistency: {title}" if title else "consistency")
    for ax, name in zip(axes[1:], sensors):
        pts = [(tt, rep.nis, rep.dim, rep.accepted) for tt, rep in updates if rep.sensor == name and rep.nis is not None]
        tt, nis_v, dims, ok = (np.array(c) for c in zip(*pts))
        ax.semilogy(tt[ok], np.maximum(nis_v[ok], 1e-6), ".", ms=2, color=ROLE["estimate"], label="accepted")
        if (~ok).any():
            ax.semilogy(tt[~ok], nis_v[~ok], "x", ms=4, color=ROLE["rejected"], label="rejected by the gate")
        dim = int(np.round(np.median(dims)))
        blo, bhi = chi2_band(dim, probability)
        ax.axhspan(blo, bhi, color=ROLE["band"], alpha=0.2, label=f"{probability:.0%} $\\chi^2$ band, {dim} dof")
        ax.set_ylabel(f"NIS {name} (-)")
        ax.legend(loc="upper right")
    axes[-1].set_xlabel("$t$ (s)")
    return _save(fig, path, fmt)


def write_estimation_plots(folder, signals, updates=(), world=None, title: str = "",
                           fmt: str = "png") -> list[Path]:
    """All three figures into ``folder``: estimate_trajectory, estimate_errors and
    estimate_consistency (``.png``, ``.svg`` or ``.pdf`` by ``fmt``)."""
    folder = Path(folder)
    return [plot_trajectory_with_ellipses(folder / "estimate_trajectory.png", signals, world, title=title, fmt=fmt),
            plot_errors(folder / "estimate_errors.png", signals, title=title, fmt=fmt),
            plot_nees_nis(folder / "estimate_consistency.png", signals, updates, title=title, fmt=fmt)]


def _save(fig, path, fmt) -> Path:
    fig.tight_layout()
    return style.save(fig, path, fmt)
