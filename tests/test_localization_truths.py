"""The pose filters' odometry motion model and prediction (book Sec 12.5, (12.18), (12.34a)/(12.39))
and their update plumbing against independent truths: the documented process-noise variances
written out and checked by Monte-Carlo draws, the prediction's covariance against central
differences of the pose update, the gyro-driven heading summed by hand, the slip rule at its
boundary, a position update against the linear Kalman update, and the scan helpers by hand."""
from __future__ import annotations

import math

import numpy as np
import pytest

from estimation_helpers import HeadingModel, PositionModel, StubEncoders, StubSensor, central_jacobian
from wmr_sense.belief import Belief
from wmr_sense.estimators.base import make_estimator
from wmr_sense.estimators.kalman import LinearKalmanFilter
from wmr_sense.estimators.localization import OdometryTrack, edge_free_rows, subsample_rows
from wmr_sense.estimators.motion import OdometryNoise
from wmr_sense.kinematics import odometry_step
from wmr_sense.sensors.base import Measurement

# every coefficient distinct and none equal to 1, so a swapped or squared one shows
NOISE = dict(slip_sigma_m_per_sqrt_m=0.03, lateral_sigma_m_per_sqrt_m=0.011, turn_sigma_rad_per_sqrt_rad=0.05,
             drift_sigma_rad_per_sqrt_m=0.021, pose_sigma_m_per_sqrt_s=0.004, heading_sigma_rad_per_sqrt_s=0.0025,
             gyro_sigma_rad_per_sqrt_s=0.003, gyro_scale_sigma_rad_per_sqrt_rad=0.007)


def documented_increment_cov(u):
    """var(dx) = slip^2 |d|, var(dy) = lateral^2 |d|, var(dphi) = turn^2 |dphi| + drift^2 |d|."""
    d = math.hypot(u[0], u[1])
    return np.diag([NOISE["slip_sigma_m_per_sqrt_m"] ** 2 * d, NOISE["lateral_sigma_m_per_sqrt_m"] ** 2 * d,
                    NOISE["turn_sigma_rad_per_sqrt_rad"] ** 2 * abs(u[2]) + NOISE["drift_sigma_rad_per_sqrt_m"] ** 2 * d])


@pytest.mark.parametrize("u", [(0.3, -0.4, -0.2), (-0.05, 0.0, 0.7), (0.0, 0.0, 0.0), (0.02, 0.01, 0.0)])
def test_increment_covariance_is_the_documented_sum(u):
    noise = OdometryNoise(**NOISE)
    np.testing.assert_allclose(noise.increment_cov(np.array(u)), documented_increment_cov(u), rtol=1e-13, atol=0)
    Q = noise.increment_cov(np.array(u), gyro_var=1.5e-5)               # the gyro's heading variance instead
    np.testing.assert_allclose(Q, np.diag([*np.diag(documented_increment_cov(u))[:2], 1.5e-5]), rtol=1e-13, atol=0)


def test_time_floors_grow_with_dt_and_never_shrink():
    noise = OdometryNoise(**NOISE)
    np.testing.assert_allclose(noise.time_cov(0.25), np.diag([0.004 ** 2, 0.004 ** 2, 0.0025 ** 2]) * 0.25, rtol=1e-13)
    assert np.array_equal(noise.time_cov(-0.5), np.zeros((3, 3)))
    assert np.array_equal(noise.time_cov(0.0), np.zeros((3, 3)))


def test_gyro_increment_variance_adds_bias_and_scale_terms():
    noise = OdometryNoise(**NOISE)
    want = 2e-6 + 0.003 ** 2 * 0.4 + 0.007 ** 2 * 0.3
    assert noise.gyro_increment_var(2e-6, -0.3, 0.4) == pytest.approx(want, rel=1e-13)
    plain = OdometryNoise(**{**NOISE, "gyro_scale_sigma_rad_per_sqrt_rad": 0.0})
    assert plain.gyro_increment_var(2e-6, -0.3, 0.4) == pytest.approx(2e-6 + 0.003 ** 2 * 0.4, rel=1e-13)


def test_slip_is_detected_only_beyond_k_standard_deviations():
    """d = dphi_odometry - dphi_gyro against k^2 (turn^2 |dphi_odo| + drift^2 |d_xy| + gyro var):
    exactly at the boundary it is not a slip (the rule is 'exceeds'); beyond it var(dx) grows by
    (a d)^2.  Binary-exact figures: turn^2 = drift^2 = 0.25, |d_xy| = hypot(1.5, 2) = 2.5."""
    def noise(k):
        return OdometryNoise(**{**NOISE, "turn_sigma_rad_per_sqrt_rad": 0.5, "drift_sigma_rad_per_sqrt_m": 0.5,
                                "slip_detection_sigma": k})

    inc = np.array([1.5, 2.0, 0.0])                      # the gyro says no turn
    assert noise(1.0).slip_variance(1.0, inc, 0.125, 0.2) == 0.0          # d^2 = 1 = 0.25 + 0.625 + 0.125
    assert noise(1.0).slip_variance(-1.0, inc, 0.125, 0.2) == 0.0         # |dphi_odo| in the spread
    assert noise(1.0).slip_variance(1.0, inc, 0.124, 0.2) == pytest.approx((0.2 * 1.0) ** 2, rel=1e-14)
    turned = np.array([1.5, 2.0, -0.25])
    assert noise(1.0).slip_variance(1.0, turned, 0.125, 0.3) == pytest.approx((0.3 * 1.25) ** 2)
    assert noise(2.0).slip_variance(1.0, turned, 0.125, 0.3) == 0.0      # 1.5625 < 4 x 1.0
    # k = 2 beyond: d^2 = 4.84 > 4 (0.55 + 0.625) = 4.7
    assert noise(2.0).slip_variance(2.2, inc, 0.0, 0.3) == pytest.approx((0.3 * 2.2) ** 2, rel=1e-14)


def test_documented_noise_through_the_pose_update_matches_monte_carlo():
    """Increments drawn with the documented variances, pushed through the pose update from a pose
    drawn from the prior: the sample covariance is the EKF prediction's F P F^T + G Q_u G^T + Q_x."""
    est = _ekf(prior_sigma=(0.02, 0.03, 0.01))
    x0, P0 = est.core.x.copy(), est.core.P.copy()
    inc = np.array([0.25, 0.02, 0.3])
    est.update(Measurement("enc", 0.5, inc, True, "m"))
    rng = np.random.default_rng(7)
    n = 200_000
    noise = OdometryNoise(**NOISE)
    X = rng.multivariate_normal(x0, P0, size=n)
    U = inc + rng.normal(size=(n, 3)) * np.sqrt(np.diag(documented_increment_cov(inc)))
    W = rng.normal(size=(n, 3)) * np.sqrt(np.diag(noise.time_cov(0.5)))
    out = np.array([odometry_step(x, u) for x, u in zip(X[:20_000], U[:20_000])])   # the pose update itself
    m = X[:, 2] + 0.5 * U[:, 2]                                                   # and vectorized for the rest
    full = np.column_stack([X[:, 0] + np.cos(m) * U[:, 0] - np.sin(m) * U[:, 1],
                            X[:, 1] + np.sin(m) * U[:, 0] + np.cos(m) * U[:, 1], X[:, 2] + U[:, 2]]) + W
    np.testing.assert_allclose(full[:20_000] - W[:20_000], out, atol=1e-12)
    C = np.cov(full.T)
    sd = np.sqrt(np.diag(C))
    assert np.abs((est.core.P - C) / np.outer(sd, sd)).max() < 0.015
    np.testing.assert_allclose(est.core.x, odometry_step(x0, inc), atol=1e-14)


def _ekf(kind="ekf", prior_sigma=(0.1, 0.1, 0.05), noise=None, x0=(1.0, 2.0, 0.3), **spec):
    sensors = {"enc": StubEncoders(), "gps": StubSensor(PositionModel(0.3)), "compass": StubSensor(HeadingModel(0.02)),
               "gyro": StubSensor()}
    base = {"type": kind, "prediction": {"source": "encoders", "sensor": "enc"}, "updates": ["gps", "compass"],
            "initial_sigma_xy_m": prior_sigma[0], "initial_sigma_phi_deg": math.degrees(prior_sigma[2]),
            "process_noise": NOISE if noise is None else noise}
    base.update(spec)
    est = make_estimator(base, None, sensors, None, Belief(0.0, np.array(x0)), "<test>")
    if prior_sigma[1] != prior_sigma[0]:
        P = est.core.P.copy()
        P[1, 1] = prior_sigma[1] ** 2
        est.core.set(est.core.x, P)
    return est


@pytest.mark.parametrize("kind", ["ekf", "ukf"])
def test_prediction_is_f_p_ft_plus_g_q_gt_plus_time_floor_by_differences(kind):
    """Two increments at uneven times: each prediction's mean is the pose update and its
    covariance F P F^T + G Q_u G^T + Q_x(dt), with F, G from central differences of the pose
    update and Q_u, Q_x the documented variances; the belief's twist is the increment over its dt."""
    est = _ekf(kind)
    x, P = est.core.x.copy(), est.core.P.copy()
    t_prev = 0.0
    for t, inc in [(0.04, np.array([0.012, -0.001, 0.02])), (0.1, np.array([0.02, 0.003, -0.05]))]:
        est.update(Measurement("enc", t, inc, True, "m"))
        dt = t - t_prev
        F = central_jacobian(lambda v: odometry_step(v, inc), x)
        G = central_jacobian(lambda v: odometry_step(x, v), inc)
        noise = OdometryNoise(**NOISE)
        P = F @ P @ F.T + G @ documented_increment_cov(inc) @ G.T + noise.time_cov(dt)
        x = odometry_step(x, inc)
        # the UKF's mean and covariance differ from the linearization at second order in the heading's spread
        np.testing.assert_allclose(est.core.x, x, atol=1e-4 if kind == "ukf" else 1e-15)
        np.testing.assert_allclose(est.core.P, P, rtol=2e-3 if kind == "ukf" else 1e-7, atol=1e-12)
        b = est.belief(t)
        np.testing.assert_allclose(b.twist, inc / dt, rtol=1e-12)
        t_prev = t


def test_a_reading_at_the_same_time_keeps_the_twist_and_adds_no_time_floor():
    est = _ekf()
    est.update(Measurement("enc", 0.1, np.array([0.01, 0.0, 0.02]), True, "m"))
    P = est.core.P.copy()
    est.update(Measurement("enc", 0.1, np.array([0.003, 0.0, 0.0]), True, "m"))      # dt = 0
    np.testing.assert_allclose(est.belief(0.1).twist, [0.1, 0.0, 0.2], rtol=1e-12)
    # F and G leave the heading row alone: var(phi) grows by the increment's drift term only
    assert est.core.P[2, 2] == pytest.approx(P[2, 2] + NOISE["drift_sigma_rad_per_sqrt_m"] ** 2 * 0.003, rel=1e-12)


