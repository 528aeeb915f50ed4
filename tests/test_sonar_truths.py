"""The single sonar (book Sec 4.4.1, docs/sensors.md "Sonar") against truths computed by hand:
the piston beam from a power series of J1 (not scipy), ray sampling by its geometric
promises, and echoes in an exact world of planes (rays cast analytically in float64) where every
ray's range, incidence, mirror image and energy is worked out here, ray by ray, from the
documented rules: E = P_tx P_rx g / R^2 with g = rho cos^2 psi (diffuse) or rho within the
critical angle (specular), bounces mirrored as d' = d + 2 cos psi n with gain rho, corner paths
R = (path + return leg) / 2 heard within one ray spacing of the way back, the first audible echo
inside [min_range, max_range] read as v_assumed t0 / 2, t0 = 2 R / v_true, v = sqrt(gamma R_air T)."""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from types import SimpleNamespace
from typing import Optional

import numpy as np
import pytest

from wmr_sense.sensors.base import MountSpec, Truth
from wmr_sense.sensors.loader import sensor_from_dict
from wmr_sense.sensors.sonar import (FirstEchoes, KIND_DIRECT, KIND_MULTIPATH, Ping, SonarBeam, SonarSpec,
                                     cone_directions, describe_echo, direct_arrivals, hear_pings, mu_a_from_beam_width,
                                     mu_a_from_radius, piston_pattern, sonar_surface_table, speed_of_sound)
from wmr_sense.sensors.ranging import SURFACE_OFFSET_M
from wmr_sense.world.hits import Hits


# ====================================================================== an exact world of planes
@dataclass
class Plane:
    """``normal . p = offset`` (normal unit), optionally the rectangle centre +- half_u u +- half_v v."""
    name: str
    normal: tuple
    offset: float
    surface: str = "diffuse"
    critical_deg: float = 90.0
    rho: float = 0.9
    rect: Optional[tuple] = None          # (centre, u, half_u, v, half_v)


class PlaneWorld:
    """What a sonar asks of a world (``cast``, ``materials``, ``entities``, ``temperature_K``,
    ``pings``, ``without``), one material per plane, rays cast exactly in float64."""

    def __init__(self, planes, temperature_K: float = 293.15, pings=(), skip=None):
        self.planes = list(planes)
        self.materials = [SimpleNamespace(sonar=SimpleNamespace(surface=p.surface, critical_angle_deg=p.critical_deg,
                                                                reflectivity=p.rho)) for p in self.planes]
        self.entities = [SimpleNamespace(name=p.name) for p in self.planes]
        self.temperature_K, self.pings, self.skip = temperature_K, pings, skip
        self.cast_ranges: list[float] = []

    def without(self, j):
        """The world without plane ``j`` (a robot's view hides that robot's own body)."""
        if j is None:
            return self
        return PlaneWorld([p for k, p in enumerate(self.planes) if k != j], self.temperature_K, self.pings)

    def cast(self, origins, directions, max_range: float = np.inf) -> Hits:
        self.cast_ranges.append(float(max_range))
        d = np.asarray(directions, dtype=float).reshape(-1, 3)
        n = len(d)
        o = np.broadcast_to(np.asarray(origins, dtype=float).reshape(-1, 3), (n, 3))
        u = d / np.linalg.norm(d, axis=1, keepdims=True)
        best, which = np.full(n, np.inf), np.full(n, -1)
        for k, p in enumerate(self.planes):
            nv = np.asarray(p.normal, dtype=float)
            den = u @ nv
            with np.errstate(divide="ignore", invalid="ignore"):
                t = (p.offset - o @ nv) / den
            ok = (den != 0.0) & (t > 0.0)
            if p.rect is not None:
                c, a, ha, b, hb = p.rect
                q = o + np.where(ok, t, 0.0)[:, None] * u - np.asarray(c, float)
                ok &= (np.abs(q @ np.asarray(a, float)) <= ha) & (np.abs(q @ np.asarray(b, float)) <= hb)
            closer = ok & (t < best) & (t <= max_range)
            best[closer], which[closer] = t[closer], k
        hit = which >= 0
        point = np.where(hit[:, None], o + np.where(hit, best, 0.0)[:, None] * u, np.nan)
        normal = np.zeros((n, 3))
        for k, p in enumerate(self.planes):
            sel = which == k
            nv = np.asarray(p.normal, dtype=float)
            normal[sel] = np.where((u[sel] @ nv)[:, None] > 0, -nv, nv)        # turned to face the ray
        ids = which.astype(np.int32)
        return Hits(best, point, normal, ids.copy(), ids.copy(), np.where(hit, 0, -1).astype(np.int32))


def j1(x: float) -> float:
    """Bessel J1 from Bessel's integral (1 / 2 pi) int_0^2pi cos(tau - x sin tau) d tau, by the
    trapezoid rule (exact to rounding for a periodic integrand this smooth; not scipy)."""
    tau = np.linspace(0.0, 2.0 * math.pi, 1024, endpoint=False)
    return float(np.mean(np.cos(tau - x * np.sin(tau))))


def piston(theta: float, mu_a: float) -> float:
    """(2 J1(x)/x)^2, x = mu a sin theta: the one-way piston intensity, 1 on the axis."""
    x = mu_a * math.sin(theta)
    if abs(x) < 1e-3:                            # 2 J1(x) / x = 1 - x^2 / 8 + x^4 / 192 - ...
        return (1.0 - x * x / 8.0 + x ** 4 / 192.0) ** 2
    return (2.0 * j1(x) / x) ** 2


def speed(T: float) -> float:
    """sqrt(gamma R T), gamma = 1.4, R = 287.05 J/(kg K) (book L3129-3131)."""
    return math.sqrt(1.4 * 287.05 * T)


