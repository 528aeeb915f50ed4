"""The EKF update of a many-row reading with a diagonal R (the information form) against the
dense textbook forms written out with numpy.linalg on the same inputs: S = H P H^T + R, S^-1 v,
the gain K = P H^T S^-1, the Joseph covariance (I-KH) P (I-KH)^T + K R K^T, and as a second
method the information-form posterior (P^-1 + H^T R^-1 H)^-1.  Also the rule that picks the form:
INFORMATION_ROWS rows or more, R diagonal, every variance positive, exactly at its edges."""
from __future__ import annotations

import numpy as np
import pytest

from wmr_sense.estimators.ekf import INFORMATION_ROWS, EKFCore

X0 = np.array([0.4, -0.3, 0.2, 1.5])
P0 = np.array([[4e-2, 1e-2, 2e-3, 5e-3],
               [1e-2, 3e-2, -1e-3, 2e-3],
               [2e-3, -1e-3, 1e-2, 1e-3],
               [5e-3, 2e-3, 1e-3, 2e-2]])
ANGULAR = (False, False, True, False)


class Rows:
    """z = A x + c + 0.1 sin(x_0) per row (a smooth nonlinearity), R that depends on the state;
    residual z - zhat."""

    def __init__(self, m: int, R: np.ndarray | None = None, seed: int = 0):
        rng = np.random.default_rng(seed)
        self.dim, self.angular = m, (False,) * m
        self.A = rng.normal(size=(m, 4)) * rng.uniform(0.2, 3.0, size=(m, 1))
        self.c = rng.normal(size=m)
        # variances below 1 (and spread over two decades): a ">1" or "1/r -> 2/r" slip shows
        self._R = np.diag(rng.uniform(0.01, 0.9, size=m)) if R is None else R

    def h(self, x):
        return self.A @ x + self.c + 0.1 * np.sin(x[0])

    def H(self, x):
        J = self.A.copy()
        J[:, 0] += 0.1 * np.cos(x[0])
        return J

    def R(self, x=None):
        """The given R, grown with the state's last component (worst case, x_3 = 2, without x)."""
        return self._R * (1.0 + 0.25 * (2.0 if x is None else abs(x[3])))

    def residual(self, z, zhat):
        return np.asarray(z, float) - np.asarray(zhat, float)


def _reading(model, seed=1):
    rng = np.random.default_rng(seed)
    return model.h(X0 + [0.05, -0.04, 0.03, 0.02]) + rng.normal(size=model.dim) * np.sqrt(np.abs(np.diag(model.R())))


def _dense(model, z):
    """The textbook quantities with numpy.linalg (dense S, solve, inverse)."""
    H, R = model.H(X0), model.R(X0)
    S = H @ P0 @ H.T + R
    K = np.linalg.solve(S, H @ P0).T                     # P H^T S^-1 (S symmetric)
    nu = z - model.h(X0)
    I_KH = np.eye(4) - K @ H
    return H, R, S, K, nu, I_KH @ P0 @ I_KH.T + K @ R @ K.T


@pytest.mark.parametrize("m", [INFORMATION_ROWS, 57])
def test_information_innovation_equals_the_dense_quantities(m):
    model = Rows(m)
    z = _reading(model)
    core = EKFCore(X0, P0, ANGULAR)
    inn = core.innovation(z, model)
    assert inn.S is None and inn.solve is not None and inn.S_diag is not None
    H, R, S, K, nu, _ = _dense(model, z)
    np.testing.assert_array_equal(inn.nu, nu)
    # S's diagonal by hand: sum_jk H_ij P_jk H_ik + r_i
    by_hand = np.array([sum(H[i, j] * P0[j, k] * H[i, k] for j in range(4) for k in range(4)) + R[i, i]
                        for i in range(m)])
    np.testing.assert_allclose(inn.row_variances(), by_hand, rtol=1e-12)
    rng = np.random.default_rng(2)
    for v in (nu, rng.normal(size=m), rng.normal(size=m) * 10.0):   # S^-1 v for any v, not only nu
        np.testing.assert_allclose(inn.solve(v), np.linalg.solve(S, v), rtol=1e-9, atol=1e-12)
    assert inn.nis() == pytest.approx(float(nu @ np.linalg.solve(S, nu)), rel=1e-10)
    zhat, Hc, Rc, Kc, r = inn.context
    np.testing.assert_array_equal(zhat, model.h(X0))
    np.testing.assert_array_equal(Hc, H)
    np.testing.assert_array_equal(Rc, R)
    np.testing.assert_array_equal(r, np.diag(R))
    np.testing.assert_allclose(Kc, K, rtol=1e-9, atol=1e-13)


