"""EKF and UKF: agreement with the linear KF, exact Jacobians, gating, divergence guard."""
import numpy as np
import pytest

from estimation_helpers import PositionModel, StubEncoders, StubSensor, toy_run
from wmr_sense.errors import ConfigError
from wmr_sense.estimators.base import make_estimator
from wmr_sense.estimators.ekf import EKFCore
from wmr_sense.estimators.kalman import LinearKalmanFilter, is_spd
from wmr_sense.estimators.models import LinearMeasurementModel
from wmr_sense.estimators.motion import LinearMotion
from wmr_sense.kinematics import odometry_jacobians, odometry_step
from wmr_sense.estimators.ukf import UKFCore
from wmr_sense.sensors.base import Measurement, Observation
from wmr_sense.belief import Belief


def test_linear_gaussian_kf_ekf_ukf_agree():
    rng = np.random.default_rng(1)
    n = 3
    A = np.eye(n) + 0.1 * rng.normal(size=(n, n))
    B = rng.normal(size=(n, 2))
    Qu = np.diag([0.2, 0.1])
    Qx = 0.01 * np.eye(n)
    C = rng.normal(size=(2, n))
    R = np.diag([0.3, 0.5])
    x0, P0 = rng.normal(size=n), np.eye(n)
    kf = LinearKalmanFilter(x0, P0)
    cores = [EKFCore(x0, P0, (False,) * n), UKFCore(x0, P0, (False,) * n, alpha=0.7)]
    motion, model = LinearMotion(A, B), LinearMeasurementModel(C, R)
    for _ in range(10):
        u, z = rng.normal(size=2), rng.normal(size=2)
        kf.predict(A, B @ Qu @ B.T + Qx, Bu=B, u=u)
        kf.update(z, C, R)
        for c in cores:
            c.predict(motion, u, Qu, Qx)
            c.correct(z, model, c.innovation(z, model))
    for c in cores:
        np.testing.assert_allclose(c.x, kf.x, rtol=1e-9, atol=1e-10)
        np.testing.assert_allclose(c.P, kf.P, rtol=1e-9, atol=1e-10)


@pytest.mark.parametrize("x,u", [([1.0, 2.0, 0.3], [0.1, 0.0, 0.05]), ([0, 0, 3.1], [0.2, -0.05, 0.4]),
                                 ([-4, 1, -2.0], [-0.1, 0.02, -0.3])])
def test_motion_jacobians_match_finite_differences(x, u):
    x, u = np.asarray(x, float), np.asarray(u, float)
    F, G = odometry_jacobians(x, u)
    eps = 1e-6
    for J, base, arg in ((F, x, 0), (G, u, 1)):
        num = np.zeros((3, 3))
        for i in range(3):
            d = np.zeros(3); d[i] = eps
            a, b = (x + d, u) if arg == 0 else (x, u + d)
            c, e = (x - d, u) if arg == 0 else (x, u - d)
            diff = odometry_step(a, b) - odometry_step(c, e)
            diff[2] = (diff[2] + np.pi) % (2 * np.pi) - np.pi
            num[:, i] = diff / (2 * eps)
        np.testing.assert_allclose(J, num, atol=1e-8)


def test_odometry_straight_line_and_circle():
    # dl1 = dl2 -> straight; many small (12.18) steps of a full turn close the circle
    x = odometry_step([0, 0, 0.5], [2.0, 0.0, 0.0])
    np.testing.assert_allclose(x, [2 * np.cos(0.5), 2 * np.sin(0.5), 0.5])
    x = np.zeros(3)
    n = 2000
    for _ in range(n):
        x = odometry_step(x, [2 * np.pi * 1.0 / n, 0.0, 2 * np.pi / n])
    np.testing.assert_allclose(x[:2], [0.0, 0.0], atol=1e-5)


