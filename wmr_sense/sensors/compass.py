"""Magnetic compass (book Sec 4.6.2): the robot's yaw from the horizontal geomagnetic field.

World frame x east, y north.  Magnetic north points at world angle psi_N = pi/2 - declination
(+ the local deflection of the world's disturbance zones, CCW positive, falling off as
``deflection * (1 - (d/r)^2)^2`` inside radius r of a zone's centre, 0 outside).  The sensor
sees the horizontal field m = B_h (cos(psi_N - yaw_s), sin(psi_N - yaw_s)) in its frame
(yaw_s = phi + mount yaw; the device is taken as level), distorted to S m + b by soft iron S and
hard iron b (uT); the magnetic angle theta = atan2(m_y, m_x) + white noise is quantized to
``resolution_deg`` (8 directions = 45 deg: the analog compass; both steps are the noise
library's ``white`` and ``quantization`` pieces) and reported as the yaw
wrap(pi/2 - declination_correction - theta).  ``declination_correction_deg`` is what the device
believes the declination is; omitted, it uses the world's (no declination error).

The measurement model (:class:`HeadingModel`) is this same chain without the noise, the
quantization and the local disturbance zones (which no filter knows): on a world it predicts the
hard- and soft-iron deflection and a declination error, so its R is the compass's own noise,
sigma^2 + resolution^2/12.  Without a world it is the bare heading phi + mount yaw.
"""
from __future__ import annotations

import math
from typing import Literal, Optional

import numpy as np

from ..config import Finite, NonNegFloat, PositiveFloat, Vec2, deg
from ..geometry import wrap_angle
from .base import MeasurementModel, Sensor, SensorSpec, register_sensor
from .noise import NoiseChain, QuantizationSpec, WhiteSpec, make_piece


class CompassSpec(SensorSpec):
    type: Literal["compass"]
    rate_hz: PositiveFloat = 10.0
    noise_sigma_deg: NonNegFloat = 0.0
    resolution_deg: Optional[PositiveFloat] = None
    declination_correction_deg: Optional[Finite] = None
    hard_iron_uT: Vec2 = (0.0, 0.0)
    soft_iron: tuple[Vec2, Vec2] = ((1.0, 0.0), (0.0, 1.0))


def disturbance_deflection(world, xy) -> float:
    """Sum of the world's zone deflections (rad) at ``xy``: D (1 - (d/r)^2)^2 for d < r."""
    total = 0.0
    for z in world.spec.magnetic_disturbances:
        q = math.hypot(xy[0] - z.center[0], xy[1] - z.center[1]) / z.radius_m
        if q < 1.0:
            total += deg(z.deflection_deg) * (1.0 - q * q) ** 2
    return total


class HeadingModel(MeasurementModel):
    """z = reading(phi + mount_yaw) + v, R = sigma^2 + resolution^2/12.  ``reading`` maps the
    sensor's yaw to the noise-free compass output (default: itself, H = [0, 0, 1]); H is its
    central difference otherwise."""

    angular = (True,)

    def __init__(self, mount_yaw: float, variance: float, reading=None):
        self.mount_yaw, self.variance, self.reading = mount_yaw, variance, reading

    def _z(self, yaw_s: float) -> float:
        return float(wrap_angle(yaw_s if self.reading is None else self.reading(yaw_s)))

    def h(self, x):
        return np.array([self._z(np.asarray(x, dtype=float)[2] + self.mount_yaw)])

    def H(self, x):
        row = np.zeros((1, np.asarray(x).size))
        if self.reading is None:
            row[0, 2] = 1.0
        else:
            yaw_s, eps = float(np.asarray(x, dtype=float)[2]) + self.mount_yaw, 1e-6
            row[0, 2] = float(wrap_angle(self._z(yaw_s + eps) - self._z(yaw_s - eps))) / (2 * eps)
        return row

    def R(self, x=None):
        return np.array([[self.variance]])


@register_sensor
class Compass(Sensor):
    type_name = "compass"
    spec_model = CompassSpec
    unit = "rad"

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        s = self.spec
        pieces = [make_piece(WhiteSpec(type="white", sigma=deg(s.noise_sigma_deg)))]
        if s.resolution_deg is not None:
            pieces.append(make_piece(QuantizationSpec(type="quantization", resolution=deg(s.resolution_deg))))
        self.noise = NoiseChain(pieces)     # on the magnetic angle (rad)

    @property
    def mount_yaw(self) -> float:
        return self.planar_mount.yaw

    def magnetic_angle(self, yaw_s: float, north: float, field_uT: float) -> float:
        """Angle of the (distorted) horizontal field in the sensor frame, noise-free."""
        m = field_uT * np.array([math.cos(north - yaw_s), math.sin(north - yaw_s)])
        m = np.asarray(self.spec.soft_iron, dtype=float) @ m + np.asarray(self.spec.hard_iron_uT, dtype=float)
        return math.atan2(m[1], m[0])

    def _field(self, world):
        """(declination, the device's declination correction, horizontal field strength)."""
        mag = world.spec.magnetic_field
        declination = deg(mag.declination_deg)
        correction = declination if self.spec.declination_correction_deg is None \
            else deg(self.spec.declination_correction_deg)
        return declination, correction, mag.strength_uT * math.cos(deg(mag.inclination_deg))

    def _measure(self, truth, world, rng):
        declination, correction, horizontal = self._field(world)
        xy = (truth.body_tf() @ self.mount_tf)[:2, 3]
        north = math.pi / 2 - declination + disturbance_deflection(world, xy)
        theta = self.magnetic_angle(truth.state[2] + self.mount_yaw, north, horizontal)
        theta = self.noise.apply(theta, 1.0 / self.spec.rate_hz, rng)
        return float(wrap_angle(math.pi / 2 - correction - theta)), True, {}

    def measurement_model(self, world=None):
        var = self.noise.variance()         # sigma^2 + resolution^2 / 12
        if world is None:
            return HeadingModel(self.mount_yaw, var)
        declination, correction, horizontal = self._field(world)
        north = math.pi / 2 - declination

        def reading(yaw_s: float) -> float:
            return math.pi / 2 - correction - self.magnetic_angle(yaw_s, north, horizontal)
        return HeadingModel(self.mount_yaw, var, reading)


__all__ = ["CompassSpec", "Compass", "HeadingModel", "disturbance_deflection"]
