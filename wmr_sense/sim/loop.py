"""The closed loop on an integer-nanosecond tick (ARCHITECTURE.md, "The loop").

Each tick: due sensors read the truth (all ray sensors in one cast) -> measurements wait out
their latency -> the estimator takes them -> a due controller commands from the belief (or,
with ``feedback: truth``, from the truth) -> the truth plant steps; the estimator predicts.
"""
from __future__ import annotations

import heapq
import itertools
import time
from dataclasses import dataclass, field

import numpy as np

from ..control.vision_base import MeasurementObserver
from ..errors import NumericalError
from ..rng import RngFactory
from ..sensors.base import RaySensor, Truth
from .belief import Belief
from .collision import CollisionCheck
from .history import TruthHistory
from .log import RunLog
from .scenario import NS_PER_S, Scenario


@dataclass
class RunResult:
    log: RunLog
    wall_time_s: float
    sim_time_s: float
    stage_time_s: dict = field(default_factory=dict)
    completed: bool = True


def body_twist(state, state_dot) -> np.ndarray:
    """World-frame pose rate -> body twist (vx, vy, omega)."""
    c, s = np.cos(state[2]), np.sin(state[2])
    return np.array([c * state_dot[0] + s * state_dot[1], -s * state_dot[0] + c * state_dot[1], state_dot[2]])


STAGES = ("truth", "sensors", "estimator", "controller", "logging", "plant", "checks")


