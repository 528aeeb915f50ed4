"""Parabolic mirror + orthographic camera (book 9.111-9.113): the mirror z = (x^2 + y^2)/4a - a
has its focus at the origin; rays toward the focus reflect parallel to the axis into an
orthographic camera below.  Unified model: xi = 1, gamma = 2a / (metres per pixel)."""
from __future__ import annotations

import numpy as np

from ...geometry import rot_rpy
from .mirror_trace import PhysicalCamera, paraboloid
from .omni import OmniCamera
from .unified import UnifiedProjection


def parabolic_camera(a: float, r_top: float, r_pixel: float, width: int, height: int,
                     u0: float | None = None, v0: float | None = None, camera_radius_m: float = 0.0,
                     camera_offset_m=(0.0, 0.0, 0.0), camera_rpy=(0.0, 0.0, 0.0)) -> OmniCamera:
    """Mirror of focal parameter ``a`` (m; latus rectum 4a) cut at radius ``r_top`` (m), imaged
    orthographically so that the rim has radius ``r_pixel`` (px).  The camera body (radius
    ``camera_radius_m``) sits on the axis 10 rim radii below the vertex."""
    u0 = (width - 1) / 2.0 if u0 is None else u0
    v0 = (height - 1) / 2.0 if v0 is None else v0
    s = r_top / r_pixel
    mirror = paraboloid(a, r_top * r_top / (4.0 * a) - a)
    physical = PhysicalCamera(np.array([0.0, 0.0, -a - 10.0 * r_top]) + np.asarray(camera_offset_m, dtype=float),
                              rot_rpy(*camera_rpy), u0=u0, v0=v0, orthographic=True, metres_per_px=s)
    misaligned = bool(np.any(np.asarray(camera_offset_m) != 0.0) or np.any(np.asarray(camera_rpy) != 0.0))
    return OmniCamera(width, height, mirror, physical, UnifiedProjection(1.0, 2.0 * a / s, 2.0 * a / s, u0, v0),
                      camera_radius_m, trace_rays=misaligned, kind="parabolic")
