"""Cameras in the estimator loop: pixel noise, missed detections and clipped blobs in the camera
sensors, the filter's R for pixel noise (against a Monte-Carlo of the real lifting), landmark-wise
gating, and a short closed-loop run of the omnidirectional scenario whose blob detections are
compared with the analytic projections of the same frames.  The Monte-Carlo consistency over
seeds is in tests/test_camera_ekf_consistency.py (slow)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from wmr_sense.config import deg
from wmr_sense.estimators.base import make_estimator
from wmr_sense.estimators.metrics import metrics_from_signals
from wmr_sense.geometry import transform_points, wrap_angle
from wmr_sense.sensors.base import Truth
from wmr_sense.sensors.cameras.bearings import analytic_bearings, analytic_pixels, detect_blobs
from wmr_sense.belief import Belief
from wmr_sense.sim.scenario import load_scenario

ROOT = Path(__file__).resolve().parent.parent
OMNI = ROOT / "scenarios" / "estimation_omni_camera.yaml"
PINHOLE = ROOT / "scenarios" / "estimation_pinhole_camera.yaml"
POSE = np.array([13.0, 3.5, 0.05])          # in the hall, facing the east wall (pinhole sees red and green)


def truth_at(x, t=0.0):
    return Truth(t, np.asarray(x, dtype=float), np.zeros(3), np.zeros(2), np.zeros(2))


@pytest.fixture(scope="module")
def scenes():
    return {"omni": load_scenario(OMNI, {"duration_s": 1.0}), "front": load_scenario(PINHOLE, {"duration_s": 1.0})}


def camera(scenes, which, **bearings):
    """The scenario's camera with its ``bearings`` block changed."""
    cam = scenes[which].sensors[which]
    return cam.assuming({"bearings": {**cam.spec.bearings.model_dump(), **bearings}}) if bearings else cam


@pytest.mark.parametrize("which", ["omni", "front"])
def test_pixel_noise_reaches_R_through_the_lifting(scenes, which):
    """R's 2x2 block of each landmark equals the covariance of the bearings of 4000 pixels drawn
    around its projection with the camera's pixel noise and lifted by the camera (the
    measurement's own path), and the state-free R bounds it."""
    cam, world = camera(scenes, which), scenes[which].world
    centres, ids, _ = cam._landmarks(world)
    tf = cam.sensor_tf(truth_at(POSE))
    uv = analytic_pixels(cam.camera, world, tf, ids, centres)
    seen = np.flatnonzero(np.isfinite(uv[:, 0]))
    assert seen.size >= 2
    model = cam.measurement_model(world)
    R = model.R(POSE)
    worst = model.R()
    sigma_px = cam.spec.bearings.pixel_noise[0].sigma
    rng = np.random.default_rng(3)
    for i in seen:
        b = cam.lift(uv[i] + sigma_px * rng.standard_normal((4000, 2)))
        assert np.isfinite(b).all()
        d = b - direction_of(transform_points(np.linalg.inv(tf), centres[i:i + 1]))
        d[:, 0] = wrap_angle(d[:, 0])
        C = np.cov(d.T)
        block = R[2 * i:2 * i + 2, 2 * i:2 * i + 2]
        assert np.linalg.norm(C - block) < 0.1 * np.linalg.norm(block), (i, C, block)
        assert np.linalg.eigvalsh(worst[2 * i:2 * i + 2, 2 * i:2 * i + 2] - block).min() > -1e-12


def direction_of(q):
    from wmr_sense.sensors.cameras.bearings import direction_bearings
    return direction_bearings(q)[0]


def test_a_camera_without_pixel_noise_draws_as_before(scenes):
    """No pixel noise, no missed detections: the value is the analytic bearings plus the former
    N(0, 1) * sigma draw, bit for bit; with pixel noise it is the lifted noisy projection."""
    world = scenes["omni"].world
    cam = camera(scenes, "omni", mode="analytic", sigma_deg=0.5, pixel_noise=[], missed_detection_prob=0.0)
    centres, ids, _ = cam._landmarks(world)
    tf = cam.sensor_tf(truth_at(POSE))
    m = cam.measure(truth_at(POSE), world, np.random.default_rng(5))
    want = analytic_bearings(cam.camera, world, tf, ids, centres)
    want = want + np.random.default_rng(5).normal(0.0, 1.0, size=want.shape) * deg(0.5)
    np.testing.assert_array_equal(np.asarray(m.value, dtype=float), want)

    noisy = camera(scenes, "omni", mode="analytic", sigma_deg=0.0, missed_detection_prob=0.0)
    m = noisy.measure(truth_at(POSE), world, np.random.default_rng(5))
    uv = analytic_pixels(cam.camera, world, tf, ids, centres) + 0.5 * np.random.default_rng(5).standard_normal((len(ids), 2))
    np.testing.assert_array_equal(np.asarray(m.value, dtype=float), noisy.lift(uv))


