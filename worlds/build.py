#!/usr/bin/env python
"""Rebuild the mesh assets and ``world.yaml`` of the shipped worlds from trimesh primitives.

    python worlds/build.py            # all worlds
    python worlds/build.py office     # one world
    python worlds/build.py --docs     # also redraw docs/img/world_<name>.png

Every mesh is written in its own local frame (centred at the origin) and placed by the ``pose``
(and sometimes ``scale``) of its entry in ``world.yaml``, so the loader's pose/scale path is used.
Most assets are binary PLY; the calibration world also ships one OBJ (pillar), one STL (metal
cabinet) and one GLB (glass panel), and the campus one GLB (steel hall), to exercise the loaders.
The exact geometry is documented in the comment block at the top of each ``world.yaml``; the
generated files are committed so a checkout needs no build.
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import trimesh
import yaml

HERE = Path(__file__).resolve().parent


# ---------------------------------------------------------------------------- helpers
def box(ex: float, ey: float, ez: float) -> trimesh.Trimesh:
    """A box of the given extents centred at the origin (12 triangles)."""
    return trimesh.creation.box(extents=(ex, ey, ez))


def boxes_union(spans: list[tuple[tuple[float, float], tuple[float, float], tuple[float, float]]],
                centre: tuple[float, float, float]) -> trimesh.Trimesh:
    """Several axis-aligned boxes given by world spans, merged into one mesh local to ``centre``."""
    parts = []
    for (x0, x1), (y0, y1), (z0, z1) in spans:
        b = box(x1 - x0, y1 - y0, z1 - z0)
        b.apply_translation(((x0 + x1) / 2 - centre[0], (y0 + y1) / 2 - centre[1], (z0 + z1) / 2 - centre[2]))
        parts.append(b)
    return trimesh.util.concatenate(parts)


def span_box(name, xs, ys, zs, material, fname=None, **extra):
    """(mesh entry, asset) for an axis-aligned box spanning xs x ys x zs (world metres)."""
    c = ((xs[0] + xs[1]) / 2, (ys[0] + ys[1]) / 2, (zs[0] + zs[1]) / 2)
    mesh = box(xs[1] - xs[0], ys[1] - ys[0], zs[1] - zs[0])
    fname = fname or f"{name}.ply"
    entry = {"name": name, "file": fname, "pose": {"xyz": _r(c)}, "material": material, **extra}
    return entry, (fname, mesh)


def scaled_unit_box(name, xs, ys, zs, material, **extra):
    """A box placed by scaling the shared ``unit_box.ply`` (1 m cube)."""
    c = ((xs[0] + xs[1]) / 2, (ys[0] + ys[1]) / 2, (zs[0] + zs[1]) / 2)
    scale = (xs[1] - xs[0], ys[1] - ys[0], zs[1] - zs[0])
    entry = {"name": name, "file": "unit_box.ply", "pose": {"xyz": _r(c)}, "scale": _r(scale),
             "material": material, **extra}
    return entry, ("unit_box.ply", box(1.0, 1.0, 1.0))


def _r(v):
    """Round floats for a readable YAML (1e-12 m is far below float32 resolution)."""
    return [float(round(x, 12)) for x in v]


def mat(color, sonar_surface="diffuse", critical_deg=30.0, sonar_refl=0.9, ir_refl=0.7, ir_rough=0.5,
        laser=0.8, friction=0.8):
    return {"color": list(color),
            "sonar": {"surface": sonar_surface, "critical_angle_deg": critical_deg, "reflectivity": sonar_refl},
            "ir": {"reflectance": ir_refl, "roughness": ir_rough},
            "laser": {"reflectivity": laser},
            "friction": friction}


class _Dumper(yaml.SafeDumper):
    pass


def _repr_list(dumper, data):
    flow = all(isinstance(x, (int, float, str, bool)) for x in data) and len(data) <= 4
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flow)


_Dumper.add_representer(list, _repr_list)


def write_world(folder: Path, header: str, spec: dict, assets: dict[str, trimesh.Trimesh]) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    keep = {"world.yaml"}
    for fname, mesh in assets.items():
        ext = fname.rsplit(".", 1)[1]
        path = folder / fname
        if ext == "ply":
            mesh.export(path, file_type="ply", encoding="binary")
        elif ext == "stl":
            mesh.export(path, file_type="stl")
        elif ext == "obj":
            mesh.export(path, file_type="obj", include_normals=False, include_texture=False)
        elif ext == "glb":
            trimesh.Scene(mesh).export(path, file_type="glb")
        else:
            raise ValueError(fname)
        keep.add(fname)
    for stale in folder.iterdir():       # remove assets of an older build
        if stale.is_file() and stale.name not in keep and stale.suffix in {".ply", ".stl", ".obj", ".glb"}:
            stale.unlink()
    text = "\n".join("# " + line if line else "#" for line in header.strip("\n").splitlines())
    body = yaml.dump(spec, Dumper=_Dumper, sort_keys=False, width=110, allow_unicode=True)
    (folder / "world.yaml").write_text(text + "\n\n" + body, encoding="utf-8")
    ntri = sum(len(m.faces) for m in assets.values())
    size = sum((folder / f).stat().st_size for f in keep)
    print(f"{folder.name}: {len(spec['meshes'])} meshes, {len(assets)} asset files, "
          f"{ntri} asset triangles, {size / 1024:.0f} KiB")


def collect(entries_assets):
    meshes, assets = [], {}
    for entry, (fname, mesh) in entries_assets:
        meshes.append(entry)
        assets[fname] = mesh
    return meshes, assets


# ---------------------------------------------------------------------------- calibration
CAL_HEADER = """
calibration — a 10 m x 8 m test room with exactly known geometry (generated by worlds/build.py).

