"""``wmr-sense sense SCENARIO --at X,Y,YAW_DEG [--sensor NAME] [--seed N] [--json] [--plot PNG]``: one reading
of each mounted sensor (or the named one) with the robot standing still at that pose."""
from __future__ import annotations

import json
import sys

import numpy as np

from ..config import deg
from ..errors import ConfigError
from ._args import CLI, figure_path, pose


def register(sub) -> None:
    p = sub.add_parser("sense", help="print one reading of each sensor of a scenario at a given pose")
    p.add_argument("scenario")
    p.add_argument("--at", required=True, metavar="X,Y,YAW", help="pose: x (m), y (m), yaw (deg)")
    p.add_argument("--sensor", help="only this mounted sensor")
    p.add_argument("--seed", type=int, default=None, help="run seed (default: the scenario's)")
    p.add_argument("--json", action="store_true", help="one JSON object keyed by sensor name")
    p.add_argument("--plot", metavar="FILE", help="also draw the world from above with every ray and reading "
                                                  "(.png, .svg or .pdf)")
    p.add_argument("--format", choices=("png", "svg", "pdf"), help="format of --plot (default: its suffix)")
    p.add_argument("--quiet", action="store_true", help="no progress (phases) on stderr")
    p.set_defaults(func=run)


def standing_truth(scenario, x: float, y: float, yaw_deg: float):
    """The scenario's robot at rest at the pose (see ``wmr_sense.sensing.standing_truth``)."""
    from ..sensing import standing_truth as at_rest

    return at_rest(scenario.robot, scenario.world, x, y, deg(yaw_deg))


def readings(scenario, pose, only=None, seed=None) -> dict:
    """{name: Measurement} for the scenario's sensors at ``pose`` (x, y, yaw_deg)."""
    from ..sensing import reading_at

    names = list(scenario.sensors)
    if only is not None:
        if only not in scenario.sensors:
            raise ConfigError(scenario.file, "sensors", f"no sensor named {only!r} (mounted: {', '.join(names)})")
        names = [only]
    seed = scenario.spec.seed if seed is None else seed
    if seed < 0:
        raise ConfigError(CLI, "--seed", "must be a non-negative integer")
    truth = standing_truth(scenario, *pose)
    world = scenario.world_at(0.0)        # moving bodies at t = 0, other robots at their starts
    return {name: reading_at(scenario.sensors[name], world, truth, seed) for name in names}


def _short(value) -> str:
    v = np.asarray(value, dtype=float)
    if v.ndim == 0:
        return f"{float(v):.6g}"
    flat = v.ravel()
    shown = ", ".join(f"{a:.6g}" for a in flat[:12])
    more = f", ... ({flat.size} values)" if flat.size > 12 else ""
    return f"[{shown}{more}]" if v.ndim == 1 else f"array{v.shape} [{shown}{more}]"


def run(args) -> int:
    from ..progress import Progress
    from ..world.occupancy import check_free

    pose_ = pose(args.at)
    plot = figure_path(args.plot, "--plot", args.format) if args.plot else None
    progress = Progress("sense", quiet=args.quiet)
    with progress.phase("loading the scenario"):
        from ..sim.scenario import load_scenario

        scenario = load_scenario(args.scenario)
    check_free(scenario.world, pose_[0], pose_[1], CLI, "--at")
    with progress.phase("sensing"):
        found = readings(scenario, pose_, args.sensor, args.seed)
    if plot is not None:
        from ..viz.range_plot import plot_scenario_sensing

        with progress.phase("writing the plot"):
            progress.wrote(plot_scenario_sensing(plot, scenario, standing_truth(scenario, *pose_), args.sensor,
                                                 args.seed))
    if args.json:
        from ..sim.log import measurement_record, sensor_description

        print(json.dumps({name: {**measurement_record(m), "description": sensor_description(scenario.sensors[name])}
                          for name, m in found.items()}))
    else:
        for name, m in found.items():
            state = "valid" if m.valid else "INVALID"
            print(f"{name}: {_short(m.value)} {m.unit} ({state}, t = {m.time_s:g} s)")
    progress.list_files(sys.stderr if args.json else sys.stdout)
    return 0
