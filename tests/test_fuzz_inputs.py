"""Property-based fuzzing of every shipped YAML file and of the mesh files a world refers to:
whatever the mutation, loading a file as ``wmr-sense validate`` does either succeeds or raises a
ConfigError with one bounded line, never another exception, within a time bound (Hypothesis'
deadline).  Seeded (derandomized); a longer run is in the slow suite."""
import math
import os
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from wmr_sense.commands.validate import check
from wmr_sense.config import parse_yaml_text
from wmr_sense.errors import ConfigError

ROOT = Path(__file__).resolve().parent.parent
DATA_DIRS = ("worlds", "robots", "sensors", "estimators", "scenarios", "studies")
SHIPPED = sorted(str(p.relative_to(ROOT)) for d in DATA_DIRS for p in (ROOT / d).rglob("*.yaml"))
MESHES = ["worlds/open_plane/floor.ply", "worlds/office/wall_n.ply", "worlds/calibration/pillar.obj",
          "worlds/calibration/metal_cabinet.stl"]
DEADLINE_MS = 20_000        # one load, however bad the file (a hang or a blow-up fails)


def _mirror(base: Path, rel: str) -> Path:
    """A copy of the project's data folders under ``base`` in which ``rel`` may be rewritten:
    real folders along ``rel``'s path, symbolic links to everything else, so the file's relative
    references (meshes, ``../scenarios/...``) resolve as in the project."""
    parts = Path(rel).parts
    src, dst = ROOT, base
    for depth, part in enumerate(parts):
        dst.mkdir(exist_ok=True)
        for entry in (DATA_DIRS if depth == 0 else os.listdir(src)):
            if entry != part and not (dst / entry).exists():
                (dst / entry).symlink_to(src / entry)
        src, dst = src / part, dst / part
    return dst


@pytest.fixture(scope="module")
def sandbox(tmp_path_factory):
    base = tmp_path_factory.mktemp("fuzz")
    return {rel: _mirror(base / f"t{i}", rel) for i, rel in enumerate(SHIPPED)}


def _assert_loads_or_refuses(path: Path) -> None:
    try:
        check(str(path))
    except ConfigError as exc:
        line = exc.line()
        assert "\n" not in line and "\r" not in line and len(line) < 2000, line


def _paths(node, prefix=()):
    """Every key/index path of a parsed document (the root is ``()``)."""
    yield prefix
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _paths(v, prefix + (i,))


def _get(node, path):
    for k in path:
        node = node[k]
    return node


NUMBERS = st.sampled_from([0, -1, 1, 2**63, -(2**63), 10**40, 1e308, -1e308, 1e-300, -1e-300, 5e-10, 1e19,
                           math.inf, -math.inf, math.nan, -0.0, 0.5, 3])
TEXT = st.one_of(st.text(max_size=20), st.sampled_from(["x" * 300, "a/" * 200, "..", "é\u2028\x00\n\r",
                                                        "sensors/gyro_mems.yaml", "office", "!!binary"]))
SCALARS = st.one_of(NUMBERS, TEXT, st.booleans(), st.none())
VALUES = st.recursive(SCALARS, lambda kids: st.one_of(st.lists(kids, max_size=4),
                                                      st.dictionaries(st.text(max_size=6), kids, max_size=4)),
                      max_leaves=8)


@st.composite
def mutated_text(draw, rel: str) -> str:
    """The file's text after one or a few of the mutations a fuzzer (and a user) makes."""
    text = (ROOT / rel).read_text()
    for _ in range(draw(st.integers(1, 3))):
        text = draw(_one_mutation(text))
    return text


