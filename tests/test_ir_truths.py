"""IR rangers at the edges of their rules and their measurement models in closed form: the
amplitude gate at exactly min_amplitude, the triangulation table's branch ends and range gate,
R from the phase law and from the table's slope (checked against the spread of readings too),
the mount's lever arm and yaw, reading points on the wall, per-run noise."""
from __future__ import annotations

import math

import numpy as np
import pytest

from wmr_sense.config import load_yaml
from wmr_sense.sensors.base import FailureWindow, MountSpec
from wmr_sense.sensors.ir import SPEED_OF_LIGHT_M_S, reflection_factor
from wmr_sense.sensors.loader import sensor_from_dict
from range_helpers import ROOT, calibration, rng, sensor, truth

QUIET = dict(noise=[], sigma_fraction=0.0)
F_MATTE = reflection_factor(0.7, 0.8)                         # the calibration room's walls


def mounted(preset, xyz=(0.1, 0.05, 0.3), yaw_deg=10.0, failures=None, name="ir", **over):
    data = {**load_yaml(ROOT / "sensors" / f"{preset}.yaml"), **over}
    return sensor_from_dict(name, data, "ir", "", MountSpec(xyz=xyz, rpy_deg=(0.0, 0.0, yaw_deg)), failures)


def crafted(s, pose, distance):
    """The sensor's ray request at ``pose`` and the real cast's hits with the distance set."""
    w = calibration()
    tr = truth(*pose)
    req = s.ray_request(tr, rng())
    hits = w.cast(req.origins, req.directions, req.max_range)
    hits.distance[0] = distance
    return req, hits, tr, w


@pytest.mark.parametrize("preset", ["ir_phase", "ir_sharp_gp2d12"])
def test_mounted_ray_reading_point_name_and_failure_window(preset):
    """Robot at (4.0, 0.5) heading 20 deg, sensor 0.1 m ahead, 0.05 m left, turned 10 deg: the axis
    meets the east wall (x = 5) at 30 deg."""
    over = dict(phase_sigma_rad=0.0) if preset == "ir_phase" else dict(
        response=[[d, v, 0.0] for d, v, _ in sensor(preset).spec.response], min_range_m=0.0)
    s = mounted(preset, failures=[FailureWindow(start_s=1.0, end_s=2.0)], name="front_ir", **QUIET, **over)
    c, si = math.cos(math.radians(20.0)), math.sin(math.radians(20.0))
    pose = (4.3, 0.5, 20.0)
    ox, oy = 4.3 + 0.1 * c - 0.05 * si, 0.5 + 0.1 * si + 0.05 * c
    req = s.ray_request(truth(*pose), rng())
    np.testing.assert_allclose(req.origins, [[ox, oy, 0.3]], atol=1e-12)
    np.testing.assert_allclose(req.directions, [[math.cos(math.radians(30.0)), math.sin(math.radians(30.0)), 0.0]],
                               atol=1e-12)
    assert req.times is None and req.max_range == pytest.approx(1.0 / math.sqrt(s.spec.min_amplitude))
    m = s.measure(truth(*pose), calibration(), rng())
    d = (5.0 - ox) / math.cos(math.radians(30.0))
    assert m.sensor == "front_ir" and m.valid and m.value == pytest.approx(d, abs=2e-5)
    np.testing.assert_allclose(s.reading_points(m, truth(*pose)), [[5.0, oy + (5.0 - ox) * math.tan(math.radians(30.0)),
                                                                    0.3]], atol=3e-5)
    assert m.extra["amplitude"] == pytest.approx(F_MATTE * math.cos(math.radians(30.0)) / d ** 2, rel=1e-5)
    down = s.measure(truth(*pose, t=1.5), calibration(), rng())
    assert not down.valid and s.reading_points(down, truth(*pose)).shape == (0, 3)
    model = s.measurement_model(calibration())
    x = np.array([4.3, 0.5, math.radians(20.0)])
    assert model.h(x)[0] == pytest.approx(d, abs=2e-5)
    dl = np.array([[-0.2, 0.1, 0.05]])                       # the same ray cast from x (+) dl
    x2 = np.array([4.3 + c * -0.2 - si * 0.1, 0.5 + si * -0.2 + c * 0.1, math.radians(20.0) + 0.05])
    assert model.moved(dl).h(x)[0] == pytest.approx(model.h(x2)[0], abs=1e-9)
    assert np.diag(model.R(x))[0] == pytest.approx(s.variance(np.array([model.h(x)[0]]))[0], rel=1e-12)


def test_a_return_of_exactly_min_amplitude_is_kept():
    """Square on at 1 m: A = f exactly; min_amplitude = f keeps it, the next float up loses it."""
    for preset in ("ir_phase", "ir_sharp_gp2d12"):
        over = dict(max_range_m=0.8, min_range_m=0.0) if preset == "ir_sharp_gp2d12" else {}
        for limit, kept in ((F_MATTE, True), (float(np.nextafter(F_MATTE, 1.0)), False)):
            s = sensor(preset, z=0.3, min_amplitude=limit, **QUIET, **over)
            dist = 1.0 if preset == "ir_phase" else 0.5
            req, hits, tr, w = crafted(s, (5.0 - dist, 0.0, 0.0), dist)
            if preset == "ir_sharp_gp2d12":
                s = sensor(preset, z=0.3, min_amplitude=limit * 4.0, **QUIET, **over)    # A = f / 0.25
            value, valid, extra = s.from_hits(req, hits, tr, w, rng())
            assert valid is kept and extra["amplitude"] == pytest.approx(F_MATTE / dist ** 2, rel=1e-15)


