"""What the EKF and UKF localizers share: configuration, the prediction source, gating and the
divergence guard.  The filter arithmetic lives in a *core* (``EKFCore``, ``UKFCore``) that takes
the motion and measurement models per call (predictor and updater kept apart, as Stone Soup does).

Feeding (see docs/estimators.md): the simulator calls ``predict(u, dt, t)`` after every plant step
with the applied command, and ``update(m)`` with every delivered measurement.  With
``prediction.source: command`` the command's body twist times dt is the odometry increment; with
``source: encoders`` the increment comes from the encoder measurement named by
``prediction.sensor`` (and ``predict`` only keeps the clock).  A gyro named by
``prediction.gyro`` replaces the heading increment by its integrated rate; with
``prediction.gyro_states`` the gyro's bias and scale factor are states after the pose
(:class:`~wmr_sense.estimators.motion.GyroErrorMotion`), the belief staying the pose.  With
``extrapolate_belief`` the belief asked at t is the pose predicted from the last increment to t.
Every update gets its measurement vector and model from ``sensor.observe(measurement, world)``
(the :class:`~wmr_sense.sensors.base.MeasurementModel` contract), and nothing else of the sensor.

Range scans (a :class:`~wmr_sense.sensors.range_model.BeamRangeModel`) take a path of their own
(:meth:`PoseFilter.scan_update`): the valid beams, optionally those away from a range jump of the
predicted scan (``edge_jump_m``), thinned to at most ``max_beams`` by :func:`subsample_rows`,
each beam evaluated at the pose it was taken from (``beam_timing: per_beam``: the odometry since
the beam's time, interpolated in :class:`OdometryTrack`), then gated as the entry says.
"""
from __future__ import annotations

import bisect
import itertools
import math
from collections import deque
from dataclasses import dataclass
from typing import Any, Literal, Optional, Protocol, Union, runtime_checkable

import numpy as np
from pydantic import Field, model_validator

from ..config import Finite, NonNegFloat, PositiveFloat, StrictModel, deg
from ..errors import ConfigError, WmrSenseError
from ..belief import Belief
from .base import Estimator, EstimatorSpec, UpdateReport, fill_velocity_states, initial_twist
from .gating import NISGate
from .kalman import is_spd, symmetrize
from .trilateration import initial_pose_from_bearings, initial_pose_from_ranges
from ..sensors.base import StackedModel, SubsetModel, usable_rows
from ..sensors.beacons import BeaconModel
from ..sensors.encoders import WheelEncoders
from ..sensors.gyro import Gyro
from ..sensors.range_model import BeamRangeModel
from .models import ScaledNoiseModel
from .motion import GyroErrorMotion, GyroErrorPrior, OdometryMotion, OdometryNoise, PaddedMotion


@dataclass
class Innovation:
    """Innovation z~ (12.26/12.85), its covariance S (12.27) and whatever the core needs to correct."""

    nu: np.ndarray
    S: Optional[np.ndarray]
    context: Any = None
    solve: Any = None       # v -> S^-1 v when the core has a cheaper way than a dense S (then S may be None)
    S_diag: Optional[np.ndarray] = None   # the diagonal of S, when S is not formed

    def row_variances(self) -> np.ndarray:
        """The diagonal of S: each row's innovation variance."""
        return self.S_diag if self.S_diag is not None else np.diag(self.S)

    def nis(self) -> float:
        """nu^T S^-1 nu."""
        if self.solve is not None:
            return float(self.nu @ self.solve(self.nu))
        return float(self.nu @ np.linalg.solve(self.S, self.nu))


@runtime_checkable
class IncrementSensor(Protocol):
    """A prediction sensor that reports the body increment itself (a visual-odometry front end,
    a test's stand-in) instead of cumulative wheel ticks."""

    def odometry_increment(self, m) -> np.ndarray:
        ...


class TickOdometry:
    """Turns cumulative encoder tick counts (``wheel_encoders`` readings) into body increments by the
    book's odometry for the drive (12.18)-(12.23), with the nominal wheel geometry."""

    def __init__(self):
        self.prev: Optional[np.ndarray] = None

    def increment(self, m, robot, assumed: Optional["AssumedOdometry"] = None) -> Optional[np.ndarray]:
        from ..sensors.odometry import body_increment

        ticks = np.asarray(m.value, dtype=float)
        prev, self.prev = self.prev, ticks
        if prev is None or prev.shape != ticks.shape:
            return None
        dtheta = 2.0 * np.pi * (ticks - prev) / float(m.extra["counts_per_rev"])
        steer = m.extra.get("steer_angle_rad")
        ratio = 1.0
        if assumed is not None and assumed.wheel_radius_m is not None:
            dtheta = dtheta * (assumed.wheel_radius_m / robot.wheel_radius)   # dl = r_assumed dtheta
        if assumed is not None and assumed.half_track_m is not None:
            ratio = robot.half_track / assumed.half_track_m
        return body_increment(robot, dtheta, steer=steer, wheelbase_ratio=ratio, use_steering=steer is not None)


