"""Example 12.5: the sonar-plane geometry number, the corrected C(k), and the EKF run."""
import math

import numpy as np
import pytest

from wmr_sense.estimators.ekf import EKFCore
from wmr_sense.estimators.example_12_5 import (Example125Measurement, Example125Motion, plane_distance,
                                               plane_visible, sonar_pose)
from wmr_sense.estimators.kalman import is_spd

POSE0 = np.array([1.4, 1.3, math.radians(45.0)])
OFFSET = (0.5, 0.5, 0.0)
PLANE = (7.0, math.radians(45.0))


def test_initial_sonar_reading_4_5908117():
    np.testing.assert_allclose(sonar_pose(POSE0, OFFSET)[:2], [2.1071068, 1.3], atol=1e-7)
    assert plane_distance(POSE0, OFFSET, PLANE) == pytest.approx(4.5908117, abs=1e-7)
    assert plane_visible(POSE0, OFFSET, PLANE, math.radians(15.0))
    assert not plane_visible(POSE0 + [0, 0, math.radians(20.0)], OFFSET, PLANE, math.radians(15.0))


def test_corrected_c_row_matches_finite_differences_and_the_book_sign_does_not():
    m, book = Example125Measurement(OFFSET, PLANE), Example125Measurement(OFFSET, PLANE, book_sign=True)
    x = POSE0 + [0.2, -0.1, 0.3]
    eps = 1e-6
    num = np.stack([(m.h(x + d) - m.h(x - d)) / (2 * eps) for d in np.eye(3) * eps], axis=1)
    np.testing.assert_allclose(m.H(x), num, atol=1e-8)
    assert not np.allclose(book.H(x)[3, 2], num[3, 2])
    assert book.H(x)[3, 2] == pytest.approx(-num[3, 2])


@pytest.mark.parametrize("true_jacobian", [False, True])
def test_ekf_of_example_12_5_runs_and_stays_positive_definite(true_jacobian):
    rng = np.random.default_rng(0)
    T = 0.1
    motion = Example125Motion(T, true_jacobian)
    model = Example125Measurement(OFFSET, PLANE)
    core = EKFCore(POSE0, 0.01 * np.eye(3), (False, False, True))
    Q = np.diag([0.1, 0.1, 0.1])                      # the book's Q (applied per step)
    truth = POSE0.copy()
    u = np.array([0.3, 0.0])                           # along the 45 deg line (Fig 12.16)
    for _ in range(100):
        truth = motion.f(truth, u)
        core.predict(motion, u, np.zeros((2, 2)), Q)
        z = model.h(truth) + rng.normal(size=4) * math.sqrt(1e-3)
        core.correct(z, model, core.innovation(z, model))
        assert is_spd(core.P)
    assert np.linalg.norm(core.x[:2] - truth[:2]) < 0.1
