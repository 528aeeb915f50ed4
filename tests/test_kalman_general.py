"""The scalar Kalman recursion and its steady state off the book's A = 1 case, the n-step
predictor and recursive least squares with scalar and column-vector inputs.

Truths: the matrix filter run step by step (a second method) for the table, the fixed point of
the recursion for the Riccati root, repeated products for the predictor, batch least squares.
"""
import numpy as np
import pytest

from wmr_sense.estimators.kalman import (LinearKalmanFilter, RecursiveLeastSquares, batch_least_squares,
                                         scalar_kf_table, scalar_steady_state)

A, Q, R, S0 = 0.8, 0.5, 2.0, 3.0


def test_scalar_table_is_the_matrix_filter_for_a_not_one():
    """Kills: the loop bounds of scalar_kf_table (k = 1..steps) and A*A -> A/A in its prior."""
    rows = scalar_kf_table(A, Q, R, S0, 5)
    assert [r["k"] for r in rows] == [1, 2, 3, 4, 5]
    kf = LinearKalmanFilter([0.0], S0)
    for r in rows:
        kf.predict(A, Q)
        assert r["prior"] == pytest.approx(kf.P[0, 0], rel=1e-12)
        step = kf.update([0.0], 1.0, R)
        assert r["gain"] == pytest.approx(step.K[0, 0], rel=1e-12)
        assert r["posterior"] == pytest.approx(kf.P[0, 0], rel=1e-12)


def test_steady_state_is_the_fixed_point_of_the_recursion_for_a_not_one():
    """Kills: A*A -> A/A and the 4 a2 R Q and 2 a2 terms of scalar_steady_state."""
    for a in (A, 1.7):
        s, k = scalar_steady_state(a, Q, R)
        prior = a * a * s + Q
        assert s == pytest.approx(R * prior / (prior + R), rel=1e-12)
        assert k == pytest.approx(prior / (prior + R), rel=1e-12)
        assert scalar_kf_table(a, Q, R, S0, 200)[-1]["posterior"] == pytest.approx(s, rel=1e-9)


def test_predictor_expands_a_scalar_transition():
    """A scalar A(k) means A(k) I (as everywhere in the filter). Kills: the size argument of _mat
    dropped in predict_ahead."""
    kf = LinearKalmanFilter([1.0, -2.0], np.eye(2))
    assert kf.predict_ahead([2.0, 0.5, 3.0]) == pytest.approx([3.0, -6.0])


def test_rls_takes_a_scalar_prior_and_column_vectors():
    """Sigma0 given as a number means Sigma0 I; xi0, the rows mu and y may come as column vectors.
    Kills: the size argument of _mat and the flattening reshape(-1) in RecursiveLeastSquares."""
    rng = np.random.default_rng(3)
    M = rng.normal(size=(25, 2))
    y = M @ np.array([0.7, -1.2]) + 0.01 * rng.normal(size=25)
    a = RecursiveLeastSquares([[0.0], [0.0]], 1e8)
    b = RecursiveLeastSquares([0.0, 0.0], 1e8 * np.eye(2))
    for mu, yk in zip(M, y):
        a.update(mu.reshape(2, 1), yk)
        b.update(mu, yk)
    assert a.xi.shape == (2,) and a.sigma.shape == (2, 2)
    assert np.array_equal(a.xi, b.xi) and np.array_equal(a.sigma, b.sigma)
    c = RecursiveLeastSquares.from_batch(M[:4], y[:4].reshape(4, 1))
    assert c.xi == pytest.approx(batch_least_squares(M[:4], y[:4]), rel=1e-10)
