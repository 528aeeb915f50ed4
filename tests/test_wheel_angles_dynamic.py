"""The loop's true wheel angles on a dynamic plant that accelerates: the wheels turn with the
trapezoid of the wheel speeds at the start and end of each physics step.

Truth: the (3.30) diff drive with no friction under equal constant torques tau on both wheels
accelerates straight ahead at a = 2 tau / (m r) from rest, so each wheel's angle is
theta(t) = a t^2 / (2 r) in closed form; the trapezoid is exact for a speed linear in time,
while the end-of-step speed alone overshoots by a t dt / (2 r) (0.05 rad after 1 s here).
"""
from typing import Literal

import numpy as np
import pytest

from wmr_sense.control.base import Controller, ControllerSpec, register_controller
from wmr_sense.sensors.base import Sensor, SensorSpec, register_sensor
from wmr_sense.sim.loop import run_loop
from wmr_sense.sim.scenario import load_scenario

TAU, M, R = 0.25, 10.0, 0.05


class ConstantTorqueSpec(ControllerSpec):
    type: Literal["test_constant_torque"]
    tau_N_m: float = 0.0


@register_controller
class ConstantTorque(Controller):
    """Open loop: the same torque on both wheels at every command."""

    type_name = "test_constant_torque"
    spec_model = ConstantTorqueSpec
    drives = ("diff_drive_dynamic",)

    def command(self, belief, reference, t):
        return np.array([self.spec.tau_N_m, self.spec.tau_N_m])


class AngleTapSpec(SensorSpec):
    type: Literal["test_angle_tap"]


@register_sensor
class AngleTap(Sensor):
    """Reads the true wheel angles (rad)."""

    type_name = "test_angle_tap"
    spec_model = AngleTapSpec
    unit = "rad"

    def _measure(self, truth, world, rng):
        return truth.wheel_angles.copy(), True, {}


def test_wheel_angles_of_an_accelerating_dynamic_plant_follow_the_closed_form(default_scenario_data, box_world,
                                                                              write_scenario):
    """Kills: ``wheel_angles += 0.5 (start + end speeds) dt`` -> ``end speeds * dt`` in sim/loop.py."""
    data = dict(default_scenario_data, duration_s=1.0, world=str(box_world), start_pose=[0.0, 0.0, 0.0],
                physics_rate_hz=200, estimator={"type": "truth"},
                robot={"model": "diff_drive_dynamic",
                       "geometry": {"wheel_radius_m": R, "half_track_m": 0.2, "mass_kg": M, "inertia_kg_m2": 2.0},
                       "footprint": {"shape": "circle", "radius_m": 0.2, "height_m": 0.2}},
                controller={"type": "test_constant_torque", "rate_hz": 100, "tau_N_m": TAU},
                sensors={"tap": {"inline": {"type": "test_angle_tap", "rate_hz": 10.0}}},
                reference={"type": "figure_eight", "center": [0.0, 0.0], "half_length_m": 3.0,
                           "half_width_m": 1.5, "period_s": 60})
    log = run_loop(load_scenario(write_scenario(data))).log
    t = np.array([m.time_s for m in log.measurements])
    angles = np.array([m.value for m in log.measurements])
    a = 2 * TAU / (M * R)
    assert t[-1] == pytest.approx(1.0) and len(t) == 11
    theory = a * t**2 / (2 * R)
    assert np.abs(angles - theory[:, None]).max() < 1e-9
