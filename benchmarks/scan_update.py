"""EKF update with a full lidar scan in clutter: time per update against a raw cast of its rays.

The problem: scenarios/estimation_clutter.yaml (a 360-beam, 1 deg lidar in the clutter arena),
one reading taken from the start pose; the EKF state is reset before each update, so every
update does the same work: the valid beams' expected ranges and analytic Jacobian from one ray
cast, per-beam gating, the information-form correction.  Cases: all valid beams per update, the
shipped setup (edge rule and ``max_beams`` of the scenario's estimator), and all valid beams with
the head rotating (``scan_period_s: 0.2``, each beam moved to the pose it was taken from).  The baseline,
measured in the same rounds, is ``World.cast`` of the same 360 rays alone.

    python benchmarks/scan_update.py [--updates N] [--repeats N]

Rounds alternate baseline and cases ``--repeats`` times; medians, with the steal share and load.
The CPU time of this process is printed beside the wall time: on a loaded host the wall time
includes the waits for a core, the CPU time does not (the ray caster's threads add theirs).
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))   # this tree's wmr_sense

from machine import Watch  # noqa: E402


def setup(shipped: bool, scan_period_s: float):
    """(scenario, reading, rays) of the clutter scenario at its start pose; its estimator as
    shipped, or with every valid beam in one row-gated update (no edge rule, no thinning)."""
    import yaml

    from wmr_sense.sensors.base import Truth
    from wmr_sense.sim.scenario import load_scenario

    est = yaml.safe_load((ROOT / "estimators" / "ekf_odometry_lidar.yaml").read_text())
    if not shipped:
        est["updates"] = [{"sensor": "lidar", "gate": "rows"}]
    sc = load_scenario(ROOT / "scenarios" / "estimation_clutter.yaml",
                       {"estimator": est, "sensors.lidar.scan_period_s": scan_period_s})
    lidar = sc.sensors["lidar"]
    x, y, yaw_deg = sc.spec.start_pose
    truth = Truth(0.2, np.array([x, y, np.radians(yaw_deg)]), np.array([0.15, 0.0, 0.09]), np.zeros(2), np.zeros(2))
    rng = np.random.default_rng(0)
    lidar.reset(rng)
    m = lidar.measure(truth, sc.world, rng)
    req = lidar.ray_request(truth, rng)
    return sc, m, (req.origins, req.directions, req.max_range)


def time_updates(sc, m, n: int) -> tuple[float, float]:
    """(wall, CPU) seconds per update."""
    est = sc.estimator
    x0, P0 = est.core.x.copy(), est.core.P.copy()
    est.update(m)                                   # warm: the model is built once per world
    t0, c0 = time.perf_counter(), time.process_time()
    for _ in range(n):
        est.core.set(x0, P0)
        est.update(m)
    return (time.perf_counter() - t0) / n, (time.process_time() - c0) / n


def time_cast(world, rays, n: int) -> tuple[float, float]:
    o, d, r = rays
    world.cast(o, d, r)
    t0, c0 = time.perf_counter(), time.process_time()
    for _ in range(n):
        world.cast(o, d, r)
    return (time.perf_counter() - t0) / n, (time.process_time() - c0) / n


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--updates", type=int, default=300)
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args()
    cases = {"all valid beams": setup(False, 0.0), "shipped (edges, max 90)": setup(True, 0.0),
             "all valid, rotating head": setup(False, 0.2)}
    world, rays = cases["all valid beams"][0].world, cases["all valid beams"][2]
    base, times = [], {k: [] for k in cases}
    with Watch() as watch:
        for _ in range(a.repeats):
            base.append(time_cast(world, rays, a.updates))
            for k, (sc, m, _) in cases.items():
                times[k].append(time_updates(sc, m, a.updates))
    b = statistics.median(w for w, _ in base)
    bc = statistics.median(c for _, c in base)
    print(f"median of {a.repeats} alternating rounds of {a.updates} updates; {watch}")
    print("                                          wall        ratio   CPU of this process")
    print(f"World.cast of the scan's {len(rays[0])} rays          {b * 1e3:7.3f} ms   1.00x   {bc * 1e3:7.3f} ms")
    for k, (sc, m, _) in cases.items():
        t = statistics.median(w for w, _ in times[k])
        c = statistics.median(c for _, c in times[k])
        used = int(np.isfinite(sc.sensors["lidar"].reading_vector(m)).sum())
        print(f"EKF update, {k:27s} {t * 1e3:7.3f} ms  {t / b:5.2f}x   {c * 1e3:7.3f} ms   ({used} valid beams)")


if __name__ == "__main__":
    main()
