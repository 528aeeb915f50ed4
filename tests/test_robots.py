"""Kinematic models against the book's own formulas (notes Sec 1, T14) and independent truths."""
from __future__ import annotations

import math

import numpy as np
import pytest

from wmr_sense.geometry import rot2, wrap_angle
from wmr_sense.robots import (CarFront, CarRear, DiffDrive, Footprint, Limits, Mecanum, Omni3, Tricycle,
                              load_robot, pure_pursuit_steering, rk4)

FP = Footprint("circle", 0.2, radius_m=0.3)
FREE = Limits()
R_W, A_HALF, D_BASE = 0.0975, 0.165, 0.5
SQ3 = math.sqrt(3.0)


def rot3(phi):
    m = np.eye(3)
    m[:2, :2] = rot2(phi)
    return m


def free_models():
    """One unlimited model of every type."""
    return [DiffDrive(R_W, A_HALF, FP, FREE), CarRear(0.06, D_BASE, 0.18, FP, FREE),
            CarFront(0.06, D_BASE, FP, FREE), Tricycle(0.1, D_BASE, FP, FREE),
            Omni3(0.0245, 0.178, np.radians([0, 120, 240]), FP, FREE), Mecanum(0.05, 0.2, 0.15, FP, FREE)]


# -- differential drive (2.34-2.43) ---------------------------------------------------------