def test_missed_detections_follow_their_probability(scenes):
    world = scenes["omni"].world
    cam = camera(scenes, "omni", mode="analytic", missed_detection_prob=0.3)
    full = camera(scenes, "omni", mode="analytic", missed_detection_prob=0.0)
    n_seen = len(full.measure(truth_at(POSE), world, np.random.default_rng(0)).extra["visible"])
    rng = np.random.default_rng(8)
    kept = sum(len(cam.measure(truth_at(POSE), world, rng).extra["visible"]) for _ in range(150))
    trials = 150 * n_seen
    lost = 1.0 - kept / trials
    assert abs(lost - 0.3) < 4.0 * np.sqrt(0.3 * 0.7 / trials), lost


def test_a_clipped_blob_is_not_detected():
    """A blob's centroid is the landmark's only when the whole blob is in the image and inside the
    valid optics: cut by the border or the mask, the colour counts as not detected."""
    img = np.full((30, 40, 3), 60, dtype=np.uint8)
    img[10:15, 20:26] = (200, 0, 0)                # red, whole
    img[0:4, 2:7] = (0, 200, 0)                    # green, on the top border
    img[20:25, 30:35] = (0, 0, 200)                # blue, next to an invalid pixel
    valid = np.ones((30, 40), dtype=bool)
    valid[22, 35] = False
    uv = detect_blobs(img, np.array([[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]]), valid)
    np.testing.assert_allclose(uv[0], [22.5, 12.0])
    assert np.isnan(uv[1:]).all()
    valid[22, 35] = True
    assert np.isfinite(detect_blobs(img, np.array([[0, 0, 1.0]]), valid)).all()


def test_each_landmark_is_gated_on_its_own(scenes):
    """A wrong blob (one landmark's azimuth off by 10 deg) is rejected alone; the others update."""
    sc = scenes["omni"]
    cam, world = camera(scenes, "omni", mode="analytic", sigma_deg=0.0), sc.world
    m = cam.measure(truth_at(POSE), world, np.random.default_rng(2))
    seen = m.extra["visible"]
    assert len(seen) >= 4
    z = np.asarray(m.value, dtype=float).copy()
    z[seen[1], 0] += np.radians(10.0)
    m.value = z
    for kind in ("ekf", "ukf"):
        est = make_estimator({"type": kind, "updates": ["omni"], "initial_sigma_xy_m": 0.05}, sc.robot,
                             {"omni": cam}, world, Belief(0.0, POSE.copy()), "<t>")
        rep = est.update(m)
        assert rep.accepted and rep.dim == 2 * (len(seen) - 1)
        assert est.gate.counts()["omni"] == {"accepted": len(seen) - 1, "rejected": 1}
        bel = est.belief(0.0)
        e = bel.state - POSE
        assert e @ np.linalg.solve(bel.cov, e) < 16.27          # chi-square(3) 99.9 %


def test_blobs_in_the_loop_agree_with_the_analytic_projection():
    """2 s of the omnidirectional scenario (10 rendered frames, EKF-fed tracking): every detected
    blob is a landmark the geometry says is in view, its centroid lies within 0.5 px (the pixel
    noise's sigma) of the centre's projection at that frame's true pose, so its bearing differs
    from the analytic one by a small fraction of the filter's R; every frame updates the filter."""
    from wmr_sense.sim.loop import run_loop

    sc = load_scenario(OMNI, {"duration_s": 2.0})
    r = run_loop(sc)
    sig = r.log.signals()
    cam = sc.sensors["omni"]
    centres, ids, _ = cam._landmarks(sc.world)
    model = cam.measurement_model(sc.world)
    frames = [m for m in r.log.measurements if m.sensor == "omni"]
    assert len(frames) == 11
    errs, nd = [], []
    for m in frames:
        k = int(np.argmin(np.abs(np.asarray(sig["time_s"]) - m.time_s)))
        x = np.array([sig["true_x"][k], sig["true_y"][k], sig["true_phi"][k]])
        ua = analytic_pixels(cam.camera, sc.world, cam.sensor_tf(truth_at(x, m.time_s)), ids, centres)
        ub = np.asarray(m.extra["pixels"], dtype=float)
        found = np.isfinite(ub[:, 0])
        assert found.sum() >= 3
        assert np.isfinite(ua[found]).all()
        errs.append(ub[found] - ua[found])
        d = cam.lift(ub[found]) - cam.lift(ua[found])
        d[:, 0] = wrap_angle(d[:, 0])
        R = model.R(x)
        for j, i in enumerate(np.flatnonzero(found)):
            nd.append(d[j] @ np.linalg.solve(R[2 * i:2 * i + 2, 2 * i:2 * i + 2], d[j]))
    e = np.concatenate(errs)
    assert np.abs(e).max() < 0.5
    assert np.sqrt(np.mean(e ** 2)) < 0.2
    assert np.mean(nd) < 0.3                      # chi-square(2) of the noise itself has mean 2
    reports = [rep for _, rep in r.log.updates if rep.sensor == "omni"]
    assert len(reports) == len(frames) and all(rep.accepted for rep in reports)
    err = np.hypot(np.asarray(sig["est_x"]) - sig["true_x"], np.asarray(sig["est_y"]) - sig["true_y"])
    assert err.max() < 0.05
    nees = np.asarray(metrics_from_signals(sig, r.log.updates)["series"]["nees"], dtype=float)
    assert nees.max() < 21.1                      # chi-square(3) 99.99 %
