"""The laser's and IR rangers' compiled loops against the NumPy expressions they replaced, bit for
bit: returns off a surface, mixed pixels, the rays of a scan cast over time."""
from __future__ import annotations

import numpy as np

from wmr_sense.sensors import kernels


def _bits(a, b) -> bool:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and np.array_equal(a.view(np.uint64), b.view(np.uint64))


def _hits(rng, n):
    """Rays of any length, unit normals facing them or not, some misses (inf, normal 0, id -1)."""
    d = rng.normal(size=(n, 3)) * rng.uniform(0.2, 3.0, (n, 1))
    nrm = rng.normal(size=(n, 3))
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    dist = rng.uniform(0.01, 30.0, n)
    mat = rng.integers(0, 5, n).astype(np.int32)
    miss = rng.random(n) < 0.2
    dist[miss], nrm[miss], mat[miss] = np.inf, 0.0, -1
    return d, dist, nrm, mat


def test_surface_returns_match_numpy():
    rng = np.random.default_rng(0)
    table = rng.uniform(0.05, 1.0, 5)
    d, dist, nrm, mat = _hits(rng, 5000)
    hit = np.isfinite(dist)
    cos_i, value, power = kernels.surface_returns(d, dist, nrm, mat, table)
    unit = d / np.linalg.norm(d, axis=1, keepdims=True)
    want_cos = np.clip(-np.einsum("ij,ij->i", unit, nrm), 0.0, 1.0)
    want_value = np.where(hit, table[np.maximum(mat, 0)], 0.0)
    safe = np.where(hit, dist, 1.0)
    want_power = np.where(hit, table[np.maximum(mat, 0)] * want_cos / safe ** 2, 0.0)
    assert _bits(cos_i, want_cos) and _bits(value, want_value) and _bits(power, want_power)
    assert np.any(want_cos == 0.0) and np.any(want_cos > 0.5)          # back faces and square-on ones


def test_mixed_pixels_match_numpy():
    rng = np.random.default_rng(1)
    n, k = 3000, 3
    dist = rng.uniform(0.5, 5.0, (n, k))
    dist[rng.random((n, k)) < 0.15] = np.inf
    dist[: n // 3, 1:] = dist[: n // 3, :1] + rng.normal(0.0, 0.02, (n // 3, k - 1))   # flat patches
    seen = np.isfinite(dist) & (rng.random((n, k)) < 0.9)
    power = np.where(np.isfinite(dist), rng.uniform(0.0, 0.3, (n, k)), 0.0)
    power[::97] = 0.0                                                  # no power at all: the 1e-300 guard
    r, detected = kernels.mixed_pixels(dist, seen, power, 0.05)
    spread = np.where(seen, dist, -np.inf).max(axis=1) - np.where(seen, dist, np.inf).min(axis=1)
    mixed = seen.any(axis=1) & (spread > 0.05)
    w = np.where(seen, power, 0.0)
    mean = (w * np.where(seen, dist, 0.0)).sum(axis=1) / np.maximum(w.sum(axis=1), 1e-300)
    assert _bits(r, np.where(mixed, mean, dist[:, 0]))
    assert np.array_equal(detected, np.where(mixed, True, seen[:, 0]))
    assert 0 < mixed.sum() < n


def test_scan_rays_match_numpy():
    rng = np.random.default_rng(2)
    n, k = 361, 3
    poses = np.column_stack([rng.uniform(-20, 20, (n, 2)), np.cumsum(rng.normal(0, 0.3, n))])
    dirs = rng.normal(size=(n * k, 3))
    lever = np.array([0.15, -0.02, -0.0])                          # a negative zero height: stays as NumPy adds
    o, d = kernels.scan_rays(np.cos(poses[:, 2]), np.sin(poses[:, 2]), poses[:, :2], dirs, lever, k)
    rep = np.repeat(poses, k, axis=0)
    c, s = np.cos(rep[:, 2:3]), np.sin(rep[:, 2:3])

    def yaw(v):
        return np.concatenate([c * v[..., :1] - s * v[..., 1:2], s * v[..., :1] + c * v[..., 1:2],
                               np.broadcast_to(v[..., 2:3], c.shape)], axis=1)

    want_o = yaw(np.broadcast_to(lever, dirs.shape)) + np.concatenate([rep[:, :2], np.zeros((len(rep), 1))], 1)
    assert _bits(d, yaw(dirs)) and _bits(o, want_o)


def test_a_zero_direction_gives_nan_as_numpy_does():
    """NumPy's error model in the loops: 0/0 is NaN, not an exception."""
    cos_i, value, power = kernels.surface_returns(np.zeros((1, 3)), np.array([1.0]), np.array([[1.0, 0.0, 0.0]]),
                                                  np.array([0], np.int32), np.array([0.5]))
    assert np.isnan(cos_i[0]) and value[0] == 0.5 and np.isnan(power[0])


def test_kernel_warm_up_covers_what_the_sensors_call():
    """After warm_up, measuring with every range sensor adds no compiled signature: the warm-up
    loads exactly the loops the sensors run (what a study's fork server does for its workers)."""
    import numba

    from wmr_sense.sensors import kernels
    from wmr_sense.world import World

    from range_helpers import rng, sensor, truth

    kernels.warm_up()
    loops = {n: f for n, f in vars(kernels).items() if isinstance(f, numba.core.registry.CPUDispatcher)
             and not n.startswith("_")}
    before = {n: len(f.signatures) for n, f in loops.items()}
    assert all(before.values())
    world = World.load("office")
    moving = truth(14.0, 3.75, 30.0, t=1.0, twist=(0.4, 0.0, 0.3))
    for s in (sensor("sonar_ring24", z=0.1, groups=[list(range(24))]), sensor("laser_sick_lms200", z=0.35),
              sensor("ir_phase", z=0.15), sensor("ir_sharp_gp2d12", z=0.15)):
        s.measure(moving, world, rng())
    assert {n: len(f.signatures) for n, f in loops.items()} == before
