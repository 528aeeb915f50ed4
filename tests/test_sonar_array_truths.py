"""Sonar arrays (docs/sensors.md "Sonar arrays") against truths worked out here: the ring's
geometry, the firing schedule's arithmetic (slot k = round(t rate) fires groups[k mod G]), the
reading's layout (NaN where a transducer did not fire), and crosstalk in an exact world of planes:
the ping of j scattered at the first hit P of each of its rays reaches receiver i with
E = P_tx,j P_rx,i g / R^2, R = (|S_j P| + |P S_i|) / 2, g = rho (n.a)(n.b) on a diffuse surface,
rho when the bisector of a = P->S_j and b = P->S_i is within the critical angle on a specular
one, if P is in sight of S_i; another robot's ping also along the direct path
(E = P_tx P_rx / R^2, R = |S_j S_i| / 2) and read at R - v_true (t_i - t_j) / 2."""
from __future__ import annotations

import math

import numpy as np
import pytest

from wmr_sense.geometry import se3
from wmr_sense.sensors.base import MountSpec
from wmr_sense.sensors.loader import sensor_from_dict
from wmr_sense.sensors.ranging import SURFACE_OFFSET_M
from wmr_sense.sensors.sonar import (FirstEchoes, KIND_ROBOT, Ping, SonarCore, SonarSpec, describe_echo,
                                     direct_arrivals, hear_pings)

from test_sonar_truths import QUIET, Plane, PlaneWorld, piston, rot_z, rng, speed, truth

ARRAY = dict(type="sonar_array", beam_width_deg=15.0, coarse_spacing_deg=None, ray_spacing_deg=2.0,
             max_bounces=0, rate_hz=20.0, **QUIET)


def make_array(z=0.0, mount_yaw_deg=0.0, **fields):
    data = {k: v for k, v in {**ARRAY, **fields}.items() if v is not None}
    return sensor_from_dict("ring", data, "<test>", "", MountSpec(xyz=(0.0, 0.0, z), rpy_deg=(0.0, 0.0, mount_yaw_deg)))


def layout(*xy_yaw):
    return [{"xyz": [x, y, 0.0], "yaw_deg": yaw} for x, y, yaw in xy_yaw]


# ====================================================================== geometry and schedule
@pytest.mark.parametrize("count, radius, height, start", [(24, 0.2, 0.3, 0.0), (5, 0.35, -0.1, 17.0), (1, 0.0, 0.0, 90.0)])
def test_a_ring_faces_outwards_evenly_from_its_start(count, radius, height, start):
    s = make_array(ring={"count": count, "radius_m": radius, "height_m": height, "start_deg": start})
    tfs = s.transducer_tfs
    assert len(tfs) == count == s.n
    for i, tf in enumerate(tfs):
        a = math.radians(start) + 2 * math.pi * i / count
        np.testing.assert_allclose(tf[:3, 3], [radius * math.cos(a), radius * math.sin(a), height], atol=1e-15)
        np.testing.assert_allclose(tf[:3, :3], rot_z(a), atol=1e-15)        # x: the beam axis, radial
        if radius > 0:
            np.testing.assert_allclose(tf[:2, 0] * radius, tf[:2, 3], atol=1e-15)
    assert s.groups == [[i] for i in range(count)]                           # default: one per slot, in order


def test_a_layout_places_each_transducer_where_listed():
    rows = [((0.1, -0.2, 0.3), 30.0), ((-0.4, 0.0, 0.2), -135.0)]
    s = make_array(transducers=[{"xyz": list(p), "yaw_deg": y} for p, y in rows])
    for tf, (p, y) in zip(s.transducer_tfs, rows):
        np.testing.assert_allclose(tf, se3(p, (0.0, 0.0, math.radians(y))), atol=1e-15)
    assert s.groups == [[0], [1]]


@pytest.mark.parametrize("rate", [20.0, 25.0, 7.0])
def test_slot_k_round_t_rate_fires_groups_k_mod_g(rate):
    groups = [[0, 3], [1], [2, 4]]
    s = make_array(rate_hz=rate, groups=groups, max_range_m=3.0,
                   ring={"count": 5, "radius_m": 0.1})
    for k in range(-2, 9):
        for frac in (-0.45, 0.0, 0.3, 0.49):
            t = (k + frac) / rate
            assert s.group_at(t) == groups[k % 3], (k, frac)
            assert [int(i) for i in s.spec.schedule()[k % 3]] == groups[k % 3]
    body = se3((1.0, 2.0, 0.0), (0.0, 0.0, 0.7))
    frames = s.ping_frames(body, 2.0 / rate)
    want = [body @ s.mount_tf @ s.transducer_tfs[i] for i in groups[2]]
    assert len(frames) == 2 and all(np.allclose(a, b, atol=1e-15) for a, b in zip(frames, want))


