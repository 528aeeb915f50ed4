"""World.cast's compiled packing/unpacking loops give the bits of their NumPy formulation, and
``World.cast`` returns the bits of the NumPy-formulated cast, on unit, unnormalized, zero, NaN
and infinite directions, one or many origins, finite and non-finite ranges."""
from __future__ import annotations

import dataclasses

import numpy as np
import open3d as o3d
import pytest

from wmr_sense.world import World
from wmr_sense.world.kernels import pack_rays, unpack_hits


def pack_reference(o: np.ndarray, d: np.ndarray) -> np.ndarray:
    """The NumPy formulation of one chunk's packing."""
    rays = np.empty((d.shape[0], 6), dtype=np.float32)
    rays[:, :3] = o
    dd = rays[:, 3:]
    dd[...] = d
    norm2 = dd[:, 0] * dd[:, 0] + dd[:, 1] * dd[:, 1] + dd[:, 2] * dd[:, 2]
    if len(norm2) and np.abs(norm2 - 1.0).max() > 1e-6:
        with np.errstate(invalid="ignore", divide="ignore"):
            dd /= np.sqrt(norm2)[:, None]
    return rays


def cast_reference(world: World, origins, directions, max_range=np.inf):
    """The NumPy formulation of World.cast: (distance, material, mesh, primitive, point, normal)."""
    d = np.asarray(directions, dtype=np.float64).reshape(-1, 3)
    o = np.asarray(origins, dtype=np.float64).reshape(-1, 3)
    rays = pack_reference(o, d)
    ans = world.scene.cast_rays(o3d.core.Tensor.from_numpy(rays))
    t32 = ans["t_hit"].numpy()
    t = t32.astype(np.float64)
    mesh = ans["geometry_ids"].numpy().view(np.int32).copy()
    miss = mesh == -1
    if np.isfinite(max_range):
        miss |= t > max_range
    t[miss] = np.inf
    mesh[miss] = -1
    material = world._material_lut.take(mesh)
    prim = ans["primitive_ids"].numpy().view(np.int32).copy()
    prim[miss] = -1
    n32 = ans["primitive_normals"].numpy()
    sign = np.einsum("ij,ij->i", n32, rays[:, 3:]) > 0.0
    normal = np.multiply(n32, (1.0 - 2.0 * sign)[:, None], dtype=np.float64)
    normal[miss] = 0.0
    tp = np.where(miss, np.float32(np.nan), t32)
    point = np.multiply(rays[:, 3:], tp[:, None], dtype=np.float64)
    point += o if o.shape[0] == 1 else rays[:, :3]
    return t, material, mesh, prim, point, normal


