"""Fusion: Example 12.2 closed forms; (12.31) equals the centralized update that stacks both sensors."""
import numpy as np
import pytest

from wmr_sense.estimators.fusion import common_prior_fusion, inverse_variance, sequential_fusion, track_fusion
from wmr_sense.estimators.kalman import LinearKalmanFilter


def test_example_12_2_two_sensors():
    x1, s1, x2, s2 = 2.0, 0.1, 2.3, 0.3                # laser and ultrasonic
    x, v = inverse_variance([x1, x2], [s1 ** 2, s2 ** 2])
    assert x == pytest.approx(s2 ** 2 / (s1 ** 2 + s2 ** 2) * x1 + s1 ** 2 / (s1 ** 2 + s2 ** 2) * x2)
    assert v == pytest.approx(s1 ** 2 * s2 ** 2 / (s1 ** 2 + s2 ** 2)) and v < min(s1 ** 2, s2 ** 2)
    xs, vs = sequential_fusion(x1, s1 ** 2, x2, s2 ** 2)
    assert (xs, vs) == pytest.approx((x, v))
    assert inverse_variance([1.0, 3.0], [4.0, 4.0]) == pytest.approx((2.0, 2.0))   # equal: mean, half variance


def test_inverse_variance_is_unbiased_with_the_predicted_variance():
    rng = np.random.default_rng(0)
    sig = np.array([0.5, 1.0, 2.0])
    est = [inverse_variance(5.0 + sig * rng.normal(size=3), sig ** 2)[0] for _ in range(4000)]
    _, v = inverse_variance([0, 0, 0], sig ** 2)
    assert np.mean(est) == pytest.approx(5.0, abs=0.04) and np.var(est) == pytest.approx(v, rel=0.1)


def test_track_to_track_with_common_prior_equals_centralized_update():
    rng = np.random.default_rng(3)
    n = 3
    L = rng.normal(size=(n, n)); P0 = L @ L.T + np.eye(n)
    x0 = rng.normal(size=n)
    C1, C2 = rng.normal(size=(2, n)), rng.normal(size=(1, n))
    R1, R2 = np.diag([0.3, 0.2]), np.array([[0.5]])
    z1, z2 = rng.normal(size=2), rng.normal(size=1)
    locals_ = []
    for C, R, z in ((C1, R1, z1), (C2, R2, z2)):
        kf = LinearKalmanFilter(x0, P0)
        kf.update(z, C, R)
        locals_.append((kf.x, kf.P))
    central = LinearKalmanFilter(x0, P0)
    central.update(np.concatenate([z1, z2]), np.vstack([C1, C2]), np.block([[R1, np.zeros((2, 1))], [np.zeros((1, 2)), R2]]))
    x, P = common_prior_fusion(locals_, (x0, P0))
    np.testing.assert_allclose(x, central.x, atol=1e-10)
    np.testing.assert_allclose(P, central.P, atol=1e-10)


def test_general_form_with_separate_local_priors_equals_centralized():
    rng = np.random.default_rng(5)
    n = 2
    P0 = np.diag([2.0, 1.0]); x0 = np.array([0.5, -0.5])
    Ps = [np.diag([3.0, 2.0]), np.diag([1.5, 4.0])]        # local filters with their own priors
    xs = [np.array([0.1, 0.2]), np.array([-0.3, 0.4])]
    C, R = [np.eye(2), np.array([[1.0, 1.0]])], [0.2 * np.eye(2), np.array([[0.4]])]
    z = [rng.normal(size=2), rng.normal(size=1)]
    post, prior = [], []
    for xp, Pp, Ci, Ri, zi in zip(xs, Ps, C, R, z):
        kf = LinearKalmanFilter(xp, Pp)
        kf.update(zi, Ci, Ri)
        post.append((kf.x, kf.P)); prior.append((xp, Pp))
    x, P = track_fusion(post, prior, (x0, P0))
    # independent truth: the information each local update added, applied to the node's prior
    Y = np.linalg.inv(P0) + sum(Ci.T @ np.linalg.inv(Ri) @ Ci for Ci, Ri in zip(C, R))
    y = np.linalg.inv(P0) @ x0 + sum(Ci.T @ np.linalg.inv(Ri) @ zi for Ci, Ri, zi in zip(C, R, z))
    np.testing.assert_allclose(P, np.linalg.inv(Y), atol=1e-10)
    np.testing.assert_allclose(x, np.linalg.solve(Y, y), atol=1e-10)
