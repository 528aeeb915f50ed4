"""EKF-SLAM: Example 12.4 Jacobians (corrected) against finite differences, landmark initialisation,
the anchor (12.66), observability (12.47), the Riccati steady state (12.40), and a SLAM run."""
import math

import numpy as np
import pytest

from estimation_helpers import StubEncoders
from wmr_sense.estimators.base import make_estimator
from wmr_sense.kinematics import odometry_step
from wmr_sense.estimators.slam import (anchor_jacobian, ex124_jacobians, ex124_motion,
                                       example_12_3_gain, inverse_range_bearing, is_observable, observability_matrix,
                                       range_bearing, range_bearing_jacobians, steady_state_covariance)
from wmr_sense.sensors.base import Measurement, MountSpec, Observation, PlanarMount, RangeBearingModel
from wmr_sense.belief import Belief


def fd(f, x, eps=1e-6, wrap=()):
    x = np.asarray(x, float)
    cols = []
    for i in range(x.size):
        d = np.zeros_like(x); d[i] = eps
        diff = np.asarray(f(x + d)) - np.asarray(f(x - d))
        for k in wrap:
            diff[k] = (diff[k] + np.pi) % (2 * np.pi) - np.pi
        cols.append(diff / (2 * eps))
    return np.stack(cols, axis=1)


POSE = np.array([1.0, 2.0, 0.4])
U, DT, L = np.array([0.5, 0.3]), 0.1, 0.2


def test_example_12_4_motion_jacobians_corrected_match_fd_and_book_differs():
    A, G = ex124_jacobians(POSE, U, DT, L)
    np.testing.assert_allclose(A, fd(lambda x: ex124_motion(x, U, DT, L), POSE), atol=1e-8)
    np.testing.assert_allclose(G, fd(lambda w: ex124_motion(POSE, U + w, DT, L), np.zeros(2)), atol=1e-8)
    Abook, _ = ex124_jacobians(POSE, U, DT, L, book_jacobian=True)
    assert abs(Abook[0, 2] - A[0, 2]) == pytest.approx(2 * L * U[1] * math.cos(POSE[2]) * DT)   # the misprint


def test_range_bearing_jacobians_and_anchor_match_fd():
    lm = np.array([4.0, 5.5])
    Hr, Hf = range_bearing_jacobians(POSE, lm)
    np.testing.assert_allclose(Hr, fd(lambda p: range_bearing(p, lm), POSE, wrap=(1,)), atol=1e-8)
    np.testing.assert_allclose(Hf, fd(lambda f: range_bearing(POSE, f), lm, wrap=(1,)), atol=1e-8)
    x, y = POSE[:2]
    q = math.hypot(x, y)
    np.testing.assert_allclose(anchor_jacobian(POSE), [[x / q, y / q, 0], [-y / q ** 2, x / q ** 2, -1]])  # (12.66)
    assert abs(range_bearing([0, 0, 0], [0, 1])[1]) == pytest.approx(math.pi)   # the +pi/2 convention


def test_landmark_model_with_mount_lever_matches_fd():
    x = np.array([1.0, 2.0, 0.4, 4.0, 5.5, -1.0, 3.0])
    for index, fixed in ((3, None), (5, None), (None, (6.0, -2.0))):
        m = RangeBearingModel(fixed, (0.2, -0.1), 0.3, 1.0, 1.0, index=index)
        np.testing.assert_allclose(m.H(x), fd(m.h, x, wrap=(1,)), atol=1e-7)
    with pytest.raises(ValueError):
        RangeBearingModel(None, (0.2, -0.1), 0.3, 1.0, 1.0).h(x)      # neither a map point nor a state slot


def test_inverse_observation_and_its_jacobians():
    z = np.array([3.0, 0.7])
    lm, Gx, Gz = inverse_range_bearing(POSE, z)
    np.testing.assert_allclose(range_bearing(POSE, lm), z, atol=1e-12)
    np.testing.assert_allclose(Gx, fd(lambda p: inverse_range_bearing(p, z)[0], POSE), atol=1e-8)
    np.testing.assert_allclose(Gz, fd(lambda zz: inverse_range_bearing(POSE, zz)[0], z), atol=1e-8)


