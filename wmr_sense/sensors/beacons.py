"""Beacon sensors (book Sec 12.6): ultrasonic ranges for trilateration, optical bearings for
triangulation, to the world's beacons of the matching ``kind``, in the world's beacon order.

A beacon is seen when it is within ``max_range_m`` of the sensor and the ray from the sensor to
it hits nothing before it (line of sight, 1 cm tolerance).  Ranges are 3-D distances sensor ->
beacon with the ``noise`` chain applied (m).  Bearings are angles of the beacon relative to the
sensor's x axis (the robot's axis for a zero mount yaw), theta = wrap(atan2(dy, dx) - phi_s), the
``noise`` chain applied (rad), as a rotating head measures them (the scan's own motion is
ignored); stateful pieces (bias, Gauss-Markov...) run independently per beacon.  With ``identities: ambiguous`` the bearings are reported without identities: the seen
ones sorted in [0, 2pi), NaN-padded to the beacon count.  Unseen beacons are NaN; a reading with
none seen is invalid.
"""
from __future__ import annotations

import math
from typing import ClassVar, Literal

import numpy as np
from pydantic import Field

from ..config import PositiveFloat
from ..geometry import wrap_angle
from .base import MeasurementModel, PlanarMount, Sensor, SensorSpec, register_sensor
from .noise import NoiseList, make_noise

LOS_TOLERANCE_M = 0.01   # a hit this close before the beacon is the beacon's own mount
RAY_START_M = 1e-3       # rays start this far along their direction (a sensor on a surface)


class BeaconRangerSpec(SensorSpec):
    type: Literal["beacon_ranger"]
    rate_hz: PositiveFloat = 5.0
    max_range_m: PositiveFloat = 15.0
    noise: NoiseList = Field(default_factory=lambda: [{"type": "white", "sigma": 0.02}])


class BeaconBearingSpec(SensorSpec):
    type: Literal["beacon_bearing"]
    rate_hz: PositiveFloat = 5.0
    max_range_m: PositiveFloat = 60.0
    identities: Literal["known", "ambiguous"] = "known"
    noise: NoiseList = Field(default_factory=lambda: [{"type": "white", "sigma": 0.005}])


class BeaconModel(MeasurementModel):
    """Shared geometry: the sensor at lever arm m (and mount yaw) on the body, at ``height`` above
    the floor, beacons at known positions; R = variance I."""

    is_angle: ClassVar[bool] = False

    def __init__(self, beacons: np.ndarray, lever, height: float, mount_yaw: float, variance: float):
        self.beacons = np.asarray(beacons, dtype=float).reshape(-1, 3)
        self.mount = PlanarMount((float(lever[0]), float(lever[1])), float(mount_yaw))
        self.height, self.variance = height, variance
        self.dim = len(self.beacons)
        self.angular = (self.is_angle,) * self.dim

    @property
    def lever(self) -> np.ndarray:
        return np.array(self.mount.xy)

    @property
    def mount_yaw(self) -> float:
        return self.mount.yaw

    def sensor_xy(self, x):
        return self.mount.origin(x)

    def dsensor_dphi(self, x):
        return self.mount.dlever_dphi(x[2])

    def R(self, x=None):
        return self.variance * np.eye(self.dim)


class BeaconRangeModel(BeaconModel):
    """z_i = |b_i - s(x)| (3-D); H row [-dx/rho, -dy/rho, -(d . ds/dphi)/rho]."""

    is_angle = False

    def h(self, x):
        d = self.beacons[:, :2] - self.sensor_xy(x)
        return np.sqrt((d ** 2).sum(1) + (self.beacons[:, 2] - self.height) ** 2)

    def H(self, x):
        x = np.asarray(x, dtype=float)
        d = self.beacons[:, :2] - self.sensor_xy(x)
        rho = self.h(x)
        out = np.zeros((self.dim, x.size))
        out[:, 0], out[:, 1] = -d[:, 0] / rho, -d[:, 1] / rho
        out[:, 2] = -(d @ self.dsensor_dphi(x)) / rho
        return out


