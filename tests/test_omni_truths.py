"""Catadioptric cameras: their documented construction rules and the camera body's mask against
second methods.

The body of the real camera (a disc of radius r_b across the axis at the camera) hides the
pixels whose reflected ray comes back through it: checked against the image of the disc's rim
found by the Gauss-Newton projection through the mirror, and pixel by pixel against the
reflected line crossing the disc's plane, written out here for a non-central (spherical) mirror
whose reflected rays do not pass through the origin.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from wmr_sense.geometry import rot_rpy
from wmr_sense.sensors.cameras.mirror_trace import project_by_trace, trace
from wmr_sense.sensors.cameras.parabolic import parabolic_camera
from wmr_sense.sensors.cameras.spherical import spherical_camera

SPH = dict(radius=0.05, distance=0.2, l_f=0.009, t_pixel=1.0e-5, r_top=0.045, width=640, height=480)


def sph(**kw):
    return spherical_camera(**{**SPH, **kw})


def par(**kw):
    return parabolic_camera(0.01, 0.024, 230, 640, 480, **kw)


@pytest.mark.parametrize("make", [par, sph])
def test_default_principal_point_is_the_image_centre_and_a_given_one_is_kept(make):
    assert make().principal_point == (319.5, 239.5)
    assert make(u0=300.0, v0=250.0).principal_point == (300.0, 250.0)
    odd = parabolic_camera(0.01, 0.024, 230, 641, 481) if make is par else spherical_camera(**{**SPH, "width": 641, "height": 481})
    assert odd.principal_point == (320.0, 240.0)


def test_parabolic_camera_placement_kind_and_when_it_traces():
    a, r_top = 0.01, 0.024
    cam = par(camera_radius_m=0.004)
    assert cam.kind == "parabolic" and cam.camera_radius_m == 0.004 and cam.central
    np.testing.assert_allclose(cam.physical.position, [0.0, 0.0, -a - 10 * r_top])    # 10 rim radii below the vertex
    moved = par(camera_offset_m=(0.001, -0.002, 0.003))
    np.testing.assert_allclose(moved.physical.position, [0.001, -0.002, -a - 10 * r_top + 0.003])
    assert not moved.central and moved.trace_rays
    turned = par(camera_rpy=(0.0, 0.01, 0.2))
    np.testing.assert_allclose(turned.physical.rotation, rot_rpy(0.0, 0.01, 0.2), atol=1e-15)
    assert not turned.central and turned.trace_rays


def test_spherical_camera_placement_kind_rim_and_its_limits():
    cam = sph(camera_radius_m=0.01, camera_offset_m=(0.001, 0.0, -0.002))
    assert cam.kind == "spherical" and cam.camera_radius_m == 0.01 and not cam.central
    np.testing.assert_allclose(cam.physical.position, [0.001, 0.0, -0.202])
    rim = cam._rim_point()                          # the cap's edge faces the camera (below the centre)
    assert rim[0] == pytest.approx(0.045, rel=1e-12) and rim[2] == pytest.approx(-math.sqrt(0.05 ** 2 - 0.045 ** 2))
    assert sph(r_top=0.05).mirror.rim_z == pytest.approx(0.0, abs=1e-12)       # a hemisphere is allowed
    with pytest.raises(ValueError, match="outside the sphere"):
        sph(distance=0.05)                          # the pinhole on the sphere: not outside it
    with pytest.raises(ValueError, match="cannot exceed"):
        sph(r_top=0.0501)
    assert sph(distance=0.0500001).physical.position[2] == pytest.approx(-0.0500001)


@pytest.mark.parametrize("make", [par, sph])
def test_without_a_body_every_pixel_on_the_mirror_is_valid(make):
    cam = make()
    rng = np.random.default_rng(3)
    u, v = rng.uniform(0, 639, 400), rng.uniform(0, 479, 400)
    u[0], v[0] = cam.principal_point                # the axis: straight back at the camera
    _, _, hit = trace(cam.physical, cam.mirror, u, v)
    _, _, valid = cam.rays(u, v)
    if cam.central:
        hit = valid.copy()                          # the closed form's own rim test
        assert valid[0]
    np.testing.assert_array_equal(valid, hit)
    assert valid[0]


def test_the_body_hides_the_disc_image_found_by_projecting_its_rim_through_the_mirror():
    rb = 0.01
    cam = sph(camera_radius_m=rb)
    c = cam.physical.position
    u0, v0 = cam.principal_point
    guess = np.array([[u0 + 30.0, v0]])
    uv, ok = project_by_trace(cam.physical, cam.mirror, np.array([[c[0] + rb, c[1], c[2]]]), guess)
    assert ok.all()
    rho = float(np.hypot(uv[0, 0] - u0, uv[0, 1] - v0))
    assert 1.0 < rho < 200.0
    for az in (0.3, 2.2, -1.1):
        u = u0 + np.array([rho - 0.05, rho + 0.05]) * math.cos(az)
        v = v0 + np.array([rho - 0.05, rho + 0.05]) * math.sin(az)
        assert cam.rays(u, v)[2].tolist() == [False, True], az


def test_the_body_mask_pixel_by_pixel_for_a_moved_camera():
    """A displaced camera (c off the axis): a pixel is hidden iff its reflected line m + s r,
    s > 0, crosses the camera's plane z = c_z within r_b of c."""
    rb = 0.012
    cam = sph(camera_radius_m=rb, camera_offset_m=(0.004, -0.003, 0.0))
    c = cam.physical.position
    rng = np.random.default_rng(8)
    u0, v0 = cam.principal_point
    rad, az = rng.uniform(0, 25, 1500), rng.uniform(-math.pi, math.pi, 1500)
    u, v = u0 + rad * np.cos(az), v0 + rad * np.sin(az)
    m, r, hit = trace(cam.physical, cam.mirror, u, v)
    s = (c[2] - m[:, 2]) / r[:, 2]
    cross = m[:, :2] + s[:, None] * r[:, :2]
    hidden = hit & (s > 0) & (np.hypot(cross[:, 0] - c[0], cross[:, 1] - c[1]) <= rb)
    assert 50 < hidden.sum() < hit.sum() - 50                     # both kinds present
    _, _, valid = cam.rays(u, v)
    np.testing.assert_array_equal(valid, hit & ~hidden)


