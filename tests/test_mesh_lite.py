"""The trimesh-free meshes (wmr_sense/world/mesh.py) against trimesh itself, bit for bit: a world
built without trimesh must cast exactly as the one built with it."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh

from wmr_sense.world import mesh as lite
from wmr_sense.world.mesh import MeshLike, TriMesh, as_trimesh, read_ply

ROOT = Path(__file__).resolve().parents[1]
SHIPPED_PLY = sorted(ROOT.glob("worlds/*/*.ply"))


def same(a, b) -> None:
    assert a.vertices.dtype == b.vertices.dtype == np.float64
    assert np.array_equal(a.vertices, b.vertices)
    assert np.array_equal(a.faces, b.faces)


@pytest.mark.parametrize("k", range(6))
@pytest.mark.parametrize("radius", [1.0, 0.09, 2.5])
def test_icosphere_is_trimeshs(k, radius):
    same(lite.icosphere(k, radius), trimesh.creation.icosphere(subdivisions=k, radius=radius))


def test_icosphere_vertices_lie_on_the_sphere_and_faces_point_out():
    m = lite.icosphere(3, 0.7)
    np.testing.assert_allclose(np.linalg.norm(m.vertices, axis=1), 0.7, rtol=1e-15)
    centres = m.triangles.mean(axis=1)
    assert np.all(np.einsum("ij,ij->i", m.face_normals, centres) > 0)
    assert len(m.faces) == 20 * 4 ** 3 and len(m.vertices) == 10 * 4 ** 3 + 2   # Euler: V = F/2 + 2


@pytest.mark.parametrize("extents", [[1, 2, 3], [0.1, 0.2, 5.0], [1e-3, 7.0, 0.5]])
def test_box_is_trimeshs(extents):
    same(lite.box(extents), trimesh.creation.box(extents=np.asarray(extents, dtype=float)))
    np.testing.assert_array_equal(lite.box(extents).extents, extents)


def _random_transforms(n, seed=1):
    rng = np.random.default_rng(seed)
    for i in range(n):
        tf = np.eye(4)
        q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        q *= np.linalg.det(q) * (-1) ** i                      # a rotation, then a mirror, in turn
        tf[:3, :3] = q @ np.diag(rng.uniform(0.1, 3.0, 3))
        tf[:3, 3] = rng.normal(size=3)
        yield tf
    yield np.eye(4)                                            # identity: left alone
    tf = np.eye(4)
    tf[:3, 3] = [1.0, -2.0, 0.5]                               # translation only
    yield tf
    yield np.diag([1.0, -1.0, 1.0, 1.0])                       # a pure mirror reverses the faces


def test_apply_transform_scale_and_translation_are_trimeshs():
    flips = 0
    for tf in _random_transforms(40):
        a, b = lite.icosphere(2, 1.3), trimesh.creation.icosphere(2, 1.3)
        faces = a.faces.copy()
        a.apply_transform(tf), b.apply_transform(tf)
        same(a, b)
        flips += not np.array_equal(a.faces, faces)
        a.apply_scale(0.3), b.apply_scale(0.3)
        a.apply_translation([0.1, 0.2, -0.3]), b.apply_translation([0.1, 0.2, -0.3])
        same(a, b)
        np.testing.assert_allclose(a.face_normals, b.face_normals, atol=1e-12)
        np.testing.assert_array_equal(a.bounds, b.bounds)
    assert flips == 21                                         # the 20 mirrors and the pure one


def test_copy_is_independent():
    a = lite.box([1, 1, 1])
    b = a.copy()
    b.apply_translation([1.0, 0.0, 0.0])
    assert a.vertices[:, 0].min() == -0.5 and b.vertices[:, 0].min() == 0.5


@pytest.mark.parametrize("path", SHIPPED_PLY, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_shipped_ply_files_read_as_trimesh_reads_them(path):
    m = read_ply(path)
    assert m is not None
    same(m, trimesh.load(str(path), force="mesh", process=False))


def test_ply_files_with_other_properties_are_left_to_trimesh(tmp_path):
    box = trimesh.creation.box(extents=[1, 2, 3])
    box.visual.vertex_colors = [255, 0, 0, 255]
    colored = tmp_path / "colored.ply"
    colored.write_bytes(trimesh.exchange.ply.export_ply(box))
    assert read_ply(colored) is None
    ascii_ = tmp_path / "ascii.ply"
    ascii_.write_bytes(trimesh.exchange.ply.export_ply(trimesh.creation.box(), encoding="ascii"))
    assert read_ply(ascii_) is None
    quads = tmp_path / "quads.ply"
    quads.write_bytes(b"ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                      b"property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
                      + np.zeros(12, "<f4").tobytes() + bytes([4]) + np.arange(4, dtype="<i4").tobytes())
    assert read_ply(quads) is None
    short = tmp_path / "short.ply"
    short.write_bytes(quads.read_bytes()[:-8])
    assert read_ply(short) is None


def test_the_protocol_covers_both_kinds():
    assert isinstance(lite.box([1, 1, 1]), MeshLike)
    assert isinstance(trimesh.creation.box(), MeshLike)
    t = as_trimesh(lite.box([1, 2, 3]))
    assert isinstance(t, trimesh.Trimesh) and t.is_watertight
    assert as_trimesh(t) is t
    m = TriMesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [0, 1, 2])     # lists, a flat face list
    assert m.vertices.dtype == np.float64 and m.faces.dtype == np.int64 and m.faces.shape == (1, 3)
    np.testing.assert_array_equal(m.face_normals, [[0.0, 0.0, 1.0]])           # counter-clockwise: +z


def test_the_default_scenario_starts_without_trimesh():
    code = ("import sys\nfrom wmr_sense.sim.loop import run_loop\nfrom wmr_sense.sim.scenario import load_scenario\n"
            "run_loop(load_scenario('default', {'duration_s': 0.01}))\nprint('trimesh' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, check=True)
    assert out.stdout.strip().splitlines()[-1] == "False"


def _binary_ply(vertices, faces) -> bytes:
    head = (f"ply\nformat binary_little_endian 1.0\nelement vertex {len(vertices)}\nproperty float x\n"
            f"property float y\nproperty float z\nelement face {len(faces)}\n"
            "property list uchar int vertex_indices\nend_header\n").encode()
    body = np.asarray(vertices, "<f4").tobytes()
    for f in faces:
        body += bytes([3]) + np.asarray(f, "<i4").tobytes()
    return head + body


@pytest.mark.parametrize("bad, why", [([0, 1, 7], "face index outside its 3 vertices"),
                                      ([0, 1, -1], "face index outside its 3 vertices")])
def test_a_broken_binary_ply_is_refused_with_its_field(tmp_path, bad, why):
    import yaml

    from wmr_sense.errors import ConfigError
    from wmr_sense.world import World

    (tmp_path / "m.ply").write_bytes(_binary_ply([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [bad]))
    world = yaml.safe_load((ROOT / "worlds/open_plane/world.yaml").read_text())
    world["meshes"] = [{"name": "m", "file": "m.ply", "material": next(iter(world["materials"]))}]
    (tmp_path / "world.yaml").write_text(yaml.safe_dump(world))
    assert read_ply(tmp_path / "m.ply") is not None               # read without trimesh, then checked
    with pytest.raises(ConfigError) as e:
        World.load(tmp_path / "world.yaml")
    assert e.value.field == "meshes[0].file" and why in str(e.value)


def test_read_ply_never_raises_on_damaged_headers_or_data(tmp_path):
    """Fuzz: bytes of a valid file flipped, cut or repeated give a mesh or None, never an exception
    (anything it declines goes to trimesh, whose errors the loader reports)."""
    good = _binary_ply([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], [[0, 1, 2], [0, 2, 3]])
    rng = np.random.default_rng(7)
    p = tmp_path / "f.ply"
    for case in range(400):
        b = bytearray(good)
        kind = case % 3
        if kind == 0:
            for i in rng.integers(0, len(b), size=rng.integers(1, 4)):
                b[i] = int(rng.integers(0, 256))
        elif kind == 1:
            b = b[:int(rng.integers(0, len(b)))]
        else:
            i = int(rng.integers(0, len(b)))
            b = b[:i] + b[i:i + int(rng.integers(1, 20))] + b[i:]
        p.write_bytes(bytes(b))
        m = read_ply(p)
        assert m is None or isinstance(m, TriMesh)
