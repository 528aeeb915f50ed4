"""Sensors no consumer reads are left out of a study's trials, and nothing else changes.

The truth compared against is the full run: the same scenario and seed with every sensor read.
Leaving out the unread sensors must give the same signals, update reports, readings of the
sensors that are read, events and summary metrics, bit for bit."""
from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from study_helpers import InProcessRunner
from wmr_sense.protocols import ReadsSensors
from wmr_sense.sim.loop import run_loop
from wmr_sense.sim.readers import sensors_read
from wmr_sense.sim.run import summarize
from wmr_sense.sim.scenario import load_scenario
from wmr_sense.studies import Store, run_study

ROOT = Path(__file__).resolve().parent.parent


def _measurements(log, names):
    return [(m.time_s, m.sensor, m.valid, repr(m.value)) for m in log.measurements if m.sensor in names]


def _assert_same_run(full, lean, read):
    sig_full, sig_lean = full.log.signals(), lean.log.signals()
    assert list(sig_full) == list(sig_lean)
    for name in sig_full:
        np.testing.assert_array_equal(np.asarray(sig_full[name]), np.asarray(sig_lean[name]), err_msg=name)
        assert np.asarray(sig_full[name]).tobytes() == np.asarray(sig_lean[name]).tobytes(), name
    assert repr(full.log.updates) == repr(lean.log.updates)
    assert _measurements(full.log, read) == _measurements(lean.log, read)
    assert {m.sensor for m in lean.log.measurements} <= set(read)
    assert full.log.events == lean.log.events


def test_the_default_scenario_reads_its_filter_sensors_only():
    sc = load_scenario(ROOT / "scenarios/default.yaml", {"duration_s": 0.1})
    assert sensors_read(sc) == {"encoders", "gyro", "compass", "beacons"}
    # a metric that names a sensor keeps it; a name no sensor has adds nothing
    assert sensors_read(sc, ["sensors.sonar_ring.valid", "sensors.nope.readings", "position_rmse_m"]) \
        == {"encoders", "gyro", "compass", "beacons", "sonar_ring"}


def test_leaving_out_unread_sensors_changes_nothing_else():
    sc = load_scenario(ROOT / "scenarios/default.yaml", {"duration_s": 4.0})
    full = run_loop(sc)
    read = sensors_read(sc)
    lean = run_loop(sc, simulated=read)
    _assert_same_run(full, lean, read)
    assert lean.unsimulated == ("sonar_ring", "laser") and full.unsimulated == ()
    s_full, s_lean = summarize(sc, full), summarize(sc, lean)
    assert s_full["metrics"] == s_lean["metrics"] and s_full["estimation"] == s_lean["estimation"]
    assert s_lean["sensors_not_simulated"] == ["sonar_ring", "laser"] and "sensors_not_simulated" not in s_full
    assert s_lean["sensors"] == {k: v for k, v in s_full["sensors"].items() if k in read}
    assert s_full["sensors"]["sonar_ring"]["readings"] > 0 and s_full["sensors"]["laser"]["readings"] > 0


def test_the_truth_estimator_reads_nothing_and_the_run_is_unchanged():
    sc = load_scenario(ROOT / "scenarios/range_sensors_office.yaml", {"duration_s": 1.0})
    assert sensors_read(sc) == frozenset()
    full, lean = run_loop(sc), run_loop(sc, simulated=sensors_read(sc))
    _assert_same_run(full, lean, frozenset())
    assert lean.log.measurements == [] and len(full.log.measurements) > 0
    assert set(lean.unsimulated) == set(sc.sensors)


def test_a_vision_controller_reads_its_camera():
    # a gyro mounted beside the camera: neither the truth estimator nor the law reads it; the
    # camera is kept because the law reads it
    sc = load_scenario(ROOT / "scenarios/vision_landmark_fov.yaml",
                       {"duration_s": 0.1, "sensors.gyro": {"spec": "sensors/gyro_mems.yaml"}})
    assert set(sc.sensors) == {"cam", "gyro"}
    assert sensors_read(sc) == {"cam"}
    assert not sc.controller.reads("encoders") and sc.estimator.reads("cam") is False


