"""Dead reckoning (book Sec 12.5) against independent truths: the wheel encoders' own slip, each
wheel's distance erring by N(0, s^2 |ds_i|), carried through the differential drive's odometry
(12.18a,b) and the midpoint pose update into the covariance (Jacobians by central differences of
the update written out here); the refusal of wheel slip on a drive without a half track, at the
boundary s = 0; and a reset that starts the next run where a freshly built estimator starts."""
from __future__ import annotations

import math

import numpy as np
import pytest

from test_estimator_misc_truths import _encoders, _odometry
from wmr_sense.belief import Belief
from wmr_sense.errors import ConfigError
from wmr_sense.sensors.base import Measurement

SLIP = 0.05
ONLY_WHEELS = {"slip_sigma_m_per_sqrt_m": 0.0, "lateral_sigma_m_per_sqrt_m": 0.0, "turn_sigma_rad_per_sqrt_rad": 0.0,
               "drift_sigma_rad_per_sqrt_m": 0.0, "wheel_slip_sigma_m_per_sqrt_m": SLIP}


def _robot(name="pioneer"):
    from sensor_helpers import robot
    return robot(name)


def _after(pose, ds_right, ds_left, a):
    """(12.18a,b) and the midpoint heading, written out: the pose after the wheels rolled."""
    dl, dphi = 0.5 * (ds_right + ds_left), (ds_right - ds_left) / (2.0 * a)
    mid = pose[2] + 0.5 * dphi
    return np.array([pose[0] + dl * math.cos(mid), pose[1] + dl * math.sin(mid), pose[2] + dphi])


def _central(f, v, eps=1e-6):
    v = np.asarray(v, dtype=float)
    return np.column_stack([(f(v + e) - f(v - e)) / (2.0 * eps) for e in np.eye(v.size) * eps])


def _reading(t, ticks, sensor="enc"):
    return Measurement(sensor, t, np.asarray(ticks, dtype=np.int64), True, "ticks")


def test_wheel_slip_is_each_wheels_distance_variance_through_the_pose_update():
    """Only the wheel slip on: after each step P = F P F^T + J diag(s^2 |ds_R|, s^2 |ds_L|) J^T, F and
    J the derivatives of the pose update in the pose and in the two wheel distances (central
    differences); a forward turn and a spin with the wheels turning opposite ways (|ds| in the law)."""
    rob = _robot()
    a = rob.half_track
    P0 = np.diag([0.01, 0.02, 0.003])
    est = _odometry(rob, {"enc": _encoders(lines=2000)}, {"noise": ONLY_WHEELS}, Belief(0.0, np.array([1.0, 2.0, 0.3]), P0))
    cpr = est.counts_per_rev
    ticks = np.array([0, 0])
    est.update(_reading(0.0, ticks))
    pose, P = np.array([1.0, 2.0, 0.3]), P0.copy()
    for k, step in enumerate(([3000, 1000], [2000, -500], [-700, 2500]), 1):     # (right, left) ticks
        ticks = ticks + step
        rep = est.update(_reading(0.1 * k, ticks))
        ds_r, ds_l = rob.wheel_radius * 2.0 * math.pi * np.array(step) / cpr
        F = _central(lambda p: _after(p, ds_r, ds_l, a), pose)
        J = _central(lambda d: _after(pose, d[0], d[1], a), [ds_r, ds_l])
        P = F @ P @ F.T + J @ np.diag([SLIP ** 2 * abs(ds_r), SLIP ** 2 * abs(ds_l)]) @ J.T
        pose = _after(pose, ds_r, ds_l, a)
        b = est.belief(0.1 * k)
        assert rep.accepted
        np.testing.assert_allclose(b.state, pose, atol=1e-12)
        np.testing.assert_allclose(b.cov, P, rtol=1e-7, atol=1e-10)
    assert abs(P[0, 2]) > 1e-6          # the outer wheel's longer path correlates distance and heading


def test_wheel_slip_needs_a_half_track_and_says_where():
    """An omnidirectional drive has no half track: any wheel slip above 0 is refused at the field
    that sets it; at exactly 0 the same drive is taken."""
    omni = _robot("omni3")
    assert omni.half_track is None
    with pytest.raises(ConfigError) as e:
        _odometry(omni, {"enc": _encoders(lines=2000)}, {"noise": {"wheel_slip_sigma_m_per_sqrt_m": SLIP}}, file="run.yaml")
    assert (e.value.file, e.value.field) == ("run.yaml", "estimator.noise.wheel_slip_sigma_m_per_sqrt_m")
    assert e.value.message == "wheel slip needs a differential drive's half track (this drive has none)"
    ok = _odometry(omni, {"enc": _encoders(lines=2000)}, {"noise": {"wheel_slip_sigma_m_per_sqrt_m": 0.0}})
    assert ok.belief(0.0).state.tolist() == [0.0, 0.0, 0.0]


def test_a_reset_starts_where_a_fresh_estimator_starts():
    """After a run (moved, covariance grown, twist estimated, a last reading kept), reset puts the
    initial belief back, and the next run's readings give what a freshly built estimator gives:
    its first reading is only a reference (no step from the last run's ticks)."""
    rob = _robot()
    P0 = np.diag([0.01, 0.02, 0.003])
    initial = Belief(0.0, np.array([1.0, 2.0, 0.3]), P0, np.array([0.2, 0.0, 0.05]))
    spec = {"noise": {**ONLY_WHEELS, "slip_sigma_m_per_sqrt_m": 0.02}}
    used = _odometry(rob, {"enc": _encoders(lines=2000)}, spec, initial)
    for k in range(4):
        used.update(_reading(0.1 * k, [900 * k, 400 * k]))
        used.predict(None, 0.1, 0.1 * k)
    assert not np.allclose(used.belief(0.3).state, initial.state)
    used.reset(np.random.default_rng(0))
    start = used.belief(0.0)
    np.testing.assert_array_equal(start.state, [1.0, 2.0, 0.3])
    np.testing.assert_array_equal(start.cov, P0)
    np.testing.assert_array_equal(start.twist, [0.2, 0.0, 0.05])
    fresh = _odometry(rob, {"enc": _encoders(lines=2000)}, spec, initial)
    run = [(0.0, [5000, 5000]), (0.1, [5600, 5300]), (0.2, [6400, 5500])]    # far from the last run's ticks
    for t, ticks in run:
        got, want = used.update(_reading(t, ticks)), fresh.update(_reading(t, ticks))
        assert got == want
        b, w = used.belief(t), fresh.belief(t)
        np.testing.assert_array_equal(b.state, w.state)
        np.testing.assert_array_equal(b.cov, w.cov)
        np.testing.assert_array_equal(b.twist, w.twist)
    assert used.belief(0.0).state.tolist() != [1.0, 2.0, 0.3]
    np.testing.assert_array_equal(initial.state, [1.0, 2.0, 0.3])      # the run moved a copy


def test_dead_reckoning_reads_the_encoders_it_integrates():
    """A study skips the sensors its estimator does not read: dead reckoning must say it reads its
    encoders, whose readings are the only thing that moves its estimate."""
    rob = _robot()
    est = _odometry(rob, {"enc": _encoders(lines=2000)}, None, Belief(0.0, np.zeros(3)))
    assert est.reads("enc") is True
    est.update(_reading(0.0, [0, 0]))
    est.update(_reading(0.1, [400, 400]))
    assert est.belief(0.1).state[0] > 0.0