def test_gyro_heading_is_the_summed_rate_with_its_variance():
    """With prediction.gyro the heading increment is sum(rate dt) over the gyro readings since the
    last increment (the odometry's dphi is ignored) with variance sum(sigma^2 dt^2) plus the
    bias term gyro_sigma^2 dt and the scale term gyro_scale^2 |dphi| (docs: OdometryNoise)."""
    est = _ekf(prediction={"source": "encoders", "sensor": "enc", "gyro": "gyro", "gyro_sigma_rad_s": 0.02})
    x0, P0 = est.core.x.copy(), est.core.P.copy()
    times, rates = [0.0, 0.01, 0.03, 0.06], [9.0, 0.5, -0.2, 0.4]       # the first only starts the clock
    for t, w in zip(times, rates):
        assert est.update(Measurement("gyro", t, np.array([w]), True, "rad/s")) is None
    est.update(Measurement("gyro", 0.07, np.array([np.nan]), True, "rad/s"))   # not finite: no rate, clock moves
    dphi = 0.5 * 0.01 + -0.2 * 0.02 + 0.4 * 0.03
    inc = np.array([0.02, 0.0, 0.9])                                     # the odometry's own heading: ignored
    est.update(Measurement("enc", 0.08, inc, True, "m"))
    used = np.array([0.02, 0.0, dphi])
    np.testing.assert_allclose(est.core.x, odometry_step(x0, used), atol=1e-15)
    var_g = 0.02 ** 2 * (0.01 ** 2 + 0.02 ** 2 + 0.03 ** 2) + 0.003 ** 2 * 0.08 + 0.007 ** 2 * abs(dphi)
    F = central_jacobian(lambda v: odometry_step(v, used), x0)
    G = central_jacobian(lambda v: odometry_step(x0, v), used)
    Qu = documented_increment_cov(used)
    Qu[2, 2] = var_g
    P = F @ P0 @ F.T + G @ Qu @ G.T + OdometryNoise(**NOISE).time_cov(0.08)
    np.testing.assert_allclose(est.core.P, P, rtol=1e-7, atol=1e-13)
    # the gyro's sums start again: the next increment without gyro readings uses the odometry's dphi
    x1 = est.core.x.copy()
    est.update(Measurement("enc", 0.1, inc, True, "m"))
    np.testing.assert_allclose(est.core.x, odometry_step(x1, inc), atol=1e-15)


def test_gyro_rate_variance_defaults_to_the_gyros_r():
    gyro = StubSensor(HeadingModel(0.05))            # a one-row model: its R is the rate variance
    sensors = {"enc": StubEncoders(), "gyro": gyro}
    spec = {"type": "ekf", "prediction": {"source": "encoders", "sensor": "enc", "gyro": "gyro"},
            "process_noise": {**NOISE, "gyro_sigma_rad_per_sqrt_s": 0.0, "gyro_scale_sigma_rad_per_sqrt_rad": 0.0,
                              "heading_sigma_rad_per_sqrt_s": 0.0}}
    est = make_estimator(spec, None, sensors, None, Belief(0.0, np.zeros(3)), "<test>")
    P0 = est.core.P[2, 2]
    for t in (0.0, 0.1, 0.3):
        est.update(Measurement("gyro", t, np.array([0.1]), True, "rad/s"))
    est.update(Measurement("enc", 0.3, np.zeros(3), True, "m"))
    assert est.core.P[2, 2] == pytest.approx(P0 + 0.05 ** 2 * (0.1 ** 2 + 0.2 ** 2), rel=1e-12)


def test_a_slip_the_gyro_does_not_see_grows_the_distance_variance_and_is_counted():
    noise = {**NOISE, "slip_detection_sigma": 3.0, "slip_lever_m": 0.2}
    est = _ekf(noise=noise, prediction={"source": "encoders", "sensor": "enc", "gyro": "gyro", "gyro_sigma_rad_s": 0.01})
    ref = _ekf(noise=noise, prediction={"source": "encoders", "sensor": "enc", "gyro": "gyro", "gyro_sigma_rad_s": 0.01})
    for e, odo_dphi in ((est, 0.3), (ref, 0.0)):
        for t in (0.0, 0.1):
            e.update(Measurement("gyro", t, np.array([0.0]), True, "rad/s"))
        e.update(Measurement("enc", 0.1, np.array([0.05, 0.0, odo_dphi]), True, "m"))
    assert est.slips_detected == 1 and ref.slips_detected == 0
    assert est.belief(0.1).extra["slips_detected"] == 1
    np.testing.assert_allclose(est.core.x, ref.core.x, atol=1e-15)         # the gyro's heading in both
    c = math.cos(ref.core.x[2] - 0.0)
    extra = (0.2 * 0.3) ** 2
    assert est.core.P[0, 0] - ref.core.P[0, 0] == pytest.approx(extra * c * c, rel=1e-6)
    for t in (0.15, 0.2):                                   # a second slip is counted too
        est.update(Measurement("gyro", t, np.array([0.0]), True, "rad/s"))
    est.update(Measurement("enc", 0.2, np.array([0.05, 0.0, -0.3]), True, "m"))
    assert est.slips_detected == 2 and est.belief(0.2).extra["slips_detected"] == 2


@pytest.mark.parametrize("kind", ["ekf", "ukf"])
def test_a_position_update_is_the_linear_kalman_update(kind):
    est = _ekf(kind)
    x0, P0 = est.core.x.copy(), est.core.P.copy()
    z = np.array([1.2, 1.9])
    rep = est.update(Measurement("gps", 0.0, z, True, "m"))
    kf = LinearKalmanFilter(x0, P0)
    kf.update(z, np.eye(2, 3), 0.09 * np.eye(2))
    np.testing.assert_allclose(est.core.x, kf.x, atol=1e-12)
    np.testing.assert_allclose(est.core.P, kf.P, atol=1e-12)
    nu = z - x0[:2]
    S = P0[:2, :2] + 0.09 * np.eye(2)
    assert rep.accepted and rep.dim == 2 and rep.sensor == "gps"
    np.testing.assert_allclose(rep.innovation, nu, atol=1e-12)
    assert rep.nis == pytest.approx(nu @ np.linalg.solve(S, nu), rel=1e-10)


@pytest.mark.parametrize("r_scale", [4.0, 2.0, 0.25])
def test_r_scale_k_is_a_sensor_with_sqrt_k_times_the_sigma(r_scale):
    a = _ekf(updates=[{"sensor": "gps", "r_scale": r_scale}])
    b = make_estimator({"type": "ekf", "prediction": {"source": "encoders", "sensor": "enc"}, "updates": ["gps"],
                        "initial_sigma_xy_m": 0.1, "initial_sigma_phi_deg": math.degrees(0.05), "process_noise": NOISE},
                       None, {"enc": StubEncoders(), "gps": StubSensor(PositionModel(0.3 * math.sqrt(r_scale)))}, None,
                       Belief(0.0, np.array([1.0, 2.0, 0.3])), "<test>")
    z = np.array([1.3, 1.8])
    ra, rb = a.update(Measurement("gps", 0.0, z, True, "m")), b.update(Measurement("gps", 0.0, z, True, "m"))
    np.testing.assert_allclose(a.core.P, b.core.P, rtol=1e-12)
    assert ra.nis == pytest.approx(rb.nis, rel=1e-12)


def test_the_gate_rejects_beyond_the_chi_square_quantile_and_counts():
    """gate_probability 0.99, 2 dof: the threshold is -2 ln(0.01) = 9.2103...; a reading of NIS
    just below passes, just above is rejected (state untouched) and counted."""
    thr = -2.0 * math.log(0.01)
    for nis, ok in ((thr * 0.999, True), (thr * 1.001, False)):
        est = _ekf()
        S = est.core.P[:2, :2] + 0.09 * np.eye(2)
        nu = np.array([1.0, 0.0]) * math.sqrt(nis * S[0, 0])
        x = est.core.x.copy()
        rep = est.update(Measurement("gps", 0.0, x[:2] + nu, True, "m"))
        assert rep.accepted is ok and rep.nis == pytest.approx(nis, rel=1e-9)
        assert np.array_equal(est.core.x, x) is (not ok)
        assert est.gate.counts()["gps"] == {"accepted": int(ok), "rejected": int(not ok)}


def test_readings_the_filter_does_not_use_return_nothing():
    est = _ekf()
    x, P = est.core.x.copy(), est.core.P.copy()
    assert est.update(Measurement("gps", 0.0, np.array([np.nan, np.nan]), False, "m")) is None     # invalid
    assert est.update(Measurement("other", 0.0, np.array([1.0]), True, "m")) is None                # unknown
    assert est.update(Measurement("enc", 0.0, np.array([0.1, 0.0, 0.0]), False, "m")) is None      # invalid odometry
    assert est.update(Measurement("gps", 0.0, np.array([np.nan, 2.2]), True, "m")).dim == 1          # one usable row
    assert not np.array_equal(est.core.x, x) and est.core.P[0, 0] == P[0, 0]


@pytest.mark.parametrize("n, k", [(10, 3), (10, 5), (7, 7), (7, 8), (100, 30), (1, 1)])
def test_subsample_keeps_every_ceil_n_over_k_th_row(n, k):
    rows = np.arange(100, 100 + n)
    got = subsample_rows(rows, k)
    step = max(1, -(-n // k))
    np.testing.assert_array_equal(got, rows[::step] if n > k else rows)
    assert got.size <= k and (n < k or got.size > k / 2) and got[0] == 100
    np.testing.assert_array_equal(subsample_rows(rows, None), rows)


def test_edge_free_rows_drop_both_sides_of_every_jump():
    predicted = np.array([2.0, 2.0625, 2.125, 4.0, 4.0, 4.0, 1.0, 1.0])    # jumps of 1.875 and 3 m
    rows = np.arange(8)
    np.testing.assert_array_equal(edge_free_rows(predicted, rows, 0.5), [0, 1, 4, 7])
    np.testing.assert_array_equal(edge_free_rows(predicted, np.array([1, 3, 7]), 0.5), [1, 7])
    np.testing.assert_array_equal(edge_free_rows(predicted, rows, 1.875), [0, 1, 2, 3, 4, 7])   # 'at most' keeps
    np.testing.assert_array_equal(edge_free_rows(predicted, rows, 3.0), rows)
    np.testing.assert_array_equal(edge_free_rows(predicted[:1], np.array([0]), 0.1), [0])      # one beam


def _compose(pose, inc):
    c, s = math.cos(pose[2]), math.sin(pose[2])
    return np.array([pose[0] + c * inc[0] - s * inc[1], pose[1] + s * inc[0] + c * inc[1], pose[2] + inc[2]])


def _relative(base, pose):
    c, s = math.cos(base[2]), math.sin(base[2])
    d = pose[:2] - base[:2]
    return np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1], pose[2] - base[2]])