def rot_z(yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


QUIET = dict(sigma_fraction=0.0, noise=[])
BEAM15 = dict(type="sonar", beam_width_deg=15.0, coarse_spacing_deg=None, **QUIET)


def make_sonar(z: float = 0.0, **fields):
    data = {k: v for k, v in {**BEAM15, **fields}.items() if v is not None}
    return sensor_from_dict("sonar", data, "<test>", "", MountSpec(xyz=(0.0, 0.0, z)))


def truth(x=0.0, y=0.0, yaw_deg=0.0, t=0.0) -> Truth:
    return Truth(t, np.array([x, y, math.radians(yaw_deg)]), np.zeros(3), np.zeros(2), np.zeros(2))


def rng(seed=0):
    return np.random.default_rng(seed)


def mu_a_of(beam_width_deg: float) -> float:
    """mu a sin(theta_3dB / 2) = 1.6163, the root of (2 J1(x)/x)^2 = 1/2 (found here by bisection)."""
    lo, hi = 1.0, 2.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if piston(math.pi / 2, mid) > 0.5 else (lo, mid)
    return lo / math.sin(math.radians(beam_width_deg) / 2.0)


def sampled(s) -> list[tuple[np.ndarray, float]]:
    """The sensor-frame rays a sonar casts, each with P(theta) worked out here."""
    mu_a = s.core.beam.mu_a
    return [(d, piston(math.acos(min(1.0, d[0])), mu_a)) for d in s.core.beam.directions]


def first_direct(world: PlaneWorld, s, origin, yaw: float, rows=None):
    """The first audible direct echo, ray by ray (of the beam's rays ``rows``, default all): (range,
    plane index) or (inf, -1)."""
    spec, thr = s.spec, 1.0 / s.spec.detection_range_m ** 2
    k = spec.assumed_speed_m_s / speed(world.temperature_K)
    best = (math.inf, -1)
    rays = sampled(s)
    for d, w in (rays if rows is None else [rays[r] for r in rows]):
        u = rot_z(yaw) @ d
        t, j = hit_of(world, np.asarray(origin, float), u)
        if j < 0:
            continue
        p = world.planes[j]
        c = abs(float(np.dot(p.normal, u)))
        g = p.rho * c * c if p.surface == "diffuse" else (p.rho if c >= math.cos(math.radians(p.critical_deg)) else 0.0)
        if w * w * g / t ** 2 >= thr and spec.min_range_m / k <= t <= spec.max_range_m / k and t < best[0]:
            best = (t, j)
    return best


def hit_of(world: PlaneWorld, o: np.ndarray, u: np.ndarray) -> tuple[float, int]:
    """Nearest plane along the unit ray o + t u, by hand."""
    best = (math.inf, -1)
    for j, p in enumerate(world.planes):
        den = float(np.dot(p.normal, u))
        if den == 0.0:
            continue
        t = (p.offset - float(np.dot(p.normal, o))) / den
        if t > 0 and t < best[0]:
            best = (t, j)
    return best


# ====================================================================== beam: closed forms
def test_speed_of_sound_and_the_piston_pattern_in_closed_form():
    for T in (250.0, 293.15, 330.0):
        assert speed_of_sound(T) == pytest.approx(speed(T), rel=1e-15)
    th = np.radians([-30.0, -12.0, -5.0, -1e-10, 0.0, 1e-10, 3.0, 7.5, 20.0, 60.0])
    for mu_a in (5.0, 17.4, 40.0):
        got = piston_pattern(th, mu_a)
        want = [piston(t, mu_a) for t in th]
        np.testing.assert_allclose(got, want, rtol=1e-11, atol=1e-15)
        np.testing.assert_array_equal(piston_pattern(-th, mu_a), got)                # even in theta
    assert piston_pattern(0, 17.0) == 1.0 and piston_pattern(np.array([0, 0]), 3.0).tolist() == [1.0, 1.0]
    with warnings.catch_warnings():                # the axis's 0/0 is guarded, not computed and discarded
        warnings.simplefilter("error")
        assert piston_pattern(np.array([0.0, 0.1]), 17.0)[0] == 1.0
    # continuous across the 0/0 guard: x = 1e-9 exactly (sin(1e-9) = 1e-9 in binary) gives 1 - x^2/8 = 1
    assert math.sin(1e-9) == 1e-9
    assert piston_pattern(1e-9, 1.0) == pytest.approx(1.0, abs=1e-15)
    assert piston_pattern(np.array([1e-9, 2e-9, 1e-3]), 1.0) == pytest.approx([1.0, 1.0, piston(1e-3, 1.0)], rel=1e-12)
    # the zeros of J1 close the main lobe and the first side lobe
    for x0, name in ((3.8317, "first null"), (7.0156, "second null")):
        assert piston_pattern(math.asin(x0 / 20.0), 20.0) < 1e-8, name
    assert piston_pattern(math.asin(1.6163 / 20.0), 20.0) == pytest.approx(0.5, abs=1e-4)


def test_mu_a_from_the_beam_width_and_from_the_radius():
    for bw in (5.0, 10.7, 15.0, 30.0, 120.0):
        assert mu_a_from_beam_width(math.radians(bw)) == pytest.approx(mu_a_of(bw), rel=1e-4)
    # mu = 2 pi / lambda, lambda = v / f: the Polaroid's 19.2 mm at 49.4 kHz in 343.2 m/s air
    lam = 343.2 / 49.4e3
    assert mu_a_from_radius(0.0192, 49.4e3, 343.2) == pytest.approx(2 * math.pi / lam * 0.0192, rel=1e-14)
    # the spec picks the formula its beam field asks for; with a radius the wavelength is v_assumed / f
    for T in (273.15, 293.15):
        spec = SonarSpec(type="sonar", transducer_radius_m=0.0192, frequency_hz=40e3, assumed_temperature_K=T)
        assert spec.mu_a() == pytest.approx(2 * math.pi * 40e3 / speed(T) * 0.0192, rel=1e-14)
    assert SonarSpec(type="sonar", beam_width_deg=15.0).mu_a() == pytest.approx(mu_a_of(15.0), rel=1e-4)


@pytest.mark.parametrize("bw, side", [(15.0, False), (15.0, True), (120.0, False), (60.0, True)])
def test_the_beam_of_a_spec(bw, side):
    """half_3db: P = 1/2; half_extent: the first (second with side lobes) zero of J1, or 90 deg when
    mu a is below it; every ray weighted by P(its off-axis angle); receive_weight 0 outside."""
    spec = SonarSpec(type="sonar", beam_width_deg=bw, side_lobes=side, ray_spacing_deg=2.0)
    b = SonarBeam.from_spec(spec)
    mu_a = mu_a_of(bw)
    assert b.mu_a == pytest.approx(mu_a, rel=1e-4)
    assert b.half_3db == pytest.approx(math.radians(bw) / 2, rel=1e-9)
    assert piston(b.half_3db, mu_a) == pytest.approx(0.5, abs=1e-4)
    x_null = 7.0156 if side else 3.8317
    extent = math.asin(x_null / b.mu_a) if b.mu_a > x_null else math.pi / 2
    assert b.half_extent == pytest.approx(extent, rel=1e-12)
    if mu_a > x_null:
        assert piston(b.half_extent, mu_a) < 1e-8
    assert b.spacing == pytest.approx(math.radians(2.0), rel=1e-15)
    np.testing.assert_allclose(b.off_axis, np.arccos(np.clip(b.directions[:, 0], -1, 1)), atol=1e-7)
    np.testing.assert_allclose(b.weight, [piston(t, b.mu_a) for t in b.off_axis], rtol=1e-11, atol=1e-15)
    # receive weight: P(theta) inside the sampled lobes (the edge included), 0 past them
    th = np.array([0.0, 0.3 * b.half_extent, b.half_extent, min(b.half_extent + 1e-6, math.pi)])
    rw = b.receive_weight(np.cos(th))
    np.testing.assert_allclose(rw[:3], [piston(t, b.mu_a) for t in th[:3]], rtol=1e-9, atol=1e-12)
    assert rw[3] == (0.0 if b.half_extent < math.pi / 2 else rw[3])
    assert b.receive_weight(np.array([1.0 + 1e-12, -1.0]))[0] == 1.0        # cosines past 1 are clipped


# ====================================================================== ray sampling
@pytest.mark.parametrize("half_deg, spacing_deg", [(12.75, 0.5), (12.75, 2.0), (30.0, 3.0), (3.0, 1.0)])
def test_cone_rays_are_unit_cover_the_cone_and_ring_every_spacing(half_deg, spacing_deg):
    half, s = math.radians(half_deg), math.radians(spacing_deg)
    d, off = cone_directions(half, s, "cone")
    np.testing.assert_allclose(np.linalg.norm(d, axis=1), 1.0, rtol=1e-14)
    np.testing.assert_allclose(off, np.arccos(np.clip(d[:, 0], -1, 1)), atol=1e-7)
    rings = np.unique(np.round(off / s, 9))
    n = int(math.floor(half_deg / spacing_deg + 1e-9))     # the axis, then rings every spacing to the edge
    np.testing.assert_array_equal(rings, np.arange(n + 1))
    assert np.sum(off == 0) == 1 and np.all(off <= half + 1e-12)
    for k in range(1, n + 1):
        ring = d[np.isclose(off, k * s)]
        circumference = 2 * math.pi * math.sin(k * s)
        assert len(ring) == max(3, round(circumference / s))            # rays about a spacing apart
        az = np.sort(np.arctan2(ring[:, 2], ring[:, 1]) % (2 * math.pi))
        np.testing.assert_allclose(np.diff(np.append(az, az[0] + 2 * math.pi)), 2 * math.pi / len(ring), atol=1e-9)
        # odd rings are turned half a step against the even ones (no radial lines of rays)
        first = az[0] * len(ring) / (2 * math.pi)
        assert first == pytest.approx(0.5 * (k % 2), abs=1e-9)
    # covering: every direction of the cone is within about a spacing of a ray
    g = np.random.default_rng(4)
    th = half * np.sqrt(g.random(400))
    ph = 2 * math.pi * g.random(400)
    probe = np.stack([np.cos(th), np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph)], 1)
    gap = np.arccos(np.clip((probe @ d.T).max(1), -1, 1))
    assert gap.max() <= 0.8 * s