class AssumedOdometry(StrictModel):
    """The wheel geometry the odometry assumes (default: the robot's nominal one)."""

    wheel_radius_m: Optional[PositiveFloat] = None
    half_track_m: Optional[PositiveFloat] = None


class PredictionSpec(StrictModel):
    """Where the odometry increments come from."""

    source: Literal["command", "encoders"] = "command"
    sensor: Optional[str] = None                 # the mounted encoder sensor (source: encoders)
    gyro: Optional[str] = None                   # a mounted gyro driving the heading increment
    gyro_sigma_rad_s: Optional[PositiveFloat] = None   # its rate noise; default: the gyro's R
    gyro_states: list[Literal["bias", "scale_factor"]] = Field(default_factory=list)   # estimated after the pose
    gyro_assumed: dict[str, Any] = Field(default_factory=dict)   # gyro spec fields the filter assumes
    assumed: AssumedOdometry = AssumedOdometry()

    @model_validator(mode="after")
    def _sensor_for_encoders(self):
        if self.source == "encoders" and not self.sensor:
            raise ValueError("source 'encoders' needs 'sensor': the name of the mounted encoder sensor")
        if (self.gyro_states or self.gyro_assumed) and not self.gyro:
            raise ValueError("gyro_states and gyro_assumed need 'gyro': the name of the mounted gyro")
        if self.gyro_assumed and not self.gyro_states:
            raise ValueError("gyro_assumed sets the prior of gyro_states: give gyro_states too")
        if len(set(self.gyro_states)) != len(self.gyro_states):
            raise ValueError("gyro_states: each of 'bias', 'scale_factor' at most once")
        return self


class UpdateEntry(StrictModel):
    """One measurement source; ``r_scale`` multiplies the sensor's R (filter tuning); ``assumed``
    replaces fields of the sensor's spec (and its ``mount``) in the filter's model only.  For range
    scans: ``max_beams`` thins the valid beams (:func:`subsample_rows`), ``edge_jump_m`` drops the
    beams next to a jump of the predicted scan, ``beam_timing`` says from which pose each beam is
    evaluated (``per_beam``: the pose at the beam's own time; ``reading``: all at the state)."""

    sensor: str
    r_scale: PositiveFloat = 1.0
    assumed: dict[str, Any] = Field(default_factory=dict)
    gate: Optional[Literal["reading", "rows"]] = None   # rows: each row's own innovation, 1 dof; None: rows
                                                         # for range scans, reading for everything else
    max_beams: Optional[int] = Field(None, ge=1, le=100_000)
    edge_jump_m: Optional[PositiveFloat] = None
    beam_timing: Literal["per_beam", "reading"] = "per_beam"


def subsample_rows(rows: np.ndarray, max_rows: Optional[int]) -> np.ndarray:
    """Every k-th of ``rows`` (in beam order, the first kept), k = ceil(n / max_rows): at most
    ``max_rows`` rows, evenly spread over the scan, and more than max_rows / 2 whenever
    n >= max_rows (all of them for n <= max_rows)."""
    rows = np.asarray(rows, dtype=int)
    if max_rows is None or rows.size <= max_rows:
        return rows
    return rows[::math.ceil(rows.size / max_rows)]


def edge_free_rows(predicted: np.ndarray, rows: np.ndarray, jump_m: float) -> np.ndarray:
    """The ``rows`` whose predicted range differs from both neighbours' (beam order, the scan's
    ends have one) by at most ``jump_m``: beams away from the edge of an obstacle, where a small
    pose error moves the hit to another surface and the linearization fails."""
    r = np.asarray(predicted, dtype=float)
    jump = np.abs(np.diff(r)) > jump_m
    near_edge = np.zeros(r.size, dtype=bool)
    near_edge[:-1] |= jump
    near_edge[1:] |= jump
    return rows[~near_edge[rows]]


