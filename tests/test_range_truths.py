"""The expected-range model (h, H, R of a range reading) against exact geometry.

The world here is a handful of exact planes (a 10 m x 8 m room, a floor and a sloped wall) cast
in float64, so ranges and derivatives are checked to 1e-9 against hand geometry: the world
frame rays Rz(phi) o + p and Rz(phi) d, the nearest ray of each beam, ray-plane distances
r = (c - n.o) / n.d, and central finite differences of those distances.  The world counts its
casts, so the promise that h, H and R at one pose cost one cast is checked too.
"""
from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from wmr_sense.sensors.range_model import BeamRangeModel, ExpectedRange

SLOPE_N = np.array([-0.6, -0.3, 0.8]) / np.linalg.norm([-0.6, -0.3, 0.8])   # a wall leaning back
SLOPE_C = SLOPE_N @ np.array([3.0, 0.0, 0.0])


class PlaneWorld:
    """Planes n.p = c, each seen from the side n.p > c (the normal faces the room)."""

    def __init__(self, planes):
        self.planes = [(np.asarray(n, float), float(c)) for n, c in planes]
        self.casts = 0
        self.rays = 0

    def cast(self, origins, directions, max_range=np.inf):
        self.casts += 1
        d = np.asarray(directions, float).reshape(-1, 3)
        d = d / np.linalg.norm(d, axis=1, keepdims=True)
        o = np.broadcast_to(np.asarray(origins, float).reshape(-1, 3), d.shape)
        self.rays += len(d)
        best, normal = np.full(len(d), np.inf), np.zeros((len(d), 3))
        for n, c in self.planes:
            nd = d @ n
            with np.errstate(divide="ignore", invalid="ignore"):
                t = (c - o @ n) / nd
            take = (nd < 0) & (t > 0) & (t < best)
            best[take], normal[take] = t[take], n
        far = best > max_range
        best[far], normal[far] = np.inf, 0.0
        return SimpleNamespace(distance=best, normal=normal, point=o + best[:, None] * d)


def room(slope=True):
    planes = [((1, 0, 0), -5.0), ((-1, 0, 0), -5.0), ((0, 1, 0), -4.0), ((0, -1, 0), -4.0), ((0, 0, 1), 0.0)]
    return PlaneWorld(planes + ([(SLOPE_N, SLOPE_C)] if slope else []))


def rz(phi, v):
    c, s = math.cos(phi), math.sin(phi)
    v = np.asarray(v, float)
    return np.stack([c * v[..., 0] - s * v[..., 1], s * v[..., 0] + c * v[..., 1], v[..., 2]], axis=-1)


def exact_ranges(world, pose, origins_b, dirs_b, beam, n_beams, max_range):
    """Per beam: the nearest of its rays from pose, by plane geometry one ray at a time."""
    x, y, phi = pose[:3]
    out = np.full(n_beams, max_range)
    for o, d, k in zip(origins_b, dirs_b, beam):
        ow = rz(phi, o) + [x, y, 0.0]
        dw = rz(phi, d) / np.linalg.norm(d)
        for n, c in world.planes:
            nd = dw @ n
            if nd < 0:
                t = (c - ow @ n) / nd
                if 0 < t <= max_range:
                    out[k] = min(out[k], t)
    return out


def fd_jacobian(fun, pose, eps=1e-6):
    cols = []
    for i in range(3):
        dp = np.zeros(3)
        dp[i] = eps
        cols.append((fun(pose + dp) - fun(pose - dp)) / (2 * eps))
    return np.stack(cols, axis=-1)


# a tilted scanner (rays 0.05 down) with a lever arm, beams 40 deg apart, one ray each
LASER_O = np.tile([0.3, -0.1, 0.5], (9, 1))
LASER_D = np.column_stack([np.cos(np.radians(np.arange(9) * 40.0)), np.sin(np.radians(np.arange(9) * 40.0)),
                           np.full(9, -0.05)])
