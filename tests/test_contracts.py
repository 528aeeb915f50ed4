"""The extension contracts are declared, not probed for.

* no ``hasattr`` anywhere in the package: a capability is a declared attribute or a method of the
  base class (``RobotModel.has_reduced_dynamics``, ``RaySensor.reading_points``, ...);
* a robot model's ``has_reduced_dynamics`` says the truth: it is True exactly when the class
  overrides :meth:`RobotModel.reduced_dynamics`, and a model without it refuses the call;
* nothing outside ``wmr_sense.world`` reaches into a world's Open3D scene: renderers and sensors
  go through the :class:`wmr_sense.protocols.RayCaster` casts, which a world and a view of it with
  a moving body both provide, the raw float32 cast agreeing with ``cast`` ray for ray.
"""
from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest
import trimesh

from wmr_sense.registry import import_all
from wmr_sense.robots.base import ROBOT_TYPES, RobotModel

PKG = Path(__file__).resolve().parent.parent / "wmr_sense"


def _calls(name: str):
    for path in sorted(PKG.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == name:
                yield f"{path.relative_to(PKG.parent)}:{node.lineno}"


def test_no_hasattr_probes_in_the_package():
    assert list(_calls("hasattr")) == []


def test_the_scan_finds_calls():
    assert any(_calls("isinstance"))


def test_no_module_outside_world_touches_the_open3d_scene():
    found = []
    for path in sorted(PKG.rglob("*.py")):
        if path.parent.name == "world" and path.parent.parent == PKG:
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Attribute) and node.attr == "scene":
                found.append(f"{path.relative_to(PKG.parent)}:{node.lineno}")
    assert found == []


def test_reduced_dynamics_declaration_matches_the_models():
    import_all("wmr_sense.robots", ("base", "loader"))
    assert ROBOT_TYPES
    declared = {name for name, cls in ROBOT_TYPES.items() if cls.has_reduced_dynamics}
    provided = {name for name, cls in ROBOT_TYPES.items() if cls.reduced_dynamics is not RobotModel.reduced_dynamics}
    assert declared == provided
    assert "diff_drive_dynamic" in declared and "omni3_dynamic" not in declared and "diff_drive" not in declared


def test_a_robot_without_reduced_dynamics_refuses_the_call():
    from wmr_sense.robots import load_robot

    robot = load_robot("robots/pioneer.yaml")
    assert not robot.has_reduced_dynamics
    with pytest.raises(NotImplementedError, match="no reduced dynamics"):
        robot.reduced_dynamics()


def test_study_store_json_of_numpy_values():
    from wmr_sense.studies.store import dumps

    data = {"f": np.float64(0.1), "i": np.int32(-3), "b": np.bool_(True), "a": np.arange(3), "m": np.eye(2),
            "s": np.float32(0.5), "p": Path("x")}
    assert dumps(data) == '{"a":[0,1,2],"b":true,"f":0.1,"i":-3,"m":[[1.0,0.0],[0.0,1.0]],"p":"x","s":0.5}'


def test_world_and_its_views_are_ray_casters_whose_two_casts_agree():
    from wmr_sense.protocols import RayCaster
    from wmr_sense.world import World
    from wmr_sense.world.moving import MovingBody, MovingPart, WorldView

    world = World.load("office")
    x0, y0, _ = world.spec.start_pose
    box = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
    box.apply_translation((0.0, 0.0, 0.5))
    view = WorldView(world, [MovingBody("crate", [MovingPart("box", 0, box)])], np.array([[x0 + 1.5, y0, 0.3]]))
    rng = np.random.default_rng(4)
    d = rng.normal(size=(500, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    o = np.tile([x0, y0, 0.5], (500, 1))
    rays = np.hstack([o, d]).astype(np.float32)
    for caster in (world, view):
        assert isinstance(caster, RayCaster)
        hits = caster.cast(o, d)
        t32, entity, triangle = caster.cast_rays32(rays)
        assert t32.dtype == np.float32 and entity.dtype == np.int32 and triangle.dtype == np.int32
        np.testing.assert_array_equal(np.isfinite(t32), hits.hit)
        np.testing.assert_array_equal(entity, hits.mesh_id)
        np.testing.assert_array_equal(triangle, hits.primitive_id)
        np.testing.assert_allclose(t32[hits.hit], hits.distance[hits.hit], rtol=1e-5)
    assert hits.hit.mean() > 0.9                  # indoors: nearly every ray meets a wall, floor or ceiling
    assert np.any(hits.mesh_id == len(world.entities))     # some rays meet the crate in the view
