"""The laser scanner's documented rules at their edges, against hand geometry and closed forms:
beam bearings and times, the rays a scan asks for, the sweep's poses (the SE(2) arc near
omega = 0, the truth history's knots), reach at oblique incidence, the minimum-range gate, the
model's time offsets and R, reading points on the room's walls; and the pole extractor's rules
(segments, neighbours, chord, radius, centre behind the points) on scans built by hand."""
from __future__ import annotations

import math

import numpy as np
import pytest

from wmr_sense.config import deg
from wmr_sense.sensors.base import FailureWindow, Measurement, MotionHistory, MountSpec
from wmr_sense.sensors.laser import HISTORY_KNOTS, arc_poses, poses_at
from wmr_sense.sensors.loader import sensor_from_dict
from wmr_sense.config import load_yaml
from range_helpers import ROOT, calibration, rng, room_range, sensor, truth

QUIET = dict(noise=[], sigma_fraction=0.0, mixed_pixels=False)


def mounted(preset="laser_indoor", xyz=(0.2, -0.1, 2.2), yaw_deg=25.0, failures=None, name="lidar", **over):
    data = {**load_yaml(ROOT / "sensors" / f"{preset}.yaml"), **over}
    return sensor_from_dict(name, data, "laser", "", MountSpec(xyz=xyz, rpy_deg=(0.0, 0.0, yaw_deg)), failures)


def test_bearings_span_the_field_of_view_and_a_full_turn_has_no_duplicate():
    for fov, res, n in ((359.5, 0.5, 720), (359.0, 0.5, 719), (90.0, 0.25, 361)):
        b = sensor("laser_indoor", fov_deg=fov, resolution_deg=res).bearings
        assert len(b) == n
        np.testing.assert_allclose(b[[0, -1]], [-deg(fov) / 2, deg(fov) / 2], atol=1e-12)
        np.testing.assert_allclose(np.diff(b), deg(res), atol=1e-12)
    full = sensor("laser_indoor", fov_deg=360.0, resolution_deg=0.5).bearings
    assert len(full) == 720 and full[0] == pytest.approx(-math.pi) and full[-1] == pytest.approx(math.pi - deg(0.5))


def test_beam_times_offsets_and_the_rays_a_scan_asks_for():
    """t_i = t - (n - 1 - i) T res / 360 deg; the model's offsets are t_i - t; one ray per beam (three
    with mixed pixels), each ray stamped with its beam's time; a still mirror stamps nothing."""
    period, res = 0.1, 0.25
    for mixed, k in ((False, 1), (True, 3)):
        s = mounted(scan_period_s=period, resolution_deg=res, fov_deg=90.0, noise=[], mixed_pixels=mixed)
        n = s.n_beams
        dt = period * res / 360.0
        want = 2.0 - (n - 1 - np.arange(n)) * dt
        np.testing.assert_allclose(s.beam_times(2.0), want, rtol=0, atol=1e-15)
        assert s.sweep_s == pytest.approx((n - 1) * dt, rel=1e-12)
        req = s.ray_request(truth(0.5, 0.2, 10.0, t=2.0, twist=(0.3, 0.0, 0.4)), rng())
        assert req.directions.shape == (n * k, 3) and req.origins.shape == (n * k, 3)
        np.testing.assert_allclose(req.times, np.repeat(want, k), rtol=0, atol=1e-15)
        model = s.measurement_model(calibration())
        np.testing.assert_allclose(model.time_offsets, want - 2.0, rtol=0, atol=1e-15)
        assert model.sweeps
    still = mounted(scan_period_s=0.0, fov_deg=90.0, **QUIET)
    req = still.ray_request(truth(0.5, 0.2, 10.0, t=2.0, twist=(0.3, 0.0, 0.4)), rng())
    assert req.times is None and req.directions.shape == (still.n_beams, 3)
    assert np.array_equal(still.measurement_model(calibration()).time_offsets, np.zeros(still.n_beams))