# a bundle sensor: 4 beams of 3 rays each (different levers, non-unit directions), grouped by beam
BUNDLE_O = np.array([[0.2, 0.0, 0.3]] * 3 + [[0.0, 0.2, 0.3]] * 3 + [[-0.2, 0.0, 0.3]] * 3 + [[0.1, -0.2, 0.3]] * 3)
BUNDLE_D = np.array([[2, 0.3, 0], [2, -0.3, 0], [2, 0, -0.02], [0.2, 1, 0], [-0.2, 1, 0], [0, 1, 0.05],
                     [-3, 0.5, 0], [-3, -0.5, 0], [-3, 0, 0], [0.7, -1, 0.0], [0.5, -1, 0], [0.6, -1, -0.03]])
BUNDLE_BEAM = np.repeat(np.arange(4), 3)
POSES = np.array([[0.4, -0.3, 0.35], [-1.2, 0.8, 2.4], [1.0, 1.5, -1.9]])


def test_expected_ranges_are_the_nearest_ray_of_each_beam_by_plane_geometry():
    for o, d, beam, n in ((LASER_O, LASER_D, np.arange(9), 9), (BUNDLE_O, BUNDLE_D, BUNDLE_BEAM, 4)):
        w = room()
        er = ExpectedRange(w, o, d, beam, n, 30.0)
        got = er(POSES)
        ref = np.array([exact_ranges(w, p, o, d, beam, n, 30.0) for p in POSES])
        assert got.shape == (3, n)
        np.testing.assert_allclose(got, ref, rtol=0, atol=1e-9)
        assert np.all(ref < 30.0) and np.unique(np.round(ref, 6)).size == ref.size   # all distinct hits


@pytest.mark.parametrize("which", ["laser", "bundle"])
def test_analytic_jacobian_of_many_poses_equals_finite_differences_of_the_geometry(which):
    """(M, K, 3) from one cast, pose by pose equal to central differences of the exact ranges;
    the sloped wall's normal has a z part and the rays point down (the n_z d_z term of n.D)."""
    o, d, beam, n = (LASER_O, LASER_D, np.arange(9), 9) if which == "laser" else (BUNDLE_O, BUNDLE_D, BUNDLE_BEAM, 4)
    w = room()
    er = ExpectedRange(w, o, 2.5 * d, beam, n, 30.0)          # directions of any length
    ranges, jac = er.ranges_and_jacobian(POSES)
    assert ranges.shape == (3, n) and jac.shape == (3, n, 3)
    for p, r, j in zip(POSES, ranges, jac):
        ref = exact_ranges(w, p, o, d, beam, n, 30.0)
        np.testing.assert_allclose(r, ref, atol=1e-9)
        fd = fd_jacobian(lambda q: exact_ranges(w, q, o, d, beam, n, 30.0), p)
        np.testing.assert_allclose(j, fd, atol=2e-6)
        assert np.all(np.abs(j).max(axis=1) > 0.05)          # every beam sees a wall
    flat = np.array([exact_ranges(room(slope=False), p, o, d, beam, n, 30.0) for p in POSES])
    assert np.sum(np.abs(flat - ranges) > 1e-3) >= 2          # the sloped wall is among the hits


def test_beams_beyond_the_maximum_range_read_it_with_zero_derivatives():
    """A real world's cast: the 1.5 m scanner in the calibration room sees the east wall 1 m away
    and nothing within range elsewhere."""
    from range_helpers import calibration
    dirs = np.array([[1.0, 0, 0], [0, 1.0, 0], [-1.0, 0, 0]])
    er = ExpectedRange(calibration(), np.zeros((3, 3)) + [0, 0, 2.0], dirs, np.arange(3), 3, 1.5)
    r, jac = er.ranges_and_jacobian(np.array([[4.0, 0.0, 0.0]]))
    np.testing.assert_allclose(r[0], [1.0, 1.5, 1.5], atol=2e-6)
    np.testing.assert_allclose(jac[0, 0], [-1.0, 0.0, 0.0], atol=1e-6)
    assert np.array_equal(jac[0, 1:], np.zeros((2, 3))) and jac.dtype == float


