"""The closed loop on an integer-nanosecond tick (ARCHITECTURE.md, "The loop").

Each tick: due sensors read the truth (all ray sensors in one cast) -> measurements wait out
their latency -> the estimator takes them -> a due controller commands from the belief (or,
with ``feedback: truth``, from the truth) -> the truth plant steps; the estimator predicts.
With several robots whose sonars hear each other, a sonar reading is completed, logged in its
place and queued only once the pings the other robots fire inside its listening window are
known (:mod:`wmr_sense.sim.pings`).
``Simulation`` runs those ticks one by one (``step``) or to an end (``run``): the same ticks
in the same order, so a stepped run equals one ``run()`` bit for bit.
"""
from __future__ import annotations

import heapq
import itertools
import math
import time
from collections import deque
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Callable, Collection, NamedTuple, Optional

import numpy as np

from ..belief import Belief
from ..control.vision_base import MeasurementObserver
from ..errors import NumericalError
from ..rng import RngFactory
from ..sensors.base import Measurement, RayRequest, RaySensor, Truth
from ..sensors.laser import LaserScanner
from ..sensors.sonar import FirstEchoes, SonarDevice
from ..world.moving import WorldView
from .collision import CollisionCheck, MovingCollision
from .history import TruthHistory
from .log import RunLog
from .pings import PingBoard
from .tracks import BodyTrack
from .scenario import NS_PER_S, Scenario

if TYPE_CHECKING:
    import pandas as pd


@dataclass
class RunResult:
    """What a run produced: its log, the wall and simulated time, the wall time by stage, and
    whether it ran to its end (False after a collision that stops it or a numerical event)."""

    log: RunLog
    wall_time_s: float
    sim_time_s: float
    stage_time_s: dict[str, float] = field(default_factory=dict)
    completed: bool = True
    others: dict[str, "RunResult"] = field(default_factory=dict)   # the other robots' results, by name
    unsimulated: tuple[str, ...] = ()      # mounted sensors the run did not read (see ``simulated``)


def body_twist(state: np.ndarray, state_dot: np.ndarray) -> np.ndarray:
    """World-frame pose rate -> body twist (vx, vy, omega)."""
    c, s = np.cos(state[2]), np.sin(state[2])
    return np.array([c * state_dot[0] + s * state_dot[1], -s * state_dot[0] + c * state_dot[1], state_dot[2]])


Motion = tuple[np.ndarray, np.ndarray]      # a state's body twist and wheel speeds


class Pending(NamedTuple):
    """A sonar reading fired at tick ``k`` that waits for the other robots' later pings
    (:mod:`wmr_sense.sim.pings`): what completing it needs, and ``slot``, its place in the log."""

    k: int
    slot: int
    sensor: SonarDevice
    rng: np.random.Generator
    request: RayRequest
    first: FirstEchoes
    truth: Truth
    world: Any


STAGES = ("truth", "sensors", "estimator", "controller", "logging", "plant", "checks")