def test_fan_rays_and_the_edge_ray_at_a_whole_number_of_spacings():
    s = math.radians(0.5)
    d, off = cone_directions(math.radians(12.75), s, "fan")
    a = np.arctan2(d[:, 1], d[:, 0])
    np.testing.assert_allclose(a, s * np.arange(-25, 26), atol=1e-15)
    np.testing.assert_array_equal(d[:, 2], 0.0)
    np.testing.assert_allclose(off, np.abs(a), atol=1e-15)
    # 0.3 / 0.1 is 2.9999999999999996 in floating point: the edge ray at exactly 3 spacings is kept
    assert 0.3 / 0.1 < 3
    for kind in ("fan", "cone"):
        _, off = cone_directions(0.3, 0.1, kind)
        assert off.max() == pytest.approx(0.3, abs=1e-12)


# ====================================================================== direct echoes of a plane
WALL = Plane("wall", (1.0, 0.0, 0.0), 2.0, "diffuse", 90.0, 0.9)
GLASS = Plane("glass", (1.0, 0.0, 0.0), 2.0, "specular", 10.0, 0.95)

DIRECT_CASES = {
    # name: (plane, yaw_deg, offset, sonar fields, world temperature)
    "diffuse square on": (WALL, 0.0, 2.0, {}, 293.15),
    "diffuse at 20 deg, the near edge too weak": (WALL, 20.0, 2.0, {"detection_range_m": 4.0}, 293.15),
    "diffuse at 25 deg, 1 m detection range": (WALL, -25.0, 0.6, {"detection_range_m": 1.0}, 293.15),
    "diffuse, radius beam, side lobes": (WALL, 14.0, 1.5, {"beam_width_deg": None, "transducer_radius_m": 0.0192,
                                                        "frequency_hz": 49.4e3, "side_lobes": True,
                                                        "detection_range_m": 30.0}, 293.15),
    "specular within the critical angle": (GLASS, 15.0, 2.0, {"detection_range_m": 50.0}, 293.15),
    "specular, only the lobe edge within": (GLASS, -20.5, 1.0, {"detection_range_m": 200.0}, 293.15),
    "specular turned away: no echo": (GLASS, 30.0, 1.0, {"detection_range_m": 1e4}, 293.15),
    "cold room, the wall just inside the window": (WALL, 0.0, 4.8, {}, 273.15),
    "cold room, the wall just past the window": (WALL, 0.0, 4.85, {}, 273.15),
    "cold room, blanking: only the outer rays": (WALL, 0.0, 0.113, {}, 273.15),
    "warm device in a cold room, blanked": (WALL, 0.0, 0.1, {"assumed_temperature_K": 313.15}, 273.15),
    "fan, 1 deg rays, hot room": (WALL, 5.0, 3.0, {"ray_spacing_deg": 1.0, "sampling": "fan"}, 310.0),
}


