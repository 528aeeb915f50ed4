"""The loop's setup, start and public stepping against independent truths (docs/ARCHITECTURE.md,
"The loop"): the start's overlap checks (a static obstacle, a scripted body, another robot) end
the run at t = 0 with the documented event; a run stepped in pieces while in contact equals one
run; the flags a run reports are booleans; the controller fed from the truth gets the truth of
its tick; a measurement observer gets every delivered reading in the estimator's order; the
estimator's own noise stream is seeded; a time-dependent plant gets the step's time; every body's pose
is planar whatever the drive."""
from __future__ import annotations

import copy
from typing import ClassVar, Literal

import numpy as np
import pytest
import yaml

from test_loop_truths import Ledger, Script, _two_robots, ledger_scenario  # noqa: F401  (registers the test plug-ins)

from wmr_sense.belief import Belief
from wmr_sense.control.base import Controller, ControllerSpec, register_controller
from wmr_sense.estimators.base import Estimator, EstimatorSpec, register_estimator
from wmr_sense.sensors.base import Measurement
from wmr_sense.sim.loop import Simulation, body_twist, run_loop
from wmr_sense.sim.scenario import load_scenario


class BeliefTapSpec(ControllerSpec):
    type: Literal["test_belief_tap"]


@register_controller
class BeliefTap(Controller):
    """Commands (v, omega) = (0.1, 0.05); keeps every belief it was handed and every
    measurement delivered to it (a :class:`MeasurementObserver`)."""

    type_name = "test_belief_tap"
    spec_model = BeliefTapSpec

    def reset(self):
        self.beliefs, self.seen = [], []

    def observe(self, measurement):
        self.seen.append(measurement)

    def command(self, belief, reference, t):
        self.beliefs.append((t, belief))
        return np.array([0.1, 0.05])


class TorqueScriptSpec(ControllerSpec):
    type: Literal["test_torque_script"]


@register_controller
class TorqueScript(Controller):
    """Wheel torques (0.1 + 0.01 t, 0.05) N m for a torque plant."""

    type_name = "test_torque_script"
    spec_model = TorqueScriptSpec
    torque_capable = True

    def command(self, belief, reference, t):
        return np.array([0.1 + 0.01 * t, 0.05])


class TruthTapSpec(EstimatorSpec):
    type: Literal["test_truth_tap"]


@register_estimator
class TruthTap(Estimator):
    """A truth-reading estimator (as the truth pass-through) that keeps the truth it was handed
    for each belief asked."""

    type_name = "test_truth_tap"
    spec_model = TruthTapSpec
    uses_truth: ClassVar[bool] = True

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.truth_source = None
        self.asked = []

    def predict(self, u, dt, t):
        return None

    def update(self, m):
        return None

    def belief(self, t):
        truth = self.truth_source()
        self.asked.append((t, truth.t, truth.state.copy()))
        return Belief(t, truth.state.copy(), None, truth.twist.copy())


@pytest.fixture
def base(default_scenario_data, box_world):
    return ledger_scenario(default_scenario_data, box_world, duration_s=0.3, a_rate_hz=100.0)


def _write(tmp_path, data, name):
    p = tmp_path / name
    p.write_text(yaml.safe_dump(data, sort_keys=False))
    return load_scenario(p)


# ---------------------------------------------------------------- the start's checks
def test_a_start_inside_a_wall_ends_the_run_at_zero(base, write_scenario):
    """Box world: the east wall's inner face at x = 5, the body's half length 0.2275 m; at x = 4.9
    the body overlaps it: one event at 0 with the start's message, no tick run, not completed."""
    base.update(start_pose=[4.9, 0.0, 0.0])
    sc = load_scenario(write_scenario(base))
    res = run_loop(sc)
    assert res.completed is False and res.sim_time_s == 0.0
    ev = res.log.events
    assert len(ev) == 1 and ev[0]["kind"] == "collision" and ev[0]["time_s"] == 0.0
    assert ev[0]["message"] == "the start pose overlaps an obstacle" and "body" not in ev[0]
    assert ev[0]["pose"] == pytest.approx([4.9, 0.0, 0.0])
    assert sc.sensors["a"].truths == [] and not [c for c in sc.estimator.calls if c[0] == "predict"]


