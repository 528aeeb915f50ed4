"""Sonar crosstalk between robots, pings fired after the receiver's own: a receiver that fired at
t_i listens until t_i + W, W = 2 max_range / v_assumed; another robot's ping fired at t_j > t_i
along a direct path of length d arrives at t_j + d / v_true and reads v_assumed (t_j + d / v_true
- t_i) / 2 = (d + v_true (t_j - t_i)) / 2 (at equal temperatures), if that is inside the window
and earlier than the receiver's own first echo.

Two robots face each other on the x axis, their transducers at -d/2 and +d/2; A fires every 50 ms,
B every 40 ms, so B's pings follow A's by 10 ms (A at 0.15, B at 0.16), 20 ms (A at 0.10, B at
0.12) and 30 ms (A at 0.05, B at 0.08), and A's follow B's by 10 ms (B at 0.04, A at 0.05) and
20 ms (B at 0.08, A at 0.10)."""
from __future__ import annotations

import copy

import numpy as np
import pytest
import yaml

from wmr_sense.sensors.sonar import speed_of_sound
from wmr_sense.sim.loop import Simulation
from wmr_sense.sim.scenario import load_scenario

from test_multi_robot import ROBOT, TRACK
from test_sonar_robot_crosstalk import SONAR

STILL = {"type": "line", "speed_m_s": 0.0}
W = 2 * 5.0 / speed_of_sound(293.15)       # A's and B's listening window (max_range 5 m), 29.1 ms: 3 ticks


def _sonar(rate_hz, **fields):
    s = copy.deepcopy(SONAR)
    s["inline"].update(rate_hz=rate_hz, **fields)
    return s


def _robot(x, heading, sonar):
    return {"robot": ROBOT, "start_pose": [x, 0.0, heading], "feedback": "truth", "body_material": "wood",
            "sensors": {"sonar": sonar}, "controller": TRACK,
            "reference": {**STILL, "start": [x, 0.0], "heading_deg": heading}}


def scenario(d, detection_range_m, **fields):
    """A (primary) and B facing each other, transducers d apart (bodies' centres d + 0.4 apart)."""
    x = 0.5 * d + 0.2
    a = _robot(-x, 0.0, _sonar(20, detection_range_m=detection_range_m, **fields))
    b = _robot(x, 180.0, _sonar(25, detection_range_m=detection_range_m, **fields))
    return {"name": "later", "world": "calibration", "duration_s": 0.2, "seed": 1, "physics_rate_hz": 100,
            **a, "robots": {"b": b}}


def _load(tmp_path, data, name):
    p = tmp_path / name
    p.write_text(yaml.safe_dump(data, sort_keys=False))
    return load_scenario(p)


def _run(tmp_path, data, name="x.yaml"):
    sc = _load(tmp_path, data, name)
    return sc, Simulation(sc).run()


def _readings(log):
    return {round(m.time_s, 6): m for m in log.measurements}


def expected(d, dt, sc):
    """v_assumed (arrival - own firing) / 2 for a direct path d, the ping fired dt after the receiver."""
    v = speed_of_sound(sc.world.temperature_K)
    return sc.sensors["sonar"].spec.assumed_speed_m_s * (dt + d / v) / 2


