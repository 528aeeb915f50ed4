"""Small asset files the import tests write themselves: COLLADA, OBJ+MTL, world files."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh
import yaml


def write_collada_box(path: Path, size=(1.0, 2.0, 3.0), unit_m: float | None = 0.0254, up: str | None = "Y_UP",
                      translate=(10.0, 0.0, 0.0), color=(0.8, 0.1, 0.1)) -> Path:
    """A COLLADA 1.4.1 box of ``size`` file units, centred, in a node translated by ``translate``
    units; ``<unit meter>``/``<up_axis>`` left out when None; one lambert material of ``color``."""
    b = trimesh.creation.box(size)
    pos = " ".join(f"{v:.17g}" for v in b.vertices.ravel())
    idx = " ".join(str(i) for i in b.faces.ravel())
    unit = f'<unit name="u" meter="{unit_m!r}"/>' if unit_m is not None else ""
    up_axis = f"<up_axis>{up}</up_axis>" if up is not None else ""
    r, g, bl = color
    path.write_text(f'''<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset>{unit}{up_axis}</asset>
  <library_effects><effect id="fx"><profile_COMMON><technique sid="common"><lambert>
    <diffuse><color>{r} {g} {bl} 1</color></diffuse>
  </lambert></technique></profile_COMMON></effect></library_effects>
  <library_materials><material id="mat"><instance_effect url="#fx"/></material></library_materials>
  <library_geometries><geometry id="box"><mesh>
    <source id="pos">
      <float_array id="pos-array" count="{b.vertices.size}">{pos}</float_array>
      <technique_common><accessor source="#pos-array" count="{len(b.vertices)}" stride="3">
        <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
      </accessor></technique_common>
    </source>
    <vertices id="vtx"><input semantic="POSITION" source="#pos"/></vertices>
    <triangles material="m" count="{len(b.faces)}"><input semantic="VERTEX" source="#vtx" offset="0"/>
      <p>{idx}</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="scene"><node id="n">
    <translate>{translate[0]} {translate[1]} {translate[2]}</translate>
    <instance_geometry url="#box"><bind_material><technique_common>
      <instance_material symbol="m" target="#mat"/>
    </technique_common></bind_material></instance_geometry>
  </node></visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>
''')
    return path


def write_obj_with_mtl(folder: Path, name: str = "crate", size=(1.0, 1.0, 1.0), kd=(0.2, 0.4, 0.6)) -> Path:
    """An OBJ box with an MTL file giving its diffuse colour ``kd``."""
    b = trimesh.creation.box(size)
    (folder / f"{name}.mtl").write_text(f"newmtl paint\nKd {kd[0]} {kd[1]} {kd[2]}\n")
    lines = [f"mtllib {name}.mtl", "usemtl paint"]
    lines += [f"v {x:.17g} {y:.17g} {z:.17g}" for x, y, z in b.vertices]
    lines += [f"f {a + 1} {b_ + 1} {c + 1}" for a, b_, c in b.faces]
    p = folder / f"{name}.obj"
    p.write_text("\n".join(lines) + "\n")
    return p


def write_world(folder: Path, meshes: list[dict], name: str = "t") -> Path:
    """A world.yaml in ``folder`` with one material 'm' and the given entries."""
    data = {"name": name, "materials": {"m": {}}, "meshes": [{"material": "m", **e} for e in meshes]}
    p = folder / "world.yaml"
    p.write_text(yaml.safe_dump(data, sort_keys=False))
    return p


def rot_x(deg: float) -> np.ndarray:
    a = np.radians(deg)
    return np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])