def test_odometry_track_gives_each_time_its_pose_relative_to_the_newest_knot():
    track = OdometryTrack(1.0, span_s=0.3)
    knots = [(1.0, np.zeros(3))]
    incs = [(1.1, [0.1, 0.02, 0.3]), (1.25, [0.12, -0.01, -0.1]), (1.35, [0.05, 0.0, 0.4]), (1.5, [0.1, 0.05, 0.2])]
    for t, inc in incs:
        track.add(t, inc)
        knots.append((t, _compose(knots[-1][1], inc)))
    # knots older than the span are dropped, but the last one before it stays (1.1 <= 1.5 - 0.3)
    assert list(track.times) == [1.1, 1.25, 1.35, 1.5] and [k[0] for k in track.knots] == list(track.times)
    newest = knots[-1][1]
    twist = np.array([0.4, 0.1, 0.5])

    def moved(pose, dt):           # the body twist for dt seconds from pose (world frame)
        c, s = math.cos(pose[2]), math.sin(pose[2])
        return pose + dt * np.array([c * twist[0] - s * twist[1], s * twist[0] + c * twist[1], twist[2]])

    got = track.deltas([1.1, 1.25, 1.35, 1.5], twist)
    for row, (_, pose) in zip(got, knots[1:]):
        np.testing.assert_allclose(row, _relative(newest, pose), atol=1e-14)
    for t, (a, b) in ((1.175, (1, 2)), (1.3, (2, 3)), (1.14, (1, 2))):      # linear between the knots
        w = (t - knots[a][0]) / (knots[b][0] - knots[a][0])
        lerp = (1 - w) * knots[a][1] + w * knots[b][1]
        np.testing.assert_allclose(track.deltas([t, 1.5], twist)[0], _relative(newest, lerp), atol=1e-13)
    np.testing.assert_allclose(track.deltas([1.6], twist)[0], _relative(newest, moved(newest, 0.1)), atol=1e-14)
    np.testing.assert_allclose(track.deltas([1.05], twist)[0], _relative(newest, moved(knots[1][1], -0.05)), atol=1e-14)
    assert track.deltas([1.2, 1.6, 1.3], twist).shape == (3, 3)


# ---------------------------------------------------------------- odometry from encoder ticks

def _robot(name="pioneer"):
    from wmr_sense.config import PROJECT_ROOT
    from wmr_sense.robots.loader import load_robot

    return load_robot(str(PROJECT_ROOT / "robots" / f"{name}.yaml"))


def _ticks(t, right, left, cpr=500):
    return Measurement("enc", t, np.array([right, left], dtype=float), True, "count", extra={"counts_per_rev": cpr})


@pytest.mark.parametrize("assumed", [{}, {"wheel_radius_m": 0.1}, {"half_track_m": 0.2},
                                     {"wheel_radius_m": 0.09, "half_track_m": 0.18}])
def test_ticks_become_the_increment_of_12_18_with_the_assumed_wheels(assumed):
    """dtheta = 2 pi dN / cpr, dl = r dtheta, dx = (dl_R + dl_L)/2, dphi = (dl_R - dl_L)/(2a) with
    the assumed r and a (the robot's where none is assumed); the first reading only starts the
    count (its time starts the increment's dt), and the increment's twist is over that dt."""
    robot = _robot()
    r = assumed.get("wheel_radius_m", robot.wheel_radius)
    a = assumed.get("half_track_m", robot.half_track)
    est = make_estimator({"type": "ekf", "prediction": {"source": "encoders", "sensor": "enc", "assumed": assumed},
                          "process_noise": NOISE}, robot, {"enc": StubSensor()}, None,
                         Belief(0.0, np.array([1.0, 2.0, 0.3])), "<test>")
    x0, P0 = est.core.x.copy(), est.core.P.copy()
    est.update(_ticks(0.5, 1000, 2000))
    assert np.array_equal(est.core.x, x0) and np.array_equal(est.core.P, P0)
    est.update(_ticks(0.6, 1100, 1950))
    dl_r, dl_l = r * 2 * math.pi * 100 / 500, r * 2 * math.pi * -50 / 500
    inc = np.array([(dl_r + dl_l) / 2, 0.0, (dl_r - dl_l) / (2 * a)])
    np.testing.assert_allclose(est.core.x, odometry_step(x0, inc), atol=1e-14)
    np.testing.assert_allclose(est.belief(0.6).twist[:3], inc / 0.1, rtol=1e-9)
    F = central_jacobian(lambda v: odometry_step(v, inc), x0)
    G = central_jacobian(lambda v: odometry_step(x0, v), inc)
    P = F @ P0 @ F.T + G @ documented_increment_cov(inc) @ G.T + OdometryNoise(**NOISE).time_cov(0.1)
    np.testing.assert_allclose(est.core.P, P, rtol=1e-7, atol=1e-13)


def test_a_change_in_the_wheel_count_restarts_the_ticks():
    from wmr_sense.estimators.localization import TickOdometry

    robot, odo = _robot(), TickOdometry()
    assert odo.increment(_ticks(0.0, 10, 10), robot) is None
    assert odo.increment(Measurement("enc", 0.1, np.array([20.0, 20.0, 5.0]), True, "count",
                                     extra={"counts_per_rev": 500}), robot) is None
    inc = odo.increment(Measurement("enc", 0.2, np.array([30.0, 30.0, 5.0]), True, "count",
                                    extra={"counts_per_rev": 500}), robot)
    assert inc is not None and np.isfinite(inc).all()


def test_command_prediction_is_the_commanded_twist_times_dt():
    robot = _robot()
    est = make_estimator({"type": "ekf", "process_noise": NOISE}, robot, {}, None,
                         Belief(0.0, np.array([1.0, 2.0, 0.3])), "<test>")
    x0, P0 = est.core.x.copy(), est.core.P.copy()
    est.predict(np.array([0.4, -0.5]), 0.02, 0.02)
    inc = np.array([0.4 * 0.02, 0.0, -0.5 * 0.02])
    np.testing.assert_allclose(est.core.x, odometry_step(x0, inc), atol=1e-15)
    F = central_jacobian(lambda v: odometry_step(v, inc), x0)
    G = central_jacobian(lambda v: odometry_step(x0, v), inc)
    P = F @ P0 @ F.T + G @ documented_increment_cov(inc) @ G.T + OdometryNoise(**NOISE).time_cov(0.02)
    np.testing.assert_allclose(est.core.P, P, rtol=1e-7, atol=1e-13)
    b = est.belief(0.02)
    np.testing.assert_allclose(b.twist, [0.4, 0.0, -0.5], rtol=1e-12)
    assert b.t == 0.02 and est.t == 0.02


def test_encoder_prediction_leaves_the_state_to_the_encoders():
    est = _ekf()
    x, P = est.core.x.copy(), est.core.P.copy()
    est.predict(np.array([1.0, 1.0]), 0.1, 0.1)
    assert np.array_equal(est.core.x, x) and np.array_equal(est.core.P, P) and est.t == 0.1


# ---------------------------------------------------------------- configuration

@pytest.mark.parametrize("prediction, message", [
    ({"source": "encoders"}, "needs 'sensor'"),
    ({"gyro_states": ["bias"]}, "need 'gyro'"),
    ({"gyro_assumed": {"bias_rad_s": 0.1}}, "need 'gyro'"),
    ({"gyro": "gyro", "gyro_assumed": {"bias_rad_s": 0.1}}, "give gyro_states too"),
    ({"gyro": "gyro", "gyro_states": ["bias", "bias"]}, "at most once"),
])
def test_prediction_entries_that_cannot_work_are_refused(prediction, message):
    from wmr_sense.errors import ConfigError

    with pytest.raises(ConfigError, match=message):
        make_estimator({"type": "ekf", "prediction": prediction}, None, {"gyro": StubSensor(), "enc": StubEncoders()},
                       None, Belief(0.0, np.zeros(3)), "<test>")


@pytest.mark.parametrize("spec, field, message", [
    ({"prediction": {"source": "encoders", "sensor": "nope"}}, "prediction.sensor", "no mounted sensor named 'nope'"),
    ({"prediction": {"gyro": "nope"}}, "prediction.gyro", "no mounted sensor"),
    ({"updates": ["gps", "nope"]}, "updates[1]", "mounted: enc, gps, gyro"),
    ({"initialize_from": "nope"}, "initialize_from", "no mounted sensor"),
    ({"updates": ["gyro"]}, "updates[0]", "is a gyro"),
    ({"prediction": {"source": "encoders", "sensor": "enc"}, "updates": ["enc"]}, "prediction.sensor", "cannot also be"),
    ({"prediction": {"gyro": "gyro"}, "updates": ["gyro"]}, "updates[0]", "is a gyro"),
])
def test_sensor_names_are_checked_with_their_field(spec, field, message):
    from wmr_sense.config import PROJECT_ROOT
    from wmr_sense.errors import ConfigError
    from wmr_sense.sensors.loader import load_sensor_file

    gyro = load_sensor_file(PROJECT_ROOT / "sensors" / "gyro_mems.yaml", "gyro")
    sensors = {"enc": StubEncoders(), "gps": StubSensor(PositionModel(0.3)), "gyro": gyro}
    with pytest.raises(ConfigError, match=message) as e:
        make_estimator({"type": "ekf", **spec}, None, sensors, None, Belief(0.0, np.zeros(3)), "f.yaml", "est")
    assert (e.value.file, e.value.field) == ("f.yaml", f"est.{field}")


def test_the_gyro_as_prediction_and_update_is_refused_for_prediction():
    from wmr_sense.errors import ConfigError

    sensors = {"gyro": StubSensor(HeadingModel(0.1)), "enc": StubEncoders()}
    with pytest.raises(ConfigError, match="drives the prediction") as e:
        make_estimator({"type": "ekf", "prediction": {"gyro": "gyro"}, "updates": ["gyro"]}, None, sensors, None,
                       Belief(0.0, np.zeros(3)), "f.yaml", "est")
    assert (e.value.file, e.value.field) == ("f.yaml", "est.prediction.gyro")


def test_wheel_slip_without_a_half_track_is_refused_with_its_place():
    from wmr_sense.errors import ConfigError

    with pytest.raises(ConfigError, match="wheel slip needs a differential drive's half track") as e:
        make_estimator({"type": "ekf", "prediction": {"source": "encoders", "sensor": "enc"},
                        "process_noise": {"wheel_slip_sigma_m_per_sqrt_m": 0.01}}, None, {"enc": StubEncoders()}, None,
                       Belief(0.0, np.zeros(3)), "f.yaml", "est")
    assert (e.value.file, e.value.field) == ("f.yaml", "est.process_noise.wheel_slip_sigma_m_per_sqrt_m")


def test_the_prior_is_the_start_plus_the_offset_with_the_configured_sigmas():
    est = make_estimator({"type": "ekf", "initial_offset": [0.5, -0.25, 10.0], "initial_sigma_xy_m": 0.2,
                          "initial_sigma_phi_deg": 4.0}, None, {}, None, Belief(0.0, np.array([1.0, 2.0, 0.3])), "<t>")
    np.testing.assert_allclose(est.core.x, [1.5, 1.75, 0.3 + math.radians(10.0)], atol=1e-15)
    np.testing.assert_allclose(est.core.P, np.diag([0.04, 0.04, math.radians(4.0) ** 2]) + 1e-12 * np.eye(3),
                               rtol=1e-12, atol=0)
    b = est.belief(0.0)
    assert b.extra == {"diverged": False, "gate": {}}
    np.testing.assert_allclose(b.cov, est.core.P, atol=0)


# ---------------------------------------------------------------- gating rows and parts

def _kf_rows(est, z, rows, sigma=0.3):
    kf = LinearKalmanFilter(est.core.x.copy(), est.core.P.copy())
    C = np.eye(2, 3)[rows]
    kf.update(np.asarray(z)[rows], C, sigma ** 2 * np.eye(len(rows)))
    return kf


