"""Camera models against closed forms, the book's worked design and the physical ray path."""
import numpy as np
import pytest

from wmr_sense.sensors.cameras.design import design_hyperbolic, mirror_height
from wmr_sense.sensors.cameras.hyperbolic import hyperbolic_camera, image_radius, mirror_radius
from wmr_sense.sensors.cameras.mirror_trace import trace
from wmr_sense.sensors.cameras.omni import SENSOR_FROM_ALIGNED
from wmr_sense.sensors.cameras.parabolic import parabolic_camera
from wmr_sense.sensors.cameras.pinhole import PinholeCamera
from wmr_sense.sensors.cameras.spherical import paraxial_image, spherical_camera
from wmr_sense.sensors.cameras.unified import line_conic, table_9_1

DES = design_hyperbolic(0.008, 0.030, 240, 1.0e-5, 1.2)


def hyper(**kw):
    return hyperbolic_camera(DES.p, DES.q, 0.008, 1.0e-5, 0.030, 640, 480, **kw)


def random_points(n=500, seed=0):
    rng = np.random.default_rng(seed)
    return rng.normal(size=(n, 3)) * [3.0, 3.0, 1.0] + [0.0, 0.0, -0.3]


def angle(a, b):
    a = a / np.linalg.norm(a, axis=1, keepdims=True)
    b = b / np.linalg.norm(b, axis=1, keepdims=True)
    return np.arctan2(np.linalg.norm(np.cross(a, b), axis=1), np.einsum("ij,ij->i", a, b))


# ---------------------------------------------------------------- design (Example 4.1)
@pytest.mark.parametrize("k, alpha, q, p, c, y_top", [
    (1.2, 96.464, 30.9213, 37.1056, 48.3006, 3.3987),
    (1.0, 81.089, 37.0183, 37.0183, 52.3518, -4.7035),
    (0.6, 49.200, None, None, None, None),
])
def test_design_reproduces_vision_2_2(k, alpha, q, p, c, y_top):
    d = design_hyperbolic(0.008, 0.030, 240, 1.0e-5, k)
    assert d.h == pytest.approx(0.100, abs=1e-12)
    assert np.degrees(d.alpha_max) == pytest.approx(alpha, abs=5e-4)
    for got, want in ((d.q, q), (d.p, p), (d.c, c), (d.y_top, y_top)):
        if want is not None:
            assert got * 1e3 == pytest.approx(want, abs=5e-5)
    # the mirror equation (4.1) passes through the rim, and (4.3) holds
    assert mirror_height(d.p, d.q, 0.030) == pytest.approx(d.y_top, abs=1e-12)
    assert d.q + k * np.hypot(d.h, 0.030) == pytest.approx(d.h * np.sqrt(1 + k * k), abs=1e-12)


def test_design_rejects_impossible_mirror():
    with pytest.raises(ValueError):
        design_hyperbolic(0.008, 0.030, 240, 1.0e-5, 50.0)


def test_unified_xi_of_example():
    assert hyper().projection.xi == pytest.approx(0.96622, abs=5e-6)


# ---------------------------------------------------------------- hyperbolic
def test_hyperbolic_project_lift_round_trip():
    cam = hyper()
    P = random_points()
    uv, ok = cam.projection.project(P @ SENSOR_FROM_ALIGNED)
    assert ok.mean() > 0.9
    _, d, _ = cam.rays(uv[ok, 0], uv[ok, 1])
    assert np.abs(d - P[ok] / np.linalg.norm(P[ok], axis=1, keepdims=True)).max() < 1e-9


def test_hyperbolic_matches_9_129():
    """(9.129): (x, y) = mu (X, Y), mu = l_f (p^2 - c^2) / ((p^2 + c^2) Z - 2 p c |P|) in metres."""
    cam = hyper()
    Pa = random_points() @ SENSOR_FROM_ALIGNED
    p, c = DES.p, DES.c
    mu = 0.008 * (p * p - c * c) / ((p * p + c * c) * Pa[:, 2] - 2 * p * c * np.linalg.norm(Pa, axis=1))
    uv, ok = cam.projection.project(Pa)
    want = np.array([319.5, 239.5]) + mu[:, None] * Pa[:, :2] / 1.0e-5
    assert np.abs(uv[ok] - want[ok]).max() < 1e-9


def test_traced_reflection_agrees_with_lifting():
    cam = hyper()
    rng = np.random.default_rng(1)
    r = 240 * np.sqrt(rng.uniform(0.001, 1.0, 2000))
    th = rng.uniform(0, 2 * np.pi, 2000)
    u, v = 319.5 + r * np.cos(th), 239.5 + r * np.sin(th)
    m, refl, hit = trace(cam.physical, cam.mirror, u, v)
    assert hit.all()
    _, lifted, valid = cam.rays(u, v)
    assert valid.all()
    assert angle(refl @ SENSOR_FROM_ALIGNED.T, lifted).max() < 1e-9
    # single viewpoint: the reflected ray, extended back, passes through F_m
    assert angle(refl, m).max() < 1e-9


