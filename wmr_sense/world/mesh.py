"""Triangle meshes without trimesh: what a world's entities need to be built, placed and cast.

Importing trimesh costs about half a second of every process start (it imports scipy.spatial).
A world whose meshes are PLY files and built-in primitives (the shipped office, the arena) is
built from :class:`TriMesh` alone; trimesh is imported only for what it alone reads or computes
(OBJ, STL, glTF and textures, cylinders and planes, watertightness, plane sections), and its meshes
satisfy :class:`MeshLike` too.

Every operation here is written as trimesh (5.x) writes it, so the vertices and faces are the
same bits as trimesh's (``tests/test_mesh_lite.py`` compares them): ``apply_transform``,
``icosphere`` (the icosahedron subdivided by splitting each edge at its midpoint, then pushed out
to the radius) and ``box``.
"""
from __future__ import annotations

from pathlib import Path
from typing import Optional, Protocol, runtime_checkable

import numpy as np

# the icosahedron of unit circumradius: (0, +-1, +-phi) and its cyclic permutations, normalized
_A, _B = 0.5257311121191336, 0.85065080835204
ICOSAHEDRON_VERTICES = np.array([[-_A, _B, 0.0], [_A, _B, 0.0], [-_A, -_B, 0.0], [_A, -_B, 0.0],
                                 [0.0, -_A, _B], [0.0, _A, _B], [0.0, -_A, -_B], [0.0, _A, -_B],
                                 [_B, 0.0, -_A], [_B, 0.0, _A], [-_B, 0.0, -_A], [-_B, 0.0, _A]])
ICOSAHEDRON_FACES = np.array([[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4],
                              [11, 10, 2], [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8],
                              [3, 8, 9], [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]], dtype=np.int64)
# the unit cube's corners (x, y, z in {0, 1}) and its 12 outward triangles, in trimesh's order
BOX_VERTICES = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [0.0, 1.0, 1.0],
                         [1.0, 0.0, 0.0], [1.0, 0.0, 1.0], [1.0, 1.0, 0.0], [1.0, 1.0, 1.0]])
BOX_FACES = np.array([[1, 3, 0], [4, 1, 0], [0, 3, 2], [2, 4, 0], [1, 7, 3], [5, 1, 4], [5, 7, 1], [3, 7, 2],
                      [6, 4, 2], [2, 7, 6], [6, 5, 4], [7, 5, 6]], dtype=np.int64)


@runtime_checkable
class MeshLike(Protocol):
    """What the simulator reads of an entity's mesh (a :class:`TriMesh` or a ``trimesh.Trimesh``)."""

    vertices: np.ndarray          # (n, 3) float64
    faces: np.ndarray             # (m, 3) int64, counter-clockwise seen from outside

    @property
    def bounds(self) -> np.ndarray: ...

    @property
    def face_normals(self) -> np.ndarray: ...

    def copy(self) -> "MeshLike": ...

    def apply_transform(self, matrix) -> "MeshLike": ...


