"""The closed loop's schedule and bookkeeping against arithmetic done by hand (docs/ARCHITECTURE.md,
"The loop"): which tick every sensor, controller, log row, delivery and prediction happens at on
the integer-nanosecond clock, the stage timers adding up to the wall time, a run stopped at a time
or stepped in pieces, and the events that end a run (a non-finite command or state, an estimator's
numerical error, collisions with and without stopping)."""
from __future__ import annotations

import math
from typing import Literal

import numpy as np
import pytest

from wmr_sense.belief import Belief
from wmr_sense.control.base import Controller, ControllerSpec, register_controller
from wmr_sense.errors import NumericalError
from wmr_sense.estimators.base import Estimator, EstimatorSpec, register_estimator
from wmr_sense.sensors.base import Sensor, SensorSpec, register_sensor
from wmr_sense.sim.loop import STAGES, Simulation, body_twist, run_loop
from wmr_sense.sim.scenario import load_scenario


class ClockTapSpec(SensorSpec):
    type: Literal["test_clock_tap"]


@register_sensor
class ClockTap(Sensor):
    """Reads the truth's time (and keeps every truth it was handed)."""

    type_name = "test_clock_tap"
    spec_model = ClockTapSpec
    unit = "s"

    def reset(self, rng):
        super().reset(rng)
        self.truths = []

    def _measure(self, truth, world, rng):
        self.truths.append((truth.t, truth.state.copy(), truth.twist.copy(), truth.wheel_speeds.copy()))
        return float(truth.t), True, {}


class LedgerSpec(EstimatorSpec):
    type: Literal["test_ledger"]
    raise_at_s: float = -1.0          # predict raises a NumericalError at this time (< 0: never)


@register_estimator
class Ledger(Estimator):
    """Keeps the order of every call the loop makes on it; its belief is the start pose."""

    type_name = "test_ledger"
    spec_model = LedgerSpec

    def __init__(self, spec, robot, sensors, world, initial, *args):
        super().__init__(spec, robot, sensors, world, initial, *args)
        self.start = initial.state.copy()
        self.calls = []

    def predict(self, u, dt, t):
        if self.spec.raise_at_s >= 0 and abs(t - self.spec.raise_at_s) < 1e-9:
            raise NumericalError("the ledger was told to fail")
        self.calls.append(("predict", np.array(u, dtype=float), dt, t))

    def update(self, m):
        self.calls.append(("update", m.sensor, m.time_s))
        return None

    def belief(self, t):
        self.calls.append(("belief", t))
        return Belief(t, self.start.copy(), np.eye(3) * 1e-4)


class ScriptSpec(ControllerSpec):
    type: Literal["test_script"]
    nan_at_s: float = -1.0


@register_controller
class Script(Controller):
    """Commands (v, omega) = (0.1 + 0.01 t, 0.05) (gentle: no limit is reached), NaN at ``nan_at_s``."""

    type_name = "test_script"
    spec_model = ScriptSpec

    def reset(self):
        self.asked = []

    def command(self, belief, reference, t):
        self.asked.append((t, belief.cov is None))
        if self.spec.nan_at_s >= 0 and abs(t - self.spec.nan_at_s) < 1e-9:
            return np.array([np.nan, 0.0])
        return np.array([0.1 + 0.01 * t, 0.05])


def ledger_scenario(default_scenario_data, box_world, duration_s: float = 0.6, a_rate_hz: float = 25.0) -> dict:
    """A 100 Hz run in the box world with the ledger estimator, the scripted controller and three
    clock taps: ``a`` at ``a_rate_hz``, ``b`` at 50 Hz (20 ms latency), ``c`` at 20 Hz (13 ms)."""
    d = dict(default_scenario_data)
    d.update(duration_s=duration_s, physics_rate_hz=100, log_rate_hz=10, world=str(box_world), start_pose=[0.0, 0.0, 30.0],
             estimator={"type": "test_ledger"}, controller={"type": "test_script", "rate_hz": 20},
             reference={"type": "line", "start": [0.0, 0.0], "heading_deg": 30.0, "speed_m_s": 0.1},
             sensors={"a": {"inline": {"type": "test_clock_tap", "rate_hz": a_rate_hz}},
                      "b": {"inline": {"type": "test_clock_tap", "rate_hz": 50.0}, "latency_s": 0.02},
                      "c": {"inline": {"type": "test_clock_tap", "rate_hz": 20.0}, "latency_s": 0.013}})
    return d


