"""The loop's tick against independent truths (docs/ARCHITECTURE.md, "The loop"): contacts between
the robots of a group and the moving bodies found at the start and mid-run for every robot (the
geometry of two circles and a box done by hand), the run's end reported as not completed (False,
the documented type) by every way a tick can end it, a time-taking plant handed each step's start
time on the integer-nanosecond clock, the floor material under the robot from tiles at known
depths, a laser reading nothing past its range, sonar readings that wait for later pings kept in
their places, and the readings of several ray sensors cast in one batch equal to each sensor cast
alone (a second method: the noise streams are keyed by the sensor's name)."""
from __future__ import annotations

from typing import Literal

import numpy as np
import pytest
import yaml

from wmr_sense.config import PROJECT_ROOT
from wmr_sense.sensors.base import Sensor, SensorSpec, register_sensor
from wmr_sense.sim.loop import Simulation, run_loop
from wmr_sense.sim.scenario import load_scenario
from conftest import write_room_walls

ROBOT = str(PROJECT_ROOT / "robots" / "diff_drive.yaml")
TRACK = {"type": "lyapunov_tracking", "rate_hz": 20, "K_x": 1.0, "K_phi": 3.0}


def _load(tmp_path, data, name):
    p = tmp_path / name
    p.write_text(yaml.safe_dump(data, sort_keys=False))
    return load_scenario(p)


def _standing(x, y, heading_deg, **extra):
    """A robot standing at (x, y) (a line reference of speed 0), its body a 0.2 m circle."""
    d = {"robot": ROBOT, "start_pose": [x, y, heading_deg], "feedback": "truth", "body_material": "wood",
         "sensors": {}, "controller": TRACK,
         "reference": {"type": "line", "start": [x, y], "heading_deg": heading_deg, "speed_m_s": 0.0}}
    d.update(extra)
    return d


def _group(others, **extra):
    me = _standing(0.0, 0.0, 0.0)
    data = {"name": "two", "world": "calibration", **me, "duration_s": 0.5, "seed": 3, "physics_rate_hz": 100,
            "robots": others}
    data.update(extra)
    return data


def test_two_robots_starting_in_contact_both_log_the_start_overlap(tmp_path):
    """Centres 0.3 m apart, radii 0.2 m: the circles overlap at t = 0.  Each robot logs one
    event at 0 naming the other, with the start's message, and neither runs (not completed)."""
    res = Simulation(_load(tmp_path, _group({"other": _standing(0.3, 0.0, 180.0)}), "start.yaml")).run()
    theirs = res.others["other"]
    for r, body in ((res, "other"), (theirs, "two")):
        assert [(e["kind"], e["time_s"], e["body"]) for e in r.log.events] == [("collision", 0.0, body)]
        assert r.log.events[0]["message"] == f"the start pose overlaps the moving body '{body}'"
        assert r.completed is False and r.sim_time_s == 0.0


def test_the_other_robot_overlapping_at_the_start_stops_only_itself(tmp_path):
    """The other robot starts inside a cart's box; this one stands 3 m away: only the other logs
    the start overlap and stops, this one runs to its end without an event."""
    cart = {"name": "cart", "parts": [{"name": "body", "box": {"size": [0.4, 0.4, 0.5]},
                                      "pose": {"xyz": [0, 0, 0.25]}, "material": "wall_matte"}],
            "reference": {"type": "line", "start": [3.0, 0.0], "heading_deg": 0.0, "speed_m_s": 0.0}}
    data = _group({"other": _standing(3.1, 0.0, 0.0)}, objects=[cart])
    res = Simulation(_load(tmp_path, data, "cart0.yaml")).run()
    theirs = res.others["other"]
    assert [(e["time_s"], e["body"], e["message"]) for e in theirs.log.events] == \
        [(0.0, "cart", "the start pose overlaps the moving body 'cart'")]
    assert theirs.completed is False and theirs.sim_time_s == 0.0
    assert res.log.events == [] and res.completed is True and res.sim_time_s == pytest.approx(0.5)


