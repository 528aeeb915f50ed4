"""The bounded-motion collision check skips distance queries only where they cannot answer True:
its answers equal those of a query at every pose, on runs and walks that graze obstacles."""
from __future__ import annotations

import numpy as np
import pytest

from wmr_sense.sim.collision import CollisionCheck
from wmr_sense.sim.loop import Simulation
from wmr_sense.sim.scenario import load_scenario
from wmr_sense.world import World


def _grazing_run(default_scenario_data, box_world, write_scenario, margin_m):
    """A truth-fed circle around the pillar at (2, 2) (radius 0.3) whose inner side passes
    within millimetres of it: the body touches and leaves it again (runs on after contact)."""
    d = dict(default_scenario_data)
    d.update(duration_s=20.0, world=str(box_world), sensors={}, feedback="truth", estimator={"type": "truth"},
             stop_on_collision=False, start_pose=[2.51, 2.0, 90.0],
             reference={"type": "circle", "center": [2.0, 2.0], "radius_m": 0.51, "speed_m_s": 0.4})
    sc = load_scenario(write_scenario(d))
    sim = Simulation(sc)
    if margin_m != "default":
        sim.collision = CollisionCheck(sc.world, sc.robot.footprint, margin_m)
    res = sim.run()
    return [(e["time_s"], e["pose"]) for e in res.log.events if e["kind"] == "collision"], sim.collision.queries, sc


def test_skipping_check_gives_the_events_of_a_query_every_tick(default_scenario_data, box_world, write_scenario):
    skipping, n_skip, sc = _grazing_run(default_scenario_data, box_world, write_scenario, "default")
    every, n_every, _ = _grazing_run(default_scenario_data, box_world, write_scenario, np.inf)
    assert n_every == sc.n_ticks + 1                      # the reference queries every tick
    assert 50 < len(every) < sc.n_ticks // 2              # it grazes: in contact on some ticks only
    assert skipping == every                              # the same ticks, the same poses
    assert n_skip < 0.8 * n_every                         # and it did skip queries


def test_random_walk_along_walls_agrees_with_every_query(box_world):
    """Small random steps and turns of a box body in the corner by the pillar, drifting in and
    out of contact: the skipping check's answer at each pose is the full query's answer."""
    world = World.load(box_world)

    class Box:
        shape, length_m, width_m, height_m, offset_x_m = "box", 0.455, 0.381, 0.25, 0.05

    rng = np.random.default_rng(3)
    skip, ref = CollisionCheck(world, Box), CollisionCheck(world, Box, np.inf)
    pose = np.array([4.6, 3.0, 0.3])
    answers = []
    for k in range(3000):
        pose = pose + rng.normal(0.0, [0.002, 0.004, 0.02])
        pose[0] = 4.6 + 0.2 * np.sin(k / 40.0) + rng.normal(0.0, 0.002)   # to and from the east wall
        pose[1] = np.clip(pose[1], 2.4, 4.9)
        a, b = skip.collides(pose), ref.collides(pose)
        assert a == b, pose
        answers.append(a)
    assert 0.05 < np.mean(answers) < 0.95
    assert skip.queries < ref.queries


@pytest.mark.parametrize("dphi", [np.pi, -np.pi, 2 * np.pi + 0.5])
def test_turns_are_bounded_by_the_probes_lever_arm(box_world, dphi):
    """A turn on the spot far from walls moves the corners by at most arm x |dphi| (angles wrap):
    the check skips it only while that cannot reach the clearance."""
    world = World.load(box_world)

    class Box:
        shape, length_m, width_m, height_m, offset_x_m = "box", 0.455, 0.381, 0.25, 0.0

    check = CollisionCheck(world, Box)
    assert not check.collides([0.0, 0.0, 0.0]) and check.queries == 1
    assert not check.collides([0.0, 0.0, dphi])                  # 4.7 m clear: skipped
    assert check.queries == 1
    near = CollisionCheck(world, Box)
    assert not near.collides([4.7, 0.0, 0.0])                     # corners 7 cm from the wall
    assert near.collides([4.7, 0.0, np.pi / 2 + 0.2]) == CollisionCheck(world, Box, np.inf).collides(
        [4.7, 0.0, np.pi / 2 + 0.2])
    assert near.queries == 2                                     # a quarter turn must be queried
