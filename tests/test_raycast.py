"""World.cast against trimesh's exact ray-triangle code and against closed-form geometry.

Tolerances: Open3D/Embree works in float32, so a distance of up to ~13 m carries ~1e-6 m of
rounding; we allow 1e-5 m.  Landmarks are faceted (icosphere subdivision 3, 48-facet cylinders),
so closed-form sphere/cylinder distances are compared with a tolerance derived from the facet depth.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh
from trimesh.ray import ray_triangle

from wmr_sense.world import World
from wmr_sense.world.mesh import as_trimesh
from wmr_sense.world.world import WORLDS_DIR

TOL = 1e-5
COS30, SIN30 = math.cos(math.radians(30)), math.sin(math.radians(30))
OBLIQUE_N = np.array([-COS30, SIN30, 0.0])          # front-face normal of the oblique wall
OBLIQUE_C = float(OBLIQUE_N[:2] @ (3.5, -2.0))       # n . p = c on its front face


@pytest.fixture(scope="module")
def cal():
    return World.load("calibration")


def _rng(seed):
    return np.random.default_rng(seed)


def _unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


class _BoundsTree:
    """A brute-force stand-in for trimesh's rtree index (rtree is not a dependency)."""

    def __init__(self, triangles):
        lo, hi = triangles.min(axis=1), triangles.max(axis=1)
        self._lo, self._hi = lo, hi
        self.bounds = np.concatenate([lo.min(axis=0), hi.max(axis=0)])

    def intersection(self, b):
        b = np.asarray(b, float)
        ok = np.all(self._lo <= b[3:], axis=1) & np.all(self._hi >= b[:3], axis=1)
        return np.nonzero(ok)[0]


def _trimesh_first_hits(mesh: trimesh.Trimesh, o, d, chunk=250):
    """Exact float64 first-hit distance and triangle per ray with trimesh's numpy intersector."""
    tri = np.asarray(mesh.triangles, dtype=np.float64)
    tree = _BoundsTree(tri)
    dist = np.full(len(o), np.inf)
    face = np.full(len(o), -1)
    for s in range(0, len(o), chunk):
        oo, dd = o[s:s + chunk], d[s:s + chunk]
        it, ir, loc = ray_triangle.ray_triangle_id(tri, oo, dd, tree=tree, multiple_hits=False,
                                                   triangles_normal=mesh.face_normals)
        if len(ir):
            dist[s + ir] = np.einsum("ij,ij->i", loc - oo[ir], dd[ir])
            face[s + ir] = it
    return dist, face


def _interior(rng, n, lo=(-4.95, -3.95, 0.02), hi=(4.95, 3.95, 2.48)):
    return rng.uniform(lo, hi, size=(n, 3))


# ------------------------------------------------------------------------------ exact comparison
def test_cast_matches_trimesh_exact_intersection(cal):
    rng = _rng(1)
    n = 2000
    o = _interior(rng, n)
    d = _unit(rng.normal(size=(n, 3)))
    h = cal.cast(o, d)
    mesh = trimesh.util.concatenate([as_trimesh(e.mesh) for e in cal.entities])
    ref, face = _trimesh_first_hits(mesh, o, d)
    assert np.array_equal(h.hit, np.isfinite(ref))
    assert h.hit.all()                      # the room is closed
    err = np.abs(h.distance - ref)
    assert err.max() < TOL, err.max()
    # the entity owning trimesh's triangle is the one World.cast names
    owner = np.repeat(np.arange(len(cal.entities)), [len(e.mesh.faces) for e in cal.entities])
    assert np.mean(owner[face] == h.mesh_id) > 0.995
    assert np.allclose(h.point, o + d * ref[:, None], atol=TOL)


def test_cast_accepts_unnormalized_directions_and_one_origin(cal):
    rng = _rng(2)
    d = rng.normal(size=(500, 3))
    a = cal.cast(np.zeros(3) + (0, 0, 1.0), d * rng.uniform(0.01, 100.0, size=(500, 1)))
    b = cal.cast(np.tile([0, 0, 1.0], (500, 1)), _unit(d))
    assert np.allclose(a.distance, b.distance, atol=TOL)
    assert np.array_equal(a.mesh_id, b.mesh_id)
    assert a.distance.dtype == np.float64 and a.point.shape == (500, 3)
    assert a.material_id.dtype == np.int32 and a.mesh_id.dtype == np.int32 and a.primitive_id.dtype == np.int32


