"""Unwarping an omnidirectional image with precomputed ``cv2.remap`` maps (book §4.5.8 and
Example 4.1, 4.5/4.6 corrected as in vision.md §2.2).

Each output pixel gets a viewing direction from the viewpoint F_m; the camera's own forward
projection (the closed form for central mirrors, the traced path otherwise, far field) says
where that direction lies in the omnidirectional image.

- Virtual perspective camera on a pan/tilt head (4.6): focal length l_fp (px), pan phi_a
  (azimuth, counter-clockwise from robot forward) and tilt phi_e (elevation).  Plane normal
  n = (cos e cos a, cos e sin a, sin e), image x axis (sin a, -cos a, 0) (to the right), image
  y axis (-sin e cos a, -sin e sin a, cos e) (up; rows grow downward).
- Panorama on a cylinder of radius R_c = width / 2 pi px about the mirror axis: the centre
  column looks forward, azimuth decreases to the right (as seen from inside), and rows are
  linear in tan(elevation) (a cylinder), from the top elevation down.
"""
from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np


#: Default lower elevation of a panorama (rad).
PANORAMA_ELEVATION_MIN = float(np.radians(-20.0))
#: A panorama's top row looks this many pixels inside the mirror's rim (whose own pixels, and
#: their neighbours in a validity-weighted view, are only partly inside it).
RIM_INSET_PX = 2.0


def perspective_directions(width: int, height: int, focal_px: float, pan: float, tilt: float) -> np.ndarray:
    """(H, W, 3) sensor-frame directions of a virtual perspective view (book 4.6 geometry)."""
    ca, sa, ce, se = np.cos(pan), np.sin(pan), np.cos(tilt), np.sin(tilt)
    n = np.array([ce * ca, ce * sa, se])
    ex = np.array([sa, -ca, 0.0])
    ey = np.array([-se * ca, -se * sa, ce])
    x = np.arange(width) - (width - 1) / 2.0
    y = (height - 1) / 2.0 - np.arange(height)
    return focal_px * n + x[None, :, None] * ex + y[:, None, None] * ey


def perspective_angles(x_im, y_im, focal_px: float, pan: float, tilt: float) -> tuple[np.ndarray, np.ndarray]:
    """Book (4.6a) with the exact denominator (vision.md §2.2 item 4) and (4.6b): the elevation
    phi and azimuth psi of the ray through virtual-image point (x_im right, y_im up)."""
    x_im, y_im = np.asarray(x_im, dtype=float), np.asarray(y_im, dtype=float)
    a = focal_px * np.cos(tilt) - y_im * np.sin(tilt)
    phi = np.arctan2(focal_px * np.sin(tilt) + y_im * np.cos(tilt), np.hypot(a, x_im))
    psi = np.arctan2(a * np.sin(pan) - x_im * np.cos(pan), a * np.cos(pan) + x_im * np.sin(pan))
    return phi, psi


def focal_from_fov(width: int, fov: float) -> float:
    """Focal length (px) giving a horizontal field of view ``fov`` (rad)."""
    return (width / 2.0) / np.tan(fov / 2.0)


def panorama_directions(width: int, height: int, elevation_min: float, elevation_max: float) -> np.ndarray:
    """(H, W, 3) directions of a cylindrical panorama (see the module docstring)."""
    az = -2.0 * np.pi * (np.arange(width) - (width - 1) / 2.0) / width
    t = np.tan(elevation_max) - (np.arange(height) + 0.5) * (np.tan(elevation_max) - np.tan(elevation_min)) / height
    return np.stack(np.broadcast_arrays(np.cos(az)[None, :], np.sin(az)[None, :], t[:, None]), axis=-1)


def panorama_height(width: int, elevation_min: float, elevation_max: float) -> int:
    """Rows that keep the cylinder's pixels square: R_c (tan e_max - tan e_min), R_c = W / 2 pi."""
    return max(1, int(round(width / (2.0 * np.pi) * (np.tan(elevation_max) - np.tan(elevation_min)))))


