"""What the robot believes about itself: the estimator's output, kept apart from the truth."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import numpy as np


@dataclass
class Belief:
    """The estimate a controller sees.

    ``state`` has the layout of the robot model's state (x, y, phi[, psi]); ``cov`` is the pose
    covariance (3x3) or None for a filter-free source; ``twist`` is the estimated body twist
    (vx, vy, omega) when the estimator provides one, else None.
    """

    t: float
    state: np.ndarray
    cov: Optional[np.ndarray] = None
    twist: Optional[np.ndarray] = None
    extra: dict = field(default_factory=dict)

    @property
    def pose(self) -> np.ndarray:
        return self.state[:3]
