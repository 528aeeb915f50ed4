"""Noise identification against closed forms (independent truths), the readers and the command."""
from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import quad

from wmr_sense.errors import ConfigError
from wmr_sense.noise_id.allan import allan_curve, identify
from wmr_sense.sensors.noise import gauss_markov_avar as gm_avar
from wmr_sense.noise_id.ranges import fit_ranges, grid_step
from wmr_sense.noise_id.readers import read_log, sample_times
from wmr_sense.sensors.loader import sensor_from_dict
from wmr_sense.noise_id.simulate import static_rate_log

from types import SimpleNamespace


def run_cli(capsys, *argv):
    from wmr_sense.cli import main

    rc = main([str(a) for a in argv])
    cap = capsys.readouterr()
    return SimpleNamespace(returncode=rc, stdout=cap.out, stderr=cap.err)


def _gm(n, sigma, tau_c, rate, rng):
    """A stationary first-order Gauss-Markov sequence drawn here with numpy (exact AR(1))."""
    a = math.exp(-1.0 / (rate * tau_c))
    w = rng.standard_normal(n) * sigma * math.sqrt(1.0 - a * a)
    from scipy.signal import lfilter
    x, _ = lfilter([1.0], [1.0, -a], w, zi=[a * sigma * rng.standard_normal()])
    return x


def test_white_noise_allan_deviation_is_sigma_over_sqrt_tau_rate():
    rate, sigma = 50.0, 0.02
    x = np.random.default_rng(1).standard_normal(60_000) * sigma
    c = allan_curve(x, rate, 120.0)
    truth = sigma / np.sqrt(c.tau_s * rate)
    inside = (c.lo * 0.97 <= truth) & (truth <= c.hi * 1.03)
    assert inside.mean() > 0.9                     # 68 % intervals, correlated across taus
    assert np.max(np.abs(c.adev / truth - 1.0)[c.tau_s <= 12]) < 0.06
    idn = identify(x, rate)
    assert idn.terms["N"].value == pytest.approx(sigma / math.sqrt(rate), rel=0.02)
    assert idn.terms["N"].lo < sigma / math.sqrt(rate) * 1.01 and idn.terms["N"].hi > sigma / math.sqrt(rate) * 0.99
    assert not idn.terms["K"].visible and not idn.terms["Q"].visible


def test_rate_random_walk_reads_K_at_tau_3s():
    rate, K = 20.0, 1e-3
    rng = np.random.default_rng(2)
    x = np.cumsum(rng.standard_normal(300_000)) * K * math.sqrt(1.0 / rate) + 1e-4 * rng.standard_normal(300_000)
    idn = identify(x, rate)
    assert idn.terms["K"].visible
    assert idn.terms["K"].value == pytest.approx(K, rel=0.15)
    assert idn.fit.rrw == pytest.approx(K, rel=0.15)


def test_angle_quantization_reads_Q():
    """Rate from an angle with iid uniform quantization error e (step q): sigma(tau) = sqrt(3) Q / tau,
    Q = q / sqrt(12) (IEEE Std 952 Annex C)."""
    rate, q = 100.0, 1e-3
    rng = np.random.default_rng(3)
    e = rng.uniform(-q / 2, q / 2, 100_001)
    x = np.diff(e) * rate + 2e-5 * rng.standard_normal(100_000)
    idn = identify(x, rate, tau_max_s=20.0)
    assert idn.terms["Q"].visible
    assert idn.terms["Q"].value == pytest.approx(q / math.sqrt(12.0), rel=0.05)


def test_gauss_markov_closed_form_equals_the_psd_integral():
    """IEEE Std 952 (C.2): AVAR(tau) = 4 int_0^inf S(f) sin^4(pi f tau) / (pi f tau)^2 df with the two-sided rate
    PSD S(f) = 2 s^2 tc / (1 + (2 pi f tc)^2) of a Gauss-Markov process (autocorrelation s^2 e^(-|t|/tc))."""
    s, tc = 0.3, 50.0
    for tau in (1.0, 30.0, 95.0, 400.0, 5000.0):
        f = lambda v: 2 * s * s * tc / (1 + (2 * math.pi * v * tc) ** 2) * math.sin(math.pi * v * tau) ** 4 / (math.pi * v * tau) ** 2
        edges = np.concatenate([[0.0], np.geomspace(1 / tau, 5000 / tau, 60)])
        num = 4 * sum(quad(f, a, b, limit=200)[0] for a, b in zip(edges[:-1], edges[1:]))
        assert gm_avar(tau, s, tc) == pytest.approx(num, rel=2e-3)


