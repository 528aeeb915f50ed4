"""Image features of the book's vision-based controllers, extracted from rendered images with
OpenCV (vision.md §6.2).  Each extractor takes an RGB image (H, W, 3 uint8) and the camera model
that rendered it (``rays(u, v)`` and ``project`` in its sensor frame) and returns the feature in
the book's form; None (or NaN entries) when the image does not show it.

- :func:`blob_centroids`: point features, the centroid (px) of the largest blob of each colour
  (pinhole and omnidirectional images alike).
- :func:`bearing_features`: the 1-D feature f = l_f y / x (9.17) of points seen by a camera whose
  optical axis is its sensor x axis.
- :func:`ground_line`: a painted line seen by a camera looking down at the floor, as (rho, theta)
  in the book's normalised image units x_im = mu x_w, mu = l_f / h with l_f = 1 (9.7, 9.81).
- :class:`VirtualView` and :func:`square_corners`: the four corners of a square on a virtual
  perspective (pan/tilt) view of an omnidirectional image, with the view re-centred on the
  target after each frame (9.9.3, Okamoto and Grassi).
- :func:`leader_pattern`: the four marks of a square (9.5.3): x_A, x_B and the image heights
  h_L, h_R of its left and right pairs, and the pose (l, varphi, phi) of (9.59)-(9.61).
- :func:`line_conic`: the catadioptric image of a 3-D line (13.7.3): the interpretation-plane
  normal fitted to the line's pixels, the conic H and its normalised (h3, h4).
- :func:`floor_edge_pixels`, :func:`floor_points` and :func:`wall_from_points`: the floor edge of
  a wall along the azimuths of a sector, from a Sobel gradient of the omnidirectional image, its
  floor points from their depression angles, and the wall's distance and relative heading (9.5.2).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import cv2
import numpy as np

from ..sensors.cameras.bearings import detect_blobs
from ..sensors.cameras.omni import SENSOR_FROM_ALIGNED
from ..sensors.cameras.unified import line_conic as conic_of_normal
from ..sensors.cameras.unwarp import Unwarper, perspective_directions


def color_mask(image: np.ndarray, color, valid: Optional[np.ndarray] = None, tolerance: float = 0.06,
               min_brightness: float = 0.05) -> np.ndarray:
    """Pixels whose chromaticity rgb / sum(rgb) lies within ``tolerance`` (max norm) of
    ``color``'s (linear RGB in [0, 1]) and that are not too dark (the rule of
    :func:`~wmr_sense.sensors.cameras.bearings.detect_blobs`)."""
    img = image.astype(np.float32) / 255.0
    s = img.sum(axis=2)
    chroma = img / np.maximum(s, 1e-6)[..., None]
    c = np.asarray(color, dtype=np.float32)
    mask = (np.abs(chroma - c / max(float(c.sum()), 1e-6)).max(axis=2) <= tolerance) & (s / 3.0 >= min_brightness)
    return mask if valid is None else mask & valid


def blob_centroids(image: np.ndarray, colors, valid: Optional[np.ndarray] = None, tolerance: float = 0.06,
                   min_area_px: int = 3) -> np.ndarray:
    """(N, 2) centroids (u, v) px of the largest blob of each colour; NaN rows when missing."""
    return detect_blobs(image, np.asarray(colors, dtype=float).reshape(-1, 3), valid, tolerance, min_area_px)


def bearing_features(camera, uv: np.ndarray, l_f: float = 1.0) -> np.ndarray:
    """(9.17) f = l_f y^c / x^c of the rays through pixels ``uv`` (sensor frame: x the depth axis,
    y left); NaN for missing pixels."""
    uv = np.asarray(uv, dtype=float).reshape(-1, 2)
    out = np.full(len(uv), np.nan)
    ok = np.isfinite(uv).all(axis=1)
    if ok.any():
        _, d, valid = camera.rays(uv[ok, 0], uv[ok, 1])
        f = l_f * d[:, 1] / d[:, 0]
        f[~valid | (d[:, 0] <= 0.0)] = np.nan
        out[ok] = f
    return out


def ground_image_points(camera, mount_tf: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """Pixels of a camera looking down -> the book's normalised ground-image coordinates
    (x_im^L, y_im^L) = (x, y) / h of the floor points they see, in body axes (x forward, y left),
    relative to the camera's foot point (9.7: x_im = mu x_w with mu = l_f / h, l_f = 1)."""
    uv = np.asarray(uv, dtype=float).reshape(-1, 2)
    _, d, valid = camera.rays(uv[:, 0], uv[:, 1])
    db = d @ np.asarray(mount_tf[:3, :3], dtype=float).T
    down = -db[:, 2]
    keep = valid & (down > 1e-9)
    return np.stack([db[keep, 0] / down[keep], db[keep, 1] / down[keep]], axis=1)


