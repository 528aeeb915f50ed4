"""Sonar (book Sec 4.4.1) in the calibration room against closed-form truth."""
from __future__ import annotations

import math

import numpy as np
import pytest

from wmr_sense.errors import ConfigError
from wmr_sense.sensors.sonar import (GAMMA_AIR, R_AIR_J_KG_K, equivalent_beam_angle, mu_a_from_beam_width,
                                     mu_a_from_radius, piston_pattern, speed_of_sound)
from range_helpers import calibration, calibration_variant, rng, sensor, truth

QUIET = dict(sigma_fraction=0.0, noise=[])          # noise-free device for geometry checks


# ------------------------------------------------------------------ beam and sound: closed forms
def test_speed_of_sound_is_sqrt_gamma_R_T():
    assert speed_of_sound(293.15) == pytest.approx(343.2, abs=0.05)       # estimation.md 1.3 [DERIVED]
    assert speed_of_sound(273.0) / speed_of_sound(293.0) == pytest.approx(math.sqrt(273.0 / 293.0), rel=1e-15)


def test_beam_half_power_and_book_radius_formula():
    theta = math.radians(15.0)
    mu_a = mu_a_from_beam_width(theta)
    assert piston_pattern(theta / 2, mu_a) == pytest.approx(0.5, abs=1e-4)
    mu = 2 * math.pi * 49.4e3 / speed_of_sound(293.15)
    a_book = 1.6 / (mu * math.sin(theta / 2))                              # book L3137, rounded root
    assert mu_a_from_radius(a_book, 49.4e3, speed_of_sound(293.15)) == pytest.approx(mu_a, rel=0.011)


def test_equivalent_beam_angle_matches_the_integral_of_the_two_way_pattern():
    mu_a = 17.4
    th = np.linspace(0, math.pi / 2, 200001)
    integral = np.trapezoid(piston_pattern(th, mu_a) ** 2 * 2 * math.pi * np.sin(th), th)
    assert equivalent_beam_angle(mu_a) == pytest.approx(integral, rel=0.02)


def test_polaroid_preset_beam():
    s = sensor("sonar_polaroid")
    b = s.core.beam
    assert math.degrees(2 * b.half_3db) == pytest.approx(10.68, abs=0.05)
    assert math.degrees(b.half_extent) == pytest.approx(12.75, abs=0.05)   # first null of J1
    assert b.weight.max() == pytest.approx(1.0) and b.weight.min() >= 0.0
    assert np.all(b.off_axis <= b.half_extent + 1e-12)
    np.testing.assert_allclose(np.linalg.norm(b.directions, axis=1), 1.0)
    fan = sensor("sonar_polaroid", sampling="fan", coarse_spacing_deg=None).core.beam
    steps = math.floor(12.75 / s.spec.ray_spacing_deg)          # rays every ray_spacing_deg out to 12.75 deg
    assert len(fan.weight) == 2 * steps + 1 and np.allclose(fan.directions[:, 2], 0.0)
    m = sensor("sonar_polaroid", sampling="fan", coarse_spacing_deg=None, **QUIET).measure(truth(1.0, 0.0, 0.0), calibration(), rng())
    assert m.value == pytest.approx(4.0, abs=2e-5)


# ------------------------------------------------------------------ square on, within accuracy
def test_square_on_reads_the_wall_distance():
    w = calibration()
    m = sensor("sonar_polaroid", **QUIET).measure(truth(1.0, 0.0, 0.0), w, rng())
    assert m.valid and m.extra["echo"] == "wall_east" and m.extra["echo_kind"] == "direct"
    assert m.value == pytest.approx(4.0, abs=2e-5)
    assert m.extra["time_of_flight_s"] == pytest.approx(8.0 / speed_of_sound(293.15), rel=1e-5)


def test_square_on_noise_within_the_book_accuracy():
    w, s, g = calibration(), sensor("sonar_polaroid"), rng(3)
    z = np.array([s.measure(truth(1.0, 0.0, 0.0), w, g).value for _ in range(400)])
    err = (z - 4.0) / 4.0
    assert abs(err.mean()) < 0.0015                 # unbiased
    assert np.std(err) == pytest.approx(0.01, rel=0.12)   # sigma_fraction 1 %
    assert np.mean(1 - np.abs(err) >= 0.98) > 0.93  # book: 98-99.1 % accuracy


# ------------------------------------------------------------------ specular: the critical angle
@pytest.mark.parametrize("bounces", [0, 2])
def test_glass_echo_vanishes_past_critical_angle_plus_half_beam(bounces):
    w = calibration()
    s = sensor("sonar_polaroid", max_range_m=2.3, max_bounces=bounces, **QUIET)
    b = s.core.beam
    crit = 12.0                                     # glass critical_angle_deg
    seen = math.degrees(b.half_3db) + crit - 0.5   # the 3 dB edge ray still meets glass within 12 deg
    gone = math.degrees(b.half_extent) + crit + 0.5
    # sonar 1.5 m in front of the glass panel (face y = 3.0), turned away from its normal by beta
    m_seen = s.measure(truth(-2.5, 1.5, 90.0 - seen), w, rng())
    m_gone = s.measure(truth(-2.5, 1.5, 90.0 - gone), w, rng())
    m_on = s.measure(truth(-2.5, 1.5, 90.0), w, rng())
    assert m_on.extra["echo"] == "glass_panel" and m_on.value == pytest.approx(1.5, abs=2e-5)
    assert m_seen.valid and m_seen.extra["echo"] == "glass_panel"
    assert not m_gone.valid and m_gone.extra["echo"] is None and m_gone.value == 2.3


