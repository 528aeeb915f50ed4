"""Shared fixtures: the project root and small scenario files written to temp folders."""
from __future__ import annotations

from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture
def root() -> Path:
    return ROOT


@pytest.fixture
def default_scenario_data() -> dict:
    return yaml.safe_load((ROOT / "scenarios" / "default.yaml").read_text())


@pytest.fixture
def write_scenario(tmp_path):
    """Write a scenario mapping to a temp file (robot and world paths made absolute)."""

    def _write(data: dict, name: str = "scenario.yaml") -> Path:
        data = dict(data)
        if isinstance(data.get("robot"), str):
            data["robot"] = str(ROOT / data["robot"])
        p = tmp_path / name
        p.write_text(yaml.safe_dump(data, sort_keys=False))
        return p

    return _write


def write_room_walls(folder: Path) -> None:
    """``walls.ply`` in ``folder``: the four 2 m walls of a 10 m x 10 m room (inner faces x, y = +-5)."""
    import trimesh

    walls = []
    for cx, cy, sx, sy in [(5.1, 0, 0.2, 10.4), (-5.1, 0, 0.2, 10.4), (0, 5.1, 10.4, 0.2), (0, -5.1, 10.4, 0.2)]:
        b = trimesh.creation.box(extents=[sx, sy, 2.0])
        b.apply_translation([cx, cy, 1.0])
        walls.append(b)
    trimesh.util.concatenate(walls).export(folder / "walls.ply")


@pytest.fixture(scope="session")
def box_world(tmp_path_factory) -> Path:
    """A test-local world of known geometry: a 10 m x 10 m room (inner faces x, y = +-5),
    walls 2 m high, and a pillar of radius 0.3 m at (2, 2)."""
    import trimesh

    folder = tmp_path_factory.mktemp("box_world")
    write_room_walls(folder)
    floor = trimesh.creation.box(extents=[10.0, 10.0, 0.1])
    floor.apply_translation([0, 0, -0.05])
    floor.export(folder / "floor.ply")
    pillar = trimesh.creation.cylinder(radius=0.3, height=2.0, sections=64)
    pillar.apply_translation([2.0, 2.0, 1.0])
    pillar.export(folder / "pillar.ply")
    world = {
        "name": "box_world",
        "materials": {"matte": {"color": [0.8, 0.8, 0.8]}, "floor": {"color": [0.5, 0.5, 0.5], "friction": 0.7}},
        "meshes": [{"name": "walls", "file": "walls.ply", "material": "matte"},
                   {"name": "floor", "file": "floor.ply", "material": "floor", "obstacle": False},
                   {"name": "pillar", "file": "pillar.ply", "material": "matte"}],
        "start_pose": [0.0, 0.0, 0.0],
    }
    (folder / "world.yaml").write_text(yaml.safe_dump(world, sort_keys=False))
    return folder / "world.yaml"
