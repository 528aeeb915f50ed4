"""Every gyro and range preset reproduces its datasheet: a long static log simulated with the
project's own sensor code, identified by noise-id, against the declared figures in
tests/datasheet_figures.yaml (slow: about 5 minutes on a loaded 2-core machine, half of it the MEMS
gyro's 2 h at 100 Hz through the gyro model).  The gyros' figures are also in docs/sensors.md
(scripts/gyro_allan_plots.py)."""
from __future__ import annotations

import math
import sys

import numpy as np
import pytest

from wmr_sense.config import load_yaml
from wmr_sense.noise_id.allan import identify
from wmr_sense.noise_id.ranges import fit_ranges
from wmr_sense.noise_id.simulate import static_rate_log
from wmr_sense.noise_id.units import DEG
from wmr_sense.sensors.loader import sensor_from_dict

from conftest import ROOT

sys.path.insert(0, str(ROOT / "tests"))
from range_helpers import calibration, rng, sensor, truth  # noqa: E402

pytestmark = pytest.mark.slow
FIGURES = load_yaml(ROOT / "tests" / "datasheet_figures.yaml")
#: gyro preset -> (simulated rate Hz or None for its own, hours).  The MEMS log is 2 h at its 100 Hz.
#: The FOG's flat minimum shows only at taus of hours (its white line N / sqrt(tau) meets 0.664 B at
#: tau = 470 s), beyond the tau_max = 720 s of a 2 h log, so its log is 60 h at 1 Hz: white rate
#: noise of density N and the exact Gauss-Markov steps give the same Allan curve at tau >= 1 s at
#: any rate.
GYRO_LOGS = {"gyro_mems": (None, 2.0), "gyro_fog": (1.0, 60.0)}


def _datasheet_gyro(name):
    """(N, B, K) of the datasheet in rad/sqrt(s), rad/s, rad/s/sqrt(s)."""
    f = FIGURES[name]
    n = f["arw_deg_per_s_per_sqrt_hz"] * DEG if "arw_deg_per_s_per_sqrt_hz" in f else f["arw_deg_per_sqrt_h"] * DEG / 60.0
    return n, f["bias_instability_deg_per_h"] * DEG / 3600.0, f["rrw_deg_per_h_per_sqrt_h"] * DEG / 3600.0 / 60.0


def _gyro_identification(name):
    data = load_yaml(ROOT / "sensors" / f"{name}.yaml")
    rate, hours = GYRO_LOGS[name]
    if rate is not None:
        data["rate_hz"] = rate
    s = sensor_from_dict(name, data, f"{name}.yaml", "")
    _t, x = static_rate_log(s, hours * 3600.0, seed=1)
    return s, identify(x, s.spec.rate_hz)


_CACHE: dict = {}


def _gyro(name):
    if name not in _CACHE:
        _CACHE[name] = _gyro_identification(name)
    return _CACHE[name]


@pytest.mark.parametrize("name", list(GYRO_LOGS))
def test_gyro_preset_declares_its_datasheet_terms(name):
    s = sensor_from_dict(name, load_yaml(ROOT / "sensors" / f"{name}.yaml"), f"{name}.yaml", "")
    n_sheet, b_sheet, k_sheet = _datasheet_gyro(name)
    assert s.spec.arw_rad_per_sqrt_s == pytest.approx(n_sheet, rel=0.01)       # the file converts the sheet
    assert s.spec.bias_instability_rad_s == pytest.approx(b_sheet, rel=0.01)
    assert list(s.spec.bias_instability_tau_s) == FIGURES[name]["flat_tau_s"]
    assert s.spec.rrw_rad_s_per_sqrt_s == pytest.approx(k_sheet, rel=0.01, abs=1e-15)


@pytest.mark.parametrize("name", list(GYRO_LOGS))
def test_gyro_preset_angle_random_walk_is_its_datasheet_N(name):
    _s, idn = _gyro(name)
    n_sheet, _, _ = _datasheet_gyro(name)
    assert idn.terms["N"].value == pytest.approx(n_sheet, rel=0.10)
    assert idn.terms["N"].value == pytest.approx(n_sheet, rel=0.02)             # in fact much closer


@pytest.mark.parametrize("name", list(GYRO_LOGS))
def test_gyro_preset_flat_minimum_reads_its_datasheet_B(name):
    """The datasheet reading, flat minimum / 0.664, finds B.  The minimum of one realization
    scatters: over 8 seeds of the MEMS 2 h log it read 0.87-1.11 B (sd 7 %); the MEMS's white and
    random-walk lines add 4 % at its minimum (tau = sqrt(3) N / K = 190 s)."""
    _s, idn = _gyro(name)
    _, b_sheet, _ = _datasheet_gyro(name)
    assert idn.terms["B"].visible and idn.terms["B"].value == pytest.approx(b_sheet, rel=0.10)


