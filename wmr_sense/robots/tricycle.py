"""Tricycle (book Sec 2.3.3, eqs. 2.45-2.48): one front wheel, both driven and steered, two passive
rear wheels; Q is the rear-axle midpoint.  Inputs are the front-wheel spin rate ``theta_w'``
(rad/s, ``v_w = r theta_w'``) and the steering rate ``psi'``; kinematically (2.45) equals the
front-drive car (2.56a) with ``v1 = r theta_w'``.
"""
from __future__ import annotations

from .base import register_robot
from .car import FrontDriveBicycle


@register_robot
class Tricycle(FrontDriveBicycle):
    """Tricycle (2.45): ``p' = [r cos psi cos phi, r cos psi sin phi, (r/D) sin psi, 0] theta_w'
    + [0, 0, 0, 1] psi'``."""

    name = "tricycle"
    odometry_drive = "tricycle"
    input_names = ("theta_w_dot", "psi_dot")

    @property
    def speed_per_input(self) -> float:
        return self.wheel_radius