def test_a_cart_hitting_the_other_robot_is_found_while_this_one_is_free(tmp_path):
    """A cart (0.4 m box) drives at 1 m/s from x = 3 towards the other robot standing at
    (1, -2); this robot stands at the origin, out of the cart's way.  The box's face is 0.2 m
    ahead of its centre, the robot's circle 0.2 m: contact when the cart's centre reaches x = 1.4,
    at t = 1.6 s (within a tick and the check's margin).  The other robot stops there
    (stop_on_collision) with the mid-run message; this one logs nothing and completes."""
    cart = {"name": "cart", "parts": [{"name": "body", "box": {"size": [0.4, 0.4, 0.5]},
                                      "pose": {"xyz": [0, 0, 0.25]}, "material": "wall_matte"}],
            "reference": {"type": "line", "start": [3.0, -2.0], "heading_deg": 180.0, "speed_m_s": 1.0}}
    data = _group({"other": _standing(1.0, -2.0, 90.0, stop_on_collision=True)}, objects=[cart], duration_s=2.0)
    res = Simulation(_load(tmp_path, data, "cart.yaml")).run()
    ev = res.others["other"].log.events
    assert [(e["kind"], e["body"], e["message"]) for e in ev] == \
        [("collision", "cart", "the robot body touched the moving body 'cart'")]
    assert abs(ev[0]["time_s"] - 1.6) <= 0.011
    assert res.others["other"].completed is False
    assert res.others["other"].sim_time_s == pytest.approx(ev[0]["time_s"] - 0.01)
    assert res.log.events == [] and res.completed is True and res.sim_time_s == pytest.approx(2.0)



@pytest.fixture
def lone(default_scenario_data, box_world):
    """One diff-drive robot in the box world driving east at 0.3 m/s, the truth as its estimator."""
    d = dict(default_scenario_data)
    d.update(duration_s=1.0, physics_rate_hz=100, world=str(box_world), start_pose=[0.0, -2.0, 0.0], sensors={},
             estimator={"type": "truth"}, feedback="truth", controller=TRACK,
             reference={"type": "line", "start": [0.0, -2.0], "heading_deg": 0.0, "speed_m_s": 0.3})
    return d


@pytest.mark.parametrize("how", ["command", "state", "collision"])
def test_every_way_a_tick_ends_the_run_reports_it_not_completed(lone, write_scenario, how):
    """A non-finite command (at 0.3 s), a non-finite state (the step after 0.3 s) or a collision that
    stops the run (the east wall's face at x = 5, the body's circle 0.2 m: from x = 4.7 at 0.3 m/s,
    contact after about 0.1 s): the run ends there with completed False, a bool like every other
    run's, in the result and in the stepped simulation."""
    if how == "collision":
        lone.update(start_pose=[4.7, -2.0, 0.0], stop_on_collision=True,
                    reference={"type": "line", "start": [4.7, -2.0], "heading_deg": 0.0, "speed_m_s": 0.3})
    sc = load_scenario(write_scenario(lone))
    if how == "command":
        command = sc.controller.command
        sc.controller.command = lambda b, r, t: command(b, r, t) * (np.nan if t >= 0.3 - 1e-9 else 1.0)
    elif how == "state":
        step = sc.robot.step
        sc.robot.step = lambda x, u, dt, **kw: step(x, u, dt, **kw) * (np.nan if x[0] > 0.09 else 1.0)
    sim = Simulation(sc)
    res = sim.run()
    kinds = [e["kind"] for e in res.log.events]
    assert kinds == (["collision"] if how == "collision" else ["numerical"])
    assert res.completed is False and sim.result().completed is False and sim.done
    assert 0.0 < res.sim_time_s < 0.5



def test_a_plant_that_takes_the_time_gets_each_steps_start_time(lone, write_scenario):
    """A plant with time-windowed disturbances (``step_takes_time``) is handed ``t=`` the start of
    the step it takes: k dt for the step from tick k to k + 1 (100 Hz, 1 s: 100 steps, 0 to 0.99 s),
    and moves exactly as the same plant stepped without the time."""
    sc = load_scenario(write_scenario(lone))
    step, seen = sc.robot.step, []

    def timed_step(x, u, dt, t=None):
        seen.append(t)
        return step(x, u, dt)

    sc.robot.step_takes_time = True
    sc.robot.step = timed_step
    timed = run_loop(sc).log.signals()
    assert seen == [k * 10_000_000 / 1e9 for k in range(100)]      # the integer-nanosecond clock
    plain = run_loop(load_scenario(write_scenario(lone, "plain.yaml"))).log.signals()
    for col in ("true_x", "true_y", "true_phi"):
        np.testing.assert_array_equal(timed[col], plain[col])


