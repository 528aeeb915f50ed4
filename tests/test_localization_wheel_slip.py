"""The wheel-slip process noise of the pose filters against the encoders' slip model: each wheel's
distance errs on its own by N(0, s^2 |ds_i|) (sensors/encoders.py), carried through the
differential drive's odometry (12.18a,b) by Monte-Carlo draws, and the straight-line closed form."""
from __future__ import annotations

import numpy as np
import pytest

from wmr_sense.config import PROJECT_ROOT
from wmr_sense.errors import ConfigError
from wmr_sense.estimators.motion import OdometryNoise
from wmr_sense.robots.loader import load_robot
from wmr_sense.sensors.odometry import body_increment

SIGMA = 0.002
ROBOT = load_robot(str(PROJECT_ROOT / "robots" / "pioneer.yaml"))
OFF = dict(slip_sigma_m_per_sqrt_m=0.0, lateral_sigma_m_per_sqrt_m=0.0, turn_sigma_rad_per_sqrt_rad=0.0,
           drift_sigma_rad_per_sqrt_m=0.0)


def wheel_draws(ds_right: float, ds_left: float, n: int = 40_000, seed: int = 5) -> np.ndarray:
    """(n, 3) body increments of wheels that rolled ds_right, ds_left plus each wheel's slip."""
    rng = np.random.default_rng(seed)
    out = np.empty((n, 3))
    for k in range(n):
        dl = np.array([ds_right + SIGMA * np.sqrt(abs(ds_right)) * rng.standard_normal(),
                       ds_left + SIGMA * np.sqrt(abs(ds_left)) * rng.standard_normal()])
        out[k] = body_increment(ROBOT, dl / ROBOT.wheel_radius)        # wheel order: right, left
    return out


@pytest.mark.parametrize("ds_right, ds_left", [(0.01, 0.01), (0.012, 0.008), (0.004, -0.004), (0.006, -0.002)],
                         ids=["straight", "arc", "pivot", "tight-arc"])
def test_wheel_slip_covariance_is_the_encoders_slip_through_the_odometry(ds_right, ds_left):
    draws = wheel_draws(ds_right, ds_left)
    u = body_increment(ROBOT, np.array([ds_right, ds_left]) / ROBOT.wheel_radius)
    Q = OdometryNoise(wheel_slip_sigma_m_per_sqrt_m=SIGMA, **OFF).increment_cov(u, half_track=ROBOT.half_track)
    C = np.cov(draws.T)
    idx = np.ix_([0, 2], [0, 2])
    assert Q[idx] == pytest.approx(C[idx], rel=0.03, abs=0.03 * np.sqrt(C[0, 0] * C[2, 2]))
    assert Q[1, 1] == 0.0 and C[1, 1] == 0.0                           # no side slip in the model


def test_straight_line_is_slip_over_root_two_and_drift_over_root_two_a():
    """1 m straight: along the track s / sqrt(2) = 1.41 mm, heading s / (sqrt(2) a) = 8.57 mrad."""
    Q = OdometryNoise(wheel_slip_sigma_m_per_sqrt_m=SIGMA, **OFF).increment_cov([1.0, 0.0, 0.0], half_track=0.165)
    assert np.sqrt(Q[0, 0]) == pytest.approx(0.0014142, rel=1e-4)
    assert np.sqrt(Q[2, 2]) == pytest.approx(0.0085710, rel=1e-4)
    assert Q[0, 2] == 0.0


def test_on_a_turn_the_wheels_give_less_heading_variance_than_drift_plus_turn():
    """|ds_R| + |ds_L| = 2 max(|dx|, a |dphi|): a turn with a |dphi| = |dx| gets half what the
    additive drift and turn terms of the same straight-line and pivot figures give."""
    a, dx = 0.165, 0.01
    u = [dx, 0.0, dx / a]
    wheels = OdometryNoise(wheel_slip_sigma_m_per_sqrt_m=SIGMA, **OFF).increment_cov(u, half_track=a)
    additive = OdometryNoise(**{**OFF, "drift_sigma_rad_per_sqrt_m": SIGMA / (np.sqrt(2) * a),
                                "turn_sigma_rad_per_sqrt_rad": SIGMA / np.sqrt(2 * a)}).increment_cov(u)
    assert wheels[2, 2] == pytest.approx(0.5 * additive[2, 2], rel=1e-9)
    assert wheels[0, 2] == pytest.approx(SIGMA ** 2 * 2 * dx / (4 * a), rel=1e-9)     # only the outer wheel rolls


def test_with_a_gyro_the_heading_is_the_gyros_and_the_wheels_add_to_the_distance_only():
    u = [0.012, 0.0, 0.004 / 0.165]
    Q = OdometryNoise(wheel_slip_sigma_m_per_sqrt_m=SIGMA, **OFF).increment_cov(u, gyro_var=1e-8, half_track=0.165)
    assert Q[2, 2] == 1e-8 and Q[0, 2] == 0.0
    assert Q[0, 0] == pytest.approx(SIGMA ** 2 * (0.016 + 0.008) / 4)


def test_wheel_slip_needs_a_half_track():
    with pytest.raises(ValueError, match="half track"):
        OdometryNoise(wheel_slip_sigma_m_per_sqrt_m=SIGMA).increment_cov([0.01, 0.0, 0.0])


def test_a_filter_without_a_differential_drive_refuses_wheel_slip():
    from estimation_helpers import StubEncoders
    from wmr_sense.belief import Belief
    from wmr_sense.estimators.base import make_estimator

    spec = {"type": "ekf", "prediction": {"source": "encoders", "sensor": "enc"},
            "process_noise": {"wheel_slip_sigma_m_per_sqrt_m": SIGMA}}
    with pytest.raises(ConfigError, match="wheel_slip_sigma_m_per_sqrt_m"):
        make_estimator(spec, None, {"enc": StubEncoders()}, None, Belief(0.0, np.zeros(3)), "<test>")
