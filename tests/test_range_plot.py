"""``wmr-sense sense ... --plot``: the picture is written and shows the readings sense prints."""
from __future__ import annotations

import json

import numpy as np

from wmr_sense.cli import main
from wmr_sense.viz.range_plot import sense_rays
from range_helpers import calibration, rng, sensor, truth


def test_plot_rays_are_the_measured_rays():
    w = calibration()
    for s in (sensor("sonar_polaroid"), sensor("laser_sick_lms200"), sensor("ir_phase")):
        segs, hit, m = sense_rays(s, truth(0.5, 0.2, 20.0), w, rng(3))
        ref = s.measure(truth(0.5, 0.2, 20.0), w, rng(3))
        np.testing.assert_array_equal(np.asarray(m.value), np.asarray(ref.value))
        assert segs.shape[1:] == (2, 2) and hit.any()
        lengths = np.linalg.norm(segs[:, 1] - segs[:, 0], axis=1)
        assert lengths.max() <= s.spec.max_range_m + 1e-6


def test_sense_plot_cli(tmp_path, write_scenario, capsys):
    data = {"name": "plot_test", "world": "calibration", "robot": "robots/pioneer.yaml", "duration_s": 1, "seed": 2,
            "physics_rate_hz": 100, "sensors": {
                "sonar": {"spec": "sensors/sonar_polaroid.yaml", "mount": {"xyz": [0.2, 0, 0.3]}},
                "laser": {"spec": "sensors/laser_indoor.yaml", "mount": {"xyz": [0.1, 0, 0.4]}}},
            "estimator": {"type": "truth"},
            "controller": {"type": "lyapunov_tracking", "rate_hz": 20, "K_x": 1.0, "K_phi": 3.0},
            "reference": {"type": "line", "start": [0, 0], "heading_deg": 0, "speed_m_s": 0.1}}
    from conftest import ROOT
    for v in data["sensors"].values():
        v["spec"] = str(ROOT / v["spec"])
    path = write_scenario(data)
    png = tmp_path / "out" / "range.png"
    assert main(["sense", str(path), "--at", "1,0,0", "--json", "--plot", str(png)]) == 0
    printed = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert printed["sonar"]["valid"] and abs(printed["sonar"]["value"] - 3.8) < 0.2   # wall 5 - 1 - 0.2, sigma 1 %
    assert png.is_file() and png.stat().st_size > 20_000
    assert main(["sense", str(path), "--at", "1,0,0", "--plot", str(tmp_path / "no" / "such" / "\0.png")]) == 2


def test_sense_plot_as_svg_and_a_format_that_disagrees(tmp_path, write_scenario, capsys):
    from conftest import ROOT
    from wmr_sense.outputs import is_our_file

    data = {"name": "plot_svg", "world": "calibration", "robot": "robots/pioneer.yaml", "duration_s": 1, "seed": 2,
            "physics_rate_hz": 100,
            "sensors": {"ir": {"spec": str(ROOT / "sensors/ir_phase.yaml"), "mount": {"xyz": [0.2, 0, 0.2]}}},
            "estimator": {"type": "truth"},
            "controller": {"type": "lyapunov_tracking", "rate_hz": 20, "K_x": 1.0, "K_phi": 3.0},
            "reference": {"type": "line", "start": [0, 0], "heading_deg": 0, "speed_m_s": 0.1}}
    path = write_scenario(data)
    svg = tmp_path / "rays.svg"
    assert main(["sense", str(path), "--at", "1,0,0", "--plot", str(svg), "--quiet"]) == 0
    out = capsys.readouterr().out
    assert svg.read_bytes().lstrip().startswith(b"<?xml") and is_our_file(svg)
    assert out.splitlines()[-2:] == ["wrote 1 file:", f"  {svg.resolve()}"]
    assert main(["sense", str(path), "--at", "1,0,0", "--plot", str(tmp_path / "r.png"), "--format", "pdf"]) == 2
    assert "--format: pdf does not match --plot r.png" in capsys.readouterr().err
    assert not (tmp_path / "r.png").exists()
