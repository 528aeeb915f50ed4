"""import-world: SDF worlds and models (written for these tests, every supported element) and ROS
occupancy maps, checked by ray casts against the analytic geometry; bad inputs."""
from __future__ import annotations

import math

import numpy as np
import pytest
import yaml
from PIL import Image

from wmr_sense.cli import main
from wmr_sense.world import World

from conftest import ROOT

ASSETS = ROOT / "tests" / "assets" / "gazebo"
INCH = 0.0254


@pytest.fixture(scope="module")
def room(tmp_path_factory):
    out = tmp_path_factory.mktemp("iw") / "room"
    mp = pytest.MonkeyPatch()
    mp.setenv("GAZEBO_MODEL_PATH", str(ASSETS / "models"))
    try:
        assert main(["import-world", str(ASSETS / "worlds" / "test_room.world"), "--out", str(out)]) == 0
    finally:
        mp.undo()
    return out


# (origin, direction, expected distance, entity name): closed forms from the SDF's numbers
CASTS = [
    ((0, 1, 0.5), (1, 0, 0), 2.0 - 0.3, "pillars_base_pillar_a"),           # link (1,0,0) + visual (1,1,1), r 0.3
    ((0, -2, 0.5), (-1, 0, 0), 2.0 - 0.25, "pillars_base_ball"),           # relative_to frame corner (-2,-2,0)
    ((0, 2.5, 0.4), (-1, 0, 0), 3.0 - 0.15, "furniture_shelf_board_v"),    # nested model turned 90 deg
    ((0, 0, 1.0), (0, 1, 0), 3.0 - 2 * INCH, "wall_north_link_visual"),    # include, COLLADA in inches
    ((0, 0, 1.0), (1, 0, 0), 3.0 - 2 * INCH, "wall_east_link_visual"),     # include, pose in degrees
    ((0, -3, 0.1), (1, 0, 0), 1.0 - 0.1, "marker_l_v"),                     # quaternion pose: 0.6 m along y
    ((0, -4, 0.3), (0, -1, 0), 1.5 - 2 * INCH, "low_wall_l_v"),             # relative mesh path, <scale>
    ((0, -4, 0.6), (0, -1, 0), None, None),                                # above the 0.508 m scaled wall
    ((5, 5, 1.0), (0, 0, -1), 1.0, "ground_plane_link_visual"),            # model:// include of the ground
    ((4, 3, 0.2), (0, 1, 0), 1.0 - 0.2, "cart_body_v"),                     # not static: at its initial pose
]


@pytest.mark.parametrize("origin,direction,expect,name", CASTS)
def test_imported_sdf_casts_match_the_analytic_geometry(room, origin, direction, expect, name):
    w = World.load(room / "world.yaml")
    h = w.cast([origin], [direction], max_range=20.0)
    if expect is None:
        dist_to_far = h.distance[0]
        assert not h.hit[0] or w.entities[int(h.mesh_id[0])].name != "low_wall_l_v", dist_to_far
        return
    assert h.hit[0] and w.entities[int(h.mesh_id[0])].name == name
    assert h.distance[0] == pytest.approx(expect, abs=1e-3 if "pillar" in name or "ball" in name else 1e-5)


def test_imported_world_fields_and_materials(room):
    data = yaml.safe_load((room / "world.yaml").read_text())
    assert data["name"] == "test_room"
    assert data["geodetic_origin"] == {"lat_deg": 48.15, "lon_deg": 11.57, "alt_m": 520.0}
    mf = data["magnetic_field"]
    assert mf["declination_deg"] == pytest.approx(0.0) and mf["inclination_deg"] == pytest.approx(60.0, abs=1e-3)
    assert mf["strength_uT"] == pytest.approx(48.0, abs=1e-2)
    by_name = {m["name"]: m for m in data["meshes"]}
    mats = data["materials"]
    ground = by_name["ground_plane_link_visual"]
    assert ground["obstacle"] is False and mats[ground["material"]]["color"] == [0.7, 0.7, 0.7]   # Gazebo/Grey
    glass = mats[by_name["marker_l_v"]["material"]]
    assert glass["sonar"] == {"surface": "specular", "critical_angle_deg": 12.0} and glass["laser"]["reflectivity"] == 0.05
    shelf = mats[by_name["furniture_shelf_board_v"]["material"]]
    assert shelf["sonar"]["surface"] == "specular" and shelf["laser"]["reflectivity"] == pytest.approx(0.1)
    pillar = mats[by_name["pillars_base_pillar_a"]["material"]]
    assert pillar["color"] == [0.5, 0.35, 0.2] and pillar["ir"]["reflectance"] == pytest.approx((0.5 + 0.35 + 0.2) / 3, abs=1e-4)
    # the two includes share one copied mesh file; the relative path is the same file
    assert by_name["wall_north_link_visual"]["file"] == by_name["wall_east_link_visual"]["file"] == "meshes/wall.dae"
    assert sorted(p.name for p in (room / "meshes").iterdir()) == ["wall.dae"]
    assert by_name["low_wall_l_v"]["scale"] == [1.0, 1.0, 0.25]
    # a mesh visual without <material> takes the mesh file's own colour (the COLLADA lambert diffuse)
    assert by_name["low_wall_l_v"]["material"] == by_name["wall_north_link_visual"]["material"]


