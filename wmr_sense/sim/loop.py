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

from ..errors import NumericalError
from ..rng import RngFactory
from ..sensors.base import RaySensor, Truth
from .belief import Belief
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


def footprint_probes(footprint, spacing_m: float = 0.02) -> tuple[np.ndarray, float]:
    """Body-frame probe points and a radius: the body touches an obstacle when any probe is
    closer than the radius to it.  A circle is its centre with its radius (exact); a box is
    its outline sampled every ``spacing_m`` with half that as radius (at most 1 cm too
    cautious).  Three heights up to the body's top."""
    h = getattr(footprint, "height_m", 0.3) or 0.3
    zs = np.linspace(0.05, h, 3)
    if getattr(footprint, "shape", "circle") == "circle":
        xy, radius = np.array([[getattr(footprint, "offset_x_m", 0.0) or 0.0, 0.0]]), float(footprint.radius_m)
    else:
        L, W = footprint.length_m, footprint.width_m
        x0 = getattr(footprint, "offset_x_m", 0.0) or 0.0
        nx, ny = int(np.ceil(L / spacing_m)), int(np.ceil(W / spacing_m))
        xs = np.linspace(-L / 2, L / 2, nx + 1)
        ys = np.linspace(-W / 2, W / 2, ny + 1)
        xy = np.concatenate([np.stack([xs, np.full_like(xs, -W / 2)], 1), np.stack([xs, np.full_like(xs, W / 2)], 1),
                             np.stack([np.full_like(ys, -L / 2), ys], 1), np.stack([np.full_like(ys, L / 2), ys], 1)])
        xy[:, 0] += x0
        radius = 0.5 * max(L / nx, W / ny)
    pts = np.array([[x, y, z] for (x, y) in xy for z in zs])
    return pts, radius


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
        self._probes, self._probe_radius = footprint_probes(scenario.robot.footprint)
        self.stage_time = {"sensors": 0.0, "estimator": 0.0, "controller": 0.0, "plant": 0.0, "logging": 0.0}
        if getattr(scenario.estimator, "uses_truth", False):
            scenario.estimator.truth_source = lambda: self._truth
        for name, sensor in scenario.sensors.items():
            sensor.reset(self.rngs.get(f"sensor/{name}"))
        scenario.estimator.reset(self.rngs.get("estimator"))
        scenario.controller.reset()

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
                     None, self.history.at)

    def _floor_material(self):
        hits = self.sc.world.cast([self.state[0], self.state[1], 0.5], [[0.0, 0.0, -1.0]], 1.0)
        return int(hits.material_id[0]) if hits.hit[0] else None

    # ------------------------------------------------------------------ stages
    def _sense(self, k: int, t: float) -> None:
        due = [n for n, p in self.sc.sensor_ticks.items() if k % p == 0]
        if not due:
            return
        truth, world = self._truth, self.sc.world
        truth.floor_material = self._floor_material()
        ray_sensors, requests = [], []
        for name in due:
            sensor, rng = self.sc.sensors[name], self.rngs.get(f"sensor/{name}")
            if isinstance(sensor, RaySensor):
                ray_sensors.append(name)
                requests.append(sensor.ray_request(truth, rng))
            else:
                self._enqueue(sensor.measure(truth, world, rng), sensor.latency_s)
        if requests:
            counts = [len(r.directions) for r in requests]
            hits = world.cast(np.concatenate([np.broadcast_to(r.origins, r.directions.shape) for r in requests]),
                              np.concatenate([r.directions for r in requests]), np.inf)
            start = 0
            for name, req, n in zip(ray_sensors, requests, counts):
                part = _slice_hits(hits, start, start + n, req.max_range)
                start += n
                sensor = self.sc.sensors[name]
                self._enqueue(sensor.finish(req, part, truth, world, self.rngs.get(f"sensor/{name}")),
                              sensor.latency_s)

    def _enqueue(self, m, latency_s: float) -> None:
        deliver_ns = int(round((m.time_s + latency_s) * NS_PER_S))
        heapq.heappush(self._queue, (deliver_ns, next(self._seq), m))
        self.log.measurement(m)

    def _deliver(self, t_ns: int) -> None:
        est = self.sc.estimator
        while self._queue and self._queue[0][0] <= t_ns:
            _, _, m = heapq.heappop(self._queue)
            report = est.update(m)
            if report is not None:
                self.log.updates.append((t_ns / NS_PER_S, report))

    def _belief_for_control(self, t: float) -> Belief:
        if self.sc.spec.feedback == "truth":
            tr = self._truth
            return Belief(t, tr.state.copy(), None, tr.twist.copy())
        return self.sc.estimator.belief(t)

    def _collides(self) -> bool:
        x, y, phi = self.state[:3]
        c, s = np.cos(phi), np.sin(phi)
        p = self._probes
        world_pts = np.stack([x + c * p[:, 0] - s * p[:, 1], y + s * p[:, 0] + c * p[:, 1], p[:, 2]], axis=1)
        return bool(np.any(self.sc.world.obstacle_distance(world_pts) < self._probe_radius))

    # ------------------------------------------------------------------ run
    def run(self) -> RunResult:
        sc, robot = self.sc, self.sc.robot
        dt = sc.base_ns / NS_PER_S
        n = sc.n_ticks
        wall0 = time.perf_counter()
        clock = time.perf_counter
        self._truth = self._make_truth(0.0)
        if self._collides():
            self.log.event(0.0, "collision", message="the start pose overlaps an obstacle",
                           pose=[float(v) for v in self.state[:3]])
            return RunResult(self.log, clock() - wall0, 0.0, self.stage_time, False)
        try:
            k, completed = self._loop(n, dt)
        except NumericalError as exc:
            k = int(round(self._truth.t * NS_PER_S / sc.base_ns))
            self.log.event(self._truth.t, "divergence", message=str(exc))
            completed = False
        sim_time = k * sc.base_ns / NS_PER_S
        return RunResult(self.log, clock() - wall0, sim_time, self.stage_time, completed)

    def _loop(self, n: int, dt: float) -> tuple[int, bool]:
        sc, robot, clock = self.sc, self.sc.robot, time.perf_counter
        completed = True
        k, motion = 0, None
        for k in range(n + 1):
            t_ns = k * sc.base_ns
            t = t_ns / NS_PER_S
            c0 = clock()
            self._truth = self._make_truth(t, motion)
            self.history.push(self._truth)
            self._sense(k, t)
            c1 = clock()
            self._deliver(t_ns)
            belief = sc.estimator.belief(t)
            c2 = clock()
            commanded = k % sc.controller_ticks == 0 and k < n
            if commanded:
                cmd = np.asarray(sc.controller.command(self._belief_for_control(t), sc.reference, t), dtype=float)
                if not np.all(np.isfinite(cmd)):
                    self.log.event(t, "numerical", message="the controller returned a non-finite command")
                    completed = False
                    break
                self.u = np.asarray(robot.saturate(cmd, self.u, sc.controller_ticks * dt), dtype=float)
            c3 = clock()
            if k % sc.log_ticks == 0:
                self.log.signal(t, self.state, belief.state, belief.cov, sc.reference.sample(t).pose, self.u)
            c4 = clock()
            if k == n:
                break
            # the wheels turn with the input that moves the robot over this step (trapezoid in
            # the speeds: exact for constant-twist kinematic steps, second order for dynamic plants)
            start_speeds = self._wheel_speeds(self.state, self.u)[1] if commanded else self._truth.wheel_speeds
            if getattr(robot, "step_takes_time", False):     # plants with time-windowed disturbances
                self.state = np.asarray(robot.step(self.state, self.u, dt, t=t), dtype=float)
            else:
                self.state = np.asarray(robot.step(self.state, self.u, dt), dtype=float)
            motion = self._wheel_speeds(self.state, self.u)      # also the next tick's truth
            self.wheel_angles = self.wheel_angles + 0.5 * (start_speeds + motion[1]) * dt
            c5 = clock()
            sc.estimator.predict(self.u, dt, t + dt)
            c6 = clock()
            st = self.stage_time
            st["sensors"] += c1 - c0
            st["estimator"] += (c2 - c1) + (c6 - c5)
            st["controller"] += c3 - c2
            st["logging"] += c4 - c3
            st["plant"] += c5 - c4
            if not np.all(np.isfinite(self.state)):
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
        return k, completed


def _slice_hits(hits, a: int, b: int, max_range: float):
    from ..world.hits import Hits

    d = hits.distance[a:b].copy()
    far = d > max_range
    if np.any(far):
        d[far] = np.inf
        pt = hits.point[a:b].copy()
        pt[far] = np.nan
        nrm = hits.normal[a:b].copy()
        nrm[far] = 0.0
        mat, mesh, prim = (x[a:b].copy() for x in (hits.material_id, hits.mesh_id, hits.primitive_id))
        mat[far] = -1
        mesh[far] = -1
        prim[far] = -1
        return Hits(d, pt, nrm, mat, mesh, prim)
    return Hits(d, hits.point[a:b], hits.normal[a:b], hits.material_id[a:b], hits.mesh_id[a:b],
                hits.primitive_id[a:b])


def run_loop(scenario: Scenario, progress=None) -> RunResult:
    """Run a loaded scenario to its end (or to a collision / numerical event)."""
    return Simulation(scenario, progress).run()
