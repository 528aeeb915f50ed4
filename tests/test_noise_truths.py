"""The noise library's pieces against their formulas written out.

Each random piece is replayed with a twin generator of the same seed: the test draws the same
standard normals and uniforms in the documented order and evaluates the piece's formula itself
(value + sigma z, the exact Gauss-Markov discretization, the per-run bias with its random sign,
...), so a sign, a step or an axis wrong shows even where the distribution would not.  Plus the
closed forms the pieces give to the filters (stationary variances, the Gauss-Markov Allan
variance of IEEE Std 952), the documented limits (a zero step, a zero delay, tau = 0) and the
configuration rules (unknown types, field names, spec models in a list).
"""
from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from wmr_sense.errors import ConfigError
from wmr_sense.sensors.noise import (PIECES, NoiseChain, WhiteSpec, gauss_markov_avar, make_noise, make_piece)

V = np.array([1.0, -2.0, 0.5, 3.0])
DTS = [0.0, 0.1, 0.1, 0.02, 0.0, 0.25]           # a zero step first (the exact discretization: no change)


def piece(spec, shape=(4,)):
    return make_noise([spec], shape=shape).pieces[0]


def replay(spec, draw, shape=(4,), value=V, dts=DTS, seed=7):
    """Apply the piece at every dt with one generator; ``draw(h, state, dt, value)`` computes the
    same output from the twin generator ``h``; both must agree and end in the same state."""
    p = piece(spec, shape)
    g, h = np.random.default_rng(seed), np.random.default_rng(seed)
    state = {}
    for dt in dts:
        got = p.apply(value, dt, g)
        want = draw(h, state, dt, np.asarray(value, dtype=float))
        np.testing.assert_allclose(got, want, rtol=1e-13, atol=1e-15)
    assert g.bit_generator.state == h.bit_generator.state          # the same number of draws


def test_white_and_white_density_add_sigma_z():
    replay({"type": "white", "sigma": 0.3}, lambda h, s, dt, v: v + 0.3 * h.standard_normal(4))
    replay({"type": "white_density", "sigma_per_sqrt_s": 0.2},
           lambda h, s, dt, v: v + 0.2 / math.sqrt(dt) * h.standard_normal(4), dts=[0.1, 0.02, 0.25])


@pytest.mark.parametrize("random_sign", [False, True])
def test_bias_is_drawn_once_per_run_with_its_random_sign(random_sign):
    def draw(h, s, dt, v):
        if "b" not in s:
            b = 0.4 + 0.1 * h.standard_normal(4)
            if random_sign:
                b = np.where(h.random(4) < 0.5, -b, b)
            s["b"] = b
        return v + s["b"]
    replay({"type": "bias", "bias": 0.4, "sigma": 0.1, "random_sign": random_sign}, draw)


def test_gauss_markov_is_the_exact_discretization_from_a_stationary_start():
    sigma, tau = 0.05, 3.0

    def draw(h, s, dt, v):
        if "b" not in s:
            s["b"] = sigma * h.standard_normal(4)
        phi = math.exp(-dt / tau)
        s["b"] = phi * s["b"] + sigma * math.sqrt(1.0 - phi * phi) * h.standard_normal(4)
        return v + s["b"]
    replay({"type": "gauss_markov", "sigma": sigma, "tau_s": tau}, draw)


@pytest.mark.parametrize("shape", [(), (4,)])
def test_bias_instability_sums_its_gauss_markov_components(shape):
    spec = {"type": "bias_instability", "instability": 0.01, "tau_min_s": 1.0, "tau_max_s": 100.0}
    p = piece(spec, shape)
    sig, tc = p.sigmas, p.tau_c
    value = V if shape else 0.7

    def draw(h, s, dt, v):
        if "x" not in s:
            s["x"] = sig * h.standard_normal(shape + sig.shape)
        phi = np.exp(-dt / tc)
        s["x"] = phi * s["x"] + sig * np.sqrt(1.0 - phi * phi) * h.standard_normal(shape + sig.shape)
        return v + s["x"].sum(axis=-1)
    replay(spec, draw, shape=shape, value=value)


def test_random_walk_and_scale_factor():
    def walk(h, s, dt, v):
        s["w"] = s.get("w", np.zeros(4)) + 0.3 * math.sqrt(dt) * h.standard_normal(4)
        return v + s["w"]
    replay({"type": "random_walk", "sigma_per_sqrt_s": 0.3}, walk)

    def scale(h, s, dt, v):
        if "k" not in s:
            s["k"] = 0.02 + 0.01 * h.standard_normal(4)
        return v * (1.0 + s["k"])
    replay({"type": "scale_factor", "scale": 0.02, "sigma": 0.01}, scale)


def test_outlier_proportional_and_lookup_table_draws():
    def outlier(h, s, dt, v):
        hit = h.random(4) < 0.5
        return np.where(hit, v + 2.0 * h.standard_normal(4), v)
    replay({"type": "outlier", "probability": 0.5, "sigma": 2.0}, outlier, dts=[0.1] * 8)
    replay({"type": "proportional", "sigma_fraction": 0.1}, lambda h, s, dt, v: v * (1.0 + 0.1 * h.standard_normal(4)))
    table = [[-5.0, 10.0, 0.1], [0.0, 0.0, 0.0], [5.0, 20.0, 0.2]]

    def lut(h, s, dt, v):
        out = np.interp(v, [-5.0, 0.0, 5.0], [10.0, 0.0, 20.0])
        frac = np.interp(v, [-5.0, 0.0, 5.0], [0.1, 0.0, 0.2])
        return out + np.abs(frac * out) * h.standard_normal(4)
    replay({"type": "lookup_table", "table": table}, lut)


