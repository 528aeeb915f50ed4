#!/usr/bin/env python
"""Sonar cone sampling: how coarse ``ray_spacing_deg`` may be before the first echo moves.

Every sonar file the shipped scenarios mount (with that scenario's mount and overrides) is read
noise-free (``sigma_fraction: 0``, no noise chain) at a seeded set of free poses and headings in
the office world: each transducer fires once per pose, in its own firing slot (so crosstalk of
its group, bounces and corner returns are all in), for candidate spacings and for a dense
reference spacing.  Per candidate the script reports the ray count per transducer, the absolute
difference |r - r_ref| of the noise-free readings where both hear an echo (mean, median, 95th
percentile, and that percentile in units of the sensor's own range noise sigma(r_ref)), the
dropout agreement (share of readings where both or neither hear an echo), and the time per firing
slot through the sensor and of the raw ``cast_rays`` of its primary rays, with ratios to the
shipped spacing measured in the same run (median of ``--repeats`` round-robin repeats) and the
hypervisor's steal share and the load during the timing.

Criterion (``meets``): p95 of |r - r_ref| / sigma(r_ref) <= 1, sigma(r) = sqrt((sigma_fraction
r)^2 + noise-chain variance) of the shipped file, and dropout agreement >= 99 %.  Recommended
uniform spacing: the coarsest candidate that meets it, with every finer candidate meeting it
too.  Candidates ``FINE/COARSE`` are two-level samplings (``coarse_spacing_deg``): the coarse rays
first, then the fine rays of the cells that may hold the first echo; their ray count per slot
is measured.

    python benchmarks/sonar_sampling.py [--poses 300] [--seed 1] [--reference 0.125]
        [--candidates 0.25,0.5,...,4,0.5/1.5,0.5/2,0.5/3] [--repeats 3] [--timing-poses 20] [--only FILE]
"""
from __future__ import annotations

import argparse
import math
import os
import statistics
import time
from dataclasses import dataclass
from pathlib import Path

if __name__ == "__main__":   # one core: the machine is shared and timings are steadier (not when imported by tests)
    os.environ.setdefault("WMR_SENSE_CAST_THREADS", "1")

import numpy as np
import open3d as o3d

from wmr_sense.config import PROJECT_ROOT, load_yaml
from wmr_sense.sensors.base import Truth
from wmr_sense.sensors.loader import MountEntry, mounted_sensor
from wmr_sense.sensors.sonar_array import SonarArray
from wmr_sense.world import World
from wmr_sense.world.world import cast_threads

from machine import Watch

P95_SIGMA_MAX = 1.0        # p95 of |r - r_ref| / sigma(r_ref)
AGREEMENT_MIN = 0.99       # share of readings where both or neither hear an echo
QUIET = {"sigma_fraction": 0.0, "noise": []}
SONAR_TYPES = ("sonar", "sonar_array")
CLEARANCE_M = 0.35         # free pose: no obstacle this close to the robot's centre (Pioneer half-diagonal 0.30 m)


@dataclass(frozen=True)
class Sampling:
    """A cone sampling: rays every ``fine`` degrees, all of them (``coarse`` None) or two-level,
    every ``coarse`` degrees first and the fine rays of the cells that may hold the first echo."""

    fine: float
    coarse: float | None = None

    @classmethod
    def parse(cls, text: str) -> "Sampling":
        """``0.5`` (uniform) or ``0.5/2`` (fine / coarse)."""
        fine, _, coarse = text.partition("/")
        return cls(float(fine), float(coarse) if coarse else None)

    def __str__(self) -> str:
        return f"{self.fine:g}" if self.coarse is None else f"{self.fine:g}/{self.coarse:g}"