@dataclass(frozen=True)
class LineFeature:
    rho: float      # signed distance of the line to the left of the camera, times mu
    theta: float    # direction of the line in the body frame (rad), in (-pi/2, pi/2]
    pixels: int


def ground_line(image: np.ndarray, camera, mount_tf: np.ndarray, color, valid=None, tolerance: float = 0.06,
                min_pixels: int = 20, jitter=None) -> Optional[LineFeature]:
    """(rho, theta) of a line painted in ``color`` (vision.md §3.10): the pixels of its colour
    mapped to normalised ground-image coordinates and fitted by least squares (``cv2.fitLine``);
    x cos(theta + pi/2) + y sin(theta + pi/2) = rho.  Image Jacobian (9.84b):
    rho' = mu sin(theta) v, theta' = -omega.  ``jitter``: a function applied to the (n, 2)
    pixel coordinates before they are mapped (pixel noise)."""
    uv = _pixels(image, color, valid, tolerance, jitter)
    if len(uv) < min_pixels:
        return None
    pts = ground_image_points(camera, mount_tf, uv)
    if len(pts) < min_pixels:
        return None
    vx, vy, x0, y0 = cv2.fitLine(pts.astype(np.float32), cv2.DIST_L2, 0, 1e-6, 1e-6).ravel()
    theta = float(np.arctan2(vy, vx))
    if theta > np.pi / 2:
        theta -= np.pi
    elif theta <= -np.pi / 2:
        theta += np.pi
    rho = float(-np.sin(theta) * x0 + np.cos(theta) * y0)
    return LineFeature(rho, theta, len(uv))


def _pixels(image, color, valid, tolerance, jitter) -> np.ndarray:
    """(n, 2) float (u, v) of the pixels of ``color``, through ``jitter`` when given."""
    v, u = np.nonzero(color_mask(image, color, valid, tolerance))
    uv = np.stack([u, v], axis=1).astype(float)
    return uv if jitter is None or not len(uv) else jitter(uv)