def test_example_12_3_structure_and_observability():
    rng = np.random.default_rng(0)
    C = np.array([[-1.0, 1.0]])
    for _ in range(10):
        K = rng.normal(size=(2, 1))
        ev = np.sort(np.linalg.eigvals(np.eye(2) - K @ C).real)
        np.testing.assert_allclose(ev, np.sort([1.0, 1.0 + K[0, 0] - K[1, 0]]), atol=1e-12)   # (12.46)
    assert np.linalg.matrix_rank(observability_matrix(np.eye(2), C)) == 1 and not is_observable(np.eye(2), C)
    Ca = np.array([[-1.0, 0.0], [-1.0, 1.0]])                                                # (12.48)
    assert is_observable(np.eye(2), Ca)
    K = example_12_3_gain(1.0, 1.0)
    np.testing.assert_allclose(K, [[-11 / 24, -1 / 4], [-1 / 6, 1 / 4]], atol=1e-12)
    np.testing.assert_allclose(np.sort(np.linalg.eigvals(np.eye(2) - K @ Ca).real), [0.25, 19 / 24], atol=1e-12)


def test_example_12_4_linearized_is_observable_only_with_the_anchor():
    lm = np.array([4.0, 5.0])
    Ar, _ = ex124_jacobians(POSE, U, DT, L)
    A = np.eye(5); A[:3, :3] = Ar
    Hr, Hf = range_bearing_jacobians(POSE, lm)
    C = np.hstack([Hr, Hf])
    assert np.linalg.matrix_rank(observability_matrix(A, C)) == 3
    C0 = np.vstack([np.hstack([anchor_jacobian(POSE), np.zeros((2, 2))]), C])
    assert is_observable(A, C0)


def test_riccati_steady_state_reproduces_table_12_1():
    S = steady_state_covariance([[1.0]], [[1.0]], [[25.0]], [[15.0]])
    post = S[0, 0] * 15.0 / (S[0, 0] + 15.0)
    assert S[0, 0] == pytest.approx(25 + (-25 + math.sqrt(2125)) / 2, rel=1e-9) and round(post, 2) == 10.55


class StubLandmarkSensor:
    """A laser_landmarks stand-in: its spec sigmas and mount."""

    class spec:
        range_sigma_m = 0.05
        bearing_sigma_deg = 1.0

    def __init__(self, xyz=(0.15, 0.0, 0.3), yaw_deg=0.0):
        self.mount_tf = MountSpec(xyz=xyz, rpy_deg=(0, 0, yaw_deg)).transform()

    def observe(self, m, world):
        """The laser_landmarks contract: one range-bearing part per associated row."""
        pm = PlanarMount.of(self.mount_tf)
        rows = [r for r in np.asarray(m.value, float).reshape(-1, 3) if r[2] >= 0]
        parts = [(r[:2], RangeBearingModel(world.landmarks[int(r[2])].position, pm.xy, pm.yaw, self.spec.range_sigma_m,
                                           math.radians(self.spec.bearing_sigma_deg))) for r in rows]
        return Observation(parts, tuple(int(r[2]) for r in rows), gate_parts=True) if parts else None


class StubWorld:
    def __init__(self, lms):
        self.landmarks = [type("LM", (), {"position": np.array([x, y, 0.5])})() for x, y in lms]


LMS = np.array([[4.0, 0.0], [0.0, 4.0], [-4.0, 0.0], [0.0, -4.0], [3.0, 3.0], [-3.0, -3.0]])


