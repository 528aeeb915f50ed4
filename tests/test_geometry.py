"""SE(2)/SE(3) helpers against hand-built matrices and each other (REP-103 frames).

Truths: rotation matrices written out for quarter turns, a transform's inverse built from its
parts, planar composition checked by its SE(3) counterpart.
"""
import numpy as np
import pytest

from wmr_sense.geometry import (planar_pose_to_se3, rot2, rot_rpy, rot_z, rpy_of, se2_compose, se2_relative, se3,
                                transform_dirs, transform_points, wrap_angle)

Q = np.pi / 2


def test_se3_is_a_homogeneous_4x4():
    """Kills: ``np.eye(4)`` -> ``np.eye(5)`` in se3 (the bottom row must be 0 0 0 1)."""
    t = se3((1.0, 2.0, 3.0), (0.1, 0.2, 0.3))
    assert t.shape == (4, 4)
    assert t[3].tolist() == [0.0, 0.0, 0.0, 1.0]
    assert t[:3, 3].tolist() == [1.0, 2.0, 3.0]


def test_quarter_turns_written_out():
    """Yaw +90 deg maps body x to world y (CCW, REP-103); pitch +90 deg maps x to -z; roll +90 deg
    maps y to z."""
    ex, ey, ez = np.eye(3)
    assert rot_z(Q) @ ex == pytest.approx(ey, abs=1e-15)
    assert rot_rpy(0.0, 0.0, Q) == pytest.approx(rot_z(Q), abs=1e-15)
    assert rot_rpy(0.0, Q, 0.0) @ ex == pytest.approx(-ez, abs=1e-15)
    assert rot_rpy(Q, 0.0, 0.0) @ ey == pytest.approx(ez, abs=1e-15)
    assert rot2(Q) @ ex[:2] == pytest.approx(ey[:2], abs=1e-15)
    assert rot2(0.3) == pytest.approx(rot_z(0.3)[:2, :2], abs=1e-15)


def test_rpy_order_is_yaw_after_pitch_after_roll():
    """R = Rz(yaw) Ry(pitch) Rx(roll): roll 90 then yaw 90 takes body y to world z, body z to -x."""
    r = rot_rpy(Q, 0.0, Q)
    assert r @ np.array([0.0, 1.0, 0.0]) == pytest.approx([0.0, 0.0, 1.0], abs=1e-15)
    assert r @ np.array([0.0, 0.0, 1.0]) == pytest.approx([1.0, 0.0, 0.0], abs=1e-15)


def test_the_body_frame_lies_on_the_floor_by_default():
    """Kills: the default ``z = 0.0`` of planar_pose_to_se3 changed (the body frame is on the floor)."""
    assert planar_pose_to_se3(1.0, 2.0, 0.3)[:3, 3].tolist() == [1.0, 2.0, 0.0]


def test_points_move_and_directions_only_turn():
    t = planar_pose_to_se3(1.0, 2.0, Q, z=0.5)
    pts = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    assert transform_points(t, pts) == pytest.approx(np.array([[1.0, 3.0, 0.5], [1.0, 2.0, 1.5]]), abs=1e-15)
    assert transform_dirs(t, pts) == pytest.approx(np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]), abs=1e-15)
    inv = np.linalg.inv(t)
    assert transform_points(inv, transform_points(t, pts)) == pytest.approx(pts, abs=1e-14)


def test_planar_composition_matches_se3_and_relative_inverts_it():
    rng = np.random.default_rng(4)
    for _ in range(20):
        a = np.array([*rng.uniform(-5, 5, 2), rng.uniform(-np.pi, np.pi)])
        b = np.array([*rng.uniform(-5, 5, 2), rng.uniform(-np.pi, np.pi)])
        c = se2_compose(a, b)
        m = planar_pose_to_se3(*a) @ planar_pose_to_se3(*b)
        assert c[:2] == pytest.approx(m[:2, 3], abs=1e-12)
        assert c[2] == pytest.approx(np.arctan2(m[1, 0], m[0, 0]), abs=1e-12)
        assert se2_relative(a, c) == pytest.approx(b, abs=1e-12)


@pytest.mark.parametrize("a, wrapped", [(np.pi, -np.pi), (-np.pi, -np.pi), (3 * np.pi / 2, -np.pi / 2),
                                        (-3 * np.pi / 2, np.pi / 2), (7.0, 7.0 - 2 * np.pi), (0.0, 0.0)])
def test_wrap_angle_range_is_minus_pi_inclusive_to_pi_exclusive(a, wrapped):
    assert wrap_angle(a) == pytest.approx(wrapped, abs=1e-15)
    assert -np.pi <= wrap_angle(a) < np.pi


def test_rpy_of_inverts_rot_rpy_including_gimbal_lock():
    """rpy_of(R) gives the angles back for |pitch| < pi/2, and at pitch = +-pi/2 (where only one
    combination of roll and yaw is defined, roll taken 0) angles that rebuild the same R."""
    rng = np.random.default_rng(11)
    for _ in range(30):
        r, y = rng.uniform(-np.pi, np.pi, 2)
        p = rng.uniform(-Q, Q) * 0.999
        assert rpy_of(rot_rpy(r, p, y)) == pytest.approx((r, p, y), abs=1e-9)
    for p in (Q, -Q, Q - 1e-7):
        R = rot_rpy(0.4, p, -1.1)
        back = rpy_of(R)
        assert rot_rpy(*back) == pytest.approx(R, abs=1e-6)     # arcsin near 1: ~1e-8 lost at Q - 1e-7
        assert back[1] == pytest.approx(p, abs=1e-6)
        if abs(p) == Q:
            assert back[0] == 0.0


def test_rpy_of_survives_round_off_past_one():
    """A rotation matrix off by round-off can hold |R[2,0]| = 1 + 2 ulp: the pitch is still +-pi/2
    (clipped), not NaN. Kills: the clip bounds of rpy_of's arcsin dropped or widened."""
    for sign in (1.0, -1.0):
        R = rot_rpy(0.0, -sign * Q, 0.3)
        R[2, 0] = sign * np.nextafter(np.nextafter(1.0, 2.0), 2.0)
        roll, pitch, yaw = rpy_of(R)
        assert pitch == -sign * Q and roll == 0.0 and np.isfinite(yaw)
