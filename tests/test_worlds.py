"""The shipped worlds: they load, their geometry is what the yaml comments say, and bad world files
fail with a ConfigError naming the file and the field (never another exception)."""
from __future__ import annotations

import copy
import math
import tempfile
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from wmr_sense.errors import ConfigError
from wmr_sense.world import World, list_worlds
from wmr_sense.world.mesh import as_trimesh
from wmr_sense.world.world import WORLDS_DIR

SHIPPED = ("calibration", "office", "campus")


@pytest.fixture(scope="module")
def worlds():
    return {n: World.load(n) for n in SHIPPED}


def _name(w, mesh_id):
    return w.entities[int(mesh_id)].name


def _cast1(w, o, d, **kw):
    h = w.cast(np.asarray(o, float)[None], np.asarray(d, float)[None], **kw)
    return h, (_name(w, h.mesh_id[0]) if h.hit[0] else None)


# ------------------------------------------------------------------------------ shipped worlds
def test_shipped_worlds_are_listed_small_and_load(worlds):
    assert set(SHIPPED) <= set(list_worlds())
    for n, w in worlds.items():
        folder = WORLDS_DIR / n
        size = sum(p.stat().st_size for p in folder.iterdir() if p.is_file())
        assert size < 2_000_000, n
        mesh_tris = sum(len(e.mesh.faces) for e in w.entities if e.kind == "mesh")
        assert mesh_tris < 5000, n
        assert w.name == n
        # the start pose is free: nothing within 0.35 m of the robot's footprint at any height
        x, y, _ = w.spec.start_pose
        pts = [(x, y, z) for z in (0.05, 0.3, 1.0, 1.8)]
        assert w.obstacle_distance(pts).min() > 0.35, n


def test_loaders_of_every_format_are_used(worlds):
    exts = {Path(m.file).suffix for w in worlds.values() for m in w.spec.meshes}
    assert {".ply", ".obj", ".stl", ".glb"} <= exts


@pytest.mark.parametrize("name", SHIPPED)
def test_every_mesh_maps_hits_back_to_itself_and_its_material(worlds, name):
    """Cast at every triangle of every entity from just outside it: the hit names that entity."""
    w = worlds[name]
    for i, e in enumerate(w.entities):
        m = as_trimesh(e.mesh)
        o = m.triangles_center + m.face_normals * 2e-3
        h = w.cast(o, -m.face_normals)
        mine = h.mesh_id == i
        assert mine.any(), f"{name}: no ray hits {e.name}"
        assert np.all(h.material_id[mine] == e.material_id)
        # most faces are visible from outside (walls overlap at corners, boxes stand on floors)
        assert mine.mean() > 0.3, (name, e.name, mine.mean())
        assert np.allclose(h.distance[mine], 2e-3, atol=1e-4)
    for i, spec in enumerate(w.spec.meshes):
        e = w.entities[i]
        assert e.name == spec.name and w.material_names[e.material_id] == spec.material
        assert w.material_of(e.material_id) == w.spec.materials[spec.material]
    for lm in w.spec.landmarks:
        e = w.entities[w.entity_id(lm.name)]
        assert e.kind == "landmark" and w.material_names[e.material_id] == f"landmark:{lm.name}"
        assert tuple(w.material_of(e.material_id).color) == tuple(lm.color)


