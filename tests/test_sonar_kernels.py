"""The sonar's compiled echo loops (wmr_sense/sensors/kernels.py) against the NumPy pipeline they
replaced (tests/sonar_reference.py): the same first echo, bit for bit, over many poses."""
from __future__ import annotations

import math

import numpy as np
import pytest

from wmr_sense.sensors import kernels
from wmr_sense.sensors.sonar import KIND_CROSSTALK, KIND_MULTIPATH
from wmr_sense.world import World

from range_helpers import calibration_variant, truth
from range_helpers import sensor as _preset
from sonar_reference import reference_first_echoes

SMOOTH = {"surface": "specular", "critical_angle_deg": 10.0, "reflectivity": 0.95}


def sensor(preset: str, **overrides):
    """A shipped sonar cast in one pass (uniform cone): what the NumPy pipeline reproduces."""
    return _preset(preset, coarse_spacing_deg=None, **overrides)


def _compiled(s, request, hits, world):
    first = s.echoes(request, hits, world)
    return first.range_m, first.entity, first.kind


def _compare(s, world, poses, max_range=np.inf):
    kinds, winners = [], []
    for k, (x, y, yaw) in enumerate(poses):
        tr = truth(x, y, yaw, t=k / s.spec.rate_hz)
        req = s.ray_request(tr, None)
        hits = world.cast(req.origins, req.directions, max_range)
        (want_r, want_e, want_k), echoes = reference_first_echoes(s, req, hits, world)
        got_r, got_e, got_k = _compiled(s, req, hits, world)
        assert np.array_equal(got_r.view(np.uint64), want_r.view(np.uint64)), (k, got_r, want_r)
        assert np.array_equal(got_e, want_e) and np.array_equal(got_k, want_k)
        kinds.append(echoes.kind)
        winners.append(want_k)
    return np.concatenate(kinds), np.concatenate(winners)


def _poses(rng, n, lo, hi):
    return np.column_stack([rng.uniform(lo[0], hi[0], n), rng.uniform(lo[1], hi[1], n), rng.uniform(-180, 180, n)])


def test_ring_in_the_office_all_firing_with_crosstalk():
    world = World.load("office")
    s = sensor("sonar_ring24", z=0.1, groups=[list(range(24))])
    kinds, winners = _compare(s, world, _poses(np.random.default_rng(1), 12, (10.5, 1.8), (17.5, 5.7)))
    assert np.any(kinds == KIND_CROSSTALK) and np.any(kinds == KIND_MULTIPATH)
    assert np.any(winners == KIND_CROSSTALK)


def test_ring_schedule_in_the_office():
    world = World.load("office")
    s = sensor("sonar_ring24", z=0.1)
    _compare(s, world, _poses(np.random.default_rng(2), 12, (10.5, 1.8), (17.5, 5.7)))


@pytest.mark.parametrize("bounces", [0, 1, 2, 4])
def test_mirror_room_bounces_and_corners(bounces):
    """Specular walls: many bounces, corner paths back to the transducer, their line of sight."""
    world = calibration_variant(sonar={"wall_matte": SMOOTH})
    one = sensor("sonar_polaroid", z=1.5, max_bounces=bounces, side_lobes=True)
    corner = [(-3.5, -2.5, 225.0), (3.5, 2.5, 45.0)]        # facing a corner 1.5 m from both walls
    poses = np.concatenate([corner, _poses(np.random.default_rng(3 + bounces), 16, (-4.5, -3.5), (4.5, 3.5))])
    kinds, winners = _compare(one, world, poses)
    assert np.any(winners == KIND_MULTIPATH) == (bounces >= 1)
    ring = sensor("sonar_ring24", z=1.5, max_bounces=bounces, groups=[list(range(0, 24, 2)), list(range(1, 24, 2))])
    _compare(ring, world, _poses(np.random.default_rng(9 + bounces), 8, (-4.0, -3.0), (4.0, 3.0)))


def test_a_sonar_seeing_nothing():
    world = World.load("office")
    s = sensor("sonar_ring24", z=0.1, groups=[list(range(24))])
    kinds, winners = _compare(s, world, [(14.0, 3.75, 0.0)], max_range=1e-6)     # every ray misses
    assert len(kinds) == 0 and np.all(winners == -1)


def test_take_first_keeps_the_earliest_of_equal_ranges():
    """The fold against a stable sort: by transducer, then range; ties keep the earlier row."""
    rng = np.random.default_rng(5)
    m, n = 4000, 7
    sonar = rng.integers(0, n, m)
    r = rng.choice([0.05, 0.5, 1.0, 1.5, 2.0, 6.0, np.nan], m)      # many exact ties, some out of the window
    e = rng.choice([0.0, 0.005, 0.02, 1.0, np.nan], m)
    entity = np.arange(m)
    best_r, best_e, best_k = np.full(n, np.inf), np.full(n, -1), np.full(n, -1)
    kernels.take_first(best_r, best_e, best_k, sonar, r, e, entity, 3, 0.01, 0.1, 5.0)
    ok = (e >= 0.01) & (r >= 0.1) & (r <= 5.0)
    for s in range(n):
        rows = np.flatnonzero(ok & (sonar == s))
        if len(rows) == 0:
            assert best_r[s] == math.inf and best_e[s] == -1 and best_k[s] == -1
            continue
        pick = rows[np.lexsort((r[rows],))[0]]
        assert best_r[s] == r[pick] and best_e[s] == pick and best_k[s] == 3
