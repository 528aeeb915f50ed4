"""The controller report: the same scenario, seed and estimator, truth- and estimate-fed."""
import csv
from pathlib import Path

import numpy as np
import pytest

from wmr_sense.studies.comparison import compare_controllers, run_metrics_for, tracking_error, write_report

ROOT = Path(__file__).resolve().parent.parent


def test_metrics_closed_form():
    t = np.linspace(0.0, 2.0, 21)
    err = np.where(t < 1.0, 1.0 - t, 0.0)
    sig = {"time_s": t, "true_x": err, "true_y": 0 * t, "ref_x": 0 * t, "ref_y": 0 * t,
           "u_a": 3.0 + 0 * t, "u_b": 4.0 + 0 * t}
    m = run_metrics_for(sig, converge_m=0.05)
    assert m["final_error_m"] == 0.0
    assert m["rms_error_m"] == pytest.approx(np.sqrt(np.mean(err**2)))
    assert m["converge_time_s"] == pytest.approx(1.0)
    assert m["effort_rms"] == pytest.approx(5.0)


@pytest.mark.slow
def test_parking_laws_truth_vs_odometry(tmp_path):
    rows = compare_controllers(ROOT / "scenarios/book/t4_polar_parking_odometry.yaml",
                               {"polar": {"type": "polar_parking", "rate_hz": 100, "K1": 3, "K2": 6, "q2": 1},
                                "manifold": {"type": "invariant_manifold", "rate_hz": 100, "k1": 2, "k2": 5}},
                               overrides={"duration_s": 6.0})
    assert [r["controller"] for r in rows] == ["polar", "manifold"]
    for r in rows:
        assert r["truth_completed"] and r["estimate_completed"]
        assert r["truth_final_error_m"] < 1e-3
        assert r["estimate_final_error_m"] > r["truth_final_error_m"]   # odometry drift shows
    csv_path, md, png, over_time = write_report(rows, tmp_path)
    assert len(list(csv.DictReader(csv_path.open()))) == 2 and png.stat().st_size > 1000
    assert md.read_text().count("\n") == 4 and over_time.stat().st_size > 1000


def test_cli_compare_controllers(tmp_path, capsys):
    from wmr_sense.cli import main

    rc = main(["compare", str(ROOT / "scenarios/book/t4_polar_parking_odometry.yaml"),
               "--controllers", str(ROOT / "scenarios/book/compare/parking.yaml"), "--duration", "1",
               "--out", str(tmp_path / "cmp")])
    assert rc == 0
    out = capsys.readouterr().out
    assert "polar_C4" in out and "invariant_manifold_C13" in out
    point_row = next(line for line in out.splitlines() if line.startswith("tracked point"))
    assert point_row.split()[2:] == ["Q", "Q"]         # both parking laws steer the axle midpoint
    for name in ("comparison.csv", "comparison.md", "comparison.png", "comparison_errors.png"):
        assert (tmp_path / "cmp" / name).exists()
    bad = tmp_path / "bad.yaml"
    bad.write_text("polar: 3\n")
    assert main(["compare", str(ROOT / "scenarios/book/t4_polar_parking.yaml"), "--controllers", str(bad)]) == 2


def test_compare_own_controller_truth_vs_estimate(tmp_path, capsys):
    """The default scenario: the same seed truth-fed and estimate-fed; truth-fed control tracks
    at least as well, and the estimate-fed run's estimation error is the EKF's."""
    from wmr_sense.cli import main

    assert main(["compare", str(ROOT / "scenarios/default.yaml"), "--duration", "4", "--out", str(tmp_path / "c")]) == 0
    out = capsys.readouterr().out
    assert "lyapunov_tracking" in out and "degradation" in out
    text = (tmp_path / "c" / "comparison.md").read_text()
    assert text.startswith("| controller |") and "lyapunov_tracking" in text
    rows = list(csv.DictReader((tmp_path / "c" / "comparison.csv").open()))
    assert len(rows) == 1
    r = rows[0]
    assert 0.0 < float(r["estimate_estimation_rmse_m"]) < 0.1
    assert float(r["truth_rms_error_m"]) <= float(r["estimate_rms_error_m"]) + 0.02


POINT_LAWS = [  # (controller, robot, distance of C ahead of Q on the body axis with zero steering)
    ({"type": "point_linearization", "c_m": 0.2}, "diff_drive", 0.2, "C, 0.2 m ahead"),
    ({"type": "lyapunov_robust", "c_m": 0.3}, "dynamic_diff_drive", 0.3, "C, 0.3 m ahead"),
    ({"type": "car_point_linearization", "L_m": 0.3}, "rear_car", 0.5 + 0.3, "C, 0.3 m beyond the front wheel"),
    ({"type": "lyapunov_tracking"}, "diff_drive", 0.0, "Q")]


@pytest.mark.parametrize("spec, robot, ahead, label", POINT_LAWS, ids=[p[0]["type"] for p in POINT_LAWS])
def test_each_law_is_measured_at_the_point_it_tracks(spec, robot, ahead, label):
    """Closed form: Q moves along x with a constant heading offset phi0 (steering 0), the
    reference is the path of the law's point for heading 0, (t + d, 0).  Q is off by d; the
    point, Q + d (cos phi0, sin phi0), by d |(cos phi0 - 1, sin phi0)| = 2 d sin(phi0 / 2)."""
    import control_helpers
    from wmr_sense.control.base import make_controller

    rob = getattr(control_helpers, robot)()
    ctl = make_controller(spec, rob, "<test>")
    d, phi0 = (ahead, 0.3) if ahead else (0.2, 0.3)
    t = np.linspace(0.0, 2.0, 21)
    sig = {"time_s": t, "ref_x": t + d, "ref_y": 0 * t, "u_a": 0 * t}
    sig.update({f"true_{n}": 0 * t for n in rob.state_names})
    sig.update(true_x=t, true_phi=phi0 + 0 * t)
    err = tracking_error(sig, ctl.tracked_point, rob.state_names)
    assert ctl.tracked_point_label == label
    assert err == pytest.approx(2 * d * np.sin(phi0 / 2) if ahead else d + 0 * t)
    assert tracking_error(sig) == pytest.approx(d + 0 * t)                       # Q
    assert run_metrics_for(sig, 0.05, err)["rms_error_m"] == pytest.approx(err[0])


def test_compare_table_measures_c3_at_point_c(tmp_path):
    """C3 truth-fed: point C converges (x~' + K x~ = 0) while Q stays off the C path."""
    rows = compare_controllers(ROOT / "scenarios/controllers/c3_point_linearization.yaml",
                               {"C3": {"type": "point_linearization", "rate_hz": 50, "c_m": 0.2}},
                               overrides={"duration_s": 8.0})
    r = rows[0]
    assert r["point"] == "C, 0.2 m ahead"
    q_err = tracking_error(r["truth_signals"])
    assert r["truth_final_error_m"] < 0.01 < q_err[-1]
    write_report(rows, tmp_path)
    assert "| C3 | C, 0.2 m ahead |" in (tmp_path / "comparison.md").read_text()
