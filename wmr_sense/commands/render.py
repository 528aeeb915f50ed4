"""``wmr-sense render SCENARIO --camera NAME --at X,Y,YAW_DEG --out img.png``: render one frame of a
scenario's camera (and optionally its panorama, a virtual perspective view and the depth)."""
from __future__ import annotations

import numpy as np

from ..errors import ConfigError


def register(sub) -> None:
    p = sub.add_parser("render", help="render a camera image of a scenario at a robot pose")
    p.add_argument("scenario", help="scenario file")
    p.add_argument("--camera", help="name of the camera sensor in the scenario (default: the first camera)")
    p.add_argument("--at", required=True, metavar="X,Y,YAW_DEG", help="robot pose in the world (m, m, deg)")
    p.add_argument("--out", required=True, help="PNG file for the camera image")
    p.add_argument("--supersample", type=int, help="rays per pixel side (overrides the sensor file)")
    p.add_argument("--depth-out", metavar="PNG", help="16-bit depth image in millimetres (0 = no hit)")
    p.add_argument("--panorama", metavar="PNG", help="omnidirectional cameras: cylindrical panorama")
    p.add_argument("--panorama-width", type=int, default=1440, help="panorama width in pixels (default 1440)")
    p.add_argument("--perspective", metavar="PAN_DEG,TILT_DEG,FOV_DEG",
                   help="omnidirectional cameras: a virtual perspective view (book 4.6)")
    p.add_argument("--perspective-out", metavar="PNG", help="where to write the perspective view")
    p.add_argument("--perspective-size", default="640x480", metavar="WxH", help="perspective view size (640x480)")
    p.set_defaults(func=run)


def _floats(text: str, n: int, option: str) -> list[float]:
    try:
        vals = [float(v) for v in text.split(",")]
    except ValueError:
        vals = []
    if len(vals) != n or not np.all(np.isfinite(vals)):
        raise ConfigError("<command line>", option, f"expected {n} comma-separated numbers, got {text!r}")
    return vals


def _write(path: str, image: np.ndarray) -> None:
    import cv2

    if not cv2.imwrite(path, image[:, :, ::-1] if image.ndim == 3 else image):
        raise ConfigError("<command line>", path, "cannot write the image (check the folder and the extension)")


def run(args) -> int:
    from ..sensors.base import Truth
    from ..sensors.cameras.omni import OmniCamera
    from ..sensors.cameras.render import Renderer
    from ..sensors.cameras.sensor import CameraSensor
    from ..sensors.cameras.unwarp import Unwarper
    from ..sim.scenario import load_scenario

    x, y, yaw = _floats(args.at, 3, "--at")
    if args.perspective and not args.perspective_out:
        raise ConfigError("<command line>", "--perspective-out", "--perspective needs --perspective-out")
    sc = load_scenario(args.scenario)
    cams = {n: s for n, s in sc.sensors.items() if isinstance(s, CameraSensor)}
    if not cams:
        raise ConfigError(args.scenario, "sensors", "the scenario has no camera sensor")
    name = args.camera or next(iter(cams))
    if name not in cams:
        raise ConfigError(args.scenario, "sensors", f"no camera '{name}' (cameras: {', '.join(cams)})")
    sensor = cams[name]
    if args.supersample is not None:
        if not 1 <= args.supersample <= 8:
            raise ConfigError("<command line>", "--supersample", "must be 1..8")
        sensor.renderer = Renderer(sensor.camera, sensor.spec.shading, args.supersample, sensor.spec.tile_rays)
    state = np.zeros(len(sc.robot.state_names))
    state[:3] = (x, y, np.radians(yaw))
    truth = Truth(0.0, state, np.zeros(3), np.zeros(0), np.zeros(0), sc.robot)
    res = sensor.render(truth, sc.world)
    _write(args.out, res.image)
    if args.depth_out:
        mm = np.where(np.isfinite(res.depth_m), np.clip(res.depth_m * 1000.0, 0, 65535), 0).astype(np.uint16)
        _write(args.depth_out, mm)
    omni = isinstance(sensor.camera, OmniCamera)
    if (args.panorama or args.perspective) and not omni:
        raise ConfigError("<command line>", "--panorama/--perspective", f"camera '{name}' is not omnidirectional")
    if args.panorama:
        _write(args.panorama, Unwarper.panorama(sensor.camera, args.panorama_width)(res.image))
    if args.perspective:
        pan, tilt, fov = _floats(args.perspective, 3, "--perspective")
        if not 1.0 <= fov <= 170.0:
            raise ConfigError("<command line>", "--perspective", "FOV_DEG must be within 1..170")
        try:
            w, h = (int(v) for v in args.perspective_size.lower().split("x"))
        except ValueError:
            raise ConfigError("<command line>", "--perspective-size", "expected WxH, e.g. 640x480") from None
        view = Unwarper.perspective(sensor.camera, w, h, np.radians(fov), np.radians(pan), np.radians(tilt))
        _write(args.perspective_out, view(res.image))
    print(f"{name}: {res.image.shape[1]}x{res.image.shape[0]} -> {args.out}"
          f" ({res.valid.mean() * 100:.0f}% of the pixels see through the optics)")
    return 0
