"""Landmark bearings (azimuth, elevation) seen by a camera, and their measurement model.

Bearings are directions in the sensor frame (REP-103: azimuth counter-clockwise from +x about
+z, elevation above the x-y plane) from the sensor origin (the mirror focus for central
mirrors, the pinhole for a pinhole camera; for a spherical mirror the reflected ray's direction,
which tends to the bearing from the sphere centre for distant landmarks).

Two ways to get them: ``analytic`` projects each landmark centre (visible if it is inside the
field of view and the first thing a ray from the viewpoint toward it hits is that landmark);
``blobs`` renders the image, segments each landmark's colour (chromaticity within a tolerance)
with OpenCV connected components, takes the largest blob's centroid and lifts that pixel with
the same lifting the renderer uses.
"""
from __future__ import annotations

import cv2
import numpy as np

from ..base import MeasurementModel
from ...geometry import transform_points


def direction_bearings(d: np.ndarray) -> np.ndarray:
    """(N, 3) directions -> (N, 2) [azimuth, elevation] (rad)."""
    d = np.asarray(d, dtype=float).reshape(-1, 3)
    return np.stack([np.arctan2(d[:, 1], d[:, 0]), np.arctan2(d[:, 2], np.hypot(d[:, 0], d[:, 1]))], axis=1)


def pixel_bearings(camera, uv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pixels -> (N, 2) bearings and validity, through ``camera.rays`` (the renderer's lifting)."""
    uv = np.asarray(uv, dtype=float).reshape(-1, 2)
    _, d, valid = camera.rays(uv[:, 0], uv[:, 1])
    return direction_bearings(d), valid


def analytic_bearings(camera, world, sensor_tf: np.ndarray, entity_ids: np.ndarray,
                      centres: np.ndarray) -> np.ndarray:
    """(N, 2) bearings of landmark centres (world frame), NaN where out of view or occluded."""
    inv = np.linalg.inv(sensor_tf)
    q = transform_points(inv, centres)
    _, in_view = camera.project(q)
    origin = sensor_tf[:3, 3]
    hits = world.cast(origin, centres - origin)
    seen = in_view & (hits.mesh_id == entity_ids)
    out = direction_bearings(q)
    out[~seen] = np.nan
    return out


def detect_blobs(image: np.ndarray, colors: np.ndarray, valid: np.ndarray | None = None,
                 tolerance: float = 0.06, min_area_px: int = 3, min_brightness: float = 0.08) -> np.ndarray:
    """Centroids (N, 2) (u, v) of the largest blob of each colour (linear RGB in [0, 1]), NaN
    when none.  A pixel belongs to colour c when its chromaticity rgb / sum(rgb) lies within
    ``tolerance`` (max norm) of c's and it is not too dark."""
    img = image.astype(np.float32) / 255.0
    s = img.sum(axis=2)
    chroma = img / np.maximum(s, 1e-6)[..., None]
    bright = s / 3.0 >= min_brightness
    if valid is not None:
        bright &= valid
    out = np.full((len(colors), 2), np.nan)
    for i, c in enumerate(np.asarray(colors, dtype=np.float32).reshape(-1, 3)):
        target = c / max(float(c.sum()), 1e-6)
        mask = (np.abs(chroma - target).max(axis=2) <= tolerance) & bright
        n, _, stats, cent = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=8)
        if n <= 1:
            continue
        k = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
        if stats[k, cv2.CC_STAT_AREA] >= min_area_px:
            out[i] = cent[k]
    return out


class BearingModel(MeasurementModel):
    """z = [az_1, el_1, ..., az_N, el_N] of landmarks p_i (world) from a sensor mounted at
    ``mount_tf`` on a robot at pose x = (x, y, phi, ...) on the floor; R = sigma^2 I.
    The Jacobian is analytic (chain rule through q = R_m^T (R_z(phi)^T (p - b) - t_m))."""

    def __init__(self, landmarks_m: np.ndarray, mount_tf: np.ndarray, sigma_rad: float):
        self.p = np.asarray(landmarks_m, dtype=float).reshape(-1, 3)
        self.Rm = np.asarray(mount_tf[:3, :3], dtype=float)
        self.tm = np.asarray(mount_tf[:3, 3], dtype=float)
        self.sigma = float(sigma_rad)
        self.dim = 2 * len(self.p)
        self.angular = (True,) * self.dim

    def subset(self, indices) -> "BearingModel":
        """The model of the listed landmarks only (e.g. ``measurement.extra['visible']``)."""
        mount = np.eye(4)
        mount[:3, :3], mount[:3, 3] = self.Rm, self.tm
        return BearingModel(self.p[np.asarray(indices, dtype=int)], mount, self.sigma)

    def _q(self, x):
        c, s = np.cos(x[2]), np.sin(x[2])
        RzT = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
        rel = self.p - np.array([x[0], x[1], 0.0])
        return (rel @ RzT.T - self.tm) @ self.Rm, rel, c, s

    def h(self, x: np.ndarray) -> np.ndarray:
        q, _, _, _ = self._q(np.asarray(x, dtype=float))
        return direction_bearings(q).ravel()

    def H(self, x: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        q, rel, c, s = self._q(x)
        n = len(self.p)
        dRzT = np.array([[-s, c, 0.0], [-c, -s, 0.0], [0.0, 0.0, 0.0]])
        RzT = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
        dq = np.empty((n, 3, 3))                       # dq_k / d(x, y, phi)
        dq[:, :, 0] = -(self.Rm.T @ RzT[:, 0])
        dq[:, :, 1] = -(self.Rm.T @ RzT[:, 1])
        dq[:, :, 2] = (rel @ dRzT.T) @ self.Rm
        r2 = q[:, 0] ** 2 + q[:, 1] ** 2
        r = np.sqrt(r2)
        rho2 = r2 + q[:, 2] ** 2
        daz = np.stack([-q[:, 1] / r2, q[:, 0] / r2, np.zeros(n)], axis=1)
        delv = np.stack([-q[:, 2] * q[:, 0] / (r * rho2), -q[:, 2] * q[:, 1] / (r * rho2), r / rho2], axis=1)
        out = np.zeros((2 * n, x.size))
        out[0::2, :3] = np.einsum("nk,nkj->nj", daz, dq)
        out[1::2, :3] = np.einsum("nk,nkj->nj", delv, dq)
        return out

    def R(self, x=None) -> np.ndarray:
        return np.eye(self.dim) * self.sigma ** 2