class Simulation:
    """One run of a scenario, stepped tick by tick (``step``) or run (``run``).

    ``progress`` is a callable(fraction) or None.  Building a Simulation resets the scenario's
    sensors, estimator and controller and seeds them from the scenario's seed, so two
    Simulations of one scenario built one after the other give the same run bit for bit.
    ``simulated``: the names of the sensors to read (None: all); the others are never read, which
    leaves every other reading, the estimate and the commands bit for bit as in a run that reads
    them, when no consumer reads them (:func:`wmr_sense.sim.readers.sensors_read`)."""

    def __init__(self, scenario: Scenario, progress: Optional[Callable[[float], None]] = None,
                 stream_prefix: str = "", simulated: Optional[Collection[str]] = None):
        self.sc = scenario
        self.progress = progress
        self.rngs = RngFactory(scenario.spec.seed)
        rng_key = stream_prefix.__add__          # a robot of a multi-robot run: its streams are its own
        self.log = RunLog(tuple(scenario.robot.state_names), tuple(scenario.robot.input_names))
        self.history = TruthHistory()
        self.state = scenario.start_state.copy()
        self.wheel_angles: Any = None        # an array once the first truth gives the wheel count
        self.u = np.zeros(len(scenario.robot.input_names))
        self._queue: list[tuple[int, int, Measurement]] = []
        self._seq = itertools.count()
        self._pending: deque[Pending] = deque()     # sonar readings waiting for later pings, oldest first
        self.collision = CollisionCheck(scenario.world, scenario.robot.footprint)
        self._view: Any = scenario.world      # the world the sensors see this tick (with its moving bodies)
        self._own_body: Optional[int] = scenario.own_body   # this robot's index among the moving bodies
        self.moving_collision = (MovingCollision(self.collision, scenario.bodies, self._own_body)
                                 if scenario.bodies else None)
        # the other robots of a multi-robot run, stepped in the same ticks (sensing first, all at t)
        self.others = {name: Simulation(o, None, f"robots/{name}/") for name, o in scenario.others.items()}
        self._in_group = bool(self.others)         # the group checks its robots against the moving bodies
        # one robot: its own tick, with no group step in between
        self._tick_fn: Callable[[int], None] = self._group_tick if self.others else self._tick_one
        for other in self.others.values():
            other._in_group = True
        self._group = [self, *self.others.values()]
        self._poses: Optional[np.ndarray] = None    # every body's pose at the tick (several robots)
        self._sensed_k = -1                         # the last tick this robot sensed at
        # (period in ticks, sensor, its noise stream) in the scenario's sensor order
        self._schedule = [(p, scenario.sensors[n], self.rngs.get(rng_key(f"sensor/{n}")))
                          for n, p in scenario.sensor_ticks.items() if simulated is None or n in simulated]
        self.unsimulated = tuple(n for n in scenario.sensors if simulated is not None and n not in simulated)
        # wall time by stage; "checks": collision, finiteness, progress, and the start's checks
        self.stage_time = dict.fromkeys(STAGES, 0.0)
        if scenario.others:
            self.stage_time["robots"] = 0.0     # the other robots' ticks and the group's checks
        self._step_takes_time = scenario.robot.step_takes_time
        if scenario.estimator.uses_truth:
            scenario.estimator.truth_source = lambda: self._truth
        # where the moving bodies were over the last ticks (laser sweeps, sonar pings), shared by the
        # group; the robots' sonar pings when two or more carry sonar arrays (crosstalk between robots)
        dt = scenario.base_ns / NS_PER_S
        self._track: Optional[BodyTrack] = None
        self._board: Optional[PingBoard] = None
        if scenario.bodies:
            sweep = max((s.sweep_s for m in self._group for _, s, _ in m._schedule if isinstance(s, LaserScanner)),
                        default=0.0)
            self._track = BodyTrack(scenario.body_refs, int(math.ceil(sweep / dt)) + 1)
            board = PingBoard(self._group, self._track, dt, scenario.base_ns, NS_PER_S) if self.others else None
            if board is not None and board.active:
                self._board = board
                self._track.keep = max(self._track.keep, board.keep)
            for other in self.others.values():
                other._track, other._board = self._track, self._board
        for name, sensor in scenario.sensors.items():
            sensor.reset(self.rngs.get(rng_key(f"sensor/{name}")))
        scenario.estimator.reset(self.rngs.get(rng_key("estimator")))
        scenario.controller.reset()
        # a controller fed from images gets every delivered measurement (control/vision_base.py)
        self._observer = scenario.controller if isinstance(scenario.controller, MeasurementObserver) else None
        self._latest: dict[str, Measurement] = {}
        self._k = 0                 # the next tick
        self._motion: Optional[Motion] = None   # (twist, wheel speeds) of the current state, once a step computed them
        self._started = self._done = False
        self._end_k, self._completed = 0, True
        self._wall = 0.0            # wall time spent stepping, s
        self._last = 0.0

    # ------------------------------------------------------------------ truth
    def _wheel_speeds(self, state: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The body twist and wheel speeds of ``state`` moving under input ``u``."""
        robot = self.sc.robot
        twist = body_twist(state, robot.state_derivative(state, u))
        return twist, np.asarray(robot.wheel_speeds(twist), dtype=float)

    def _make_truth(self, t: float, motion: Optional[Motion] = None) -> Truth:
        """The truth at ``t``; ``motion``: the (twist, wheel speeds) of the current state and
        input when the last step already computed them."""
        twist, wheel_speeds = motion if motion is not None else self._wheel_speeds(self.state, self.u)
        if self.wheel_angles is None:
            self.wheel_angles = np.zeros_like(wheel_speeds)
        return Truth(t, self.state.copy(), twist, self.wheel_angles.copy(), wheel_speeds, self.sc.robot,
                     None, self.history)

    # ------------------------------------------------------------------ stages
    def _sense(self, k: int) -> None:
        """Due sensors read the truth.  Every due ray sensor's rays, and the floor ray when a due
        sensor reads the floor, go into one cast; the readings are queued in the sensors' order
        (non-ray sensors first, then ray sensors, as their hits arrive)."""
        due = [entry for entry in self._schedule if k % entry[0] == 0]
        if not due:
            return
        truth, world = self._truth, self._view
        rays = [(sensor, rng, sensor.ray_request(truth, rng)) for _, sensor, rng in due
                if isinstance(sensor, RaySensor)]
        floor = any(sensor.reads_floor for _, sensor, _ in due)
        hits: Any = None
        if rays or floor:
            reqs = [r for _, _, r in rays]
            origins = [np.broadcast_to(r.origins, r.directions.shape) for r in reqs]
            directions = [r.directions for r in reqs]
            if floor:       # straight down from 0.5 m: the material under the robot
                origins.append(np.array([[self.state[0], self.state[1], 0.5]]))
                directions.append(_DOWN)
            if self._track is not None and any(r.times is not None for r in reqs):   # a sweep among moving bodies
                times = [r.times if r.times is not None else np.full(len(r.directions), truth.t) for r in reqs]
                if floor:
                    times.append(np.array([truth.t]))
                hits = world.cast(np.concatenate(origins), np.concatenate(directions), np.inf, np.concatenate(times))
            else:
                hits = world.cast(np.concatenate(origins), np.concatenate(directions), np.inf)
            if floor:
                truth.floor_material = int(hits.material_id[-1]) if hits.distance[-1] <= 1.0 else None
        for _, sensor, rng in due:
            if not isinstance(sensor, RaySensor):
                self._enqueue(sensor.measure(truth, world, rng), sensor.latency_s)
        start = 0
        board = self._board
        for sensor, rng, req in rays:
            n = len(req.directions)
            part = hits.rows(start, start + n, req.max_range)
            start += n
            if board is not None and isinstance(sensor, SonarDevice) and board.defers(self, sensor):
                # completed once the other robots' later pings are known
                slot = len(self.log.measurements) + len(self._pending)
                self._pending.append(Pending(k, slot, sensor, rng, req, sensor.echoes(req, part, world), truth, world))
            else:
                self._enqueue(sensor.finish(req, part, truth, world, rng), sensor.latency_s)

    def _complete_pending(self, c: int, final: bool = False) -> None:
        """At the start of tick ``c``, complete the waiting sonar readings whose later pings are
        all known (``final``: every one, with the pings fired by now: the run has ended); each
        goes to its place in the log and is delivered no earlier than tick ``c``."""
        board, dt = self._board, self.sc.base_ns / NS_PER_S
        if board is None:
            return
        while self._pending and (final or board.due(self, self._pending[0].k, c)):
            p = self._pending.popleft()
            p.sensor.hear(p.request, p.first, p.world, board.later(self, p.k, None if final else c))
            m = p.sensor.complete(p.request, p.first, p.truth, p.world, p.rng)
            self._enqueue(m, max(p.sensor.latency_s, (c - p.k) * dt), p.slot)

    def _enqueue(self, m: Measurement, latency_s: float, slot: Optional[int] = None) -> None:
        """Queue ``m`` for delivery ``latency_s`` after its time and log it (at ``slot``, its
        place among the readings, or last)."""
        deliver_ns = int(round((m.time_s + latency_s) * NS_PER_S))
        heapq.heappush(self._queue, (deliver_ns, next(self._seq), m))
        if slot is None:
            self.log.measurement(m)
        else:
            self.log.measurements.insert(slot, m)
        self._latest[m.sensor] = m

    def _deliver(self, t_ns: int) -> None:
        est = self.sc.estimator
        while self._queue and self._queue[0][0] <= t_ns:
            _, _, m = heapq.heappop(self._queue)
            if self._observer is not None:
                self._observer.observe(m)
            report = est.update(m)
            if report is not None:
                self.log.updates.append((t_ns / NS_PER_S, report))

    def _belief_for_control(self, t: float) -> Belief:
        if self.sc.spec.feedback == "truth":
            tr = self._truth
            return Belief(t, tr.state.copy(), None, tr.twist.copy())
        belief: Belief = self.sc.estimator.belief(t)
        return belief

    def _collides(self, t: float) -> Optional[str]:
        """What the body at the current state touches at time ``t``: None, "" (a static
        obstacle) or the name of a moving body."""
        if self.collision.collides(self.state):
            return ""
        if self.moving_collision is not None and not self._in_group:
            j = self.moving_collision.touched(self.state, self.body_poses(t))
            if j is not None:
                return str(self.sc.bodies[j].name)
        return None

    def body_poses(self, t: float) -> np.ndarray:
        """(B, 3) planar poses of the scenario's moving bodies at time ``t``: scripted objects on
        their references; robots where they are now."""
        robots = {m._own_body: m.state for m in self._group if m._own_body is not None}
        return np.array([ref.sample(t).pose if ref is not None else robots[j][:3]
                         for j, ref in enumerate(self.sc.body_refs)])

    def _collision_event(self, t: float, what: str, message: str) -> None:
        info = {"body": what} if what else {}
        if what:
            message = message.replace("an obstacle", f"the moving body '{what}'")
        self.log.event(t, "collision", message=message, pose=[float(v) for v in self.state[:3]], **info)

    # ------------------------------------------------------------------ stepping
    def _start(self) -> bool:
        """The checks before tick 0; False when the start pose already overlaps an obstacle."""
        wall0 = time.perf_counter()
        self._truth = self._make_truth(0.0)
        for other in self.others.values():
            other._start()
        overlaps = self._collides(0.0)
        if overlaps is None and self.others:
            overlaps = self._group_contacts(0.0, 0)
        self._last = time.perf_counter()
        self.stage_time["checks"] += self._last - wall0
        self._wall += self._last - wall0
        self._started = True
        if overlaps is not None:
            self._collision_event(0.0, overlaps, "the start pose overlaps an obstacle")
            self._finish(0, False)
            return False
        return True

    def _finish(self, k: int, completed: bool) -> None:
        self._done, self._end_k, self._completed = True, k, completed

    def _lap(self, stage: str) -> None:
        """Charge the time since the last lap to ``stage`` of ``stage_time``."""
        now = time.perf_counter()
        self.stage_time[stage] += now - self._last
        self._last = now

    def _advance(self, until_k: int) -> None:
        """Run ticks up to (not including) ``until_k``, or to the run's end."""
        if self._done or (not self._started and not self._start()):
            return
        wall0 = time.perf_counter()
        self._last = wall0
        k = self._k
        try:
            while k < until_k and not self._done:
                self._tick_fn(k)
                k += 1
                self._k = k
        except NumericalError as exc:
            self.log.event(self._truth.t, "divergence", message=str(exc))
            self._finish(int(round(self._truth.t * NS_PER_S / self.sc.base_ns)), False)
            self._settle_pings(k)
        finally:
            self._lap("checks")     # the part of the tick that ended the run (or raised)
            self._wall += time.perf_counter() - wall0

    def _group_tick(self, k: int) -> None:
        """Tick ``k`` of a multi-robot run, this robot's and the others': every body's pose at
        ``k * dt`` is taken before any robot senses or moves; the robots step in their order;
        then each is checked against the moving bodies at ``(k + 1) * dt``."""
        sc = self.sc
        t, dt = k * sc.base_ns / NS_PER_S, sc.base_ns / NS_PER_S
        poses = self.body_poses(t)
        for member in self._group:
            member._poses = poses
        if self._track is not None:
            self._track.tick(k, t, poses)
        if self._board is not None:
            self._board.tick(k)
            self._lap("truth")
            for member in self._group:
                member._complete_pending(k)
            self._lap("sensors")
        self._tick_one(k)
        for other in self.others.values():
            if not other._done:
                other._last = time.perf_counter()
                other._tick_one(k)
                other._k = k + 1
        if k < sc.n_ticks:
            self._group_contacts(t + dt, k)
        if self._done:
            self._settle_pings(k)
        self._lap("robots")

    def _settle_pings(self, k: int) -> None:
        """The run has ended at tick ``k``: every robot's waiting sonar readings are completed
        with the pings fired by then."""
        if self._board is not None:
            for member in self._group:
                member._complete_pending(k, final=True)

    def _group_contacts(self, t: float, k: int) -> Optional[str]:
        """Every robot of the group still running against the moving bodies at ``t`` (an event
        for each contact; those that stop on a collision finish at tick ``k``); what this robot
        touched, or None."""
        poses = self.body_poses(t)
        mine = None
        for member in self._group:
            if member._done and member is not self:
                continue
            check = member.moving_collision
            j = None if check is None else check.touched(member.state, poses)
            if j is None:
                continue
            name = str(self.sc.bodies[j].name)
            if member is self:
                mine = name
                if t == 0.0:
                    continue            # the start's own event is logged by _start
            member._collision_event(t, name, "the start pose overlaps an obstacle" if t == 0.0
                                    else "the robot body touched an obstacle")
            if member.sc.spec.stop_on_collision or t == 0.0:
                member._finish(k, False)
        return mine

    def _tick_one(self, k: int) -> None:
        """Tick ``k``: truth, sensors, deliveries, control and logging at ``k * dt``; then (before
        the last tick) the plant and the estimator's prediction move to ``(k + 1) * dt``."""
        sc, robot, lap = self.sc, self.sc.robot, self._lap
        n, dt = sc.n_ticks, sc.base_ns / NS_PER_S
        t_ns = k * sc.base_ns
        t = t_ns / NS_PER_S
        self._truth = self._make_truth(t, self._motion)
        self.history.push(self._truth)
        if self.moving_collision is not None:
            poses = self.body_poses(t) if self._poses is None else self._poses
            pings = self._board.heard_by(self, k) if self._board is not None else ()
            self._view = WorldView(sc.world, sc.bodies, poses, self._own_body, t, pings, motion=self._track)
        lap("truth")
        self._sensed_k = k
        self._sense(k)
        lap("sensors")
        self._deliver(t_ns)
        logged = k % sc.log_ticks == 0
        belief: Any = sc.estimator.belief(t) if logged else None     # a query: only when logged
        lap("estimator")
        commanded = k % sc.controller_ticks == 0 and k < n
        if commanded:
            cmd = np.asarray(sc.controller.command(self._belief_for_control(t), sc.reference, t), dtype=float)
            if not np.isfinite(cmd).all():
                self.log.event(t, "numerical", message="the controller returned a non-finite command")
                return self._finish(k, False)
            self.u = np.asarray(robot.saturate(cmd, self.u, sc.controller_ticks * dt), dtype=float)
        lap("controller")
        if logged:
            self.log.signal(t, self.state, belief.state, belief.cov, sc.reference.sample(t).pose, self.u)
        lap("logging")
        if k == n:
            return self._finish(k, True)
        # the wheels turn with the input that moves the robot over this step (trapezoid in the
        # speeds: exact for constant-twist kinematic steps, second order for dynamic plants)
        start_speeds = self._wheel_speeds(self.state, self.u)[1] if commanded else self._truth.wheel_speeds
        if self._step_takes_time:       # plants with time-windowed disturbances
            self.state = np.asarray(robot.step(self.state, self.u, dt, t=t), dtype=float)
        else:
            self.state = np.asarray(robot.step(self.state, self.u, dt), dtype=float)
        self._motion = self._wheel_speeds(self.state, self.u)      # also the next tick's truth
        self.wheel_angles = self.wheel_angles + 0.5 * (start_speeds + self._motion[1]) * dt
        lap("plant")
        sc.estimator.predict(self.u, dt, t + dt)
        lap("estimator")
        if not np.isfinite(self.state).all():
            self.log.event(t + dt, "numerical", message="the true state became non-finite")
            return self._finish(k, False)
        touched = self._collides(t + dt)
        if touched is not None:
            self._collision_event(t + dt, touched, "the robot body touched an obstacle")
            if sc.spec.stop_on_collision:
                return self._finish(k, False)
        if self.progress is not None and k % 200 == 0:
            self.progress(k / n)
        lap("checks")

    # ------------------------------------------------------------------ public
    def step(self, n: int = 1) -> Simulation:
        """Advance ``n`` physics ticks (each: sense, estimate, control at ``t``, then move the
        plant by one tick).  Stepping in any pieces gives the same run as one ``run``."""
        if n < 0:
            raise ValueError("step(n) needs n >= 0")
        self._advance(self._k + n)
        return self

    def run(self, until_s: float | None = None) -> RunResult:
        """Run to the scenario's end (or a collision or numerical event), or until the plant has
        reached ``until_s`` simulated seconds; returns the result so far."""
        if until_s is None:
            self._advance(self.sc.n_ticks + 1)
        else:
            self._advance(min(int(round(until_s * NS_PER_S / self.sc.base_ns)), self.sc.n_ticks + 1))
        return self.result()

    def result(self) -> RunResult:
        """The log, the wall and simulated time so far, and whether the run ended normally."""
        k = self._end_k if self._done else self._k
        return RunResult(self.log, self._wall, k * self.sc.base_ns / NS_PER_S, self.stage_time,
                         self._completed if self._done else True,
                         {name: other.result() for name, other in self.others.items()}, self.unsimulated)

    @property
    def done(self) -> bool:
        """True once the run has ended (its last tick, a collision or a numerical event)."""
        return self._done

    @property
    def t(self) -> float:
        """The simulated time of the current state, s (the next tick's time)."""
        return min(self._k, self.sc.n_ticks) * self.sc.base_ns / NS_PER_S

    @property
    def truth(self) -> Truth:
        """The true state now (a copy: changing it changes nothing)."""
        return self._make_truth(self.t, self._motion)

    @property
    def belief(self) -> Belief:
        """The estimator's belief now (what a controller fed by the estimate would use)."""
        belief: Belief = self.sc.estimator.belief(self.t)
        return belief

    @property
    def readings(self) -> dict[str, Measurement]:
        """The latest measurement of each sensor (drawn, not necessarily delivered yet)."""
        return dict(self._latest)

    @property
    def events(self) -> list[dict[str, Any]]:
        """Collisions, numerical events and divergences so far: ``{"time_s", "kind", ...}``."""
        return list(self.log.events)

    def signals(self) -> pd.DataFrame:
        """The signals so far as a DataFrame (the columns of ``signals.parquet``; units in
        ``attrs["units"]``)."""
        from .frames import signals_frame

        return signals_frame(self.log)

    def measurements(self) -> pd.DataFrame:
        """Every reading so far as a DataFrame (the table of ``measurements.parquet``)."""
        from .frames import measurements_frame

        return measurements_frame(self.log, self.sc.sensors)


_DOWN = np.array([[0.0, 0.0, -1.0]])


def run_loop(scenario: Scenario, progress: Optional[Callable[[float], None]] = None,
             simulated: Optional[Collection[str]] = None) -> RunResult:
    """Run a loaded scenario to its end (or to a collision / numerical event); ``simulated``:
    the sensors to read (None: all; see :class:`Simulation`)."""
    return Simulation(scenario, progress, simulated=simulated).run()