Frame: origin at the room centre on the floor, x east, y north, z up.  All spans in metres.
Interior (free air) x in [-5, 5], y in [-4, 4], z in [0, 2.5].
  floor        top face z = 0.0         (box x[-5.2,5.2] y[-4.2,4.2] z[-0.05,0])   obstacle: false
  ceiling      bottom face z = 2.5      (box z[2.5,2.55])                           roof: true, obstacle: false
  wall_east    plane x = 5.0            (box x[5.0,5.2]  y[-4.2,4.2] z[0,2.5])      wall_matte
  wall_west    plane x = -5.0           (box x[-5.2,-5.0])                          wall_matte
  wall_north   plane y = 4.0            (box y[4.0,4.2]  x[-5.2,5.2] z[0,2.5])      wall_matte
  wall_south   plane y = -4.0           (box y[-4.2,-4.0])                          wall_matte
  90-degree inside corners at (+-5, +-4), e.g. corner NE (5, 4) between wall_east and wall_north.
  oblique_wall front face: the plane through (3.5, -2.0) with unit normal (-cos30, sin30, 0)
               = (-0.866025, 0.5, 0), i.e. -0.866025 x + 0.5 y = -4.031089; 1.6 m long (ends
               (3.9, -1.307180) and (3.1, -2.692820)), 0.1 m thick behind it, z[0,2.5]; wall_matte.
               A ray from (x0, -2, z) along +x hits it at x = 3.5 with 30 deg incidence.
  glass_panel  box x[-3.5,-1.5] y[3.0,3.02] z[0,2.0]; its room-side face is y = 3.0   glass (GLB)
  metal_cabinet box x[3.2,3.8] y[2.6,3.2] z[0,1.2]                                  metal_polished (STL)
  dark_box     box x[-3.8,-3.2] y[-3.2,-2.6] z[0,0.8]                               dark_absorber
  ir_target    box x[0.5,1.5] y[-3.05,-3.0] z[0,0.6]; its room-side face is y = -3.0  ir_white
  pillar       cylinder axis (-2.5, -1.5), radius 0.25 (64 facets), z[0,2.5]       wood (OBJ)
Landmarks (spheres: icosphere, subdivision 3; cylinders: 48 facets; z[cz-h/2, cz+h/2]):
  lm_red    sphere   (4.9, 1.5, 0.5)    r 0.1   (touches wall_east)
  lm_green  sphere   (-1.5, 3.9, 0.8)   r 0.1   (touches wall_north)
  lm_blue   sphere   (-4.9, -1.0, 0.3)  r 0.1   (touches wall_west)
  lm_yellow cylinder (2.0, -1.5, 0.5)   r 0.1, h 1.0 (z 0..1)
  lm_cyan   cylinder (-1.5, 1.5, 0.5)   r 0.1, h 1.0 (z 0..1)
Beacons: ultrasonic 0..3 at (+-4.9, +-3.9, 2.45) (ceiling corners, CCW from NE);
         optical 10 (4.98, -1.0, 1.5), 11 (-4.98, 2.0, 1.5), 12 (0.0, 3.98, 1.5).
