"""The closed loop's speed on a scenario: real-time factor and time per tick by stage.

Baseline measured in the same run: the bare plant (robot.step on the same commands for the
same number of ticks), so the ratio shows what the rest of the loop costs.  The stages cover
every moment of the loop; the unaccounted share (wall time not charged to any stage) is
printed.  Each figure is the median of ``--repeats`` runs, with the steal share and load.

    .venv/bin/python benchmarks/loop.py [SCENARIO] [--duration S] [--repeats N] [--startup [--against TREE]]
        [--versus-set PATH=VALUE ...] [--study-trial] [--floor]

``--floor`` records every ``World.cast`` of one run and casts the same rays again with raw
``RaycastingScene.cast_rays`` (ray buffers built beforehand, not timed): the casting floor, the
real-time factor no loop with these sensors can beat on one core however little the rest costs,
and each sensor's share of the sensors stage.

``--startup`` times fresh processes from outside: start to the end of the first tick, and a whole
``wmr-sense run --no-plots`` of a 0.01 s scenario (start-up, outputs and exit), against a bare
``import numpy`` process; ``--against TREE`` times another checkout's processes in the same
rounds (interleaved), e.g. the code before a change.  This tree is put first on the path (an
editable install may point elsewhere).  ``--versus-set PATH=VALUE`` (repeatable; VALUE is YAML)
also runs the scenario with those fields changed, in the same rounds, and prints its CPU time
and real-time factor against the scenario as shipped (e.g. ``sensors.sonar_ring.overrides=
{coarse_spacing_deg: null}`` for the uniform sonar cone).  ``--study-trial`` also runs the scenario as
a study trial runs it (only the sensors its estimator and controller read, see docs/studies.md)
and prints its CPU time against the full run's.
"""
from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import open3d as o3d
import yaml

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))        # this tree's wmr_sense, whatever an editable install points at

from machine import Watch  # noqa: E402
from wmr_sense.sim.loop import STAGES, run_loop  # noqa: E402
from wmr_sense.sim.readers import sensors_read  # noqa: E402
from wmr_sense.sim.scenario import load_scenario  # noqa: E402


