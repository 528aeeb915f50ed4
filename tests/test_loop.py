"""The closed loop: tick scheduling, latency, failure windows, feedback source, collisions,
determinism.  Test-only sensor and estimator types make every timing observable."""
from __future__ import annotations

from typing import Literal

import numpy as np
import pytest

from wmr_sense.errors import ConfigError
from wmr_sense.estimators.base import Estimator, EstimatorSpec, register_estimator
from wmr_sense.sensors.base import Sensor, SensorSpec, register_sensor
from wmr_sense.belief import Belief
from wmr_sense.sim.collision import footprint_probes
from wmr_sense.sim.loop import run_loop
from wmr_sense.sim.scenario import load_scenario


class ProbeSpec(SensorSpec):
    type: Literal["test_probe"]
    sigma_m: float = 0.0


@register_sensor
class ProbeSensor(Sensor):
    """Reads the true x plus white noise."""

    type_name = "test_probe"
    spec_model = ProbeSpec
    unit = "m"

    def _measure(self, truth, world, rng):
        return float(truth.state[0] + self.spec.sigma_m * rng.standard_normal()), True, {}


class WheelTapSpec(SensorSpec):
    type: Literal["test_wheel_tap"]


@register_sensor
class WheelTap(Sensor):
    """Keeps the true pose and wheel angles of every reading."""

    type_name = "test_wheel_tap"
    spec_model = WheelTapSpec
    unit = "rad"

    def reset(self, rng):
        super().reset(rng)
        self.taps = []

    def _measure(self, truth, world, rng):
        self.taps.append((truth.state[:3].copy(), truth.wheel_angles.copy()))
        return 0.0, True, {}


class RecorderSpec(EstimatorSpec):
    type: Literal["test_recorder"]
    offset_x_m: float = 0.0


@register_estimator
class Recorder(Estimator):
    """Dead-reckons the commanded unicycle input exactly and records every delivery."""

    type_name = "test_recorder"
    spec_model = RecorderSpec

    def __init__(self, spec, robot, sensors, world, initial, *args):
        super().__init__(spec, robot, sensors, world, initial, *args)
        self.state = initial.state.copy()
        self.now = 0.0
        self.deliveries = []

    def predict(self, u, dt, t):
        self.state = self.robot.step(self.state, u, dt)
        self.now = t

    def update(self, m):
        self.deliveries.append((self.now, m.time_s, m.valid))
        return None

    def belief(self, t):
        s = self.state.copy()
        s[0] += self.spec.offset_x_m
        return Belief(t, s, np.eye(3) * 1e-4)


@pytest.fixture
def base(default_scenario_data, box_world):
    d = dict(default_scenario_data)
    d.update(duration_s=2.0, estimator={"type": "test_recorder"}, world=str(box_world), start_pose=[0.0, 0.0, 26.57],
             reference={"type": "figure_eight", "center": [0.0, 0.0], "half_length_m": 3.0, "half_width_m": 1.5,
                        "period_s": 60},
             sensors={"probe": {"inline": {"type": "test_probe", "rate_hz": 10.0, "sigma_m": 0.01}}})
    return d


def test_sensor_rate_is_exact_in_integer_ticks(base, write_scenario):
    res = run_loop(load_scenario(write_scenario(base)))
    times = [m.time_s for m in res.log.measurements]
    assert times == [k / 10 for k in range(21)]   # 0.0, 0.1, ..., 2.0 with no float drift


def test_latency_delays_delivery(base, write_scenario):
    base["sensors"]["probe"]["latency_s"] = 0.05
    sc = load_scenario(write_scenario(base))
    run_loop(sc)
    got = sc.estimator.deliveries
    assert got and all(np.isclose(now - taken, 0.05) for now, taken, _ in got[:-1])


def test_failure_window_gives_invalid_readings(base, write_scenario):
    base["sensors"]["probe"]["failures"] = [{"start_s": 0.5, "end_s": 1.0}]
    res = run_loop(load_scenario(write_scenario(base)))
    for m in res.log.measurements:
        inside = 0.5 <= m.time_s < 1.0
        assert m.valid is (not inside)
        assert np.isnan(m.value) == inside


def test_same_seed_same_run_bit_for_bit(base, write_scenario):
    a = run_loop(load_scenario(write_scenario(base, "a.yaml")))
    b = run_loop(load_scenario(write_scenario(base, "b.yaml")))
    assert np.array_equal([m.value for m in a.log.measurements], [m.value for m in b.log.measurements])
    sa, sb = a.log.signals(), b.log.signals()
    assert all(np.array_equal(sa[k], sb[k]) for k in sa)
    base["seed"] = 2
    c = run_loop(load_scenario(write_scenario(base, "c.yaml")))
    assert not np.array_equal([m.value for m in a.log.measurements], [m.value for m in c.log.measurements])


