"""Example 12.5 (L14216-14410): EKF fusion of odometry and a sonar that sees a plane.

Motion (12.71)-(12.76): ``x(k+1) = x(k) + B(k) u(k) + w``, ``B = [[T cos phi, 0], [T sin phi, 0],
[0, T]]``, ``u = (v, omega)``; the book linearizes at u = 0 so ``A = I`` (12.76b) - ``true_jacobian``
uses the Jacobian at the actual u instead.  Sonar i at body offset (x_r, y_r, phi_r) in the book's
body convention (12.77) sees the plane of normal distance p_n and normal angle theta_n at
``d = p_n - x_i cos theta_n - y_i sin theta_n`` (12.78a), valid while
``|theta_n - phi_i| <= delta/2`` (12.78b).  The measurement (12.79)-(12.81) is the odometric pose
plus that distance, ``h = [x, y, phi, d]``.  The book's C(k) row 4 (12.83b) has the wrong sign of
``dd/dphi``; the analytic ``-x_r cos(phi - theta_n) + y_r sin(phi - theta_n)`` is used unless
``book_sign`` (estimation.md Sec 2.8).
"""
from __future__ import annotations

import math

import numpy as np

from ..geometry import wrap_angle
from ..sensors.base import MeasurementModel


def sonar_pose(pose, offset) -> np.ndarray:
    """(12.77): the sonar's (x_i, y_i, phi_i) from the robot pose and its body offset."""
    x0, y0, phi = pose[:3]
    xr, yr, phir = offset
    s, c = math.sin(phi), math.cos(phi)
    return np.array([x0 + xr * s + yr * c, y0 - xr * c + yr * s, phi + phir])


def plane_distance(pose, offset, plane) -> float:
    """(12.78a): distance of the sonar at ``offset`` to the plane ``(p_n, theta_n)``."""
    xi, yi, _ = sonar_pose(pose, offset)
    pn, th = plane
    return float(pn - xi * math.cos(th) - yi * math.sin(th))


def plane_visible(pose, offset, plane, beam_width: float) -> bool:
    """(12.78b): the plane's normal within half the beam of the sonar axis."""
    return abs(float(wrap_angle(plane[1] - sonar_pose(pose, offset)[2]))) <= 0.5 * beam_width


class Example125Motion:
    """f(x, u) = x + B(phi) u; ``jacobians`` gives (A, B): A = I as the book, or the true one."""

    def __init__(self, T: float, true_jacobian: bool = False):
        self.T = float(T)
        self.true_jacobian = true_jacobian

    def B(self, x) -> np.ndarray:
        T = self.T
        return np.array([[T * math.cos(x[2]), 0.0], [T * math.sin(x[2]), 0.0], [0.0, T]])

    def f(self, x, u):
        return np.asarray(x, dtype=float) + self.B(x) @ np.asarray(u, dtype=float)

    def jacobians(self, x, u):
        A = np.eye(3)
        if self.true_jacobian:
            v = float(u[0])
            A[0, 2], A[1, 2] = -self.T * v * math.sin(x[2]), self.T * v * math.cos(x[2])
        return A, self.B(x)


class Example125Measurement(MeasurementModel):
    """h = [x, y, phi, d_1^1] (12.81) with R = diag(sigma^2) (the book: 1e-3 each)."""

    dim = 4
    angular = (False, False, True, False)

    def __init__(self, offset, plane, variances=(1e-3, 1e-3, 1e-3, 1e-3), book_sign: bool = False):
        self.offset = tuple(float(v) for v in offset)
        self.plane = tuple(float(v) for v in plane)
        self._R = np.diag(np.asarray(variances, dtype=float))
        self.book_sign = book_sign

    def h(self, x):
        x = np.asarray(x, dtype=float)
        return np.array([x[0], x[1], x[2], plane_distance(x, self.offset, self.plane)])

    def H(self, x):
        xr, yr, _ = self.offset
        th = self.plane[1]
        a = float(x[2]) - th
        dphi = xr * math.cos(a) - yr * math.sin(a)
        C = np.zeros((4, np.asarray(x).size))
        C[:3, :3] = np.eye(3)
        C[3, :3] = [-math.cos(th), -math.sin(th), dphi if self.book_sign else -dphi]
        return C

    def R(self, x=None):
        return self._R