start_pose (0, 0, 0 deg): nearest geometry > 2 m away; the four axis rays from the centre
(+x, -x, +y, -y at any height 0..2.5) reach the walls unobstructed (5.0, 5.0, 4.0, 4.0 m).
"""


def build_calibration():
    H = 2.5
    cos30, sin30 = math.cos(math.radians(30.0)), math.sin(math.radians(30.0))
    materials = {
        "wall_matte": mat((0.85, 0.85, 0.80), "diffuse", 90.0, 0.9, 0.7, 0.8, 0.8, 0.8),
        "floor_vinyl": mat((0.45, 0.45, 0.45), "diffuse", 90.0, 0.8, 0.5, 0.6, 0.6, 0.8),
        "ceiling_white": mat((0.95, 0.95, 0.95), "diffuse", 90.0, 0.9, 0.8, 0.8, 0.85, 0.8),
        "glass": mat((0.60, 0.80, 0.85), "specular", 12.0, 0.95, 0.1, 0.05, 0.05, 0.5),
        "metal_polished": mat((0.75, 0.75, 0.78), "specular", 10.0, 0.98, 0.9, 0.05, 0.6, 0.4),
        "dark_absorber": mat((0.05, 0.05, 0.05), "diffuse", 90.0, 0.5, 0.03, 0.9, 0.02, 0.8),
        "ir_white": mat((0.98, 0.98, 0.98), "diffuse", 90.0, 0.9, 0.95, 0.9, 0.95, 0.8),
        "wood": mat((0.55, 0.35, 0.20), "diffuse", 90.0, 0.85, 0.5, 0.7, 0.6, 0.7),
    }
    ea = []
    floor = span_box("floor", (-5.2, 5.2), (-4.2, 4.2), (-0.05, 0.0), "floor_vinyl", obstacle=False)
    ea.append(floor)
    ea.append(span_box("ceiling", (-5.2, 5.2), (-4.2, 4.2), (H, H + 0.05), "ceiling_white",
                       obstacle=False, roof=True))
    # east and west walls share one asset, north and south another (placed by pose)
    ew = box(0.2, 8.4, H)
    ns = box(10.4, 0.2, H)
    ea.append(({"name": "wall_east", "file": "wall_ew.ply", "pose": {"xyz": [5.1, 0.0, H / 2]},
                "material": "wall_matte"}, ("wall_ew.ply", ew)))
    ea.append(({"name": "wall_west", "file": "wall_ew.ply", "pose": {"xyz": [-5.1, 0.0, H / 2]},
                "material": "wall_matte"}, ("wall_ew.ply", ew)))
    ea.append(({"name": "wall_north", "file": "wall_ns.ply", "pose": {"xyz": [0.0, 4.1, H / 2]},
                "material": "wall_matte"}, ("wall_ns.ply", ns)))
    ea.append(({"name": "wall_south", "file": "wall_ns.ply", "pose": {"xyz": [0.0, -4.1, H / 2]},
                "material": "wall_matte"}, ("wall_ns.ply", ns)))
    # oblique wall: local box (0.1 thick along local x, 1.6 long along local y), yaw -30 deg, so the
    # local -x face has world normal (-cos30, sin30); its centre is 0.05 m behind the front point.
    front = np.array([3.5, -2.0])
    n = np.array([-cos30, sin30])
    c = front - 0.05 * n
    ea.append(({"name": "oblique_wall", "file": "oblique_wall.ply",
                "pose": {"xyz": _r((c[0], c[1], H / 2)), "rpy_deg": [0.0, 0.0, -30.0]},
                "material": "wall_matte"}, ("oblique_wall.ply", box(0.1, 1.6, H))))
    ea.append(span_box("glass_panel", (-3.5, -1.5), (3.0, 3.02), (0.0, 2.0), "glass", fname="glass_panel.glb"))
    ea.append(span_box("metal_cabinet", (3.2, 3.8), (2.6, 3.2), (0.0, 1.2), "metal_polished",
                       fname="metal_cabinet.stl"))
    ea.append(span_box("dark_box", (-3.8, -3.2), (-3.2, -2.6), (0.0, 0.8), "dark_absorber"))
    ea.append(span_box("ir_target", (0.5, 1.5), (-3.05, -3.0), (0.0, 0.6), "ir_white"))
    pillar = trimesh.creation.cylinder(radius=0.25, height=H, sections=64)
    ea.append(({"name": "pillar", "file": "pillar.obj", "pose": {"xyz": [-2.5, -1.5, H / 2]},
                "material": "wood"}, ("pillar.obj", pillar)))
    meshes, assets = collect(ea)
    spec = {
        "name": "calibration",
        "description": "10 m x 8 m room with exactly known planes, an oblique wall, glass, metal, "
                       "dark and white targets, landmarks and beacons",
        "temperature_K": 293.15,
        "indoor": True,
        "geodetic_origin": {"lat_deg": 48.15, "lon_deg": 11.57, "alt_m": 520.0},
        "magnetic_field": {"declination_deg": 3.5, "inclination_deg": 64.0, "strength_uT": 48.5},
        "start_pose": [0.0, 0.0, 0.0],
        "materials": materials,
        "meshes": meshes,
        "landmarks": [
            {"name": "lm_red", "shape": "sphere", "position": [4.9, 1.5, 0.5], "radius_m": 0.1, "color": [1.0, 0.0, 0.0]},
            {"name": "lm_green", "shape": "sphere", "position": [-1.5, 3.9, 0.8], "radius_m": 0.1, "color": [0.0, 1.0, 0.0]},
            {"name": "lm_blue", "shape": "sphere", "position": [-4.9, -1.0, 0.3], "radius_m": 0.1, "color": [0.0, 0.0, 1.0]},
            {"name": "lm_yellow", "shape": "cylinder", "position": [2.0, -1.5, 0.5], "radius_m": 0.1,
             "height_m": 1.0, "color": [1.0, 1.0, 0.0]},
            {"name": "lm_cyan", "shape": "cylinder", "position": [-1.5, 1.5, 0.5], "radius_m": 0.1,
             "height_m": 1.0, "color": [0.0, 1.0, 1.0]},
        ],
        "beacons": [
            {"id": 0, "kind": "ultrasonic_range", "position": [4.9, 3.9, 2.45]},
            {"id": 1, "kind": "ultrasonic_range", "position": [-4.9, 3.9, 2.45]},
            {"id": 2, "kind": "ultrasonic_range", "position": [-4.9, -3.9, 2.45]},
            {"id": 3, "kind": "ultrasonic_range", "position": [4.9, -3.9, 2.45]},
            {"id": 10, "kind": "optical_bearing", "position": [4.98, -1.0, 1.5]},
            {"id": 11, "kind": "optical_bearing", "position": [-4.98, 2.0, 1.5]},
            {"id": 12, "kind": "optical_bearing", "position": [0.0, 3.98, 1.5]},
        ],
    }
    write_world(HERE / "calibration", CAL_HEADER, spec, assets)


# ---------------------------------------------------------------------------- office
OFFICE_HEADER = """
office — a 20 m x 12 m office floor (generated by worlds/build.py).