def test_the_request_casts_the_fired_transducers_cones():
    s = make_array(z=0.25, mount_yaw_deg=10.0, ring={"count": 4, "radius_m": 0.3}, groups=[[0, 2], [1, 3]],
                   max_range_m=3.0)
    tr = truth(1.0, -1.0, 30.0, t=1.0 / 20.0)           # slot 1: transducers 1 and 3
    req = s.ray_request(tr, None)
    n = len(s.core.beam.weight)
    assert req.origins.shape == (2 * n, 3) and req.data["group"] == [1, 3] and req.data["t"] == tr.t
    body = se3((1.0, -1.0, 0.0), (0.0, 0.0, math.radians(30.0)))
    for row, i in enumerate((1, 3)):
        tf = body @ s.mount_tf @ s.transducer_tfs[i]
        np.testing.assert_allclose(req.origins[row * n:(row + 1) * n], np.broadcast_to(tf[:3, 3], (n, 3)), atol=1e-12)
        np.testing.assert_allclose(req.directions[row * n:(row + 1) * n], s.core.beam.directions @ tf[:3, :3].T,
                                   atol=1e-12)


# ====================================================================== crosstalk by hand
def first_echo_by_hand(world: PlaneWorld, s, tfs_world, group):
    """Each fired transducer's first audible echo (range, entity, kind) from its own direct echoes
    and the other fired transducers' pings scattered at their rays' first hits, ray by ray."""
    b, spec = s.core.beam, s.spec
    thr = 1.0 / spec.detection_range_m ** 2
    k = spec.assumed_speed_m_s / speed(world.temperature_K)
    lo, hi = spec.min_range_m / k, spec.max_range_m / k
    weights = [piston(math.acos(min(1.0, d[0])), b.mu_a) for d in b.directions]
    out = {}
    for i, tf_i in zip(group, tfs_world):
        S_i, axis_i = tf_i[:3, 3], tf_i[:3, 0]
        best = (math.inf, -1, None)
        for j, tf_j in zip(group, tfs_world):
            S_j = tf_j[:3, 3]
            dirs = b.directions @ tf_j[:3, :3].T
            h = world.cast(np.broadcast_to(S_j, dirs.shape), dirs)
            for r in range(len(dirs)):
                if not np.isfinite(h.distance[r]):
                    continue
                pl, P, n = world.planes[h.mesh_id[r]], h.point[r], h.normal[r]
                if i == j:                                      # its own echo
                    c = min(1.0, max(0.0, -float(np.dot(dirs[r], n))))
                    g = pl.rho * c * c if pl.surface == "diffuse" else (
                        pl.rho if c >= math.cos(math.radians(pl.critical_deg)) else 0.0)
                    R, e, kind = h.distance[r], weights[r] ** 2 * g / h.distance[r] ** 2, "direct"
                else:                                           # j's ping scattered at P, heard by i
                    a, la = (S_j - P) / np.linalg.norm(S_j - P), np.linalg.norm(S_j - P)
                    bb, lb = (S_i - P) / np.linalg.norm(S_i - P), np.linalg.norm(S_i - P)
                    ca, cb = float(n @ a), float(n @ bb)
                    if pl.surface == "diffuse":
                        g = pl.rho * max(ca, 0.0) * max(cb, 0.0)
                    else:
                        hv = (a + bb) / np.linalg.norm(a + bb)
                        g = pl.rho if float(n @ hv) >= math.cos(math.radians(pl.critical_deg)) else 0.0
                    g *= (ca > 0 and cb > 0)
                    off = math.acos(min(1.0, max(-1.0, float(-bb @ axis_i))))
                    if off > b.half_extent:
                        continue
                    R = 0.5 * (la + lb)
                    e, kind = weights[r] * piston(off, b.mu_a) * g / R ** 2, "crosstalk"
                    target = P + n * SURFACE_OFFSET_M
                    seg = target - S_i
                    if world.cast(S_i[None], seg[None]).distance[0] < np.linalg.norm(seg) - 1e-3:
                        continue                                # P hidden from the receiver
                if e >= thr and lo <= R <= hi and R < best[0]:
                    best = (R, int(h.mesh_id[r]), kind)
        out[i] = best
    return out


GLASS_X2 = Plane("glass", (1.0, 0.0, 0.0), 2.0, "specular", 10.0, 0.95)
_C, _S = math.cos(math.radians(31.0)), math.sin(math.radians(31.0))
# a specular screen across i's line of sight to the glass's mirror point, met at ~45 deg (no echo of its own)
SCREEN = Plane("screen", (_C, _S, 0.0), _C * 1.0 + _S * 0.75, "specular", 1.0, 0.9,
               ((1.0, 0.75, 0.0), (-_S, _C, 0.0), 0.4, (0.0, 0.0, 1.0), 1.0))
# a panel x = 1, y in [-1, 0.1] in front of j; i, above it, meets it only with its weak lobe edge
PANEL = Plane("panel", (1.0, 0.0, 0.0), 1.0, "diffuse", 90.0, 0.9, ((1.0, -0.45, 0.0), (0.0, 1.0, 0.0), 0.55, (0.0, 0.0, 1.0), 1.0))
CROSS_CASES = {
    # glass: j square on, i turned past critical + half the beam hears j via the mirror point
    "glass mirror point": ([GLASS_X2], layout((0.0, 0.0, 0.0), (0.0, 1.0, -31.0)), {"detection_range_m": 60.0}),
    "glass, quieter": ([GLASS_X2], layout((0.0, 0.0, 0.0), (0.0, 1.0, -31.0)), {"detection_range_m": 8.0}),
    "glass, mirror point hidden": ([GLASS_X2, SCREEN], layout((0.0, 0.0, 0.0), (0.0, 1.0, -31.0)),
                                   {"detection_range_m": 60.0}),
    "diffuse panel": ([PANEL], layout((0.0, -0.3, 20.0), (0.0, 0.5, -10.0)), {"detection_range_m": 8.0}),
    "diffuse panel, three fired, cold": ([PANEL], layout((0.0, -0.3, 20.0), (0.0, 0.5, -10.0), (0.0, -0.8, 0.0)),
                                         {"detection_range_m": 8.0, "world_K": 280.0}),
    "diffuse wall, own echoes first": ([Plane("wall", (1.0, 0.0, 0.0), 1.5, "diffuse", 90.0, 0.7)],
                                       layout((0.0, -0.5, 30.0), (0.0, 0.0, 0.0), (0.0, 0.5, -40.0)),
                                       {"detection_range_m": 2.5}),
}


