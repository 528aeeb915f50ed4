"""Helpers shared by the sensor tests: robots, truths and sensors built in place."""
from __future__ import annotations

from functools import lru_cache

import numpy as np

from wmr_sense.robots.loader import load_robot
from wmr_sense.sensors.base import Truth
from wmr_sense.sensors.loader import sensor_from_dict


@lru_cache(maxsize=None)
def robot(name="pioneer"):
    return load_robot(f"robots/{name}.yaml")


def sensor(data, name="s", mount=None, failures=None):
    return sensor_from_dict(name, data, "<test>", "", mount, failures)


def truth(pose=(0.0, 0.0, 0.0), t=0.0, twist=(0.0, 0.0, 0.0), wheel_angles=(0.0, 0.0), rob=None,
          state=None, floor_material=None):
    st = np.array(state if state is not None else pose, dtype=float)
    return Truth(t, st, np.array(twist, float), np.array(wheel_angles, float),
                 np.zeros(len(wheel_angles)), rob, floor_material)
