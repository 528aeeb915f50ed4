#!/usr/bin/env python
"""Range sensors per tick in the office world vs the raw ray-cast cost of the same rays.

Suite: a 24-sonar ring (sensors/sonar_ring24.yaml, its cone rays; the preset fires 4 transducers
per slot, ``--all-fire`` fires all 24 every tick), a 361-beam laser (sensors/laser_sick_lms200.yaml:
mixed-pixel footprint rays and motion distortion) and 8 phase-shift IR rangers at 45 degree steps.
Each tick gathers every sensor's rays into one ``World.cast`` (as the simulator does), then
finishes each sensor (echo tracing, bounce and line-of-sight casts, crosstalk, noise).  The
baseline is Open3D's ``RaycastingScene.cast_rays`` alone on the same rays (prepared float32
tensors, one call per cast the tick made), measured in the same run, alternating with the
sensors over ``--repeats`` rounds; medians are shown with the hypervisor's steal share.  The
ratio is given against all the rays a tick casts and against its primary rays only.

Second figure: a 360-beam planar scan on the office cut at 0.3 m, through wmr-sense's laser and
through ir-sim's ``Lidar2D`` on the same segments (ir-sim from a throwaway venv, never a
dependency: ``python3 -m venv /tmp/irsim && /tmp/irsim/bin/pip install ir-sim``).

    python benchmarks/range_sensors.py [--ticks 200] [--repeats 5] [--all-fire] [--irsim-python ...]
"""
from __future__ import annotations

import argparse
import json
import math
import subprocess
import tempfile
import textwrap
import time
from pathlib import Path

import numpy as np
import open3d as o3d

from wmr_sense.config import PROJECT_ROOT, load_yaml
from wmr_sense.rng import component_rng
from wmr_sense.sensors.base import MountSpec, Truth
from wmr_sense.sensors.laser import arc_poses
from wmr_sense.sensors.loader import sensor_from_dict
from wmr_sense.world import World

from machine import Watch


def make(preset: str, name: str, mount: MountSpec, **over):
    data = dict(load_yaml(PROJECT_ROOT / "sensors" / f"{preset}.yaml"), **over)
    return sensor_from_dict(name, data, preset, "", mount)


def suite(all_fire: bool) -> dict:
    ring_over = {"groups": [list(range(24))], "crosstalk": False} if all_fire else {}
    sensors = {"ring": make("sonar_ring24", "ring", MountSpec(), **ring_over),
               "laser": make("laser_sick_lms200", "laser", MountSpec(xyz=(0.15, 0.0, 0.35)))}
    for k in range(8):
        a = 45.0 * k
        sensors[f"ir{k}"] = make("ir_phase", f"ir{k}", MountSpec(   # rounded: no 1e-17 "zeros"
            xyz=(round(0.22 * math.cos(math.radians(a)), 9), round(0.22 * math.sin(math.radians(a)), 9), 0.15),
            rpy_deg=(0, 0, a)))
    return sensors


def poses(world: World, ticks: int, dt: float) -> np.ndarray:
    """A slow arc through the office's free hall (x 10-18, y 1.5-6)."""
    x0, y0, _ = world.spec.start_pose
    return arc_poses(np.array([x0 - 2.0, y0 - 1.0, 0.0]), np.array([0.4, 0.0, 0.25]), dt * np.arange(ticks))


def tick_truths(world, ticks: int, rate_hz: float) -> list[Truth]:
    twist = np.array([0.4, 0.0, 0.25])
    return [Truth(k / rate_hz, p, twist, np.zeros(2), np.zeros(2))
            for k, p in enumerate(poses(world, ticks, 1.0 / rate_hz))]