@pytest.mark.parametrize("assumed_K", [293.15, 283.15])
def test_a_later_ping_inside_the_window_is_heard(tmp_path, assumed_K):
    """d = 3 m, detection range 3 m: the own echo off the other body (E = 0.85 / 3^2 < 1 / 3^2) is
    not heard, the direct ping (E = 1 / 1.5^2) is; so every reading is a ping, or none.  With the
    device assuming 283.15 K in the 293.15 K room every reading scales by v_assumed / v_true."""
    d = 3.0
    sc, res = _run(tmp_path, scenario(d, 3.0, assumed_temperature_K=assumed_K))
    assert (sc.sensors["sonar"].core.speed_ratio(sc.world) == 1.0) is (assumed_K == 293.15)
    for log, table in ((res.log, {0.0: 0.0, 0.05: None, 0.10: 0.02, 0.15: 0.01, 0.20: 0.0}),
                       (res.others["b"].log, {0.0: 0.0, 0.04: 0.01, 0.08: 0.02, 0.12: None, 0.16: None, 0.20: 0.0})):
        got = _readings(log)
        assert sorted(got) == sorted(table)
        for t, dt in table.items():
            m = got[t]
            if dt is None:   # 0.05 <- 0.08 (30 ms > W: not heard); 0.12 <- 0.15 (30 ms); 0.16 <- 0.15 (10 ms
                # earlier: v dt > d, passed before B listened) and 0.20 (40 ms)
                assert not m.extra["beam_valid"][0], t
                continue
            assert m.extra["echo_kind"][0] == "robot_crosstalk", t
            np.testing.assert_allclose(float(m.value[0]), expected(d, dt, sc), rtol=0, atol=1e-9)
            np.testing.assert_allclose(m.extra["time_of_flight_s"][0], dt + d / speed_of_sound(293.15), rtol=1e-12)
    assert 0.02 < W < 0.03 and expected(d, 0.02, sc) < 5.0     # the 20 ms ping lands inside A's window


def test_a_later_ping_loses_to_an_earlier_own_echo(tmp_path):
    """d = 4.6 m, detection range 10 m: the own echo off the other robot's body (about d) is heard;
    B's ping 10 ms after A's reads (d + v 0.01) / 2 = 4.0 m and wins, the one 20 ms after would read
    5.7 m and the reading stays at the body, exactly as with B silent."""
    d = 4.6
    data = scenario(d, 10.0)
    sc, res = _run(tmp_path, data)
    silent = copy.deepcopy(data)
    silent["robots"]["b"]["sensors"] = {}
    _, quiet = _run(tmp_path, silent, "silent.yaml")
    got, own = _readings(res.log), _readings(quiet.log)
    wall = float(own[0.10].value[0])
    assert own[0.10].extra["echo_kind"][0] == "direct" and abs(wall - d) < 0.02
    assert expected(d, 0.02, sc) > wall > expected(d, 0.01, sc)
    assert got[0.10].extra["echo_kind"][0] == "direct" and float(got[0.10].value[0]) == wall
    assert got[0.15].extra["echo_kind"][0] == "robot_crosstalk"
    np.testing.assert_allclose(float(got[0.15].value[0]), expected(d, 0.01, sc), rtol=0, atol=1e-9)
    np.testing.assert_allclose(float(got[0.05].value[0]), expected(d, -0.01, sc), rtol=0, atol=1e-9)  # an earlier ping


def _deliveries(sc):
    """Step a run tick by tick; for each reading delivered to the primary's estimator, its time
    stamp and the tick at which it was delivered."""
    sim = Simulation(sc)
    got, update = [], sc.estimator.update
    sc.estimator.update = lambda m: got.append((m.sensor, round(m.time_s, 6), sim._k)) or update(m)
    while not sim.done:
        sim.step(1)
    return got


def test_a_waiting_reading_is_delivered_when_complete(tmp_path):
    """Its time stamp stays the firing time; it reaches the estimator at the start of tick k + 3
    (the first tick at or after the 29 ms window), or at k + 5 with a 50 ms latency; a reading of a
    robot alone is delivered at its own tick."""
    data = scenario(3.0, 3.0)
    got = _deliveries(_load(tmp_path, data, "wait.yaml"))
    assert [(t, k) for _, t, k in got] == [(0.0, 3), (0.05, 8), (0.1, 13), (0.15, 18)]   # 0.20: the run ended
    slow = copy.deepcopy(data)
    slow["sensors"]["sonar"]["latency_s"] = 0.05
    assert [(t, k) for _, t, k in _deliveries(_load(tmp_path, slow, "slow.yaml"))] == [(0.0, 5), (0.05, 10), (0.1, 15),
                                                                                          (0.15, 20)]
    alone = copy.deepcopy(data)
    del alone["robots"]
    assert [(t, k) for _, t, k in _deliveries(_load(tmp_path, alone, "alone.yaml"))] == [
        (0.0, 0), (0.05, 5), (0.1, 10), (0.15, 15), (0.2, 20)]