Frame: origin at the south-west inner corner on the floor, x east, y north, z up.
Outer walls (0.2 m thick, outside the floor): inner faces x = 0, x = 20, y = 0, y = 12; height 2.6.
Ceiling bottom z = 2.6 (roof: true, obstacle: false).  Floor top z = 0 (obstacle: false).
Interior walls are 0.1 m thick, centred on the lines below, z[0,2.6], wall_paint unless noted:
  y = 7.5 (faces 7.45 / 7.55), x in [0,20]: doorways (gaps) x[2.5,3.5] (room A), x[9,10] (room B),
          x[13.5,14.5] (room C); x[14.5,19.0] is a glass partition (mesh glass_partition, glass).
  x = 6 and x = 13 (faces +-0.05), y in [7.55,12]: between rooms A|B and B|C.
  y = 4.5 (faces 4.45 / 4.55), x in [0,8.05]: doorways x[1.5,2.5] (room D), x[5.5,6.5] (room E).
  x = 4 (faces 3.95 / 4.05), y in [0,4.45]: between rooms D|E.
  x = 8 (faces 7.95 / 8.05), y in [0,4.55]: between room E and the hall.
Spaces: room A x[0,5.95] y[7.55,12]; room B x[6.05,12.95] y[7.55,12]; room C x[13.05,20] y[7.55,12];
        room D x[0,3.95] y[0,4.45]; room E x[4.05,7.95] y[0,4.45];
        corridor x[0,8] y[4.55,7.45], open at x = 8 into the hall x[8.05,20] y[0,7.45].
FREE HALL AREA (no geometry below the ceiling): x[10,18] y[1.5,6.0] (8 m x 4.5 m), centre
  (14.0, 3.75) -- room for a figure-eight of 3 m x 1.5 m half-extents with a 0.455 x 0.381 m robot.
Low-friction floor patch: mesh floor_wet (friction 0.2) x[16.0,17.6] y[3.0,4.5], top z = 0; the
  rest of the floor is mesh floor_main (friction 0.7), also top z = 0 (the two do not overlap).
Furniture: desks (wood, 0.75 m high), cabinets (metal_polished 1.8 m / cabinet_painted 1.2 m),
  a pillar (r 0.2) at (19.3, 6.7) -- see the meshes below (pose xyz = box centre, scale = extents).
Landmarks: spheres r 0.09 on walls, distinct colours:
  lm_red (19.91, 2.0, 0.5), lm_green (19.91, 5.5, 0.8), lm_blue (12.0, 0.09, 0.4),
  lm_yellow (16.0, 0.09, 0.7), lm_magenta (11.5, 7.36, 0.6), lm_cyan (8.14, 2.0, 0.9),
  lm_orange (0.09, 6.0, 0.5), lm_purple (4.0, 7.36, 0.3).
Beacons (ultrasonic, z = 2.5, 0.15 m from the walls): hall 0..3, room A 4..6, B 7..9, C 10..12,
  D 13..15, E 16..18, corridor 19..20.
