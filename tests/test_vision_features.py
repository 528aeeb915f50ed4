"""Feature extractors on images rendered by the project's cameras in the vision_lab world,
against the known geometry of the scene (worlds/vision_lab/world.yaml)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from wmr_sense.geometry import planar_pose_to_se3
from wmr_sense.sensors.base import MountSpec
from wmr_sense.sensors.cameras.render import Renderer
from wmr_sense.sensors.cameras.sensor import OmniSpec, PinholeSpec, build_omni, build_pinhole
from wmr_sense.vision import features as F
from wmr_sense.world import World

ROOT = Path(__file__).resolve().parent.parent
LINE_COLOR = (0.1, 0.15, 0.6)
MARK_COLORS = [(0.9, 0.1, 0.1), (0.1, 0.8, 0.1), (0.85, 0.85, 0.1), (0.85, 0.1, 0.85)]
MARKS = np.array([[-3.06, 3.999, 0.39], [-2.94, 3.999, 0.39], [-2.94, 3.999, 0.51], [-3.06, 3.999, 0.51]])
HYPERBOLIC = dict(shape="hyperbolic", design=dict(l_f_m=0.004, r_top_m=0.03, r_pixel=120, t_pixel_m=1e-5,
                                                  p_over_q=1.2))
PARABOLIC = dict(shape="parabolic", a_m=0.010, r_top_m=0.024, r_pixel=115)


@pytest.fixture(scope="module")
def world():
    return World.load(ROOT / "worlds" / "vision_lab" / "world.yaml")


def sensor_frame(pose, mount):
    x, y, phi = pose
    return planar_pose_to_se3(x, y, np.radians(phi)) @ mount


def in_sensor(tf, pts):
    inv = np.linalg.inv(tf)
    return pts @ inv[:3, :3].T + inv[:3, 3]


def test_pinhole_blob_centroids_and_bearing_feature(world):
    cam = build_pinhole(PinholeSpec(fx=200.0, width=200, height=150))
    mount = MountSpec(xyz=(0.0, 0.0, 0.45)).transform()
    tf = sensor_frame((-3.1, 2.6, 85.0), mount)
    res = Renderer(cam).render(world, tf)
    uv = F.blob_centroids(res.image, MARK_COLORS, res.valid)
    q = in_sensor(tf, MARKS)
    expect, ok = cam.project(q)
    assert ok.all() and np.isfinite(uv).all()
    assert np.abs(uv - expect).max() < 0.5
    f = F.bearing_features(cam, uv, l_f=1.0)
    assert np.abs(f - q[:, 1] / q[:, 0]).max() < 0.5 / 200.0 * 1.5          # (9.17), half a pixel


def test_leader_pattern_9_59_to_9_61(world):
    """The four marks of a square of side L seen by a pinhole camera: distance, bearing and
    relative orientation of the square (9.59-9.61) against the pose the image was rendered at."""
    cam = build_pinhole(PinholeSpec(fx=400.0, width=320, height=120))
    mount = MountSpec(xyz=(0.0, 0.0, 0.45)).transform()
    tf = sensor_frame((-2.85, 3.2, 115.0), mount)
    res = Renderer(cam, supersample=2).render(world, tf)
    uv = F.blob_centroids(res.image, MARK_COLORS, res.valid)
    xy = np.stack([(uv[:, 0] - cam.cx) / cam.fx, (uv[:, 1] - cam.cy) / cam.fy], axis=1)   # x right, y down
    pose = F.leader_pattern(xy, 0.12)
    centre = in_sensor(tf, np.array([[-3.0, 3.999, 0.45]]))[0]       # sensor frame: x depth, y left
    assert pose.l == pytest.approx(np.hypot(centre[0], centre[1]), rel=0.02)
    assert pose.varphi == pytest.approx(np.arctan2(-centre[1], centre[0]), abs=0.01)
    # tg phi = (z_R - z_L) / (x_R - x_L): the camera looks along 115 deg, 25 deg past the square's
    # normal (+y), so its right mark is nearer: phi = -25 deg
    assert pose.phi == pytest.approx(np.radians(-25.0), abs=np.radians(3.0))


def test_ground_line_rho_theta(world):
    cam = build_pinhole(PinholeSpec(fx=120.0, width=120, height=90))
    mount = MountSpec(xyz=(0.0, 0.0, 0.4), rpy_deg=(0.0, 90.0, 0.0)).transform()
    h = 0.4 - 0.001
    for x, y, phi in [(1.0, 0.12, 10.0), (-2.0, -0.08, -25.0), (0.5, 0.0, 0.0)]:
        res = Renderer(cam).render(world, sensor_frame((x, y, phi), mount))
        line = F.ground_line(res.image, cam, mount, LINE_COLOR, res.valid)
        th = -np.radians(phi)
        # the line y = 0 lies -y to the robot's left whatever its heading; rho = mu (-y), mu = 1 / h
        assert line.theta == pytest.approx(th, abs=0.012)
        assert line.rho == pytest.approx(-y / h, abs=0.01)


@pytest.mark.parametrize("mirror", [HYPERBOLIC, PARABOLIC], ids=["hyperbolic", "parabolic"])
def test_omni_blobs_match_the_projection(world, mirror):
    cam = build_omni(OmniSpec(width=240, height=240, mirror=mirror))
    mount = MountSpec(xyz=(0.0, 0.0, 0.5)).transform()
    tf = sensor_frame((-3.2, 3.1, 40.0), mount)
    res = Renderer(cam, supersample=2).render(world, tf)
    uv = F.blob_centroids(res.image, MARK_COLORS, res.valid, min_area_px=1)
    expect, ok = cam.project(in_sensor(tf, MARKS))
    assert ok.all() and np.isfinite(uv).all()
    assert np.abs(uv - expect).max() < 1.0


def test_square_corners_in_a_virtual_view_and_recentring(world):
    cam = build_omni(OmniSpec(width=320, height=240, mirror=HYPERBOLIC))
    mount = MountSpec(xyz=(0.0, 0.0, 0.5)).transform()
    tf = sensor_frame((-3.2, 3.0, 60.0), mount)
    res = Renderer(cam).render(world, tf)
    view = F.VirtualView(96, 72, 90.0, pan=np.radians(35.0), tilt=np.radians(-5.0))
    corners = F.square_corners(view.unwarp(cam, res.image), view, MARK_COLORS, min_area_px=1)
    q = in_sensor(tf, MARKS)
    assert np.isfinite(corners).all()
    assert np.abs(corners - view.project(q)).max() < 1.0
    f = F.square_features(corners)
    assert f[0] < f[1] and f[4] > f[6]           # red left of green, lower marks below upper ones
    view.recentre(corners.mean(axis=0))
    assert np.abs(view.project(q).mean(axis=0)).max() < 1.0       # the square now sits centred
    assert np.allclose(F.square_target(10.0)[[0, 4]], [-10.0, 10.0])


@pytest.mark.parametrize("mirror", [HYPERBOLIC, PARABOLIC], ids=["hyperbolic", "parabolic"])
def test_line_conic_13_7_3(world, mirror):
    """The painted line's conic from the rendered omni image: its pixels lie on the conic of
    13.7.3 (corrected), and y_c = h / sqrt(h3^2 + h4^2) with the heading recovers the pose."""
    cam = build_omni(OmniSpec(width=240, height=240, mirror=mirror))
    mount = MountSpec(xyz=(0.0, 0.0, 0.5)).transform()
    h = 0.5 - 0.001
    for x, y, phi in [(0.5, -0.4, 15.0), (-1.0, 0.6, -20.0)]:
        res = Renderer(cam).render(world, sensor_frame((x, y, phi), mount))
        c = F.line_conic(res.image, cam, LINE_COLOR, res.valid)
        y_c, heading = F.line_pose_below(c.normal, h)
        assert y_c == pytest.approx(y, abs=0.03)
        assert heading == pytest.approx(np.radians(phi), abs=np.radians(1.5))
        assert abs(h / np.hypot(c.h3, c.h4)) == pytest.approx(abs(y), abs=0.03)      # the book's y_c
        # the centre line's points, projected with the camera model, satisfy the conic
        pts = in_sensor(sensor_frame((x, y, phi), mount), np.stack([np.linspace(-3, 3, 7) + x, np.zeros(7),
                                                                   np.full(7, 0.001)], axis=1))
        uv, ok = cam.project(pts)
        proj = cam.projection
        m = np.stack([(uv[ok, 0] - proj.u0) / proj.gamma_x, (uv[ok, 1] - proj.v0) / proj.gamma_y,
                      np.ones(ok.sum())], axis=1)
        resid = np.einsum("ni,ij,nj->n", m, c.H / np.abs(c.H).max(), m)
        assert ok.sum() >= 3 and np.abs(resid).max() < 0.02


def test_floor_edge_wall_distance_9_5_2():
    """The wall's floor edge in the office hall (south wall y = 0) from a Sobel gradient of the
    omni image: distance and heading against the pose."""
    office = World.load(ROOT / "worlds" / "office" / "world.yaml")
    cam = build_omni(OmniSpec(width=240, height=240, mirror=dict(
        shape="hyperbolic", design=dict(l_f_m=0.004, r_top_m=0.03, r_pixel=115, t_pixel_m=1e-5, p_over_q=1.2))))
    mount = MountSpec(xyz=(0.0, 0.0, 0.5)).transform()
    az = np.radians(np.arange(-130.0, -49.0, 2.0))
    for x, y, phi in [(10.0, 1.0, 0.0), (14.0, 1.3, -15.0)]:
        res = Renderer(cam).render(office, sensor_frame((x, y, phi), mount))
        uv = F.floor_edge_pixels(res.image, cam, az)
        wall = F.wall_from_points(F.floor_points(cam, uv, 0.5))
        assert wall.points >= 30
        assert wall.d == pytest.approx(y, abs=0.03)
        assert wall.beta == pytest.approx(np.radians(phi), abs=np.radians(2.0))