def test_wheel_angles_turn_with_the_command_that_moves_the_robot(base, write_scenario):
    """Over every physics tick the true wheel angles advance as the pose does (2.41: heading
    change = r (dtheta_R - dtheta_L) / 2a), also on the ticks where the controller has just
    changed the command (the angles once advanced with the previous command's speeds)."""
    base.update(duration_s=3.0, sensors={"tap": {"inline": {"type": "test_wheel_tap", "rate_hz": 100.0}}})
    sc = load_scenario(write_scenario(base))
    run_loop(sc)
    poses, angles = (np.array(v) for v in zip(*sc.sensors["tap"].taps))
    r, a = sc.robot.wheel_radius, sc.robot.half_track
    d_ang = np.diff(angles, axis=0)
    d_phi = np.angle(np.exp(1j * np.diff(poses[:, 2])))
    assert np.abs(sc.robot.wheel_speeds(np.array([1.0, 0.0, 0.0])) - 1.0 / r).max() < 1e-12   # (right, left)
    assert np.abs(np.diff(poses[:, 2])).max() > 1e-3                                          # it turns
    assert np.abs(r * (d_ang[:, 0] - d_ang[:, 1]) / (2 * a) - d_phi).max() < 1e-9


def test_controller_reads_the_belief_unless_feedback_truth(base, write_scenario):
    """An estimate 0.3 m off in x: estimate-fed control carries the offset into the truth,
    truth-fed control does not (the controller never peeks at the truth on its own)."""
    base.update(duration_s=20.0, sensors={})
    base["estimator"] = {"type": "test_recorder", "offset_x_m": 0.3}
    res = run_loop(load_scenario(write_scenario(base, "est.yaml")))
    s = res.log.signals()
    err_est = np.hypot(s["true_x"] - s["ref_x"], s["true_y"] - s["ref_y"])[-40:]
    base["feedback"] = "truth"
    res = run_loop(load_scenario(write_scenario(base, "truth.yaml")))
    s = res.log.signals()
    err_truth = np.hypot(s["true_x"] - s["ref_x"], s["true_y"] - s["ref_y"])[-40:]
    assert np.all(np.abs(err_est - 0.3) < 0.08)
    assert np.all(err_truth < 0.05)


def test_collision_ends_the_run_with_an_event(base, write_scenario):
    # box world: the east wall's inner face is x = 5; drive east from x = 3.5 at 0.5 m/s
    base.update(duration_s=10.0, start_pose=[3.5, -2.0, 0.0], sensors={},
                reference={"type": "line", "start": [3.5, -2.0], "heading_deg": 0.0, "speed_m_s": 0.5})
    res = run_loop(load_scenario(write_scenario(base)))
    kinds = [e["kind"] for e in res.log.events]
    assert kinds == ["collision"] and not res.completed
    x_hit = res.log.events[0]["pose"][0]
    half_length = 0.455 / 2
    assert 5.0 - half_length - 0.015 < x_hit < 5.0 - half_length + 0.006   # one 5 mm step, 1 cm caution
    assert res.sim_time_s < 4.0


def test_start_inside_an_obstacle_is_reported(base, write_scenario):
    base.update(start_pose=[2.0, 2.0, 0.0], sensors={})   # the pillar at (2, 2)
    res = run_loop(load_scenario(write_scenario(base)))
    assert res.log.events[0]["kind"] == "collision" and res.sim_time_s == 0.0


def test_box_footprint_probes_cover_the_corners():
    class FP:
        shape, length_m, width_m, height_m, offset_x_m = "box", 0.455, 0.381, 0.25, 0.0

    pts, r = footprint_probes(FP)
    corner = np.array([0.455 / 2, 0.381 / 2])
    assert np.min(np.hypot(*(pts[:, :2] - corner).T)) <= r + 1e-12


def test_rate_must_divide_the_physics_rate(base, write_scenario):
    base["sensors"]["probe"]["rate_hz"] = 30.0
    with pytest.raises(ConfigError) as e:
        load_scenario(write_scenario(base))
    assert e.value.field == "sensors.probe.rate_hz"


def test_mount_outside_the_body_is_rejected(base, write_scenario):
    base["sensors"]["probe"]["mount"] = {"xyz": [3.0, 0.0, 0.2]}
    with pytest.raises(ConfigError) as e:
        load_scenario(write_scenario(base))
    assert e.value.field == "sensors.probe.mount.xyz"


def test_log_keeps_the_full_pose_covariance(base, write_scenario):
    res = run_loop(load_scenario(write_scenario(base)))
    cov = res.log.pose_covariances()
    assert cov.shape == (41, 3, 3) and np.allclose(cov, np.eye(3) * 1e-4)   # the recorder's belief
