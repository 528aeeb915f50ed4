"""The vision loop's contract: feature cameras in scenarios, frames handed to the controller after
their latency, vision and control rates apart (book N10), pixel noise (N12), rounding and missed
detections, and the errors a bad feature-camera file gives."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from wmr_sense.errors import ConfigError
from wmr_sense.sim.loop import Simulation, run_loop
from wmr_sense.sim.scenario import load_scenario
from wmr_sense.vision.readout import PixelNoise

ROOT = Path(__file__).resolve().parent.parent
LINE = ROOT / "scenarios" / "vision_line_following.yaml"


def test_pixel_noise_statistics_rounding_and_misses():
    rng = np.random.default_rng(5)
    uv = np.full((20000, 2), 100.25)
    out = PixelNoise(variance_px2=2.0).perturb(uv, rng)
    assert np.var(out - uv) == pytest.approx(2.0, rel=0.03)             # N12: variance 2 px^2
    r = PixelNoise(variance_px2=0.0, round_to_pixel=True).perturb(uv[:3], rng)
    assert np.array_equal(r, np.full((3, 2), 100.0))
    uv[0] = np.nan                                                       # a lost point keeps the others' draws
    a = PixelNoise(variance_px2=2.0).perturb(uv[:5], np.random.default_rng(1))
    b = PixelNoise(variance_px2=2.0).perturb(np.full((5, 2), 100.25), np.random.default_rng(1))
    assert np.isnan(a[0]).all() and np.array_equal(a[1:], b[1:])
    p = PixelNoise(missed_detection_prob=0.3)
    assert np.mean([p.missed(rng) for _ in range(4000)]) == pytest.approx(0.3, abs=0.03)


def test_ground_line_reading_in_a_scenario():
    sc = load_scenario(LINE, {"sensors.down.overrides.noise.variance_px2": 0.0})
    sim = Simulation(sc)
    x, y, phi = -4.0, 0.06, np.radians(12.0)          # the line crosses the whole view
    sim.state[:3] = (x, y, phi)
    truth = sim._make_truth(0.0)
    m = sc.sensors["down"].measure(truth, sc.world, np.random.default_rng(0))
    h = 0.4 - 0.001
    assert m.valid and m.unit == "image feature"
    assert m.value[0] == pytest.approx(-y / h, abs=0.02)                 # rho = mu x distance to the left
    assert m.value[1] == pytest.approx(-phi, abs=0.02)                   # theta: the line's direction
    assert sc.sensors["down"].measurement_model() is None                # nothing for an estimator


def test_frames_reach_the_controller_after_their_latency():
    sc = load_scenario(LINE, {"duration_s": 0.5, "sensors.down.latency_s": 0.1})
    result = run_loop(sc)
    s = result.log.signals()
    t, w = s["time_s"], s["u_omega"]
    assert np.all(w[t < 0.1 - 1e-9] == 0.0)          # no frame yet: the stop command
    assert np.all(w[(t > 0.1 + 1e-9)] != 0.0)
    delivered = [m for m in result.log.measurements if m.time_s + 0.1 <= 0.5 + 1e-9]
    assert sc.controller.frames_seen == len(delivered)


def test_missed_detections_stop_the_robot():
    sc = load_scenario(LINE, {"duration_s": 0.4, "sensors.down.overrides.noise.missed_detection_prob": 1.0})
    result = run_loop(sc)
    s = result.log.signals()
    assert np.all(s["u_v"] == 0.0) and np.all(s["u_omega"] == 0.0)
    assert sc.controller.frames_seen == 0 and sc.controller.frames_missed == len(result.log.measurements)
    assert not any(m.valid for m in result.log.measurements)


def test_visual_and_execution_loops_at_the_book_rates():
    """N10: a 33 ms visual loop and a 7.5 ms execution loop on one integer-tick clock."""
    sc = load_scenario(ROOT / "scenarios" / "vision_omni_servo.yaml")
    period_ns = sc.base_ns
    assert sc.sensor_ticks["omni"] * period_ns == 33_000_000
    assert sc.controller_ticks * period_ns == 7_500_000


def test_runs_are_bit_identical():
    def digest():
        sc = load_scenario(LINE, {"duration_s": 0.6})
        r = run_loop(sc)
        return np.concatenate([np.asarray(m.value, dtype=float) for m in r.log.measurements]), r.log.signals()["u_omega"]

    (a, ua), (b, ub) = digest(), digest()
    assert np.array_equal(a, b) and np.array_equal(ua, ub)


@pytest.mark.parametrize("override, field", [
    ({"sensors.down.overrides.features.kind": "square_corners"}, "sensors.down.overrides"),
    ({"sensors.down.overrides.features.colors": [[0.1, 0.2, 0.3], [0.3, 0.2, 0.1]]}, "sensors.down.overrides"),
    ({"sensors.down.overrides.bearings": {"mode": "analytic"}}, "sensors.down.overrides"),
    ({"controller.camera": ""}, "controller.camera"),
])
def test_bad_feature_camera_entries_name_the_field(override, field):
    with pytest.raises(ConfigError) as err:
        load_scenario(LINE, override)
    assert field in str(err.value)
