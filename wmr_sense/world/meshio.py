"""Mesh files -> triangles in metres with z up: units and up axes applied, sizes checked.

- COLLADA (``.dae``) is read with pycollada: every ``<instance_geometry>`` of the visual scene
  with its node transforms, then scaled by the file's ``<unit meter=...>`` and turned so that its
  ``<up_axis>`` becomes +z (Y_UP: +90 deg about x; X_UP: -90 deg about y), the conversion
  Gazebo applies when it loads a COLLADA mesh.
- glTF/GLB scene graphs keep their node transforms (trimesh); OBJ, STL, PLY, OFF are read by
  trimesh as they are (a binary PLY of bare triangles, as the shipped worlds use, without it).
  These formats carry no unit: metres, z up, unless the world file says otherwise.
- ``units`` and ``up_axis`` given in the world file override what the file declares.

A mesh whose size after loading is implausible (larger than 1 km or smaller than 1 mm across)
gets a :class:`MeshSizeWarning` naming the file and its bounding box: the usual sign of a unit
mistake.  pycollada is imported only when a COLLADA file is loaded, trimesh only for the formats
it reads.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..config import did_you_mean, is_file
from ..errors import ConfigError, WmrSenseWarning
from .mesh import MeshLike, TriMesh, read_ply

#: Metres per unit for the unit names a world file may give.
UNIT_METRES = {"m": 1.0, "cm": 0.01, "mm": 0.001, "in": 0.0254, "ft": 0.3048}

#: Rotations that turn a file's up axis into +z.
UP_ROTATION = {
    "Z": np.eye(3),
    "Y": np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]),   # +90 deg about x: +y -> +z
    "X": np.array([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]]),   # -90 deg about y: +x -> +z
}

PLAUSIBLE_SIZE_M = (1.0e-3, 1.0e3)
MAX_MESH_BYTES = 256 * 1024 * 1024
MAX_TRIANGLES = 5_000_000   # per mesh file: the scene of a world stays within a few GB


class MeshSizeWarning(WmrSenseWarning):
    """A mesh far larger or smaller than anything a robot's world holds (a unit mistake?)."""


@dataclass
class LoadedMesh:
    """Triangles in metres, z up (in the mesh's own frame), and what the file declared."""

    mesh: MeshLike
    unit_m: float           # metres per file unit that was applied
    up_axis: str            # the up axis that was turned to +z
    color: tuple | None     # the file's area-weighted diffuse colour (COLLADA, OBJ+MTL, glTF), if any


def unit_metres(units) -> float | None:
    """A world file's ``units`` (a name of :data:`UNIT_METRES` or metres per unit) -> metres per unit."""
    if units is None:
        return None
    return UNIT_METRES[units] if isinstance(units, str) else float(units)


def load_mesh_file(path: Path, file: str, field: str, units=None, up_axis: str | None = None,
                   want_color: bool = False) -> LoadedMesh:
    """The mesh at ``path`` in metres with z up; ``units``/``up_axis`` override the file's own.

    Errors name ``file`` and ``field``; the size check warns with the same names."""
    if not is_file(path):
        raise ConfigError(file, field, f"mesh file '{path}' not found{did_you_mean(path)}")
    try:
        if path.stat().st_size > MAX_MESH_BYTES:
            raise ConfigError(file, field, f"mesh '{path.name}' is larger than {MAX_MESH_BYTES >> 20} MB")
        if path.suffix.lower() == ".dae":
            with warnings.catch_warnings():          # pycollada builds numpy matrices
                warnings.simplefilter("ignore", PendingDeprecationWarning)
                mesh, unit_m, up, color = _load_collada(path, file, field)
        else:
            mesh = read_ply(path) if path.suffix.lower() == ".ply" and not want_color else None
            if mesh is None:
                import trimesh

                mesh = trimesh.load(str(path), force="mesh", process=False)
            unit_m, up, color = 1.0, "Z", _trimesh_color(path) if want_color else None
    except ConfigError:
        raise
    except Exception as exc:  # trimesh and pycollada raise many types for broken files
        raise ConfigError(file, field, f"cannot load mesh '{path.name}': {exc.__class__.__name__}"
                                       f"{': ' + str(exc).splitlines()[0] if str(exc) else ''}") from None
    _check_triangles(mesh, path, file, field)
    over_m = unit_metres(units)
    if over_m is not None:
        unit_m = over_m
    if up_axis is not None:
        up = up_axis
    if unit_m != 1.0 or up != "Z":
        tf = np.eye(4)
        tf[:3, :3] = UP_ROTATION[up] * unit_m
        mesh = mesh.copy()
        mesh.apply_transform(tf)
    _warn_size(mesh, path, file, field, unit_m)
    return LoadedMesh(mesh, unit_m, up, color)


def _is_triangle_mesh(mesh) -> bool:
    """A :class:`TriMesh`, or a ``trimesh.Trimesh`` (not a scene, path or point cloud): the type
    alone, without reading the mesh's properties (a broken mesh's bounds raise)."""
    if isinstance(mesh, TriMesh):
        return True
    import trimesh         # already imported: the mesh came from it

    return isinstance(mesh, trimesh.Trimesh)


