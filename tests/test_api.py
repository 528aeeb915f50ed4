"""The Python interface exported from ``wmr_sense``: loading by name with overrides, stepping
(a stepped run equals one run bit for bit, against the stored result hashes and a plain run),
the state between steps, the DataFrames (against the Parquet files the command writes) and a
reading without a scenario (against the world's own ray cast)."""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

import test_results_hash as golden
import wmr_sense
from wmr_sense.sim import loop


def _stepped(sc, progress=None):
    """The scenario run in uneven pieces, with every query of the state in between."""
    sim = wmr_sense.Simulation(sc)
    sim.step(0)
    sim.step()
    for n in (1, 7, 13):
        sim.step(n)
        _ = (sim.t, sim.truth, sim.belief, sim.readings, sim.events, sim.signals())
    sim.run(until_s=0.5 * sc.spec.duration_s + 0.0123)
    _ = (sim.truth, sim.belief, sim.readings)
    return sim.run()


def test_stepped_run_matches_the_stored_hash(monkeypatch):
    scenario = "scenarios/default.yaml"
    monkeypatch.setattr(loop, "run_loop", _stepped)
    digest = golden.result_digest(scenario, golden.CASES[scenario])
    assert digest == json.loads(golden.GOLDEN.read_text())[scenario]


def test_stepped_run_equals_a_plain_run(monkeypatch):
    scenario = "scenarios/book/t4_polar_parking_ekf.yaml"
    plain = golden.result_digest(scenario, 1.0)
    monkeypatch.setattr(loop, "run_loop", _stepped)
    assert golden.result_digest(scenario, 1.0) == plain


def test_load_scenario_by_name_with_seed_and_overrides():
    sc = wmr_sense.load_scenario("default", seed=7, duration_s=0.5, controller__K_x=2.5,
                                 sensors__gyro__arw_rad_per_sqrt_s=1e-4, **{"reference.period_s": 30})
    assert (sc.spec.seed, sc.spec.duration_s, sc.spec.controller["K_x"], sc.spec.reference["period_s"]) == \
        (7, 0.5, 2.5, 30)
    assert sc.sensors["gyro"].spec.arw_rad_per_sqrt_s == 1e-4
    with pytest.raises(wmr_sense.ConfigError, match=r"default\.yaml:controller\.K_x"):
        wmr_sense.load_scenario("default", controller__K_x="fast")


def test_state_between_steps_and_the_end():
    sc = wmr_sense.load_scenario("default", duration_s=0.3)
    sim = wmr_sense.Simulation(sc)
    assert sim.t == 0.0 and not sim.readings and not sim.done
    np.testing.assert_array_equal(sim.truth.state, sc.start_state)
    sim.step(10)                                  # 100 Hz: the plant is at 0.1 s
    assert sim.t == pytest.approx(0.1) and sim.truth.t == pytest.approx(0.1)
    assert set(sim.readings) == set(sc.sensors)    # every sensor is due at t = 0
    assert all(isinstance(m, wmr_sense.Measurement) for m in sim.readings.values())
    assert isinstance(sim.belief, wmr_sense.Belief) and sim.belief.cov.shape == (3, 3)
    moved = np.hypot(*(sim.truth.state[:2] - sc.start_state[:2]))
    assert 0.0 < moved < 0.1                      # under the robot's top speed times 0.1 s
    res = sim.run()
    assert sim.done and res.completed and res.sim_time_s == pytest.approx(0.3) and sim.t == pytest.approx(0.3)
    assert sim.run().sim_time_s == res.sim_time_s and sim.step(5).t == pytest.approx(0.3)   # ended: no more ticks
    assert len(sim.signals()) == 0.3 * sc.spec.log_rate_hz + 1


def test_frames_are_the_parquet_tables(tmp_path):
    import pandas as pd

    sc = wmr_sense.load_scenario("default", duration_s=0.5)
    sim = wmr_sense.Simulation(sc)
    res = sim.run()
    res.log.write_parquet(tmp_path, sc.sensors)
    signals, measurements = sim.signals(), sim.measurements()
    pd.testing.assert_frame_equal(signals, pd.read_parquet(tmp_path / "signals.parquet"))
    pd.testing.assert_frame_equal(measurements, pd.read_parquet(tmp_path / "measurements.parquet"))
    units = signals.attrs["units"]
    assert (units["time_s"], units["true_x"], units["est_phi"], units["u_v"], units["u_omega"]) == \
        ("s", "m", "rad", "m/s", "rad/s")
    assert (units["est_cov_xx"], units["est_cov_xphi"], units["est_cov_phiphi"]) == ("m^2", "m rad", "rad^2")
    assert all(units[c] for c in signals.columns)
    gyro = measurements[measurements.sensor == "gyro"]
    assert set(gyro.unit) == {"rad/s"} and len(gyro) == 0.5 * sc.sensors["gyro"].rate_hz + 1
    assert measurements.attrs["sensors"]["gyro"]["unit"] == "rad/s"


def test_sense_without_a_scenario_matches_the_world_cast():
    world = wmr_sense.load_world("office")
    pose = (14.0, 3.75, 0.3)
    laser = wmr_sense.load_sensor("laser_sick_lms200", mount_xyz=(0.0, 0.0, 0.35))
    reading = wmr_sense.sense(world, laser, pose)
    assert reading.unit == "m" and reading.valid and reading.sensor == "laser_sick_lms200"
    # the beam straight ahead against the world's own cast from the sensor's origin
    ranges = np.asarray(reading.value, dtype=float)
    ahead = ranges[len(ranges) // 2]
    origin = [pose[0], pose[1], 0.35]
    hit = world.cast([origin], [[np.cos(pose[2]), np.sin(pose[2]), 0.0]], 100.0)
    sigma = 0.05 + 0.01 * float(hit.distance[0])          # far beyond the device's noise figures
    assert ahead == pytest.approx(float(hit.distance[0]), abs=sigma)
    again = wmr_sense.sense("office", "sensors/laser_sick_lms200.yaml", pose, mount_xyz=(0.0, 0.0, 0.35))
    np.testing.assert_array_equal(np.asarray(again.value), ranges)     # same seed, same stream


def test_import_is_light_and_lists_its_names():
    code = ("import sys, wmr_sense\n"
            "heavy = [m for m in ('open3d', 'numba', 'pandas', 'wmr_sense.sim.loop') if m in sys.modules]\n"
            "print(heavy, sorted(set(wmr_sense.__all__) - set(dir(wmr_sense))))\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert r.stdout.strip() == "[] []"
    with pytest.raises(AttributeError):
        wmr_sense.no_such_name  # noqa: B018


def test_the_public_surface_has_docstrings():
    import inspect

    missing = [n for n in wmr_sense.__all__ if n != "__version__" and not inspect.getdoc(getattr(wmr_sense, n))]
    for cls in (wmr_sense.Simulation, wmr_sense.RunResult):
        missing += [f"{cls.__name__}.{n}" for n, v in vars(cls).items()
                    if not n.startswith("_") and (callable(v) or isinstance(v, property)) and not inspect.getdoc(v)]
    assert not missing
