"""Rate gyro: each error term against its definition."""
import math

import numpy as np
import pytest

from sensor_helpers import sensor, truth
from wmr_sense.sensors.base import MountSpec

G = {"type": "gyro", "rate_hz": 10.0}


def readings(spec, rates, seed=0, mount=None, dt=0.1):
    gy = sensor({**G, **spec}, mount=mount)
    g = np.random.default_rng(seed)
    gy.reset(g)
    return [gy.measure(truth(t=k * dt, twist=(0, 0, w)), None, g).value for k, w in enumerate(rates)]


def test_ideal_gyro_reads_the_yaw_rate():
    assert readings({}, [0.3, -1.2]) == [0.3, -1.2]


def test_angle_random_walk_rate_noise_and_heading_variance():
    """White rate noise of std arw*sqrt(rate): the integrated heading after T has var arw^2 T."""
    arw = 0.01
    rates = np.array(readings({"arw_rad_per_sqrt_s": arw}, [0.0] * 8000, seed=1))
    assert np.var(rates) == pytest.approx(arw ** 2 * 10.0, rel=0.07)          # 4.5 sigma of chi2(7999)
    heads = [readings({"arw_rad_per_sqrt_s": arw, "output": "rate_and_heading"}, [0.0] * 51, seed=s)[-1][1]
             for s in range(300)]
    assert np.var(heads, ddof=1) == pytest.approx(arw ** 2 * 5.0, rel=0.3)    # chi2(299) ~ 99.99 %


def test_turn_on_bias_is_constant_in_a_run_and_drawn_per_run():
    runs = [readings({"turn_on_bias_sigma_rad_s": 0.02, "bias_rad_s": 0.1}, [0.0] * 3, seed=s) for s in range(800)]
    assert all(r[0] == r[1] == r[2] for r in runs)
    b = np.array([r[0] for r in runs])
    assert abs(b.mean() - 0.1) < 4.5 * 0.02 / math.sqrt(800)
    assert np.std(b, ddof=1) == pytest.approx(0.02, rel=0.12)


def test_gauss_markov_bias():
    """Readings tau apart at rest correlate by exp(-1); stationary std is the Gauss-Markov sigma."""
    tau = 5.0
    pairs = np.array([readings({"gauss_markov_sigma_rad_s": 0.01, "gauss_markov_tau_s": tau}, [0.0, 0.0], seed=s, dt=tau)
                      for s in range(1500)])
    assert np.corrcoef(pairs.T)[0, 1] == pytest.approx(math.exp(-1.0), abs=0.09)   # ~4 sigma
    assert np.std(pairs[:, 0]) == pytest.approx(0.01, rel=0.09)


def test_scale_factor_quantization_saturation():
    assert readings({"scale_factor": 0.02}, [1.0])[0] == pytest.approx(1.02)
    q = readings({"resolution_rad_s": 0.01}, [0.12345])[0]
    assert q == pytest.approx(0.12)
    assert readings({"range_rad_s": 2.0}, [3.0, -5.0]) == [2.0, -2.0]


def test_mount_tilt_projects_the_rate():
    up_side_down = readings({}, [0.5], mount=MountSpec(rpy_deg=(180, 0, 0)))[0]
    tilted = readings({}, [0.5], mount=MountSpec(rpy_deg=(60, 0, 0)))[0]
    assert up_side_down == pytest.approx(-0.5) and tilted == pytest.approx(0.25)


def test_integrated_heading_is_the_rectangle_rule_of_measured_rates():
    out = readings({"output": "rate_and_heading", "scale_factor": 0.1}, [0.2] * 11)
    assert out[-1][1] == pytest.approx(0.22 * 10 * 0.1)


def test_measurement_model():
    gy = sensor({**G, "arw_rad_per_sqrt_s": 0.01, "gauss_markov_sigma_rad_s": 0.002})
    m = gy.measurement_model()
    x = np.array([1.0, 2.0, 0.3, 0.7])
    assert m.h(x) == pytest.approx([0.7])
    assert m.H(x) == pytest.approx(np.array([[0, 0, 0, 1.0]]))
    assert m.R()[0, 0] == pytest.approx(0.01 ** 2 * 10 + 0.002 ** 2)
    flick = sensor({**G, "arw_rad_per_sqrt_s": 0.01, "bias_instability_rad_s": 0.002, "bias_instability_tau_s": [1, 100]})
    from wmr_sense.sensors.noise import flicker_components
    sig, _ = flicker_components(0.002, 1.0, 100.0)
    assert flick.measurement_model().R()[0, 0] == pytest.approx(0.01 ** 2 * 10 + np.sum(sig ** 2))


def test_every_rate_noise_term_is_a_noise_library_piece():
    """The gyro's chain holds one piece per declared term, in the order of the module docstring."""
    gy = sensor({**G, "scale_factor": 0.01, "bias_rad_s": 0.1, "gauss_markov_sigma_rad_s": 1e-3,
                 "bias_instability_rad_s": 1e-4, "bias_instability_tau_s": [1, 100], "rrw_rad_s_per_sqrt_s": 1e-5,
                 "arw_rad_per_sqrt_s": 1e-3, "resolution_rad_s": 1e-4, "range_rad_s": 3.0})
    assert [p.spec.type for p in gy.noise.pieces] == ["scale_factor", "bias", "gauss_markov", "bias_instability",
                                                       "random_walk", "white_density", "quantization", "saturation"]
    assert [p.spec.type for p in sensor(G).noise.pieces] == []


def test_rate_random_walk_heading_variance():
    """A rate random walk of density K: the rate's variance after t is K^2 t (Brownian motion)."""
    k = 0.02
    ends = [readings({"rrw_rad_s_per_sqrt_s": k}, [0.0] * 101, seed=s)[-1] for s in range(600)]
    assert np.var(ends, ddof=1) == pytest.approx(k * k * 101 * 0.1, rel=0.2)     # chi2(599): ~4 sigma


def test_bias_instability_needs_its_flat_range():
    from wmr_sense.errors import ConfigError
    with pytest.raises(ConfigError, match="flat Allan deviation") as err:
        sensor({**G, "bias_instability_rad_s": 1e-4})
    assert err.value.field == "bias_instability_tau_s"
    with pytest.raises(ConfigError, match="max greater than min") as err:
        sensor({**G, "bias_instability_rad_s": 1e-4, "bias_instability_tau_s": [100, 10]})
    assert err.value.field == "bias_instability_tau_s"
    assert sensor({**G, "bias_instability_tau_s": [1, 10]}).noise.pieces == []      # no B: the range is unused