def _check_triangles(mesh, path: Path, file: str, field: str) -> None:
    """Triangles, finite vertices, indices in range: checked before Embree sees them."""
    if not _is_triangle_mesh(mesh) or len(mesh.faces) == 0:
        raise ConfigError(file, field, f"mesh '{path.name}' has no faces")
    faces, n = np.asarray(mesh.faces), len(mesh.vertices)
    if faces.ndim != 2 or faces.shape[1] != 3 or len(faces) > MAX_TRIANGLES:
        raise ConfigError(file, field, f"mesh '{path.name}' must have at most {MAX_TRIANGLES} triangles")
    if faces.min() < 0 or faces.max() >= n:
        raise ConfigError(file, field, f"mesh '{path.name}' has a face index outside its {n} vertices")
    if not np.all(np.isfinite(mesh.vertices)):
        raise ConfigError(file, field, f"mesh '{path.name}' has non-finite vertices")


def _warn_size(mesh: MeshLike, path: Path, file: str, field: str, unit_m: float) -> None:
    lo, hi = mesh.bounds
    size = float(np.max(hi - lo))
    if not PLAUSIBLE_SIZE_M[0] <= size <= PLAUSIBLE_SIZE_M[1]:
        box = " .. ".join("(" + ", ".join(f"{c:.4g}" for c in corner) + ")" for corner in (lo, hi))
        warnings.warn(MeshSizeWarning(
            f"{file}:{field}: mesh '{path.name}' is {size:.4g} m across after loading (bounding box {box} m, "
            f"{unit_m:g} m per file unit): outside {PLAUSIBLE_SIZE_M[0]:g}..{PLAUSIBLE_SIZE_M[1]:g} m; "
            f"check the file's units or give 'units:' in the world file"), stacklevel=2)


# ---------------------------------------------------------------------------- COLLADA
def _load_collada(path: Path, file: str, field: str):
    """(mesh in file units and axes, metres per unit, up axis letter, colour) of a COLLADA file."""
    try:
        import collada
    except ImportError:
        raise ConfigError(file, field, f"cannot load mesh '{path.name}': COLLADA needs pycollada "
                                       f"(pip install pycollada)") from None
    from collada.common import DaeError
    from collada.polygons import BoundPolygons
    from collada.polylist import BoundPolylist
    from collada.triangleset import BoundTriangleSet

    try:
        dae = collada.Collada(str(path), ignore=[collada.common.DaeUnsupportedError,
                                                 collada.common.DaeBrokenRefError])
    except DaeError as exc:
        raise ConfigError(file, field, f"cannot load mesh '{path.name}': {exc.__class__.__name__}") from None
    unit_m = float(dae.assetInfo.unitmeter or 1.0)
    if not (np.isfinite(unit_m) and unit_m > 0):
        raise ConfigError(file, field, f"mesh '{path.name}': <unit meter> must be a positive number")
    up = str(dae.assetInfo.upaxis or "Y_UP")[0].upper()     # COLLADA's default is Y_UP
    if up not in UP_ROTATION:
        raise ConfigError(file, field, f"mesh '{path.name}': unknown <up_axis> {dae.assetInfo.upaxis!r}")
    tris, colors, areas = [], [], []
    bound = (dae.scene.objects("geometry") if dae.scene is not None
             else (g.bind(np.eye(4), {}) for g in dae.geometries))
    for geom in bound:
        for prim in geom.primitives():
            if isinstance(prim, (BoundPolylist, BoundPolygons)):
                ts = prim.triangleset()
            elif isinstance(prim, BoundTriangleSet):
                ts = prim
            else:                                     # lines: no surface
                continue
            if ts.vertex is None or len(ts.vertex_index) == 0:
                continue
            t = np.asarray(ts.vertex, dtype=float)[np.asarray(ts.vertex_index)]
            tris.append(t)
            colors.append(_collada_color(ts.material))
            areas.append(0.5 * np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1).sum())
    if not tris:
        raise ConfigError(file, field, f"mesh '{path.name}' has no faces")
    tri = np.concatenate(tris)
    mesh = TriMesh(tri.reshape(-1, 3), np.arange(3 * len(tri)).reshape(-1, 3))
    return mesh, unit_m, up, _weighted_color(colors, areas)


def _collada_color(material):
    diffuse = getattr(getattr(material, "effect", None), "diffuse", None)
    if isinstance(diffuse, tuple) and len(diffuse) >= 3:
        return tuple(float(np.clip(c, 0.0, 1.0)) for c in diffuse[:3])
    return None


def _weighted_color(colors, areas):
    known = [(c, a) for c, a in zip(colors, areas) if c is not None and a > 0]
    if not known:
        return None
    w = np.array([a for _, a in known])
    rgb = (np.array([c for c, _ in known]) * w[:, None]).sum(axis=0) / w.sum()
    return tuple(float(round(c, 4)) for c in rgb)


def _trimesh_color(path: Path):
    """The area-weighted diffuse colour of an OBJ (its MTL), glTF or PLY file, or None."""
    import trimesh

    scene = trimesh.load(str(path), force="scene", process=False)
    colors, areas = [], []
    for g in scene.geometry.values():
        visual = getattr(g, "visual", None)
        c = None
        material = getattr(visual, "material", None)
        if material is not None:
            base = getattr(material, "baseColorFactor", None)
            diffuse = base if base is not None else getattr(material, "diffuse", None)
            if diffuse is not None:
                d = np.asarray(diffuse)
                c = tuple(float(x) for x in (d[:3] / 255.0 if d.dtype.kind in "iu" else d[:3]))
        elif getattr(visual, "kind", None) == "face":
            c = tuple(float(x) / 255.0 for x in np.asarray(visual.face_colors)[:, :3].mean(axis=0))
        colors.append(c)
        areas.append(float(g.area))
    return _weighted_color(colors, areas)
