"""A loaded scenario run twice gives the same run twice, bit for bit, whatever its estimator.

Building a Simulation resets the sensors, the estimator and the controller; the second run
must not continue from where the first left the filter (its state, covariance, gate counts,
map or odometry accumulators).  The truth compared against is the first run."""
from __future__ import annotations

from pathlib import Path

import pytest

from wmr_sense.sim.loop import Simulation, run_loop
from wmr_sense.sim.run import summarize
from wmr_sense.sim.scenario import load_scenario

ROOT = Path(__file__).resolve().parent.parent

CASES = [
    ("scenarios/default.yaml", None),                                    # EKF with gyro states
    ("scenarios/default.yaml", "estimators/pf_laser_map.yaml"),          # particle filter
    ("scenarios/estimation_campus.yaml", "estimators/ukf_odometry_landmarks.yaml"),
    ("scenarios/estimation_campus.yaml", "estimators/ekf_slam_landmarks.yaml"),   # the map grows
    ("scenarios/book/t4_polar_parking_odometry.yaml", None),             # dead reckoning
]


def _fingerprint(sc, result):
    signals = result.log.signals()
    summary = summarize(sc, result)
    return ({k: signals[k].tobytes() for k in signals}, repr(result.log.updates),
            [(m.time_s, m.sensor, repr(m.value)) for m in result.log.measurements],
            summary["metrics"], repr(summary["estimation"]), summary["events"])


@pytest.mark.parametrize("scenario, estimator", CASES)
def test_a_loaded_scenario_runs_the_same_twice(scenario, estimator):
    overrides = {"duration_s": 1.0, **({"estimator": estimator} if estimator else {})}
    sc = load_scenario(ROOT / scenario, overrides)
    first = _fingerprint(sc, run_loop(sc))
    second = _fingerprint(sc, run_loop(sc))
    assert second == first
    half = Simulation(sc)           # and a run stopped half way leaves nothing behind either
    half.step(50)
    assert _fingerprint(sc, run_loop(sc)) == first
