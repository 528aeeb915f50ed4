"""One trial: (scenario, overrides, seed) -> result.  Pure: nothing but its inputs decides the
result, so any worker of any runner gives the same numbers.  A trial that raises returns a
``failed`` result carrying the error; it never takes the study down."""
from __future__ import annotations

import importlib
import importlib.util
import math
import os
import socket
import sys
import time
import traceback
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Optional

# Summary fields that measure the machine, not the simulation: stored apart, never compared.
TIMING_FIELDS = ("wall_time_s", "real_time_factor", "stage_time_s")
# Per-sensor counts of a run summary (zero when the sensor produced none of them).
SENSOR_COUNTS = ("readings", "valid", "updates", "rejected")


@dataclass(frozen=True)
class TrialTask:
    key: str
    scenario: str             # absolute path of the base scenario
    overrides: dict           # dotted path -> value, including "seed"
    metrics: tuple            # summary fields to collect
    plugins: tuple = ()       # modules / .py files to import first (test or user components)
    all_sensors: bool = False  # read every sensor, not only those the run's consumers and metrics read


def import_plugins(plugins) -> None:
    """Import user modules (dotted names, or absolute ``.py`` paths) that register components."""
    for ref in plugins:
        if ref.endswith(".py"):
            name = "wmr_sense_plugin_" + Path(ref).stem
            if name not in sys.modules:
                spec = importlib.util.spec_from_file_location(name, ref)
                module = importlib.util.module_from_spec(spec)
                sys.modules[name] = module
                spec.loader.exec_module(module)
        else:
            importlib.import_module(ref)


def summary_value(summary: dict, path: str) -> Any:
    """A metric from a run summary: a bare name is looked up in ``metrics`` then at the top;
    ``a.b.c`` walks the summary; ``events.KIND`` counts the events of that kind;
    ``sensors.NAME.COUNT`` is a per-sensor count (readings, valid, updates, rejected).
    Raises KeyError when absent."""
    if "." not in path:
        if path in summary.get("metrics", {}):
            return summary["metrics"][path]
        return summary[path]
    head, rest = path.split(".", 1)
    if head == "events":
        return sum(1 for e in summary.get("events", []) if e.get("kind") == rest)
    if head == "sensors" and rest.count(".") == 1 and rest.split(".")[1] in SENSOR_COUNTS:
        name, count = rest.split(".")
        return summary.get("sensors", {}).get(name, {}).get(count, 0)
    node: Any = summary
    for k in path.split("."):
        if not isinstance(node, dict) or k not in node:
            raise KeyError(path)
        node = node[k]
    return node


def as_number(value: Any) -> Optional[float]:
    """A stored metric: numbers and booleans as float; NaN/inf as None (counted as missing)."""
    if value is None or isinstance(value, (str, dict, list, tuple)):
        raise TypeError(f"is not a number ({type(value).__name__})")
    v = float(value)
    return v if math.isfinite(v) else None


def collect_metrics(summary: dict, metrics) -> dict:
    out = {}
    for m in metrics:
        try:
            out[m] = as_number(summary_value(summary, m))
        except KeyError:
            out[m] = None
    return out


def _strip_timing(summary: dict) -> dict:
    return {k: v for k, v in summary.items() if k not in TIMING_FIELDS}


def run_trial(task: TrialTask) -> dict:
    """Run one trial in this process (worlds stay cached per process by load_scenario).  Only the
    sensors that the estimator, a measurement-fed controller or the metrics read are simulated
    (:func:`wmr_sense.sim.readers.sensors_read`), unless ``task.all_sensors``."""
    from ..sim.loop import run_loop
    from ..sim.readers import sensors_read
    from ..sim.run import summarize
    from ..sim.scenario import load_scenario

    started, cpu0 = time.time(), time.process_time()
    worker = f"{socket.gethostname()}:{os.getpid()}"
    try:
        import_plugins(task.plugins)
        sc = load_scenario(task.scenario, task.overrides)
        summary = summarize(sc, run_loop(sc, simulated=None if task.all_sensors else sensors_read(sc, task.metrics)))
        return {"key": task.key, "status": "ok", "metrics": collect_metrics(summary, task.metrics),
                "summary": _strip_timing(summary), "error": None,
                "wall_time_s": float(summary.get("wall_time_s", time.time() - started)),
                "cpu_time_s": time.process_time() - cpu0, "started_at": started, "finished_at": time.time(),
                "worker": worker}
    except Exception as exc:   # recorded with the trial; the study goes on
        tb = traceback.format_exception(type(exc), exc, exc.__traceback__)
        return {"key": task.key, "status": "failed", "metrics": {m: None for m in task.metrics},
                "summary": None, "error": f"{type(exc).__name__}: {exc}\n" + "".join(tb[-6:]),
                "wall_time_s": time.time() - started, "cpu_time_s": time.process_time() - cpu0,
                "started_at": started, "finished_at": time.time(), "worker": worker}
