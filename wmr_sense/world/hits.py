"""The result of a vectorized ray cast."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

NO_ID = -1


@dataclass
class Hits:
    """Per-ray results of :meth:`World.cast` (N rays).

    ``distance`` is inf on a miss; ``normal`` is the unit surface normal turned to face the
    incoming ray (so ``dot(normal, direction) <= 0``); ids are -1 on a miss.
    """

    distance: np.ndarray      # (N,) float64, metres
    point: np.ndarray         # (N, 3) float64, world frame (nan on a miss)
    normal: np.ndarray        # (N, 3) float64, unit (zero on a miss)
    material_id: np.ndarray   # (N,) int32 index into World.materials
    mesh_id: np.ndarray       # (N,) int32 index into World.entities
    primitive_id: np.ndarray  # (N,) int64 triangle index within that entity

    @property
    def hit(self) -> np.ndarray:
        return np.isfinite(self.distance)

    def __len__(self) -> int:
        return int(self.distance.shape[0])
