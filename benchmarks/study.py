#!/usr/bin/env python
"""Study throughput: trials per minute of one small study with 1 and 2 local workers and through
a Dask LocalCluster of 2 workers, all in the same run (targets: 2 workers >= 1.7x one worker;
Dask within 10 % of the 2-worker pool).  Also a profile of a worker's first trial (imports,
world loading) against its later ones, the start-up that the per-worker caches remove.

Each configuration runs the whole study (validation, store, runner) into a fresh folder, in a
fresh process (so each pays its own worker start-up, as ``wmr-sense study`` does), in round robin
``--repeats`` times (the best run is shown: the machine may be shared); the steady rate counts
only the trials after each worker's first one, the end-to-end rate includes start-up.

    python benchmarks/study.py [--trials 16] [--duration 2.0] [--repeats 2] [--skip-dask]
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

import yaml

from machine import cpu_ticks, steal_share
from wmr_sense.config import PROJECT_ROOT
from wmr_sense.studies import Store

COLD_PROFILE = """
import time
t0 = time.perf_counter()
import wmr_sense.sim.run, wmr_sense.sim.scenario
t1 = time.perf_counter()
from wmr_sense.sim.scenario import load_scenario
from wmr_sense.sim.run import run_scenario
over = {over!r}
sc = load_scenario({scenario!r}, over)
t2 = time.perf_counter()
run_scenario(sc)
t3 = time.perf_counter()
sc = load_scenario({scenario!r}, dict(over, seed=2))
t4 = time.perf_counter()
run_scenario(sc)
t5 = time.perf_counter()
print(t1 - t0, t2 - t1, t3 - t2, t4 - t3, t5 - t4)
"""


def study_file(folder: Path, trials: int, duration: float) -> Path:
    data = {"name": "benchmark", "scenario": str(PROJECT_ROOT / "scenarios" / "default.yaml"), "seed": 1,
            "trials_per_point": trials // 2,
            "overrides": {"duration_s": duration, "sensors": {"encoders": {"spec": "sensors/encoders_pioneer.yaml"}},
                          "estimator": {"type": "odometry", "encoders": "encoders"}},
            "grid": {"controller.K_x": [0.8, 1.6]},
            "metrics": ["position_rmse_m", "tracking_rms_m"]}
    path = folder / "benchmark.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


RUN_ONE = """
import sys, time
from wmr_sense.studies import DaskRunner, LocalPool, run_study
runner = {runner}
t0 = time.perf_counter()
run_study({path!r}, {out!r}, runner, report=False, progress=False)
print(time.perf_counter() - t0)
"""
RUNNERS = {"pool-1": "LocalPool(1)", "pool-2": "LocalPool(2)", "dask-2": "DaskRunner(workers=2)"}


def measure(name: str, path: Path, folder: Path) -> dict:
    """Run the study on one runner in a fresh process, as ``wmr-sense study`` would: it pays its
    own start-up (fork server or LocalCluster, imports, worlds)."""
    out = folder / name
    out.parent.mkdir(parents=True, exist_ok=True)
    load0, ticks0 = os.getloadavg()[0], cpu_ticks()
    code = RUN_ONE.format(runner=RUNNERS[name], path=str(path), out=str(out))
    wall = float(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout)
    with Store.read(out / "study.sqlite") as store:
        rows = store.trials()
    by_worker = defaultdict(list)
    for r in rows:
        by_worker[r["worker"]].append(r)
    steady = [r for rs in by_worker.values() for r in sorted(rs, key=lambda r: r["started_at"])[1:]]
    last_end = max(r["finished_at"] for r in rows)
    t_first_done = {w: min(r["finished_at"] for r in rs) for w, rs in by_worker.items()}
    span = last_end - max(t_first_done.values())
    done_after = sum(1 for r in rows if r["finished_at"] > max(t_first_done.values()))
    first = [min(rs, key=lambda r: r["started_at"]) for rs in by_worker.values()]
    cpu = sum(r["cpu_time_s"] for r in steady) / len(steady) if steady else float("nan")
    return {"name": name, "trials": len(rows), "wall_s": wall, "load": (load0 + os.getloadavg()[0]) / 2,
            "steal": steal_share(ticks0, cpu_ticks()),
            "cpu_per_trial_s": cpu, "core_share": sum(r["cpu_time_s"] for r in rows) / (wall * len(by_worker)),
            "end_to_end_per_min": 60 * len(rows) / wall,
            "steady_per_min": 60 * done_after / span if span > 0 else float("nan"),
            "workers": len(by_worker),
            "first_trial_s": sum(r["finished_at"] - r["started_at"] for r in first) / len(first),
            "later_trial_s": (sum(r["finished_at"] - r["started_at"] for r in steady) / len(steady)) if steady else float("nan")}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=16, help="trials in the study (even)")
    ap.add_argument("--duration", type=float, default=2.0, help="simulated seconds per trial")
    ap.add_argument("--skip-dask", action="store_true")
    ap.add_argument("--repeats", type=int, default=2, help="runs of each runner (round robin); the best is shown")
    args = ap.parse_args()

    scenario = str(PROJECT_ROOT / "scenarios" / "default.yaml")
    over = {"duration_s": args.duration, "seed": 1, "sensors": {"encoders": {"spec": "sensors/encoders_pioneer.yaml"}},
            "estimator": {"type": "odometry", "encoders": "encoders"}}
    prof = subprocess.run([sys.executable, "-c", COLD_PROFILE.format(over=over, scenario=scenario)],
                          capture_output=True, text=True, check=True).stdout.split()
    imp, load1, run1, load2, run2 = map(float, prof)
    print(f"per-process start-up: imports {imp:.2f} s, first scenario load {load1:.2f} s (world + component "
          f"modules), first run {run1:.2f} s; cached: load {load2 * 1000:.0f} ms, run {run2:.2f} s")
    print(f"  -> start-up is {(imp + load1 + run1 - run2) / (load2 + run2):.1f} trials' worth per worker; "
          f"workers keep worlds and modules cached, and the pool's fork server preloads the simulator")

    with tempfile.TemporaryDirectory(prefix="wmr-study-bench-") as tmp:
        folder = Path(tmp)
        path = study_file(folder, args.trials, args.duration)
        configs = ["pool-1", "pool-2"] + ([] if args.skip_dask else ["dask-2"])
        best: dict = {}
        for rep in range(args.repeats):          # round robin, so load changes hit every runner alike
            for name in configs:
                r = measure(name, path, folder / f"r{rep}")
                if name not in best or r["end_to_end_per_min"] > best[name]["end_to_end_per_min"]:
                    best[name] = r
        results = [best[name] for name in configs]
    print(f"\n{args.trials} trials of {args.duration:g} s simulated each (default scenario + encoder dead reckoning)")
    print(f"{os.cpu_count()} cores; 'steal' is the share of the machine's CPU time the hypervisor gave to other "
          f"machines during the run (on a virtual machine two busy vCPUs may get less than two cores)")
    print(f"'load' is the 1-min load average during the run (other users' processes "
          f"included): with load above the core count the workers share the cores and rates drop")
    print(f"{'runner':8} {'workers':>7} {'wall s':>7} {'trials/min':>10} {'steady/min':>10} "
          f"{'1st trial s':>11} {'later s':>8} {'cpu/trial s':>11} {'core share':>10} {'load':>5} {'steal':>6}")
    for r in results:
        print(f"{r['name']:8} {r['workers']:7d} {r['wall_s']:7.1f} {r['end_to_end_per_min']:10.1f} "
              f"{r['steady_per_min']:10.1f} {r['first_trial_s']:11.2f} {r['later_trial_s']:8.2f} "
              f"{r['cpu_per_trial_s']:11.2f} {r['core_share']:10.2f} {r['load']:5.1f} {100 * r['steal']:5.1f}%")
    one, two = results[0], results[1]
    print(f"\nspeed-up 2 workers / 1 worker: steady {two['steady_per_min'] / one['steady_per_min']:.2f}x, "
          f"end-to-end {two['end_to_end_per_min'] / one['end_to_end_per_min']:.2f}x (target >= 1.7x)")
    if len(results) > 2:
        dask = results[2]
        print(f"Dask LocalCluster vs 2-worker pool: steady {dask['steady_per_min'] / two['steady_per_min']:.2f}x, "
              f"end-to-end {dask['end_to_end_per_min'] / two['end_to_end_per_min']:.2f}x "
              f"(target: overhead <= 10 %, i.e. >= 0.90x)")


if __name__ == "__main__":
    main()
