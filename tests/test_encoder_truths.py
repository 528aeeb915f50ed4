"""Wheel encoders against closed forms and their documented rules.

The counts are floor(turns * CPR + disk phase) of the actual wheel rotation, the truth's rotation
(for the nominal radius) divided by each wheel's diameter factor; the slip's angle is its
distance error over the *actual* radius; bursts only on floors with friction strictly below the
threshold; the index track is floored like the counts; the steering angle only for steered
drives that carry it.  The draws are replayed with a twin generator in the documented order.
"""
from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from sensor_helpers import robot, sensor, truth
from wmr_sense.errors import ConfigError
from wmr_sense.sensors.base import MountSpec
from wmr_sense.sensors.encoders import WheelEncoders

ENC = {"type": "wheel_encoders", "lines_per_rev": 500}


def reading(enc, angles, t=0.0, rob=None, g=None, world=None, **kw):
    rob = rob or robot()
    return enc.measure(truth(t=t, wheel_angles=angles, rob=rob, **kw), world, g or np.random.default_rng(0))


def test_per_wheel_diameter_errors_divide_the_rotation_from_the_first_reading_on():
    """With actual/nominal diameters f the wheel turns theta / f: from a start at 40 rad and 90 rad
    of nominal rotation, and after 10 more rad."""
    f = [1.02, 0.97]
    cpr = 400000
    enc = sensor({**ENC, "lines_per_rev": cpr // 4, "diameter_errors": f})
    g = np.random.default_rng(5)
    enc.reset(g)
    m0 = reading(enc, [40.0, 90.0], g=g)
    for i, (th, fi) in enumerate(zip([40.0, 90.0], f)):
        assert abs(m0.value[i] - th / fi / (2 * math.pi) * cpr) <= 1.0         # floor of x + phase in [0, 1)
    m1 = reading(enc, [50.0, 100.0], t=0.02, g=g)
    for i, fi in enumerate(f):
        assert abs((m1.value[i] - m0.value[i]) - 10.0 / fi / (2 * math.pi) * cpr) <= 1.0


def test_diameter_errors_need_one_factor_per_wheel():
    enc = sensor({**ENC, "diameter_errors": [1.0, 1.01, 0.99]}, name="enc")
    enc.reset(np.random.default_rng(0))
    with pytest.raises(ConfigError) as err:
        reading(enc, [0.0, 0.0])
    assert (err.value.file, err.value.field) == ("enc", "diameter_errors")
    assert "right" in err.value.message and "got 3" in err.value.message


def test_the_diameter_ratio_needs_exactly_one_right_and_one_left_wheel():
    enc = sensor({**ENC, "diameter_ratio": 1.02}, name="enc")
    stub = SimpleNamespace(name="trike", wheel_names=("left", "right_front", "right_rear"))
    with pytest.raises(ConfigError) as err:
        enc.wheel_factors(stub)
    assert (err.value.file, err.value.field) == ("enc", "diameter_ratio")
    assert "trike" in err.value.message and "right_front" in err.value.message
    # without a ratio (1: equal diameters) any drive is fine, three wheels without left or right too
    plain = sensor(ENC)
    assert plain.wheel_factors(stub).tolist() == [1.0, 1.0, 1.0]
    assert plain.wheel_factors(robot("omni3")).tolist() == [1.0, 1.0, 1.0]
    two = sensor({**ENC, "diameter_ratio": 2.0}).wheel_factors(robot())       # pioneer: (right, left)
    assert two.tolist() == pytest.approx([4.0 / 3.0, 2.0 / 3.0])             # 2 e/(1+e), 2/(1+e)


def test_slip_is_the_distance_error_over_the_actual_radius_draw_for_draw():
    """One step of 0.5 m per wheel with diameter errors: the rotation gains
    sigma sqrt(|ds|) z / (r f) (and no burst on a grippy floor), z from the twin generator."""
    f = np.array([1.03, 0.96])
    sigma, cpr = 0.01, 4_000_000_000
    enc = sensor({**ENC, "lines_per_rev": cpr // 4, "diameter_errors": f.tolist(), "slip_sigma_m_per_sqrt_m": sigma})
    r = robot().wheel_radius
    g, h = np.random.default_rng(11), np.random.default_rng(11)
    enc.reset(g)
    reading(enc, [0.0, 0.0], g=g)
    m1 = reading(enc, [0.5 / r, 0.5 / r], t=0.02, g=g)
    disk = h.random((2, 2))[0]
    angle = np.zeros(2)
    for ds in (np.zeros(2), np.full(2, 0.5)):
        angle = angle + ds / (r * f) + sigma * np.sqrt(ds) * h.standard_normal(2) / (r * f)
        h.random(2), h.standard_normal(2)                   # the burst's draws, made also where it cannot jump
    want = np.floor(angle / (2 * math.pi) * cpr + disk)
    assert np.abs(np.asarray(m1.value) - want).max() <= 1.0
    assert g.bit_generator.state == h.bit_generator.state


def test_bursts_only_on_floors_strictly_below_the_threshold():
    spec = {**ENC, "lines_per_rev": 10000, "burst_friction_below": 0.3, "burst_rate_per_m": 50.0,
            "burst_sigma_rad": 1.0}
    r = robot().wheel_radius
    out = {}
    for name, friction in (("at", 0.3), ("below", 0.29)):
        world = SimpleNamespace(materials=[SimpleNamespace(friction=friction)])
        enc = sensor(spec)
        g = np.random.default_rng(4)
        enc.reset(g)
        m0 = reading(enc, [0.0, 0.0], world=world, floor_material=0, g=g)
        m = reading(enc, [1.0 / r] * 2, world=world, floor_material=0, g=g)       # 1 m: rate x 1 m > 1, a sure jump
        out[name] = (m.value[0] - m0.value[0]) * 2 * math.pi / 40000 - 1.0 / r
    assert abs(out["at"]) < 2 * 2 * math.pi / 40000          # "below": a floor at the threshold has none
    assert out["below"] > 1e-3


def test_a_world_without_a_floor_material_and_a_floor_without_a_world_have_no_bursts():
    spec = {**ENC, "lines_per_rev": 10000, "burst_friction_below": 0.3, "burst_rate_per_m": 50.0,
            "burst_sigma_rad": 1.0}
    r = robot().wheel_radius
    world = SimpleNamespace(materials=[SimpleNamespace(friction=0.1)])
    for kw in ({"world": world, "floor_material": None}, {"world": None, "floor_material": 0}):
        enc = sensor(spec)
        g = np.random.default_rng(4)
        enc.reset(g)
        m0 = reading(enc, [0.0, 0.0], g=g, **kw)
        m = reading(enc, [1.0 / r] * 2, g=g, **kw)
        assert abs((m.value[0] - m0.value[0]) * 2 * math.pi / 40000 - 1.0 / r) < 2 * 2 * math.pi / 40000, kw


def test_the_index_count_is_floored_like_the_ticks_and_is_integer():
    """floor(turns + index phase), phase in [0, 1): 0 at rest, 0 or 1 after a tenth of a turn."""
    for seed in range(16):
        enc = sensor(ENC)
        g = np.random.default_rng(seed)
        enc.reset(g)
        m0 = reading(enc, [0.0, 0.0], g=g)
        assert m0.extra["index"] == [0, 0] and all(type(i) is int for i in m0.extra["index"]), seed
        m1 = reading(enc, [0.2 * math.pi, -0.2 * math.pi], t=0.02, g=g)
        assert m1.extra["index"][0] in (0, 1) and m1.extra["index"][1] in (-1, 0), seed


def test_the_steering_angle_only_for_a_steered_drive_that_carries_it():
    enc = sensor(ENC)
    enc.reset(np.random.default_rng(0))
    dyn = reading(enc, [0.0, 0.0], state=[0.0, 0.0, 0.0, 0.3, 0.1])       # a differential drive with speeds
    assert "steer_angle_rad" not in dyn.extra
    car = sensor(ENC)
    car.reset(np.random.default_rng(0))
    pose_only = reading(car, [0.0, 0.0], rob=robot("car"), state=[0.0, 0.0, 0.0])
    assert "steer_angle_rad" not in pose_only.extra


def test_a_fresh_encoder_reads_without_a_reset_and_keyword_construction_keeps_the_mount():
    enc = sensor(ENC)
    m = reading(enc, [0.0, 0.0])
    assert m.valid and m.value == [0, 0]                       # floor(0 + phase), phase in [0, 1)
    kw = WheelEncoders(name="e", spec=enc.spec, mount=MountSpec(xyz=(0.1, 0.0, 0.0)))
    assert kw.name == "e" and kw.mount_tf[0, 3] == pytest.approx(0.1)
