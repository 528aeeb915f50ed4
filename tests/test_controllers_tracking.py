"""C2 backstepping (5.59) and C3 point linearization (5.60-5.65, 5.69-5.71): closed-loop error
dynamics against their closed forms, and the (5.60b) and (5.71) misprints."""
import numpy as np
import pytest

from control_helpers import build, diff_drive, dynamic_diff_drive, simulate
from wmr_sense.control.lyapunov import c1_law, robot_frame_error
from wmr_sense.control.point_linearization import point_ahead, point_velocity
from wmr_sense.belief import Belief

CIRCLE = {"type": "circle", "center": [0.0, 0.0], "radius_m": 1.0, "speed_m_s": 0.5}
EIGHT = {"type": "figure_eight", "center": [0.0, 0.0], "half_length_m": 2.0, "half_width_m": 1.0, "period_s": 30}


def test_c2_velocity_errors_decay_as_5_59c():
    rob = dynamic_diff_drive()
    spec = {"type": "lyapunov_backstepping", "K_x": 1.0, "K_phi": 2.0, "K_a": 20.0, "K_b": 6.0}
    ctl, ref = build(spec, rob, CIRCLE)
    run = simulate(ctl, rob, ref, [0.2, -0.3, 0.4, 0.0, 0.0], 3.0, 0.001)
    vc = np.array([c1_law(robot_frame_error(x[:3], ref.sample(t).pose), *ref.sample(t).twist, 1.0, 2.0)
                   for t, x in zip(run.t, run.x)])
    err = vc - run.x[:, 3:5]
    pred = err[0] * np.exp(-np.outer(run.t, [20.0 / 10.0, 6.0 / 2.0]))
    assert np.max(np.abs(err - pred)) < 2e-3 * np.max(np.abs(err[0]))


def test_c2_tracks_and_V_non_increasing_once_velocities_match():
    rob = dynamic_diff_drive()
    spec = {"type": "lyapunov_backstepping", "K_x": 2.0, "K_phi": 3.0, "K_a": 50.0, "K_b": 10.0}
    ctl, ref = build(spec, rob, CIRCLE)
    ref0 = ref.sample(0.0)
    x0 = [0.5, -0.3, 0.8, *c1_law(robot_frame_error([0.5, -0.3, 0.8], ref0.pose), *ref0.twist, 2.0, 3.0)]
    run = simulate(ctl, rob, ref, x0, 8.0, 0.002)
    e = np.array([robot_frame_error(x[:3], ref.sample(t).pose) for t, x in zip(run.t, run.x)])
    V = 0.5 * (e[:, 0] ** 2 + e[:, 1] ** 2) + 1 - np.cos(e[:, 2])
    assert np.all(np.diff(V) <= 1e-7) and V[-1] < 1e-2 * V[0]


def test_5_60b_point_velocity_corrected_not_printed():
    pose, v, w, c, dt = np.array([0.3, -0.2, 0.9]), 0.7, 0.4, 0.25, 1e-6
    rob = diff_drive()
    p1 = point_ahead(rob.step(pose, [v, w], dt), c)
    p0 = point_ahead(rob.step(pose, [v, w], -0.0), c)
    fd = (p1 - p0) / dt
    assert fd == pytest.approx(point_velocity(pose, v, w, c), abs=1e-5)
    printed_x = v * np.sin(pose[2]) - c * w * np.sin(pose[2])
    assert abs(fd[0] - printed_x) > 0.1


@pytest.mark.parametrize("K", [(1.0, 1.0), (2.0, 0.5)])
def test_c3_error_obeys_x_dot_plus_Kx_x_zero(K):
    rob = diff_drive()
    spec = {"type": "point_linearization", "c_m": 0.2, "K_x": K[0], "K_y": K[1]}
    ctl, ref = build(spec, rob, EIGHT)
    run = simulate(ctl, rob, ref, [0.4, -0.3, 0.5], 4.0, 0.001)
    err = np.array([ref.sample(t).pose[:2] - point_ahead(x, 0.2) for t, x in zip(run.t, run.x)])
    pred = err[0] * np.exp(-np.outer(run.t, K))
    assert np.max(np.abs(err - pred)) < 2e-3