def _localizer(kind, gate=0.99):
    sensors = {"enc": StubEncoders(), "gps": StubSensor(PositionModel(1.0))}
    spec = {"type": kind, "prediction": {"source": "encoders", "sensor": "enc"}, "updates": ["gps"],
            "gate_probability": gate}
    return make_estimator(spec, None, sensors, None, Belief(0.0, np.array([0.0, 0.0, 0.0])), "<test>")


@pytest.mark.parametrize("kind", ["ekf", "ukf"])
def test_gps_jump_of_50_m_is_rejected_and_counted(kind):
    rng = np.random.default_rng(3)
    est = _localizer(kind)
    truth = np.zeros(3)
    jumped = None
    for k in range(1, 301):
        t = 0.1 * k
        inc = np.array([0.05, 0.0, 0.01])
        truth = odometry_step(truth, inc)
        est.update(Measurement("enc", t, inc, True, "m"))
        if k % 10 == 0:
            z = truth[:2] + rng.normal(size=2)
            if k == 200:
                z = z + [50.0, 0.0]
                before = est.belief(t).state.copy()
            rep = est.update(Measurement("gps", t, z, True, "m"))
            if k == 200:
                jumped = rep
                np.testing.assert_array_equal(est.belief(t).state, before)   # not applied
    assert jumped is not None and not jumped.accepted and jumped.nis > 1000 and jumped.dim == 2
    counts = est.gate.counts()["gps"]
    assert counts["rejected"] >= 1 and counts["accepted"] >= 27
    assert np.hypot(*(est.belief(30.0).state[:2] - truth[:2])) < 2.0


def test_gate_threshold_is_chi_square_of_measurement_dimension():
    from wmr_sense.estimators.gating import NISGate
    g = NISGate(0.95)
    assert g.threshold(1) == pytest.approx(3.841, abs=1e-3) and g.threshold(2) == pytest.approx(5.991, abs=1e-3)
    assert g.check("s", 1.0, 1) and not g.check("s", 9.0, 1)   # 1 sigma accepted, 3 sigma rejected
    assert g.counts() == {"s": {"accepted": 1, "rejected": 1}}


@pytest.mark.parametrize("kind", ["ekf", "ukf"])
def test_nan_covariance_is_reported_not_propagated(kind):
    est = _localizer(kind)
    est.update(Measurement("enc", 0.1, [0.1, 0.0, 0.0], True, "m"))
    good = est.belief(0.1)

    class Broken(PositionModel):
        def R(self, x=None):
            return np.full((2, 2), np.nan)
    rep = est.apply_update("gps", np.array([0.1, 0.0]), Broken(1.0), 0.2)
    assert not rep.accepted or est.diverged
    b = est.belief(0.2)
    assert np.all(np.isfinite(b.state)) and is_spd(b.cov)
    np.testing.assert_allclose(b.state, good.state)
    assert est.diverged and est.events[0]["kind"] == "divergence"
    est.update(Measurement("enc", 0.3, [np.nan, 0.0, 0.0], True, "m"))   # a NaN increment
    assert np.all(np.isfinite(est.belief(0.3).state)) and len(est.events) == 2


@pytest.mark.parametrize("kind", ["ekf", "ukf"])
def test_filters_track_a_toy_run_consistently(kind):
    from wmr_sense.estimators.metrics import consistency_metrics
    T, X, E, P, reports, est = toy_run(None, seed=11, type_name=kind, steps=600 if kind == "ukf" else 1200)
    m = consistency_metrics(T, X, E, P, reports)
    assert m["position_rmse_m"] < 0.5 and m["consistent"], m
    assert 1.0 < m["nees_mean"] < 6.0   # chi2(3) has mean 3; one correlated run scatters


def test_ekf_and_ukf_agree_closely_on_the_nonlinear_toy_run():
    _, X, E1, _, _, _ = toy_run(None, seed=5, type_name="ekf", steps=300)
    _, _, E2, _, _, _ = toy_run(None, seed=5, type_name="ukf", steps=300)
    assert np.max(np.hypot(*(E1 - E2)[:, :2].T)) < 0.05


