"""Beacon ranger and bearing head: line of sight, range, exact geometry, trilateration and
triangulation (book Sec 12.6.2-12.6.3) through the measurement models."""
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from sensor_helpers import sensor, truth
from wmr_sense.sensors.base import MeasurementModel, MountSpec
from wmr_sense.world import World

OFFICE, CAMPUS = World.load("office"), World.load("campus")
RANGER = {"type": "beacon_ranger", "noise": []}
BEARING = {"type": "beacon_bearing", "noise": []}
HALL = (14.0, 3.75)


def measure(spec, pose, w, mount=MountSpec(xyz=(0.1, 0.05, 0.3)), seed=0):
    s = sensor(spec, mount=mount)
    g = np.random.default_rng(seed)
    s.reset(g)
    return s, s.measure(truth(pose=pose), w, g)


def test_ranges_are_exact_3d_distances_to_visible_beacons_only():
    pose = (*HALL, 0.6)
    s, m = measure(RANGER, pose, OFFICE)
    beacons = np.array([b.position for b in OFFICE.spec.beacons])
    c, si = math.cos(0.6), math.sin(0.6)
    origin = np.array([HALL[0] + 0.1 * c - 0.05 * si, HALL[1] + 0.1 * si + 0.05 * c, 0.3])
    exact = np.linalg.norm(beacons - origin, axis=1)
    z = np.array(m.value)
    assert m.valid and m.extra["ids"] == list(range(21))
    assert z[:4] == pytest.approx(exact[:4], abs=1e-9)             # the hall's own beacons
    assert np.all(np.isnan(z[13:19]))                              # rooms D and E: behind walls
    _, near = measure({**RANGER, "max_range_m": 7.0}, pose, OFFICE)
    seen = np.isfinite(near.value)
    assert seen.tolist() == [bool(v) for v in np.isfinite(z) & (exact <= 7.0)]


def test_trilateration_by_linear_least_squares_recovers_the_position():
    """Book (12.6.2) with pairs (j, 1): horizontal ranges sqrt(R^2 - dz^2) of beacons 0..3 (the
    sensor at 2 m, above the 1.8 m cabinets)."""
    pose = (12.5, 2.2, -0.4)
    s, m = measure(RANGER, pose, OFFICE, mount=MountSpec(xyz=(0, 0, 2.0)))
    seen = np.isfinite(m.value)
    assert seen.sum() >= 3                       # (the hall pillar hides beacon 2 from here)
    b = np.array([bb.position for bb in OFFICE.spec.beacons])[seen]
    r = np.sqrt(np.array(m.value)[seen] ** 2 - (b[:, 2] - 2.0) ** 2)
    A = 2 * (b[1:, :2] - b[0, :2])
    rhs = r[0] ** 2 - r[1:] ** 2 + (b[1:, :2] ** 2).sum(1) - (b[0, :2] ** 2).sum()
    assert np.linalg.lstsq(A, rhs, rcond=None)[0] == pytest.approx(pose[:2], abs=1e-9)


def test_blocked_line_of_sight_and_invalid_when_nothing_is_seen():
    _, m = measure(BEARING, (-55.0, 35.0, 0.0), CAMPUS)       # bldg_a between robot and beacon 0
    assert math.isnan(m.value[0])
    _, none = measure({**BEARING, "max_range_m": 1.0}, (0.0, -5.0, 0.0), CAMPUS)
    assert not none.valid and all(math.isnan(v) for v in none.value)


def test_bearings_relative_to_the_robot_axis_and_ambiguous_mode():
    pose = (0.5, -5.0, 0.7)
    s, m = measure(BEARING, pose, CAMPUS, mount=MountSpec(xyz=(0, 0, 0.5)))
    b = np.array([bb.position for bb in CAMPUS.spec.beacons])
    expected = [math.remainder(math.atan2(y - pose[1], x - pose[0]) - pose[2], 2 * math.pi) for x, y, _ in b]
    assert m.value == pytest.approx(expected, abs=1e-12)
    _, amb = measure({**BEARING, "identities": "ambiguous"}, pose, CAMPUS, mount=MountSpec(xyz=(0, 0, 0.5)))
    assert amb.value == pytest.approx(sorted(np.mod(expected, 2 * math.pi)), abs=1e-12)
    assert amb.extra["ids"] is None


