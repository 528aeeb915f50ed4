"""Measurement-model helpers shared by the filters: a linear model and a row subset.

The physics lives in each sensor's own :class:`~wmr_sense.sensors.base.MeasurementModel`;
these wrappers only reshape it (drop the rows of a reading that are NaN, e.g. beacons out of
sight) or provide the textbook linear ``z = C x + v`` used to test the filters against each other.
"""
from __future__ import annotations

import numpy as np

from ..sensors.base import MeasurementModel


class LinearMeasurementModel(MeasurementModel):
    """z = C x + v, v ~ N(0, R) (12.2b)."""

    def __init__(self, C, R, angular=None):
        self.C = np.atleast_2d(np.asarray(C, dtype=float))
        self._R = np.atleast_2d(np.asarray(R, dtype=float))
        self.dim = self.C.shape[0]
        self.angular = tuple(angular) if angular is not None else (False,) * self.dim

    def h(self, x):
        return self.C @ np.asarray(x, dtype=float)

    def H(self, x):
        return self.C

    def R(self):
        return self._R


class SubsetModel(MeasurementModel):
    """The rows ``rows`` of another model (its h, H, R and angle mask restricted)."""

    def __init__(self, model: MeasurementModel, rows):
        self.model = model
        self.rows = np.asarray(rows, dtype=int)
        self.dim = int(self.rows.size)
        mask = np.resize(np.asarray(model.angular, dtype=bool), model.dim)
        self.angular = tuple(bool(a) for a in mask[self.rows])

    def h(self, x):
        return np.atleast_1d(self.model.h(x))[self.rows]

    def H(self, x):
        return np.atleast_2d(self.model.H(x))[self.rows]

    def R(self):
        return np.atleast_2d(self.model.R())[np.ix_(self.rows, self.rows)]


def finite_rows(model: MeasurementModel, z) -> tuple[MeasurementModel, np.ndarray]:
    """The model and reading restricted to the finite components of ``z`` (all rows if all finite)."""
    z = np.atleast_1d(np.asarray(z, dtype=float)).ravel()
    ok = np.isfinite(z)
    if ok.all():
        return model, z
    rows = np.flatnonzero(ok)
    return SubsetModel(model, rows), z[rows]


class ScaledNoiseModel(MeasurementModel):
    """Another model with its R multiplied by ``scale`` (a tuning knob: ``r_scale`` in the YAML)."""

    def __init__(self, model: MeasurementModel, scale: float):
        self.model = model
        self.scale = float(scale)
        self.dim = model.dim
        self.angular = model.angular

    def h(self, x):
        return self.model.h(x)

    def H(self, x):
        return self.model.H(x)

    def R(self):
        return self.scale * np.atleast_2d(self.model.R())

    def residual(self, z, zhat):
        return self.model.residual(z, zhat)


class StackedModel(MeasurementModel):
    """Several models stacked into one measurement (block-diagonal R): the landmark observations
    of one scan, applied in one update."""

    def __init__(self, models):
        self.models = list(models)
        self.dim = sum(m.dim for m in self.models)
        self.angular = tuple(a for m in self.models for a in np.resize(np.asarray(m.angular, bool), m.dim))
        self._splits = np.cumsum([m.dim for m in self.models])[:-1]

    def h(self, x):
        return np.concatenate([np.atleast_1d(m.h(x)) for m in self.models])

    def H(self, x):
        return np.vstack([np.atleast_2d(m.H(x)) for m in self.models])

    def R(self):
        from scipy.linalg import block_diag
        return block_diag(*[np.atleast_2d(m.R()) for m in self.models])

    def residual(self, z, zhat):
        zs, hs = np.split(np.asarray(z, float), self._splits), np.split(np.asarray(zhat, float), self._splits)
        return np.concatenate([m.residual(a, b) for m, a, b in zip(self.models, zs, hs)])
