#!/usr/bin/env python
"""The project's main job at full size: a Monte-Carlo study of the default scenario (EKF-fed
tracking, 60 s simulated per trial), on 1 and then 2 local workers, in the same run.  Prints
trials per minute (end to end, and steady: after each worker's first trial), the 2-worker /
1-worker scaling, the extrapolated time for 1000 trials on 2 workers (target <= 10 min), and the
steal share and load during each run.

The study runs as shipped: its trials simulate the sensors the EKF reads (the sonar ring and the
laser, which it does not read, are left out; docs/studies.md, "Only the sensors a trial reads").
``--versus-simulate`` also runs the same study with ``unread_sensors: simulate`` (every sensor)
in the same rounds and prints the rates against it, and checks that both gave the same metrics.

Each configuration runs the whole study (validation, store, runner, no report) in a fresh
process, as ``wmr-sense study`` does (``benchmarks/study.py`` measures the same way).

    python benchmarks/default_study.py [--trials 40] [--duration 60] [--repeats 1] [--versus-simulate]
"""
from __future__ import annotations

import argparse
import os
import tempfile
from pathlib import Path

import yaml

from study import measure
from wmr_sense.config import PROJECT_ROOT
from wmr_sense.studies import Store


def study_file(folder: Path, trials: int, duration: float, unread_sensors: str = "skip") -> Path:
    """``trials`` seeded trials of the default scenario as shipped (one grid point)."""
    data = {"name": "default-study", "scenario": str(PROJECT_ROOT / "scenarios" / "default.yaml"), "seed": 1,
            "trials_per_point": trials, "overrides": {"duration_s": duration},
            "metrics": ["position_rmse_m", "tracking_rms_m", "nees_mean"], "unread_sensors": unread_sensors}
    path = folder / f"default_study_{unread_sensors}.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def stored_metrics(out: Path) -> dict:
    with Store.read(out / "study.sqlite") as store:
        return {r["key"]: r["metrics"] for r in store.trials()}


def print_table(title: str, rows: list[dict], duration: float) -> None:
    print(title)
    print(f"{'workers':>7} {'wall s':>7} {'trials/min':>10} {'steady/min':>10} {'1st trial s':>11} "
          f"{'later s':>8} {'cpu/trial s':>11} {'real-time x':>11} {'load':>5} {'steal':>6}")
    for r in rows:
        print(f"{r['workers']:7d} {r['wall_s']:7.1f} {r['end_to_end_per_min']:10.1f} {r['steady_per_min']:10.1f} "
              f"{r['first_trial_s']:11.2f} {r['later_trial_s']:8.2f} {r['cpu_per_trial_s']:11.2f} "
              f"{duration / r['later_trial_s']:11.1f} {r['load']:5.1f} {100 * r['steal']:5.1f}%")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=40)
    ap.add_argument("--duration", type=float, default=60.0, help="simulated seconds per trial")
    ap.add_argument("--repeats", type=int, default=1, help="runs of each configuration (round robin); best shown")
    ap.add_argument("--versus-simulate", action="store_true",
                    help="also run the study with every sensor simulated (unread_sensors: simulate)")
    args = ap.parse_args()
    modes = ("skip", "simulate") if args.versus_simulate else ("skip",)
    with tempfile.TemporaryDirectory(prefix="wmr-default-study-") as tmp:
        folder = Path(tmp)
        paths = {m: study_file(folder, args.trials, args.duration, m) for m in modes}
        best: dict = {}
        metrics: dict = {}
        for rep in range(args.repeats):
            for mode in modes:
                for name in ("pool-1", "pool-2"):
                    out = folder / f"r{rep}-{mode}"
                    r = measure(name, paths[mode], out)
                    metrics[(mode, name, rep)] = stored_metrics(out / name)
                    if (mode, name) not in best or r["end_to_end_per_min"] > best[mode, name]["end_to_end_per_min"]:
                        best[mode, name] = r
    print(f"{args.trials} trials of the default scenario, {args.duration:g} s simulated each; "
          f"{os.cpu_count()} cores")
    one, two = best["skip", "pool-1"], best["skip", "pool-2"]
    print_table("as shipped (unread sensors skipped):", [one, two], args.duration)
    print(f"2 workers / 1 worker: steady {two['steady_per_min'] / one['steady_per_min']:.2f}x, "
          f"end to end {two['end_to_end_per_min'] / one['end_to_end_per_min']:.2f}x (target >= 1.8x, quiet host)")
    startup = two["first_trial_s"] - two["later_trial_s"]
    minutes = 1000 / two["steady_per_min"] + startup / 60
    print(f"1000 trials on 2 workers: {minutes:.1f} min extrapolated from the steady rate plus one start-up "
          f"({startup:.1f} s) (target <= 10 min)")
    if args.versus_simulate:
        full1, full2 = best["simulate", "pool-1"], best["simulate", "pool-2"]
        print_table("every sensor simulated (unread_sensors: simulate):", [full1, full2], args.duration)
        for w, lean, full in ((1, one, full1), (2, two, full2)):
            print(f"{w} worker(s): skipping unread sensors gives {lean['steady_per_min'] / full['steady_per_min']:.2f}x "
                  f"the steady rate, {full['cpu_per_trial_s'] / lean['cpu_per_trial_s']:.2f}x less CPU per trial")
        same = len({repr(sorted(v.items())) for v in metrics.values()}) == 1
        print(f"metrics of every trial identical in all runs: {'yes' if same else 'NO'}")


if __name__ == "__main__":
    main()