@dataclass(frozen=True)
class Mounted:
    """A shipped sonar file as a scenario mounts it."""

    spec: str              # sensor file, relative to the project
    scenario: Path
    name: str
    entry: dict

    def sensor(self, sampling: Sampling | float | None = None, quiet: bool = True):
        """The mounted sensor, noise-free if ``quiet``, with ``sampling`` (a number: uniform at
        that spacing; None: the file's own)."""
        over = dict(self.entry.get("overrides", {}))
        if quiet:
            over.update(QUIET)
        if sampling is not None:
            if not isinstance(sampling, Sampling):
                sampling = Sampling(float(sampling))
            over["ray_spacing_deg"] = sampling.fine
            over["coarse_spacing_deg"] = sampling.coarse
        return mounted_sensor(self.name, MountEntry(**dict(self.entry, overrides=over)), str(self.scenario))

    def shipped_sampling(self) -> Sampling:
        spec = self.sensor(quiet=False).spec
        return Sampling(spec.ray_spacing_deg, spec.coarse_spacing_deg)


def shipped_sonars(root: Path = PROJECT_ROOT) -> list[Mounted]:
    """Each sonar file mounted by a shipped scenario, with its first mount (sorted by scenario path)."""
    found: dict[str, Mounted] = {}
    for path in sorted((root / "scenarios").rglob("*.yaml")):
        for name, entry in (load_yaml(path).get("sensors") or {}).items():
            spec = entry.get("spec")
            if spec is None or spec in found:
                continue
            if load_yaml(root / spec).get("type") in SONAR_TYPES:
                found[spec] = Mounted(spec, path, name, entry)
    return list(found.values())


def free_poses(world: World, n: int, seed: int, clearance_m: float = CLEARANCE_M) -> np.ndarray:
    """(n, 3) seeded poses (x, y, yaw): nothing within ``clearance_m`` of the centre between 0.05
    and 0.6 m height and nothing overhead below the ceiling (not inside or under furniture)."""
    rng = np.random.default_rng(seed)
    lo, hi = world.bounds
    top = hi[2] - 0.2
    out = []
    while len(out) < n:
        x, y = rng.uniform(lo[:2], hi[:2], size=(256, 2)).T
        heights = (0.05, 0.3, 0.6)
        pts = np.concatenate([np.stack([x, y, np.full_like(x, z)], 1) for z in heights])
        clear = (world.obstacle_distance(pts).reshape(len(heights), -1) >= clearance_m).all(axis=0)
        up = world.cast(np.stack([x, y, np.full_like(x, 0.02)], 1), np.tile([0.0, 0.0, 1.0], (len(x), 1)))
        ok = clear & (up.distance >= top) & np.isfinite(up.distance)
        out.extend(zip(x[ok], y[ok]))
    xy = np.array(out[:n])
    return np.column_stack([xy, rng.uniform(-math.pi, math.pi, n)])


def slot_truths(sensor, pose) -> list[Truth]:
    """One truth per firing slot, so every transducer fires once at ``pose``."""
    slots = len(sensor.groups) if isinstance(sensor, SonarArray) else 1
    return [Truth(k / sensor.rate_hz, np.asarray(pose, float), np.zeros(3), np.zeros(2), np.zeros(2))
            for k in range(slots)]


def readings(sensor, world: World, poses) -> tuple[np.ndarray, np.ndarray]:
    """(P, N) readings of every transducer at every pose and whether it heard an echo."""
    rng = np.random.default_rng(0)
    n = sensor.n if isinstance(sensor, SonarArray) else 1
    value, heard = np.full((len(poses), n), np.nan), np.zeros((len(poses), n), dtype=bool)
    for p, pose in enumerate(poses):
        for tr in slot_truths(sensor, pose):
            m = sensor.measure(tr, world, rng)
            if isinstance(sensor, SonarArray):
                f = m.extra["fired"]
                value[p, f], heard[p, f] = m.value[f], m.extra["beam_valid"][f]
            else:
                value[p, 0], heard[p, 0] = m.value, m.valid
    return value, heard


def compare(ref, cand, sigma) -> dict:
    """Differences of candidate readings from the reference (``ref``, ``cand``: (value, heard));
    ``sigma(r)`` the sensor's range-noise standard deviation at true range r."""
    (r0, h0), (r1, h1) = ref, cand
    both = h0 & h1
    diff = np.abs(r1[both] - r0[both])
    z = diff / sigma(r0[both])
    if not both.any():
        diff = z = np.array([np.nan])
    return {"pairs": int(both.sum()), "readings": int(h0.size), "ref_heard": float(h0.mean()),
            "ref_median_m": float(np.median(r0[h0])) if h0.any() else math.nan,
            "mean_m": float(diff.mean()), "median_m": float(np.median(diff)), "p95_m": float(np.percentile(diff, 95)),
            "max_m": float(diff.max()), "p95_sigma": float(np.percentile(z, 95)), "beyond_3sigma": float((z > 3).mean()),
            "agreement": float((h0 == h1).mean())}


