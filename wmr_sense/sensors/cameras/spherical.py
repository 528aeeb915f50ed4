"""Spherical mirror (book §4.5.8 Pioneer 1, Example 10.4): a convex sphere of radius R with the
camera's pinhole a distance d below its centre, looking up.  Not single-viewpoint, so it is
rendered only by physical tracing; the book's paraxial rule (10.73) is given for comparison."""
from __future__ import annotations

import numpy as np

from ...geometry import rot_rpy
from .mirror_trace import PhysicalCamera, sphere
from .omni import OmniCamera


def spherical_camera(radius: float, distance: float, l_f: float, t_pixel: float, r_top: float,
                     width: int, height: int, u0: float | None = None, v0: float | None = None,
                     camera_radius_m: float = 0.0, camera_offset_m=(0.0, 0.0, 0.0),
                     camera_rpy=(0.0, 0.0, 0.0)) -> OmniCamera:
    """Sphere ``radius`` (m) centred at the sensor origin; pinhole at (0, 0, -distance) with
    focal length ``l_f`` and pixel pitch ``t_pixel`` (m); the mirror is the cap of radius
    ``r_top`` (m) facing the camera."""
    if distance <= radius:
        raise ValueError("the camera must be outside the sphere (distance > radius)")
    if r_top > radius:
        raise ValueError("the cap radius r_top cannot exceed the sphere radius")
    u0 = (width - 1) / 2.0 if u0 is None else u0
    v0 = (height - 1) / 2.0 if v0 is None else v0
    physical = PhysicalCamera(np.array([0.0, 0.0, -distance]) + np.asarray(camera_offset_m, dtype=float),
                              rot_rpy(*camera_rpy), l_f / t_pixel, l_f / t_pixel, u0, v0)
    mirror = sphere(radius, -np.sqrt(radius * radius - r_top * r_top))
    return OmniCamera(width, height, mirror, physical, None, camera_radius_m, trace_rays=True, kind="spherical")


def paraxial_image(points_m: np.ndarray, radius: float) -> np.ndarray:
    """Book (10.73): the virtual image of a point L (mirror-centred frame) is mu L with
    mu = R / (2 |L| - R) - the paraxial convex-mirror rule, exact only near the axis."""
    p = np.asarray(points_m, dtype=float).reshape(-1, 3)
    mu = radius / (2.0 * np.linalg.norm(p, axis=1) - radius)
    return p * mu[:, None]
