"""The command line as a user meets it: outputs, one-line errors with exit 2, nothing lost."""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pyarrow.parquet as pq
import pytest
import yaml

from wmr_sense.cli import main


def test_run_writes_every_output(tmp_path, root, capsys):
    out = tmp_path / "run"
    assert main(["run", str(root / "scenarios/default.yaml"), "--out", str(out), "--duration", "3", "--quiet"]) == 0
    for name in ("summary.json", "signals.parquet", "measurements.parquet", "trajectory.png", "errors.png",
                 "recording.rrd", "estimate_trajectory.png", "estimate_errors.png", "estimate_consistency.png"):
        assert (out / name).stat().st_size > 0, name
    s = json.loads((out / "summary.json").read_text())
    for key in ("config_hash", "seed", "package_version", "wall_time_s", "sim_time_s", "real_time_factor",
                "events", "metrics"):
        assert key in s
    assert s["sim_time_s"] == pytest.approx(3.0)
    assert s["estimator"] == "ekf" and s["feedback"] == "estimate"
    for key in ("position_rmse_m", "nees_mean", "nees_share_in_band", "consistent", "gate_rejections"):
        assert key in s["metrics"], key
    assert set(s["estimation"]["gate"]) == {"compass", "beacons"}
    sig = pq.read_table(out / "signals.parquet")
    assert sig.num_rows == 61 and "true_x" in sig.column_names   # 20 Hz log over 3 s
    assert str(out) in capsys.readouterr().out


def test_bad_scenario_is_one_line_exit_2_and_leaves_no_output(tmp_path, root, default_scenario_data):
    bad = dict(default_scenario_data, controler={"type": "x"})
    f = tmp_path / "bad.yaml"
    f.write_text(yaml.safe_dump(bad))
    out = tmp_path / "out"
    r = subprocess.run([sys.executable, "-m", "wmr_sense.cli", "run", str(f), "--out", str(out)],
                       capture_output=True, text=True, cwd=root)
    assert r.returncode == 2
    assert r.stderr.strip() == f"error: {f}:controler: unknown key (did you mean 'controller'?)"
    assert "Traceback" not in r.stderr and not out.exists()


def test_failed_run_keeps_the_earlier_result(tmp_path, root, default_scenario_data):
    out = tmp_path / "out"
    assert main(["run", str(root / "scenarios/default.yaml"), "--out", str(out), "--duration", "1", "--quiet"]) == 0
    before = (out / "summary.json").read_bytes()
    bad = dict(default_scenario_data, duration_s=-5)
    f = tmp_path / "bad.yaml"
    f.write_text(yaml.safe_dump(bad))
    assert main(["run", str(f), "--out", str(out)]) == 2
    assert (out / "summary.json").read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.yaml", "out"]   # no temp folders left


@pytest.mark.parametrize("args,field", [(["--seed", "-1"], "--seed"), (["--duration", "0"], "--duration")])
def test_bad_command_line_values(root, args, field, capsys):
    assert main(["run", str(root / "scenarios/default.yaml"), *args]) == 2
    assert f"<command line>:{field}:" in capsys.readouterr().err


def test_unknown_world_names_the_field(tmp_path, default_scenario_data, capsys):
    f = tmp_path / "s.yaml"
    f.write_text(yaml.safe_dump(dict(default_scenario_data, world="atlantis")))
    assert main(["run", str(f)]) == 2
    assert f"error: {f}:world: world 'atlantis' not found" in capsys.readouterr().err


def test_worlds_lists_the_shipped_worlds(capsys):
    assert main(["worlds"]) == 0
    names = [line.split()[0] for line in capsys.readouterr().out.splitlines()]
    assert {"calibration", "office", "campus"} <= set(names)


def test_validate_reports_every_problem(tmp_path, root, capsys):
    good = root / "scenarios/default.yaml"
    bad = tmp_path / "robot.yaml"
    bad.write_text(yaml.safe_dump({"model": "diff_drive", "geometry": {"wheel_radius_m": -1, "half_track_m": "wide"},
                                   "footprint": {"shape": "circle", "radius_m": 0.2, "height_m": 0.2}}))
    assert main(["validate", str(good), str(bad)]) == 2
    cap = capsys.readouterr()
    assert f"ok: {good}" in cap.out
    errs = cap.err.strip().splitlines()
    assert len(errs) == 2 and all(e.startswith(f"error: {bad}:geometry.") for e in errs)


