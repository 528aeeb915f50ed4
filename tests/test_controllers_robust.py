"""Adaptive and robust tracking on the dynamic diff drive: C17 MRAC (T1), C17b adaptive
backstepping (T2), C19/C20 sliding mode with boundary layer, C21 Lyapunov robust (T3)."""
import numpy as np
import pytest

from control_helpers import build, dynamic_diff_drive, simulate
from wmr_sense.control.sliding_mode import polar_state

CIRCLE = {"type": "circle", "center": [0.0, 0.0], "radius_m": 1.0, "speed_m_s": 0.5}
LINE45 = {"type": "line", "start": [0.0, 0.0], "heading_deg": 45.0, "speed_m_s": 0.5 * np.sqrt(2)}


def reaching_time(run, ref, tol=0.05):
    """Last time the position error exceeds ``tol``."""
    e = np.array([np.hypot(*(x[:2] - ref.sample(t).pose[:2])) for t, x in zip(run.t, run.x)])
    bad = np.nonzero(e > tol)[0]
    return run.t[bad[-1]] if len(bad) else 0.0, e


def test_t1_mrac_estimates_move_to_the_true_mass_and_inertia():
    rob = dynamic_diff_drive(mass_kg=1.0, inertia_kg_m2=0.5)
    ctl, ref = build({"type": "mrac", "mass0_kg": 4.0, "inertia0_kg_m2": 2.0}, rob, CIRCLE)
    run = simulate(ctl, rob, ref, [0.0, 0.0, 0.0, 0.0, 0.0], 10.0, 0.005)
    assert ctl.theta[0] == pytest.approx(1.0, abs=0.1) and ctl.theta[2] == pytest.approx(0.5, abs=0.1)
    t_adapt, e = reaching_time(run, ref)
    fixed, _ = build({"type": "mrac", "mass0_kg": 4.0, "inertia0_kg_m2": 2.0, "adapt": False}, rob, CIRCLE)
    t_fixed, _ = reaching_time(simulate(fixed, rob, ref, [0.0] * 5, 10.0, 0.005), ref)
    assert t_adapt < t_fixed and e[-1] < 0.03


@pytest.mark.parametrize("case", ["line", "circle"])
def test_t2_adaptive_backstepping_reaching_times(case):
    """Book: line 2 s ("initially moves backward"), circle 1.5 s ("moves immediately toward the
    circle"); K1..K3 are not given, K = (3, 5, 2) chosen; the notes' tolerance is +-30-50 %."""
    rob = dynamic_diff_drive(mass_kg=20.0, inertia_kg_m2=10.0, wheel_radius_m=0.1, half_track_m=0.25)
    D, _, E = rob.reduced_dynamics()
    assert 1 / (20.0 * 0.1) == 0.5 and E[1, 0] / D[1, 1] == pytest.approx(0.5)     # beta1 = beta2 = 0.5
    refd, x0, book = (LINE45, [1.0, 0, 0, 0, 0], 2.0) if case == "line" else (CIRCLE, [0.0] * 5, 1.5)
    ctl, ref = build({"type": "adaptive_backstepping", "K1": 3.0, "K2": 5.0, "K3": 2.0}, rob, refd)
    run = simulate(ctl, rob, ref, x0, 5.0, 0.002)
    t_reach, e = reaching_time(run, ref)
    assert t_reach == pytest.approx(book, rel=0.3)
    assert e[-1] < 0.01
    early = run.x[:250, 3]
    assert early.min() < -0.5 if case == "line" else early.min() >= 0.0


def test_c17b_lyapunov_V0_non_increasing_from_matched_start():
    from wmr_sense.control.lyapunov import c1_law, robot_frame_error
    rob = dynamic_diff_drive(mass_kg=20.0, inertia_kg_m2=10.0, wheel_radius_m=0.1, half_track_m=0.25)
    ctl, ref = build({"type": "adaptive_backstepping", "K1": 3.0, "K2": 5.0, "K3": 2.0, "theta0": [2.0, 2.0]},
                     rob, CIRCLE)
    p0 = np.array([0.8, 0.3, 1.2])
    r0 = ref.sample(0.0)
    vm0 = c1_law(robot_frame_error(p0, r0.pose), *r0.twist, 3.0, 2.0, 5.0)
    run = simulate(ctl, rob, ref, [*p0, *vm0], 2.0, 0.001)
    V = []
    for t, x in zip(run.t, run.x):
        r = ref.sample(t)
        e = robot_frame_error(x[:3], r.pose)
        vm = c1_law(e, *r.twist, 3.0, 2.0, 5.0)
        V.append(0.5 * (e[0] ** 2 + e[1] ** 2) + (1 - np.cos(e[2])) / 5.0 + 0.5 * np.sum((x[3:] - vm) ** 2))
    V = np.array(V)   # theta0 = true 1/beta: the parameter part of V starts at 0 and stays small
    assert np.all(np.diff(V) <= 2e-5) and V[-1] < 0.05 * V[0]