@pytest.mark.parametrize("m", [INFORMATION_ROWS, 57])
def test_information_correct_equals_the_dense_joseph_update(m):
    model = Rows(m, seed=3)
    z = _reading(model, seed=4)
    core = EKFCore(X0, P0, ANGULAR)
    inn = core.innovation(z, model)
    assert inn.S is None
    H, R, S, K, nu, joseph = _dense(model, z)
    core.correct(z, model, inn)
    np.testing.assert_allclose(core.x, X0 + K @ nu, rtol=1e-10, atol=1e-13)
    np.testing.assert_allclose(core.P, joseph, rtol=1e-9, atol=1e-15)
    # a second method: the information-form posterior (P^-1 + H^T R^-1 H)^-1
    info = np.linalg.inv(np.linalg.inv(P0) + H.T @ np.linalg.inv(R) @ H)
    np.testing.assert_allclose(core.P, info, rtol=1e-8, atol=1e-15)
    np.testing.assert_array_equal(core.P, core.P.T)


def test_correct_uses_the_gain_the_innovation_carries():
    """correct() applies the gain and noise handed in the innovation's context (the information
    form never forms S): a context with K scaled by 1/2 gives x + K nu / 2 and the Joseph form of
    that gain, (I - K'H) P (I - K'H)^T + K' R K'^T, not the optimal update."""
    model = Rows(40, seed=5)
    z = _reading(model, seed=6)
    core = EKFCore(X0, P0, ANGULAR)
    inn = core.innovation(z, model)
    zhat, H, R, K, r = inn.context
    inn.context = (zhat, H, R, 0.5 * K, r)
    core.correct(z, model, inn)
    Kh = 0.5 * K
    I_KH = np.eye(4) - Kh @ H
    np.testing.assert_allclose(core.x, X0 + Kh @ (z - zhat), rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(core.P, I_KH @ P0 @ I_KH.T + Kh @ R @ Kh.T, rtol=1e-10, atol=1e-16)
    # and the variances r of the context (not R's diagonal read again) weight K R K^T
    core2 = EKFCore(X0, P0, ANGULAR)
    inn2 = core2.innovation(z, model)
    zhat, H, R, K, r = inn2.context
    inn2.context = (zhat, H, R, K, 2.0 * r)
    core2.correct(z, model, inn2)
    I_KH = np.eye(4) - K @ H
    np.testing.assert_allclose(core2.P, I_KH @ P0 @ I_KH.T + 2.0 * (K * r) @ K.T, rtol=1e-10, atol=1e-16)


def _form(model):
    inn = EKFCore(X0, P0, ANGULAR).innovation(_reading(model), model)
    return "information" if inn.S is None else "dense"


def test_the_form_rule_exactly_at_its_edges():
    n = INFORMATION_ROWS
    assert n == 32
    assert _form(Rows(n - 1)) == "dense"
    assert _form(Rows(n)) == "information"
    base = np.diag(Rows(n).R())
    zero = np.diag(base)
    zero[5, 5] = 0.0                                     # a noiseless row: no R^-1
    assert _form(Rows(n, zero)) == "dense"
    negative = np.diag(base)
    negative[7, 7] = -0.1                                # not a variance: left to the dense form
    assert _form(Rows(n, negative)) == "dense"
    off = np.diag(base)
    off[3, 4] = off[4, 3] = 0.01                         # one correlated pair: R not diagonal
    assert _form(Rows(n, off)) == "dense"
    off_and_zero = off.copy()
    off_and_zero[9, 9] = 0.0                             # as many nonzeros as the full diagonal
    assert _form(Rows(n, off_and_zero)) == "dense"
    big = np.diag(np.linspace(1.5, 40.0, n))             # variances above 1 are still information form
    assert _form(Rows(n, big)) == "information"


@pytest.mark.parametrize("R_kind", ["short", "zero", "off"])
def test_the_dense_form_is_the_textbook_one(R_kind):
    """Where the rule keeps the dense form, S is H P H^T + R itself (and symmetric)."""
    n = INFORMATION_ROWS
    model = Rows(n - 1) if R_kind == "short" else Rows(n)
    if R_kind != "short":
        R = np.diag(np.diag(model.R()))
        if R_kind == "zero":
            R[2, 2] = 0.0
        else:
            R[0, 1] = R[1, 0] = 0.02
        model._R = R
    z = _reading(model)
    core = EKFCore(X0, P0, ANGULAR)
    inn = core.innovation(z, model)
    H, R, S, K, nu, joseph = _dense(model, z)
    assert inn.solve is None and inn.S_diag is None
    np.testing.assert_allclose(inn.S, S, rtol=1e-12)
    np.testing.assert_array_equal(inn.S, inn.S.T)
    np.testing.assert_array_equal(inn.nu, nu)
    core.correct(z, model, inn)
    np.testing.assert_allclose(core.x, X0 + K @ nu, rtol=1e-10, atol=1e-13)
    np.testing.assert_allclose(core.P, joseph, rtol=1e-8, atol=1e-15)
