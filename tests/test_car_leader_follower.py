"""C6 (book Sec 5.6.2) and its plant, the bicycle dynamics of Sec 3.4: the model against its
own constraints (3.55) and Newton-Euler equations (3.60a-d), the formation geometry (5.92), and
(slow) the closed loop's L_lf -> L_d, theta_lf -> theta_d."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from wmr_sense.control.car_leader_follower import formation
from wmr_sense.robots import load_robot

ROBOT = {"model": "car_bicycle_dynamic", "footprint": {"shape": "circle", "radius_m": 0.3, "height_m": 0.2},
         "geometry": {"wheel_radius_m": 0.1, "b_m": 0.25, "d_m": 0.15, "mass_kg": 12.0, "inertia_kg_m2": 1.5,
                      "steer_time_constant_s": 0.2, "steer_gain": 1.3}}


@pytest.fixture(scope="module")
def car():
    return load_robot(ROBOT)


def test_motion_respects_the_wheel_constraints_3_55(car):
    s = np.array([0.3, -0.2, 0.7, 0.8, 0.35])
    xd, yd, pd = car.state_derivative(s, [0.4, 0.2])[:3]
    phi, psi, b, d = s[2], s[4], car.b, car.d
    assert abs(xd * math.sin(phi) - yd * math.cos(phi) + b * pd) < 1e-12
    assert abs(xd * math.sin(phi + psi) - yd * math.cos(phi + psi) - d * pd * math.cos(psi)) < 1e-12


def test_speed_equation_satisfies_newton_euler_3_60(car):
    """With phi'' from differentiating phi' = tan(psi) v / D along the model and F_f of (3.62),
    the model's v' satisfies (3.60a) m (v' - y_g' phi') = F_d - F_f sin psi; the book's printed
    sign of the psi' term in (3.63a) does not."""
    s, u = np.array([0.0, 0.0, 0.2, 0.9, 0.4]), np.array([0.6, 0.9])
    ds = car.state_derivative(s, u)
    v, psi, dv, dpsi = s[3], s[4], ds[3], ds[4]
    m, J, b, D, r = car.m, car.J, car.b, car.D, car.r
    w = math.tan(psi) / D * v
    ddphi = (math.tan(psi) * dv + v * dpsi / math.cos(psi) ** 2) / D                  # (3.58b)
    F_f = (m * b * b + J) / (D * math.cos(psi)) * ddphi + m * b * v / (D * math.cos(psi)) * w   # (3.62)
    F_d = u[0] / r
    assert m * (dv - b * w * w) == pytest.approx(F_d - F_f * math.sin(psi), abs=1e-9)
    mbj = m * b * b + J
    a = math.cos(psi) ** 2 * (m * D * D + mbj * math.tan(psi) ** 2)
    printed = (mbj * math.tan(psi) * dpsi * v + D * D * math.cos(psi) ** 2 * F_d) / a
    assert abs(m * (printed - b * w * w) - (F_d - F_f * math.sin(psi))) > 1e-2


def test_formation_geometry_5_92():
    d = 0.2
    leader = (2.0, 1.0, 0.3)
    A = np.array([2.0, 1.0]) - d * np.array([math.cos(0.3), math.sin(0.3)]) + 1.5 * np.array([math.cos(0.3 + 2.5), math.sin(0.3 + 2.5)])
    phi_f = -0.4
    G_f = A - d * np.array([math.cos(phi_f), math.sin(phi_f)])
    L, theta = formation(leader, (G_f[0], G_f[1], phi_f), d)
    assert L == pytest.approx(1.5) and theta == pytest.approx(2.5)
    # (5.92b-d) as printed: L_x = x_l - x_f - d (cos phi_l + cos phi_f) = L cos(theta + phi_l - pi)
    Lx = 2.0 - G_f[0] - d * (math.cos(0.3) + math.cos(phi_f))
    assert Lx == pytest.approx(L * math.cos(theta + 0.3 - math.pi))


@pytest.mark.slow
def test_c6_follower_holds_the_formation():
    from wmr_sense.sim.loop import run_loop
    from wmr_sense.sim.scenario import load_scenario

    path = Path(__file__).resolve().parent.parent / "scenarios" / "controllers" / "c6_car_leader_follower.yaml"
    sc = load_scenario(path, {"duration_s": 10.0})
    r = run_loop(sc)
    assert r.completed
    s = r.log.signals()
    LT = np.array([formation((a, b, c), (x, y, p), sc.robot.d) for a, b, c, x, y, p in
                   zip(s["ref_x"], s["ref_y"], s["ref_phi"], s["true_x"], s["true_y"], s["true_phi"])])
    late = s["time_s"] > 5.0
    assert abs(LT[0, 0] - 1.0) > 0.5
    assert np.abs(LT[late, 0] - 1.0).max() < 1e-3
    assert np.abs(np.cos(LT[late, 1]) + 1.0).max() < 1e-5                  # theta_lf -> 180 deg
