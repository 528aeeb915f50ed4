"""Where in a world a robot can stand: inside the world's extent and outside every obstacle."""
from __future__ import annotations

import numpy as np

from ..errors import ConfigError
from .mesh import as_trimesh

#: Height (m) at which a pose is tested against the obstacles: just above the floor.
PROBE_HEIGHT_M = 0.05


def inside_obstacles(world, pts: np.ndarray) -> np.ndarray:
    """A point is inside a closed obstacle when the first face a vertical ray meets, going up,
    has its outward normal pointing up (the ray leaves the solid through it)."""
    pts = np.asarray(pts, dtype=float).reshape(-1, 3)
    hits = world.cast(pts, np.tile([0.0, 0.0, 1.0], (len(pts), 1)), 1e4)
    inside = np.zeros(len(pts), dtype=bool)
    for k in np.flatnonzero(hits.hit):
        entity = world.entities[int(hits.mesh_id[k])]
        if entity.obstacle:
            inside[k] = entity.mesh.face_normals[int(hits.primitive_id[k])][2] > 0.0
    return inside


def check_free(world, x: float, y: float, file: str, field: str) -> None:
    """ConfigError unless (x, y) lies within the world's extent and outside every obstacle."""
    lo, hi = world.bounds[0], world.bounds[1]
    if not (lo[0] <= x <= hi[0] and lo[1] <= y <= hi[1]):
        raise ConfigError(file, field, f"({x:g}, {y:g}) lies outside the world '{world.name}' "
                                       f"(x {lo[0]:.2f}..{hi[0]:.2f} m, y {lo[1]:.2f}..{hi[1]:.2f} m)")
    p = np.array([x, y, PROBE_HEIGHT_M])
    for e in world.entities:
        lo_e, hi_e = e.mesh.bounds
        if e.obstacle and np.all(p >= lo_e) and np.all(p <= hi_e) and as_trimesh(e.mesh).is_watertight and _inside(e.mesh, p):
            raise ConfigError(file, field, f"({x:g}, {y:g}) lies inside the obstacle '{e.name}' of the world "
                                           f"'{world.name}'")


def _inside(mesh, p: np.ndarray) -> bool:
    """Whether ``p`` lies inside the closed ``mesh`` (Open3D's occupancy: ray parity)."""
    from ..open3d_loader import o3d

    scene = o3d.t.geometry.RaycastingScene()
    scene.add_triangles(o3d.core.Tensor(np.asarray(mesh.vertices, dtype=np.float32)),
                        o3d.core.Tensor(np.asarray(mesh.faces, dtype=np.uint32)))
    return bool(scene.compute_occupancy(o3d.core.Tensor(p[None].astype(np.float32))).numpy()[0] > 0.5)
