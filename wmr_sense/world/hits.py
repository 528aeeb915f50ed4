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

    def rows(self, a: int, b: int, max_range: float = np.inf) -> "Hits":
        """Rays a:b as their own :class:`Hits` (one sensor's share of a batched cast), hits
        beyond ``max_range`` turned into misses.  Shares the arrays when nothing is that far."""
        d = self.distance[a:b].copy()
        far = d > max_range
        if not far.any():
            return Hits(d, self.point[a:b], self.normal[a:b], self.material_id[a:b], self.mesh_id[a:b],
                        self.primitive_id[a:b])
        d[far] = np.inf
        return Hits(d, _masked(self.point[a:b], far, np.nan), _masked(self.normal[a:b], far, 0.0),
                    *(_masked(x[a:b], far, NO_ID) for x in (self.material_id, self.mesh_id, self.primitive_id)))


def _masked(x: np.ndarray, mask: np.ndarray, value) -> np.ndarray:
    """A copy of ``x`` with the rows under ``mask`` set to ``value``."""
    x = x.copy()
    x[mask] = value
    return x


class _DeferredHits(Hits):
    """A :class:`Hits` whose ``point``, ``normal`` and ``primitive_id`` arrays are computed on
    first access, for rays a:b of a cast, by the cast's ``tail`` (an object with ``point(a, b)``,
    ``normal(a, b)`` and ``primitive_id(a, b)`` returning those rows); rows under ``far`` (a
    mask, or None) become misses.

    ``World.cast`` returns one of these so that callers needing only distances and material or
    mesh ids (lidar, beacon visibility, ...) pay for nothing more, and :meth:`rows` of one stays
    deferred, so a sensor's share of a batched cast costs only what that sensor reads.  Reading
    a deferred array gives exactly the array an eager cast would hold; everything else
    (equality, ``dataclasses.replace``, slicing by the caller) behaves like a plain :class:`Hits`.
    """

    def __init__(self, distance, point=None, normal=None, material_id=None, mesh_id=None,
                 primitive_id=None, *, tail=None, a: int = 0, b: int | None = None, far=None):
        self.distance = distance
        self.material_id = material_id
        self.mesh_id = mesh_id
        self._point, self._normal, self._primitive_id = point, normal, primitive_id
        self._tail, self._a, self._b, self._far = tail, a, len(distance) if b is None else b, far

    def _rows_of(self, part: str, miss_value):
        x = getattr(self._tail, part)(self._a, self._b)
        return x if self._far is None else _masked(x, self._far, miss_value)

    @property
    def point(self) -> np.ndarray:
        if self._point is None:
            self._point = self._rows_of("point", np.nan)
        return self._point

    @point.setter
    def point(self, value) -> None:
        self._point = value

    @property
    def normal(self) -> np.ndarray:
        if self._normal is None:
            self._normal = self._rows_of("normal", 0.0)
        return self._normal

    @normal.setter
    def normal(self, value) -> None:
        self._normal = value

    @property
    def primitive_id(self) -> np.ndarray:
        if self._primitive_id is None:
            self._primitive_id = self._rows_of("primitive_id", NO_ID)
        return self._primitive_id

    @primitive_id.setter
    def primitive_id(self, value) -> None:
        self._primitive_id = value

    def rows(self, a: int, b: int, max_range: float = np.inf) -> Hits:
        if self._point is not None or self._normal is not None or self._primitive_id is not None \
                or self._far is not None:
            return super().rows(a, b, max_range)        # already (partly) converted: slice those
        d = self.distance[a:b].copy()
        far = d > max_range
        if not far.any():
            return _DeferredHits(d, material_id=self.material_id[a:b], mesh_id=self.mesh_id[a:b],
                                 tail=self._tail, a=self._a + a, b=self._a + b)
        d[far] = np.inf
        return _DeferredHits(d, material_id=_masked(self.material_id[a:b], far, NO_ID),
                             mesh_id=_masked(self.mesh_id[a:b], far, NO_ID), tail=self._tail,
                             a=self._a + a, b=self._a + b, far=far)
