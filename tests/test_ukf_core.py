"""The UKF's sigma-point weights (Merwe's scaled points: lambda = alpha^2 (n + kappa) - n,
Wm0 = lambda / (n + lambda), Wc0 = Wm0 + 1 - alpha^2 + beta) for the defaults and for a
configured filter, and the heading re-wrapped after a prediction that crosses +-pi.
"""
import numpy as np
import pytest

from estimation_helpers import PositionModel, StubEncoders, StubSensor
from wmr_sense.estimators.base import make_estimator
from wmr_sense.estimators.ukf import UKFCore
from wmr_sense.belief import Belief


def merwe_w0(n, alpha, beta, kappa):
    lam = alpha**2 * (n + kappa) - n
    wm0 = lam / (n + lam)
    return wm0, wm0 + 1 - alpha**2 + beta


def test_default_sigma_points_are_alpha_1_beta_2_kappa_0():
    """Kills: the defaults alpha = 1, beta = 2, kappa = 0 of UKFCore changed."""
    core = UKFCore(np.zeros(3), np.eye(3), (False, False, True))
    wm0, wc0 = merwe_w0(3, 1.0, 2.0, 0.0)
    assert core.points.Wm[0] == pytest.approx(wm0, abs=1e-15) and core.points.Wc[0] == pytest.approx(wc0)
    assert core.points.Wm[1:] == pytest.approx(np.full(6, 1 / 6))


def test_configured_alpha_beta_kappa_reach_the_sigma_points():
    """Kills: the spec's alpha, beta, kappa handed to UKFCore in the wrong places or dropped."""
    sensors = {"enc": StubEncoders(), "gps": StubSensor(PositionModel(1.0))}
    spec = {"type": "ukf", "prediction": {"source": "encoders", "sensor": "enc"}, "updates": ["gps"],
            "alpha": 0.5, "beta": 1.0, "kappa": 2.0}
    est = make_estimator(spec, None, sensors, None, Belief(0.0, np.zeros(3)), "<test>")
    wm0, wc0 = merwe_w0(3, 0.5, 1.0, 2.0)
    assert est.core.points.Wm[0] == pytest.approx(wm0) and est.core.points.Wc[0] == pytest.approx(wc0)


class TurnInPlace:
    """phi' = u: the heading advances by u, x and y stay."""

    def f(self, x, u):
        return np.asarray(x, float) + np.array([0.0, 0.0, u[0]])

    def jacobians(self, x, u):
        return np.eye(3), np.array([[0.0], [0.0], [1.0]])


def test_prediction_across_pi_is_rewrapped():
    """A heading 0.01 rad short of pi turned by 0.02 rad is -pi + 0.01, not pi + 0.01 (the
    angle-aware sigma-point mean already gives it; the explicit wrap only maps exactly pi to -pi)."""
    core = UKFCore(np.array([1.0, 2.0, np.pi - 0.01]), np.diag([0.1, 0.1, 1e-4]), (False, False, True))
    core.predict(TurnInPlace(), np.array([0.02]), np.array([[1e-6]]), np.zeros((3, 3)))
    assert -np.pi <= core.x[2] < np.pi
    assert core.x[2] == pytest.approx(-np.pi + 0.01, abs=1e-9)
    assert core.P[2, 2] == pytest.approx(1e-4 + 1e-6, rel=1e-9)


@pytest.mark.parametrize("kind", ["ekf", "ukf"])
def test_pose_filters_wrap_the_heading_only(kind):
    """The pose filters' cores know the heading (and only it) is an angle.
    Kills: the angle mask (False, False, True) of EKFLocalizer / UKFLocalizer.make_core changed."""
    sensors = {"enc": StubEncoders(), "gps": StubSensor(PositionModel(1.0))}
    spec = {"type": kind, "prediction": {"source": "encoders", "sensor": "enc"}, "updates": ["gps"]}
    est = make_estimator(spec, None, sensors, None, Belief(0.0, np.zeros(3)), "<test>")
    assert est.core.angular.tolist() == [False, False, True]
