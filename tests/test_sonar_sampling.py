"""Sonar cone sampling: the shipped sampling (rays every 0.5 deg, cast two-level from a 2 deg
coarse pass) reads, noise-free, what a dense uniform sampling reads, within the sensor's own
range noise (docs/sensors.md, "Cone sampling"), and what the uniform 0.5 deg cone reads in all but
a few readings; a coarser uniform one does not.  The study itself is
``benchmarks/sonar_sampling.py``; these tests run it small."""
from __future__ import annotations

import functools
import importlib.util
import sys

import numpy as np
import pytest

from wmr_sense.world import World

from conftest import ROOT

sys.path.insert(0, str(ROOT / "benchmarks"))     # the study and its sibling ``machine``
_spec = importlib.util.spec_from_file_location("sonar_sampling", ROOT / "benchmarks" / "sonar_sampling.py")
study = sys.modules.setdefault("sonar_sampling", importlib.util.module_from_spec(_spec))
_spec.loader.exec_module(study)

CHOSEN_DEG = 0.5        # the recommended uniform spacing for every shipped sonar
SHIPPED = study.Sampling(0.5, 2.0)   # what the shipped files cast: 0.5 deg cells refined from a 2 deg pass
TOO_COARSE_DEG = 1.5    # the ring's original spacing: its first echoes are ~2 sigma off (p95)
FAST = dict(poses=12, reference=0.25)
SLOW = dict(poses=60, reference=0.125)


@functools.lru_cache(maxsize=None)
def office() -> World:
    return World.load("office")


@functools.lru_cache(maxsize=None)
def mounted(spec: str):
    return next(m for m in study.shipped_sonars() if m.spec == spec)


@functools.lru_cache(maxsize=None)
def readings(spec: str, spacing, poses: int):
    return study.readings(mounted(spec).sensor(spacing), office(), study.free_poses(office(), poses, seed=1))


def stats(spec: str, spacing, poses: int, reference: float) -> dict:
    return study.compare(readings(spec, reference, poses), readings(spec, spacing, poses), study.sigma_of(mounted(spec)))


def test_the_shipped_scenarios_mount_three_sonar_files():
    assert sorted(m.spec for m in study.shipped_sonars()) == [
        "sensors/sonar_pioneer16.yaml", "sensors/sonar_polaroid.yaml", "sensors/sonar_ring24.yaml"]


def test_free_poses_are_clear_of_obstacles_and_seeded():
    poses = study.free_poses(office(), 50, seed=3)
    assert poses.shape == (50, 3)
    np.testing.assert_array_equal(poses, study.free_poses(office(), 50, seed=3))
    assert not np.array_equal(poses, study.free_poses(office(), 50, seed=4))
    for z in (0.1, 0.4):
        pts = np.column_stack([poses[:, :2], np.full(50, z)])
        assert np.all(office().obstacle_distance(pts) >= study.CLEARANCE_M)


def test_the_recommendation_is_the_coarsest_spacing_with_every_finer_one_passing():
    ok = {"p95_sigma": 0.5, "agreement": 0.995}
    far = {"p95_sigma": 1.2, "agreement": 0.995}
    lost = {"p95_sigma": 0.5, "agreement": 0.98}
    assert study.recommend({0.5: ok, 1.0: ok, 2.0: far}) == 1.0
    assert study.recommend({0.5: ok, 1.0: lost, 2.0: ok}) == 0.5       # a lucky coarse pass does not count
    assert study.recommend({0.5: far, 1.0: ok}) is None


def test_every_shipped_sonar_casts_the_shipped_sampling():
    assert {str(m.shipped_sampling()) for m in study.shipped_sonars()} == {str(SHIPPED)}


@pytest.mark.parametrize("spec", ["sensors/sonar_ring24.yaml", "sensors/sonar_pioneer16.yaml"])
@pytest.mark.parametrize("sampling", [CHOSEN_DEG, SHIPPED], ids=["uniform", "two-level"])
def test_the_chosen_spacing_reads_the_dense_reference_within_the_range_noise(spec, sampling):
    st = stats(spec, sampling, **FAST)
    assert st["pairs"] >= 100
    assert study.meets(st), st


@pytest.mark.parametrize("spec", ["sensors/sonar_ring24.yaml", "sensors/sonar_pioneer16.yaml"])
def test_two_level_sampling_reads_what_the_uniform_fine_cone_reads(spec):
    """The two-level rays are a subset of the fine cone's rays, so its first echo is never
    earlier than the uniform one and it hears nothing the uniform cone does not; where the coarse
    pass keeps the cell of the fine first echo, the reading is the uniform one (measured:
    98.6-99.4 % of the readings)."""
    (r0, h0), (r1, h1) = readings(spec, CHOSEN_DEG, FAST["poses"]), readings(spec, SHIPPED, FAST["poses"])
    same = (h0 == h1) & (~h0 | (r0 == r1))
    assert same.mean() >= 0.98, same.mean()
    assert not np.any(h1 & ~h0)
    assert np.all(r1[h1] >= r0[h1] - 1e-9)


@pytest.mark.parametrize("spec", ["sensors/sonar_ring24.yaml", "sensors/sonar_pioneer16.yaml"])
def test_a_coarser_spacing_misses_the_criterion(spec):
    st = stats(spec, TOO_COARSE_DEG, **FAST)
    assert not study.meets(st), st
    assert st["p95_sigma"] > 1.3


@pytest.mark.slow
@pytest.mark.parametrize("spec", ["sensors/sonar_ring24.yaml", "sensors/sonar_pioneer16.yaml",
                                  "sensors/sonar_polaroid.yaml"])
def test_the_chosen_spacing_meets_the_criterion_against_a_denser_reference_on_more_poses(spec):
    assert study.meets(stats(spec, CHOSEN_DEG, **SLOW))
    assert study.meets(stats(spec, SHIPPED, **SLOW))
    assert not study.meets(stats(spec, TOO_COARSE_DEG, **SLOW))