def test_row_gating_applies_the_rows_that_pass_their_own_chi_square():
    """gate: rows - each row against chi-square(1) at 0.99 (6.635): an x row 5 sigma off is
    dropped, the y row is applied alone (the linear update of that row) and both are counted."""
    est = _ekf(updates=[{"sensor": "gps", "gate": "rows"}])
    s = math.sqrt(est.core.P[0, 0] + 0.09)
    z = est.core.x[:2] + [5.0 * s, 0.5 * s]
    want = _kf_rows(est, z, [1])
    rep = est.update(Measurement("gps", 0.0, z, True, "m"))
    np.testing.assert_allclose(est.core.x, want.x, atol=1e-12)
    np.testing.assert_allclose(est.core.P, want.P, atol=1e-12)
    assert rep.sensor == "gps" and rep.accepted and rep.dim == 1 and est.gate.counts()["gps"] == {"accepted": 1, "rejected": 1}
    # both rows pass: the whole reading in one update, each row counted
    est = _ekf(updates=[{"sensor": "gps", "gate": "rows"}])
    z = est.core.x[:2] + [2.5 * s, -2.5 * s]                       # 6.25 < 6.635 each (NIS 12.5 > 9.21 whole)
    want = _kf_rows(est, z, [0, 1])
    rep = est.update(Measurement("gps", 0.0, z, True, "m"))
    np.testing.assert_allclose(est.core.x, want.x, atol=1e-12)
    assert rep.sensor == "gps" and rep.accepted and rep.dim == 2 and rep.nis == pytest.approx(12.5, rel=1e-9)
    assert est.gate.counts()["gps"] == {"accepted": 2, "rejected": 0}
    # none passes: nothing applied, the report says so with the whole reading's innovation
    est = _ekf(updates=[{"sensor": "gps", "gate": "rows"}])
    x = est.core.x.copy()
    z = x[:2] + [3.0 * s, -4.0 * s]
    rep = est.update(Measurement("gps", 0.0, z, True, "m"))
    assert rep.accepted is False and np.array_equal(est.core.x, x) and rep.nis == pytest.approx(25.0, rel=1e-9)
    assert rep.sensor == "gps" and rep.dim == 2 and isinstance(rep.dim, int)
    np.testing.assert_allclose(rep.innovation, z - x[:2], atol=1e-12)
    assert est.gate.counts()["gps"] == {"accepted": 0, "rejected": 2}


class _PartsSensor:
    """Each row of the reading a part of its own (a landmark scan's shape), gated one by one."""

    def observe(self, m, world):
        from wmr_sense.sensors.base import Observation

        z = np.asarray(m.value, dtype=float)
        return Observation([(z[:2], PositionModel(0.3)), (z[2:], HeadingModel(0.02))], gate_parts=True)


@pytest.mark.parametrize("bad", [None, "position", "heading", "both"])
def test_parts_are_gated_one_by_one_and_the_accepted_stacked(bad):
    est = _ekf()
    est.sensors["parts"] = est.assumed["parts"] = _PartsSensor()
    est.entries["parts"] = est.entries["gps"].model_copy(update={"sensor": "parts"})
    x, P = est.core.x.copy(), est.core.P.copy()
    sp, sh = math.sqrt(P[0, 0] + 0.09), math.sqrt(P[2, 2] + 0.02 ** 2)
    zp = x[:2] + ([8 * sp, 0.0] if bad in ("position", "both") else [0.5 * sp, -0.3 * sp])
    zh = x[2] + (6 * sh if bad in ("heading", "both") else 0.4 * sh)
    rep = est.update(Measurement("parts", 0.0, np.array([*zp, zh]), True, "m"))
    rows = {None: [0, 1, 2], "position": [2], "heading": [0, 1], "both": []}[bad]
    kf = LinearKalmanFilter(x, P)
    if rows:
        kf.update(np.array([*zp, zh])[rows], np.eye(3)[rows], np.diag([0.09, 0.09, 0.02 ** 2])[np.ix_(rows, rows)])
    np.testing.assert_allclose(est.core.x, kf.x, atol=1e-12)
    np.testing.assert_allclose(est.core.P, kf.P, atol=1e-12)
    assert rep.accepted is bool(rows) and rep.dim == len(rows)
    counts = est.gate.counts()["parts"]
    assert counts == {"accepted": {None: 2, "position": 1, "heading": 1, "both": 0}[bad],
                      "rejected": {None: 0, "position": 1, "heading": 1, "both": 2}[bad]}


# ---------------------------------------------------------------- the divergence guard

@pytest.mark.filterwarnings("ignore::RuntimeWarning")
def test_a_step_that_breaks_the_state_is_undone_and_reported_at_most_twenty_times():
    est = _ekf()
    x, P = est.core.x.copy(), est.core.P.copy()
    for k in range(25):
        est.update(Measurement("enc", 0.1 * (k + 1), np.array([np.inf, 0.0, 0.0]), True, "m"))
    assert np.array_equal(est.core.x, x) and np.array_equal(est.core.P, P)
    assert est.diverged and len(est.events) == 20 and est.belief(3.0).extra["diverged"] is True
    e = est.events[0]
    assert e == {"time_s": 0.1, "kind": "divergence", "estimator": "ekf",
                 "message": "prediction gave a non-finite or non-positive-definite covariance"}


def test_a_non_finite_innovation_is_a_divergence_not_an_update():
    class Bad(PositionModel):
        def R(self, x=None):
            return np.diag([np.nan, 1.0])

    est = _ekf()
    x = est.core.x.copy()
    rep = est.apply_update("gps", x[:2] + 0.1, Bad(0.3), 0.5)
    assert rep.accepted is False and rep.dim == 2 and rep.nis is None and np.array_equal(est.core.x, x)
    assert rep.sensor == "gps"
    assert est.events[-1]["time_s"] == 0.5 and "non-finite innovation" in est.events[-1]["message"]


def test_an_innovation_that_cannot_be_computed_is_a_divergence():
    est = _ekf()
    est.sensors["gps"] = est.assumed["gps"] = StubSensor(_FlakyPosition(0.3, raise_at=1))
    x = est.core.x.copy()
    rep = est.update(Measurement("gps", 0.75, x[:2] + 0.1, True, "m"))
    assert (rep.sensor, rep.innovation, rep.nis, rep.accepted, rep.dim) == ("gps", None, None, False, 2)
    assert isinstance(rep.dim, int) and np.array_equal(est.core.x, x)
    assert est.events == [{"time_s": 0.75, "kind": "divergence", "estimator": "ekf",
                           "message": "gps innovation failed: no residual"}]


# ---------------------------------------------------------------- gyro errors as states

def _gyro_filter(states, kind="ekf", **gyro_spec):
    from wmr_sense.sensors.loader import sensor_from_dict

    gyro = sensor_from_dict("gyro", {"type": "gyro", "rate_hz": 100, **gyro_spec}, "<test>", "sensors.gyro")
    sensors = {"enc": StubEncoders(), "gyro": gyro, "compass": StubSensor(HeadingModel(0.02))}
    spec = {"type": kind, "updates": ["compass"], "process_noise": NOISE,
            "prediction": {"source": "encoders", "sensor": "enc", "gyro": "gyro", "gyro_states": states,
                           "gyro_sigma_rad_s": 0.01}}
    return make_estimator(spec, None, sensors, None, Belief(0.0, np.array([1.0, 2.0, 0.3])), "<test>")


GYRO = dict(bias_rad_s=0.002, turn_on_bias_sigma_rad_s=0.001, rrw_rad_s_per_sqrt_s=0.003, scale_factor=0.01,
            scale_factor_sigma=0.02)


@pytest.mark.parametrize("states", [["bias"], ["scale_factor"], ["bias", "scale_factor"], ["scale_factor", "bias"]])
def test_gyro_state_prediction_by_hand(states):
    """x = [pose, b?, s?] (bias first whatever the order given), the prior from the spec (b0,
    turn-on^2; s0, sigma_s^2); one prediction: dphi = (D - b T)/(1 + s), P = F P F^T + G Q_u G^T
    + Q_x with F, G by central differences of that model, Q_u's heading the gyro's variance and
    Q_x the time floors plus the bias's random walk K^2 dt (the scale factor is constant)."""
    est = _gyro_filter(states, **GYRO)
    has_b, has_s = "bias" in states, "scale_factor" in states
    n = 3 + has_b + has_s
    x0 = np.array([1.0, 2.0, 0.3] + [0.002] * has_b + [0.01] * has_s)
    var0 = [0.1 ** 2, 0.1 ** 2, math.radians(3.0) ** 2] + [0.001 ** 2] * has_b + [0.02 ** 2] * has_s
    np.testing.assert_allclose(est.core.x, x0, atol=0)
    np.testing.assert_allclose(est.core.P, np.diag(var0) + 1e-12 * np.eye(n), rtol=1e-12, atol=0)
    for t, w in ((0.0, 0.0), (0.05, 0.4), (0.1, 0.6)):
        est.update(Measurement("gyro", t, np.array([w]), True, "rad/s"))
    D, T = 0.4 * 0.05 + 0.6 * 0.05, 0.1
    inc = np.array([0.03, 0.001, 0.7])                  # the odometry's heading is not used

    def f(x, v):
        b = x[3] if has_b else 0.0
        s = x[3 + has_b] if has_s else 0.0
        out = x.copy()
        out[:3] = odometry_step(x[:3], (v[0], v[1], (v[2] - b * T) / (1 + s)))
        return out

    est.update(Measurement("enc", 0.1, inc, True, "m"))
    u = np.array([inc[0], inc[1], D])
    dphi = (D - 0.002 * has_b * T) / (1 + 0.01 * has_s)
    F = central_jacobian(lambda x: f(x, u), x0)
    G = central_jacobian(lambda v: f(x0, v), u)
    Qu = documented_increment_cov([inc[0], inc[1], dphi])
    Qu[2, 2] = 0.01 ** 2 * (0.05 ** 2 + 0.05 ** 2) + 0.003 ** 2 * 0.1 + 0.007 ** 2 * abs(dphi)
    Qx = np.zeros((n, n))
    Qx[:3, :3] = OdometryNoise(**NOISE).time_cov(0.1)
    if has_b:
        Qx[3, 3] = 0.003 ** 2 * 0.1
    P = F @ (np.diag(var0) + 1e-12 * np.eye(n)) @ F.T + G @ Qu @ G.T + Qx
    np.testing.assert_allclose(est.core.x, f(x0, u), atol=1e-14)
    assert est.core.x[2] == pytest.approx(0.3 + dphi, abs=1e-14)
    np.testing.assert_allclose(est.core.P, P, rtol=1e-6, atol=1e-14)
    b = est.belief(0.1)
    assert b.state.shape == (3,) and b.cov.shape == (3, 3)
    np.testing.assert_allclose(b.cov, est.core.P[:3, :3], atol=0)
    want = {}
    if has_b:
        want.update(bias_rad_s=est.core.x[3], bias_sigma_rad_s=math.sqrt(est.core.P[3, 3]))
    if has_s:
        want.update(scale_factor=est.core.x[n - 1], scale_factor_sigma=math.sqrt(est.core.P[n - 1, n - 1]))
    assert b.extra["gyro_errors"] == pytest.approx(want, rel=1e-15)
    # no gyro reading before the next increment: the pose moves by the odometry, the errors stay
    x1 = est.core.x.copy()
    est.update(Measurement("enc", 0.2, inc, True, "m"))
    np.testing.assert_allclose(est.core.x[:3], odometry_step(x1[:3], inc), atol=1e-14)
    np.testing.assert_allclose(est.core.x[3:], x1[3:], atol=0)