def test_calibration_known_distances(worlds):
    w = worlds["calibration"]
    cases = [  # origin, direction, expected mesh, expected distance (see worlds/calibration/world.yaml)
        ((0, 0, 0.3), (1, 0, 0), "wall_east", 5.0),
        ((0, 0, 2.0), (-1, 0, 0), "wall_west", 5.0),
        ((0, 0, 0.3), (0, 1, 0), "wall_north", 4.0),
        ((0, 0, 1.2), (0, -1, 0), "wall_south", 4.0),
        ((0, 0, 1.0), (0, 0, -1), "floor", 1.0),
        ((0, 0, 1.0), (0, 0, 1), "ceiling", 1.5),
        ((0, -2, 0.3), (1, 0, 0), "oblique_wall", 3.5),
        ((-2.5, 0, 1.0), (0, 1, 0), "glass_panel", 3.0),
        ((3.5, 0, 0.5), (0, 1, 0), "metal_cabinet", 2.6),
        ((-3.5, 0, 0.4), (0, -1, 0), "dark_box", 2.6),
        ((1.0, 0, 0.3), (0, -1, 0), "ir_target", 3.0),
        ((0.0, 1.5, 0.5), (1, 0, 0), "lm_red", 4.8),
        ((0.0, -1.5, 0.5), (1, 0, 0), "lm_yellow", 1.9),
        ((0.0, 1.5, 0.5), (-1, 0, 0), "lm_cyan", 1.4),
        ((-1.5, 2.0, 0.8), (0, 1, 0), "lm_green", 1.8),
        ((0.0, -1.0, 0.3), (-1, 0, 0), "lm_blue", 4.8),
    ]
    for o, d, mesh, dist in cases:
        h, got = _cast1(w, o, d)
        assert got == mesh, (o, d, got)
        assert h.distance[0] == pytest.approx(dist, abs=2e-3), (mesh, h.distance[0])
    h, got = _cast1(w, (-2.49, 0.0, 1.0), (0, -1, 0))  # pillar: axis (-2.5, -1.5), r 0.25
    assert got == "pillar" and h.distance[0] == pytest.approx(1.5 - math.sqrt(0.25**2 - 0.01**2), abs=1e-3)
    mats = {m.name: m.material for m in w.spec.meshes}
    spec = w.spec.materials
    assert spec[mats["glass_panel"]].sonar.surface == "specular"
    assert 10 <= spec[mats["glass_panel"]].sonar.critical_angle_deg <= 15
    assert spec[mats["metal_cabinet"]].sonar.surface == "specular"
    assert spec[mats["dark_box"]].laser.reflectivity < 0.05 and spec[mats["dark_box"]].ir.reflectance < 0.05
    assert spec[mats["ir_target"]].ir.reflectance >= 0.9
    assert spec[mats["wall_east"]].sonar.surface == "diffuse"
    assert {m.name: (m.obstacle, m.roof) for m in w.spec.meshes if m.name in ("floor", "ceiling")} == \
        {"floor": (False, False), "ceiling": (False, True)}
    kinds = [b.kind for b in w.beacons]
    assert kinds.count("ultrasonic_range") == 4 and kinds.count("optical_bearing") == 3
    assert w.spec.indoor and tuple(w.spec.start_pose) == (0.0, 0.0, 0.0)


def test_office_layout(worlds):
    w = worlds["office"]
    assert w.spec.indoor
    # the free hall: a figure-eight of 3 m x 1.5 m half-extents about (14, 3.75) clears every obstacle
    # by more than the robot's half-diagonal (0.455 x 0.381 m box -> 0.297 m)
    s = np.linspace(0, 2 * np.pi, 400)
    cx, cy = 14.0, 3.75
    x, y = cx + 3.0 * np.sin(s), cy + 1.5 * np.sin(2 * s)
    for z in (0.02, 0.3, 1.0, 2.0):
        pts = np.column_stack([x, y, np.full_like(x, z)])
        assert w.obstacle_distance(pts).min() > 0.297 + 0.2
    # the declared free rectangle x[10,18] y[1.5,6] has no geometry at all below the ceiling
    gx, gy = np.meshgrid(np.linspace(10, 18, 33), np.linspace(1.5, 6.0, 19))
    pts = np.column_stack([gx.ravel(), gy.ravel(), np.full(gx.size, 1.0)])
    assert w.obstacle_distance(pts).min() > 1.0 - 1e-3  # nearest: 1 m
    # doorways are >= 0.9 m wide (cast across each gap at mid height)
    for door_x, door_y in [(3.0, 7.5), (9.5, 7.5), (14.0, 7.5), (2.0, 4.5), (6.0, 4.5)]:
        o = np.array([[door_x, door_y, 1.0]] * 2)
        h = w.cast(o, np.array([[1.0, 0, 0], [-1.0, 0, 0]]))
        assert h.distance.sum() >= 0.9, (door_x, door_y)
        # and the robot passes: nothing blocks the doorway's axis
        h = w.cast(np.array([[door_x, door_y - 1.0, 0.3]]), np.array([[0, 1.0, 0]]))
        assert h.distance[0] > 2.0
    # low-friction patch is its own floor piece
    h, got = _cast1(w, (16.8, 3.75, 1.0), (0, 0, -1))
    assert got == "floor_wet" and w.material_of(h.material_id[0]).friction == pytest.approx(0.2)
    h, got = _cast1(w, (14.0, 3.75, 1.0), (0, 0, -1))
    assert got == "floor_main" and w.material_of(h.material_id[0]).friction >= 0.6
    h, got = _cast1(w, (16.0, 5.0, 1.0), (0, 1, 0))
    assert got == "glass_partition" and h.distance[0] == pytest.approx(2.45, abs=1e-4)
    h, got = _cast1(w, (14.0, 3.75, 1.0), (0, 0, 1))
    assert got == "ceiling"
    roofs = [m.name for m in w.spec.meshes if m.roof]
    assert roofs == ["ceiling"] and not w.entities[w.entity_id("ceiling")].obstacle
    mats = {w.spec.materials[m.material].sonar.surface for m in w.spec.meshes}
    assert mats == {"specular", "diffuse"}
    # coloured landmarks at camera height, distinct colours, touching a wall
    colors = [tuple(lm.color) for lm in w.landmarks]
    assert len(colors) >= 6 and len(set(colors)) == len(colors)
    for lm in w.landmarks:
        assert 0.08 <= lm.radius_m <= 0.1 and 0.3 <= lm.position[2] <= 1.0
    assert len([b for b in w.beacons if b.kind == "ultrasonic_range"]) >= 8
    assert all(b.position[2] > 2.3 for b in w.beacons)


