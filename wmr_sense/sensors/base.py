"""The sensor contract: a device mounted on the body, sampled at its own rate.

Every sensor turns the truth (and the world) into a time-stamped :class:`Measurement` with a
validity flag, drawing noise only from the generator it is handed, and provides the
:class:`MeasurementModel` (h, its Jacobian H, R) that estimators use - one copy of the physics.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar, Optional

import numpy as np
from ..config import NonNegFloat, PositiveFloat, StrictModel, Vec3, deg
from ..geometry import planar_pose_to_se3, se3, wrap_angle


@dataclass
class Truth:
    """The true robot state handed to sensors (never to controllers or estimators).

    ``state`` is the robot model's state (x, y, phi[, ...]); ``twist`` the body twist
    (vx, vy, omega) in m/s and rad/s; ``wheel_angles`` the accumulated wheel rotations (rad)
    and ``wheel_speeds`` the wheel rates (rad/s) in the model's wheel order.
    """

    t: float
    state: np.ndarray
    twist: np.ndarray
    wheel_angles: np.ndarray
    wheel_speeds: np.ndarray
    robot: Any = None
    floor_material: Optional[int] = None
    history: Any = None   # a MotionHistory for sensors that look back (latency, scan motion)

    @property
    def pose(self) -> np.ndarray:
        return self.state[:3]

    def body_tf(self) -> np.ndarray:
        """Body frame in the world as a 4x4 transform (the robot stays on the floor, z = 0)."""
        x, y, phi = self.state[:3]
        return planar_pose_to_se3(x, y, phi)


@dataclass
class Measurement:
    """One reading: ``value`` in ``unit`` taken at ``time_s``; ``valid`` False for no reading."""

    sensor: str
    time_s: float
    value: Any
    valid: bool
    unit: str
    extra: dict = field(default_factory=dict)

    def as_json(self) -> dict:
        """``time_s``, ``valid``, ``value`` (a number or nested lists; integers stay integers,
        non-finite numbers become null) and ``unit``."""
        raw = np.asarray(self.value)
        if raw.dtype.kind in "iub":
            value = raw.tolist()
        else:
            v = np.asarray(raw, dtype=float)
            value = np.where(np.isfinite(v), v, np.nan).tolist()
            value = _nan_to_none(value)
        return {"time_s": float(self.time_s), "valid": bool(self.valid), "value": value, "unit": self.unit}


def _nan_to_none(x):
    if isinstance(x, list):
        return [_nan_to_none(a) for a in x]
    return None if x != x else x


class MeasurementModel:
    """z = h(x) + v, v ~ N(0, R): what an estimator needs of a sensor.

    ``x`` is the estimator's pose state (x, y, phi, ...).  Subclasses implement ``h`` and ``R``;
    ``H`` defaults to a central finite difference and should be overridden with the analytic
    Jacobian where there is one.  ``angular`` marks components of z that are angles, so
    residuals wrap.
    """

    dim: int = 1
    angular: tuple[bool, ...] = (False,)

    def h(self, x: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def R(self) -> np.ndarray:
        raise NotImplementedError

    def H(self, x: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        eps = 1e-6
        cols = []
        for i in range(x.size):
            dx = np.zeros_like(x)
            dx[i] = eps
            cols.append(self.residual(self.h(x + dx), self.h(x - dx)) / (2 * eps))
        return np.stack(cols, axis=1)

    def residual(self, z: np.ndarray, zhat: np.ndarray) -> np.ndarray:
        r = np.asarray(z, dtype=float) - np.asarray(zhat, dtype=float)
        mask = np.resize(np.asarray(self.angular, dtype=bool), r.shape)
        return np.where(mask, wrap_angle(r), r)


class MountSpec(StrictModel):
    """Where a device sits on the body: position (m) and roll, pitch, yaw (degrees)."""

    xyz: Vec3 = (0.0, 0.0, 0.0)
    rpy_deg: Vec3 = (0.0, 0.0, 0.0)

    def transform(self) -> np.ndarray:
        return se3(self.xyz, tuple(deg(a) for a in self.rpy_deg))


class FailureWindow(StrictModel):
    start_s: NonNegFloat
    end_s: NonNegFloat


class SensorSpec(StrictModel):
    """Fields every sensor file has; each sensor type extends this with its own."""

    type: str
    description: str = ""
    rate_hz: PositiveFloat = 10.0
    latency_s: NonNegFloat = 0.0


_LAST_BODY: list = [None, None, None]    # the truth last asked for, its pose, its body frame


def _body_tf(truth: Truth) -> np.ndarray:
    """``truth.body_tf()``, built once per truth and pose: every sensor due at a tick asks for it."""
    pose = truth.state[:3].tobytes()
    if _LAST_BODY[0] is not truth or _LAST_BODY[1] != pose:
        _LAST_BODY[:] = truth, pose, truth.body_tf()
    return _LAST_BODY[2]


class Sensor:
    """Base class of every device.  Subclasses set ``type_name``, ``spec_model`` and ``unit``
    and implement :meth:`_measure`; they may override :meth:`measurement_model`.
    """

    type_name: ClassVar[str] = ""
    spec_model: ClassVar[type[SensorSpec]] = SensorSpec
    unit: ClassVar[str] = ""
    reads_floor: ClassVar[bool] = False   # True: measure reads truth.floor_material (the loop casts it)

    def __init__(self, name: str, spec: SensorSpec, mount: MountSpec | None = None,
                 failures: list[FailureWindow] | None = None):
        self.name = name
        self.spec = spec
        self.mount = mount or MountSpec()
        self.mount_tf = self.mount.transform()
        self.failures = list(failures or [])

    @property
    def rate_hz(self) -> float:
        return self.spec.rate_hz

    @property
    def latency_s(self) -> float:
        return self.spec.latency_s

    def failed_at(self, t: float) -> bool:
        return any(w.start_s <= t < w.end_s for w in self.failures)

    def sensor_tf(self, truth: Truth) -> np.ndarray:
        """The sensor frame in the world (4x4)."""
        return _body_tf(truth) @ self.mount_tf

    def measure(self, truth: Truth, world, rng: np.random.Generator) -> Measurement:
        """One reading at ``truth.t``.  Inside a failure window the reading is invalid (NaN),
        but noise is still drawn so that the other readings do not depend on the window."""
        value, valid, extra = self._measure(truth, world, rng)
        return self._stamp(truth, value, valid, extra)

    def _stamp(self, truth: Truth, value, valid, extra) -> Measurement:
        if self.failed_at(truth.t):
            value = np.full(np.shape(value), np.nan) if np.ndim(value) else float("nan")
            valid = False
            extra = {**extra, "failure": True}
        return Measurement(self.name, float(truth.t), value, bool(valid), self.unit, extra)

    def _measure(self, truth: Truth, world, rng: np.random.Generator) -> tuple[Any, bool, dict]:
        raise NotImplementedError

    def measurement_model(self) -> Optional[MeasurementModel]:
        """The model estimators use; None for sensors no estimator consumes directly."""
        return None

    def reset(self, rng: np.random.Generator) -> None:
        """Start of a run: draw per-run constants (e.g. a turn-on bias).  Default: nothing."""


class MotionHistory:
    """The recent true motion a sensor may look back on (``Truth.history``): scan motion, latency."""

    def at(self, t: float) -> Truth:
        """The truth at an earlier time ``t``."""
        raise NotImplementedError

    def poses_at(self, times) -> np.ndarray:
        """(n, 3) planar poses (x, y, phi) at earlier ``times``."""
        raise NotImplementedError


@dataclass
class RayRequest:
    """Primary rays a range sensor wants cast this tick (world frame)."""

    origins: np.ndarray       # (N, 3)
    directions: np.ndarray    # (N, 3)
    max_range: float = np.inf
    data: dict = field(default_factory=dict)   # the sensor's own bookkeeping (beam ids, weights)


class RaySensor(Sensor):
    """A sensor whose reading comes from ray casts.  The simulator gathers the
    :meth:`ray_request` of every ray sensor due at a tick, casts them all in one call, and
    hands each its share of the hits through :meth:`from_hits` (secondary rays, such as a
    sonar's specular bounce, may be cast there)."""

    def ray_request(self, truth: Truth, rng: np.random.Generator) -> RayRequest:
        raise NotImplementedError

    def from_hits(self, request: RayRequest, hits, truth: Truth, world,
                  rng: np.random.Generator) -> tuple[Any, bool, dict]:
        raise NotImplementedError

    def _measure(self, truth, world, rng):
        req = self.ray_request(truth, rng)
        hits = world.cast(req.origins, req.directions, req.max_range)
        return self.from_hits(req, hits, truth, world, rng)

    def finish(self, request: RayRequest, hits, truth: Truth, world, rng) -> Measurement:
        """The batched path's counterpart of :meth:`measure` (failure windows applied)."""
        value, valid, extra = self.from_hits(request, hits, truth, world, rng)
        return self._stamp(truth, value, valid, extra)


SENSOR_TYPES: dict[str, type[Sensor]] = {}


def register_sensor(cls: type[Sensor]) -> type[Sensor]:
    """Class decorator: make a sensor type available to sensor files by its ``type_name``."""
    if not cls.type_name:
        raise TypeError(f"{cls.__name__} has no type_name")
    SENSOR_TYPES[cls.type_name] = cls
    return cls


__all__ = ["Truth", "Measurement", "MeasurementModel", "MountSpec", "FailureWindow", "SensorSpec",
           "Sensor", "RaySensor", "RayRequest", "MotionHistory", "SENSOR_TYPES", "register_sensor"]