def test_rim_maps_to_r_pixel():
    cam = hyper()
    assert cam.rim_radius_px == pytest.approx(240.0, abs=1e-9)
    assert cam.projection.radius_px(cam.elevation_max) == pytest.approx(240.0, abs=1e-9)
    assert np.degrees(cam.elevation_max) + 90.0 == pytest.approx(np.degrees(DES.alpha_max), abs=1e-9)
    # just inside / outside the rim
    _, _, valid = cam.rays(np.array([319.5 + 239.9, 319.5 + 240.1]), np.array([239.5, 239.5]))
    assert valid.tolist() == [True, False]


def test_corrected_4_5_image_radius():
    cam = hyper()
    e = np.linspace(-1.3, cam.elevation_max, 50)
    # x(phi) lies on the mirror (4.1) along the ray of elevation phi
    x = mirror_radius(DES.p, DES.q, e)
    assert np.abs(mirror_height(DES.p, DES.q, x) - x * np.tan(e)).max() < 1e-12
    r45 = image_radius(DES.p, DES.q, 0.008, 1.0e-5, e)
    # the design's (4.5) form with r_pixel / r_top and (2c + y_top) = h
    r_book = x * (2 * DES.c + DES.y_top) * 240 / ((x * np.tan(e) + 2 * DES.c) * 0.030)
    assert np.abs(r45 - cam.projection.radius_px(e)).max() < 1e-9
    assert np.abs(r_book - r45).max() < 1e-9


def test_camera_disc_is_masked():
    cam = hyper(camera_radius_m=0.012)
    # the camera body (radius 12 mm at 2c below F_m) hides directions within atan(r/2c) of the nadir
    r_disc = cam.projection.radius_px(-np.pi / 2 + np.arctan(0.012 / (2 * DES.c)))
    _, _, valid = cam.rays(np.array([319.5 + r_disc - 0.05, 319.5 + r_disc + 0.05]), np.array([239.5, 239.5]))
    assert valid.tolist() == [False, True]


def test_misaligned_camera_traced_projection():
    cam = hyper(camera_offset_m=(0.002, -0.001, 0.003), camera_rpy=(0.02, -0.01, 0.3))
    assert not cam.central
    P = random_points(60, seed=3)
    uv, ok = cam.project(P)
    assert ok.mean() > 0.5
    o, d, valid = cam.rays(uv[ok, 0], uv[ok, 1])
    assert valid.all()
    # each traced ray passes through its point
    assert angle(P[ok] - o, d).max() < 1e-9


# ---------------------------------------------------------------- parabolic, Table 9.1
def test_parabolic_round_trip_trace_and_rim():
    cam = parabolic_camera(0.01, 0.024, 230, 640, 480)
    P = random_points()
    uv, ok = cam.project(P)
    _, d, _ = cam.rays(uv[ok, 0], uv[ok, 1])
    assert np.abs(d - P[ok] / np.linalg.norm(P[ok], axis=1, keepdims=True)).max() < 1e-9
    m, refl, hit = trace(cam.physical, cam.mirror, uv[ok, 0], uv[ok, 1])
    assert hit.all()
    assert angle(refl @ SENSOR_FROM_ALIGNED.T, d).max() < 1e-9
    # (9.112): the mirror point is 2a P / (rho - z)
    Pa = P[ok] @ SENSOR_FROM_ALIGNED
    rho = np.linalg.norm(Pa, axis=1)
    assert np.abs(m - 0.02 * Pa / (rho - Pa[:, 2])[:, None]).max() < 1e-12
    assert cam.rim_radius_px == pytest.approx(230.0, abs=1e-9)


def test_table_9_1_corrected_matches_physical_models():
    p, q, c = DES.p, DES.q, DES.c
    a, d = q * q / (2 * p), 2 * c          # latus rectum 4a = 2 q^2 / p, foci 2c apart
    xi, scale = table_9_1("hyperbolic", a=a, d=d)
    proj = hyper().projection
    assert xi == pytest.approx(proj.xi, rel=1e-12)
    assert scale * 0.008 / (d * 1.0e-5) == pytest.approx(proj.gamma_x, rel=1e-12)
    # the printed 2a^2 would not
    assert d / np.sqrt(d * d + 2 * a * a) != pytest.approx(proj.xi, rel=1e-3)
    xi_p, scale_p = table_9_1("parabolic", a=0.01)
    cam = parabolic_camera(0.01, 0.024, 230, 640, 480)
    assert (xi_p, scale_p / (0.024 / 230)) == pytest.approx((cam.projection.xi, cam.projection.gamma_x), rel=1e-12)