@pytest.fixture
def base(default_scenario_data, box_world):
    return ledger_scenario(default_scenario_data, box_world)


def test_every_component_runs_on_its_own_ticks(base, write_scenario):
    """100 Hz physics, 60 ticks: sensors every 4, 2 and 5 ticks, the controller every 5 (not at the
    last tick, where nothing moves any more), a log row every 10 (with the last tick), and one
    prediction per plant step with dt = 10 ms, t = (k + 1) dt and the command in force."""
    sc = load_scenario(write_scenario(base))
    res = run_loop(sc)
    assert res.completed and res.sim_time_s == pytest.approx(0.6)
    by = {n: [m.time_s for m in res.log.measurements if m.sensor == n] for n in "abc"}
    assert by["a"] == [k * 4 / 100 for k in range(16)]
    assert by["b"] == [k * 2 / 100 for k in range(31)]
    assert by["c"] == [k * 5 / 100 for k in range(13)]
    assert [t for t, _ in sc.controller.asked] == [k * 5 / 100 for k in range(12)]
    sig = res.log.signals()
    np.testing.assert_array_equal(sig["time_s"], [k / 10 for k in range(7)])
    preds = [c for c in sc.estimator.calls if c[0] == "predict"]
    assert len(preds) == 60
    assert [c[3] for c in preds] == pytest.approx([(k + 1) / 100 for k in range(60)], abs=1e-12)
    assert all(c[2] == 0.01 for c in preds)
    # the input in force: each command saturated by the robot's limits, its change limited over
    # the controller's period (5 ticks) from the input before it
    applied, u = [], np.zeros(2)
    for j in range(12):
        u = sc.robot.saturate(np.array([0.1 + 0.01 * j * 0.05, 0.05]), u, 0.05)
        applied.append(u)
    assert not np.allclose(applied[0], [0.1, 0.05]) and np.allclose(applied[-1], [0.1 + 0.01 * 0.55, 0.05])
    for k, c in enumerate(preds):
        np.testing.assert_allclose(c[1], applied[k // 5], rtol=1e-12)
    for row, k in zip(np.column_stack([sig["u_v"], sig["u_omega"]]), range(0, 61, 10)):
        np.testing.assert_allclose(row, applied[min(k // 5, 11)], rtol=1e-12)


def test_readings_wait_out_their_latency_on_the_tick_clock(base, write_scenario):
    """A reading taken at t is delivered at the first tick at or after t + latency: 20 ms exactly
    is two ticks later, 13 ms rounds up to the next tick (20 ms); none is delivered after the end.
    Each tick delivers before it logs and commands, in the order the readings were taken."""
    sc = load_scenario(write_scenario(base))
    run_loop(sc)
    calls = sc.estimator.calls
    tick = 0.0
    delivered = {"a": [], "b": [], "c": []}
    for c in calls:
        if c[0] == "predict":
            tick = c[3]
        elif c[0] == "update":
            delivered[c[1]].append((round(tick * 100), round(c[2] * 100)))
    assert all(k == taken for k, taken in delivered["a"]) and len(delivered["a"]) == 16
    assert all(k == taken + 2 for k, taken in delivered["b"]) and [t for _, t in delivered["b"]] == list(range(0, 59, 2))
    assert all(k == taken + 2 for k, taken in delivered["c"]) and [t for _, t in delivered["c"]] == list(range(0, 59, 5))
    # within a tick: the readings due (in the sensors' order), then the belief for the log / controller
    first = calls[:calls.index(next(c for c in calls if c[0] == "predict"))]
    assert first == [("update", "a", 0.0), ("belief", 0.0), ("belief", 0.0)]


def test_stage_timers_add_up_to_the_wall_time(base, write_scenario):
    sc = load_scenario(write_scenario(base))
    sim = Simulation(sc)
    for n in (1, 7, 0, 20):
        sim.step(n)
    res = sim.run()
    assert set(res.stage_time_s) == set(STAGES)
    total = sum(res.stage_time_s.values())
    assert 0 < total <= res.wall_time_s and res.wall_time_s - total < 1e-3
    assert all(v > 0 for k, v in res.stage_time_s.items())


def test_a_run_stopped_at_a_time_and_resumed_is_the_whole_run(base, write_scenario):
    whole = run_loop(load_scenario(write_scenario(base, "a.yaml")))
    sc = load_scenario(write_scenario(base, "b.yaml"))
    sim = Simulation(sc)
    part = sim.run(until_s=0.234)               # round(23.4) = 23 ticks: the plant at 0.23 s
    assert part.sim_time_s == pytest.approx(0.23) and sim.t == pytest.approx(0.23) and not sim.done
    assert part.completed
    assert sim.truth.t == pytest.approx(0.23) and sim.belief.t == pytest.approx(0.23)
    assert set(sim.readings) == {"a", "b", "c"} and sim.readings["b"].time_s == pytest.approx(0.22)
    assert sim.step(0).t == pytest.approx(0.23)
    with pytest.raises(ValueError):
        sim.step(-1)
    rest = sim.run(until_s=100.0)               # capped at the end
    assert sim.done and rest.completed and rest.sim_time_s == pytest.approx(0.6) and sim.t == pytest.approx(0.6)
    a, b = whole.log.signals(), rest.log.signals()
    assert all(np.array_equal(a[k], b[k]) for k in a)
    assert [m.time_s for m in whole.log.measurements] == [m.time_s for m in rest.log.measurements]
    assert sim.run().sim_time_s == pytest.approx(0.6)           # a finished run stays finished
    assert len(sim.signals()) == 7 and len(sim.measurements()) == len(rest.log.measurements)


def test_truth_is_packed_at_the_tick_with_the_motion_of_the_state(base, write_scenario):
    sc = load_scenario(write_scenario(base))
    run_loop(sc)
    truths = sc.sensors["a"].truths
    assert [t for t, *_ in truths] == [k * 4 / 100 for k in range(16)]
    robot = sc.robot
    applied, u = [], np.zeros(2)
    for j in range(12):
        u = robot.saturate(np.array([0.1 + 0.01 * j * 0.05, 0.05]), u, 0.05)
        applied.append(u)
    for t, state, twist, speeds in truths[1:]:
        u = applied[(round(t * 100) - 1) // 5]          # the input that moved the plant into this tick
        np.testing.assert_allclose(twist, body_twist(state, robot.state_derivative(state, u)), atol=1e-12)
        np.testing.assert_allclose(speeds, robot.wheel_speeds(twist), atol=1e-12)


@pytest.mark.parametrize("phi", [0.0, 0.7, -2.5])
def test_body_twist_rotates_the_world_rate_into_the_body(phi):
    v, w = 0.3, -0.2
    state_dot = np.array([v * math.cos(phi) - 0.1 * math.sin(phi), v * math.sin(phi) + 0.1 * math.cos(phi), w])
    np.testing.assert_allclose(body_twist(np.array([5.0, -1.0, phi]), state_dot), [v, 0.1, w], atol=1e-15)


def test_a_non_finite_command_ends_the_run_at_its_tick(base, write_scenario):
    base["controller"] = {"type": "test_script", "rate_hz": 20, "nan_at_s": 0.25}
    sc = load_scenario(write_scenario(base))
    res = run_loop(sc)
    assert not res.completed and res.sim_time_s == pytest.approx(0.25)
    assert [(e["kind"], e["time_s"]) for e in res.log.events] == [("numerical", pytest.approx(0.25))]
    assert "non-finite command" in res.log.events[0]["message"]
    preds = [c for c in sc.estimator.calls if c[0] == "predict"]
    assert len(preds) == 25 and np.isfinite(np.stack([c[1] for c in preds])).all()


def test_a_non_finite_state_ends_the_run_after_its_step(base, write_scenario):
    """The plant's step that makes the state non-finite (here: once x passes 2 cm) is the last:
    the event is at that step's end, t + dt, and the run's time stays at t."""
    sc = load_scenario(write_scenario(base))
    step = sc.robot.step
    sc.robot.step = lambda x, u, dt, **kw: step(x, u, dt, **kw) * (np.nan if x[0] > 0.02 else 1.0)
    res = Simulation(sc).run()
    times = [c[3] for c in sc.estimator.calls if c[0] == "predict"]
    ev = res.log.events
    assert [e["kind"] for e in ev] == ["numerical"] and ev[0]["message"] == "the true state became non-finite"
    assert 0.1 < times[-1] < 0.5 and ev[0]["time_s"] == pytest.approx(times[-1])
    assert res.sim_time_s == pytest.approx(times[-1] - 0.01) and not res.completed


def test_an_estimators_numerical_error_is_a_divergence_event(base, write_scenario):
    base["estimator"] = {"type": "test_ledger", "raise_at_s": 0.31}
    sc = load_scenario(write_scenario(base))
    res = run_loop(sc)
    assert [e["kind"] for e in res.log.events] == ["divergence"]
    assert res.log.events[0]["time_s"] == pytest.approx(0.3) and "told to fail" in res.log.events[0]["message"]
    assert not res.completed and res.sim_time_s == pytest.approx(0.3)
    assert sum(c[0] == "predict" for c in sc.estimator.calls) == 30
    s = Simulation(load_scenario(write_scenario(base, "again.yaml")))
    s.run()
    assert s.done and s.events == res.log.events


def test_feedback_truth_hands_the_controller_the_truth(base, write_scenario):
    base["feedback"] = "truth"
    sc = load_scenario(write_scenario(base))
    run_loop(sc)
    assert all(no_cov for _, no_cov in sc.controller.asked)
    assert [c for c in sc.estimator.calls if c[0] == "belief"] == [("belief", k / 10) for k in range(7)]


def test_a_collision_without_stopping_is_logged_at_every_tick_in_contact(base, write_scenario):
    """After every plant step the body is checked against the world: with stop_on_collision false
    each tick whose pose touches (by a fresh query of the collision check) gives one event at its
    time and the run goes on; with it true the run ends at the first, one tick before its time."""
    from wmr_sense.sim.collision import CollisionCheck

    # box world: the east wall's inner face is x = 5, the body's half length 0.2275 m; driving east
    base.update(start_pose=[4.75, -2.0, 0.0], stop_on_collision=False, duration_s=0.5,
                sensors={"a": {"inline": {"type": "test_clock_tap", "rate_hz": 100.0}}})
    sc = load_scenario(write_scenario(base))
    res = run_loop(sc)
    check = CollisionCheck(sc.world, sc.robot.footprint)
    touching = [t for t, state, *_ in sc.sensors["a"].truths if t > 0 and check.collides(state)]
    ev = res.log.events
    assert res.completed and res.sim_time_s == pytest.approx(0.5)
    assert 5 < len(touching) < 50 and [e["time_s"] for e in ev] == pytest.approx(touching, abs=1e-12)
    assert all(e["kind"] == "collision" and e["message"] == "the robot body touched an obstacle" for e in ev)
    assert all("body" not in e and len(e["pose"]) == 3 for e in ev)          # a static obstacle: no body named
    poses = {round(t * 100): state[:3] for t, state, *_ in sc.sensors["a"].truths}
    for e in ev:
        np.testing.assert_allclose(e["pose"], poses[round(e["time_s"] * 100)], atol=1e-15)
    base["stop_on_collision"] = True
    res = run_loop(load_scenario(write_scenario(base, "stop.yaml")))
    assert [e["time_s"] for e in res.log.events] == pytest.approx(touching[:1]) and not res.completed
    assert res.sim_time_s == pytest.approx(touching[0] - 0.01)


def test_progress_is_reported_every_200_ticks(base, write_scenario):
    base["duration_s"] = 4.5
    base["sensors"] = {}
    seen, again = [], []
    Simulation(load_scenario(write_scenario(base)), progress=seen.append).run()
    assert seen == [k / 450 for k in (0, 200, 400)]
    run_loop(load_scenario(write_scenario(base, "again.yaml")), again.append)
    assert again == seen


def _two_robots(tmp_path, name):
    import yaml

    from wmr_sense.config import PROJECT_ROOT

    robot = str(PROJECT_ROOT / "robots" / "diff_drive.yaml")
    gyro = {"gyro": {"spec": str(PROJECT_ROOT / "sensors" / "gyro_mems.yaml")}}
    track = {"type": "lyapunov_tracking", "rate_hz": 20, "K_x": 1.0, "K_phi": 3.0}
    data = {"name": "two", "world": "calibration", "robot": robot, "start_pose": [0.0, 0.0, 0.0], "duration_s": 0.8,
            "seed": 3, "physics_rate_hz": 100, "feedback": "truth", "body_material": "wood", "sensors": gyro,
            "controller": track, "reference": {"type": "line", "speed_m_s": 0.2},
            "robots": {"other": {"robot": robot, "start_pose": [1.0, -2.0, 90.0], "feedback": "truth",
                                 "body_material": "wood", "sensors": gyro, "controller": track,
                                 "reference": {"type": "line", "start": [1.0, -2.0], "heading_deg": 90.0,
                                               "speed_m_s": 0.3}}}}
    p = tmp_path / name
    p.write_text(yaml.safe_dump(data))
    return load_scenario(p)


def test_two_robots_stepped_in_pieces_run_as_one_and_time_every_stage(tmp_path):
    whole = Simulation(_two_robots(tmp_path, "a.yaml")).run()
    sim = Simulation(_two_robots(tmp_path, "b.yaml"))
    for n, k in ((1, 1), (6, 7), (0, 7), (33, 40)):
        sim.step(n)
        assert sim.t == pytest.approx(k / 100) and sim.others["other"].t == pytest.approx(k / 100)
        assert sim.result().others["other"].sim_time_s == pytest.approx(k / 100)
    res = sim.run()
    for a, b in ((whole, res), (whole.others["other"], res.others["other"])):
        assert a.completed and b.completed and b.sim_time_s == pytest.approx(0.8)
        np.testing.assert_array_equal(np.asarray(a.log.rows), np.asarray(b.log.rows))
        assert [m.time_s for m in a.log.measurements] == [m.time_s for m in b.log.measurements]
        assert all(np.array_equal(x.value, y.value) for x, y in zip(a.log.measurements, b.log.measurements))
    assert set(res.stage_time_s) == set(STAGES) | {"robots"}
    total = sum(res.stage_time_s.values())
    assert 0 < total <= res.wall_time_s and res.wall_time_s - total < 1e-3
    assert res.stage_time_s["robots"] > 0
    sig = res.others["other"].log.signals()
    assert sig["true_y"][-1] > -2.0 + 0.1 and len(sig["time_s"]) == 81


def test_a_car_colliding_logs_its_planar_pose(base, write_scenario):
    """The event's pose is (x, y, phi) whatever the drive's state holds (a car's has psi too)."""
    base.update(robot="robots/car.yaml", start_pose=[4.3, -2.0, 0.0], stop_on_collision=True, duration_s=1.5,
                sensors={})
    res = run_loop(load_scenario(write_scenario(base)))
    ev = res.log.events
    assert [e["kind"] for e in ev] == ["collision"] and len(ev[0]["pose"]) == 3 and "body" not in ev[0]


def test_a_robot_stopped_by_a_collision_is_not_checked_again(tmp_path):
    """Two robots; the other drives into the standing one and stops there (its own
    stop_on_collision), the first goes on to the end (its stop_on_collision false): each logs its
    contacts, the stopped one only its first, and no contact is looked for after the last tick."""
    import copy

    import yaml

    sc = _two_robots(tmp_path, "x.yaml")
    data = copy.deepcopy(sc.data)
    data.update(duration_s=1.2, stop_on_collision=False, reference={"type": "line", "speed_m_s": 0.0})
    o = data["robots"]["other"]
    o.update(start_pose=[0.0, -0.5, 90.0], stop_on_collision=True,
             reference={"type": "line", "start": [0.0, -0.5], "heading_deg": 90.0, "speed_m_s": 0.4})
    p = tmp_path / "stop.yaml"
    p.write_text(yaml.safe_dump(data))
    res = Simulation(load_scenario(p)).run()
    theirs, mine = res.others["other"].log.events, res.log.events
    assert len(theirs) == 1 and theirs[0]["body"] == "two" and not res.others["other"].completed
    assert mine and mine[0]["time_s"] == theirs[0]["time_s"] and all(e["body"] == "other" for e in mine)
    assert res.completed and max(e["time_s"] for e in mine) <= 1.2 + 1e-9
    # the standing robot stays in contact with the stopped one: an event every tick to the end
    times = [e["time_s"] for e in mine]
    assert np.allclose(np.diff(times), 0.01) and times[-1] == pytest.approx(1.2)


def test_two_robots_and_a_cart_meet_at_the_cart_pose_of_each_tick(tmp_path):
    """A scripted cart drives into the standing robot of a two-robot run: the contact is found
    at the tick the cart's face reaches the robot's circle (the cart's pose sampled at that time)."""
    import copy

    import yaml

    sc = _two_robots(tmp_path, "y.yaml")
    data = copy.deepcopy(sc.data)
    data.update(duration_s=3.0, reference={"type": "line", "speed_m_s": 0.0},
                objects=[{"name": "cart", "parts": [{"name": "body", "box": {"size": [0.4, 0.4, 0.5]},
                                                    "pose": {"xyz": [0, 0, 0.25]}, "material": "wall_matte"}],
                          "reference": {"type": "line", "start": [3.0, 0.0], "heading_deg": 180.0, "speed_m_s": 1.0}}])
    p = tmp_path / "cart.yaml"
    p.write_text(yaml.safe_dump(data))
    res = Simulation(load_scenario(p)).run()
    ev = res.log.events
    assert ev and ev[0]["body"] == "cart" and not res.completed
    # the box's face is 0.2 m ahead of its centre, the robot's circle 0.2 m: contact at x = 0.4,
    # 2.6 s after the start at x = 3 (within the tick and the collision check's margin)
    assert abs(ev[0]["time_s"] - 2.6) <= 0.011


def test_a_stopped_robot_does_not_hide_the_robots_after_it(tmp_path):
    """Three robots: the second drives into a wall and stops; the third drives into the first
    later. Every robot still running is checked each tick, so the third's contact is found
    (and stops it) although the robot before it in the group has finished."""
    import copy

    import yaml

    sc = _two_robots(tmp_path, "z.yaml")
    data = copy.deepcopy(sc.data)
    data.update(duration_s=3.5, stop_on_collision=False, reference={"type": "line", "speed_m_s": 0.0})
    other = data["robots"]["other"]
    other.update(start_pose=[4.3, -0.5, 0.0], stop_on_collision=True,
                 reference={"type": "line", "start": [4.3, -0.5], "heading_deg": 0.0, "speed_m_s": 0.5})
    third = copy.deepcopy(other)
    third.update(start_pose=[0.0, -1.5, 90.0],
                 reference={"type": "line", "start": [0.0, -1.5], "heading_deg": 90.0, "speed_m_s": 0.4})
    data["robots"]["third"] = third
    p = tmp_path / "three.yaml"
    p.write_text(yaml.safe_dump(data))
    res = Simulation(load_scenario(p)).run()
    wall, hit = res.others["other"].log.events, res.others["third"].log.events
    assert len(wall) == 1 and "body" not in wall[0] and wall[0]["time_s"] < 1.5
    assert len(hit) == 1 and hit[0]["body"] == "two" and hit[0]["time_s"] > wall[0]["time_s"]
    assert not res.others["third"].completed and res.completed


def test_a_run_that_fails_mid_tick_completes_its_readings_with_the_pings_really_fired(tmp_path):
    """Two robots facing each other 3 m apart (tests/test_sonar_later_pings.py): A's reading at
    0.10 s hears B's ping of 0.12 s in a whole run.  When A's estimator fails in the tick of 0.12 s
    (before B has sensed in it), the run ends and A's waiting reading is completed with the pings
    fired by then - B's of 0.12 s is not among them, so the reading hears nothing."""
    from test_sonar_later_pings import expected, scenario

    data = scenario(3.0, 3.0)
    whole = Simulation(_load_yaml(tmp_path, data, "whole.yaml")).run()
    at = {round(m.time_s, 6): m for m in whole.log.measurements}
    assert at[0.1].extra["echo_kind"][0] == "robot_crosstalk"
    data["estimator"] = {"type": "test_ledger", "raise_at_s": 0.13}
    sc = _load_yaml(tmp_path, data, "fails.yaml")
    res = Simulation(sc).run()
    assert [e["kind"] for e in res.log.events] == ["divergence"] and not res.completed
    got = {round(m.time_s, 6): m for m in res.log.measurements}
    assert sorted(got) == [0.0, 0.05, 0.1]
    assert not got[0.1].extra["beam_valid"][0]
    np.testing.assert_allclose(float(at[0.1].value[0]), expected(3.0, 0.02, sc), atol=1e-9)


def _load_yaml(tmp_path, data, name):
    import yaml

    p = tmp_path / name
    p.write_text(yaml.safe_dump(data, sort_keys=False))
    return load_scenario(p)
