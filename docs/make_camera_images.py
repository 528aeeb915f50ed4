"""Regenerate the pictures of docs/cameras.md (docs/img/cameras_*.png).

    python docs/make_camera_images.py
"""
from __future__ import annotations

import cv2
import numpy as np

from wmr_sense.config import PROJECT_ROOT
from wmr_sense.sensors import MountSpec, Truth, load_sensor_file
from wmr_sense.sensors.cameras.render import Renderer
from wmr_sense.sensors.cameras.unwarp import Unwarper
from wmr_sense.world import World

OUT = PROJECT_ROOT / "docs" / "img"


def camera(file: str, z: float, light: dict, ss: int = 3, rpy=(0.0, 0.0, 0.0)):
    s = load_sensor_file(PROJECT_ROOT / "sensors" / file)
    s.mount = MountSpec(xyz=(0.0, 0.0, z), rpy_deg=rpy)
    s.mount_tf = s.mount.transform()
    s.renderer = Renderer(s.camera, s.spec.shading.model_copy(update=light), ss)
    return s


def save(name: str, image: np.ndarray) -> None:
    path = OUT / f"cameras_{name}.png"
    cv2.imwrite(str(path), image[:, :, ::-1], [cv2.IMWRITE_PNG_COMPRESSION, 9])
    print(f"{path.relative_to(PROJECT_ROOT)}  {image.shape[1]}x{image.shape[0]}  {path.stat().st_size // 1024} KB")


def views(world: World, tag: str, pose, persp, light: dict) -> None:
    truth = Truth(0.0, np.array(pose, dtype=float), np.zeros(3), np.zeros(2), np.zeros(2))
    omni = camera("omni_hyperbolic.yaml", 0.5, light)
    res = omni.render(truth, world)
    img = res.image
    save(f"{tag}_hyperbolic", img)
    save(f"{tag}_panorama", Unwarper.panorama(omni.camera, 1440)(img, res.valid))      # the command's defaults
    pan, tilt, fov = persp
    save(f"{tag}_perspective",
         Unwarper.perspective(omni.camera, 480, 360, np.radians(fov), np.radians(pan), np.radians(tilt))(img, res.valid))
    for file, name in (("omni_parabolic.yaml", "parabolic"), ("omni_spherical.yaml", "spherical")):
        save(f"{tag}_{name}", camera(file, 0.5, light).render(truth, world).image)
    pin = camera("camera_pinhole_vga.yaml", 0.45, light, rpy=(0.0, 5.0, 0.0))
    save(f"{tag}_pinhole", pin.render(truth, world).image)


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    lamp = {"light_position_m": (15.5, 3.5, 2.4), "ambient": 0.35, "light_intensity": 0.75, "shadows": True}
    sun = {"light_direction": (0.45, -0.35, 0.82), "ambient": 0.35, "light_intensity": 0.7, "shadows": True}
    views(World.load("office"), "office", (15.0, 3.0, np.radians(20.0)), (20.0, -8.0, 70.0), lamp)
    views(World.load("campus"), "campus", (2.0, -3.0, np.radians(60.0)), (30.0, 0.0, 80.0), sun)


if __name__ == "__main__":
    main()
