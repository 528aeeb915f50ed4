"""Static logs from the project's own sensor code: what a preset says its device would log.

The sensor is reset with its component stream (``component_rng(seed, "sensor/" + name)``, as in a
run) and read through :meth:`Sensor.measure` at its own rate with the robot at rest; the values
are what the sensor outputs, nothing is recomputed here.
"""
from __future__ import annotations

import numpy as np

from ..rng import component_rng
from ..sensors.base import Truth


def static_truth(t: float, yaw: float = 0.0) -> Truth:
    """The robot standing at the origin (heading ``yaw``) at time ``t``: zero twist."""
    return Truth(t, np.array([0.0, 0.0, yaw]), np.zeros(3), np.zeros(0), np.zeros(0))


def static_rate_log(sensor, duration_s: float, seed: int, world=None) -> tuple[np.ndarray, np.ndarray]:
    """(time stamps, first value of each reading) of ``sensor`` at rest for ``duration_s``, one reading
    per period 1/rate_hz (time on the integer tick grid, as the simulator's scheduler has it)."""
    rate = float(sensor.spec.rate_hz)
    n = int(round(duration_s * rate))
    rng = component_rng(seed, "sensor/" + sensor.name)
    sensor.reset(rng)
    t = np.arange(n) / rate
    out = np.empty(n)
    truth = static_truth(0.0)
    for i in range(n):
        truth.t = float(t[i])
        v = sensor.measure(truth, world, rng).value
        out[i] = v[0] if isinstance(v, (list, tuple, np.ndarray)) else v
    return t, out


__all__ = ["static_truth", "static_rate_log"]
