"""C18 (book Sec 7.3.3): the regressor of the (3.77) plant and the adaptation (7.57)-(7.63) of its
parameters, against the plant itself."""
from __future__ import annotations

import numpy as np
import pytest

from wmr_sense.control.base import make_controller
from wmr_sense.control.omni_mrac import PARAMS, regressor
from wmr_sense.robots import load_robot
from wmr_sense.robots.dynamic_omni3 import omni_constants

ROBOT = {"model": "omni3_dynamic", "geometry": {}, "footprint": {"shape": "circle", "radius_m": 0.21, "height_m": 0.2}}


@pytest.fixture(scope="module")
def robot():
    return load_robot(ROBOT)


def test_regressor_times_the_true_parameters_is_the_plant(robot):
    rng = np.random.default_rng(3)
    theta = np.array([robot.c[k] for k in PARAMS])
    for _ in range(5):
        x = rng.normal(size=6)
        tau = rng.normal(size=3)
        assert np.allclose(regressor(x, tau) @ theta, robot.state_derivative(x, tau)[3:], atol=1e-12)


def test_adaptation_identifies_the_parameters_under_persistent_excitation(robot):
    """Open-loop torques rich enough that x and u are independent (case 3 after (7.64)): from a
    model with twice the mass and inertia b1 and b2 come within 10 % of their first error of the
    plant's constants in 30 s, and the parameter part of V (7.60) falls by 4x."""
    law = make_controller({"type": "omni_mrac", "model_mass_kg": 18.8, "model_inertia_kg_m2": 22.5,
                           "gamma": [50, 50, 50, 50, 50]}, robot, "<test>")
    law.reset()
    true = np.array([robot.c[k] for k in PARAMS])
    wrong = np.array([omni_constants(robot.geometry.model_copy(update={"mass_kg": 18.8, "inertia_kg_m2": 22.5}))[k]
                      for k in PARAMS])
    assert np.allclose(law.theta, wrong) and np.abs(wrong[3:] - true[3:]).min() > 0.04
    x, dt = robot.initial_state(0.0, 0.0, 0.0), 0.01
    V = []
    for k in range(3000):
        t = k * dt
        tau = 0.3 * np.array([np.sin(1.3 * t), np.sin(2.1 * t + 1.0), np.cos(0.7 * t)])
        law.adapt(x, t)
        law._last = (t, x.copy(), tau)
        V.append(0.5 * float(((law.theta - true) ** 2 / 50.0).sum()))
        x = robot.step(x, tau, dt)
    assert abs(law.theta[3] - true[3]) < 0.1 * abs(wrong[3] - true[3])      # b1
    assert abs(law.theta[4] - true[4]) < 0.1 * abs(wrong[4] - true[4])      # b2
    assert V[-1] < 0.25 * V[0]


@pytest.mark.slow
def test_c18_scenario_learns_the_model_and_tracks_as_the_true_model():
    """scenarios/controllers/c18_omni_mrac.yaml: from twice the mass and inertia the estimates of
    b1, b2 end within 5 % and a2 within 10 % of the plant's (measured 1.8 %, 0.02 %, 3 %), and the
    tracking is no worse than C7 with the true model (rms 0.0115 against 0.0123 m measured)."""
    from pathlib import Path

    from wmr_sense.sim.loop import run_loop
    from wmr_sense.sim.scenario import load_scenario

    path = Path(__file__).resolve().parent.parent / "scenarios" / "controllers" / "c18_omni_mrac.yaml"
    rms = {}
    for name, over in (("c18", {}), ("c7", {"controller": {"type": "omni_resolved_acceleration", "rate_hz": 100}})):
        sc = load_scenario(path, over)
        r = run_loop(sc)
        assert r.completed
        s = r.log.signals()
        rms[name] = float(np.sqrt(np.mean((s["true_x"] - s["ref_x"]) ** 2 + (s["true_y"] - s["ref_y"]) ** 2)))
        if name == "c18":
            theta, true = sc.controller.theta, np.array([sc.robot.c[k] for k in PARAMS])
    assert abs(theta[3] / true[3] - 1) < 0.05 and abs(theta[4] / true[4] - 1) < 0.05
    assert abs(theta[1] / true[1] - 1) < 0.10
    assert rms["c18"] <= rms["c7"] * 1.02
