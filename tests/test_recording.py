"""recording.rrd read back with rerun's own reader: every entity of the run is there with one
row per recording frame (or per reading), the sensors' points sit where their readings say in
the mount frame, the ellipse is magnified with its true size in the label, and the blueprint is
stored beside the recording."""
from __future__ import annotations

import numpy as np
import pytest

from conftest import ROOT
from wmr_sense.sim.loop import run_loop
from wmr_sense.sim.scenario import load_scenario
from wmr_sense.viz.recording import sensor_frame_readings, write_recording

pytest.importorskip("rerun.chunk")


def read_back(path):
    from rerun.chunk import RrdReader

    reader = RrdReader(str(path))
    rows, batches = {}, {}
    for c in reader.stream().to_chunks():
        name = str(c.entity_path)
        rows[name] = rows.get(name, 0) + c.num_rows
        batches.setdefault(name, []).append(c.to_record_batch())
    return reader, rows, batches


def column(batches, entity, suffix):
    out = []
    for rb in batches[entity]:
        name = next(n for n in rb.schema.names if n.endswith(suffix))
        out += rb.column(rb.schema.names.index(name)).to_pylist()
    return out


def record(scenario, tmp_path, duration, cameras=()):
    sc = load_scenario(ROOT / "scenarios" / scenario, {"duration_s": duration})
    result = run_loop(sc)
    if cameras:                                     # mounted after the run: entities only, no frames
        from wmr_sense.sensors import load_sensor_file

        for name, spec in cameras:
            sc.sensors[name] = load_sensor_file(ROOT / "sensors" / spec)
    signals = result.log.signals()
    every = max(1, int(round(len(signals["time_s"]) / (duration * 10))))
    frames = len(range(0, len(signals["time_s"]), every))
    events = [{"time_s": 0.1, "kind": "note", "message": "a test event"}]
    path = write_recording(tmp_path / "recording.rrd", sc.world, sc.robot, signals, "test-rec", every,
                           sensors=sc.sensors, measurements=result.log.measurements, updates=result.log.updates,
                           events=events, metrics={"tracking_rms_m": 0.1}, title="test")
    return sc, result, frames, path


def test_range_sensors_at_their_mounts_with_points_rays_and_cones(tmp_path):
    sc, result, frames, path = record("range_sensors_office.yaml", tmp_path, 0.5,
                                      cameras=[("cam", "camera_pinhole_vga.yaml"), ("omni", "omni_hyperbolic.yaml")])
    reader, rows, batches = read_back(path)
    assert rows["/world/robot/cam/image"] == 1 and rows["/world/robot/omni/mirror"] == 1
    fl = column(batches, "/world/robot/cam/image", "Pinhole:image_from_camera")[0]
    cam = sc.sensors["cam"].camera
    assert np.allclose(np.asarray(fl).reshape(3, 3).T[0, 0], cam.fx) and np.allclose(np.asarray(fl).reshape(3, 3).T[1, 2], cam.cy)
    assert [s.kind for s in reader.recordings()] == ["recording"] and len(reader.blueprints()) == 1
    for ent in ("/world/robot", "/world/estimate", "/world/true_path", "/world/estimate_path", "/errors/tracking_m",
                "/errors/estimation_m", "/errors/heading_rad"):
        assert rows[ent] == frames, ent
    for ent in ("/world/reference", "/world/robot/body", "/world/estimate/body", "/world/landmarks", "/summary"):
        assert rows[ent] == 1, ent
    assert rows["/events"] == 1
    for e in sc.world.entities:
        if not e.roof:
            assert rows[f"/world/meshes/{e.name}"] == 1
    # the path grows: the k-th frame holds the samples up to that time
    strips = column(batches, "/world/true_path", "LineStrips3D:strips")
    assert [len(s[0]) for s in strips] == sorted(len(s[0]) for s in strips) and len(strips[0][0]) == 1
    by_sensor = {}
    for m in result.log.measurements:
        by_sensor.setdefault(m.sensor, []).append(m)
    for name, sensor in sc.sensors.items():
        assert rows[f"/world/robot/{name}"] == 1                        # the mount frame, static
        if name not in by_sensor or sensor_frame_readings(sensor, by_sensor[name][0]) is None:
            continue
        assert 1 <= rows[f"/world/robot/{name}/points"] == rows[f"/world/robot/{name}/rays"] <= frames
    assert rows["/world/robot/sonar_front/cone"] == 1
    # a single-beam reading lies on the sensor's x axis at the reported range
    last = {}
    for m in by_sensor["sonar_front"]:
        last[m.time_s] = m
    pts = column(batches, "/world/robot/sonar_front/points", "Points3D:positions")
    ranges = {round(float(np.asarray(m.value).ravel()[0]), 4) for m in by_sensor["sonar_front"]}
    for p in pts:
        assert p and p[0][1] == 0.0 and p[0][2] == 0.0 and round(p[0][0], 4) in ranges


def test_beacons_gps_compass_ellipse_and_consistency(tmp_path):
    sc, result, frames, path = record("estimation_campus.yaml", tmp_path, 1.0)
    _, rows, batches = read_back(path)
    assert rows["/world/estimate_2sigma"] == frames and rows["/consistency/nees"] == frames
    nis = {}
    for _, rep in result.log.updates:
        if rep.nis is not None:
            nis[rep.sensor] = nis.get(rep.sensor, 0) + 1
    assert nis and all(rows[f"/consistency/nis/{k}"] == v for k, v in nis.items())
    fixes = [m for m in result.log.measurements if m.sensor == "gps" and m.valid]
    assert 1 <= rows["/world/gps/gps"] == rows["/world/gps/gps/2sigma"] <= len(fixes)
    assert rows["/world/compass/compass"] >= 1
    label = column(batches, "/world/estimate_2sigma", "LineStrips3D:labels")[0][0]
    k = int(label.split("x", 1)[1].split()[0])
    assert "true semi-axes" in label and k > 1                    # centimetre ellipses on a campus: magnified
