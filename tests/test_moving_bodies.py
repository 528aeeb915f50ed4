"""Moving bodies: scripted objects seen by the laser and the camera at their pose of the tick
(against exact ray-box intersections and a second casting method), collisions with them, and
their validation."""
from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest
import yaml

from wmr_sense.cli import main
from wmr_sense.errors import ConfigError
from wmr_sense.sim.loop import Simulation
from wmr_sense.sim.scenario import load_scenario
from wmr_sense.world import World
from wmr_sense.world.moving import MovingBody, MovingPart, WorldView, planar_tf
from wmr_sense.world.primitives import box

ROOT = Path(__file__).resolve().parent.parent
BOX = (0.4, 0.8, 0.6)          # the object's size (m): x along its heading
BOX_Z = 0.3                    # its centre height (m)

SCENARIO = {
    "name": "moving_test",
    "world": "calibration",
    "robot": str(ROOT / "robots/diff_drive.yaml"),
    "start_pose": [0.0, 0.0, 0.0],
    "duration_s": 2.0,
    "seed": 1,
    "physics_rate_hz": 100,
    "feedback": "truth",
    "sensors": {"lidar": {"spec": str(ROOT / "sensors/laser_indoor.yaml"), "mount": {"xyz": [0, 0, 0.3]},
                          "overrides": {"noise": [], "mixed_pixels": False, "scan_period_s": 0.0,
                                        "detect_range_m": None}}},
    "controller": {"type": "lyapunov_tracking", "rate_hz": 20, "K_x": 1.0, "K_phi": 3.0},
    "reference": {"type": "line", "start": [0, 0], "speed_m_s": 0.0},
    "objects": [{"name": "cart",
                 "parts": [{"name": "body", "box": {"size": list(BOX)}, "pose": {"xyz": [0, 0, BOX_Z]},
                            "material": "wall_matte"}],
                 # a circle of 2 m about the robot, counter-clockwise at 0.8 m/s: the box turns with it
                 "reference": {"type": "circle", "center": [0, 0], "radius_m": 2.0, "speed_m_s": 0.8,
                               "phase_deg": -20.0}}],
}


def _scenario(tmp_path, data, name="s.yaml"):
    p = tmp_path / name
    p.write_text(yaml.safe_dump(data))
    return load_scenario(p)


def ray_box(o, d, pose, size, zc, centre=(0.0, 0.0)):
    """Exact distance along unit rays d from o to a box (size; centre (x, y) in the body frame at
    height zc) on a body at planar pose (slab method in the box frame); inf where it misses."""
    R, p = planar_tf(pose)
    ob = (o - p) @ R - np.array([centre[0], centre[1], zc])
    db = d @ R
    half = np.asarray(size) / 2.0
    with np.errstate(divide="ignore", invalid="ignore"):
        t1, t2 = (-half - ob) / db, (half - ob) / db
    tmin = np.nanmax(np.minimum(t1, t2), axis=1)
    tmax = np.nanmin(np.maximum(t1, t2), axis=1)
    return np.where((tmax >= tmin) & (tmax > 0), np.maximum(tmin, 0.0), np.inf)


def test_laser_sees_the_scripted_box_at_its_pose_of_the_scan(tmp_path):
    sc = _scenario(tmp_path, SCENARIO)
    log = Simulation(sc).run().log
    still = copy.deepcopy(SCENARIO)
    still.pop("objects")
    empty = {m.time_s: m.value for m in Simulation(_scenario(tmp_path, still, "still.yaml")).run().log.measurements}
    lidar = sc.sensors["lidar"]
    d = np.stack([np.cos(lidar.bearings), np.sin(lidar.bearings), np.zeros(lidar.n_beams)], axis=1)
    o = np.array([0.0, 0.0, 0.3])
    ref = sc.body_refs[0]
    n_seen = 0
    for m in log.measurements:
        exact = ray_box(o[None, :], d, ref.sample(m.time_s).pose, BOX, BOX_Z)
        on_box = exact < empty[m.time_s]
        assert 20 < on_box.sum() < 200              # the box (about 23 deg wide at 2 m) is in every scan
        np.testing.assert_allclose(m.value[on_box], exact[on_box], atol=2e-4)
        np.testing.assert_array_equal(m.value[~on_box], empty[m.time_s][~on_box])
        n_seen += 1
    assert n_seen == 21
    # the box moved: the beams it covers at the end are not those at the start
    first, last = (ray_box(o[None, :], d, ref.sample(t).pose, BOX, BOX_Z) < 5 for t in (0.0, 2.0))
    assert not np.any(first & last)


def _bodies(world):
    mat = world.material_names.index("wood")
    parts = [MovingPart("base", mat, box((0.6, 0.4, 0.5))), MovingPart("mark", world.material_names.index("glass"),
                                                                      box((0.02, 0.2, 0.2)), obstacle=False)]
    parts[0].mesh.apply_translation([0, 0, 0.25])
    parts[1].mesh.apply_translation([-0.31, 0, 0.6])
    return [MovingBody("a", parts), MovingBody("b", [MovingPart("c", mat, box((0.3, 0.3, 1.0)))])]


