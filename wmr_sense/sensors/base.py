"""The sensor contract: a device mounted on the body, sampled at its own rate.

Every sensor turns the truth (and the world) into a time-stamped :class:`Measurement` with a
validity flag, drawing noise only from the generator it is handed.  Estimators get what they need
of a reading in exactly one way, :meth:`Sensor.observe` ``(measurement, world) ->``
:class:`Observation`: the measurement vector (NaN where a row is unusable) and the
:class:`MeasurementModel` (h, its Jacobian H, R(x), the angle-aware residual, row validity) of
that very reading - one copy of the physics, used by the simulator and by every filter.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, ClassVar, Optional, Protocol, runtime_checkable

import numpy as np
from ..config import NonNegFloat, PositiveFloat, StrictModel, Vec3, deg, parse
from ..geometry import planar_pose_to_se3, se3, wrap_angle
from ..registry import Registry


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
    cov: Optional[np.ndarray] = None   # the covariance the device reports with this reading (GPS), else None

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


@runtime_checkable
class MeasurementModel(Protocol):
    """z = h(x) + v, v ~ N(0, R(x)): the contract between a reading and every filter.

    ``x`` is the estimator's state, the pose (x, y, phi) first.  A model has

    * ``dim``, the length of z, and ``angular``, one flag per component (angles wrap);
    * ``h(x)``, the predicted reading, and ``H(x)`` its Jacobian (dim x len(x));
    * ``R(x)``, the noise covariance, which may depend on the state (a range sensor's noise grows
      with the range); called without ``x`` it gives the state-independent (or worst-case) value;
    * ``residual(z, zhat)``, z - zhat with angular components wrapped to (-pi, pi];
    * ``valid(z)``, which components of a reading can be used (default: the finite ones).

    Subclassing gives the defaults below (a central finite-difference H, the wrapping residual,
    the finiteness test, a scalar non-angular reading); a class with the same methods satisfies
    the protocol without it.
    """

    dim: int = 1
    angular: tuple[bool, ...] = (False,)

    def h(self, x: np.ndarray) -> np.ndarray:
        ...

    def R(self, x: Optional[np.ndarray] = None) -> np.ndarray:
        ...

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

    def valid(self, z: np.ndarray) -> np.ndarray:
        return np.isfinite(np.asarray(z, dtype=float))


class SubsetModel(MeasurementModel):
    """The rows ``rows`` of another model (its h, H, R and angle mask restricted)."""

    def __init__(self, model: MeasurementModel, rows):
        self.model = model
        self.rows = np.asarray(rows, dtype=int)
        self.dim = int(self.rows.size)
        mask = np.resize(np.asarray(model.angular, dtype=bool), model.dim)
        self.angular = tuple(bool(a) for a in mask[self.rows])

    def h(self, x):
        return np.atleast_1d(self.model.h(x))[self.rows]

    def H(self, x):
        return np.atleast_2d(self.model.H(x))[self.rows]

    def R(self, x=None):
        return np.atleast_2d(self.model.R(x))[np.ix_(self.rows, self.rows)]


class StackedModel(MeasurementModel):
    """Several models stacked into one measurement (block-diagonal R): the landmark observations
    of one scan, applied in one update."""

    def __init__(self, models):
        self.models = list(models)
        self.dim = sum(m.dim for m in self.models)
        self.angular = tuple(a for m in self.models for a in np.resize(np.asarray(m.angular, bool), m.dim))
        self._splits = np.cumsum([m.dim for m in self.models])[:-1]

    def h(self, x):
        return np.concatenate([np.atleast_1d(m.h(x)) for m in self.models])

    def H(self, x):
        return np.vstack([np.atleast_2d(m.H(x)) for m in self.models])

    def R(self, x=None):
        from scipy.linalg import block_diag
        return block_diag(*[np.atleast_2d(m.R(x)) for m in self.models])

    def residual(self, z, zhat):
        zs, hs = np.split(np.asarray(z, float), self._splits), np.split(np.asarray(zhat, float), self._splits)
        return np.concatenate([m.residual(a, b) for m, a, b in zip(self.models, zs, hs)])


def usable_rows(model: MeasurementModel, z) -> tuple[MeasurementModel, np.ndarray]:
    """The model and reading restricted to the rows ``model.valid(z)`` accepts (itself if all are)."""
    z = np.atleast_1d(np.asarray(z, dtype=float)).ravel()
    ok = np.asarray(model.valid(z), dtype=bool)
    if ok.all():
        return model, z
    rows = np.flatnonzero(ok)
    return SubsetModel(model, rows), z[rows]


@dataclass
class Observation:
    """What a filter takes from one reading: ``parts``, a list of (z, model), each z with NaN in its
    unusable rows.  Most readings are one part; a landmark scan has one part per associated
    landmark, and with ``gate_parts`` a filter gates each part on its own before stacking the
    accepted ones into one update.  ``keys`` names the parts (landmark ids)."""

    parts: list
    keys: tuple = ()
    gate_parts: bool = False

    @property
    def z(self) -> np.ndarray:
        return np.concatenate([np.atleast_1d(np.asarray(z, dtype=float)).ravel() for z, _ in self.parts])

    @property
    def model(self) -> MeasurementModel:
        return self.parts[0][1] if len(self.parts) == 1 else StackedModel([m for _, m in self.parts])


@dataclass(frozen=True)
class PlanarMount:
    """A sensor's place on the body as the planar filters see it: the lever arm ``xy`` (m, body
    frame) and the yaw of its x axis on the body (rad).  Used by every model whose reading depends
    on where the sensor sits (beacons, GPS antenna, range-bearing, heading)."""

    xy: tuple[float, float] = (0.0, 0.0)
    yaw: float = 0.0

    @classmethod
    def of(cls, mount_tf: np.ndarray) -> "PlanarMount":
        """From a 4x4 mount transform: its translation's x, y and the heading of its x axis."""
        return cls((float(mount_tf[0, 3]), float(mount_tf[1, 3])), math.atan2(mount_tf[1, 0], mount_tf[0, 0]))

    def lever(self, phi: float) -> np.ndarray:
        """The lever arm in the world frame at body heading ``phi``: Rz(phi) m."""
        c, s = math.cos(phi), math.sin(phi)
        mx, my = self.xy
        return np.array([c * mx - s * my, s * mx + c * my])

    def dlever_dphi(self, phi: float) -> np.ndarray:
        """d/dphi of :meth:`lever`: the lever turned by 90 degrees."""
        c, s = math.cos(phi), math.sin(phi)
        mx, my = self.xy
        return np.array([-s * mx - c * my, c * mx - s * my])

    def origin(self, x) -> np.ndarray:
        """The sensor's world x, y at pose x = (x, y, phi, ...)."""
        return np.asarray(x[:2], dtype=float) + self.lever(x[2])