EXPECTED_KINDS = {"glass mirror point": ["direct", "crosstalk"], "glass, quieter": ["direct", "crosstalk"],
                  "glass, mirror point hidden": ["direct", None], "diffuse panel": ["direct", "crosstalk"],
                  "diffuse panel, three fired, cold": ["direct", "crosstalk", "direct"],
                  "diffuse wall, own echoes first": ["direct", "direct", None]}


def fired_together(case, **extra):
    """A cross case's slot fired at once: (array, world, first echoes by hand, reading, v_assumed / v)."""
    planes, rows, fields = CROSS_CASES[case]
    fields = dict(fields)
    world = PlaneWorld(planes, temperature_K=fields.pop("world_K", 293.15))
    n = len(rows)
    s = make_array(transducers=rows, groups=[list(range(n))], max_range_m=4.0, **extra, **fields)
    tr = truth()
    want = first_echo_by_hand(world, s, [s.sensor_tf(tr) @ tf for tf in s.transducer_tfs], list(range(n)))
    return s, world, want, s.measure(tr, world, rng()), s.spec.assumed_speed_m_s / speed(world.temperature_K)


@pytest.mark.parametrize("case", list(CROSS_CASES))
def test_transducers_fired_together_hear_each_other(case):
    s, world, want, m, k = fired_together(case)
    n = len(want)
    for i in range(n):
        R, entity, kind = want[i]
        if entity < 0:
            assert not m.extra["beam_valid"][i] and m.value[i] == s.spec.max_range_m and m.extra["echo_kind"][i] is None
            assert np.isnan(m.extra["time_of_flight_s"][i])
            continue
        assert m.extra["beam_valid"][i] and m.extra["echo_kind"][i] == kind, (i, want[i])
        assert m.value[i] == pytest.approx(R * k, rel=1e-12)
        assert m.extra["time_of_flight_s"][i] == pytest.approx(2 * R / speed(world.temperature_K), rel=1e-12)
    assert m.valid == any(e >= 0 for _, e, _ in want.values())
    assert [want[i][2] for i in range(n)] == EXPECTED_KINDS[case]          # the cases differ as intended
    # without crosstalk each hears only its own echoes
    _, _, _, mq, _ = fired_together(case, crosstalk=False)
    assert all(kind is None or kind == "direct" for kind in mq.extra["echo_kind"])


# ====================================================================== other robots' pings
def beam_of(**fields):
    return SonarCore(SonarSpec(**{"type": "sonar", "beam_width_deg": 15.0, "ray_spacing_deg": 2.0, **QUIET, **fields}),
                     1).beam


def test_direct_arrivals_in_closed_form():
    """R = |S_j S_i| / 2 and E = P_tx(theta_j) P_rx(theta_i) / R^2, the angles of the line of sight
    off each axis, for emitters and receivers less and more than 1 m apart (lines of sight from
    the receiver to the emitter)."""
    tx_beam, rx_beam = beam_of(), beam_of(beam_width_deg=20.0, side_lobes=True)
    g = np.random.default_rng(11)
    tx = np.array([[0.0, 0.0, 0.0], [0.2, 0.05, 0.0], [1.2, 0.1, 0.05]])
    rx = np.array([[0.7, 0.0, 0.0], [3.0, 0.2, 0.0]])
    yaw_tx, yaw_rx = g.uniform(-0.1, 0.1, 3), np.array([math.pi - 0.05, math.pi + 0.1])
    tx_axis = np.array([[math.cos(a), math.sin(a), 0.0] for a in yaw_tx])
    rx_axis = np.array([[math.cos(a), math.sin(a), 0.0] for a in yaw_rx])
    half, energy, los = direct_arrivals(tx_beam, tx, tx_axis, rx_beam, rx, rx_axis)
    assert half.shape == energy.shape == (2, 3) and los.shape == (2, 3, 3)
    heard = 0
    for r in range(2):
        for j in range(3):
            v = tx[j] - rx[r]
            d = float(np.linalg.norm(v))
            np.testing.assert_allclose(los[r, j], v, atol=1e-15)
            th_tx = math.acos(max(-1.0, min(1.0, float(-v @ tx_axis[j]) / d)))
            th_rx = math.acos(max(-1.0, min(1.0, float(v @ rx_axis[r]) / d)))
            p_tx = piston(th_tx, tx_beam.mu_a) if th_tx <= tx_beam.half_extent else 0.0
            p_rx = piston(th_rx, rx_beam.mu_a) if th_rx <= rx_beam.half_extent else 0.0
            assert half[r, j] == pytest.approx(d / 2, rel=1e-14)
            assert energy[r, j] == pytest.approx(p_tx * p_rx / (d / 2) ** 2, rel=1e-9, abs=1e-300)
            heard += energy[r, j] > 0
    assert heard >= 3 and half.min() < 1.0 / 2       # some pairs audible, some under a metre apart


