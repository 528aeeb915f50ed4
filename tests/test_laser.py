"""Laser scanner in the calibration room against analytic plane and cylinder distances."""
from __future__ import annotations

import math

import numpy as np
import pytest

from wmr_sense.errors import ConfigError
from wmr_sense.sensors.base import MotionHistory
from range_helpers import calibration, rng, room_range, sensor, truth

QUIET = dict(noise=[], sigma_fraction=0.0, mixed_pixels=False)
def _analytic_scan(s, x, y, yaws):
    return np.array([room_range(x, y, yw + a) for yw, a in zip(yaws, s.bearings)])


def test_scan_matches_analytic_planes_and_cylinder():
    w = calibration()
    s = sensor("laser_sick_lms200", z=2.2, fov_deg=360.0, **QUIET)
    x, y, yaw = 0.3, 0.2, 0.4
    m = s.measure(truth(x, y, math.degrees(yaw)), w, rng())
    ref = _analytic_scan(s, x, y, np.full(s.n_beams, yaw))
    clean = ref[:, 1].astype(bool)
    assert clean.sum() > 600
    np.testing.assert_allclose(m.value[clean], ref[clean, 0], atol=1.5e-3)   # 64-facet pillar: < 1 mm
    planes = clean & (np.abs(ref[:, 0] - m.value) < 1e-3)
    assert planes.sum() > 600
    assert m.extra["beam_valid"].all()


def test_cylinder_landmark_distance():
    w = calibration()
    s = sensor("laser_sick_lms200", z=0.5, **QUIET)
    x, y = 0.0, 0.0
    bearing = math.atan2(-1.5 - y, 2.0 - x)                    # lm_yellow at (2, -1.5), r 0.1
    m = s.measure(truth(x, y, math.degrees(bearing)), w, rng())
    centre = s.n_beams // 2
    assert s.bearings[centre] == pytest.approx(0.0, abs=1e-12)
    assert m.value[centre] == pytest.approx(2.5 - 0.1, abs=5e-4)   # 48 facets: r (1 - cos(pi/48)) = 2e-4


def test_noise_statistics_match_the_spec():
    w = calibration()
    s = sensor("laser_sick_lms200", z=2.2, mixed_pixels=False)
    q = sensor("laser_sick_lms200", z=2.2, **QUIET)
    t = truth(0.3, 0.2, 20.0)
    exact = q.measure(t, w, rng()).value
    g = rng(11)
    err = np.concatenate([s.measure(t, w, g).value - exact for _ in range(60)])
    sigma = math.sqrt(0.005 ** 2 + 0.01 ** 2 / 12)          # white 5 mm + 10 mm quantization
    assert abs(err.mean()) < 3e-4
    assert err.std() == pytest.approx(sigma, rel=0.05)
    assert s.noise.variance(np.array([3.0]))[0] == pytest.approx(sigma ** 2)
    assert np.mean(np.abs(err) <= 0.015) > 0.97              # the data sheet's +-15 mm


def test_dark_surface_drops_out_beyond_its_reach():
    w = calibration()
    s = sensor("laser_indoor", z=0.4, **QUIET)
    reach = 4.0 * math.sqrt(0.02 / 0.1)                       # dark_absorber rho = 0.02, square on
    centre = int(np.argmin(np.abs(s.bearings)))
    near = s.measure(truth(-3.5, -2.6 + reach - 0.04, -90.0), w, rng())
    far = s.measure(truth(-3.5, -2.6 + reach + 0.04, -90.0), w, rng())
    assert near.extra["beam_valid"][centre] and near.value[centre] == pytest.approx(reach - 0.04, abs=2e-5)
    assert not far.extra["beam_valid"][centre] and far.value[centre] == 5.6
    wall = s.measure(truth(-0.5, 0.0, 0.0), w, rng())         # matte wall (rho 0.8): reach 11.3 m
    assert wall.extra["beam_valid"][centre] and wall.value[centre] == pytest.approx(5.5, abs=2e-5)


