"""Odometry from ticks for every drive (book Sec 12.5) and the UMBmark square (Borenstein)."""
import math

import numpy as np
import pytest

from sensor_helpers import robot, sensor, truth
from wmr_sense.config import parse
from wmr_sense.estimators.dead_reckoning import Odometry, OdometrySpec
from wmr_sense.robots.base import se2_exp_step
from wmr_sense.robots.omni3 import Omni3
from wmr_sense.sensors import odometry as odo
from wmr_sense.sensors.encoders import diameter_factors
from wmr_sense.belief import Belief


def test_diff_drive_straight_and_turn_relations():
    assert odo.diff_drive_increment(0.3, 0.3, 0.2).tolist() == [0.3, 0.0, 0.0]
    dx, _, dphi = odo.diff_drive_increment(0.1, 0.5, 0.2)
    assert dx == pytest.approx(0.3) and 0.5 - 0.1 == pytest.approx(2 * 0.2 * dphi)   # (12.18b)


def test_full_circle_closes_with_midpoint_heading():
    a, R, n = 0.165, 1.0, 400
    dphi = 2 * math.pi / n
    pose = np.zeros(3)
    for _ in range(n):
        pose = odo.integrate(pose, odo.diff_drive_increment((R - a) * dphi, (R + a) * dphi, a))
    assert np.hypot(pose[0], pose[1]) < 1e-9
    # the midpoint chord length differs from the arc by O(dphi^2): still on the circle
    mid = np.zeros(3)
    for _ in range(n // 2):
        mid = odo.integrate(mid, odo.diff_drive_increment((R - a) * dphi, (R + a) * dphi, a))
    assert mid[1] == pytest.approx(2 * R, rel=1e-4)


def test_ackerman_corrected_wheel_form_equals_steering_form_and_book_form_needs_D_eq_2a():
    """Rear wheels of a car turning about R = D / tan(psi) travel (R -+ a) dphi."""
    a, D, psi, dphi = 0.18, 0.5, math.radians(20), 0.05
    R = D / math.tan(psi)
    dl1, dl2 = (R - a) * dphi, (R + a) * dphi
    wheel = odo.ackerman_increment(dl1, dl2, a, D)
    steer = odo.ackerman_increment(dl1, dl2, a, D, steer=psi)                 # (12.20)
    book = odo.ackerman_increment(dl1, dl2, a, D, book_form=True)             # printed (12.19b)
    assert wheel == pytest.approx([R * dphi, 0, dphi]) and steer == pytest.approx(wheel)
    assert book[2] == pytest.approx(dphi * 2 * a / D) and abs(book[2] - dphi) > 0.01
    assert odo.ackerman_increment(dl1, dl2, D / 2, D, book_form=True)[2] == pytest.approx(
        odo.ackerman_increment(dl1, dl2, D / 2, D)[2])
    assert odo.tricycle_increment is odo.ackerman_increment


def test_front_wheel_odometry_matches_the_tricycle_model():
    tri = robot("tricycle")
    psi, wdot, dt = math.radians(25), 4.0, 0.01
    state = np.array([0.0, 0.0, 0.3, psi])
    pose = state[:3].copy()
    for _ in range(100):
        state = tri.step(state, [wdot, 0.0], dt)
        pose = odo.integrate(pose, odo.front_wheel_increment(tri.wheel_radius * wdot * dt, psi, tri.wheelbase))
    assert pose == pytest.approx(state[:3], abs=1e-6)


def test_omni3_closed_form_inverts_12_23():
    Rw = 0.178
    rob = Omni3(1.0, Rw, np.radians([0.0, 240.0, 120.0]), robot("omni3").footprint, robot("omni3").limits)
    twist = np.array([0.3, -0.2, 0.7])
    d = rob.wheel_speeds(twist)         # r = 1: wheel travel = (12.23) v_i
    v1 = twist[0] + twist[2] * Rw
    v2 = -twist[0] * 0.5 - twist[1] * math.sqrt(3) / 2 + twist[2] * Rw
    assert d[0] == pytest.approx(v1) and d[1] == pytest.approx(v2)
    assert odo.omni3_increment(*d, Rw) == pytest.approx(twist)
    assert odo.linear_drive_increment(rob, d) == pytest.approx(twist)


@pytest.mark.parametrize("name", ["mecanum", "omni3"])
def test_linear_drives_recover_the_body_motion_from_wheel_rotations(name):
    rob = robot(name)
    twist = np.array([0.2, 0.1, -0.4])
    dt = 0.5
    inc = odo.body_increment(rob, rob.wheel_speeds(twist) * dt)
    assert inc == pytest.approx(twist * dt)


# ---------------------------------------------------------------- UMBmark square

PIONEER = robot()
L_SIDE, V, OMEGA, HZ = 4.0, 0.4, 0.6, 20


def square_wheel_angles(direction):
    """True wheel angles (nominal radius) at HZ along a 4 m square driven with in-place turns,
    ``direction`` +1 CCW, -1 CW; also the motion segments (right, left floor distance)."""
    r, a = PIONEER.wheel_radius, PIONEER.half_track
    segments = []
    for _ in range(4):
        segments.append((L_SIDE, L_SIDE, L_SIDE / V))
        turn = direction * math.pi / 2
        segments.append((a * turn, -a * turn, abs(turn) / OMEGA))
    angles = [np.zeros(2)]
    for sr, sl, dur in segments:
        n = int(math.ceil(dur * HZ))
        for _ in range(n):
            angles.append(angles[-1] + np.array([sr, sl]) / r / n)
    return angles, segments


def run_odometry(direction, ed=1.0, eb=1.0, lines=4096):
    """Odometry estimate at the end of the square (the truth returns to the start)."""
    enc = sensor({"type": "wheel_encoders", "lines_per_rev": lines, "diameter_ratio": ed}, name="enc")
    g = np.random.default_rng(0)
    enc.reset(g)
    spec = parse(OdometrySpec, {"type": "odometry", "wheelbase_ratio": eb}, "<test>")
    est = Odometry(spec, PIONEER, {"enc": enc}, None, Belief(0.0, np.zeros(3)))
    angles, segments = square_wheel_angles(direction)
    est.covs = []
    for k, th in enumerate(angles):
        est.predict(None, 1.0 / HZ, k / HZ)
        est.update(enc.measure(truth(t=k / HZ, wheel_angles=th, rob=PIONEER), None, g))
        est.covs.append(est.belief(k / HZ).cov)
    return est, segments


def independent_odometry(segments, ed, eb):
    """The same wheel motions integrated segment by segment with exact arcs (no ticks, no
    midpoint rule): each wheel's believed travel is its floor distance / (actual/nominal d)."""
    fr, fl = diameter_factors(ed)
    a_nom = PIONEER.half_track / eb
    pose = np.zeros(3)
    for sr, sl, _ in segments:
        dr, dl = sr / fr, sl / fl
        pose = se2_exp_step(pose, [(dr + dl) / 2, 0.0, (dr - dl) / (2 * a_nom)], 1.0)
    return pose


@pytest.mark.parametrize("ed, eb", [(1.0, 1.0), (1.01, 1.0), (1.0, 1.03), (0.995, 0.98)])
@pytest.mark.parametrize("direction", [1, -1])
def test_umbmark_return_error_matches_independent_integration(direction, ed, eb):
    est, segments = run_odometry(direction, ed, eb)
    end = est.belief(0).state
    ref = independent_odometry(segments, ed, eb)
    assert end[:2] == pytest.approx(ref[:2], abs=3e-3)
    assert math.remainder(end[2] - ref[2], 2 * math.pi) == pytest.approx(0.0, abs=1e-3)
    if ed == 1.0 and eb == 1.0:
        assert np.hypot(*end[:2]) < 3e-3


def borenstein_estimates(ed, eb):
    """UMBmark (Borenstein & Feng 1996): from the x return errors eps = truth - odometry of the
    CW and CCW runs, alpha = (x_cw + x_ccw)/(-4L), beta = (x_cw - x_ccw)/(-4L),
    E_b = (pi/2)/(pi/2 - alpha), R = (L/2)/sin(beta/2), E_d = (R + b/2)/(R - b/2)."""
    x = {}
    for d in (-1, 1):
        est, _ = run_odometry(d, ed, eb)
        x[d] = 0.0 - est.belief(0).state[0]
    alpha = (x[-1] + x[1]) / (-4 * L_SIDE)
    beta = (x[-1] - x[1]) / (-4 * L_SIDE)
    b = 2 * PIONEER.half_track
    Eb = (math.pi / 2) / (math.pi / 2 - alpha)
    R = (L_SIDE / 2) / math.sin(beta / 2) if beta else math.inf
    Ed = (R + b / 2) / (R - b / 2) if math.isfinite(R) else 1.0
    return x, Eb, Ed


def test_umbmark_wheelbase_error_is_type_a_and_borenstein_recovers_eb():
    """e_b alone: the CW and CCW clusters lie on opposite sides in x (Type A) and Borenstein's
    E_b equals e_b to first order, while E_d stays 1."""
    x, Eb, Ed = borenstein_estimates(1.0, 1.02)
    assert x[-1] == pytest.approx(x[1], rel=1e-3) and abs(x[1]) > 0.1   # equal x offsets: alpha only
    assert Eb == pytest.approx(1.02, abs=0.002)
    assert Ed == pytest.approx(1.0, abs=0.002)


def test_umbmark_diameter_error_is_type_b_and_borenstein_recovers_ed():
    """e_d alone curves the straight legs (Type B): opposite x offsets for CW and CCW; E_d equals
    e_d to first order (e_d = 1.002 keeps the per-leg curvature beta ~ 1.4 deg, where Borenstein's
    small-angle formulas hold; alpha's second-order residue is ~beta^2)."""
    x, Eb, Ed = borenstein_estimates(1.002, 1.0)
    assert x[-1] * x[1] < 0
    assert Ed == pytest.approx(1.002, abs=1e-4)
    assert Eb == pytest.approx(1.0, abs=1e-3)


def test_odometry_covariance_grows_along_the_path():
    """Heading variance never decreases (F leaves phi alone, Q >= 0); along the first leg the x
    variance is at least the slip variance slip^2 * 4 m; the square ends more uncertain."""
    est, _ = run_odometry(1, 1.0, 1.0, lines=500)
    covs = np.array(est.covs)
    assert np.all(np.diff(covs[:, 2, 2]) > 0)
    assert all(np.linalg.eigvalsh(c).min() > -1e-15 for c in covs)
    leg = int(math.ceil(L_SIDE / V * HZ))
    assert covs[leg, 0, 0] >= est.spec.noise.slip_sigma_m_per_sqrt_m ** 2 * L_SIDE
    assert np.trace(covs[-1]) > np.trace(covs[leg])


@pytest.mark.parametrize("name, u, psi, opts", [
    ("pioneer", [0.4, 0.3], None, {}),
    ("car", [1.0, 0.0], 0.3, {}),
    ("car", [1.0, 0.0], 0.3, {"use_steering": True}),
    ("car_front", [1.0, 0.0], -0.25, {}),
    ("tricycle", [8.0, 0.0], 0.4, {}),
    ("omni3", [0.2, -0.1, 0.5], None, {}),
    ("mecanum", [0.3, 0.2, -0.4], None, {}),
])
def test_odometry_estimator_follows_every_drive(name, u, psi, opts):
    """Wheel angles from the robot model's own kinematics, through 20000-line encoders and the
    estimator, reproduce the model's true pose after 3 s (ticks + midpoint rule: < 5 mm)."""
    rob = robot(name)
    state = rob.initial_state(1.0, -2.0, 0.5)
    if psi is not None:
        state[3] = psi
    enc = sensor({"type": "wheel_encoders", "lines_per_rev": 20000, "steer_resolution_deg": 1e-4}, name="enc")
    g = np.random.default_rng(0)
    enc.reset(g)
    spec = parse(OdometrySpec, {"type": "odometry", **opts}, "<test>")
    est = Odometry(spec, rob, {"enc": enc}, None, Belief(0.0, state.copy()))
    angles, dt = np.zeros(len(rob.wheel_names)), 0.01
    est.update(enc.measure(truth(t=0.0, wheel_angles=angles, rob=rob, state=state), None, g))
    for k in range(1, 301):
        angles = angles + rob.wheel_speeds(rob.input_to_twist(u, state)) * dt
        state = rob.step(state, u, dt)
        est.update(enc.measure(truth(t=k * dt, wheel_angles=angles, rob=rob, state=state), None, g))
    pose = est.belief(0).state
    assert np.hypot(*(pose[:2] - state[:2])) < 5e-3
    assert abs(math.remainder(pose[2] - state[2], 2 * math.pi)) < 2e-3


def test_ticks_to_angle():
    assert odo.ticks_to_angle([2000, -500], 2000) == pytest.approx([2 * math.pi, -math.pi / 2])


@pytest.mark.parametrize("hz", [5, 50])
def test_sampling_rate_error_is_the_midpoint_chord_error(hz):
    """Finite sampling: on a half circle of radius R sampled every dtheta, each midpoint step is
    R (dtheta - 2 sin(dtheta/2)) too long along its mid heading; the odometry's end error equals the
    sum of those vectors (closed form) - about 100x smaller at 50 Hz than at 5 Hz."""
    R, v, a, r = 1.0, 0.5, PIONEER.half_track, PIONEER.wheel_radius
    omega = v / R
    n = int(round(math.pi / omega * hz))
    dth = math.pi / n
    enc = sensor({"type": "wheel_encoders", "lines_per_rev": 200000, "rate_hz": hz}, name="enc")
    g = np.random.default_rng(0)
    enc.reset(g)
    spec = parse(OdometrySpec, {"type": "odometry"}, "<test>")
    est = Odometry(spec, PIONEER, {"enc": enc}, None, Belief(0.0, np.zeros(3)))
    per_step = np.array([(R + a) * dth, (R - a) * dth]) / r
    for k in range(n + 1):
        est.update(enc.measure(truth(t=k / hz, wheel_angles=per_step * k, rob=PIONEER), None, g))
    end = est.belief(0).state[:2]
    true_end = np.array([0.0, 2 * R])                       # CCW half circle from the origin, heading +x
    mids = (np.arange(n) + 0.5) * dth
    delta = R * (dth - 2 * math.sin(dth / 2))
    predicted = delta * np.array([np.cos(mids).sum(), np.sin(mids).sum()])
    assert end - true_end == pytest.approx(predicted, abs=2e-5)


@pytest.mark.parametrize("file", ["robots/pioneer_pan.yaml", "robots/ceiling_camera_robot.yaml"])
def test_plants_built_on_a_diff_drive_have_its_wheel_odometry(file):
    """The pan-camera drive and the disturbed dynamic plant roll on a differential drive's wheels:
    their odometry is (12.14) with their own radius and half track (the drive lookup used to
    strip only a ``_dynamic`` suffix and refused both)."""
    from wmr_sense.config import PROJECT_ROOT
    from wmr_sense.robots.loader import load_robot
    rob = load_robot(str(PROJECT_ROOT / file))
    names = list(rob.wheel_names)
    right, left = names.index(next(n for n in names if "right" in n)), names.index(next(n for n in names if "left" in n))
    dtheta = np.zeros(2)
    dtheta[right], dtheta[left] = 0.3, 0.1              # wheel rotations, rad
    dr, dl, a = rob.wheel_radius * 0.3, rob.wheel_radius * 0.1, rob.half_track
    assert odo.body_increment(rob, dtheta) == pytest.approx([0.5 * (dr + dl), 0.0, (dr - dl) / (2 * a)])


def test_a_drive_without_wheel_odometry_is_refused_by_name():
    from wmr_sense.robots.base import RobotModel
    with pytest.raises(ValueError, match="no odometry for drive 'car_bicycle_dynamic'"):
        odo.body_increment(type("Bicycle", (), {"name": "car_bicycle_dynamic", "odometry_drive": None,
                                                "wheel_radius": 0.1})(), np.zeros(2))
    assert RobotModel.odometry_drive is None