start_pose (14.0, 3.75, 0 deg): the centre of the free hall area.
"""


def build_office():
    H = 2.6
    materials = {
        "wall_paint": mat((0.90, 0.88, 0.82), "diffuse", 90.0, 0.9, 0.7, 0.8, 0.8, 0.8),
        "floor_linoleum": mat((0.55, 0.50, 0.45), "diffuse", 90.0, 0.8, 0.5, 0.6, 0.6, 0.7),
        "floor_wet": mat((0.40, 0.45, 0.55), "specular", 20.0, 0.9, 0.4, 0.1, 0.4, 0.2),
        "ceiling_white": mat((0.95, 0.95, 0.95), "diffuse", 90.0, 0.9, 0.8, 0.8, 0.85, 0.8),
        "glass": mat((0.60, 0.80, 0.85), "specular", 12.0, 0.95, 0.1, 0.05, 0.05, 0.5),
        "metal_polished": mat((0.75, 0.75, 0.78), "specular", 10.0, 0.98, 0.9, 0.05, 0.6, 0.4),
        "cabinet_painted": mat((0.30, 0.40, 0.55), "diffuse", 90.0, 0.85, 0.6, 0.6, 0.7, 0.6),
        "wood": mat((0.55, 0.35, 0.20), "diffuse", 90.0, 0.85, 0.5, 0.7, 0.6, 0.7),
    }
    ea = []
    # floor: main piece = the floor minus the wet patch (4 boxes), and the wet patch itself
    fz = (-0.05, 0.0)
    X0, X1, Y0, Y1 = -0.2, 20.2, -0.2, 12.2
    px, py = (16.0, 17.6), (3.0, 4.5)
    fc = ((X0 + X1) / 2, (Y0 + Y1) / 2, -0.025)
    floor_main = boxes_union([((X0, px[0]), (Y0, Y1), fz), ((px[1], X1), (Y0, Y1), fz),
                              (px, (Y0, py[0]), fz), (px, (py[1], Y1), fz)], fc)
    ea.append(({"name": "floor_main", "file": "floor_main.ply", "pose": {"xyz": _r(fc)},
                "material": "floor_linoleum", "obstacle": False}, ("floor_main.ply", floor_main)))
    ea.append(span_box("floor_wet", px, py, fz, "floor_wet", obstacle=False))
    ea.append(span_box("ceiling", (X0, X1), (Y0, Y1), (H, H + 0.05), "ceiling_white", obstacle=False, roof=True))
    z = (0.0, H)
    ea.append(span_box("wall_s", (-0.2, 20.2), (-0.2, 0.0), z, "wall_paint"))
    ea.append(span_box("wall_n", (-0.2, 20.2), (12.0, 12.2), z, "wall_paint"))
    ea.append(span_box("wall_w", (-0.2, 0.0), (-0.2, 12.2), z, "wall_paint"))
    ea.append(span_box("wall_e", (20.0, 20.2), (-0.2, 12.2), z, "wall_paint"))
    # y = 7.5 wall with three doorways and the glass partition
    yb = (7.45, 7.55)
    spans = [((0.0, 2.5), yb, z), ((3.5, 9.0), yb, z), ((10.0, 13.5), yb, z), ((19.0, 20.0), yb, z)]
    c = (10.0, 7.5, H / 2)
    ea.append(({"name": "wall_y7p5", "file": "wall_y7p5.ply", "pose": {"xyz": _r(c)}, "material": "wall_paint"},
               ("wall_y7p5.ply", boxes_union(spans, c))))
    ea.append(span_box("glass_partition", (14.5, 19.0), yb, z, "glass"))
    ea.append(span_box("wall_ab", (5.95, 6.05), (7.55, 12.0), z, "wall_paint"))
    ea.append(span_box("wall_bc", (12.95, 13.05), (7.55, 12.0), z, "wall_paint"))
    yb = (4.45, 4.55)
    spans = [((0.0, 1.5), yb, z), ((2.5, 5.5), yb, z), ((6.5, 8.05), yb, z)]
    c = (4.0, 4.5, H / 2)
    ea.append(({"name": "wall_y4p5", "file": "wall_y4p5.ply", "pose": {"xyz": _r(c)}, "material": "wall_paint"},
               ("wall_y4p5.ply", boxes_union(spans, c))))
    ea.append(span_box("wall_de", (3.95, 4.05), (0.0, 4.45), z, "wall_paint"))
    ea.append(span_box("wall_e_hall", (7.95, 8.05), (0.0, 4.55), z, "wall_paint"))

    def furn(name, cx, cy, ex, ey, ez, material):
        return scaled_unit_box(name, (cx - ex / 2, cx + ex / 2), (cy - ey / 2, cy + ey / 2), (0.0, ez), material)

    ea += [
        furn("desk_a", 1.5, 11.3, 1.6, 0.8, 0.75, "wood"),
        furn("cabinet_a", 5.6, 9.5, 0.5, 1.2, 1.8, "metal_polished"),
        furn("desk_b1", 8.0, 10.5, 1.6, 0.8, 0.75, "wood"),
        furn("desk_b2", 11.0, 10.5, 1.6, 0.8, 0.75, "wood"),
        furn("cabinet_b", 9.5, 11.7, 1.0, 0.45, 1.2, "cabinet_painted"),
        furn("desk_c", 16.5, 10.5, 1.6, 0.8, 0.75, "wood"),
        furn("cabinet_c", 19.7, 9.0, 0.5, 1.2, 1.8, "metal_polished"),
        furn("desk_d", 2.0, 1.0, 1.6, 0.8, 0.75, "wood"),
        furn("cabinet_d", 0.3, 3.0, 0.45, 1.0, 1.2, "cabinet_painted"),
        furn("desk_e", 6.0, 1.0, 1.6, 0.8, 0.75, "wood"),
        furn("cabinet_e", 7.6, 2.5, 0.5, 1.0, 1.8, "metal_polished"),
        furn("cabinet_hall", 19.2, 0.35, 1.2, 0.5, 1.8, "metal_polished"),
    ]
    pillar = trimesh.creation.cylinder(radius=0.2, height=H, sections=32)
    ea.append(({"name": "pillar_hall", "file": "pillar.ply", "pose": {"xyz": [19.3, 6.7, H / 2]},
                "material": "wall_paint"}, ("pillar.ply", pillar)))
    meshes, assets = collect(ea)
    colors = {"lm_red": (1, 0, 0), "lm_green": (0, 1, 0), "lm_blue": (0, 0, 1), "lm_yellow": (1, 1, 0),
              "lm_magenta": (1, 0, 1), "lm_cyan": (0, 1, 1), "lm_orange": (1, 0.5, 0), "lm_purple": (0.5, 0, 1)}
    pos = {"lm_red": (19.91, 2.0, 0.5), "lm_green": (19.91, 5.5, 0.8), "lm_blue": (12.0, 0.09, 0.4),
           "lm_yellow": (16.0, 0.09, 0.7), "lm_magenta": (11.5, 7.36, 0.6), "lm_cyan": (8.14, 2.0, 0.9),
           "lm_orange": (0.09, 6.0, 0.5), "lm_purple": (4.0, 7.36, 0.3)}
    landmarks = [{"name": k, "shape": "sphere", "position": list(pos[k]), "radius_m": 0.09,
                  "color": [float(x) for x in colors[k]]} for k in colors]
    zb, m = 2.5, 0.15
    corners = [
        # hall
        (8.05 + m, 0.0 + m), (20.0 - m, 0.0 + m), (20.0 - m, 7.45 - m), (8.05 + m, 7.45 - m),
        # room A
        (0.0 + m, 7.55 + m), (5.95 - m, 7.55 + m), (5.95 - m, 12.0 - m),
        # room B
        (6.05 + m, 7.55 + m), (12.95 - m, 12.0 - m), (6.05 + m, 12.0 - m),
        # room C
        (13.05 + m, 12.0 - m), (20.0 - m, 12.0 - m), (20.0 - m, 7.55 + m),
        # room D
        (0.0 + m, 0.0 + m), (3.95 - m, 0.0 + m), (3.95 - m, 4.45 - m),
        # room E
        (4.05 + m, 0.0 + m), (7.95 - m, 0.0 + m), (4.05 + m, 4.45 - m),
        # corridor
        (0.0 + m, 4.55 + m), (0.0 + m, 7.45 - m),
    ]
    beacons = [{"id": i, "kind": "ultrasonic_range", "position": _r((x, y, zb))} for i, (x, y) in enumerate(corners)]
    spec = {
        "name": "office",
        "description": "20 m x 12 m office floor: five rooms, a corridor, an open hall, glass, metal, "
                       "a wet floor patch, wall landmarks and ceiling beacons",
        "temperature_K": 295.15,
        "indoor": True,
        "geodetic_origin": {"lat_deg": 48.15, "lon_deg": 11.57, "alt_m": 520.0},
        "magnetic_field": {"declination_deg": 3.5, "inclination_deg": 64.0, "strength_uT": 48.5},
        "start_pose": [14.0, 3.75, 0.0],
        "materials": materials,
        "meshes": meshes,
        "landmarks": landmarks,
        "beacons": beacons,
    }
    write_world(HERE / "office", OFFICE_HEADER, spec, assets)


# ---------------------------------------------------------------------------- campus
CAMPUS_HEADER = """
campus — an outdoor 120 m x 120 m campus (generated by worlds/build.py).

