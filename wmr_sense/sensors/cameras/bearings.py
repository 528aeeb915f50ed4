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

Pixel noise (on the detected or projected pixel, before the lifting) reaches the filter through
the lifting's Jacobian: R_i = J_i Sigma_px J_i^T + sigma_b^2 I at the pixel where the estimate
images landmark i (:func:`lift_jacobian`, :class:`BearingModel`).
"""
from __future__ import annotations

import cv2
import numpy as np

from ..base import MeasurementModel
from ...geometry import transform_points, wrap_angle


def direction_bearings(d: np.ndarray) -> np.ndarray:
    """(N, 3) directions -> (N, 2) [azimuth, elevation] (rad)."""
    d = np.asarray(d, dtype=float).reshape(-1, 3)
    return np.stack([np.arctan2(d[:, 1], d[:, 0]), np.arctan2(d[:, 2], np.hypot(d[:, 0], d[:, 1]))], axis=1)


def pixel_bearings(camera, uv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pixels -> (N, 2) bearings and validity, through ``camera.rays`` (the renderer's lifting)."""
    uv = np.asarray(uv, dtype=float).reshape(-1, 2)
    _, d, valid = camera.rays(uv[:, 0], uv[:, 1])
    return direction_bearings(d), valid


def lift_jacobian(camera, uv: np.ndarray, step_px: float = 0.25) -> np.ndarray:
    """(N, 2, 2) d(azimuth, elevation) / d(u, v) (rad/px) of the lifting at pixels ``uv``, by
    central differences of :func:`pixel_bearings` (NaN where a neighbour does not lift)."""
    uv = np.asarray(uv, dtype=float).reshape(-1, 2)
    steps = np.array([[step_px, 0.0], [-step_px, 0.0], [0.0, step_px], [0.0, -step_px]])
    b, ok = pixel_bearings(camera, (uv[:, None, :] + steps[None]).reshape(-1, 2))
    b[~ok] = np.nan
    b = b.reshape(-1, 4, 2)
    J = np.empty((len(uv), 2, 2))
    for k in range(2):
        d = b[:, 2 * k] - b[:, 2 * k + 1]
        d[:, 0] = wrap_angle(d[:, 0])
        J[:, :, k] = d / (2.0 * step_px)
    return J


def _landmark_view(camera, world, sensor_tf: np.ndarray, entity_ids: np.ndarray, centres: np.ndarray):
    """Sensor-frame centres q, their pixels, and which are seen (in view and first hit)."""
    inv = np.linalg.inv(sensor_tf)
    q = transform_points(inv, centres)
    uv, in_view = camera.project(q)
    origin = sensor_tf[:3, 3]
    hits = world.cast(origin, centres - origin)
    return q, np.asarray(uv, dtype=float).reshape(-1, 2), in_view & (hits.mesh_id == entity_ids)


def analytic_bearings(camera, world, sensor_tf: np.ndarray, entity_ids: np.ndarray,
                      centres: np.ndarray) -> np.ndarray:
    """(N, 2) bearings of landmark centres (world frame), NaN where out of view or occluded."""
    q, _, seen = _landmark_view(camera, world, sensor_tf, entity_ids, centres)
    out = direction_bearings(q)
    out[~seen] = np.nan
    return out


def analytic_pixels(camera, world, sensor_tf: np.ndarray, entity_ids: np.ndarray,
                    centres: np.ndarray) -> np.ndarray:
    """(N, 2) pixels (u, v) where the landmark centres image, NaN where out of view or occluded."""
    _, uv, seen = _landmark_view(camera, world, sensor_tf, entity_ids, centres)
    uv = uv.copy()
    uv[~seen] = np.nan
    return uv


def detect_blobs(image: np.ndarray, colors: np.ndarray, valid: np.ndarray | None = None,
                 tolerance: float = 0.06, min_area_px: int = 3, min_brightness: float = 0.08) -> np.ndarray:
    """Centroids (N, 2) (u, v) of the largest blob of each colour (linear RGB in [0, 1]), NaN
    when none.  A pixel belongs to colour c when its chromaticity rgb / sum(rgb) lies within
    ``tolerance`` (max norm) of c's and it is not too dark.  A blob that touches the image border
    or a pixel outside ``valid`` (the mirror rim, the camera's own reflection) is cut off there,
    so its centroid is not the landmark's: that colour counts as not detected."""
    img = image.astype(np.float32) / 255.0
    s = img.sum(axis=2)
    chroma = img / np.maximum(s, 1e-6)[..., None]
    bright = s / 3.0 >= min_brightness
    edge = np.zeros(s.shape, dtype=np.uint8)
    edge[[0, -1], :] = 1
    edge[:, [0, -1]] = 1
    if valid is not None:
        bright &= valid
        edge |= cv2.dilate((~valid).astype(np.uint8), np.ones((3, 3), np.uint8))
    edge = edge.astype(bool)
    out = np.full((len(colors), 2), np.nan)
    for i, c in enumerate(np.asarray(colors, dtype=np.float32).reshape(-1, 3)):
        target = c / max(float(c.sum()), 1e-6)
        mask = (np.abs(chroma - target).max(axis=2) <= tolerance) & bright
        n, labels, stats, cent = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=8)
        if n <= 1:
            continue
        k = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
        if stats[k, cv2.CC_STAT_AREA] < min_area_px:
            continue
        x0, y0, w, h = (stats[k, j] for j in (cv2.CC_STAT_LEFT, cv2.CC_STAT_TOP, cv2.CC_STAT_WIDTH, cv2.CC_STAT_HEIGHT))
        if not (labels[y0:y0 + h, x0:x0 + w][edge[y0:y0 + h, x0:x0 + w]] == k).any():
            out[i] = cent[k]
    return out


