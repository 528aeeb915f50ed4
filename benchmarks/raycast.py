#!/usr/bin/env python
"""Rays per second through ``World.cast`` vs raw Open3D ``RaycastingScene.cast_rays``.

Same 1e6 random rays (origins inside the office world's free hall and rooms, random directions),
same run, best of several repeats each; prints both rates and their ratio (target >= 0.9).  Also
the fixed cost per call: World.cast of 1 and of 700 rays (a tick's worth) against cast_rays of the
same rays, median over many calls, and the steal share during the run.

    python benchmarks/raycast.py [--rays 1000000] [--repeats 5] [--world office]
"""
from __future__ import annotations

import argparse
import os
import statistics
import time

import numpy as np
import open3d as o3d

from machine import Watch
from wmr_sense.world import World
from wmr_sense.world.world import cast_threads


def best_of(fn, repeats: int) -> float:
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def per_call(fns, calls: int = 2000, rounds: int = 9) -> list[float]:
    """CPU seconds per call of each of ``fns`` (process time: on a shared host the wall clock
    also counts the time the process waits for a core): rounds of ``calls`` calls, the functions
    taking turns in every round; the median round of each."""
    for fn in fns:
        for _ in range(100):
            fn()
    times = [[] for _ in fns]
    for _ in range(rounds):
        for fn, ts in zip(fns, times):
            t0 = time.process_time()
            for _ in range(calls):
                fn()
            ts.append((time.process_time() - t0) / calls)
    return [statistics.median(ts) for ts in times]


def fixed_cost(world: World, rng) -> None:
    """World.cast against cast_rays of the same (already packed) rays, for 1 and 700 rays, on one
    thread (as in a study worker: CPU time then measures the work, not other threads' waiting)."""
    print("fixed cost per call, one cast thread, CPU time (median of 9 interleaved rounds x 2000 calls):")
    for n in (1, 700):
        o = np.array([14.0, 3.75, 0.5])
        d = rng.normal(size=(n, 3))
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        rays = o3d.core.Tensor(np.hstack([np.broadcast_to(o, d.shape), d]).astype(np.float32))
        raw, wrapped = per_call([lambda: world.scene.cast_rays(rays, nthreads=1)["t_hit"].numpy(),
                                 lambda: world.cast(o, d)])
        print(f"  {n:4d} rays: cast_rays {raw * 1e6:7.1f} us, World.cast {wrapped * 1e6:7.1f} us, "
              f"wrapper {1e6 * (wrapped - raw):6.1f} us (target < 20 us)")


def main() -> None:
    os.environ.setdefault("WMR_SENSE_CAST_THREADS", "1")   # read at the first cast: the fixed-cost part
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rays", type=int, default=1_000_000)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--world", default="office")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()

    world = World.load(args.world)
    rng = np.random.default_rng(args.seed)
    lo, hi = world.bounds
    lo = lo + (0.3, 0.3, 0.05)
    hi = np.array([hi[0] - 0.3, hi[1] - 0.3, min(hi[2] - 0.1, 2.4)])
    n = args.rays
    origins = rng.uniform(lo, hi, size=(n, 3))
    directions = rng.normal(size=(n, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)

    # raw Open3D: the caller already holds float32 (N, 6) rays as a tensor; only cast_rays is timed
    rays = o3d.core.Tensor(np.hstack([origins, directions]).astype(np.float32))
    scene = world.scene

    def raw():
        ans = scene.cast_rays(rays, nthreads=cast_threads())
        ans["t_hit"].numpy()

    def raw_with_packing():   # what a caller holding float64 (N, 3) arrays must do for a raw cast
        r = np.empty((n, 6), dtype=np.float32)
        r[:, :3] = origins
        r[:, 3:] = directions
        ans = scene.cast_rays(o3d.core.Tensor.from_numpy(r), nthreads=cast_threads())
        ans["t_hit"].numpy()

    def wrapped():
        world.cast(origins, directions)

    watch = Watch().__enter__()
    raw(), wrapped()                     # warm up (Embree builds its BVH on the first call)
    # interleave the repeats so that machine-load changes hit both alike
    t_raw, t_world, t_pack = np.inf, np.inf, np.inf
    for _ in range(args.repeats):
        t_raw = min(t_raw, best_of(raw, 1))
        t_world = min(t_world, best_of(wrapped, 1))
        t_pack = min(t_pack, best_of(raw_with_packing, 1))
    h = world.cast(origins, directions)
    print(f"world: {args.world}  rays: {n:,}  hit fraction: {h.hit.mean():.3f}  "
          f"triangles: {sum(len(e.mesh.faces) for e in world.entities):,}  repeats: {args.repeats}  "
          f"cast threads: {cast_threads() or 'all'} (WMR_SENSE_CAST_THREADS, default here 1)")
    print(f"RaycastingScene.cast_rays : {n / t_raw / 1e6:8.2f} Mrays/s  ({t_raw * 1e3:7.1f} ms)")
    print(f"cast_rays + float32 pack  : {n / t_pack / 1e6:8.2f} Mrays/s  ({t_pack * 1e3:7.1f} ms)  "
          f"(raw fed from the same float64 arrays)")
    print(f"World.cast                : {n / t_world / 1e6:8.2f} Mrays/s  ({t_world * 1e3:7.1f} ms)")
    ratio = t_raw / t_world
    print(f"ratio World.cast / raw    : {ratio:8.3f}  (target >= 0.9: {'ok' if ratio >= 0.9 else 'BELOW'})")
    print(f"ratio World.cast / raw+pack: {t_pack / t_world:7.3f}")
    fixed_cost(world, rng)
    watch.__exit__(None, None, None)
    print(f"during the run: {watch}")


if __name__ == "__main__":
    main()