@pytest.mark.parametrize("case", list(DIRECT_CASES))
def test_a_plane_answers_at_its_nearest_audible_ray(case):
    plane, yaw, offset, fields, T = DIRECT_CASES[case]
    plane = Plane(plane.name, plane.normal, offset, plane.surface, plane.critical_deg, plane.rho)
    world = PlaneWorld([plane], temperature_K=T)
    fields = {"sampling": "cone", "ray_spacing_deg": 2.0, **fields}
    s = make_sonar(**fields)
    want, j = first_direct(world, s, (0.0, 0.0, 0.0), math.radians(yaw))
    m = s.measure(truth(yaw_deg=yaw), world, rng())
    k = speed(s.spec.assumed_temperature_K) / speed(T)
    if j < 0:
        assert not m.valid and m.value == s.spec.max_range_m and m.extra == {"echo": None}
        return
    assert m.valid and m.extra["echo"] == plane.name and m.extra["echo_kind"] == "direct"
    assert m.value == pytest.approx(want * k, rel=1e-12)
    assert m.extra["time_of_flight_s"] == pytest.approx(2 * want / speed(T), rel=1e-12)


def test_the_cases_probe_both_sides_of_each_rule():
    """The cases above are not all alike: some are heard at the square-on ray, some at an edge ray,
    some not at all (so a rule that ignored the threshold, the window or the incidence fails one)."""
    got = {}
    for case, (plane, yaw, offset, fields, T) in DIRECT_CASES.items():
        s = make_sonar(**{"ray_spacing_deg": 2.0, **fields})
        world = PlaneWorld([Plane(plane.name, plane.normal, offset, plane.surface, plane.critical_deg, plane.rho)], T)
        r, j = first_direct(world, s, (0.0, 0.0, 0.0), math.radians(yaw))
        got[case] = (j, r / offset if j >= 0 else None)
    assert got["diffuse square on"] == (0, 1.0)
    assert got["cold room, the wall just past the window"][0] == -1
    assert got["specular turned away: no echo"][0] == -1
    assert got["cold room, blanking: only the outer rays"][1] > 1.01
    assert got["diffuse at 20 deg, the near edge too weak"][1] > 1.0 / math.cos(math.radians(20.0 - 7.5)) * 0.999


# ====================================================================== bounces: mirror images by hand
def mirror(u: np.ndarray, n) -> np.ndarray:
    n = np.asarray(n, float)
    return u - 2.0 * float(np.dot(u, n)) * n


def ray_on(world, o, u, exclude):
    """hit_of, but never the plane the ray just left."""
    best = (math.inf, -1)
    for j, p in enumerate(world.planes):
        den = float(np.dot(p.normal, u))
        if j == exclude or den == 0.0:
            continue
        t = (p.offset - float(np.dot(p.normal, o))) / den
        if 0 < t < best[0]:
            best = (t, j)
    return best


MIRROR_ROOM = [Plane("glass", (1.0, 0.0, 0.0), 2.0, "specular", 5.0, 0.95),
               Plane("wall", (0.0, 1.0, 0.0), 3.0, "diffuse", 90.0, 0.8)]


@pytest.mark.parametrize("detection, bounces", [(20.0, 2), (6.0, 1), (20.0, 0), (3.0, 2)])
def test_mirror_then_diffuse_reads_the_path_from_the_mirror_image(detection, bounces):
    """Glass x = 2 (critical 5 deg) mirrors every ray of a sonar at the origin facing 30 deg onto
    the diffuse wall y = 3.  The echo retraces its path: reading = the total path, which is the
    distance from the sonar's mirror image (4, 0) to the wall point; energy w^2 rho_g^2 rho_w
    cos^2 psi_w / L^2 (the glass passed twice)."""
    world = PlaneWorld(MIRROR_ROOM)
    s = make_sonar(ray_spacing_deg=2.0, max_range_m=8.0, detection_range_m=detection, max_bounces=bounces)
    yaw, thr = math.radians(30.0), 1.0 / detection ** 2
    best = math.inf
    for d, w in sampled(s):
        u = rot_z(yaw) @ d
        t1, j1_ = hit_of(world, np.zeros(3), u)
        assert j1_ == 0                                  # every ray meets the glass first, at > 5 deg
        p1 = t1 * u
        u2 = mirror(u, (1.0, 0.0, 0.0))
        t2, j2 = ray_on(world, p1, u2, 0)
        if j2 != 1:
            continue
        p2 = p1 + t2 * u2
        L = t1 + t2
        assert L == pytest.approx(np.linalg.norm(p2 - np.array([4.0, 0.0, 0.0])), rel=1e-12)   # the image
        cos_w = abs(u2[1])
        e = w * w * 0.95 ** 2 * 0.8 * cos_w ** 2 / L ** 2
        if e >= thr and L <= 8.0:
            best = min(best, L)
    m = s.measure(truth(yaw_deg=30.0), world, rng())
    if bounces == 0 or best == math.inf:
        assert not m.valid and m.extra["echo"] is None
        return
    assert m.valid and m.extra["echo"] == "wall" and m.extra["echo_kind"] == "multipath"
    assert m.value == pytest.approx(best, rel=1e-12)
    assert m.value > 3.0 / math.sin(math.radians(30.0 + 18.03))       # longer than any direct path to the wall


CORNER = [Plane("east", (1.0, 0.0, 0.0), 2.0, "specular", 5.0, 0.95),
          Plane("north", (0.0, 1.0, 0.0), 2.0, "specular", 5.0, 0.9)]


