"""Pinhole camera with OpenCV lens distortion (book 9.5 / 10.77; the distortion polynomial is
OpenCV's, which the book only names: radial k1 k2 k3, tangential p1 p2).

Sensor frame (the mount frame, REP-103): x along the optical axis, y left, z up.  The optical
frame is the usual x right, y down, z forward: (x_o, y_o, z_o) = (-y, -z, x).  Pixel centres
sit at integer (u, v) = (column, row).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# columns: optical axes x_o, y_o, z_o in sensor coordinates
SENSOR_FROM_OPTICAL = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])


@dataclass(frozen=True)
class PinholeCamera:
    """Intrinsics of (10.77): fx = lambda_u = l_f k_u, fy = lambda_v, (cx, cy) = offsets (px)."""

    fx: float
    fy: float
    cx: float
    cy: float
    width: int
    height: int
    dist: tuple[float, float, float, float, float] = (0.0, 0.0, 0.0, 0.0, 0.0)   # k1 k2 p1 p2 k3
    kind: str = "pinhole"
    central: bool = True

    @classmethod
    def from_focal(cls, l_f_m: float, pixel_size_m: float, width: int, height: int, **kw) -> "PinholeCamera":
        """lambda_u = lambda_v = l_f / pixel size; principal point at the image centre by default."""
        f = l_f_m / pixel_size_m
        return cls(f, f, kw.pop("cx", (width - 1) / 2.0), kw.pop("cy", (height - 1) / 2.0), width, height, **kw)

    @property
    def principal_point(self) -> tuple[float, float]:
        return self.cx, self.cy

    # ------------------------------------------------------------------ distortion
    def distort(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Normalised undistorted -> distorted coordinates (OpenCV's model)."""
        k1, k2, p1, p2, k3 = self.dist
        r2 = x * x + y * y
        radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3))
        return (x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
                y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y)

    def undistort(self, xd: np.ndarray, yd: np.ndarray, iterations: int = 30) -> tuple[np.ndarray, np.ndarray]:
        """Inverse of :meth:`distort` by Newton's method with the analytic 2x2 Jacobian."""
        if not any(self.dist):
            return xd, yd
        k1, k2, p1, p2, k3 = self.dist
        x, y = xd.copy(), yd.copy()
        for _ in range(iterations):
            r2 = x * x + y * y
            radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3))
            dr = 2.0 * (k1 + r2 * (2 * k2 + 3 * k3 * r2))      # d radial / d r2 * 2
            fx_, fy_ = self.distort(x, y)
            ex, ey = fx_ - xd, fy_ - yd
            a = radial + x * x * dr + 2 * p1 * y + 6 * p2 * x
            b = x * y * dr + 2 * p1 * x + 2 * p2 * y
            d = radial + y * y * dr + 6 * p1 * y + 2 * p2 * x
            det = a * d - b * b
            x = x - (d * ex - b * ey) / det
            y = y - (a * ey - b * ex) / det
            if max(np.abs(ex).max(initial=0.0), np.abs(ey).max(initial=0.0)) < 1e-14:
                break
        return x, y

    # ------------------------------------------------------------------ rays and projection
    def rays(self, u, v):
        """Pixels -> (None: all rays start at the pinhole, unit directions, valid) in the sensor frame."""
        xd = (np.asarray(u, dtype=float).ravel() - self.cx) / self.fx
        yd = (np.asarray(v, dtype=float).ravel() - self.cy) / self.fy
        x, y = self.undistort(xd, yd)
        d = np.stack([x, y, np.ones_like(x)], axis=1) @ SENSOR_FROM_OPTICAL.T
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        return None, d, np.isfinite(d).all(axis=1)

    def project(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Sensor-frame points -> (N, 2) pixels and visibility (in front, on the image)."""
        pc = np.asarray(points, dtype=float).reshape(-1, 3) @ SENSOR_FROM_OPTICAL
        front = pc[:, 2] > 1e-9
        z = np.where(front, pc[:, 2], np.nan)
        xd, yd = self.distort(pc[:, 0] / z, pc[:, 1] / z)
        uv = np.stack([self.cx + self.fx * xd, self.cy + self.fy * yd], axis=1)
        return uv, front & self.in_image(uv)

    def in_image(self, uv: np.ndarray) -> np.ndarray:
        return ((uv[:, 0] >= -0.5) & (uv[:, 0] < self.width - 0.5)
                & (uv[:, 1] >= -0.5) & (uv[:, 1] < self.height - 0.5))