@pytest.mark.parametrize("name", list(GYRO_LOGS))
def test_gyro_preset_fit_of_the_whole_curve_finds_N_and_B(name):
    """The least-squares fit of white + bias instability + random walk to the whole curve weighs
    every tau by its degrees of freedom: N and B within 5 %, and it is the form the spec writer
    picks (a smaller misfit than white + one Gauss-Markov bias)."""
    _s, idn = _gyro(name)
    n_sheet, b_sheet, _ = _datasheet_gyro(name)
    assert idn.flicker.arw == pytest.approx(n_sheet, rel=0.05)
    assert idn.flicker.instability == pytest.approx(b_sheet, rel=0.05)
    assert idn.form == "flicker" and idn.flicker.rms_log < 0.5 * idn.fit.rms_log


# ------------------------------------------------------------------------------ range sensors
DISTANCES = np.linspace(0.5, 4.5, 10)          # the calibration room: a wall 5 m ahead of the origin


def _sheet_sigma(name, d):
    f = FIGURES[name]
    return np.sqrt(f["white_m"] ** 2 + (f["fraction"] * d) ** 2 + f["resolution_m"] ** 2 / 12.0)


@pytest.mark.parametrize("name,half_width_deg,scans", [("laser_indoor", 5.0, 80), ("laser_sick_lms200", 5.0, 160)])
def test_laser_preset_sigma_of_distance_is_its_datasheet(name, half_width_deg, scans):
    """Scans of the wall through the scanner itself; beams within +-5 deg of the axis, each at its
    exact wall distance d / cos(bearing)."""
    world, s = calibration(), sensor(name, z=0.5)
    g = rng(11)
    s.reset(g)
    near = np.abs(s.bearings) <= math.radians(half_width_deg) + 1e-9
    d_all, r_all, v_all = [], [], []
    for d in DISTANCES:
        for k in range(scans):
            m = s.measure(truth(5.0 - d, 0.0, 0.0, t=k / s.spec.rate_hz), world, g)
            d_all.append(np.round(d / np.cos(s.bearings[near]), 9))
            r_all.append(np.asarray(m.value)[near])
            v_all.append(np.asarray(m.extra["beam_valid"])[near])
    d_all, r_all, v_all = map(np.concatenate, (d_all, r_all, v_all))
    rows = fit_ranges(name, np.round(d_all, 1), r_all - d_all + np.round(d_all, 1), v_all)  # pooled per distance
    sheet = _sheet_sigma(name, np.array([r.distance_m for r in rows.rows]))
    assert v_all.mean() == 1.0
    assert np.allclose([r.sigma_m for r in rows.rows], sheet, rtol=0.05)
    assert np.allclose(rows.sigma_at([r.distance_m for r in rows.rows]), sheet, rtol=0.05)
    assert max(abs(r.bias_m) for r in rows.rows) < 3 * max(sheet) / math.sqrt(scans)


#: sonar preset -> (transducer that faces the wall, robot yaw deg, that transducer's x on the body after the
#: turn, time of a slot in which it fires)
SONAR_AIM = {"sonar_polaroid": (0, 0.0, 0.0, 0.0),
             "sonar_ring24": (0, 0.0, 0.2, 0.0),                     # ring radius 0.2 m, transducer 0 at 0 deg
             "sonar_pioneer16": (3, -10.0, 0.166 * math.cos(math.radians(10)) + 0.027 * math.sin(math.radians(10)),
                                 3 / 25.0)}                          # (0.166, 0.027) m at 10 deg, group 3 of 8 at 25 Hz


@pytest.mark.parametrize("name", list(SONAR_AIM))
def test_sonar_preset_sigma_of_distance_is_its_datasheet(name):
    """The sonar's noise-free first echo off the wall (its own cone and echo rules, noise off) is the
    distance; its own range noise (``sensor.core.noise``, what every ping goes through) then has the
    sheet's sigma(d) over 4000 draws a distance."""
    world = calibration()
    beam, yaw, x_body, t_fire = SONAR_AIM[name]
    quiet = sensor(name, z=0.5, sigma_fraction=0.0, noise=[])
    noisy = sensor(name, z=0.5)
    g = rng(12)
    noisy.reset(g)
    n_beams = np.size(quiet.measure(truth(0.0, 0.0, yaw, t=t_fire), world, rng(0)).value)
    d_all, r_all = [], []
    for d in DISTANCES:
        m = quiet.measure(truth(5.0 - d - x_body, 0.0, yaw, t=t_fire), world, rng(0))
        true_r = float(np.atleast_1d(m.value)[beam])
        assert true_r == pytest.approx(d, abs=2e-3)
        rs, ok = np.full(n_beams, true_r), np.ones(n_beams, bool)
        out = np.array([noisy.core.noise.apply(rs, ok, g)[0][beam] for _ in range(4000)])
        d_all.append(np.full(out.size, d))
        r_all.append(out - true_r + d)
    fit = fit_ranges(name, np.concatenate(d_all), np.concatenate(r_all))
    sheet = _sheet_sigma(name, DISTANCES)
    assert np.allclose([r.sigma_m for r in fit.rows], sheet, rtol=0.05)
    assert fit.sigma_fraction == pytest.approx(FIGURES[name]["fraction"], rel=0.05)