def test_diffuse_wall_returns_weakly_at_wide_angles():
    w = calibration()
    s = sensor("sonar_polaroid", **QUIET)
    m = s.measure(truth(1.5, 0.0, 50.0), w, rng())   # matte east wall at 50 deg: cos^2 rule, still heard?
    # energy of the best ray: P^2 rho cos^2(psi) / R^2 with psi >= 50 - 12.75 deg; heard iff >= 1/10^2
    psi = math.radians(50.0 - math.degrees(s.core.beam.half_3db))
    r = 3.5 / math.cos(psi)
    heard = 0.25 * 0.9 * math.cos(psi) ** 2 / r ** 2 >= 1e-2
    assert not heard and (not m.valid or m.extra["echo"] != "wall_east")
    m2 = s.measure(truth(1.5, 0.0, 20.0), w, rng())
    assert m2.valid and m2.extra["echo"] == "wall_east" and m2.value < 3.5 / math.cos(math.radians(20.0))


# ------------------------------------------------------------------ multipath in a corner
def test_corner_multipath_reads_the_vertex_distance():
    smooth = {"surface": "specular", "critical_angle_deg": 10.0, "reflectivity": 0.95}
    w = calibration_variant(sonar={"wall_matte": smooth})
    sx, sy = -3.5, -2.5                             # 1.5 m from both walls of the SW corner (-5, -4)
    vertex = math.hypot(sx + 5.0, sy + 4.0)         # corner reflector: the vertex distance 2.1213 m
    m = sensor("sonar_polaroid", z=1.5, **QUIET).measure(truth(sx, sy, 225.0), w, rng())
    assert m.valid and m.extra["echo_kind"] == "multipath"
    assert m.value == pytest.approx(vertex, abs=0.01)
    assert m.value > 1.5 + 0.1                      # too long: the walls are 1.5 m away
    none = sensor("sonar_polaroid", z=1.5, max_bounces=0, **QUIET).measure(truth(sx, sy, 225.0), w, rng())
    assert not none.valid                           # without the bounce ray the corner is silent
    matte = sensor("sonar_polaroid", z=1.5, **QUIET).measure(truth(sx, sy, 225.0), calibration(), rng())
    assert matte.extra["echo_kind"] == "direct" and matte.value < vertex


def test_mirror_then_diffuse_gives_the_too_long_path():
    """22 deg off the glass normal (no direct glass echo) the beam is mirrored onto lm_cyan: the
    retrace reading is the distance from the sonar's mirror image (-2.5, 4.5) to the cylinder."""
    w = calibration()
    m = sensor("sonar_polaroid", **QUIET).measure(truth(-2.5, 1.5, 90.0 - 22.0), w, rng())
    image_to_cylinder = math.hypot(-1.5 + 2.5, 1.5 - 4.5) - 0.1
    assert m.valid and m.extra["echo_kind"] == "multipath" and m.extra["echo"] == "lm_cyan"
    assert m.value == pytest.approx(image_to_cylinder, abs=0.01)
    assert m.value > 1.5 / math.cos(math.radians(22.0))   # longer than the glass that mirrored it


# ------------------------------------------------------------------ timing and gates
def test_cold_air_biases_the_reading_by_the_speed_ratio():
    w = calibration_variant(temperature_K=273.0)
    s = sensor("sonar_polaroid", assumed_temperature_K=293.0, **QUIET)
    m = s.measure(truth(1.0, 0.0, 0.0), w, rng())
    warm = sensor("sonar_polaroid", assumed_temperature_K=273.0, **QUIET).measure(truth(1.0, 0.0, 0.0), w, rng())
    assert warm.value / m.value == pytest.approx(math.sqrt(273.0 / 293.0), rel=1e-9)
    assert m.value == pytest.approx(4.0 * math.sqrt(293.0 / 273.0), rel=1e-6)
    assert m.extra["time_of_flight_s"] == pytest.approx(8.0 / math.sqrt(GAMMA_AIR * R_AIR_J_KG_K * 273.0), rel=1e-6)


def test_blanking_and_max_range_give_no_echo():
    w = calibration()
    s = sensor("sonar_polaroid", **QUIET)
    near = s.measure(truth(4.9, 0.0, 0.0), w, rng())        # wall 0.1 m away < 0.12 m blanking
    assert not near.valid and near.value == 5.0 and near.extra["echo"] is None
    far = sensor("sonar_polaroid", max_range_m=3.9, **QUIET).measure(truth(1.0, 0.0, 0.0), w, rng())
    assert not far.valid and far.value == 3.9


