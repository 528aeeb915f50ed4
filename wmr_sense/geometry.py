"""SE(2)/SE(3) helpers and angle wrapping (REP-103: x forward, y left, z up, yaw CCW)."""
from __future__ import annotations

import numpy as np


def wrap_angle(a):
    """Wrap angle(s) to [-pi, pi)."""
    return (np.asarray(a) + np.pi) % (2.0 * np.pi) - np.pi


def rot2(phi: float) -> np.ndarray:
    """Book (2.17): maps body-frame components to world-frame components."""
    c, s = np.cos(phi), np.sin(phi)
    return np.array([[c, -s], [s, c]])


def rot_z(yaw: float) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rot_rpy(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Rotation matrix R = Rz(yaw) Ry(pitch) Rx(roll) (extrinsic x-y-z, as REP-103)."""
    cr, sr = np.cos(roll), np.sin(roll)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cy, sy = np.cos(yaw), np.sin(yaw)
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    return rz @ ry @ rx


def rpy_of(R: np.ndarray) -> tuple[float, float, float]:
    """(roll, pitch, yaw) in rad with ``rot_rpy(roll, pitch, yaw) == R`` (pitch in [-pi/2, pi/2];
    at pitch +-pi/2 the roll is taken as 0)."""
    pitch = float(np.arcsin(np.clip(-R[2, 0], -1.0, 1.0)))
    if abs(R[2, 0]) < 1.0 - 1e-12:
        return float(np.arctan2(R[2, 1], R[2, 2])), pitch, float(np.arctan2(R[1, 0], R[0, 0]))
    return 0.0, pitch, float(np.arctan2(-R[0, 1], R[1, 1]))


def se3(xyz, rpy=(0.0, 0.0, 0.0)) -> np.ndarray:
    """4x4 homogeneous transform from a translation and roll-pitch-yaw angles (rad)."""
    t = np.eye(4)
    t[:3, :3] = rot_rpy(*rpy)
    t[:3, 3] = np.asarray(xyz, dtype=float)
    return t


def planar_pose_to_se3(x: float, y: float, yaw: float, z: float = 0.0) -> np.ndarray:
    """The robot body frame on the floor as a 4x4 transform."""
    return se3((x, y, z), (0.0, 0.0, yaw))


def transform_points(t: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Apply a 4x4 transform to (N, 3) points."""
    pts = np.asarray(pts, dtype=float)
    return pts @ t[:3, :3].T + t[:3, 3]


def transform_dirs(t: np.ndarray, dirs: np.ndarray) -> np.ndarray:
    """Rotate (N, 3) direction vectors by the rotation part of a 4x4 transform."""
    return np.asarray(dirs, dtype=float) @ t[:3, :3].T


def se2_compose(a, b) -> np.ndarray:
    """Pose composition a (+) b of planar poses [x, y, phi]."""
    x, y, p = a
    c, s = np.cos(p), np.sin(p)
    return np.array([x + c * b[0] - s * b[1], y + s * b[0] + c * b[1], float(wrap_angle(p + b[2]))])


def se2_relative(a, b) -> np.ndarray:
    """The pose of b expressed in the frame of a: (-a) (+) b."""
    dx, dy = b[0] - a[0], b[1] - a[1]
    c, s = np.cos(a[2]), np.sin(a[2])
    return np.array([c * dx + s * dy, -s * dx + c * dy, float(wrap_angle(b[2] - a[2]))])
