"""Three-wheel omnidirectional drive with universal wheels (book Sec 2.4.1 and Sec 3.5).

General formula (2.72): wheel i with drive direction beta_i (body frame, CCW from body x) and
distance D from Q turns at ``r theta_i' = vx cos beta_i + vy sin beta_i + D omega``.

Layouts (the book uses several conventions, see the notes Sec 1.8):

* ``book``     beta = 0, 120, 240 deg, giving (2.73)/(2.74b);
* ``watanabe`` wheels placed at 30, 150, 270 deg, drive directions 120, 240, 360 deg (3.75a-c),
  the same matrix as J0^-1 of (10.35);
* ``custom``   any three distinct drive directions ``drive_directions_deg``.

Inputs are the body twist ``(vx, vy, omega)``; steps are exact (constant body twist).
"""
from __future__ import annotations

import math
from typing import Literal, Optional

import numpy as np
from pydantic import model_validator

from ..config import Finite, PositiveFloat, StrictModel
from .base import Footprint, Limits, LinearDriveModel, register_robot

LAYOUTS_DEG = {"book": (0.0, 120.0, 240.0), "watanabe": (120.0, 240.0, 360.0)}


def omni_matrix(r: float, distance: float, directions_rad) -> np.ndarray:
    """(2.72)/(2.74b): rows ``(1/r) [cos beta_i, sin beta_i, D]``."""
    b = np.asarray(directions_rad, dtype=float)
    return np.column_stack([np.cos(b), np.sin(b), np.full(b.shape, distance)]) / r


class Omni3Geometry(StrictModel):
    """YAML ``geometry`` of a three-wheel omnidirectional drive."""

    wheel_radius_m: PositiveFloat
    wheel_distance_m: PositiveFloat
    layout: Literal["book", "watanabe", "custom"] = "book"
    drive_directions_deg: Optional[tuple[Finite, Finite, Finite]] = None

    @model_validator(mode="after")
    def _directions(self):
        if (self.layout == "custom") != (self.drive_directions_deg is not None):
            raise ValueError("give drive_directions_deg exactly when layout is 'custom'")
        b = np.radians(self.directions_deg())
        if abs(np.linalg.det(omni_matrix(1.0, 1.0, b))) < 1e-3:
            raise ValueError("drive directions must be three distinct angles (else (2.74) is singular)")
        return self

    def directions_deg(self) -> tuple[float, float, float]:
        return self.drive_directions_deg if self.layout == "custom" else LAYOUTS_DEG[self.layout]


@register_robot
class Omni3(LinearDriveModel):
    """Universal-wheel omnidirectional drive; works for any number of wheels >= 3 (e.g. the
    four-wheel 45 deg platform of the VAF remark, L1761-1771), the YAML type has three."""

    name = "omni3"
    odometry_drive = "omni3"
    input_names = ("vx", "vy", "omega")
    drive_inputs = (0, 1, 2)
    Geometry = Omni3Geometry

    def __init__(self, wheel_radius: float, wheel_distance: float, drive_directions_rad,
                 footprint: Footprint, limits: Limits):
        super().__init__(omni_matrix(wheel_radius, wheel_distance, drive_directions_rad), footprint, limits)
        self.wheel_radius = wheel_radius
        self.wheel_distance = wheel_distance
        self.drive_directions = np.asarray(drive_directions_rad, dtype=float)
        self.wheel_names = tuple(f"wheel{i + 1}" for i in range(len(self.drive_directions)))

    @classmethod
    def from_geometry(cls, g: Omni3Geometry, footprint: Footprint, limits: Limits) -> "Omni3":
        dirs = [math.radians(d) for d in g.directions_deg()]
        return cls(g.wheel_radius_m, g.wheel_distance_m, dirs, footprint, limits)