def _directions(rng, n, kind):
    d = rng.normal(size=(n, 3))
    if kind == "unit":
        return d / np.linalg.norm(d, axis=1, keepdims=True)
    if kind == "near_unit":      # within the 1e-6 tolerance: left as they are
        return d / np.linalg.norm(d, axis=1, keepdims=True) * (1.0 + 3e-7)
    if kind == "zero":
        d[n // 2] = 0.0
    if kind == "nan":
        d[n // 3, 1] = np.nan
    if kind == "inf":
        d[n // 3, 0] = np.inf
    return d


KINDS = ["unit", "near_unit", "raw", "zero", "nan", "inf"]


def _same(a, b):
    assert a.dtype == b.dtype and a.shape == b.shape
    assert a.tobytes() == b.tobytes()


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("n", [1, 5, 1000])
def test_pack_rays_matches_numpy(kind, n):
    rng = np.random.default_rng(n)
    d = _directions(rng, n, kind)
    for o in (rng.normal(size=(1, 3)) * 10, rng.normal(size=(n, 3)) * 10):
        rays = np.empty((n, 6), dtype=np.float32)
        pack_rays(rays, o, d, 0, n)
        _same(rays, pack_reference(o, d))


def test_pack_rays_fills_only_its_chunk():
    rng = np.random.default_rng(1)
    d, o = rng.normal(size=(10, 3)), rng.normal(size=(10, 3))
    rays = np.zeros((10, 6), dtype=np.float32)
    pack_rays(rays, o, d, 3, 7)
    _same(rays[3:7], pack_reference(o[3:7], d[3:7]))
    assert not rays[:3].any() and not rays[7:].any()


@pytest.mark.parametrize("max_range", [np.inf, 2.5, np.nan, -np.inf, 0.0])
def test_unpack_hits_matches_numpy(max_range):
    rng = np.random.default_rng(2)
    t32 = rng.uniform(0, 5, 200).astype(np.float32)
    mesh = rng.integers(-1, 3, 200).astype(np.int32)
    t32[mesh == -1] = np.inf
    lut = np.array([4, 7, 9, -1], dtype=np.int32)
    t, miss, mat = np.empty(200), np.empty(200, dtype=np.bool_), np.empty(200, dtype=np.int32)
    m = mesh.copy()
    any_miss = unpack_hits(t32, m, float(max_range), lut, t, miss, mat)
    ref_miss = mesh == -1
    if np.isfinite(max_range):
        ref_miss |= t32.astype(np.float64) > max_range
    ref_t = np.where(ref_miss, np.inf, t32.astype(np.float64))
    ref_mesh = np.where(ref_miss, -1, mesh)
    _same(t, ref_t)
    _same(miss, ref_miss)
    _same(m, ref_mesh.astype(np.int32))
    _same(mat, lut.take(ref_mesh))
    assert any_miss == bool(ref_miss.any())


@pytest.fixture(scope="module")
def office():
    return World.load("office")


@pytest.mark.parametrize("kind", ["unit", "raw", "zero", "nan"])
@pytest.mark.parametrize("max_range", [np.inf, 3.0])
def test_cast_gives_the_bits_of_the_numpy_formulation(office, kind, max_range):
    rng = np.random.default_rng(3)
    lo, hi = office.bounds
    for n, many in ((1, False), (700, False), (700, True)):
        o = rng.uniform(lo + 0.3, hi - 0.3, size=(n if many else 1, 3))
        d = _directions(rng, n, kind)
        hits = office.cast(o, d, max_range)
        ref = cast_reference(office, o, d, max_range)
        for got, want in zip((hits.distance, hits.material_id, hits.mesh_id, hits.primitive_id, hits.point,
                              hits.normal), ref):
            np.testing.assert_array_equal(got, want)
            _same(np.asarray(got), want)


def test_deferred_hits_replace_and_compare_like_plain_hits(office):
    hits = office.cast([14.0, 3.75, 0.5], [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0]], 50.0)
    copy = dataclasses.replace(hits, distance=hits.distance.copy())
    for field in ("distance", "material_id", "mesh_id", "primitive_id", "point", "normal"):
        np.testing.assert_array_equal(getattr(copy, field), getattr(hits, field))
    assert hits.hit.tolist() == [True, True] and hits.primitive_id.min() >= 0


@pytest.mark.parametrize("max_range", [np.inf, 2.0])
def test_rows_of_a_cast_stay_deferred_and_equal_the_eager_split(office, max_range):
    """A sensor's share of a batched cast: the same bits as slicing the fully converted cast."""
    rng = np.random.default_rng(4)
    o = np.array([14.0, 3.75, 0.4])
    d = _directions(rng, 900, "unit")
    lazy = office.cast(o, d)
    eager = office.cast(o, d)
    full = [eager.point, eager.normal, eager.primitive_id]          # converted: the eager split
    assert all(x is not None for x in full)
    for a, b in ((0, 300), (300, 850), (850, 900)):
        part, ref = lazy.rows(a, b, max_range), eager.rows(a, b, max_range)
        assert part._point is None and part._normal is None          # nothing converted yet
        assert 0 < len(part) == b - a
        for field in ("distance", "material_id", "mesh_id", "primitive_id", "point", "normal"):
            _same(np.asarray(getattr(part, field)), np.asarray(getattr(ref, field)))
    if np.isfinite(max_range):
        assert np.isinf(lazy.rows(0, 900, max_range).distance).sum() > np.isinf(lazy.distance).sum()


def _threads_in_child(value, queue):
    import os

    from wmr_sense.world.world import cast_threads
    os.environ["WMR_SENSE_CAST_THREADS"] = value
    queue.put(cast_threads())


def test_cast_threads_read_once_per_process_and_again_in_a_forked_child(monkeypatch):
    import multiprocessing as mp

    from wmr_sense.world.world import cast_threads
    first = cast_threads()
    monkeypatch.setenv("WMR_SENSE_CAST_THREADS", str(first + 3))
    assert cast_threads() == first                     # cached: no environment lookup per cast
    ctx = mp.get_context("fork")
    queue = ctx.Queue()
    child = ctx.Process(target=_threads_in_child, args=("1", queue))
    child.start()
    child.join(30)
    assert queue.get(timeout=5) == 1                   # a study worker's setting is seen
