"""The (3.30)/(7.88) differential-drive plant: yaw gain, Lagrangian cross-check, motors, push."""
import numpy as np
import pytest

from control_helpers import dynamic_diff_drive


def test_book_and_physical_yaw_gain():
    tau = np.array([0.3, -0.1])
    for gain, k in (("book", 2.0), ("physical", 1.0)):
        rob = dynamic_diff_drive(yaw_gain=gain)
        d = rob.state_derivative(rob.initial_state(0, 0, 0.3), tau)
        assert d[3] == pytest.approx((tau[0] + tau[1]) / (10.0 * 0.05))               # (3.30a)
        assert d[4] == pytest.approx(k * 0.2 * (tau[0] - tau[1]) / (2.0 * 0.05))      # (3.30b)


def test_physical_gain_matches_the_corrected_lagrangian_of_example_3_1():
    """(3.35) kinetic energy, differentiated (3.37) with the corrected (3.38) /(4a^2) terms,
    beta = b = I_o = 0: [[D11, D12], [D12, D11]] theta'' = tau."""
    m, I, r, a = 10.0, 2.0, 0.05, 0.2
    D11 = m * r**2 / 4 + I * r**2 / (4 * a**2)
    D12 = m * r**2 / 4 - I * r**2 / (4 * a**2)
    tau = np.array([0.3, -0.1])
    th_dd = np.linalg.solve([[D11, D12], [D12, D11]], tau)
    v_dot, w_dot = r * th_dd.sum() / 2, r * (th_dd[0] - th_dd[1]) / (2 * a)
    rob = dynamic_diff_drive(yaw_gain="physical")
    d = rob.state_derivative(rob.initial_state(0, 0, 0), tau)
    assert d[3:] == pytest.approx([v_dot, w_dot])


def test_friction_terminal_speed_7_88():
    rob = dynamic_diff_drive(c1_N_s=2.0)
    x = rob.initial_state(0, 0, 0)
    for _ in range(400):
        x = rob.step(x, [0.5, 0.5], 0.1)
    assert x[3] == pytest.approx(1.0 / 2.0, rel=1e-4)      # c1 v = u1 = tau_r + tau_l


def test_motor_no_load_speed_and_inverse():
    motors = dict(torque_constant_N_m_A=0.05, back_emf_V_s_rad=0.05, resistance_ohm=1.0, gear_ratio=10.0)
    rob = dynamic_diff_drive(motors=motors)
    assert rob.input_names == ("volt_r", "volt_l")
    x = rob.initial_state(0, 0, 0)
    for _ in range(600):
        x = rob.step(x, [6.0, 6.0], 0.05)
    assert rob.wheel_rates(x) == pytest.approx([6.0 / 0.5, 6.0 / 0.5], rel=1e-4)   # V = N K_b theta'
    s = np.array([0, 0, 0, 0.4, 0.3])
    assert rob.torques(s, rob.torque_to_input([0.2, -0.3], s)) == pytest.approx([0.2, -0.3])


def test_push_in_a_window_needs_time():
    rob = dynamic_diff_drive(push={"force_N": -200.0, "start_s": 1.0, "end_s": 2.0})
    x = rob.initial_state(0, 0, 0)
    assert rob.step(x, [0, 0], 0.1, t=0.0)[3] == 0.0
    assert rob.step(x, [0, 0], 0.1, t=1.5)[3] == pytest.approx(-200.0 / 10.0 * 0.1)
    with pytest.raises(ValueError):
        rob.step(x, [0, 0], 0.1)


def test_a_push_in_a_window_leaves_the_pose_rates_without_the_time_and_runs_in_the_loop(tmp_path):
    """The pose rates do not depend on the push, so a caller without the time (the loop's truth)
    gets them; the scenario of T3 with its push moved into a window runs, and before the window
    opens it moves exactly as the same robot without a push."""
    import yaml
    from wmr_sense.sim.loop import run_loop
    from wmr_sense.sim.scenario import load_scenario

    rob = dynamic_diff_drive(push={"force_N": -200.0, "start_s": 1.0, "end_s": 2.0})
    x = np.array([0.1, 0.2, 0.3, 0.4, 0.5])
    inside = rob.state_derivative(x, [0.1, 0.2], t=1.5)
    assert np.array_equal(rob.state_derivative(x, [0.1, 0.2])[:3], inside[:3])
    base = yaml.safe_load(open("scenarios/book/t3_robust_push.yaml"))
    runs = {}
    for name, push in (("window", {"force_N": -200.0, "start_s": 0.5, "end_s": 0.8}), ("none", {"force_N": 0.0})):
        sc = dict(base, duration_s=1.0)
        sc["robot"] = dict(sc["robot"], geometry=dict(sc["robot"]["geometry"], push=push))
        path = tmp_path / f"{name}.yaml"
        path.write_text(yaml.safe_dump(sc))
        runs[name] = run_loop(load_scenario(path))
    w, n = runs["window"].log.signals(), runs["none"].log.signals()
    before = np.asarray(w["time_s"]) <= 0.5
    assert before.sum() > 10
    assert np.array_equal(np.asarray(w["true_x"])[before], np.asarray(n["true_x"])[before])
    assert not np.array_equal(np.asarray(w["true_v"]), np.asarray(n["true_v"]))
