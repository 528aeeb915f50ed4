"""Mesh files with their units and axes, and the geometric primitives of world files: ray hits
against exact analytic ray intersections."""
from __future__ import annotations

import sys
import warnings

import numpy as np
import pytest
import trimesh

from wmr_sense.errors import ConfigError
from wmr_sense.geometry import se3
from wmr_sense.world import World
from wmr_sense.world.mesh import as_trimesh
from wmr_sense.world.meshio import MeshSizeWarning, load_mesh_file
from wmr_sense.world.primitives import TOLERANCE_M, cylinder_facets, ear_clip

from interop_assets import write_collada_box, write_obj_with_mtl, write_world


# ---------------------------------------------------------------------------- mesh files
def test_collada_unit_and_y_up_are_applied(tmp_path):
    """A 1 x 2 x 3 inch box at x = 10 in, Y up: in metres, z up, (x, y, z) -> (x, -z, y)."""
    p = write_collada_box(tmp_path / "box.dae")
    m = load_mesh_file(p, "w.yaml", "meshes[0].file", want_color=True)
    inch = 0.0254
    np.testing.assert_allclose(m.mesh.bounds, [[9.5 * inch, -1.5 * inch, -1.0 * inch],
                                               [10.5 * inch, 1.5 * inch, 1.0 * inch]], atol=1e-12)
    assert (m.unit_m, m.up_axis) == (inch, "Y")
    assert m.color == pytest.approx((0.8, 0.1, 0.1))


def test_collada_x_up_and_z_up_and_defaults(tmp_path):
    m = load_mesh_file(write_collada_box(tmp_path / "x.dae", unit_m=1.0, up="X_UP", translate=(0, 0, 0)), "f", "x")
    # X up: +x of the file becomes +z; the 1-unit x extent is now along z
    np.testing.assert_allclose(m.mesh.extents, [3.0, 2.0, 1.0], atol=1e-12)
    m = load_mesh_file(write_collada_box(tmp_path / "z.dae", unit_m=0.001, up="Z_UP", translate=(0, 0, 0)), "f", "x")
    np.testing.assert_allclose(m.mesh.extents, [1e-3, 2e-3, 3e-3], atol=1e-15)
    # neither given: COLLADA's defaults, metre and Y_UP
    m = load_mesh_file(write_collada_box(tmp_path / "d.dae", unit_m=None, up=None, translate=(0, 0, 0)), "f", "x")
    np.testing.assert_allclose(m.mesh.extents, [1.0, 3.0, 2.0], atol=1e-12)
    assert (m.unit_m, m.up_axis) == (1.0, "Y")


def test_world_file_overrides_units_and_up_axis(tmp_path):
    write_collada_box(tmp_path / "wall.dae", size=(2.0, 1.0, 0.1), unit_m=0.0254, up="Z_UP", translate=(0, 0, 0))
    w = World.load(write_world(tmp_path, [{"name": "wall", "file": "wall.dae", "units": "m", "up_axis": "Z"}]))
    np.testing.assert_allclose(w.entities[0].mesh.extents, [2.0, 1.0, 0.1], atol=1e-12)
    w = World.load(write_world(tmp_path, [{"name": "wall", "file": "wall.dae", "units": 0.5, "up_axis": "Y"}]))
    np.testing.assert_allclose(w.entities[0].mesh.extents, [1.0, 0.05, 0.5], atol=1e-12)
    trimesh.creation.box((1.0, 2.0, 3.0)).export(tmp_path / "b.stl")
    w = World.load(write_world(tmp_path, [{"name": "b", "file": "b.stl", "units": "cm", "up_axis": "Y"}]))
    np.testing.assert_allclose(w.entities[0].mesh.extents, [0.01, 0.03, 0.02], atol=1e-12)


