"""Book Example 9.7 (C22): the ceiling camera's model (9.135a)-(9.138b), the image error and its
dynamics (9.142)-(9.143), and the disturbed plant of (9.147a) (fast parts; the closed loop is in
tests/test_vision_scenarios.py)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from wmr_sense.control.base import make_controller
from wmr_sense.robots import load_robot
from wmr_sense.vision.ceiling import ceiling_image

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def robot():
    return load_robot(ROOT / "robots" / "ceiling_camera_robot.yaml")


def test_image_model_is_G_x_plus_F_and_its_jacobian_9_138b():
    """(9.137a): f = G x + F with G of (9.137c) and F its constant column (printed as a 2x2
    matrix in the book); (9.138b): f' = J_im (v, omega), J_im = [[lam cos(phi - phi0), 0],
    [lam sin(phi - phi0), 0], [0, 1]], for R(phi0) of (9.136)."""
    lam, phi0, cw, cim = 1.7, -0.6, np.array([0.4, -1.2]), np.array([3.0, 2.0])
    x = np.array([1.3, -0.4, 0.9])
    c, s = np.cos(phi0), np.sin(phi0)
    G = np.array([[lam * c, lam * s, 0], [-lam * s, lam * c, 0], [0, 0, 1]])
    F = np.array([-lam * (cw[0] * c + cw[1] * s) + cim[0], lam * (cw[0] * s - cw[1] * c) + cim[1], 0.0])
    assert np.allclose(ceiling_image(x, lam, phi0, cw, cim), G @ x + F, atol=1e-12)
    v, w, h = 0.7, -0.3, 1e-6
    rate = np.array([v * np.cos(x[2]), v * np.sin(x[2]), w])
    fd = (ceiling_image(x + h * rate, lam, phi0, cw, cim) - ceiling_image(x - h * rate, lam, phi0, cw, cim)) / (2 * h)
    J = np.array([[lam * np.cos(x[2] - phi0), 0], [lam * np.sin(x[2] - phi0), 0], [0, 1]])
    assert np.allclose(fd, J @ [v, w], atol=1e-8)


def test_error_dynamics_9_143(robot):
    """eps = E (f_d - f) of (9.142) moves as (9.143) for unicycle motions of the robot and the
    desired trajectory imaged with the same (unknown) lambda."""
    law = make_controller({"type": "ceiling_adaptive_robust", "camera": "ceiling", "phi0_deg": -35.0},
                          robot, "<test>")
    lam, phi0 = 0.8, np.radians(-35.0)
    x, xd = np.array([0.3, -0.5, 0.4]), np.array([1.1, 0.2, 1.0])
    v, w, vd, wd, h = 0.6, -0.2, 1.0, 0.5, 1e-6

    def eps(dt):
        p = x + dt * np.array([v * np.cos(x[2]), v * np.sin(x[2]), w])
        pd = xd + dt * np.array([vd * np.cos(xd[2]), vd * np.sin(xd[2]), wd])
        return law.image_error(ceiling_image(p, lam, phi0, (0, 0), (0, 0)), ceiling_image(pd, lam, phi0, (0, 0), (0, 0)))

    e = eps(0.0)
    rate = (eps(h) - eps(-h)) / (2 * h)
    book = [w * e[1] - lam * v + lam * vd * np.cos(e[2]), -w * e[0] + lam * vd * np.sin(e[2]), wd - w]
    assert np.allclose(rate, book, atol=1e-7)


def test_disturbance_is_bounded_held_and_seeded(robot):
    ds = np.array([robot.disturbance(t) for t in np.arange(0.0, 2.0, 0.001)])
    assert np.abs(ds).max() <= 1.0 and np.abs(ds).max() > 0.95
    assert np.allclose(ds[:10], ds[0]) and not np.allclose(ds[10], ds[0])      # held 10 ms
    assert abs(ds.mean()) < 0.1
    s = robot.initial_state(0.0, 0.0, 0.0)
    a = robot.state_derivative(s, [0.0, 0.0], t=0.0)
    d = robot.disturbance(0.0)
    assert np.allclose(a[3:], [d[0] / 10.0, d[1] / 5.0])
    assert np.allclose(robot.state_derivative(s, [0.0, 0.0])[3:], 0.0)


def test_bad_lambda_bounds_are_config_errors(robot):
    from wmr_sense.errors import ConfigError

    with pytest.raises(ConfigError, match="lambda0"):
        make_controller({"type": "ceiling_adaptive_robust", "camera": "c", "lambda0": 3.0}, robot, "s.yaml")