def test_triangulation_by_gauss_newton_on_the_bearing_model():
    """Book (12.6.3): from bearings to >= 3 beacons, iterate x <- x + pinv(H) r to the pose."""
    pose = np.array([3.0, -6.0, 2.5])
    s, m = measure(BEARING, tuple(pose), CAMPUS)
    model = s.measurement_model(CAMPUS)
    assert model.h(pose) == pytest.approx(s.measurement_model().h(pose))   # world's = last reading's beacons
    x = np.array([0.0, 0.0, 2.0])
    for _ in range(20):
        x = x + np.linalg.pinv(model.H(x)) @ model.residual(m.value, model.h(x))
    assert x[:2] == pytest.approx(pose[:2], abs=1e-9)
    assert math.remainder(x[2] - pose[2], 2 * math.pi) == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("spec, w, pose", [(RANGER, OFFICE, (*HALL, 0.6)), (BEARING, CAMPUS, (0.5, -5.0, 0.7))])
def test_analytic_jacobians_match_finite_differences(spec, w, pose):
    s, _ = measure(spec, pose, w)
    model = s.measurement_model()
    x = np.array(pose)
    assert model.H(x) == pytest.approx(MeasurementModel.H(model, x), abs=1e-6)


def test_range_noise_statistics():
    errs = []
    s = sensor({"type": "beacon_ranger", "noise": [{"type": "white", "sigma": 0.02}]}, mount=MountSpec(xyz=(0, 0, 0.3)))
    g = np.random.default_rng(3)
    s.reset(g)
    clean = np.array(measure(RANGER, (*HALL, 0.0), OFFICE, mount=MountSpec(xyz=(0, 0, 0.3)))[1].value[:4])
    for _ in range(600):
        errs.append(np.array(s.measure(truth(pose=(*HALL, 0.0)), OFFICE, g).value[:4]) - clean)
    e = np.array(errs).ravel()
    assert np.std(e) == pytest.approx(0.02, rel=0.07) and abs(e.mean()) < 4.5 * 0.02 / math.sqrt(e.size)
    assert s.measurement_model().R() == pytest.approx(0.02 ** 2 * np.eye(21))


def test_dropout_in_the_noise_chain_gives_nan_and_all_lost_is_invalid():
    _, m = measure({"type": "beacon_ranger", "noise": [{"type": "dropout", "probability": 1.0}]}, (*HALL, 0.0), OFFICE)
    assert not m.valid and all(math.isnan(v) for v in m.value)


@settings(max_examples=30, deadline=None)
@given(x=st.floats(-20, 20), y=st.floats(-20, 20), phi=st.floats(-3.1, 3.1),
       mx=st.floats(-0.3, 0.3), my=st.floats(-0.3, 0.3), yaw=st.floats(-180, 180))
def test_beacon_jacobians_match_finite_differences_anywhere(x, y, phi, mx, my, yaw):
    from wmr_sense.sensors.beacons import BeaconBearingModel, BeaconRangeModel
    beacons = np.array([[30.0, 25.0, 3.0], [-27.0, 31.0, 3.0], [25.0, -30.0, 2.0]])
    for cls in (BeaconRangeModel, BeaconBearingModel):
        model = cls(beacons, np.array([mx, my]), 0.4, math.radians(yaw), 1e-4)
        xs = np.array([x, y, phi])
        assert model.H(xs) == pytest.approx(MeasurementModel.H(model, xs), abs=1e-5)


def test_stateful_noise_is_independent_per_beacon():
    """A per-run bias: constant over a run for each beacon, drawn independently for each beacon."""
    spec = {"type": "beacon_ranger", "noise": [{"type": "bias", "sigma": 0.05}]}
    clean = np.array(measure(RANGER, (*HALL, 0.0), OFFICE)[1].value[:4])
    s, first = measure(spec, (*HALL, 0.0), OFFICE)
    second = s.measure(truth(pose=(*HALL, 0.0)), OFFICE, np.random.default_rng(9))
    b1, b2 = np.array(first.value[:4]) - clean, np.array(second.value[:4]) - clean
    assert b1 == pytest.approx(b2, abs=1e-12)              # constant within the run
    assert len(set(np.round(b1, 12))) == 4                 # a different bias for each beacon
    s.reset(np.random.default_rng(1))
    third = s.measure(truth(pose=(*HALL, 0.0)), OFFICE, np.random.default_rng(2))
    assert not np.allclose(np.array(third.value[:4]) - clean, b1)   # redrawn for a new run
