"""Rendered images against analytic geometry: blob centroids, line conics, depth, masks, the
fast cast path, tiling, the physical path, and golden images."""
import os
from pathlib import Path

import cv2
import numpy as np
import pytest

from camera_scenes import box, build_world, room_world
from wmr_sense.geometry import se3
from wmr_sense.sensors.cameras import kernels
from wmr_sense.sensors.cameras.bearings import detect_blobs
from wmr_sense.sensors.cameras.design import design_hyperbolic
from wmr_sense.sensors.cameras.hyperbolic import hyperbolic_camera
from wmr_sense.sensors.cameras.omni import SENSOR_FROM_ALIGNED
from wmr_sense.sensors.cameras.parabolic import parabolic_camera
from wmr_sense.sensors.cameras.pinhole import PinholeCamera
from wmr_sense.sensors.cameras.render import Renderer, Shading
from wmr_sense.sensors.cameras.spherical import spherical_camera
from wmr_sense.sensors.cameras.unified import line_conic

GOLDEN = Path(__file__).parent / "golden"
DES = design_hyperbolic(0.008, 0.030, 240, 1.0e-5, 1.2)


def hyper(w=640, h=480, scale=1.0, **kw):
    return hyperbolic_camera(DES.p, DES.q, 0.008, 1.0e-5 / scale, 0.030, w, h, **kw)


def para(w=640, h=480, scale=1.0, **kw):
    return parabolic_camera(0.01, 0.024, 230 * scale, w, h, **kw)


def sphere_cam(w=640, h=480, scale=1.0, **kw):
    return spherical_camera(0.05, 0.2, 0.009, 1.0e-5 / scale, 0.045, w, h, **kw)


def pinhole(w=640, h=480, scale=1.0):
    return PinholeCamera.from_focal(0.0036, 5.6e-6 / scale, w, h, dist=(-0.05, 0.01, 0.0, 0.0, 0.0))


@pytest.fixture(scope="module")
def room(tmp_path_factory):
    return room_world(tmp_path_factory.mktemp("room"))


POSE = se3((0.3, 0.2, 0.5), (0.0, 0.0, 0.4))


# ---------------------------------------------------------------- blob centroid vs projection
@pytest.mark.parametrize("make, tf", [
    (hyper, POSE),
    (para, POSE),
    (pinhole, se3((0.0, -0.5, 0.5), (0.0, 0.0, -0.15))),
])
def test_blob_centroid_matches_analytic_projection(room, make, tf):
    cam = make(480, 360, scale=0.75)
    res = Renderer(cam, supersample=2).render(room, tf)
    lm = room.spec.landmarks
    centres = np.array([l.position for l in lm])
    uv_true, ok = cam.project((centres - tf[:3, 3]) @ tf[:3, :3])
    assert ok.any()
    found = detect_blobs(res.image, np.array([l.color for l in lm]), res.valid)
    for i in np.flatnonzero(ok):
        assert np.isfinite(found[i]).all(), lm[i].name
        assert np.hypot(*(found[i] - uv_true[i])) < 1.0, (lm[i].name, found[i], uv_true[i])
    assert np.isnan(found[~ok]).all()


# ---------------------------------------------------------------- straight edge -> conic
def edge_points(intensity: np.ndarray, level: float = 127.5) -> np.ndarray:
    """Sub-pixel crossings of ``level`` between neighbouring pixels (rows and columns)."""
    out = []
    for axis in (0, 1):
        a = intensity[:-1, :] if axis == 0 else intensity[:, :-1]
        b = intensity[1:, :] if axis == 0 else intensity[:, 1:]
        v, u = np.nonzero((a - level) * (b - level) < 0)
        f = (level - a[v, u]) / (b[v, u] - a[v, u])
        out.append(np.c_[u + (f if axis == 1 else 0.0), v + (f if axis == 0 else 0.0)])
    return np.concatenate(out)