def corner_by_hand(s, yaw_deg: float, max_path: float):
    """Each ray of the sonar (at the origin) into the specular corner of x = 2 and y = 2: two
    mirrorings turn it back parallel to itself; heard if the way back to the transducer is within one
    ray spacing of its direction and the arrival within the lobe: R = (path + |p2 - O|) / 2,
    E = w_tx P_rx rho_e rho_n / R^2.  Returns (R, E) of the rays heard."""
    b = s.core.beam
    yaw = math.radians(yaw_deg)
    axis = rot_z(yaw) @ np.array([1.0, 0.0, 0.0])
    out = []
    for d, w in sampled(s):
        u = rot_z(yaw) @ d
        t1, a = hit_of(PlaneWorld(CORNER), np.zeros(3), u)
        p1 = t1 * u
        u2 = mirror(u, CORNER[a].normal)
        o2 = p1 + SURFACE_OFFSET_M * np.asarray(CORNER[a].normal) * -np.sign(np.dot(u, CORNER[a].normal))
        t2, c = ray_on(PlaneWorld(CORNER), o2, u2, a)      # the next leg leaves 10 um off the surface
        if c < 0:
            continue
        p2 = o2 + t2 * u2
        u3 = mirror(u2, CORNER[c].normal)
        np.testing.assert_allclose(u3, u * [-1, -1, 1], atol=1e-15)    # a dihedral corner turns a ray back
        leg = float(np.linalg.norm(p2))
        back = float(np.dot(u3, -p2)) / leg
        arrival = math.acos(min(1.0, float(np.dot(axis, p2)) / leg))
        R = 0.5 * (t1 + t2 + leg)
        if back >= math.cos(b.spacing) and arrival <= b.half_extent and R <= 0.5 * max_path:
            out.append((R, w * piston(arrival, b.mu_a) * 0.95 * 0.9 / R ** 2))
    return out


@pytest.mark.parametrize("yaw, detection, bounces", [(45.2, 10.0, 2), (45.2, 10.0, 1), (41.0, 10.0, 2),
                                                      (45.2, 2.5, 2), (45.2, 10.0, 0)])
def test_a_specular_corner_reads_the_closed_path(yaw, detection, bounces):
    """The corner's walls are 2 m away but no ray returns from them (incidence > 5 deg); the rays
    mirrored twice come back: reading ~ the vertex distance 2 sqrt 2, exactly the nearest heard
    (R, E >= 1 / detection^2) of corner_by_hand."""
    s = make_sonar(ray_spacing_deg=1.0, max_range_m=5.0, detection_range_m=detection, max_bounces=bounces)
    world = PlaneWorld(CORNER)
    heard = [R for R, e in corner_by_hand(s, yaw, 2 * 5.0) if e >= 1.0 / detection ** 2]
    m = s.measure(truth(yaw_deg=yaw), world, rng())
    if not heard or bounces == 0:
        assert not m.valid
        return
    assert m.valid and m.extra["echo_kind"] == "multipath" and m.extra["echo"] in ("east", "north")
    assert m.value == pytest.approx(min(heard), rel=1e-12)
    assert abs(m.value - 2 * math.sqrt(2)) < 0.05


def test_corner_cases_differ():
    """The corner cases hear different rays: the threshold and the aim matter."""
    s = make_sonar(ray_spacing_deg=1.0, max_range_m=5.0, detection_range_m=10.0)
    loud = corner_by_hand(s, 45.2, 10.0)
    assert any(e >= 1 / 10.0 ** 2 for _, e in loud) and not any(e >= 1 / 2.5 ** 2 for _, e in loud)
    assert not any(e >= 1 / 10.0 ** 2 for _, e in corner_by_hand(s, 41.0, 10.0))   # no ray of this cone comes back


# ====================================================================== two-level sampling
@pytest.mark.parametrize("case", [c for c in DIRECT_CASES if "fan" not in c])
def test_two_level_sampling_reads_the_fine_cone_at_a_plane(case):
    """A coarse pass every 6 deg, refined where a cell may hold an earlier echo, reads exactly what
    every 2 deg ray reads (first_direct over the fine rays): a plane's nearest audible point lies
    in a cell the bounds keep."""
    plane, yaw, offset, fields, T = DIRECT_CASES[case]
    world = PlaneWorld([Plane(plane.name, plane.normal, offset, plane.surface, plane.critical_deg, plane.rho)], T)
    s = make_sonar(**{"ray_spacing_deg": 2.0, **fields, "coarse_spacing_deg": 6.0})
    assert len(s.core.beam.primary) < len(s.core.beam.weight)
    want, j = first_direct(world, s, (0.0, 0.0, 0.0), math.radians(yaw))
    m = s.measure(truth(yaw_deg=yaw), world, rng())
    k = speed(s.spec.assumed_temperature_K) / speed(T)
    assert m.valid == (j >= 0)
    if j >= 0:
        assert m.value == pytest.approx(want * k, rel=1e-12)


def test_two_level_sampling_finds_what_the_coarse_rays_miss():
    """The cases where the coarse rays alone read long (or nothing): the refinement is what
    reads the fine cone there."""
    longer = 0
    for case in DIRECT_CASES:
        plane, yaw, offset, fields, T = DIRECT_CASES[case]
        if "fan" in case:
            continue
        world = PlaneWorld([Plane(plane.name, plane.normal, offset, plane.surface, plane.critical_deg, plane.rho)], T)
        s = make_sonar(**{"ray_spacing_deg": 2.0, **fields, "coarse_spacing_deg": 6.0})
        fine, _ = first_direct(world, s, (0.0, 0.0, 0.0), math.radians(yaw))
        coarse, _ = first_direct(world, s, (0.0, 0.0, 0.0), math.radians(yaw), rows=s.core.beam.primary)
        assert coarse >= fine
        longer += coarse > fine
    assert longer >= 3