def test_static_rays_leave_the_mount_along_the_bearings():
    s = mounted(**QUIET, fov_deg=90.0, scan_period_s=0.0)
    x, y, phi = 0.5, -0.4, 0.3
    req = s.ray_request(truth(x, y, math.degrees(phi)), rng())
    origin = [x + math.cos(phi) * 0.2 + math.sin(phi) * 0.1, y + math.sin(phi) * 0.2 - math.cos(phi) * 0.1, 2.2]
    np.testing.assert_allclose(req.origins, np.tile(origin, (s.n_beams, 1)), atol=1e-12)
    a = phi + deg(25.0) + s.bearings
    np.testing.assert_allclose(req.directions, np.column_stack([np.cos(a), np.sin(a), np.zeros_like(a)]), atol=1e-12)
    assert req.max_range == 5.6


def test_swept_rays_leave_each_beams_pose_on_the_arc():
    """scan_period > 0 and no history: beam i from the pose reached by the constant twist arc
    back over t - t_i, origin = pose + Rz(phi_i) lever at the mount height."""
    s = mounted(scan_period_s=0.5, fov_deg=90.0, resolution_deg=1.0, **QUIET)
    tw = (0.6, 0.1, 1.5)
    tr = truth(0.5, -0.4, 20.0, t=3.0, twist=tw)
    req = s.ray_request(tr, rng())
    from wmr_sense.robots.base import se2_exp_step
    for i in (0, 30, 90):
        dt = -(s.n_beams - 1 - i) * 0.5 / 360.0
        p = se2_exp_step(np.array([0.5, -0.4, math.radians(20.0)]), np.array(tw), dt)
        c, si = math.cos(p[2]), math.sin(p[2])
        np.testing.assert_allclose(req.origins[i], [p[0] + 0.2 * c + 0.1 * si, p[1] + 0.2 * si - 0.1 * c, 2.2], atol=1e-12)
        a = p[2] + deg(25.0) + s.bearings[i]
        np.testing.assert_allclose(req.directions[i], [math.cos(a), math.sin(a), 0.0], atol=1e-12)


def test_the_arc_near_zero_turn_rate_is_the_exponential_to_rounding():
    """|omega dt| < 1e-6 takes the series of sin(th)/th and (1 - cos th)/th: they must agree with
    the closed forms (written without cancellation, 2 sin^2(th/2)/th) to a few ulp."""
    v = 1.0e3
    for omega, dt in ((1e-9, 0.2), (9.9e-7, 1.0), (-9.0e-7, 1.0), (4e-7, -2.0)):
        th = omega * dt
        sinc, cosc = math.sin(th) / th, 2.0 * math.sin(th / 2) ** 2 / th
        got = arc_poses(np.zeros(3), (v, 0.0, omega), np.array([dt]))[0]
        np.testing.assert_allclose(got[:2], [sinc * v * dt, cosc * v * dt], rtol=2e-15, atol=0)
        got = arc_poses(np.zeros(3), (0.0, v, omega), np.array([dt]))[0]
        np.testing.assert_allclose(got[:2], [-cosc * v * dt, sinc * v * dt], rtol=2e-15, atol=0)
        assert got[2] == th
    assert arc_poses(np.array([1.0, 2.0, 0.3]), (0.5, 0.0, 0.2), np.array([0.0])).tolist() == [[1.0, 2.0, 0.3]]


class Circle(MotionHistory):
    """A robot on a circle of radius 2 m at 1.2 rad/s, heading tangent (yaw crosses +-pi)."""

    def __init__(self):
        self.asked = []

    def pose(self, t):
        a = 1.2 * t
        return np.array([2.0 * math.cos(a), 2.0 * math.sin(a), math.remainder(a + math.pi / 2, 2 * math.pi)])

    def poses_at(self, times):
        self.asked.append(np.array(times, dtype=float))
        return np.array([self.pose(float(t)) for t in times])