def test_obj_mesh_visual_takes_its_mtl_colour(tmp_path):
    from interop_assets import write_obj_with_mtl

    write_obj_with_mtl(tmp_path, "crate", kd=(0.2, 0.4, 0.6))
    src = tmp_path / "crate.sdf"
    src.write_text('<sdf version="1.6"><model name="m"><static>true</static><link name="l"><visual name="v">'
                   '<geometry><mesh><uri>crate.obj</uri></mesh></geometry></visual></link></model></sdf>')
    out = tmp_path / "w"
    assert main(["import-world", str(src), "--out", str(out)]) == 0
    data = yaml.safe_load((out / "world.yaml").read_text())
    (mat,) = data["materials"].values()
    assert mat["color"] == pytest.approx([0.2, 0.4, 0.6], abs=1e-3)
    assert sorted(p.name for p in (out / "meshes").iterdir()) == ["crate.mtl", "crate.obj"]


def test_unsupported_elements_are_listed_once_each(room, tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("GAZEBO_MODEL_PATH", str(ASSETS / "models"))
    assert main(["import-world", str(ASSETS / "worlds" / "test_room.world"), "--out", str(tmp_path / "w")]) == 0
    lines = capsys.readouterr().out.splitlines()
    listed = [ln for ln in lines if ln.startswith(("not imported:", "note:"))]
    for what in ("<capsule> x1", "<light> x1", "<plugin> x1", "<joint> x1", "<sensor> x1", "<physics> x1"):
        assert sum(what in ln for ln in listed) == 1, what
    assert sum("not static" in ln for ln in listed) == 1
    assert "  " + str(tmp_path / "w" / "world.yaml") in lines          # every file written is listed


def test_import_world_shows_its_phase_unless_quiet(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("GAZEBO_MODEL_PATH", str(ASSETS / "models"))
    src = str(ASSETS / "worlds" / "test_room.world")
    assert main(["import-world", src, "--out", str(tmp_path / "w")]) == 0
    assert capsys.readouterr().err.startswith("import-world: importing test_room.world ")
    assert main(["import-world", src, "--out", str(tmp_path / "w"), "--quiet"]) == 0
    assert capsys.readouterr().err == ""


@pytest.mark.parametrize("version", ["1.4", "1.5", "1.6", "1.7", "1.8", "1.9"])
def test_every_sdf_version_and_collision_geometry(tmp_path, version):
    """A model file of each version; --geometry collision takes the collision box, not the visual."""
    src = tmp_path / "box.sdf"
    src.write_text(f"""<?xml version="1.0"?><sdf version="{version}"><model name="m"><static>true</static>
      <pose>1 0 0 0 0 0</pose>
      <link name="l"><pose>1 0 0.5 0 0 0</pose>
        <collision name="c"><geometry><box><size>1 1 1</size></box></geometry></collision>
        <visual name="v"><geometry><box><size>0.5 0.5 0.5</size></box></geometry></visual>
      </link></model></sdf>""")
    for geometry, half in (("visual", 0.25), ("collision", 0.5)):
        out = tmp_path / geometry
        assert main(["import-world", str(src), "--out", str(out), "--geometry", geometry]) == 0
        w = World.load(out / "world.yaml")
        h = w.cast([[0, 0, 0.5]], [[1, 0, 0]])
        assert h.distance[0] == pytest.approx(2.0 - half, abs=1e-5)


def test_model_folder_picks_the_newest_sdf(tmp_path):
    out = tmp_path / "wall"
    assert main(["import-world", str(ASSETS / "models" / "brick_wall"), "--out", str(out)]) == 0
    w = World.load(out / "world.yaml")
    np.testing.assert_allclose(w.bounds, [[-50 * INCH, -2 * INCH, 0.0], [50 * INCH, 2 * INCH, 80 * INCH]], atol=1e-6)


@pytest.mark.parametrize("text,field,match", [
    ('<sdf version="2.0"><model name="m"/></sdf>', "sdf.version", "not supported"),
    ('<sdf version="1.6"><model name="m"', "-", "not valid XML"),
    ('<robot name="r"/>', "-", "not an SDF file"),
    ('<sdf version="1.6"><world name="w"><include><uri>model://nowhere</uri></include></world></sdf>',
     "world.include[model://nowhere]", "cannot find 'model://nowhere'"),
    ('<sdf version="1.6"><model name="m"><link name="l"><visual name="v"><geometry><box><size>1 -1 1</size></box>'
     '</geometry></visual></link></model></sdf>', "sdf.model[m].link[l].visual[v].geometry.box.size", "positive"),
    ('<sdf version="1.7"><model name="m"><link name="l"><visual name="v"><pose relative_to="nope">0 0 0 0 0 0</pose>'
     '<geometry><box><size>1 1 1</size></box></geometry></visual></link></model></sdf>', "sdf.model[m].link[l]",
     "unknown frame 'nope'"),
    ('<sdf version="1.6"><model name="m"><link name="l"><visual name="v"><geometry><heightmap/></geometry></visual>'
     '</link></model></sdf>', "-", "no visual geometry"),
])
def test_bad_sdf_is_one_line_and_writes_nothing(tmp_path, capsys, monkeypatch, text, field, match):
    monkeypatch.delenv("GAZEBO_MODEL_PATH", raising=False)
    monkeypatch.delenv("GZ_SIM_RESOURCE_PATH", raising=False)
    src = tmp_path / "bad.sdf"
    src.write_text(text)
    assert main(["import-world", str(src), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"error: {src}:{field}:") and match in err[0], err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.sdf"]


# ---------------------------------------------------------------------------- occupancy maps
def _write_map(folder, negate=0, yaw=0.0):
    """A 40 x 30 cell map at 0.05 m: a border wall one cell thick and a 4 x 6 cell block whose
    lower-left corner is cell column 10, row-from-the-bottom 8."""
    h, w = 30, 40
    occ = np.zeros((h, w), bool)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = True
    occ[h - 8 - 6:h - 8, 10:14] = True                    # rows from the top
    img = np.where(occ, 0, 254).astype(np.uint8)
    if negate:
        img = 255 - img
    Image.fromarray(img).save(folder / "map.pgm")
    (folder / "map.yaml").write_text(f"image: map.pgm\nresolution: 0.05\norigin: [-1.0, -0.5, {yaw}]\n"
                                     f"negate: {negate}\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
    return folder / "map.yaml"


@pytest.mark.parametrize("negate,yaw", [(0, 0.0), (1, 0.0), (0, 0.5)])
def test_occupancy_map_walls_match_the_cells(tmp_path, negate, yaw):
    src = _write_map(tmp_path, negate, yaw)
    out = tmp_path / "w"
    assert main(["import-world", str(src), "--out", str(out), "--wall-height", "2.0"]) == 0
    w = World.load(out / "world.yaml")
    c, s = math.cos(yaw), math.sin(yaw)

    def to_world(x, y):                                   # map frame -> world
        return (-1.0 + c * x - s * y, -0.5 + s * x + c * y)

    # from inside the map (map frame (0.3, 0.6)) along map +x: the block's west face at x = 10 cells
    ox, oy = to_world(0.3, 0.6)
    h = w.cast([[ox, oy, 1.0]], [[c, s, 0.0]])
    assert h.distance[0] == pytest.approx(10 * 0.05 - 0.3, abs=1e-5)
    # along map -y: the border's inner face at y = 1 cell
    h = w.cast([[ox, oy, 1.0]], [[s, -c, 0.0]])
    assert h.distance[0] == pytest.approx(0.6 - 0.05, abs=1e-5)
    # over the walls (z 2.0) nothing but down to the floor
    h = w.cast([[ox, oy, 2.5]], [[c, s, 0.0]])
    assert not h.hit[0]
    h = w.cast([[ox, oy, 1.0]], [[0, 0, -1.0]])
    assert h.distance[0] == pytest.approx(1.0, abs=1e-6) and not w.entities[int(h.mesh_id[0])].obstacle


def test_rectangles_cover_the_mask_exactly():
    from wmr_sense.interop.occupancy_map import rectangles

    rng = np.random.default_rng(1)
    mask = rng.random((25, 31)) < 0.3
    cover = np.zeros(mask.shape, int)
    for r0, r1, c0, c1 in rectangles(mask):
        cover[r0:r1, c0:c1] += 1
    np.testing.assert_array_equal(cover, mask.astype(int))


def test_bad_map_inputs(tmp_path, capsys):
    (tmp_path / "map.yaml").write_text("image: missing.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n")
    assert main(["import-world", str(tmp_path / "map.yaml"), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"error: {tmp_path / 'map.yaml'}:image:") and "not found" in err
    (tmp_path / "map.yaml").write_text("image: m.pgm\nresolution: -1\norigin: [0, 0, 0]\n")
    assert main(["import-world", str(tmp_path / "map.yaml"), "--out", str(tmp_path / "o")]) == 2
    assert ":resolution:" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()
