"""Small worlds built from trimesh primitives for the camera tests (written to a temp dir)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh
import yaml
from PIL import Image

from wmr_sense.world import World


def box(extents, centre) -> trimesh.Trimesh:
    m = trimesh.creation.box(extents=extents)
    m.apply_translation(centre)
    return m


def checker_wall(x: float, y0: float, y1: float, z0: float, z1: float, squares: tuple[int, int],
                 texels: int = 32) -> trimesh.Trimesh:
    """A textured rectangle in the plane x = const, facing -x, with a black/white checkerboard of
    squares[0] x squares[1] (along y, along z)."""
    v = np.array([[x, y0, z0], [x, y1, z0], [x, y1, z1], [x, y0, z1]], dtype=float)
    f = np.array([[0, 2, 1], [0, 3, 2]])
    uv = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float)
    ny, nz = squares
    iy, iz = np.meshgrid(np.arange(ny * texels) // texels, np.arange(nz * texels) // texels)
    img = np.where((iy + iz) % 2 == 0, 255, 20).astype(np.uint8)[::-1]
    img = np.repeat(img[:, :, None], 3, axis=2)
    return trimesh.Trimesh(v, f, visual=trimesh.visual.TextureVisuals(uv=uv, image=Image.fromarray(img)),
                           process=False)


def build_world(tmp: Path, meshes: list, materials: dict, landmarks: list | None = None,
                name: str = "camtest") -> World:
    """meshes: (name, trimesh, material) tuples; materials: name -> colour."""
    tmp = Path(tmp)
    tmp.mkdir(parents=True, exist_ok=True)
    entries = []
    for mname, mesh, mat in meshes:
        textured = isinstance(getattr(mesh, "visual", None), trimesh.visual.TextureVisuals)
        sub = tmp / mname
        sub.mkdir(exist_ok=True)
        file = sub / (f"{mname}.obj" if textured else f"{mname}.ply")
        mesh.export(str(file))
        entries.append({"name": mname, "file": str(file.relative_to(tmp)), "material": mat, "obstacle": True})
    spec = {"name": name, "materials": {k: {"color": list(c)} for k, c in materials.items()},
            "meshes": entries, "landmarks": landmarks or []}
    (tmp / "world.yaml").write_text(yaml.safe_dump(spec))
    return World.load(tmp / "world.yaml")


def room_world(tmp: Path) -> World:
    """An 8 m x 6 m room (x in [-4, 4], y in [-3, 3], 2.5 m high) with tinted walls, a floor, a
    blue column, a wooden table and three small bright landmarks."""
    t = 0.1
    meshes = [
        ("floor", box((8, 6, t), (0, 0, -t / 2)), "floor"),
        ("wall_e", box((t, 6, 2.5), (4 + t / 2, 0, 1.25)), "wall_warm"),
        ("wall_w", box((t, 6, 2.5), (-4 - t / 2, 0, 1.25)), "wall_cold"),
        ("wall_n", box((8, t, 2.5), (0, 3 + t / 2, 1.25)), "wall_grey"),
        ("wall_s", box((8, t, 2.5), (0, -3 - t / 2, 1.25)), "wall_grey"),
        ("column", box((0.4, 0.4, 2.5), (1.5, 1.2, 1.25)), "blue"),
        ("table", box((1.2, 0.7, 0.75), (-1.5, -1.0, 0.375)), "wood"),
    ]
    materials = {"floor": (0.5, 0.5, 0.5), "wall_warm": (0.85, 0.8, 0.7), "wall_cold": (0.7, 0.75, 0.85),
                 "wall_grey": (0.8, 0.8, 0.8), "blue": (0.2, 0.3, 0.8), "wood": (0.6, 0.45, 0.3)}
    landmarks = [
        {"name": "lm_red", "position": [3.0, -0.8, 0.45], "radius_m": 0.05, "color": [1.0, 0.0, 0.0]},
        {"name": "lm_green", "position": [-1.2, 2.2, 0.7], "radius_m": 0.05, "color": [0.0, 1.0, 0.0]},
        {"name": "lm_magenta", "position": [2.6, 1.9, 1.4], "radius_m": 0.05, "color": [1.0, 0.0, 1.0]},
    ]
    return build_world(tmp, meshes, materials, landmarks, name="room")