class FloorTapSpec(SensorSpec):
    type: Literal["test_tick_truths_floor_tap"]


@register_sensor
class FloorTap(Sensor):
    """Reads the material under the robot that the loop cast for it (-2: none)."""

    type_name = "test_tick_truths_floor_tap"
    spec_model = FloorTapSpec
    unit = "1"
    reads_floor = True

    def _measure(self, truth, world, rng):
        return float(-2 if truth.floor_material is None else truth.floor_material), True, {}


@pytest.fixture(scope="module")
def quadrant_world(tmp_path_factory):
    """A 10 m room (walls x, y = +-5) whose floor is one tile per quadrant: (-, +) "level" with
    its top at z = 0; (+, +) "pit" with its top at z = -1; (+, -) "sunk" at z = -0.5 (exactly
    1 m below the loop's floor ray, cast down from 0.5 m); (-, -) no floor at all."""
    import trimesh

    folder = tmp_path_factory.mktemp("quadrant_world")
    write_room_walls(folder)
    meshes = [{"name": "walls", "file": "walls.ply", "material": "matte"}]
    for name, cx, cy, top in (("level", -2.5, 2.5, 0.0), ("pit", 2.5, 2.5, -1.0), ("sunk", 2.5, -2.5, -0.5)):
        tile = trimesh.creation.box(extents=[5.0, 5.0, 0.1])
        tile.apply_translation([cx, cy, top - 0.05])
        tile.export(folder / f"{name}.ply")
        meshes.append({"name": name, "file": f"{name}.ply", "material": name, "obstacle": False})
    materials = {"matte": {"color": [0.8, 0.8, 0.8]}}
    materials.update({n: {"color": [0.5, 0.5, 0.5], "friction": f} for n, f in (("level", 0.7), ("pit", 0.5),
                                                                                 ("sunk", 0.3))})
    world = {"name": "quadrants", "materials": materials, "meshes": meshes, "start_pose": [0.0, 0.0, 0.0]}
    (folder / "world.yaml").write_text(yaml.safe_dump(world, sort_keys=False))
    return folder / "world.yaml"


@pytest.mark.parametrize("x, y, expect", [(-1.0, 1.0, "level"), (1.0, 1.0, None), (1.0, -1.0, "sunk"),
                                          (-1.0, -1.0, None)])
def test_the_floor_under_the_robot_is_the_tile_within_a_metre_of_the_floor_ray(
        lone, write_scenario, quadrant_world, x, y, expect):
    """The material under (x, y): a tile up to 1 m below the ray's origin (0.5 m) counts, one
    1.5 m below it (a pit) or none at all gives no floor.  The heading (-30 deg) and the mirrored
    point (y, y) lie in other quadrants, so reading the wrong coordinates shows."""
    lone.update(world=str(quadrant_world), start_pose=[x, y, -30.0], duration_s=0.03,
                reference={"type": "line", "start": [x, y], "heading_deg": -30.0, "speed_m_s": 0.0},
                sensors={"floor": {"inline": {"type": "test_tick_truths_floor_tap", "rate_hz": 100.0}}})
    sc = load_scenario(write_scenario(lone))
    got = {float(m.value) for m in run_loop(sc).log.measurements}
    names = sc.world.material_names
    assert got == {-2.0 if expect is None else float(names.index(expect))}


