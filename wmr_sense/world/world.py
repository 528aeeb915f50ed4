"""A world: meshes with materials, landmarks, beacons and fields, and one ray-casting scene.

``World.cast`` runs every ray through Open3D's ``RaycastingScene`` (Embree) and maps each hit
back to its mesh (entity) and material.  Landmarks are real geometry, so cameras see them and
lasers hit them.
"""
from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..config import PROJECT_ROOT, deg, is_file, load_yaml, parse, resolve_path
from ..errors import ConfigError
from ..geometry import se3
from ..open3d_loader import o3d
from .hits import NO_ID, Hits, _DeferredHits
from .kernels import pack_rays, unpack_hits
from . import primitives
from .mesh import MeshLike, as_trimesh, icosphere
from .meshio import load_mesh_file
from .schema import LandmarkSpec, LaserSurface, Material, MeshSpec, SonarSurface, WorldSpec

WORLDS_DIR = PROJECT_ROOT / "worlds"
_INVALID = o3d.t.geometry.RaycastingScene.INVALID_ID


@dataclass
class Entity:
    """One piece of geometry in the scene: a mesh of the world file or a landmark."""

    name: str
    kind: str               # "mesh" or "landmark"
    material_id: int
    mesh: MeshLike          # in world coordinates
    obstacle: bool
    roof: bool = False


def list_worlds() -> list[str]:
    """Names of the shipped worlds (folders of ``worlds/`` holding a ``world.yaml``)."""
    return sorted(p.parent.name for p in WORLDS_DIR.glob("*/world.yaml"))


def resolve_world(ref: str | Path, base_file: str | Path | None = None) -> Path:
    """A shipped world's name, a world folder or a world file -> the world file's path."""
    ref = str(ref)
    if is_file(WORLDS_DIR / ref / "world.yaml"):
        return WORLDS_DIR / ref / "world.yaml"
    p = resolve_path(ref, base_file)
    try:
        if p.is_dir():
            p = p / "world.yaml"
    except (OSError, ValueError):   # a name the OS refuses: reported as not found
        pass
    return p


def _landmark_mesh(lm: LandmarkSpec) -> MeshLike:
    if lm.shape == "sphere":
        m = icosphere(subdivisions=3, radius=lm.radius_m)
    else:
        import trimesh

        m = trimesh.creation.cylinder(radius=lm.radius_m, height=lm.height_m, sections=48)
    m.apply_translation(lm.position)
    return m


_MAX_COORD_M = 1.0e6   # geometry beyond +-1000 km is a mistake (and loses float32 precision)


def _check_extent(mesh: MeshLike, file: str, field: str, what: str) -> None:
    v = mesh.vertices
    if not np.all(np.isfinite(v)) or (v.size and np.abs(v).max() > _MAX_COORD_M):
        raise ConfigError(file, field, f"{what} lies outside +-{_MAX_COORD_M:.0e} m or is not finite "
                                       f"(check pose, scale and size)")


def _shape_mesh(m: MeshSpec, base: Path, file: str, field: str) -> MeshLike:
    """The entry's geometry in its own frame: a mesh file (units and up axis applied) or a primitive."""
    kind = m.shape
    if kind == "file":
        path = Path(m.file) if Path(m.file).is_absolute() else base / m.file
        return load_mesh_file(path, file, f"{field}.file", m.units, m.up_axis).mesh
    smax = float(np.max(m.scale))
    if kind == "box":
        return primitives.box(m.box.size)
    if kind == "cylinder":
        return primitives.cylinder(m.cylinder.radius_m, m.cylinder.length_m, smax)
    if kind == "sphere":
        return primitives.sphere(m.sphere.radius_m, smax)
    if kind == "plane":
        return primitives.plane(m.plane.size, m.plane.normal)
    return primitives.extrusion(m.extrusion.polygon, m.extrusion.height_m)


def placed_mesh(m: MeshSpec, base: Path, file: str, field: str) -> MeshLike:
    """The entry's geometry moved to its pose and scaled (in the frame the pose is given in)."""
    mesh = _shape_mesh(m, base, file, field)
    scale = np.broadcast_to(np.asarray(m.scale, dtype=float), (3,))
    tf = se3(m.pose.xyz, tuple(deg(a) for a in m.pose.rpy_deg))
    tf[:3, :3] = tf[:3, :3] @ np.diag(scale)
    mesh = mesh.copy()
    with np.errstate(all="ignore"):
        mesh.apply_transform(tf)
    _check_extent(mesh, file, field, f"mesh '{m.name}' placed by its pose and scale")
    return mesh


_PREP_CHUNK = 1 << 18
_PREP_WORKERS = min(4, os.cpu_count() or 1)   # os.cpu_count() costs ~10 us: once per process
_pool: ThreadPoolExecutor | None = None


