"""Helpers for the range-sensor tests: the calibration world (and variants), truths, sensors."""
from __future__ import annotations

import functools
import math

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


OBLIQUE_N = np.array([-0.866025403784, 0.5])
OBLIQUE_C = -4.031088913246          # n . p on the oblique wall's front face
OBLIQUE_ENDS = np.array([[3.9, -1.307180], [3.1, -2.692820]])
PILLAR, PILLAR_R = np.array([-2.5, -1.5]), 0.25


def room_range(x: float, y: float, angle: float):
    """Exact distance along a horizontal ray at 1.8 m < z < 2.5 m (only the four walls, the oblique
    wall and the pillar reach that high), whether the ray is well clear of facet edges, and
    whether it ends on a plane (1) or on the faceted pillar (0)."""
    o, d = np.array([x, y]), np.array([math.cos(angle), math.sin(angle)])
    best, clean = math.inf, True
    for axis, plane in ((0, 5.0), (0, -5.0), (1, 4.0), (1, -4.0)):
        if d[axis] * (plane - o[axis]) > 0:
            best = min(best, (plane - o[axis]) / d[axis])
    nd = OBLIQUE_N @ d
    if nd < 0:
        t = (OBLIQUE_C - OBLIQUE_N @ o) / nd
        p = o + t * d
        u = (p - OBLIQUE_ENDS[0]) @ (OBLIQUE_ENDS[1] - OBLIQUE_ENDS[0]) / 1.6 ** 2
        if 0 <= u <= 1 and t > 0:
            best = min(best, t)
        clean &= not (-0.05 < u < 0.05 or 0.95 < u < 1.05)
    f = o - PILLAR
    b = f @ d
    disc = b * b - (f @ f - PILLAR_R ** 2)
    plane = 1.0
    if disc >= 0 and -b > 0 and -b - math.sqrt(disc) < best:
        best, plane = -b - math.sqrt(disc), 0.0
        clean &= math.sqrt(max(f @ f - b * b, 0.0)) < 0.8 * PILLAR_R
    else:
        clean &= math.sqrt(max(f @ f - b * b, 0.0)) > 1.05 * PILLAR_R
    return best, clean, plane
