"""The unified (sphere) model of central catadioptric projection (book 9.110, 9.121, Table 9.1).

Frames.  Points are given in the *camera-aligned mirror frame*: origin at the single effective
viewpoint F_m, z along the mirror axis pointing from the camera toward the mirror ("up"), and
x, y the image axes (x -> increasing column u, y -> increasing row v).  With the book's
orientation the camera looks along +z and

    (u - u0, v - v0) = (gamma_x x, gamma_y y) / (xi rho - z),   rho = |p|          (9.121 on (x, y, -z))

which is (9.129) divided by the pixel pitch for the hyperbolic mirror (vision.md §2.6).  The
lifting is the exact inverse, the book's f^-1 of 13.7.3 (unit-sphere point).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def table_9_1(mirror: str, a: float = 0.0, d: float = 0.0) -> tuple[float, float]:
    """Book Table 9.1, corrected (sqrt(d^2 + 4a^2), not 2a^2): (d', d' + xi') for a mirror of
    latus rectum 4a and foci distance d.  d' is the model's xi, d' + xi' its image scale (in
    units of the image plane at distance d from the camera centre; the parabola's plane is
    orthographic).  ``mirror``: parabolic, hyperbolic, elliptic or perspective."""
    if mirror == "parabolic":
        return 1.0, 2.0 * a
    if mirror in ("hyperbolic", "elliptic"):
        s = np.sqrt(d * d + 4.0 * a * a)
        return d / s, 2.0 * a * d / s
    if mirror == "perspective":
        return 0.0, 1.0
    raise ValueError(f"unknown mirror {mirror!r}")


@dataclass(frozen=True)
class UnifiedProjection:
    """Sphere model xi with pixel scales gamma_x, gamma_y (px) and principal point (u0, v0)."""

    xi: float
    gamma_x: float
    gamma_y: float
    u0: float
    v0: float

    def project(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(N, 3) points (camera-aligned mirror frame) -> (N, 2) pixels (u, v) and a validity
        mask (the sphere model's own domain xi rho - z > 0; rims are the camera's business)."""
        p = np.asarray(p, dtype=float).reshape(-1, 3)
        rho = np.linalg.norm(p, axis=1)
        w = self.xi * rho - p[:, 2]
        ok = w > 1e-12 * np.maximum(rho, 1e-300)
        w = np.where(ok, w, np.nan)
        uv = np.stack([self.u0 + self.gamma_x * p[:, 0] / w, self.v0 + self.gamma_y * p[:, 1] / w], axis=1)
        return uv, ok

    def lift(self, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Pixels -> unit ray directions from F_m (13.7.3: m = (zeta + sqrt(1 + (1 - zeta^2) r^2))
        / (r^2 + 1), sphere point (m mx, m my, m - zeta); here z is flipped)."""
        mx = (np.asarray(u, dtype=float) - self.u0) / self.gamma_x
        my = (np.asarray(v, dtype=float) - self.v0) / self.gamma_y
        r2 = mx * mx + my * my
        eta = (self.xi + np.sqrt(1.0 + (1.0 - self.xi * self.xi) * r2)) / (r2 + 1.0)
        return np.stack([eta * mx, eta * my, self.xi - eta], axis=-1)

    def radius_px(self, elevation: np.ndarray) -> np.ndarray:
        """Image radius (px, for gamma_x = gamma_y) of a ray at ``elevation`` above the plane
        z = 0: gamma cos(e) / (xi - sin(e))."""
        e = np.asarray(elevation, dtype=float)
        return self.gamma_x * np.cos(e) / (self.xi - np.sin(e))


def line_conic(n: np.ndarray, zeta: float) -> np.ndarray:
    """Book 13.7.3 (corrected: -n_z^2 zeta^2 on the diagonal, m = 2): the 3x3 conic H with
    x^T H x = 0 for the normalised images x = (x/w, y/w, 1), w = z + zeta rho, of the points
    on a 3-D line whose interpretation plane through the viewpoint has normal ``n``.

    For :class:`UnifiedProjection` apply it in the z-flipped frame: n -> (n_x, n_y, -n_z) and
    x = ((u - u0)/gamma_x, (v - v0)/gamma_y, 1)."""
    nx, ny, nz = np.asarray(n, dtype=float) / np.linalg.norm(n)
    k = 1.0 - zeta * zeta
    return np.array([
        [nx * nx * k - nz * nz * zeta * zeta, nx * ny * k, nx * nz],
        [nx * ny * k, ny * ny * k - nz * nz * zeta * zeta, ny * nz],
        [nx * nz, ny * nz, nz * nz],
    ])