def test_diff_drive_equal_and_opposite_wheels():
    m = DiffDrive(R_W, A_HALF, FP, FREE)
    w0 = 3.7
    np.testing.assert_allclose(m.body_twist([w0, w0]), [R_W * w0, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(m.body_twist([w0, -w0]), [0.0, 0.0, R_W * w0 / A_HALF], atol=1e-12)


def test_diff_drive_matches_book_jacobians_in_world_frame():
    m = DiffDrive(R_W, A_HALF, FP, FREE)
    rng = np.random.default_rng(1)
    for _ in range(20):
        phi, v, om = rng.uniform(-np.pi, np.pi), rng.normal(), rng.normal()
        c, s = math.cos(phi), math.sin(phi)
        jdag = np.array([[c, s, A_HALF], [c, s, -A_HALF]]) / R_W  # (2.41)
        pdot = np.array([v * c, v * s, om])
        body = rot3(phi).T @ pdot
        np.testing.assert_allclose(m.wheel_speeds(body), jdag @ pdot, atol=1e-12)
        q = rng.normal(size=2)
        j = np.array([[R_W / 2 * c, R_W / 2 * c], [R_W / 2 * s, R_W / 2 * s],
                      [R_W / (2 * A_HALF), -R_W / (2 * A_HALF)]])  # (2.37d)
        state = m.initial_state(0.0, 0.0, phi)
        u = m.twist_to_input(*m.body_twist(q)[[0, 2]])
        np.testing.assert_allclose(m.state_derivative(state, u), j @ q, atol=1e-12)


# -- round trips ---------------------------------------------------------------------------

@pytest.mark.parametrize("model", free_models(), ids=lambda m: m.name)
def test_forward_inverse_round_trip(model):
    rng = np.random.default_rng(2)
    for _ in range(50):
        state = model.initial_state(*rng.uniform(-3, 3, size=3))
        if len(state) == 4:
            state[3] = rng.uniform(-1.2, 1.2)
        u = rng.normal(size=len(model.input_names))
        twist = model.input_to_twist(u, state)
        wheels = model.wheel_speeds(twist)
        np.testing.assert_allclose(model.body_twist(wheels, state), twist, atol=1e-10)
        if len(model.wheel_names) == 3:  # square Jacobian: the other way round as well
            np.testing.assert_allclose(model.wheel_speeds(model.body_twist(wheels, state)), wheels, atol=1e-10)


@pytest.mark.parametrize("model", free_models(), ids=lambda m: m.name)
def test_twist_to_input_realises_the_twist(model):
    rng = np.random.default_rng(3)
    for _ in range(30):
        v, om, vy = rng.uniform(0.2, 1.0), rng.uniform(-0.5, 0.5), rng.normal()
        state = model.initial_state(0.0, 0.0, 0.3)
        u = model.twist_to_input(v, om, vy, state=state, dt=0.05)
        if len(state) == 4:  # steered: once the steering angle is reached the twist is the wanted one
            state = model.step(state, u, 0.05)
        want = [v, vy, om] if model.name in ("omni3", "mecanum") else [v, 0.0, om]
        np.testing.assert_allclose(model.input_to_twist(u, state), want, atol=1e-9)


# -- three-wheel omni (2.72-2.74, 3.75, 10.38b) -----------------------------------------------

def test_omni_book_layout_matches_2_73_and_2_74():
    r, d = 0.0245, 0.178
    m = Omni3(r, d, np.radians([0, 120, 240]), FP, FREE)
    jinv = np.array([[1, 0, d], [-0.5, SQ3 / 2, d], [-0.5, -SQ3 / 2, d]]) / r  # (2.74b)
    j = np.array([[2 * r / 3, -r / 3, -r / 3], [0, SQ3 * r / 3, -SQ3 * r / 3],
                  [r / (3 * d), r / (3 * d), r / (3 * d)]])
    np.testing.assert_allclose(j @ jinv, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(m.twist_to_wheels, jinv, atol=1e-9)
    np.testing.assert_allclose(m.wheels_to_twist, j, atol=1e-12)


def test_omni_watanabe_layout_matches_3_75_and_10_38b():
    r, d = 0.0245, 0.178
    m = load_robot("robots/omni3_watanabe.yaml")
    j0inv = np.array([[-0.5, SQ3 / 2, d], [-0.5, -SQ3 / 2, d], [1, 0, d]]) / r  # (3.75) = (10.35)
    np.testing.assert_allclose(m.twist_to_wheels, j0inv, atol=1e-9)
    rng = np.random.default_rng(4)
    for phi in rng.uniform(-np.pi, np.pi, size=20):
        c, s = math.cos(phi), math.sin(phi)
        jp = (r / 3) * np.array([[-c - SQ3 * s, -c + SQ3 * s, 2 * c],
                                 [-s + SQ3 * c, -s - SQ3 * c, 2 * s],
                                 [1 / d, 1 / d, 1 / d]])  # (10.38b)
        np.testing.assert_allclose(jp, np.linalg.inv(j0inv @ rot3(phi).T), atol=1e-12)
        w = rng.normal(size=3)
        state = m.initial_state(0.0, 0.0, phi)
        np.testing.assert_allclose(m.state_derivative(state, m.body_twist(w)), jp @ w, atol=1e-12)


def test_velocity_augmentation_factor():
    r = 0.05
    tri = Omni3(r, 0.2, np.radians([60, 180, 300]), FP, FREE)
    quad = Omni3(r, 0.2, np.radians([45, 135, 225, 315]), FP, FREE)
    v_h = 1.0
    heading90 = [0.0, v_h, 0.0]  # gamma = 90 deg, no rotation
    assert v_h / (r * tri.wheel_speeds(heading90)[0]) == pytest.approx(2 / SQ3, rel=1e-12)
    assert np.allclose(v_h / np.abs(r * quad.wheel_speeds(heading90)), math.sqrt(2.0), rtol=1e-12)


# -- mecanum (2.82-2.85) --------------------------------------------------------------------

def test_mecanum_matches_book_and_frame_mapping():
    big_r, d1, d2 = 0.05, 0.2, 0.15
    s = d1 + d2
    m = Mecanum(big_r, d1, d2, FP, FREE)
    fwd = big_r / 4 * np.array([[-1, 1, -1, 1], [1, 1, 1, 1], [1 / s, -1 / s, -1 / s, 1 / s]])  # (2.82)
    inv = np.array([[-1, 1, s], [1, 1, -s], [-1, 1, -s], [1, 1, s]]) / big_r  # (2.84)
    np.testing.assert_allclose(fwd @ inv, np.eye(3), atol=1e-12)
    w0 = 2.0
    np.testing.assert_allclose(m.body_twist(np.full(4, w0)), [big_r * w0, 0, 0], atol=1e-12)  # forward
    # book: pattern [-1, 1, -1, 1] gives x_Q' = R w (platform x = to the right) -> REP vy = -R w
    np.testing.assert_allclose(m.body_twist(w0 * np.array([-1, 1, -1, 1])), [0, -big_r * w0, 0], atol=1e-12)
    rng = np.random.default_rng(5)
    for _ in range(20):
        w, phi = rng.normal(size=4), rng.uniform(-np.pi, np.pi)
        book = fwd @ w
        np.testing.assert_allclose(m.body_twist(w), [book[1], -book[0], book[2]], atol=1e-12)
        world = rot3(phi - np.pi / 2) @ book  # (2.83) with the platform x axis at phi - 90 deg
        np.testing.assert_allclose(m.state_derivative(m.initial_state(0, 0, phi), m.body_twist(w)), world,
                                   atol=1e-12)
        twist = rng.normal(size=3)
        np.testing.assert_allclose(m.wheel_speeds(twist), inv @ [-twist[1], twist[0], twist[2]], atol=1e-9)


# -- steered drives (2.45-2.57) -------------------------------------------------------------

def test_tricycle_inverse_kinematics_2_47():
    r, d = 0.1, D_BASE
    m = Tricycle(r, d, FP, FREE)
    v, om = 0.8, 0.6
    psi = math.atan(d * om / v)
    assert m.wheel_speeds([v, 0.0, om])[0] == pytest.approx(math.hypot(v, d * om) / r, rel=1e-12)
    state = m.initial_state(0, 0, 0)
    state[3] = psi
    np.testing.assert_allclose(m.input_to_twist([math.hypot(v, d * om) / r, 0.0], state), [v, 0, om], atol=1e-12)


def test_car_rear_circle_matches_closed_form():
    m = CarRear(0.06, D_BASE, 0.18, FP, FREE)
    psi, v, t = 0.4, 1.3, 2.0
    state = m.initial_state(0, 0, 0)
    state[3] = psi
    rad = D_BASE / math.tan(psi)
    out = m.step(state, [v, 0.0], t)
    want = [rad * math.sin(v * t / rad), rad * (1 - math.cos(v * t / rad)), wrap_angle(v * t / rad), psi]
    np.testing.assert_allclose(out, want, atol=1e-8)


def test_pure_pursuit_path_reaches_goal():
    m = CarRear(0.06, D_BASE, 0.18, FP, FREE)
    lookahead, eps = 2.0, 0.5
    goal = lookahead * np.array([math.cos(eps), math.sin(eps)])
    psi = pure_pursuit_steering(D_BASE, lookahead, eps)
    assert psi == pytest.approx(math.atan(2 * D_BASE * math.sin(eps) / lookahead))
    state = m.initial_state(0, 0, 0)
    state[3] = psi
    best = np.inf
    for _ in range(400):
        state = m.step(state, [1.0, 0.0], 0.01)
        best = min(best, float(np.hypot(*(state[:2] - goal))))
    assert best < 6e-3  # the path passes through the goal (step 1 cm)


# -- integration ----------------------------------------------------------------------------

@pytest.mark.parametrize("model", [m for m in free_models() if len(m.state_names) == 3], ids=lambda m: m.name)
def test_exact_step_equals_fine_rk4(model):
    rng = np.random.default_rng(6)
    for _ in range(5):
        state = model.initial_state(*rng.uniform(-2, 2, size=3))
        u = rng.normal(size=len(model.input_names))
        dt = 1.7
        exact = model.step(state, u, dt)
        fine = rk4(lambda s: model.state_derivative(s, u), state, dt, max_step=1e-3)
        fine[2] = wrap_angle(fine[2])
        np.testing.assert_allclose(exact, fine, atol=1e-10)


@pytest.mark.parametrize("model", free_models(), ids=lambda m: m.name)
def test_zero_nonholonomic_residual_along_random_motion(model):
    rng = np.random.default_rng(7)
    dt = 1e-3
    state = model.initial_state(0.0, 0.0, 0.4)
    worst = 0.0
    for k in range(600):
        if k % 100 == 0:
            u = rng.normal(size=len(model.input_names))
        new = model.step(state, u, dt)
        new_unwrapped = new.copy()
        new_unwrapped[2] = state[2] + wrap_angle(new[2] - state[2])
        velocity = (new_unwrapped - state) / dt
        res = model.constraint_residual(0.5 * (state + new_unwrapped), velocity)
        worst = max(worst, float(np.max(np.abs(res), initial=0.0)))
        state = new
    assert worst < 1e-5
    holonomic = model.name in ("omni3", "mecanum")
    assert model.constraint_residual(state, np.zeros(len(state))).shape == ((0,) if holonomic else (len(state) - 2,))
    if not holonomic:  # a sideways slip of Q violates the first constraint by exactly its speed
        slip = np.zeros(len(state))
        slip[:2] = rot2(state[2]) @ [0.0, 0.3]
        assert model.constraint_residual(state, slip)[0] == pytest.approx(0.3)


# -- limits ---------------------------------------------------------------------------------

@pytest.mark.parametrize("path", ["robots/car.yaml", "robots/car_front.yaml", "robots/tricycle.yaml",
                                  "robots/pioneer.yaml", "robots/omni3.yaml", "robots/mecanum.yaml"])
def test_limits_never_exceeded(path):
    m = load_robot(path)
    lim = m.limits
    rng = np.random.default_rng(8)
    state = m.initial_state(0, 0, 0)
    prev = np.zeros(len(m.input_names))
    for _ in range(200):
        u = rng.normal(size=len(m.input_names)) * 10.0 ** rng.uniform(-1, 3)
        dt = float(rng.uniform(1e-3, 0.1))
        applied = m.applied_input(state, u, prev, dt)
        wheels = m.wheel_speeds(m.input_to_twist(applied, state))
        prev_wheels = m.wheel_speeds(m.input_to_twist(prev, state))
        assert np.all(np.abs(wheels) <= lim.wheel_speed * (1 + 1e-12))
        if np.all(np.abs(prev_wheels) <= lim.wheel_speed):  # else the speed limit has priority
            assert np.all(np.abs(wheels - prev_wheels) <= lim.wheel_accel * dt * (1 + 1e-9) + 1e-12)
        new = m.step(state, u, dt, prev_u=prev)
        np.testing.assert_allclose(new, m.step(state, applied, dt), atol=1e-12)
        if m.steered:
            assert abs(new[3]) <= lim.steer_angle + 1e-12
            assert abs(state[3] + applied[1] * dt) <= lim.steer_angle + 1e-12  # the input, not only the state
            assert abs(new[3] - state[3]) <= lim.steer_rate * dt * (1 + 1e-12)
        state, prev = new, applied


def test_speed_limit_keeps_the_curvature():
    m = load_robot("robots/pioneer.yaml")
    u = m.saturate([5.0, 2.0])
    assert np.max(np.abs(m.wheel_speeds(m.input_to_twist(u)))) == pytest.approx(m.limits.wheel_speed)
    assert u[1] / u[0] == pytest.approx(2.0 / 5.0)


def test_steering_angle_limit_wins_from_outside():
    m = load_robot("robots/car.yaml")
    state = m.initial_state(0, 0, 0)
    state[3] = 1.2  # beyond the 35 deg limit
    out = m.step(state, [1.0, 5.0], 0.01)
    assert out[3] == pytest.approx(m.limits.steer_angle)
