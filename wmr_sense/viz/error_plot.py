"""``errors.png``: the tracking errors in the robot frame (book (5.52): reference minus truth,
rotated into the robot frame; the book's Figs 13.1-13.7, 5.17) and every robot input over time,
each quantity on its own axis with its unit."""
from __future__ import annotations

from pathlib import Path

from ..sim.metrics import robot_frame_errors
from . import style
from .labels import input_label
from .style import ROLE, plt

ERRORS = ((r"$\tilde x_r$ (m)", "longitudinal"), (r"$\tilde y_r$ (m)", "lateral"),
          (r"$\tilde\phi_r$ (rad)", "heading"))


def plot_errors(signals: dict, path: str | Path, title: str = "", fmt: str | None = None) -> Path:
    t = signals["time_s"]
    err = robot_frame_errors(signals)
    inputs = sorted(k for k in signals if k.startswith("u_"))
    n = len(ERRORS) + len(inputs)
    fig, axes = plt.subplots(n, 1, sharex=True, figsize=(7.5, 1.5 * n + 0.8), squeeze=False)
    axes = axes[:, 0]
    for k, (ax, (label, what)) in enumerate(zip(axes, ERRORS)):
        ax.plot(t, err[:, k], color=ROLE["truth"], lw=1.0, label=f"{what} error")
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.set_ylabel(label)
        ax.legend(loc="upper right")
    for ax, name, colour in zip(axes[len(ERRORS):], inputs, style.CYCLE[1:] * 4):
        ax.plot(t, signals[name], color=colour, lw=1.0, label=f"command {name[2:]}")
        ax.set_ylabel(input_label(name[2:]))
        ax.legend(loc="upper right")
    axes[0].set_title(title or "tracking errors (robot frame) and commands")
    axes[-1].set_xlabel("$t$ (s)")
    fig.align_ylabels(axes)
    fig.tight_layout()
    return style.save(fig, path, fmt)