def test_a_nan_through_a_lookup_table_stays_a_float_nan():
    p = piece({"type": "lookup_table", "table": [[0.0, 0.0, 0.1], [1.0, 2.0, 0.1]]}, shape=(2,))
    out = p.apply(np.array([np.nan, 0.5]), 0.1, np.random.default_rng(0))
    assert out.dtype == np.float64 and np.isnan(out[0]) and math.isfinite(out[1])


def test_a_zero_delay_passes_the_value_through():
    p = piece({"type": "latency", "delay_s": 0.0}, shape=())
    g = np.random.default_rng(0)
    for k, v in enumerate([1.0, 2.0, 5.0, -1.0]):
        assert p.apply(v, 0.1, g) == v, k
    d = piece({"type": "latency", "delay_s": 0.1}, shape=())      # one sample: the previous value
    outs = [float(d.apply(v, 0.1, g)) for v in [1.0, 2.0, 5.0]]
    assert math.isnan(outs[0]) and outs[1:] == [1.0, 2.0]         # NaN until a value is 0.1 s old


def test_pieces_return_floats_for_integer_values():
    g = np.random.default_rng(0)
    for spec in ({"type": "latency", "delay_s": 0.0}, {"type": "proportional", "sigma_fraction": 0.0}):
        out = piece(spec, shape=()).apply(3, 0.1, g)
        assert np.asarray(out).dtype == np.float64 and out == 3.0, spec
    assert type(NoiseChain([]).apply(3, 0.1, g)) is float
    out = make_noise([{"type": "white", "sigma": 0.1}]).apply(1.5, 0.1, g)
    assert type(out) is float                      # a scalar in, a Python float out
    assert make_noise([{"type": "white", "sigma": 0.1}], shape=(2,)).apply([1.0, 2.0], 0.1, g).shape == (2,)


def test_stationary_variances_the_filters_use():
    chain = make_noise([{"type": "white", "sigma": 0.3}, {"type": "gauss_markov", "sigma": 0.2, "tau_s": 5.0},
                        {"type": "quantization", "resolution": 0.6}])
    assert chain.variance() == pytest.approx(0.09 + 0.04 + 0.36 / 12, rel=1e-15)
    assert chain.pieces[2].variance() == pytest.approx(0.03, rel=1e-15)        # uniform on [-r/2, r/2]: r^2/12
    # pieces without a stationary variance of their own add none
    none = make_noise([{"type": "bias", "bias": 1.0}, {"type": "random_walk", "sigma_per_sqrt_s": 0.1},
                       {"type": "scale_factor", "sigma": 0.1}, {"type": "saturation", "min": -1, "max": 1},
                       {"type": "dropout", "probability": 0.1}, {"type": "latency", "delay_s": 0.1},
                       {"type": "white_density", "sigma_per_sqrt_s": 0.1}])
    assert none.variance() == 0.0


def test_gauss_markov_allan_variance_is_the_ieee_closed_form():
    sigma, tc = 0.02, 4.0
    gm = piece({"type": "gauss_markov", "sigma": sigma, "tau_s": tc})
    taus = np.array([0.1, 1.0, 4.0, 40.0, 400.0])
    want = [2 * sigma ** 2 * tc / t * (1 - tc / (2 * t) * (3 - 4 * math.exp(-t / tc) + math.exp(-2 * t / tc)))
            for t in taus]
    np.testing.assert_allclose(gm.allan_variance(taus), want, rtol=1e-9)
    assert gm.allan_variance(4000.0) == pytest.approx(2 * sigma ** 2 * tc / 4000.0, rel=2e-3)   # white-like tail


def test_gauss_markov_allan_variance_at_zero_averaging_time_is_zero_without_warnings():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        out = gauss_markov_avar(np.array([0.0, 1.0]), 0.1, 2.0)
    assert out[0] == 0.0 and out[1] > 0.0


def test_pieces_keep_their_spec_and_shape():
    specs = {"lookup_table": {"type": "lookup_table", "table": [[0.0, 0.0, 0.0], [1.0, 1.0, 0.0]]},
             "bias_instability": {"type": "bias_instability", "instability": 0.1, "tau_min_s": 1.0, "tau_max_s": 10.0}}
    for name, raw in specs.items():
        chain = make_noise([raw], shape=(3,))
        p = chain.pieces[0]
        assert isinstance(p, PIECES[name]) and p.spec.type == name and p.shape == (3,)


def test_an_unknown_type_is_named_with_every_type_that_builds():
    with pytest.raises(ConfigError) as err:
        make_noise([{"type": "white", "sigma": 0.1}, {"type": "pink", "sigma": 0.1}], file="s.yaml")
    assert err.value.field == "noise[1].type"
    msg = str(err.value)
    assert "'pink'" in msg
    allowed = msg.split("allowed: ")[1].rstrip(")").split(", ")
    assert allowed == sorted(allowed) and set(allowed) == set(PIECES)


def test_errors_name_a_key_as_written_and_a_bare_string_its_index():
    with pytest.raises(ConfigError) as err:
        make_noise([{"type": "white", "sigma": 0.1, "bad-key": 1}], file="s.yaml")
    assert err.value.field == "noise[0].bad-key"
    with pytest.raises(ConfigError) as err:
        make_noise([{"type": "white", "sigma": 0.1}, "white"], file="s.yaml")
    assert err.value.field.startswith("noise[1]")


def test_a_list_may_mix_raw_pieces_and_validated_specs():
    chain = make_noise([{"type": "quantization", "resolution": 0.5}, WhiteSpec(type="white", sigma=0.0)])
    assert [type(p).__name__ for p in chain.pieces] == ["Quantization", "White"]
    assert chain.apply(0.7, 0.1, np.random.default_rng(0)) == 0.5