@dataclass
class Unwarper:
    """Remap maps from an omnidirectional camera's image to a view given by ``directions``."""

    map_x: np.ndarray
    map_y: np.ndarray

    @classmethod
    def for_directions(cls, camera, directions: np.ndarray, far_m: float = 1.0e3) -> "Unwarper":
        d = np.asarray(directions, dtype=float)
        shape = d.shape[:-1]
        flat = d.reshape(-1, 3)
        flat = flat / np.linalg.norm(flat, axis=1, keepdims=True) * far_m
        uv, ok = camera.project(flat)
        uv[~ok] = -1.0
        return cls(uv[:, 0].reshape(shape).astype(np.float32), uv[:, 1].reshape(shape).astype(np.float32))

    @classmethod
    def perspective(cls, camera, width: int, height: int, fov: float, pan: float, tilt: float) -> "Unwarper":
        return cls.for_directions(camera, perspective_directions(width, height, focal_from_fov(width, fov), pan, tilt))

    @classmethod
    def panorama(cls, camera, width: int, height: int | None = None,
                 elevation_min: float = PANORAMA_ELEVATION_MIN) -> "Unwarper":
        """The camera's whole azimuth, from ``elevation_min`` (a cylinder cannot reach the
        nadir; default -20 deg, or the camera's lowest elevation if higher) up to its rim (less
        ``RIM_INSET_PX``).
        Rows are linear in tan(elevation), so a low limit spends most rows on the floor: at
        -50 deg, 92 % of a hyperbolic mirror's panorama lay below the horizon; at -20 deg the
        floor band starts 1.4 m from a camera 0.5 m up and the walls fill the picture."""
        lo, hi = elevation_range(camera, inset_px=RIM_INSET_PX)
        lo = max(lo, elevation_min)
        height = panorama_height(width, lo, hi) if height is None else height
        return cls.for_directions(camera, panorama_directions(width, height, lo, hi))

    def __call__(self, image: np.ndarray, valid: np.ndarray | None = None) -> np.ndarray:
        """The view of ``image``.  With ``valid`` (the camera's mask of pixels that see through
        the optics) the interpolation weighs only valid pixels away from the rim (normalized
        bilinear interpolation): a view pixel next to the mirror's rim is not darkened by the
        black masked pixels beyond it; a pixel with no valid neighbour stays black."""
        if valid is None:
            return self._remap(image)
        # pixels on the rim itself are only partly inside it (their supersampled colour is mixed
        # with the black beyond): only pixels whose 3 x 3 neighbourhood is valid count
        mask = cv2.erode(np.asarray(valid, dtype=np.uint8), np.ones((3, 3), np.uint8)).astype(np.float32)
        w = self._remap(mask)
        if image.ndim == 3:
            w, mask = w[..., None], mask[..., None]
        acc = self._remap(image.astype(np.float32) * mask)
        out = np.where(w > 1e-3, acc / np.maximum(w, 1e-3), 0.0)
        if np.issubdtype(image.dtype, np.integer):
            out = np.clip(np.rint(out), 0, np.iinfo(image.dtype).max)
        return out.astype(image.dtype)

    def _remap(self, a: np.ndarray) -> np.ndarray:
        return cv2.remap(a, self.map_x, self.map_y, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=0)


def elevation_range(camera, samples: int = 4096, inset_px: float = 0.0) -> tuple[float, float]:
    """Lowest and highest elevation an omnidirectional camera sees, from its rays along the
    image row through the principal point (the mirror is rotationally symmetric).  With
    ``inset_px`` the highest is taken that many pixels inside the image point that sees it
    (toward the principal point): the rim's own pixels are only partly inside the rim."""
    u0, v0 = camera.principal_point
    u = np.linspace(0.0, camera.width - 1.0, samples)
    _, d, valid = camera.rays(u, np.full_like(u, v0))
    e = np.arctan2(d[valid, 2], np.hypot(d[valid, 0], d[valid, 1]))
    if e.size == 0:
        raise ValueError("the camera sees nothing along its centre row")
    hi = float(e.max())
    if inset_px > 0.0:
        u_top = float(u[valid][np.argmax(e)])
        u_in = u_top - np.sign(u_top - u0) * inset_px
        _, d_in, ok = camera.rays(np.array([u_in]), np.array([v0]))
        if ok[0]:
            hi = min(hi, float(np.arctan2(d_in[0, 2], np.hypot(d_in[0, 0], d_in[0, 1]))))
    return float(e.min()), hi