# ---------------------------------------------------------------------- virtual perspective view
@dataclass
class VirtualView:
    """A virtual pan/tilt perspective camera (book 4.6 geometry, :mod:`..sensors.cameras.unwarp`)
    looking out of an omnidirectional camera's viewpoint: ``width`` x ``height`` px, focal
    ``focal_px``, pan (azimuth, CCW from the sensor x axis) and tilt (elevation) in rad.
    Image coordinates of a feature: x_im right, y_im down, in px from the view centre (the
    camera frame x right, y down, z along the view axis of (9.15))."""

    width: int
    height: int
    focal_px: float
    pan: float = 0.0
    tilt: float = 0.0

    def unwarper(self, camera) -> Unwarper:
        """The remap from ``camera``'s image to this view (its pan and tilt now)."""
        return Unwarper.perspective(camera, self.width, self.height,
                                    2.0 * np.arctan(self.width / 2.0 / self.focal_px), self.pan, self.tilt)

    def unwarp(self, camera, image: np.ndarray) -> np.ndarray:
        return self.unwarper(camera)(image)

    def axes(self) -> np.ndarray:
        """Rows: the view's x (right), y (down) and z (forward) axes in the sensor frame."""
        ca, sa, ce, se = np.cos(self.pan), np.sin(self.pan), np.cos(self.tilt), np.sin(self.tilt)
        n = np.array([ce * ca, ce * sa, se])
        ex = np.array([sa, -ca, 0.0])
        ey = np.array([-se * ca, -se * sa, ce])
        return np.stack([ex, -ey, n])

    def to_view_coords(self, uv: np.ndarray) -> np.ndarray:
        """View pixels (column, row) -> (x_im right, y_im down) from the centre."""
        uv = np.asarray(uv, dtype=float).reshape(-1, 2)
        return np.stack([uv[:, 0] - (self.width - 1) / 2.0, uv[:, 1] - (self.height - 1) / 2.0], axis=1)

    def recentre(self, xy: np.ndarray) -> None:
        """Turn the view onto the image point (x_im, y_im) (the book's pan/tilt update
        phi_new = phi + atan(dy / l_f), psi_new = psi + atan(dx / l_f), done exactly)."""
        x, y = np.asarray(xy, dtype=float)
        ex, ey_down, n = self.axes()
        d = self.focal_px * n + x * ex + y * ey_down
        self.pan = float(np.arctan2(d[1], d[0]))
        self.tilt = float(np.arctan2(d[2], np.hypot(d[0], d[1])))

    def project(self, directions: np.ndarray) -> np.ndarray:
        """Sensor-frame directions -> (x_im, y_im) px in the view."""
        q = np.asarray(directions, dtype=float).reshape(-1, 3) @ self.axes().T
        return self.focal_px * q[:, :2] / q[:, 2:3]


def square_corners(view_image: np.ndarray, view: VirtualView, colors, tolerance: float = 0.06,
                   min_area_px: int = 3) -> np.ndarray:
    """(4, 2) corners (x_im, y_im) px of a square marked by four colours in ``view_image``, the
    virtual view of an omnidirectional image (``view.unwarp``); NaN rows for missing marks
    (Okamoto and Grassi, 9.9.3)."""
    uv = blob_centroids(view_image, colors, None, tolerance, min_area_px)
    return view.to_view_coords(uv)


def square_features(corners: np.ndarray) -> np.ndarray:
    """The feature vector of 9.9.3: f = [x_1..x_4, y_1..y_4]."""
    c = np.asarray(corners, dtype=float).reshape(4, 2)
    return np.concatenate([c[:, 0], c[:, 1]])


def square_target(eta: float) -> np.ndarray:
    """f_T of 9.9.3 with the erratum of vision.md §3.13: corners (-eta, eta), (eta, eta),
    (eta, -eta), (-eta, -eta) in (x right, y down): lower left, lower right, upper right,
    upper left - the order of the marks."""
    return np.array([-eta, eta, eta, -eta, eta, eta, -eta, -eta], dtype=float)


# ---------------------------------------------------------------------- leader pattern (9.5.3)
@dataclass(frozen=True)
class LeaderPose:
    l: float          # distance of the pattern's centre from the camera (m)
    varphi: float     # bearing of the centre, tg varphi = x_0 / z_0 (rad)
    phi: float        # relative orientation of the pattern, tg phi = (z_R - z_L) / (x_R - x_L)
    x_A: float
    x_B: float
    h_L: float
    h_R: float


def leader_pattern(points_im: np.ndarray, side_m: float, l_f: float = 1.0) -> LeaderPose:
    """(9.59)-(9.61) from the four marks (x_im right, y_im down, in units of l_f) ordered lower
    left, lower right, upper right, upper left: h_L, h_R are the image heights of the left and
    right pairs, x_A = x_C and x_B = x_D their image abscissae.  The depths follow from the
    pairs' heights, z = l_f L / h (a mark pair of height L at depth z; the book's reverse
    perspective z = l_f (1 + L / h) is this plus l_f for the inverted image plane), and
    x = z x_im / l_f."""
    p = np.asarray(points_im, dtype=float).reshape(4, 2)
    x_a = 0.5 * (p[0, 0] + p[3, 0])
    x_b = 0.5 * (p[1, 0] + p[2, 0])
    h_l = abs(p[0, 1] - p[3, 1])
    h_r = abs(p[1, 1] - p[2, 1])
    z_l, z_r = l_f * side_m / h_l, l_f * side_m / h_r
    x_l, x_r = z_l * x_a / l_f, z_r * x_b / l_f
    x0, z0 = 0.5 * (x_l + x_r), 0.5 * (z_l + z_r)
    return LeaderPose(float(np.hypot(x0, z0)), float(np.arctan2(x0, z0)),
                      float(np.arctan2(z_r - z_l, x_r - x_l)), float(x_a), float(x_b), float(h_l), float(h_r))


