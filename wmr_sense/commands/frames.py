"""``wmr-sense frames SCENARIO --out DIR [--every N]``: run a scenario (as ``wmr-sense run``) and
also render every N-th frame of each camera into DIR/frames/<camera>/ and DIR/camera_frames.rrd."""
from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

from ..errors import ConfigError


def register(sub) -> None:
    p = sub.add_parser("frames", help="run a scenario and save its camera frames (PNG and rerun)")
    p.add_argument("scenario", help="scenario file")
    p.add_argument("--out", required=True, help="output directory (the run's outputs plus frames/)")
    p.add_argument("--every", type=int, default=1, help="keep every N-th frame of each camera (default 1)")
    p.add_argument("--duration", type=float, help="override the scenario's duration_s")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..sensors.cameras.frames import CameraFrameRecorder
    from ..sensors.cameras.sensor import CameraSensor
    from ..sim.run import run_scenario
    from ..sim.scenario import load_scenario

    if args.every < 1:
        raise ConfigError("<command line>", "--every", "must be >= 1")
    overrides = {} if args.duration is None else {"duration_s": args.duration}
    sc = load_scenario(args.scenario, overrides)
    if not any(isinstance(s, CameraSensor) for s in sc.sensors.values()):
        raise ConfigError(args.scenario, "sensors", "the scenario has no camera sensor")
    out = Path(args.out).resolve()
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.frames-", dir=out.parent))
    try:
        rec = CameraFrameRecorder(tmp, args.every, tmp / "camera_frames.rrd", f"{sc.spec.name}-{sc.spec.seed}")
        rec.attach(sc.sensors)
        summary = run_scenario(sc, out)
        rec.close()
        if (tmp / "frames").exists():
            shutil.move(str(tmp / "frames"), str(out / "frames"))
        if (tmp / "camera_frames.rrd").exists():
            shutil.move(str(tmp / "camera_frames.rrd"), str(out / "camera_frames.rrd"))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print(f"{summary.get('scenario', '')}: {rec.written} camera frames -> {out / 'frames'}")
    return 0