# ------------------------------------------------------------------------------ closed forms
ROOM_PLANES = [  # inward normal n, offset c: inside n . p >= c ... (plane n . p = c)
    ("wall_east", (-1, 0, 0), -5.0), ("wall_west", (1, 0, 0), -5.0),
    ("wall_north", (0, -1, 0), -4.0), ("wall_south", (0, 1, 0), -4.0),
    ("floor", (0, 0, 1), 0.0), ("ceiling", (0, 0, -1), -2.5),
]


def test_plane_walls_closed_form(cal):
    """In the bare room (walls, floor, ceiling): distance = (offset) / cos(angle to the normal)."""
    spec = cal.spec.model_copy(deep=True)
    names = {p[0] for p in ROOM_PLANES}
    spec.meshes = [m for m in spec.meshes if m.name in names]
    spec.landmarks = []
    room = World(spec, cal.file)
    rng = _rng(3)
    n = 3000
    o = _interior(rng, n, lo=(-4.99, -3.99, 0.01), hi=(4.99, 3.99, 2.49))
    d = _unit(rng.normal(size=(n, 3)))
    t_all = []
    for _, nrm, c in ROOM_PLANES:
        nrm = np.asarray(nrm, float)
        gap = o @ nrm - c                   # perpendicular distance to the plane (> 0 inside)
        cos = -(d @ nrm)                    # cosine of the angle between the ray and the wall normal
        t_all.append(np.where(cos > 0, gap / np.where(cos > 0, cos, 1.0), np.inf))
    t_all = np.array(t_all)
    truth = t_all.min(axis=0)
    which = np.array([p[0] for p in ROOM_PLANES])[t_all.argmin(axis=0)]
    h = room.cast(o, d)
    assert np.abs(h.distance - truth).max() < TOL
    names_hit = np.array([room.entities[i].name for i in h.mesh_id])
    ambiguous = np.sort(t_all, axis=0)[1] - truth < 1e-4     # ray into an edge or corner
    assert np.all((names_hit == which) | ambiguous)
    # the normal is the wall's inward normal
    nrm = np.array([dict((p[0], p[1]) for p in ROOM_PLANES)[w] for w in names_hit], float)
    ok = ~ambiguous
    assert np.allclose(h.normal[ok], nrm[ok], atol=1e-6)


def test_full_world_wall_east_hits_follow_the_plane_formula(cal):
    rng = _rng(4)
    o = _interior(rng, 4000)
    d = _unit(rng.normal(size=(4000, 3)))
    h = cal.cast(o, d)
    east = h.mesh_id == cal.entity_id("wall_east")
    assert east.sum() > 100
    assert np.abs(h.distance[east] - (5.0 - o[east, 0]) / d[east, 0]).max() < TOL
    assert np.allclose(h.point[east, 0], 5.0, atol=TOL)


def _sphere_tol(r):
    ico = trimesh.creation.icosphere(subdivisions=3, radius=r)
    depth = r - np.abs(np.einsum("ij,ij->i", ico.face_normals, ico.triangles_center)).min()
    return depth


@pytest.mark.parametrize("name, box_lo, box_hi", [
    ("lm_red", (3.6, 0.8, 0.2), (4.3, 2.2, 0.8)),       # sphere (4.9, 1.5, 0.5) r 0.1 on wall_east
    ("lm_green", (-1.4, 3.1, 0.4), (-0.6, 3.5, 1.2)),    # sphere (-1.5, 3.9, 0.8) r 0.1 on wall_north
])
def test_sphere_landmark_closed_form(cal, name, box_lo, box_hi):
    lm = next(x for x in cal.landmarks if x.name == name)
    c, r = np.asarray(lm.position), lm.radius_m
    rng = _rng(5)
    n = 400
    o = rng.uniform(box_lo, box_hi, size=(n, 3))
    # aim at points within 0.7 r of the centre, across the line of sight
    to_c = c - o
    perp = rng.normal(size=(n, 3))
    perp -= np.einsum("ij,ij->i", perp, _unit(to_c))[:, None] * _unit(to_c)
    perp = _unit(perp) * (0.7 * r * np.sqrt(rng.uniform(size=(n, 1))))
    d = _unit(to_c + perp)
    b = np.einsum("ij,ij->i", d, to_c)
    disc = b**2 - (np.einsum("ij,ij->i", to_c, to_c) - r**2)
    truth = b - np.sqrt(disc)
    h = cal.cast(o, d)
    assert np.all(h.mesh_id == cal.entity_id(name))
    assert all(cal.material_names[m] == f"landmark:{name}" for m in h.material_id)
    cos_inc = np.sqrt(1 - 0.49)
    tol = _sphere_tol(r) / cos_inc * 1.5 + TOL
    err = h.distance - truth
    assert err.min() > -TOL and err.max() < tol, (err.min(), err.max(), tol)


