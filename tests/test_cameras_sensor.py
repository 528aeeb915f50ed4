"""Camera sensors: files, validation errors, bearings (analytic vs detected blobs), the
measurement model's Jacobian, seeded noise, the render command and the frame recorder."""
import subprocess
import sys

import numpy as np
import pytest

from camera_scenes import room_world
from wmr_sense.errors import ConfigError
from wmr_sense.sensors import MountSpec, Truth, load_sensor_file, sensor_from_dict
from wmr_sense.sensors.cameras.bearings import BearingModel, direction_bearings
from wmr_sense.sensors.cameras.frames import CameraFrameRecorder
from wmr_sense.config import PROJECT_ROOT

FILES = ["camera_pinhole_vga", "omni_hyperbolic", "omni_parabolic", "omni_spherical"]


@pytest.fixture(scope="module")
def room(tmp_path_factory):
    return room_world(tmp_path_factory.mktemp("room"))


def truth_at(x, y, yaw):
    return Truth(0.0, np.array([x, y, yaw]), np.zeros(3), np.zeros(2), np.zeros(2))


@pytest.mark.parametrize("name", FILES)
def test_sensor_files_load(name):
    s = load_sensor_file(PROJECT_ROOT / "sensors" / f"{name}.yaml")
    assert s.camera.width == 640 and s.camera.height == 480


def test_hyperbolic_file_is_the_book_design():
    s = load_sensor_file(PROJECT_ROOT / "sensors" / "omni_hyperbolic.yaml")
    assert s.camera.rim_radius_px == pytest.approx(240.0, abs=1e-9)
    assert np.degrees(s.camera.elevation_max) + 90 == pytest.approx(96.464, abs=5e-4)


@pytest.mark.parametrize("data, field", [
    ({"type": "omni_camera", "mirror": {"shape": "hyperbolic", "p_m": 0.03}}, "mirror"),
    ({"type": "omni_camera", "mirror": {"shape": "conical"}}, "mirror"),
    ({"type": "omni_camera", "mirror": {"shape": "parabolic", "a_m": -1, "r_top_m": 0.02, "r_pixel": 200}},
     "mirror"),
    ({"type": "pinhole_camera", "fx": 500, "width": 0}, "width"),
    ({"type": "pinhole_camera"}, ""),
    ({"type": "omni_camera", "supersample": 20,
      "mirror": {"shape": "parabolic", "a_m": 0.01, "r_top_m": 0.02, "r_pixel": 200}}, "supersample"),
])
def test_bad_camera_files_name_the_field(data, field):
    with pytest.raises(ConfigError) as exc:
        sensor_from_dict("cam", data, "cam.yaml", "")
    assert exc.value.file == "cam.yaml"
    assert exc.value.field.startswith(field)


def test_unified_preset_is_the_hyperbolic_camera():
    """mirror: unified with the Table 9.1 (corrected) preset of the Example 4.1 mirror images
    points where the physical hyperbolic camera does."""
    hyp = load_sensor_file(PROJECT_ROOT / "sensors" / "omni_hyperbolic.yaml").camera
    from wmr_sense.sensors.cameras.design import design_hyperbolic
    d = design_hyperbolic(0.008, 0.030, 240, 1.0e-5, 1.2)
    a, dist = d.q ** 2 / (2 * d.p), 2 * d.c
    uni = sensor_from_dict("u", {"type": "omni_camera", "mirror": {
        "shape": "unified", "preset": "hyperbolic", "a_m": a, "d_m": dist, "l_f_m": 0.008, "t_pixel_m": 1.0e-5,
        "max_elevation_deg": float(np.degrees(hyp.elevation_max))}}, "u.yaml", "").camera
    P = np.random.default_rng(3).normal(size=(200, 3)) * [3, 3, 0.5] - [0, 0, 0.3]
    uv_h, ok_h = hyp.project(P)
    uv_u, ok_u = uni.project(P)
    assert (ok_h == ok_u).all() and ok_h.sum() > 100
    assert np.abs(uv_h[ok_h] - uv_u[ok_h]).max() < 1e-9
    assert uni.rim_radius_px == pytest.approx(240.0, abs=1e-6)
    with pytest.raises(ConfigError):
        sensor_from_dict("u", {"type": "omni_camera", "mirror": {"shape": "unified", "xi": 0.5, "gamma_px": 100,
                                                                "max_elevation_deg": 40}}, "u.yaml", "")


def omni(mode, sigma=0.0, mirror="omni_hyperbolic", **over):
    from wmr_sense.config import load_yaml
    data = load_yaml(PROJECT_ROOT / "sensors" / f"{mirror}.yaml")
    data["bearings"] = {"mode": mode, "sigma_deg": sigma}
    data.update(over)
    return sensor_from_dict("omni", data, "x.yaml", "", MountSpec(xyz=(0.05, 0.0, 0.5), rpy_deg=(0, 0, 0)))