def ping_world(planes=(), T=293.15):
    w = PlaneWorld(planes, temperature_K=T)
    w.skip = None
    return w


def facing(x, y, yaw_deg, z=0.0):
    return se3((x, y, z), (0.0, 0.0, math.radians(yaw_deg)))


@pytest.mark.parametrize("d, dt, yaw_i, detection", [(3.0, 0.0, 0.0, 10.0), (0.8, 0.002, 5.0, 10.0),
                                                     (3.0, -0.004, 0.0, 10.0), (3.0, 0.0, 12.0, 10.0),
                                                     (6.0, 0.0, 0.0, 2.9), (3.0, 0.02, 0.0, 10.0), (3.0, 0.025, 0.0, 10.0)])
def test_another_robots_ping_along_the_direct_path(d, dt, yaw_i, detection):
    """A receiver at the origin (firing at t = 1) and another robot's transducer d ahead facing it,
    fired dt later: read at d / 2 + v_true dt / 2 if E = P_tx P_rx / (d/2)^2 is audible and that is
    inside the window; nothing in the way (an empty world)."""
    core = SonarCore(SonarSpec(type="sonar", beam_width_deg=15.0, ray_spacing_deg=2.0, max_range_m=5.0,
                               detection_range_m=detection, **QUIET), 1)
    world = ping_world()
    rx = [facing(0.0, 0.0, yaw_i)]
    ping = Ping(1.0 + dt, core, [facing(d, 0.0, 180.0)], ping_world(), entity=7)
    first = core.first_echoes(1, world)
    hear_pings(world, core, 1.0, [0], rx, first, [ping])
    c = speed(293.15)
    R = d / 2 + c * dt / 2
    th = math.radians(yaw_i)
    e = piston(th, core.beam.mu_a) / (d / 2) ** 2 if th <= core.beam.half_extent else 0.0
    if e >= 1 / detection ** 2 and first.lo_m <= R <= first.hi_m:
        assert first.range_m[0] == pytest.approx(R, rel=1e-12) and first.kind[0] == KIND_ROBOT
        assert first.entity[0] == 7
    else:
        assert first.range_m[0] == math.inf and first.kind[0] == -1
    # a nearer own echo already folded in is kept
    first2 = core.first_echoes(1, world)
    first2.take(np.array([0]), np.array([1.0]), np.array([1.0]), np.array([3]), 0)
    hear_pings(world, core, 1.0, [0], rx, first2, [ping])
    assert first2.range_m[0] == pytest.approx(min(1.0, R) if e >= 1 / detection ** 2 and R >= first.lo_m else 1.0,
                                              rel=1e-12)


def test_a_ping_scattered_by_a_wall_is_read_shifted_by_its_firing_time():
    """No direct path (the emitter faces the wall, away from the receiver): the receiver hears the
    ping's rays scattered by the diffuse wall x = 1.5, R = (|S_j P| + |P S_i|) / 2 - v_true dt / 2,
    the smallest audible over every ray of the ping (all fine rays of a two-level beam)."""
    wall = Plane("wall", (1.0, 0.0, 0.0), 1.5, "diffuse", 90.0, 0.9)
    world = ping_world([wall])
    dt = 0.001
    for coarse in (None, 6.0):
        core = SonarCore(SonarSpec(type="sonar", beam_width_deg=15.0, ray_spacing_deg=2.0, max_range_m=5.0,
                                   coarse_spacing_deg=coarse, detection_range_m=4.0, **QUIET), 1)
        S_i, S_j = np.array([0.0, 0.6, 0.0]), np.array([0.0, -0.6, 0.0])
        rx_tf, tx_tf = facing(0.0, 0.6, -25.0), facing(0.0, -0.6, 25.0)
        ping = Ping(1.0 - dt, core, [tx_tf], ping_world([wall]), entity=5)
        # the receiver's own rays are not cast here: only the ping
        first = core.first_echoes(1, world)
        hear_pings(world, core, 1.0, [0], [rx_tf], first, [ping])
        b = core.beam
        best = math.inf
        for dvec in b.directions:
            u = tx_tf[:3, :3] @ dvec
            t = (1.5 - S_j[0]) / u[0]
            P = S_j + t * u
            a, bb = S_j - P, S_i - P
            la, lb = np.linalg.norm(a), np.linalg.norm(bb)
            ca, cb = -a[0] / la * -1, -bb[0] / lb * -1          # the wall's normal facing them is (-1, 0, 0)
            off = math.acos(min(1.0, float(-bb / lb @ rx_tf[:3, 0])))
            if off > b.half_extent:
                continue
            R = 0.5 * (la + lb)
            e = piston(math.acos(min(1.0, dvec[0])), b.mu_a) * piston(off, b.mu_a) * 0.9 * ca * cb / R ** 2
            if e >= 1 / 4.0 ** 2:
                best = min(best, R - speed(293.15) * dt / 2)
        assert best < math.inf
        assert first.range_m[0] == pytest.approx(best, rel=1e-12) and first.kind[0] == KIND_ROBOT
        assert first.entity[0] == 0                                  # the wall, not the emitting robot


