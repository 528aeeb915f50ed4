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
    primitive_id: np.ndarray  # (N,) int32 triangle index within that entity

    @property
    def hit(self) -> np.ndarray:
        return np.isfinite(self.distance)

    def __len__(self) -> int:
        return int(self.distance.shape[0])


class _DeferredHits(Hits):
    """A :class:`Hits` whose ``point``, ``normal`` and ``primitive_id`` arrays are computed on
    first access, by the ``tail`` of the cast (an object with ``point()``, ``normal()`` and
    ``primitive_id()``).

    ``World.cast`` returns one of these so that callers needing only distances and material or
    mesh ids (lidar, beacon visibility, ...) pay for nothing more.  Reading a deferred array
    gives exactly the array an eager cast would hold; everything else (equality,
    ``dataclasses.replace``, slicing by the caller) behaves like a plain :class:`Hits`.
    """

    def __init__(self, distance, point=None, normal=None, material_id=None, mesh_id=None,
                 primitive_id=None, *, tail=None):
        self.distance = distance
        self.material_id = material_id
        self.mesh_id = mesh_id
        self._point, self._normal, self._primitive_id = point, normal, primitive_id
        self._tail = tail

    @property
    def point(self) -> np.ndarray:
        if self._point is None:
            self._point = self._tail.point()
        return self._point

    @point.setter
    def point(self, value) -> None:
        self._point = value

    @property
    def normal(self) -> np.ndarray:
        if self._normal is None:
            self._normal = self._tail.normal()
        return self._normal

    @normal.setter
    def normal(self, value) -> None:
        self._normal = value

    @property
    def primitive_id(self) -> np.ndarray:
        if self._primitive_id is None:
            self._primitive_id = self._tail.primitive_id()
        return self._primitive_id

    @primitive_id.setter
    def primitive_id(self, value) -> None:
        self._primitive_id = value