def test_unknown_sensor_name_is_a_config_error():
    with pytest.raises(ConfigError) as e:
        make_estimator({"type": "ekf", "updates": ["gps"]}, None, {}, None, Belief(0.0, np.zeros(3)), "f.yaml")
    assert e.value.field == "estimator.updates[0]" and "gps" in e.value.message
    with pytest.raises(ConfigError) as e:
        make_estimator({"type": "ekf", "prediction": {"source": "encoders"}}, None, {}, None,
                       Belief(0.0, np.zeros(3)), "f.yaml")
    assert e.value.field.startswith("estimator.prediction")


def test_prediction_from_real_wheel_encoder_ticks_matches_dead_reckoning():
    """The EKF fed with wheel_encoders ticks (no updates) follows the independently integrated
    (12.18) odometry of the same ticks, and its covariance grows."""
    from wmr_sense.robots.loader import load_robot
    from wmr_sense.sensors.loader import sensor_from_dict
    from wmr_sense.sensors.base import Truth
    from wmr_sense.sensors.odometry import diff_drive_increment

    robot = load_robot("robots/diff_drive.yaml")
    enc = sensor_from_dict("enc", {"type": "wheel_encoders", "lines_per_rev": 500, "rate_hz": 50}, "<t>", "enc")
    enc.reset(np.random.default_rng(0))
    est = make_estimator({"type": "ekf", "prediction": {"source": "encoders", "sensor": "enc"}}, robot,
                         {"enc": enc}, None, Belief(0.0, np.array([0.0, 0.0, 0.0])), "<t>")
    rng = np.random.default_rng(1)
    state, angles, dt = np.zeros(3), np.zeros(2), 0.02
    prev_ticks, dr = None, np.zeros(3)
    cpr = 2000
    for k in range(250):
        u = np.array([0.4, 0.5 * np.sin(0.02 * k)])
        speeds = robot.wheel_speeds(robot.input_to_twist(u, state))
        tr = Truth(k * dt, state.copy(), np.zeros(3), angles.copy(), speeds, robot)
        m = enc.measure(tr, None, rng)
        est.update(m)
        ticks = np.asarray(m.value, float)
        if prev_ticks is not None:
            d = 2 * np.pi * robot.wheel_radius * (ticks - prev_ticks) / cpr
            dr = odometry_step(dr, diff_drive_increment(d[1], d[0], robot.half_track))
        prev_ticks = ticks
        state = robot.step(state, u, dt)
        angles = angles + speeds * dt
    b = est.belief(5.0)
    np.testing.assert_allclose(b.state[:3], dr, atol=1e-12)
    assert np.hypot(*(b.state[:2] - state[:2])) < 0.05          # ticks quantize, truth stays close
    assert b.cov[0, 0] > 0.1 ** 2 and is_spd(b.cov)


@pytest.mark.parametrize("kind", ["ekf", "ukf"])
def test_landmark_rows_are_gated_one_by_one_and_stacked(kind):
    """laser_landmarks rows (range, bearing, id): unknown ids skipped, a wrong row rejected alone."""
    from wmr_sense.sensors.landmarks import RangeBearingModel
    lms = np.array([[5.0, 0.0], [0.0, 5.0], [-5.0, 1.0]])

    class Landmarks:
        def observe(self, m, world):
            rows = [r for r in np.asarray(m.value, float).reshape(-1, 3) if r[2] >= 0]
            return Observation([(r[:2], RangeBearingModel(lms[int(r[2])], (0.0, 0.0), 0.0, 0.05, np.radians(1.0)))
                                for r in rows], tuple(int(r[2]) for r in rows), gate_parts=True)

    est = make_estimator({"type": kind, "updates": ["lm"], "initial_sigma_xy_m": 0.5}, None, {"lm": Landmarks()},
                         None, Belief(0.0, np.array([0.3, -0.2, 0.05])), "<t>")
    truth = np.zeros(3)
    rows = [[*RangeBearingModel(lm, (0, 0), 0.0, 0.05, 0.01).h(truth), i] for i, lm in enumerate(lms)]
    rows[2][0] += 3.0                                   # a bad range on landmark 2
    rows.append([2.0, 0.3, -1])                         # a pillar: not a map landmark
    rep = est.update(Measurement("lm", 0.0, np.array(rows), True, "m, rad, id"))
    assert rep.accepted and rep.dim == 4
    assert est.gate.counts()["lm"] == {"accepted": 2, "rejected": 1}
    assert np.hypot(*est.belief(0.0).state[:2]) < 0.05


