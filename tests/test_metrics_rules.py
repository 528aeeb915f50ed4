"""The consistency metrics' documented rules at their edges: inclusive bands ("inside" the 95 %
interval includes its ends, the 2-sigma ellipse includes distance 2), the defaults (divergence
above the 99.99 % point of chi-square(3) = 21.1 for 5 s), which updates count for NIS, states and
covariances larger than the pose; and make_estimator handing every argument to the estimator."""
import math

import numpy as np
import pytest

from wmr_sense.belief import Belief
from wmr_sense.errors import ConfigError
from wmr_sense.estimators.base import UpdateReport, make_estimator
from wmr_sense.estimators.metrics import (chi2_band, consistency_metrics, inside_2sigma_share, nees, nis_by_sensor,
                                          pose_errors)


def _run(nees_values, dt=0.5):
    """Times, truth, estimate and covariances (identity) whose NEES is the given sequence."""
    v = np.asarray(nees_values, float)
    t = np.arange(len(v)) * dt
    truth = np.zeros((len(v), 3))
    est = np.zeros((len(v), 3))
    est[:, 0] = np.sqrt(v)
    return t, truth, est, np.repeat(np.eye(3)[None], len(v), axis=0)


def test_nees_band_ends_count_as_inside():
    lo, hi = chi2_band(3)
    assert math.sqrt(lo) ** 2 == lo                         # lo is met exactly by e = (sqrt(lo), 0, 0)
    m = consistency_metrics(*_run([lo, lo, 3.0, 3.0]))
    assert m["nees_share_in_band"] == 1.0
    big = np.repeat(np.eye(3)[None], 4, axis=0)
    e = np.array([[1.0, 0.0, 0.0]] * 4)
    big[:, 0, 0] = 1.0 / hi                                 # NEES = 1 / (1 / hi): hi to rounding
    v_hi = float(e[0] @ np.linalg.solve(big[0], e[0]))
    assert v_hi == hi                                       # (exact in binary here)
    m = consistency_metrics(np.arange(4.0), np.zeros((4, 3)), e, big)
    assert m["nees_share_in_band"] == 1.0 and m["nees_share_above_band"] == 0.0
    t, truth, est, P = _run([1.0, 1.0, 1.0])
    nan = consistency_metrics(t, truth, est, np.full_like(P, np.nan))
    assert math.isnan(nan["nees_share_in_band"]) and nan["nees_mean"] is None and not nan["consistent"]
    assert nan["nees_share_above_band"] is None
    assert math.isnan(nan["inside_2sigma_share"])


def test_divergence_defaults_are_21_1_for_5_seconds():
    """The default bound is chi-square(3)'s 99.99 % point, 21.1; the excess must last 5 s."""
    t, truth, est, P = _run([1.0] * 2 + [21.2] * 11 + [1.0] * 3)          # 21.2 for 5.0 s (11 samples 0.5 s apart)
    ev = consistency_metrics(t, truth, est, P)["divergence"]
    assert len(ev) == 1 and ev[0]["time_s"] == 1.0 and ev[0]["until_s"] == 6.0
    assert consistency_metrics(*_run([1.0] * 2 + [21.0] * 20))["divergence"] == []     # below 21.1
    assert consistency_metrics(*_run([1.0] * 2 + [21.2] * 10 + [1.0] * 3))["divergence"] == []   # 4.5 s
    assert consistency_metrics(t, truth, est, P, divergence_nees=25.0)["divergence"] == []
    assert len(consistency_metrics(*_run([1.0] * 2 + [15.0] * 11), divergence_nees=12.0)["divergence"]) == 1


def test_larger_states_and_covariances_use_the_pose_block():
    """A dynamic plant's state (x, y, phi, v, omega) and a SLAM covariance (5 x 5): the metrics of
    the pose part only."""
    rng = np.random.default_rng(1)
    n = 50
    truth5, est5 = rng.normal(size=(n, 5)), rng.normal(size=(n, 5))
    L = rng.normal(size=(n, 5, 5))
    P5 = L @ np.transpose(L, (0, 2, 1)) + np.eye(5)
    np.testing.assert_array_equal(pose_errors(truth5, est5), pose_errors(truth5[:, :3], est5[:, :3]))
    a = consistency_metrics(np.arange(n) * 0.1, truth5, est5, P5)
    b = consistency_metrics(np.arange(n) * 0.1, truth5[:, :3], est5[:, :3], P5[:, :3, :3])
    assert a["series"]["nees"] == b["series"]["nees"] and a["inside_2sigma_share"] == b["inside_2sigma_share"]