def test_history_poses_are_exact_at_the_knots_and_sampled_at_most_64_times():
    h = Circle()
    t_end = 1.3                                              # yaw near pi: unwrapped, not averaged through 0
    few = t_end - np.arange(9, -1, -1) * 0.02                # 10 beams: one knot per beam
    tr = truth(*h.pose(t_end)[:2], math.degrees(h.pose(t_end)[2]), t=t_end, history=h)
    got = poses_at(tr, few)
    want = np.array([h.pose(t) for t in few])
    np.testing.assert_allclose(got[:, :2], want[:, :2], atol=1e-12)
    np.testing.assert_allclose(np.remainder(got[:, 2] - want[:, 2] + math.pi, 2 * math.pi) - math.pi, 0.0, atol=1e-12)
    assert np.all(np.abs(np.diff(got[:, 2])) < 0.05)
    np.testing.assert_allclose(h.asked[-1], few, atol=1e-15)
    many = t_end - np.arange(999, -1, -1) * 1e-4
    got = poses_at(tr, many)
    knots = h.asked[-1]
    assert len(knots) == HISTORY_KNOTS == 64
    np.testing.assert_allclose(knots, np.linspace(many[0], many[-1], 64), atol=1e-15)
    step = (many[-1] - many[0]) / 63
    err = np.hypot(*(got[:, :2] - np.array([h.pose(t) for t in many])[:, :2]).T)
    assert err.max() <= 2.0 * (1.2 * step) ** 2 / 8 * 1.001          # chord error of a 2 m circle


def test_reach_falls_with_the_cosine_of_incidence():
    """detect 1.5 m at reflectivity 0.8 square on; the matte oblique wall (rho 0.8) met at 30 deg
    from y = -2: reach 1.5 sqrt(cos 30 deg) = 1.396 m."""
    s = sensor("laser_indoor", z=1.0, fov_deg=10.0, detect_range_m=1.5, detect_reflectivity=0.8, **QUIET)
    reach = 1.5 * math.sqrt(math.cos(math.radians(30.0)))
    c = s.n_beams // 2
    near = s.measure(truth(3.5 - reach + 0.015, -2.0, 0.0), calibration(), rng())
    far = s.measure(truth(3.5 - reach - 0.015, -2.0, 0.0), calibration(), rng())
    assert near.extra["beam_valid"][c] and near.value[c] == pytest.approx(reach - 0.015, abs=1e-5)
    assert not far.extra["beam_valid"][c] and far.value[c] == 5.6