def test_real_dgps_50_m_jump_is_rejected_on_the_campus():
    """The committed GPS sensor and its own model: a 50 m jump injected into one fix is gated."""
    from wmr_sense.robots.loader import load_robot
    from wmr_sense.sensors.base import MountSpec, Truth
    from wmr_sense.sensors.loader import load_sensor_file
    from wmr_sense.world import World

    world = World.load("campus")
    robot = load_robot("robots/diff_drive.yaml")
    gps = load_sensor_file("sensors/gps_differential.yaml", "gps")
    gps.mount = MountSpec(xyz=(-0.1, 0.0, 0.4))
    gps.mount_tf = gps.mount.transform()
    rng = np.random.default_rng(0)
    gps.reset(rng)
    est = make_estimator({"type": "ekf", "updates": ["gps"], "initial_sigma_xy_m": 2.0}, robot, {"gps": gps}, world,
                         Belief(0.0, np.array([0.0, 0.0, 0.0])), "<t>")
    state, dt, u = np.zeros(3), 0.1, np.array([0.3, 0.02])
    reports = []
    for k in range(1, 401):
        state = robot.step(state, u, dt)
        est.predict(u, dt, k * dt)
        if k % 10 == 0:
            m = gps.measure(Truth(k * dt, state.copy(), robot.input_to_twist(u, state), np.zeros(2), np.zeros(2), robot),
                            world, rng)
            if k == 300:
                m.value = (np.asarray(m.value, float) + [50.0, 0.0]).tolist()
            reports.append((k, est.update(m)))
    jump = dict(reports)[300]
    assert not jump.accepted and jump.nis > 100
    assert est.gate.counts()["gps"]["rejected"] >= 1
    assert sum(r.accepted for _, r in reports if r is not None) >= 35
    assert np.hypot(*(est.belief(40.0).state[:2] - state[:2])) < 3.0


def test_omnidirectional_bearings_update_through_the_camera_model():
    """Camera bearings (az, el per landmark, NaN when unseen) via measurement_model(world)."""
    from wmr_sense.sensors.base import MountSpec
    from wmr_sense.sensors.cameras.bearings import BearingModel

    lms = np.array([[5.0, 0.0, 1.0], [0.0, 5.0, 1.5], [-4.0, -3.0, 0.5], [3.0, -4.0, 1.0]])
    model = BearingModel(lms, MountSpec(xyz=(0.0, 0.0, 0.5)).transform(), np.radians(0.5))

    class Omni(StubSensor):
        def __init__(self):
            super().__init__(model)

    truth = np.array([0.2, -0.1, 0.3])
    z = model.h(truth).reshape(-1, 2)
    z[2] = np.nan                                          # one landmark not seen
    for kind in ("ekf", "ukf"):
        est = make_estimator({"type": kind, "updates": ["omni"], "initial_sigma_xy_m": 0.3, "initial_sigma_phi_deg": 10},
                             None, {"omni": Omni()}, object(), Belief(0.0, np.zeros(3)), "<t>")
        for _ in range(3):
            rep = est.update(Measurement("omni", 0.0, z, True, "rad"))
        assert rep.accepted and rep.dim == 6
        np.testing.assert_allclose(est.belief(0.0).state, truth, atol=0.02)