def _ir_log(name, distances, n, seed):
    world, s = calibration(), sensor(name, z=0.5)
    g = rng(seed)
    s.reset(g)
    d_all, r_all, v_all, amp = [], [], [], {}
    for d in distances:
        for _ in range(n):
            m = s.measure(truth(5.0 - d, 0.0, 0.0), world, g)
            d_all.append(d)
            r_all.append(m.value)
            v_all.append(m.valid)
        amp[d] = m.extra["amplitude"]
    return s, np.array(d_all), np.array(r_all), np.array(v_all), amp


def test_ir_phase_preset_sigma_of_distance_is_its_phase_noise():
    """sigma(D) = lambda_mod/(4 pi) phase_sigma / sqrt(A) (+ the 1 mm step), A = f / D^2 square on."""
    f = FIGURES["ir_phase"]
    s, d, r, v, amp = _ir_log("ir_phase", DISTANCES, 1500, 13)
    refl = np.array([a * dd ** 2 for dd, a in amp.items()])
    assert np.ptp(refl) < 1e-5 * refl.mean()                   # the return falls as 1/D^2 ...
    assert refl.mean() == pytest.approx(0.2 + 0.8 * 0.7 * (1 - 0.5 * 0.8), rel=1e-5)   # Webots' f of the wall's ir block
    lam = 299_792_458.0 / s.spec.modulation_frequency_hz
    fit = fit_ranges("ir_phase", d, r, v)
    sheet = np.sqrt((lam / (4 * math.pi) * f["phase_sigma_rad"] * DISTANCES / math.sqrt(refl.mean())) ** 2
                    + f["resolution_m"] ** 2 / 12)
    assert np.allclose([row.sigma_m for row in fit.rows], sheet, rtol=0.05)
    assert fit.max_rel_error < 0.05                           # proportional noise: the sigma_fraction piece fits


def test_ir_triangulation_preset_sigma_of_distance_is_its_voltage_noise():
    """sigma(D) = fraction(D) V(D) / |dV/dD| of the response table (linear between its rows)."""
    s, d, r, v, _ = _ir_log("ir_sharp_gp2d12", np.array([0.125, 0.175, 0.225, 0.275, 0.325, 0.375, 0.425, 0.475,
                                                        0.525, 0.575]), 1500, 14)
    table = np.array(load_yaml(ROOT / "sensors" / "ir_sharp_gp2d12.yaml")["response"])
    fit = fit_ranges("ir_sharp_gp2d12", d, r, v)
    for row in fit.rows:
        k = int(np.searchsorted(table[:, 0], row.distance_m)) - 1
        (d0, v0, f0), (d1, v1, f1) = table[k], table[k + 1]
        u = (row.distance_m - d0) / (d1 - d0)
        volts, frac = v0 + u * (v1 - v0), f0 + u * (f1 - f0)
        assert row.sigma_m == pytest.approx(frac * volts / abs((v1 - v0) / (d1 - d0)), rel=0.05), row


@pytest.mark.parametrize("name", ["compass_analog8", "compass_digital"])
def test_compass_preset_noise_and_resolution_are_its_datasheet(name):
    """Readings of the compass itself in the calibration room at 72 headings: noise sigma within 10 %
    and the resolution exact (the digital one's hard-iron residue is the heading-dependent error)."""
    from wmr_sense.noise_id.compass import fit_compass

    world, s = calibration(), sensor(name, z=0.5)
    g = rng(17)
    s.reset(g)
    reading, true = [], []
    for h in np.arange(0.0, 360.0, 5.0):
        for k in range(100):
            reading.append(math.degrees(s.measure(truth(0.0, 0.0, h), world, g).value))
            true.append(h)
    fit = fit_compass(name, np.array(reading), np.array(true))
    f = FIGURES[name]
    assert fit.resolution_deg == pytest.approx(f["resolution_deg"])
    assert fit.noise_sigma_deg == pytest.approx(f["noise_sigma_deg"], rel=0.10)


@pytest.mark.parametrize("name", ["encoders_pioneer", "encoders_umbmark"])
def test_encoder_preset_slip_and_diameters_are_its_figures(name):
    """A 200 m straight drive through the encoders themselves: the slip density within 10 % and each
    wheel's diameter factor (Borenstein's e_d split, mean kept nominal) within 1e-5."""
    from test_noise_id import _drive

    from wmr_sense.noise_id.encoders import fit_wheel

    _t, ticks, travel, robot, s = _drive(name, 400.0, 19)
    f = FIGURES[name]
    ed = f["diameter_ratio"]
    factors = {"right": 2 * ed / (1 + ed), "left": 2 / (1 + ed)}
    for i, w in enumerate(robot.wheel_names):
        fit = fit_wheel(name, w, ticks[:, i], travel[:, i], robot.wheel_radius, f["counts_per_rev"])
        if f["slip_m_per_sqrt_m"]:
            assert fit.slip_m_per_sqrt_m == pytest.approx(f["slip_m_per_sqrt_m"], rel=0.10)
        else:
            assert fit.slip_m_per_sqrt_m < 1e-4 and fit.diameter_factor == pytest.approx(factors[w], abs=1e-5)
