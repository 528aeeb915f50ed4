"""Odometry from encoder ticks for every drive (book Sec 12.5).

Each ``*_increment`` turns wheel travel into a body-frame pose increment ``(dx, dy, dphi)``; the
pose is then advanced at the midpoint heading by
:func:`wmr_sense.kinematics.odometry_step` (L13456-13460), one copy of that update.

Wheel naming follows the book: ``dl_1`` is the left (inner in a CCW turn) and ``dl_2`` the right
wheel, so ``dl_2 - dl_1 = 2 a dphi`` (12.18).
"""
from __future__ import annotations

import math

import numpy as np

from ..kinematics import odometry_step


def ticks_to_angle(dticks, counts_per_rev: int) -> np.ndarray:
    """Wheel rotation (rad) of tick increments: 2 pi dn / CPR."""
    return 2.0 * math.pi * np.asarray(dticks, dtype=float) / counts_per_rev



def diff_drive_increment(dl_1: float, dl_2: float, half_track: float) -> np.ndarray:
    """(12.18a,b): dl = (dl_1 + dl_2)/2, dphi = (dl_2 - dl_1)/(2a)."""
    return np.array([0.5 * (dl_1 + dl_2), 0.0, (dl_2 - dl_1) / (2.0 * half_track)])


def ackerman_increment(dl_1: float, dl_2: float, half_track: float, wheelbase: float,
                       steer: float | None = None, book_form: bool = False) -> np.ndarray:
    """Car-like (12.19)-(12.20) and tricycle (12.21)-(12.22) odometry from the rear wheels.

    dl = (dl_1 + dl_2)/2 (12.19a).  The heading: with ``steer`` (the steering angle phi_s of a
    third encoder) (12.20) dphi = tan(phi_s) (dl_1 + dl_2)/(2D); otherwise from the wheel
    difference: dphi = (dl_2 - dl_1)/(2a) - the erratum-corrected (12.19b), the rear wheels being
    2a apart - or, with ``book_form``, the book's printed (12.19b)/(12.21) dphi = (dl_2 - dl_1)/D,
    right only when D = 2a.
    """
    dl = 0.5 * (dl_1 + dl_2)
    if steer is not None:
        dphi = math.tan(steer) * dl / wheelbase
    elif book_form:
        dphi = (dl_2 - dl_1) / wheelbase
    else:
        dphi = (dl_2 - dl_1) / (2.0 * half_track)
    return np.array([dl, 0.0, dphi])


tricycle_increment = ackerman_increment   # (12.21)-(12.22) are (12.19)-(12.20) verbatim


def front_wheel_increment(dl_w: float, steer: float, wheelbase: float) -> np.ndarray:
    """A driven, steered front wheel (2.45)/(2.56a) integrated over a step: Q moves
    dl_w cos(psi), the heading turns dl_w sin(psi)/D."""
    return np.array([dl_w * math.cos(steer), 0.0, dl_w * math.sin(steer) / wheelbase])


def omni3_increment(d1: float, d2: float, d3: float, wheel_distance: float) -> np.ndarray:
    """Inverse of (12.23) (wheels at drive directions 0, 240, 120 deg, R = wheel distance):
    dx = (2 d1 - d2 - d3)/3, dy = (d3 - d2)/sqrt(3), dphi = (d1 + d2 + d3)/(3R)."""
    return np.array([(2.0 * d1 - d2 - d3) / 3.0, (d3 - d2) / math.sqrt(3.0),
                     (d1 + d2 + d3) / (3.0 * wheel_distance)])


def linear_drive_increment(robot, dtheta) -> np.ndarray:
    """Omni and mecanum drives: the body increment is the forward kinematics applied to the wheel
    rotations, pinv(A) dtheta - for mecanum wheels the inverse of (2.84), i.e. (2.82)."""
    return np.asarray(robot.body_twist(np.asarray(dtheta, dtype=float)), dtype=float)


def body_increment(robot, dtheta, steer: float | None = None, wheelbase_ratio: float = 1.0,
                   use_steering: bool = False, book_form: bool = False) -> np.ndarray:
    """The odometry increment of ``robot`` for wheel rotations ``dtheta`` (rad, the model's wheel
    order), with the nominal track ``2a / e_b`` (``wheelbase_ratio`` e_b = b_actual/b_nominal).
    A plant built on a kinematic drive (``diff_drive_dynamic``, ``omni3_dynamic``, the disturbed and
    pan-camera drives) has that drive's wheels: ``robot.odometry_drive`` names it."""
    name = robot.odometry_drive
    dl = robot.wheel_radius * np.asarray(dtheta, dtype=float)
    if name == "diff_drive":
        return diff_drive_increment(dl[1], dl[0], robot.half_track / wheelbase_ratio)
    if name == "car_rear":
        return ackerman_increment(dl[1], dl[0], robot.half_track / wheelbase_ratio, robot.wheelbase,
                                  steer if use_steering else None, book_form)
    if name in ("car_front", "tricycle"):
        if steer is None:
            raise ValueError(f"{name} odometry needs the steering angle")
        return front_wheel_increment(dl[0], steer, robot.wheelbase)
    if name in ("omni3", "mecanum"):
        return linear_drive_increment(robot, dtheta)
    raise ValueError(f"no odometry for drive {robot.name!r}")


def integrate(pose, increment) -> np.ndarray:
    """Advance a pose by a body increment at the midpoint heading."""
    return odometry_step(pose, increment)


__all__ = ["ticks_to_angle", "diff_drive_increment", "ackerman_increment", "tricycle_increment",
           "front_wheel_increment", "omni3_increment", "linear_drive_increment", "body_increment", "integrate"]
