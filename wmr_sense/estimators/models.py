"""Measurement-model helpers of the filters: the textbook linear model and the ``r_scale`` wrapper.

The physics lives in each sensor's own model (the :class:`~wmr_sense.sensors.base.MeasurementModel`
protocol); these only reshape it or provide the linear ``z = C x + v`` used to test the filters
against each other.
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

    def R(self, x=None):
        return self._R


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

    def R(self, x=None):
        return self.scale * np.atleast_2d(self.model.R(x))

    def residual(self, z, zhat):
        return self.model.residual(z, zhat)

    def valid(self, z):
        return self.model.valid(z)