def test_a_grazing_hit_has_zero_derivatives_not_infinities():
    """A hit whose surface normal is (nearly) perpendicular to the ray gives no usable slope."""

    class Grazing(PlaneWorld):
        def cast(self, origins, directions, max_range=np.inf):
            hits = super().cast(origins, directions, max_range)
            hits.normal[0] = [0.0, 1.0, 0.0]                          # parallel to the +x ray
            hits.normal[1] = [-1e-12, -math.sqrt(1 - 1e-24), 0.0]     # n.d = -1e-12
            return hits

    er = ExpectedRange(Grazing(room(slope=False).planes), np.zeros((3, 3)), [[1.0, 0, 0], [1.0, 0, 0], [0, 1.0, 0]],
                       np.arange(3), 3, 30.0)
    r, jac = er.ranges_and_jacobian(np.zeros((1, 3)))
    np.testing.assert_allclose(r[0], [5.0, 5.0, 4.0])
    assert np.array_equal(jac[0, :2], np.zeros((2, 3)))
    np.testing.assert_allclose(jac[0, 2], [0.0, -1.0, 0.0], atol=1e-12)


def test_rays_must_be_grouped_by_beam_and_labels_may_be_floats():
    w = room()
    with pytest.raises(ValueError, match="grouped by beam"):
        ExpectedRange(w, BUNDLE_O, BUNDLE_D, np.array([0, 1, 0, 1, 2, 2, 3, 3, 3, 2, 1, 0]), 4, 30.0)
    as_float = ExpectedRange(w, BUNDLE_O.tolist(), BUNDLE_D.tolist(), BUNDLE_BEAM.astype(float), 4, 30.0)
    plain = ExpectedRange(w, BUNDLE_O, BUNDLE_D, BUNDLE_BEAM, 4, 30.0)
    np.testing.assert_array_equal(as_float(POSES), plain(POSES))
    np.testing.assert_array_equal(as_float.subset([1, 3])(POSES), plain(POSES)[:, [1, 3]])
    deltas = np.array([[0.1, 0.0, 0.2]] * 4)
    np.testing.assert_array_equal(as_float.moved(deltas)(POSES), plain.moved(deltas)(POSES))


def compose(p, dl):
    """p (+) dl: the pose reached by the body motion dl = (dx, dy, dphi) from p."""
    return np.array([p[0] + math.cos(p[2]) * dl[0] - math.sin(p[2]) * dl[1],
                     p[1] + math.sin(p[2]) * dl[0] + math.cos(p[2]) * dl[1], p[2] + dl[2]])


@pytest.mark.parametrize("which", ["laser", "bundle"])
def test_moved_beams_are_cast_from_the_composed_poses(which):
    """Beam k of ``moved(deltas)`` at x reads what beam k of the unmoved sensor reads at
    x (+) delta_k; its analytic Jacobian is the finite difference of that."""
    o, d, beam, n = (LASER_O, LASER_D, np.arange(9), 9) if which == "laser" else (BUNDLE_O, BUNDLE_D, BUNDLE_BEAM, 4)
    w = room()
    er = ExpectedRange(w, o, d, beam, n, 30.0)
    rng = np.random.default_rng(4)
    deltas = np.column_stack([rng.uniform(-0.4, 0.4, n), rng.uniform(-0.4, 0.4, n), rng.uniform(-0.6, 0.6, n)])
    mv = er.moved(deltas)
    assert mv.n_beams == n and mv.max_range_m == 30.0 and mv.world is w

    def ref(p):
        return np.array([exact_ranges(w, compose(p, deltas[k]), o, d, beam, n, 30.0)[k] for k in range(n)])

    for p in POSES:
        np.testing.assert_allclose(mv(p[None])[0], ref(p), atol=1e-9)
        r, jac = mv.ranges_and_jacobian(p[None])
        np.testing.assert_allclose(r[0], ref(p), atol=1e-9)
        np.testing.assert_allclose(jac[0], fd_jacobian(ref, p), atol=2e-6)
    np.testing.assert_allclose(er.moved(np.zeros((n, 3)))(POSES), er(POSES), atol=1e-12)
    np.testing.assert_allclose(mv.subset([0, 2])(POSES), mv(POSES)[:, [0, 2]], atol=1e-12)