def test_the_radial_guess_is_the_far_field_image():
    """For points 100 km away only the direction matters: the tabulated guess of an aligned
    non-central camera is then its exact traced image, to well under a thousandth of a pixel."""
    from wmr_sense.sensors.cameras.omni import SENSOR_FROM_ALIGNED
    cam = sph()
    rng = np.random.default_rng(1)
    az, el = rng.uniform(-3.1, 3.1, 200), rng.uniform(-1.2, 0.3, 200)
    P = 1e5 * np.stack([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)], 1)
    uv, ok = cam.project(P)
    assert ok.all()
    guess = cam._radial_guess(P @ SENSOR_FROM_ALIGNED)
    assert np.hypot(*(guess - uv).T).max() < 1e-3


@pytest.mark.parametrize("make", [par, sph])
def test_image_edges_are_half_a_pixel_beyond_the_outer_pixel_centres(make):
    cam = make()
    w, h = cam.width, cam.height
    e = 1e-9
    inside = [(-0.5, 10), (w - 0.5 - e, 10), (10, -0.5), (10, h - 0.5 - e)]
    outside = [(-0.5 - e, 10), (w - 0.5, 10), (10, -0.5 - e), (10, h - 0.5), (w + 5.0, h + 5.0)]
    assert cam.in_image(np.array(inside)).all()
    assert not cam.in_image(np.array(outside)).any()


def test_project_needs_the_image_the_mirror_and_a_clear_line_past_the_body():
    """No points: empty answers.  A small image crops the rim; the camera body hides the nadir."""
    small = parabolic_camera(0.01, 0.024, 230, 200, 200, camera_radius_m=0.004)
    uv, ok = small.project(np.zeros((0, 3)))
    assert uv.shape == (0, 2) and ok.shape == (0,) and ok.dtype == bool
    pts = np.array([[4.0, 0.0, -0.2],        # low elevation: beyond the 200 px image (rim at 230 px)
                    [0.0, 0.0, -3.0],        # straight down: onto the camera's reflection
                    [0.3, 0.2, -3.0]])       # steeply down but clear of the body, inside the image
    uv, ok = small.project(pts)
    assert not small.in_image(uv[:1]).any() and small.in_image(uv[1:]).all()
    assert ok.tolist() == [False, False, True]


@pytest.mark.parametrize("orthographic", [False, True])
def test_the_real_camera_projects_its_own_pixel_rays_back_to_their_pixels(orthographic):
    from wmr_sense.sensors.cameras.mirror_trace import PhysicalCamera
    cam = PhysicalCamera(np.array([0.01, -0.02, -0.3]), rot_rpy(0.05, -0.03, 0.4), fx=800.0, fy=760.0,
                         u0=310.0, v0=250.0, orthographic=orthographic, metres_per_px=2e-4)
    u, v = np.array([10.0, 600.0, 333.3, 310.0]), np.array([470.0, 20.0, 111.1, 250.0])
    o, d = cam.pixel_rays(u, v)
    for s in (0.1, 2.0):
        np.testing.assert_allclose(cam.project(o + s * d), np.stack([u, v], 1), atol=1e-9)