@pytest.mark.slow
def test_gauss_markov_peak_and_fit_recover_sigma_and_tau():
    """The Allan deviation of a Gauss-Markov process peaks at 0.618 sigma near tau = 1.89 tau_c
    (literature constant), and the model fit recovers sigma and tau_c."""
    rate, s, tc = 10.0, 1e-3, 20.0
    rng = np.random.default_rng(4)
    x = _gm(1_000_000, s, tc, rate, rng) + 1e-3 * rng.standard_normal(1_000_000)
    idn = identify(x, rate)
    c = idn.curve
    near = (c.tau_s > 20) & (c.tau_s < 80)
    assert np.max(c.adev[near]) == pytest.approx(math.sqrt(0.618 ** 2 * s * s + (1e-3 / math.sqrt(rate)) ** 2 / 38), rel=0.06)
    assert idn.fit.gm_sigma == pytest.approx(s, rel=0.08)
    assert idn.fit.gm_tau_s == pytest.approx(tc, rel=0.15)
    assert idn.fit.arw == pytest.approx(1e-3 / math.sqrt(rate), rel=0.02)


def test_range_fit_recovers_white_fraction_and_resolution():
    rng = np.random.default_rng(5)
    d = np.repeat(np.linspace(0.5, 5.0, 10), 3000)
    w, f, q = 0.004, 0.01, 0.001
    r = np.round((d + w * rng.standard_normal(d.size) + f * d * rng.standard_normal(d.size)) / q) * q
    fit = fit_ranges("x.csv", d, r)
    assert fit.resolution_m == pytest.approx(q)
    assert fit.white_m == pytest.approx(w, rel=0.1)
    assert fit.sigma_fraction == pytest.approx(f, rel=0.05)
    truth = np.sqrt(w * w + (f * np.unique(d)) ** 2 + q * q / 12)
    assert np.allclose([row.sigma_m for row in fit.rows], truth, rtol=0.05)
    assert grid_step(np.array([0.1, 0.2, 0.35])) is None


def test_range_dropout_against_incidence():
    rng = np.random.default_rng(6)
    inc = np.repeat([0.0, 20.0, 40.0], 1000)
    d = np.tile(np.repeat([1.0, 2.0], 500), 3)
    valid = rng.uniform(size=inc.size) > inc / 50.0
    r = np.where(valid, d + 0.01 * rng.standard_normal(d.size), np.nan)
    fit = fit_ranges("x.csv", d, r, valid, inc)
    assert [a for a, _, _ in fit.dropout] == [0.0, 20.0, 40.0]
    assert [p for _, p, _ in fit.dropout] == pytest.approx([0.0, 0.4, 0.8], abs=0.05)


# ------------------------------------------------------------------ readers and the command
def _write_csv(path: Path, header, rows):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)


def _gyro_log(seconds=600.0, rate=10.0, seed=7):
    data = {"type": "gyro", "rate_hz": rate, "arw_rad_per_sqrt_s": 2e-4, "gauss_markov_sigma_rad_s": 1e-4,
            "gauss_markov_tau_s": 10.0}
    return static_rate_log(sensor_from_dict("g", data, "g.yaml", ""), seconds, seed), data