def test_no_wait_once_the_other_robot_has_stopped(tmp_path):
    """B drives into the east wall and stops (its last tick f); a reading of A fired at k <= f
    is delivered at min(k + 3, f + 1), a later one at its own tick."""
    data = scenario(3.0, 3.0)
    data["duration_s"] = 1.2
    data["robots"]["b"].update(start_pose=[4.4, 0.0, 0.0],
                               reference={"type": "line", "start": [4.4, 0.0], "heading_deg": 0.0, "speed_m_s": 0.5})
    got = _deliveries(_load(tmp_path, data, "stop.yaml"))
    _, res = _run(tmp_path, data, "stop2.yaml")
    (event,) = res.others["b"].log.events
    assert event["kind"] == "collision" and not res.others["b"].completed
    f = round(event["time_s"] / 0.01) - 1           # the contact is found after the plant step of tick f
    ticks = [(round(t / 0.01), k) for _, t, k in got]
    assert ticks == [(k, min(k + 3, f + 1) if k <= f else k) for k, _ in ticks]
    assert any(f - 2 <= k <= f for k, _ in ticks) and any(k > f for k, _ in ticks) and len(ticks) == 25


def test_the_readings_keep_their_place_in_the_log(tmp_path):
    """With a second sensor firing every tick, the log is in firing order, as without waiting."""
    data = scenario(3.0, 3.0)
    data["sensors"]["compass"] = {"inline": {"type": "compass", "rate_hz": 100}}
    _, res = _run(tmp_path, data, "log.yaml")
    times = [m.time_s for m in res.log.measurements]
    assert times == sorted(times) and len(times) == 21 + 5
    names = [m.sensor for m in res.log.measurements if round(m.time_s, 6) == 0.15]
    assert names == ["compass", "sonar"]


def _swap(data):
    """The same robots, the primary and the other exchanged (B steps first)."""
    b = data["robots"]["b"]
    a = {k: data[k] for k in ("robot", "start_pose", "feedback", "body_material", "sensors", "controller",
                              "reference")}
    out = {k: v for k, v in data.items() if k not in a and k != "robots"}
    return {**out, **b, "robots": {"a": a}}


def _table(log):
    return [(m.sensor, m.time_s, m.valid, m.value.tobytes(), tuple(m.extra["echo_kind"])) for m in log.measurements]


@pytest.mark.parametrize("d", [3.0, 4.6])
def test_the_order_the_robots_step_in_does_not_matter(tmp_path, d):
    data = scenario(d, 3.0 if d == 3.0 else 10.0)
    _, one = _run(tmp_path, data, "ab.yaml")
    _, two = _run(tmp_path, _swap(data), "ba.yaml")
    assert _table(one.log) == _table(two.others["a"].log)
    assert _table(one.others["b"].log) == _table(two.log)


def test_three_robots_in_either_order_with_noise(tmp_path):
    """A third robot C behind B (same noise streams by name): swapping B and C in the file gives
    the same readings bit for bit, and the same seed gives the same run; a stepped run equals run()."""
    data = scenario(3.0, 3.0, sigma_fraction=0.01)
    c = copy.deepcopy(data["robots"]["b"])
    c["start_pose"] = [1.7, 0.6, 180.0]
    c["reference"]["start"] = [1.7, 0.6]
    c["sensors"]["sonar"]["inline"]["rate_hz"] = 20
    bc = {**data, "robots": {"b": data["robots"]["b"], "c": c}}
    cb = {**data, "robots": {"c": c, "b": data["robots"]["b"]}}
    _, one = _run(tmp_path, bc, "bc.yaml")
    _, two = _run(tmp_path, cb, "cb.yaml")
    _, again = _run(tmp_path, bc, "bc2.yaml")
    for r in (two, again):
        assert _table(one.log) == _table(r.log)
        for name in ("b", "c"):
            assert _table(one.others[name].log) == _table(r.others[name].log)
    kinds = [k for m in one.log.measurements for k in m.extra["echo_kind"]]
    assert "robot_crosstalk" in kinds
    sim = Simulation(_load(tmp_path, bc, "bc3.yaml"))
    while not sim.done:
        sim.step(3)
    assert _table(sim.log) == _table(one.log)