def test_per_body_casting_equals_a_rebuilt_scene_of_the_posed_bodies():
    world = World.load("calibration")
    bodies = _bodies(world)
    poses = np.array([[1.0, 0.5, 0.7], [-1.5, -1.0, -2.0]])
    view = WorldView(world, bodies, poses)
    rng = np.random.default_rng(3)
    d = rng.normal(size=(4000, 3))
    d[:, 2] *= 0.3
    o = np.array([[0.0, 0.0, 0.4]])
    hits = view.cast(o, d, max_range=4.5)
    # the second method: one Open3D scene of every entity posed at the tick (view.entities), cast raw
    from wmr_sense.open3d_loader import o3d

    scene = o3d.t.geometry.RaycastingScene()
    for e in view.entities:
        scene.add_triangles(o3d.core.Tensor(np.asarray(e.mesh.vertices, dtype=np.float32)),
                            o3d.core.Tensor(np.asarray(e.mesh.faces, dtype=np.uint32)))
    unit = d / np.linalg.norm(d, axis=1, keepdims=True)
    rays = np.hstack([np.broadcast_to(o, d.shape), unit]).astype(np.float32)
    ans = scene.cast_rays(o3d.core.Tensor(rays))
    t = ans["t_hit"].numpy().astype(float)
    gid = ans["geometry_ids"].numpy().view(np.int32).copy()
    gid[t > 4.5] = -1
    t[t > 4.5] = np.inf
    np.testing.assert_allclose(hits.distance, t, atol=1e-5)
    np.testing.assert_array_equal(hits.mesh_id, gid)
    n_static = len(world.entities)
    moving = hits.mesh_id >= n_static
    assert moving.sum() > 50 and set(np.unique(hits.mesh_id[moving])) == {n_static, n_static + 1, n_static + 2}
    # distances, normals and materials of the posed parts (exact ray-box intersections)
    ents = view.entities
    boxes = {n_static: (0, (0.6, 0.4, 0.5), 0.25, (0, 0)), n_static + 1: (0, (0.02, 0.2, 0.2), 0.6, (-0.31, 0)),
             n_static + 2: (1, (0.3, 0.3, 1.0), 0.0, (0, 0))}
    for i in np.flatnonzero(moving):
        j, size, zc, c = boxes[hits.mesh_id[i]]
        exact = ray_box(o, unit[i:i + 1], poses[j], size, zc, c)[0]
        assert abs(hits.distance[i] - exact) < 1e-5
        assert hits.normal[i] @ unit[i] <= 0 and abs(np.linalg.norm(hits.normal[i]) - 1) < 1e-6
        assert hits.material_id[i] == ents[hits.mesh_id[i]].material_id
    np.testing.assert_allclose(hits.point[moving], o + unit[moving] * hits.distance[moving, None], atol=1e-9)
    # the raw float32 seam gives the same nearest hits
    t32, g32, _ = view.cast_rays32(rays)
    g32 = g32.copy()
    g32[t32 > 4.5] = -1
    np.testing.assert_array_equal(g32, gid)
    # a skipped body (a robot's own) is not seen
    own = WorldView(world, bodies, poses, skip=0).cast(o, d, max_range=4.5)
    assert not np.any((own.mesh_id >= n_static) & (own.mesh_id < n_static + 2))