def sliding_run(kind, U, push=None, mismatch=1.0, T=6.0):
    """C19 on a circle; C20 on a line whose heading is never tangent to a circle about the pole
    (7.90) - a circle about the pole is exactly the excluded case."""
    geometry = {"c1_N_s": 0.5, "c2_N_m_s": 0.02}
    if push is not None:
        geometry["push"] = {"force_N": push, "start_s": 0.0}
    rob = dynamic_diff_drive(**geometry)
    spec = {"type": kind, "boundary_layer": U, "K1": 1.0, "K2": 1.0, "model_mass_kg": 10.0 * mismatch,
            "model_inertia_kg_m2": 2.0 * mismatch}
    ref_spec = dict(CIRCLE, center=[0.0, 0.0], radius_m=1.5)
    if kind == "polar_sliding_mode":
        spec["origin"] = [-3.0, -1.0]
        ref_spec = {"type": "line", "start": [0.0, 0.0], "speed_m_s": 0.5}
    ctl, ref = build(spec, rob, ref_spec)
    r0 = ref.sample(0.0)
    x0 = [r0.pose[0] + 0.1, r0.pose[1] - 0.1, r0.pose[2] + 0.2, 0.3, 0.0]
    return simulate(ctl, rob, ref, x0, T, 0.002), ref


def test_c19_tracks_under_mismatch_and_push():
    run, ref = sliding_run("sliding_mode", 0.05, push=-3.0, mismatch=1.2, T=8.0)
    _, e = reaching_time(run, ref)
    assert e[-1] < 0.025 and np.all(np.diff(e[-2000:]) < 0)


def test_c20_drives_l_and_phi_errors_to_zero_under_mismatch_and_push():
    """The surfaces' targets l~ -> 0, phi~ -> 0 are reached fast; the along-track (polar-angle)
    error then decays only at the rate v_d / (l cos(psi - phi)) (with l = l_d, phi = phi_d the
    kinematics give psi~' = -(v_d / (l cos(psi - phi))) sin psi~), here about 0.1 /s."""
    run, ref = sliding_run("polar_sliding_mode", 0.05, push=-3.0, mismatch=1.2, T=6.0)
    o = np.array([-3.0, -1.0])
    x, r = run.x[-1], ref.sample(run.t[-1])
    l, ld = np.hypot(*(x[:2] - o)), np.hypot(*(r.pose[:2] - o))
    assert abs(l - ld) < 1e-2 and abs(x[2] - r.pose[2]) < 1e-2
    _, e = reaching_time(run, ref)
    assert e[-1] < 0.5 * e[0]
    psit, rate = [], []
    for t, x in zip(run.t, run.x):
        r = ref.sample(t)
        l, psi, *_ = polar_state(x[:2], x[2], 0, 0, o)
        psid = polar_state(r.pose[:2], 0, 0, 0, o)[1]
        psit.append(psi - psid)
        rate.append(r.twist[0] / (l * np.cos(psi - x[2])))
    psit, rate = np.array(psit), np.array(rate)
    k = len(run.t) // 2                    # from mid-run, once l~ and phi~ have converged
    pred = psit[k] * np.exp(-np.cumsum(rate[k:]) * 0.002)
    assert psit[-1] == pytest.approx(pred[-1], rel=0.1)


@pytest.mark.parametrize("kind", ["sliding_mode", "polar_sliding_mode"])
def test_boundary_layer_removes_chattering(kind):
    sgn_run, _ = sliding_run(kind, 0.0, push=-3.0, mismatch=1.2, T=3.0)
    sat_run, _ = sliding_run(kind, 0.05, push=-3.0, mismatch=1.2, T=3.0)
    flips = [int(np.sum(np.abs(np.diff(np.sign(np.diff(r.u[:, 0])))) > 0)) for r in (sgn_run, sat_run)]
    assert flips[0] > 5 * flips[1]


