"""Beacon rangers and bearing heads at the edges of their rules, against hand geometry: the
line-of-sight tolerance (a hit up to 1 cm before the beacon is its own mount), the range gate at
exactly max_range_m, a sensor sitting on a surface, blockers just before the farthest beacon,
the mount yaw in the bearings, NaN padding of ambiguous bearings, noise steps of 1 / rate_hz."""
from __future__ import annotations

import math

import numpy as np
import pytest

from sensor_helpers import sensor, truth
from wmr_sense.config import parse
from wmr_sense.sensors.base import FailureWindow, MountSpec
from wmr_sense.sensors.beacons import BeaconBearing, BeaconBearingSpec, BeaconRanger, BeaconRangerSpec
from wmr_sense.world import World
from wmr_sense.world.schema import WorldSpec

RANGER = {"type": "beacon_ranger", "noise": []}
ORIGIN = np.array([0.0, 0.0, 1.0])                   # the sensor: robot at the origin, mount height 1 m


def along(direction, distance):
    u = np.asarray(direction, float) / np.linalg.norm(direction)
    return ORIGIN + distance * u


def box(name, lo, hi):
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    return {"name": name, "box": {"size": (hi - lo).tolist()}, "pose": {"xyz": ((lo + hi) / 2).tolist()},
            "material": "m"}


# a wall (face x = 5), a screen (face x = 3) and a back wall (face x = -1)
SCREEN_U1, SCREEN_U2 = np.array([3.0, 1.5, 0.0]), np.array([3.0, 1.2, 0.0])
S1 = 3.0 / (SCREEN_U1[0] / np.linalg.norm(SCREEN_U1))      # distance to the screen's face along u1
S2 = 3.0 / (SCREEN_U2[0] / np.linalg.norm(SCREEN_U2))
BEACONS = [((4.995, 0.0, 1.0), "5 mm in front of the wall"),
           (tuple(along(SCREEN_U1, S1 + 0.009)), "9 mm behind the screen's face"),
           (tuple(along(SCREEN_U2, S2 + 0.011)), "11 mm behind the screen's face"),
           ((5.05, -2.0, 1.0), "5 cm inside the wall, the farthest")]
WORLD = World(parse(WorldSpec, {
    "name": "beacon_edges", "materials": {"m": {}},
    "meshes": [box("wall", (5.0, -5, 0), (5.2, 5, 3)), box("screen", (3.0, 1.0, 0), (3.1, 2.0, 3)),
               box("back", (-1.2, -5, 0), (-1.0, 5, 3))],
    "beacons": [{"id": i, "position": list(p), "kind": "ultrasonic_range"} for i, (p, _) in enumerate(BEACONS)]},
    "<test>"))


def ranger(data=RANGER, mount=MountSpec(xyz=(0.0, 0.0, 1.0)), **kw):
    s = sensor({**data, **kw}, mount=mount)
    return s


def test_line_of_sight_tolerance_is_one_centimetre_before_the_beacon():
    s = ranger()
    m = s.measure(truth(), WORLD, np.random.default_rng(0))
    exact = np.linalg.norm(np.array([p for p, _ in BEACONS]) - ORIGIN, axis=1)
    seen = np.isfinite(m.value)
    assert seen.tolist() == [True, True, False, False]
    np.testing.assert_allclose(np.array(m.value)[seen], exact[seen], atol=1e-12)
    assert m.extra["ids"] == [0, 1, 2, 3]


def test_a_beacon_at_exactly_the_maximum_range_is_seen():
    s = ranger()
    origin = s.sensor_tf(truth())[:3, 3]
    d = np.array([p for p, _ in BEACONS]) - origin
    limit = float(np.linalg.norm(d, axis=1)[0])
    m = ranger(max_range_m=limit).measure(truth(), WORLD, np.random.default_rng(0))
    assert np.isfinite(m.value).tolist() == [True, True, False, False]
    m = ranger(max_range_m=float(np.nextafter(limit, 0))).measure(truth(), WORLD, np.random.default_rng(0))
    assert np.isfinite(m.value).tolist() == [False, True, False, False]


def test_a_sensor_on_a_surface_sees_past_it():
    """The sensor exactly on the back wall's face (x = -1) looks into the room."""
    s = ranger(mount=MountSpec(xyz=(0.25, 0.0, 1.0)))
    m = s.measure(truth(pose=(-1.25, 0.0, 0.0)), WORLD, np.random.default_rng(0))
    assert np.isfinite(m.value)[0] and m.value[0] == pytest.approx(5.995, abs=1e-9)