def run_suite(world, sensors, truths, record: bool = False):
    """Per-tick times of the sensors (rays requested, one cast, each finished; secondary casts
    included) and the number of valid readings; with ``record``, also each tick's casts as
    (origins, directions) pairs, the first one the tick's primary cast (recording is untimed
    work: time a run without it)."""
    rngs = {n: component_rng(1, f"sensor/{n}") for n in sensors}
    for n, s in sensors.items():
        s.reset(rngs[n])
    casts: list = []
    if record:
        plain = world.cast

        def cast(origins, directions, max_range=np.inf):
            casts[-1].append((np.array(origins, dtype=float), np.array(directions, dtype=float)))
            return plain(origins, directions, max_range)

        world.cast = cast
    times, n_valid = [], 0
    try:
        for tr in truths:
            casts.append([])
            t0 = time.perf_counter()
            reqs = {n: s.ray_request(tr, rngs[n]) for n, s in sensors.items()}
            o = np.concatenate([np.broadcast_to(r.origins, r.directions.shape) for r in reqs.values()])
            d = np.concatenate([r.directions for r in reqs.values()])
            hits = world.cast(o, d, np.inf)
            start = 0
            for n, r in reqs.items():
                m = len(r.directions)
                part = hits.rows(start, start + m, r.max_range)   # the simulator's per-sensor split
                start += m
                n_valid += sensors[n].finish(r, part, tr, world, rngs[n]).valid
            times.append(time.perf_counter() - t0)
    finally:
        if record:
            del world.cast
    return np.array(times), n_valid, casts


def raw_cost(world, casts, primary_only: bool) -> np.ndarray:
    """Per-tick time of Open3D's ``cast_rays`` alone on the ticks' rays, one call per cast the
    tick made (prepared float32 tensors, unit directions): the cost floor of the same work."""
    ticks = []
    for calls in casts:
        tensors = []
        for o, d in calls[:1] if primary_only else calls:
            o = np.broadcast_to(o.reshape(-1, 3), d.shape)
            dn = d / np.linalg.norm(d, axis=1, keepdims=True)
            tensors.append(o3d.core.Tensor(np.hstack([o, dn]).astype(np.float32)))
        ticks.append(tensors)
    times = []
    for tensors in ticks:
        t0 = time.perf_counter()
        for t in tensors:
            world.scene.cast_rays(t)
        times.append(time.perf_counter() - t0)
    return np.array(times)


IRSIM_SCRIPT = textwrap.dedent("""
    import json, sys, time
    import numpy as np
    import irsim
    env = irsim.make(sys.argv[1], display=False)
    lidar = env.robot.sensors[0]
    state = env.robot.state.copy()
    n = int(sys.argv[2])
    lidar.step(state)
    t0 = time.perf_counter()
    for k in range(n):
        s = state.copy(); s[2, 0] = 0.01 * k
        lidar.step(s)
    dt = time.perf_counter() - t0
    print(json.dumps({"scans_per_s": n / dt, "mean_range": float(np.mean(lidar.range_data))}))
""")


def irsim_scan_rate(python: str, world, pose, scans: int):
    segs = world.section(0.3)
    lo, hi = world.bounds
    obstacles = "\n".join(
        f"  - shape: {{name: 'linestring', vertices: [[{a[0]:.4f}, {a[1]:.4f}], [{b[0]:.4f}, {b[1]:.4f}]]}}\n"
        f"    state: [0, 0, 0]" for a, b in segs)
    yaml_text = (f"world:\n  height: {hi[1] - lo[1] + 1:.2f}\n  width: {hi[0] - lo[0] + 1:.2f}\n"
                 f"  step_time: 0.1\n  offset: [{lo[0] - 0.5:.2f}, {lo[1] - 0.5:.2f}]\n"
                 f"robot:\n  - kinematics: {{name: 'diff'}}\n    shape: {{name: 'circle', radius: 0.2}}\n"
                 f"    state: [{pose[0]}, {pose[1]}, {pose[2]}]\n    sensors:\n"
                 f"      - {{type: 'lidar2d', range_min: 0, range_max: 30, angle_range: {2 * math.pi * 359 / 360},"
                 f" number: 360}}\nobstacle:\n{obstacles}\n")
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "office2d.yaml").write_text(yaml_text)
        (Path(tmp) / "bench.py").write_text(IRSIM_SCRIPT)
        out = subprocess.run([python, "bench.py", "office2d.yaml", str(scans)], cwd=tmp, capture_output=True,
                             text=True, timeout=600)
    if out.returncode != 0:
        raise RuntimeError(out.stderr.strip().splitlines()[-1] if out.stderr.strip() else "ir-sim failed")
    return json.loads(out.stdout.strip().splitlines()[-1]), len(segs)