# ---------------------------------------------------------------- initialising from a beacon fix

BEACONS = np.array([[0.0, 0.0, 2.5], [10.0, 0.0, 3.0], [0.0, 10.0, 2.0], [10.0, 10.0, 2.8]])
TRUE_POSE = np.array([3.0, 4.0, 0.5])


class _BeaconWorld:
    """A world that carries the beacons' positions (as the shipped worlds do)."""

    def __init__(self, beacons):
        self.beacons = np.asarray(beacons, dtype=float)


def _beacon_filter(kind, prior, beacons=BEACONS, sigma_phi_deg=2.0):
    from wmr_sense.sensors.base import Observation
    from wmr_sense.sensors.beacons import BeaconBearingModel, BeaconRangeModel

    cls = BeaconRangeModel if kind == "ranges" else BeaconBearingModel
    model = cls(np.asarray(beacons, dtype=float), np.array([0.1, 0.05]), 0.3, 0.2, 4e-4)

    class Beacons:
        """Builds its model from the world it is handed: the filter must pass its own."""

        def observe(self, m, world):
            w = cls(world.beacons, np.array([0.1, 0.05]), 0.3, 0.2, 4e-4)
            return Observation([(np.asarray(m.value, dtype=float), w)])

    est = make_estimator({"type": "ekf", "initialize_from": "b", "initial_sigma_phi_deg": sigma_phi_deg}, None,
                         {"b": Beacons()}, _BeaconWorld(beacons), Belief(0.0, np.array(prior)), "<t>")
    return est, model


def test_a_range_fix_replaces_the_position_and_keeps_the_heading():
    """Sensor 0.3 m high, beacons at other heights: the horizontal ranges sqrt(r^2 - dz^2)
    trilaterate the sensor; the pose is that minus the lever arm at the prior heading; the
    position block is the fix's covariance, uncorrelated with the heading, whose variance stays."""
    from wmr_sense.estimators.trilateration import initial_pose_from_ranges

    est, model = _beacon_filter("ranges", [8.0, 1.0, 0.5])
    P_phi = est.core.P[2, 2]
    z = model.h(TRUE_POSE)
    z[1] = np.nan
    few = z.copy()
    few[2] = np.nan
    est.update(Measurement("b", 0.0, few, True, "m"))                   # two beacons: no fix
    assert est.core.x[0] == 8.0
    est.update(Measurement("b", 0.0, z, True, "m"))
    np.testing.assert_allclose(est.core.x, TRUE_POSE, atol=1e-9)
    ok = [0, 2, 3]
    horiz = np.sqrt(z[ok] ** 2 - (BEACONS[ok, 2] - 0.3) ** 2)
    sensor = TRUE_POSE[:2] + [0.1 * math.cos(0.5) - 0.05 * math.sin(0.5), 0.1 * math.sin(0.5) + 0.05 * math.cos(0.5)]
    _, cov = initial_pose_from_ranges(BEACONS[ok], horiz, 0.02)
    np.testing.assert_allclose(horiz, np.hypot(*(BEACONS[ok, :2] - sensor).T), atol=1e-12)
    P = np.zeros((3, 3))
    P[:2, :2] = cov[:2, :2]
    P[2, 2] = P_phi
    np.testing.assert_allclose(est.core.P, P + 1e-12 * np.eye(3), rtol=1e-6, atol=1e-15)
    est.update(Measurement("b", 0.1, model.h(TRUE_POSE + [1.0, 0.0, 0.0]), True, "m"))   # only the first fix
    np.testing.assert_allclose(est.core.x, TRUE_POSE, atol=1e-9)


def test_a_range_fix_with_a_beacon_overhead_and_no_heading_variance():
    """A beacon under a metre from the sensor (horizontal range 0.44 m, 0.6 m up): the horizontal
    range is sqrt(r^2 - dz^2) exactly, not floored; a prior with no heading variance keeps the
    covariance positive definite (the jitter is added, not subtracted)."""
    from wmr_sense.estimators.kalman import is_spd

    near = np.vstack([BEACONS[[0, 2, 3]], [[3.55, 4.3, 0.9]]])
    est, model = _beacon_filter("ranges", [8.0, 1.0, 0.5], beacons=near, sigma_phi_deg=0.0)
    z = model.h(TRUE_POSE)
    assert z[3] < 1.0
    est.update(Measurement("b", 0.0, z, True, "m"))
    np.testing.assert_allclose(est.core.x, TRUE_POSE, atol=1e-8)
    assert is_spd(est.core.P) and est.core.P[2, 2] > 0


def test_a_bearing_fix_replaces_the_whole_pose():
    from wmr_sense.estimators.trilateration import initial_pose_from_bearings

    est, model = _beacon_filter("bearings", [8.0, 1.0, 0.9])
    z = model.h(TRUE_POSE)
    est.update(Measurement("b", 0.0, z, True, "rad"))
    np.testing.assert_allclose(est.core.x, TRUE_POSE, atol=1e-8)
    sensor = TRUE_POSE[:2] + [0.1 * math.cos(0.5) - 0.05 * math.sin(0.5), 0.1 * math.sin(0.5) + 0.05 * math.cos(0.5)]
    pose, cov = initial_pose_from_bearings(BEACONS, z + 0.2, 0.02, np.array([*sensor, 0.5]))
    np.testing.assert_allclose(pose, [*sensor, 0.5], atol=1e-8)
    np.testing.assert_allclose(est.core.P[:2, :2], cov[:2, :2] + 1e-12 * np.eye(2), rtol=1e-6, atol=1e-15)
    assert est.core.P[2, 2] == pytest.approx(cov[2, 2] + 1e-12, rel=1e-6)
    from wmr_sense.estimators.kalman import is_spd
    assert is_spd(est.core.P) and np.isfinite(est.core.P).all()


# ---------------------------------------------------------------- range scans taken while moving

def _sweeping_laser_filter(yaw_deg=20.0, noise_over=None, **entry):
    """A 36-beam lidar whose scan takes 1.75 s, after 2 s of driving; the mount yaw is chosen so
    that no beam's hit lies within the differences' millimetre of an edge."""
    from wmr_sense.sensors.base import MountSpec
    from wmr_sense.sensors.loader import sensor_from_dict
    from wmr_sense.world import World

    data = {"type": "laser_scanner", "rate_hz": 1, "fov_deg": 360.0, "resolution_deg": 10.0, "max_range_m": 30.0,
            "mixed_pixels": False, "scan_period_s": 1.8, "noise": [{"type": "white", "sigma": 0.01}]}
    laser = sensor_from_dict("laser", data, "laser", "", MountSpec(xyz=(0.1, 0.05, 2.2), rpy_deg=(0.0, 0.0, yaw_deg)))
    world = World.load("calibration")
    noise = {**NOISE, "wheel_slip_sigma_m_per_sqrt_m": 0.004, **(noise_over or {})}
    est = make_estimator({"type": "ekf", "prediction": {"source": "encoders", "sensor": "enc"},
                          "updates": [{"sensor": "laser", **entry}], "gate_probability": None,
                          "initial_sigma_xy_m": 0.02, "initial_sigma_phi_deg": 1.0, "process_noise": noise},
                         _robot(), {"enc": StubEncoders(), "laser": laser}, world,
                         Belief(0.0, np.array([0.3, 0.2, 0.4])), "<t>")
    twist = np.array([0.2, 0.0, 0.3])
    for k in range(1, 21):                                  # 2 s of 0.2 m/s, 0.3 rad/s in 0.1 s increments
        est.update(Measurement("enc", 0.1 * k, twist * 0.1, True, "m"))
    return est, laser, world, twist, OdometryNoise(**noise)


def _fd_grad(fun, v, eps=1e-3):
    """Central differences; the ray cast's ranges are float32, so the step is a millimetre."""
    return np.array([(fun(v + e) - fun(v - e)) / (2 * eps) for e in np.eye(len(v)) * eps])


ONLY = dict(slip_sigma_m_per_sqrt_m=0.0, lateral_sigma_m_per_sqrt_m=0.0, turn_sigma_rad_per_sqrt_rad=0.0,
            drift_sigma_rad_per_sqrt_m=0.0, wheel_slip_sigma_m_per_sqrt_m=0.0)


@pytest.mark.parametrize("noise_over", [None, {**ONLY, "lateral_sigma_m_per_sqrt_m": 0.05},
                                        {**ONLY, "slip_sigma_m_per_sqrt_m": 0.05}, {**ONLY, "turn_sigma_rad_per_sqrt_rad": 0.05},
                                        {**ONLY, "wheel_slip_sigma_m_per_sqrt_m": 0.01}],
                         ids=["all", "lateral", "slip", "turn", "wheels"])
def test_each_beams_extra_variance_is_its_odometrys_through_the_range_gradient(noise_over):
    """A beam cast from x (+) delta_k is known only to the odometry noise of delta_k: its extra
    range variance is g^T Q(delta_k) g, g = d r_k / d delta_k by central differences of the moved
    beam, Q the process noise of that increment (wheel slip included, with its cross term); each
    term also alone."""
    est, laser, world, twist, noise = _sweeping_laser_filter(noise_over=noise_over)
    model = laser.measurement_model(world)
    x = est.core.x.copy()
    deltas = est.track.deltas(2.0 + model.time_offsets, twist)
    moved = model.moved(deltas)
    var = est._beam_pose_variance(moved, deltas)
    robot = _robot()
    checked = 0
    for k in range(model.dim):                 # the axis-aligned walls and the oblique wall and pillar
        def r_k(d, k=k):
            D = deltas.copy()
            D[k] = d
            return model.moved(D).h(x)[k]

        g, g2 = _fd_grad(r_k, deltas[k]), _fd_grad(r_k, deltas[k], eps=2e-3)
        if np.abs(g - g2).max() > 1e-3 * max(1.0, np.abs(g).max()):
            continue                          # a facet edge within the step: the differences disagree
        want = g @ noise.increment_cov(deltas[k], half_track=robot.half_track) @ g
        assert var[k] == pytest.approx(want, rel=3e-3, abs=3e-3 * var.max())   # float32 ranges
        checked += want > 1e-8
    assert checked >= 20


@pytest.mark.parametrize("entry, rows", [({"gate": "reading"}, np.arange(36)), ({"gate": "reading", "max_beams": 12},
                                                                                  np.arange(0, 36, 3)),
                                         ({}, np.arange(36)), ({"beam_timing": "reading", "gate": "reading"}, None)])
