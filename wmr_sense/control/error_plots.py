"""The book's per-example figures from a run's logged signals: the tracking/parking errors in
the robot frame (x~_r, y~_r, phi~_r of (5.52), reference minus truth) and the commands over time
(Figs 13.1-13.7, 5.17).  The trajectory itself is the simulator's trajectory.png."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..geometry import wrap_angle


def robot_frame_errors(signals: dict) -> np.ndarray:
    """(N, 3) errors of the true pose against the reference, rotated into the robot frame."""
    phi = signals["true_phi"]
    dx, dy = signals["ref_x"] - signals["true_x"], signals["ref_y"] - signals["true_y"]
    c, s = np.cos(phi), np.sin(phi)
    return np.column_stack([c * dx + s * dy, -s * dx + c * dy, wrap_angle(signals["ref_phi"] - phi)])


def plot_errors(signals: dict, path: str | Path, title: str = "") -> Path:
    """Write errors.png: robot-frame errors (top) and every logged input u_* (bottom) vs time."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = signals["time_s"]
    err = robot_frame_errors(signals)
    fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(7, 6))
    for k, label in enumerate(("x~_r (m)", "y~_r (m)", "phi~_r (rad)")):
        ax1.plot(t, err[:, k], label=label)
    ax1.axhline(0.0, color="0.6", lw=0.8)
    ax1.set_ylabel("error")
    ax1.legend(loc="upper right")
    ax1.set_title(title)
    for name in sorted(k for k in signals if k.startswith("u_")):
        ax2.plot(t, signals[name], label=name[2:])
    ax2.set_xlabel("t (s)")
    ax2.set_ylabel("command")
    ax2.legend(loc="upper right")
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