Frame: local ENU at the geodetic origin (lat 48.15, lon 11.57, alt 520 m): x east, y north, z up.
Ground: box x[-60,60] y[-60,60], top z = 0 (obstacle: false).  No roof: the sky is open.
Buildings (boxes from z = 0, they shadow GPS satellites):
  bldg_a  x[-50,-25] y[20,50]   40 m  concrete
  bldg_b  x[15,40]   y[25,45]   60 m  glass_facade
  bldg_c  x[-45,-25] y[-45,-20] 20 m  brick
  bldg_d  x[25,50]   y[-50,-25] 30 m  concrete
  tower_e x[-10,5]   y[40,55]   50 m  glass_facade
  steel_hall x[18,28] y[6,10] 6 m  steel (GLB)  -- magnetic_disturbance centred (23, 3) r 4 m, 25 deg
Open ground: no building within x[-15,15] y[-15,15] (only poles); start_pose (0, 0, 0 deg).
Poles (cylinder landmarks r 0.12, height 3.5 m, z 0..3.5):
  pole_1 (10, 0), pole_2 (-10, 0), pole_3 (0, 10), pole_4 (0, -10), pole_5 (10, -12),
  pole_6 (-12, 12), pole_7 (8, 15), pole_8 (-20, -5).
Optical beacons (z = 3): 0 (-24.9, 35) on bldg_a, 1 (27, 24.9) on bldg_b, 2 (37, -24.9) on bldg_d,
  3 (-24.9, -30) on bldg_c.
