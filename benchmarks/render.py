"""Camera rendering speed: a full 640x480 render (rays, cast, shading, images) against the raw
Open3D RaycastingScene cast of exactly the same rays, in the same run.

    python benchmarks/render.py [--world office] [--repeats 9] [--supersample 1] [--large]

Prints per camera: the median render time, the median raw cast time, their ratio (target
<= 1.5), frames per second, and the first frame (which also lifts and caches the rays).
``--large`` also renders one 4096 x 4096 omnidirectional frame and reports its peak memory.
"""
from __future__ import annotations

import argparse
import resource
import statistics
import time

import numpy as np
import open3d as o3d

from wmr_sense.config import PROJECT_ROOT
from wmr_sense.sensors import MountSpec, Truth, load_sensor_file
from wmr_sense.sensors.cameras.render import Renderer
from wmr_sense.world import World


def bench(name: str, sensor_file: str, mount: MountSpec, world: World, pose, repeats: int, ss: int) -> None:
    sensor = load_sensor_file(PROJECT_ROOT / "sensors" / sensor_file)
    sensor.mount = mount
    sensor.mount_tf = mount.transform()
    truth = Truth(0.0, np.array(pose, dtype=float), np.zeros(3), np.zeros(2), np.zeros(2))
    renderer = Renderer(sensor.camera, sensor.spec.shading, ss, sensor.spec.tile_rays)
    tf = sensor.sensor_tf(truth)
    t0 = time.perf_counter()
    res = renderer.render(world, tf)
    first = time.perf_counter() - t0
    tensors = [o3d.core.Tensor.from_numpy(r) for r in renderer.world_rays(tf)]
    n_rays = sum(len(r) for r in tensors)
    t_render, t_cast = [], []
    for _ in range(repeats):          # interleaved, so load changes hit both alike
        t0 = time.perf_counter()
        renderer.render(world, tf)
        t_render.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        for tensor in tensors:
            world.scene.cast_rays(tensor)
        t_cast.append(time.perf_counter() - t0)
    r, c = statistics.median(t_render), statistics.median(t_cast)
    print(f"{name:26s} {sensor.camera.width}x{sensor.camera.height} ss={ss} rays {n_rays:7d} | "
          f"render median {r * 1e3:6.1f} ms (min {min(t_render) * 1e3:6.1f}) | raw cast median {c * 1e3:6.1f} ms "
          f"(min {min(t_cast) * 1e3:6.1f}) | ratio of medians {r / c:4.2f}, of minima "
          f"{min(t_render) / min(t_cast):4.2f} | {1.0 / r:5.1f} fps | first frame {first * 1e3:6.0f} ms")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--world", default="office")
    ap.add_argument("--repeats", type=int, default=9)
    ap.add_argument("--supersample", type=int, default=1)
    ap.add_argument("--large", action="store_true")
    args = ap.parse_args()
    world = World.load(args.world)
    x, y, yaw = world.spec.start_pose
    pose = (x, y, np.radians(yaw))
    print(f"world {args.world}: {sum(len(e.mesh.faces) for e in world.entities)} triangles, "
          f"{len(world.entities)} meshes; pose {pose}")
    omni_mount = MountSpec(xyz=(0.0, 0.0, 0.5))
    pin_mount = MountSpec(xyz=(0.2, 0.0, 0.45), rpy_deg=(0.0, 5.0, 0.0))
    bench("omni hyperbolic (Ex. 4.1)", "omni_hyperbolic.yaml", omni_mount, world, pose, args.repeats, args.supersample)
    bench("omni parabolic", "omni_parabolic.yaml", omni_mount, world, pose, args.repeats, args.supersample)
    bench("omni spherical (traced)", "omni_spherical.yaml", omni_mount, world, pose, args.repeats, args.supersample)
    bench("pinhole VGA (distorted)", "camera_pinhole_vga.yaml", pin_mount, world, pose, args.repeats,
          args.supersample)
    if args.large:
        from wmr_sense.sensors.cameras.design import design_hyperbolic
        from wmr_sense.sensors.cameras.hyperbolic import hyperbolic_camera
        d = design_hyperbolic(0.008, 0.030, 2048, 1.0e-5 * 240 / 2048, 1.2)
        cam = hyperbolic_camera(d.p, d.q, 0.008, 1.0e-5 * 240 / 2048, 0.030, 4096, 4096)
        before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        t0 = time.perf_counter()
        res = Renderer(cam).render(world, omni_mount.transform() @ np.array(
            [[np.cos(pose[2]), -np.sin(pose[2]), 0, x], [np.sin(pose[2]), np.cos(pose[2]), 0, y],
             [0, 0, 1, 0], [0, 0, 0, 1]]))
        dt = time.perf_counter() - t0
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        out_mb = (res.image.nbytes + res.depth_m.nbytes + res.valid.nbytes + res.mesh_id.nbytes) / 2**20
        print(f"omni hyperbolic 4096x4096: {dt:.1f} s, peak RSS {peak / 1024:.0f} MB (was {before / 1024:.0f} MB; "
              f"the result images themselves take {out_mb:.0f} MB)")


if __name__ == "__main__":
    main()
