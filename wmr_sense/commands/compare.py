"""``wmr-sense compare SCENARIO [--controllers SET.yaml] [--out DIR] [--duration S]``: the scenario
run truth-fed and estimate-fed with the same seed - with its own controller, or with every
controller of a set (same world, robot, sensors, estimator and reference) - and a side-by-side
table and plots of the tracking and estimation errors."""
from __future__ import annotations

import math
from pathlib import Path

from ..errors import ConfigError
from ..progress import Progress, add_arguments
from .run import add_set_option, parse_sets


def register(sub) -> None:
    p = sub.add_parser("compare", help="run a scenario truth-fed and estimate-fed (one controller or a set)")
    p.add_argument("scenario", help="scenario file (YAML)")
    p.add_argument("--controllers", default=None,
                   help="YAML mapping name -> controller entry; default: the scenario's own controller")
    p.add_argument("--out", default=None, help="output folder (default: out/<scenario>-compare)")
    p.add_argument("--duration", type=float, default=None, help="simulated seconds (overrides the scenario's)")
    add_set_option(p)
    p.add_argument("--converge-m", type=float, default=0.05, help="error below which a run counts as converged")
    add_arguments(p)
    p.set_defaults(func=run)


def _controller_set(args) -> dict:
    from ..config import load_yaml

    if args.controllers is None:
        data = load_yaml(args.scenario)
        ctl = data.get("controller")
        if not isinstance(ctl, dict):
            raise ConfigError(args.scenario, "controller", "required: a controller mapping with type:")
        return {str(ctl.get("type", "controller")): ctl}
    ctl = load_yaml(args.controllers)
    if not ctl or not all(isinstance(v, dict) for v in ctl.values()):
        raise ConfigError(args.controllers, "", "expected a mapping: name -> controller entry (with type:)")
    return ctl


def run(args) -> int:
    from ..studies.comparison import TABLE, compare_controllers, write_report
    from ..outputs import check_folder, replacing_folder

    if not (math.isfinite(args.converge_m) and args.converge_m > 0):
        raise ConfigError("<command line>", "--converge-m", "must be a positive number of metres")
    out = check_folder(args.out or Path("out") / f"{Path(args.scenario).stem}-compare")
    over = parse_sets(args.set)
    controller_sets = {k.split(".", 1)[1]: over.pop(k) for k in list(over) if k.startswith("controller.")}
    if controller_sets and args.controllers is not None:
        raise ConfigError("<command line>", "--set", "controller.* fields go into the --controllers file, not --set")
    if args.duration is not None:
        if not args.duration > 0:
            raise ConfigError("<command line>", "--duration", "must be a positive number of seconds")
        over["duration_s"] = args.duration
    controllers = _controller_set(args)
    if controller_sets:
        controllers = {name: {**ctl, **controller_sets} for name, ctl in controllers.items()}
    progress = Progress("compare", quiet=args.quiet)
    with replacing_folder(out, "compare") as tmp:
        rows = compare_controllers(args.scenario, controllers, args.converge_m, over, progress)
        with progress.phase("writing the tables and plots"):
            paths = [out / p.name for p in write_report(rows, tmp, args.format)]
    w = max(len(title) for title, _ in TABLE) + 2
    col = max(16, *(len(r["controller"]) + 2 for r in rows), *(len(r["point"]) + 2 for r in rows))
    print(f"{'':<{w}}" + "".join(f"{r['controller']:>{col}}" for r in rows))
    print(f"{'tracked point':<{w}}" + "".join(f"{r['point']:>{col}}" for r in rows))
    for title, key in TABLE:
        print(f"{title:<{w}}" + "".join(f"{r[key]:>{col}.4g}" for r in rows))
    progress.wrote(paths)
    progress.list_files()
    return 0