def test_a_steered_filter_reads_every_wheel_encoder_for_the_steering_angle():
    sc = load_scenario(ROOT / "scenarios/book/t6_car_invariant_manifold_ekf.yaml", {"duration_s": 0.1})
    assert sensors_read(sc) == {"encoders", "beacons"}
    est = sc.estimator
    assert est.reads("encoders") and est.reads("beacons")
    # encoders no longer the prediction source
    est.spec = est.spec.model_copy(update={"prediction": est.spec.prediction.model_copy(update={"sensor": "other"})})
    assert est.reads("encoders")                              # still read: its steering angle
    est.robot = SimpleNamespace(steered=False)
    assert not est.reads("encoders")


def test_a_consumer_that_does_not_say_what_it_reads_gets_every_sensor():
    class Plain:            # an estimator plug-in with the Estimator protocol's members only
        uses_truth, gate, events = False, None, ()

    sc = SimpleNamespace(sensors={"a": 1, "b": 2}, others={}, estimator=Plain(), controller=object())
    assert not isinstance(Plain(), ReadsSensors)
    assert sensors_read(sc) == {"a", "b"}
    # several robots: every sensor (their sonars hear each other)
    reader = SimpleNamespace(reads=lambda name: False)
    assert sensors_read(SimpleNamespace(sensors={"a": 1}, others={"r2": None}, estimator=reader,
                                        controller=object())) == {"a"}
    assert sensors_read(SimpleNamespace(sensors={"a": 1}, others={}, estimator=reader,
                                        controller=object())) == frozenset()


@pytest.mark.parametrize("mode", ["skip", "simulate"])
def test_a_study_skips_unread_sensors_unless_told_to_simulate_them(tmp_path, mode):
    import yaml

    study = {"name": "lean", "scenario": str(ROOT / "scenarios/default.yaml"), "seed": 3, "trials_per_point": 2,
             "overrides": {"duration_s": 1.0}, "metrics": ["position_rmse_m", "sensors.laser.valid"],
             "unread_sensors": mode}
    path = tmp_path / "study.yaml"
    path.write_text(yaml.safe_dump(study))
    run_study(path, tmp_path / "out", InProcessRunner(), report=False)
    with Store.read(tmp_path / "out" / "study.sqlite") as store:
        rows = store.trials()
    assert [r["status"] for r in rows] == ["ok", "ok"]
    for r in rows:
        sc = load_scenario(ROOT / "scenarios/default.yaml", {"duration_s": 1.0, "seed": r["seed"]})
        full = summarize(sc, run_loop(sc))
        assert r["metrics"]["position_rmse_m"] == full["metrics"]["position_rmse_m"]
        assert r["metrics"]["sensors.laser.valid"] == full["sensors"]["laser"]["valid"] > 0   # named: simulated
        skipped = r["summary"].get("sensors_not_simulated")
        assert skipped == (["sonar_ring"] if mode == "skip" else None)


def test_compare_rows_are_those_of_runs_of_every_sensor():
    from wmr_sense.studies.comparison import compare_controllers

    law = {"type": "lyapunov_tracking", "rate_hz": 20, "K_x": 1.0, "K_phi": 3.0}
    row = compare_controllers(ROOT / "scenarios/default.yaml", {"C1": law}, overrides={"duration_s": 1.0})[0]
    for feedback in ("truth", "estimate"):
        sc = load_scenario(ROOT / "scenarios/default.yaml", {"duration_s": 1.0, "controller": law, "feedback": feedback})
        signals = run_loop(sc).log.signals()        # every sensor simulated
        for name, column in signals.items():
            assert column.tobytes() == row[f"{feedback}_signals"][name].tobytes(), (feedback, name)