@pytest.mark.parametrize("make", [hyper, para])
def test_straight_edges_image_on_13_7_3_conics(tmp_path, make):
    """A white box face on black, rendered: its horizontal 3-D edges image onto the conics of
    13.7.3 (corrected), its vertical edges onto radial lines, to a fraction of a pixel."""
    x0, y0, y1, z0, z1 = 2.0, -1.5, 2.5, -0.6, 0.12     # below the rim's elevation
    world = build_world(tmp_path, [("slab", box((0.2, y1 - y0, z1 - z0), (x0 + 0.1, (y0 + y1) / 2, (z0 + z1) / 2)),
                                    "white")], {"white": (1.0, 1.0, 1.0)})
    black = (0.0, 0.0, 0.0)
    shading = Shading(ambient=1.0, light_intensity=0.0, zenith_color=black, horizon_color=black, ground_color=black)
    cam = make(320, 240, scale=0.5)
    res = Renderer(cam, shading, supersample=3).render(world, np.eye(4))
    assert res.valid[res.image[:, :, 0] > 0].all()
    P = edge_points(res.image[:, :, 0].astype(float))
    assert len(P) > 300
    corners = np.array([[x0, y0, z0], [x0, y1, z0], [x0, y1, z1], [x0, y0, z1]])
    edges = list(zip(corners, np.roll(corners, -1, axis=0)))
    # which edge each crossing belongs to: nearest densely projected edge point
    polys = [cam.project(a + np.linspace(0, 1, 3000)[:, None] * (b - a))[0] for a, b in edges]
    near = np.array([np.min(np.linalg.norm(P[:, None, :] - p[None, ::10, :], axis=2), axis=1) for p in polys])
    owner = near.argmin(axis=0)
    pr = cam.projection
    m = np.stack([(P[:, 0] - pr.u0) / pr.gamma_x, (P[:, 1] - pr.v0) / pr.gamma_y, np.ones(len(P))], 1)
    for k, (a, b) in enumerate(edges):
        sel = owner == k
        assert sel.sum() > 10
        if a[2] == b[2]:        # horizontal edge: conic x^T H x = 0, first-order distance
            n = np.cross(a @ SENSOR_FROM_ALIGNED, b @ SENSOR_FROM_ALIGNED) * [1, 1, -1]
            H = line_conic(n, pr.xi)
            val = np.einsum("ni,ij,nj->n", m[sel], H, m[sel])
            dist = np.abs(val) / (np.linalg.norm((2 * m[sel] @ H)[:, :2], axis=1) / pr.gamma_x)
        else:                   # vertical edge: a radial line through the image centre
            d = cam.project(a[None])[0][0] - [pr.u0, pr.v0]
            rel = P[sel] - [pr.u0, pr.v0]
            dist = np.abs(rel[:, 0] * d[1] - rel[:, 1] * d[0]) / np.hypot(*d)
        assert np.percentile(dist, 95) < 0.25 and dist.max() < 0.6, (k, np.percentile(dist, [50, 95, 100]))


# ---------------------------------------------------------------- depth, fast path, tiles, trace
def test_depth_is_range_to_wall(tmp_path):
    world = build_world(tmp_path, [("wall", box((0.1, 20, 20), (4.05, 0, 0)), "grey")], {"grey": (0.5, 0.5, 0.5)})
    cam = pinhole(160, 120, scale=0.25)
    res = Renderer(cam).render(world, np.eye(4))
    u, v = np.meshgrid(np.arange(160.0), np.arange(120.0))
    _, d, _ = cam.rays(u.ravel(), v.ravel())
    want = (4.0 / d[:, 0]).reshape(120, 160)
    assert np.abs(res.depth_m - want).max() < 1e-4
    assert res.valid.all() and (res.mesh_id == 0).all()


def test_fast_cast_agrees_with_world_cast(room):
    cam = hyper(160, 120, scale=0.25)
    res = Renderer(cam).render(room, POSE)
    u, v = np.meshgrid(np.arange(160.0), np.arange(120.0))
    _, d, valid = cam.rays(u.ravel(), v.ravel())
    hits = room.cast(POSE[:3, 3], d @ POSE[:3, :3].T)
    ids = np.where(valid, hits.mesh_id, -1).reshape(120, 160)
    assert (ids == res.mesh_id).all()
    dist = np.where(valid & hits.hit, hits.distance, np.nan).reshape(120, 160)
    both = np.isfinite(dist)
    assert (both == np.isfinite(res.depth_m)).all()
    assert np.abs(dist[both] - res.depth_m[both]).max() < 1e-4


