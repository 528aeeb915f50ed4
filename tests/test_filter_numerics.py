"""Kalman updates where the algebra is not enough: a precise measurement of a vague state (the
simple covariance update (I - K H) P loses positive definiteness to round-off, the Joseph form
keeps it) and an update that carries the heading across +-pi.

Truths: the posterior covariance in exact rational arithmetic (``fractions``), and the scalar
Kalman update of the unwrapped heading, wrapped afterwards.
"""
from fractions import Fraction

import numpy as np
import pytest

from wmr_sense.estimators.ekf import EKFCore
from wmr_sense.estimators.kalman import LinearKalmanFilter, is_spd
from wmr_sense.estimators.ukf import UKFCore
from wmr_sense.geometry import wrap_angle
from wmr_sense.sensors.base import MeasurementModel


class LinearModel(MeasurementModel):
    """z = H x + v, v ~ N(0, R); ``angular`` marks angle components of z."""

    def __init__(self, H, R, angular=(False,)):
        self._H, self._R = np.atleast_2d(np.asarray(H, float)), np.atleast_2d(np.asarray(R, float))
        self.dim, self.angular = self._H.shape[0], angular

    def h(self, x):
        return self._H @ x

    def H(self, x):
        return self._H

    def R(self, x=None):
        return self._R


# a 1e5 m standard deviation in x, correlated with y; x measured to 0.55 mm (R = 3e-7 m^2)
A, B, C, R = 1e10, 1e5, 2.0, 3e-7


def exact_posterior() -> np.ndarray:
    """Measuring x of the prior [[A, B], [B, C]] with variance R, in exact rationals:
    P' = P - P H^T (H P H^T + R)^-1 H P with H = [1, 0]."""
    a, b, c, r = (Fraction(v) for v in (A, B, C, R))
    s = a + r
    return np.array([[float(a - a * a / s), float(b - a * b / s)],
                     [float(b - a * b / s), float(c - b * b / s)]])


def test_the_case_defeats_the_simple_covariance_update():
    """Guard: with these numbers (I - K H) P in floating point is not positive definite, while
    the exact posterior is (eigenvalues 3e-7 and 1): a test on them can tell the forms apart."""
    P = np.array([[A, B], [B, C]])
    H = np.array([[1.0, 0.0]])
    K = P @ H.T / (H @ P @ H.T + R)
    assert not is_spd((np.eye(2) - K @ H) @ P)
    assert is_spd(exact_posterior())
    assert np.linalg.eigvalsh(exact_posterior()) == pytest.approx([3e-7, 1.0], rel=1e-6)


def _check(P):
    assert is_spd(P)
    assert np.abs(P / exact_posterior() - 1.0).max() < 1e-9


def test_ekf_joseph_update_of_a_vague_state_stays_positive_definite():
    """Kills: the Joseph form (I-KH) P (I-KH)^T + K R K^T -> (I - K H) P in EKFCore.correct."""
    core = EKFCore(np.zeros(3), np.array([[A, B, 0.0], [B, C, 0.0], [0.0, 0.0, 0.1]]), (False, False, True))
    model = LinearModel([[1.0, 0.0, 0.0]], [[R]])
    z = np.array([0.25])
    core.correct(z, model, core.innovation(z, model))
    _check(core.P[:2, :2])
    assert core.x[0] == pytest.approx(0.25, abs=1e-12)     # the precise measurement wins


def test_linear_kf_joseph_update_of_a_vague_state_stays_positive_definite():
    """Kills: the ``joseph`` branch of LinearKalmanFilter.update replaced by (I - K C) P (which
    raises NumericalError here: the result is not positive definite)."""
    kf = LinearKalmanFilter([0.0, 0.0], [[A, B], [B, C]], joseph=True)
    kf.update([0.25], [[1.0, 0.0]], [[R]])
    _check(kf.P)


@pytest.mark.parametrize("core_type", [EKFCore, UKFCore])
@pytest.mark.parametrize("prior, z", [(np.pi - 0.01, -np.pi + 0.01), (-np.pi + 0.01, np.pi - 0.01)])
def test_heading_update_across_pi_is_rewrapped(core_type, prior, z):
    """A heading prior 0.01 rad short of +-pi and a compass-like reading 0.01 rad past it:
    the scalar Kalman update on the unwrapped angle moves the heading K * 0.02 across the
    seam (K = 0.04 / (0.04 + 0.01) = 0.8), and the filter reports the wrapped angle in [-pi, pi).
    Kills: the state not re-wrapped after the update (``self.x = x`` in EKFCore.correct / UKFCore.correct)."""
    core = core_type(np.array([1.0, 2.0, prior]), np.diag([0.5, 0.5, 0.04]), (False, False, True))
    model = LinearModel([[0.0, 0.0, 1.0]], [[0.01]], angular=(True,))
    zz = np.array([z])
    core.correct(zz, model, core.innovation(zz, model))
    seam = np.sign(prior) * np.pi
    unwrapped = prior + 0.8 * (z + 2 * seam - prior)
    expected = float(wrap_angle(unwrapped))
    assert -np.pi <= core.x[2] < np.pi
    assert core.x[2] == pytest.approx(expected, abs=1e-9)
    assert core.x[:2] == pytest.approx([1.0, 2.0], abs=1e-12)
    assert core.P[2, 2] == pytest.approx(0.04 * 0.01 / 0.05, rel=1e-9)


class RangeDependentModel(LinearModel):
    """z = x[0] with a noise variance that grows with the state: R(x) = 0.01 + 0.1 x0^2
    (R() without a state: the worst case 1.0)."""

    def R(self, x=None):
        return np.array([[1.0 if x is None else 0.01 + 0.1 * float(x[0]) ** 2]])


@pytest.mark.parametrize("core_type", [EKFCore, UKFCore])
def test_innovation_covariance_uses_r_at_the_estimate(core_type):
    """S = H P H^T + R(x) at the current estimate (3 m: R = 0.91), not the state-free R().
    Kills: ``model.R(self.x)`` -> ``model.R(None)`` in EKFCore / UKFCore.innovation."""
    core = core_type(np.array([3.0, 0.0, 0.0]), np.diag([0.04, 0.04, 0.01]), (False, False, True))
    inn = core.innovation(np.array([3.2]), RangeDependentModel([[1.0, 0.0, 0.0]], [[0.0]]))
    assert inn.S[0, 0] == pytest.approx(0.04 + 0.91, rel=1e-9)


def test_ekf_state_that_grows_keeps_working():
    """A SLAM state grows with its landmarks: after set() with a longer state the update still
    works (the identity of the Joseph form grows with it). Kills: the size test in EKFCore.set inverted."""
    core = EKFCore(np.zeros(3), np.eye(3), (False, False, True))
    core.set(np.zeros(5), np.eye(5))
    core.angular = np.array([False, False, True, False, False])
    model = LinearModel([[0.0, 0.0, 0.0, 1.0, 0.0]], [[1.0]])
    z = np.array([2.0])
    core.correct(z, model, core.innovation(z, model))
    assert core.x == pytest.approx([0.0, 0.0, 0.0, 1.0, 0.0]) and core.P[3, 3] == pytest.approx(0.5)
