"""Fusion (book Sec 12.7.3, Example 12.2, (12.31a,b)) and the filters' measurement-model helpers
against independent truths: the product of Gaussian densities written out, a centralized Kalman
update over three sensors, the documented boundary of the variance check, and models whose
residual and validity rules differ from the defaults."""
from __future__ import annotations

import numpy as np
import pytest

from wmr_sense.estimators.fusion import common_prior_fusion, inverse_variance, sequential_fusion, track_fusion
from wmr_sense.estimators.kalman import LinearKalmanFilter
from wmr_sense.estimators.models import LinearMeasurementModel, ScaledNoiseModel
from wmr_sense.sensors.base import MeasurementModel


def gaussian_product(values, variances):
    """Mean and variance of prod_k N(x; x_k, s_k^2), normalized, by quadrature on a fine grid."""
    grid = np.linspace(-20.0, 20.0, 400_001)
    log_p = sum(-0.5 * (grid - x) ** 2 / v for x, v in zip(values, variances))
    p = np.exp(log_p - log_p.max())
    p /= p.sum()
    mean = float(np.sum(grid * p))
    return mean, float(np.sum((grid - mean) ** 2 * p))


@pytest.mark.parametrize("values, variances", [([2.0, 2.3], [0.01, 0.09]), ([-1.0, 0.5, 3.0], [0.25, 2.0, 0.7]),
                                               ([4.0], [0.3])])
def test_inverse_variance_is_the_product_of_the_gaussians(values, variances):
    x, v = inverse_variance(values, variances)
    mean, var = gaussian_product(values, variances)
    assert x == pytest.approx(mean, abs=1e-6) and v == pytest.approx(var, rel=1e-4)
    assert isinstance(x, float) and isinstance(v, float)


def test_inverse_variance_takes_integer_readings_and_small_variances():
    """Integers are readings like any other (no integer division); variances below 1 are fine."""
    x, v = inverse_variance([1, 2], [1, 3])
    assert x == pytest.approx((1 / 1 + 2 / 3) / (1 + 1 / 3)) and v == pytest.approx(0.75)
    x, v = inverse_variance([1.0, 2.0], [0.5, 0.5])
    assert (x, v) == pytest.approx((1.5, 0.25))


@pytest.mark.parametrize("bad", [[0.0, 1.0], [1.0, -1e-300], [-2.0, 4.0]])
def test_a_variance_that_is_not_positive_is_refused(bad):
    """'variances must be positive': zero is refused, not turned into an infinite weight."""
    with pytest.raises(ValueError, match="variances must be positive"):
        inverse_variance([1.0, 2.0], bad)


@pytest.mark.parametrize("x1, v1, x2, v2", [(2.0, 0.01, 2.3, 0.09), (-1.0, 4.0, 3.0, 0.5), (0.0, 2.0, 1.0, 2.0)])
def test_sequential_fusion_is_the_product_and_a_static_kalman_update(x1, v1, x2, v2):
    x, v = sequential_fusion(x1, v1, x2, v2)
    mean, var = gaussian_product([x1, x2], [v1, v2])
    assert x == pytest.approx(mean, abs=1e-6) and v == pytest.approx(var, rel=1e-4)
    kf = LinearKalmanFilter(np.array([x1]), np.array([[v1]]))       # prior x1, reading x2 of variance v2
    kf.update(np.array([x2]), np.array([[1.0]]), np.array([[v2]]))
    assert (x, v) == pytest.approx((kf.x[0], kf.P[0, 0]), rel=1e-12)


def _random_problem(seed, n=3, sensors=((2,), (1,), (2,))):
    rng = np.random.default_rng(seed)
    L = rng.normal(size=(n, n))
    P0 = L @ L.T + np.eye(n)
    x0 = rng.normal(size=n)
    out = []
    for (m,) in sensors:
        C = rng.normal(size=(m, n))
        A = rng.normal(size=(m, m))
        out.append((C, A @ A.T + 0.2 * np.eye(m), rng.normal(size=m)))
    return x0, P0, out


def test_three_filters_sharing_the_prior_fuse_to_the_centralized_update():
    """(12.31) for N = 3: the shared prior is counted once (subtracted N - 1 = 2 times)."""
    x0, P0, obs = _random_problem(11)
    local = []
    for C, R, z in obs:
        kf = LinearKalmanFilter(x0, P0)
        kf.update(z, C, R)
        local.append((kf.x.copy(), kf.P.copy()))
    central = LinearKalmanFilter(x0, P0)
    Rs = [R for _, R, _ in obs]
    Rb = np.zeros((5, 5))
    i = 0
    for R in Rs:
        Rb[i:i + len(R), i:i + len(R)] = R
        i += len(R)
    central.update(np.concatenate([z for *_, z in obs]), np.vstack([C for C, _, _ in obs]), Rb)
    x, P = common_prior_fusion(local, (x0, P0))
    np.testing.assert_allclose(x, central.x, atol=1e-9)
    np.testing.assert_allclose(P, central.P, atol=1e-9)
    assert np.array_equal(P, P.T)


