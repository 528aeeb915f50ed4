"""Two-level sonar cone sampling (``coarse_spacing_deg``): the cells partition the fine cone, their
bounds are the true extremes, and the refinement finds the first echo the coarse pass misses."""
from __future__ import annotations

import numpy as np
import pytest

from wmr_sense.config import ConfigError
from wmr_sense.sensors.sonar import SonarBeam, SonarSpec, cone_directions

from range_helpers import sensor, truth, calibration_variant


def _spec(**kw) -> SonarSpec:
    base = dict(type="sonar", beam_width_deg=15.0, ray_spacing_deg=0.5, coarse_spacing_deg=2.0)
    base.update(kw)
    return SonarSpec(**base)


@pytest.mark.parametrize("coarse", [1.0, 2.0, 3.0])
def test_cells_partition_the_fine_cone_and_bound_their_rays(coarse):
    beam = SonarBeam.from_spec(_spec(coarse_spacing_deg=coarse))
    ref = beam.refinement
    n = len(beam.weight)
    members = [ref.cell_rays[ref.cell_ptr[c]:ref.cell_ptr[c + 1]] for c in range(len(ref.coarse))]
    every = np.sort(np.concatenate([ref.coarse] + members))
    np.testing.assert_array_equal(every, np.arange(n))           # each fine ray exactly once
    d = beam.directions
    for c, m in enumerate(members):
        rays = np.concatenate([[ref.coarse[c]], m])
        # every ray of a cell is nearest to its own coarse ray (within rounding of equal distances)
        nearest = (d[rays] @ d[ref.coarse].T).max(axis=1)
        np.testing.assert_allclose(d[rays] @ d[ref.coarse[c]], nearest, atol=1e-12)
        angle = np.arccos(np.clip(d[rays] @ d[ref.coarse[c]], -1, 1))
        assert ref.delta[c] == pytest.approx(angle.max(), abs=1e-12)
        assert ref.w_max[c] == beam.weight[rays].max()
    # the coarse rays are as many as a uniform cone at the coarse spacing (a few merge when snapped)
    target = len(cone_directions(beam.half_extent, np.radians(coarse), "cone")[0])
    assert 0.9 * target <= len(ref.coarse) <= target
    assert ref.delta.max() <= np.radians(coarse)                 # cells are no wider than the coarse spacing
    # neighbours are symmetric
    pairs = {(c, int(k)) for c in range(len(ref.coarse)) for k in ref.nb[ref.nb_ptr[c]:ref.nb_ptr[c + 1]]}
    assert all((k, c) in pairs for c, k in pairs)


def test_uniform_when_no_coarse_spacing():
    beam = SonarBeam.from_spec(_spec(coarse_spacing_deg=None))
    assert beam.refinement is None
    np.testing.assert_array_equal(beam.primary, np.arange(len(beam.weight)))


@pytest.mark.parametrize("kw, word", [({"coarse_spacing_deg": 0.8}, "twice"),
                                      ({"sampling": "fan"}, "sampling: cone")])
def test_bad_two_level_settings_are_refused(kw, word):
    with pytest.raises(Exception) as err:
        _spec(**kw)
    assert word in str(err.value)


def test_the_refinement_finds_the_near_corner_between_coarse_rays():
    """A wall at an angle: its nearest audible point is where the cone's edge meets it, between
    coarse rays.  The coarse pass alone reads long; the refined reading is the uniform one."""
    world = calibration_variant()
    for yaw in (20.0, 35.0, 50.0):
        tr = truth(1.0, 1.5, yaw)
        fine = sensor("sonar_polaroid", ray_spacing_deg=0.5, coarse_spacing_deg=None)
        two = sensor("sonar_polaroid", ray_spacing_deg=0.5, coarse_spacing_deg=3.0)
        coarse = sensor("sonar_polaroid", ray_spacing_deg=3.0, coarse_spacing_deg=None)
        r = {}
        for name, s in (("fine", fine), ("two", two), ("coarse", coarse)):
            req = s.ray_request(tr, None)
            r[name] = s.echoes(req, world.cast(req.origins, req.directions), world).range_m[0]
        assert r["two"] == r["fine"], (yaw, r)
        assert r["coarse"] >= r["fine"]
