"""Small closed forms of the camera models: the book's Table 9.1 (corrected), the focal length of
a field of view, the cylindrical panorama's square pixels."""
from __future__ import annotations

import math

import numpy as np
import pytest

from wmr_sense.sensors.cameras.unified import table_9_1
from wmr_sense.sensors.cameras.unwarp import focal_from_fov, panorama_directions, panorama_height


def test_table_9_1_rows():
    """xi = d / sqrt(d^2 + 4 a^2) and image scale 2 a d / sqrt(d^2 + 4 a^2) for the conics, 1 and 2a
    for the parabola, the plain pinhole (0, 1) for a planar mirror, whatever a and d."""
    assert table_9_1("parabolic", a=0.3) == (1.0, pytest.approx(0.6))
    for kind in ("hyperbolic", "elliptic"):
        xi, scale = table_9_1(kind, a=0.5, d=1.5)
        assert xi == pytest.approx(1.5 / math.sqrt(2.25 + 1.0)) and scale == pytest.approx(1.5 / math.sqrt(3.25))
    assert table_9_1("perspective") == (0.0, 1.0) and table_9_1("perspective", a=2.0, d=3.0) == (0.0, 1.0)
    assert table_9_1("hyperbolic", d=1.0) == (1.0, 0.0)          # a defaults to 0: the degenerate conic
    assert table_9_1("parabolic") == (1.0, 0.0) and table_9_1("elliptic", a=1.0) == (0.0, 0.0)
    with pytest.raises(ValueError, match="unknown mirror 'conical'"):
        table_9_1("conical")


def test_focal_length_of_a_field_of_view():
    """f = (W/2) / tan(fov/2): a 90 degree view of 640 px has f = 320 px; the image edge is at fov/2."""
    assert focal_from_fov(640, math.pi / 2) == pytest.approx(320.0)
    f = focal_from_fov(800, math.radians(60))
    assert math.degrees(math.atan(400 / f)) == pytest.approx(30.0)


def test_panorama_pixels_are_square():
    """Rows = W/(2 pi) (tan e_max - tan e_min): a pixel's height on the unit cylinder equals its
    width 2 pi / W; at least one row."""
    w, lo, hi = 720, math.radians(-20), math.radians(35)
    h = panorama_height(w, lo, hi)
    assert h == round(w / (2 * math.pi) * (math.tan(hi) - math.tan(lo)))
    d = panorama_directions(w, h, lo, hi)
    dz = abs(d[1, 0, 2] - d[0, 0, 2])
    assert dz == pytest.approx(2 * math.pi / w, rel=0.02)
    assert panorama_height(10, 0.0, 0.01) == 1


def test_hyperbolic_camera_placement_and_when_it_traces_rays():
    """The real camera sits at the second focus (0, 0, -2c), c = sqrt(p^2 + q^2), moved by the
    offset; any offset or tilt makes the physical ray path the one that renders; the principal
    point defaults to the image centre."""
    from wmr_sense.sensors.cameras.hyperbolic import hyperbolic_camera
    p, q = 0.0179, 0.0259
    c = math.hypot(p, q)
    base = hyperbolic_camera(p, q, 0.008, 1e-5, 0.030, 640, 480)
    assert base.kind == "hyperbolic" and not base.trace_rays and base.principal_point == (319.5, 239.5)
    np.testing.assert_allclose(base.physical.position, [0.0, 0.0, -2 * c], atol=1e-15)
    moved = hyperbolic_camera(p, q, 0.008, 1e-5, 0.030, 640, 480, u0=300.0, v0=250.0,
                              camera_offset_m=(0.001, -0.002, 0.003))
    assert moved.trace_rays and moved.principal_point == (300.0, 250.0)
    np.testing.assert_allclose(moved.physical.position, [0.001, -0.002, 0.003 - 2 * c], atol=1e-15)
    assert (moved.physical.u0, moved.physical.v0) == (300.0, 250.0)
    tilted = hyperbolic_camera(p, q, 0.008, 1e-5, 0.030, 640, 480, camera_rpy=(0.0, 0.01, 0.0))
    assert tilted.trace_rays


def test_the_unified_models_domain_is_a_rule_on_directions_whatever_the_distance():
    """(9.121) images p at (u0 + gamma_x x / w, v0 + gamma_y y / w), w = xi rho - z, defined for
    w > 0: a central projection, so a point and any positive multiple of it share one pixel and
    one verdict.  Directions at a margin xi - sin(e) from the singular one, from 1e-9 (pixels
    1e11 px out) to 0.3, at 1 um to 1000 km: inside the domain, the closed form gamma cos(e) /
    (xi - sin(e)) (times cos, sin of the azimuth); beyond it (up to the zenith), never."""
    from wmr_sense.sensors.cameras.unified import UnifiedProjection
    xi, gx, gy, u0, v0 = 0.8, 310.0, 290.0, 320.0, 240.0
    model = UnifiedProjection(xi, gx, gy, u0, v0)
    az = np.array([0.3, 2.0, -1.1, -2.9])
    for margin in (1e-9, 1e-6, 1e-3, 0.3, -1e-9, -1e-3, -0.2):          # sin(e) from 0.5 to 1
        e = np.arcsin(xi - margin)
        unit = np.stack([np.cos(e) * np.cos(az), np.cos(e) * np.sin(az), np.full_like(az, np.sin(e))], 1)
        want = np.stack([u0 + gx * np.cos(e) * np.cos(az) / margin, v0 + gy * np.cos(e) * np.sin(az) / margin], 1)
        for scale in (1e-6, 1e-3, 1.0, 1e3, 1e6):
            uv, ok = model.project(scale * unit)
            if margin > 0:
                assert ok.all(), (margin, scale)
                np.testing.assert_allclose(uv, want, rtol=1e-5)
            else:
                assert not ok.any() and np.isnan(uv).all(), (margin, scale)
