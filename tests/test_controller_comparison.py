"""The controller report: the same scenario, seed and estimator, truth- and estimate-fed."""
import csv
from pathlib import Path

import numpy as np
import pytest

from wmr_sense.control.comparison import compare_controllers, run_metrics_for, write_report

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
