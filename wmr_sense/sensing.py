"""One reading of a sensor with the robot standing still at a pose, without a scenario."""
from __future__ import annotations

from typing import Any

import numpy as np

from .rng import component_rng
from .sensors.base import Measurement, Sensor, Truth
from .sim.history import TruthHistory


def standing_truth(robot: Any, world: Any, x: float, y: float, yaw_rad: float) -> Truth:
    """The robot at rest at (x, y, yaw): zero twist and wheel rates, wheel angles zero, a history
    of this one sample (every earlier time sees this pose) and the floor material under it."""
    state = np.asarray(robot.initial_state(x, y, yaw_rad), dtype=float)
    n_wheels = len(robot.wheel_names)
    truth = Truth(0.0, state, np.zeros(3), np.zeros(n_wheels), np.zeros(n_wheels), robot)
    truth.history = TruthHistory()
    truth.history.push(truth)
    down = world.cast([x, y, 0.5], [[0.0, 0.0, -1.0]], 1.0)
    truth.floor_material = int(down.material_id[0]) if down.hit[0] else None
    return truth


def reading_at(sensor: Sensor, world: Any, truth: Truth, seed: int = 0) -> Measurement:
    """``sensor``'s reading of ``truth`` with its noise stream of run seed ``seed`` (the stream
    a run with that seed gives the sensor's name), after a reset of its state."""
    rng = component_rng(seed, "sensor/" + sensor.name)
    sensor.reset(rng)
    reading: Measurement = sensor.measure(truth, world, rng)
    return reading
