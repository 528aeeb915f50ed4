"""Study files: a base scenario, fixed overrides, sweep axes (grid and/or sampled ranges),
seeds per point and the summary fields to collect.  Validated like every other config file.

```yaml
name: lyapunov_gains
scenario: ../scenarios/default.yaml     # relative to this file, then the project root
seed: 2026                              # the study seed: every trial seed derives from it
trials_per_point: 3                     # seeds per point (x --scale)
overrides: {duration_s: 20}             # dotted paths fixed for every trial
grid:                                   # full factorial over these
  controller.K_x: [0.5, 1.0, 2.0]
  estimator: {values: [estimators/ekf.yaml, estimators/pf.yaml], labels: [EKF, PF]}
sample:                                 # optional: random or Latin-hypercube points, crossed with the grid
  method: lhs
  n: 8
  ranges: {controller.K_phi: {low: 1.0, high: 5.0, log: false}}
metrics: [tracking_rms_m, position_rmse_m, sensors.sonar.rejected, events.divergence, wall_time_s]
unread_sensors: skip                    # skip (default): simulate only the sensors the estimator, a
                                        # measurement-fed controller or the metrics read; simulate: all
```
"""
from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal, Optional, Union

from pydantic import Field, model_validator

from ..config import Finite, StrictModel, did_you_mean, is_file, load_yaml, parse, resolve_path, resolve_shipped
from ..errors import ConfigError


MAX_POINTS = 100_000       # distinct parameter points of one study (each is built at validation)
MAX_TRIALS = 1_000_000     # trials of one study (before --scale)


class GridAxis(StrictModel):
    """A grid axis with display labels (for values such as file paths or mappings)."""

    values: list[Any] = Field(min_length=1)
    labels: Optional[list[str]] = None

    @model_validator(mode="after")
    def _labels_match(self):
        if self.labels is not None and len(self.labels) != len(self.values):
            raise ValueError(f"labels has {len(self.labels)} entries for {len(self.values)} values")
        return self


class RangeAxis(StrictModel):
    """A continuous (or integer) range for random / Latin-hypercube sampling."""

    low: Finite
    high: Finite
    log: bool = False          # sample log-uniformly (low > 0)
    integer: bool = False      # round to whole numbers

    @model_validator(mode="after")
    def _ordered(self):
        if not self.high > self.low:
            raise ValueError(f"high ({self.high:g}) must be greater than low ({self.low:g})")
        if self.log and self.low <= 0:
            raise ValueError("a log range needs low > 0")
        return self


class SampleSpec(StrictModel):
    method: Literal["random", "lhs"] = "lhs"
    n: int = Field(ge=1, le=100_000)
    ranges: dict[str, RangeAxis] = Field(min_length=1)


class StudySpec(StrictModel):
    name: str = Field(min_length=1)
    description: str = ""
    scenario: str = Field(min_length=1)
    seed: int = Field(0, ge=0, le=2**63 - 1)
    trials_per_point: int = Field(1, ge=1, le=100_000)
    seeding: Literal["common", "independent"] = "common"
    plugins: list[str] = Field(default_factory=list)
    overrides: dict[str, Any] = Field(default_factory=dict)
    grid: dict[str, Union[GridAxis, list[Any]]] = Field(default_factory=dict)
    sample: Optional[SampleSpec] = None
    metrics: list[str] = Field(min_length=1)
    unread_sensors: Literal["skip", "simulate"] = "skip"

    @model_validator(mode="after")
    def _axes_distinct(self):
        for path, axis in self.grid.items():
            if isinstance(axis, list) and not axis:
                raise ValueError(f"grid axis '{path}' has no values")
        names = list(self.grid) + list(self.sample.ranges if self.sample else {})
        dup = {n for n in names if names.count(n) > 1} | (set(names) & set(self.overrides))
        if dup:
            raise ValueError(f"'{sorted(dup)[0]}' is given twice (an axis must not also be fixed or sampled)")
        if "seed" in self.overrides:
            raise ValueError("'seed' cannot be fixed: trial seeds derive from the study's 'seed'")
        if "seed" in names and self.trials_per_point != 1:
            raise ValueError("sweeping 'seed' directly needs trials_per_point: 1")
        if len(set(self.metrics)) != len(self.metrics):
            raise ValueError("a metric is listed twice")
        points = math.prod(len(a if isinstance(a, list) else a.values) for a in self.grid.values())
        points *= self.sample.n if self.sample else 1
        if points > MAX_POINTS or points * self.trials_per_point > MAX_TRIALS:
            raise ValueError(f"{points} points x {self.trials_per_point} trials is more than {MAX_POINTS} points "
                             f"or {MAX_TRIALS} trials (split the study)")
        return self


@dataclass(frozen=True)
class Axis:
    """One swept dotted path: its values (grid) or range (sampled), and how to label a value."""

    path: str
    kind: str                       # "grid" | "sample"
    values: tuple = ()
    labels: Optional[tuple] = None
    range: Optional[RangeAxis] = None

    def label(self, value: Any) -> str:
        if self.labels is not None:
            for v, lab in zip(self.values, self.labels):
                if v == value:
                    return lab
        return value_label(value)

    @property
    def field(self) -> str:
        return f"grid.{self.path}" if self.kind == "grid" else f"sample.ranges.{self.path}"


def value_label(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, (dict, list)):
        return json.dumps(value, sort_keys=True, separators=(",", ":"))
    return str(value)


def canonical_json(obj: Any) -> str:
    """The one JSON text of a parsed study mapping (keys sorted; any key or value JSON does not
    know, e.g. from a mapping built in code, is written as its text)."""
    return json.dumps(_plain(obj), sort_keys=True, separators=(",", ":"), default=str)


def _plain(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    return obj


@dataclass
class Study:
    """A loaded study file."""

    spec: StudySpec
    file: str
    scenario_path: Path
    hash: str

    @property
    def plugin_refs(self) -> tuple:
        """Plugin entries as workers import them: ``.py`` files as absolute paths."""
        return tuple(str(resolve_path(p, self.file).resolve()) if p.endswith(".py") else p
                     for p in self.spec.plugins)

    @property
    def axes(self) -> list[Axis]:
        out = []
        for path, a in self.spec.grid.items():
            if isinstance(a, list):
                out.append(Axis(path, "grid", tuple(a)))
            else:
                out.append(Axis(path, "grid", tuple(a.values), tuple(a.labels) if a.labels else None))
        if self.spec.sample:
            out += [Axis(p, "sample", range=r) for p, r in self.spec.sample.ranges.items()]
        return out


def study_hash(data: dict, scenario_path: Path) -> str:
    """Identity of a study's results: its parsed content and the base scenario's bytes."""
    h = hashlib.sha256(canonical_json(data).encode())
    h.update(scenario_path.read_bytes())
    return h.hexdigest()[:16]


def load_study(path: str | Path) -> Study:
    """Read and validate a study file, or a shipped study by name (the scenario is checked by
    :mod:`.validate`)."""
    path = resolve_shipped(path, "studies")
    file = str(path)
    data = load_yaml(path)
    spec = parse(StudySpec, data, file)
    scenario = resolve_path(spec.scenario, file)
    if not is_file(scenario):
        raise ConfigError(file, "scenario", f"scenario file not found: {spec.scenario}{did_you_mean(scenario)}")
    return Study(spec, file, scenario.resolve(), study_hash(data, scenario))