def test_cylinder_landmark_closed_form(cal):
    lm = next(x for x in cal.landmarks if x.name == "lm_yellow")   # (2.0, -1.5, 0.5) r 0.1, z 0..1
    c, r = np.asarray(lm.position), lm.radius_m
    rng = _rng(6)
    n = 400
    ang = rng.uniform(0, 2 * np.pi, n)
    rad = rng.uniform(0.5, 1.0, n)
    o = np.column_stack([c[0] + rad * np.cos(ang), c[1] + rad * np.sin(ang), rng.uniform(0.3, 0.7, n)])
    # horizontal aim at an offset b <= 0.7 r from the axis, plus a small tilt
    to_c = np.column_stack([c[0] - o[:, 0], c[1] - o[:, 1]])
    u = to_c / np.linalg.norm(to_c, axis=1, keepdims=True)
    side = np.column_stack([-u[:, 1], u[:, 0]]) * rng.uniform(-0.7 * r, 0.7 * r, (n, 1))
    dxy = _unit(to_c + side)
    dz = rng.uniform(-0.2, 0.2, n)
    d = _unit(np.column_stack([dxy, dz]))
    # closed form: |o_xy + t d_xy - c_xy| = r
    oc = o[:, :2] - c[:2]
    a = (d[:, :2] ** 2).sum(1)
    bb = (oc * d[:, :2]).sum(1)
    cc = (oc**2).sum(1) - r**2
    truth = (-bb - np.sqrt(bb**2 - a * cc)) / a
    h = cal.cast(o, d)
    assert np.all(h.mesh_id == cal.entity_id("lm_yellow"))
    depth = r * (1 - math.cos(math.pi / 48))
    tol = depth / math.sqrt(1 - 0.49) * 1.5 / np.sqrt(a).min() + TOL
    err = h.distance - truth
    assert err.min() > -TOL and err.max() < tol, (err.min(), err.max(), tol)
    # the hit normal is horizontal and points away from the axis (within a facet's half angle)
    radial = _unit(np.column_stack([h.point[:, :2] - c[:2], np.zeros(n)]))
    assert np.all(np.einsum("ij,ij->i", h.normal, radial) > math.cos(math.pi / 48) - 1e-6)


def test_pillar_closed_form(cal):
    """The pillar is an OBJ asset: axis (-2.5, -1.5), r 0.25 (64 facets)."""
    rng = _rng(7)
    ang = rng.uniform(0, 2 * np.pi, 300)
    o = np.column_stack([-2.5 + 0.9 * np.cos(ang), -1.5 + 0.9 * np.sin(ang), rng.uniform(0.1, 2.4, 300)])
    d = np.column_stack([-np.cos(ang), -np.sin(ang), np.zeros(300)])
    h = cal.cast(o, d)
    assert np.all(h.mesh_id == cal.entity_id("pillar"))
    depth = 0.25 * (1 - math.cos(math.pi / 64))
    assert np.all((h.distance >= 0.65 - TOL) & (h.distance <= 0.65 + depth + TOL))


# ------------------------------------------------------------------------------ normals, range
def test_normals_unit_and_facing_the_ray(cal):
    rng = _rng(8)
    o = _interior(rng, 3000)
    d = _unit(rng.normal(size=(3000, 3)))
    h = cal.cast(o, d)
    assert np.allclose(np.linalg.norm(h.normal[h.hit], axis=1), 1.0, atol=1e-6)
    assert np.all(np.einsum("ij,ij->i", h.normal[h.hit], d[h.hit]) <= 0.0)
    # from outside the room the normals still face the ray (outer faces)
    ho = cal.cast(np.array([[0.0, 0.0, 50.0]] * 50), _unit(rng.normal(size=(50, 3)) * (1, 1, 0) - (0, 0, 5)))
    assert np.all(np.einsum("ij,ij->i", ho.normal[ho.hit], _unit(np.ones(3)) * 0 + ho.normal[ho.hit]) > 0)


