"""The loop's casts: the floor ray only when a due sensor reads the floor (``Sensor.reads_floor``),
and then inside the tick's one batched cast with the ray sensors' rays."""
from __future__ import annotations

from typing import Literal

import numpy as np

from wmr_sense.sensors.base import RayRequest, RaySensor, Sensor, SensorSpec, register_sensor
from wmr_sense.sim.loop import run_loop
from wmr_sense.sim.scenario import load_scenario


class FloorTapSpec(SensorSpec):
    type: Literal["test_floor_tap"]


@register_sensor
class FloorTap(Sensor):
    """Keeps the floor material of every reading."""

    type_name = "test_floor_tap"
    spec_model = FloorTapSpec
    unit = "1"
    reads_floor = True

    def reset(self, rng):
        self.taps = []

    def _measure(self, truth, world, rng):
        self.taps.append(truth.floor_material)
        return 0.0, True, {}


class BlindSpec(SensorSpec):
    type: Literal["test_blind"]


@register_sensor
class Blind(FloorTap):
    """Reads neither rays nor the floor, and records what the truth says of the floor."""

    type_name = "test_blind"
    spec_model = BlindSpec
    reads_floor = False


class FanSpec(SensorSpec):
    type: Literal["test_fan"]


@register_sensor
class Fan(RaySensor):
    """Three horizontal rays at 0.2 m: east, north, west; the reading is their ranges."""

    type_name = "test_fan"
    spec_model = FanSpec
    unit = "m"

    def ray_request(self, truth, rng):
        o = np.array([truth.state[0], truth.state[1], 0.2])
        return RayRequest(o, np.array([[1.0, 0, 0], [0, 1.0, 0], [-1.0, 0, 0]]), 20.0)

    def from_hits(self, request, hits, truth, world, rng):
        return hits.distance.copy(), True, {}


def _scenario(default_scenario_data, box_world, write_scenario, sensors):
    d = dict(default_scenario_data)
    d.update(duration_s=1.0, world=str(box_world), start_pose=[0.0, -2.0, 0.0], feedback="truth",
             estimator={"type": "truth"}, sensors={n: {"inline": {"type": t, "rate_hz": r}} for n, (t, r) in sensors.items()},
             reference={"type": "line", "start": [0.0, -2.0], "heading_deg": 0.0, "speed_m_s": 0.3})
    return load_scenario(write_scenario(d))


def _counting_casts(sc, monkeypatch):
    calls = []
    cast = sc.world.cast

    def counted(origins, directions, max_range=np.inf):
        calls.append(len(np.asarray(directions).reshape(-1, 3)))
        return cast(origins, directions, max_range)

    monkeypatch.setattr(sc.world, "cast", counted)
    return calls


def test_no_floor_ray_without_a_sensor_that_reads_the_floor(default_scenario_data, box_world, write_scenario,
                                                            monkeypatch):
    sc = _scenario(default_scenario_data, box_world, write_scenario, {"blind": ("test_blind", 50.0)})
    calls = _counting_casts(sc, monkeypatch)
    run_loop(sc)
    assert calls == []                                     # nothing due reads rays or the floor
    assert sc.sensors["blind"].taps == [None] * 51


def test_floor_ray_joins_the_ticks_one_cast(default_scenario_data, box_world, write_scenario, monkeypatch):
    sc = _scenario(default_scenario_data, box_world, write_scenario,
                   {"floor": ("test_floor_tap", 10.0), "fan": ("test_fan", 20.0), "blind": ("test_blind", 50.0)})
    calls = _counting_casts(sc, monkeypatch)
    res = run_loop(sc)
    # 1 s: the fan at 21 ticks (3 rays, plus the floor ray on the floor tap's 11), no cast for the rest
    assert sorted(calls) == [3] * 10 + [4] * 11
    floor_id = sc.world.material_names.index("floor")
    assert sc.sensors["floor"].taps == [floor_id] * 11
    fan = [m for m in res.log.measurements if m.sensor == "fan"]
    x = np.array([m.value[0] for m in fan]), np.array([m.value[2] for m in fan])
    truth_x = np.interp([m.time_s for m in fan], res.log.signals()["time_s"], res.log.signals()["true_x"])
    np.testing.assert_allclose(x[0], 5.0 - truth_x, atol=1e-5)   # east wall's inner face at x = 5
    np.testing.assert_allclose(x[1], 5.0 + truth_x, atol=1e-5)   # west wall at x = -5


def test_belief_is_asked_only_on_log_and_control_ticks(default_scenario_data, box_world, write_scenario,
                                                         monkeypatch):
    d = dict(default_scenario_data)
    d.update(duration_s=1.0, world=str(box_world), start_pose=[0.0, -2.0, 0.0], sensors={},
             estimator={"type": "truth"}, log_rate_hz=10, controller={"type": "lyapunov_tracking", "rate_hz": 20},
             reference={"type": "line", "start": [0.0, -2.0], "heading_deg": 0.0, "speed_m_s": 0.3})
    sc = load_scenario(write_scenario(d))
    asked = []
    belief = sc.estimator.belief
    monkeypatch.setattr(sc.estimator, "belief", lambda t: asked.append(round(t, 6)) or belief(t))
    res = run_loop(sc)
    logged = [round(0.1 * i, 6) for i in range(11)]
    commanded = [round(0.05 * i, 6) for i in range(20)]
    assert sorted(asked) == sorted(logged + commanded)        # 100 ticks, 31 questions
    assert len(res.log.rows) == 11