def test_face_table_shading_matches_per_ray_shading(room):
    """The fast path (one shaded colour per face, compiled lookup and scatter) against per-ray
    Lambert shading under a point light so far away that its direction is the sun's."""
    sun = np.array([0.5, 0.3, 0.8])
    far = POSE[:3, 3] + 1e7 * sun / np.linalg.norm(sun)
    for cam in (hyper(160, 120, scale=0.25), sphere_cam(160, 120, scale=0.25), pinhole(160, 120, scale=0.25)):
        a = Renderer(cam, Shading(light_direction=tuple(sun))).render(room, POSE)
        b = Renderer(cam, Shading(light_position_m=tuple(far))).render(room, POSE)
        assert np.abs(a.image.astype(int) - b.image.astype(int)).max() <= 1
        assert np.array_equal(a.mesh_id, b.mesh_id) and np.array_equal(a.valid, b.valid)


def test_ray_transform_kernel_matches_numpy():
    rng = np.random.default_rng(3)
    R = se3((0.0, 0.0, 0.0), rng.uniform(-1, 1, 3))[:3, :3].astype(np.float32)
    t = rng.normal(size=3).astype(np.float32)
    o, d = rng.normal(size=(50, 3)).astype(np.float32), rng.normal(size=(50, 3)).astype(np.float32)
    out = np.empty((50, 6), dtype=np.float32)
    kernels.transform_rays(o, d, R, t, out)
    assert np.allclose(out[:, :3], o @ R.T + t, atol=1e-6) and np.allclose(out[:, 3:], d @ R.T, atol=1e-6)
    kernels.transform_rays(np.zeros((0, 3), np.float32), d, R, t, out)
    assert np.allclose(out[:, :3], t, atol=0) and np.allclose(out[:, 3:], d @ R.T, atol=1e-6)