# ---------------------------------------------------------------------- catadioptric line (13.7.3)
@dataclass(frozen=True)
class LineConic:
    normal: np.ndarray   # unit normal of the interpretation plane, sensor frame, n_z >= 0
    H: np.ndarray        # 3x3 conic in the normalised image coordinates of the camera
    h3: float
    h4: float
    residual: float      # rms of |n . d| over the line's pixel rays
    pixels: int


def line_normal_from_rays(d: np.ndarray) -> tuple[np.ndarray, float]:
    """The unit normal of the plane through the viewpoint that best contains the rays ``d``
    (smallest singular vector), n_z >= 0, and the rms residual |n . d|."""
    d = np.asarray(d, dtype=float)
    d = d / np.linalg.norm(d, axis=1, keepdims=True)
    _, s, vt = np.linalg.svd(d, full_matrices=False)
    n = vt[-1]
    n = -n if n[2] < 0 else n
    return n, float(s[-1] / np.sqrt(len(d)))


def line_conic(image: np.ndarray, camera, color, valid=None, tolerance: float = 0.06,
               min_pixels: int = 30, jitter=None) -> Optional[LineConic]:
    """The conic image of a 3-D line painted in ``color`` in a central catadioptric image: the
    pixels are lifted to their rays (the unified model's f^-1, 13.7.3), the interpretation plane
    n^T x = 0 is fitted to them, and H (13.7.3, corrected) is formed from n in the camera's
    normalised coordinates ((u - u0) / gamma, (v - v0) / gamma); h3 = H_13 / H_33,
    h4 = H_23 / H_33 (the book's normalised conic, constant term 1)."""
    if not camera.central:
        raise ValueError("line_conic needs a central catadioptric camera (the unified model)")
    uv = _pixels(image, color, valid, tolerance, jitter)
    if len(uv) < min_pixels:
        return None
    _, d, ok = camera.rays(uv[:, 0], uv[:, 1])
    if ok.sum() < min_pixels:
        return None
    n, res = line_normal_from_rays(d[ok])
    # the conic lives in the camera-aligned, z-flipped frame of the unified model
    na = SENSOR_FROM_ALIGNED.T @ n
    H = conic_of_normal(np.array([na[0], na[1], -na[2]]), camera.projection.xi)
    return LineConic(n, H, float(H[0, 2] / H[2, 2]), float(H[1, 2] / H[2, 2]), res, len(uv))


def line_pose_below(n: np.ndarray, height_m: float) -> tuple[float, float]:
    """A line in the floor plane ``height_m`` below the viewpoint, from its interpretation-plane
    normal ``n`` (sensor frame, x forward, y left): (y_c, phi) with y_c the signed lateral
    position of the viewpoint relative to the line (left of it positive) and phi the heading of
    the sensor x axis relative to the line, |phi| < pi/2.  |y_c| = h / sqrt(h3^2 + h4^2) and
    tan phi = h3 / h4 up to the sign conventions (13.7.3)."""
    nx, ny, nz = np.asarray(n, dtype=float)
    # the line: nx x + ny y = h nz (z = -h in the plane n . p = 0)
    s2 = nx * nx + ny * ny
    c = height_m * nz * np.array([nx, ny]) / s2          # closest line point to the foot point
    d = np.array([-ny, nx]) / np.sqrt(s2)                 # line direction, taken forward
    if d[0] < 0:
        d = -d
    phi = -float(np.arctan2(d[1], d[0]))
    y_c = float(d[0] * (-c[1]) - d[1] * (-c[0]))          # cross(d, foot - c)
    return y_c, phi