def test_a_return_at_exactly_the_minimum_range_is_kept():
    w = calibration()
    s = sensor("laser_indoor", z=1.0, fov_deg=10.0, min_range_m=0.5, detect_range_m=None, **QUIET)
    tr = truth(0.0, 0.0, 0.0)
    req = s.ray_request(tr, rng())
    hits = w.cast(req.origins, req.directions, req.max_range)
    hits.distance[:] = [0.5, 0.5 - 1e-9, 0.5 + 1e-9] * (s.n_beams // 3) + [0.5] * (s.n_beams % 3)
    value, valid, extra = s.from_hits(req, hits, tr, w, rng())
    assert valid
    assert extra["beam_valid"].tolist() == (hits.distance >= 0.5).tolist()
    assert np.all(value[extra["beam_valid"]] >= 0.5) and np.all(value[~extra["beam_valid"]] == 5.6)


def test_each_beam_draws_its_own_noise_and_stateful_noise_is_reset():
    w, tr = calibration(), truth(0.0, 0.0, 0.0)
    exact = sensor("laser_sick_lms200", z=2.2, **QUIET).measure(tr, w, rng()).value
    white = sensor("laser_sick_lms200", z=2.2, mixed_pixels=False, noise=[{"type": "white", "sigma": 0.01}])
    err = white.measure(tr, w, rng(3)).value - exact
    assert err.std() == pytest.approx(0.01, rel=0.12) and len(np.unique(err)) == len(err)
    biased = sensor("laser_sick_lms200", z=2.2, mixed_pixels=False, noise=[{"type": "bias", "sigma": 0.05}])
    biased.reset(rng(1))
    b1 = biased.measure(tr, w, rng(5)).value - exact
    b2 = biased.measure(tr, w, rng(6)).value - exact
    np.testing.assert_allclose(b1, b2, atol=1e-12)           # one bias per beam for the run
    assert b1.std() == pytest.approx(0.05, rel=0.2)
    biased.reset(rng(2))
    assert not np.allclose(biased.measure(tr, w, rng(5)).value - exact, b1)


def test_name_failure_window_and_validity():
    s = mounted(failures=[FailureWindow(start_s=1.0, end_s=2.0)], name="front", **QUIET)
    ok = s.measure(truth(0.0, 0.0, 0.0, t=0.5), calibration(), rng())
    assert ok.sensor == "front" and ok.valid
    down = s.measure(truth(0.0, 0.0, 0.0, t=1.5), calibration(), rng())
    assert not down.valid and np.all(np.isnan(down.value))


def test_model_ranges_and_R_follow_the_mount_and_the_noise():
    s = mounted("laser_sick_lms200", fov_deg=360.0, mixed_pixels=False, sigma_fraction=0.01)
    model = s.measurement_model(calibration())
    assert s.measurement_model() is None
    pose = np.array([0.3, 0.2, 0.4])
    ox = pose[0] + math.cos(pose[2]) * 0.2 + math.sin(pose[2]) * 0.1
    oy = pose[1] + math.sin(pose[2]) * 0.2 - math.cos(pose[2]) * 0.1
    ref = np.array([room_range(ox, oy, pose[2] + deg(25.0) + a) for a in s.bearings])
    clean = ref[:, 1].astype(bool)
    z = model.h(pose)
    np.testing.assert_allclose(z[clean], ref[clean, 0], atol=1.5e-3)
    chain = 0.005 ** 2 + 0.01 ** 2 / 12
    np.testing.assert_allclose(np.diag(model.R(pose)), (0.01 * z) ** 2 + chain, rtol=1e-9)
    np.testing.assert_allclose(np.diag(model.R()), (0.01 * 80.0) ** 2 + chain, rtol=1e-9)


def test_reading_points_lie_on_the_walls_they_were_read_from():
    w = calibration()
    s = mounted("laser_sick_lms200", fov_deg=360.0, max_range_m=4.6, **QUIET)
    tr = truth(0.3, 0.2, math.degrees(0.4))
    m = s.measure(tr, w, rng())
    valid = m.extra["beam_valid"]
    assert 100 < valid.sum() < s.n_beams                     # the 4.6 m gate loses the far walls
    pts = s.reading_points(m, tr)
    assert pts.shape == (valid.sum(), 3)
    np.testing.assert_allclose(pts[:, 2], 2.2, atol=1e-12)
    ox = 0.3 + math.cos(0.4) * 0.2 + math.sin(0.4) * 0.1
    oy = 0.2 + math.sin(0.4) * 0.2 - math.cos(0.4) * 0.1
    ref = np.array([room_range(ox, oy, 0.4 + deg(25.0) + a) for a in s.bearings])[valid]
    a = 0.4 + deg(25.0) + s.bearings[valid]
    np.testing.assert_allclose(pts[:, :2], np.column_stack([ox + ref[:, 0] * np.cos(a), oy + ref[:, 0] * np.sin(a)]),
                               atol=2e-3)
    plain = Measurement("lidar", 0.0, m.value, True, "m")    # no beam_valid: every beam
    assert s.reading_points(plain, tr).shape == (s.n_beams, 3)


# ----------------------------------------------------------------------------- pole extraction
from wmr_sense.sensors.landmarks import _fit_circle, extract_poles   # noqa: E402

STEP = 0.01
BEARINGS = np.round(np.arange(-1.0, 1.0 + STEP / 2, STEP), 12)      # 201 beams, 0.01 rad apart


def circle_range(b, centre, radius):
    """Distance along bearing b to a circle (inf on a miss)."""
    d = np.array([math.cos(b), math.sin(b)])
    c = np.asarray(centre, float)
    half = d @ c
    disc = half * half - (c @ c - radius * radius)
    return half - math.sqrt(disc) if disc >= 0 and half > 0 else math.inf


def scan(poles, bearings=BEARINGS, background=6.0):
    """Ranges of a scan of circles (centre, radius) in front of a round wall at ``background``."""
    r = np.full(len(bearings), background)
    for centre, radius in poles:
        r = np.minimum(r, [circle_range(b, centre, radius) for b in bearings])
    return r


def polar(rng_, bearing):
    return np.array([rng_ * math.cos(bearing), rng_ * math.sin(bearing)])


def beams_on(r, bearings, centre, radius):
    idx = np.flatnonzero(np.abs(np.hypot(*(np.column_stack([r * np.cos(bearings), r * np.sin(bearings)])
                                            - centre).T) - radius) < 1e-9)
    return idx[0], idx[-1]


def test_poles_are_found_at_their_exact_centres_whatever_their_neighbours():
    """Four circles: at the scan's start and end (no neighbour there), one whose neighbours are
    invalid beams reading 0 (a device's "no return"), one whose right neighbour is invalid with
    a range 1 cm behind its last point (and must not be joined), each after invalid beams."""
    poles = [(polar(2.0, -0.985), 0.1), (polar(2.5, -0.4), 0.1), (polar(1.5, 0.305), 0.08), (polar(3.0, 0.985), 0.12)]
    r = scan(poles)
    ok = np.ones(len(r), bool)
    spans = [beams_on(r, BEARINGS, c, rad) for c, rad in poles]
    assert spans[0][0] == 0 and spans[3][1] == len(r) - 1
    for i, j in spans[1:3]:
        ok[i - 1], r[i - 1] = False, 0.0                       # "no return" read as 0 m
    i, j = spans[2]
    ok[j + 1], r[j + 1] = False, r[j] + 0.01                  # invalid, in the segment's range
    ok[100] = False                                          # a lone invalid beam in the background
    found = extract_poles(r, ok, BEARINGS, 0.15, 4, 0.3)
    assert len(found) == 4
    for (rg, br, rad, mid), (c, radius), (i, j) in zip(found, poles, spans):
        assert rg == pytest.approx(np.linalg.norm(c), abs=1e-9)
        assert br == pytest.approx(math.atan2(c[1], c[0]), abs=1e-9)
        assert rad == pytest.approx(radius, abs=1e-9)
        assert mid == (i + j) // 2
    assert extract_poles(r.tolist(), ok.astype(int).tolist(), BEARINGS.tolist(), 0.15, 4, 0.3) == found


def test_a_segment_with_a_nearer_neighbour_is_not_a_pole():
    """A one-beam object 0.5 m in front just beside the circle (the circle does not stand in
    front of it), on either side, with the far wall one beam further out."""
    for side in (-1, 1):
        c = polar(2.5, 0.0)
        r = scan([(c, 0.1)])
        i, j = beams_on(r, BEARINGS, c, 0.1)
        k = i - 1 if side < 0 else j + 1
        r[k] = r[i if side < 0 else j] - 0.5
        assert extract_poles(r, np.ones(len(r), bool), BEARINGS, 0.15, 4, 0.3) == []
        r[k] = 6.0
        assert len(extract_poles(r, np.ones(len(r), bool), BEARINGS, 0.15, 4, 0.3)) == 1


def test_segment_size_rules_at_their_boundaries():
    """min_points beams exactly make a pole, one fewer do not (also deep in the scan); a step of
    exactly jump_m stays inside the segment."""
    b = np.round(np.arange(-1.0, 1.0 + 0.015, 0.03), 12)
    four = polar(2.0, b[50] + 0.015)                         # between two beams: 4 beams on it
    three = polar(2.0, b[20])                                # on a beam: 3 beams on it
    r = scan([(four, 0.1), (three, 0.1)], b)
    i, j = beams_on(r, b, four, 0.1)
    assert j - i + 1 == 4 and np.subtract(*beams_on(r, b, three, 0.1)[::-1]) + 1 == 3
    found = extract_poles(r, np.ones(len(r), bool), b, 0.15, 4, 0.3)
    assert [f[3] for f in found] == [(i + j) // 2]
    assert extract_poles(r, np.ones(len(r), bool), b, 0.15, 5, 0.3) == []
    assert len(extract_poles(r, np.ones(len(r), bool), b, 0.15, 3, 0.3)) == 2
    c = polar(2.0, 0.0)
    r = scan([(c, 0.1)])
    i, j = beams_on(r, BEARINGS, c, 0.1)
    jump = float(np.abs(np.diff(r[i:j + 1])).max())
    assert len(extract_poles(r, np.ones(len(r), bool), BEARINGS, jump, 4, 0.3)) == 1


def test_a_segment_longer_than_two_max_radii_is_not_a_pole_whatever_circle_fits():
    """2000 beams on a 0.1 m circle plus one point either side 0.17 rad out: the fitted circle is
    small (radius ~0.106), but the segment's chord, 0.68 m, exceeds 2 x 0.3 m."""
    c = np.array([2.0, 0.0])
    half = math.asin(0.1 / 2.0) * 0.95
    bp = np.linspace(-half, half, 2000)
    b = np.r_[-0.5, -0.17, bp, 0.17, 0.5]
    r = np.r_[6.0, 2.0, [circle_range(x, c, 0.1) for x in bp], 2.0, 6.0]
    pts = np.column_stack([r * np.cos(b), r * np.sin(b)])[1:-1]
    centre, rad = _fit_circle(pts)
    assert 0 < rad < 0.3 and np.linalg.norm(centre) > r[1:-1].mean()
    assert np.linalg.norm(pts[-1] - pts[0]) > 0.6
    assert extract_poles(r, np.ones(len(r), bool), b, 0.15, 4, 0.3) == []
    assert len(extract_poles(r, np.ones(len(r), bool), b, 0.15, 4, 0.35)) == 1


def test_round_objects_too_big_or_hollow_are_not_poles():
    """A 0.5 m radius cylinder seen over a 0.5 m chord (neighbours invalid) and the inside of a
    curved wall (centre in front of the points) give nothing; the same scan with max_radius 0.6
    gives the cylinder."""
    c = polar(3.0, 0.0)
    r = scan([(c, 0.5)])
    ok = np.abs(BEARINGS) <= 0.085
    r[~ok] = 0.0
    pts = np.column_stack([r[ok] * np.cos(BEARINGS[ok]), r[ok] * np.sin(BEARINGS[ok])])
    assert np.linalg.norm(pts[-1] - pts[0]) < 0.6
    assert extract_poles(r, ok, BEARINGS, 0.15, 4, 0.3) == []
    big = extract_poles(r, ok, BEARINGS, 0.15, 4, 0.6)
    assert len(big) == 1 and big[0][2] == pytest.approx(0.5, abs=1e-9)
    hollow = np.zeros(len(BEARINGS))                         # the far side of a circle centred 0.3 m ahead
    hollow[ok] = 0.3 * np.cos(BEARINGS[ok]) + np.sqrt(0.25 - 0.09 * np.sin(BEARINGS[ok]) ** 2)
    assert extract_poles(hollow, ok, BEARINGS, 0.15, 4, 0.6) == []


def test_the_circle_fit_is_the_geometric_least_squares_circle():
    """Noisy points on an arc: the fit minimizes sum (|p - c| - r)^2, as a general least-squares
    solver finds it."""
    from scipy.optimize import least_squares
    g = np.random.default_rng(0)
    ang = np.linspace(math.pi - 1.0, math.pi + 1.0, 25) + 0.245
    c0 = np.array([2.0, 0.5])
    pts = c0 + 0.1 * np.column_stack([np.cos(ang), np.sin(ang)]) + g.normal(0, 0.003, (25, 2))
    ref = least_squares(lambda p: np.hypot(*(pts - p[:2]).T) - p[2], [2.0, 0.5, 0.1], xtol=1e-15, ftol=1e-15,
                        gtol=1e-15).x
    c, rad = _fit_circle(pts)
    np.testing.assert_allclose([*c, rad], ref, atol=1e-9)


# ----------------------------------------------------------------------------- the landmark sensor
def landmark_laser(**kw):
    return mounted("laser_sick_lms200", xyz=(0.15, 0.05, 0.5), yaw_deg=10.0, type="laser_landmarks", fov_deg=360.0,
                   **{**QUIET, **kw})


def test_landmark_rows_ids_radii_points_and_observations():
    w = calibration()
    s = landmark_laser()
    pose = np.array([0.2, -0.1, math.radians(25.0)])
    tr = truth(*pose[:2], math.degrees(pose[2]))
    m = s.measure(tr, w, rng())
    names = [lm.name for lm in w.landmarks]
    rows = np.asarray(m.value)
    assert m.valid and rows.shape[1] == 3
    ids = rows[:, 2].astype(int)
    assert set(ids) <= {-1, names.index("lm_yellow"), names.index("lm_cyan")} | set(range(len(names)))
    assert {names.index("lm_yellow"), names.index("lm_cyan")} <= set(ids) and -1 in ids
    assert all(i == -1 or names[i].startswith("lm_") for i in ids)
    radii = dict(zip(ids, m.extra["radius_m"]))
    assert radii[names.index("lm_yellow")] == pytest.approx(0.1, abs=3e-3)
    assert radii[-1] == pytest.approx(0.25, abs=3e-3)       # the pillar, no landmark id
    pts = s.reading_points(m, tr)                            # the centres, on the map
    for i, p in zip(ids, pts):
        want = (-2.5, -1.5) if i == -1 else tuple(w.landmarks[i].position[:2])
        if i == -1 and abs(p[0] + 2.5) > 0.05:
            continue
        np.testing.assert_allclose(p, [*want, 0.5], atol=5e-3)
    obs = s.observe(m, w)
    assert obs.gate_parts and list(obs.keys) == [int(i) for i in ids if i >= 0]
    for (z, model), lid in zip(obs.parts, obs.keys):
        np.testing.assert_allclose(model.residual(z, model.h(pose)), 0.0, atol=5e-3)
        np.testing.assert_allclose(model.landmark, w.landmarks[lid].position[:2])
        assert model.mount.xy == pytest.approx((0.15, 0.05)) and model.mount.yaw == pytest.approx(math.radians(10.0))
        np.testing.assert_allclose(model.R(), np.diag([0.02 ** 2, math.radians(0.5) ** 2]))
    blind = s.observe(m, None)                               # no map: the landmark is a state's
    assert [p[1].landmark for p in blind.parts] == [None] * len(blind.parts)
    assert s.measurement_model(w) is None and s.measurement_model(None, 0) is None
    k = names.index("lm_cyan")
    np.testing.assert_allclose(s.measurement_model(w, k).landmark, w.landmarks[k].position[:2])


def test_landmark_readings_with_none_one_or_unassociated_rows():
    w = calibration()
    s = landmark_laser(max_range_m=1.0)
    none = s.measure(truth(0.0, 0.0, 0.0), w, rng())         # nothing round within 1 m
    assert not none.valid and np.asarray(none.value).shape == (0, 3)
    one = s.measure(truth(2.0, -0.9, -90.0), w, rng())       # lm_yellow 0.6 m ahead only
    assert one.valid and np.asarray(one.value).shape == (1, 3)
    assert s.observe(Measurement("lidar", 0.0, [[2.0, 0.1, -1.0], [np.nan, 0.0, 3.0]], True, "m, rad, id"), w) is None
    obs = s.observe(Measurement("lidar", 0.0, [[2.0, 0.1, -1.0], [1.5, 0.2, 3.0]], True, "m, rad, id"), w)
    assert obs.keys == (3,) and obs.parts[0][0].tolist() == [1.5, 0.2]
    first = s.observe(Measurement("lidar", 0.0, [[1.2, -0.3, 0.0]], True, "m, rad, id"), w)   # landmark 0 counts
    assert first.keys == (0,) and np.allclose(first.parts[0][1].landmark, w.landmarks[0].position[:2])


def test_noisy_readings_are_clipped_to_the_range_gate_and_density_noise_uses_the_scan_period():
    w = calibration()
    g = rng(21)
    near = sensor("laser_indoor", z=1.0, fov_deg=10.0, min_range_m=0.5, detect_range_m=None, mixed_pixels=False,
                  noise=[{"type": "white", "sigma": 0.05}])
    z = np.concatenate([near.measure(truth(4.48, 0.0, 0.0), w, g).value for _ in range(10)])   # wall 0.52 m ahead
    assert z.min() == 0.5 and np.mean(z == 0.5) > 0.2
    far = sensor("laser_indoor", z=1.0, fov_deg=2.0, detect_range_m=None, mixed_pixels=False,
                 noise=[{"type": "white", "sigma": 0.05}])
    z = np.concatenate([far.measure(truth(-0.55, 0.0, 0.0), w, g).value for _ in range(10)])   # wall 5.55 m ahead
    assert z.max() == 5.6 and np.mean(z == 5.6) > 0.2
    dens = sensor("laser_indoor", z=1.0, fov_deg=10.0, detect_range_m=None, mixed_pixels=False,
                  noise=[{"type": "white_density", "sigma_per_sqrt_s": 0.003}])
    exact = sensor("laser_indoor", z=1.0, fov_deg=10.0, detect_range_m=None, **QUIET).measure(truth(3.0, 0.0, 0.0), w, g)
    err = np.concatenate([dens.measure(truth(3.0, 0.0, 0.0), w, g).value - exact.value for _ in range(40)])
    assert err.std() == pytest.approx(0.003 * math.sqrt(10.0), rel=0.06)      # sigma_d / sqrt(1 / rate_hz)
