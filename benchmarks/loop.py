"""The closed loop's speed on a scenario: real-time factor and time per tick by stage.

Baseline measured in the same run: the bare plant (robot.step on the same commands for the
same number of ticks), so the ratio shows what the rest of the loop costs.

    .venv/bin/python benchmarks/loop.py [SCENARIO] [--duration S]
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from wmr_sense.sim.loop import run_loop
from wmr_sense.sim.scenario import load_scenario

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("scenario", nargs="?", default=str(ROOT / "scenarios/default.yaml"))
    ap.add_argument("--duration", type=float, default=60.0)
    args = ap.parse_args()
    sc = load_scenario(args.scenario, {"duration_s": args.duration})
    run_loop(load_scenario(args.scenario, {"duration_s": 1.0}))     # warm caches
    res = run_loop(sc)
    ticks = sc.n_ticks
    sig = res.log.signals()
    u = np.stack([sig[f"u_{n}"] for n in sc.robot.input_names], axis=1)
    per_log = max(1, ticks // max(1, len(u) - 1))
    state = sc.start_state.copy()
    dt = sc.base_ns / 1e9
    t0 = time.perf_counter()
    for k in range(ticks):
        state = sc.robot.step(state, u[min(k // per_log, len(u) - 1)], dt)
    bare = time.perf_counter() - t0
    print(f"scenario {sc.spec.name}: {res.sim_time_s:.0f} s simulated, {ticks} ticks, "
          f"{len(sc.sensors)} sensors, estimator {sc.estimator.type_name}")
    print(f"wall time {res.wall_time_s:.2f} s -> real-time factor {res.sim_time_s / res.wall_time_s:.1f}")
    print("time per tick by stage (us):")
    for stage, secs in res.stage_time_s.items():
        print(f"  {stage:10s} {1e6 * secs / ticks:9.1f}")
    print(f"bare plant baseline: {1e6 * bare / ticks:.1f} us/tick; full loop / bare plant = "
          f"{res.wall_time_s / bare:.1f}x")


if __name__ == "__main__":
    main()
