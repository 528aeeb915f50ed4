"""GPS: constellation, DOP closed forms, geodesy, fix rules, shadowing, error statistics."""
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from sensor_helpers import sensor, truth
from wmr_sense.sensors import constellation as cst
from wmr_sense.sensors.base import MeasurementModel, MountSpec
from wmr_sense.world import World

CAMPUS = World.load("campus")
GEO = CAMPUS.spec.geodetic_origin
GPS = {"type": "gps", "uere_sigma_m": 3.0}


def test_orbit_is_the_gps_orbit_and_24_satellites():
    """Half-sidereal-day period -> semi-major axis 26 561.75 km (the GPS nominal orbit)."""
    assert cst.orbit_period_s() == pytest.approx(86164.0905 / 2, rel=1e-12)
    pos = cst.satellite_ecef(1234.0)
    assert pos.shape == (24, 3)
    assert np.linalg.norm(pos, axis=1) == pytest.approx(np.full(24, 26_561_750.0), abs=1000.0)


def test_open_sky_always_has_a_fix_at_mid_latitude():
    counts = [int((cst.elevation(cst.sky(t, GEO.lat_deg, GEO.lon_deg)) > math.radians(10)).sum())
              for t in np.arange(0, 86400, 900)]
    assert min(counts) >= 4 and max(counts) <= 14


def test_hdop_closed_form_zenith_plus_three_on_the_horizon():
    """G^T G is block-diagonal: horizontal sum cos^2 = 3/2 -> HDOP = sqrt(4/3); the z/clock block
    [[1, -1], [-1, 4]] -> VDOP = sqrt(4/3)."""
    az = np.radians([0, 120, 240])
    los = np.vstack([[0, 0, 1], np.column_stack([np.cos(az), np.sin(az), np.zeros(3)])])
    d = cst.dop(los)
    assert d["hdop"] == pytest.approx(math.sqrt(4 / 3)) and d["vdop"] == pytest.approx(math.sqrt(4 / 3))


def test_local_to_geodetic_matches_the_degree_length_series():
    """Lengths of a degree (standard series in the latitude) at the origin's latitude."""
    phi = math.radians(GEO.lat_deg)
    m_per_deg_lat = 111132.92 - 559.82 * math.cos(2 * phi) + 1.175 * math.cos(4 * phi) - 0.0023 * math.cos(6 * phi)
    m_per_deg_lon = 111412.84 * math.cos(phi) - 93.5 * math.cos(3 * phi) + 0.118 * math.cos(5 * phi)
    lat, lon = cst.local_to_geodetic(100.0, 200.0, GEO.lat_deg, GEO.lon_deg)
    assert (lat - GEO.lat_deg) * m_per_deg_lat == pytest.approx(200.0, abs=0.01)
    assert (lon - GEO.lon_deg) * m_per_deg_lon == pytest.approx(100.0, abs=0.01)


def fix(spec=None, xy=(0.0, 0.0), seed=0, w=CAMPUS, t=0.0, g=None, s=None, mount=MountSpec(xyz=(0, 0, 0.5))):
    s = s or sensor({**GPS, **(spec or {})}, mount=mount)
    g = g or np.random.default_rng(seed)
    return s.measure(truth(pose=(xy[0], xy[1], 0.0), t=t), w, g)


def box_hit(origin, d, lo, hi):
    """Slab test: does the ray origin + s d (s > 0) cross the axis-aligned box [lo, hi]?"""
    with np.errstate(divide="ignore", invalid="ignore"):
        t1, t2 = (np.asarray(lo) - origin) / d, (np.asarray(hi) - origin) / d
    tmin, tmax = np.nanmax(np.minimum(t1, t2)), np.nanmin(np.maximum(t1, t2))
    return tmax >= max(tmin, 0.0)


def test_building_shadows_match_exact_box_geometry():
    """Next to tower_e (x[-10,5] y[40,55] 50 m): a satellite is visible iff its line of sight
    misses every building box of the campus (exact slab test), and fewer are visible than in the open."""
    from wmr_sense.sensors.gps import visible_satellites
    boxes = [((-50, 20, 0), (-25, 50, 40)), ((15, 25, 0), (40, 45, 60)), ((-45, -45, 0), (-25, -20, 20)),
             ((25, -50, 0), (50, -25, 30)), ((-10, 40, 0), (5, 55, 50)), ((18, 6, 0), (28, 10, 6))]
    ant = np.array([-2.0, 38.0, 0.5])
    for t in (0.0, 5000.0, 20000.0):
        los = cst.sky(t, GEO.lat_deg, GEO.lon_deg, GEO.alt_m)
        vis = visible_satellites(CAMPUS, ant, los, math.radians(10), 5000.0)[0]
        up = cst.elevation(los) >= math.radians(10)
        expected = up & ~np.array([any(box_hit(ant, e, lo, hi) for lo, hi in boxes) for e in los])
        assert vis.tolist() == expected.tolist()
        open_sky = visible_satellites(CAMPUS, np.array([-10, -10, 0.5]), los, math.radians(10), 5000.0)[0]
        assert vis.sum() < open_sky.sum()