class BearingModel(MeasurementModel):
    """z = [az_1, el_1, ..., az_N, el_N] of landmarks p_i (world) from a sensor mounted at
    ``mount_tf`` on a robot at pose x = (x, y, phi, ...) on the floor.
    The Jacobian is analytic (chain rule through q = R_m^T (R_z(phi)^T (p - b) - t_m)).

    R = sigma^2 I for white bearing noise; with pixel noise of variance ``pixel_var_px2`` per
    coordinate (and the ``camera`` that lifts the pixels) each landmark's 2 x 2 block adds
    J Sigma_px J^T, J = :func:`lift_jacobian` at the pixel where the state x images it.  Without x
    the pixel part is its worst case over the image (the largest bearing change per pixel)."""

    def __init__(self, landmarks_m: np.ndarray, mount_tf: np.ndarray, sigma_rad: float,
                 camera=None, pixel_var_px2: float = 0.0):
        self.p = np.asarray(landmarks_m, dtype=float).reshape(-1, 3)
        self.Rm = np.asarray(mount_tf[:3, :3], dtype=float)
        self.tm = np.asarray(mount_tf[:3, 3], dtype=float)
        self.sigma = float(sigma_rad)
        self.camera = camera
        self.pixel_var = float(pixel_var_px2)
        if self.pixel_var > 0.0 and camera is None:
            raise ValueError("pixel noise in a bearing model needs the camera that lifts the pixels")
        self.dim = 2 * len(self.p)
        self.angular = (True,) * self.dim
        self._worst: dict = {}                 # the worst-case block, shared with the subsets

    def subset(self, indices) -> "BearingModel":
        """The model of the listed landmarks only (e.g. ``measurement.extra['visible']``)."""
        mount = np.eye(4)
        mount[:3, :3], mount[:3, 3] = self.Rm, self.tm
        out = BearingModel(self.p[np.asarray(indices, dtype=int)], mount, self.sigma, self.camera, self.pixel_var)
        out._worst = self._worst
        return out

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

    def pixel_blocks(self, x: np.ndarray) -> np.ndarray:
        """(N, 2, 2) bearing covariance of each landmark's pixel noise, J Sigma_px J^T, at the
        pixel where the state x images it (the worst case where x puts it outside the image)."""
        q, _, _, _ = self._q(np.asarray(x, dtype=float))
        uv, _ = self.camera.project(q)
        J = lift_jacobian(self.camera, uv)
        blocks = self.pixel_var * J @ J.transpose(0, 2, 1)
        bad = ~np.isfinite(blocks).all(axis=(1, 2))
        if bad.any():
            blocks[bad] = self.worst_pixel_block()
        return blocks

    def worst_pixel_block(self) -> np.ndarray:
        """pixel_var x the largest squared bearing change per pixel over the image (I 2 x 2)."""
        if "block" not in self._worst:
            cam = self.camera
            u, v = np.meshgrid(np.arange(2.0, cam.width - 2.0, 4.0), np.arange(2.0, cam.height - 2.0, 4.0))
            J = lift_jacobian(cam, np.stack([u.ravel(), v.ravel()], axis=1))
            J = J[np.isfinite(J).all(axis=(1, 2))]
            top = float(np.linalg.eigvalsh(J @ J.transpose(0, 2, 1))[:, -1].max()) if len(J) else 0.0
            self._worst["block"] = top * np.eye(2)
        return self.pixel_var * self._worst["block"]

    def R(self, x=None) -> np.ndarray:
        R = np.eye(self.dim) * self.sigma ** 2
        if self.pixel_var > 0.0 and self.dim:
            blocks = self.pixel_blocks(x) if x is not None else np.broadcast_to(self.worst_pixel_block(),
                                                                                  (self.dim // 2, 2, 2))
            for i, blk in enumerate(blocks):
                R[2 * i:2 * i + 2, 2 * i:2 * i + 2] += blk
        return R