def bare_plant(sc, res) -> float:
    """Seconds for robot.step alone on the run's logged commands, tick by tick."""
    sig = res.log.signals()
    u = np.stack([sig[f"u_{n}"] for n in sc.robot.input_names], axis=1)
    per_log = max(1, sc.n_ticks // max(1, len(u) - 1))
    state, dt = sc.start_state.copy(), sc.base_ns / 1e9
    t0 = time.perf_counter()
    for k in range(sc.n_ticks):
        state = sc.robot.step(state, u[min(k // per_log, len(u) - 1)], dt)
    return time.perf_counter() - t0


FIRST_TICK = """
from wmr_sense.sim.loop import run_loop
from wmr_sense.sim.scenario import load_scenario
run_loop(load_scenario({scenario!r}, {{"duration_s": 0.01}}))
"""


class CastRecorder:
    """Wraps a world's ``cast``: keeps each call's rays as the float32 (N, 6) buffer Embree is given."""

    def __init__(self, world):
        self.world, self.buffers, self.inner, self.in_loop = world, [], world.cast, 0.0
        world.cast = self

    def __call__(self, origins, directions, max_range=np.inf):
        d = np.asarray(directions, dtype=np.float64).reshape(-1, 3)
        o = np.broadcast_to(np.asarray(origins, dtype=np.float64).reshape(-1, 3), d.shape)
        self.buffers.append(np.ascontiguousarray(np.concatenate([o, d], axis=1), dtype=np.float32))
        t0 = time.process_time()
        try:
            return self.inner(origins, directions, max_range)
        finally:
            self.in_loop += time.process_time() - t0

    def replay_raw(self) -> float:
        """CPU seconds of raw ``cast_rays`` on the recorded buffers, one thread."""
        scene = self.world.scene
        tensors = [o3d.core.Tensor.from_numpy(b) for b in self.buffers]
        t0 = time.process_time()
        for t in tensors:
            scene.cast_rays(t, nthreads=1)
        return time.process_time() - t0


def sensor_cpu(sc) -> dict[str, float]:
    """Charge each sensor's ray_request/finish/measure CPU time to its name (instance wrappers)."""
    spent: dict[str, float] = {}
    for name, sensor in sc.sensors.items():
        for method in ("ray_request", "finish", "measure"):
            inner = getattr(sensor, method, None)
            if inner is None:
                continue

            def timed(*a, _inner=inner, _name=name, **k):
                t0 = time.process_time()
                try:
                    return _inner(*a, **k)
                finally:
                    spent[_name] = spent.get(_name, 0.0) + time.process_time() - t0
            setattr(sensor, method, timed)
    return spent


def floor(scenario: str, duration: float) -> None:
    """The casting floor of one run (see the module docstring)."""
    sc = load_scenario(scenario, {"duration_s": duration})
    rec = CastRecorder(sc.world)
    spent = sensor_cpu(sc)
    with Watch() as watch:
        cpu0 = time.process_time()
        res = run_loop(sc)
        cpu = time.process_time() - cpu0
        raw = min(rec.replay_raw() for _ in range(3))
    rays = sum(len(b) for b in rec.buffers)
    sim = res.sim_time_s
    print(f"casting floor ({watch}): {len(rec.buffers)} casts, {rays} rays in {sim:.0f} s simulated "
          f"({rays / sim:.0f} rays/s); raw cast_rays of the same rays {raw:.2f} s CPU, the loop {cpu:.2f} s "
          f"(loop / raw cast = {cpu / raw:.1f}x)")
    print(f"  the same casts inside the loop (World.cast, caches shared with the rest of the tick): {rec.in_loop:.2f} s CPU "
          f"({rec.in_loop / raw:.1f}x the replay)")
    print(f"  real-time factor per core: the loop {sim / cpu:.1f}; casting alone at most {sim / raw:.1f} "
          f"(replayed) or {sim / rec.in_loop:.1f} (as cast in the loop)")
    total = sum(spent.values())
    print(f"  sensors (ray requests, echo physics with its own casts, readings): {total:.2f} s CPU; by sensor:")
    for name, secs in sorted(spent.items(), key=lambda kv: -kv[1]):
        print(f"    {name:14s} {secs:6.2f} s  {100 * secs / total:5.1f} %")


def startup(scenario: str, repeats: int, against: str | None) -> None:
    """Fresh interpreters, timed from outside: process start to the end of the first tick, and a
    whole ``run --no-plots`` process of a 0.01 s scenario, against a bare ``import numpy``
    process in the same rounds; medians.  ``against``: the same processes of another tree."""
    trees = {"this tree": ROOT} | ({"--against": Path(against).resolve()} if against else {})

    def wall(tree: Path, args: list[str]) -> float:
        env = dict(os.environ, PYTHONPATH=str(tree))
        t0 = time.perf_counter()
        subprocess.run([sys.executable, *args], check=True, env=env, cwd=tree, stdout=subprocess.DEVNULL)
        return time.perf_counter() - t0

    with tempfile.TemporaryDirectory() as tmp:
        run = ["-m", "wmr_sense.cli", "run", scenario, "--no-plots", "--quiet", "--duration", "0.01",
               "--out", str(Path(tmp) / "run")]
        cases = {"first tick": ["-c", FIRST_TICK.format(scenario=scenario)], "run --no-plots": run}
        times: dict[tuple[str, str], list[float]] = {}
        with Watch() as watch:
            for _ in range(repeats):
                for case, args in cases.items():
                    for label, tree in trees.items():
                        times.setdefault((case, label), []).append(wall(tree, args))
                times.setdefault(("bare", ""), []).append(wall(ROOT, ["-c", "import numpy"]))
    bare = statistics.median(times[("bare", "")])
    print(f"start-up (median of {repeats}; {watch}); a bare 'import numpy' process: {bare:.2f} s")
    for case in cases:
        for label in trees:
            t = statistics.median(times[(case, label)])
            print(f"  {case:15s} {label:10s} {t:6.2f} s  {t / bare:5.1f}x bare"
                  + (f"  {t / statistics.median(times[(case, 'this tree')]):4.2f}x this tree" if label != "this tree" else ""))
    print("  target: process start to first tick <= 2 s on a quiet host")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("scenario", nargs="?", default=str(ROOT / "scenarios/default.yaml"))
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--startup", action="store_true", help="also time process start to first tick")
    ap.add_argument("--against", default=None, help="with --startup: another checkout to time in the same rounds")
    ap.add_argument("--startup-only", action="store_true", help="time the start-up only (no loop runs)")
    ap.add_argument("--floor", action="store_true", help="the casting floor of one run and each sensor's share")
    ap.add_argument("--versus-set", action="append", default=[], metavar="PATH=VALUE",
                    help="also time the scenario with this field changed (VALUE is YAML), in the same rounds")
    ap.add_argument("--study-trial", action="store_true",
                    help="also time the run as a study trial makes it (only the sensors its consumers read), "
                         "in the same rounds")
    args = ap.parse_args()
    versus = {}
    for item in args.versus_set:
        path, _, value = item.partition("=")
        versus[path] = yaml.safe_load(value)
    if args.startup or args.startup_only:
        startup(args.scenario, args.repeats, args.against)
    if args.startup_only:
        return
    if args.floor:
        run_loop(load_scenario(args.scenario, {"duration_s": 1.0}))     # warm caches (world, kernels)
        floor(args.scenario, args.duration)
        return
    run_loop(load_scenario(args.scenario, {"duration_s": 1.0}))     # warm caches (world, kernels)
    runs, bares, cpus, versus_cpus, trial_cpus = [], [], [], [], []
    with Watch() as watch:
        for _ in range(args.repeats):
            sc = load_scenario(args.scenario, {"duration_s": args.duration})
            cpu0 = time.process_time()
            res = run_loop(sc)
            cpus.append(time.process_time() - cpu0)
            runs.append(res)
            bares.append(bare_plant(sc, res))
            if versus:
                other = load_scenario(args.scenario, dict(versus, duration_s=args.duration))
                cpu0 = time.process_time()
                run_loop(other)
                versus_cpus.append(time.process_time() - cpu0)
            if args.study_trial:
                trial = load_scenario(args.scenario, {"duration_s": args.duration})
                read = sensors_read(trial)
                cpu0 = time.process_time()
                run_loop(trial, simulated=read)
                trial_cpus.append(time.process_time() - cpu0)
    ticks = max(1, round(res.sim_time_s * 1e9 / sc.base_ns))
    wall = statistics.median(r.wall_time_s for r in runs)
    bare = statistics.median(bares)
    print(f"scenario {sc.spec.name}: {res.sim_time_s:.0f} s simulated, {ticks} ticks, "
          f"{len(sc.sensors)} sensors, estimator {sc.estimator.type_name}; median of {args.repeats} runs, "
          f"{watch}; cast threads {os.environ.get('WMR_SENSE_CAST_THREADS', '0 (all cores)')}")
    cpu = statistics.median(cpus)
    print(f"wall time {wall:.2f} s -> real-time factor {res.sim_time_s / wall:.1f}; CPU time {cpu:.2f} s -> "
          f"{res.sim_time_s / cpu:.1f} per busy core (the wall clock also counts waiting for a core)")
    print("time per tick by stage (us, share of the loop):")
    for stage in STAGES:
        secs = statistics.median(r.stage_time_s[stage] for r in runs)
        print(f"  {stage:10s} {1e6 * secs / ticks:9.1f}  {100 * secs / wall:5.1f} %")
    unaccounted = statistics.median(r.wall_time_s - sum(r.stage_time_s.values()) for r in runs)
    print(f"  {'unaccounted':10s} {1e6 * unaccounted / ticks:9.1f}  {100 * unaccounted / wall:5.1f} %")
    print(f"bare plant baseline: {1e6 * bare / ticks:.1f} us/tick; full loop / bare plant = {wall / bare:.1f}x")
    if versus:
        other = statistics.median(versus_cpus)
        print(f"with {', '.join(args.versus_set)}: CPU time {other:.2f} s -> {res.sim_time_s / other:.1f} per busy core; "
              f"the scenario as shipped takes {cpu / other:.2f}x its CPU time")
    if args.study_trial:
        lean = statistics.median(trial_cpus)
        left_out = sorted(set(sc.sensors) - set(read))
        print(f"as a study trial (sensors not simulated: {', '.join(left_out) or 'none'}): CPU time {lean:.2f} s -> "
              f"{res.sim_time_s / lean:.1f} per busy core; {cpu / lean:.2f}x less CPU than the full run")


if __name__ == "__main__":
    main()