def test_triangulation_range_gate_and_branch_ends():
    table = [[d, v, 0.0] for d, v, _ in sensor("ir_sharp_gp2d12").spec.response]
    s = sensor("ir_sharp_gp2d12", z=0.3, response=table, **QUIET)
    for distance, want in ((0.8, 0.8), (0.10, 0.10), (0.55, 0.55)):   # the table's end, min_range_m exactly
        value, valid, extra = s.from_hits(*crafted(s, (5.0 - distance, 0.0, 0.0), distance), rng())
        assert valid and value == pytest.approx(want, abs=1e-12)
    value, valid, _ = s.from_hits(*crafted(s, (4.0, 0.0, 0.0), 0.8 + 1e-9), rng())
    assert not valid and value == 0.8
    assert s.distance_of(np.array([0.42, 2.60, 2.5, 1.3]))[:2].tolist() == [0.8, 0.08]
    assert s.distance_of(2.5) == pytest.approx(0.08 + 0.02 * (2.6 - 2.5) / (2.6 - 2.45), abs=1e-12)
    assert s.distance_of(1.3) == pytest.approx(0.25, abs=1e-12)
    assert np.isnan(s.distance_of(np.array([0.41, 2.61, 0.0, 5.0]))).all()


def test_phase_model_variance_is_the_weakest_return_square_on():
    """sigma_D = lambda / (4 pi) phase_sigma / sqrt(A), A = 0.2 / r^2 (r floored at 1 mm), plus
    the range noise: (sigma_fraction r)^2 + the chain's variance."""
    s = sensor("ir_phase", z=0.3, sigma_fraction=0.01, phase_sigma_rad=0.004)
    lam = SPEED_OF_LIGHT_M_S / 30e6
    r = np.array([1e-4, 0.5, 2.0, 4.9])
    rr = np.maximum(r, 1e-3)
    want = (lam / (4 * math.pi) * 0.004 * rr / math.sqrt(0.2)) ** 2 + (0.01 * r) ** 2 + 0.001 ** 2 / 12
    np.testing.assert_allclose(s.variance(r), want, rtol=1e-12)
    model = s.measurement_model(calibration())
    np.testing.assert_allclose(np.diag(model.R()), s.variance(np.array([4.99])), rtol=1e-12)


def test_triangulation_variance_is_the_voltage_noise_over_the_slope():
    """(sigma_V / |dV/dD|)^2 from the table by hand (segments 0.2-0.3 m, 0.5-0.6 m and 0.7-0.8 m), clipped to
    [min_range_m, max_range_m]; at 0.25 m the spread of 3000 readings agrees."""
    s = sensor("ir_sharp_gp2d12", z=0.3, sigma_fraction=0.0, noise=[{"type": "white", "sigma": 0.002}])
    v25, slope25, frac25 = 1.30, (1.05 - 1.55) / 0.1, 0.0125
    v55, slope55, frac55 = 0.625, (0.57 - 0.68) / 0.1, 0.02
    v75, slope75, frac75 = 0.45, (0.42 - 0.48) / 0.1, 0.0275         # a slope under 1 V/m
    want = [(frac25 * v25 / slope25) ** 2, (frac55 * v55 / slope55) ** 2, (frac75 * v75 / slope75) ** 2]
    np.testing.assert_allclose(s.variance(np.array([0.25, 0.55, 0.75])), np.array(want) + 0.002 ** 2, rtol=1e-6)
    np.testing.assert_allclose(s.variance(np.array([0.02, 3.0])), s.variance(np.array([0.10, 0.80])), rtol=1e-12)
    quiet = sensor("ir_sharp_gp2d12", z=0.3, **QUIET)
    g = rng(12)
    z = np.array([quiet.measure(truth(4.75, 0.0, 0.0), calibration(), g).value for _ in range(3000)])
    assert z.std() == pytest.approx(math.sqrt(quiet.variance(np.array([0.25]))[0]), rel=0.06)
    assert z.mean() == pytest.approx(0.25, abs=3 * z.std() / math.sqrt(3000) + 1e-4)


@pytest.mark.parametrize("preset", ["ir_phase", "ir_sharp_gp2d12"])
def test_a_per_run_bias_is_drawn_at_reset_and_kept(preset):
    over = dict(phase_sigma_rad=0.0) if preset == "ir_phase" else dict(
        response=[[d, v, 0.0] for d, v, _ in sensor(preset).spec.response])
    s = sensor(preset, z=0.3, sigma_fraction=0.0, noise=[{"type": "bias", "sigma": 0.01}], **over)
    tr = truth(4.5, 0.0, 0.0)
    s.reset(rng(1))
    a, b = (s.measure(tr, calibration(), rng(k)).value for k in (2, 3))
    assert a == b and a != pytest.approx(0.5, abs=1e-6)
    s.reset(rng(4))
    assert s.measure(tr, calibration(), rng(2)).value != pytest.approx(a, abs=1e-9)


def test_a_missed_phase_ray_reads_the_phase_of_the_maximum_range():
    """No return: invalid at max range; its phase is that of max_range_m (the noise drawn at
    min_amplitude), so the extras stay numbers."""
    s = sensor("ir_phase", z=0.3, phase_sigma_rad=0.0, **QUIET)
    req, hits, tr, w = crafted(s, (0.0, 0.0, 0.0), math.inf)
    value, valid, extra = s.from_hits(req, hits, tr, w, rng())
    lam = s.spec.wavelength_m
    assert not valid and value == 4.99
    assert extra["phase_rad"] == pytest.approx((4 * math.pi * 4.99 / lam) % (2 * math.pi), rel=1e-12)