@pytest.mark.parametrize("bounces", [1, 2])
def test_two_level_sampling_reads_the_fine_cone_in_a_corner_and_off_a_mirror(bounces):
    for world, yaw, fields, want in (
            (PlaneWorld(CORNER), 45.2, dict(max_range_m=5.0, detection_range_m=10.0),
             lambda s: min(R for R, e in corner_by_hand(s, 45.2, 10.0) if e >= 1 / 100)),
            (PlaneWorld(MIRROR_ROOM), 30.0, dict(max_range_m=8.0, detection_range_m=20.0), None)):
        fine = make_sonar(ray_spacing_deg=1.0, max_bounces=bounces, **fields)
        two = make_sonar(ray_spacing_deg=1.0, coarse_spacing_deg=4.0, max_bounces=bounces, **fields)
        m_fine = fine.measure(truth(yaw_deg=yaw), world, rng())
        m_two = two.measure(truth(yaw_deg=yaw), world, rng())
        assert m_fine.valid and m_two.valid and m_two.value == m_fine.value
        assert m_two.extra == m_fine.extra
        if want is not None:
            assert m_fine.value == pytest.approx(want(fine), rel=1e-12)


# ====================================================================== the reading and its extras
def test_reading_points_lie_on_the_axis_at_the_reading():
    s = sensor_from_dict("sonar", {**BEAM15, "ray_spacing_deg": 2.0}, "<test>", "",
                         MountSpec(xyz=(0.1, -0.2, 0.3), rpy_deg=(0.0, 0.0, 30.0)))
    world = PlaneWorld([Plane("wall", (1.0, 0.0, 0.0), 3.0)])
    tr = truth(0.5, 0.4, -30.0)                        # the mount's 30 deg undone: the axis is +x
    m = s.measure(tr, world, rng())
    c, sn = math.cos(math.radians(-30.0)), math.sin(math.radians(-30.0))
    origin = np.array([0.5 + c * 0.1 - sn * -0.2, 0.4 + sn * 0.1 + c * -0.2, 0.3])
    assert m.value == pytest.approx(3.0 - origin[0], rel=1e-12)
    np.testing.assert_allclose(s.reading_points(m, tr), [[3.0, origin[1], 0.3]], atol=1e-12)
    far = s.measure(truth(0.5, 0.4, 150.0), world, rng())                # facing away: no echo
    assert not far.valid and s.reading_points(far, tr).shape == (0, 3)


def test_reset_draws_the_noise_chains_constants_from_its_stream():
    """A bias drawn at reset: the same on every reading of a run, the same for the same seed."""
    world = PlaneWorld([Plane("wall", (1.0, 0.0, 0.0), 2.0)])

    def offsets(seed):
        s = make_sonar(ray_spacing_deg=2.0, noise=[{"type": "bias", "sigma": 0.05}])
        s.reset(rng(seed))
        return [s.measure(truth(), world, rng(99)).value - 2.0 for _ in range(3)]

    a, b, c = offsets(1), offsets(1), offsets(2)
    assert a == b and len(set(np.round(a, 12))) == 1 and a[0] != 0.0 and a[0] != c[0]


def test_the_measurement_model_variance_is_the_devices():
    """R = (sigma_fraction h)^2 + the chain's variance (a 1 mm quantizer: 1e-6 / 12) at the model's
    expected range h: here the wall square on at 2 m, and at max range without a pose."""
    world = PlaneWorld([Plane("wall", (1.0, 0.0, 0.0), 2.0)])
    s = make_sonar(ray_spacing_deg=2.0, sigma_fraction=0.01, noise=[{"type": "quantization", "resolution": 0.001}])
    assert s.measurement_model() is None
    model = s.measurement_model(world)
    x = np.array([0.0, 0.0, 0.0])
    assert model.h(x) == pytest.approx([2.0], rel=1e-12)
    np.testing.assert_allclose(model.R(x), [[(0.01 * 2.0) ** 2 + 1e-6 / 12]], rtol=1e-9)
    np.testing.assert_allclose(model.R(), [[(0.01 * 5.0) ** 2 + 1e-6 / 12]], rtol=1e-9)


def test_describe_echo_names_the_entity_its_kind_and_the_time_of_flight():
    world = PlaneWorld([Plane("a", (1, 0, 0), 1.0), Plane("b", (0, 1, 0), 1.0)])
    assert describe_echo(world, -1, -1, math.inf, 343.0) == {"echo": None}
    assert describe_echo(world, 1, KIND_MULTIPATH, 1.5, 300.0) == {"echo": "b", "echo_kind": "multipath",
                                                                   "time_of_flight_s": 0.01}
    assert describe_echo(world, 0, 3, 3.0, 400.0)["echo_kind"] == "robot_crosstalk"
    assert describe_echo(world, 0, 0, 0.0, 400.0)["echo_kind"] == "direct"


def test_one_noise_draw_per_reading_from_the_sensors_stream():
    """value = r (1 + sigma_fraction z), one z ~ N(0, 1) per beam and reading (drawn even for a
    beam with no echo): a single sonar's readings use consecutive draws of its stream."""
    world = PlaneWorld([Plane("wall", (1.0, 0.0, 0.0), 2.0)])
    s = make_sonar(ray_spacing_deg=2.0, sigma_fraction=0.01)
    g = rng(5)
    z = []
    for yaw in (0.0, 180.0, 0.0, 0.0):                     # the second faces away: a draw, no echo
        m = s.measure(truth(yaw_deg=yaw), world, g)
        z.append((m.value / 2.0 - 1.0) / 0.01 if m.valid else None)
    want = rng(5).standard_normal(4)
    np.testing.assert_allclose([z[0], z[2], z[3]], want[[0, 2, 3]], rtol=1e-9)
    assert z[1] is None


def test_the_name_and_the_failure_windows_reach_the_reading():
    from wmr_sense.sensors.base import FailureWindow
    world = PlaneWorld([Plane("wall", (1.0, 0.0, 0.0), 2.0)])
    s = sensor_from_dict("front", {**BEAM15, "ray_spacing_deg": 2.0}, "<test>", "", MountSpec(),
                         [FailureWindow(start_s=1.0, end_s=2.0)])
    ok, failed = s.measure(truth(t=0.5), world, rng()), s.measure(truth(t=1.5), world, rng())
    assert ok.sensor == failed.sensor == "front"
    assert ok.valid and ok.value == pytest.approx(2.0, rel=1e-12)
    assert not failed.valid and math.isnan(failed.value) and failed.extra["failure"] is True


