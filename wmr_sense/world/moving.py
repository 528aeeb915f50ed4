"""Moving bodies: rigid instances the ray caster places at their pose of the tick.

A :class:`MovingBody` (a scripted object or another robot) is one or more parts, each a mesh with
its own material, in the body's own frame, held in one Open3D ``RaycastingScene`` of that frame.
The static world keeps its one acceleration structure; a :class:`WorldView` is the world as the
sensors of one robot see it at one tick: its :meth:`WorldView.cast` casts the rays into the static
scene and, transformed into each body's frame (x' = R^T (x - p)), into each body's scene, and keeps
the nearest hit of each ray (points and normals turned back into the world frame).  Rebuilding
one scene of the posed bodies per tick is the alternative (``benchmarks/moving_bodies.py``
measures both).

Mesh ids: the parts of all bodies follow the world's entities (body 0's parts first), so a hit on
part k of the scenario's moving parts has ``mesh_id = len(world.entities) + k`` in every view;
``WorldView.entities`` lists the static entities, then the parts posed at the view's tick.
A robot's own body is left out of its own view (its sensors do not see the inside of it).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Optional, Protocol, Sequence

import numpy as np

from ..config import is_file
from ..errors import ConfigError
from ..open3d_loader import o3d
from .hits import NO_ID, Hits, _DeferredHits
from .mesh import MeshLike
from .moving_kernels import pack_body_rays, world_normals
from .world import Entity, cast_threads, placed_mesh


@dataclass
class MovingPart:
    """One part of a moving body: a mesh in the body frame with its material."""

    name: str
    material_id: int
    mesh: MeshLike
    obstacle: bool = True


def _scene(meshes: Sequence[MeshLike]):
    scene = o3d.t.geometry.RaycastingScene()
    for m in meshes:
        scene.add_triangles(o3d.core.Tensor(np.ascontiguousarray(m.vertices, dtype=np.float32)),
                            o3d.core.Tensor(np.ascontiguousarray(m.faces, dtype=np.uint32)))
    return scene


def cos_sin(phi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """cos and sin of headings (math.cos for one, so a single pose rounds as it always did)."""
    if len(phi) == 1:
        return np.array([math.cos(float(phi[0]))]), np.array([math.sin(float(phi[0]))])
    return np.cos(phi), np.sin(phi)


class BodyMotion(Protocol):
    """Where the moving bodies are at times near a view's tick (a laser's sweep)."""

    def poses_at(self, j: int, times: np.ndarray) -> np.ndarray:
        """(n, 3) planar poses of body ``j`` at ``times``."""
        ...


#: knots of a body's path over a sweep for the candidate test (the exact pose is taken per ray after)
SWEEP_KNOTS = 16


def planar_tf(pose) -> tuple[np.ndarray, np.ndarray]:
    """The rotation (3, 3) and translation (3,) of a planar pose (x, y, phi) at z = 0."""
    c, s = math.cos(float(pose[2])), math.sin(float(pose[2]))
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]), np.array([float(pose[0]), float(pose[1]), 0.0])


class MovingBody:
    """A rigid body that moves in the plane: parts in its own frame, one scene of that frame,
    and the scene of its obstacle parts (for collision distances)."""

    def __init__(self, name: str, parts: list[MovingPart], kind: str = "object"):
        if not parts:
            raise ValueError("a moving body needs at least one part")
        self.name, self.parts, self.kind = name, parts, kind
        self.material_lut = np.append(np.array([p.material_id for p in parts], dtype=np.int32), np.int32(NO_ID))
        self.scene = _scene([p.mesh for p in parts])
        obstacles = [p.mesh for p in parts if p.obstacle]
        self.obstacle_scene = _scene(obstacles) if obstacles else None
        v = np.concatenate([p.mesh.vertices for p in parts])
        self.radius_m = float(np.hypot(v[:, 0], v[:, 1]).max())    # reach of the body about its origin
        self.z_range = (float(v[:, 2].min()), float(v[:, 2].max()))
        zc = 0.5 * (self.z_range[0] + self.z_range[1])
        self.bound_m = float(np.sqrt(np.hypot(v[:, 0], v[:, 1]) ** 2 + (v[:, 2] - zc) ** 2).max())

    def candidates(self, origins: np.ndarray, unit_dirs: np.ndarray, pose, reach: np.ndarray,
                   pad_m: float = 0.0) -> np.ndarray:
        """Indices of the rays (one origin or one per ray) that pass through the body's bounding
        sphere (grown by ``pad_m``) at ``pose`` before ``reach`` (their current nearest hit): only
        these are cast.  ``pose``: one planar pose, or (N, 2+) positions, one per ray."""
        zc = 0.5 * (self.z_range[0] + self.z_range[1])
        pose = np.asarray(pose, dtype=float)
        if pose.ndim == 1:
            c = np.array([float(pose[0]), float(pose[1]), zc])
        else:
            c = np.column_stack([pose[:, 0], pose[:, 1], np.full(len(pose), zc)])
        r = self.bound_m + 1e-6 + pad_m
        w = c - origins
        if w.ndim == 1 or w.shape[0] == 1:
            w = w.reshape(1, 3)
            tca = unit_dirs @ w[0]
            d2 = float(w[0] @ w[0]) - tca * tca
        else:
            tca = np.einsum("ij,ij->i", w, unit_dirs)
            d2 = np.einsum("ij,ij->i", w, w) - tca * tca
        with np.errstate(invalid="ignore"):
            return np.flatnonzero((d2 <= r * r) & (tca >= -r) & (tca - r < reach))

    def posed_meshes(self, pose) -> list[MeshLike]:
        """The parts' meshes in the world frame at ``pose``."""
        R, p = planar_tf(pose)
        tf = np.eye(4)
        tf[:3, :3], tf[:3, 3] = R, p
        out = []
        for part in self.parts:
            m = part.mesh.copy()
            m.apply_transform(tf)
            out.append(m)
        return out

    def obstacle_distance(self, points: np.ndarray, pose) -> np.ndarray:
        """Unsigned distance (m) from world points (N, 3) to the body's obstacle parts at ``pose``."""
        if self.obstacle_scene is None:
            return np.full(len(points), np.inf)
        R, p = planar_tf(pose)
        q = np.ascontiguousarray((np.asarray(points, dtype=float) - p) @ R, dtype=np.float32)
        return self.obstacle_scene.compute_distance(o3d.core.Tensor(q)).numpy().astype(np.float64)

    def cast_local(self, origins: np.ndarray, unit_dirs: np.ndarray, pose, nthreads: int = 0):
        """Rays (world frame: one origin or one per ray, unit directions) cast into the body at
        ``pose`` (one planar pose, or (N, 3) poses, one per ray): float32 distances (inf: miss),
        part index (-1: miss), triangle index, and the body-frame float32 normals."""
        rays = np.empty((len(unit_dirs), 6), dtype=np.float32)
        p = np.asarray(pose, dtype=np.float64).reshape(-1, 3)
        c, s = cos_sin(p[:, 2])
        pack_body_rays(rays, np.ascontiguousarray(origins, dtype=np.float64),
                       np.ascontiguousarray(unit_dirs, dtype=np.float64), np.ascontiguousarray(p[:, 0]),
                       np.ascontiguousarray(p[:, 1]), c, s)
        ans = self.scene.cast_rays(o3d.core.Tensor.from_numpy(rays), nthreads=nthreads)
        return (ans["t_hit"].numpy(), ans["geometry_ids"].numpy().view(np.int32),
                ans["primitive_ids"].numpy().view(np.int32), ans["primitive_normals"].numpy())