@pytest.mark.parametrize("which", ["laser", "bundle"])
def test_subset_is_the_same_sensor_restricted_and_renumbered(which):
    o, d, beam, n = (LASER_O, LASER_D, np.arange(9), 9) if which == "laser" else (BUNDLE_O, BUNDLE_D, BUNDLE_BEAM, 4)
    w = room()
    er = ExpectedRange(w, o, d, beam, n, 30.0)
    keep = [1, 3] if n == 4 else [0, 4, 5, 8]
    sub = er.subset(keep)
    assert sub.n_beams == len(keep) and sub.max_range_m == 30.0 and sub.world is w
    rays = np.isin(beam, keep)
    assert np.array_equal(sub.beam, np.repeat(np.arange(len(keep)), 3 if n == 4 else 1))
    np.testing.assert_array_equal(sub.origins_b, er.origins_b[rays])
    np.testing.assert_allclose(sub.directions_b, er.directions_b[rays], rtol=0, atol=1e-15)
    np.testing.assert_allclose(sub(POSES), er(POSES)[:, keep], atol=1e-12)
    r, j = sub.ranges_and_jacobian(POSES)
    r0, j0 = er.ranges_and_jacobian(POSES)
    np.testing.assert_allclose(r, r0[:, keep], atol=1e-12)
    np.testing.assert_allclose(j, j0[:, keep], atol=1e-12)
    w.rays = 0
    sub(POSES[:1])
    assert w.rays == rays.sum()                              # only the kept beams' rays are cast
    one = er.subset([2])
    np.testing.assert_allclose(one(POSES), er(POSES)[:, [2]], atol=1e-12)
    np.testing.assert_array_equal(er.subset(np.asarray(keep, dtype=float))(POSES), sub(POSES))   # labels as floats


def variance(r):
    return (0.01 * np.asarray(r)) ** 2 + 1e-6


def laser_model(world=None, **kw):
    er = ExpectedRange(world or room(), LASER_O, LASER_D, np.arange(9), 9, 30.0)
    return BeamRangeModel(er, variance, **kw)


def test_beam_model_h_H_R_are_the_geometry_and_cost_one_cast():
    w = room()
    m = laser_model(w)
    assert m.dim == 9 and m.angular == (False,) * 9 and not m.sweeps
    assert np.array_equal(m.time_offsets, np.zeros(9)) and m.pose_variance is None
    x = [1, -1, 2, 0, 0]                                      # a longer state, given as integers
    ref = exact_ranges(w, np.array([1.0, -1.0, 2.0]), LASER_O, LASER_D, np.arange(9), 9, 30.0)
    np.testing.assert_allclose(m.h(x), ref, atol=1e-9)
    H = m.H(x)
    assert H.shape == (9, 5) and np.array_equal(H[:, 3:], np.zeros((9, 2)))
    fd = fd_jacobian(lambda q: exact_ranges(w, q, LASER_O, LASER_D, np.arange(9), 9, 30.0), np.array([1.0, -1.0, 2.0]))
    np.testing.assert_allclose(H[:, :3], fd, atol=2e-6)
    np.testing.assert_allclose(m.R(x), np.diag(variance(ref)), rtol=1e-12)
    np.testing.assert_allclose(m.h(np.array(x, float)), ref, atol=1e-9)
    m.H(np.array([1.0, -1.0, 2.0, 0.3, -0.2]))               # other velocities, same pose
    assert w.casts == 1                                       # one cast for h, H, R at the pose
    z = m.h(x)
    z[0] = -1.0                                               # h hands out a copy
    assert m.h(x)[0] == pytest.approx(ref[0])
    m.H([0, 0, 0])
    m.h([0, 0, 0])
    assert w.casts == 2
    m.H(np.array([0.5, 0.5, 1.0, 0.2, 0.1]))                # H first: h and R at that pose cast nothing more
    m.h(np.array([0.5, 0.5, 1.0, 0.2, 0.1]))
    m.R(np.array([0.5, 0.5, 1.0, 0.2, 0.1]))
    assert w.casts == 3
    np.testing.assert_allclose(m.R(), np.diag(variance(np.full(9, 30.0))), rtol=1e-12)   # at the maximum range
    np.testing.assert_allclose(m.h_many(POSES), m.expected(POSES), atol=0)
    assert m.residual([3, 10], [1, 2.5]).tolist() == [2.0, 7.5]                     # no wrapping
    assert m.residual([3, 10], [1, 2.5]).dtype == float