def test_keyword_construction_fresh_sensor_and_failure_window():
    spec = parse(BeaconRangerSpec, RANGER, "<test>")
    kw = BeaconRanger("b", spec, mount=MountSpec(xyz=(0.0, 0.0, 1.0)), failures=[FailureWindow(start_s=1.0, end_s=2.0)])
    assert kw.measurement_model() is None                   # no reading yet, no world: no beacons
    m = kw.measure(truth(), WORLD, np.random.default_rng(0))   # no reset before the first reading
    assert m.sensor == "b" and np.isfinite(m.value).tolist() == [True, True, False, False]
    assert not kw.measure(truth(t=1.5), WORLD, np.random.default_rng(0)).valid
    model = kw.measurement_model()
    np.testing.assert_allclose(model.beacons, [p for p, _ in BEACONS])
    assert model.angular == (False,) * 4 and model.height == 1.0


def test_density_noise_is_drawn_over_one_reading_period():
    """white_density sigma_d per sqrt(s) at 5 Hz: each reading's error has sigma_d sqrt(5)."""
    s = ranger({"type": "beacon_ranger", "noise": [{"type": "white_density", "sigma_per_sqrt_s": 0.01}]})
    g = np.random.default_rng(7)
    s.reset(g)
    exact = np.linalg.norm(np.array(BEACONS[0][0]) - ORIGIN)
    err = np.array([s.measure(truth(), WORLD, g).value[0] for _ in range(1500)]) - exact
    assert err.std() == pytest.approx(0.01 * math.sqrt(5.0), rel=0.06)


CAL = World.load("calibration")
OPTICAL = np.array([[4.98, -1.0, 1.5], [-4.98, 2.0, 1.5], [0.0, 3.98, 1.5]])


def test_bearings_are_taken_from_the_mounted_head_axis():
    mount = MountSpec(xyz=(0.1, 0.05, 0.5), rpy_deg=(0.0, 0.0, 30.0))
    s = sensor({"type": "beacon_bearing", "noise": []}, mount=mount)
    pose = (0.5, -1.0, 0.7)
    m = s.measure(truth(pose=pose), CAL, np.random.default_rng(0))
    c, si = math.cos(0.7), math.sin(0.7)
    sx, sy = 0.5 + 0.1 * c - 0.05 * si, -1.0 + 0.1 * si + 0.05 * c
    want = [math.remainder(math.atan2(y - sy, x - sx) - 0.7 - math.radians(30.0), 2 * math.pi) for x, y, _ in OPTICAL]
    assert m.value == pytest.approx(want, abs=1e-12)
    model = s.measurement_model(CAL)
    assert model.h(np.array(pose)) == pytest.approx(want, abs=1e-12)
    assert model.angular == (True,) * 3 and model.mount_yaw == pytest.approx(math.radians(30.0))
    np.testing.assert_allclose(model.lever, [0.1, 0.05])


def test_ambiguous_bearings_pad_with_nan():
    s = sensor({"type": "beacon_bearing", "noise": [], "identities": "ambiguous", "max_range_m": 6.0},
               mount=MountSpec(xyz=(0.0, 0.0, 0.5)))
    pose = (2.0, -1.0, 0.0)                                   # beacon 11 is 7.7 m away
    m = s.measure(truth(pose=pose), CAL, np.random.default_rng(0))
    want = sorted(math.atan2(y + 1.0, x - 2.0) % (2 * math.pi) for x, y, _ in OPTICAL[[0, 2]])
    assert m.value[:2] == pytest.approx(want, abs=1e-12)
    assert isinstance(m.value[2], float) and math.isnan(m.value[2])
    assert m.extra["ids"] is None
    spec = parse(BeaconBearingSpec, {"type": "beacon_bearing", "noise": []}, "<test>")
    assert BeaconBearing("h", spec, mount=MountSpec(xyz=(0.0, 0.0, 0.5))).measure(
        truth(pose=pose), CAL, np.random.default_rng(0)).value == pytest.approx(
        [math.remainder(math.atan2(y + 1.0, x - 2.0), 2 * math.pi) for x, y, _ in OPTICAL], abs=1e-12)