def test_a_sweeping_scan_is_one_update_of_its_beams_from_their_own_poses(entry, rows):
    """The scan's update is the linear Kalman update with each beam's range predicted from the pose
    the odometry says it was taken at, H by central differences of those ranges in the state, and R
    the range noise plus each beam's odometry variance (beam_timing: reading - all from the state)."""
    per_beam = rows is not None
    est, laser, world, twist, noise = _sweeping_laser_filter(20.0 if per_beam else 26.0, **entry)
    model = laser.measurement_model(world)
    x, P = est.core.x.copy(), est.core.P.copy()
    rows = np.arange(36) if rows is None else rows
    deltas = est.track.deltas(2.0 + model.time_offsets, twist) if per_beam else np.zeros((36, 3))
    moved = model.moved(deltas)
    h = lambda s: moved.h(s)[rows]                       # noqa: E731
    full = moved.h(x) + 0.004 * np.cos(np.arange(36))      # every beam reads (thinned-out ones are dropped)
    zhat, z = h(x), full[rows]
    H = _fd_grad(h, x).T
    var = est._beam_pose_variance(moved, deltas)[rows] if per_beam else 0.0
    R = np.diag(0.01 ** 2 + var + np.zeros(len(rows)))
    K = P @ H.T @ np.linalg.inv(H @ P @ H.T + R)
    want_x = x + K @ (z - zhat)
    want_P = (np.eye(3) - K @ H) @ P
    rep = est.update(Measurement("laser", 2.0, full, True, "m", {"beam_valid": np.ones(36, bool)}))
    assert rep.accepted and rep.dim == len(rows)
    np.testing.assert_allclose(est.core.x, want_x, atol=2e-6)
    np.testing.assert_allclose(est.core.P, want_P, rtol=2e-3, atol=1e-9)


def test_a_steered_drives_belief_carries_the_encoders_steering_angle():
    """A car's state is (x, y, phi, psi): the pose from the filter, psi the steering angle the
    last valid encoder reading reported (an invalid one changes nothing)."""
    car = _robot("car")
    assert car.steered and len(car.state_names) == 4
    est = make_estimator({"type": "ekf", "prediction": {"source": "encoders", "sensor": "enc"}, "process_noise": NOISE},
                         car, {"enc": StubEncoders()}, None, Belief(0.0, np.array([1.0, 2.0, 0.3, 0.05])), "<t>")
    assert est.belief(0.0).state[3] == 0.05
    est.update(Measurement("enc", 0.1, np.array([0.01, 0.0, 0.002]), True, "m", {"steer_angle_rad": 0.2}))
    est.update(Measurement("enc", 0.2, np.array([np.nan] * 3), False, "m", {"steer_angle_rad": -0.4}))
    b = est.belief(0.2)
    assert b.state.shape == (4,) and b.state[3] == 0.2
    np.testing.assert_allclose(b.state[:3], odometry_step([1.0, 2.0, 0.3], [0.01, 0.0, 0.002]), atol=1e-15)


def test_the_slip_lever_defaults_to_the_robots_half_track():
    from wmr_sense.errors import ConfigError

    robot = _robot()
    pred = {"source": "encoders", "sensor": "enc", "gyro": "gyro", "gyro_sigma_rad_s": 0.01}
    noise = {**NOISE, "slip_detection_sigma": 3.0}
    filters = []
    for odo_dphi in (0.3, 0.0):
        est = make_estimator({"type": "ekf", "prediction": pred, "process_noise": noise}, robot,
                             {"enc": StubEncoders(), "gyro": StubSensor()}, None, Belief(0.0, np.array([1.0, 2.0, 0.3])),
                             "<t>")
        for t in (0.0, 0.1):
            est.update(Measurement("gyro", t, np.array([0.0]), True, "rad/s"))
        est.update(Measurement("enc", 0.1, np.array([0.05, 0.0, odo_dphi]), True, "m"))
        filters.append(est)
    slipped, ref = filters
    assert slipped.slips_detected == 1
    extra = (robot.half_track * 0.3) ** 2
    assert slipped.core.P[0, 0] - ref.core.P[0, 0] == pytest.approx(extra * math.cos(0.3) ** 2, rel=1e-6)
    assert slipped.core.P[1, 1] - ref.core.P[1, 1] == pytest.approx(extra * math.sin(0.3) ** 2, rel=1e-6)
    lone = make_estimator({"type": "ekf", "prediction": pred, "process_noise": noise}, None,
                          {"enc": StubEncoders(), "gyro": StubSensor()}, None, Belief(0.0, np.zeros(3)), "f.yaml", "est")
    for t in (0.0, 0.1):
        lone.update(Measurement("gyro", t, np.array([0.0]), True, "rad/s"))
    with pytest.raises(ConfigError, match="half track") as e:
        lone.update(Measurement("enc", 0.1, np.array([0.05, 0.0, 0.0]), True, "m"))
    assert (e.value.file, e.value.field) == ("f.yaml", "est.process_noise.slip_lever_m")


def test_only_a_beacon_reading_initialises_the_filter():
    from wmr_sense.estimators.models import LinearMeasurementModel

    pose_fix = LinearMeasurementModel(np.eye(3), 0.01 * np.eye(3))       # three rows, but not beacons
    est = make_estimator({"type": "ekf", "initialize_from": "gps", "updates": ["gps"]}, None,
                         {"gps": StubSensor(pose_fix)}, None, Belief(0.0, np.array([1.0, 2.0, 0.3])), "<t>")
    x0, P0 = est.core.x.copy(), est.core.P.copy()
    z = np.array([1.1, 2.1, 0.32])
    rep = est.update(Measurement("gps", 0.0, z, True, "m"))          # not a beacon model: an ordinary update
    kf = LinearKalmanFilter(x0, P0)
    kf.update(z, np.eye(3), 0.01 * np.eye(3))
    assert rep.accepted and not est._initialized
    np.testing.assert_allclose(est.core.x, kf.x, atol=1e-12)


def test_the_fix_uses_the_model_the_filter_assumes():
    """A beacon sensor that is also an update with an assumed lever arm: the fix is taken through
    the assumed model (sensor position from the ranges, minus the assumed lever)."""
    from wmr_sense.sensors.base import Observation
    from wmr_sense.sensors.beacons import BeaconRangeModel

    true_model = BeaconRangeModel(BEACONS, np.array([0.1, 0.05]), 0.3, 0.0, 4e-4)
    assumed_model = BeaconRangeModel(BEACONS, np.array([0.3, -0.1]), 0.3, 0.0, 4e-4)

    class Beacons:
        def __init__(self, model):
            self.model = model

        def observe(self, m, world):
            return Observation([(np.asarray(m.value, dtype=float), self.model)])

        def assuming(self, fields, file, where):
            return Beacons(assumed_model)

    est = make_estimator({"type": "ekf", "initialize_from": "b", "gate_probability": None,
                          "updates": [{"sensor": "b", "assumed": {"mount": {"xyz": [0.3, -0.1, 0.3]}}}]}, None,
                         {"b": Beacons(true_model)}, None, Belief(0.0, np.array([8.0, 1.0, 0.5])), "<t>")
    est.update(Measurement("b", 0.0, true_model.h(TRUE_POSE), True, "m"))
    rot = np.array([[math.cos(0.5), -math.sin(0.5)], [math.sin(0.5), math.cos(0.5)]])
    want = TRUE_POSE[:2] + rot @ ([0.1, 0.05] - np.array([0.3, -0.1]))
    np.testing.assert_allclose(est.core.x[:2], want, atol=1e-7)
    from wmr_sense.estimators.kalman import is_spd
    assert is_spd(est.core.P)


@pytest.mark.parametrize("beacons, pose, lever", [
    ([[-4.642, 3.128, 2.5], [-1.632, 1.666, 2.5], [4.006, -2.484, 2.5]], [7.895, -7.394, -2.312], [0.5, 0.5]),
    ([[0.552, 4.537, 2.5], [-4.177, -1.894, 2.5], [-0.74, 3.27, 2.5]], [2.451, 4.875, -2.386], [1.0, 0.0]),
])
def test_a_bearing_fix_starts_from_the_priors_sensor_position(beacons, pose, lever):
    """Three nearly collinear beacons: Gauss-Newton from the beacons' centroid does not reach the
    fix, so it must start from the prior's sensor position (pose plus the lever arm at the prior
    heading); with the prior at the true pose the fix is exact."""
    from wmr_sense.estimators.trilateration import bearing_residuals, triangulate_gauss_newton
    from wmr_sense.sensors.base import Observation
    from wmr_sense.sensors.beacons import BeaconBearingModel

    B, x = np.array(beacons), np.array(pose)
    model = BeaconBearingModel(B, np.array(lever), 0.3, 0.0, 1e-6)
    z = model.h(x)
    c = np.array([*B[:, :2].mean(axis=0), x[2]])
    try:
        from_centroid = triangulate_gauss_newton(B, z, c)[0]
        assert np.sum(bearing_residuals(from_centroid, B, z) ** 2) > 1e-6
    except Exception:
        pass                                      # (or it fails outright)

    class Beacons:
        def observe(self, m, world):
            return Observation([(np.asarray(m.value, dtype=float), model)])

    est = make_estimator({"type": "ekf", "initialize_from": "b"}, None, {"b": Beacons()}, None, Belief(0.0, x.copy()),
                         "<t>")
    est.update(Measurement("b", 0.0, z, True, "rad"))
    assert est._initialized
    np.testing.assert_allclose(est.core.x, x, atol=1e-6)


class _FlakyHeading(HeadingModel):
    """A heading model whose residual turns NaN from its ``bad_from``-th call on (a correction
    that breaks the state after the innovation was fine); ``raise_at`` instead makes the
    innovation itself fail on that call."""

    def __init__(self, sigma, bad_from=None, raise_at=None):
        super().__init__(sigma)
        self.calls, self.bad_from, self.raise_at = 0, bad_from, raise_at

    def residual(self, z, zhat):
        self.calls += 1
        if self.raise_at == self.calls:
            raise ValueError("no residual")
        r = super().residual(z, zhat)
        return r * np.nan if self.bad_from is not None and self.calls >= self.bad_from else r


class _ListSensor:
    def __init__(self, models):
        self.models = models

    def observe(self, m, world):
        from wmr_sense.sensors.base import Observation

        z = np.asarray(m.value, dtype=float)
        return Observation([(z[i:i + 1], model) for i, model in enumerate(self.models)], gate_parts=True)


def _parts_filter(models):
    est = _ekf()
    est.sensors["parts"] = est.assumed["parts"] = _ListSensor(models)
    est.entries["parts"] = est.entries["gps"].model_copy(update={"sensor": "parts"})
    return est


def test_a_part_that_cannot_be_evaluated_is_skipped_not_the_rest():
    est = _parts_filter([_FlakyHeading(0.02, raise_at=1), HeadingModel(0.02), HeadingModel(0.04)])
    x, P = est.core.x.copy(), est.core.P.copy()
    z = np.array([x[2] + 0.01, x[2] + 0.02, x[2] - 0.01])
    rep = est.update(Measurement("parts", 0.7, z, True, "rad"))
    kf = LinearKalmanFilter(x, P)
    kf.update(z[1:], np.array([[0, 0, 1.0], [0, 0, 1.0]]), np.diag([0.02 ** 2, 0.04 ** 2]))
    np.testing.assert_allclose(est.core.x, kf.x, atol=1e-12)
    assert rep.sensor == "parts" and rep.accepted and rep.dim == 2


def test_reports_of_parts_name_their_sensor():
    est = _parts_filter([HeadingModel(0.02)])
    x = est.core.x.copy()
    assert est.update(Measurement("parts", 0.0, np.array([x[2] + 0.01]), True, "rad")).sensor == "parts"
    assert est.update(Measurement("parts", 0.0, np.array([x[2] + 3.0]), True, "rad")).sensor == "parts"   # rejected
    est = _parts_filter([HeadingModel(0.02), HeadingModel(0.03)])
    assert est.update(Measurement("parts", 0.0, np.array([x[2], x[2] + 0.01]), True, "rad")).sensor == "parts"
    assert est.gate.counts()["parts"] == {"accepted": 2, "rejected": 0}