"""


def build_campus():
    materials = {
        "asphalt": mat((0.25, 0.25, 0.27), "diffuse", 90.0, 0.8, 0.1, 0.9, 0.15, 0.9),
        "concrete": mat((0.65, 0.63, 0.60), "diffuse", 90.0, 0.9, 0.5, 0.8, 0.5, 0.8),
        "glass_facade": mat((0.40, 0.60, 0.75), "specular", 12.0, 0.95, 0.1, 0.05, 0.1, 0.5),
        "brick": mat((0.60, 0.25, 0.18), "diffuse", 90.0, 0.85, 0.4, 0.9, 0.4, 0.8),
        "steel": mat((0.55, 0.57, 0.60), "specular", 15.0, 0.98, 0.6, 0.2, 0.5, 0.5),
    }
    ea = [span_box("ground", (-60, 60), (-60, 60), (-0.2, 0.0), "asphalt", obstacle=False)]
    for name, xs, ys, h, m in [("bldg_a", (-50, -25), (20, 50), 40, "concrete"),
                               ("bldg_b", (15, 40), (25, 45), 60, "glass_facade"),
                               ("bldg_c", (-45, -25), (-45, -20), 20, "brick"),
                               ("bldg_d", (25, 50), (-50, -25), 30, "concrete"),
                               ("tower_e", (-10, 5), (40, 55), 50, "glass_facade")]:
        ea.append(span_box(name, xs, ys, (0, h), m))
    ea.append(span_box("steel_hall", (18, 28), (6, 10), (0, 6), "steel", fname="steel_hall.glb"))
    meshes, assets = collect(ea)
    poles = [(10, 0), (-10, 0), (0, 10), (0, -10), (10, -12), (-12, 12), (8, 15), (-20, -5)]
    landmarks = [{"name": f"pole_{i + 1}", "shape": "cylinder", "position": [float(x), float(y), 1.75],
                  "radius_m": 0.12, "height_m": 3.5, "color": [0.9, 0.5, 0.1]} for i, (x, y) in enumerate(poles)]
    spec = {
        "name": "campus",
        "description": "120 m x 120 m outdoor campus: tall buildings shadow GPS, poles, a steel hall "
                       "with a magnetic disturbance, optical beacons",
        "temperature_K": 283.15,
        "indoor": False,
        "geodetic_origin": {"lat_deg": 48.15, "lon_deg": 11.57, "alt_m": 520.0},
        "magnetic_field": {"declination_deg": 3.5, "inclination_deg": 64.0, "strength_uT": 48.5},
        "start_pose": [0.0, 0.0, 0.0],
        "materials": materials,
        "meshes": meshes,
        "landmarks": landmarks,
        "beacons": [
            {"id": 0, "kind": "optical_bearing", "position": [-24.9, 35.0, 3.0]},
            {"id": 1, "kind": "optical_bearing", "position": [27.0, 24.9, 3.0]},
            {"id": 2, "kind": "optical_bearing", "position": [37.0, -24.9, 3.0]},
            {"id": 3, "kind": "optical_bearing", "position": [-24.9, -30.0, 3.0]},
        ],
        "magnetic_disturbances": [{"center": [23.0, 3.0], "radius_m": 4.0, "deflection_deg": 25.0}],
    }
    write_world(HERE / "campus", CAMPUS_HEADER, spec, assets)


OPEN_PLANE_HEADER = """
open_plane -- a flat 200 m x 200 m floor and nothing else (generated by worlds/build.py).