@pytest.mark.parametrize("mirror", ["omni_hyperbolic", "omni_parabolic"])
def test_blob_bearings_agree_with_analytic(room, mirror):
    truth = truth_at(0.3, 0.2, 0.4)
    a = omni("analytic", mirror=mirror).measure(truth, room, np.random.default_rng(0))
    b = omni("blobs", mirror=mirror).measure(truth, room, np.random.default_rng(0))
    assert a.valid and a.extra["visible"] == b.extra["visible"]
    vis = a.extra["visible"]
    assert np.degrees(np.abs(a.value[vis] - b.value[vis])).max() < 0.3


def test_analytic_bearings_are_geometry_and_model_h(room):
    s = omni("analytic")
    truth = truth_at(0.3, 0.2, 0.4)
    m = s.measure(truth, room, np.random.default_rng(0))
    centres = np.array([lm.position for lm in room.spec.landmarks])
    tf = s.sensor_tf(truth)
    want = direction_bearings((centres - tf[:3, 3]) @ tf[:3, :3])
    vis = m.extra["visible"]
    assert np.allclose(m.value[vis], want[vis], atol=1e-12)
    model = s.measurement_model()
    assert np.allclose(model.h(truth.state).reshape(-1, 2)[vis], want[vis], atol=1e-12)
    assert np.allclose(model.subset(vis).h(truth.state), want[vis].ravel(), atol=1e-12)


def test_bearing_jacobian_matches_finite_differences():
    rng = np.random.default_rng(4)
    mount = np.eye(4)
    from wmr_sense.geometry import rot_rpy
    mount[:3, :3] = rot_rpy(0.05, -0.1, 0.3)
    mount[:3, 3] = (0.1, -0.05, 0.5)
    model = BearingModel(rng.uniform(-5, 5, (6, 3)), mount, 0.01)
    x = np.array([0.4, -0.3, 0.7, 0.2])
    H = model.H(x)
    H_fd = MeasurementModelFD(model).H(x)
    assert np.abs(H - H_fd).max() < 1e-7
    assert model.R().shape == (12, 12)


class MeasurementModelFD:
    """The base class's central-difference Jacobian, applied to a model's h."""

    def __init__(self, model):
        self.model = model

    def H(self, x):
        from wmr_sense.sensors.base import MeasurementModel
        return MeasurementModel.H(self.model, x)


def test_noise_is_seeded(room):
    s = omni("analytic", sigma=0.5)
    truth = truth_at(0.3, 0.2, 0.4)
    a = s.measure(truth, room, np.random.default_rng(7)).value
    b = s.measure(truth, room, np.random.default_rng(7)).value
    c = s.measure(truth, room, np.random.default_rng(8)).value
    assert np.array_equal(a, b, equal_nan=True) and not np.array_equal(a, c, equal_nan=True)


def test_frame_recorder_writes_every_nth_and_keeps_the_readings(room, tmp_path):
    plain = omni("analytic", sigma=0.5, width=160, height=120)
    recorded = omni("analytic", sigma=0.5, width=160, height=120)
    rec = CameraFrameRecorder(tmp_path, every=2, rerun_path=tmp_path / "frames.rrd", recording_id="t")
    rec.attach({"omni": recorded})
    for k in range(3):
        t = truth_at(0.3 + 0.1 * k, 0.2, 0.4)
        t.t = 0.1 * k
        a = plain.measure(t, room, np.random.default_rng(k)).value
        b = recorded.measure(t, room, np.random.default_rng(k)).value
        assert np.array_equal(a, b, equal_nan=True)
    rec.close()
    assert len(list((tmp_path / "frames" / "omni").glob("*.png"))) == 2 == rec.written
    assert (tmp_path / "frames.rrd").stat().st_size > 0


@pytest.mark.slow
def test_render_command(tmp_path):
    out = tmp_path / "omni.png"
    cmd = [sys.executable, "-m", "wmr_sense.cli", "render", str(PROJECT_ROOT / "scenarios" / "omni_office.yaml"),
           "--camera", "omni", "--at", "14,3.75,0", "--out", str(out), "--panorama", str(tmp_path / "p.png"),
           "--panorama-width", "360", "--perspective", "0,-10,60", "--perspective-out", str(tmp_path / "v.png"),
           "--perspective-size", "160x120"]
    r = subprocess.run(cmd, capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert out.is_file() and (tmp_path / "p.png").is_file() and (tmp_path / "v.png").is_file()
    bad = subprocess.run(cmd[:6] + ["--at", "1,2", "--out", str(out)], capture_output=True, text=True, cwd=tmp_path)
    assert bad.returncode == 2 and "error:" in bad.stderr and "--at" in bad.stderr


@pytest.mark.slow
def test_frames_command(tmp_path):
    cmd = [sys.executable, "-m", "wmr_sense.cli", "frames", str(PROJECT_ROOT / "scenarios" / "omni_office.yaml"),
           "--out", str(tmp_path / "run"), "--every", "2", "--duration", "0.3"]
    r = subprocess.run(cmd, capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert len(list((tmp_path / "run" / "frames" / "omni").glob("*.png"))) == 2
    assert (tmp_path / "run" / "summary.json").is_file() and (tmp_path / "run" / "camera_frames.rrd").is_file()
