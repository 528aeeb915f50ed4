"""ROS 2 bags of a run: read back with rosbags and compared, message by message, with
measurements.parquet and signals.parquet; the complete measurement table; bad inputs."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
import yaml

from wmr_sense.cli import main
from wmr_sense.interop.run_folder import read_run_folder
from wmr_sense.sim.log import SENSORS_METADATA_KEY

from conftest import ROOT

SCENARIO = {
    "name": "bag_test", "world": str(ROOT / "worlds/campus/world.yaml"), "robot": str(ROOT / "robots/pioneer.yaml"),
    "start_pose": [3.0, 0.0, 90.0], "duration_s": 1.0, "seed": 5, "physics_rate_hz": 100, "log_rate_hz": 20,
    "feedback": "estimate",
    "sensors": {
        "encoders": {"spec": str(ROOT / "sensors/encoders_pioneer.yaml")},
        "gyro": {"spec": str(ROOT / "sensors/gyro_mems.yaml"), "mount": {"xyz": [0, 0, 0.2]}},
        "compass": {"spec": str(ROOT / "sensors/compass_digital.yaml"), "mount": {"xyz": [0.1, 0, 0.25]}},
        "gps": {"spec": str(ROOT / "sensors/gps_standalone.yaml"), "mount": {"xyz": [-0.1, 0, 0.4]}},
        "laser": {"spec": str(ROOT / "sensors/laser_sick_lms200.yaml"), "mount": {"xyz": [0.15, 0, 0.35]}},
        "sonar_front": {"spec": str(ROOT / "sensors/sonar_polaroid.yaml"),
                        "mount": {"xyz": [0.2, 0, 0.3], "rpy_deg": [0, 0, 10]}},
        "sonar_ring": {"spec": str(ROOT / "sensors/sonar_ring24.yaml"), "mount": {"xyz": [0, 0, 0.1]}},
        "ir_front": {"spec": str(ROOT / "sensors/ir_phase.yaml"), "mount": {"xyz": [0.22, 0, 0.15]}},
        "poles": {"spec": str(ROOT / "sensors/laser_sick_lms200.yaml"), "mount": {"xyz": [0.15, 0, 0.35]},
                  "overrides": {"type": "laser_landmarks", "fov_deg": 360, "resolution_deg": 0.25, "rate_hz": 5}},
    },
    "estimator": str(ROOT / "estimators/ekf_odometry_gyro_compass_gps.yaml"),
    "controller": {"type": "lyapunov_tracking", "rate_hz": 20, "K_x": 1.0, "K_phi": 3.0},
    "reference": {"type": "circle", "center": [0.0, 0.0], "radius_m": 3.0, "speed_m_s": 0.3},
}


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("bag")
    sc = tmp / "scenario.yaml"
    sc.write_text(yaml.safe_dump(SCENARIO, sort_keys=False))
    out = tmp / "run"
    assert main(["run", str(sc), "--out", str(out), "--no-plots", "--quiet", "--bag", str(tmp / "direct.mcap")]) == 0
    return out


def _messages(path: Path) -> dict[str, list]:
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    out: dict[str, list] = {}
    with AnyReader([path], default_typestore=get_typestore(Stores.ROS2_HUMBLE)) as reader:
        for conn, t, raw in reader.messages():
            out.setdefault(conn.topic, []).append((t, reader.deserialize(raw, conn.msgtype)))
    return out


def _stamp(msg) -> int:
    return msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec


def _yaw(q) -> float:
    return math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y ** 2 + q.z ** 2))


def _check_bag(path: Path, run_dir: Path) -> None:
    run = read_run_folder(run_dir)
    bag = _messages(path)
    ns = lambda t: int(round(t * 1e9))         # noqa: E731
    # every stamp equals the record time
    for topic, items in bag.items():
        for t, msg in items:
            if hasattr(msg, "header"):
                assert _stamp(msg) == t, topic
    # laser: one scan per reading, beams equal (invalid -> inf), angles from the metadata
    laser = run.readings("laser")
    desc = run.sensors["laser"]
    assert len(bag["/laser/scan"]) == len(laser) > 0
    for (t, msg), r in zip(bag["/laser/scan"], laser):
        assert t == ns(r["time_s"]) and msg.header.frame_id == "laser"
        valid = np.asarray(r["extra"]["beam_valid"], bool)
        expect = np.where(valid, r["value"], np.inf).astype(np.float32)
        np.testing.assert_array_equal(msg.ranges, expect)
        assert msg.angle_min == pytest.approx(desc["beam_angles_rad"][0], abs=1e-7)
        assert msg.angle_min + msg.angle_increment * (len(msg.ranges) - 1) == pytest.approx(desc["beam_angles_rad"][-1],
                                                                                          abs=1e-5)
    # single sonar and IR: Range with the radiation type and field of view; no echo -> +inf
    for name, kind in (("sonar_front", 0), ("ir_front", 1)):
        rs = run.readings(name)
        assert len(bag[f"/{name}/range"]) == len(rs) > 0
        for (t, msg), r in zip(bag[f"/{name}/range"], rs):
            assert t == ns(r["time_s"]) and msg.radiation_type == kind
            assert msg.range == (np.float32(r["value"]) if r["valid"] else np.inf)
            assert msg.field_of_view == pytest.approx(run.sensors[name]["field_of_view_rad"], rel=1e-6)
    assert run.sensors["sonar_front"]["field_of_view_rad"] > 0.1
    # sonar ring: one Range per fired transducer on its own topic and frame
    ring = run.readings("sonar_ring")
    fired = sum(len(r["extra"]["fired"]) for r in ring)
    ring_msgs = [(topic, t, m) for topic, items in bag.items() if topic.startswith("/sonar_ring/") for t, m in items]
    assert len(ring_msgs) == fired > 0
    by_time = {ns(r["time_s"]): r for r in ring}
    for topic, t, msg in ring_msgs:
        i = int(topic.split("/")[2])
        r = by_time[t]
        assert msg.header.frame_id == f"sonar_ring_{i}" and i in r["extra"]["fired"]
        assert msg.range == (np.float32(r["value"][i]) if r["extra"]["beam_valid"][i] else np.inf)
    # gyro, compass
    for (t, msg), r in zip(bag["/gyro/imu"], [r for r in run.readings("gyro") if r["valid"]]):
        assert t == ns(r["time_s"]) and msg.angular_velocity.z == pytest.approx(float(np.ravel(r["value"])[0]), abs=1e-12)
        assert msg.orientation_covariance[0] == -1.0
    comp = [r for r in run.readings("compass") if r["valid"]]
    assert len(bag["/compass/imu"]) == len(comp) > 0
    for (t, msg), r in zip(bag["/compass/imu"], comp):
        assert _yaw(msg.orientation) == pytest.approx(float(r["value"]), abs=1e-9)
    # GPS: latitude, longitude and the reported covariance
    gps = run.readings("gps")
    assert len(bag["/gps/fix"]) == len(gps) > 0
    for (t, msg), r in zip(bag["/gps/fix"], gps):
        if r["valid"]:
            assert (msg.latitude, msg.longitude) == (pytest.approx(r["extra"]["lat_deg"], abs=1e-12),
                                                     pytest.approx(r["extra"]["lon_deg"], abs=1e-12))
            np.testing.assert_allclose(msg.position_covariance.reshape(3, 3)[:2, :2], r["extra"]["cov_m2"], rtol=1e-12)
            assert msg.position_covariance_type == 3 and msg.status.status == 0
        else:
            assert msg.status.status == -1
    # encoders: joint angles = counts * 2 pi / counts per revolution
    enc = [r for r in run.readings("encoders") if r["valid"]]
    cpr = run.sensors["encoders"]["counts_per_rev"]
    assert len(bag["/encoders/joint_states"]) == len(enc) > 0
    for (t, msg), r in zip(bag["/encoders/joint_states"], enc):
        np.testing.assert_allclose(msg.position, np.ravel(r["value"]) * 2 * math.pi / cpr, rtol=1e-15)
        assert list(msg.name) == r["extra"]["wheel_names"]
    # odometry (estimate with covariance), ground truth, tf
    s = run.signals
    odom, truth, tf = bag["/odom"], bag["/ground_truth"], bag["/tf"]
    assert len(odom) == len(truth) == len(tf) == len(s["time_s"])
    for k, ((t, o), (_, g), (_, f)) in enumerate(zip(odom, truth, tf)):
        assert t == ns(s["time_s"][k]) and o.header.frame_id == "odom" and o.child_frame_id == "base_link"
        assert (o.pose.pose.position.x, o.pose.pose.position.y) == (s["est_x"][k], s["est_y"][k])
        assert _yaw(o.pose.pose.orientation) == pytest.approx(s["est_phi"][k], abs=1e-9)
        c = o.pose.covariance.reshape(6, 6)
        assert (c[0, 0], c[0, 1], c[0, 5], c[1, 1], c[5, 5]) == (s["est_cov_xx"][k], s["est_cov_xy"][k],
                                                                 s["est_cov_xphi"][k], s["est_cov_yy"][k],
                                                                 s["est_cov_phiphi"][k])
        assert g.header.frame_id == "map" and (g.pose.pose.position.x, g.pose.pose.position.y) == (s["true_x"][k],
                                                                                                  s["true_y"][k])
        tr = f.transforms[0]
        assert (tr.header.frame_id, tr.child_frame_id) == ("odom", "base_link")
        assert tr.transform.translation.x == s["est_x"][k]
    # static frames: the mounts
    (_, static), = bag["/tf_static"]
    frames = {x.child_frame_id: x for x in static.transforms}
    assert frames["odom"].header.frame_id == "map"
    sf = frames["sonar_front"].transform
    assert (sf.translation.x, sf.translation.z) == (0.2, 0.3) and _yaw(sf.rotation) == pytest.approx(math.radians(10))
    assert {f"sonar_ring_{i}" for i in range(24)} <= set(frames)
    r3 = frames["sonar_ring_6"].transform       # a quarter round the ring: yaw 90 deg, on the +y side
    assert _yaw(r3.rotation) == pytest.approx(math.pi / 2, abs=1e-9) and r3.translation.y > 0.1
    assert not any(topic.startswith("/poles") for topic in bag)      # landmark lists: no standard message


def test_run_bag_and_export_bag_agree_with_the_logs(run_dir, tmp_path):
    _check_bag(run_dir.parent / "direct.mcap", run_dir)
    assert main(["export-bag", str(run_dir), "--out", str(tmp_path / "b"), "--format", "rosbag2"]) == 0
    assert (tmp_path / "b" / "metadata.yaml").is_file() and list((tmp_path / "b").glob("*.db3"))
    _check_bag(tmp_path / "b", run_dir)
    # an MCAP written by export-bag is replaced by the next export
    out = tmp_path / "again.mcap"
    assert main(["export-bag", str(run_dir), "--out", str(out)]) == 0
    assert main(["export-bag", str(run_dir), "--out", str(out)]) == 0
    _check_bag(out, run_dir)


def test_export_bag_shows_its_phase_and_lists_the_bag(run_dir, tmp_path, capsys):
    out = tmp_path / "p.mcap"
    capsys.readouterr()
    assert main(["export-bag", str(run_dir), "--out", str(out)]) == 0
    cap = capsys.readouterr()
    assert cap.err.startswith("export-bag: reading ") and cap.out.rstrip().endswith(f"  {out.resolve()}")
    assert main(["export-bag", str(run_dir), "--out", str(out), "--quiet"]) == 0
    assert capsys.readouterr().err == ""


def test_measurement_table_is_complete(run_dir):
    table = pq.read_table(run_dir / "measurements.parquet")
    assert {"extra", "cov", "value_shape"} <= set(table.column_names)
    meta = json.loads(table.schema.metadata[SENSORS_METADATA_KEY])
    assert meta["laser"]["mount"] == {"xyz": [0.15, 0.0, 0.35], "rpy_deg": [0.0, 0.0, 0.0]}
    assert len(meta["laser"]["beam_angles_rad"]) == 361
    assert len(meta["sonar_ring"]["transducers"]) == 24
    run = read_run_folder(run_dir)
    ring = run.readings("sonar_ring")[0]
    assert len(ring["extra"]["beam_valid"]) == 24 and len(ring["extra"]["echo_kind"]) == 24
    poles = [r for r in run.readings("poles") if r["value"].size]
    assert poles and poles[0]["value"].shape[1] == 3                 # (range, bearing, id) rows kept as rows
    gps = [r for r in run.readings("gps") if r["valid"]]
    assert gps and np.asarray(gps[0]["extra"]["cov_m2"]).shape == (2, 2)


def test_sense_json_has_extras_and_descriptions(capsys):
    assert main(["sense", str(ROOT / "scenarios/range_sensors_office.yaml"), "--at", "14,3.75,0", "--sensor",
                 "sonar_ring", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)["sonar_ring"]
    assert len(out["extra"]["beam_valid"]) == 24 and len(out["extra"]["echo_kind"]) == 24
    assert out["description"]["type"] == "sonar_array" and len(out["description"]["transducers"]) == 24


@pytest.mark.parametrize("make,args,match", [
    (lambda d: None, ["export-bag", "{d}/missing", "--out", "{d}/x.mcap"], "no such folder"),
    (lambda d: (d / "empty").mkdir(), ["export-bag", "{d}/empty", "--out", "{d}/x.mcap"], "not a run folder"),
    (lambda d: None, ["export-bag", "{run}", "--out", "{d}/x.bag"], "must end in .mcap"),
    (lambda d: (d / "mine.mcap").write_text("not mine"), ["export-bag", "{run}", "--out", "{d}/mine.mcap"],
     "is not an MCAP file written by wmr-sense"),
    (lambda d: (d / "folder").mkdir() or (d / "folder" / "f").write_text("x"),
     ["export-bag", "{run}", "--out", "{d}/folder", "--format", "rosbag2"], "is not a wmr-sense output folder"),
])
def test_bad_export_inputs(run_dir, tmp_path, capsys, make, args, match):
    make(tmp_path)
    before = sorted(p.name for p in tmp_path.iterdir())
    argv = [a.format(d=tmp_path, run=run_dir) for a in args]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and match in err[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == before          # nothing written
    if (tmp_path / "mine.mcap").exists():
        assert (tmp_path / "mine.mcap").read_text() == "not mine"


@pytest.mark.slow
def test_saved_camera_frames_become_images(tmp_path):
    """A pinhole camera at 4 Hz for 0.5 s, every frame saved: each PNG is one rgb8 Image, pixel for pixel."""
    from PIL import Image as PILImage

    sc = {"name": "cam_bag", "world": "office", "robot": str(ROOT / "robots/pioneer.yaml"), "start_pose": [14.0, 3.75, 0.0],
          "duration_s": 0.5, "seed": 1, "feedback": "truth",
          "sensors": {"front": {"spec": str(ROOT / "sensors/camera_pinhole_vga.yaml"), "rate_hz": 4,
                                "overrides": {"width": 64, "height": 48, "pixel_size_m": 5.6e-5},
                                "mount": {"xyz": [0.2, 0.0, 0.45], "rpy_deg": [0, 5, 0]}}},
          "estimator": {"type": "truth"},
          "controller": {"type": "lyapunov_tracking", "rate_hz": 20, "K_x": 1.0, "K_phi": 3.0},
          "reference": {"type": "circle", "center": [14.0, 4.75], "radius_m": 1.0, "speed_m_s": 0.2}}
    p = tmp_path / "cam.yaml"
    p.write_text(yaml.safe_dump(sc, sort_keys=False))
    out = tmp_path / "run"
    assert main(["run", str(p), "--out", str(out), "--no-plots", "--quiet", "--camera-frames", "1",
                 "--bag", str(tmp_path / "cam.mcap")]) == 0
    pngs = sorted((out / "frames" / "front").glob("*.png"))
    images = _messages(tmp_path / "cam.mcap")["/front/image"]
    assert len(images) == len(pngs) >= 2
    for (t, msg), png in zip(images, pngs):
        assert t == int(png.stem) and msg.encoding == "rgb8" and (msg.width, msg.height) == (64, 48)
        expect = np.asarray(PILImage.open(png).convert("RGB"))
        np.testing.assert_array_equal(np.asarray(msg.data).reshape(48, 64, 3), expect)
