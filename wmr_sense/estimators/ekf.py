"""Extended Kalman filter (book Sec 12.8.2, Example 12.5) on filterpy, and the EKF localizer.

Prediction (12.34a)/(12.39): ``x = f(x, u)``, ``P = F P F^T + G Q_u G^T + Q_x``; update through a
sensor's :class:`~wmr_sense.sensors.base.MeasurementModel` with its angle-aware residual,
filterpy's Joseph-form covariance ``(I-KH) P (I-KH)^T + K R K^T`` and a symmetrized result.
"""
from __future__ import annotations

from typing import Literal

import numpy as np
from filterpy.kalman import ExtendedKalmanFilter

from ..geometry import wrap_angle
from .base import register_estimator
from .kalman import symmetrize
from .localization import Innovation, PoseFilter, PoseFilterSpec


class EKFCore:
    """The EKF arithmetic on a state with an angle mask; the models are handed in per call."""

    def __init__(self, x, P, angular):
        self.angular = np.asarray(angular, dtype=bool)
        self.kf = ExtendedKalmanFilter(dim_x=len(self.angular), dim_z=1)
        self.kf.x = np.asarray(x, dtype=float).copy()
        self.kf.P = symmetrize(np.asarray(P, dtype=float))

    @property
    def x(self) -> np.ndarray:
        return self.kf.x

    @property
    def P(self) -> np.ndarray:
        return self.kf.P

    def set(self, x, P) -> None:
        self.kf.x = np.asarray(x, dtype=float).copy()
        self.kf.P = np.asarray(P, dtype=float).copy()

    def _wrap(self, x: np.ndarray) -> np.ndarray:
        return np.where(self.angular, wrap_angle(x), x)

    def predict(self, motion, u, Q_u, Q_x) -> None:
        F, G = motion.jacobians(self.kf.x, u)
        self.kf.x = self._wrap(np.asarray(motion.f(self.kf.x, u), dtype=float))
        self.kf.P = symmetrize(F @ self.kf.P @ F.T + G @ Q_u @ G.T + Q_x)

    def innovation(self, z, model) -> Innovation:
        zhat = np.atleast_1d(model.h(self.kf.x))
        H = np.atleast_2d(model.H(self.kf.x))
        R = np.atleast_2d(model.R())
        nu = np.atleast_1d(model.residual(z, zhat))
        return Innovation(nu, symmetrize(H @ self.kf.P @ H.T + R), (zhat, H, R))

    def correct(self, z, model, inn: Innovation) -> None:
        zhat, H, R = inn.context
        self.kf.update(np.atleast_1d(np.asarray(z, dtype=float)), lambda _x: H, lambda _x: zhat, R=R,
                       residual=model.residual)
        self.kf.x = self._wrap(self.kf.x)
        self.kf.P = symmetrize(self.kf.P)


class EKFSpec(PoseFilterSpec):
    type: Literal["ekf"]


@register_estimator
class EKFLocalizer(PoseFilter):
    """Pose EKF: odometry (and gyro) prediction, gated updates from the configured sensors."""

    type_name = "ekf"
    spec_model = EKFSpec

    def make_core(self, x0, P0):
        return EKFCore(x0, P0, (False, False, True))
