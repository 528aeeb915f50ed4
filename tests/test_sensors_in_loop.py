"""Every issue-3 sensor runs in a scenario: the shipped scenarios, shortened, in the closed loop."""
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from wmr_sense.sim.loop import run_loop
from wmr_sense.sim.scenario import load_scenario

ROOT = Path(__file__).resolve().parent.parent


@pytest.mark.parametrize("name", ["outdoor_campus", "proprioceptive_office"])
def test_every_sensor_delivers_at_its_rate_and_odometry_tracks_the_truth(name):
    path = ROOT / "scenarios" / f"{name}.yaml"
    sc = load_scenario(path, {"duration_s": 3.0})
    result = run_loop(sc)
    ms = result.log.measurements
    mounted = yaml.safe_load(path.read_text())["sensors"]
    for sensor_name, sensor in sc.sensors.items():
        mine = [m for m in ms if m.sensor == sensor_name]
        expected = 3.0 * sensor.rate_hz - (sensor.latency_s * sensor.rate_hz)
        assert len(mine) >= math.floor(expected), (sensor_name, len(mine))
    assert set(mounted) == set(sc.sensors)
    if name == "proprioceptive_office":     # indoors: GPS never has a fix, the hall beacons are seen
        assert not any(m.valid for m in ms if m.sensor == "gps")
        assert all(m.valid for m in ms if m.sensor == "ultrasonic_beacons")
    else:
        assert any(m.valid for m in ms if m.sensor == "dgps")
    sig = result.log.signals()
    err = np.hypot(sig["est_x"] - sig["true_x"], sig["est_y"] - sig["true_y"])
    assert err[-1] < 0.05 and err.max() < 0.05        # 3 s of dead reckoning: centimetres
    assert np.all(np.diff(sig["est_cov_phiphi"]) >= 0)
