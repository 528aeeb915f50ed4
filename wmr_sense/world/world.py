"""A world: meshes with materials, landmarks, beacons and fields, and one ray-casting scene.

``World.cast`` runs every ray through Open3D's ``RaycastingScene`` (Embree) and maps each hit
back to its mesh (entity) and material.  Landmarks are real geometry, so cameras see them and
lasers hit them.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import open3d as o3d
import trimesh

from ..config import PROJECT_ROOT, deg, load_yaml, parse, resolve_path
from ..errors import ConfigError
from ..geometry import se3
from .hits import NO_ID, Hits
from .schema import LandmarkSpec, Material, SonarSurface, LaserSurface, WorldSpec

WORLDS_DIR = PROJECT_ROOT / "worlds"
_INVALID = o3d.t.geometry.RaycastingScene.INVALID_ID


@dataclass
class Entity:
    """One piece of geometry in the scene: a mesh of the world file or a landmark."""

    name: str
    kind: str               # "mesh" or "landmark"
    material_id: int
    mesh: trimesh.Trimesh   # in world coordinates
    obstacle: bool
    roof: bool = False


def list_worlds() -> list[str]:
    """Names of the shipped worlds (folders of ``worlds/`` holding a ``world.yaml``)."""
    return sorted(p.parent.name for p in WORLDS_DIR.glob("*/world.yaml"))


def resolve_world(ref: str | Path, base_file: str | Path | None = None) -> Path:
    """A shipped world's name, a world folder or a world file -> the world file's path."""
    ref = str(ref)
    if (WORLDS_DIR / ref / "world.yaml").is_file():
        return WORLDS_DIR / ref / "world.yaml"
    p = resolve_path(ref, base_file)
    if p.is_dir():
        p = p / "world.yaml"
    return p


def _landmark_mesh(lm: LandmarkSpec) -> trimesh.Trimesh:
    if lm.shape == "sphere":
        m = trimesh.creation.icosphere(subdivisions=3, radius=lm.radius_m)
    else:
        m = trimesh.creation.cylinder(radius=lm.radius_m, height=lm.height_m, sections=48)
    m.apply_translation(lm.position)
    return m


def _load_mesh(path: Path, file: str, field: str) -> trimesh.Trimesh:
    if not path.is_file():
        raise ConfigError(file, field, f"mesh file '{path}' not found")
    try:
        mesh = trimesh.load(str(path), force="mesh", process=False)
    except Exception as exc:  # trimesh raises many types for broken files
        raise ConfigError(file, field, f"cannot load mesh '{path.name}': {exc.__class__.__name__}") from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise ConfigError(file, field, f"mesh '{path.name}' has no faces")
    if not np.all(np.isfinite(mesh.vertices)):
        raise ConfigError(file, field, f"mesh '{path.name}' has non-finite vertices")
    return mesh


class World:
    """A loaded world file with its ray-casting scene (see ``docs/worlds.md``)."""

    def __init__(self, spec: WorldSpec, file: str | Path = "<inline>"):
        self.spec = spec
        self.file = str(file)
        self.name = spec.name
        self.material_names: list[str] = list(spec.materials)
        self.materials: list[Material] = [spec.materials[n] for n in self.material_names]
        self.entities: list[Entity] = []
        base = Path(file).resolve().parent if Path(file).exists() else PROJECT_ROOT
        for i, m in enumerate(spec.meshes):
            field = f"meshes[{i}]"
            if m.material not in spec.materials:
                raise ConfigError(self.file, f"{field}.material",
                                  f"unknown material '{m.material}' (defined: {', '.join(self.material_names)})")
            if any(e.name == m.name for e in self.entities):
                raise ConfigError(self.file, f"{field}.name", f"mesh name '{m.name}' is used twice")
            path = Path(m.file) if Path(m.file).is_absolute() else base / m.file
            mesh = _load_mesh(path, self.file, f"{field}.file")
            scale = np.broadcast_to(np.asarray(m.scale, dtype=float), (3,))
            tf = se3(m.pose.xyz, tuple(deg(a) for a in m.pose.rpy_deg))
            tf[:3, :3] = tf[:3, :3] @ np.diag(scale)
            mesh = mesh.copy()
            mesh.apply_transform(tf)
            self.entities.append(Entity(m.name, "mesh", self.material_names.index(m.material),
                                        mesh, obstacle=m.obstacle and not m.roof, roof=m.roof))
        for i, lm in enumerate(spec.landmarks):
            if any(e.name == lm.name for e in self.entities):
                raise ConfigError(self.file, f"landmarks[{i}].name", f"name '{lm.name}' is used twice")
            self.material_names.append(f"landmark:{lm.name}")
            self.materials.append(Material(color=lm.color, sonar=SonarSurface(surface="diffuse"),
                                           laser=LaserSurface(reflectivity=0.9)))
            self.entities.append(Entity(lm.name, "landmark", len(self.materials) - 1,
                                        _landmark_mesh(lm), obstacle=True))
        ids = [b.id for b in spec.beacons]
        if len(ids) != len(set(ids)):
            raise ConfigError(self.file, "beacons", "beacon ids must be unique")
        self.entity_material = np.array([e.material_id for e in self.entities], dtype=np.int32)
        self.scene = self._build_scene(self.entities)
        self._obstacle_scene = self._build_scene([e for e in self.entities if e.obstacle])

    # ------------------------------------------------------------------ loading
    @classmethod
    def load(cls, ref: str | Path, base_file: str | Path | None = None) -> "World":
        """Load a world by shipped name, folder or file path."""
        path = resolve_world(ref, base_file)
        data = load_yaml(path)
        return cls(parse(WorldSpec, data, path), path)

    @staticmethod
    def _build_scene(entities: list[Entity]) -> o3d.t.geometry.RaycastingScene:
        scene = o3d.t.geometry.RaycastingScene()
        for e in entities:
            scene.add_triangles(o3d.core.Tensor(np.ascontiguousarray(e.mesh.vertices, dtype=np.float32)),
                                      o3d.core.Tensor(np.ascontiguousarray(e.mesh.faces, dtype=np.uint32)))
        return scene

    # ------------------------------------------------------------------ queries
    @property
    def landmarks(self):
        return self.spec.landmarks

    @property
    def beacons(self):
        return self.spec.beacons

    @property
    def temperature_K(self) -> float:
        return self.spec.temperature_K

    def material_of(self, material_id: int) -> Material:
        return self.materials[int(material_id)]

    def entity_id(self, name: str) -> int:
        for i, e in enumerate(self.entities):
            if e.name == name:
                return i
        raise KeyError(name)

    def cast(self, origins, directions, max_range: float = np.inf) -> Hits:
        """Cast rays (N, 3 origins or one origin; N, 3 directions, any length) into the world.

        Returns the first hit of each ray within ``max_range`` metres (see :class:`Hits`).
        """
        d = np.asarray(directions, dtype=np.float64).reshape(-1, 3)
        n = d.shape[0]
        o = np.broadcast_to(np.asarray(origins, dtype=np.float64).reshape(-1, 3), (n, 3))
        d = d / np.linalg.norm(d, axis=1, keepdims=True)
        rays = np.empty((n, 6), dtype=np.float32)
        rays[:, :3] = o
        rays[:, 3:] = d
        ans = self.scene.cast_rays(o3d.core.Tensor.from_numpy(rays))
        t = ans["t_hit"].numpy().astype(np.float64)
        gid = ans["geometry_ids"].numpy()
        hit = (gid != _INVALID) & (t <= max_range)
        t[~hit] = np.inf
        mesh_id = np.where(hit, gid, NO_ID).astype(np.int32)
        material_id = np.where(hit, self.entity_material[np.where(hit, gid, 0)], NO_ID).astype(np.int32)
        normal = ans["primitive_normals"].numpy().astype(np.float64)
        flip = np.where(np.einsum("ij,ij->i", normal, d) > 0.0, -1.0, 1.0)
        normal *= flip[:, None]
        normal[~hit] = 0.0
        point = o + d * np.where(hit, t, np.nan)[:, None]
        prim = np.where(hit, ans["primitive_ids"].numpy(), NO_ID).astype(np.int64)
        return Hits(t, point, normal, material_id, mesh_id, prim)

    def obstacle_distance(self, points) -> np.ndarray:
        """Unsigned distance (m) from each (N, 3) point to the nearest obstacle surface."""
        q = np.ascontiguousarray(np.asarray(points, dtype=np.float32).reshape(-1, 3))
        return self._obstacle_scene.compute_distance(o3d.core.Tensor(q)).numpy().astype(np.float64)

    def section(self, z: float = 0.3, obstacles_only: bool = True) -> np.ndarray:
        """Line segments (M, 2, 2) where the plane at height ``z`` cuts the world: a top-down map."""
        segs = []
        for e in self.entities:
            if obstacles_only and not e.obstacle:
                continue
            lines = trimesh.intersections.mesh_plane(e.mesh, plane_normal=[0, 0, 1], plane_origin=[0, 0, z])
            if len(lines):
                segs.append(np.asarray(lines)[:, :, :2])
        return np.concatenate(segs) if segs else np.zeros((0, 2, 2))

    @property
    def bounds(self) -> np.ndarray:
        """(2, 3) axis-aligned bounds of all geometry."""
        allv = np.concatenate([e.mesh.bounds for e in self.entities])
        return np.array([allv.min(axis=0), allv.max(axis=0)])