@pytest.mark.parametrize("n_parts, bad_from", [(1, 2), (2, 3)])
def test_a_correction_that_breaks_the_state_is_undone_at_the_readings_time(n_parts, bad_from):
    """The parts gate fine, then the correction makes the state non-finite: it is undone and the
    divergence is stamped with the reading's time (one part: its innovation is reused; two:
    stacked, the innovation computed again)."""
    models = [_FlakyHeading(0.02, bad_from=bad_from) for _ in range(n_parts)]
    est = _parts_filter(models)
    x, P = est.core.x.copy(), est.core.P.copy()
    est.update(Measurement("parts", 1.25, np.full(n_parts, x[2] + 0.01), True, "rad"))
    assert np.array_equal(est.core.x, x) and np.array_equal(est.core.P, P)
    assert [e["time_s"] for e in est.events] == [1.25] and est.diverged


def test_padded_motion_takes_an_integer_state():
    from wmr_sense.estimators.motion import OdometryMotion, PaddedMotion

    padded = PaddedMotion(OdometryMotion(), 5)
    u = np.array([0.3, 0.1, 0.2])
    got = padded.f(np.array([1, 2, 0, 3, 4]), u)
    np.testing.assert_allclose(got, [*odometry_step([1.0, 2.0, 0.0], u), 3.0, 4.0], atol=1e-15)
    F, G = padded.jacobians(np.array([1, 2, 0, 3, 4]), u)
    np.testing.assert_allclose(F[:3, :3], central_jacobian(lambda v: odometry_step(v, u), np.array([1.0, 2.0, 0.0])),
                               atol=1e-8)


def test_each_motion_models_angle_flags_are_the_components_it_wraps():
    """``angular`` flags the state's angles: the components the model's f wraps into (-pi, pi]
    (the heading), and not the ones it leaves as they are (the gyro's bias and scale factor,
    whatever their size)."""
    from wmr_sense.estimators.motion import GyroErrorMotion, LinearMotion, OdometryMotion, PaddedMotion

    linear = LinearMotion(np.eye(4), np.eye(4, 2))          # x' = x + B u: nothing wraps
    out = linear.f(np.full(4, 3.1), np.array([1.0, 1.0]))
    assert tuple(linear.angular) == (False,) * 4 and out[0] > math.pi
    for motion, u in ((OdometryMotion(), [0.1, 0.0, 0.2]), (PaddedMotion(OdometryMotion(), 5), [0.1, 0.0, 0.2]),
                      (GyroErrorMotion(True, True), [0.1, 0.0, 1.0, 0.0]), (GyroErrorMotion(False, True), [0.1, 0.0, 1.0, 0.0]),
                      (GyroErrorMotion(True, False), [0.1, 0.0, 1.0, 0.0])):
        n = getattr(motion, "n", 3)
        x = np.full(n, 3.1)
        x[3:] = [4.0, 0.0][:n - 3] if n == 5 else [4.0]
        out = motion.f(x, np.array(u))
        wrapped = tuple(bool(abs(out[i] - x[i]) > math.pi) for i in range(n))
        assert tuple(motion.angular) == wrapped == (False, False, True) + (False,) * (n - 3)


def test_gyro_state_refusals_name_the_file_and_field(tmp_path):
    from wmr_sense.config import PROJECT_ROOT
    from wmr_sense.errors import ConfigError
    from wmr_sense.sensors.loader import load_sensor_file

    gyro = load_sensor_file(PROJECT_ROOT / "sensors" / "gyro_mems.yaml", "gyro")
    pred = {"source": "encoders", "sensor": "enc", "gyro": "gyro", "gyro_states": ["bias"]}
    with pytest.raises(ConfigError, match="does not estimate gyro errors") as e:
        make_estimator({"type": "pf", "prediction": pred, "particles": 50}, None, {"enc": StubEncoders(), "gyro": gyro},
                       None, Belief(0.0, np.zeros(3)), "f.yaml", "est")
    assert (e.value.file, e.value.field) == ("f.yaml", "est.prediction.gyro_states")
    with pytest.raises(ConfigError, match="is not a gyro") as e:
        make_estimator({"type": "ekf", "prediction": pred}, None, {"enc": StubEncoders(), "gyro": StubSensor()},
                       None, Belief(0.0, np.zeros(3)), "f.yaml", "est")
    assert (e.value.file, e.value.field) == ("f.yaml", "est.prediction.gyro_states")


def test_a_gyro_without_a_model_needs_its_sigma():
    from wmr_sense.errors import ConfigError

    est = make_estimator({"type": "ekf", "prediction": {"source": "encoders", "sensor": "enc", "gyro": "gyro"}}, None,
                         {"enc": StubEncoders(), "gyro": StubSensor()}, None, Belief(0.0, np.zeros(3)), "f.yaml", "est")
    est.update(Measurement("gyro", 0.0, np.array([0.1]), True, "rad/s"))       # the first only starts the clock
    with pytest.raises(ConfigError, match="'gyro' has no measurement model: give gyro_sigma_rad_s") as e:
        est.update(Measurement("gyro", 0.1, np.array([0.1]), True, "rad/s"))
    assert (e.value.file, e.value.field) == ("f.yaml", "est.prediction.gyro_sigma_rad_s")


def test_gyro_error_motion_takes_an_integer_state():
    from wmr_sense.estimators.motion import GyroErrorMotion

    motion = GyroErrorMotion(True, True)
    u = np.array([0.3, 0.1, 0.5, 0.2])
    got = motion.f(np.array([1, 2, 0, 1, 0]), u)
    dphi = (0.5 - 1.0 * 0.2) / 1.0
    np.testing.assert_allclose(got, [*odometry_step([1.0, 2.0, 0.0], [0.3, 0.1, dphi]), 1.0, 0.0], atol=1e-15)


def test_gyro_prior_adds_the_random_walk_and_the_gauss_markov_intensity():
    """bias_walk = K^2 + 2 sigma_GM^2 / tau_GM (no flicker here); bias_var = turn-on^2 + sigma_GM^2."""
    from wmr_sense.estimators.motion import GyroErrorPrior
    from wmr_sense.sensors.gyro import GyroSpec

    spec = GyroSpec(type="gyro", bias_rad_s=-0.001, turn_on_bias_sigma_rad_s=0.002, rrw_rad_s_per_sqrt_s=3e-4,
                    gauss_markov_sigma_rad_s=5e-4, gauss_markov_tau_s=20.0, scale_factor=0.02, scale_factor_sigma=0.003)
    prior = GyroErrorPrior.of(spec)
    assert prior.bias == -0.001 and prior.scale == 0.02
    assert prior.bias_var == pytest.approx(0.002 ** 2 + 5e-4 ** 2, rel=1e-14)
    assert prior.bias_walk_var_per_s == pytest.approx(3e-4 ** 2 + 2 * 5e-4 ** 2 / 20.0, rel=1e-14)
    assert prior.scale_var == pytest.approx(0.003 ** 2, rel=1e-14)
    plain = GyroErrorPrior.of(GyroSpec(type="gyro", rrw_rad_s_per_sqrt_s=3e-4))
    assert (plain.bias_var, plain.bias_walk_var_per_s) == (0.0, pytest.approx(9e-8, rel=1e-14))


def test_a_wrong_gyro_assumed_field_names_its_place():
    from wmr_sense.config import PROJECT_ROOT
    from wmr_sense.errors import ConfigError
    from wmr_sense.sensors.loader import load_sensor_file

    gyro = load_sensor_file(PROJECT_ROOT / "sensors" / "gyro_mems.yaml", "gyro")
    pred = {"source": "encoders", "sensor": "enc", "gyro": "gyro", "gyro_states": ["bias"],
            "gyro_assumed": {"turn_on_bias_sigma_rad_s": -1.0}}
    with pytest.raises(ConfigError) as e:
        make_estimator({"type": "ekf", "prediction": pred}, None, {"enc": StubEncoders(), "gyro": gyro}, None,
                       Belief(0.0, np.zeros(3)), "f.yaml", "est")
    assert e.value.file == "f.yaml" and e.value.field == "est.prediction.gyro_assumed.turn_on_bias_sigma_rad_s"


class _FlakyPosition(PositionModel):
    """A position model whose residual raises on its ``raise_at``-th call."""

    def __init__(self, sigma, raise_at):
        super().__init__(sigma)
        self.calls, self.raise_at = 0, raise_at

    def residual(self, z, zhat):
        self.calls += 1
        if self.calls == self.raise_at:
            raise ValueError("no residual")
        return super().residual(z, zhat)


def test_rows_that_cannot_be_gated_one_by_one_are_gated_as_a_reading():
    """The row-wise innovation fails: the reading goes through the whole-reading gate instead
    (one gate count) and, accepted, is the linear update of both rows."""
    est = _ekf(updates=[{"sensor": "gps", "gate": "rows"}])
    est.sensors["gps"] = est.assumed["gps"] = StubSensor(_FlakyPosition(0.3, raise_at=1))
    x, P = est.core.x.copy(), est.core.P.copy()
    z = x[:2] + [0.05, -0.04]
    rep = est.update(Measurement("gps", 0.4, z, True, "m"))
    kf = LinearKalmanFilter(x, P)
    kf.update(z, np.eye(2, 3), 0.09 * np.eye(2))
    np.testing.assert_allclose(est.core.x, kf.x, atol=1e-12)
    assert rep.sensor == "gps" and rep.accepted and rep.dim == 2
    assert est.gate.counts()["gps"] == {"accepted": 1, "rejected": 0}


@pytest.mark.parametrize("gate, offsets", [("rows", [0.05, -0.04]), ("rows", [0.05, 9.0]), ("reading", [0.05, -0.04]),
                                           ("rows-fallback", [0.05, -0.04])])
def test_a_failed_correction_is_stamped_with_the_readings_time(gate, offsets, monkeypatch):
    est = _ekf(updates=[{"sensor": "gps", "gate": gate.split("-")[0]}])
    if gate == "rows-fallback":
        est.sensors["gps"] = est.assumed["gps"] = StubSensor(_FlakyPosition(0.3, raise_at=1))
    x, P = est.core.x.copy(), est.core.P.copy()

    def broken(z, model, inn):
        raise ValueError("the correction failed")

    monkeypatch.setattr(est.core, "correct", broken)
    s = math.sqrt(P[0, 0] + 0.09)
    rep = est.update(Measurement("gps", 2.5, x[:2] + np.array(offsets) * s, True, "m"))
    assert rep.sensor == "gps" and np.array_equal(est.core.x, x)
    assert [e["time_s"] for e in est.events] == [2.5] and "gps update" in est.events[0]["message"]


def test_tick_odometry_of_a_car_uses_the_steering_angle_it_reports():
    """Rear-wheel encoders with the steering encoder's angle psi: dl = (dl_1 + dl_2)/2 and
    (12.20) dphi = tan(psi) dl / D; without an angle the wheel difference (dl_2 - dl_1)/(2a)."""
    from wmr_sense.estimators.localization import TickOdometry

    car = _robot("car")
    r, D, a = car.wheel_radius, car.wheelbase, car.half_track
    for steer in (0.2, None):
        odo = TickOdometry()
        extra = {"counts_per_rev": 400} if steer is None else {"counts_per_rev": 400, "steer_angle_rad": steer}
        odo.increment(Measurement("enc", 0.0, np.array([100.0, 100.0]), True, "count", extra=extra), car)
        inc = odo.increment(Measurement("enc", 0.1, np.array([140.0, 120.0]), True, "count", extra=extra), car)
        dl_0, dl_1 = r * 2 * math.pi * 40 / 400, r * 2 * math.pi * 20 / 400
        dl = 0.5 * (dl_0 + dl_1)
        want_dphi = math.tan(steer) * dl / D if steer is not None else (dl_0 - dl_1) / (2 * a)
        np.testing.assert_allclose(inc, [dl, 0.0, want_dphi], rtol=1e-12, atol=1e-15)