def test_one_batched_cast_gives_each_ray_sensor_its_own_reading(lone, write_scenario, quadrant_world):
    """A sweeping laser (its rays timed over the scan), an IR ranger and a sonar (untimed), and
    the floor ray, all due at the same ticks among a moving cart, go into one cast: each sensor's
    readings equal those of a run with that sensor alone (a second method; each noise stream is
    keyed by the sensor's name, so adding a sensor changes no other sensor's noise)."""
    cart = {"name": "cart", "parts": [{"name": "body", "box": {"size": [0.4, 0.4, 0.5]},
                                      "pose": {"xyz": [0, 0, 0.25]}, "material": "matte"}],
            "reference": {"type": "line", "start": [-2.5, 0.2], "heading_deg": 90.0, "speed_m_s": 0.5}}
    sensors = {"laser": {"spec": str(PROJECT_ROOT / "sensors" / "laser_indoor.yaml"), "mount": {"xyz": [0.1, 0, 0.3]}},
               "ir": {"spec": str(PROJECT_ROOT / "sensors" / "ir_sharp_gp2d12.yaml"),
                      "mount": {"xyz": [0.1, 0, 0.2], "rpy_deg": [0, 0, 120]}},
               "sonar": {"spec": str(PROJECT_ROOT / "sensors" / "sonar_polaroid.yaml"),
                         "mount": {"xyz": [0.1, 0, 0.2], "rpy_deg": [0, 0, 210]}},
               "floor": {"inline": {"type": "test_tick_truths_floor_tap", "rate_hz": 100.0}}}
    for s in sensors.values():
        s["rate_hz"] = 10.0
    # 0.5 m south of the north wall (the IR faces it), 4 m east of the west wall (the sonar faces it)
    lone.update(world=str(quadrant_world), start_pose=[-1.0, 4.5, -30.0], duration_s=0.3, objects=[cart],
                reference={"type": "line", "start": [-1.0, 4.5], "heading_deg": -30.0, "speed_m_s": 0.0})

    def readings(chosen, name):
        data = dict(lone, sensors={n: sensors[n] for n in chosen})
        log = run_loop(load_scenario(write_scenario(data, name))).log
        return {n: [(m.time_s, np.atleast_1d(np.asarray(m.value, dtype=float)).tolist(),
                     np.atleast_1d(np.asarray(m.valid)).tolist())
                    for m in log.measurements if m.sensor == n] for n in chosen}

    together = readings(list(sensors), "all.yaml")
    assert [len(v) for v in together.values()] == [4, 4, 4, 4]
    for n in sensors:
        assert together[n] == readings([n], f"{n}.yaml")[n], n
    assert {v[0] for _, v, _ in together["floor"]} == {1.0}      # "level", the world's second material
    assert all(ok == [True] for _, _, ok in together["ir"]) and all(any(ok) for _, _, ok in together["sonar"])


def test_a_laser_sees_nothing_beyond_its_maximum_range(lone, write_scenario):
    """The box world seen from (0, -2): the nearest surface (the south wall's face at y = -5, or
    the pillar 4.2 m away) is at least 3 m off, so a 2 m laser (no detection limit of its own)
    reads no beam at all, while the same laser with 6 m reads the wall 3 m behind it."""
    laser = {"type": "laser_scanner", "rate_hz": 10, "fov_deg": 360, "resolution_deg": 1.0, "min_range_m": 0.02,
             "max_range_m": 2.0, "noise": []}
    lone.update(duration_s=0.1, sensors={"laser": {"inline": laser, "mount": {"xyz": [0.0, 0, 0.3]}}},
                reference={"type": "line", "start": [0.0, -2.0], "heading_deg": 0.0, "speed_m_s": 0.0})
    short = run_loop(load_scenario(write_scenario(lone))).log.measurements
    assert len(short) == 2 and not any(np.asarray(m.extra["beam_valid"]).any() for m in short)
    lone["sensors"]["laser"]["inline"] = dict(laser, max_range_m=6.0)
    far = run_loop(load_scenario(write_scenario(lone, "far.yaml"))).log.measurements
    valid = np.asarray(far[0].extra["beam_valid"])
    assert valid.any() and np.asarray(far[0].value)[valid].min() == pytest.approx(3.0, abs=0.01)


def test_readings_waiting_for_later_pings_are_logged_in_their_places(tmp_path):
    """Robot A carries two sonars (both wait for B's later pings before they are complete) and a
    gyro (never waits): however long each sonar reading waits, A's log holds its readings in the
    order they were taken - by time, and within a tick non-ray sensors first, then the ray
    sensors in the scenario's order - as a log without waiting would."""
    from test_sonar_later_pings import _sonar, scenario

    data = scenario(3.0, 3.0)
    data["sensors"] = {"sonar": data["sensors"]["sonar"], "sonar2": _sonar(20, detection_range_m=3.0),
                       "gyro": {"spec": str(PROJECT_ROOT / "sensors" / "gyro_mems.yaml")}}
    res = Simulation(_load(tmp_path, data, "two_sonars.yaml")).run()
    order = {"gyro": 0, "sonar": 1, "sonar2": 2}
    got = [(round(m.time_s, 6), order[m.sensor]) for m in res.log.measurements]
    assert got == sorted(got) and len(got) == len(set(got))
    assert [t for t, s in got if s == 2] == [0.0, 0.05, 0.1, 0.15, 0.2]
    assert sum(s == 0 for _, s in got) >= 20