def test_camera_image_shows_the_moving_box(tmp_path):
    from wmr_sense.sensors.cameras.render import Renderer
    from wmr_sense.sensors.loader import mounted_sensor
    from wmr_sense.sensors.loader import MountEntry

    world = World.load("calibration")
    bodies = _bodies(world)
    cam = mounted_sensor("cam", MountEntry(spec=str(ROOT / "sensors/camera_pinhole_vga.yaml")), "<test>")
    tf = np.eye(4)
    tf[:3, 3] = [0.0, 0.0, 0.4]
    ren = Renderer(cam.camera)
    n_static = len(world.entities)
    for x_box in (2.0, 3.0):
        view = WorldView(world, bodies, np.array([[x_box, 0.0, 0.0], [-3.0, -3.0, 0.0]]))
        res = ren.render(view, tf)
        on = res.mesh_id == n_static          # the box's base part
        assert on.any()
        # the pixel at the image centre looks along +x at 0.4 m: it meets the box's face at x_box - 0.3
        h, w = res.depth_m.shape
        assert res.mesh_id[h // 2, w // 2] == n_static
        assert abs(res.depth_m[h // 2, w // 2] - (x_box - 0.3)) < 1e-3
        if x_box == 2.0:
            near = on.sum()
    assert on.sum() < near                    # farther away, smaller


def test_robot_stops_on_touching_a_moving_object(tmp_path):
    data = copy.deepcopy(SCENARIO)
    data["duration_s"] = 5.0
    # straight at the standing robot (radius 0.2 m) from 3 m at 1 m/s: its face (0.2 m ahead of
    # its centre) reaches 0.2 m from the robot's centre at t = 2.6 s
    data["objects"][0]["reference"] = {"type": "line", "start": [3.0, 0.0], "heading_deg": 180.0, "speed_m_s": 1.0}
    sim = Simulation(_scenario(tmp_path, data))
    res = sim.run()
    ev = res.log.events[0]
    assert ev["kind"] == "collision" and ev["body"] == "cart" and "moving body 'cart'" in ev["message"]
    assert abs(ev["time_s"] - 2.6) <= 0.011
    assert not res.completed
    # skipped queries change nothing: the same first contact with a check that queries every tick
    assert sim.moving_collision.queries < 0.5 * 260
    from wmr_sense.sim.collision import CollisionCheck, MovingCollision

    sc = _scenario(tmp_path, data, "every.yaml")
    every = Simulation(sc)
    every.moving_collision = MovingCollision(CollisionCheck(sc.world, sc.robot.footprint, margin_m=np.inf), sc.bodies)
    assert every.run().log.events == res.log.events
    assert every.moving_collision.queries == 1 + round(ev["time_s"] * 100)     # t = 0 and every step to it


def test_bad_moving_objects_are_one_line_errors(tmp_path, capsys):
    cases = [
        (("objects", 0, "parts", 0, "material"), "nosuch", "objects[0].parts[0].material"),
        (("objects", 0, "reference", "type"), "zigzag", "objects[0].reference.type"),
        (("objects", 0, "parts"), [], "objects.0.parts"),
    ]
    for path, value, field in cases:
        data = copy.deepcopy(SCENARIO)
        node = data
        for k in path[:-1]:
            node = node[k]
        node[path[-1]] = value
        p = tmp_path / "bad.yaml"
        p.write_text(yaml.safe_dump(data))
        with pytest.raises(ConfigError) as err:
            load_scenario(p)
        assert err.value.field.replace("[", ".").replace("]", "") == field.replace("[", ".").replace("]", ""), \
            err.value.line()
        assert main(["validate", str(p)]) == 2
        out = capsys.readouterr().err.strip().splitlines()
        assert len(out) == 1 and out[0].startswith("error: ")


def test_world_file_moving_objects_are_seen_and_checked(tmp_path):
    """``moving:`` in world.yaml: the same object as the scenario's, its errors named in the world file."""
    src = ROOT / "worlds/calibration"
    world = yaml.safe_load((src / "world.yaml").read_text())
    for m in world["meshes"]:
        if "file" in m:
            m["file"] = str(src / m["file"])
    world["moving"] = copy.deepcopy(SCENARIO["objects"])
    (tmp_path / "w").mkdir()
    (tmp_path / "w/world.yaml").write_text(yaml.safe_dump(world))
    data = copy.deepcopy(SCENARIO)
    data.pop("objects")
    data["world"] = str(tmp_path / "w")
    sc = _scenario(tmp_path, data)
    assert [b.name for b in sc.bodies] == ["cart"]
    ref = copy.deepcopy(SCENARIO)
    a = Simulation(sc).run().log.measurements
    b = Simulation(_scenario(tmp_path, ref, "ref.yaml")).run().log.measurements
    assert all(np.array_equal(x.value, y.value) for x, y in zip(a, b)) and len(a) == len(b) == 21
    world["moving"][0]["reference"]["type"] = "zigzag"
    (tmp_path / "w/world.yaml").write_text(yaml.safe_dump(world))
    from wmr_sense.sim.scenario import _world_cached

    _world_cached.cache_clear()
    with pytest.raises(ConfigError) as err:
        _scenario(tmp_path, data)
    assert err.value.file.endswith("world.yaml") and err.value.field.startswith("moving[0].reference")


def test_a_robot_body_in_a_one_robot_run_is_seen_only_from_outside(tmp_path):
    """``body:`` on a single robot: its own sensors do not see it; a view with the own body (a
    sensor fixed in the world) does, at the robot's pose of the tick."""
    data = copy.deepcopy(SCENARIO)
    data.pop("objects")
    data["body_material"] = "wood"
    data["reference"] = {"type": "line", "start": [0, 0], "speed_m_s": 0.3}
    sc = _scenario(tmp_path, data)
    assert sc.own_body == 0 and [b.kind for b in sc.bodies] == ["robot"]
    sim = Simulation(sc)
    alone = copy.deepcopy(data)
    alone.pop("body_material")
    a = sim.run().log.measurements
    b = Simulation(_scenario(tmp_path, alone, "alone.yaml")).run().log.measurements
    assert all(np.array_equal(x.value, y.value) for x, y in zip(a, b)) and len(a) == len(b)
    view = sim._view
    assert view.with_own_body().skip is None and view.world.with_own_body() is view.world
    x = float(sim.state[0])
    down = view.with_own_body().cast([[x, 0.0, 2.0]], [[0.0, 0.0, -1.0]])
    assert abs(down.distance[0] - (2.0 - 0.15)) < 1e-5          # the footprint cylinder's top, 0.15 m high
    assert view.cast([[x, 0.0, 2.0]], [[0.0, 0.0, -1.0]]).distance[0] > 1.99   # its own view: the floor
