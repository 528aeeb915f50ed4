"""Full lidar scans in the clutter arena: the scan model's analytic Jacobian (also for beams moved
to the poses they were taken from) against finite differences of the ray cast, the information-
form update against the dense one, the beam subsampling and edge rules, the odometry track
against the exact arc, per-beam timing against all beams at the reading time, and short closed
loops with a 360-beam scan (head still and rotating): scans accepted, NEES inside its band."""
from __future__ import annotations

import functools
import math

import numpy as np
import pytest

from conftest import ROOT
from wmr_sense.belief import Belief
from wmr_sense.config import load_yaml
from wmr_sense.estimators.base import make_estimator
from wmr_sense.estimators.ekf import INFORMATION_ROWS, EKFCore
from wmr_sense.estimators.localization import OdometryTrack, edge_free_rows, subsample_rows
from wmr_sense.sensors.base import MountSpec, Truth
from wmr_sense.sensors.laser import arc_poses
from wmr_sense.sensors.loader import sensor_from_dict
from wmr_sense.world import World

POSE = np.array([1.6, 0.1, 1.7])          # on the free ring of the arena, facing roughly north-west


@functools.lru_cache(maxsize=None)
def arena() -> World:
    return World.load("clutter_arena")


def lidar(scan_period_s: float = 0.0):
    data = dict(load_yaml(ROOT / "sensors" / "lidar_lds01.yaml"), scan_period_s=scan_period_s)
    return sensor_from_dict("lidar", data, "lidar", "", MountSpec(xyz=(-0.03, 0.0, 0.17)))


def test_the_arena_is_cluttered_as_specified():
    w = arena()
    names = [e.name for e in w.entities]
    obstacles = [n for n in names if n.split("_")[0] in ("pillar", "box", "hex", "leg", "panel", "glass")]
    assert len(obstacles) >= 30
    assert sum(n.startswith("leg_") for n in names) >= 3 and "panel_thin" in names and "glass_wall" in names
    glass = w.material_of(w.entities[w.entity_id("glass_wall")].material_id)
    assert glass.laser.reflectivity < 0.01                     # a dropout surface for the lidar
    # the scenario's circle (r = 1.6 m about the origin) keeps >= 0.45 m from every obstacle
    a = np.linspace(-np.pi, np.pi, 200)
    ring = np.column_stack([1.6 * np.cos(a), 1.6 * np.sin(a), np.full(a.size, 0.17)])
    assert w.obstacle_distance(ring).min() >= 0.45


def _fd_jacobian(model, x, eps):
    cols = []
    for i in range(3):
        dx = np.zeros(3)
        dx[i] = eps
        cols.append((model.h(x + dx) - model.h(x - dx)) / (2 * eps))
    return np.stack(cols, axis=1)


@pytest.mark.parametrize("moved", [False, True])
def test_scan_jacobian_matches_finite_differences_of_the_cast(moved):
    model = lidar().measurement_model(arena())
    if moved:     # beams cast from poses up to 3 cm / 1.2 deg back along the path (a rotating head)
        k = np.linspace(1.0, 0.0, model.dim)[:, None]
        model = model.moved(k * np.array([-0.03, 0.002, -0.021]))
    H = model.H(POSE)
    r = model.h(POSE)
    fd1, fd2 = _fd_jacobian(model, POSE, 1e-3), _fd_jacobian(model, POSE, 5e-4)
    seen = r < model.expected.max_range_m
    smooth = seen & np.all(np.abs(fd1 - fd2) < 2e-3, axis=1)   # beams away from edges (no jump in +-1 mm)
    assert smooth.sum() >= 0.8 * seen.sum() >= 100
    np.testing.assert_allclose(H[smooth], fd1[smooth], atol=5e-3, rtol=1e-3)
    assert np.all(H[~seen] == 0.0)


def test_moved_beams_are_cast_from_the_poses_they_were_taken_from():
    model = lidar().measurement_model(arena())
    deltas = np.zeros((model.dim, 3))
    rng = np.random.default_rng(4)
    picks = rng.choice(model.dim, 8, replace=False)
    deltas[picks] = rng.normal(size=(8, 3)) * [0.05, 0.05, 0.05]
    moved = model.moved(deltas).h(POSE)
    for k in picks:            # the unmoved model evaluated from the pose x (+) delta_k, beam k
        c, s = math.cos(POSE[2]), math.sin(POSE[2])
        d = deltas[k]
        pose_k = POSE + [c * d[0] - s * d[1], s * d[0] + c * d[1], d[2]]
        assert moved[k] == pytest.approx(model.h(pose_k)[k], abs=1e-6)


