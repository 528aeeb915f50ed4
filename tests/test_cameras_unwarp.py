"""Unwarping: the corrected (4.6) angles, straight lines in a virtual perspective view of a
rendered checkerboard wall, and the panorama's azimuth/elevation layout."""
import cv2
import numpy as np
import pytest

from camera_scenes import build_world, checker_wall
from wmr_sense.sensors.cameras.design import design_hyperbolic
from wmr_sense.sensors.cameras.hyperbolic import hyperbolic_camera
from wmr_sense.sensors.cameras.parabolic import parabolic_camera
from wmr_sense.sensors.cameras.render import Renderer, Shading
from wmr_sense.sensors.cameras.unwarp import (Unwarper, elevation_range, focal_from_fov, panorama_directions,
                                              PANORAMA_ELEVATION_MIN, RIM_INSET_PX, perspective_angles,
                                              perspective_directions)

DES = design_hyperbolic(0.008, 0.030, 240, 1.0e-5, 1.2)


def test_corrected_4_6_matches_the_plane_geometry():
    f, pan, tilt = 300.0, 0.7, -0.4
    d = perspective_directions(64, 48, f, pan, tilt)
    x = np.arange(64) - 31.5
    y = 23.5 - np.arange(48)
    X, Y = np.meshgrid(x, y)
    phi, psi = perspective_angles(X, Y, f, pan, tilt)
    assert np.abs(phi - np.arctan2(d[..., 2], np.hypot(d[..., 0], d[..., 1]))).max() < 1e-12
    assert np.abs(np.angle(np.exp(1j * (psi - np.arctan2(d[..., 1], d[..., 0]))))).max() < 1e-12
    # the printed (4.6a) denominator l_fp cos(phi_e) is right at x_im = 0 only without tilt
    def printed(x_, y_, t_):
        return np.arctan((f * np.sin(t_) + y_ * np.cos(t_)) / (f * np.cos(t_)))
    ys = np.linspace(-100, 100, 9)
    assert np.abs(printed(0.0, ys, 0.0) - perspective_angles(0.0, ys, f, pan, 0.0)[0]).max() < 1e-12
    assert printed(0.0, 0.0, tilt) == pytest.approx(perspective_angles(0.0, 0.0, f, pan, tilt)[0], abs=1e-12)
    assert np.abs(printed(X, Y, tilt) - phi).max() > 1e-2


def test_perspective_view_centre_and_axes():
    d = perspective_directions(101, 81, focal_from_fov(101, np.radians(60)), np.radians(90), 0.0)
    assert d[40, 50] / np.linalg.norm(d[40, 50]) == pytest.approx([0, 1, 0], abs=1e-12)
    # looking left (+y), the image's right is robot forward (+x), its top is up
    assert d[40, 100, 0] > 0 and d[0, 50, 2] > 0


@pytest.mark.parametrize("make", [
    lambda: hyperbolic_camera(DES.p, DES.q, 0.008, 1.0e-5, 0.030, 480, 480),
    lambda: parabolic_camera(0.01, 0.024, 240, 480, 480),
])
def test_unwarped_checkerboard_has_straight_lines(tmp_path, make):
    wall = checker_wall(1.2, -0.8, 0.8, -1.0, 0.0, (8, 5))
    world = build_world(tmp_path, [("board", wall, "paper")], {"paper": (1.0, 1.0, 1.0)})
    grey = (0.5, 0.5, 0.5)
    shading = Shading(ambient=1.0, light_intensity=0.0, zenith_color=grey, horizon_color=grey, ground_color=grey)
    cam = make()
    omni = Renderer(cam, shading, supersample=2).render(world, np.eye(4)).image
    view = Unwarper.perspective(cam, 480, 360, np.radians(80), 0.0, np.radians(-20))(omni)
    gray = cv2.cvtColor(view, cv2.COLOR_RGB2GRAY)
    found, corners = cv2.findChessboardCorners(gray, (7, 4))
    assert found
    corners = cv2.cornerSubPix(gray, corners, (5, 5), (-1, -1),
                               (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 50, 1e-3)).reshape(4, 7, 2)
    # corner rows and columns lie on straight lines (total least squares)
    residuals = []
    for line in list(corners) + list(corners.transpose(1, 0, 2)):
        c = line - line.mean(axis=0)
        residuals.append(np.linalg.svd(c, compute_uv=False)[-1] / np.sqrt(len(line)))
        _, _, vt = np.linalg.svd(c)
        residuals.append(np.abs(c @ vt[-1]).max())
    assert max(residuals) < 1.0
    # in the omnidirectional image the same rows are strongly curved
    assert np.ptp(corners[0, :, 1]) < 3.0


def test_panorama_layout():
    cam = hyperbolic_camera(DES.p, DES.q, 0.008, 1.0e-5, 0.030, 640, 480)
    lo, hi = elevation_range(cam)
    assert hi == pytest.approx(cam.elevation_max, abs=2e-3)
    lo = max(lo, PANORAMA_ELEVATION_MIN)
    d = panorama_directions(720, 100, lo, hi)
    az = np.arctan2(d[50, :, 1], d[50, :, 0])
    assert az[359] > 0 > az[361] and np.all(np.diff(np.unwrap(az)) < 0)     # forward in the middle, right to the right
    el = np.arctan2(d[:, 0, 2], np.hypot(d[:, 0, 0], d[:, 0, 1]))
    assert el[0] < hi and el[-1] > lo and np.all(np.diff(el) < 0)
    pano = Unwarper.panorama(cam, 720)
    assert pano.map_x.shape[1] == 720
    # a panorama pixel's omni source lifts back to the panorama pixel's direction
    i, j = 10, 100
    _, dd, ok = cam.rays(pano.map_x[i, j:j + 1].astype(float), pano.map_y[i, j:j + 1].astype(float))
    hi_pano = elevation_range(cam, inset_px=RIM_INSET_PX)[1]          # the top row looks just inside the rim
    dir_want = panorama_directions(720, pano.map_x.shape[0], lo, hi_pano)[i, j]
    assert ok[0] and np.degrees(np.arccos(dd[0] @ dir_want / np.linalg.norm(dir_want))) < 1e-3


def test_panorama_with_the_validity_mask_has_no_dark_rim_row():
    """A uniform image seen through its mask: up to the very rim, plain bilinear sampling darkens
    the top rows (it mixes in the masked pixels and the black beyond the image border); the
    default panorama (top row inside the rim) weighted by the mask is uniform to its top row."""
    cam = hyperbolic_camera(DES.p, DES.q, 0.008, 1.0e-5, 0.030, 640, 480)
    u, v = np.meshgrid(np.arange(640.0), np.arange(480.0))
    _, _, valid = cam.rays(u.ravel(), v.ravel())
    valid = valid.reshape(480, 640)
    image = np.where(valid[..., None], 200, 0).astype(np.uint8).repeat(3, axis=2)
    lo, hi = elevation_range(cam)
    to_rim = Unwarper.for_directions(cam, panorama_directions(1440, 100, max(lo, PANORAMA_ELEVATION_MIN), hi))
    assert to_rim(image)[0].min() < 190
    pano = Unwarper.panorama(cam, 1440)
    assert elevation_range(cam, inset_px=2.0)[1] < hi
    weighted = pano(image, valid)
    assert np.all(weighted[pano.map_x >= 0] == 200) and np.all(weighted[0] == 200)
