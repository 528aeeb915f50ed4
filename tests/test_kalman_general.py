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


def test_filter_inputs_scalars_and_column_vectors():
    """x0 as a column, Sigma0, A and R as numbers (meaning a multiple of I), B and B' u given.
    Kills: the flattening reshape(-1) of x0, the size arguments of _mat for Sigma0, A and R, the
    B branch of predict, and ``and`` -> ``or`` in its control-term test."""
    kf = LinearKalmanFilter([[1.0], [2.0]], 2.0)
    assert kf.x.shape == (2,) and np.array_equal(kf.P, 2.0 * np.eye(2))
    kf.predict(0.5, [[0.3]], B=[[1.0], [0.0]])              # P = A P A^T + B Q B^T
    assert kf.x == pytest.approx([0.5, 1.0]) and kf.P == pytest.approx(np.array([[0.8, 0.0], [0.0, 0.5]]))
    kf.predict(1.0, np.zeros((2, 2)), Bu=[[1.0], [0.0]], u=None)   # no input: no control term
    assert kf.x == pytest.approx([0.5, 1.0])
    step = kf.innovation([1.0, 1.0], np.eye(2), 0.25)
    assert step.S == pytest.approx(np.array([[1.05, 0.0], [0.0, 0.75]]))
    assert step.K.shape == (2, 2) and not step.K.any()          # no gain before the update
    post = np.diag([0.8 * 0.25 / 1.05, 0.5 * 0.25 / 0.75])
    for form, joseph in (("12.6", False), ("12.6", True), ("12.10", False)):   # R scalar in every form
        other = LinearKalmanFilter(kf.x, kf.P.copy(), form, joseph=joseph)
        other.update([1.0, 1.0], np.eye(2), 0.25)
        assert other.P == pytest.approx(post, rel=1e-12), (form, joseph)


def test_information_form_12_10_is_the_one_used_when_asked():
    """A precise measurement (R = 1e-6) of a correlated state: the information form (12.10) gives
    the exact posterior (rational arithmetic) to round-off, where the covariance form (12.7) loses
    about 4 digits to cancellation. Kills: ``gain_form == "12.6"`` -> ``!=`` in update."""
    from fractions import Fraction

    P, r = np.array([[4e6, 1.9e3], [1.9e3, 1.0]]), 1e-6
    a, b, c, rr = (Fraction(v) for v in (P[0, 0], P[0, 1], P[1, 1], r))
    s = a + rr
    exact = np.array([[float(a - a * a / s), float(b - a * b / s)], [float(b - a * b / s), float(c - b * b / s)]])
    kf = LinearKalmanFilter([0.0, 0.0], P, "12.10")
    kf.update([1.0], [[1.0, 0.0]], r)
    assert np.abs(kf.P / exact - 1).max() < 1e-12


def test_bad_inputs_are_named():
    """Kills: the messages of the filter's ValueError and NumericalErrors replaced by None."""
    from wmr_sense.errors import NumericalError

    with pytest.raises(ValueError, match="gain_form must be"):
        LinearKalmanFilter([0.0], 1.0, "12.7")
    kf = LinearKalmanFilter([0.0, 0.0], np.diag([1.0, 0.0]))   # a perfectly known component
    with pytest.raises(NumericalError, match="not positive definite"):
        kf.update([0.0], [[1.0, 0.0]], 0.0)                   # measured perfectly: singular posterior
    with pytest.raises(NumericalError, match="full column rank"):
        batch_least_squares([[1.0, 2.0], [2.0, 4.0]], [1.0, 2.0])
    xi = batch_least_squares([[1.0, 0.0], [0.0, 1.0], [1.0, 1.0]], [[1.0], [2.0], [3.0]])   # y as a column
    assert xi.shape == (2,) and xi == pytest.approx([1.0, 2.0])


def test_default_covariance_update_is_the_books_12_7():
    """Without ``joseph`` the update is (12.7) Sigma - K C Sigma, which a precise measurement of a
    vague state drives out of positive definiteness (reported); the Joseph form is the opt-in.
    Kills: the default ``joseph=False`` changed."""
    from wmr_sense.errors import NumericalError

    P = [[1e10, 1e5], [1e5, 2.0]]
    with pytest.raises(NumericalError):
        LinearKalmanFilter([0.0, 0.0], P).update([0.25], [[1.0, 0.0]], 3e-7)
    LinearKalmanFilter([0.0, 0.0], P, joseph=True).update([0.25], [[1.0, 0.0]], 3e-7)