class OdometryTrack:
    """The filter's odometry increments composed into a planar path over the last ``span_s``
    seconds, to say how the body moved between two times (a rotating lidar's beam times)."""

    def __init__(self, t0: float, span_s: float = 2.0):
        self.span_s = float(span_s)
        self.times: deque = deque([float(t0)])
        self.knots: deque = deque([(float(t0), 0.0, 0.0, 0.0)])

    def add(self, t: float, inc) -> None:
        """Append the pose after the body increment ``inc`` (dx, dy, dphi in the body frame)."""
        _, x, y, phi = self.knots[-1]
        c, s = math.cos(phi), math.sin(phi)
        self.knots.append((float(t), x + c * inc[0] - s * inc[1], y + s * inc[0] + c * inc[1], phi + inc[2]))
        self.times.append(float(t))
        while len(self.knots) > 2 and self.times[1] < t - self.span_s:
            self.knots.popleft()
            self.times.popleft()

    def deltas(self, times, twist) -> np.ndarray:
        """(n, 3) body poses at ``times`` relative to the newest knot (the filter's state), linearly
        interpolated between knots; outside them extrapolated with the body ``twist``."""
        t = np.asarray(times, dtype=float)
        first = max(bisect.bisect_right(self.times, float(t.min())) - 1, 0)    # the knots the times need
        k = np.array(list(itertools.islice(self.knots, first, None)), dtype=float)
        ts = k[:, 0]
        tc = np.clip(t, ts[0], ts[-1])
        xs = np.interp(tc, ts, k[:, 1])
        ys = np.interp(tc, ts, k[:, 2])
        ph = np.interp(tc, ts, k[:, 3])
        dt = t - tc                                   # beyond the knots: the twist, in the body frame
        c, s = np.cos(ph), np.sin(ph)
        xs = xs + (c * twist[0] - s * twist[1]) * dt
        ys = ys + (s * twist[0] + c * twist[1]) * dt
        ph = ph + twist[2] * dt
        x0, y0, p0 = k[-1, 1:]
        c0, s0 = math.cos(p0), math.sin(p0)
        dx, dy = xs - x0, ys - y0
        return np.column_stack([c0 * dx + s0 * dy, -s0 * dx + c0 * dy, ph - p0])


class PoseFilterSpec(EstimatorSpec):
    prediction: PredictionSpec = PredictionSpec()
    updates: list[Union[str, UpdateEntry]] = Field(default_factory=list)
    gate_probability: Optional[float] = Field(0.99, gt=0.0, le=1.0)
    initial_sigma_xy_m: NonNegFloat = 0.1
    initial_sigma_phi_deg: NonNegFloat = 3.0
    initial_offset: tuple[Finite, Finite, Finite] = (0.0, 0.0, 0.0)   # x, y (m), phi (deg) added to the start
    initialize_from: Optional[str] = None        # beacon ranger / bearing sensor: reset the pose at its first fix
    extrapolate_belief: bool = False             # the belief at the time asked, not at the last increment's
    process_noise: OdometryNoise = OdometryNoise()

    def update_entries(self) -> list[UpdateEntry]:
        return [UpdateEntry(sensor=u) if isinstance(u, str) else u for u in self.updates]


def scaled(model, entry: UpdateEntry):
    """``model`` with the entry's ``r_scale`` applied (itself for 1)."""
    return model if entry.r_scale == 1.0 else ScaledNoiseModel(model, entry.r_scale)


def divergence_event(t: float, reason: str, **info) -> dict:
    """The event dict a divergence becomes (logged in summary.json events)."""
    return {"time_s": float(t), "kind": "divergence", "message": reason, **info}


