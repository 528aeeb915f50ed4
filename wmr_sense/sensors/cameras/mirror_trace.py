"""The physical ray path, independent of any projection formula: a real camera (pinhole or
orthographic) shoots its pixel ray at a mirror surface, which reflects it (d' = d - 2 (d.n) n)
into the scene.  Used to check the closed forms, to render non-central mirrors (sphere) and
misaligned cameras, which only it can do.

Everything is in the mirror frame of :mod:`.unified` (z up the mirror axis; image axes x, y).
A mirror is the quadric ``p^T diag(Q) p + 2 b.p + k = 0`` cut to the sheet and rim it has.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class QuadricMirror:
    """A rotationally symmetric mirror; ``sheet_z0`` keeps points with z > sheet_z0 (the upper
    hyperboloid sheet), ``rim_z`` the top of the mirror (points above it are no mirror)."""

    Q: tuple[float, float, float]
    b: tuple[float, float, float]
    k: float
    rim_z: float
    sheet_z0: float = -np.inf

    def intersect(self, o: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """First hit of rays o + t d (t > 0) on the mirror: (t (N,), hit mask (N,))."""
        q = np.asarray(self.Q)
        b = np.asarray(self.b)
        A = np.einsum("ij,j,ij->i", d, q, d)
        B = 2.0 * (np.einsum("ij,j,ij->i", o, q, d) + d @ b)
        C = np.einsum("ij,j,ij->i", o, q, o) + 2.0 * (o @ b) + self.k
        disc = B * B - 4.0 * A * C
        real = disc >= 0.0
        sq = np.sqrt(np.where(real, disc, 0.0))
        # numerically stable roots; a vanishing A leaves the linear root -C/B
        qq = -0.5 * (B + np.copysign(sq, B))
        with np.errstate(divide="ignore", invalid="ignore"):
            small_a = np.abs(A) < 1e-14 * (np.abs(B) + 1e-300)
            t1 = np.where(small_a, -C / B, qq / A)
            t2 = np.where(small_a, np.inf, C / qq)
        best = np.full(o.shape[0], np.inf)
        for t in (t1, t2):
            z = o[:, 2] + t * d[:, 2]
            ok = real & np.isfinite(t) & (t > 1e-12) & (z > self.sheet_z0) & (z <= self.rim_z)
            best = np.where(ok & (t < best), t, best)
        return best, np.isfinite(best)

    def normal(self, p: np.ndarray) -> np.ndarray:
        """Unit surface normals (gradient direction) at points p."""
        g = p * np.asarray(self.Q) + np.asarray(self.b)
        return g / np.linalg.norm(g, axis=1, keepdims=True)


def hyperboloid(p: float, q: float, rim_z: float) -> QuadricMirror:
    """(9.128): (z + c)^2 / p^2 - (x^2 + y^2) / q^2 = 1, upper sheet, focus F_m at the origin."""
    c = np.hypot(p, q)
    return QuadricMirror((-1 / q**2, -1 / q**2, 1 / p**2), (0.0, 0.0, c / p**2), c * c / p**2 - 1.0,
                         rim_z, sheet_z0=-c)


def paraboloid(a: float, rim_z: float) -> QuadricMirror:
    """(9.111): z = (x^2 + y^2) / 4a - a, focus at the origin, vertex at z = -a."""
    return QuadricMirror((1 / (4 * a), 1 / (4 * a), 0.0), (0.0, 0.0, -0.5), -a, rim_z)


def sphere(radius: float, rim_z: float) -> QuadricMirror:
    """A convex spherical mirror centred at the origin (the cap below ``rim_z``)."""
    return QuadricMirror((1.0, 1.0, 1.0), (0.0, 0.0, 0.0), -radius * radius, rim_z)


@dataclass(frozen=True)
class PhysicalCamera:
    """The real camera under the mirror.  ``position`` (m) and ``rotation`` (camera axes in the
    mirror frame, columns x_c, y_c, z_c; z_c is the viewing direction) place it; pinhole
    intrinsics fx, fy (px), u0, v0; ``orthographic`` cameras use ``metres_per_px`` instead."""

    position: np.ndarray
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    fx: float = 1.0
    fy: float = 1.0
    u0: float = 0.0
    v0: float = 0.0
    orthographic: bool = False
    metres_per_px: float = 1.0

    def pixel_rays(self, u: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pixels -> (origins (N, 3), unit directions (N, 3)) in the mirror frame."""
        u = np.asarray(u, dtype=float).ravel()
        v = np.asarray(v, dtype=float).ravel()
        if self.orthographic:
            local = np.stack([(u - self.u0) * self.metres_per_px, (v - self.v0) * self.metres_per_px,
                              np.zeros_like(u)], axis=1)
            o = local @ self.rotation.T + self.position
            d = np.broadcast_to(self.rotation[:, 2], o.shape).copy()
            return o, d
        dc = np.stack([(u - self.u0) / self.fx, (v - self.v0) / self.fy, np.ones_like(u)], axis=1)
        d = dc @ self.rotation.T
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        return np.broadcast_to(self.position, d.shape).copy(), d

    def project(self, p: np.ndarray) -> np.ndarray:
        """Mirror-frame points -> pixels (the camera's own forward model; no mirror)."""
        pc = (np.asarray(p, dtype=float) - self.position) @ self.rotation
        if self.orthographic:
            return np.stack([self.u0 + pc[:, 0] / self.metres_per_px, self.v0 + pc[:, 1] / self.metres_per_px], 1)
        return np.stack([self.u0 + self.fx * pc[:, 0] / pc[:, 2], self.v0 + self.fy * pc[:, 1] / pc[:, 2]], 1)