@pytest.mark.parametrize("make", [hyper, lambda: parabolic_camera(0.01, 0.024, 230, 640, 480)])
def test_line_images_on_13_7_3_conic(make):
    cam = make()
    pr = cam.projection
    rng = np.random.default_rng(5)
    for _ in range(5):
        a, u = rng.normal(size=3) * 2, rng.normal(size=3)
        pts = a + np.linspace(-3, 3, 40)[:, None] * u
        Pa = pts @ SENSOR_FROM_ALIGNED
        uv, ok = pr.project(Pa)
        n = np.cross(Pa[0], Pa[-1])
        H = line_conic(n * [1, 1, -1], pr.xi)
        x = np.stack([(uv[ok, 0] - pr.u0) / pr.gamma_x, (uv[ok, 1] - pr.v0) / pr.gamma_y, np.ones(ok.sum())], 1)
        res = np.einsum("ni,ij,nj->n", x, H, x)
        grad = 2 * x @ H
        assert np.abs(res / np.linalg.norm(grad[:, :2], axis=1)).max() < 1e-10


# ---------------------------------------------------------------- spherical
def test_spherical_projection_is_exact_reflection():
    cam = spherical_camera(0.05, 0.2, 0.009, 1.0e-5, 0.045, 640, 480)
    P = random_points(80, seed=7)
    uv, ok = cam.project(P)
    assert ok.mean() > 0.5
    o, d, valid = cam.rays(uv[ok, 0], uv[ok, 1])
    assert valid.all()
    assert angle(P[ok] - o, d).max() < 1e-9
    # law of reflection at the mirror point: equal angles with the sphere normal
    m = o @ SENSOR_FROM_ALIGNED
    n = m / np.linalg.norm(m, axis=1, keepdims=True)
    inc = m - cam.physical.position
    inc /= np.linalg.norm(inc, axis=1, keepdims=True)
    assert np.abs(np.einsum("ij,ij->i", -inc, n) - np.einsum("ij,ij->i", d @ SENSOR_FROM_ALIGNED, n)).max() < 1e-12


def test_spherical_paraxial_rule_10_73_near_axis():
    """(10.73) is the paraxial virtual image: two reflected rays near the axis, extended back,
    meet at mu L (to second order in the ray angle)."""
    from wmr_sense.sensors.cameras.mirror_trace import sphere
    R = 0.05
    mir = sphere(R, 0.0)
    L = np.array([0.0, 0.0, -0.6])
    d = np.array([[1e-4, 0.0, 1.0], [-1e-4, 0.0, 1.0]])
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    o = np.repeat(L[None], 2, 0)
    t, hit = mir.intersect(o, d)
    m = o + d * t[:, None]
    n = mir.normal(m)
    r = d - 2 * np.einsum("ij,ij->i", d, n)[:, None] * n
    # intersect the two backward lines m_i - s r_i on the axis (x = 0)
    s0 = m[0, 0] / r[0, 0]
    image = m[0] - s0 * r[0]
    assert image[2] == pytest.approx(paraxial_image(L, R)[0, 2], abs=1e-6)


# ---------------------------------------------------------------- pinhole
def test_pinhole_distortion_round_trip():
    cam = PinholeCamera(500.0, 520.0, 320.0, 240.0, 640, 480, (-0.2, 0.05, 0.001, -0.002, 0.01))
    rng = np.random.default_rng(2)
    P = np.stack([rng.uniform(2, 8, 400), rng.uniform(-3, 3, 400), rng.uniform(-2, 2, 400)], 1)
    uv, ok = cam.project(P)
    assert ok.sum() > 100
    _, d, valid = cam.rays(uv[ok, 0], uv[ok, 1])
    assert valid.all()
    assert angle(d, P[ok]).max() < 1e-9


def test_pinhole_intrinsics_10_77_and_axes():
    cam = PinholeCamera.from_focal(0.0036, 5.6e-6, 640, 480)
    assert cam.fx == pytest.approx(0.0036 / 5.6e-6)
    # forward on the principal point, left of the axis -> left of the image, up -> top
    uv, ok = cam.project(np.array([[5.0, 0.0, 0.0], [5.0, 1.0, 0.0], [5.0, 0.0, 1.0]]))
    assert ok.all()
    assert uv[0] == pytest.approx([319.5, 239.5])
    assert uv[1, 0] < 319.5 and uv[2, 1] < 239.5
    assert uv[1, 0] == pytest.approx(319.5 - cam.fx / 5.0)


def test_omni_image_convention():
    """Robot forward (+x) toward the image top, robot left (+y) on the image's right."""
    for cam in (hyper(), parabolic_camera(0.01, 0.024, 230, 640, 480),
                spherical_camera(0.05, 0.2, 0.009, 1.0e-5, 0.045, 640, 480)):
        uv, ok = cam.project(np.array([[4.0, 0.0, -0.2], [0.0, 4.0, -0.2]]))
        assert ok.all()
        u0, v0 = cam.principal_point
        assert uv[0, 1] < v0 - 20 and abs(uv[0, 0] - u0) < 1e-6
        assert uv[1, 0] > u0 + 20 and abs(uv[1, 1] - v0) < 1e-6
