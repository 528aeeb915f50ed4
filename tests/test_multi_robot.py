"""Multi-robot scenarios: several robots stepped by one tick loop, each seeing the others at
their pose of the tick, colliding with them, and writing its own outputs."""
from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import yaml

from wmr_sense.sim.loop import Simulation
from wmr_sense.sim.run import run_scenario
from wmr_sense.sim.scenario import load_scenario

ROOT = Path(__file__).resolve().parent.parent
LIDAR = {"spec": str(ROOT / "sensors/laser_indoor.yaml"), "mount": {"xyz": [0, 0, 0.1]},
         "overrides": {"noise": [], "mixed_pixels": False, "scan_period_s": 0.0, "detect_range_m": None}}
TRACK = {"type": "lyapunov_tracking", "rate_hz": 20, "K_x": 1.0, "K_phi": 3.0}
ROBOT = str(ROOT / "robots/diff_drive.yaml")     # a circle footprint of radius 0.2 m
SCENARIO = {
    "name": "two_robots", "world": "calibration", "robot": ROBOT, "start_pose": [0.0, 0.0, 0.0],
    "duration_s": 3.0, "seed": 1, "physics_rate_hz": 100, "feedback": "truth", "body_material": "wood",
    "sensors": {"lidar": LIDAR}, "controller": TRACK, "reference": {"type": "line", "speed_m_s": 0.0},
    "robots": {"other": {"robot": ROBOT, "start_pose": [1.0, -2.0, 90.0], "feedback": "truth",
                         "body_material": "wood", "sensors": {"lidar": LIDAR}, "controller": TRACK,
                         "reference": {"type": "line", "start": [1.0, -2.0], "heading_deg": 90.0,
                                       "speed_m_s": 0.5}}},
}


def _load(tmp_path, data, name="two.yaml"):
    p = tmp_path / name
    p.write_text(yaml.safe_dump(data))
    return load_scenario(p)


def _range_to_circle(o, bearings, c, r, core=0.8):
    """Exact distance along planar unit rays from o to a circle (centre c, radius r); inf: miss
    and for the grazing rays passing farther than ``core`` r from the centre (there the facets of
    the tessellated cylinder, within 0.5 mm of the circle, shift the hit by more)."""
    d = np.stack([np.cos(bearings), np.sin(bearings)], axis=1)
    w = np.asarray(c) - o
    tca = d @ w
    d2 = w @ w - tca ** 2
    with np.errstate(invalid="ignore"):
        t = tca - np.sqrt(r * r - d2)
    return np.where((d2 <= (core * r) ** 2) & (t > 0), t, np.inf)


def test_each_robot_sees_the_other_at_its_pose_of_the_tick(tmp_path):
    sc = _load(tmp_path, SCENARIO)
    res = Simulation(sc).run()
    assert res.completed and not res.log.events and not res.others["other"].log.events
    other = res.others["other"].log.signals()
    lidar = sc.sensors["lidar"]
    seen = 0
    for m in res.log.measurements:
        k = int(np.flatnonzero(np.isclose(other["time_s"], m.time_s))[0])
        c = (other["true_x"][k], other["true_y"][k])
        # the other robot's body: its footprint, a cylinder of radius 0.2 m (the cylinder is
        # tessellated: its facets lie up to 0.5 mm inside the circle)
        exact = _range_to_circle(np.zeros(2), lidar.bearings, c, 0.2)
        on = np.isfinite(exact) & (exact < m.value + 0.01)
        if on.any():
            seen += 1
            np.testing.assert_allclose(m.value[on], exact[on], atol=1.5e-3)
    assert seen >= 25
    # and the other robot's laser sees the first one, a standing cylinder at the origin
    for m in res.others["other"].log.measurements:
        k = int(np.flatnonzero(np.isclose(other["time_s"], m.time_s))[0])
        pose = np.array([other["true_x"][k], other["true_y"][k], other["true_phi"][k]])
        exact = _range_to_circle(pose[:2], pose[2] + lidar.bearings, (0.0, 0.0), 0.2)
        on = np.isfinite(exact) & (exact < m.value + 0.01)
        assert on.sum() > 5
        np.testing.assert_allclose(m.value[on], exact[on], atol=1.5e-3)