def test_campus_layout(worlds):
    w = worlds["campus"]
    assert not w.spec.indoor
    g = w.spec.geodetic_origin
    assert (g.lat_deg, g.lon_deg, g.alt_m) == (48.15, 11.57, 520.0)
    # open sky over the start; a building roof at its height
    h, got = _cast1(w, (0, 0, 1.0), (0, 0, 1))
    assert got is None and not h.hit[0]
    heights = {"bldg_a": 40, "bldg_b": 60, "bldg_c": 20, "bldg_d": 30, "tower_e": 50}
    centres = {"bldg_a": (-37.5, 35), "bldg_b": (27.5, 35), "bldg_c": (-35, -32.5), "bldg_d": (37.5, -37.5),
               "tower_e": (-2.5, 47.5)}
    for b, hgt in heights.items():
        h, got = _cast1(w, (*centres[b], 100.0), (0, 0, -1))
        assert got == b and h.distance[0] == pytest.approx(100.0 - hgt, abs=1e-3)
    h, got = _cast1(w, (23, 0, 1.0), (0, 1, 0))
    assert got == "steel_hall" and h.distance[0] == pytest.approx(6.0, abs=1e-4)
    (md,) = w.spec.magnetic_disturbances
    assert math.dist(md.center, (23.0, 3.0)) < 1e-9 and md.radius_m > 0
    poles = [lm for lm in w.landmarks if lm.shape == "cylinder"]
    assert len(poles) >= 6
    for p in poles:
        assert 0.1 <= p.radius_m <= 0.15 and 3.0 <= p.height_m <= 4.0
        assert p.position[2] == pytest.approx(p.height_m / 2)
    assert len(w.beacons) >= 3 and all(b.kind == "optical_bearing" for b in w.beacons)
    # no building (only poles) within 15 m of the start
    pts = np.array([[x, y, 5.0] for x in np.linspace(-15, 15, 13) for y in np.linspace(-15, 15, 13)])
    assert w.obstacle_distance(pts).min() > 0.0
    span = w.bounds[1] - w.bounds[0]
    assert span[0] >= 119 and span[1] >= 119


# ------------------------------------------------------------------------------ bad world files
def _calibration_dict() -> dict:
    """The calibration world's yaml as a dict with absolute mesh paths (loads from anywhere)."""
    path = WORLDS_DIR / "calibration" / "world.yaml"
    data = yaml.safe_load(path.read_text())
    for m in data["meshes"]:
        m["file"] = str((path.parent / m["file"]).resolve())
    return data