def test_mirror_hits_lie_on_the_quadric_even_for_near_axial_rays():
    """Rays almost along the paraboloid's axis (A = (dx^2 + dy^2)/4a tiny): the stable root
    formula keeps the hit on the surface to rounding."""
    from wmr_sense.sensors.cameras.mirror_trace import paraboloid
    a = 0.01
    mir = paraboloid(a, 0.05)
    o = np.array([[0.003, 0.002, -0.5], [0.0, 0.004, -0.5], [0.001, 0.0, -0.5]])
    d = np.array([[1e-6, 2e-6, 1.0], [0.0, -3e-7, 1.0], [0.02, 0.01, 1.0]])
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    t, hit = mir.intersect(o, d)
    assert hit.all()
    p = o + t[:, None] * d
    np.testing.assert_allclose(p[:, 2], (p[:, 0] ** 2 + p[:, 1] ** 2) / (4 * a) - a, atol=1e-15)


def test_a_point_no_pixel_sees_does_not_spoil_the_others():
    """Gauss-Newton per point: a point above the rim converges nowhere and is flagged alone."""
    cam = sph()
    from wmr_sense.sensors.cameras.omni import SENSOR_FROM_ALIGNED
    P = np.array([[3.0, 1.0, -0.5], [0.0, 0.0, 50.0], [-2.0, 2.0, -1.0]])       # the middle one: the zenith
    uv0 = cam._radial_guess(P @ SENSOR_FROM_ALIGNED)
    uv, ok = project_by_trace(cam.physical, cam.mirror, P @ SENSOR_FROM_ALIGNED, np.nan_to_num(uv0, nan=0.0))
    assert ok.tolist() == [True, False, True]
    o, d, valid = cam.rays(uv[[0, 2], 0], uv[[0, 2], 1])
    to_p = P[[0, 2]] - o
    np.testing.assert_allclose(d, to_p / np.linalg.norm(to_p, axis=1, keepdims=True), atol=1e-9)


def test_design_inputs_must_be_positive_finite_numbers():
    from wmr_sense.sensors.cameras.design import design_hyperbolic
    good = dict(l_f_m=0.008, r_top_m=0.030, r_pixel=240, t_pixel_m=1.0e-5, p_over_q=1.2)
    for name in good:
        for bad in (0.0, math.inf, -1.0):
            with pytest.raises(ValueError, match=f"{name} must be a positive number"):
                design_hyperbolic(**{**good, name: bad})


def test_paraxial_rule_point_by_point_and_line_conic_ignores_the_normals_length():
    from wmr_sense.sensors.cameras.spherical import paraxial_image
    from wmr_sense.sensors.cameras.unified import line_conic
    R = 0.05
    L = np.array([[0.01, 0.0, -0.6], [0.0, 0.02, -0.3]])
    for i in range(2):
        mu = R / (2 * np.linalg.norm(L[i]) - R)                         # (10.73)
        np.testing.assert_allclose(paraxial_image(L, R)[i], mu * L[i], rtol=1e-14)
    n = np.array([0.3, -0.4, 0.5])
    np.testing.assert_allclose(line_conic(3.0 * n, 0.8), line_conic(n, 0.8), rtol=1e-14)


def test_lift_keeps_the_shape_of_a_pixel_grid():
    cam = par()
    u, v = np.meshgrid(np.linspace(100, 500, 5), np.linspace(50, 400, 4))
    d = cam.projection.lift(u, v)
    assert d.shape == (4, 5, 3)
    np.testing.assert_allclose(d.reshape(-1, 3), cam.projection.lift(u.ravel(), v.ravel()), rtol=1e-15)
    np.testing.assert_allclose(np.linalg.norm(d, axis=-1), 1.0, rtol=1e-12)


def test_panorama_centre_column_looks_forward_and_azimuth_falls_by_one_step_per_column():
    from wmr_sense.sensors.cameras.unwarp import panorama_directions
    for w in (9, 10):
        d = panorama_directions(w, 3, -0.3, 0.2)
        az = np.arctan2(d[0, :, 1], d[0, :, 0])
        step = np.remainder(az[:-1] - az[1:], 2 * np.pi)
        np.testing.assert_allclose(step, 2 * np.pi / w, rtol=1e-12)        # decreasing to the right
        np.testing.assert_allclose(az[0] + az[-1], 0.0, atol=1e-12)        # symmetric about forward
    assert panorama_directions(9, 3, -0.3, 0.2)[1, 4, :2].tolist() == [1.0, 0.0]     # column 4 of 9: forward


