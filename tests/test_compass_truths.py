"""The compass's measurement model on a world against the sensor's own noise-free readings, with
every term present: a mount yaw, a wrong declination correction, hard and soft iron."""
from __future__ import annotations

import math

import numpy as np
import pytest

from sensor_helpers import sensor, truth
from wmr_sense.sensors.base import Measurement, MountSpec
from wmr_sense.world import World


def test_world_model_is_the_noise_free_chain_with_every_term():
    office = World.load("office")
    spec = {"type": "compass", "hard_iron_uT": [2.0, -1.5], "soft_iron": [[1.05, 0.02], [0.01, 0.97]],
            "declination_correction_deg": 1.0}
    c = sensor(spec, mount=MountSpec(xyz=(0.1, 0, 0.25), rpy_deg=(0, 0, 30)))
    model = c.observe(Measurement("c", 0.0, 0.0, True, "rad"), office).model
    assert model.dim == 1 and model.angular == (True,)
    slopes = []
    for phi in np.linspace(-3.1, 3.1, 13):
        x = np.array([3.0, 3.0, phi])
        z = c.measure(truth(pose=(3.0, 3.0, phi)), office, np.random.default_rng(0)).value
        assert model.h(x)[0] == pytest.approx(z, abs=1e-12)
        h = 1e-5
        zp = c.measure(truth(pose=(3.0, 3.0, phi + h)), office, np.random.default_rng(0)).value
        zm = c.measure(truth(pose=(3.0, 3.0, phi - h)), office, np.random.default_rng(0)).value
        d = math.remainder(zp - zm, 2 * math.pi) / (2 * h)
        np.testing.assert_allclose(model.H(x), [[0.0, 0.0, d]], atol=1e-6)
        slopes.append(d)
    assert max(abs(d - 1.0) for d in slopes) > 0.01          # the iron makes the slope vary with heading
    bare = c.measurement_model()
    np.testing.assert_allclose(bare.h([1.0, 2.0, 3.0]), [math.remainder(3.0 + math.radians(30), 2 * math.pi)])
    np.testing.assert_array_equal(bare.H([1.0, 2.0, 3.0, 0.5]), [[0.0, 0.0, 1.0, 0.0]])


def test_noise_variance_is_sigma_squared_plus_the_quantization_step_squared_over_12():
    c = sensor({"type": "compass", "noise_sigma_deg": 2.0, "resolution_deg": 45.0})
    office = World.load("office")
    for model in (c.measurement_model(), c.observe(Measurement("c", 0.0, 0.0, True, "rad"), office).model):
        assert model.R()[0, 0] == pytest.approx(math.radians(2.0) ** 2 + math.radians(45.0) ** 2 / 12)


class Zone:
    def __init__(self, center, radius_m, deflection_deg):
        self.center, self.radius_m, self.deflection_deg = center, radius_m, deflection_deg


class ZoneWorld:
    class spec:
        magnetic_disturbances = [Zone((0.0, 0.0), 4.0, 20.0), Zone((3.0, 0.0), 2.0, -10.0)]


def test_disturbance_zones_fall_off_as_one_minus_q_squared_squared_and_add_up():
    from wmr_sense.sensors.compass import disturbance_deflection
    d1, d2 = math.radians(20.0), math.radians(-10.0)
    assert disturbance_deflection(ZoneWorld, (0.0, 0.0)) == pytest.approx(d1)
    assert disturbance_deflection(ZoneWorld, (0.0, 2.0)) == pytest.approx(d1 * 0.75 ** 2)   # q = 1/2 along y
    assert disturbance_deflection(ZoneWorld, (0.0, -4.0)) == 0.0
    q1, q2 = 3.0 / 4.0, 0.0
    assert disturbance_deflection(ZoneWorld, (3.0, 0.0)) == pytest.approx(d1 * (1 - q1 ** 2) ** 2 + d2)
    assert disturbance_deflection(ZoneWorld, (10.0, 10.0)) == 0.0


def test_the_field_angle_with_hard_and_soft_iron_by_hand():
    c = sensor({"type": "compass", "hard_iron_uT": [3.0, -2.0], "soft_iron": [[1.1, 0.05], [0.0, 0.9]]})
    north, yaw, b = 1.4, 0.3, 20.0
    m = np.array([[1.1, 0.05], [0.0, 0.9]]) @ (b * np.array([math.cos(north - yaw), math.sin(north - yaw)]))
    assert c.magnetic_angle(yaw, north, b) == pytest.approx(math.atan2(m[1] - 2.0, m[0] + 3.0), abs=1e-14)


def test_keyword_construction_keeps_the_mount():
    from wmr_sense.sensors.compass import Compass
    s = Compass(name="c", spec=sensor({"type": "compass"}).spec, mount=MountSpec(rpy_deg=(0, 0, 45)))
    assert s.mount_yaw == pytest.approx(math.radians(45))


class OffAxisWorld:
    class spec:
        magnetic_disturbances = [Zone((1.0, 2.0), 2.0, 12.0)]


def test_a_zone_off_the_x_axis_is_measured_from_its_centre():
    from wmr_sense.sensors.compass import disturbance_deflection
    d = math.radians(12.0)
    assert disturbance_deflection(OffAxisWorld, (1.0, 2.0)) == pytest.approx(d)
    assert disturbance_deflection(OffAxisWorld, (1.6, 2.8)) == pytest.approx(d * 0.75 ** 2)   # 1 m away: q = 1/2
    assert disturbance_deflection(OffAxisWorld, (1.0, -2.0)) == 0.0                         # the mirror image: 4 m away
    assert disturbance_deflection(OffAxisWorld, (1.0, 0.0)) == 0.0                          # on the rim (q = 1)


def test_a_compass_reading_is_valid_outside_failure_windows():
    office = World.load("office")
    c = sensor({"type": "compass", "noise_sigma_deg": 1.0})
    m = c.measure(truth(pose=(3.0, 3.0, 0.4)), office, np.random.default_rng(1))
    assert m.valid is True and math.isfinite(m.value)