def test_csv_parquet_ros2_bag_and_mcap_read_the_same_samples(tmp_path):
    import pyarrow as pa
    import pyarrow.parquet as pq
    from rosbags.rosbag2 import Writer
    from rosbags.typesys import Stores, get_typestore

    (t, x), _ = _gyro_log(6.0)
    _write_csv(tmp_path / "g.csv", ["time_s", "gyro_z"], [[f"{a:.6f}", f"{b:.17g}"] for a, b in zip(t, x)])
    pq.write_table(pa.table({"t": t, "gyro_z": x}), tmp_path / "g.parquet")
    ts = get_typestore(Stores.ROS2_HUMBLE)
    Imu, Header, Time = ts.types["sensor_msgs/msg/Imu"], ts.types["std_msgs/msg/Header"], ts.types["builtin_interfaces/msg/Time"]
    Q, V = ts.types["geometry_msgs/msg/Quaternion"], ts.types["geometry_msgs/msg/Vector3"]
    from rosbags.rosbag2 import StoragePlugin
    for name, storage in (("bag", StoragePlugin.SQLITE3), ("mcapbag", StoragePlugin.MCAP)):
        with Writer(tmp_path / name, version=8, storage_plugin=storage) as w:
            conn = w.add_connection("/imu", Imu.__msgtype__, typestore=ts)
            for a, b in zip(t + 100.0, x):
                sec = int(a)
                msg = Imu(Header(Time(sec, int(round((a - sec) * 1e9))), "imu"), Q(0.0, 0.0, 0.0, 1.0), np.zeros(9),
                          V(0.0, 0.0, b), np.zeros(9), V(0.0, 0.0, 9.81), np.zeros(9))
                w.write(conn, int(a * 1e9) + 1000, ts.serialize_cdr(msg, Imu.__msgtype__))
    logs = ((tmp_path / "g.csv", "gyro_z"), (tmp_path / "g.parquet", "gyro_z"), (tmp_path / "bag", "angular_velocity.z"),
            (tmp_path / "mcapbag", "angular_velocity.z"), (tmp_path / "mcapbag" / "mcapbag.mcap", "angular_velocity.z"))
    for path, col in logs:
        log = read_log(path)
        assert np.array_equal(log.column(col), x)
        ts_, rate = sample_times(log, None, x.size)
        assert rate == pytest.approx(10.0) and np.allclose(ts_ - ts_[0], t, atol=1e-6)


def test_noise_id_gyro_writes_its_outputs(capsys, tmp_path):
    (t, x), truth = _gyro_log(300.0)
    _write_csv(tmp_path / "g.csv", ["t", "rate"], [[f"{a:.6f}", f"{b:.17g}"] for a, b in zip(t, x)])
    res = run_cli(capsys, "noise-id", tmp_path / "g.csv", "--sensor", "gyro", "--out", tmp_path / "out")
    assert res.returncode == 0, res.stderr
    for f in ("allan.png", "allan.csv", "terms.csv", "gyro.yaml", "summary.json"):
        assert (tmp_path / "out" / f).is_file()
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["terms"]["N"]["value"] == pytest.approx(truth["arw_rad_per_sqrt_s"], rel=0.05)
    assert "N = " in res.stdout and "wrote" in res.stdout
    listed = [ln.strip() for ln in res.stdout.splitlines() if ln.startswith("  ")]
    assert sorted(Path(f).name for f in listed) == sorted(p.name for p in (tmp_path / "out").iterdir()
                                                          if not p.name.startswith("."))
    phases = [ln.split(" ")[1] for ln in res.stderr.splitlines()]   # piped: one line per phase
    assert phases == ["reading", "writing"], res.stderr
    from wmr_sense.sensors.loader import load_sensor_file
    assert load_sensor_file(tmp_path / "out" / "gyro.yaml").spec.rate_hz == pytest.approx(10.0)
    quiet = run_cli(capsys, "noise-id", tmp_path / "g.csv", "--sensor", "gyro", "--out", tmp_path / "out", "--quiet")
    assert quiet.returncode == 0 and quiet.stderr == "" and "wrote" in quiet.stdout