class Simulation:
    """One run of a scenario.  ``progress`` is a callable(fraction) or None."""

    def __init__(self, scenario: Scenario, progress=None):
        self.sc = scenario
        self.progress = progress
        self.rngs = RngFactory(scenario.spec.seed)
        self.log = RunLog(tuple(scenario.robot.state_names), tuple(scenario.robot.input_names))
        self.history = TruthHistory()
        self.state = scenario.start_state.copy()
        self.wheel_angles = None
        self.u = np.zeros(len(scenario.robot.input_names))
        self._queue: list = []
        self._seq = itertools.count()
        self.collision = CollisionCheck(scenario.world, scenario.robot.footprint)
        # (period in ticks, sensor, its noise stream) in the scenario's sensor order
        self._schedule = [(p, scenario.sensors[n], self.rngs.get(f"sensor/{n}"))
                          for n, p in scenario.sensor_ticks.items()]
        # wall time by stage; "checks": collision, finiteness, progress, and the start's checks
        self.stage_time = dict.fromkeys(STAGES, 0.0)
        self._step_takes_time = getattr(scenario.robot, "step_takes_time", False)
        if getattr(scenario.estimator, "uses_truth", False):
            scenario.estimator.truth_source = lambda: self._truth
        for name, sensor in scenario.sensors.items():
            sensor.reset(self.rngs.get(f"sensor/{name}"))
        scenario.estimator.reset(self.rngs.get("estimator"))
        scenario.controller.reset()
        # a controller fed from images gets every delivered measurement (control/vision_base.py)
        self._observer = scenario.controller if isinstance(scenario.controller, MeasurementObserver) else None

    # ------------------------------------------------------------------ truth
    def _wheel_speeds(self, state: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The body twist and wheel speeds of ``state`` moving under input ``u``."""
        robot = self.sc.robot
        twist = body_twist(state, robot.state_derivative(state, u))
        return twist, np.asarray(robot.wheel_speeds(twist), dtype=float)

    def _make_truth(self, t: float, motion=None) -> Truth:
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
        truth, world = self._truth, self.sc.world
        rays = [(sensor, rng, sensor.ray_request(truth, rng)) for _, sensor, rng in due
                if isinstance(sensor, RaySensor)]
        floor = any(sensor.reads_floor for _, sensor, _ in due)
        hits = None
        if rays or floor:
            reqs = [r for _, _, r in rays]
            origins = [np.broadcast_to(r.origins, r.directions.shape) for r in reqs]
            directions = [r.directions for r in reqs]
            if floor:       # straight down from 0.5 m: the material under the robot
                origins.append(np.array([[self.state[0], self.state[1], 0.5]]))
                directions.append(_DOWN)
            hits = world.cast(np.concatenate(origins), np.concatenate(directions), np.inf)
            if floor:
                truth.floor_material = int(hits.material_id[-1]) if hits.distance[-1] <= 1.0 else None
        for _, sensor, rng in due:
            if not isinstance(sensor, RaySensor):
                self._enqueue(sensor.measure(truth, world, rng), sensor.latency_s)
        start = 0
        for sensor, rng, req in rays:
            n = len(req.directions)
            part = hits.rows(start, start + n, req.max_range)
            start += n
            self._enqueue(sensor.finish(req, part, truth, world, rng), sensor.latency_s)

    def _enqueue(self, m, latency_s: float) -> None:
        deliver_ns = int(round((m.time_s + latency_s) * NS_PER_S))
        heapq.heappush(self._queue, (deliver_ns, next(self._seq), m))
        self.log.measurement(m)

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
        return self.sc.estimator.belief(t)

    def _collides(self) -> bool:
        return self.collision.collides(self.state)

    # ------------------------------------------------------------------ run
    def run(self) -> RunResult:
        sc, clock = self.sc, time.perf_counter
        dt = sc.base_ns / NS_PER_S
        wall0 = clock()
        self._truth = self._make_truth(0.0)
        overlaps = self._collides()
        since = clock()
        self.stage_time["checks"] += since - wall0
        if overlaps:
            self.log.event(0.0, "collision", message="the start pose overlaps an obstacle",
                           pose=[float(v) for v in self.state[:3]])
            return RunResult(self.log, since - wall0, 0.0, self.stage_time, False)
        try:
            k, completed = self._loop(sc.n_ticks, dt, since)
        except NumericalError as exc:
            k = int(round(self._truth.t * NS_PER_S / sc.base_ns))
            self.log.event(self._truth.t, "divergence", message=str(exc))
            completed = False
        sim_time = k * sc.base_ns / NS_PER_S
        return RunResult(self.log, clock() - wall0, sim_time, self.stage_time, completed)

    def _loop(self, n: int, dt: float, since: float) -> tuple[int, bool]:
        """Ticks 0..n; every moment from ``since`` on is charged to one stage of ``stage_time``."""
        sc, robot, clock, st = self.sc, self.sc.robot, time.perf_counter, self.stage_time
        last = since

        def lap(stage: str) -> None:
            nonlocal last
            now = clock()
            st[stage] += now - last
            last = now

        completed = True
        k, motion = 0, None
        try:
            for k in range(n + 1):
                t_ns = k * sc.base_ns
                t = t_ns / NS_PER_S
                self._truth = self._make_truth(t, motion)
                self.history.push(self._truth)
                lap("truth")
                self._sense(k)
                lap("sensors")
                self._deliver(t_ns)
                logged = k % sc.log_ticks == 0
                belief = sc.estimator.belief(t) if logged else None     # a query: only when logged
                lap("estimator")
                commanded = k % sc.controller_ticks == 0 and k < n
                if commanded:
                    cmd = np.asarray(sc.controller.command(self._belief_for_control(t), sc.reference, t),
                                     dtype=float)
                    if not np.isfinite(cmd).all():
                        self.log.event(t, "numerical", message="the controller returned a non-finite command")
                        completed = False
                        break
                    self.u = np.asarray(robot.saturate(cmd, self.u, sc.controller_ticks * dt), dtype=float)
                lap("controller")
                if logged:
                    self.log.signal(t, self.state, belief.state, belief.cov, sc.reference.sample(t).pose, self.u)
                lap("logging")
                if k == n:
                    break
                # the wheels turn with the input that moves the robot over this step (trapezoid in
                # the speeds: exact for constant-twist kinematic steps, second order for dynamic plants)
                start_speeds = self._wheel_speeds(self.state, self.u)[1] if commanded else self._truth.wheel_speeds
                if self._step_takes_time:       # plants with time-windowed disturbances
                    self.state = np.asarray(robot.step(self.state, self.u, dt, t=t), dtype=float)
                else:
                    self.state = np.asarray(robot.step(self.state, self.u, dt), dtype=float)
                motion = self._wheel_speeds(self.state, self.u)      # also the next tick's truth
                self.wheel_angles = self.wheel_angles + 0.5 * (start_speeds + motion[1]) * dt
                lap("plant")
                sc.estimator.predict(self.u, dt, t + dt)
                lap("estimator")
                if not np.isfinite(self.state).all():
                    self.log.event(t + dt, "numerical", message="the true state became non-finite")
                    completed = False
                    break
                if self._collides():
                    self.log.event(t + dt, "collision", message="the robot body touched an obstacle",
                                   pose=[float(v) for v in self.state[:3]])
                    if sc.spec.stop_on_collision:
                        completed = False
                        break
                if self.progress is not None and k % 200 == 0:
                    self.progress(k / n)
                lap("checks")
        finally:
            lap("checks")     # the part of the tick that ended the run (or raised)
        return k, completed


_DOWN = np.array([[0.0, 0.0, -1.0]])


def run_loop(scenario: Scenario, progress=None) -> RunResult:
    """Run a loaded scenario to its end (or to a collision / numerical event)."""
    return Simulation(scenario, progress).run()