def meets(stats: dict) -> bool:
    """The criterion: p95 of |r - r_ref| within 1 sigma of the range noise, dropouts agree >= 99 %."""
    return stats["p95_sigma"] <= P95_SIGMA_MAX and stats["agreement"] >= AGREEMENT_MIN


def recommend(by_spacing: dict[float, dict]) -> float | None:
    """The coarsest spacing meeting the criterion with every finer one meeting it too."""
    best = None
    for s in sorted(by_spacing):
        if not meets(by_spacing[s]):
            break
        best = s
    return best


def sigma_of(mounted: Mounted):
    """The shipped file's range-noise sigma(r) (m)."""
    noise = mounted.sensor(quiet=False).core.noise
    return lambda r: np.sqrt(noise.variance(r))


def rays_cast(sensor, world: World, truths) -> float:
    """Mean rays cast per firing slot: primary rays plus, with two-level sampling, refined ones."""
    core, rng = sensor.core, np.random.default_rng(0)
    counted = []
    refined = core.refined_rays

    def counting(*args):
        out = refined(*args)
        counted.append(0 if out is None else len(out[0]["fine"]))
        return out

    core.refined_rays = counting
    try:
        primary = 0
        for tr in truths:
            primary += len(sensor.ray_request(tr, rng).directions)
            sensor.measure(tr, world, rng)
    finally:
        del core.refined_rays
    return (primary + sum(counted)) / len(truths)


def time_sampling(sensor, world: World, poses) -> tuple[float, float, float]:
    """(s per slot through the sensor, s per slot of the raw cast of as many rays as it casts
    (the uniform cone's rays, or the coarse rays and that many more), rays per slot)."""
    rng = np.random.default_rng(0)
    truths = [tr for pose in poses for tr in slot_truths(sensor, pose)]
    t0 = time.perf_counter()
    for tr in truths:
        sensor.measure(tr, world, rng)
    t_sensor = time.perf_counter() - t0
    per_slot = rays_cast(sensor, world, truths)
    tensors = []
    for tr in truths:
        req = sensor.ray_request(tr, rng)
        d = req.directions / np.linalg.norm(req.directions, axis=1, keepdims=True)
        o = req.origins
        extra = int(round(per_slot)) - len(d)
        if extra > 0:               # stand-ins for the refined rays: more rays of the same cones
            o, d = np.concatenate([o, np.resize(o, (extra, 3))]), np.concatenate([d, np.resize(d, (extra, 3))])
        tensors.append(o3d.core.Tensor(np.hstack([o, d]).astype(np.float32)))
    t0 = time.perf_counter()
    for t in tensors:
        world.scene.cast_rays(t, nthreads=cast_threads())
    t_raw = time.perf_counter() - t0
    return t_sensor / len(truths), t_raw / len(truths), per_slot


def study(mounted: Mounted, world: World, poses, reference: float, candidates: list[Sampling]) -> dict[Sampling, dict]:
    """Statistics of each candidate sampling against the uniform reference at ``poses`` (noise-free)."""
    sigma = sigma_of(mounted)
    ref = readings(mounted.sensor(reference), world, poses)
    out = {}
    for s in candidates:
        sensor = mounted.sensor(s)
        out[s] = dict(compare(ref, readings(sensor, world, poses), sigma),
                      rays=len(sensor.core.beam.directions) if s.coarse is None else None)
    return out


def timings(mounted: Mounted, world: World, poses, samplings: list[Sampling], repeats: int) -> tuple[dict, Watch]:
    """Median time per slot (sensor, raw cast, rays) of each sampling over round-robin repeats, and
    what the machine was doing meanwhile (steal share, load)."""
    sensors = {s: mounted.sensor(s) for s in samplings}
    runs = {s: [] for s in samplings}
    with Watch() as watch:
        for _ in range(repeats):
            for s, sensor in sensors.items():
                runs[s].append(time_sampling(sensor, world, poses))
    return {s: (statistics.median(r[0] for r in rs), statistics.median(r[1] for r in rs), rs[0][2])
            for s, rs in runs.items()}, watch