class RangeBearingModel(MeasurementModel):
    """z = (range, bearing) of a point landmark from a sensor with lever arm ``mount_xy`` and yaw
    ``mount_yaw`` on the body (book (12.64) with the mount offset, bearing offset 0 in the REP-103
    sensor frame; the book's form is the special case lever 0 with offset pi/2).

    The landmark is either a known map point ``landmark_xy`` (localization, SLAM anchors) or the
    state components ``index``, ``index + 1`` (EKF-SLAM); then H is [H_r, 0.., H_f, 0..] (12.67).
    R = diag(range_sigma_m^2, bearing_sigma_rad^2).  Localization and SLAM share this one model."""

    dim = 2
    angular = (False, True)

    def __init__(self, landmark_xy, mount_xy, mount_yaw: float, range_sigma_m: float, bearing_sigma_rad: float,
                 index: Optional[int] = None):
        self.landmark = None if landmark_xy is None else np.asarray(landmark_xy, dtype=float)[:2]
        self.mount = PlanarMount((float(mount_xy[0]), float(mount_xy[1])), float(mount_yaw))
        self.sigmas = (float(range_sigma_m), float(bearing_sigma_rad))
        self.index = index
        self._R = np.diag([range_sigma_m ** 2, bearing_sigma_rad ** 2])

    def in_state(self, index: Optional[int]) -> "RangeBearingModel":
        """The same sensor observing the landmark held at state components ``index``, ``index + 1``
        (``None``: the fixed map point)."""
        return RangeBearingModel(self.landmark, self.mount.xy, self.mount.yaw, *self.sigmas, index=index)

    def _geometry(self, x):
        lever = self.mount.lever(x[2])
        lm = self.landmark if self.index is None else x[self.index:self.index + 2]
        if lm is None:
            raise ValueError("this range-bearing model has no landmark position (place it with in_state)")
        return lever, lm - (x[:2] + lever)

    def h(self, x) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        _, d = self._geometry(x)
        return np.array([math.hypot(d[0], d[1]), float(wrap_angle(math.atan2(d[1], d[0]) - x[2] - self.mount.yaw))])

    def H(self, x) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        lever, d = self._geometry(x)
        q = d @ d
        r = math.sqrt(q)
        ds = np.array([-lever[1], lever[0]])        # d(sensor origin)/d phi
        jac = np.zeros((2, x.size))
        jac[0, :3] = [-d[0] / r, -d[1] / r, -(d @ ds) / r]
        jac[1, :3] = [d[1] / q, -d[0] / q, (d[1] * ds[0] - d[0] * ds[1]) / q - 1.0]
        if self.index is not None:
            jac[:, self.index:self.index + 2] = [[d[0] / r, d[1] / r], [-d[1] / q, d[0] / q]]
        return jac

    def R(self, x=None) -> np.ndarray:
        return self._R.copy()