def trace(camera: PhysicalCamera, mirror: QuadricMirror, u, v):
    """Pixel rays reflected by the mirror: (mirror points (N, 3), reflected unit directions
    (N, 3), hit mask (N,)).  Rays that miss the mirror have NaN points and directions."""
    o, d = camera.pixel_rays(u, v)
    t, hit = mirror.intersect(o, d)
    pts = o + d * np.where(hit, t, np.nan)[:, None]
    n = mirror.normal(np.where(hit[:, None], pts, 1.0))
    refl = d - 2.0 * np.einsum("ij,ij->i", d, n)[:, None] * n
    refl[~hit] = np.nan
    return pts, refl, hit


def project_by_trace(camera: PhysicalCamera, mirror: QuadricMirror, points: np.ndarray, uv0: np.ndarray,
                     iterations: int = 30, tol_px: float = 1e-10) -> tuple[np.ndarray, np.ndarray]:
    """Exact image of 3-D points through any mirror (central or not, aligned or not): the pixel
    whose reflected ray passes through the point, by Gauss-Newton from ``uv0`` on the residual
    unit(P - M(u, v)) - r(u, v).  Returns (uv (N, 2), converged mask)."""
    P = np.asarray(points, dtype=float).reshape(-1, 3)
    uv = np.array(uv0, dtype=float).reshape(-1, 2)
    h = 1e-4

    def residual(uv_):
        m, r, hit = trace(camera, mirror, uv_[:, 0], uv_[:, 1])
        to_p = P - m
        to_p /= np.linalg.norm(to_p, axis=1, keepdims=True)
        return to_p - r, hit

    done = np.zeros(len(P), dtype=bool)
    for _ in range(iterations):
        f, hit = residual(uv)
        J = np.stack([(residual(uv + [h, 0.0])[0] - residual(uv - [h, 0.0])[0]) / (2 * h),
                      (residual(uv + [0.0, h])[0] - residual(uv - [0.0, h])[0]) / (2 * h)], axis=2)
        JtJ = np.einsum("nki,nkj->nij", J, J)
        Jtf = np.einsum("nki,nk->ni", J, f)
        with np.errstate(invalid="ignore"):
            step = -np.linalg.solve(JtJ + 1e-18 * np.eye(2), Jtf[:, :, None])[:, :, 0]
        step = np.where(np.isfinite(step), step, 0.0)
        uv = uv + step
        done = hit & (np.abs(step).max(axis=1) < tol_px)
        if done.all():
            break
    _, hit = residual(uv)
    return uv, done & hit