def _write(tmp: Path, data, name="world.yaml") -> Path:
    p = tmp / name
    p.write_text(data if isinstance(data, str) else yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return p


def _expect(path: Path, field_prefix: str, words: str = "") -> ConfigError:
    with pytest.raises(ConfigError) as ei:
        World.load(path)
    err = ei.value
    assert err.file == str(path), err.line()
    assert err.field.startswith(field_prefix), err.line()
    assert words.lower() in err.message.lower(), err.line()
    assert str(path) in err.line() and field_prefix in err.line()
    return err


def test_valid_copy_loads(tmp_path):
    w = World.load(_write(tmp_path, _calibration_dict()))
    assert w.name == "calibration" and len(w.entities) == 17


def test_missing_mesh_file(tmp_path):
    d = _calibration_dict()
    d["meshes"][3]["file"] = str(tmp_path / "nope.ply")
    _expect(_write(tmp_path, d), "meshes[3].file", "not found")


def test_relative_mesh_file_is_resolved_next_to_the_world_file(tmp_path):
    d = _calibration_dict()
    d["meshes"][0]["file"] = "floor_missing.ply"
    err = _expect(_write(tmp_path, d), "meshes[0].file", "not found")
    assert str(tmp_path) in err.message


@pytest.mark.parametrize("content, suffix", [
    ("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
     "element face 0\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n", ".ply"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\n", ".obj"),
    ("", ".obj"),
    ("solid empty\nendsolid empty\n", ".stl"),
    ("this is not a mesh", ".glb"),
])
def test_mesh_without_faces(tmp_path, content, suffix):
    (tmp_path / f"bad{suffix}").write_text(content)
    d = _calibration_dict()
    d["meshes"][1]["file"] = str(tmp_path / f"bad{suffix}")
    _expect(_write(tmp_path, d), "meshes[1].file")


def test_unknown_material(tmp_path):
    d = _calibration_dict()
    d["meshes"][2]["material"] = "unobtainium"
    _expect(_write(tmp_path, d), "meshes[2].material", "unknown material")


@pytest.mark.parametrize("where, field", [
    (lambda d: d.__setitem__("gravity", 9.81), "gravity"),
    (lambda d: d["materials"]["glass"].__setitem__("colour", [1, 0, 0]), "materials.glass.colour"),
    (lambda d: d["meshes"][0]["pose"].__setitem__("rpy", [0, 0, 0]), "meshes[0].pose.rpy"),
    (lambda d: d["landmarks"][1].__setitem__("radius", 0.2), "landmarks[1].radius"),
])
def test_unknown_key(tmp_path, where, field):
    d = _calibration_dict()
    where(d)
    _expect(_write(tmp_path, d), field, "unknown key")


@pytest.mark.parametrize("where, field", [
    (lambda d: d.__setitem__("temperature_K", float("nan")), "temperature_K"),
    (lambda d: d["landmarks"][0].__setitem__("position", [float("nan"), 0.0, 0.5]), "landmarks[0].position[0]"),
    (lambda d: d["meshes"][4]["pose"].__setitem__("xyz", [0.0, float("inf"), 0.0]), "meshes[4].pose.xyz[1]"),
    (lambda d: d["materials"]["wood"].__setitem__("friction", float("nan")), "materials.wood.friction"),
])
def test_nan_and_inf(tmp_path, where, field):
    d = _calibration_dict()
    where(d)
    _expect(_write(tmp_path, d), field, "finite")


@pytest.mark.parametrize("where, field", [
    (lambda d: d["meshes"][0].__setitem__("obstacle", "sometimes"), "meshes[0].obstacle"),
    (lambda d: d.__setitem__("start_pose", "centre"), "start_pose"),
    (lambda d: d.__setitem__("meshes", 5), "meshes"),
    (lambda d: d.__setitem__("temperature_K", "warm"), "temperature_K"),
    (lambda d: d["beacons"][0].__setitem__("kind", "radio"), "beacons[0].kind"),
    (lambda d: d["materials"]["glass"]["sonar"].__setitem__("critical_angle_deg", 120), "materials.glass.sonar"),
    (lambda d: d["landmarks"][3].pop("height_m"), "landmarks[3]"),
    (lambda d: d["meshes"][0].__setitem__("scale", -1.0), "meshes[0].scale"),
    (lambda d: d.pop("meshes"), "meshes"),
])
def test_wrong_type_or_range(tmp_path, where, field):
    d = _calibration_dict()
    where(d)
    _expect(_write(tmp_path, d), field)


def test_duplicates_and_broken_files(tmp_path):
    d = _calibration_dict()
    d["meshes"][1]["name"] = d["meshes"][0]["name"]
    _expect(_write(tmp_path, d), "meshes[1].name", "twice")
    d = _calibration_dict()
    d["beacons"][1]["id"] = d["beacons"][0]["id"]
    _expect(_write(tmp_path, d), "beacons", "unique")
    _expect(_write(tmp_path, "name: [unclosed\n"), "", "yaml")
    _expect(_write(tmp_path, "- just\n- a list\n"), "", "mapping")
    with pytest.raises(ConfigError):
        World.load(tmp_path / "does_not_exist.yaml")


# ------------------------------------------------------------------------------ property test
_BASE = _calibration_dict()
_scalars = st.one_of(
    st.none(), st.booleans(), st.integers(-10**6, 10**6),
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(-1e3, 1e3),
    st.text(st.characters(blacklist_categories=("Cs",)), max_size=12),
    st.sampled_from(["", "sphere", "cylinder", "specular", "glass", "/", ".", "..", "a" * 300,
                     "worlds/calibration/world.yaml", "floor.ply", "x" * 300 + ".ply"]),
)
_values = st.one_of(_scalars, st.lists(_scalars, max_size=4),
                    st.dictionaries(st.text(max_size=6), _scalars, max_size=3))


@st.composite
def _mutated(draw):
    data = copy.deepcopy(_BASE)
    for _ in range(draw(st.integers(1, 3))):
        parent, key = None, None
        cur = data
        for _depth in range(draw(st.integers(0, 5))):
            if isinstance(cur, dict) and cur:
                k = draw(st.sampled_from(sorted(cur, key=str)))
            elif isinstance(cur, list) and cur:
                k = draw(st.integers(0, len(cur) - 1))
            else:
                break
            parent, key, cur = cur, k, cur[k]
        op = draw(st.sampled_from(["replace", "delete", "add", "replace"]))
        if op == "add" and isinstance(cur, dict):
            cur[draw(st.text(max_size=8))] = draw(_values)
        elif op == "add" and isinstance(cur, list):
            cur.append(draw(_values) if draw(st.booleans()) or not cur else copy.deepcopy(cur[0]))
        elif op == "delete" and parent is not None:
            del parent[key]
        elif parent is not None:
            parent[key] = draw(_values)
        else:
            data = draw(_values)
    return data


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_mutated())
def test_mutated_world_files_give_a_world_or_a_config_error(data):
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "world.yaml"
        path.write_text(yaml.safe_dump(data, allow_unicode=True), encoding="utf-8")
        try:
            w = World.load(path)
        except ConfigError as err:
            assert err.file == str(path)
            return
        assert isinstance(w, World) and len(w.entities) >= 1
        w.cast(np.zeros((4, 3)), np.eye(3)[[0, 1, 2, 0]])


@pytest.mark.parametrize("where, field", [
    (lambda d: d["meshes"][0].__setitem__("file", "x" * 300 + ".ply"), "meshes[0].file"),
    (lambda d: d["meshes"][0].__setitem__("file", "a\x00b.ply"), "meshes[0].file"),
    (lambda d: d["meshes"][0].__setitem__("file", "/"), "meshes[0].file"),
    (lambda d: d["meshes"][0].__setitem__("file", str(WORLDS_DIR / "build.py")), "meshes[0].file"),
    (lambda d: d["meshes"][0].__setitem__("scale", 1e300), "meshes[0]"),
    (lambda d: d["meshes"][0]["pose"].__setitem__("xyz", [1e300, 0.0, 0.0]), "meshes[0]"),
    (lambda d: d["landmarks"][0].__setitem__("radius_m", 1e300), "landmarks[0]"),
    (lambda d: d["landmarks"][0].__setitem__("radius_m", 1e-320), "landmarks[0]"),
    (lambda d: d["landmarks"][3].__setitem__("height_m", 1e300), "landmarks[3]"),
])
def test_regressions_found_by_fuzzing(tmp_path, where, field):
    """These used to raise OSError or build a scene of NaN/inf vertices."""
    d = _calibration_dict()
    where(d)
    _expect(_write(tmp_path, d), field)


def test_open_plane_has_a_floor_and_no_obstacle():
    w = World.load("open_plane")
    assert [e.obstacle for e in w.entities] == [False]
    assert np.all(np.isinf(w.obstacle_distance([[0.0, 0.0, 0.2], [90.0, -90.0, 0.2]])))
    down = w.cast([[50.0, -70.0, 1.0]], [[0.0, 0.0, -1.0]])
    assert down.distance[0] == pytest.approx(1.0, abs=1e-6)