@pytest.mark.parametrize("n_sub", [4, 9])
def test_subsample_kernel_matches_numpy(n_sub):
    """Rounded mean colour, nearest depth (NaN if none hits) and its entity, against NumPy."""
    rng = np.random.default_rng(n_sub)
    m = 500
    colors = rng.integers(0, 256, (n_sub * m, 3)).astype(np.uint8)
    d_sub = np.where(rng.random(n_sub * m) < 0.3, np.inf, rng.random(n_sub * m)).astype(np.float32)
    d_sub[: 2 * m: 2] = np.inf                                   # some pixels see nothing at all
    d_sub[m: m + 100] = d_sub[:100]                               # ties: the first sub-ray wins
    m_sub = rng.integers(-1, 30, n_sub * m).astype(np.int32)
    image, depth, mesh = np.empty((m, 3), np.uint8), np.empty(m, np.float32), np.empty(m, np.int32)
    kernels.resolve_subsamples(colors, d_sub, m_sub, n_sub, image, depth, mesh)
    want = (colors.reshape(n_sub, m, 3).sum(axis=0, dtype=np.int64) + n_sub // 2) // n_sub
    near = np.argmin(d_sub.reshape(n_sub, m), axis=0)
    nearest = d_sub.reshape(n_sub, m)[near, np.arange(m)]
    assert np.array_equal(image, want)
    assert np.array_equal(depth, np.where(np.isfinite(nearest), nearest, np.nan), equal_nan=True)
    assert np.array_equal(mesh, m_sub.reshape(n_sub, m)[near, np.arange(m)])


def test_tiles_and_uncached_rays_give_the_same_image(room):
    cam = hyper(200, 150, scale=200 / 640)
    a = Renderer(cam, supersample=2).render(room, POSE)
    b = Renderer(cam, supersample=2, tile_rays=5000, cache_rays=0).render(room, POSE)
    assert np.array_equal(a.image, b.image)
    assert np.array_equal(np.nan_to_num(a.depth_m), np.nan_to_num(b.depth_m))


def test_physical_path_renders_what_the_unified_model_renders(room):
    lifted = hyper(160, 120, scale=0.25, camera_radius_m=0.012)
    traced = hyper(160, 120, scale=0.25, camera_radius_m=0.012)
    traced.trace_rays = True
    a = Renderer(lifted).render(room, POSE).image.astype(int)
    b = Renderer(traced).render(room, POSE).image.astype(int)
    assert (np.abs(a - b).max(axis=2) > 2).mean() < 1e-3


def test_masks_rim_and_camera_disc(room):
    cam = hyper(320, 240, scale=0.5, camera_radius_m=0.012)
    res = Renderer(cam).render(room, POSE)
    v, u = np.mgrid[0:240, 0:320]
    r = np.hypot(u - 159.5, v - 119.5)
    r_disc = cam.projection.radius_px(-np.pi / 2 + np.arctan(0.012 / (2 * DES.c)))
    assert (~res.valid[r > 120.5]).all() and (res.image[r > 120.5] == 0).all()
    assert (~res.valid[r < r_disc - 0.5]).all()
    assert res.valid[(r > r_disc + 0.5) & (r < 119.5)].all()


def test_misaligned_mirror_shifts_the_image(room):
    a = Renderer(hyper(160, 120, scale=0.25)).render(room, POSE)
    b = Renderer(hyper(160, 120, scale=0.25, camera_offset_m=(0.003, 0.0, 0.0))).render(room, POSE)
    assert np.abs(a.image.astype(int) - b.image.astype(int)).mean() > 1.0


# ---------------------------------------------------------------- golden images
CASES = {
    "hyperbolic": (lambda: hyper(128, 96, scale=0.2, camera_radius_m=0.012), POSE),
    "parabolic": (lambda: para(128, 96, scale=0.2, camera_radius_m=0.006), POSE),
    "spherical": (lambda: sphere_cam(128, 96, scale=0.2, camera_radius_m=0.015), POSE),
    "pinhole": (lambda: pinhole(128, 96, scale=0.2), se3((-2.5, -1.5, 1.0), (0.0, 0.15, 0.5))),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_golden_renders(room, name):
    make, tf = CASES[name]
    img = Renderer(make(), supersample=2).render(room, tf).image
    again = Renderer(make(), supersample=2).render(room, tf).image
    assert np.array_equal(img, again)
    path = GOLDEN / f"cameras_{name}.png"
    if os.environ.get("WMR_REGEN_GOLDEN"):
        GOLDEN.mkdir(exist_ok=True)
        cv2.imwrite(str(path), img[:, :, ::-1])
    want = cv2.imread(str(path))[:, :, ::-1].astype(int)
    diff = np.abs(img.astype(int) - want).max(axis=2)
    assert diff.mean() < 0.5 and (diff > 8).mean() < 0.005


def test_shadow_of_a_box_under_a_zenith_sun(tmp_path):
    """Light straight from above: floor points below the floating box get only the ambient term,
    the others ambient + intensity (hit points from the depth image, so independent of the
    shadow rays)."""
    world = build_world(tmp_path, [("floor", box((20, 20, 0.1), (0, 0, -0.05)), "grey"),
                                   ("plate", box((0.5, 0.5, 0.1), (3.0, 0.0, 1.0)), "grey")],
                        {"grey": (0.5, 0.5, 0.5)})
    sh = Shading(light_direction=(0.0, 0.0, 1.0), ambient=0.3, light_intensity=0.6, shadows=True)
    cam = pinhole(320, 240, scale=0.5)
    tf = se3((0.0, 0.0, 0.5), (0.0, np.radians(12.0), 0.0))
    res = Renderer(cam, sh).render(world, tf)
    u, v = np.meshgrid(np.arange(320.0), np.arange(240.0))
    _, d, _ = cam.rays(u.ravel(), v.ravel())
    p = tf[:3, 3] + (d @ tf[:3, :3].T) * res.depth_m.reshape(-1, 1)
    floor = (res.mesh_id.ravel() == 0)
    inside = floor & (np.abs(p[:, 0] - 3.0) < 0.23) & (np.abs(p[:, 1]) < 0.23)
    outside = floor & ((np.abs(p[:, 0] - 3.0) > 0.27) | (np.abs(p[:, 1]) > 0.27))
    g = res.image.reshape(-1, 3)[:, 1].astype(float)
    assert inside.sum() > 50 and outside.sum() > 1000
    assert np.abs(g[inside] - 0.5 * 0.3 * 255).max() <= 1.0
    assert np.abs(g[outside] - 0.5 * 0.9 * 255).max() <= 1.0