def test_two_sigma_ellipse_includes_distance_two():
    e = np.array([[2.0, 0.0, 0.0], [0.0, 2.0000001, 0.0]])
    P = np.repeat(np.eye(3)[None], 2, axis=0)
    assert inside_2sigma_share(e, P) == 0.5
    assert math.isnan(inside_2sigma_share(e, np.full_like(P, np.nan)))


def test_nis_counts_only_updates_with_a_finite_nis_and_a_dimension():
    lo, hi = chi2_band(2)
    reps = [UpdateReport("gps", np.zeros(2), lo, True, 2), UpdateReport("gps", np.zeros(2), hi, True, 2),
            UpdateReport("gps", None, None, False, 2),               # innovation failed: no NIS
            UpdateReport("gps", None, math.inf, False, 2),           # non-finite NIS
            UpdateReport("gps", None, 1.0, False, 0),                # no dimension
            (3.0, UpdateReport("compass", np.zeros(1), 0.5, True, 1))]
    s = nis_by_sensor(reps)["gps"]
    assert s["updates"] == 5 and s["rejected"] == 3
    assert s["mean_nis"] == pytest.approx((lo + hi) / 2) and s["mean_dim"] == 2.0 and s["share_in_band"] == 1.0
    s = nis_by_sensor(reps, probability=0.5)["gps"]
    assert s["share_in_band"] == 0.0                              # the 95 % ends lie outside the 50 % band
    mixed = nis_by_sensor([UpdateReport("b", np.zeros(1), 0.5, True, 1), UpdateReport("b", np.zeros(2), 1.0, True, 2)])
    assert mixed["b"]["mean_dim"] == 1.5
    none = nis_by_sensor([UpdateReport("c", None, None, False, 0)])["c"]
    assert none == {"updates": 1, "rejected": 1, "mean_nis": None, "mean_dim": None, "share_in_band": None}


# ----------------------------------------------------------------------------- make_estimator
class Robot:
    """The parts of the RobotModel contract an estimator reads: no half track (not a differential drive)."""

    half_track = None

    def input_to_twist(self, u, state):
        return np.array([u[0], 0.0, u[1]])


def test_make_estimator_hands_every_argument_over():
    robot, world, sensors = Robot(), object(), {}
    initial = Belief(0.0, np.array([1.0, 2.0, 0.3]))
    ekf = make_estimator({"type": "ekf", "gate_probability": 0.9}, robot, sensors, world, initial, "run.yaml",
                         field="estimators[1]")
    assert ekf.robot is robot and ekf.world is world and ekf.sensors is sensors and ekf.spec.gate_probability == 0.9
    assert ekf.file == "run.yaml" and ekf.field == "estimators[1]"
    np.testing.assert_array_equal(ekf.core.x, initial.state)
    from sensor_helpers import robot as load, sensor
    pioneer = load("pioneer")
    enc = {"enc": sensor({"type": "wheel_encoders", "lines_per_rev": 500}, name="enc")}
    odo = make_estimator({"type": "odometry"}, pioneer, enc, world, initial, "run.yaml", field="estimators[2]")
    assert odo.robot is pioneer and odo.world is world and odo.sensors is enc and odo.file == "run.yaml"
    assert odo.spec.type == "odometry" and odo.belief(0.0).state.tolist() == [1.0, 2.0, 0.3]
    with pytest.raises(ConfigError, match=r"^run\.yaml:estimators\[1\]\.type: unknown estimator type"):
        make_estimator({"type": "nope"}, robot, sensors, world, initial, "run.yaml", field="estimators[1]")
    with pytest.raises(ConfigError, match=r"^run\.yaml:estimators\[1\]\.gate_probability"):
        make_estimator({"type": "ekf", "gate_probability": 2.0}, robot, sensors, world, initial, "run.yaml",
                       field="estimators[1]")