class PoseFilter(Estimator):
    """Base of the Gaussian pose filters; subclasses provide :meth:`make_core`."""

    spec_model = PoseFilterSpec
    #: Whether a moved beam's R grows by its pose's odometry variance (filters that weigh by R).
    adds_beam_pose_variance = True
    #: Whether the filter's state may carry the gyro's errors after the pose (``prediction.gyro_states``).
    estimates_gyro_errors = False

    def __init__(self, spec, robot, sensors, world, initial: Belief, file="<inline>", field="estimator"):
        super().__init__(spec, robot, sensors, world, initial, file, field)
        self.entries = {e.sensor: e for e in spec.update_entries()}
        self._check_sensors()
        self.assumed = {name: sensors[name].assuming(e.assumed, file, self.where(f"updates[{i}].assumed"))
                        if e.assumed else sensors[name] for i, (name, e) in enumerate(self.entries.items())}
        off = spec.initial_offset
        x0 = np.asarray(initial.state[:3], dtype=float) + [off[0], off[1], deg(off[2])]
        s_xy, s_phi = spec.initial_sigma_xy_m, deg(spec.initial_sigma_phi_deg)
        var0 = [s_xy ** 2, s_xy ** 2, s_phi ** 2]
        self.motion = OdometryMotion()
        self.gyro_motion: Optional[GyroErrorMotion] = None
        self.gyro_prior: Optional[GyroErrorPrior] = None
        if spec.prediction.gyro_states:
            x0, var0 = self._gyro_error_states(x0, var0)
        self.state_angular = (False, False, True) + (False,) * (len(x0) - 3)
        self._prior = (x0, np.diag(var0) + 1e-12 * np.eye(len(x0)), initial)   # where every run starts
        self._gyro_rate_var_value: Optional[float] = None
        self._reports_increments: Optional[bool] = None    # the prediction sensor is an IncrementSensor
        self._half_track = None if robot is None else robot.half_track
        if spec.process_noise.wheel_slip_sigma_m_per_sqrt_m > 0.0 and self._half_track is None:
            raise ConfigError(file, self.where("process_noise.wheel_slip_sigma_m_per_sqrt_m"),
                              "wheel slip needs a differential drive's half track (this drive has none)")
        self._begin_run()

    def reset(self, rng: np.random.Generator) -> None:
        """Start of a run: the filter back at its prior, so a loaded scenario runs again from the
        same start (a Simulation resets its estimator when it is built)."""
        self._begin_run()

    def _begin_run(self) -> None:
        """The run state at the prior: the core, the gate's counts, the events, the odometry and
        gyro accumulators."""
        x0, P0, initial = self._prior
        self.core = self.make_core(x0.copy(), P0.copy())
        self.gate = NISGate(self.spec.gate_probability)
        self.template = np.asarray(initial.state, dtype=float).copy()
        self.events: list[dict] = []
        self.diverged = False
        self.t = float(initial.t)
        self._t_last_increment = float(initial.t)
        self._twist = initial_twist(initial)
        self._gyro_dphi = 0.0
        self._gyro_T = 0.0
        self._gyro_var = 0.0
        self._gyro_t: Optional[float] = None
        self._gyro_used = False
        self._ticks = TickOdometry()
        self._initialized = self.spec.initialize_from is None
        self.slips_detected = 0
        self.track = OdometryTrack(self.t)

    # ---------------------------------------------------------------- configuration
    def make_core(self, x0, P0):
        raise NotImplementedError

    def _gyro_error_states(self, x0, var0):
        """The pose prior extended by the gyro errors ``prediction.gyro_states`` (their means and
        variances from the gyro spec as ``prediction.gyro_assumed`` leaves it)."""
        p = self.spec.prediction
        where = self.where("prediction.gyro_states")
        if not self.estimates_gyro_errors:
            raise ConfigError(self.file, where, f"the {self.type_name} filter does not estimate gyro errors "
                              "(the ekf and ukf localizers do)")
        gyro = self.sensors[p.gyro]
        if not isinstance(gyro, Gyro):
            raise ConfigError(self.file, where, f"{p.gyro!r} is not a gyro")
        spec = gyro.assuming(p.gyro_assumed, self.file, self.where("prediction.gyro_assumed")).spec
        self.gyro_prior = prior = GyroErrorPrior.of(spec)
        self.gyro_motion = GyroErrorMotion("bias" in p.gyro_states, "scale_factor" in p.gyro_states)
        self.motion = PaddedMotion(OdometryMotion(), self.gyro_motion.n)
        means, variances = [], []
        if self.gyro_motion.bias_index is not None:
            means.append(prior.bias)
            variances.append(prior.bias_var)
        if self.gyro_motion.scale_index is not None:
            means.append(prior.scale)
            variances.append(prior.scale_var)
        return np.concatenate([x0, means]), [*var0, *variances]

    def _check_sensors(self) -> None:
        p = self.spec.prediction
        named = [(self.where("prediction.sensor"), p.sensor), (self.where("prediction.gyro"), p.gyro)]
        named += [(self.where(f"updates[{i}]"), e.sensor) for i, e in enumerate(self.entries.values())]
        named += [(self.where("initialize_from"), self.spec.initialize_from)]
        for where, name in named:
            if name is not None and name not in self.sensors:
                raise ConfigError(self.file, where, f"no mounted sensor named {name!r} "
                                  f"(mounted: {', '.join(sorted(self.sensors)) or 'none'})")
        for where, name in named[2:]:
            if isinstance(self.sensors.get(name), Gyro):
                raise ConfigError(self.file, where, f"{name!r} is a gyro: the pose state has no rate; "
                                  "use it as prediction.gyro")
        for where, name in named[:2]:
            if name is not None and name in self.entries:
                raise ConfigError(self.file, where, f"{name!r} drives the prediction; it cannot also be an update")

    # ---------------------------------------------------------------- prediction
    def predict(self, u, dt, t) -> None:
        if self.spec.prediction.source == "command":
            state = self.template.copy()
            state[:3] = self.core.x[:3]
            twist = np.asarray(self.robot.input_to_twist(np.asarray(u, dtype=float), state), dtype=float)
            self._propagate(twist[:3] * dt, t)
        self.t = float(t)

    def _propagate(self, inc, t: float) -> None:
        """One prediction with the body increment ``inc`` (heading from the gyro if it has spoken)."""
        inc = np.asarray(inc, dtype=float).copy()
        gyro_var = None
        odometry_dphi = inc[2]
        motion, u = self.motion, inc
        if self._gyro_used:
            inc[2], gyro_var = self._gyro_dphi, self._gyro_var
            if self.gyro_motion is not None:      # the measured integral, its errors in the state
                motion, u = self.gyro_motion, np.array([inc[0], inc[1], self._gyro_dphi, self._gyro_T])
                inc[2] = self.gyro_motion.heading_increment(self.core.x, self._gyro_dphi, self._gyro_T)
            self._gyro_dphi, self._gyro_var, self._gyro_T, self._gyro_used = 0.0, 0.0, 0.0, False
        dt = max(float(t) - self._t_last_increment, 0.0)
        noise = self.spec.process_noise
        if gyro_var is not None:
            gyro_var = noise.gyro_increment_var(gyro_var, inc[2], dt)
        Q_u = noise.increment_cov(inc, gyro_var, self._half_track)
        if gyro_var is not None and noise.slip_detection_sigma is not None:
            extra = noise.slip_variance(odometry_dphi, inc, gyro_var, self._slip_lever())
            if extra > 0.0:
                Q_u[0, 0] += extra
                self.slips_detected += 1
        if dt > 0:
            self._twist = inc / dt
        self._t_last_increment = float(t)
        self.track.add(t, inc)
        Q_x = noise.time_cov(dt)
        if self.gyro_motion is not None:
            Q_x = self._with_gyro_error_noise(Q_x, dt)
        self._guarded(t, "prediction", lambda: self.core.predict(motion, u, Q_u, Q_x))

    def _with_gyro_error_noise(self, Q_x: np.ndarray, dt: float) -> np.ndarray:
        """The pose's Q_x over ``dt`` extended by the gyro errors' process noise (the bias's random
        walk; the scale factor is constant)."""
        Q = np.zeros((self.gyro_motion.n, self.gyro_motion.n))
        Q[:3, :3] = Q_x
        if self.gyro_motion.bias_index is not None:
            Q[self.gyro_motion.bias_index, self.gyro_motion.bias_index] = self.gyro_prior.bias_walk_var_per_s * dt
        return Q

    def _slip_lever(self) -> float:
        """The half track a one-wheel slip turns the odometry about (``slip_lever_m`` or the robot's)."""
        lever = self.spec.process_noise.slip_lever_m
        if lever is None:
            lever = None if self.robot is None else self.robot.half_track
            if lever is None:
                raise ConfigError(self.file, self.where("process_noise.slip_lever_m"),
                                  "slip detection needs the half track of a differential drive: give slip_lever_m")
        return float(lever)

    def _encoder_increment(self, m) -> Optional[np.ndarray]:
        """The body increment since the previous encoder reading (None for the first one)."""
        sensor = self.sensors[m.sensor]
        if self._reports_increments is None:        # a runtime Protocol check costs ~10 us: once
            self._reports_increments = isinstance(sensor, IncrementSensor)
        if self._reports_increments:
            return np.asarray(sensor.odometry_increment(m), dtype=float)
        return self._ticks.increment(m, self.robot, self.spec.prediction.assumed)

    def _gyro_reading(self, m) -> None:
        rate = float(np.atleast_1d(np.asarray(m.value, dtype=float))[0])
        t = float(m.time_s)
        if self._gyro_t is not None and np.isfinite(rate):
            dt = max(t - self._gyro_t, 0.0)
            self._gyro_dphi += rate * dt
            self._gyro_T += dt
            self._gyro_var += self._gyro_rate_var(m) * dt * dt
            self._gyro_used = True
        self._gyro_t = t

    def _gyro_rate_var(self, m) -> float:
        """The gyro's rate variance: from the spec, else the R of its reading's model (a gyro's
        model depends on its spec alone, so it is read once per filter)."""
        if self._gyro_rate_var_value is None:
            p = self.spec.prediction
            if p.gyro_sigma_rad_s is not None:
                self._gyro_rate_var_value = p.gyro_sigma_rad_s ** 2
            else:
                obs = self.sensors[p.gyro].observe(m, self.world)
                model = None if obs is None else obs.parts[0][1]
                if model is None:
                    raise ConfigError(self.file, self.where("prediction.gyro_sigma_rad_s"),
                                      f"gyro {p.gyro!r} has no measurement model: give gyro_sigma_rad_s")
                self._gyro_rate_var_value = float(np.atleast_2d(model.R())[0, 0])
        return self._gyro_rate_var_value

    # ---------------------------------------------------------------- updates
    def reads(self, sensor: str) -> bool:
        """The sensors :meth:`update` takes: the prediction's encoders and gyro, the one it
        initializes from, its update entries, and on a steered drive every wheel-encoder sensor
        (their readings carry the steering angle)."""
        p = self.spec.prediction
        if sensor in self.entries or sensor == p.gyro or sensor == self.spec.initialize_from:
            return True
        if p.source == "encoders" and sensor == p.sensor:
            return True
        return bool(self.robot is not None and self.robot.steered and isinstance(self.sensors.get(sensor), WheelEncoders))

    def update(self, m) -> Optional[UpdateReport]:
        p = self.spec.prediction
        if not self._initialized and m.sensor == self.spec.initialize_from and m.valid:
            self._initialize_from_fix(m)
        if m.valid and self.robot is not None and self.robot.steered and isinstance(m.extra, dict) \
                and "steer_angle_rad" in m.extra:
            self.template[3] = m.extra["steer_angle_rad"]   # a steered drive's psi: the encoder's reading
        if m.sensor == p.gyro:
            if m.valid:
                self._gyro_reading(m)
            return None
        if p.source == "encoders" and m.sensor == p.sensor:
            if m.valid:
                inc = self._encoder_increment(m)
                if inc is not None:
                    self._propagate(inc, m.time_s)
                else:
                    self._t_last_increment = float(m.time_s)
            return None
        entry = self.entries.get(m.sensor)
        if entry is None or not m.valid:
            return None
        obs = self.assumed[m.sensor].observe(m, self.world)
        if obs is None:
            return None
        if obs.gate_parts:
            return self.parts_update(m, obs, entry)
        z, model = obs.parts[0]
        if isinstance(model, BeamRangeModel):
            return self.scan_update(m, np.asarray(z, dtype=float), model, entry)
        model, z = self.prepare(model, z)
        if z.size == 0:
            return None
        if entry.gate == "rows":      # (None: a whole-reading gate; range scans went above)
            return self.apply_row_gated(m.sensor, z, scaled(model, entry), m.time_s)
        return self.apply_update(m.sensor, z, scaled(model, entry), m.time_s)

    def scan_update(self, m, z: np.ndarray, model: BeamRangeModel, entry: UpdateEntry) -> Optional[UpdateReport]:
        """A range scan: its usable beams (valid, away from predicted range jumps with
        ``edge_jump_m``, thinned to ``max_beams``), each evaluated at the pose it was taken from
        when the sensor sweeps (``beam_timing: per_beam``), gated beam by beam (``gate: rows``,
        the default for scans) or as a whole (``gate: reading``)."""
        rows = np.flatnonzero(np.asarray(model.valid(z), dtype=bool))
        if entry.edge_jump_m is not None and rows.size:
            rows = edge_free_rows(model.h(self.core.x), rows, entry.edge_jump_m)
        rows = subsample_rows(rows, entry.max_beams)
        if rows.size == 0:
            return None
        sub = model.subset(rows)
        if entry.beam_timing == "per_beam" and sub.sweeps:
            deltas = self.track.deltas(float(m.time_s) + sub.time_offsets, self._twist)
            sub = sub.moved(deltas)
            if self.adds_beam_pose_variance:
                sub = sub.with_pose_variance(self._beam_pose_variance(sub, deltas))
        z = z[rows]
        if entry.gate != "reading":    # a subset keeps the cast made at the estimate: one cast per scan
            return self.apply_row_gated(m.sensor, z, scaled(sub, entry), m.time_s,
                                        restrict=lambda keep: scaled(sub.subset(keep), entry))
        return self.apply_update(m.sensor, z, scaled(sub, entry), m.time_s)

    def _beam_pose_variance(self, model: BeamRangeModel, deltas: np.ndarray) -> np.ndarray:
        """Each beam's range variance from the odometry between its time and the state's: the
        beam pose x (+) delta_k is known only to the odometry noise of delta_k (the process-noise
        model's variances for that motion), mapped by dr_k/d(delta_k) at the estimate."""
        x = self.core.x
        H = model.H(x)[:, :3]
        c, s = math.cos(x[2]), math.sin(x[2])
        gx, gy = H[:, 0] * c + H[:, 1] * s, -H[:, 0] * s + H[:, 1] * c          # dr/d(delta_xy), body frame
        vx, vy = c * deltas[:, 0] - s * deltas[:, 1], s * deltas[:, 0] + c * deltas[:, 1]
        gphi = H[:, 2] - (H[:, 1] * vx - H[:, 0] * vy)                          # turning about the beam's pose
        noise = self.spec.process_noise
        d = np.hypot(deltas[:, 0], deltas[:, 1])
        var_phi = noise.turn_sigma_rad_per_sqrt_rad ** 2 * np.abs(deltas[:, 2]) + noise.drift_sigma_rad_per_sqrt_m ** 2 * d
        var = (gx ** 2 * noise.slip_sigma_m_per_sqrt_m ** 2 * d + gy ** 2 * noise.lateral_sigma_m_per_sqrt_m ** 2 * d
               + gphi ** 2 * var_phi)
        if noise.wheel_slip_sigma_m_per_sqrt_m > 0.0:
            wx, wphi, wc = noise.wheel_slip_cov(deltas, self._half_track)
            var = var + gx ** 2 * wx + gphi ** 2 * wphi + 2.0 * gx * gphi * wc
        return var

    def apply_row_gated(self, sensor: str, z, model, t: float, restrict=None) -> UpdateReport:
        """Row-wise gating (``gate: rows``): every row of the reading (a beam of a scan) is tested on
        its own innovation, nu_i^2 / S_ii against chi-square(1), at the current state; the rows that
        pass are applied in one update.  So a few beams behind an obstacle edge the estimate has
        slightly wrong do not veto the whole scan.  Rows are counted one by one in the gate.
        ``restrict(rows)`` gives the model of some rows (default: a :class:`SubsetModel`)."""
        try:
            inn = self.core.innovation(z, model)
            row_nis = inn.nu ** 2 / inn.row_variances()
        except (np.linalg.LinAlgError, ValueError):
            return self.apply_update(sensor, z, model, t)
        keep = self.gate.check_rows(sensor, row_nis)
        if not keep.any():
            return UpdateReport(sensor, inn.nu.copy(), inn.nis(), False, int(inn.nu.size))
        if keep.all():
            return self.apply_update(sensor, z, model, t, gated=False, pre=(inn, None))
        rows = np.flatnonzero(keep)
        part = SubsetModel(model, rows) if restrict is None else restrict(rows)
        return self.apply_update(sensor, z[rows], part, t, gated=False)

    def _initialize_from_fix(self, m) -> None:
        """Book Sec 12.6.2-12.6.3 as a filter initialiser: trilaterate (ranges) or triangulate
        (bearings) the first reading with at least three beacons; the pose and its covariance
        replace the prior (ranges leave the heading and its variance as they were)."""
        obs = self.assumed.get(m.sensor, self.sensors[m.sensor]).observe(m, self.world)
        if obs is None or not isinstance(obs.parts[0][1], BeaconModel):
            return
        z, model = obs.parts[0]
        ok = np.isfinite(z)
        if ok.sum() < 3:
            return
        b, var = model.beacons[ok], float(model.variance)
        x, P = self.core.x.copy(), self.core.P.copy()
        lever = model.mount.lever(x[2])
        try:
            if model.is_angle:
                guess = np.array([x[0] + lever[0], x[1] + lever[1], x[2]])
                pose, cov = initial_pose_from_bearings(b, z[ok] + model.mount_yaw, np.sqrt(var), guess)
                x[2] = pose[2]
                P[:] = 0.0
                P[2, 2] = cov[2, 2]
            else:
                horiz = np.sqrt(np.maximum(z[ok] ** 2 - (b[:, 2] - model.height) ** 2, 0.0))
                pose, cov = initial_pose_from_ranges(b, horiz, np.sqrt(var))
                P[:2, :] = 0.0
                P[:, :2] = 0.0
            x[:2] = pose[:2] - model.mount.lever(x[2])
            P[:2, :2] = cov[:2, :2]
        except (WmrSenseError, np.linalg.LinAlgError):
            return
        self.core.set(x, symmetrize(P) + 1e-12 * np.eye(len(x)))
        self._initialized = True

    def parts_update(self, m, obs, entry: UpdateEntry) -> Optional[UpdateReport]:
        """A reading in parts (the landmarks of a scan), each with its own model."""
        return self.apply_rows(m.sensor, [(z, scaled(model, entry)) for z, model in obs.parts], m.time_s)

    def apply_rows(self, sensor: str, obs, t: float) -> UpdateReport:
        """Several observations of one reading: each gated on its own, the accepted ones stacked
        into one update (so one landmark that fails the gate does not veto the others)."""
        keep = []
        for z, model in obs:
            try:
                inn = self.core.innovation(z, model)
                value = inn.nis()
            except (np.linalg.LinAlgError, ValueError):
                continue
            if self.gate.check(sensor, value, int(inn.nu.size)):
                keep.append((z, model, (inn, value)))
        if not keep:
            return UpdateReport(sensor, None, None, False, 0)
        if len(keep) == 1:
            return self.apply_update(sensor, keep[0][0], keep[0][1], t, gated=False, pre=keep[0][2])
        return self.apply_update(sensor, np.concatenate([k[0] for k in keep]), StackedModel([k[1] for k in keep]), t,
                                 gated=False)

    def prepare(self, model, z):
        """The model and reading restricted to the rows the model finds usable (``model.valid``:
        finite values, so beacons out of sight and beams flagged invalid drop out)."""
        return usable_rows(model, z)

    def apply_update(self, sensor: str, z, model, t: float, gated: bool = True, pre=None) -> UpdateReport:
        """Gate (unless already ``gated=False``) and apply one reading ``z`` through ``model``;
        ``pre`` = (innovation, NIS) already computed for it at the current state."""
        try:
            inn, value = pre if pre is not None else (self.core.innovation(z, model), None)
            if value is None:
                value = inn.nis()
        except (np.linalg.LinAlgError, ValueError) as exc:
            self._diverge(t, f"{sensor} innovation failed: {exc}")
            return UpdateReport(sensor, None, None, False, int(np.size(z)))
        if not np.isfinite(value):
            self._diverge(t, f"{sensor} gave a non-finite innovation or innovation covariance")
            return UpdateReport(sensor, None, None, False, int(inn.nu.size))
        accepted = self.gate.check(sensor, value, int(inn.nu.size)) if gated else True
        if accepted:
            self._guarded(t, f"{sensor} update", lambda: self.core.correct(z, model, inn))
        return UpdateReport(sensor, inn.nu.copy(), value, accepted, int(inn.nu.size))

    # ---------------------------------------------------------------- guard and output
    def _guarded(self, t: float, what: str, step) -> None:
        """Run ``step``; if it leaves a non-finite state or a covariance that is not SPD, restore the
        previous one and record a divergence event instead of propagating it."""
        x, P = self.core.x.copy(), self.core.P.copy()
        try:
            step()
            ok = bool(np.isfinite(self.core.x).all()) and is_spd(self.core.P)
        except (np.linalg.LinAlgError, ValueError, FloatingPointError):
            ok = False
        if not ok:
            self.core.set(x, P)
            self._diverge(t, f"{what} gave a non-finite or non-positive-definite covariance")

    def _diverge(self, t: float, reason: str) -> None:
        self.diverged = True
        if len(self.events) < 20:
            self.events.append(divergence_event(t, reason, estimator=self.type_name))

    def gyro_errors(self) -> dict:
        """The estimated gyro errors with their standard deviations (``bias_rad_s``,
        ``bias_sigma_rad_s``, ``scale_factor``, ``scale_factor_sigma``, those estimated)."""
        x, P, g = self.core.x, self.core.P, self.gyro_motion
        out = {}
        if g.bias_index is not None:
            out["bias_rad_s"] = float(x[g.bias_index])
            out["bias_sigma_rad_s"] = float(np.sqrt(P[g.bias_index, g.bias_index]))
        if g.scale_index is not None:
            out["scale_factor"] = float(x[g.scale_index])
            out["scale_factor_sigma"] = float(np.sqrt(P[g.scale_index, g.scale_index]))
        return out

    def pose_at(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """The pose mean and covariance at ``t``: the state's (the time of the last odometry
        increment) or, with ``extrapolate_belief``, predicted to ``t`` with the current twist
        (the increment twist x (t - t_last), its process noise and the time floors added: the
        book's prediction step (12.39) on the pose block, the state itself left as it is)."""
        x, P = self.core.x[:3], self.core.P[:3, :3]
        gap = float(t) - self._t_last_increment
        if not self.spec.extrapolate_belief or gap <= 0.0:
            return x.copy(), P.copy()
        inc, pose_motion, noise = self._twist * gap, OdometryMotion(), self.spec.process_noise
        F, G = pose_motion.jacobians(x, inc)
        P = symmetrize(F @ P @ F.T + G @ noise.increment_cov(inc, half_track=self._half_track) @ G.T
                       + noise.time_cov(gap))
        return pose_motion.f(x, inc), P

    def belief(self, t) -> Belief:
        state = self.template.copy()
        pose, cov = self.pose_at(t)
        state[:3] = pose
        fill_velocity_states(state, () if self.robot is None else self.robot.state_names, self._twist)
        extra = {"diverged": self.diverged, "gate": self.gate.counts()}
        if self.spec.process_noise.slip_detection_sigma is not None:
            extra["slips_detected"] = self.slips_detected
        if self.gyro_motion is not None:
            extra["gyro_errors"] = self.gyro_errors()
        return Belief(float(t), state, cov, self._twist.copy(), extra)