def test_recording_holds_world_meshes_and_robot_motion(tmp_path, root):
    from rerun.chunk import RrdReader

    from wmr_sense.sim.scenario import load_scenario

    out = tmp_path / "run"
    assert main(["run", str(root / "scenarios/default.yaml"), "--out", str(out), "--duration", "2", "--quiet"]) == 0
    chunks = RrdReader(str(out / "recording.rrd")).stream().to_chunks()
    rows: dict[str, int] = {}
    for c in chunks:
        rows[str(c.entity_path)] = rows.get(str(c.entity_path), 0) + c.num_rows
    world = load_scenario(root / "scenarios/default.yaml").world
    for e in world.entities:
        if not e.roof:
            assert f"/world/meshes/{e.name}" in rows
    assert rows["/world/robot"] == 21        # 10 poses per simulated second, 0..2 s
    assert rows["/errors/tracking_m"] == 21
    assert rows["/world/estimate_2sigma"] == 21   # the EKF's covariance over time


def test_camera_frames_are_saved_without_changing_the_run(tmp_path, root):
    import pyarrow.parquet as pq

    from wmr_sense.sim.run import run_scenario
    from wmr_sense.sim.scenario import load_scenario

    path = root / "scenarios/omni_office.yaml"
    with_frames = run_scenario(load_scenario(path, {"duration_s": 0.3}), tmp_path / "a", camera_frames=2)
    run_scenario(load_scenario(path, {"duration_s": 0.3}), tmp_path / "b")
    pngs = sorted((tmp_path / "a" / "frames").glob("*/*.png"))
    assert len(pngs) == with_frames["camera_frames_written"] >= 1
    assert (tmp_path / "a" / "camera_frames.rrd").stat().st_size > 0
    a, b = (pq.read_table(tmp_path / d / "signals.parquet").to_pydict() for d in ("a", "b"))
    assert a.keys() == b.keys() and all(np.array_equal(a[k], b[k], equal_nan=True) for k in a)
    a, b = (pq.read_table(tmp_path / d / "measurements.parquet").to_pydict() for d in ("a", "b"))
    assert a["time_s"] == b["time_s"] and a["sensor"] == b["sensor"]
    assert all(np.array_equal(x, y, equal_nan=True) for x, y in zip(a["value"], b["value"]))


def test_set_changes_scenario_fields_by_dotted_path(tmp_path, root):
    out = tmp_path / "r"
    assert main(["run", str(root / "scenarios/default.yaml"), "--out", str(out), "--duration", "1", "--quiet",
                 "--set", "feedback=truth", "--set", "controller.K_x=2.5", "--set", "seed=7"]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["feedback"] == "truth" and s["seed"] == 7


@pytest.mark.parametrize("item,msg", [("feedback", "expected PATH=VALUE"), ("controller.K_x=[1", "not valid YAML"),
                                      ("controller.K_x=-1", "controller.K_x")])
def test_bad_set_is_a_one_line_error(root, item, msg, capsys):
    assert main(["run", str(root / "scenarios/default.yaml"), "--set", item]) == 2
    assert msg in capsys.readouterr().err


def test_validate_checks_study_files(tmp_path, root, capsys):
    good = root / "studies/lyapunov_gains.yaml"
    text = good.read_text().replace("controller.K_x: [0.3, 1.0, 3.0]", "controller.K_x: [0.3, -1.0, 3.0]")
    bad = tmp_path / "bad_study.yaml"
    bad.write_text(text.replace("../scenarios/default.yaml", str(root / "scenarios/default.yaml")))
    assert main(["validate", str(good), str(bad)]) == 2
    cap = capsys.readouterr()
    assert f"ok: {good} (study)" in cap.out
    assert f"error: {bad}:grid.controller.K_x[1]:" in cap.err


def test_two_sigma_ellipse_points_closed_form():
    from wmr_sense.viz.recording import ellipse_points

    pts = ellipse_points([1.0, 2.0], [[4.0, 0.0], [0.0, 1.0]])
    d = pts - [1.0, 2.0]
    assert np.allclose((d[:, 0] / 4.0) ** 2 + (d[:, 1] / 2.0) ** 2, 1.0)   # semi-axes 2 sigma = 4 and 2
    assert ellipse_points([0, 0], [[np.nan, 0], [0, 1]]) is None and ellipse_points([0, 0], [[1, 2], [2, 1]]) is None
