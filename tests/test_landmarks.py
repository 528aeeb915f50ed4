"""Pole/cylinder landmarks from laser scans in the calibration room; the range-bearing model."""
from __future__ import annotations

import math

import numpy as np
import pytest

from wmr_sense.sensors.base import MeasurementModel
from wmr_sense.sensors.landmarks import RangeBearingModel, extract_poles
from range_helpers import calibration, rng, sensor, truth

CYL = {"lm_yellow": (2.0, -1.5), "lm_cyan": (-1.5, 1.5)}


def _laser(**kw):
    return sensor("laser_sick_lms200", z=0.5, type="laser_landmarks", fov_deg=360.0, **kw)


@pytest.mark.parametrize("noisy", [False, True])
def test_cylinders_are_observed_at_their_centres(noisy):
    w = calibration()
    kw = {} if noisy else dict(noise=[], mixed_pixels=False)
    s = _laser(**kw)
    x, y, yaw = 0.2, -0.1, 25.0
    m = s.measure(truth(x, y, yaw), w, rng(4))
    names = [lm.name for lm in w.landmarks]
    seen = {names[int(i)]: (r, b) for r, b, i in m.value if i >= 0}
    assert set(CYL) <= set(seen)
    tol_r, tol_b = (0.03, math.radians(1.0)) if noisy else (0.004, math.radians(0.2))
    for name, (cx, cy) in CYL.items():
        r, b = seen[name]
        assert r == pytest.approx(math.hypot(cx - x, cy - y), abs=tol_r)
        assert abs(float(np.angle(np.exp(1j * (b - (math.atan2(cy - y, cx - x) - math.radians(yaw))))))) < tol_b
    pillar = [r for r, b, i in m.value if i < 0 and abs(r - math.hypot(-2.5 - x, -1.5 - y)) < 0.03]
    assert pillar, "the 0.25 m pillar is a round object without a landmark id"


def test_flat_walls_give_no_poles():
    bearings = np.radians(np.arange(-60, 60.5, 0.5))
    ranges = 3.0 / np.cos(bearings)                         # a straight wall 3 m ahead
    assert extract_poles(ranges, np.ones_like(ranges, bool), bearings, 0.15, 4, 0.3) == []


def test_range_bearing_jacobian_matches_finite_differences():
    model = RangeBearingModel((2.0, -1.5), (0.15, 0.05), math.radians(10.0), 0.02, 0.01)
    for x in (np.array([0.2, -0.1, 0.4]), np.array([-1.0, 2.0, -2.8, 0.5])):
        np.testing.assert_allclose(model.H(x), MeasurementModel.H(model, x), atol=1e-7)
    x = np.array([0.0, 0.0, 0.0])
    z = model.h(x)
    assert z[0] == pytest.approx(math.hypot(2.0 - 0.15, -1.5 - 0.05))
    assert z[1] == pytest.approx(math.atan2(-1.55, 1.85) - math.radians(10.0))


def test_model_of_a_world_landmark_agrees_with_the_extractor():
    w = calibration()
    s = _laser(noise=[], mixed_pixels=False)
    pose = np.array([0.2, -0.1, math.radians(25.0)])
    m = s.measure(truth(*pose[:2], math.degrees(pose[2])), w, rng())
    k = [lm.name for lm in w.landmarks].index("lm_yellow")
    row = [v for v in m.value if int(v[2]) == k][0]
    model = s.measurement_model(w, landmark=k)
    np.testing.assert_allclose(model.residual(row[:2], model.h(pose)), 0.0, atol=5e-3)