def test_information_form_update_equals_the_dense_update():
    model = lidar().measurement_model(arena())
    z = model.h(POSE + [0.01, -0.01, 0.01]) + np.random.default_rng(1).normal(size=model.dim) * 0.01
    rows = np.flatnonzero(z < 3.4)
    sub, z = model.subset(rows), z[rows]
    assert sub.dim >= INFORMATION_ROWS
    P = np.array([[4e-4, 1e-5, 2e-6], [1e-5, 3e-4, -1e-6], [2e-6, -1e-6, 1e-4]])
    core = EKFCore(POSE, P, (False, False, True))
    inn = core.innovation(z, sub)
    assert inn.S is None and inn.solve is not None
    H, R = sub.H(POSE), sub.R(POSE)
    S = H @ P @ H.T + R
    nu = z - sub.h(POSE)
    np.testing.assert_allclose(inn.row_variances(), np.diag(S), rtol=1e-12)
    assert inn.nis() == pytest.approx(float(nu @ np.linalg.solve(S, nu)), rel=1e-9)
    core.correct(z, sub, inn)
    K = P @ H.T @ np.linalg.inv(S)
    I_KH = np.eye(3) - K @ H
    np.testing.assert_allclose(core.x, POSE + K @ nu, atol=1e-12)
    np.testing.assert_allclose(core.P, I_KH @ P @ I_KH.T + K @ R @ K.T, atol=1e-15, rtol=1e-9)


def test_subsampling_keeps_every_kth_beam_up_to_the_limit():
    rows = np.flatnonzero(np.random.default_rng(2).random(360) < 0.7)     # ~250 valid beams
    for limit in (1, 7, 90, 120, 249):
        kept = subsample_rows(rows, limit)
        k = math.ceil(rows.size / limit)
        np.testing.assert_array_equal(kept, rows[::k])
        assert limit / 2 < kept.size <= limit
    np.testing.assert_array_equal(subsample_rows(rows, rows.size), rows)
    np.testing.assert_array_equal(subsample_rows(rows, None), rows)


def test_edge_rule_drops_the_beams_beside_a_range_jump():
    predicted = np.array([2.0, 2.01, 2.02, 0.8, 0.81, 0.82, 0.83, 3.0, 3.0])
    rows = np.arange(9)
    np.testing.assert_array_equal(edge_free_rows(predicted, rows, 0.1), [0, 1, 4, 5, 8])
    np.testing.assert_array_equal(edge_free_rows(predicted, np.array([1, 3, 5]), 0.1), [1, 5])


def test_odometry_track_interpolates_the_exact_arc():
    twist = np.array([0.2, 0.0, 0.5])
    track = OdometryTrack(0.0)
    dt = 0.01
    for k in range(1, 51):                      # constant twist: each increment is the exact arc
        track.add(k * dt, arc_poses(np.zeros(3), twist, np.array([dt]))[0])
    times = np.linspace(0.3, 0.5, 11)
    got = track.deltas(times, twist)
    want = arc_poses(np.zeros(3), twist, times - 0.5)            # from the state (t = 0.5) back
    np.testing.assert_allclose(got, want, atol=2e-6)
    ahead = track.deltas(np.array([0.52]), twist)               # beyond the last knot: the twist
    np.testing.assert_allclose(ahead[0], [0.004, 0.0, 0.01], atol=1e-6)


def _rotating_update(timing: str, kind: str = "ekf"):
    """One scan taken while turning at 0.5 rad/s (head period 0.2 s), the filter at the true pose
    with the odometry of that motion: the report and the heading error after the update."""
    sensor = lidar(0.2)
    twist = np.array([0.1, 0.0, 0.5])
    t = 1.0
    truth = Truth(t, POSE.copy(), twist, np.zeros(2), np.zeros(2))
    rng = np.random.default_rng(3)
    sensor.reset(rng)
    m = sensor.measure(truth, arena(), rng)
    spec = {"type": kind, "updates": [{"sensor": "lidar", "beam_timing": timing}],      # scans: gate rows by default
            "initial_sigma_xy_m": 0.02, "initial_sigma_phi_deg": 1.0}
    if kind == "pf":
        spec.update(particles=1000, range_likelihood={"sigma_hit_m": 0.05, "max_beams": 90})
    est = make_estimator(spec, None, {"lidar": sensor}, arena(), Belief(0.0, arc_poses(POSE, twist, np.array([-t]))[0]),
                         "<t>")
    if kind == "pf":
        est.reset(np.random.default_rng(5))
    dt = 0.02
    start = arc_poses(POSE, twist, np.array([-t]))[0]
    for k in range(1, 51):                 # the filter's odometry: the exact increments, no noise
        est._propagate(arc_poses(np.zeros(3), twist, np.array([dt]))[0], k * dt)
        if kind != "pf":
            est.core.set(arc_poses(start, twist, np.array([k * dt]))[0], est.core.P)
    rep = est.update(m)
    return rep, float(est.core.x[2] - POSE[2])