def report(mounted: Mounted, stats: dict[Sampling, dict], times: dict, watch: Watch, default: Sampling,
           reference: float) -> Sampling | None:
    """Print one sensor's table and its recommended uniform spacing."""
    t_def, raw_def, _ = times[default]
    head = stats[default]
    print(f"\n{mounted.spec} (mounted as '{mounted.name}' in {mounted.scenario.relative_to(PROJECT_ROOT)}); "
          f"shipped sampling {default} deg; reference {reference:g} deg: {head['readings']} readings, "
          f"{100 * head['ref_heard']:.1f} % with an echo, median {head['ref_median_m']:.2f} m")
    print(f"  {'deg':>7} {'rays':>8} {'mean mm':>8} {'med mm':>7} {'p95 mm':>7} {'max mm':>7} {'p95/sig':>7} "
          f"{'>3sig %':>7} {'agree %':>7} {'ms/slot':>8} {'x def':>6} {'raw ms':>7} {'x def':>6}  ok")
    for s in sorted(stats, key=lambda s: (s.fine, s.coarse or 0.0)):
        st = stats[s]
        t_s, t_raw, per_slot = times[s]
        print(f"  {str(s):>7} {per_slot:8.0f} {1e3 * st['mean_m']:8.2f} {1e3 * st['median_m']:7.2f} "
              f"{1e3 * st['p95_m']:7.2f} {1e3 * st['max_m']:7.0f} {st['p95_sigma']:7.3f} {100 * st['beyond_3sigma']:7.2f} "
              f"{100 * st['agreement']:7.2f} {1e3 * t_s:8.2f} {t_s / t_def:6.2f} {1e3 * t_raw:7.3f} "
              f"{t_raw / raw_def:6.2f}  {'yes' if meets(st) else 'no'}")
    uniform = {s.fine: st for s, st in stats.items() if s.coarse is None}
    best = recommend(uniform)
    print(f"  rays cast per firing slot; time per firing slot through the sensor (ms/slot) and of a raw cast_rays "
          f"of as many rays (raw ms), x def = ratio to the shipped {default} deg: median of repeats; {watch}")
    if best is None:
        print("  recommended uniform spacing: none of the candidates meets the criterion")
    else:
        print(f"  recommended uniform ray_spacing_deg: {best:g}")
    return Sampling(best) if best is not None else None


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--poses", type=int, default=300)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--reference", type=float, default=0.125)
    ap.add_argument("--candidates", default="0.25,0.5,0.75,1,1.25,1.5,2,3,4,0.5/1.5,0.5/2,0.5/3",
                    help="uniform spacings (deg) and two-level samplings FINE/COARSE")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--timing-poses", type=int, default=20)
    ap.add_argument("--only", default=None, help="study only this sensor file (e.g. sensors/sonar_ring24.yaml)")
    args = ap.parse_args()
    candidates = [Sampling.parse(c) for c in args.candidates.split(",")]

    world = World.load("office")
    poses = free_poses(world, args.poses, args.seed)
    print(f"office world: {args.poses} free poses (seed {args.seed}, clearance {CLEARANCE_M} m), noise-free readings; "
          f"criterion: p95 |r - r_ref| <= {P95_SIGMA_MAX:g} sigma(r_ref) and dropout agreement >= "
          f"{100 * AGREEMENT_MIN:g} %; cast threads {cast_threads()}")
    for mounted in shipped_sonars():
        if args.only and mounted.spec != args.only:
            continue
        default = mounted.shipped_sampling()
        samplings = list(dict.fromkeys(candidates + [default]))
        stats = study(mounted, world, poses, args.reference, samplings)
        times, watch = timings(mounted, world, poses[:args.timing_poses], samplings, args.repeats)
        report(mounted, stats, times, watch, default, args.reference)


if __name__ == "__main__":
    main()
