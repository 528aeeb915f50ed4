"""Invariant-manifold stabilizers C12-C16 against the book's T5a, T5b, T5c and T6 examples, the
(6.98) s4 and (6.123) s3 misprints, and the singular-set escape (6.132)."""
import warnings

import numpy as np
import pytest

from control_helpers import build, diff_drive, dynamic_diff_drive, rear_car, simulate
from wmr_sense.control.chained import (brockett_from_chain, manifold_coordinates, manifold_system, place_two_poles,
                                       unicycle_chain)
from wmr_sense.control.common import GainConditionWarning
from wmr_sense.control.dynamic_invariant import invariant_s3

GOAL = {"type": "goal", "pose": [0.0, 0.0, 0.0]}
T5B_START = [-1.5, 4.0, -2.3]


def test_t5b_derived_initial_values():
    z = unicycle_chain(T5B_START)
    x = brockett_from_chain(z)
    assert z == pytest.approx([-2.3, -1.98341, 3.78366], abs=1e-5)
    assert x[2] == pytest.approx(-3.00549, abs=1e-5)
    assert x[0] ** 2 + x[1] ** 2 == pytest.approx(9.22390, abs=1e-5)


def brockett_run(run):
    return np.array([brockett_from_chain(unicycle_chain(x[:3])) for x in run.x])


def test_t5b_P_and_s_follow_the_analytic_decays():
    rob = diff_drive()
    ctl, ref = build({"type": "invariant_manifold", "k1": 4.0, "k2": 10.0}, rob, GOAL)
    run = simulate(ctl, rob, ref, T5B_START, 0.5, 2.5e-4)
    b = brockett_run(run)
    P, s = b[:, 0] ** 2 + b[:, 1] ** 2, b[:, 2]
    assert P == pytest.approx(9.22390 * np.exp(-8.0 * run.t), rel=2e-2, abs=1e-6)
    assert s == pytest.approx(-3.00549 * np.exp(-10.0 * run.t), rel=2e-2, abs=1e-6)
    # the book's sampling dt = 0.01 s still converges quickly (Fig 13.7)
    run = simulate(ctl, rob, ref, T5B_START, 3.0, 0.01)
    assert np.all(np.abs(run.x[-1]) < 1e-3)


def test_c12_chained_form_equals_c13_brockett_form():
    """(6.81a) with H(s) = -k2 s in (z1, z2, z3) and (6.117a) in (x1, x2, x3) give the same u."""
    rng = np.random.default_rng(3)
    k1, k2 = 1.0, 3.0
    for _ in range(20):
        z = rng.normal(size=3)
        s = z[0] * z[1] - 2 * z[2]
        P = z[0] ** 2 + z[1] ** 2
        c12 = (-k1 * z[0] - z[1] * (-k2 * s) / P, -k1 * z[1] + z[0] * (-k2 * s) / P)
        x = brockett_from_chain(z)
        c13 = -k1 * x[:2] + k2 * (x[2] / P) * np.array([x[1], -x[0]])
        assert c12 == pytest.approx(c13)


def test_gain_condition_k2_gt_2k1_warns():
    with pytest.warns(GainConditionWarning):
        build({"type": "invariant_manifold", "k1": 4.0, "k2": 6.0}, diff_drive(), GOAL)


def test_kinematic_singular_start_escapes_and_converges():
    """Start (0, 2, 0): z1 = z2 = 0, s = -2 z3 = 4 != 0, the forbidden set M*."""
    rob = diff_drive()
    ctl, ref = build({"type": "invariant_manifold", "k1": 1.0, "k2": 3.0}, rob, GOAL)
    run = simulate(ctl, rob, ref, [0.0, 2.0, 0.0], 15.0, 0.002)
    assert run.u[0][0] != 0.0 and run.u[0][1] == 0.0        # (6.132): u1 = omega = 0, pure translation
    assert np.all(np.abs(run.x[-1]) < 1e-3)


def test_t5a_singular_start_escapes_and_parks_with_warned_gains():
    rob = dynamic_diff_drive(mass_kg=10.0, inertia_kg_m2=15.0)
    with pytest.warns(GainConditionWarning, match="6.92b"):
        ctl, ref = build({"type": "dynamic_invariant_manifold", "k1": 0.25, "k2": 0.75, "k3": 0.25}, rob, GOAL)
    run = simulate(ctl, rob, ref, [0.0, 2.0, 0.0, 0.0, 0.0], 60.0, 0.01)
    assert not ctl.escaping
    assert np.all(np.abs(run.x[-1, :3]) < 2e-2), run.x[-1]
    # after the escape x3'' + k2 x3' + k3 x3 = 0 (6.93): check against the ODE from the switch
    b = brockett_run(run)
    k = int(np.argmax(np.abs(np.diff(run.u[:, 0] - run.u[:, 1])) > 0)) + 5
    x3 = b[k:, 2]
    dx3 = np.gradient(x3, 0.01)
    ddx3 = np.gradient(dx3, 0.01)
    resid = ddx3 + 0.75 * dx3 + 0.25 * x3
    assert np.max(np.abs(resid[5:-5])) < 0.02 * np.max(np.abs(x3))


