"""C4 polar parking (5.73-5.82) against the book's T4 example (Sec 13.4)."""
import numpy as np
import pytest

from control_helpers import build, diff_drive, simulate
from wmr_sense.control.polar_parking import polar_error

GOAL = {"type": "goal", "pose": [0.0, 0.0, 0.0]}
T4 = {"type": "polar_parking", "K1": 3.0, "K2": 6.0, "q2": 1.0}


def test_t4_initial_polar_error_is_the_books():
    l, zeta, psi = polar_error([-1.0, 1.0, 3 * np.pi / 4])
    assert l == pytest.approx(np.sqrt(2.0))
    assert zeta == pytest.approx(-np.pi)
    assert psi == pytest.approx(-np.pi / 4)


def polar_history(run):
    """(l, zeta, psi) along a run, continued across 2 pi as the controller does."""
    ctl_state, prev = [], None
    for x in run.x:
        l, z, p = polar_error(x)
        if prev is not None:
            z = prev[0] + (z - prev[0] + np.pi) % (2 * np.pi) - np.pi
            p = prev[1] + (p - prev[1] + np.pi) % (2 * np.pi) - np.pi
        prev = (z, p)
        ctl_state.append((l, z, p))
    return np.array(ctl_state)


def test_t4_converges_and_V_decreases():
    robot = diff_drive()
    ctl, ref = build(T4, robot, GOAL)
    run = simulate(ctl, robot, ref, [-1.0, 1.0, 3 * np.pi / 4], 8.0, 0.002)
    lzp = polar_history(run)
    assert lzp[-1, 0] < 2e-4 and np.all(np.abs(lzp[-1, 1:]) < 5e-3), lzp[-1]
    assert np.all(np.abs(run.x[-1]) < 5e-3)
    # V = (q1 l^2 + zeta^2 + q2 psi^2)/2 with any q1 > 0 is non-increasing (5.81)
    for q1 in (0.5, 1.0, 4.0):
        V = 0.5 * (q1 * lzp[:, 0] ** 2 + lzp[:, 1] ** 2 + lzp[:, 2] ** 2)
        assert np.all(np.diff(V) <= 1e-6)
    # the first command turns the right way: zeta = -pi, omega = K2 zeta < 0 (no flip to +pi)
    assert run.u[0][1] == pytest.approx(6.0 * -np.pi, rel=1e-9)


def test_closed_loop_5_82_matches_simulation():
    robot = diff_drive()
    ctl, ref = build(T4, robot, GOAL)
    run = simulate(ctl, robot, ref, [-1.0, 1.0, 3 * np.pi / 4], 2.0, 0.0005)
    lzp = polar_history(run)
    d = np.gradient(lzp, run.t, axis=0)
    l, z, p = lzp[:, 0], lzp[:, 1], lzp[:, 2]
    K1, K2, q2 = 3.0, 6.0, 1.0
    pred = np.column_stack([-K1 * l * np.cos(z) ** 2,
                            -K2 * z - K1 * q2 * np.cos(z) * np.sinc(z / np.pi) * p,
                            K1 * np.cos(z) * np.sin(z)])
    assert np.max(np.abs(d[5:-5] - pred[5:-5])) < 5e-3 * np.max(np.abs(pred))


@pytest.mark.parametrize("x0", [-1.5, -0.5, 0.5, 1.5])
def test_fig_13_5b_starts_with_phi_pi_2_end_with_positive_velocity(x0):
    robot = diff_drive()
    ctl, ref = build(T4, robot, GOAL)
    run = simulate(ctl, robot, ref, [x0, 1.0, np.pi / 2], 6.0, 0.002)
    assert np.hypot(*run.x[-1, :2]) < 1e-3 and abs(run.x[-1, 2]) < 1e-2
    near = (np.hypot(run.x[:-1, 0], run.x[:-1, 1]) < 0.1) & (np.hypot(run.x[:-1, 0], run.x[:-1, 1]) > 1e-3)
    assert near.any() and np.all(run.u[near, 0] > 0)


def test_parks_at_a_goal_pose_away_from_the_origin():
    robot = diff_drive()
    ctl, ref = build(T4, robot, {"type": "goal", "pose": [2.0, 3.0, 90.0]})
    run = simulate(ctl, robot, ref, [1.0, 4.0, 3 * np.pi / 4 + np.pi / 2], 8.0, 0.002)
    assert np.allclose(run.x[-1, :2], [2.0, 3.0], atol=1e-3) and abs(run.x[-1, 2] - np.pi / 2) < 1e-2
