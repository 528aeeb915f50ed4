"""``wmr-sense compare-controllers SCENARIO --controllers SET.yaml [--out DIR] [--duration S]``:
the scenario run with every controller of the set, truth-fed and estimate-fed (same world, robot,
sensors, estimator, reference and seed), and a table + plot of how much each degrades."""
from __future__ import annotations

from pathlib import Path

from ..errors import ConfigError


def register(sub) -> None:
    p = sub.add_parser("compare-controllers", help="run a set of controllers truth-fed and estimate-fed")
    p.add_argument("scenario", help="scenario file (YAML); its controller entry is replaced")
    p.add_argument("--controllers", required=True, help="YAML mapping: name -> controller entry")
    p.add_argument("--out", default=None, help="output folder (default: out/<scenario>-controllers)")
    p.add_argument("--duration", type=float, default=None, help="simulated seconds (overrides the scenario's)")
    p.add_argument("--converge-m", type=float, default=0.05, help="error below which a run counts as converged")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..config import load_yaml
    from ..control.comparison import compare_controllers, write_report

    ctl = load_yaml(args.controllers)
    if not isinstance(ctl, dict) or not all(isinstance(v, dict) for v in ctl.values()):
        raise ConfigError(args.controllers, "", "expected a mapping: name -> controller entry (with type:)")
    over = {}
    if args.duration is not None:
        if not args.duration > 0:
            raise ConfigError("<command line>", "--duration", "must be a positive number of seconds")
        over["duration_s"] = args.duration
    rows = compare_controllers(args.scenario, ctl, args.converge_m, over)
    out = Path(args.out) if args.out else Path("out") / f"{Path(args.scenario).stem}-controllers"
    paths = write_report(rows, out)
    w = max(12, *(len(r["controller"]) + 2 for r in rows))
    print(f"{'controller':<{w}}{'RMS truth':>11}{'RMS est.':>11}{'final truth':>13}{'final est.':>12}"
          f"{'degradation':>13}{'effort est.':>13}   (errors in m)")
    for r in rows:
        print(f"{r['controller']:<{w}}{r['truth_rms_error_m']:>11.4f}{r['estimate_rms_error_m']:>11.4f}"
              f"{r['truth_final_error_m']:>13.4f}{r['estimate_final_error_m']:>12.4f}"
              f"{r['degradation']:>13.2f}{r['estimate_effort_rms']:>13.3f}")
    print("outputs:", " ".join(str(p) for p in paths))
    return 0