def t5c_run(s3_fn, k1=1.5, k2=9.0, T=1.0, dt=2.5e-4):
    rob = dynamic_diff_drive(mass_kg=10.0, inertia_kg_m2=2.0, wheel_radius_m=0.03, half_track_m=0.03)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainConditionWarning)
        ctl, ref = build({"type": "extended_integrator_manifold", "k1": k1, "k2": k2}, rob, GOAL)
    run = simulate(ctl, rob, ref, [-1.5, 4.0, -2.3, -1.0, 1.0], T, dt)
    out = []
    for x in run.x:
        z = unicycle_chain(x[:3])
        b = brockett_from_chain(z)
        y = np.array([x[4], x[3] - x[4] * z[2]])
        out.append(s3_fn(b, y, k1))
    return run, np.array(out)


def test_t5c_initial_values_and_s3_decay():
    run, s3 = t5c_run(invariant_s3)
    z = unicycle_chain([-1.5, 4.0, -2.3])
    assert -1.0 - 1.0 * z[2] == pytest.approx(-4.78366, abs=1e-5)        # y2(0) = v - omega z3
    assert s3 == pytest.approx(s3[0] * np.exp(-3.0 * run.t), rel=1e-2, abs=1e-6)


def test_6_123_printed_s3_is_not_the_invariant():
    run, printed = t5c_run(lambda x, y, k1: (x[0] * y[1] - y[0] * x[1]) / (2 * k1))
    assert np.max(np.abs(printed - printed[0] * np.exp(-3.0 * run.t))) > 0.1 * abs(printed[0])


def test_t5c_gain_condition_warns_and_parks():
    rob = dynamic_diff_drive(mass_kg=10.0, inertia_kg_m2=2.0, wheel_radius_m=0.03, half_track_m=0.03)
    with pytest.warns(GainConditionWarning, match="6.134"):
        build({"type": "extended_integrator_manifold", "k1": 1.5, "k2": 9.0}, rob, GOAL)
    run, _ = t5c_run(invariant_s3, T=12.0, dt=0.01)
    assert np.all(np.abs(run.x[-1, :3]) < 1e-2), run.x[-1]


def test_t6_gain_and_eigenvalues():
    A, b = manifold_system(2.0, 4.0)
    assert np.allclose(A, np.diag([2.0, 4.0])) and b == pytest.approx([-1 / 3, 1 / 4])
    g = place_two_poles(A, b, (-2.0, -3.0))
    assert g == pytest.approx([-30.0, -84.0])
    Ac = A + np.outer(b, g)
    assert Ac == pytest.approx(np.array([[2 - g[0] / 3, -g[1] / 3], [g[0] / 4, 4 + g[1] / 4]]))
    assert sorted(np.linalg.eigvals(Ac).real) == pytest.approx([-3.0, -2.0])


def chain_flow_rate(fn, x, k1, k2, k3):
    """d fn(x)/dt along the (2,4) chain under the base law (6.95)."""
    u1, u2 = -k1 * x[0], -k2 * x[0] - k3 * x[1]
    xd = np.array([u1, u2, x[1] * u1, x[2] * u1])
    h = 1e-6
    return (fn(x + h * xd) - fn(x - h * xd)) / (2 * h)


def test_6_98_corrected_s4_is_invariant_printed_is_not():
    k1, k2, k3 = 2.0, 1.5, 4.0
    Kb = k1 + k3
    rng = np.random.default_rng(5)
    for _ in range(10):
        x = rng.normal(size=4)
        assert chain_flow_rate(lambda q: manifold_coordinates(q, k1, k2, k3)[0], x, k1, k2, k3) == \
            pytest.approx(0.0, abs=1e-6)
        corrected = chain_flow_rate(lambda q: manifold_coordinates(q, k1, k2, k3)[1], x, k1, k2, k3)
        printed = chain_flow_rate(lambda q: q[3] - q[0] * q[2] + k1 / (k1 + Kb) * q[0] ** 2 * q[1]
                                  - k2 / (3 * (2 * k1 + Kb)) * q[0] ** 3, x, k1, k2, k3)
        assert corrected == pytest.approx(0.0, abs=1e-6)
        assert abs(printed) > 1e-3 * abs(x[0]) ** 4



def test_c16_car_parks_z_decays_and_steering_stays_in_limits():
    rob = rear_car(35.0, 90.0)
    ctl, ref = build({"type": "car_invariant_manifold", "k1": 2.0, "k2": 0.0, "k3": 4.0}, rob, GOAL)
    assert ctl.g == pytest.approx([-30.0, -84.0])
    run = simulate(ctl, rob, ref, [-2.0, 0.2, 0.0, 0.0], 8.0, 0.002)
    assert np.all(np.abs(run.x[-1, :3]) < 2e-3), run.x[-1]
    # a harsh start asks for more than 35 deg of steering: the limits hold
    run = simulate(ctl, rob, ref, [-1.0, 0.2, 0.1, 0.0], 4.0, 0.002)
    assert np.max(np.abs(run.x[:, 3])) == pytest.approx(np.radians(35.0))
    assert np.all(np.abs(run.x[:, 3]) <= np.radians(35.0) + 1e-12)
    assert np.all(np.abs(np.diff(run.x[:, 3])) <= np.radians(90.0) * 0.002 + 1e-12)
