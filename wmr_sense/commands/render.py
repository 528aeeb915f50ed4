"""``wmr-sense render SCENARIO --camera NAME --at X,Y,YAW_DEG --out img.png``: render one frame of a
scenario's camera (and optionally its panorama, a virtual perspective view and the depth).  Every
option is checked before anything is rendered; every file written is listed."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import ConfigError
from ..outputs import check_file, distinct, png_bytes, write_png, write_file
from ._args import CLI, numbers, pose, size, whole_in_range


def register(sub) -> None:
    p = sub.add_parser("render", help="render a camera image of a scenario at a robot pose")
    p.add_argument("scenario", help="scenario file")
    p.add_argument("--camera", help="name of the camera sensor in the scenario (default: the first camera)")
    p.add_argument("--at", required=True, metavar="X,Y,YAW_DEG", help="robot pose in the world (m, m, deg)")
    p.add_argument("--out", required=True, help="PNG file for the camera image")
    p.add_argument("--supersample", type=int, help="rays per pixel side (overrides the sensor file)")
    p.add_argument("--depth-out", metavar="PNG", help="16-bit depth image in millimetres (0 = no hit); a "
                                                      "colourised preview with a scale in metres is written "
                                                      "beside it as NAME.preview.png")
    p.add_argument("--panorama", metavar="PNG", help="omnidirectional cameras: cylindrical panorama")
    p.add_argument("--panorama-width", type=int, default=1440, help="panorama width in pixels, 16..8192 (default 1440)")
    p.add_argument("--perspective", metavar="PAN_DEG,TILT_DEG,FOV_DEG",
                   help="omnidirectional cameras: a virtual perspective view (book 4.6)")
    p.add_argument("--perspective-out", metavar="PNG", help="where to write the perspective view")
    p.add_argument("--perspective-size", default="640x480", metavar="WxH", help="perspective view size (640x480)")
    p.add_argument("--quiet", action="store_true", help="no progress (phases) on stderr")
    p.set_defaults(func=run)


#: Largest side (px) of a view this command makes, and the most pixels of a perspective view.
MAX_SIDE = 8192
MAX_PIXELS = 4096 * 4096


def _checked_outputs(args) -> dict[str, Path]:
    """Every output file given, each one checked (option -> resolved path)."""
    paths = {opt: check_file(value, opt) for opt, value in (("--out", args.out), ("--depth-out", args.depth_out),
                                                             ("--panorama", args.panorama),
                                                             ("--perspective-out", args.perspective_out)) if value}
    if "--depth-out" in paths:
        paths["--depth-out preview"] = check_file(depth_preview_path(paths["--depth-out"]), "--depth-out")
    distinct(paths)
    return paths


def depth_preview_path(depth: Path) -> Path:
    """``depth.png`` -> ``depth.preview.png``."""
    return depth.with_name(depth.stem + ".preview.png")


def depth_preview(depth_m: np.ndarray, title: str) -> bytes:
    """The depth image in colour (cividis, near = dark) with a colour bar in metres; pixels
    without a hit are grey."""
    from matplotlib.colors import Normalize

    from ..viz import style
    from ..viz.style import plt

    finite = np.isfinite(depth_m)
    h, w = depth_m.shape
    fig, ax = plt.subplots(figsize=(7.0, 7.0 * h / w + 0.6))
    cmap = plt.get_cmap(style.SEQUENTIAL).with_extremes(bad="0.7")
    hi = float(np.percentile(depth_m[finite], 99)) if finite.any() else 1.0
    im = ax.imshow(np.where(finite, depth_m, np.nan), cmap=cmap, norm=Normalize(0.0, max(hi, 1e-3)),
                   interpolation="nearest")
    fig.colorbar(im, ax=ax, shrink=0.85, label="depth (m); grey: no hit", extend="max")
    ax.set_title(title)
    ax.set_xlabel("$u$ (px)")
    ax.set_ylabel("$v$ (px)")
    ax.grid(False)
    fig.tight_layout()
    return style.figure_bytes(fig, "png")


def run(args) -> int:
    from ..sensors.base import Truth
    from ..sensors.cameras.omni import OmniCamera
    from ..sensors.cameras.render import Renderer
    from ..sensors.cameras.sensor import CameraSensor
    from ..sensors.cameras.unwarp import Unwarper
    from ..progress import Progress
    from ..sim.scenario import load_scenario
    from ..world.occupancy import check_free

    x, y, yaw = pose(args.at)
    if bool(args.perspective) != bool(args.perspective_out):
        raise ConfigError(CLI, "--perspective-out" if args.perspective else "--perspective",
                          "--perspective and --perspective-out go together")
    if args.supersample is not None:
        whole_in_range(args.supersample, "--supersample", 1, 8)
    whole_in_range(args.panorama_width, "--panorama-width", 16, MAX_SIDE)
    if args.perspective:
        pan, tilt, fov = numbers(args.perspective, 3, "--perspective", "PAN_DEG,TILT_DEG,FOV_DEG")
        if not 1.0 <= fov <= 170.0:
            raise ConfigError(CLI, "--perspective", "FOV_DEG must be within 1..170")
        w, h = size(args.perspective_size, "--perspective-size", MAX_SIDE)
        if w * h > MAX_PIXELS:
            raise ConfigError(CLI, "--perspective-size", f"at most {MAX_PIXELS} pixels, got {w}x{h}")
    paths = _checked_outputs(args)
    progress = Progress("render", quiet=args.quiet)
    with progress.phase("loading the scenario"):
        sc = load_scenario(args.scenario)
    cams = {n: s for n, s in sc.sensors.items() if isinstance(s, CameraSensor)}
    if not cams:
        raise ConfigError(args.scenario, "sensors", "the scenario has no camera sensor")
    name = args.camera or next(iter(cams))
    if name not in cams:
        raise ConfigError(args.scenario, "sensors", f"no camera '{name}' (cameras: {', '.join(cams)})")
    sensor = cams[name]
    if (args.panorama or args.perspective) and not isinstance(sensor.camera, OmniCamera):
        raise ConfigError(CLI, "--panorama" if args.panorama else "--perspective",
                          f"camera '{name}' is not omnidirectional")
    check_free(sc.world, x, y, CLI, "--at")
    if args.supersample is not None:
        sensor.renderer = Renderer(sensor.camera, sensor.spec.shading, args.supersample, sensor.spec.tile_rays)
    state = np.zeros(len(sc.robot.state_names))
    state[:3] = (x, y, np.radians(yaw))
    truth = Truth(0.0, state, np.zeros(3), np.zeros(0), np.zeros(0), sc.robot)
    with progress.phase(f"rendering {name}"):
        res = sensor.render(truth, sc.world_at(0.0))     # moving bodies at t = 0
    images = {"--out": res.image}
    if args.depth_out:
        images["--depth-out"] = np.where(np.isfinite(res.depth_m), np.clip(res.depth_m * 1000.0, 0, 65535),
                                         0).astype(np.uint16)
    with progress.phase("unwarping"):
        if args.panorama:
            images["--panorama"] = Unwarper.panorama(sensor.camera, args.panorama_width)(res.image, res.valid)
        if args.perspective:
            view = Unwarper.perspective(sensor.camera, w, h, np.radians(fov), np.radians(pan), np.radians(tilt))
            images["--perspective-out"] = view(res.image, res.valid)
    print(f"{name}: {res.image.shape[1]}x{res.image.shape[0]}"
          f" ({res.valid.mean() * 100:.0f}% of the pixels see through the optics)")
    with progress.phase("writing the images"):
        for option, image in images.items():
            progress.wrote(write_png(paths[option], png_bytes(image), option))
        if args.depth_out:
            progress.wrote(write_file(paths["--depth-out preview"], depth_preview(
                res.depth_m, f"{sc.spec.name}: {name} depth at ({x:g} m, {y:g} m, {yaw:g} deg)"), "--depth-out"))
    progress.list_files()
    return 0