@pytest.mark.parametrize("case", list(CROSS_CASES))
def test_two_level_sampling_reads_the_fine_cones_crosstalk(case):
    """Coarse rays every 6 deg, refined where a cell may hold an earlier echo for its own
    transducer or for another of the slot (the hit point inside that receiver's lobe): the same
    first echoes as every 2 deg ray, worked out by hand."""
    s, world, want, m, k = fired_together(case, coarse_spacing_deg=6.0)
    n = len(want)
    for i in range(n):
        R, entity, kind = want[i]
        assert m.extra["echo_kind"][i] == kind
        if entity >= 0:
            assert m.value[i] == pytest.approx(R * k, rel=1e-12)


# ====================================================================== the reading's layout
def box_room():
    return PlaneWorld([Plane("east", (1.0, 0.0, 0.0), 3.0), Plane("west", (1.0, 0.0, 0.0), -2.0),
                       Plane("north", (0.0, 1.0, 0.0), 1.5), Plane("south", (0.0, 1.0, 0.0), -2.5)])


def test_a_slots_reading_nan_where_not_fired_and_points_on_the_axes():
    """Square-on walls of a box room: each fired transducer reads its wall's distance from the ring
    point, unfired ones NaN (and no point); the points sit at the walls on the beam axes."""
    s = make_array(z=0.2, mount_yaw_deg=90.0, ring={"count": 4, "radius_m": 0.25}, groups=[[0, 2], [1], [3]],
                   max_range_m=4.0)
    world = box_room()
    tr = truth(0.5, -0.5, -90.0, t=0.0)                   # mount yaw undone: transducer 0 faces east
    m = s.measure(tr, world, rng())
    assert m.extra["fired"] == [0, 2] and m.valid
    np.testing.assert_allclose(m.value[[0, 2]], [3.0 - 0.75, 0.5 - 0.25 + 2.0], rtol=1e-12)
    assert np.isnan(m.value[[1, 3]]).all() and list(m.extra["beam_valid"]) == [True, False, True, False]
    assert m.extra["echo_kind"] == ["direct", None, "direct", None]
    tof = m.extra["time_of_flight_s"]
    np.testing.assert_allclose(tof[[0, 2]], 2 * np.array([2.25, 2.25]) / speed(293.15), rtol=1e-12)
    assert np.isnan(tof[[1, 3]]).all()
    np.testing.assert_allclose(s.reading_points(m, tr), [[3.0, -0.5, 0.2], [-2.0, -0.5, 0.2]], atol=1e-12)
    # slot 2 fires transducer 3 (south, 2 m away minus the ring radius); out of range -> invalid, no point
    m3 = make_array(z=0.2, mount_yaw_deg=90.0, ring={"count": 4, "radius_m": 0.25}, groups=[[0, 2], [1], [3]],
                    max_range_m=1.5).measure(truth(0.5, -0.5, -90.0, t=2 / 20.0), world, rng())
    assert m3.extra["fired"] == [3] and not m3.valid and not m3.extra["beam_valid"].any()
    assert m3.value[3] == 1.5 and np.isnan(m3.value[:3]).all()
    assert s.reading_points(m3, tr).shape == (0, 3)
    # all four fired, the first (east, 3.25 m) out of a 2 m range: the points of the valid ones only
    all4 = make_array(ring={"count": 4, "radius_m": 0.25}, groups=[[0, 1, 2, 3]], max_range_m=2.0, crosstalk=False)
    tr4 = truth(-0.5, 0.0, 0.0)
    m4 = all4.measure(tr4, world, rng())
    assert list(m4.extra["beam_valid"]) == [False, True, True, False]
    np.testing.assert_allclose(all4.reading_points(m4, tr4), [[-0.5, 1.5, 0.0], [-2.0, 0.0, 0.0]], atol=1e-12)
    assert s.reading_points(SimpleMeasurement({"fired": [0, 2]}), tr).shape == (0, 3)
    assert s.reading_points(SimpleMeasurement({}), tr).shape == (0, 3)


class SimpleMeasurement:
    """A reading without per-beam validity flags (so nothing to plot)."""
    def __init__(self, extra):
        self.extra, self.value = extra, np.ones(4)


def test_noise_one_draw_per_transducer_per_slot_and_reset():
    """value = r (1 + sigma_fraction z), one z per transducer of the array in every slot, fired or
    not; a bias drawn at reset stays for the run."""
    world = box_room()
    s = make_array(ring={"count": 3, "radius_m": 0.0}, sigma_fraction=0.01, max_range_m=4.0)
    g = rng(8)
    m = s.measure(truth(t=0.0), world, g)                 # transducer 0 faces east, 3 m
    m2 = s.measure(truth(t=0.0), world, g)
    z = rng(8).standard_normal(6)
    assert (m.value[0] / 3.0 - 1) / 0.01 == pytest.approx(z[0], rel=1e-9)
    assert (m2.value[0] / 3.0 - 1) / 0.01 == pytest.approx(z[3], rel=1e-9)

    def bias(seed):
        b = make_array(ring={"count": 3, "radius_m": 0.0}, max_range_m=4.0, noise=[{"type": "bias", "sigma": 0.05}])
        b.reset(rng(seed))
        return [b.measure(truth(t=0.0), world, rng(1)).value[0] - 3.0 for _ in range(2)]

    assert bias(3) == bias(3) and bias(3)[0] == bias(3)[1] != 0.0 and bias(3)[0] != bias(4)[0]