def test_edge_jump_drops_the_beams_beside_a_jump_of_the_predicted_scan():
    """edge_jump_m: the beams whose predicted range (at the state) differs from a neighbour's by
    more than the jump are left out; the rest is the linear update from the beams' own poses."""
    est, laser, world, twist, noise = _sweeping_laser_filter(20.0, gate="reading", edge_jump_m=0.5)
    model = laser.measurement_model(world)
    x, P = est.core.x.copy(), est.core.P.copy()
    r = model.h(x)
    jump = np.abs(np.diff(r)) > 0.5
    near = np.r_[jump, False] | np.r_[False, jump]
    rows = np.flatnonzero(~near)
    assert 5 < rows.size < 34
    deltas = est.track.deltas(2.0 + model.time_offsets, twist)
    moved = model.moved(deltas)
    full = moved.h(x) + 0.004 * np.cos(np.arange(36))
    H = _fd_grad(lambda s: moved.h(s)[rows], x).T
    R = np.diag(0.01 ** 2 + est._beam_pose_variance(moved, deltas)[rows])
    K = P @ H.T @ np.linalg.inv(H @ P @ H.T + R)
    rep = est.update(Measurement("laser", 2.0, full, True, "m", {"beam_valid": np.ones(36, bool)}))
    assert rep.dim == rows.size
    np.testing.assert_allclose(est.core.x, x + K @ (full[rows] - moved.h(x)[rows]), atol=2e-6)


def test_a_scan_with_one_usable_beam_still_updates():
    est, laser, world, twist, noise = _sweeping_laser_filter(20.0)
    valid = np.zeros(36, bool)
    valid[7] = True
    model = laser.measurement_model(world)
    z = model.h(est.core.x)
    x = est.core.x.copy()
    rep = est.update(Measurement("laser", 2.0, z + 0.01, True, "m", {"beam_valid": valid}))
    assert rep is not None and rep.dim == 1 and not np.array_equal(est.core.x, x)
    assert est.update(Measurement("laser", 2.0, z, True, "m", {"beam_valid": np.zeros(36, bool)})) is None


def test_a_failed_scan_correction_is_stamped_with_the_scans_time(monkeypatch):
    est, laser, world, twist, noise = _sweeping_laser_filter(20.0)
    z = laser.measurement_model(world).h(est.core.x)

    def broken(z, model, inn):
        raise ValueError("the correction failed")

    monkeypatch.setattr(est.core, "correct", broken)
    est.update(Measurement("laser", 2.0, z, True, "m", {"beam_valid": np.ones(36, bool)}))
    assert [e["time_s"] for e in est.events] == [2.0]


def test_a_cars_command_prediction_turns_by_its_steering_angle():
    """source: command on a car: the increment is the twist of (v, psi_dot) at the state's
    steering angle psi, (v, 0, v tan(psi) / D) dt, with the pose from the filter."""
    car = _robot("car")
    est = make_estimator({"type": "ekf", "process_noise": NOISE}, car, {}, None,
                         Belief(0.0, np.array([1.0, 2.0, 0.3, 0.2])), "<t>")
    x0 = est.core.x.copy()
    est.predict(np.array([0.5, 0.1]), 0.02, 0.02)
    inc = np.array([0.5, 0.0, 0.5 * math.tan(0.2) / car.wheelbase]) * 0.02
    np.testing.assert_allclose(est.core.x, odometry_step(x0, inc), atol=1e-15)
    b = est.belief(0.02)
    assert b.state.shape == (4,) and b.state[3] == 0.2


def test_the_extrapolated_belief_with_wheel_slip_uses_the_robots_half_track():
    robot = _robot()
    noise = {**NOISE, "wheel_slip_sigma_m_per_sqrt_m": 0.004}
    est = make_estimator({"type": "ekf", "prediction": {"source": "encoders", "sensor": "enc"}, "process_noise": noise,
                          "extrapolate_belief": True}, robot, {"enc": StubEncoders()}, None,
                         Belief(0.0, np.array([1.0, 2.0, 0.3])), "<t>")
    inc = np.array([0.01, 0.0, 0.02])
    est.update(Measurement("enc", 0.1, inc, True, "m"))
    x, P = est.core.x.copy(), est.core.P.copy()
    got = est.belief(0.15)
    half = inc * 0.5
    F = central_jacobian(lambda v: odometry_step(v, half), x)
    G = central_jacobian(lambda v: odometry_step(x, v), half)
    Q = OdometryNoise(**noise).increment_cov(half, half_track=robot.half_track)
    np.testing.assert_allclose(got.cov, F @ P @ F.T + G @ Q @ G.T + OdometryNoise(**noise).time_cov(0.05),
                               rtol=1e-7, atol=1e-14)
    assert Q[0, 2] != 0.0


def test_a_dynamic_plants_belief_carries_the_estimated_twist():
    """A plant with velocity states (x, y, phi, v, omega): the belief fills them from the twist of
    the last increment (what a torque-level law reads)."""
    from wmr_sense.config import PROJECT_ROOT
    from wmr_sense.robots.loader import load_robot

    robot = load_robot(str(PROJECT_ROOT / "robots" / "ceiling_camera_robot.yaml"))
    assert tuple(robot.state_names[3:5]) == ("v", "omega")
    est = make_estimator({"type": "ekf", "prediction": {"source": "encoders", "sensor": "enc"}, "process_noise": NOISE},
                         robot, {"enc": StubEncoders()}, None, Belief(0.0, np.array([1.0, 2.0, 0.3, 0.0, 0.0])), "<t>")
    est.update(Measurement("enc", 0.1, np.array([0.03, 0.0, -0.02]), True, "m"))
    b = est.belief(0.1)
    np.testing.assert_allclose(b.state[3:5], [0.3, -0.2], rtol=1e-12)
    np.testing.assert_allclose(b.state[:3], est.core.x, atol=0)


def test_command_prediction_with_gyro_states_moves_the_pose_part_only():
    """source: command with the gyro's bias as a state and no gyro reading yet: the pose moves by
    the commanded twist, the bias keeps its prior mean."""
    from wmr_sense.config import PROJECT_ROOT
    from wmr_sense.sensors.loader import load_sensor_file

    gyro = load_sensor_file(PROJECT_ROOT / "sensors" / "gyro_mems.yaml", "gyro")
    est = make_estimator({"type": "ekf", "process_noise": NOISE, "prediction": {"gyro": "gyro", "gyro_states": ["bias"]}},
                         _robot(), {"gyro": gyro}, None, Belief(0.0, np.array([1.0, 2.0, 0.3])), "<t>")
    x0 = est.core.x.copy()
    est.predict(np.array([0.4, 0.2]), 0.05, 0.05)
    np.testing.assert_allclose(est.core.x[:3], odometry_step(x0[:3], [0.02, 0.0, 0.01]), atol=1e-15)
    assert est.core.x[3] == x0[3] and est.core.x.shape == (4,)


def test_the_track_keeps_the_knot_exactly_one_span_old_and_two_after_a_gap():
    track = OdometryTrack(1.0, span_s=0.5)
    track.add(1.5, [0.1, 0.0, 0.0])
    track.add(2.0, [0.1, 0.0, 0.0])                       # 1.5 = 2.0 - 0.5: not older than the span
    assert list(track.times) == [1.0, 1.5, 2.0]
    track.add(5.0, [0.1, 0.0, 0.0])                       # after a gap: the two newest knots remain
    assert list(track.times) == [2.0, 5.0] and len(track.knots) == 2
    twist = np.array([0.1, 0.0, 0.0])
    np.testing.assert_allclose(track.deltas([1.5], twist)[0], [-0.1 - 0.05, 0.0, 0.0], atol=1e-12)


def test_a_step_that_leaves_a_covariance_that_is_not_positive_definite_is_undone(monkeypatch):
    est = _ekf()
    x, P = est.core.x.copy(), est.core.P.copy()

    def bad(z, model, inn):
        est.core.x = est.core.x + 0.01                    # finite, but the covariance is not SPD
        est.core.P = -np.eye(3)

    monkeypatch.setattr(est.core, "correct", bad)
    est.update(Measurement("gps", 0.3, x[:2] + 0.01, True, "m"))
    assert np.array_equal(est.core.x, x) and np.array_equal(est.core.P, P)
    assert [e["time_s"] for e in est.events] == [0.3] and est.diverged


def test_a_steering_angle_reported_to_an_unsteered_drive_changes_nothing():
    for robot in (None, _robot()):
        est = make_estimator({"type": "ekf", "prediction": {"source": "encoders", "sensor": "enc"}}, robot,
                             {"enc": StubEncoders()}, None, Belief(0.0, np.array([1.0, 2.0, 0.3])), "<t>")
        est.update(Measurement("enc", 0.1, np.array([0.01, 0.0, 0.0]), True, "m", {"steer_angle_rad": 0.2}))
        assert est.belief(0.1).state.shape == (3,)


def test_the_track_spans_two_seconds_by_default():
    track = OdometryTrack(0.0)
    for t in (1.0, 2.0, 3.0, 4.0, 5.0):
        track.add(t, [0.1, 0.0, 0.0])
    assert list(track.times) == [2.0, 3.0, 4.0, 5.0]          # 2.0 is not older than 5.0 - 2 s


def test_a_wrong_assumed_field_of_an_update_names_its_file_and_place():
    from wmr_sense.config import PROJECT_ROOT
    from wmr_sense.errors import ConfigError
    from wmr_sense.sensors.loader import load_sensor_file

    compass = load_sensor_file(PROJECT_ROOT / "sensors" / "compass_digital.yaml", "compass")
    with pytest.raises(ConfigError) as e:
        make_estimator({"type": "ekf", "updates": ["gps", {"sensor": "compass", "assumed": {"noise_sigma_dg": 3.0}}]},
                       None, {"gps": StubSensor(PositionModel(0.3)), "compass": compass}, None,
                       Belief(0.0, np.zeros(3)), "f.yaml", "est")
    assert e.value.file == "f.yaml" and e.value.field.startswith("est.updates[1].assumed")
    assert "noise_sigma_dg" in str(e.value)


def test_an_integer_start_state_gives_a_float_belief():
    est = make_estimator({"type": "ekf", "prediction": {"source": "encoders", "sensor": "enc"}, "process_noise": NOISE},
                         None, {"enc": StubEncoders()}, None, Belief(0.0, np.array([1, 2, 0])), "<t>")
    est.update(Measurement("enc", 0.1, np.array([0.25, 0.0, 0.1]), True, "m"))
    b = est.belief(0.1)
    np.testing.assert_allclose(b.state, odometry_step([1.0, 2.0, 0.0], [0.25, 0.0, 0.1]), atol=1e-15)