def torque_run(printed: bool):
    """C3 on the dynamic plant, started with v = v_d: the point error then follows the kinematic
    closed form e^{-K t} exactly.  ``printed`` applies the book's (5.71) E^-1 (D K v~ + v_d' + C v)
    instead of the corrected E^-1 (D (K v~ + v_d') + C v).  Returns the deviation from e^{-K t}."""
    rob = dynamic_diff_drive(c1_N_s=0.5, c2_N_m_s=0.05)
    spec = {"type": "point_linearization", "c_m": 0.2, "K_x": 1.0, "K_y": 1.0, "K_v": 8.0, "K_omega": 8.0}
    fast = dict(EIGHT, period_s=10.0)
    ctl, ref = build(spec, rob, fast)
    x, dt = np.array([0.4, -0.3, 0.5, 0.0, 0.0]), 0.001
    x[3:] = ctl.kinematic(Belief(0.0, x), ref, 0.0)[0]
    e0 = ref.sample(0.0).pose[:2] - point_ahead(x, 0.2)
    dev = []
    for k in range(2000):
        t = k * dt
        b = Belief(t, x)
        u = ctl.command(b, ref, t)
        if printed:
            cmd, rate, vel = ctl.kinematic(b, ref, t)
            D, C, E = rob.reduced_dynamics(x)
            u = np.linalg.solve(E, D @ (8.0 * (cmd - vel)) + rate + C @ vel)
        x = rob.step(x, u, dt)
        e = ref.sample(t + dt).pose[:2] - point_ahead(x, 0.2)
        dev.append(np.max(np.abs(e - e0 * np.exp(-(t + dt)))))
    return np.max(dev)


def test_5_71_corrected_keeps_the_kinematic_closed_loop_printed_does_not():
    good, bad = torque_run(False), torque_run(True)
    assert good < 1e-3
    assert bad > 20 * good


def _closed_form(A, x0, times):
    from scipy.linalg import expm
    return np.array([(expm(A * t) @ x0)[0] for t in times])


def test_c9_kinematic_dynamic_extension_error_is_second_order():
    rob = diff_drive()
    ctl, ref = build({"type": "dynamic_linearization", "K0": 4.0, "K1": 4.0}, rob, CIRCLE)
    run = simulate(ctl, rob, ref, [1.1, -0.1, np.pi / 2 + 0.1], 3.0, 0.001)
    e = np.array([ref.sample(t).pose[:2] - x[:2] for t, x in zip(run.t, run.x)])
    r0 = ref.sample(0.0)
    de0 = r0.dp - 0.5 * np.array([np.cos(run.x[0, 2]), np.sin(run.x[0, 2])])    # xi(0) = |p_d'(0)| = 0.5
    A = np.array([[0.0, 1.0], [-4.0, -4.0]])
    for i in range(2):
        pred = _closed_form(A, [e[0, i], de0[i]], run.t[::100])
        assert e[::100, i] == pytest.approx(pred, abs=3e-3)
    assert np.hypot(*e[-1]) < 0.02


def test_c9_torque_plant_error_is_third_order():
    rob = dynamic_diff_drive(c1_N_s=0.3)
    ctl, ref = build({"type": "dynamic_linearization", "K0": 8.0, "K1": 12.0, "K2": 6.0}, rob, CIRCLE)
    r0 = ref.sample(0.0)
    x0 = np.array([1.05, -0.05, r0.pose[2], 0.5, 0.5])       # on the reference's speed, 5 cm off
    run = simulate(ctl, rob, ref, x0, 2.0, 0.001)
    e = np.array([ref.sample(t).pose[:2] - x[:2] for t, x in zip(run.t, run.x)])
    ph = x0[2]
    dy0 = x0[3] * np.array([np.cos(ph), np.sin(ph)])
    ddy0 = r0.accel[0] * np.array([np.cos(ph), np.sin(ph)]) + x0[3] * x0[4] * np.array([-np.sin(ph), np.cos(ph)])
    A = np.array([[0, 1, 0], [0, 0, 1], [-8.0, -12.0, -6.0]])
    for i in range(2):
        pred = _closed_form(A, [e[0, i], r0.dp[i] - dy0[i], r0.ddp[i] - ddy0[i]], run.t[::100])
        assert e[::100, i] == pytest.approx(pred, abs=2e-3)
    assert np.hypot(*e[-1]) < 0.25 * np.hypot(*e[0])


@pytest.mark.parametrize("spec", [{"type": "lyapunov_backstepping"}, {"type": "point_linearization"},
                                  {"type": "sliding_mode"}, {"type": "lyapunov_robust"}, {"type": "mrac"},
                                  {"type": "adaptive_backstepping"}, {"type": "dynamic_linearization"}])
def test_torque_laws_accept_a_pose_belief_with_twist(spec):
    """Estimate-fed: an estimator that holds only the pose gives the velocities as its twist."""
    motors = dict(torque_constant_N_m_A=0.05, back_emf_V_s_rad=0.05, resistance_ohm=1.0, gear_ratio=10.0)
    rob = dynamic_diff_drive(motors=motors)
    x = np.array([1.05, 0.02, 1.6, 0.4, 0.3])
    full = build(spec, rob, CIRCLE)[0].command(Belief(0.0, x), build(spec, rob, CIRCLE)[1], 0.0)
    ctl, ref = build(spec, rob, CIRCLE)
    pose_only = ctl.command(Belief(0.0, x[:3].copy(), twist=np.array([x[3], 0.0, x[4]])), ref, 0.0)
    assert pose_only == pytest.approx(full)