def test_the_array_models_variance_per_transducer():
    s = make_array(ring={"count": 4, "radius_m": 0.0}, sigma_fraction=0.02, max_range_m=4.0,
                   noise=[{"type": "quantization", "resolution": 0.002}])
    assert s.measurement_model() is None
    model = s.measurement_model(box_room())
    x = np.array([0.0, 0.0, 0.0])
    h = np.array([3.0, 1.5, 2.0, 2.5])                    # east, north, west, south
    np.testing.assert_allclose(model.h(x), h, rtol=1e-9)
    np.testing.assert_allclose(np.diag(model.R(x)), (0.02 * h) ** 2 + 0.002 ** 2 / 12, rtol=1e-9)


def _ping_core(**fields):
    return SonarCore(SonarSpec(**{"type": "sonar", "beam_width_deg": 15.0, "ray_spacing_deg": 2.0, "max_range_m": 5.0,
                                  **QUIET, **fields}), 1)


def test_a_ping_heard_by_the_second_transducer_of_a_group_and_a_blocked_line_of_sight():
    """Receivers 0 and 1 of a slot; the other robot's transducer faces receiver 1 only, 3 m away:
    1 reads 1.5 m, 0 (turned away) nothing; a plate across the line of sight hides the ping."""
    core = _ping_core()
    rx = [facing(0.0, 1.0, 180.0), facing(0.0, 0.0, 0.0)]
    ping = Ping(1.0, core, [facing(3.0, 0.0, 180.0)], ping_world(), entity=4)
    first = FirstEchoes(2, core.threshold, 0.0, 5.0)
    hear_pings(ping_world(), core, 1.0, [0, 1], rx, first, [ping])
    assert first.range_m[1] == pytest.approx(1.5, rel=1e-12) and first.entity[1] == 4 and first.kind[1] == KIND_ROBOT
    assert first.range_m[0] == math.inf
    plate = Plane("plate", (1.0, 0.0, 0.0), 1.5, "diffuse", 90.0, 0.9,
                  ((1.5, 0.0, 0.0), (0.0, 1.0, 0.0), 0.05, (0.0, 0.0, 1.0), 0.05))
    hidden = FirstEchoes(2, core.threshold, 0.0, 5.0)
    hear_pings(ping_world([plate]), core, 1.0, [0, 1], rx, hidden, [ping])   # the ping's own rays meet nothing
    assert hidden.range_m.tolist() == [math.inf, math.inf]
    # a ping is traced only when it could beat what the receivers already hear: here it cannot
    early = FirstEchoes(2, core.threshold, 0.0, 5.0)
    early.take(np.array([0, 1]), np.array([1.0, 1.0]), np.array([1.0, 1.0]), np.array([9, 9]), 0)
    hear_pings(ping_world(), core, 1.0, [0, 1], rx, early, [ping])
    assert early.range_m.tolist() == [1.0, 1.0] and early.entity.tolist() == [9, 9]


@pytest.mark.parametrize("crosstalk", [True, False])
def test_a_single_sonar_and_an_array_hear_the_views_pings(crosstalk):
    """Through measure: a world (view) carrying another robot's ping 3 m ahead, fired 2 ms after
    the reading, is read at (3 + v 0.002) / 2 with crosstalk, not at all without."""
    from test_sonar_truths import make_sonar
    core = _ping_core()
    ping = Ping(1.002, core, [facing(3.0, 0.0, 180.0)], ping_world(), entity=0)
    world = PlaneWorld([Plane("far", (1.0, 0.0, 0.0), 40.0)], pings=(ping,))
    want = (3.0 + speed(293.15) * 0.002) / 2
    single = make_sonar(ray_spacing_deg=2.0, crosstalk=crosstalk, max_range_m=5.0)
    array = make_array(transducers=layout((0.0, 0.0, 0.0), (0.0, 0.0, 180.0)), groups=[[0, 1]],
                       crosstalk=crosstalk, max_range_m=5.0)
    tr = truth(t=1.0)
    m1, m2 = single.measure(tr, world, rng()), array.measure(tr, world, rng())
    if crosstalk:
        assert m1.valid and m1.value == pytest.approx(want, rel=1e-12) and m1.extra["echo_kind"] == "robot_crosstalk"
        assert m1.extra["echo"] == "far"                          # entity 0 of this world
        assert m2.value[0] == pytest.approx(want, rel=1e-12) and m2.extra["echo_kind"] == ["robot_crosstalk", None]
    else:
        assert not m1.valid and not m2.valid
    # the deferred path: echoes now, the reading completed later, the same reading
    for s, m in ((single, m1), (array, m2)):
        req = s.ray_request(tr, None)
        first = s.echoes(req, world.cast(req.origins, req.directions), world)
        done = s.complete(req, first, tr, world, rng())
        np.testing.assert_array_equal(np.asarray(done.value), np.asarray(m.value))
        assert done.valid == m.valid and done.sensor == s.name and done.time_s == 1.0
        got, _, _ = s.from_hits(req, world.cast(req.origins, req.directions), tr, world, rng())
        np.testing.assert_array_equal(np.asarray(got), np.asarray(m.value))