class MountSpec(StrictModel):
    """Where a device sits on the body: position (m) and roll, pitch, yaw (degrees).  With
    ``frame`` (a named mount of the robot file), ``xyz``/``rpy_deg`` are offsets in that frame;
    the scenario resolves it to the body frame before the sensor is built."""

    xyz: Vec3 = (0.0, 0.0, 0.0)
    rpy_deg: Vec3 = (0.0, 0.0, 0.0)
    frame: Optional[str] = None

    def transform(self) -> np.ndarray:
        return se3(self.xyz, tuple(deg(a) for a in self.rpy_deg))

    def planar(self) -> PlanarMount:
        """Lever arm and mount yaw on the body (see :class:`PlanarMount`)."""
        return PlanarMount.of(self.transform())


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
    camera: Any = None                    # an imaging sensor's camera model (projection, image size), else None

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
        if not self.failures:           # most sensors: no generator to build per reading
            return False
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

    def measurement_model(self, world=None) -> Optional[MeasurementModel]:
        """The sensor's model (on ``world`` where the physics needs the map); None for sensors no
        estimator consumes directly.  Filters do not call this: they call :meth:`observe`."""
        return None

    def assuming(self, overrides: Optional[dict], file: str = "<inline>", field: str = "assumed") -> "Sensor":
        """The sensor as a filter assumes it: a copy whose spec fields (noise sigmas, biases, ...)
        and ``mount`` (xyz, rpy_deg) are replaced by ``overrides``; itself when there are none.
        The simulator keeps drawing from the true sensor; the filter's models come from the copy."""
        if not overrides:
            return self
        data = dict(overrides)
        mount = data.pop("mount", None)
        spec = parse(type(self.spec), {**self.spec.model_dump(exclude_unset=True), **data}, file, prefix=field)
        if mount is not None:
            mount = parse(MountSpec, {**self.mount.model_dump(exclude_unset=True), **dict(mount)}, file, prefix=f"{field}.mount")
        return type(self)(self.name, spec, mount or self.mount, [])

    @property
    def planar_mount(self) -> PlanarMount:
        """Lever arm and mount yaw of this sensor on the body."""
        return PlanarMount.of(self.mount_tf)

    def reading_vector(self, m: Measurement) -> np.ndarray:
        """The reading as a float vector, NaN where a row is unusable: non-finite values and the
        beams flagged false in ``extra['beam_valid']``."""
        z = np.atleast_1d(np.asarray(m.value, dtype=float)).ravel().copy()
        valid = m.extra.get("beam_valid") if isinstance(m.extra, dict) else None
        if valid is not None and np.size(valid) == z.size:
            z[~np.asarray(valid, dtype=bool)] = np.nan
        return z

    def observe(self, m: Measurement, world) -> Optional[Observation]:
        """The one way a filter gets a reading's vector and model (None: nothing to use).

        Default: :meth:`reading_vector` with :meth:`measurement_model` ``(world)``; a model on the
        world's map does not change during a run, so it is built once per world.  Sensors whose
        model depends on the reading (GPS covariance, landmark identities) override this."""
        if world is not None and self._observed_world is world:
            model = self._observed_model
        else:
            model = self.measurement_model(world)
            if world is not None:
                self._observed_world, self._observed_model = world, model
        if model is None:
            return None
        return Observation([(self.reading_vector(m), model)])

    _observed_world: Any = None
    _observed_model: Any = None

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
    times: Optional[np.ndarray] = None         # (N,) each ray's time, s, for a sweep (None: the reading's)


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

    def reading_points(self, measurement: Measurement, truth: Truth) -> Optional[np.ndarray]:
        """The world points (N, 3) a reading puts on the map (range plots), or None for a sensor
        whose reading is not a set of points (cameras)."""
        return None


SENSOR_TYPES: Registry[Sensor] = Registry("sensor", (("wmr_sense.sensors", ("base", "loader")), ("wmr_sense.vision", ())))


def register_sensor(cls: type[Sensor]) -> type[Sensor]:
    """Class decorator: make a sensor type available to sensor files by its ``type_name``."""
    if not cls.type_name:
        raise TypeError(f"{cls.__name__} has no type_name")
    SENSOR_TYPES[cls.type_name] = cls
    return cls


__all__ = ["Truth", "Measurement", "MeasurementModel", "SubsetModel", "StackedModel", "usable_rows", "Observation",
           "PlanarMount", "RangeBearingModel", "MountSpec", "FailureWindow", "SensorSpec",
           "Sensor", "RaySensor", "RayRequest", "MotionHistory", "SENSOR_TYPES", "register_sensor"]
