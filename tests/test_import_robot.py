"""import-robot: a URDF written for these tests -> a robot file whose numbers follow from the URDF's
joints and links; named mounts used by a scenario; bad inputs."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
import yaml

from wmr_sense.cli import main
from wmr_sense.geometry import se3
from wmr_sense.robots import load_robot

from conftest import ROOT

URDF = ROOT / "tests" / "assets" / "urdf" / "diffbot.urdf"


@pytest.fixture(scope="module")
def robot_file(tmp_path_factory):
    out = tmp_path_factory.mktemp("robot") / "diffbot.yaml"
    assert main(["import-robot", str(URDF), "--out", str(out)]) == 0
    return out


def test_geometry_footprint_and_mounts_follow_from_the_urdf(robot_file):
    data = yaml.safe_load(robot_file.read_text())
    assert data["model"] == "diff_drive"
    assert data["geometry"] == {"wheel_radius_m": 0.05, "half_track_m": 0.17}      # wheel joints y = +-0.17
    # base_link 0.08 above base_footprint; axle 0.03 below base_link -> 0.05 = r: body frame = base_footprint
    assert data["footprint"] == {"shape": "box", "length_m": 0.4, "width_m": 0.3,
                                 "height_m": pytest.approx(0.08 + 0.05 + 0.075), "offset_x_m": pytest.approx(-0.05)}
    assert data["limits"] == {"wheel_speed_rad_s": 20.0}                           # the slower wheel's limit
    mounts = data["mounts"]
    assert set(mounts) == {"base_scan", "camera_link", "camera_optical_frame", "imu_link"}   # no wheels, no caster
    assert mounts["base_scan"]["xyz"] == pytest.approx([-0.03, 0.0, 0.20])
    assert mounts["imu_link"]["xyz"] == pytest.approx([0.0, 0.0, 0.10])
    assert mounts["camera_link"]["rpy_deg"] == pytest.approx([0.0, math.degrees(0.1), 0.0])
    # the optical frame: camera_link's pose composed with the optical joint (rotations as matrices)
    opt = mounts["camera_optical_frame"]
    expect = se3((0.18, 0, 0.16), (0, 0.1, 0)) @ se3((0, 0, 0), (-math.pi / 2, 0, -math.pi / 2))
    got = se3(opt["xyz"], tuple(math.radians(a) for a in opt["rpy_deg"]))
    np.testing.assert_allclose(got, expect, atol=1e-8)
    robot = load_robot(str(robot_file))
    assert robot.mounts["base_scan"].xyz == pytest.approx((-0.03, 0.0, 0.2))
    assert robot.limits.wheel_speed == 20.0
    assert robot_file.read_text().startswith("# Written by wmr-sense import-robot")


def _scenario(tmp_path, robot_file, mount, name):
    data = {"name": "urdf_scan", "world": "calibration", "robot": str(robot_file), "start_pose": [0.0, 0.0, 0.0],
            "duration_s": 1.0, "seed": 3, "feedback": "truth",
            "sensors": {"scan": {"spec": str(ROOT / "sensors/laser_sick_lms200.yaml"), "mount": mount}},
            "estimator": {"type": "truth"},
            "controller": {"type": "lyapunov_tracking", "rate_hz": 20, "K_x": 1.0, "K_phi": 3.0},
            "reference": {"type": "circle", "center": [0.0, 0.0], "radius_m": 1.0, "speed_m_s": 0.2}}
    p = tmp_path / name
    p.write_text(yaml.safe_dump(data, sort_keys=False))
    return p


def test_a_scenario_mounts_a_sensor_at_a_named_frame(robot_file, tmp_path, capsys):
    named = _scenario(tmp_path, robot_file, {"frame": "base_scan"}, "named.yaml")
    explicit = _scenario(tmp_path, robot_file, {"xyz": [-0.03, 0.0, 0.2]}, "explicit.yaml")
    offset = _scenario(tmp_path, robot_file, {"frame": "base_scan", "xyz": [0.1, 0, 0], "rpy_deg": [0, 0, 90]},
                       "offset.yaml")
    out = []
    for p in (named, explicit, offset):
        assert main(["sense", str(p), "--at", "0,0,0", "--json"]) == 0
        out.append(json.loads(capsys.readouterr().out)["scan"])
    assert out[0]["description"]["mount"] == {"xyz": pytest.approx([-0.03, 0.0, 0.2]), "rpy_deg": [0.0, 0.0, 0.0]}
    assert out[0]["value"] == out[1]["value"]                # the same readings as the explicit mount
    # an offset in the named frame: 0.1 m ahead of base_scan, turned 90 deg
    assert out[2]["description"]["mount"]["xyz"] == pytest.approx([0.07, 0.0, 0.2])
    assert out[2]["description"]["mount"]["rpy_deg"] == pytest.approx([0.0, 0.0, 90.0])
    # the straight-ahead beam of the turned scanner looks along +y: the north wall at y = 4
    ranges = np.array(out[2]["value"], dtype=float)
    assert ranges[len(ranges) // 2] == pytest.approx(4.0, abs=0.1)


def test_unknown_named_mount_is_a_config_error(robot_file, tmp_path, capsys):
    p = _scenario(tmp_path, robot_file, {"frame": "nowhere"}, "bad.yaml")
    assert main(["sense", str(p), "--at", "0,0,0"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"error: {p}:sensors.scan.mount.frame:") and "base_scan" in err


def _urdf_variant(tmp_path, old, new):
    p = tmp_path / "v.urdf"
    text = URDF.read_text()
    assert old in text
    p.write_text(text.replace(old, new))
    return p


@pytest.mark.parametrize("old,new,field,match", [
    ('<robot name="diffbot">', '<xacro:robot name="diffbot" xmlns:xacro="http://www.ros.org/wiki/xacro">', "-",
     "not valid XML"),
    ('<cylinder radius="0.05" length="0.04"/></geometry></collision>\n  </link>\n  <joint name="wheel_right_joint"',
     '<sphere radius="0.05"/></geometry></collision>\n  </link>\n  <joint name="wheel_right_joint"', "robot",
     "one cylinder wheel on each side"),
    ('<child link="imu_link"/>', '<child link="imu_lnk"/>', "joint[imu_joint]", "unknown link 'imu_lnk'"),
    ('<collision><origin xyz="-0.05 0 0.05"/><geometry><box size="0.4 0.3 0.15"/></geometry></collision>', "",
     "link[base_link]", "box, cylinder or sphere"),
])
def test_bad_urdf_is_one_line_and_writes_nothing(tmp_path, capsys, old, new, field, match):
    src = _urdf_variant(tmp_path, old, new)
    if field == "link[base_link]":                    # no collision: the visual box is used instead
        src.write_text(src.read_text().replace('<visual><origin xyz="-0.05 0 0.05"/><geometry><box size="0.4 0.3 0.15"/>'
                                               '</geometry></visual>', ""))
    out = tmp_path / "r.yaml"
    assert main(["import-robot", str(src), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"error: {src}:{field}:") and match in err[0], err
    assert not out.exists()


def test_output_gate(tmp_path, capsys):
    foreign = tmp_path / "mine.yaml"
    foreign.write_text("model: diff_drive\n")
    assert main(["import-robot", str(URDF), "--out", str(foreign)]) == 2
    assert "is not a robot file written by wmr-sense" in capsys.readouterr().err
    assert foreign.read_text() == "model: diff_drive\n"
    assert main(["import-robot", str(URDF), "--out", str(tmp_path / "r.txt")]) == 2
    assert "must end in .yaml or .yml" in capsys.readouterr().err
    ours = tmp_path / "ours.yaml"
    assert main(["import-robot", str(URDF), "--out", str(ours)]) == 0
    assert main(["import-robot", str(URDF), "--out", str(ours)]) == 0        # its own file is replaced