@st.composite
def _one_mutation(draw, text: str) -> str:
    kind = draw(st.sampled_from(["delete", "replace", "nest", "alias", "duplicate_line", "truncate",
                                 "flip", "deep", "bomb", "insert_key"]))
    lines = text.splitlines(keepends=True)
    if kind in ("delete", "replace", "nest", "alias", "insert_key"):
        try:     # the project's loader: an earlier bomb or deep nesting is not expanded here
            data = parse_yaml_text(text)
        except Exception:
            return text
        paths = list(_paths(data))
        path = draw(st.sampled_from(paths))
        parent, key = (_get(data, path[:-1]), path[-1]) if path else (None, None)
        if kind == "delete" and parent is not None:
            del parent[key]
        elif kind == "replace" and parent is not None:
            parent[key] = draw(VALUES)
        elif kind == "nest" and parent is not None:
            parent[key] = draw(st.sampled_from([[parent[key]], {"value": parent[key]}]))
        elif kind == "alias" and parent is not None:     # the same object twice: dumped as &id / *id
            other = draw(st.sampled_from(paths))
            if other and not (other[:len(path)] == path):
                _get(data, other[:-1])[other[-1]] = parent[key]
        elif kind == "insert_key" and isinstance(_get(data, path), dict):
            _get(data, path)[draw(st.sampled_from(["Kx", "type", "rate_hz", "sigma", "model", "meshes"]))] = \
                draw(VALUES)
        return yaml.safe_dump(data, allow_unicode=True) if isinstance(data, (dict, list)) else text
    if kind == "duplicate_line" and lines:
        i = draw(st.integers(0, len(lines) - 1))
        return "".join(lines[:i + 1] + [lines[i]] + lines[i + 1:])
    if kind == "truncate":
        return text[:draw(st.integers(0, len(text)))]
    if kind == "flip":
        raw = bytearray(text.encode("utf-8", errors="surrogateescape"))
        if raw:
            i = draw(st.integers(0, len(raw) - 1))
            raw[i] = draw(st.integers(0, 255))
        return raw.decode("utf-8", errors="surrogateescape")
    if kind == "deep":
        n = draw(st.sampled_from([63, 65, 600]))
        return text + f"\nextra_{n}: " + "[" * n + "]" * n + "\n"
    # a billion-laughs bomb bound to a key the file already has
    key = draw(st.sampled_from(["type", "model", "name", "meshes", "controller", "grid"]))
    bomb = ["b0: &b0 [x, x, x, x, x, x, x, x, x]"]
    bomb += [f"b{i}: &b{i} [{', '.join([f'*b{i - 1}'] * 9)}]" for i in range(1, 9)]
    return "\n".join(bomb) + f"\n{key}: *b8\n" + "".join(ln for ln in lines if not ln.startswith(f"{key}:"))


def _write(path: Path, text: str) -> None:
    path.write_bytes(text.encode("utf-8", errors="surrogateescape"))


def _fuzz_files(sandbox, data) -> None:
    rel = data.draw(st.sampled_from(SHIPPED), label="file")
    path = sandbox[rel]
    _write(path, data.draw(mutated_text(rel), label="text"))
    _assert_loads_or_refuses(path)


FUZZ = dict(deadline=DEADLINE_MS, derandomize=True, database=None, print_blob=True,
            suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                   HealthCheck.function_scoped_fixture, HealthCheck.filter_too_much])


@pytest.mark.timeout(600)      # a hang fails the test instead of stalling the suite
@settings(max_examples=300, **FUZZ)
@given(data=st.data())
def test_mutated_shipped_files_load_or_give_one_line(sandbox, data):
    _fuzz_files(sandbox, data)


@pytest.mark.slow
@pytest.mark.timeout(1800)
@settings(max_examples=2500, **FUZZ)
@given(data=st.data())
def test_mutated_shipped_files_load_or_give_one_line_long(sandbox, data):
    _fuzz_files(sandbox, data)


@pytest.fixture(scope="module")
def mesh_world(tmp_path_factory):
    base = tmp_path_factory.mktemp("meshfuzz")
    world = yaml.safe_load((ROOT / "worlds/open_plane/world.yaml").read_text())
    material = next(iter(world["materials"]))
    out = {}
    for i, rel in enumerate(MESHES):
        d = base / f"m{i}"
        d.mkdir()
        world["meshes"] = [{"name": "m", "file": "m" + Path(rel).suffix, "material": material, "obstacle": False}]
        (d / "world.yaml").write_text(yaml.safe_dump(world))
        out[rel] = d
    return out


def _mutated_mesh(data, raw: bytes) -> bytes:
    raw = bytearray(raw)
    for _ in range(data.draw(st.integers(1, 4), label="edits")):
        kind = data.draw(st.sampled_from(["flip", "truncate", "number", "garbage"]), label="kind")
        if kind == "flip" and raw:
            i = data.draw(st.integers(0, len(raw) - 1))
            raw[i] ^= 1 << data.draw(st.integers(0, 7))
        elif kind == "truncate":
            del raw[data.draw(st.integers(0, len(raw))):]
        elif kind == "number":     # an element count, an index or a coordinate in a text header/body
            digits = [i for i, b in enumerate(raw[:4096]) if chr(b).isdigit()]
            if digits:
                i = data.draw(st.sampled_from(digits))
                raw[i:i + 1] = data.draw(st.sampled_from([b"9999999", b"-1", b"nan", b"1e39", b"0"]))
        else:
            raw += data.draw(st.binary(max_size=64))
    return bytes(raw)


@pytest.mark.timeout(600)
@settings(max_examples=60, **FUZZ)
@given(data=st.data())
def test_mutated_mesh_files_load_or_give_one_line(mesh_world, data):
    rel = data.draw(st.sampled_from(MESHES), label="mesh")
    d = mesh_world[rel]
    (d / ("m" + Path(rel).suffix)).write_bytes(_mutated_mesh(data, (ROOT / rel).read_bytes()))
    _assert_loads_or_refuses(d / "world.yaml")
