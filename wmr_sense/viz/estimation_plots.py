"""Estimation figures (PNG): the trajectory with covariance ellipses, errors against time with
their +-3 sigma bounds, and NEES / NIS with their 95 % chi-square bands.

Every function takes the run log's signal columns (``true_*``, ``est_*``, ``est_cov_*`` or
``est_var_*``) and, for NIS, the ``(t, UpdateReport)`` list; it writes one PNG and returns its path.
"""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Ellipse  # noqa: E402

from ..estimators.metrics import chi2_band, covariances_from_signals, nees, pose_errors  # noqa: E402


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
                                  title: str = "") -> Path:
    t, truth, est, P = _arrays(signals)
    fig, ax = plt.subplots(figsize=(8, 6), dpi=110)
    if world is not None:
        from .trajectory import draw_world
        draw_world(ax, world)
    ax.plot(truth[:, 0], truth[:, 1], "-", color="tab:blue", lw=1.4, label="truth")
    ax.plot(est[:, 0], est[:, 1], "-", color="tab:orange", lw=1.0, label="estimate")
    last = -np.inf
    for k in range(len(t)):
        if t[k] - last >= every_s and np.all(np.isfinite(P[k, :2, :2])):
            ax.add_patch(covariance_ellipse(est[k, :2], P[k, :2, :2], n_sigma, fill=False, color="tab:red", lw=0.8))
            last = t[k]
    ax.plot([], [], color="tab:red", lw=0.8, label=f"{n_sigma:g}-sigma ellipse")
    pad = 1.0
    ax.set_xlim(min(truth[:, 0].min(), est[:, 0].min()) - pad, max(truth[:, 0].max(), est[:, 0].max()) + pad)
    ax.set_ylim(min(truth[:, 1].min(), est[:, 1].min()) - pad, max(truth[:, 1].max(), est[:, 1].max()) + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title or "trajectory and covariance")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return _save(fig, path)


def plot_errors(path, signals, title: str = "") -> Path:
    """x, y and heading errors with the filter's +-3 sigma bounds."""
    t, truth, est, P = _arrays(signals)
    e = pose_errors(truth, est)
    fig, axes = plt.subplots(3, 1, figsize=(8, 7), dpi=110, sharex=True)
    for i, (ax, name, unit) in enumerate(zip(axes, ("x", "y", "heading"), ("m", "m", "deg"))):
        scale = np.degrees(1.0) if i == 2 else 1.0
        s = 3.0 * np.sqrt(np.maximum(P[:, i, i], 0.0)) * scale
        ax.fill_between(t, -s, s, color="tab:red", alpha=0.15, label="+-3 sigma")
        ax.plot(t, e[:, i] * scale, color="tab:blue", lw=0.9, label="error")
        ax.set_ylabel(f"{name} ({unit})")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, loc="upper right")
    axes[0].set_title(title or "estimation errors")
    axes[-1].set_xlabel("t (s)")
    return _save(fig, path)


def plot_nees_nis(path, signals, updates=(), probability: float = 0.95, title: str = "") -> Path:
    """NEES over time with the chi-square(3) band; NIS per sensor with the band of its dimension."""
    t, truth, est, P = _arrays(signals)
    v = nees(pose_errors(truth, est), P)
    sensors = sorted({rep.sensor for _, rep in updates if rep.nis is not None})
    fig, axes = plt.subplots(1 + len(sensors), 1, figsize=(8, 2.6 * (1 + len(sensors))), dpi=110, sharex=True,
                             squeeze=False)
    axes = axes[:, 0]
    lo, hi = chi2_band(3, probability)
    axes[0].semilogy(t, np.maximum(v, 1e-6), lw=0.8, color="tab:blue", label="NEES")
    axes[0].axhspan(lo, hi, color="tab:green", alpha=0.15, label=f"{probability:.0%} band, 3 dof")
    axes[0].set_ylabel("NEES")
    axes[0].legend(fontsize=8, loc="upper right")
    axes[0].set_title(title or "consistency")
    for ax, name in zip(axes[1:], sensors):
        pts = [(tt, rep.nis, rep.dim, rep.accepted) for tt, rep in updates if rep.sensor == name and rep.nis is not None]
        tt, nis_v, dims, ok = (np.array(c) for c in zip(*pts))
        ax.semilogy(tt[ok], np.maximum(nis_v[ok], 1e-6), ".", ms=2, color="tab:blue", label="accepted")
        if (~ok).any():
            ax.semilogy(tt[~ok], nis_v[~ok], "x", ms=4, color="tab:red", label="rejected by the gate")
        dim = int(np.round(np.median(dims)))
        blo, bhi = chi2_band(dim, probability)
        ax.axhspan(blo, bhi, color="tab:green", alpha=0.15, label=f"{probability:.0%} band, {dim} dof")
        ax.set_ylabel(f"NIS {name}")
        ax.legend(fontsize=8, loc="upper right")
    axes[-1].set_xlabel("t (s)")
    return _save(fig, path)


def write_estimation_plots(folder, signals, updates=(), world=None, title: str = "") -> list[Path]:
    """All three figures into ``folder``: estimate_trajectory.png, estimate_errors.png, estimate_consistency.png."""
    folder = Path(folder)
    return [plot_trajectory_with_ellipses(folder / "estimate_trajectory.png", signals, world, title=title),
            plot_errors(folder / "estimate_errors.png", signals, title=title),
            plot_nees_nis(folder / "estimate_consistency.png", signals, updates, title=title)]


def _save(fig, path) -> Path:
    path = Path(path)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path