def test_an_unseen_robot_changes_nothing_of_the_first_robots_run(tmp_path):
    far = copy.deepcopy(SCENARIO)
    far["sensors"] = {"gyro": {"spec": str(ROOT / "sensors/gyro_mems.yaml")}}
    far["robots"]["other"]["sensors"] = {"gyro": {"spec": str(ROOT / "sensors/gyro_mems.yaml")}}
    alone = copy.deepcopy(far)
    for k in ("robots", "body_material"):
        alone.pop(k)
    a = Simulation(_load(tmp_path, far, "far.yaml")).run()
    b = Simulation(_load(tmp_path, alone, "alone.yaml")).run()
    np.testing.assert_array_equal(np.asarray(a.log.rows), np.asarray(b.log.rows))
    va = [m.value for m in a.log.measurements]
    vb = [m.value for m in b.log.measurements]
    assert len(va) == len(vb) and all(np.array_equal(x, y) for x, y in zip(va, vb))
    # the other robot's gyro has its own noise stream
    vo = [m.value for m in a.others["other"].log.measurements]
    assert not all(np.array_equal(x, y) for x, y in zip(va, vo))


def test_robots_collide_with_each_other(tmp_path):
    data = copy.deepcopy(SCENARIO)
    data["duration_s"] = 6.0
    o = data["robots"]["other"]
    o["start_pose"] = [0.0, -2.0, 90.0]
    o["reference"] = {"type": "line", "start": [0.0, -2.0], "heading_deg": 90.0, "speed_m_s": 0.5}
    res = Simulation(_load(tmp_path, data)).run()
    ev = res.others["other"].log.events
    assert len(ev) == 1 and ev[0]["kind"] == "collision" and ev[0]["body"] == "two_robots"
    sig = res.others["other"].log.signals()
    k = int(np.flatnonzero(np.isclose(sig["time_s"], ev[0]["time_s"] - 0.01))[0])
    gap_before = np.hypot(sig["true_x"][k], sig["true_y"][k]) - 0.4     # the two radii
    assert 0.0 < gap_before < 0.5 * 0.01 + 1e-3       # touched within the tick it closed the gap
    assert not res.others["other"].completed
    # the contact is mutual: the standing robot touched the other one in the same tick
    mine = res.log.events
    assert len(mine) == 1 and mine[0]["body"] == "other" and mine[0]["time_s"] == ev[0]["time_s"]
    assert not res.completed


def test_outputs_per_robot(tmp_path):
    sc = _load(tmp_path, SCENARIO)
    out = tmp_path / "out"
    summary = run_scenario(sc, out, plots=False)
    assert set(summary["robots"]) == {"other"}
    assert summary["robots"]["other"]["sensors"]["lidar"]["readings"] == 31
    assert json.loads((out / "summary.json").read_text())["robots"]["other"]["completed"] is True
    import pyarrow.parquet as pq

    sig = pq.read_table(out / "robots" / "other" / "signals.parquet").to_pydict()
    assert abs(sig["true_y"][-1] - (-2.0 + 0.5 * 3.0)) < 0.05
    assert (out / "signals.parquet").exists() and (out / "robots" / "other" / "measurements.parquet").exists()


def test_a_second_robot_needs_a_body(tmp_path):
    import pytest

    from wmr_sense.errors import ConfigError

    data = copy.deepcopy(SCENARIO)
    data["robots"]["other"].pop("body_material")
    with pytest.raises(ConfigError) as err:
        _load(tmp_path, data)
    assert err.value.field == "robots.other.body_material"
    data = copy.deepcopy(SCENARIO)
    data["robots"]["other"]["sensors"] = {"lidar": {**LIDAR, "rate_hz": 33.0}}
    with pytest.raises(ConfigError) as err:
        _load(tmp_path, data)
    assert err.value.field.startswith("robots.other.sensors.lidar")