# ---------------------------------------------------------------- the unwarper's masked interpolation
def _shifted(n=12, dx=0.0):
    from wmr_sense.sensors.cameras.unwarp import Unwarper
    y, x = np.mgrid[0:n, 0:n].astype(np.float32)
    return Unwarper(x + np.float32(dx), y)


def test_the_validity_mask_is_eroded_by_the_full_3x3_neighbourhood():
    """An identity map: the output keeps exactly the pixels whose 3 x 3 neighbourhood is valid."""
    img = np.full((12, 12), 200, np.uint8)
    valid = np.ones((12, 12), bool)
    valid[5, 5] = False
    valid[2, 8] = False
    out = _shifted()(img, valid)
    keep = np.ones((12, 12), bool)
    for r, c in ((5, 5), (2, 8)):
        keep[r - 1:r + 2, c - 1:c + 2] = False
    np.testing.assert_array_equal(out, np.where(keep, 200, 0))
    assert out.dtype == np.uint8


def test_masked_interpolation_renormalizes_rounds_and_leaves_unseen_pixels_black():
    """Half a pixel to the right: a view pixel between a valid and a masked one takes the valid
    one's value (not half of it); between two valid ones the rounded mean; with no valid
    neighbour, 0; a map pointing off the image (as for directions the camera cannot see), 0."""
    img = np.tile(np.array([10, 13] * 6, np.uint8), (12, 1))
    valid = np.ones((12, 12), bool)
    valid[:, 7:] = False                          # eroded: columns 6.. carry no weight
    out = _shifted(dx=0.5)(img, valid)
    assert out[6, 2] == 12                        # (10 + 13) / 2 = 11.5 -> 12, rounded
    assert out[6, 4] == 12 and out[6, 5] == 13    # column 5.5: only column 5 counts (6 is masked)
    assert (out[6, 6:] == 0).all()                # no valid neighbour: black
    f = _shifted(dx=0.5)(img.astype(np.float32), valid)
    assert f.dtype == np.float32 and f[6, 2] == pytest.approx(11.5)
    off = _shifted(dx=-30.0)
    assert (off(img, valid) == 0).all() and (off(img) == 0).all()


def test_directions_the_camera_cannot_see_map_off_the_image():
    from wmr_sense.sensors.cameras.unwarp import Unwarper
    cam = sph()
    d = np.array([[[0.0, 0.0, 1.0], [1.0, 0.0, -0.3]]])   # the zenith (behind the mirror) and a seen one
    un = Unwarper.for_directions(cam, d)
    assert un.map_x[0, 0] <= -1.0 and un.map_y[0, 0] <= -1.0      # a pixel away from the image: sampled as 0
    assert 0.0 <= un.map_x[0, 1] < cam.width


def test_the_maps_of_a_non_central_camera_are_the_far_field_images():
    """A spherical mirror has no single viewpoint: each direction is imaged as a point 1 km away."""
    from wmr_sense.sensors.cameras.unwarp import Unwarper, panorama_directions
    cam = sph()
    d = panorama_directions(48, 6, -0.6, 0.1)
    un = Unwarper.for_directions(cam, d)
    flat = d.reshape(-1, 3)
    uv, ok = cam.project(flat / np.linalg.norm(flat, axis=1, keepdims=True) * 1e3)
    assert ok.all()
    # to the maps' float32 rounding (3e-5 px at these columns); 1.4 km instead of 1 km moves them 8e-4 px
    np.testing.assert_allclose(np.stack([un.map_x.ravel(), un.map_y.ravel()], 1), uv, atol=1e-4)


def test_elevation_range_with_an_inset_is_the_elevation_a_few_pixels_inside_the_rim():
    from wmr_sense.sensors.cameras.unwarp import Unwarper, elevation_range
    cam = par()
    lo, hi = elevation_range(cam)
    u0, v0 = cam.principal_point
    rim = cam.rim_radius_px                                   # 230 px: the rim on the centre row
    for inset in (0.5, 2.0):
        d = cam.rays(np.array([u0 + rim - inset]), np.array([v0]))[1][0]
        want = math.atan2(d[2], math.hypot(d[0], d[1]))
        lo_i, hi_i = elevation_range(cam, inset_px=inset)
        assert lo_i == lo and hi_i < hi and hi_i == pytest.approx(want, abs=2e-3), inset
    tiny = parabolic_camera(0.01, 0.024, 0.02, 640, 480, u0=2047.5 * 639 / 4095)    # a rim 0.02 px across,
    with pytest.raises(ValueError, match="sees nothing"):                            # between two samples
        elevation_range(tiny)
    assert Unwarper.panorama(cam, 64, height=10).map_x.shape == (10, 64)


