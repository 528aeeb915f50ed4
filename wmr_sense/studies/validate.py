"""Check a whole study before any trial runs: every point's scenario is built once (so every
dotted path and value is validated by the scenario's own models), and a run of a few ticks
shows that every requested metric exists in a run summary and is a number.

A problem is reported against the study file: ``STUDY:grid.controller.K_x[2]: ...`` when one
value is at fault, ``STUDY:overrides.duration_s`` for a fixed override, ``STUDY:grid`` when
only a combination of values fails, ``STUDY:metrics[1]`` for a metric."""
from __future__ import annotations

import copy

from ..errors import ConfigError, WmrSenseError
from .plan import Point, study_points
from .spec import Axis, Study, value_label
from .trial import SENSOR_COUNTS, as_number, import_plugins, summary_value

PROBE_TICKS = 3


def _build(study: Study, overrides: dict):
    from ..sim.scenario import load_scenario

    return load_scenario(study.scenario_path, copy.deepcopy(overrides))   # it nests values in place


def _probe_overrides(study: Study) -> dict:
    return {**study.spec.overrides, "seed": 0}


def _blame(study: Study, point: Point, exc: ConfigError) -> ConfigError:
    """Find which part of the study makes ``point`` fail and name it."""
    base = _probe_overrides(study)
    try:
        _build(study, base)
    except ConfigError as e:
        if not study.spec.overrides:
            return e
        return ConfigError(study.file, "overrides", f"the fixed overrides do not fit the scenario: {e.line()}")
    for axis in study.axes:
        value = point.params[axis.path]
        try:
            _build(study, {**base, axis.path: value})
        except ConfigError as e:
            return ConfigError(study.file, _axis_field(axis, value),
                               f"value {value_label(value)} does not fit the scenario: {e.line()}")
    return ConfigError(study.file, "grid" if study.spec.grid else "sample",
                       f"the combination {_describe(point)} does not fit the scenario: {exc.line()}")


def _describe(point: Point) -> str:
    return ", ".join(f"{k}={value_label(v)}" for k, v in point.params.items()) or "the base scenario"


def _axis_field(axis: Axis, value) -> str:
    if axis.kind == "grid":
        return f"{axis.field}[{list(axis.values).index(value)}]"
    return axis.field


def _check_plugins(study: Study) -> None:
    for i, ref in enumerate(study.plugin_refs):
        try:
            import_plugins([ref])
        except Exception as exc:
            raise ConfigError(study.file, f"plugins[{i}]",
                              f"cannot import '{study.spec.plugins[i]}': {type(exc).__name__}: {exc}") from None


def validate_study(study: Study) -> int:
    """Raise the first problem as a ConfigError naming the study file; return the number of
    distinct points checked."""
    from ..sim.run import run_scenario

    _check_plugins(study)
    points = study_points(study)
    first = None
    for p in points:
        try:
            sc = _build(study, {**_probe_overrides(study), **p.params})
        except ConfigError as exc:
            raise _blame(study, p, exc) from None
        except WmrSenseError as exc:
            raise ConfigError(study.file, "grid" if study.spec.grid else "scenario",
                              f"building point {p.index} ({_describe(p)}) failed: {exc}") from None
        first = first or sc
    probe = _build(study, {**_probe_overrides(study), **points[0].params,
                           "duration_s": PROBE_TICKS / first.spec.physics_rate_hz})
    try:
        summary = run_scenario(probe)
    except Exception as exc:
        raise ConfigError(study.file, "scenario", f"a {PROBE_TICKS}-tick trial run of point 0 failed, so every trial "
                                                  f"would: {type(exc).__name__}: {exc}") from None
    for i, m in enumerate(study.spec.metrics):
        parts = m.split(".")
        if parts[0] == "sensors" and len(parts) == 3 and parts[2] in SENSOR_COUNTS:
            if parts[1] not in first.sensors:
                raise ConfigError(study.file, f"metrics[{i}]", f"the scenario has no sensor '{parts[1]}' "
                                  f"(sensors: {', '.join(first.sensors) or 'none'})")
            continue
        try:
            as_number(summary_value(summary, m))
        except KeyError:
            avail = sorted(k for k, v in summary.get("metrics", {}).items() if not isinstance(v, (list, dict)))
            raise ConfigError(study.file, f"metrics[{i}]",
                              f"'{m}' is not in the run summary of this scenario (metrics: {', '.join(avail)}; "
                              f"also top-level fields such as wall_time_s, completed, sensors.NAME.FIELD, "
                              f"events.KIND)") from None
        except TypeError as exc:
            raise ConfigError(study.file, f"metrics[{i}]", f"'{m}' {exc}; pick a single number") from None
    return len(points)
