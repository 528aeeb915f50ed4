"""Compass: declination, iron errors (closed-form maxima), disturbance zones, 8-direction bins."""
import math
from types import SimpleNamespace

import numpy as np
import pytest

from sensor_helpers import sensor, truth
from wmr_sense.sensors.base import MountSpec
from wmr_sense.world.schema import MagneticDisturbance, MagneticField

C = {"type": "compass"}


def world(declination=0.0, zones=()):
    spec = SimpleNamespace(magnetic_field=MagneticField(declination_deg=declination, inclination_deg=60, strength_uT=50),
                           magnetic_disturbances=[MagneticDisturbance(**z) for z in zones])
    return SimpleNamespace(spec=spec)


def read(spec, yaw, w=None, xy=(0.0, 0.0), seed=0, mount=None):
    c = sensor({**C, **spec}, mount=mount)
    return c.measure(truth(pose=(xy[0], xy[1], yaw)), w or world(), np.random.default_rng(seed)).value


def err(a, b):
    return math.remainder(a - b, 2 * math.pi)


YAWS = np.linspace(-math.pi, math.pi, 721)[:-1]


def test_ideal_compass_reads_the_yaw_and_applies_the_mount_yaw():
    for yaw in (-3.0, -0.5, 0.0, 1.0, 3.1):
        assert err(read({}, yaw, world(7.0)), yaw) == pytest.approx(0.0, abs=1e-12)
    assert err(read({}, 0.2, mount=MountSpec(rpy_deg=(0, 0, 90))), 0.2 + math.pi / 2) == pytest.approx(0, abs=1e-12)


def test_uncorrected_declination_biases_the_heading():
    assert err(read({"declination_correction_deg": 0.0}, 0.4, world(5.0)), 0.4 + math.radians(5.0)) == \
        pytest.approx(0.0, abs=1e-12)
    assert err(read({"declination_correction_deg": 3.0}, 0.4, world(5.0)), 0.4 + math.radians(2.0)) == \
        pytest.approx(0.0, abs=1e-12)


def test_eight_direction_compass():
    out = np.array([read({"resolution_deg": 45}, y) for y in YAWS])
    assert len(np.unique(np.round(out, 9))) == 8
    assert max(abs(err(o, y)) for o, y in zip(out, YAWS)) <= math.radians(22.5) + 1e-9


def test_hard_iron_error_peaks_at_asin_b_over_B():
    """An offset b on a horizontal field B_h gives a once-per-turn error of max asin(|b|/B_h)."""
    b = (3.0, 4.0)
    bh = 50 * math.cos(math.radians(60))
    worst = max(abs(err(read({"hard_iron_uT": b}, y), y)) for y in YAWS)
    assert worst == pytest.approx(math.asin(5.0 / bh), abs=2e-4)


def test_soft_iron_error_peaks_at_closed_form():
    """Scaling one axis by k: max |atan(k tan t) - t| = atan((k - 1)/(2 sqrt k))."""
    k = 1.2
    worst = max(abs(err(read({"soft_iron": [[k, 0], [0, 1]]}, y), y)) for y in YAWS)
    assert worst == pytest.approx(math.atan((k - 1) / (2 * math.sqrt(k))), abs=2e-4)


def test_disturbance_zone_deflection_falls_off_with_distance():
    w = world(zones=[{"center": (10.0, 0.0), "radius_m": 4.0, "deflection_deg": 20.0}])
    d = math.radians(20.0)
    assert err(read({}, 0.3, w, xy=(10, 0)), 0.3 - d) == pytest.approx(0, abs=1e-12)
    assert err(read({}, 0.3, w, xy=(12, 0)), 0.3 - d * (1 - 0.25) ** 2) == pytest.approx(0, abs=1e-12)
    assert err(read({}, 0.3, w, xy=(14.5, 0)), 0.3) == pytest.approx(0, abs=1e-12)


def test_white_noise_std():
    e = [err(read({"noise_sigma_deg": 2.0}, 0.7, seed=s), 0.7) for s in range(1200)]
    assert np.std(e) == pytest.approx(math.radians(2.0), rel=0.09)
    assert abs(np.mean(e)) < 4.5 * math.radians(2.0) / math.sqrt(1200)


def test_measurement_model_matches_the_reading_and_its_jacobian():
    c = sensor({**C, "noise_sigma_deg": 1.0, "resolution_deg": 1.0}, mount=MountSpec(rpy_deg=(0, 0, 30)))
    m = c.measurement_model()
    x = np.array([1.0, 2.0, 2.9])
    assert err(m.h(x)[0], read({}, 2.9, mount=MountSpec(rpy_deg=(0, 0, 30)))) == pytest.approx(0, abs=1e-12)
    from wmr_sense.sensors.base import MeasurementModel
    assert m.H(x) == pytest.approx(MeasurementModel.H(m, x), abs=1e-6)
    assert m.R()[0, 0] == pytest.approx(math.radians(1) ** 2 * (1 + 1 / 12))