def test_implausible_size_warns_with_file_and_bounding_box(tmp_path):
    write_collada_box(tmp_path / "huge.dae", size=(2000.0, 10.0, 10.0), unit_m=1.0, up="Z_UP", translate=(0, 0, 0))
    with pytest.warns(MeshSizeWarning, match=r"huge\.dae.*2000 m across.*\(-1000, -5, -5\) \.\. \(1000, 5, 5\)"):
        World.load(write_world(tmp_path, [{"name": "h", "file": "huge.dae"}]))
    write_collada_box(tmp_path / "tiny.dae", size=(0.5, 0.5, 0.5), unit_m=0.001, up="Z_UP", translate=(0, 0, 0))
    with pytest.warns(MeshSizeWarning, match=r"tiny\.dae.*0\.0005 m across"):
        load_mesh_file(tmp_path / "tiny.dae", "f", "x")
    with warnings.catch_warnings():
        warnings.simplefilter("error", MeshSizeWarning)          # a plausible size: no warning
        load_mesh_file(write_collada_box(tmp_path / "ok.dae"), "f", "x")


def test_collada_without_pycollada_says_what_to_install(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "collada", None)
    with pytest.raises(ConfigError, match="pip install pycollada"):
        load_mesh_file(write_collada_box(tmp_path / "b.dae"), "f", "x")


def test_broken_collada_is_a_config_error(tmp_path):
    (tmp_path / "bad.dae").write_text("<COLLADA><asset>")
    with pytest.raises(ConfigError, match=r"w\.yaml:meshes\[0\]\.file: cannot load mesh 'bad\.dae'"):
        load_mesh_file(tmp_path / "bad.dae", "w.yaml", "meshes[0].file")


def test_gltf_node_transforms_are_applied(tmp_path):
    """A GLB whose box sits under two nested nodes (a translation, then a 90 deg turn)."""
    scene = trimesh.Scene()
    box = trimesh.creation.box((1.0, 2.0, 3.0))
    parent = se3((5.0, 0.0, 0.0), (0.0, 0.0, np.pi / 2))
    child = se3((0.0, 1.0, 0.0), (0.0, 0.0, 0.0))
    scene.graph.update(frame_to="parent", frame_from=scene.graph.base_frame, matrix=parent)
    scene.add_geometry(box, node_name="box", parent_node_name="parent", transform=child)
    scene.export(tmp_path / "nested.glb")
    m = load_mesh_file(tmp_path / "nested.glb", "f", "x").mesh
    expect = trimesh.transform_points(box.vertices, parent @ child)
    np.testing.assert_allclose(m.bounds, [expect.min(axis=0), expect.max(axis=0)], atol=1e-6)


def test_obj_mtl_colour(tmp_path):
    m = load_mesh_file(write_obj_with_mtl(tmp_path, kd=(0.2, 0.4, 0.6)), "f", "x", want_color=True)
    assert m.color == pytest.approx((0.2, 0.4, 0.6), abs=1e-3)
    assert len(m.mesh.faces) == 12