# ====================================================================== timing and the echo trace itself
@pytest.mark.parametrize("assumed, world_T", [(293.15, 293.15), (273.15, 303.15), (160.0, 340.0)])
def test_the_listening_window_in_true_range_and_path(assumed, world_T):
    """reading = (v_assumed / v_true) R; the window [min_range, max_range] of readings is
    [min, max] v_true / v_assumed of true range; the longest path out and back inside it is
    2 max_range v_true / v_assumed."""
    s = make_sonar(assumed_temperature_K=assumed, min_range_m=0.2, max_range_m=4.0)
    world = PlaneWorld([], temperature_K=world_T)
    k = speed(assumed) / speed(world_T)
    assert s.core.speed_ratio(world) == pytest.approx(k, rel=1e-14)
    assert s.core.max_path_m(world) == pytest.approx(2 * 4.0 / k, rel=1e-14)
    first = s.core.first_echoes(3, world)
    assert (first.lo_m, first.hi_m) == (pytest.approx(0.2 / k, rel=1e-14), pytest.approx(4.0 / k, rel=1e-14))
    assert first.threshold == pytest.approx(1 / 10.0 ** 2, rel=1e-15)
    assert first.range_m.tolist() == [math.inf] * 3 and first.entity.tolist() == [-1] * 3
    assert first.kind.tolist() == [-1] * 3 and first.entity.dtype == first.kind.dtype == np.int64
    assert s.spec.listening_window_s == pytest.approx(2 * 4.0 / speed(assumed), rel=1e-14)


def _one_ray(world, direction, bounces=2, spacing=0.5, detection=10.0, origin=(0.0, 0.0, 0.0)):
    """trace_echoes for one primary ray of weight 1 from a transducer facing along ``direction``."""
    from wmr_sense.sensors.sonar import trace_echoes
    s = make_sonar(ray_spacing_deg=spacing, detection_range_m=detection, max_bounces=bounces)
    o = np.array([origin], float)
    d = np.array([direction], float)
    first = s.core.first_echoes(1, world)
    hits = world.cast(o, d)
    trace_echoes(world, s.core.beam, np.zeros(1, np.int64), o, d / np.linalg.norm(d), d, np.ones(1), hits,
                 s.core.max_path_m(world), bounces, first)
    return first


def test_the_trace_takes_directions_of_any_length():
    """As World.cast does: a primary direction of length 2 gives the echo of its unit ray
    (incidence from the unit vector: E = rho cos^2 psi / R^2)."""
    world = PlaneWorld([Plane("wall", (1.0, 0.0, 0.0), 2.0, "diffuse", 90.0, 0.9)])
    psi = math.radians(40.0)
    R = 2.0 / math.cos(psi)
    e = 0.9 * math.cos(psi) ** 2 / R ** 2               # 0.0887...
    for length in (1.0, 2.0, 0.5):
        d = length * np.array([math.cos(psi), math.sin(psi), 0.0])
        loud = _one_ray(world, d, detection=1 / math.sqrt(e) * 1.001)
        quiet = _one_ray(world, d, detection=1 / math.sqrt(e) * 0.999)
        assert loud.range_m[0] == pytest.approx(R, rel=1e-12) and loud.kind[0] == KIND_DIRECT
        assert quiet.range_m[0] == math.inf


def test_a_corner_return_needs_the_transducer_in_sight_of_the_last_bounce():
    """One ray 44.9 deg into the specular corner x = 2, y = 2 comes back 0.2 deg off its way out
    (within the 0.5 deg spacing): heard at R = (path + return leg) / 2; a 6 mm plate on the way back
    (not on the way out) silences it."""
    th = math.radians(44.9)
    u = np.array([math.cos(th), math.sin(th), 0.0])
    first = _one_ray(PlaneWorld(CORNER), u)
    t1 = 2.0 / u[0]
    p1 = t1 * u
    o2 = p1 + SURFACE_OFFSET_M * np.array([-1.0, 0.0, 0.0])
    u2 = mirror(u, (1.0, 0.0, 0.0))
    t2 = (2.0 - o2[1]) / u2[1]
    p2 = o2 + t2 * u2
    R = 0.5 * (t1 + t2 + np.linalg.norm(p2))
    assert first.range_m[0] == pytest.approx(R, rel=1e-12) and first.kind[0] == KIND_MULTIPATH
    assert first.entity[0] == 1                                            # the last mirror: north
    mid = 0.9 * p2                                                         # on the way back only
    assert np.linalg.norm(np.cross(mid, u)) > 0.008                        # 8 mm beside the way out
    n_plate = np.array([1.0, 1.0, 0.0]) / np.sqrt(2)                       # square to the rays
    plate = Plane("plate", tuple(n_plate), float(mid @ n_plate), "specular", 1.0, 0.9,
                  (mid, (-1 / np.sqrt(2), 1 / np.sqrt(2), 0.0), 0.003, (0.0, 0.0, 1.0), 0.1))
    assert _one_ray(PlaneWorld(CORNER + [plate]), u, bounces=1).range_m[0] == math.inf
    assert _one_ray(PlaneWorld(CORNER), u, bounces=1).range_m[0] == first.range_m[0]
    # (with a further bounce the plate, square on, returns the ray along its path: a later echo)
    assert _one_ray(PlaneWorld(CORNER + [plate]), u, bounces=2).range_m[0] > R
    # the same ray 1.5 deg off the diagonal comes back more than a spacing off its way out: not heard
    off = math.radians(43.5)
    assert _one_ray(PlaneWorld(CORNER), np.array([math.cos(off), math.sin(off), 0.0])).range_m[0] == math.inf


