"""``wmr-sense run SCENARIO [--out DIR] [--seed N] [--duration S] [--no-plots]``."""
from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import ConfigError
from ..progress import Progress, add_arguments, files_in


def register(sub) -> None:
    p = sub.add_parser("run", help="run a scenario and write its outputs")
    p.add_argument("scenario", help="scenario file (YAML)")
    p.add_argument("--out", default=None, help="output folder (default: out/<scenario name>)")
    p.add_argument("--seed", type=int, default=None, help="run seed (overrides the scenario's)")
    p.add_argument("--duration", type=float, default=None, help="simulated seconds (overrides the scenario's)")
    add_set_option(p)
    p.add_argument("--camera-frames", type=int, default=0, metavar="N",
                   help="also save every N-th frame of each camera (frames/<camera>/*.png, camera_frames.rrd)")
    p.add_argument("--no-plots", action="store_true",
                   help="write no plots and no recording.rrd (the logs and summary.json only)")
    p.add_argument("--bag", metavar="PATH", default=None,
                   help="also write the run as a ROS 2 bag: a .mcap file, or a rosbag2 folder (sqlite3) for any other name")
    add_arguments(p)
    p.set_defaults(func=run)


def add_set_option(p) -> None:
    p.add_argument("--set", action="append", default=[], metavar="PATH=VALUE",
                   help="change one scenario field by dotted path, e.g. --set controller.K_x=2 "
                        "--set feedback=truth (VALUE is read as YAML); repeatable")


def parse_sets(items: list[str]) -> dict:
    """``--set a.b=VALUE`` items -> {dotted path: YAML value}."""
    import yaml

    over = {}
    for item in items:
        path, sep, text = item.partition("=")
        if not sep or not path.strip():
            raise ConfigError("<command line>", "--set", f"expected PATH=VALUE, got {item!r}")
        try:
            over[path.strip()] = yaml.safe_load(text)
        except yaml.YAMLError:
            raise ConfigError("<command line>", "--set", f"the value of {path.strip()} is not valid YAML") from None
    return over


def scenario_overrides(args: argparse.Namespace) -> dict:
    over = parse_sets(getattr(args, "set", []))
    if args.seed is not None:
        if args.seed < 0:
            raise ConfigError("<command line>", "--seed", "must be a non-negative integer")
        over["seed"] = args.seed
    if args.duration is not None:
        if not args.duration > 0:
            raise ConfigError("<command line>", "--duration", "must be a positive number of seconds")
        over["duration_s"] = args.duration
    return over


def _has_camera(sc) -> bool:
    from ..sensors.cameras.sensor import CameraSensor

    return any(isinstance(s, CameraSensor) for s in sc.sensors.values())


def print_figures(summary: dict) -> None:
    """The run's figures on the terminal (before the plots are written)."""
    m = summary["metrics"]
    print(f"scenario {summary['scenario']}: {summary['sim_time_s']:.1f} s simulated in "
          f"{summary['wall_time_s']:.2f} s (real-time factor {summary['real_time_factor']:.1f})")
    for ev in summary["events"]:
        print(f"event at {ev['time_s']:.2f} s: {ev['kind']}: {ev.get('message', '')}")
    if "position_rmse_m" in m:
        print(f"estimation: position RMSE {m['position_rmse_m']:.3f} m, heading RMSE {m['heading_rmse_rad']:.4f} rad")
    if m.get("nees_mean") is not None:
        print(f"consistency: mean NEES {m['nees_mean']:.2f} (95% band {summary['estimation']['nees_band'][0]:.2f}-"
              f"{summary['estimation']['nees_band'][1]:.2f}), {100 * m['nees_share_in_band']:.0f}% of the time in the "
              f"band, {'consistent' if m['consistent'] else 'INCONSISTENT'}; {m.get('gate_rejections', 0)} gated out")
    print(f"tracking: RMS {m.get('tracking_rms_m', float('nan')):.3f} m, final {m.get('tracking_final_m', float('nan')):.3f} m",
          flush=True)


def run(args) -> int:
    from ..outputs import check_folder, safe_name

    if args.camera_frames < 0:
        raise ConfigError("<command line>", "--camera-frames", "must be a whole number >= 0")
    if args.out:
        check_folder(args.out)
    if args.bag:
        from .export_bag import bag_format, check_bag_target
        check_bag_target(args.bag, bag_format(args.bag), "--bag")
    progress = Progress(args.command, quiet=args.quiet)
    with progress.phase("loading the scenario"):
        from ..sim.run import run_scenario
        from ..sim.scenario import load_scenario

        sc = load_scenario(args.scenario, scenario_overrides(args))
    if args.camera_frames and not _has_camera(sc):
        raise ConfigError(args.scenario, "sensors", "--camera-frames needs a camera sensor in the scenario")
    out = check_folder(args.out or Path("out") / safe_name(sc.spec.name, args.scenario, "name"))
    summary = run_scenario(sc, out, progress=progress, camera_frames=args.camera_frames, plots=not args.no_plots,
                           on_summary=print_figures, command=args.command, fmt=args.format)
    if "camera_frames_written" in summary:
        print(f"camera frames: {summary['camera_frames_written']} in {out / 'frames'}")
    progress.wrote(files_in(out))
    progress.list_files()
    if args.bag:
        from .export_bag import bag_format, export, print_report
        print_report(export(out, args.bag, bag_format(args.bag), "--bag"))
    return 0