class TriMesh:
    """Vertices and faces, as a world entity needs them (no caches, no visuals)."""

    __slots__ = ("vertices", "faces")

    def __init__(self, vertices, faces):
        self.vertices = np.ascontiguousarray(vertices, dtype=np.float64).reshape(-1, 3)
        self.faces = np.ascontiguousarray(faces, dtype=np.int64).reshape(-1, 3)

    @property
    def bounds(self) -> np.ndarray:
        """[[min x, y, z], [max x, y, z]] of the vertices."""
        return np.array([self.vertices.min(axis=0), self.vertices.max(axis=0)])

    @property
    def extents(self) -> np.ndarray:
        """Edge lengths of the axis-aligned bounding box."""
        return np.ptp(self.vertices, axis=0)

    @property
    def triangles(self) -> np.ndarray:
        return self.vertices[self.faces]

    @property
    def face_normals(self) -> np.ndarray:
        """Unit normals (right-hand rule over each face's vertex order)."""
        tri = self.triangles
        n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        length = np.linalg.norm(n, axis=1, keepdims=True)
        return np.divide(n, length, out=np.zeros_like(n), where=length > 0)

    def copy(self) -> "TriMesh":
        return TriMesh(self.vertices.copy(), self.faces.copy())

    def apply_transform(self, matrix) -> "TriMesh":
        """Move by a 4x4 homogeneous ``matrix``; a mirroring one reverses the faces' order so that
        they keep facing outward (trimesh's arithmetic, bit for bit)."""
        matrix = np.asanyarray(matrix, order="C", dtype=np.float64)
        if matrix.shape != (4, 4):
            raise ValueError("transformation matrix must be (4, 4)")
        if float(np.ptp(matrix - np.eye(4))) < 1e-8:
            return self
        if np.abs(matrix - np.eye(4)).max() >= 1e-8:      # trimesh's transform_points skips near-identities
            stack = np.column_stack((self.vertices, np.ones(len(self.vertices))))
            vertices = np.dot(matrix, stack.T).T[:, :3]
        else:
            vertices = self.vertices.copy()
        has_rotation = not float(np.ptp(matrix[:3, :3] - np.eye(3))) < 1e-6
        if has_rotation and bool(np.linalg.det(matrix[:3, :3]) < 0.0):
            self.faces = np.ascontiguousarray(np.fliplr(self.faces))
        self.vertices = np.ascontiguousarray(vertices, dtype=np.float64)
        return self

    def apply_translation(self, translation) -> "TriMesh":
        matrix = np.eye(4)
        matrix[:3, 3] = np.asanyarray(translation, dtype=np.float64)
        return self.apply_transform(matrix)

    def apply_scale(self, scale: float) -> "TriMesh":
        matrix = np.eye(4)
        if np.any(scale != 1):
            matrix[:3, :3] *= scale
        return self.apply_transform(matrix)

    def to_trimesh(self):
        """The same triangles as a ``trimesh.Trimesh`` (imports trimesh), for what only it computes."""
        import trimesh
        return trimesh.Trimesh(self.vertices, self.faces, process=False)


def as_trimesh(mesh: MeshLike):
    """``mesh`` as a ``trimesh.Trimesh`` (itself when it is one)."""
    return mesh.to_trimesh() if isinstance(mesh, TriMesh) else mesh


def box(extents) -> TriMesh:
    """A box centred on the origin with edge lengths ``extents`` (x, y, z)."""
    extents = np.asanyarray(extents, dtype=np.float64)
    if extents.shape != (3,):
        raise ValueError("extents must be (3,)")
    vertices = BOX_VERTICES.copy()
    vertices -= 0.5
    vertices *= extents
    return TriMesh(vertices, BOX_FACES.copy())


