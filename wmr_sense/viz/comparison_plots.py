"""``compare``'s figures: RMS tracking error truth-fed against estimate-fed per controller
(comparison.png) and the tracked point's and the estimate's errors over time
(comparison_errors.png).  A controller has one colour in both figures and both panels; the
line style says truth-fed (dashed) or estimate-fed (solid)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from . import style
from .style import SeriesColours, plt


def plot_comparison(rows: list[dict], path: Path, what: str, fmt: str = "png") -> Path:
    colours = SeriesColours(r["controller"] for r in rows)
    x = np.arange(len(rows))
    fig, ax = plt.subplots(figsize=(max(5.5, 1.3 * len(rows)), 4))
    for i, r in enumerate(rows):
        c = colours[r["controller"]]
        ax.bar(i - 0.2, r["truth_rms_error_m"], 0.4, color=c, alpha=0.45, edgecolor=c, hatch="//",
               label="truth-fed" if i == 0 else None)
        ax.bar(i + 0.2, r["estimate_rms_error_m"], 0.4, color=c, edgecolor="k", lw=0.6,
               label="estimate-fed" if i == 0 else None)
    ax.set_xticks(x, [f"{r['controller']}\n({r['point']})" for r in rows], rotation=0 if len(rows) < 4 else 20)
    ax.set_ylabel("RMS tracking error (m)")
    ax.set_title(style.title("RMS tracking error, truth-fed and estimate-fed", what))
    ax.legend()
    ax.grid(axis="x", visible=False)
    fig.tight_layout()
    return style.save(fig, path, fmt)


def plot_errors_over_time(rows: list[dict], path: Path, what: str, fmt: str = "png") -> Path:
    colours = SeriesColours(r["controller"] for r in rows)
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True)
    for r in rows:
        c = colours[r["controller"]]
        for feedback, ls in (("truth", "--"), ("estimate", "-")):
            sig = r[f"{feedback}_signals"]
            ax1.plot(sig["time_s"], sig["tracking_error"], ls, color=c, lw=1.2,
                     label=f"{r['controller']} ({r['point']}), {feedback}-fed")
        sig = r["estimate_signals"]
        ax2.plot(sig["time_s"], np.hypot(sig["est_x"] - sig["true_x"], sig["est_y"] - sig["true_y"]),
                 color=c, lw=1.0, label=f"{r['controller']} (estimate-fed run)")
    ax1.set_ylabel("tracked point error (m)")
    ax1.set_title(style.title("tracking error of the tracked point", what))
    ax2.set_ylabel("position error of the estimate (m)")
    ax2.set_title("estimation error (estimate-fed runs)")
    ax2.set_xlabel("$t$ (s)")
    for ax in (ax1, ax2):
        ax.legend()
    fig.tight_layout()
    return style.save(fig, path, fmt)