def test_a_start_overlapping_a_moving_body_names_it(base, write_scenario):
    """A cart leaving the robot at 1 m/s: its box (faces 0.2 m from its centre) covers the robot's
    body at t = 0 (centre 0.3 m ahead), not any more at t = 1 s (1.3 m ahead): the start's check is
    at t = 0 and its event names the body."""
    base.update(start_pose=[0.0, 0.0, 0.0],
                objects=[{"name": "cart", "parts": [{"name": "body", "box": {"size": [0.4, 0.4, 0.5]},
                                                    "pose": {"xyz": [0, 0, 0.25]}, "material": "matte"}],
                          "reference": {"type": "line", "start": [0.3, 0.0], "heading_deg": 0.0, "speed_m_s": 1.0}}])
    res = run_loop(load_scenario(write_scenario(base)))
    assert res.completed is False and res.sim_time_s == 0.0
    ev = res.log.events
    assert [(e["kind"], e["time_s"], e.get("body")) for e in ev] == [("collision", 0.0, "cart")]
    assert ev[0]["message"] == "the start pose overlaps the moving body 'cart'"


def test_two_robots_overlapping_at_the_start_both_end_at_zero(tmp_path):
    """The other robot starts 0.1 m from this one (both bodies 0.2 m circles): the group's start
    check finds the contact for each, at t = 0 with the start's message, and both runs end at 0."""
    sc = _two_robots(tmp_path, "x.yaml")
    data = copy.deepcopy(sc.data)
    data["robots"]["other"]["start_pose"] = [0.1, 0.0, 90.0]
    data["robots"]["other"]["reference"]["start"] = [0.1, 0.0]
    res = Simulation(_write(tmp_path, data, "overlap.yaml")).run()
    theirs = res.others["other"]
    for r, body in ((res, "other"), (theirs, "two")):
        assert r.completed is False and r.sim_time_s == 0.0
        assert [(e["kind"], e["time_s"], e["body"]) for e in r.log.events] == [("collision", 0.0, body)]
        assert r.log.events[0]["message"] == f"the start pose overlaps the moving body '{body}'"
        assert len(r.log.signals()["time_s"]) == 0


# ---------------------------------------------------------------- stepping
def test_a_run_in_contact_stepped_in_pieces_is_the_whole_run(base, write_scenario):
    """Driving into the east wall with stop_on_collision false: every piece of a stepped run
    goes on from where the last ended (no second start check of a pose now in contact), so its
    events and signals equal one run's."""
    base.update(start_pose=[4.75, -2.0, 0.0], stop_on_collision=False, duration_s=0.5)
    whole = run_loop(load_scenario(write_scenario(base, "a.yaml")))
    assert len(whole.log.events) > 5 and whole.completed is True
    sim = Simulation(load_scenario(write_scenario(base, "b.yaml")))
    for n in (3, 17, 0, 9, 11):
        sim.step(n)
    res = sim.run()
    assert res.completed is True and res.sim_time_s == pytest.approx(0.5)
    assert res.log.events == whole.log.events
    a, b = whole.log.signals(), res.log.signals()
    assert all(np.array_equal(a[k], b[k]) for k in a)


def test_step_takes_one_tick_by_default_and_refuses_a_negative_count(base, write_scenario):
    sim = Simulation(load_scenario(write_scenario(base)))
    assert sim.done is False
    assert sim.step().t == pytest.approx(0.01) and sim.step().t == pytest.approx(0.02)
    assert sim.readings["a"].time_s == pytest.approx(0.01)
    with pytest.raises(ValueError, match=r"step\(n\) needs n >= 0"):
        sim.step(-1)
    sim.run()
    assert sim.done is True and sim.result().completed is True


def test_a_divergence_reports_not_completed(base, write_scenario):
    base["estimator"] = {"type": "test_ledger", "raise_at_s": 0.11}
    res = run_loop(load_scenario(write_scenario(base)))
    assert [e["kind"] for e in res.log.events] == ["divergence"]
    assert res.completed is False and res.sim_time_s == pytest.approx(0.1)


def test_a_truth_reading_estimator_is_handed_the_start_truth_before_any_tick(base, write_scenario):
    """After ``step(0)`` (the start's checks, no tick) the belief of a truth-reading estimator is
    built from the truth at t = 0: the start pose."""
    base["estimator"] = {"type": "test_truth_tap"}
    sc = load_scenario(write_scenario(base))
    sim = Simulation(sc).step(0)
    b = sim.belief
    assert b.t == 0.0 and sc.estimator.asked[-1][:2] == (0.0, 0.0)
    np.testing.assert_allclose(sc.estimator.asked[-1][2], sc.start_state, atol=0)
    np.testing.assert_allclose(b.state, sc.start_state, atol=0)


