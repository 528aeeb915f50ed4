#!/usr/bin/env python
"""The project's main job at full size: a Monte-Carlo study of the default scenario (EKF-fed
tracking with every shipped sensor, 60 s simulated per trial), on 1 and then 2 local workers,
in the same run.  Prints trials per minute (end to end, and steady: after each worker's first
trial), the 2-worker / 1-worker scaling, the extrapolated time for 1000 trials on 2 workers
(target <= 10 min), and the steal share and load during each run.

Each configuration runs the whole study (validation, store, runner, no report) in a fresh
process, as ``wmr-sense study`` does (``benchmarks/study.py`` measures the same way).

    python benchmarks/default_study.py [--trials 40] [--duration 60] [--repeats 1]
"""
from __future__ import annotations

import argparse
import os
import tempfile
from pathlib import Path

import yaml

from study import measure
from wmr_sense.config import PROJECT_ROOT


def study_file(folder: Path, trials: int, duration: float) -> Path:
    """``trials`` seeded trials of the default scenario as shipped (one grid point)."""
    data = {"name": "default-study", "scenario": str(PROJECT_ROOT / "scenarios" / "default.yaml"), "seed": 1,
            "trials_per_point": trials, "overrides": {"duration_s": duration},
            "metrics": ["position_rmse_m", "tracking_rms_m", "nees_mean"]}
    path = folder / "default_study.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=40)
    ap.add_argument("--duration", type=float, default=60.0, help="simulated seconds per trial")
    ap.add_argument("--repeats", type=int, default=1, help="runs of each configuration (round robin); best shown")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="wmr-default-study-") as tmp:
        folder = Path(tmp)
        path = study_file(folder, args.trials, args.duration)
        best: dict = {}
        for rep in range(args.repeats):
            for name in ("pool-1", "pool-2"):
                r = measure(name, path, folder / f"r{rep}")
                if name not in best or r["end_to_end_per_min"] > best[name]["end_to_end_per_min"]:
                    best[name] = r
    one, two = best["pool-1"], best["pool-2"]
    print(f"{args.trials} trials of the default scenario, {args.duration:g} s simulated each; "
          f"{os.cpu_count()} cores")
    print(f"{'workers':>7} {'wall s':>7} {'trials/min':>10} {'steady/min':>10} {'1st trial s':>11} "
          f"{'later s':>8} {'cpu/trial s':>11} {'real-time x':>11} {'load':>5} {'steal':>6}")
    for r in (one, two):
        print(f"{r['workers']:7d} {r['wall_s']:7.1f} {r['end_to_end_per_min']:10.1f} {r['steady_per_min']:10.1f} "
              f"{r['first_trial_s']:11.2f} {r['later_trial_s']:8.2f} {r['cpu_per_trial_s']:11.2f} "
              f"{args.duration / r['later_trial_s']:11.1f} {r['load']:5.1f} {100 * r['steal']:5.1f}%")
    print(f"2 workers / 1 worker: steady {two['steady_per_min'] / one['steady_per_min']:.2f}x, "
          f"end to end {two['end_to_end_per_min'] / one['end_to_end_per_min']:.2f}x (target >= 1.8x, quiet host)")
    startup = two["first_trial_s"] - two["later_trial_s"]
    minutes = 1000 / two["steady_per_min"] + startup / 60
    print(f"1000 trials on 2 workers: {minutes:.1f} min extrapolated from the steady rate plus one start-up "
          f"({startup:.1f} s) (target <= 10 min)")


if __name__ == "__main__":
    main()