def _slam_run(anchors, seed=0, laps=2.0, sigma0=(0.3, 3.0)):
    rng = np.random.default_rng(seed)
    sensor = StubLandmarkSensor()
    world = StubWorld(LMS)
    spec = {"type": "ekf_slam", "prediction": {"source": "encoders", "sensor": "enc"}, "landmark_sensor": "lidar",
            "anchors": anchors, "initial_sigma_xy_m": sigma0[0], "initial_sigma_phi_deg": sigma0[1]}
    est = make_estimator(spec, None, {"enc": StubEncoders(), "lidar": sensor}, world,
                         Belief(0.0, np.array([2.0, 0.0, math.pi / 2])), "<t>")
    noise = est.spec.process_noise
    truth = np.array([2.0, 0.0, math.pi / 2]) + rng.normal(size=3) * [sigma0[0], sigma0[0], math.radians(sigma0[1])]
    dt = 0.1
    mount = sensor.mount_tf[:2, 3]
    history = []
    n = int(laps * 2 * math.pi * 2.0 / (0.5 * dt))
    for k in range(1, n + 1):
        inc = np.array([0.5 * dt, 0.0, 0.25 * dt])          # a circle of radius 2 m
        truth = odometry_step(truth, inc)
        Qu = noise.increment_cov(inc)
        est.update(Measurement("enc", k * dt, inc + rng.normal(size=3) * np.sqrt(np.diag(Qu)), True, "m"))
        if k % 5 == 0:
            c, s = math.cos(truth[2]), math.sin(truth[2])
            origin = truth[:2] + [c * mount[0] - s * mount[1], s * mount[0] + c * mount[1]]
            rows = []
            for i, lm in enumerate(LMS):
                d = lm - origin
                r = math.hypot(*d)
                if r < 6.0:
                    b = math.atan2(d[1], d[0]) - truth[2]
                    rows.append([r + 0.05 * rng.normal(), float((b + 0.0175 * rng.normal() + np.pi) % (2 * np.pi) - np.pi), i])
            est.update(Measurement("lidar", k * dt, np.array(rows), True, "m, rad, id"))
        history.append((truth.copy(), est.belief(k * dt)))
    return est, truth, history


def test_ekf_slam_maps_the_landmarks_consistently():
    est, truth, history = _slam_run(anchors=[])
    lms = est.landmarks()
    assert set(lms) == set(range(len(LMS)))
    for lid, (xy, P) in lms.items():
        e = xy - LMS[lid]
        assert e @ np.linalg.solve(P, e) < 13.8          # inside the 99.9 % ellipse
        assert np.linalg.norm(e) < 1.0
    assert np.hypot(*(est.belief(0).state[:2] - truth[:2])) < 1.0
    # relative landmark positions are known better than absolute ones (Sec 12.8.3, L14076)
    i, j = est.slots[0], est.slots[2]
    P = est.core.P
    var_rel = np.trace(P[i:i + 2, i:i + 2] + P[j:j + 2, j:j + 2] - P[i:i + 2, j:j + 2] - P[j:j + 2, i:i + 2])
    assert var_rel < np.trace(P[i:i + 2, i:i + 2])
    assert np.all(np.linalg.eigvalsh(est.core.P) > 0)
    # without an anchor the absolute uncertainty stays at the initial robot uncertainty's level
    assert np.trace(P[i:i + 2, i:i + 2]) > 0.5 * 2 * 0.3 ** 2


def test_anchors_make_the_map_tighter():
    """With two known map points (the global reference of 12.66) the absolute map uncertainty
    falls far below the initial robot uncertainty; without, it cannot."""
    est0, _, _ = _slam_run(anchors=[], seed=1, laps=1.0)
    est1, _, _ = _slam_run(anchors=[0, 2], seed=1, laps=1.0)
    assert 0 not in est1.landmarks() and 2 not in est1.landmarks()          # anchors stay out of the state
    tr0 = np.trace(est0.landmarks()[4][1])
    tr1 = np.trace(est1.landmarks()[4][1])
    assert tr1 < 0.2 * tr0 and tr1 < 0.2 * 2 * 0.3 ** 2
    e = est1.landmarks()[4][0] - LMS[4]
    assert np.linalg.norm(e) < 0.15