def _prepare_rays(rays: np.ndarray, o: np.ndarray, d: np.ndarray) -> None:
    """The (N, 6) float32 ray buffer for Open3D (``kernels.pack_rays``); large batches are
    packed by a few threads, each normalizing its own chunk."""
    global _pool
    n = rays.shape[0]
    workers = _PREP_WORKERS
    if n < 2 * _PREP_CHUNK or workers < 2:
        pack_rays(rays, o, d, 0, n)
        return
    if _pool is None:
        _pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="wmr-rays")
    edges = np.linspace(0, n, workers + 1).astype(int)
    futures = [_pool.submit(pack_rays, rays, o, d, a, b) for a, b in zip(edges[:-1], edges[1:])]
    for f in futures:
        f.result()


def cast_threads() -> int:
    """Threads Embree may use per cast: ``WMR_SENSE_CAST_THREADS`` (0 = all cores, the default),
    read once per process (at its first cast; a forked child reads it again).  Study workers set
    1, so that N single-threaded worker processes share N cores without oversubscribing them."""
    if not _threads:
        try:
            _threads.append(max(0, int(os.environ.get("WMR_SENSE_CAST_THREADS", "0"))))
        except ValueError:
            _threads.append(0)
    return _threads[0]


_threads: list[int] = []      # the process's thread count, once read (an environment lookup costs ~3 us)
os.register_at_fork(after_in_child=_threads.clear)


class _CastTail:
    """The parts of a cast that ``World.cast`` converts only when a reader asks, rows a:b at a time."""

    __slots__ = ("prim", "n32", "rays", "t32", "origin", "miss")

    def __init__(self, ans, rays: np.ndarray, t32: np.ndarray, origin: np.ndarray, miss):
        self.prim, self.n32 = ans["primitive_ids"], ans["primitive_normals"]   # Open3D tensors
        self.rays, self.t32, self.origin, self.miss = rays, t32, origin, miss  # miss: None if none

    def primitive_id(self, a: int, b: int) -> np.ndarray:
        prim = self.prim.numpy().view(np.int32)[a:b]             # INVALID_ID -> -1, no copy
        if self.miss is not None:
            prim[self.miss[a:b]] = NO_ID
        return prim

    def normal(self, a: int, b: int) -> np.ndarray:
        n32 = self.n32.numpy()[a:b]
        sign = np.einsum("ij,ij->i", n32, self.rays[a:b, 3:]) > 0.0     # turn normals to face the ray
        normal = np.multiply(n32, (1.0 - 2.0 * sign)[:, None], dtype=np.float64)
        if self.miss is not None:
            normal[self.miss[a:b]] = 0.0
        return normal

    def point(self, a: int, b: int) -> np.ndarray:        # private buffers only (not ``distance``)
        t32 = self.t32[a:b]
        tp = t32 if self.miss is None else np.where(self.miss[a:b], np.float32(np.nan), t32)
        point = np.multiply(self.rays[a:b, 3:], tp[:, None], dtype=np.float64)
        point += self.origin if self.origin.shape[0] == 1 else self.origin[a:b]
        return point


