"""Hyperbolic mirror + perspective camera at its second focus (book Example 4.1, 9.128-9.129).

The mirror (9.128) (z + c)^2/p^2 - (x^2 + y^2)/q^2 = 1 has its focus F_m at the origin and the
camera's pinhole at F_c = (0, 0, -2c), looking up.  Projection is the unified model with
xi = 2pc/(p^2 + c^2) and gamma = l_f q^2 / ((p^2 + c^2) t_pixel) (vision.md §2.6), i.e. (9.129).
"""
from __future__ import annotations

import numpy as np

from ...geometry import rot_rpy
from .design import mirror_height
from .mirror_trace import PhysicalCamera, hyperboloid
from .omni import OmniCamera
from .unified import UnifiedProjection


def hyperbolic_projection(p: float, q: float, l_f: float, t_pixel: float, u0: float, v0: float) -> UnifiedProjection:
    c2 = p * p + q * q
    c = np.sqrt(c2)
    gamma = l_f * q * q / ((p * p + c2) * t_pixel)
    return UnifiedProjection(2.0 * p * c / (p * p + c2), gamma, gamma, u0, v0)


def mirror_radius(p: float, q: float, elevation):
    """Radius of the mirror point hit by the ray of ``elevation`` from F_m (focal polar form of
    the conic, vision.md §2.2 item 1): x = q^2 cos(phi) / (p - c sin(phi)), sin(phi) < p/c."""
    e = np.asarray(elevation, dtype=float)
    return q * q * np.cos(e) / (p - np.hypot(p, q) * np.sin(e))


def image_radius(p: float, q: float, l_f: float, t_pixel: float, elevation):
    """Book (4.5) corrected (the /r_top restored, via 4.4): r = l_f x / (t_pixel (x tan(phi) + 2c))."""
    e = np.asarray(elevation, dtype=float)
    x = mirror_radius(p, q, e)
    return l_f * x / (t_pixel * (x * np.tan(e) + 2.0 * np.hypot(p, q)))


def hyperbolic_camera(p: float, q: float, l_f: float, t_pixel: float, r_top: float, width: int, height: int,
                      u0: float | None = None, v0: float | None = None, camera_radius_m: float = 0.0,
                      camera_offset_m=(0.0, 0.0, 0.0), camera_rpy=(0.0, 0.0, 0.0)) -> OmniCamera:
    """The camera of Example 4.1.  ``camera_offset_m`` / ``camera_rpy`` (rad) misplace the real
    camera from F_c (then only the physical ray path renders it)."""
    u0 = (width - 1) / 2.0 if u0 is None else u0
    v0 = (height - 1) / 2.0 if v0 is None else v0
    c = float(np.hypot(p, q))
    mirror = hyperboloid(p, q, float(mirror_height(p, q, r_top)))
    rot = rot_rpy(*camera_rpy)
    physical = PhysicalCamera(np.array([0.0, 0.0, -2.0 * c]) + np.asarray(camera_offset_m, dtype=float), rot,
                              l_f / t_pixel, l_f / t_pixel, u0, v0)
    misaligned = bool(np.any(np.asarray(camera_offset_m) != 0.0) or np.any(np.asarray(camera_rpy) != 0.0))
    return OmniCamera(width, height, mirror, physical, hyperbolic_projection(p, q, l_f, t_pixel, u0, v0),
                      camera_radius_m, trace_rays=misaligned, kind="hyperbolic")