Frame: origin at the centre, x east, y north, z up; the floor top is z = 0 (obstacle: false).
For controller studies in the book's own coordinates: no wall is closer than 100 m to the origin.
"""


def build_open_plane():
    materials = {"floor": mat((0.55, 0.55, 0.52), "diffuse", 90.0, 0.9, 0.6, 0.7, 0.5, 0.8)}
    meshes, assets = collect([span_box("floor", (-100, 100), (-100, 100), (-0.1, 0.0), "floor", obstacle=False)])
    spec = {
        "name": "open_plane",
        "description": "a flat 200 m x 200 m floor with no obstacles, for controller studies in book coordinates",
        "temperature_K": 293.15,
        "indoor": False,
        "start_pose": [0.0, 0.0, 0.0],
        "materials": materials,
        "meshes": meshes,
    }
    write_world(HERE / "open_plane", OPEN_PLANE_HEADER, spec, assets)


def draw_maps(names) -> None:
    """Top-down PNGs (docs/img/world_<name>.png) from World.section at robot height."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection

    sys.path.insert(0, str(HERE.parent))
    from wmr_sense.world import World

    out = HERE.parent / "docs" / "img"
    out.mkdir(parents=True, exist_ok=True)
    for name in names:
        w = World.load(name)
        z = 0.3 if w.spec.indoor else 1.0
        segs = w.section(z)
        fig, ax = plt.subplots(figsize=(8, 6) if name != "campus" else (7, 7), dpi=110)
        ax.add_collection(LineCollection(segs, colors="k", linewidths=0.9))
        for lm in w.landmarks:
            ax.plot(lm.position[0], lm.position[1], "o", ms=5 if lm.shape == "sphere" else 4,
                    mfc=lm.color, mec="k", mew=0.5)
        for b in w.beacons:
            ax.plot(b.position[0], b.position[1], "^" if b.kind == "ultrasonic_range" else "s",
                    ms=5, mfc="none", mec="tab:blue" if b.kind == "ultrasonic_range" else "tab:purple")
        for md in w.spec.magnetic_disturbances:
            ax.add_patch(plt.Circle(md.center, md.radius_m, color="tab:red", alpha=0.2))
        for i, m in enumerate(w.spec.meshes):
            if w.spec.materials[m.material].friction < 0.5 and not m.obstacle:
                (x0, y0, _), (x1, y1, _) = w.entities[i].mesh.bounds
                ax.add_patch(plt.Rectangle((x0, y0), x1 - x0, y1 - y0, color="tab:cyan", alpha=0.35))
        if name == "office":
            ax.add_patch(plt.Rectangle((10, 1.5), 8, 4.5, fill=False, ls="--", ec="tab:green"))
            s_ = np.linspace(0, 2 * np.pi, 200)
            ax.plot(14 + 3 * np.sin(s_), 3.75 + 1.5 * np.sin(2 * s_), color="tab:green", lw=0.8)
        x, y, yaw = w.spec.start_pose
        ax.arrow(x, y, 0.6 * np.cos(np.radians(yaw)) * (10 if name == "campus" else 1),
                 0.6 * np.sin(np.radians(yaw)), width=0.05 if name != "campus" else 0.6, color="tab:orange")
        lo, hi = w.bounds
        pad = 0.05 * (hi[0] - lo[0])
        ax.set_xlim(lo[0] - pad, hi[0] + pad)
        ax.set_ylim(lo[1] - pad, hi[1] + pad)
        ax.set_aspect("equal")
        ax.set_xlabel("x [m] (east)")
        ax.set_ylabel("y [m] (north)")
        ax.set_title(f"{name}: section at z = {z} m (landmarks o, ultrasonic beacons ^, optical beacons s, "
                     f"start arrow)", fontsize=8)
        ax.grid(alpha=0.3)
        fig.tight_layout()
        fig.savefig(out / f"world_{name}.png")
        plt.close(fig)
        print(f"wrote {out / f'world_{name}.png'}")


BUILDERS = {"calibration": build_calibration, "office": build_office, "campus": build_campus,
            "open_plane": build_open_plane}


def main(argv: list[str]) -> int:
    docs = "--docs" in argv
    argv = [a for a in argv if a != "--docs"]
    names = argv or list(BUILDERS)
    for n in names:
        if n not in BUILDERS:
            print(f"error: unknown world '{n}' (known: {', '.join(BUILDERS)})", file=sys.stderr)
            return 2
        BUILDERS[n]()
    if docs:
        draw_maps(names)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
