"""Expected-range measurement models: h(x) from hypothesised poses by ray cast, vectorized over
poses, against the analytic room geometry; the analytic Jacobian against finite differences of
the analytic ranges."""
from __future__ import annotations

import math

import numpy as np
import pytest

from wmr_sense.sensors.base import MountSpec
from wmr_sense.sensors.loader import sensor_from_dict
from wmr_sense.config import load_yaml
from range_helpers import ROOT, calibration, rng, room_range, sensor, truth

POSES = np.array([[0.3, 0.2, 0.4], [-1.0, 1.0, -2.0], [1.5, -0.5, 3.0], [0.0, -1.0, 1.2]])


def _mounted_laser(xyz, yaw_deg):
    data = dict(load_yaml(ROOT / "sensors" / "laser_sick_lms200.yaml"), fov_deg=360.0, mixed_pixels=False)
    return sensor_from_dict("laser", data, "laser", "", MountSpec(xyz=xyz, rpy_deg=(0.0, 0.0, yaw_deg)))


def _analytic(s, pose, xyz, yaw_deg):
    x, y, phi = pose
    ox = x + math.cos(phi) * xyz[0] - math.sin(phi) * xyz[1]
    oy = y + math.sin(phi) * xyz[0] + math.cos(phi) * xyz[1]
    return np.array([room_range(ox, oy, phi + math.radians(yaw_deg) + a) for a in s.bearings])


def test_expected_ranges_of_many_poses_match_the_room():
    xyz, yaw = (0.2, 0.1, 2.2), 30.0
    s = _mounted_laser(xyz, yaw)
    model = s.measurement_model(calibration())
    z = model.h_many(POSES)                                  # one cast for all poses
    assert z.shape == (len(POSES), s.n_beams)
    for pose, row in zip(POSES, z):
        ref = _analytic(s, pose, xyz, yaw)
        clean = ref[:, 1].astype(bool)
        np.testing.assert_allclose(row[clean], np.minimum(ref[clean, 0], 80.0), atol=1.5e-3)
        np.testing.assert_allclose(model.h(pose), row, atol=1e-9)


def test_analytic_jacobian_matches_finite_differences_of_the_geometry():
    xyz, yaw = (0.2, 0.1, 2.2), 30.0
    s = _mounted_laser(xyz, yaw)
    model = s.measurement_model(calibration())
    pose = POSES[0]
    H = model.H(pose)
    eps = 1e-6
    ref = _analytic(s, pose, xyz, yaw)
    clean = ref[:, 1].astype(bool)
    for i in range(3):
        dp = np.zeros(3)
        dp[i] = eps
        fd = (_analytic(s, pose + dp, xyz, yaw)[:, 0] - _analytic(s, pose - dp, xyz, yaw)[:, 0]) / (2 * eps)
        planes = clean & ref[:, 2].astype(bool)
        np.testing.assert_allclose(H[planes, i], fd[planes], rtol=2e-3, atol=2e-3)


def test_sonar_model_is_the_nearest_surface_in_the_3db_fan():
    w = calibration()
    s = sensor("sonar_polaroid")
    model = s.measurement_model(w)
    assert model.h(np.array([1.0, 0.0, 0.0]))[0] == pytest.approx(4.0, abs=2e-5)
    # turned by 3 deg: the nearest 3 dB-fan ray is the one nearest the wall normal
    z = model.h(np.array([1.0, 0.0, math.radians(3.0)]))[0]
    assert 4.0 - 1e-5 <= z <= 4.0 / math.cos(math.radians(3.0)) + 1e-5
    assert z == pytest.approx(4.0, abs=2e-5)                 # the normal lies inside the +-5.34 deg fan
    R = model.R(np.array([1.0, 0.0, 0.0]))
    assert R[0, 0] == pytest.approx((0.01 * 4.0) ** 2 + 0.001 ** 2 / 12, rel=1e-4)


def test_ring_model_has_one_beam_per_transducer():
    w = calibration()
    s = sensor("sonar_ring24", z=0.0)
    model = s.measurement_model(w)
    z = model.h_many(np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]))
    assert z.shape == (2, 24)
    np.testing.assert_allclose(z[:, 0], [4.8, 3.8], atol=2e-5)      # transducer 0 faces +x, 0.2 m out
    np.testing.assert_allclose(z[0, [6, 12, 18]], [3.8, 4.8, 3.8], atol=2e-5)


def test_ir_model_is_the_axis_ray():
    w = calibration()
    s = sensor("ir_sharp_gp2d12", z=0.3)
    model = s.measurement_model(w)
    assert model.h(np.array([4.5, 0.0, 0.0]))[0] == pytest.approx(0.5, abs=2e-5)
    assert model.H(np.array([4.5, 0.0, 0.0]))[0, 0] == pytest.approx(-1.0, abs=1e-6)


def test_batched_cast_equals_separate_measurements():
    """The simulator's path: every ray sensor's request in one World.cast, split per sensor."""
    w = calibration()
    names = ("sonar_polaroid", "sonar_ring24", "laser_sick_lms200", "laser_indoor", "ir_phase", "ir_sharp_gp2d12")
    sensors = [sensor(n, z=0.4) for n in names]
    tr = truth(0.5, -0.5, 40.0, twist=(0.3, 0.0, 0.5))
    reqs = [s.ray_request(tr, rng(i)) for i, s in enumerate(sensors)]
    o = np.concatenate([np.broadcast_to(r.origins, r.directions.shape) for r in reqs])
    d = np.concatenate([r.directions for r in reqs])
    hits = w.cast(o, d, np.inf)
    start = 0
    for i, (s, r) in enumerate(zip(sensors, reqs)):
        part = hits.rows(start, start + len(r.directions), r.max_range)
        start += len(r.directions)
        batched = s.finish(r, part, tr, w, rng(100 + i))
        alone = s.measure(tr, w, rng(100 + i))
        np.testing.assert_array_equal(np.asarray(batched.value), np.asarray(alone.value))
        assert batched.valid == alone.valid