class BeaconBearingModel(BeaconModel):
    """z_i = wrap(atan2(dy, dx) - phi - mount_yaw); H row [dy/q, -dx/q, (dx dsy - dy dsx)/q - 1]
    with q = dx^2 + dy^2, ds = d(sensor xy)/dphi (book Sec 12.6.3 with a lever arm)."""

    is_angle = True

    def h(self, x):
        d = self.beacons[:, :2] - self.sensor_xy(x)
        return wrap_angle(np.arctan2(d[:, 1], d[:, 0]) - x[2] - self.mount_yaw)

    def H(self, x):
        x = np.asarray(x, dtype=float)
        d = self.beacons[:, :2] - self.sensor_xy(x)
        q = (d ** 2).sum(1)
        ds = self.dsensor_dphi(x)
        out = np.zeros((self.dim, x.size))
        out[:, 0], out[:, 1] = d[:, 1] / q, -d[:, 0] / q
        out[:, 2] = (-d[:, 0] * ds[1] + d[:, 1] * ds[0]) / q - 1.0
        return out


class _BeaconSensor(Sensor):
    kind: ClassVar[str] = ""
    model_class: ClassVar[type] = BeaconModel

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.noise_variance = make_noise(self.spec.noise).variance()
        self.chain = None                  # one error state per beacon, built at the first reading
        self.beacon_positions = None       # filled from the world at the first reading

    @property
    def mount_yaw(self) -> float:
        return self.planar_mount.yaw

    def reset(self, rng):
        self.chain = None                  # a new run: per-run constants are drawn afresh

    def beacons_of(self, world) -> tuple[list[int], np.ndarray]:
        chosen = [b for b in world.spec.beacons if b.kind == self.kind]
        return [b.id for b in chosen], np.array([b.position for b in chosen], dtype=float).reshape(-1, 3)

    def seen(self, world, origin: np.ndarray, beacons: np.ndarray) -> np.ndarray:
        """Within range and in line of sight."""
        d = beacons - origin
        dist = np.linalg.norm(d, axis=1)
        ok = dist <= self.spec.max_range_m
        if len(beacons):
            start = origin + RAY_START_M * d / dist[:, None]
            hits = world.cast(start, d, float(dist.max()) + 1.0)
            ok &= ~(hits.distance < dist - RAY_START_M - LOS_TOLERANCE_M)
        return ok

    def _measure(self, truth, world, rng):
        ids, beacons = self.beacons_of(world)
        self.beacon_positions = beacons
        origin = self.sensor_tf(truth)[:3, 3]
        ok = self.seen(world, origin, beacons)
        model = self._model(beacons)
        clean = model.h(truth.state[:3])
        if self.chain is None:
            self.chain = make_noise(self.spec.noise, shape=clean.shape)
        noisy = np.asarray(self.chain.apply(clean, 1.0 / self.spec.rate_hz, rng), dtype=float).reshape(-1)
        noisy = np.where(ok, noisy, np.nan)
        value, extra = self._report(noisy)
        extra = {**extra, "ids": ids} if "ids" not in extra else extra
        return value, bool(np.isfinite(noisy).any()), extra

    def _report(self, values: np.ndarray):
        return values.tolist(), {}

    def _model(self, beacons):
        pm = self.planar_mount
        return self.model_class(beacons, pm.xy, float(self.mount_tf[2, 3]), pm.yaw, self.noise_variance)

    def measurement_model(self, world=None):
        """The model over ``world``'s beacons of this kind (or those of the last reading)."""
        if world is not None:
            return self._model(self.beacons_of(world)[1])
        return None if self.beacon_positions is None else self._model(self.beacon_positions)


@register_sensor
class BeaconRanger(_BeaconSensor):
    type_name = "beacon_ranger"
    spec_model = BeaconRangerSpec
    unit = "m"
    kind = "ultrasonic_range"
    model_class = BeaconRangeModel


@register_sensor
class BeaconBearing(_BeaconSensor):
    type_name = "beacon_bearing"
    spec_model = BeaconBearingSpec
    unit = "rad"
    kind = "optical_bearing"
    model_class = BeaconBearingModel

    def _report(self, values):
        values = wrap_angle(values)
        if self.spec.identities == "known":
            return values.tolist(), {}
        seen = np.sort(np.mod(values[np.isfinite(values)], 2 * math.pi))
        padded = np.full(values.shape, np.nan)
        padded[:seen.size] = seen
        return padded.tolist(), {"ids": None}


__all__ = ["BeaconRangerSpec", "BeaconBearingSpec", "BeaconRanger", "BeaconBearing", "BeaconModel", "BeaconRangeModel",
           "BeaconBearingModel"]
