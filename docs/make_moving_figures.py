#!/usr/bin/env python
"""Redraw the moving-leader figure of docs/controllers.md and docs/scenarios.md: two robots of
scenarios/vision_leader_moving.yaml (book 9.5.3 / 13.7), stepped with the library so that the
follower's leader-speed estimate can be read at every frame.

    python docs/make_moving_figures.py          # writes docs/img/vision_leader_moving.png
"""
from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
from wmr_sense.sim.loop import Simulation  # noqa: E402
from wmr_sense.sim.scenario import load_scenario  # noqa: E402

PATTERN_X = -0.2415      # the pattern's plane in the leader's frame (m)


def main() -> None:
    sc = load_scenario(ROOT / "scenarios" / "vision_leader_moving.yaml")
    sim = Simulation(sc)
    steps = int(round(0.1 * sc.spec.physics_rate_hz))          # one camera frame (10 Hz)
    t_est, v0 = [], []
    while not sim.done:
        sim.step(steps)
        t_est.append(sim.t)
        v0.append(sc.controller.v0_hat)
    res = sim.result()
    me, lead = res.log.signals(), res.others["leader"].log.signals()
    frames = [m for m in res.log.measurements if m.valid]
    t = np.array([m.time_s for m in frames])
    f = np.array([np.asarray(m.value, dtype=float) for m in frames])
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.0))
    a = ax[0]
    a.plot(lead["true_x"], lead["true_y"], label="leader path (truth)")
    a.plot(me["true_x"], me["true_y"], label="follower path (truth)")
    for k in np.flatnonzero(np.isclose(me["time_s"] % 5.0, 0.0)):
        px = lead["true_x"][k] + PATTERN_X * np.cos(lead["true_phi"][k])
        py = lead["true_y"][k] + PATTERN_X * np.sin(lead["true_phi"][k])
        a.plot([me["true_x"][k], px], [me["true_y"][k], py], color="0.4", lw=0.8,
               marker=".", label="camera to pattern, every 5 s" if k == 0 else None)
    a.plot(me["true_x"][0], me["true_y"][0], "o", label="follower start")
    a.set_xlabel("x (m)")
    a.set_ylabel("y (m, stretched 10x)")
    a.set_ylim(-2.2, -1.9)
    a.set_title("9.5.3: follower behind a moving leader")
    a.grid(alpha=0.3)
    a.legend(loc="upper left", fontsize=8)
    a = ax[1]
    a.plot(t, f[:, 0], label="l (m), from the images")
    a.plot(t, f[:, 1], label="varphi (rad)")
    a.plot(t, f[:, 2], label="phi (rad)", alpha=0.7)
    a.axhline(0.5, color="k", lw=0.8, ls="--", label="l_d = 0.5 m")
    a.axhline(0.0, color="k", lw=0.8, ls=":", label="varphi_d = 0")
    a.set_xlabel("time (s)")
    a.set_ylabel("pattern feature")
    a.set_title("four-mark pattern features (9.59)-(9.61)")
    a.grid(alpha=0.3)
    a.legend(loc="upper right", fontsize=8)
    a = ax[2]
    speed = np.hypot(np.gradient(lead["true_x"], lead["time_s"]), np.gradient(lead["true_y"], lead["time_s"]))
    a.plot(lead["time_s"], speed, label="leader speed (truth)")
    a.plot(t_est, v0, label="follower's estimate v0_hat (9.66)")
    a.set_xlabel("time (s)")
    a.set_ylabel("speed (m/s)")
    a.set_title("leader speed and its estimate")
    a.grid(alpha=0.3)
    a.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    out = ROOT / "docs" / "img" / "vision_leader_moving.png"
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