def test_side_lobe_gives_a_false_short_reading():
    w = calibration()
    sx, sy = 1.0, 0.0
    cx, cy, r = 2.0, -1.5, 0.1                      # lm_yellow cylinder
    bearing = math.degrees(math.atan2(cy - sy, cx - sx))
    kw = dict(detection_range_m=150.0, max_range_m=5.0, **QUIET)
    on = sensor("sonar_polaroid", side_lobes=True, **kw)
    lobe = 0.5 * (math.degrees(on.core.beam.half_extent) + 12.75)   # inside the first side lobe
    yaw = bearing + lobe
    m_lobe = on.measure(truth(sx, sy, yaw), w, rng())
    m_main = sensor("sonar_polaroid", side_lobes=False, **kw).measure(truth(sx, sy, yaw), w, rng())
    assert m_lobe.extra["echo"] == "lm_yellow"
    assert m_lobe.value == pytest.approx(math.hypot(cx - sx, cy - sy) - r, abs=0.02)
    assert m_main.extra["echo"] != "lm_yellow"


def test_same_seed_same_readings_and_bad_files_fail():
    w = calibration()

    def series(seed):
        s, g = sensor("sonar_polaroid"), rng(seed)
        return np.array([s.measure(truth(1.0, 0.0, 5.0 * k), w, g).value for k in range(5)])

    np.testing.assert_array_equal(series(7), series(7))
    assert not np.array_equal(series(7), series(8))
    with pytest.raises(ConfigError):
        sensor("sonar_polaroid", beam_width_deg=15.0)      # both beam width and radius
    with pytest.raises(ConfigError):
        sensor("sonar_polaroid", transducer_radius_m=0.001)  # no 3 dB edge at this wavelength
    with pytest.raises(ConfigError):
        sensor("sonar_ring24", frequency_hz=40e3)           # would do nothing with beam_width_deg
    with pytest.raises(ConfigError):
        sensor("sonar_ring24", rate_hz=40.0)                # slot shorter than the 29 ms window


# ------------------------------------------------------------------ arrays
def test_ring24_geometry_schedule_and_rate():
    s = sensor("sonar_ring24", z=0.0)
    yaws = [math.degrees(math.atan2(t[1, 0], t[0, 0])) % 360 for t in s.transducer_tfs]
    assert np.allclose(np.diff(yaws), 15.0)
    assert s.rate_hz / len(s.groups) == pytest.approx(20 / 6)
    w = calibration()
    fired = [s.measure(truth(0.0, 0.0, 0.0, t=k / s.rate_hz), w, rng()).extra["fired"] for k in range(6)]
    assert sorted(i for f in fired for i in f) == list(range(24))


def test_ring24_reads_the_room_walls():
    w = calibration()
    s = sensor("sonar_ring24", z=0.0, **QUIET)
    m = s.measure(truth(0.0, 0.0, 0.0, t=0.0), w, rng())        # group 0: 0, 90, 180, 270 deg
    assert m.extra["fired"] == [0, 6, 12, 18]
    # transducers sit 0.2 m out on the ring: walls at 5 - 0.2 and 4 - 0.2
    np.testing.assert_allclose(m.value[[0, 6, 12, 18]], [4.8, 3.8, 4.8, 3.8], atol=2e-5)
    assert np.isnan(m.value[1])


def test_crosstalk_via_the_glass_mirror():
    """Two transducers fired together in front of the glass panel (face y = 3): j nearly square on,
    i turned past the critical angle + half beam (its own echo is gone).  i hears j's ping via the
    mirror point: R = |S_j - mirror(S_i)| / 2 = sqrt(D^2 + (s/2)^2)."""
    w = calibration()
    sj, si, d = (-3.0, 1.5), (-2.0, 1.5), 1.5
    half = 12.75
    layout = [{"xyz": [sj[0], sj[1], 0.5], "yaw_deg": 90.0 - 13.4},
              {"xyz": [si[0], si[1], 0.5], "yaw_deg": 90.0 + 12.0 + half + 0.5}]
    kw = dict(transducers=layout, groups=[[0, 1]], max_range_m=2.3, **QUIET)
    on = sensor("sonar_pioneer16", z=0.0, crosstalk=True, **kw).measure(truth(0.0, 0.0, 0.0), w, rng())
    off = sensor("sonar_pioneer16", z=0.0, crosstalk=False, **kw).measure(truth(0.0, 0.0, 0.0), w, rng())
    assert not off.extra["beam_valid"][1]
    assert on.extra["beam_valid"][1] and on.extra["echo_kind"][1] == "crosstalk"
    assert on.value[1] == pytest.approx(math.hypot(d, 0.5 * (si[0] - sj[0])), abs=5e-3)
    assert on.extra["echo_kind"][0] == "direct"     # j's own echo comes first for j