def test_rmse_verdict_at_the_share_and_the_series():
    """Heading errors +-0.1 rad: RMSE 0.1; a run with exactly the required 80 % of NEES samples in
    the band is consistent; the series carries None where the NEES is undefined, and the NIS
    series only timed updates with a finite NIS and a dimension."""
    lo, hi = chi2_band(3)
    t, truth, est, P = _run([3.0, 3.0, 3.0, 3.0, 50.0])
    est[:, 2] = [0.1, -0.1, 0.1, -0.1, 0.1]
    P[:, 2, 2] = 1e6                                          # the heading error adds ~1e-8 to the NEES
    m = consistency_metrics(t, truth, est, P, divergence_nees=100.0)
    assert m["heading_rmse_rad"] == pytest.approx(0.1) and m["nees_share_in_band"] == 0.8 and m["consistent"]
    P[4] = np.nan
    reps = [(0.0, UpdateReport("gps", np.zeros(2), 1.0, True, 2)), (0.5, UpdateReport("gps", None, None, False, 2)),
            (1.0, UpdateReport("gps", None, math.inf, False, 2)), (1.5, UpdateReport("gps", None, 1.0, False, 0)),
            (1.8, UpdateReport("compass", np.zeros(1), 0.4, True, 1)),
            UpdateReport("gps", np.zeros(2), 3.0, True, 2)]       # an untimed report
    m = consistency_metrics(t, truth, est, P, reps, probability=0.5)
    assert m["series"]["nees"][:4] == pytest.approx([3.0] * 4, rel=1e-6) and m["series"]["nees"][4] is None
    assert m["series"]["nis"] == {"gps": [[0.0, 1.0, 2]], "compass": [[1.8, 0.4, 1]]}
    assert m["nis"]["gps"]["share_in_band"] == pytest.approx(0.5)     # 1.0 and 3.0 against chi2(2)'s 50 % band
    lo2, hi2 = chi2_band(2, 0.5)
    assert (lo2 <= 1.0 <= hi2) and not (lo2 <= 3.0 <= hi2) and chi2_band(2)[1] > 3.0


def test_divergence_rule_at_its_edges():
    """NEES exactly at the bound is not above it; NaN is never above; an excess lasting to the end
    of the log counts to its last sample; the message gives the bound and the duration."""
    from wmr_sense.estimators.metrics import divergence_events
    t = np.arange(20) * 0.5
    P = np.repeat(np.eye(3)[None], 20, axis=0)
    assert divergence_events(t, np.full(20, 21.0), P, 21.0, 5.0) == []
    assert divergence_events(t, np.full(20, np.nan), P, 0.5, 5.0) == []
    v = np.ones(20)
    v[8:] = 30.0                                              # from 4.0 s to the end (9.5 s)
    ev = divergence_events(t, v, P, 21.0, 5.0)
    assert len(ev) == 1 and ev[0]["time_s"] == 4.0 and ev[0]["until_s"] == 9.5
    assert ev[0]["message"] == "NEES above 21.0 for 5.5 s"


def test_nees_marks_only_the_samples_with_a_non_finite_error():
    e = np.array([[1.0, 0.0, 0.0], [np.nan, 0.0, 0.0], [0.0, 2.0, 0.0]])
    v = nees(e, np.repeat(np.eye(3)[None], 3, axis=0))
    assert v[0] == 1.0 and np.isnan(v[1]) and v[2] == 4.0


def test_convergence_rules():
    """The position error (not the heading) must fall below the threshold (0.3 m by default), strictly,
    for good; times count from the log's start, distance is travelled position (turning on the
    spot adds none); a run that is below from the start converged at once."""
    from wmr_sense.estimators.metrics import convergence
    t = 10.0 + np.arange(6.0)
    truth = np.zeros((6, 3))
    truth[:, 0] = [0.0, 1.0, 2.0, 2.0, 2.0, 2.0]
    truth[:, 2] = [0.0, 0.0, 0.0, 1.0, 2.0, 3.0]              # turning on the spot at the end
    err = np.zeros((6, 3))
    err[:, 2] = 1.0                                           # heading errors do not count
    assert convergence(t, truth, err) == {"threshold_m": 0.3, "after_s": 0.0, "after_m": 0.0}
    err[:4, 0] = [0.5, 0.4, 0.3, 0.3]                         # exactly 0.3 is not below 0.3
    assert convergence(t, truth, err) == {"threshold_m": 0.3, "after_s": 4.0, "after_m": 2.0}
    err[:5, 0] = 0.9
    assert convergence(t, truth, err)["after_s"] == 5.0 and convergence(t, truth, err, 1.0)["after_s"] == 0.0