@pytest.mark.slow
def test_noise_id_gyro_writes_plot_table_and_a_spec_that_reproduces_the_log(capsys, tmp_path):
    (t, x), truth = _gyro_log(1800.0)
    _write_csv(tmp_path / "g.csv", ["t", "rate"], [[f"{a:.6f}", f"{b:.17g}"] for a, b in zip(t, x)])
    res = run_cli(capsys, "noise-id", str(tmp_path / "g.csv"), "--sensor", "gyro", "--out", str(tmp_path / "out"))
    assert res.returncode == 0, res.stderr
    out = tmp_path / "out"
    for f in ("allan.png", "allan.csv", "terms.csv", "gyro.yaml", "summary.json"):
        assert (out / f).is_file()
    summary = json.loads((out / "summary.json").read_text())
    assert summary["terms"]["N"]["value"] == pytest.approx(truth["arw_rad_per_sqrt_s"], rel=0.03)
    from wmr_sense.sensors.loader import load_sensor_file
    spec = load_sensor_file(out / "gyro.yaml")
    assert summary["spec_form"] == "gauss_markov"             # one correlation time: the Gauss-Markov form fits best
    assert spec.spec.gauss_markov_sigma_rad_s == pytest.approx(truth["gauss_markov_sigma_rad_s"], rel=0.15)
    assert spec.spec.gauss_markov_tau_s == pytest.approx(truth["gauss_markov_tau_s"], rel=0.3)
    (t2, x2) = static_rate_log(spec, 1800.0, 8)                 # the written spec, through the gyro model
    again = identify(x2, 10.0)
    assert again.terms["N"].value == pytest.approx(summary["terms"]["N"]["value"], rel=0.03)
    assert again.fit.gm_sigma == pytest.approx(spec.spec.gauss_markov_sigma_rad_s, rel=0.15)


_FLICKER_GYRO = {"type": "gyro", "rate_hz": 10.0, "arw_rad_per_sqrt_s": 2e-4, "bias_instability_rad_s": 2e-4,
                 "bias_instability_tau_s": [3.0, 3000.0]}
_FLICKER_CACHE: dict = {}


def _flicker_identification():
    """A 30 min log of white + bias instability (N, B flat over [3, 3000] s) through the gyro
    model, identified; its spec as the spec writer writes it."""
    from wmr_sense.noise_id.spec_writer import gyro_spec

    if not _FLICKER_CACHE:
        _t, x = static_rate_log(sensor_from_dict("g", _FLICKER_GYRO, "g.yaml", ""), 1800.0, 3)
        idn = identify(x, 10.0)
        _FLICKER_CACHE["idn"] = idn
        _FLICKER_CACHE["spec"] = gyro_spec(idn, 10.0, None, "g.csv")
    return _FLICKER_CACHE["idn"], _FLICKER_CACHE["spec"]


def test_a_bias_instability_log_is_identified_and_written_in_the_datasheet_form():
    """The whole-curve fit finds N and B and the spec writer picks the bias-instability form.
    (Over seeds 0-3 the fit read N within 0.7 % and B within 8 %; the -1/2 line's N reads 3-5 %
    high here, the flat floor lifting it at tau = 1 s.)"""
    n, b = _FLICKER_GYRO["arw_rad_per_sqrt_s"], _FLICKER_GYRO["bias_instability_rad_s"]
    idn, (data, text) = _flicker_identification()
    assert idn.form == "flicker"
    assert idn.flicker.arw == pytest.approx(n, rel=0.02)
    assert idn.flicker.instability == pytest.approx(b, rel=0.10)
    assert idn.terms["B"].visible and idn.terms["B"].value == pytest.approx(b, rel=0.15)
    assert "bias_instability_tau_s" in text and "gauss_markov_sigma_rad_s" not in data
    assert data["bias_instability_rad_s"] == pytest.approx(idn.flicker.instability, rel=1e-3)


@pytest.mark.slow
def test_a_bias_instability_log_round_trips_through_the_spec_writer():
    """A log simulated from the written spec is identified with the same figures."""
    b = _FLICKER_GYRO["bias_instability_rad_s"]
    idn, (data, _text) = _flicker_identification()
    again = identify(static_rate_log(sensor_from_dict("w", data, "w.yaml", ""), 1800.0, 4)[1], 10.0)
    assert again.form == "flicker"
    assert again.flicker.arw == pytest.approx(idn.flicker.arw, rel=0.02)
    assert again.flicker.instability == pytest.approx(b, rel=0.10)