# ---------------------------------------------------------------------------- primitives
def _ray_batch(center, radius, n, rng):
    """Rays from a sphere of 3 ``radius`` around ``center`` aimed into the shape's extent."""
    u = rng.normal(size=(n, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    origins = center + 3.0 * radius * u
    targets = center + rng.uniform(-1.0, 1.0, size=(n, 3)) * radius
    d = targets - origins
    return origins, d / np.linalg.norm(d, axis=1, keepdims=True)


def _local_rays(origins, dirs, xyz, rpy_deg, scale):
    """Rays in the primitive's frame (same parameter t as in the world: d is not renormalized)."""
    tf = se3(xyz, tuple(np.radians(rpy_deg)))
    R, p = tf[:3, :3], tf[:3, 3]
    s = np.broadcast_to(np.asarray(scale, float), (3,))
    return ((origins - p) @ R) / s, (dirs @ R) / s


def _first_root(a, b, c, ok):
    """Smallest positive root of a t^2 + b t + c whose point satisfies ok(t) (inf: none)."""
    disc = b * b - 4 * a * c
    out = np.full(a.shape, np.inf)
    real = disc >= 0
    sq = np.sqrt(np.where(real, disc, 0.0))
    for t in ((-b - sq) / (2 * a), (-b + sq) / (2 * a)):
        good = real & (t > 1e-9) & ok(t) & (t < out)
        out[good] = t[good]
    return out


def exact_sphere(o, d, r):
    return _first_root((d * d).sum(1), 2 * (o * d).sum(1), (o * o).sum(1) - r * r, lambda t: np.ones_like(t, bool))


def exact_cylinder(o, d, r, length):
    h = length / 2
    side = _first_root(d[:, 0] ** 2 + d[:, 1] ** 2, 2 * (o[:, 0] * d[:, 0] + o[:, 1] * d[:, 1]),
                       o[:, 0] ** 2 + o[:, 1] ** 2 - r * r, lambda t: np.abs(o[:, 2] + t * d[:, 2]) <= h)
    best = side
    with np.errstate(divide="ignore", invalid="ignore"):
        for zc in (-h, h):
            t = (zc - o[:, 2]) / d[:, 2]
            x, y = o[:, 0] + t * d[:, 0], o[:, 1] + t * d[:, 1]
            good = (t > 1e-9) & (x * x + y * y <= r * r) & (t < best)
            best = np.where(good, t, best)
    return best


def exact_box(o, d, size):
    half = np.asarray(size) / 2
    with np.errstate(divide="ignore", invalid="ignore"):
        t1, t2 = (-half - o) / d, (half - o) / d
    tmin = np.nanmax(np.minimum(t1, t2), axis=1)
    tmax = np.nanmin(np.maximum(t1, t2), axis=1)
    return np.where((tmax >= tmin) & (tmin > 0), tmin, np.inf)


def exact_plane(o, d, size):
    with np.errstate(divide="ignore", invalid="ignore"):
        t = -o[:, 2] / d[:, 2]
    x, y = o[:, 0] + t * d[:, 0], o[:, 1] + t * d[:, 1]
    good = (t > 0) & (np.abs(x) <= size[0] / 2) & (np.abs(y) <= size[1] / 2)
    return np.where(good, t, np.inf)


def _inside_polygon(poly, x, y):
    inside = np.zeros(x.shape, bool)
    n = len(poly)
    for i in range(n):
        (x1, y1), (x2, y2) = poly[i], poly[(i + 1) % n]
        cond = (y1 > y) != (y2 > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            xc = x1 + (y - y1) * (x2 - x1) / (y2 - y1)
        inside ^= cond & (x < xc)
    return inside


def exact_extrusion(o, d, poly, height):
    poly = np.asarray(poly, float)
    best = np.full(len(o), np.inf)
    with np.errstate(divide="ignore", invalid="ignore"):
        for zc in (0.0, height):
            t = (zc - o[:, 2]) / d[:, 2]
            good = (t > 1e-9) & _inside_polygon(poly, o[:, 0] + t * d[:, 0], o[:, 1] + t * d[:, 1]) & (t < best)
            best = np.where(good, t, best)
        n = len(poly)
        for i in range(n):
            a, b = poly[i], poly[(i + 1) % n]
            e = b - a
            # o_xy + t d_xy = a + s e  ->  2x2 solve per ray
            det = d[:, 0] * (-e[1]) - d[:, 1] * (-e[0])
            rx, ry = a[0] - o[:, 0], a[1] - o[:, 1]
            t = (rx * (-e[1]) - ry * (-e[0])) / det
            s = (d[:, 0] * ry - d[:, 1] * rx) / det
            z = o[:, 2] + t * d[:, 2]
            good = (t > 1e-9) & (s >= 0) & (s <= 1) & (z >= 0) & (z <= height) & (t < best)
            best = np.where(good, t, best)
    return best


PRIMS = [
    ("sphere", {"sphere": {"radius_m": 0.7}}, 1.5, lambda o, d: exact_sphere(o, d, 0.7), 1.05),
    ("big_sphere", {"sphere": {"radius_m": 6.0}}, 1.0, lambda o, d: exact_sphere(o, d, 6.0), 6.0),
    ("cylinder", {"cylinder": {"radius_m": 0.25, "length_m": 2.5}}, 1.2,
     lambda o, d: exact_cylinder(o, d, 0.25, 2.5), 1.5),
    ("wide_cylinder", {"cylinder": {"radius_m": 4.0, "length_m": 1.0}}, 1.0,
     lambda o, d: exact_cylinder(o, d, 4.0, 1.0), 4.0),
    ("box", {"box": {"size": [1.0, 2.0, 0.5]}}, [2.0, 1.0, 3.0], lambda o, d: exact_box(o, d, [1.0, 2.0, 0.5]), 2.0),
    ("plane", {"plane": {"size": [3.0, 2.0]}}, [1.0, 2.0, 1.0], lambda o, d: exact_plane(o, d, [3.0, 2.0]), 2.5),
    ("extrusion", {"extrusion": {"polygon": [[0, 0], [3, 0], [3, 2], [1.5, 0.8], [0, 2]], "height_m": 1.5}}, 1.0,
     lambda o, d: exact_extrusion(o, d, [[0, 0], [3, 0], [3, 2], [1.5, 0.8], [0, 2]], 1.5), 2.5),
]


@pytest.mark.parametrize("name,shape,scale,exact,extent", PRIMS, ids=[p[0] for p in PRIMS])
def test_primitive_hits_agree_with_the_analytic_surface(tmp_path, name, shape, scale, exact, extent):
    xyz, rpy = (1.0, -2.0, 0.8), (20.0, -35.0, 110.0)
    w = World.load(write_world(tmp_path, [{"name": name, **shape, "pose": {"xyz": list(xyz), "rpy_deg": list(rpy)},
                                           "scale": scale}]))
    rng = np.random.default_rng(7)
    o, d = _ray_batch(np.asarray(xyz), extent, 4000, rng)
    t_exact = exact(*_local_rays(o, d, xyz, rpy, scale))
    hits = w.cast(o, d, max_range=100.0)
    t = hits.distance
    normal = hits.normal
    cos = np.abs(np.einsum("ij,ij->i", normal, d))
    assert np.isfinite(t_exact).sum() > 400                       # the batch does hit the shape
    firm = np.isfinite(t_exact) & (cos > 0.3)
    assert hits.hit[firm].all()
    # the hit lies within the tolerance of the analytic surface: along the normal, |dt| cos
    err = np.abs(t[firm] - t_exact[firm]) * cos[firm]
    assert err.max() <= 1.0e-3, f"{name}: worst {err.max() * 1e3:.3f} mm"
    assert np.isfinite(t_exact[hits.hit]).mean() > 0.97       # (a few silhouette grazes either way)
    if name in ("box", "plane", "extrusion"):                    # flat: exact up to float32
        assert err.max() <= 2e-5


@pytest.mark.parametrize("radius", [0.05, 0.25, 1.0, 10.0])
def test_cylinder_facets_meet_the_tolerance(radius):
    n = cylinder_facets(radius)
    assert radius * (1 - np.cos(np.pi / n)) <= TOLERANCE_M
    assert n == 16 or radius * (1 - np.cos(np.pi / (n - 1))) > TOLERANCE_M      # and no finer than needed


def test_curved_hits_lie_within_1mm_of_the_surface(tmp_path):
    """Distance of every hit point to the true sphere and cylinder, whatever the incidence."""
    w = World.load(write_world(tmp_path, [{"name": "s", "sphere": {"radius_m": 2.0}, "pose": {"xyz": [0, 0, 0]}},
                                          {"name": "c", "cylinder": {"radius_m": 0.5, "length_m": 2.0},
                                           "pose": {"xyz": [10, 0, 0]}}]))
    rng = np.random.default_rng(3)
    for center, r, kind in (((0, 0, 0), 2.0, 0), ((10, 0, 0), 0.5, 1)):
        o, d = _ray_batch(np.asarray(center, float), r, 3000, rng)
        h = w.cast(o, d, 50.0)
        p = h.point[h.hit & (h.mesh_id == kind)] - center
        if kind == 0:
            dist = np.abs(np.linalg.norm(p, axis=1) - r)
        else:
            rho = np.hypot(p[:, 0], p[:, 1])
            side = np.where(np.abs(p[:, 2]) <= 1.0 + 1e-3, np.abs(rho - r), np.inf)
            cap = np.where(rho <= r + 1e-3, np.abs(np.abs(p[:, 2]) - 1.0), np.inf)
            dist = np.minimum(side, cap)
        assert len(p) > 1000 and dist.max() <= 1.0e-3


def test_plane_normal_and_extrusion_closed():
    from wmr_sense.world import primitives

    m = primitives.plane((2.0, 1.0), normal=(1.0, 1.0, 0.0))
    np.testing.assert_allclose(m.face_normals, [[2 ** -0.5, 2 ** -0.5, 0.0]] * 2, atol=1e-12)
    assert m.area == pytest.approx(2.0)
    poly = [[0, 0], [4, 0], [4, 3], [2, 1], [0, 3]]
    e = as_trimesh(primitives.extrusion(poly[::-1], 2.0))   # clockwise input is accepted too
    assert e.is_watertight and e.volume == pytest.approx(2.0 * (12 - 4), rel=1e-12)
    assert len(ear_clip(np.asarray(poly, float))) == 3


@pytest.mark.parametrize("entry,match", [
    ({"name": "x"}, "exactly one of file, box"),
    ({"name": "x", "file": "a.ply", "box": {"size": [1, 1, 1]}}, "got file, box"),
    ({"name": "x", "box": {"size": [1, 1, 1]}, "units": "mm"}, "mesh files only"),
    ({"name": "x", "sphere": {"radius_m": -1}}, "sphere.radius_m"),
    ({"name": "x", "plane": {"size": [1, 1], "normal": [0, 0, 0]}}, "zero vector"),
    ({"name": "x", "extrusion": {"polygon": [[0, 0], [3, 0], [0, 2], [1, 3]], "height_m": 1}}, "cross"),
    ({"name": "x", "file": "a.dae", "units": "furlong"}, "units"),
])
def test_bad_primitive_entries(tmp_path, entry, match):
    with pytest.raises(ConfigError, match=match) as err:
        World.load(write_world(tmp_path, [entry]))
    assert "world.yaml:meshes[0]" in err.value.line()


def test_loading_a_world_and_running_import_neither_pycollada_nor_rosbags():
    import subprocess

    from conftest import ROOT

    code = ("import sys\n"
            "from wmr_sense.sim.loop import run_loop\n"
            "from wmr_sense.sim.scenario import load_scenario\n"
            f"run_loop(load_scenario({str(ROOT / 'scenarios/default.yaml')!r}, {{'duration_s': 0.05}}))\n"
            "print(' '.join(m for m in ('collada', 'rosbags') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT).stdout
    assert out.split() == []


def test_cli_prints_the_size_warning_as_one_line(tmp_path, capsys):
    from wmr_sense.cli import main

    write_collada_box(tmp_path / "wall.dae", size=(100.0, 4.0, 80.0), unit_m=25.4, up="Z_UP", translate=(0, 0, 0))
    p = write_world(tmp_path, [{"name": "wall", "file": "wall.dae"}])
    assert main(["validate", str(p)]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"warning: {p}:meshes[0].file: mesh 'wall.dae' is 2540 m across")
    p = write_world(tmp_path, [{"name": "wall", "file": "wall.dae", "units": "in"}])      # the override fixes it
    assert main(["validate", str(p)]) == 0
    assert capsys.readouterr().err == ""
