"""A catadioptric camera: a mirror, the real camera under it, and (for central mirrors with an
aligned camera) the unified model that replaces the physical ray path exactly.

Sensor frame (REP-103, the mount frame): origin at the mirror's viewpoint (the focus F_m of a
central mirror, the centre of a spherical one), z up the mirror axis, x robot forward, y left.
Image convention: the camera looks up at the mirror; +x appears toward the image top (smaller
row v), +y toward the image's right (larger column u).  So the camera-aligned mirror frame of
:mod:`.unified` is (x_a, y_a, z_a) = (y, -x, z).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from .mirror_trace import PhysicalCamera, QuadricMirror, project_by_trace, trace
from .unified import UnifiedProjection

# columns: the aligned axes x_a, y_a, z_a in sensor (REP-103) coordinates
SENSOR_FROM_ALIGNED = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])


def elevation(d: np.ndarray) -> np.ndarray:
    """Elevation (rad) of direction vectors above the plane z = 0."""
    return np.arctan2(d[..., 2], np.hypot(d[..., 0], d[..., 1]))


@dataclass
class OmniCamera:
    """width x height pixels; ``projection`` is None for non-central mirrors; ``trace_rays``
    forces the physical path (automatic when the camera is off the nominal pose).
    ``camera_radius_m`` is the radius of the camera body (a disc across the axis at the camera
    position) whose reflection hides the image centre."""

    width: int
    height: int
    mirror: Optional[QuadricMirror]
    physical: Optional[PhysicalCamera]
    projection: Optional[UnifiedProjection] = None
    camera_radius_m: float = 0.0
    trace_rays: bool = False
    kind: str = "omni"
    max_elevation: Optional[float] = None    # the rim, for a model without a physical mirror

    @property
    def central(self) -> bool:
        return self.projection is not None and not self.trace_rays

    @property
    def elevation_max(self) -> float:
        """Elevation of the rim seen from the viewpoint (central mirrors, book 4.2)."""
        if self.mirror is None:
            return float(self.max_elevation)
        rim = self._rim_point()
        return float(np.arctan2(rim[2], rim[0]))

    def _rim_point(self) -> np.ndarray:
        z = self.mirror.rim_z
        q, b, k = np.asarray(self.mirror.Q), np.asarray(self.mirror.b), self.mirror.k
        r2 = -(q[2] * z * z + 2 * b[2] * z + k) / q[0]
        return np.array([np.sqrt(r2), 0.0, z])

    # ------------------------------------------------------------------ pixel -> ray
    def rays(self, u, v) -> tuple[Optional[np.ndarray], np.ndarray, np.ndarray]:
        """Pixels -> (origins or None for the viewpoint, unit directions, valid) in the sensor
        frame.  Invalid: beyond the rim, off the mirror, or onto the camera's own reflection."""
        u = np.asarray(u, dtype=float).ravel()
        v = np.asarray(v, dtype=float).ravel()
        if self.central:
            d = self.projection.lift(u, v)
            valid = elevation(d) <= self.elevation_max
            o = None
        else:
            o, d, valid = trace(self.physical, self.mirror, u, v)
        valid &= ~self._sees_camera(o, d)
        d = d @ SENSOR_FROM_ALIGNED.T
        if o is not None:
            o = o @ SENSOR_FROM_ALIGNED.T
        return o, d, valid

    def _sees_camera(self, o: Optional[np.ndarray], d: np.ndarray) -> np.ndarray:
        if self.camera_radius_m <= 0.0 or self.physical is None:
            return np.zeros(d.shape[0], dtype=bool)
        c = self.physical.position
        o = np.zeros_like(d) if o is None else o
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (c[2] - o[:, 2]) / d[:, 2]
            x = o[:, 0] + t * d[:, 0] - c[0]
            y = o[:, 1] + t * d[:, 1] - c[1]
        return (np.nan_to_num(t, nan=-1.0) > 0.0) & (np.hypot(x, y) <= self.camera_radius_m)

    # ------------------------------------------------------------------ point -> pixel
    def project(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Sensor-frame points -> (N, 2) pixels and visibility (inside the rim, on the image,
        not behind the camera's reflection; occlusion by the scene is not checked here).
        Central aligned cameras use the closed form; the others solve the traced path."""
        p = np.asarray(points, dtype=float).reshape(-1, 3) @ SENSOR_FROM_ALIGNED
        if self.projection is not None:
            uv, ok = self.projection.project(p)
        else:
            uv, ok = self._radial_guess(p), np.ones(len(p), dtype=bool)
        if not self.central:
            uv, ok = project_by_trace(self.physical, self.mirror, p, np.nan_to_num(uv, nan=0.0))
        else:
            ok &= elevation(p) <= self.elevation_max
        valid = self.rays(uv[:, 0], uv[:, 1])[2] if len(p) else np.zeros(0, dtype=bool)
        ok &= valid & self.in_image(uv)
        return uv, ok

    def _radial_guess(self, p: np.ndarray) -> np.ndarray:
        """Far-field image of the directions of p for an aligned non-central camera: the image
        radius as a function of reflected elevation, tabulated by tracing one image radius."""
        r = np.linspace(0.0, 0.5 * np.hypot(self.width, self.height), 2048)
        _, d, hit = trace(self.physical, self.mirror, self.physical.u0 + r, np.full_like(r, self.physical.v0))
        e = elevation(d[hit])
        order = np.argsort(e)
        rad = np.interp(elevation(p), e[order], r[hit][order])
        az = np.arctan2(p[:, 1], p[:, 0])
        return np.stack([self.physical.u0 + rad * np.cos(az), self.physical.v0 + rad * np.sin(az)], axis=1)

    def in_image(self, uv: np.ndarray) -> np.ndarray:
        return ((uv[:, 0] >= -0.5) & (uv[:, 0] < self.width - 0.5)
                & (uv[:, 1] >= -0.5) & (uv[:, 1] < self.height - 0.5))

    @property
    def principal_point(self) -> tuple[float, float]:
        src = self.physical if self.physical is not None else self.projection
        return float(src.u0), float(src.v0)

    @property
    def rim_radius_px(self) -> float:
        """Image radius of the rim (px) as the real camera sees it (the model's own rim
        circle when there is no physical mirror)."""
        if self.mirror is None:
            return float(self.projection.radius_px(self.max_elevation))
        uv = self.physical.project(self._rim_point()[None, :])[0]
        return float(np.hypot(uv[0] - self.physical.u0, uv[1] - self.physical.v0))
