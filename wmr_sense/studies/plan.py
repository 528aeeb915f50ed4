"""A study's points (grid x samples) and trials (point x replicate, each with its seed).

Everything here is a pure function of the study file: the same study always gives the same
points, the same trial keys and the same seeds, whatever runs them and in whatever order.
"""
from __future__ import annotations

import copy
import hashlib
import itertools
from dataclasses import dataclass

import numpy as np

from ..rng import component_rng, component_seed
from .spec import Axis, RangeAxis, Study, canonical_json


@dataclass(frozen=True)
class Point:
    index: int
    params: dict          # dotted path -> value (the swept values only)

    @property
    def key(self) -> str:
        return hashlib.sha256(canonical_json(self.params).encode()).hexdigest()[:16]


@dataclass(frozen=True)
class Trial:
    point: Point
    replicate: int
    seed: int

    @property
    def key(self) -> str:
        return f"{self.point.key}-{self.replicate}"


def _scale(axis: RangeAxis, u: np.ndarray) -> np.ndarray:
    lo, hi = axis.low, axis.high
    x = np.exp(np.log(lo) + u * (np.log(hi) - np.log(lo))) if axis.log else lo + u * (hi - lo)
    return np.round(x) if axis.integer else x


def sample_unit(method: str, n: int, d: int, seed: int) -> np.ndarray:
    """``n`` points in the unit cube [0, 1)^d: independent uniform draws, or a Latin hypercube
    (scipy.stats.qmc: each axis cut into n equal strata, one point per stratum)."""
    rng = component_rng(seed, "study/sample")
    if method == "random":
        return rng.random((n, d))
    from scipy.stats import qmc      # here, not at the top: scipy.stats takes ~3 s to import

    return qmc.LatinHypercube(d, seed=rng).random(n)


def sampled_values(study: Study) -> list[dict]:
    s = study.spec.sample
    if s is None:
        return [{}]
    axes = [a for a in study.axes if a.kind == "sample"]
    u = sample_unit(s.method, s.n, len(axes), study.spec.seed)
    cols = [_scale(a.range, u[:, j]) for j, a in enumerate(axes)]
    return [{a.path: (int(c[i]) if a.range.integer else float(c[i])) for a, c in zip(axes, cols)}
            for i in range(s.n)]


def study_points(study: Study) -> list[Point]:
    """The full grid, each cell crossed with the same sampled points (common samples)."""
    grid_axes: list[Axis] = [a for a in study.axes if a.kind == "grid"]
    samples = sampled_values(study)
    points = []
    for combo in itertools.product(*(a.values for a in grid_axes)):
        for s in samples:
            params = {a.path: v for a, v in zip(grid_axes, combo)}
            params.update(s)
            points.append(Point(len(points), params))
    return points


def trial_seed(study_seed: int, point: Point, replicate: int, seeding: str) -> int:
    """A run seed from the study seed (numpy SeedSequence via :func:`component_seed`).  With
    ``common`` seeding, replicate r has the same seed at every point (common random numbers:
    differences between points are not masked by different noise draws); with
    ``independent`` it also depends on the point's parameters."""
    name = f"trial/{replicate}" if seeding == "common" else f"trial/{point.key}/{replicate}"
    return int(component_seed(study_seed, name).generate_state(1, np.uint64)[0] >> np.uint64(1))


def study_trials(study: Study, scale: int = 1) -> list[Trial]:
    """Every trial of the study: ``trials_per_point * scale`` replicates of every point.
    Scaling up only adds replicates, so a store of a smaller run stays a valid part."""
    spec = study.spec
    trials = []
    for p in study_points(study):
        if "seed" in p.params:
            trials.append(Trial(p, 0, int(p.params["seed"])))
            continue
        for r in range(spec.trials_per_point * scale):
            trials.append(Trial(p, r, trial_seed(spec.seed, p, r, spec.seeding)))
    return trials


def trial_overrides(study: Study, trial: Trial) -> dict:
    """The dotted-path overrides of one trial: fixed ones, the point's values, its seed."""
    over = copy.deepcopy({**study.spec.overrides, **trial.point.params})   # load_scenario nests values in place
    over["seed"] = trial.seed
    return over