def test_time_offsets_and_pose_variance_enter_as_given():
    w = room()
    offs = -0.01 * np.arange(8, -1, -1)
    m = laser_model(w, time_offsets=offs, pose_variance=4e-4)
    assert np.array_equal(m.time_offsets, offs) and m.sweeps
    assert np.array_equal(m.pose_variance, np.full(9, 4e-4))
    x = POSES[0]
    np.testing.assert_allclose(m.R(x), np.diag(variance(m.h(x)) + 4e-4), rtol=1e-12)
    np.testing.assert_allclose(m.R(), np.diag(variance(np.full(9, 30.0)) + 4e-4), rtol=1e-12)
    assert laser_model(w, time_offsets=0.5).time_offsets.tolist() == [0.5] * 9
    assert not laser_model(w, time_offsets=0.5).sweeps
    sub = m.subset([0, 3])
    assert np.array_equal(sub.pose_variance, [4e-4, 4e-4]) and np.array_equal(sub.time_offsets, offs[[0, 3]])


def test_subset_moved_and_pose_variance_keep_the_last_cast():
    w = room()
    m = laser_model(w, time_offsets=-0.01 * np.arange(8, -1, -1))
    x = POSES[1]
    h, H = m.h(x), m.H(x)
    assert w.casts == 1
    fresh = laser_model(w).subset(np.array([1.0, 4.0, 7.0]))   # before any cast, rows as floats
    np.testing.assert_array_equal(fresh.h(x), h[[1, 4, 7]])
    assert w.casts == 2
    rows = [1, 4, 7]
    sub = m.subset(rows)
    assert sub.dim == 3 and np.array_equal(sub.time_offsets, m.time_offsets[rows]) and sub.pose_variance is None
    np.testing.assert_array_equal(sub.h(x), h[rows])
    np.testing.assert_array_equal(sub.H(x), H[rows])
    assert w.casts == 2                                       # carried over: nothing cast
    np.testing.assert_allclose(sub.h(POSES[2]), m.h(POSES[2])[rows], atol=1e-12)
    assert w.casts == 4
    pv = sub.with_pose_variance([1e-4, 2e-4, 3e-4])
    np.testing.assert_array_equal(pv.h(POSES[2]), sub.h(POSES[2]))
    np.testing.assert_array_equal(pv.H(POSES[2]), sub.H(POSES[2]))
    assert w.casts == 4
    assert pv.expected is sub.expected and pv.variance is sub.variance
    np.testing.assert_array_equal(pv.time_offsets, sub.time_offsets)
    np.testing.assert_allclose(np.diag(pv.R(POSES[2])), variance(sub.h(POSES[2])) + [1e-4, 2e-4, 3e-4], rtol=1e-12)
    scalar = sub.with_pose_variance(5e-4).subset([0, 2])
    np.testing.assert_allclose(np.diag(scalar.R(POSES[2])), variance(sub.h(POSES[2])[[0, 2]]) + 5e-4, rtol=1e-12)
    deltas = np.zeros((3, 3)) + [0.2, -0.1, 0.3]
    mv = sub.moved(deltas)
    assert np.array_equal(mv.time_offsets, sub.time_offsets) and mv.variance is sub.variance and mv.dim == 3
    np.testing.assert_allclose(mv.h(x), m.h(compose(x, deltas[0]))[rows], atol=1e-9)