def wmr_scan_rate(world, pose, scans: int):
    s = make("laser_sick_lms200", "scan360", MountSpec(xyz=(0, 0, 0.3)), fov_deg=360.0, resolution_deg=1.0,
             max_range_m=30.0, mixed_pixels=False, scan_period_s=0.0, detect_range_m=None)
    rng = component_rng(1, "sensor/scan360")
    truths = [Truth(0.0, np.array([pose[0], pose[1], pose[2] + 0.01 * k]), np.zeros(3), np.zeros(2), np.zeros(2))
              for k in range(scans)]
    s.measure(truths[0], world, rng)
    t0 = time.perf_counter()
    for tr in truths:
        m = s.measure(tr, world, rng)
    dt = time.perf_counter() - t0
    return scans / dt, float(np.mean(m.value)), s.n_beams


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ticks", type=int, default=200)
    ap.add_argument("--repeats", type=int, default=5, help="rounds of sensors + raw casts; medians shown")
    ap.add_argument("--scans", type=int, default=500)
    ap.add_argument("--all-fire", action="store_true", help="fire all 24 ring transducers every tick")
    ap.add_argument("--irsim-python", default="/tmp/irsim/bin/python")
    args = ap.parse_args()

    world = World.load("office")
    sensors = suite(args.all_fire)
    truths = tick_truths(world, args.ticks, rate_hz=20.0)
    run_suite(world, sensors, truths[:5])                       # compiled loops loaded, caches warm
    _, n_valid, casts = run_suite(world, sensors, truths, record=True)
    rounds = []
    with Watch() as watch:
        for _ in range(args.repeats):          # sensors and raw casts alternate: same machine state
            t_sensor = run_suite(world, sensors, truths)[0].sum()
            t_primary = raw_cost(world, casts, primary_only=True).sum()
            t_all = raw_cost(world, casts, primary_only=False).sum()
            rounds.append((t_sensor, t_primary, t_all))
    r = np.array(rounds)
    sensor_s, primary_s, all_s = np.median(r, axis=0)
    n_primary = np.mean([len(c[0][1]) for c in casts])
    n_all = np.mean([sum(len(d) for _, d in c) for c in casts])
    n_calls = np.mean([len(c) for c in casts])
    per = 1e3 / args.ticks
    print(f"office world, {args.ticks} ticks x {args.repeats} rounds (medians; {watch}): ring24 "
          f"({'all 24' if args.all_fire else '4 per slot'} fire), laser 361 beams (x3 footprint rays), 8 IR")
    print(f"  rays per tick       : {n_primary:.0f} primary, {n_all:.0f} in all ({n_calls:.2f} casts per tick: "
          f"bounces, lines of sight)")
    print(f"  through the sensors : {per * sensor_s:8.3f} ms/tick  ({n_valid} valid readings per pass)")
    print(f"  raw cast_rays       : {per * primary_s:8.3f} ms/tick primary rays, {per * all_s:.3f} ms/tick all rays")
    print(f"  ratio sensors/raw   : {np.median(r[:, 0] / r[:, 2]):8.2f} x all rays' raw cast  "
          f"({np.median(r[:, 0] / r[:, 1]):.2f} x the primary rays'; target <= 1.5)")

    x0, y0, yaw0 = world.spec.start_pose
    pose = (x0, y0, math.radians(yaw0))
    rate, mean_r, n_beams = wmr_scan_rate(world, pose, args.scans)
    print(f"360-beam planar scan ({n_beams} beams) at the office start pose, {args.scans} scans:")
    print(f"  wmr-sense laser     : {rate:10.1f} scans/s  (mean range {mean_r:.3f} m)")
    if not Path(args.irsim_python).exists():
        print(f"  ir-sim Lidar2D      : not run ({args.irsim_python} missing; see the docstring to install)")
        return
    try:
        res, n_segs = irsim_scan_rate(args.irsim_python, world, pose, args.scans)
    except Exception as exc:  # a throwaway comparison: report, do not fail the benchmark
        print(f"  ir-sim Lidar2D      : failed ({exc})")
        return
    print(f"  ir-sim Lidar2D      : {res['scans_per_s']:10.1f} scans/s  (mean range {res['mean_range']:.3f} m, "
          f"{n_segs} wall segments of the same cut)")
    print(f"  ratio wmr/ir-sim    : {rate / res['scans_per_s']:10.2f}")


if __name__ == "__main__":
    main()