class World:
    """A loaded world file with its ray-casting scene (see ``docs/worlds.md``)."""

    #: sonar pings of other robots a sensor of this tick may hear (a ``WorldView``'s; none here)
    pings: tuple = ()

    def __init__(self, spec: WorldSpec, file: str | Path = "<inline>"):
        self.spec = spec
        self.file = str(file)
        self.name = spec.name
        self.material_names: list[str] = list(spec.materials)
        self.materials: list[Material] = [spec.materials[n] for n in self.material_names]
        self.entities: list[Entity] = []
        self.base = base = Path(file).resolve().parent if is_file(Path(file)) else PROJECT_ROOT
        for i, m in enumerate(spec.meshes):
            field = f"meshes[{i}]"
            if m.material not in spec.materials:
                raise ConfigError(self.file, f"{field}.material",
                                  f"unknown material '{m.material}' (defined: {', '.join(self.material_names)})")
            if any(e.name == m.name for e in self.entities):
                raise ConfigError(self.file, f"{field}.name", f"mesh name '{m.name}' is used twice")
            mesh = placed_mesh(m, base, self.file, field)
            self.entities.append(Entity(m.name, "mesh", self.material_names.index(m.material),
                                        mesh, obstacle=m.obstacle and not m.roof, roof=m.roof))
        for i, lm in enumerate(spec.landmarks):
            if any(e.name == lm.name for e in self.entities):
                raise ConfigError(self.file, f"landmarks[{i}].name", f"name '{lm.name}' is used twice")
            with np.errstate(all="ignore"):
                lm_mesh = _landmark_mesh(lm)
            _check_extent(lm_mesh, self.file, f"landmarks[{i}]", f"landmark '{lm.name}'")
            self.material_names.append(f"landmark:{lm.name}")
            self.materials.append(Material(color=lm.color, sonar=SonarSurface(surface="diffuse"),
                                           laser=LaserSurface(reflectivity=0.9)))
            self.entities.append(Entity(lm.name, "landmark", len(self.materials) - 1,
                                        lm_mesh, obstacle=True))
        ids = [b.id for b in spec.beacons]
        if len(ids) != len(set(ids)):
            raise ConfigError(self.file, "beacons", "beacon ids must be unique")
        self.entity_material = np.array([e.material_id for e in self.entities], dtype=np.int32)
        self._material_lut = np.append(self.entity_material, np.int32(NO_ID))   # [-1] -> NO_ID
        self.scene = self._build_scene(self.entities)
        obstacles = [e for e in self.entities if e.obstacle]
        # an empty Open3D scene answers distances to the origin: keep None and answer inf instead
        self._obstacle_scene = self._build_scene(obstacles) if obstacles else None

    # ------------------------------------------------------------------ loading
    @classmethod
    def load(cls, ref: str | Path, base_file: str | Path | None = None) -> "World":
        """Load a world by shipped name, folder or file path."""
        try:
            path = resolve_world(ref, base_file)
            data = load_yaml(path)
        except OSError as exc:   # e.g. a path too long for the OS
            raise ConfigError(str(ref), "", f"cannot read world file: {exc.__class__.__name__}") from None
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
        Embree works in float32: distances carry ~1e-7 relative rounding.  The post-processing
        is written to add little to the cast itself (see ``benchmarks/raycast.py``): one float32
        (N, 6) ray buffer packed by a few threads, normalization skipped for unit directions, no
        masking work when every ray hits, and ``point``/``normal``/``primitive_id`` converted on
        first access.
        """
        d_in = np.asarray(directions, dtype=np.float64).reshape(-1, 3)
        n = d_in.shape[0]
        o_in = np.asarray(origins, dtype=np.float64).reshape(-1, 3)
        if o_in.shape[0] != 1 and o_in.shape[0] != n:
            raise ValueError(f"origins: expected 1 or {n} rows, got {o_in.shape[0]}")
        rays = np.empty((n, 6), dtype=np.float32)
        _prepare_rays(rays, o_in, d_in)
        ans = self.scene.cast_rays(o3d.core.Tensor.from_numpy(rays), nthreads=cast_threads())
        t32 = ans["t_hit"].numpy()
        mesh_id = ans["geometry_ids"].numpy().view(np.int32)       # INVALID_ID (2**32 - 1) -> -1, no copy
        t, miss, material_id = np.empty(n), np.empty(n, dtype=np.bool_), np.empty(n, dtype=np.int32)
        any_miss = unpack_hits(t32, mesh_id, float(max_range), self._material_lut, t, miss, material_id)
        # one origin: keep it exactly (float64); many: use the float32 copy inside the ray buffer
        # (rounding <= 6e-8 relative, the same order as Embree's own float32 hit) -- never the
        # caller's array, which the caller may reuse before reading ``point``
        o_pt = o_in.copy() if o_in.shape[0] == 1 else rays[:, :3]
        # primitive ids, points and normals are converted on first access (most readers use none)
        return _DeferredHits(t, material_id=material_id, mesh_id=mesh_id,
                             tail=_CastTail(ans, rays, t32, o_pt, miss if any_miss else None))

    def cast_rays32(self, rays: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Open3D's raw cast of (N, 6) float32 rays (origin, unit direction): float32 ``t_hit``
        (inf: miss), int32 geometry ids (index into :attr:`entities`, -1: miss) and triangle ids
        (-1: miss), without :meth:`cast`'s float64 post-processing (renderers)."""
        ans = self.scene.cast_rays(o3d.core.Tensor.from_numpy(rays), nthreads=cast_threads())
        return (ans["t_hit"].numpy(), ans["geometry_ids"].numpy().view(np.int32),
                ans["primitive_ids"].numpy().view(np.int32))

    def with_own_body(self) -> "World":
        """The world as a sensor fixed in it sees it, the carrying robot's own body included:
        the static world itself (see ``WorldView.with_own_body``)."""
        return self

    def obstacle_distance(self, points) -> np.ndarray:
        """Unsigned distance (m) from each (N, 3) point to the nearest obstacle surface (inf: none)."""
        q = np.ascontiguousarray(np.asarray(points, dtype=np.float32).reshape(-1, 3))
        if self._obstacle_scene is None:
            return np.full(q.shape[0], np.inf)
        return self._obstacle_scene.compute_distance(o3d.core.Tensor(q)).numpy().astype(np.float64)

    def section(self, z: float = 0.3, obstacles_only: bool = True) -> np.ndarray:
        """Line segments (M, 2, 2) where the plane at height ``z`` cuts the world: a top-down map."""
        import trimesh

        segs = []
        for e in self.entities:
            if obstacles_only and not e.obstacle:
                continue
            lines = trimesh.intersections.mesh_plane(as_trimesh(e.mesh), plane_normal=[0, 0, 1], plane_origin=[0, 0, z])
            if len(lines):
                segs.append(np.asarray(lines)[:, :, :2])
        return np.concatenate(segs) if segs else np.zeros((0, 2, 2))

    @property
    def bounds(self) -> np.ndarray:
        """(2, 3) axis-aligned bounds of all geometry."""
        allv = np.concatenate([e.mesh.bounds for e in self.entities])
        return np.array([allv.min(axis=0), allv.max(axis=0)])