def test_track_fusion_of_non_diagonal_locals_adds_each_ones_information():
    """Separate local priors (full covariances): the fused information is the node's prior
    information plus what each local update added (C^T R^-1 C, C^T R^-1 z), and the covariance
    comes back exactly symmetric."""
    x0, P0, obs = _random_problem(23, sensors=((2,), (2,)))
    rng = np.random.default_rng(4)
    post, prior = [], []
    for C, R, z in obs:
        L = rng.normal(size=(3, 3))
        Pq, xq = L @ L.T + 0.5 * np.eye(3), rng.normal(size=3)
        kf = LinearKalmanFilter(xq, Pq)
        kf.update(z, C, R)
        post.append((kf.x.copy(), kf.P.copy()))
        prior.append((xq, Pq))
    x, P = track_fusion(post, prior, (x0, P0))
    Y = np.linalg.inv(P0) + sum(C.T @ np.linalg.solve(R, C) for C, R, _ in obs)
    y = np.linalg.solve(P0, x0) + sum(C.T @ np.linalg.solve(R, z) for C, R, z in obs)
    np.testing.assert_allclose(P, np.linalg.inv(Y), atol=1e-9)
    np.testing.assert_allclose(x, np.linalg.solve(Y, y), atol=1e-9)
    assert np.array_equal(P, P.T)


def test_track_fusion_without_local_filters_is_the_node_prior():
    P0 = np.array([[2.0, 0.3], [0.3, 1.0]])
    x, P = track_fusion([], [], ([1, -2], P0))
    np.testing.assert_allclose(x, [1.0, -2.0], atol=1e-12)
    np.testing.assert_allclose(P, P0, atol=1e-12)


def test_linear_model_is_z_equals_c_x():
    C = [[1.0, 2.0, 0.0], [0.0, -1.0, 3.0]]
    m = LinearMeasurementModel(C, np.diag([0.1, 0.2]))
    x = np.array([1.0, 2.0, 3.0])
    assert m.dim == 2 and m.angular == (False, False)
    np.testing.assert_array_equal(m.h(x), [5.0, 7.0])
    np.testing.assert_array_equal(m.H(x), C)
    np.testing.assert_array_equal(m.R(), np.diag([0.1, 0.2]))
    scalar = LinearMeasurementModel([1, 0], 4)         # one row: C and R become 2-D
    assert scalar.C.shape == (1, 2) and scalar.R().shape == (1, 1) and scalar.C.dtype == float
    np.testing.assert_array_equal(scalar.h([3, 9]), [3.0])
    ang = LinearMeasurementModel([[0, 0, 1]], [[0.01]], angular=[True])
    assert ang.angular == (True,)
    assert ang.residual(np.array([np.pi - 0.1]), np.array([-np.pi + 0.1]))[0] == pytest.approx(-0.2)


class _OddModel(MeasurementModel):
    """A model whose residual and validity differ from the defaults: the residual is halved and
    only positive readings are usable; R depends on the state."""

    dim = 2
    angular = (True, False)

    def h(self, x):
        return np.asarray(x[:2], dtype=float)

    def H(self, x):
        return np.eye(2, 3) * (1.0 + float(x[2]))          # depends on the state

    def R(self, x=None):
        return np.diag([1.0, 2.0]) * (1.0 if x is None else 1.0 + float(x[0]) ** 2)

    def residual(self, z, zhat):
        return 0.5 * (np.asarray(z, float) - np.asarray(zhat, float))

    def valid(self, z):
        return np.asarray(z, float) > 0


def test_scaled_model_changes_r_only_and_keeps_the_models_own_rules():
    base = _OddModel()
    m = ScaledNoiseModel(base, 4)
    x = np.array([2.0, -1.0, 0.3])
    assert m.dim == 2 and m.angular == (True, False) and m.scale == 4.0
    np.testing.assert_array_equal(m.h(x), base.h(x))
    np.testing.assert_array_equal(m.H(x), base.H(x))
    np.testing.assert_array_equal(m.H(x), 1.3 * np.eye(2, 3))
    np.testing.assert_array_equal(m.R(x), 4.0 * base.R(x))           # at the state given
    np.testing.assert_array_equal(m.R(), 4.0 * base.R())              # and without one
    z, zhat = np.array([3.0, 1.0]), np.array([1.0, 2.0])
    np.testing.assert_array_equal(m.residual(z, zhat), [1.0, -0.5])
    np.testing.assert_array_equal(m.valid(np.array([-1.0, 2.0])), [False, True])
    scalar = ScaledNoiseModel(LinearMeasurementModel([[1.0, 0.0, 0.0]], 0.25), 2.0)
    assert scalar.R().shape == (1, 1) and scalar.R()[0, 0] == 0.5