def _subdivide(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Every triangle split into four at its edges' midpoints (one new vertex per edge)."""
    edges = np.sort(faces[:, [0, 1, 1, 2, 2, 0]].reshape((-1, 2)), axis=1)
    # one key per edge, as trimesh's row hash packs two 32-bit columns (the order of np.unique)
    key = np.zeros(len(edges), dtype=np.uint64)
    for offset, column in enumerate((edges.T + (2 ** 31)).astype(np.uint64)):
        np.bitwise_xor(key, column << np.uint64(offset * 32), out=key)
    _, unique, inverse = np.unique(key, return_index=True, return_inverse=True)
    mid = vertices[edges[unique]].mean(axis=1)
    m = inverse.reshape((-1, 3)) + len(vertices)
    f = np.column_stack([faces[:, 0], m[:, 0], m[:, 2], m[:, 0], faces[:, 1], m[:, 1],
                         m[:, 2], m[:, 1], faces[:, 2], m[:, 0], m[:, 1], m[:, 2]]).reshape((-1, 3))
    return np.vstack((vertices, mid)), np.vstack((faces[:0], f))


def _to_radius(vertices: np.ndarray, radius: float) -> np.ndarray:
    scalar = np.sqrt(np.dot(vertices ** 2, [1, 1, 1]))
    unit = vertices / scalar.reshape((-1, 1))
    vertices += unit * (radius - scalar).reshape((-1, 1))
    return vertices


def icosphere(subdivisions: int = 3, radius: float = 1.0) -> TriMesh:
    """The icosahedron subdivided ``subdivisions`` times, its vertices on the sphere of ``radius``
    (20 4^k faces, inside the sphere)."""
    radius, subdivisions = float(radius), int(subdivisions)
    vertices, faces = ICOSAHEDRON_VERTICES.copy(), ICOSAHEDRON_FACES.copy()
    for _ in range(subdivisions):
        vertices, faces = _subdivide(vertices, faces)
        vertices = _to_radius(vertices, radius)
    if subdivisions <= 0:
        vertices = _to_radius(vertices, radius)
    return TriMesh(vertices, faces)


# ---------------------------------------------------------------------------- PLY
_PLY_TYPES = {"float": "f4", "float32": "f4", "double": "f8", "float64": "f8", "uchar": "u1", "uint8": "u1",
              "char": "i1", "int8": "i1", "ushort": "u2", "uint16": "u2", "short": "i2", "int16": "i2",
              "uint": "u4", "uint32": "u4", "int": "i4", "int32": "i4"}


def read_ply(path: Path) -> Optional[TriMesh]:
    """The triangles of a binary PLY file whose only elements are ``vertex`` (x, y, z) and ``face``
    (one list of three indices each); None for any other PLY, or a header it cannot read (trimesh
    reads those, with their colours and other properties, or says what is wrong)."""
    with open(path, "rb") as fh:
        data = fh.read()
    end = data.find(b"end_header\n")
    if not data.startswith(b"ply\n") or end < 0:
        return None
    try:
        layout = _ply_layout(data[:end].decode("ascii", errors="replace").split("\n"))
    except (IndexError, KeyError, ValueError):
        return None
    if layout is None:
        return None
    (nv, vdt), (nf, fdt) = layout
    at = end + len(b"end_header\n")
    if len(data) < at + nv * vdt.itemsize + nf * fdt.itemsize:
        return None
    v = np.frombuffer(data, vdt, nv, at)
    f = np.frombuffer(data, fdt, nf, at + nv * vdt.itemsize)
    if not np.all(f["n"] == 3):
        return None
    vertices = np.column_stack([v["x"], v["y"], v["z"]]).astype(np.float64)
    return TriMesh(vertices, f["i"].astype(np.int64))


def _ply_layout(header: list[str]):
    """((vertex count, dtype), (face count, dtype)) of a bare-triangle binary PLY header, else None."""
    fmt_line = header[1].split()
    fmt = {"binary_little_endian": "<", "binary_big_endian": ">"}.get(fmt_line[1])
    if fmt_line[0] != "format" or fmt is None:
        return None
    elements: list[tuple[str, int, list[list[str]]]] = []
    for line in header[2:]:
        words = line.split()
        if not words or words[0] in ("comment", "obj_info"):
            continue
        if words[0] == "element" and len(words) == 3 and words[2].isdigit():
            elements.append((words[1], int(words[2]), []))
        elif words[0] == "property" and elements and len(words) >= 3:
            elements[-1][2].append(words[1:])
        else:
            return None
    if [e[0] for e in elements] != ["vertex", "face"]:
        return None
    (_, nv, vprops), (_, nf, fprops) = elements
    if any(len(p) != 2 for p in vprops) or [p[1] for p in vprops] != ["x", "y", "z"] \
            or len(fprops) != 1 or len(fprops[0]) != 4 or fprops[0][0] != "list" or fprops[0][3] not in ("vertex_indices", "vertex_index"):
        return None
    vdt = np.dtype([(p[1], fmt + _PLY_TYPES[p[0]]) for p in vprops])
    fdt = np.dtype([("n", fmt + _PLY_TYPES[fprops[0][1]]), ("i", fmt + _PLY_TYPES[fprops[0][2]], (3,))])
    return (nv, vdt), (nf, fdt)


__all__ = ["MeshLike", "TriMesh", "as_trimesh", "box", "icosphere", "read_ply"]
