"""Linear KF, predictor and least squares against the book's Table 12.1 and closed forms."""
import numpy as np
import pytest

from wmr_sense.estimators.kalman import (LinearKalmanFilter, RecursiveLeastSquares,
                                         batch_least_squares, scalar_kf_table, scalar_steady_state)

# Table 12.1 (L13374-13406): A = 1, Q = 25, R = 15, Sigma0 = 100, as printed by the book.
BOOK_PRIOR = [125.0, 38.4, 35.8, 35.6]
BOOK_GAIN = [0.893, 0.720, 0.704, 0.703]
BOOK_POST = [13.40, 10.80, 10.57, 10.55]


def _matrix_filter_rows(gain_form):
    kf = LinearKalmanFilter([0.0], [[100.0]], gain_form=gain_form)
    rows = []
    for k in range(4):
        kf.predict([[1.0]], [[25.0]])
        prior = kf.P[0, 0]
        step = kf.update([0.0], [[1.0]], [[15.0]])
        rows.append((prior, step.K[0, 0], kf.P[0, 0]))
    return rows


@pytest.mark.parametrize("gain_form", ["12.6", "12.10"])
def test_table_12_1_matrix_filter(gain_form):
    rows = _matrix_filter_rows(gain_form)
    for (prior, gain, post), bp, bk, bs in zip(rows, BOOK_PRIOR, BOOK_GAIN, BOOK_POST):
        # the book rounds inconsistently (estimation.md Sec 3.1): 0.1 / 0.0015 / 0.015
        assert prior == pytest.approx(bp, abs=0.1)
        assert gain == pytest.approx(bk, abs=0.0015)
        assert post == pytest.approx(bs, abs=0.015)
    # exact fractions for k = 1, 2
    assert rows[0][1] == pytest.approx(25 / 28, abs=1e-12)
    assert rows[0][2] == pytest.approx(375 / 28, abs=1e-12)
    assert rows[1][1] == pytest.approx(215 / 299, abs=1e-12)


def test_table_12_1_scalar_recursion_and_invariants():
    table = scalar_kf_table(1.0, 25.0, 15.0, 100.0, 4)
    for row, (prior, gain, post) in zip(table, _matrix_filter_rows("12.6")):
        assert row["prior"] == pytest.approx(prior, rel=1e-12)
        assert row["gain"] == pytest.approx(gain, rel=1e-12)
        assert row["posterior"] == pytest.approx(post, rel=1e-12)
        assert row["prior"] >= 25.0 and 0.0 <= row["gain"] <= 1.0
        assert row["posterior"] == pytest.approx(15.0 * row["gain"], rel=1e-12) and row["posterior"] <= 15.0


def test_steady_state_10_55_and_gain_0_703():
    s, k = scalar_steady_state(1.0, 25.0, 15.0)
    assert s == pytest.approx((-25 + np.sqrt(2125)) / 2, rel=1e-12)   # root of s^2 + 25 s - 375
    assert round(s, 2) == 10.55 and round(k, 3) == 0.703
    assert 1 - k == pytest.approx(0.297, abs=5e-4)
    # the iterated filter converges to it
    last = scalar_kf_table(1.0, 25.0, 15.0, 100.0, 30)[-1]
    assert last["posterior"] == pytest.approx(s, abs=1e-9) and last["gain"] == pytest.approx(k, abs=1e-9)


def test_gain_forms_agree_and_joseph_matches_on_random_systems():
    rng = np.random.default_rng(4)
    for _ in range(20):
        n, m = 4, 2
        A = rng.normal(size=(n, n)) * 0.5 + np.eye(n)
        L = rng.normal(size=(n, n)); Q = L @ L.T + 0.1 * np.eye(n)
        C = rng.normal(size=(m, n))
        Lr = rng.normal(size=(m, m)); R = Lr @ Lr.T + 0.1 * np.eye(m)
        x0 = rng.normal(size=n)
        filters = [LinearKalmanFilter(x0, np.eye(n), g, joseph=j) for g in ("12.6", "12.10") for j in (False, True)]
        for _ in range(5):
            z = rng.normal(size=m)
            for f in filters:
                f.predict(A, Q)
                f.update(z, C, R)
        for f in filters[1:]:
            np.testing.assert_allclose(f.x, filters[0].x, rtol=1e-9, atol=1e-9)
            np.testing.assert_allclose(f.P, filters[0].P, rtol=1e-9, atol=1e-9)


def test_control_term_and_n_step_predictor():
    kf = LinearKalmanFilter([1.0, 2.0], np.eye(2))
    A = np.array([[1.0, 0.1], [0.0, 1.0]])
    kf.predict(A, np.zeros((2, 2)), Bu=[[0.0], [0.1]], u=[2.0])
    np.testing.assert_allclose(kf.x, [1.2, 2.2])
    As = [A, 2 * A, np.eye(2)]
    np.testing.assert_allclose(kf.predict_ahead(As), np.eye(2) @ (2 * A) @ A @ kf.x)
    np.testing.assert_allclose(kf.x, [1.2, 2.2])   # the predictor leaves the filter alone


def test_rls_equals_batch_least_squares():
    rng = np.random.default_rng(7)
    M = rng.normal(size=(40, 3))
    y = M @ np.array([0.5, -2.0, 3.0]) + 0.1 * rng.normal(size=40)
    rls = RecursiveLeastSquares.from_batch(M[:3], y[:3])
    for mu, yk in zip(M[3:], y[3:]):
        rls.update(mu, yk)
    np.testing.assert_allclose(rls.xi, batch_least_squares(M, y), rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(rls.sigma, np.linalg.inv(M.T @ M), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(batch_least_squares(M, y), np.linalg.lstsq(M, y, rcond=None)[0], atol=1e-12)


def test_rls_from_diffuse_prior_approaches_batch():
    rng = np.random.default_rng(8)
    M = rng.normal(size=(30, 2))
    y = M @ np.array([1.0, -1.0]) + 0.05 * rng.normal(size=30)
    rls = RecursiveLeastSquares([0.0, 0.0], 1e8 * np.eye(2))
    for mu, yk in zip(M, y):
        rls.update(mu, yk)
    np.testing.assert_allclose(rls.xi, batch_least_squares(M, y), atol=1e-6)


def test_rank_deficient_batch_is_reported():
    from wmr_sense.errors import NumericalError
    with pytest.raises(NumericalError):
        batch_least_squares([[1.0, 2.0], [2.0, 4.0], [3.0, 6.0]], [1.0, 2.0, 3.0])