def test_noise_id_range_writes_a_spec(capsys, tmp_path):
    rng = np.random.default_rng(9)
    d = np.repeat(np.linspace(0.5, 4.5, 10), 400)
    r = np.round((d + 0.01 * d * rng.standard_normal(d.size)) / 0.001) * 0.001
    _write_csv(tmp_path / "r.csv", ["distance_m", "range_m"], [[f"{a:.3f}", f"{b:.3f}"] for a, b in zip(d, r)])
    res = run_cli(capsys, "noise-id", str(tmp_path / "r.csv"), "--sensor", "sonar", "--out", str(tmp_path / "o"))
    assert res.returncode == 0, res.stderr
    from wmr_sense.sensors.loader import load_sensor_file
    s = load_sensor_file(tmp_path / "o" / "sonar.yaml")
    assert s.spec.sigma_fraction == pytest.approx(0.01, rel=0.1)
    assert (tmp_path / "o" / "ranges.png").is_file()


def _bad_logs(tmp_path):
    rows = [[i * 0.01, 0.001 * ((i * 7919) % 13 - 6)] for i in range(6000)]
    cases = {}
    _write_csv(tmp_path / "ok.csv", ["t", "rate"], rows)
    cases["missing column"] = (tmp_path / "ok.csv", ["--column", "gz"], ":gz: no such column")
    back = [list(r) for r in rows]
    back[100][0] = 0.5
    _write_csv(tmp_path / "back.csv", ["t", "rate"], back)
    cases["non-monotonic"] = (tmp_path / "back.csv", [], ":time: time goes back at row 101: 0.5 s after 0.99 s")
    dup = [list(r) for r in rows]
    dup[200][0] = dup[199][0]
    _write_csv(tmp_path / "dup.csv", ["t", "rate"], dup)
    cases["duplicate"] = (tmp_path / "dup.csv", [], ":time: duplicate time stamp t = 1.99 s at rows 200 and 201")
    gap = [r for i, r in enumerate(rows) if not 3000 <= i < 3050]
    _write_csv(tmp_path / "gap.csv", ["t", "rate"], gap)
    cases["gap"] = (tmp_path / "gap.csv", [], ":time: gap of 0.51 s (51.0 periods) between t = 29.99 s and t = 30.5 s")
    nan = [list(r) for r in rows]
    nan[42][1] = "nan"
    _write_csv(tmp_path / "nan.csv", ["t", "rate"], nan)
    cases["NaN"] = (tmp_path / "nan.csv", [], ":rate: 1 missing or non-finite values (NaN), the first at row 43")
    cases["too short"] = (tmp_path / "ok.csv", ["--tau-max", "10"], ":rate: 60 s of samples is too short for tau up to 10 s")
    _write_csv(tmp_path / "short.csv", ["t", "rate"], rows[:1000])
    cases["shorter than 3 s taus"] = (tmp_path / "short.csv", [], "too short: the Allan curve must reach tau = 3 s")
    cases["rate disagrees"] = (tmp_path / "ok.csv", ["--rate-hz", "200"], ":--rate-hz: 200 Hz disagrees")
    _write_csv(tmp_path / "notime.csv", ["rate"], [[r[1]] for r in rows])
    cases["no time, no rate"] = (tmp_path / "notime.csv", [], ":time: the log has no time column")
    (tmp_path / "empty_bag").mkdir()
    cases["not a bag"] = (tmp_path / "empty_bag", [], ":-: not a readable ROS 2 bag or MCAP file")
    return cases


@pytest.mark.parametrize("case", ["missing column", "non-monotonic", "duplicate", "gap", "NaN", "too short",
                                  "shorter than 3 s taus", "rate disagrees", "no time, no rate", "not a bag"])
def test_bad_logs_give_one_line_exit_2_and_write_nothing(capsys, tmp_path, case):
    path, extra, expected = _bad_logs(tmp_path)[case]
    out = tmp_path / "out"
    res = run_cli(capsys, "noise-id", str(path), "--sensor", "gyro", *extra, "--out", str(out))
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and expected in lines[0], res.stderr
    assert str(path) in lines[0] or lines[0].startswith("error: <command line>")
    assert not out.exists() and not list(tmp_path.glob(".out*"))


def test_range_log_with_nan_in_a_valid_row_is_an_error(capsys, tmp_path):
    _write_csv(tmp_path / "r.csv", ["distance_m", "range_m"], [[1.0, 1.0 + 0.001 * i] for i in range(20)] + [[2.0, "nan"]])
    res = run_cli(capsys, "noise-id", str(tmp_path / "r.csv"), "--sensor", "laser", "--out", str(tmp_path / "o"))
    assert res.returncode == 2 and ":range_m: NaN or missing reading at row 21" in res.stderr
    assert not (tmp_path / "o").exists()