def test_lines_of_sight_and_planar_directions_by_hand():
    """``visible``: a segment is clear when nothing is hit more than 1 mm before its end (the east
    wall of the calibration room is the plane x = 5); ``planar_directions`` keeps the angles' shape."""
    from range_helpers import calibration
    from wmr_sense.sensors.ranging import planar_directions, visible
    ends = np.array([[4.99, 0.0, 1.0], [5.0005, 0.0, 1.0], [5.002, 0.0, 1.0], [5.5, 0.0, 1.0], [0.0, 3.9, 1.0]])
    got = visible(calibration(), np.zeros((5, 3)) + [0.0, 0.0, 1.0], ends)
    assert got.dtype == bool and got.tolist() == [True, True, False, False, True]
    empty = visible(calibration(), np.zeros((0, 3)), np.zeros((0, 3)))
    assert empty.shape == (0,) and empty.dtype == bool
    a = np.array([[0.0, math.pi / 2], [math.pi, -math.pi / 2]])
    np.testing.assert_allclose(planar_directions(a), [[[1, 0, 0], [0, 1, 0]], [[-1, 0, 0], [0, -1, 0]]], atol=1e-15)


def test_a_delayed_reading_keeps_the_validity_of_the_beam_it_was_read_from():
    """With a ``latency`` piece of one period, each reading is the previous period's: a beam
    without a return, delayed, is still no return (invalid, max range) whatever the beam reads
    now, and a return, delayed, stays a valid reading of its own range."""
    from wmr_sense.sensors.ranging import RangeNoise, RangeSpec

    spec = RangeSpec(type="range", rate_hz=10.0, min_range_m=0.1, max_range_m=8.0,
                     noise=[{"type": "latency", "delay_s": 0.1}])
    noise = RangeNoise(spec, 2)
    rng = np.random.default_rng(0)
    noise.reset(rng)
    frames = [([1.0, 2.0], [False, True]), ([3.0, 4.0], [True, False]), ([5.0, 6.0], [True, True])]
    out = [noise.apply(np.array(r), np.array(d), rng) for r, d in frames]
    (r0, v0), (r1, v1), (r2, v2) = out
    assert not v0.any() and np.array_equal(r0, [8.0, 8.0])            # nothing a period old yet
    assert np.array_equal(v1, [False, True]) and np.array_equal(r1, [8.0, 2.0])
    assert np.array_equal(v2, [True, False]) and np.array_equal(r2, [3.0, 8.0])


def test_a_beam_without_a_return_is_invalid_through_proportional_and_chain_noise():
    """The undetected beam's placeholder passes every noise piece as a number: with proportional
    noise and a white piece it comes out invalid at the maximum range, the detected beam valid."""
    from wmr_sense.sensors.ranging import RangeNoise, RangeSpec

    spec = RangeSpec(type="range", rate_hz=10.0, max_range_m=8.0, sigma_fraction=0.01,
                     noise=[{"type": "white", "sigma": 0.001}])
    noise = RangeNoise(spec, 2)
    rng = np.random.default_rng(1)
    noise.reset(rng)
    r, valid = noise.apply(np.array([1.0, 2.0]), np.array([False, True]), rng)
    assert np.array_equal(valid, [False, True]) and r[0] == 8.0
    assert r.dtype == np.float64 and abs(r[1] - 2.0) < 0.2
