"""``wmr-sense validate FILE...``: check world, robot, sensor, estimator, scenario and study files."""
from __future__ import annotations

import sys

from ..errors import ConfigError


def register(sub) -> None:
    p = sub.add_parser("validate", help="check world, robot, sensor, estimator, scenario and study files")
    p.add_argument("files", nargs="+")
    p.set_defaults(func=run)


def file_kind(data: dict) -> str:
    if "meshes" in data:
        return "world"
    if "trials_per_point" in data or "grid" in data or "sample" in data or "metrics" in data:
        return "study"
    if "model" in data:
        return "robot"
    if "controller" in data or "reference" in data or "world" in data:
        return "scenario"
    from ..estimators.base import ESTIMATOR_TYPES, _import_estimator_modules

    _import_estimator_modules()
    if data.get("type") in ESTIMATOR_TYPES:
        return "estimator"
    return "sensor"


def check(path: str) -> str:
    """Load one file completely; return its kind.  Raises ConfigError."""
    from ..config import load_yaml

    data = load_yaml(path)
    kind = file_kind(data)
    if kind == "world":
        from ..world import World

        World.load(path)
    elif kind == "robot":
        from ..robots import load_robot

        load_robot(path)
    elif kind == "study":
        from ..studies.spec import load_study
        from ..studies.validate import validate_study

        validate_study(load_study(path))
    elif kind == "scenario":
        from ..sim.scenario import load_scenario

        load_scenario(path)
    elif kind == "estimator":
        from ..config import parse
        from ..estimators.base import ESTIMATOR_TYPES

        parse(ESTIMATOR_TYPES[data["type"]].spec_model, data, path)
    else:
        from ..sensors.loader import load_sensor_file

        load_sensor_file(path)
    return kind


def run(args) -> int:
    bad = 0
    for path in args.files:
        try:
            kind = check(path)
            print(f"ok: {path} ({kind})")
        except ConfigError as exc:
            bad += 1
            for problem in getattr(exc, "problems", [exc]):
                print(f"error: {problem.line()}", file=sys.stderr)
    return 2 if bad else 0