def test_a_folder_not_written_by_wmr_sense_is_not_replaced(capsys, tmp_path):
    (t, x), _ = _gyro_log(60.0)
    _write_csv(tmp_path / "g.csv", ["t", "rate"], [[f"{a:.6f}", f"{b:.17g}"] for a, b in zip(t, x)])
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "keep.txt").write_text("x")
    res = run_cli(capsys, "noise-id", str(tmp_path / "g.csv"), "--sensor", "gyro", "--out", str(tmp_path / "mine"))
    assert res.returncode == 2 and (tmp_path / "mine" / "keep.txt").read_text() == "x"


@pytest.mark.slow
def test_heading_error_of_gyro_only_integration_grows_as_the_closed_forms():
    """The gyro model at rest, its rate integrated: the spread of the heading error over 150 runs
    follows N sqrt(t) (white), N^2 t + 2 s^2 tc^2 (t/tc - 1 + e^(-t/tc)) + (s0 t)^2 with a
    Gauss-Markov and a turn-on bias, and the sum over the bias instability's components plus
    K^2 t^3 / 3 with a rate random walk, inside the 99 % chi-squared band of the spread."""
    from scipy.stats import chi2

    from wmr_sense.noise_id.heading_growth import PointRuns, heading_variance, var_white
    from wmr_sense.rng import component_rng

    base = {"type": "gyro", "rate_hz": 10.0, "arw_rad_per_sqrt_s": 1e-3}
    for extra in ({}, {"gauss_markov_sigma_rad_s": 2e-3, "gauss_markov_tau_s": 5.0, "turn_on_bias_sigma_rad_s": 5e-4},
                  {"bias_instability_rad_s": 2e-3, "bias_instability_tau_s": [0.5, 50.0], "rrw_rad_s_per_sqrt_s": 3e-4}):
        g = sensor_from_dict("g", {**base, **extra}, "g.yaml", "")
        runs = []
        for seed in range(150):
            _t, x = static_rate_log(g, 20.0, seed)
            runs.append(np.concatenate([[0.0], np.cumsum(x[1:]) * 0.1]))   # rectangle rule, from the first reading
        p = PointRuns("", g.spec, np.arange(200) * 0.1, np.array(runs))
        at = [20, 60, 199]
        s = p.mc_sigma()[at]
        truth = np.sqrt(heading_variance(p.time_s[at], g.spec))
        n = len(runs)
        assert np.all(s ** 2 * (n - 1) / truth ** 2 > chi2.ppf(0.005, n - 1)), (s, truth)
        assert np.all(s ** 2 * (n - 1) / truth ** 2 < chi2.ppf(0.995, n - 1)), (s, truth)
        if not extra:
            assert np.allclose(truth, np.sqrt(var_white(p.time_s[at], 1e-3)))


def test_noise_id_compass_recovers_noise_resolution_and_a_disturbance_zone(capsys, tmp_path):
    """Synthetic compass log: headings every 30 deg, 2 deg noise, 5 deg steps, and a zone at (3, 0)
    of 20 deg deflection and radius 2 m on a line of positions (closed form D (1 - (d/r)^2)^2)."""
    rng = np.random.default_rng(15)
    rows = []
    for h in np.arange(0.0, 360.0, 30.0):
        for x in np.linspace(-2.0, 6.0, 80):
            d = abs(x - 3.0)
            defl = 20.0 * (1 - (d / 2.0) ** 2) ** 2 if d < 2.0 else 0.0
            r = np.round((h - defl + 2.0 * rng.standard_normal()) / 5.0) * 5.0
            rows.append([f"{(r + 180) % 360 - 180:.6g}", f"{(h + 180) % 360 - 180:.6g}", f"{x:.6g}", "0"])
    _write_csv(tmp_path / "c.csv", ["heading_deg", "true_heading_deg", "x_m", "y_m"], rows)
    res = run_cli(capsys, "noise-id", tmp_path / "c.csv", "--sensor", "compass", "--zone", "3,0", "--out", tmp_path / "o")
    assert res.returncode == 0, res.stderr
    s = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert s["headline"]["resolution_deg"] == pytest.approx(5.0)
    assert s["zone"]["deflection_deg"] == pytest.approx(20.0, rel=0.05)
    assert s["zone"]["radius_m"] == pytest.approx(2.0, rel=0.05)
    from wmr_sense.sensors.loader import load_sensor_file
    assert load_sensor_file(tmp_path / "o" / "compass.yaml").spec.resolution_deg == pytest.approx(5.0)
    assert (tmp_path / "o" / "compass.png").is_file()