def test_7_93a_F_is_the_second_derivative_of_l():
    """l'' = v' cos(psi - phi) + F with F = (v^2/l) sin^2 + v omega sin (the book prints cos)."""
    rob = dynamic_diff_drive()
    x = np.array([1.0, 0.5, 0.3, 0.7, 0.4])
    u = np.array([0.2, 0.1])
    h = 1e-4
    ls = [polar_state(rob.step(x, u, dt)[:2], 0, 0, 0, np.zeros(2))[0] for dt in (0.0, h, 2 * h)]
    dd = (ls[2] - 2 * ls[1] + ls[0]) / h**2
    l, psi, dl, dpsi, F = polar_state(x[:2], x[2], x[3], x[4], np.zeros(2))
    vdot = rob.state_derivative(x, u)[3]
    a = psi - x[2]
    printed = (x[3] ** 2 / l) * np.sin(a) ** 2 + x[3] * x[4] * np.cos(a)
    assert dd == pytest.approx(vdot * np.cos(a) + F, abs=2e-3)
    assert abs(dd - (vdot * np.cos(a) + printed)) > 0.05


def robust_run(K, rho, push):
    rob = dynamic_diff_drive(mass_kg=10.0, push={"force_N": push, "start_s": 2.0})
    ctl, ref = build({"type": "lyapunov_robust", "K1": K, "K2": K, "rho_m_s2": rho}, rob,
                     {"type": "circle", "center": [0, 0], "radius_m": 2.0, "speed_m_s": 0.5})
    r0 = ref.sample(0.0)
    c = 0.2
    x0 = [r0.pose[0] - c * np.cos(r0.pose[2]), r0.pose[1] - c * np.sin(r0.pose[2]), r0.pose[2], 0.5, 0.25]
    run = simulate(ctl, rob, ref, x0, 12.0, 0.005)
    e = np.array([ctl.error(_b(x, t), ref, t)[0] for t, x in zip(run.t, run.x)])
    return e, ctl


def _b(x, t):
    from wmr_sense.belief import Belief
    return Belief(t, x)


def test_t3_robust_term_removes_the_push_deviation():
    """T3: a push (here -20 N on 10 kg = 2 m/s^2) leaves the nominal law (K = 0.16) with a
    persistent deviation; the robust term with rho above the push bound removes it and
    V = e^T P e decreases once the push acts."""
    e_nom, _ = robust_run(0.16, 0.0, -20.0)
    e_rob, ctl = robust_run(0.96, 3.0, -20.0)
    dev_nom = np.max(np.hypot(e_nom[-400:, 0], e_nom[-400:, 1]))
    dev_rob = np.max(np.hypot(e_rob[-400:, 0], e_rob[-400:, 1]))
    assert dev_nom > 1.0 and dev_rob < 0.05 * dev_nom
    # V = e^T P e falls before the push; under it |B^T P e| settles at the smoothing layer
    # delta rho_push / (rho - rho_push) = 0.01 * 2 / (3 - 2) = 0.02 (ultimate boundedness)
    V = np.einsum("ij,jk,ik->i", e_rob, ctl.P, e_rob)
    assert np.all(np.diff(V[:400]) <= 1e-12)
    z = np.linalg.norm(e_rob @ (ctl.P @ ctl.B), axis=1)
    assert z[-1] == pytest.approx(0.02, rel=0.1)


def test_c17_mrac_lyapunov_function_non_increasing():
    """(7.39)-(7.40): V = [e^2 + (b1 - 1)^2/g1 + (b2 - b_rv)^2/g2]/2 with b1 = m^/m, b2 = K_a/m and the
    effective gains g = gamma/m (the controller adapts m^ = m b1, K_a = m b2); V' = -b_rv e^2."""
    m, I = 1.0, 0.5
    rob = dynamic_diff_drive(mass_kg=m, inertia_kg_m2=I)
    spec = {"type": "mrac", "mass0_kg": 3.0, "inertia0_kg_m2": 1.5, "K_a0": 4.0, "K_b0": 2.0,
            "beta_rv": 10.0, "beta_romega": 10.0}
    ctl, ref = build(spec, rob, CIRCLE)
    from wmr_sense.belief import Belief
    x, dt, V = np.array([0.0, 0.0, 0.0, 0.0, 0.0]), 0.0005, []
    for k in range(4000):
        t = k * dt
        u = ctl.command(Belief(t, x), ref, t)
        if k > 0:
            e = x[3:5] - ctl.vm
            b = ctl.theta / np.array([m, m, I, I])
            g = np.array([10.0, 10.0, 10.0, 10.0]) / np.array([m, m, I, I])
            V.append(0.5 * (e[0] ** 2 + (b[0] - 1) ** 2 / g[0] + (b[1] - 10.0) ** 2 / g[1])
                     + 0.5 * (e[1] ** 2 + (b[2] - 1) ** 2 / g[2] + (b[3] - 10.0) ** 2 / g[3]))
        x = rob.step(x, u, dt)
    V = np.array(V)
    assert np.all(np.diff(V) <= 1e-3 * V[0]) and V[-1] < V[0]