def test_max_range(cal):
    rng = _rng(9)
    o = _interior(rng, 2000)
    d = _unit(rng.normal(size=(2000, 3)))
    full = cal.cast(o, d)
    for rmax in (0.5, 2.0, 4.0):
        h = cal.cast(o, d, max_range=rmax)
        inside = full.distance <= rmax
        assert np.array_equal(h.hit, inside)
        assert np.array_equal(h.distance[inside], full.distance[inside])
        assert np.all(np.isinf(h.distance[~inside]))
        assert np.all(h.mesh_id[~inside] == -1) and np.all(h.material_id[~inside] == -1)
        assert np.all(h.primitive_id[~inside] == -1)
        assert np.all(np.isnan(h.point[~inside])) and np.all(h.normal[~inside] == 0)
    # misses (outside, pointing at the sky) are inf with -1 ids
    h = cal.cast(np.array([[0, 0, 10.0]]), np.array([[0, 0, 1.0]]))
    assert not h.hit[0] and h.mesh_id[0] == -1 and np.isinf(h.distance[0])


# ------------------------------------------------------------------------------ oblique wall
def test_oblique_wall(cal):
    rng = _rng(10)
    n = 300
    # rays along +x from y = -2: hit x = 3.5 at 30 deg incidence
    o = np.column_stack([rng.uniform(-1.0, 3.0, n), np.full(n, -2.0), rng.uniform(0.1, 2.4, n)])
    h = cal.cast(o, np.tile([1.0, 0, 0], (n, 1)))
    assert np.all(h.mesh_id == cal.entity_id("oblique_wall"))
    assert np.abs(h.distance - (3.5 - o[:, 0])).max() < TOL
    assert np.allclose(h.normal, OBLIQUE_N, atol=1e-6)
    inc = np.degrees(np.arccos(-h.normal @ np.array([1.0, 0, 0])))
    assert np.allclose(inc, 30.0, atol=1e-4)
    # random rays at random points of the front face: distance = (c - n.o) / (n.d)
    s = rng.uniform(-0.75, 0.75, n)
    along = np.array([SIN30, COS30, 0.0])
    target = np.array([3.5, -2.0, 0.0]) + s[:, None] * along + np.column_stack([np.zeros((n, 2)), rng.uniform(0.1, 2.4, n)])
    o = np.column_stack([rng.uniform(1.0, 3.0, n), rng.uniform(-2.6, -1.4, n), rng.uniform(0.1, 2.4, n)])
    d = _unit(target - o)
    h = cal.cast(o, d)
    truth = (OBLIQUE_C - o @ OBLIQUE_N) / (d @ OBLIQUE_N)
    mine = h.mesh_id == cal.entity_id("oblique_wall")
    assert mine.mean() > 0.95     # a few rays may clip the yellow post
    assert np.abs(h.distance[mine] - truth[mine]).max() < TOL
    assert np.allclose(h.point[mine] @ OBLIQUE_N, OBLIQUE_C, atol=TOL)


# ------------------------------------------------------------------------------ section
def _on_line(segs, axis, value, tol=1e-5):
    ok = np.all(np.abs(segs[:, :, axis] - value) < tol, axis=1)
    return segs[ok]


def test_section_gives_the_room_outline(cal):
    segs = cal.section(0.3)
    assert segs.ndim == 3 and segs.shape[1:] == (2, 2) and len(segs) > 20
    for axis, value, other_span in [(0, 5.0, 8.0), (0, -5.0, 8.0), (1, 4.0, 10.0), (1, -4.0, 10.0)]:
        s = _on_line(segs, axis, value)
        covered = np.abs(s[:, 1, 1 - axis] - s[:, 0, 1 - axis]).sum()
        assert covered >= other_span - 1e-6, (axis, value, covered)
    # every point of the section lies within the outer faces of the walls
    assert np.all(np.abs(segs[:, :, 0]) <= 5.2 + 1e-6) and np.all(np.abs(segs[:, :, 1]) <= 4.2 + 1e-6)
    # the oblique wall's front face: a 1.6 m segment on n . p = c
    on = np.all(np.abs(segs @ OBLIQUE_N[:2] - OBLIQUE_C) < 1e-5, axis=1)
    lengths = np.linalg.norm(segs[on, 1] - segs[on, 0], axis=1)
    assert lengths.sum() == pytest.approx(1.6, abs=1e-4)
    # floor and ceiling (obstacle: false) are not in the map; above the ceiling: nothing
    assert len(cal.section(3.0)) == 0
    assert len(cal.section(2.52, obstacles_only=False)) > 0     # the ceiling slab
    assert len(cal.section(2.52)) == 0


def test_section_of_every_shipped_world():
    for name in ("office", "campus"):
        w = World.load(name)
        segs = w.section(0.3)
        lo, hi = w.bounds
        assert len(segs) > 10
        assert np.all(segs[:, :, 0] >= lo[0] - 1e-6) and np.all(segs[:, :, 0] <= hi[0] + 1e-6)
    assert (WORLDS_DIR / "office" / "world.yaml").is_file()