def test_later_pings_folded_in_by_hear():
    """hear() folds further pings into a reading's echoes (the loop's deferred readings): only
    with crosstalk on."""
    from test_sonar_truths import make_sonar
    core = _ping_core()
    world = PlaneWorld([])
    ping = Ping(0.999, core, [facing(2.0, 0.0, 180.0)], ping_world(), entity=2)
    for crosstalk in (True, False):
        s = make_sonar(ray_spacing_deg=2.0, crosstalk=crosstalk)
        tr = truth(t=1.0)
        req = s.ray_request(tr, None)
        first = s.echoes(req, world.cast(req.origins, req.directions), world)
        assert first.range_m[0] == math.inf
        s.hear(req, first, world, [ping])
        if crosstalk:
            assert first.range_m[0] == pytest.approx(1.0 - speed(293.15) * 0.001 / 2, rel=1e-12)
        else:
            assert first.range_m[0] == math.inf


def test_the_rays_of_transducer_frames():
    """Per ray: its frame's origin, the beam ray rotated into the frame, the frame's row, axis,
    weight P(theta) and fine index; default rays: the primary (coarse) ones; no frames, no rays."""
    core = SonarCore(SonarSpec(type="sonar", beam_width_deg=15.0, ray_spacing_deg=2.0, coarse_spacing_deg=6.0, **QUIET), 2)
    b = core.beam
    tfs = [facing(1.0, 2.0, 30.0, z=0.5), facing(-1.0, 0.0, -100.0)]
    pick = [np.array([0, 5, 7]), np.array([3])]
    r = core.rays(tfs, pick)
    assert r["local"].tolist() == [0, 0, 0, 1] and r["fine"].tolist() == [0, 5, 7, 3]
    for row, (frame, f) in enumerate([(0, 0), (0, 5), (0, 7), (1, 3)]):
        tf = tfs[frame]
        np.testing.assert_allclose(r["origins"][row], tf[:3, 3], atol=1e-15)
        np.testing.assert_allclose(r["directions"][row], tf[:3, :3] @ b.directions[f], atol=1e-15)
        np.testing.assert_allclose(r["axis"][row], tf[:3, 0], atol=1e-15)
        assert r["weight"][row] == b.weight[f]
    assert r["tfs"] is tfs
    default = core.rays(tfs)
    np.testing.assert_array_equal(default["fine"], np.concatenate([b.primary, b.primary]))
    assert len(b.primary) < len(b.weight)
    empty = core.rays([])
    assert len(empty["origins"]) == 0 and empty["directions"].shape == (0, 3)
    assert len(empty["fine"]) == len(empty["weight"]) == len(empty["local"]) == 0


def test_an_arrays_name_and_failure_window():
    from wmr_sense.sensors.base import FailureWindow
    s = sensor_from_dict("ring", {**ARRAY, "ring": {"count": 2, "radius_m": 0.0}, "max_range_m": 4.0}, "<test>", "",
                         MountSpec(), [FailureWindow(start_s=0.0, end_s=0.1)])
    failed, ok = s.measure(truth(t=0.0), box_room(), rng()), s.measure(truth(t=0.2), box_room(), rng())
    assert failed.sensor == ok.sensor == "ring" and not failed.valid and np.isnan(failed.value).all()
    assert ok.valid and ok.value[0] == pytest.approx(3.0, rel=1e-12)


def test_an_arrays_random_walk_steps_once_per_transducer_per_slot():
    """Per slot: N proportional draws, then N random-walk steps (one per transducer, fired or not)."""
    world = box_room()
    s = make_array(ring={"count": 3, "radius_m": 0.0}, max_range_m=4.0, groups=[[0, 1, 2]],
                   noise=[{"type": "random_walk", "sigma_per_sqrt_s": 0.2}], crosstalk=False)
    g = rng(6)
    s.reset(g)
    walk = [s.measure(truth(), world, g).value[0] - 3.0 for _ in range(3)]
    z = rng(6).standard_normal(18).reshape(3, 2, 3)[:, 1, 0]
    np.testing.assert_allclose(walk, 0.2 * math.sqrt(1 / 20.0) * np.cumsum(z), rtol=1e-9)


def test_a_ping_with_a_single_ray_on_a_target_heard_by_two_receivers():
    """Only the axis ray of the ping meets anything (a 1 cm plate 1.5 m ahead); both receivers of
    the slot hear its scattering, R = (|S_j P| + |P S_i|) / 2, E = rho (n.a)(n.b) P_rx / R^2."""
    plate = Plane("plate", (1.0, 0.0, 0.0), 1.5, "diffuse", 90.0, 0.9,
                  ((1.5, 0.0, 0.0), (0.0, 1.0, 0.0), 0.005, (0.0, 0.0, 1.0), 0.005))
    core = _ping_core()
    S = [np.array([0.0, 0.5, 0.0]), np.array([0.0, -0.3, 0.0])]
    rx = [se3(p, (0.0, 0.0, math.atan2(-p[1], 1.5))) for p in S]          # each aimed at the plate
    ping = Ping(1.0, core, [facing(0.0, 0.0, 0.0)], ping_world([plate]), entity=3)
    rays, hits = ping.scattered()
    assert hits.hit.sum() == 1
    first = FirstEchoes(2, core.threshold, 0.0, 5.0)
    hear_pings(ping_world([plate]), core, 1.0, [0, 1], rx, first, [ping])
    for i, p in enumerate(S):
        lb = float(np.hypot(1.5, p[1]))
        assert first.range_m[i] == pytest.approx(0.5 * (1.5 + lb), rel=1e-12) and first.kind[i] == KIND_ROBOT
        assert first.entity[i] == 0


