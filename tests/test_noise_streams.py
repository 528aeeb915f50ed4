"""Per-component noise streams (wmr_sense/rng.py): each sensor draws from a stream keyed by its
*name*, so adding a sensor - even a second one of the same type - changes no other sensor's
noise, and the order the scenario lists its sensors in does not matter either.

The truth is the promise itself, checked on two identical noisy gyros: the readings of one are
bit-identical whether or not its twin is in the scenario, and the twins differ from each other.
"""
import hashlib
import struct

import numpy as np
import pytest

from wmr_sense.rng import RngFactory, component_rng, component_seed
from wmr_sense.sim.loop import run_loop
from wmr_sense.sim.scenario import load_scenario

GYRO = {"type": "gyro", "rate_hz": 50.0, "turn_on_bias_sigma_rad_s": 1e-3, "arw_rad_per_sqrt_s": 1e-3,
        "gauss_markov_sigma_rad_s": 1e-4, "gauss_markov_tau_s": 10.0, "scale_factor_sigma": 0.01}


def _readings(base, write_scenario, names, file):
    data = dict(base, sensors={n: {"inline": dict(GYRO)} for n in names})
    log = run_loop(load_scenario(write_scenario(data, file))).log
    out = {n: [] for n in names}
    for m in log.measurements:
        out[m.sensor].append(m.value)
    return {n: np.array(v, dtype=float) for n, v in out.items()}


def test_a_second_sensor_of_the_same_type_changes_no_other_sensors_noise(default_scenario_data, box_world,
                                                                          write_scenario):
    """Kills: the per-sensor stream keyed by the sensor's type (``sensor/gyro``) instead of its
    name (``sensor/<name>``) in sim/loop.py - the twins would then share, and interleave, one stream."""
    base = dict(default_scenario_data, duration_s=1.0, world=str(box_world), start_pose=[0.0, 0.0, 26.57],
                estimator={"type": "truth"},
                reference={"type": "figure_eight", "center": [0.0, 0.0], "half_length_m": 3.0,
                           "half_width_m": 1.5, "period_s": 60})
    alone = _readings(base, write_scenario, ["gyro_a"], "alone.yaml")
    both = _readings(base, write_scenario, ["gyro_a", "gyro_b"], "both.yaml")
    swapped = _readings(base, write_scenario, ["gyro_b", "gyro_a"], "swapped.yaml")
    assert len(alone["gyro_a"]) == 51
    assert np.array_equal(alone["gyro_a"], both["gyro_a"])
    assert np.array_equal(both["gyro_a"], swapped["gyro_a"]) and np.array_equal(both["gyro_b"], swapped["gyro_b"])
    assert not np.allclose(both["gyro_a"], both["gyro_b"])       # twins, not clones: their own noise


def test_the_stream_recipe_is_pinned():
    """A run's figures are reproducible across versions only while the recipe stays: component
    ``name`` in a run seeded ``seed`` draws from PCG64(SeedSequence([seed, w0, w1, w2, w3])), the
    w the first four little-endian 32-bit words of sha256(name).  Rebuilt here from hashlib and
    struct (kills mutants of the byte slicing and word packing in rng._name_words)."""
    for seed, name in [(0, "sensor/gyro"), (7, "estimator"), (2**40, "sensor/sonar ring ä")]:
        words = struct.unpack("<4I", hashlib.sha256(name.encode("utf-8")).digest()[:16])
        ref = np.random.Generator(np.random.PCG64(np.random.SeedSequence([seed, *words])))
        assert component_seed(seed, name).entropy == [seed, *words]
        assert np.array_equal(component_rng(seed, name).integers(0, 2**63, 8), ref.integers(0, 2**63, 8))
        f = RngFactory(seed)
        assert f.get(name) is f.get(name)


def test_seed_zero_is_a_seed_and_negative_is_refused():
    assert component_seed(0, "x").entropy[0] == 0
    with pytest.raises(ValueError, match="non-negative"):
        component_seed(-1, "x")