def test_compass_noise_under_coarse_steps_by_maximum_likelihood():
    """45 deg steps over 2 deg noise: the spread of the readings says little, the rounded-normal
    likelihood recovers sigma (every 2.5 deg of heading, 200 readings each)."""
    from wmr_sense.noise_id.compass import fit_compass

    rng = np.random.default_rng(16)
    true = np.repeat(np.arange(0.0, 360.0, 2.5), 200)
    reading = np.round((true + 1.0 + 2.0 * rng.standard_normal(true.size)) / 45.0) * 45.0
    fit = fit_compass("c.csv", reading, true)
    assert fit.resolution_deg == pytest.approx(45.0)
    assert fit.noise_sigma_deg == pytest.approx(2.0, rel=0.08)


def _drive(preset: str, seconds: float, seed: int):
    """A straight drive at 0.5 m/s of the Pioneer through the encoder model itself: (times, ticks,
    true travel per wheel, robot, sensor)."""
    from wmr_sense.robots.loader import load_robot
    from wmr_sense.rng import component_rng
    from wmr_sense.sensors.base import Truth
    from wmr_sense.sensors.loader import load_sensor_file
    from conftest import ROOT

    robot = load_robot(ROOT / "robots" / "pioneer.yaml")
    s = load_sensor_file(ROOT / "sensors" / f"{preset}.yaml")
    g = component_rng(seed, "sensor/encoders")
    s.reset(g)
    r, nw = robot.wheel_radius, len(robot.wheel_names)
    t = np.arange(int(seconds * s.spec.rate_hz)) / s.spec.rate_hz
    ticks, travel = [], []
    for tk in t:
        ang = np.full(nw, 0.5 * tk / r)
        truth = Truth(float(tk), np.array([0.5 * tk, 0.0, 0.0]), np.array([0.5, 0.0, 0.0]), ang, np.full(nw, 0.5 / r), robot)
        ticks.append(s.measure(truth, None, g).value)
        travel.append(ang * r)
    return t, np.array(ticks), np.array(travel), robot, s


@pytest.mark.slow
def test_noise_id_encoders_find_the_slip_and_the_counts_of_a_logged_drive(capsys, tmp_path):
    t, ticks, travel, robot, s = _drive("encoders_pioneer", 200.0, 18)
    names = robot.wheel_names
    _write_csv(tmp_path / "drive.csv", ["time_s"] + [f"ticks_{w}" for w in names] + [f"true_travel_{w}_m" for w in names],
               [[f"{a:.4f}", *map(int, k), *(f"{x:.9f}" for x in tr)] for a, k, tr in zip(t, ticks, travel)])
    res = run_cli(capsys, "noise-id", tmp_path / "drive.csv", "--sensor", "encoders", "--wheel-radius-m",
                  robot.wheel_radius, "--counts-per-rev", 2000, "--out", tmp_path / "o")
    assert res.returncode == 0, res.stderr
    from wmr_sense.sensors.loader import load_sensor_file
    spec = load_sensor_file(tmp_path / "o" / "encoders.yaml").spec
    assert spec.counts_per_rev == 2000
    assert spec.slip_sigma_m_per_sqrt_m == pytest.approx(0.002, rel=0.2)
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    for w in summary["wheels"]:
        assert w["resolution_m"] == pytest.approx(2 * math.pi * robot.wheel_radius / 2000, rel=1e-3)
    res = run_cli(capsys, "noise-id", tmp_path / "drive.csv", "--sensor", "encoders", "--out", tmp_path / "p")
    assert res.returncode == 2 and "--wheel-radius-m: required" in res.stderr and not (tmp_path / "p").exists()