class _MergedTail:
    """Points, normals and triangle ids of a cast merged from the static world and the bodies:
    the static cast's rows, overwritten where a body was nearer (``wins``: per body in casting
    order, its rows, triangle ids, world normals and points)."""

    __slots__ = ("static", "wins")

    def __init__(self, static: Hits, wins: list):
        self.static, self.wins = static, wins

    def _merge(self, base: np.ndarray, which: int, a: int, b: int) -> np.ndarray:
        out = np.array(base[a:b], copy=True)
        for win in self.wins:
            rows = win[0]
            m = (rows >= a) & (rows < b)
            out[rows[m] - a] = win[which][m]
        return out

    def primitive_id(self, a: int, b: int) -> np.ndarray:
        return self._merge(self.static.primitive_id, 1, a, b)

    def normal(self, a: int, b: int) -> np.ndarray:
        return self._merge(self.static.normal, 2, a, b)

    def point(self, a: int, b: int) -> np.ndarray:
        return self._merge(self.static.point, 3, a, b)


class WorldView:
    """The world with its moving bodies at one tick, as one robot's sensors see it.

    ``bodies`` and ``poses`` are all the scenario's moving bodies and their planar poses (x, y,
    phi) at the tick; ``skip`` the index of the body not to see (the viewer's own), or None.
    Every attribute other than the casts and ``entities`` is the static world's (materials,
    landmarks, beacons, fields, ``obstacle_distance``)."""

    def __init__(self, world, bodies: Sequence[MovingBody], poses: np.ndarray, skip: Optional[int] = None,
                 t: float = 0.0, pings: tuple = (), hidden: tuple[int, ...] = (),
                 motion: Optional[BodyMotion] = None):
        self.world, self.bodies, self.poses, self.skip, self.t = world, bodies, np.asarray(poses, float), skip, t
        self.pings = pings          # other robots' sonar pings this view's sonars may hear
        self.hidden = hidden        # further bodies left out (a line of sight between two bodies)
        self.motion = motion        # the bodies' poses at other times (rays with their own times)
        first, offsets = len(world.entities), []
        for b in bodies:
            offsets.append(first)
            first += len(b.parts)
        self.offsets = offsets
        self._entities: Optional[list] = None

    def __getattr__(self, name):            # everything static: the world's own
        return getattr(self.world, name)

    def with_own_body(self) -> "WorldView":
        """This tick's view with the viewer's own body included (for a sensor fixed in the world,
        such as a ceiling camera watching the robot that carries its reading)."""
        return self if self.skip is None else WorldView(self.world, self.bodies, self.poses, None, self.t,
                                                        self.pings, self.hidden, self.motion)

    def without(self, j: int) -> "WorldView":
        """This tick's view with body ``j`` left out as well (casts only)."""
        return WorldView(self.world, self.bodies, self.poses, self.skip, self.t, self.pings, (*self.hidden, j),
                         self.motion)

    def active(self) -> list[int]:
        return [j for j in range(len(self.bodies)) if j != self.skip and j not in self.hidden]

    # ------------------------------------------------------------------ casts
    def cast(self, origins, directions, max_range: float = np.inf, times: Optional[np.ndarray] = None) -> Hits:
        """:meth:`World.cast` with the moving bodies at their poses of this view, or, with
        ``times`` (one per ray, s) and the view's ``motion``, at their pose at each ray's time
        (a laser's sweep): each body gets only the rays that pass its bounding sphere before
        their static hit."""
        static = self.world.cast(origins, directions, max_range)
        active = self.active()
        if not active:
            return static
        d = np.asarray(directions, dtype=np.float64).reshape(-1, 3)
        o = np.asarray(origins, dtype=np.float64).reshape(-1, 3)
        n2 = np.einsum("ij,ij->i", d, d)
        with np.errstate(all="ignore"):
            unit = d if np.all(np.abs(n2 - 1.0) <= 1e-12) else d / np.sqrt(n2)[:, None]
        reach = static.distance if max_range == np.inf else np.minimum(static.distance, max_range)
        dist = material = mesh = None
        wins = []
        for j in active:
            body = self.bodies[j]
            cand, pose = self._candidates(j, o, unit, reach, times)
            if cand.size == 0:
                continue
            oc = o if o.shape[0] == 1 else o[cand]
            t32, part, tri, n_b = body.cast_local(oc, unit[cand], pose, nthreads=_threads())
            t = t32.astype(np.float64)
            nearer = (part >= 0) & (t < reach[cand])
            if not nearer.any():
                continue
            sel = np.flatnonzero(nearer)
            k, part, t = cand[sel], part[sel], t[sel]
            if dist is None:
                dist, material, mesh = static.distance.copy(), static.material_id.copy(), static.mesh_id.copy()
                reach = reach.copy()
            dist[k] = reach[k] = t
            mesh[k] = self.offsets[j] + part
            material[k] = body.material_lut[part]
            phi = pose[:, 2] if pose.ndim == 2 else pose[2:3]
            c, s = cos_sin(phi[sel] if pose.ndim == 2 else phi)
            n = world_normals(n_b[sel], np.ascontiguousarray(unit[k]), c, s)
            wins.append((k, tri[sel], n, (o if o.shape[0] == 1 else o[k]) + unit[k] * t[:, None]))
        if dist is None:
            return static
        return _DeferredHits(dist, material_id=material, mesh_id=mesh, tail=_MergedTail(static, wins))

    def _candidates(self, j: int, o: np.ndarray, unit: np.ndarray, reach: np.ndarray,
                    times: Optional[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        """The rays body ``j`` may meet and the body's pose for them: the view's pose, or with
        ray ``times``, the pose at each candidate ray's time.  The candidates of a sweep are found
        against the path through ``SWEEP_KNOTS`` poses over the rays' times, the bounding sphere
        grown by the longest step between knots; a body standing still over the sweep is cast
        exactly as at the tick."""
        body, pose = self.bodies[j], self.poses[j]
        if times is None or self.motion is None:
            return body.candidates(o, unit, pose, reach), pose
        lo, hi = float(times.min()), float(times.max())
        kt = np.linspace(lo, hi, SWEEP_KNOTS) if hi > lo else np.array([lo])
        kp = self.motion.poses_at(j, kt)
        if np.all(kp == kp[0]):
            still = pose if np.array_equal(kp[0], pose) else kp[0]
            return body.candidates(o, unit, still, reach), still
        centres = np.column_stack([np.interp(times, kt, kp[:, 0]), np.interp(times, kt, kp[:, 1])])
        pad = float(np.hypot(np.diff(kp[:, 0]), np.diff(kp[:, 1])).max())
        cand = body.candidates(o, unit, centres, reach, pad)
        if cand.size == 0:
            return cand, pose
        at, inv = np.unique(times[cand], return_inverse=True)
        return cand, self.motion.poses_at(j, at)[inv]

    def cast_rays32(self, rays: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Open3D-style cast of (N, 6) float32 rays (unit directions): float32 ``t_hit`` (inf:
        miss), int32 geometry ids (entity index as in :attr:`entities`, -1: miss) and triangle ids."""
        t, gid, prim = self.world.cast_rays32(rays)
        t, gid, prim = t.copy(), gid.copy(), prim.copy()
        o32 = rays[:, :3]
        one = len(rays) > 0 and bool((o32 == o32[0]).all())           # a central camera: one viewpoint
        o = (o32[:1] if one else o32).astype(np.float64)
        d = rays[:, 3:].astype(np.float64)
        for j in self.active():
            cand = self.bodies[j].candidates(o, d, self.poses[j], t.astype(np.float64))
            if cand.size == 0:
                continue
            tb, part, tri, _ = self.bodies[j].cast_local(o if one else o[cand], d[cand], self.poses[j],
                                                         nthreads=_threads())
            nearer = (part >= 0) & (tb < t[cand])
            k = cand[nearer]
            t[k], gid[k], prim[k] = tb[nearer], self.offsets[j] + part[nearer], tri[nearer]
        return t, gid, prim

    # ------------------------------------------------------------------ geometry of the tick
    @property
    def entities(self) -> list:
        """The static entities, then every moving part posed at this view's tick."""
        if self._entities is None:
            ents = list(self.world.entities)
            for j, body in enumerate(self.bodies):
                for part, mesh in zip(body.parts, body.posed_meshes(self.poses[j])):
                    ents.append(Entity(f"{body.name}/{part.name}", "moving", part.material_id, mesh,
                                       obstacle=part.obstacle))
            self._entities = ents
        return self._entities


def _threads() -> int:
    return cast_threads()


def body_from_parts(world, name: str, parts, file: str, field: str, kind: str = "object") -> MovingBody:
    """A moving body from mesh entries (``MeshSpec``, posed in the body frame) whose materials
    are the world's; mesh files are found beside ``file``."""
    base = Path(file).resolve().parent if is_file(Path(file)) else world.base
    out, names = [], set()
    for i, m in enumerate(parts):
        f = f"{field}[{i}]"
        if m.material not in world.material_names:
            raise ConfigError(file, f"{f}.material", f"unknown material '{m.material}' (the world '{world.name}' "
                                                     f"defines: {', '.join(world.material_names)})")
        if m.name in names:
            raise ConfigError(file, f"{f}.name", f"part name '{m.name}' is used twice in '{name}'")
        names.add(m.name)
        if m.roof:
            raise ConfigError(file, f"{f}.roof", "a moving part cannot be a roof")
        out.append(MovingPart(m.name, world.material_names.index(m.material), placed_mesh(m, base, file, f),
                              obstacle=m.obstacle))
    return MovingBody(name, out, kind)