# ---------------------------------------------------------------- the controller's inputs
def test_feedback_truth_hands_the_controller_the_truth_of_its_tick(base, write_scenario):
    """With ``feedback: truth`` the controller's belief carries its tick's time and the true
    twist (the body twist of the state moving under the input in force, checked in closed form)."""
    base.update(feedback="truth", controller={"type": "test_belief_tap", "rate_hz": 20})
    sc = load_scenario(write_scenario(base))
    run_loop(sc)
    truths = {round(t * 100): (state, twist) for t, state, twist, _ in sc.sensors["a"].truths}
    got = sc.controller.beliefs
    assert [t for t, _ in got] == pytest.approx([k * 0.05 for k in range(6)])
    applied, u = [], np.zeros(2)
    for _ in got:
        u = sc.robot.saturate(np.array([0.1, 0.05]), u, 0.05)
        applied.append(u)
    for j, (t, b) in enumerate(got):
        state, twist = truths[5 * j]
        assert b.t == t and b.cov is None
        np.testing.assert_array_equal(b.state, state)
        np.testing.assert_array_equal(b.twist, twist)
        if j:
            np.testing.assert_allclose(b.twist, body_twist(state, sc.robot.state_derivative(state, applied[j - 1])), atol=1e-12)


def test_a_measurement_observer_gets_every_delivered_reading_in_the_estimators_order(base, write_scenario):
    """The controller observing measurements gets each one when the estimator does: the same
    readings (the logged objects), in the same order."""
    base["controller"] = {"type": "test_belief_tap", "rate_hz": 20}
    sc = load_scenario(write_scenario(base))
    res = run_loop(sc)
    seen = sc.controller.seen
    updates = [(c[1], c[2]) for c in sc.estimator.calls if c[0] == "update"]
    assert len(seen) == len(updates) > 40 and all(isinstance(m, Measurement) for m in seen)
    assert [(m.sensor, m.time_s) for m in seen] == updates
    logged = {id(m) for m in res.log.measurements}
    assert all(id(m) in logged for m in seen)


# ---------------------------------------------------------------- the estimator's noise stream
def test_a_particle_filter_draws_from_its_seeded_stream(base, write_scenario):
    """The estimator is reset with its own seeded stream: two runs of one seed give the same
    particle-filter belief bit for bit; another seed gives another."""
    base.update(estimator={"type": "pf", "particles": 50, "initial_sigma_xy_m": 0.2}, sensors={}, duration_s=0.1)

    def final(seed, name):
        sc = load_scenario(write_scenario(dict(base, seed=seed), name))
        sim = Simulation(sc)
        sim.run()
        return np.concatenate([sim.belief.state, np.ravel(sim.belief.cov)])

    a, b, c = final(5, "a.yaml"), final(5, "b.yaml"), final(6, "c.yaml")
    assert np.array_equal(a, b) and not np.array_equal(a, c) and np.isfinite(a).all()


# ---------------------------------------------------------------- plants and bodies
def test_a_time_dependent_plant_is_stepped_with_the_steps_time(base, write_scenario):
    """A dynamic plant under the book's random disturbance (9.147a), a function of the time held
    for 50 ms: the loop hands each step its time, so the run equals the plant stepped by hand at
    t = k dt with the controller's inputs (every 5 ticks, clipped); stepped without the time the
    disturbance is left out and the speeds differ."""
    robot = {"model": "diff_drive_dynamic_disturbed",
             "geometry": {"wheel_radius_m": 0.05, "half_track_m": 0.2, "mass_kg": 10.0, "inertia_kg_m2": 2.0,
                          "c1_N_s": 0.5, "c2_N_m_s": 0.05,
                          "disturbance": {"bound": [2.0, 0.5], "hold_s": 0.05, "seed": 3}},
             "footprint": {"shape": "circle", "radius_m": 0.2, "height_m": 0.2}}
    base.update(robot=robot, sensors={}, start_pose=[0.0, 0.0, 0.0],
                controller={"type": "test_torque_script", "rate_hz": 20})
    sc = load_scenario(write_scenario(base))
    res = run_loop(sc)
    assert res.completed is True
    x, y, u, rows = sc.start_state.copy(), sc.start_state.copy(), None, {}
    for k in range(30):
        if k % 10 == 0:
            rows[k] = x.copy()
        if k % 5 == 0:
            u = sc.robot.saturate(np.array([0.1 + 0.01 * k / 100, 0.05]))
        x = sc.robot.step(x, u, 0.01, t=k / 100)
        y = sc.robot.step(y, u, 0.01)
    rows[30] = x
    sig = res.log.signals()
    for i, k in enumerate(range(0, 31, 10)):
        np.testing.assert_allclose([sig[f"true_{n}"][i] for n in sc.robot.state_names], rows[k], rtol=1e-12, atol=1e-15)
    assert abs(y[3] - x[3]) > 1e-3


