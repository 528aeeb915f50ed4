"""``wmr-sense frames SCENARIO --out DIR [--every N]``: ``wmr-sense run --camera-frames N``
under a name of its own: the run's outputs plus every N-th frame of each camera."""
from __future__ import annotations

import argparse

from ..progress import add_arguments
from . import run as run_command


def register(sub) -> None:
    p = sub.add_parser("frames", help="run a scenario and save its camera frames (PNG and rerun)")
    p.add_argument("scenario", help="scenario file")
    p.add_argument("--out", required=True, help="output directory (the run's outputs plus frames/)")
    p.add_argument("--every", type=int, default=1, help="keep every N-th frame of each camera (default 1)")
    p.add_argument("--duration", type=float, help="override the scenario's duration_s")
    add_arguments(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from ..errors import ConfigError

    if args.every < 1:
        raise ConfigError("<command line>", "--every", "must be >= 1")
    return run_command.run(argparse.Namespace(scenario=args.scenario, out=args.out, seed=None,
                                              duration=args.duration, camera_frames=args.every, quiet=args.quiet,
                                              set=[], no_plots=False, command="frames", format=args.format,
                                              bag=None))
