"""``wmr-sense import-robot URDF --out robots/NAME.yaml``: a differential-drive URDF as a robot file
(wheel radius and track from the wheel joints and links, footprint from the base collision, the
links fixed to the base as named sensor mounts)."""
from __future__ import annotations

from pathlib import Path

import yaml

from ..errors import ConfigError

MARK = "# Written by wmr-sense import-robot"


def register(sub) -> None:
    p = sub.add_parser("import-robot", help="import a differential-drive URDF as a robot file with named sensor mounts")
    p.add_argument("urdf", metavar="URDF", help="a URDF file (xacro expanded)")
    p.add_argument("--out", required=True, help="the robot file to write (.yaml)")
    p.set_defaults(func=run)


def is_ours(path: Path) -> bool:
    try:
        with open(path, encoding="utf-8") as f:
            return f.readline().startswith(MARK)
    except (OSError, UnicodeDecodeError):
        return False


def run(args) -> int:
    from ..interop.urdf import import_urdf
    from ..outputs import check_marked_file, write_marked_file
    from ..robots import load_robot

    src = Path(args.urdf)
    if not src.is_file():
        raise ConfigError(args.urdf, "URDF", "no such file")
    out = check_marked_file(args.out, "--out", (".yaml", ".yml"), is_ours, "a robot file")
    data = import_urdf(src)
    wheels = data.pop("wheels")
    name = data.pop("name")
    body = {k: data[k] for k in ("model", "geometry", "footprint", "limits", "mounts") if k in data}
    text = (f"{MARK} from {src.name} (robot '{name}').\n"
            f"# Drive wheels: joints {wheels[0]} (left) and {wheels[1]} (right).  Body frame: on the floor under\n"
            f"# the middle of the axle.  Mount a sensor at a named frame with  mount: {{frame: NAME}}.\n"
            + yaml.safe_dump(body, sort_keys=False, default_flow_style=None))
    try:
        load_robot(body, str(src))                # what is written loads as a robot
    except ConfigError as exc:
        raise ConfigError(args.urdf, exc.field, f"the imported robot does not load: {exc.message}") from None
    write_marked_file(out, text.encode(), "--out")
    g, fp = body["geometry"], body["footprint"]
    print(f"wrote {out}: diff_drive, wheel radius {g['wheel_radius_m']:g} m, track {2 * g['half_track_m']:g} m, "
          f"{fp['shape']} footprint, {len(body['mounts'])} named mounts: {', '.join(body['mounts']) or 'none'}")
    return 0