def test_7_77_printed_feedforward_breaks_V0():
    """(7.77) with the book's v_d', omega_d' instead of v_m', omega_m': V0 is no longer monotone
    (shown with K4 = K5 = 1; a high K4 only shrinks the violation)."""
    from wmr_sense.control.lyapunov import c1_law, robot_frame_error
    from wmr_sense.belief import Belief
    rob = dynamic_diff_drive(mass_kg=20.0, inertia_kg_m2=10.0, wheel_radius_m=0.1, half_track_m=0.25)
    out = {}
    for printed in (False, True):
        ctl, ref = build({"type": "adaptive_backstepping", "K1": 3.0, "K2": 5.0, "K3": 2.0, "K4": 1.0, "K5": 1.0,
                          "theta0": [2.0, 2.0], "gamma1": 1e-9, "gamma2": 1e-9}, rob, CIRCLE)
        p0 = np.array([0.8, 0.3, 1.2])
        r0 = ref.sample(0.0)
        x = np.array([*p0, *c1_law(robot_frame_error(p0, r0.pose), *r0.twist, 3.0, 2.0, 5.0)])
        V, dt = [], 0.002
        for k in range(1000):
            t = k * dt
            r = ref.sample(t)
            e = robot_frame_error(x[:3], r.pose)
            vm = c1_law(e, *r.twist, 3.0, 2.0, 5.0)
            V.append(0.5 * (e[0] ** 2 + e[1] ** 2) + (1 - np.cos(e[2])) / 5.0 + 0.5 * np.sum((x[3:] - vm) ** 2))
            u = ctl.command(Belief(t, x), ref, t)
            if printed:   # swap v_m', omega_m' for v_d', omega_d' in a1, a2 (theta = 2 known)
                from wmr_sense.control.adaptive import kinematic_law
                _, dvm, _, _ = kinematic_law(Belief(t, x), ref, t, 3.0, 2.0, 5.0)
                corr = 2.0 * (np.asarray(r.accel) - dvm)
                ab = np.array([u[0] + u[1], u[0] - u[1]]) + corr
                u = np.array([(ab[0] + ab[1]) / 2, (ab[0] - ab[1]) / 2])
            x = rob.step(x, u, dt)
        out[printed] = np.array(V)
    assert np.all(np.diff(out[False]) <= 1e-6)
    assert np.max(np.diff(out[True])) > 1e-4


def test_7_87c_polar_angle_needs_atan2():
    """(7.87a) l' = v cos(psi - phi) holds with psi = atan2(y, x), not with the printed tan^-1(y/x)."""
    x, y, phi, v = -1.0, 0.5, 0.3, 0.8
    ldot = (x * v * np.cos(phi) + y * v * np.sin(phi)) / np.hypot(x, y)
    l, psi, dl, _, _ = polar_state([x, y], phi, v, 0.0, np.zeros(2))
    assert dl == pytest.approx(ldot)
    printed = np.arctan(y / x)
    assert abs(v * np.cos(printed - phi) - ldot) > 0.1


def test_c19_surface_energy_decreases_outside_the_boundary_layer():
    run, ref = sliding_run("sliding_mode", 0.05, push=-3.0, mismatch=1.2, T=2.0)
    from wmr_sense.control.sliding_mode import CartesianSliding, CartesianSlidingSpec
    from wmr_sense.belief import Belief
    ctl = CartesianSliding(CartesianSlidingSpec(type="sliding_mode"), dynamic_diff_drive())
    s = np.array([ctl.surfaces(Belief(t, x), ref, t)[0] for t, x in zip(run.t, run.x)])
    E = 0.5 * np.sum(s**2, axis=1)
    outside = np.all(np.abs(s[:-1]) > 0.1, axis=1)
    assert outside.sum() > 10 and np.all(np.diff(E)[outside] < 0)


def test_c17b_projection_bounds_are_validated():
    from wmr_sense.errors import ConfigError
    rob = dynamic_diff_drive()
    with pytest.raises(ConfigError, match="theta0"):
        build({"type": "adaptive_backstepping", "theta0": [20.0, 1.0]}, rob, CIRCLE)