def test_no_fix_indoors_or_under_a_roof():
    office = World.load("office")
    m = fix(xy=(3.0, 3.0), w=office)
    assert not m.valid and m.extra["reason"] == "indoor" and all(math.isnan(v) for v in m.value)
    office.spec.indoor = False              # the same building as if outdoors: its roof hides the sky
    m = fix(xy=(3.0, 3.0), w=office)
    assert not m.valid and m.extra["satellites"] < 4


def test_fix_error_covariance_is_uere_squared_times_q_en():
    """NEES e^T C^-1 e of white-only fixes averages 2 (chi^2 with 2 dof); C scales with HDOP."""
    s = sensor(GPS, mount=MountSpec(xyz=(0, 0, 0.5)))
    g = np.random.default_rng(7)
    s.reset(g)
    nees, ms = [], []
    for _ in range(1000):
        m = fix(s=s, g=g)
        c = np.array(m.extra["cov_m2"])
        e = np.array(m.value) - [0.0, 0.0]
        nees.append(e @ np.linalg.solve(c, e))
        ms.append(m)
    assert np.mean(nees) == pytest.approx(2.0, abs=4.5 * 2 / math.sqrt(1000))
    c = np.array(ms[0].extra["cov_m2"])
    assert math.sqrt(np.trace(c)) == pytest.approx(3.0 * ms[0].extra["hdop"])


def test_correlated_error_is_gauss_markov_between_fixes():
    spec = {"uere_sigma_m": 0.0, "uere_gm_sigma_m": 10.0, "uere_gm_tau_s": 300.0}
    pairs = []
    for seed in range(150):
        s = sensor({**GPS, **spec}, mount=MountSpec(xyz=(0, 0, 0.5)))
        g = np.random.default_rng(seed)
        s.reset(g)
        a, b = fix(s=s, g=g, t=0.0), fix(s=s, g=g, t=1.0)
        pairs.append((a.value[0], b.value[0]))
    r = np.corrcoef(np.array(pairs).T)[0, 1]
    assert r > 0.99                          # exp(-1/300) = 0.9967


def test_latlon_and_velocity_outputs():
    s = sensor({**GPS, "velocity_sigma_m_s": 0.0}, mount=MountSpec(xyz=(0, 0, 0.5)))
    m = s.measure(truth(pose=(1.0, 2.0, math.pi / 2), twist=(0.5, 0, 0)), CAMPUS, np.random.default_rng(0))
    lat, lon = cst.local_to_geodetic(m.value[0], m.value[1], GEO.lat_deg, GEO.lon_deg)
    assert (m.extra["lat_deg"], m.extra["lon_deg"]) == pytest.approx((lat, lon), abs=1e-12)
    assert m.extra["velocity_m_s"] == pytest.approx([0.0, 0.5], abs=1e-12)


def test_measurement_model_lever_arm_and_jacobian():
    s = sensor(GPS, mount=MountSpec(xyz=(0.3, -0.1, 0.5)))
    model = s.measurement_model()
    x = np.array([2.0, -1.0, 0.8])
    c, si = math.cos(0.8), math.sin(0.8)
    assert model.h(x) == pytest.approx([2.0 + 0.3 * c + 0.1 * si, -1.0 + 0.3 * si - 0.1 * c])
    assert model.H(x) == pytest.approx(MeasurementModel.H(model, x), abs=1e-6)


@pytest.mark.parametrize("preset, book_m", [("gps_standalone", 15.0), ("gps_differential", 1.0)])
def test_presets_give_the_book_accuracy_under_open_sky(preset, book_m):
    """Book L3660: ~15 m pseudorange, ~1 m differential.  2-D RMS = UERE x HDOP, with the median
    open-sky HDOP of this constellation over a day (10 deg mask) - within 30 % of the book."""
    from wmr_sense.sensors.loader import load_sensor_file
    s = load_sensor_file(f"sensors/{preset}.yaml")
    hdops = []
    for t in np.arange(0, 86400, 1800):
        los = cst.sky(t, GEO.lat_deg, GEO.lon_deg, GEO.alt_m)
        hdops.append(cst.dop(los[cst.elevation(los) > math.radians(s.spec.elevation_mask_deg)])["hdop"])
    drms = math.sqrt(s.uere_var) * np.median(hdops)
    assert drms == pytest.approx(book_m, rel=0.3)


@settings(max_examples=30, deadline=None)
@given(phi=st.floats(-3.1, 3.1), mx=st.floats(-0.4, 0.4), my=st.floats(-0.4, 0.4))
def test_gps_jacobian_matches_finite_differences_anywhere(phi, mx, my):
    model = sensor(GPS, mount=MountSpec(xyz=(mx, my, 0.5))).measurement_model()
    x = np.array([3.0, -4.0, phi])
    assert model.H(x) == pytest.approx(MeasurementModel.H(model, x), abs=1e-6)