def test_mixed_pixel_at_a_depth_edge():
    """2 mm beside the ir_target's edge (x = 1.5; face y = -3.0, south wall y = -4 behind): the
    footprint rays at -+delta split between target and wall; the reading is sum(w r)/sum(w)."""
    w = calibration()
    s = sensor("laser_sick_lms200", z=0.3, noise=[], mixed_pixels=True)
    x0, y0 = 1.502, -1.0
    m = s.measure(truth(x0, y0, -90.0), w, rng())
    centre = s.n_beams // 2
    delta = math.radians(0.125)
    r_t, r_w = 2.0 / math.cos(delta), 3.0 / math.cos(delta)   # the -delta ray meets the target
    wts = np.array([0.95 * math.cos(delta) / r_t ** 2, 0.8 / 3.0 ** 2, 0.8 * math.cos(delta) / r_w ** 2])
    ranges = np.array([r_t, 3.0, r_w])
    expect = (wts * ranges).sum() / wts.sum()
    assert 2.0 < m.value[centre] < 3.0
    assert m.value[centre] == pytest.approx(expect, abs=1e-4)
    plain = sensor("laser_sick_lms200", z=0.3, **QUIET).measure(truth(x0, y0, -90.0), w, rng())
    assert plain.value[centre] == pytest.approx(3.0, abs=2e-5)


@pytest.mark.parametrize("use_history", [False, True])
def test_rotating_robot_shows_motion_distortion(use_history):
    w = calibration()
    omega, period = 2.0, 0.1                                   # rad/s, one mirror turn in 0.1 s
    s = sensor("laser_indoor", z=2.2, scan_period_s=period, max_range_m=5.6, detect_range_m=None, **QUIET)
    x, y, yaw_end, t_end = 0.3, 0.2, 0.4, 1.0

    class Spin(MotionHistory):
        def at(self, t):
            return truth(x, y, math.degrees(yaw_end + omega * (t - t_end)), t=t, twist=(0, 0, omega))

        def poses_at(self, times):
            return np.array([self.at(float(t)).pose for t in times])

    tr = truth(x, y, math.degrees(yaw_end), t=t_end, twist=(0.0, 0.0, omega), history=Spin() if use_history else None)
    m = s.measure(tr, w, rng())
    dt_beam = period * 0.25 / 360.0
    yaws = yaw_end - omega * (s.n_beams - 1 - np.arange(s.n_beams)) * dt_beam
    ref = _analytic_scan(s, x, y, yaws)
    ok = ref[:, 1].astype(bool) & (ref[:, 0] < 5.5)
    np.testing.assert_allclose(m.value[ok], ref[ok, 0], atol=1.5e-3)
    static = _analytic_scan(s, x, y, np.full(s.n_beams, yaw_end))
    moved = ok & static[:, 1].astype(bool) & (static[:, 0] < 5.5)
    assert np.max(np.abs(m.value[moved] - static[moved, 0])) > 0.1     # the distortion is real


def test_presets_and_bad_values():
    sick, indoor = sensor("laser_sick_lms200"), sensor("laser_indoor")
    assert sick.n_beams == 361 and math.degrees(sick.bearings[-1] - sick.bearings[0]) == pytest.approx(180.0)
    assert indoor.n_beams == 1081 and indoor.spec.max_range_m == 5.6
    assert sensor("laser_sick_lms200", fov_deg=360.0).n_beams == 720
    with pytest.raises(ConfigError):
        sensor("laser_indoor", min_range_m=6.0)
    with pytest.raises(ConfigError):
        sensor("laser_indoor", fov_deg=400.0)


def test_vectorized_arc_matches_the_robot_integrator():
    from wmr_sense.robots.base import se2_exp_step
    from wmr_sense.sensors.laser import arc_poses
    pose, twist = np.array([1.0, -2.0, 0.7]), np.array([0.8, 0.1, -1.3])
    dts = np.array([-0.1, -0.03, -1e-8, 0.0, 0.05])
    ref = np.array([se2_exp_step(pose, twist, dt) for dt in dts])
    np.testing.assert_allclose(arc_poses(pose, twist, dts), ref, atol=1e-12)