def test_an_impossible_mirror_says_why():
    from wmr_sense.sensors.cameras.design import design_hyperbolic
    with pytest.raises(ValueError, match=r"no mirror: p/q = 50 gives q <= 0"):
        design_hyperbolic(0.008, 0.030, 240, 1.0e-5, 50.0)


def test_each_point_converges_on_its_own_and_converged_means_on_its_ray():
    """Gauss-Newton per point: with a budget of one step, a point started at its exact image
    (traced pixel, point 1.5 m along the reflected ray) has converged, and a point started 7 px
    off has not (it is still hundredths of a pixel away), in a batch exactly as alone; with the
    default budget both land on their pixels."""
    cam = sph()
    uv_true = np.array([[400.0, 300.0], [250.0, 180.0]])
    m, r, hit = trace(cam.physical, cam.mirror, uv_true[:, 0], uv_true[:, 1])
    assert hit.all()
    P = m + 1.5 * r
    uv0 = uv_true + [[0.0, 0.0], [6.0, -4.0]]
    uv, ok = project_by_trace(cam.physical, cam.mirror, P, uv0, iterations=1)
    assert ok.tolist() == [True, False]
    assert 1e-3 < np.hypot(*(uv[1] - uv_true[1])) < 1.0
    np.testing.assert_allclose(uv[0], uv_true[0], atol=1e-9)
    for k in range(2):
        uv_k, ok_k = project_by_trace(cam.physical, cam.mirror, P[k:k + 1], uv0[k:k + 1], iterations=1)
        assert ok_k[0] == ok[k] and np.array_equal(uv_k[0], uv[k])
    uv, ok = project_by_trace(cam.physical, cam.mirror, P, uv0)
    assert ok.all()
    np.testing.assert_allclose(uv, uv_true, atol=1e-9)


def test_points_seen_at_the_very_rim_are_found():
    """Far points seen by pixels from 1 px down to 3e-5 px inside the rim's image (the rim point
    through the real camera's own projection), along several azimuths.  Closer to the rim than
    the solver's difference step (1e-4 px) a neighbouring ray misses the mirror and the step is
    not finite: the solver then stays where it is, within that step of the pixel."""
    from wmr_sense.sensors.cameras.omni import SENSOR_FROM_ALIGNED
    cam = sph()
    ph = cam.physical
    rim = cam.rim_radius_px
    insets = np.array([1.0, 0.1, 1e-3, 3e-5])
    for az in (0.3, np.pi / 4, 2.2, -3 * np.pi / 4):
        u, v = ph.u0 + (rim - insets) * np.cos(az), ph.v0 + (rim - insets) * np.sin(az)
        m, r, hit = trace(ph, cam.mirror, u, v)
        assert hit.all()
        _, _, beyond = trace(ph, cam.mirror, [ph.u0 + (rim + 1e-5) * np.cos(az)], [ph.v0 + (rim + 1e-5) * np.sin(az)])
        assert not beyond.any()                                   # the rim's image is the mirror's edge
        uv, ok = cam.project((m + 1e3 * r) @ SENSOR_FROM_ALIGNED.T)
        assert ok.all(), az
        assert np.hypot(uv[:, 0] - u, uv[:, 1] - v).max() < 1e-4


def test_the_maps_place_each_direction_at_far_m_whatever_its_length():
    """For a non-central mirror the distance matters: with far_m = 0.8 m every map pixel's
    reflected ray (traced from the float32 map) passes through the point 0.8 m along its view
    direction, however long the direction vector was given (0.02 to 500)."""
    from wmr_sense.sensors.cameras.unwarp import Unwarper, panorama_directions
    cam = sph()
    d = panorama_directions(24, 4, -0.6, 0.1) * np.array([0.02, 1.0, 40.0, 500.0])[:, None, None]
    un = Unwarper.for_directions(cam, d, far_m=0.8)
    unit = d.reshape(-1, 3) / np.linalg.norm(d.reshape(-1, 3), axis=1, keepdims=True)
    o, ray, valid = cam.rays(un.map_x.ravel(), un.map_y.ravel())
    assert valid.all()
    miss = np.linalg.norm(np.cross(0.8 * unit - o, ray), axis=1)
    assert miss.max() < 1e-5                                      # metres, at 0.8 m
    far = Unwarper.for_directions(cam, d)                         # the default: 1 km
    assert np.hypot(far.map_x - un.map_x, far.map_y - un.map_y).min() > 0.1     # the parallax is real
