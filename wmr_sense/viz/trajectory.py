"""``trajectory.png``: the world's footprint from above, the reference and the paths."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402


def draw_world(ax, world, z: float = 0.3) -> None:
    """World outline cut at height z, landmarks and beacons."""
    segs = world.section(z)
    ax.add_collection(LineCollection(segs, colors="0.35", linewidths=0.8))
    for lm in world.landmarks:
        ax.plot(lm.position[0], lm.position[1], "o", ms=4, color=lm.color, mec="k", mew=0.4)
    for b in world.beacons:
        ax.plot(b.position[0], b.position[1], "^", ms=5, color="tab:purple")


def plot_trajectory(path: Path, world, signals: dict, events: list, title: str, show_estimate: bool) -> Path:
    fig, ax = plt.subplots(figsize=(8, 6), dpi=110)
    draw_world(ax, world)
    ax.plot(signals["ref_x"], signals["ref_y"], "--", color="tab:green", lw=1.2, label="reference")
    ax.plot(signals["true_x"], signals["true_y"], "-", color="tab:blue", lw=1.5, label="true path")
    if show_estimate:
        ax.plot(signals["est_x"], signals["est_y"], "-", color="tab:orange", lw=1.0, label="estimate")
    ax.plot(signals["true_x"][:1], signals["true_y"][:1], "o", color="tab:blue", label="start")
    for ev in events:
        if ev["kind"] == "collision" and "pose" in ev:
            ax.plot(ev["pose"][0], ev["pose"][1], "rx", ms=10, mew=2, label="collision")
    ax.set_aspect("equal")
    ax.autoscale()
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title)
    ax.legend(loc="best", fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path