# ---------------------------------------------------------------------- floor edge (9.5.2)
@dataclass(frozen=True)
class WallFeature:
    d: float        # perpendicular distance of the wall base from the viewpoint's foot point (m)
    beta: float     # heading of the sensor x axis relative to the wall's direction (rad), |beta| < pi/2
    points: int     # edge points the line was fitted to


def floor_edge_pixels(image: np.ndarray, camera, azimuths: np.ndarray, threshold: float = 40.0,
                      elevations: np.ndarray | None = None) -> np.ndarray:
    """Book 9.5.2: a Sobel gradient of the omnidirectional image, and along each azimuth (rad,
    sensor frame) the first edge outward from the nadir whose gradient magnitude exceeds
    ``threshold`` (grey levels per pixel): (n, 2) pixels (u, v) of those edges, NaN where none."""
    grey = cv2.cvtColor(image, cv2.COLOR_RGB2GRAY).astype(np.float32)
    mag = cv2.magnitude(cv2.Sobel(grey, cv2.CV_32F, 1, 0, ksize=3), cv2.Sobel(grey, cv2.CV_32F, 0, 1, ksize=3))
    el = np.radians(np.linspace(-75.0, -3.0, 400)) if elevations is None else np.asarray(elevations, dtype=float)
    az = np.asarray(azimuths, dtype=float)
    A, E = np.meshgrid(az, el, indexing="ij")                            # (n_az, n_el)
    d = np.stack([np.cos(E) * np.cos(A), np.cos(E) * np.sin(A), np.sin(E)], axis=-1).reshape(-1, 3)
    uv, ok = camera.project(d * 100.0)
    uv = np.where(ok[:, None], uv, -1.0).astype(np.float32)
    mu, mv = uv[:, 0].reshape(A.shape), uv[:, 1].reshape(A.shape)
    prof = cv2.remap(mag, mu, mv, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=0)
    prof[~ok.reshape(A.shape)] = 0.0
    out = np.full((len(az), 2), np.nan)
    for i in range(len(az)):
        hit = np.flatnonzero(prof[i] > threshold)
        if hit.size:
            j = hit[0]
            k = j + int(np.argmax(prof[i, j:j + 8]))                     # the edge's crest
            out[i] = mu[i, k], mv[i, k]
    return out


def floor_points(camera, uv: np.ndarray, height_m: float) -> np.ndarray:
    """Image points of obstacle bases on a planar floor ``height_m`` below the viewpoint ->
    (n, 2) floor points (x, y) in the sensor frame: the ray's depression angle delta gives the
    range h / tan(delta) (9.5.2); NaN rows for missing or upward rays."""
    uv = np.asarray(uv, dtype=float).reshape(-1, 2)
    out = np.full((len(uv), 2), np.nan)
    ok = np.isfinite(uv).all(axis=1)
    if ok.any():
        _, d, valid = camera.rays(uv[ok, 0], uv[ok, 1])
        down = -d[:, 2]
        good = valid & (down > 1e-6)
        k = height_m / np.where(good, down, np.nan)
        out[ok] = d[:, :2] * k[:, None]
    return out


def wall_from_points(points: np.ndarray, min_points: int = 5) -> Optional[WallFeature]:
    """A straight wall fitted (``cv2.fitLine``, Huber) to floor-edge points (x, y)."""
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    pts = pts[np.isfinite(pts).all(axis=1)]
    if len(pts) < min_points:
        return None
    vx, vy, x0, y0 = cv2.fitLine(pts.astype(np.float32), cv2.DIST_HUBER, 0, 1e-6, 1e-6).ravel()
    if vx < 0:
        vx, vy = -vx, -vy
    return WallFeature(float(abs(-vy * x0 + vx * y0)), float(-np.arctan2(vy, vx)), len(pts))