def test_per_beam_timing_removes_the_heading_bias_of_a_rotating_head():
    rep_beam, err_beam = _rotating_update("per_beam")
    rep_read, err_read = _rotating_update("reading")
    # all beams at the reading time: the scan looks turned back by up to omega * period = 5.7 deg;
    # the beams that still pass their gate pull the heading back by most of a degree
    assert err_read < -math.radians(0.5)
    assert rep_read.dim < 0.75 * rep_beam.dim                 # and many beams fail their gate
    # each beam at its own pose: no bias, and the scan's NIS is what its dimension says
    assert abs(err_beam) < math.radians(0.1)
    assert rep_beam.accepted and rep_beam.nis < 1.3 * rep_beam.dim


def test_the_ukf_and_the_particle_filter_take_the_same_per_beam_path():
    rep, err = _rotating_update("per_beam", "ukf")
    assert rep.accepted and abs(err) < math.radians(0.1)
    _, err_read = _rotating_update("reading", "ukf")
    assert err_read < -math.radians(0.5)
    # the particle filter (prediction noise on, no state reset): the likelihood field weighs each
    # beam's end point from the pose it was taken at, so the weighted mean heading is unbiased
    errs = {t: _rotating_update(t, "pf")[1] for t in ("per_beam", "reading")}
    assert abs(errs["per_beam"]) < math.radians(0.5) and errs["reading"] < errs["per_beam"] - math.radians(0.5)


def _run(period: float, duration: float, seed: int = 1, timing: str | None = None):
    from wmr_sense.sim.loop import run_loop
    from wmr_sense.sim.run import summarize
    from wmr_sense.sim.scenario import load_scenario

    over = {"duration_s": duration, "seed": seed, "sensors.lidar.scan_period_s": period}
    if timing is not None:
        est = load_yaml(ROOT / "estimators" / "ekf_odometry_lidar.yaml")
        est["updates"] = [dict(est["updates"][0], beam_timing=timing)]
        over["estimator"] = est
    sc = load_scenario(ROOT / "scenarios" / "estimation_clutter.yaml", over)
    result = run_loop(sc)
    s = summarize(sc, result)
    reps = [rep for _, rep in result.log.updates if rep.sensor == "lidar"]
    sig = result.log.signals()
    err = np.angle(np.exp(1j * (np.asarray(sig["est_phi"]) - np.asarray(sig["true_phi"]))))
    return s, reps, err


def _check_closed_loop(s, reps, duration):
    assert len(reps) >= 5 * duration - 1                     # 5 scans per second, every one used
    assert np.mean([r.accepted for r in reps]) >= 0.9
    gate = s["estimation"]["gate"]["lidar"]
    assert gate["accepted"] >= 0.9 * (gate["accepted"] + gate["rejected"])   # beams passing their gate
    assert s["estimation"]["nees_share_in_band"] >= 0.9
    assert not [e for e in s["events"] if e.get("kind") == "divergence"]


@pytest.mark.parametrize("period", [0.0, 0.2])
def test_a_360_beam_scan_in_clutter_is_accepted_and_consistent(period):
    s, reps, _ = _run(period, 12.0)
    _check_closed_loop(s, reps, 12.0)


@pytest.mark.slow
@pytest.mark.parametrize("seed", [2, 3, 4])
@pytest.mark.parametrize("period", [0.0, 0.2])
def test_a_360_beam_scan_in_clutter_over_a_minute(period, seed):
    s, reps, _ = _run(period, 60.0, seed)
    _check_closed_loop(s, reps, 60.0)


@pytest.mark.slow
def test_closed_loop_heading_bias_with_and_without_per_beam_timing():
    _, _, err_beam = _run(0.2, 20.0, timing="per_beam")
    s_read, _, err_read = _run(0.2, 20.0, timing="reading")
    assert abs(np.mean(err_beam[20:])) < math.radians(0.1)
    assert np.mean(err_read[20:]) < -math.radians(0.5)        # turning CCW: the scan lags behind
    assert s_read["estimation"]["nees_share_in_band"] < 0.5
