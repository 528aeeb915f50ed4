"""Unicycle / differential drive (book Sec 2.3.1-2.3.2, eqs. 2.26-2.43).

Q is the midpoint of the wheel axle, ``a`` is HALF the track (the wheels are ``2a`` apart), ``r`` is
the wheel radius.  Wheel order is (right, left) as in (2.37d).  Inputs are ``(v, omega)`` = the
book's ``(v_Q, phi')``; steps are exact circular arcs.
"""
from __future__ import annotations

import numpy as np

from ..config import PositiveFloat, StrictModel
from .base import Footprint, Limits, LinearDriveModel, register_robot


def axle_matrix(r: float, a: float) -> np.ndarray:
    """(2.41): ``[theta_r', theta_l'] = (1/r) [[1, 0, a], [1, 0, -a]] (vx, vy, omega)``."""
    return np.array([[1.0, 0.0, a], [1.0, 0.0, -a]]) / r


def axle_constraint(phi: float, n_states: int) -> np.ndarray:
    """(2.42) / first row of (2.51b): no sideways motion of Q, ``-x' sin phi + y' cos phi = 0``."""
    row = np.zeros((1, n_states))
    row[0, :2] = (-np.sin(phi), np.cos(phi))
    return row


class DiffDriveGeometry(StrictModel):
    """YAML ``geometry`` of a differential drive."""

    wheel_radius_m: PositiveFloat
    half_track_m: PositiveFloat


@register_robot
class DiffDrive(LinearDriveModel):
    """Differential drive: (2.36) forward and (2.41) inverse kinematics, (2.42) constraint."""

    name = "diff_drive"
    odometry_drive = "diff_drive"
    input_names = ("v", "omega")
    wheel_names = ("right", "left")
    drive_inputs = (0, 1)
    input_matrix = np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 1.0]])  # (v, omega) -> (v, 0, omega)
    Geometry = DiffDriveGeometry

    def __init__(self, wheel_radius: float, half_track: float, footprint: Footprint, limits: Limits):
        super().__init__(axle_matrix(wheel_radius, half_track), footprint, limits)
        self.wheel_radius = wheel_radius
        self.half_track = half_track

    @classmethod
    def from_geometry(cls, g: DiffDriveGeometry, footprint: Footprint, limits: Limits) -> "DiffDrive":
        return cls(g.wheel_radius_m, g.half_track_m, footprint, limits)

    def constraint_matrix(self, state) -> np.ndarray:
        return axle_constraint(state[2], len(self.state_names))