def test_every_bodys_pose_is_planar_whatever_the_drive(tmp_path):
    """Two car-like robots (state x, y, phi, psi): the bodies' poses are their (x, y, phi)."""
    from wmr_sense.config import PROJECT_ROOT

    sc = _two_robots(tmp_path, "x.yaml")
    data = copy.deepcopy(sc.data)
    car = str(PROJECT_ROOT / "robots" / "car.yaml")
    script = {"type": "test_script", "rate_hz": 20}
    data.update(robot=car, controller=script, sensors={}, duration_s=0.2)
    data["robots"]["other"].update(robot=car, controller=script, sensors={})
    sim = Simulation(_write(tmp_path, data, "cars.yaml"))
    sim.step(7)
    poses = sim.body_poses(sim.t)
    assert len(sim.state) == 4 and poses.shape == (2, 3)
    np.testing.assert_array_equal(poses, np.stack([sim.state[:3], sim.others["other"].state[:3]]))
    res = sim.run()
    assert res.completed is True and res.others["other"].completed is True


def test_a_robot_that_never_ran_fires_no_ping(tmp_path):
    """Two sonar robots facing each other 3 m apart (tests/test_sonar_later_pings.py): A's reading
    at t = 0 hears B's ping of t = 0.  With a third robot overlapping B at the start, B and the
    third end at t = 0 before any tick (A runs on): B never senses, so A never hears a ping of it."""
    from test_sonar_later_pings import scenario

    data = scenario(3.0, 3.0)
    heard = Simulation(_write(tmp_path, data, "two.yaml")).run()
    assert heard.log.measurements[0].time_s == 0.0
    assert heard.log.measurements[0].extra["echo_kind"][0] == "robot_crosstalk"
    b = data["robots"]["b"]
    third = copy.deepcopy(b)
    x = b["start_pose"][0] + 0.1
    third.update(start_pose=[x, 0.0, 180.0], sensors={}, reference={**b["reference"], "start": [x, 0.0]})
    data["robots"]["third"] = third
    res = Simulation(_write(tmp_path, data, "three.yaml")).run()
    for name in ("b", "third"):
        r = res.others[name]
        assert r.completed is False and r.sim_time_s == 0.0 and r.log.measurements == []
    assert res.completed is True and len(res.log.measurements) == 5
    assert all("robot_crosstalk" not in m.extra["echo_kind"] for m in res.log.measurements)


def test_the_bodies_track_spans_a_laser_sweep(tmp_path):
    """A laser's beams are cast over its sweep (6.7 ms for the LMS 200-like scanner, 7 ticks at
    1 kHz) among moving bodies: at every tick the track gives the other robot, at each beam time
    of a sweep ending now, its pose interpolated linearly between its poses at the ticks (recorded
    here by hand, tick by tick)."""
    from wmr_sense.config import PROJECT_ROOT

    sc = _two_robots(tmp_path, "x.yaml")
    data = copy.deepcopy(sc.data)
    data.update(physics_rate_hz=1000, duration_s=0.04,
                sensors={"laser": {"spec": str(PROJECT_ROOT / "sensors" / "laser_sick_lms200.yaml")}})
    sim = Simulation(_write(tmp_path, data, "laser.yaml"))
    laser = sim.sc.sensors["laser"]
    assert 6 < laser.sweep_s / 1e-3 < 7
    other = sim.others["other"]
    ticks = []
    for k in range(35):
        ticks.append(other.state[:3].copy())
        sim.step(1)
        if k < 7:
            continue
        times = laser.beam_times(k * 1e-3)
        got = sim._track.poses_at(other._own_body, times)
        pose = np.array(ticks)
        want = np.column_stack([np.interp(times, np.arange(k + 1) * 1e-3, pose[:, i]) for i in range(3)])
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)
    assert np.ptp(np.array(ticks)[:, 1]) > 0.003        # the other robot moves (0.1 mm a tick)
