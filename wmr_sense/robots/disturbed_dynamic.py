"""The dynamic differential drive under a bounded random disturbance (book Example 9.7, (9.147a),
Table 13.5: d1, d2 uniform in [-1, 1]).

``D v' = E tau + d(t)`` with d = (d1, d2) (force N along body x, yaw torque N m) drawn uniformly in
[-bound, bound] and held for ``hold_s``; the draws are a function of the interval index and
``seed`` only (``numpy.random.default_rng([seed, k])``), so a run is the same whatever its step
sizes, and the model needs the time (``step(..., t=...)``).  Everything else is
:class:`~.dynamic_diff_drive.DynamicDiffDrive`.
"""
from __future__ import annotations

import math
from typing import Optional

import numpy as np
from pydantic import Field

from ..config import NonNegFloat, PositiveFloat, StrictModel
from .base import register_robot
from .dynamic_diff_drive import DynamicDiffDrive, DynamicDiffDriveGeometry


class RandomDisturbanceSpec(StrictModel):
    bound: tuple[NonNegFloat, NonNegFloat] = (1.0, 1.0)   # |d1| (N), |d2| (N m)
    hold_s: PositiveFloat = 0.01
    seed: int = Field(0, ge=0)


class DisturbedGeometry(DynamicDiffDriveGeometry):
    disturbance: RandomDisturbanceSpec = RandomDisturbanceSpec()


@register_robot
class DisturbedDynamicDiffDrive(DynamicDiffDrive):
    name = "diff_drive_dynamic_disturbed"
    Geometry = DisturbedGeometry

    def __init__(self, g: DisturbedGeometry, footprint, limits):
        super().__init__(g, footprint, limits)
        self.random_disturbance = g.disturbance

    def disturbance(self, t: Optional[float]) -> np.ndarray:
        """d(t) = (d1, d2) of (9.147a)."""
        if t is None:
            raise ValueError(f"{self.name}: the disturbance needs the time: step(..., t=...)")
        spec = self.random_disturbance
        k = int(math.floor(t / spec.hold_s + 1e-9))
        return np.random.default_rng([spec.seed, k]).uniform(-1.0, 1.0, 2) * np.asarray(spec.bound)

    def state_derivative(self, state, u, t: Optional[float] = None) -> np.ndarray:
        """As the undisturbed plant's, plus d / (m, I) in v', omega'; without the time (a caller
        that wants only the pose rates, which d does not change) d is left out."""
        out = super().state_derivative(state, u, t)
        if t is None:
            return out
        d = self.disturbance(t)
        out[3] += d[0] / self.mass
        out[4] += d[1] / self.inertia
        return out
