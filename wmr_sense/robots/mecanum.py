"""Four mecanum wheels with +-45 deg rollers (book Sec 2.4.2, eqs. 2.82-2.85).

Frame mapping: the book's platform frame Q x_Q y_Q has **y_Q forward** and x_Q to the right (z up,
right-handed).  wmr-sense uses REP-103 body axes (x forward, y left), so

    x_Q' = -vy,   y_Q' = vx,   phi_Q' = omega,

and the book's platform angle is ``phi_book = phi - pi/2`` in the world transform (2.83).  Wheel
order is the book's 1..4; (2.84) spins wheels 1 and 4 forward for a CCW turn, so they are the
right-hand wheels.  Only ``d1 + d2`` (|d_cix| + |d_ciy| of (2.80)) enters the kinematics.
Inputs are the body twist ``(vx, vy, omega)``; steps are exact (constant body twist).
"""
from __future__ import annotations

import numpy as np

from ..config import PositiveFloat, StrictModel
from .base import Footprint, Limits, LinearDriveModel, register_robot

#: REP-103 body twist (vx, vy, omega) -> the book's platform twist (x_Q', y_Q', phi_Q').
REP_TO_BOOK = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])


def mecanum_book_matrix(wheel_radius: float, d_sum: float) -> np.ndarray:
    """(2.84): book platform twist -> wheel hub speeds theta_ix'."""
    s = d_sum
    return np.array([[-1.0, 1.0, s], [1.0, 1.0, -s], [-1.0, 1.0, -s], [1.0, 1.0, s]]) / wheel_radius


class MecanumGeometry(StrictModel):
    """YAML ``geometry`` of a four-mecanum-wheel platform."""

    wheel_radius_m: PositiveFloat
    d1_m: PositiveFloat
    d2_m: PositiveFloat


@register_robot
class Mecanum(LinearDriveModel):
    """Mecanum platform: inverse (2.84) in REP-103 axes; the forward map is its pseudo-inverse,
    which equals (2.82) exactly."""

    name = "mecanum"
    odometry_drive = "mecanum"
    input_names = ("vx", "vy", "omega")
    wheel_names = ("wheel1", "wheel2", "wheel3", "wheel4")
    drive_inputs = (0, 1, 2)
    Geometry = MecanumGeometry

    def __init__(self, wheel_radius: float, d1: float, d2: float, footprint: Footprint, limits: Limits):
        super().__init__(mecanum_book_matrix(wheel_radius, d1 + d2) @ REP_TO_BOOK, footprint, limits)
        self.wheel_radius = wheel_radius
        self.d1, self.d2 = d1, d2

    @classmethod
    def from_geometry(cls, g: MecanumGeometry, footprint: Footprint, limits: Limits) -> "Mecanum":
        return cls(g.wheel_radius_m, g.d1_m, g.d2_m, footprint, limits)
