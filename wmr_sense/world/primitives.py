"""Geometric primitives of a world file, tessellated so that every point of every triangle lies
within :data:`TOLERANCE_M` of the analytic surface.

All are built in their own frame (the world file's ``pose`` and ``scale`` place them):

- box: centred on the origin, ``size`` [x, y, z];
- cylinder: axis z, centred, ``radius_m``, ``length_m`` (SDF's convention); n facets with the
  sagitta r (1 - cos(pi/n)) within the tolerance;
- sphere: centred, ``radius_m``: an icosphere subdivided until the distance from the centre to
  each face plane is within the tolerance of r;
- plane: a finite rectangle ``size`` [x, y] through the origin with the given ``normal``
  (default +z, SDF's convention), two triangles;
- extrusion: a simple 2-D polygon (counter-clockwise or clockwise, no holes) in the xy plane
  extruded from z = 0 to ``height_m`` (walls from a floor plan), caps by ear clipping.

Flat primitives are exact; the tolerance concerns curved surfaces.  With a ``scale``, the
tessellation is made for the largest scaled radius, so the bound still holds.  Boxes, spheres and
extrusions are built without trimesh (:mod:`.mesh`); cylinders and planes import it.
"""
from __future__ import annotations

import math

import numpy as np

from . import mesh as lite
from .mesh import MeshLike, TriMesh

#: Largest distance (m) between a tessellated surface and the analytic one it stands for.
#: Half of the 1 mm promised in the docs, so Embree's float32 rounding still fits.
TOLERANCE_M = 0.5e-3
MAX_FACETS = 8192
MAX_SUBDIVISIONS = 8


def cylinder_facets(radius: float, tol: float = TOLERANCE_M) -> int:
    """The fewest facets (>= 16) whose sagitta r (1 - cos(pi/n)) is within ``tol``."""
    if radius <= tol:
        return 16
    n = math.ceil(math.pi / math.acos(1.0 - tol / radius))
    return int(min(max(n, 16), MAX_FACETS))


def box(size) -> TriMesh:
    return lite.box(np.asarray(size, dtype=float))


def cylinder(radius: float, length: float, scale_max: float = 1.0) -> MeshLike:
    import trimesh

    n = cylinder_facets(radius * scale_max)
    # trimesh puts the vertices on the circle: the faces lie inside it by at most the sagitta
    return trimesh.creation.cylinder(radius=radius, height=length, sections=n)


def sphere(radius: float, scale_max: float = 1.0) -> TriMesh:
    """An icosphere fine enough for the tolerance (vertices on the sphere, faces inside it)."""
    r = radius * scale_max
    for k in range(MAX_SUBDIVISIONS + 1):
        m = lite.icosphere(subdivisions=k, radius=1.0)
        tri = m.triangles
        normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        normal /= np.linalg.norm(normal, axis=1, keepdims=True)
        plane_dist = np.abs(np.einsum("ij,ij->i", normal, tri[:, 0]))
        if r * (1.0 - plane_dist.min()) <= TOLERANCE_M or k == MAX_SUBDIVISIONS:
            m.apply_scale(radius)
            return m
    raise AssertionError("unreachable")


def plane(size, normal=(0.0, 0.0, 1.0)) -> MeshLike:
    import trimesh

    sx, sy = (float(v) for v in size)
    v = np.array([[-sx / 2, -sy / 2, 0.0], [sx / 2, -sy / 2, 0.0], [sx / 2, sy / 2, 0.0], [-sx / 2, sy / 2, 0.0]])
    m = trimesh.Trimesh(v, [[0, 1, 2], [0, 2, 3]], process=False)
    n = np.asarray(normal, dtype=float)
    n = n / np.linalg.norm(n)
    m.apply_transform(trimesh.geometry.align_vectors([0.0, 0.0, 1.0], n))
    return m


def polygon_area(poly: np.ndarray) -> float:
    """Signed area (positive counter-clockwise) of an (N, 2) polygon."""
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def simple_polygon_problem(poly: np.ndarray) -> str | None:
    """Why ``poly`` is not a simple polygon (None if it is): too few or repeated vertices, zero
    area, or two edges that cross."""
    n = len(poly)
    if n < 3:
        return "needs at least 3 vertices"
    if abs(polygon_area(poly)) < 1e-12:
        return "has zero area"
    edges = [(poly[i], poly[(i + 1) % n]) for i in range(n)]
    for i in range(n):
        if np.allclose(edges[i][0], edges[i][1]):
            return f"repeats vertex {i}"
        for j in range(i + 1, n):
            if j == i + 1 or (i == 0 and j == n - 1):
                continue
            if _segments_cross(*edges[i], *edges[j]):
                return f"edges {i} and {j} cross"
    return None


def _segments_cross(a, b, c, d) -> bool:
    def orient(p, q, r):
        return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])

    o1, o2, o3, o4 = orient(a, b, c), orient(a, b, d), orient(c, d, a), orient(c, d, b)
    return (o1 * o2 <= 0) and (o3 * o4 <= 0) and not (o1 == o2 == 0)


def ear_clip(poly: np.ndarray) -> np.ndarray:
    """Triangles (M, 3) of indices into a simple counter-clockwise polygon (N, 2)."""
    idx = list(range(len(poly)))
    tris = []
    guard = 0
    while len(idx) > 3 and guard < 10 * len(poly) ** 2:
        guard += 1
        for k in range(len(idx)):
            i0, i1, i2 = idx[k - 1], idx[k], idx[(k + 1) % len(idx)]
            a, b, c = poly[i0], poly[i1], poly[i2]
            cross = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
            if cross <= 1e-15:
                continue                                     # reflex (or straight) corner
            if any(_in_triangle(poly[j], a, b, c) for j in idx if j not in (i0, i1, i2)):
                continue
            tris.append((i0, i1, i2))
            idx.pop(k)
            break
        else:
            break
    if len(idx) == 3:
        tris.append(tuple(idx))
    return np.array(tris, dtype=np.int64)


def _in_triangle(p, a, b, c) -> bool:
    def side(p, q, r):
        return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])

    return side(a, b, p) >= 0 and side(b, c, p) >= 0 and side(c, a, p) >= 0


def extrusion(polygon, height: float) -> TriMesh:
    """A closed prism: the simple polygon (N, 2) from z = 0 to ``height``, faces outward."""
    poly = np.asarray(polygon, dtype=float)
    if polygon_area(poly) < 0:
        poly = poly[::-1]
    n = len(poly)
    caps = ear_clip(poly)
    bottom = np.column_stack([poly, np.zeros(n)])
    top = np.column_stack([poly, np.full(n, float(height))])
    v = np.vstack([bottom, top])
    faces = [caps[:, ::-1], caps + n]                           # bottom faces down, top faces up
    i = np.arange(n)
    j = (i + 1) % n
    faces.append(np.column_stack([i, j, j + n]))
    faces.append(np.column_stack([i, j + n, i + n]))
    return TriMesh(v, np.vstack(faces))
