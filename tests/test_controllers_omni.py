"""Omni dynamics (3.76)/(3.77) with the a1/b2 corrections, and C7/C8 on the T7/T8 robot."""
import numpy as np
import pytest

from control_helpers import T7_REFERENCE, build, dynamic_omni, simulate
from wmr_sense.control.omni_control import desired


def newton_euler_accel(g, state, tau):
    """Independent derivation: wheel I_o th'' + beta th' = K tau - r F (3.74), body m p'' = sum F e_i,
    I_Q phi'' = D sum F, rolling r th_i' = e_i . v + D phi' (3.75) -> solve for the accelerations."""
    r, D, m, IQ, Io, beta, K = (g.wheel_radius_m, g.wheel_distance_m, g.mass_kg, g.inertia_kg_m2,
                                g.wheel_inertia_kg_m2, g.wheel_friction_kg_m2_s, g.torque_gain)
    phi, v, w = state[2], state[3:5], state[5]
    dirs = np.radians([120.0, 240.0, 360.0]) + phi
    E = np.column_stack([np.cos(dirs), np.sin(dirs)])              # world drive directions
    J = np.column_stack([E, np.full(3, D)]) / r                    # th' = J [v; w]
    # unknowns: acc (3); th'' = J acc + Jdot [v; w]; Jdot rows: d/dt e_i = w * perp(e_i)
    Jdot = np.column_stack([-E[:, 1] * w, E[:, 0] * w, np.zeros(3)]) / r
    M = np.diag([m, m, IQ])
    G = np.vstack([E.T, np.full((1, 3), D)])                       # generalized force of wheel forces
    # F = (K tau - I_o th'' - beta th') / r ;  M acc = G F
    th_dot = J @ np.array([*v, w])
    A = M + G @ (Io / r * J)
    rhs = G @ ((K * np.asarray(tau) - Io * (Jdot @ np.array([*v, w])) - beta * th_dot) / r)
    return np.linalg.solve(A, rhs)


def test_corrected_constants_match_newton_euler_printed_do_not():
    rob = dynamic_omni(wheel_friction_kg_m2_s=0.02)
    g = rob.geometry
    rng = np.random.default_rng(1)
    for _ in range(10):
        s = np.concatenate([rng.normal(size=3), rng.normal(size=3) * 0.3])
        tau = rng.normal(size=3)
        assert rob.state_derivative(s, tau)[3:] == pytest.approx(newton_euler_accel(g, s, tau), rel=1e-9, abs=1e-12)
    r, D, m, IQ, Io, beta, K = 0.0245, 0.178, 9.4, 11.25, 0.02108, 0.02, 1.0
    printed_a1 = -3 * beta * (3 * Io + 2 * m * r * r)
    printed_b2 = K * r / (3 * Io * D * D + IQ * r * r)
    assert abs(printed_a1 - rob.c["a1"]) > 0.5 * abs(rob.c["a1"])
    assert abs(printed_b2 - rob.c["b2"]) > 0.5 * abs(rob.c["b2"])


def test_world_B_matches_the_books_beta_form():
    rob = dynamic_omni()
    b1, b2 = rob.c["b1"], rob.c["b2"]
    for phi in np.linspace(-3, 3, 7):
        s3, c = np.sqrt(3), np.cos(phi)
        sn = np.sin(phi)
        book = np.array([[b1 * (-s3 * sn - c), b1 * (s3 * sn - c), 2 * b1 * c],
                         [b1 * (s3 * c - sn), b1 * (-s3 * c - sn), 2 * b1 * sn], [b2, b2, b2]])
        assert rob.input_matrix_world(phi) == pytest.approx(book)


def test_inverse_dynamics_equals_closed_form_5_110():
    rob = dynamic_omni(wheel_friction_kg_m2_s=0.01)
    c = rob.c
    s = np.array([0.1, 0.2, 0.7, 0.05, -0.02, 0.3])
    a0 = np.array([0.3, -0.2, 0.5])
    ctl, _ = build({"type": "omni_computed_torque"}, rob, T7_REFERENCE)
    tau = ctl.torques(a0, s)
    phi, (xd, yd, wd) = s[2], s[3:]
    be1, be2 = -np.sqrt(3) * np.sin(phi) - np.cos(phi), np.sqrt(3) * np.sin(phi) - np.cos(phi)
    be3, be4 = np.sqrt(3) * np.cos(phi) - np.sin(phi), -np.sqrt(3) * np.cos(phi) - np.sin(phi)
    X = a0[0] - c["a1"] * xd + c["a2"] * wd * yd
    Y = a0[1] - c["a1"] * yd - c["a2"] * wd * xd
    F = (a0[2] - c["a3"] * wd) / (3 * c["b2"])
    book = [be1 / (6 * c["b1"]) * X + be3 / (6 * c["b1"]) * Y + F,
            be2 / (6 * c["b1"]) * X + be4 / (6 * c["b1"]) * Y + F,
            np.cos(phi) / (3 * c["b1"]) * X + np.sin(phi) / (3 * c["b1"]) * Y + F]
    assert tau == pytest.approx(book)


@pytest.mark.parametrize("spec,heading_tol", [({"type": "omni_resolved_acceleration"}, 0.05),
                                              ({"type": "omni_computed_torque"}, 0.015)],
                         ids=["T7_table_5_1", "T8_table_5_2"])
def test_t7_t8_track_the_azimuth_path(spec, heading_tol):
    """The heading reference has kinks at 10 s and 20 s (phi_d' jumps by pi/20 rad/s): the PD
    loop on phi lags there by a few hundredths of a radian; position tracking is exact."""
    rob = dynamic_omni()
    ctl, ref = build(spec, rob, T7_REFERENCE)
    run = simulate(ctl, rob, ref, np.zeros(6), 22.0, 0.005, control_every=2)
    d = np.array([desired(ref, t)[0] for t in run.t])
    pos_err = np.hypot(*(run.x[:, :2] - d[:, :2]).T)
    assert np.max(pos_err) < 1e-3                        # "matches perfectly" (Fig 5.17)
    assert np.max(np.abs(run.x[:, 2] - d[:, 2])) < heading_tol
    assert run.x[-1, :2] == pytest.approx([0.05 * 18 / np.sqrt(2)] * 2, abs=1e-3)
    assert run.x[-1, 2] == pytest.approx(np.pi / 2, abs=heading_tol / 2)


def test_c8_error_dynamics_5_116():
    rob = dynamic_omni()
    ctl, ref = build({"type": "omni_computed_torque"}, rob, T7_REFERENCE)
    x0 = np.array([0.02, -0.01, 0.1, 0.0, 0.0, 0.0])
    run = simulate(ctl, rob, ref, x0, 2.0, 0.002)
    e = np.array([x[:3] - desired(ref, t)[0] for t, x in zip(run.t, run.x)])
    de = np.array([x[3:] - desired(ref, t)[1] for t, x in zip(run.t, run.x)])
    # closed form of e'' + K_d e' + K_p e = 0 per axis, from e(0), e'(0)
    from scipy.linalg import expm
    for i, (kp, kd) in enumerate([(40, 70), (30, 55), (20, 10)]):
        A = np.array([[0, 1], [-kp, -kd]])
        pred = np.array([(expm(A * t) @ [e[0, i], de[0, i]])[0] for t in run.t[::50]])
        assert e[::50, i] == pytest.approx(pred, abs=3e-3 * max(abs(e[0, i]), 1e-3))
