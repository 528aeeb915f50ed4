"""Helpers for the range-sensor tests: the calibration world (and variants), truths, sensors."""
from __future__ import annotations

import functools

import numpy as np

from wmr_sense.sensors.base import MountSpec, Truth
from wmr_sense.sensors.loader import sensor_from_dict
from wmr_sense.config import load_yaml
from wmr_sense.world import World
from wmr_sense.world.world import WORLDS_DIR

from conftest import ROOT


@functools.lru_cache(maxsize=None)
def calibration() -> World:
    return World.load("calibration")


def calibration_variant(temperature_K: float | None = None, sonar: dict | None = None) -> World:
    """The calibration room with a changed air temperature or with materials' sonar blocks replaced
    (``sonar = {material: {surface, critical_angle_deg, reflectivity}}``)."""
    path = WORLDS_DIR / "calibration" / "world.yaml"
    data = load_yaml(path)
    if temperature_K is not None:
        data["temperature_K"] = temperature_K
    for mat, block in (sonar or {}).items():
        data["materials"][mat]["sonar"] = block
    from wmr_sense.config import parse
    from wmr_sense.world.schema import WorldSpec
    return World(parse(WorldSpec, data, path), path)


def truth(x: float, y: float, yaw_deg: float, t: float = 0.0, twist=(0.0, 0.0, 0.0), history=None) -> Truth:
    return Truth(t, np.array([x, y, np.radians(yaw_deg)]), np.asarray(twist, float), np.zeros(2), np.zeros(2),
                 history=history)


def sensor(preset: str, z: float = 0.5, **overrides):
    """A shipped sensor file with overrides, mounted at height z on the body origin."""
    data = dict(load_yaml(ROOT / "sensors" / f"{preset}.yaml"))
    data.update(overrides)
    return sensor_from_dict(preset, data, f"{preset}.yaml", "", MountSpec(xyz=(0.0, 0.0, z)))


def rng(seed: int = 0) -> np.random.Generator:
    return np.random.default_rng(seed)