def test_crosstalk_exactly_at_the_threshold_is_heard():
    """E >= 1 / detection_range^2 is audible: a crosstalk energy exactly at the threshold is heard,
    one ulp below it is not (the energy computed by the compiled kernel the sensor uses)."""
    from wmr_sense.sensors import kernels
    from wmr_sense.sensors.sonar import crosstalk_echoes, sonar_surface_table
    wall = Plane("wall", (1.0, 0.0, 0.0), 1.0, "diffuse", 90.0, 0.5)
    world = PlaneWorld([wall])
    core = _ping_core()
    S_j, S_i = np.array([[0.0, -0.75, 0.0]]), np.array([[0.0, 0.75, 0.0]])
    d = np.array([[1.0, 0.75, 0.0]])
    hits = world.cast(S_j, d)
    rx_axis = np.array([[0.8, -0.6, 0.0]])
    idx, a, la, b, lb = kernels.crosstalk_geometry(S_j, hits.point, hits.hit, S_i)
    cos_rx = np.stack([-(b[0] @ rx_axis[0])])
    specular, cos_crit, rho = sonar_surface_table(world)
    energy, rng_m = kernels.crosstalk_energy(np.zeros(1, np.int64), np.zeros(1, np.int64), idx, a, la, b, lb,
                                             hits.normal, hits.material_id, np.ones(1),
                                             core.beam.receive_weight(cos_rx[[0], [0]]), specular, cos_crit, rho)
    e = float(energy[0])
    assert e == pytest.approx(0.5 * 0.8 * 0.8 / 1.25 ** 2, rel=1e-9)        # rho (n.a)(n.b) / R^2, R = 1.25
    for thr, heard in ((e, True), (np.nextafter(e, 1.0), False)):
        first = FirstEchoes(2, thr, 0.0, 5.0)
        crosstalk_echoes(world, core.beam, np.array([0]), S_j, np.ones(1), hits, np.array([1]), S_i, rx_axis, first)
        assert bool(first.range_m[1] == pytest.approx(1.25, rel=1e-12)) is heard and first.range_m[0] == math.inf


def test_a_direct_ping_exactly_at_the_threshold_and_pings_after_one_out_of_reach():
    """Two transducers facing each other 2.5 m apart: E = 1 / 1.25^2 exactly; heard at that
    threshold, not one ulp above.  A ping that cannot be heard (past the window) does not stop the
    next one from being heard."""
    core = _ping_core()
    rx = [facing(0.0, 0.0, 0.0)]
    ping = Ping(1.0, core, [facing(2.5, 0.0, 180.0)], ping_world(), entity=1)
    e = 1.0 / 1.25 ** 2
    for thr, heard in ((e, True), (np.nextafter(e, 1.0), False)):
        first = FirstEchoes(1, thr, 0.0, 5.0)
        hear_pings(ping_world(), core, 1.0, [0], rx, first, [ping])
        assert bool(first.range_m[0] == 1.25) is heard
    late = Ping(1.05, core, [facing(2.5, 0.0, 180.0)], ping_world(), entity=2)      # (2.5 + v 0.05) / 2 > 5 m
    first = FirstEchoes(1, core.threshold, 0.0, 5.0)
    hear_pings(ping_world(), core, 1.0, [0], rx, first, [late, ping])
    assert first.range_m[0] == 1.25 and first.entity[0] == 1


def test_the_direct_path_is_looked_at_past_the_emitters_own_body():
    """The emitter's transducer sits 5 cm inside its body's front (plane 0 of the receiver's
    view, the body the emitter's own view skips): the line of sight is checked without that body,
    so the ping is heard; any other obstacle on the way still hides it."""
    core = _ping_core()
    body = Plane("emitter body", (1.0, 0.0, 0.0), 2.45, "diffuse", 90.0, 0.9,
                 ((2.45, 0.0, 0.0), (0.0, 1.0, 0.0), 0.2, (0.0, 0.0, 1.0), 0.2))
    own_view = PlaneWorld([])
    own_view.skip = 0
    ping = Ping(1.0, core, [facing(2.5, 0.0, 180.0)], own_view, entity=6)
    first = FirstEchoes(1, core.threshold, 0.0, 5.0)
    hear_pings(PlaneWorld([body]), core, 1.0, [0], [facing(0.0, 0.0, 0.0)], first, [ping])
    assert first.range_m[0] == 1.25 and first.entity[0] == 6
    other = Plane("crate", (1.0, 0.0, 0.0), 1.0, "diffuse", 90.0, 0.9,
                  ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), 0.05, (0.0, 0.0, 1.0), 0.05))
    hidden = FirstEchoes(1, core.threshold, 0.0, 5.0)
    hear_pings(PlaneWorld([body, other]), core, 1.0, [0], [facing(0.0, 0.0, 0.0)], hidden, [ping])
    assert hidden.range_m[0] == math.inf
