"""Shipped sensor files load; bad sensor input is a ConfigError naming file and field; the
``sense`` and ``gps-map`` commands."""
import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from wmr_sense.cli import main
from wmr_sense.errors import ConfigError
from wmr_sense.sensors.loader import load_sensor_file

ROOT = Path(__file__).resolve().parent.parent
MINE = ["encoders_pioneer", "encoders_umbmark", "gyro_mems", "gyro_fog", "compass_analog8", "compass_digital",
        "gps_standalone", "gps_differential", "beacon_ultrasonic", "beacon_optical"]


@pytest.mark.parametrize("path", sorted((ROOT / "sensors").glob("*.yaml")), ids=lambda p: p.stem)
def test_every_shipped_sensor_file_loads(path):
    s = load_sensor_file(path)
    assert s.rate_hz > 0


def test_the_presets_of_issue_3_exist():
    assert all((ROOT / "sensors" / f"{n}.yaml").is_file() for n in MINE)


@pytest.mark.parametrize("base, change, field", [
    ("gyro_mems", {"arw_rad_per_sqrt_s": -1e-4}, "arw_rad_per_sqrt_s"),
    ("gyro_mems", {"rate_hz": -10}, "rate_hz"),
    ("gyro_mems", {"bias_instability_tau_s": [0, 100]}, "bias_instability_tau_s[0]"),
    ("gyro_mems", {"resolution_rad_s": 0}, "resolution_rad_s"),
    ("compass_digital", {"noise_sigma_deg": -1}, "noise_sigma_deg"),
    ("compass_digital", {"resolution_deg": 0}, "resolution_deg"),
    ("gps_standalone", {"uere_gm_tau_s": -5}, "uere_gm_tau_s"),
    ("gps_standalone", {"uere_sigma_m": -3}, "uere_sigma_m"),
    ("gps_standalone", {"min_satellites": 3}, "min_satellites"),
    ("encoders_pioneer", {"lines_per_rev": 0}, "lines_per_rev"),
    ("encoders_pioneer", {"slip_sigma_m_per_sqrt_m": -0.1}, "slip_sigma_m_per_sqrt_m"),
    ("beacon_ultrasonic", {"noise": [{"type": "white", "sigma": -0.1}]}, "noise[0].sigma"),
    ("beacon_ultrasonic", {"noise": [{"type": "quantization", "resolution": 0}]}, "noise[0].resolution"),
    ("beacon_optical", {"noise": [{"type": "gauss_markov", "sigma": 0.1, "tau_s": 0}]}, "noise[0].tau_s"),
    ("beacon_optical", {"noise": [{"type": "pink", "sigma": 0.1}]}, "noise[0]"),
    ("beacon_optical", {"identities": "guess"}, "identities"),
    ("gyro_mems", {"sigma": 0.1}, "sigma"),
    ("gyro_mems", {"type": "gyroscope"}, "type"),
])
def test_bad_sensor_files_name_file_and_field(tmp_path, base, change, field):
    data = {**yaml.safe_load((ROOT / "sensors" / f"{base}.yaml").read_text()), **change}
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError) as err:
        load_sensor_file(bad)
    assert err.value.file == str(bad) and err.value.field == field


def test_cli_prints_file_and_field_and_exits_2(tmp_path, capsys):
    scen = yaml.safe_load((ROOT / "scenarios" / "outdoor_campus.yaml").read_text())
    scen["robot"] = str(ROOT / scen["robot"])
    scen["sensors"] = {"gyro": {"inline": {"type": "gyro", "rate_hz": 100, "arw_rad_per_sqrt_s": -1}}}
    p = tmp_path / "s.yaml"
    p.write_text(yaml.safe_dump(scen))
    assert main(["sense", str(p), "--at", "0,0,0"]) == 2
    assert f"error: {p}:sensors.gyro.inline.arw_rad_per_sqrt_s:" in capsys.readouterr().err


def test_sense_json_has_every_sensor_with_time_valid_value_unit(capsys):
    assert main(["sense", str(ROOT / "scenarios" / "outdoor_campus.yaml"), "--at", "3,0,90", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    scen = yaml.safe_load((ROOT / "scenarios" / "outdoor_campus.yaml").read_text())
    assert set(out) == set(scen["sensors"])
    for reading in out.values():
        assert set(reading) == {"time_s", "valid", "value", "unit", "extra", "cov", "description"}
    assert out["compass"]["value"] == pytest.approx(np.pi / 2, abs=np.radians(3))   # 1 deg compass at 90 deg
    assert out["encoders"]["value"] == [0, 0]


def test_sense_one_sensor_same_seed_same_reading(capsys):
    args = ["sense", str(ROOT / "scenarios" / "outdoor_campus.yaml"), "--at", "3,0,90", "--sensor", "gps", "--seed", "4", "--json"]
    main(args)
    first = capsys.readouterr().out
    main(args)
    assert capsys.readouterr().out == first and list(json.loads(first)) == ["gps"]


def test_gps_map_writes_a_png_and_reports_availability(tmp_path, capsys):
    out = tmp_path / "map.png"
    assert main(["gps-map", "campus", "--out", str(out), "--spacing", "8"]) == 0
    assert out.stat().st_size > 10000
    text = capsys.readouterr().out
    frac = float(text.split("GPS fix on ")[1].split(" %")[0])
    assert 50.0 < frac < 100.0                  # tall buildings shadow part of the ground