@pytest.mark.parametrize("fine, coarse, bw", [(0.5, 2.0, 10.7), (1.0, 3.0, 15.0), (2.0, 6.0, 15.0)])
def test_the_cells_of_two_level_sampling(fine, coarse, bw):
    """Coarse rays: the fine rays nearest a uniform cone at the coarse spacing (about as many);
    cells: every fine ray in the cell of its nearest coarse ray, exactly once; delta and w_max the
    true largest angle and weight of each cell; neighbours: every two cells that touch (a fine ray
    of one within 1.2 fine spacings of a fine ray of the other), only those, never a cell itself."""
    b = SonarBeam.from_spec(SonarSpec(type="sonar", beam_width_deg=bw, ray_spacing_deg=fine, coarse_spacing_deg=coarse))
    ref, d, w = b.refinement, b.directions, b.weight
    target, _ = cone_directions(b.half_extent, math.radians(coarse), "cone")
    snapped = np.unique([int(np.argmax(d @ t)) for t in target])            # nearest fine ray of each
    np.testing.assert_array_equal(ref.coarse, snapped)
    np.testing.assert_array_equal(b.primary, ref.coarse)
    assert 0.9 * len(target) <= len(ref.coarse) <= len(target)
    cells = [np.concatenate([[c], ref.cell_rays[ref.cell_ptr[k]:ref.cell_ptr[k + 1]]]) for k, c in enumerate(ref.coarse)]
    assert ref.cell_ptr[0] == 0 and ref.cell_ptr[-1] == len(d) - len(ref.coarse)
    np.testing.assert_array_equal(np.sort(np.concatenate(cells)), np.arange(len(d)))
    owner = np.empty(len(d), int)
    for k, rays in enumerate(cells):
        owner[rays] = k
        cos_own = d[rays] @ d[ref.coarse[k]]
        assert np.all(cos_own >= (d[rays] @ d[ref.coarse].T).max(1) - 1e-12)    # nearest coarse ray
        assert ref.delta[k] == pytest.approx(np.arccos(np.clip(cos_own, -1, 1)).max(), abs=1e-9)
        assert ref.w_max[k] == w[rays].max()
    assert ref.delta.max() <= math.radians(coarse) and ref.delta.max() > 0
    nb = [set(ref.nb[ref.nb_ptr[k]:ref.nb_ptr[k + 1]].tolist()) for k in range(len(cells))]
    assert ref.nb_ptr[0] == 0 and ref.nb_ptr[-1] == len(ref.nb)
    assert all(k not in nb[k] for k in range(len(cells)))
    assert all(k in nb[j] for k in range(len(cells)) for j in nb[k])                 # symmetric
    close = np.arccos(np.clip(d @ d.T, -1, 1)) <= 1.2 * math.radians(fine)
    i, j = np.nonzero(close & (owner[:, None] != owner[None, :]))
    assert len(i) > 0 and all(owner[b_] in nb[owner[a_]] for a_, b_ in zip(i, j))
    # ... and only cells next to each other: coarse rays no farther apart than both cells' radii
    # and a couple of fine spacings (the cells' own discretization)
    c = d[ref.coarse]
    gap = np.arccos(np.clip(c @ c.T, -1, 1))
    for k in range(len(cells)):
        for q in nb[k]:
            assert gap[k, q] <= ref.delta[k] + ref.delta[q] + 2 * math.radians(fine)
    for arr in (ref.coarse, ref.cell_ptr, ref.cell_rays, ref.nb_ptr, ref.nb):
        assert arr.dtype == np.int64


def test_a_random_walk_steps_once_per_reading_from_the_stream():
    """The chain after sigma_fraction: per reading one proportional draw (made even at fraction 0),
    then one random-walk step sigma sqrt(dt) z, dt = 1 / rate_hz: the walk's steps are every second
    draw of the sensor's stream."""
    world = PlaneWorld([Plane("wall", (1.0, 0.0, 0.0), 2.0)])
    s = make_sonar(ray_spacing_deg=2.0, rate_hz=25.0, noise=[{"type": "random_walk", "sigma_per_sqrt_s": 0.2}])
    g = rng(3)
    s.reset(g)
    walk = [s.measure(truth(), world, g).value - 2.0 for _ in range(4)]
    z = rng(3).standard_normal(8)[1::2]
    np.testing.assert_allclose(walk, 0.2 * math.sqrt(1 / 25.0) * np.cumsum(z), rtol=1e-9)


def test_a_corner_returns_energy_w_p_rx_rho_rho_over_r_squared():
    """The closed corner path meets each mirror once: E = w P_rx(arrival) rho_e rho_n / R^2
    (weight 1 here); heard at exactly that threshold, not 0.1 % above it."""
    th = math.radians(44.9)
    u = np.array([math.cos(th), math.sin(th), 0.0])
    first = _one_ray(PlaneWorld(CORNER), u, bounces=1)
    R = first.range_m[0]
    s = make_sonar(ray_spacing_deg=0.5)
    t1 = 2.0 / u[0]
    p2 = np.array([2.0 - SURFACE_OFFSET_M - (2.0 - t1 * u[1]) / u[1] * u[0], 2.0, 0.0])   # the second mirror point
    arrival = math.acos(float(p2 @ u) / np.linalg.norm(p2))          # the transducer faces along the ray
    e = piston(arrival, s.core.beam.mu_a) * 0.95 * 0.9 / R ** 2
    for detection, heard in ((1 / math.sqrt(e) * 1.0005, True), (1 / math.sqrt(e) * 0.9995, False)):
        got = _one_ray(PlaneWorld(CORNER), u, bounces=1, detection=detection).range_m[0]
        assert bool(got == R) is heard and bool(got == math.inf) is not heard


def test_two_level_sampling_of_a_beam_narrower_than_its_coarse_spacing():
    """A 2 deg beam sampled at 0.5 deg from a 3 deg coarse pass has a single coarse ray (the axis):
    the refinement still reads what every fine ray reads at an oblique wall."""
    world = PlaneWorld([WALL])
    s = make_sonar(beam_width_deg=2.0, ray_spacing_deg=0.5, coarse_spacing_deg=3.0)
    assert len(s.core.beam.primary) == 1
    want, j = first_direct(world, s, (0.0, 0.0, 0.0), math.radians(30.0))
    axis_only, _ = first_direct(world, s, (0.0, 0.0, 0.0), math.radians(30.0), rows=s.core.beam.primary)
    assert j == 0 and want < axis_only
    assert s.measure(truth(yaw_deg=30.0), world, rng()).value == pytest.approx(want, rel=1e-12)
