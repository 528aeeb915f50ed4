"""Rate gyro about the sensor z axis (book Sec 4.6.1; noise terms as IEEE Std 952 / Gazebo).

measured = sat(quant((1 + s) * w_z + b0 + b_gm(t) + n)), where w_z is the body yaw rate projected
on the sensor axis (``omega * R_mount[2, 2]``), s the scale-factor error (fixed + drawn per run),
b0 the fixed bias plus a turn-on bias drawn per run, b_gm a Gauss-Markov bias instability
(sigma, tau; exact for any step) and n white rate noise of std ``arw / sqrt(dt)`` - angle random
walk ``arw_rad_per_sqrt_s`` (datasheets: deg/sqrt(h) = 60 x deg/sqrt(s); or noise density
deg/s/sqrt(Hz), numerically the same as deg/sqrt(s)).  With ``output: rate_and_heading`` the
value is [rate, heading], the heading integrated from the measured rates since the first reading
(rectangle rule), as an integrating gyro reports it.
"""
from __future__ import annotations

from typing import Literal, Optional

import numpy as np

from ..config import Finite, NonNegFloat, PositiveFloat
from .base import MeasurementModel, Sensor, SensorSpec, register_sensor
from .noise import (BiasSpec, GaussMarkovSpec, NoiseChain, QuantizationSpec, SaturationSpec, ScaleFactorSpec,
                    make_piece)


class GyroSpec(SensorSpec):
    type: Literal["gyro"]
    rate_hz: PositiveFloat = 100.0
    bias_rad_s: Finite = 0.0
    turn_on_bias_sigma_rad_s: NonNegFloat = 0.0
    bias_instability_rad_s: NonNegFloat = 0.0
    bias_tau_s: PositiveFloat = 100.0
    arw_rad_per_sqrt_s: NonNegFloat = 0.0
    scale_factor: Finite = 0.0
    scale_factor_sigma: NonNegFloat = 0.0
    resolution_rad_s: Optional[PositiveFloat] = None
    range_rad_s: Optional[PositiveFloat] = None
    output: Literal["rate", "rate_and_heading"] = "rate"


class GyroRateModel(MeasurementModel):
    """z = omega + v with omega = x[omega_index] (a state that carries the yaw rate);
    R = arw^2 rate_hz + bias_instability^2 (the unmodelled drift as noise)."""

    angular = (False,)

    def __init__(self, spec: GyroSpec, omega_index: int = 3):
        self.spec = spec
        self.omega_index = omega_index

    def h(self, x):
        return np.array([np.asarray(x, dtype=float)[self.omega_index]])

    def H(self, x):
        row = np.zeros((1, np.asarray(x).size))
        row[0, self.omega_index] = 1.0
        return row

    def R(self, x=None):
        s = self.spec
        return np.array([[s.arw_rad_per_sqrt_s ** 2 * s.rate_hz + s.bias_instability_rad_s ** 2]])


@register_sensor
class Gyro(Sensor):
    type_name = "gyro"
    spec_model = GyroSpec
    unit = "rad/s"

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        s = self.spec
        pieces = [make_piece(ScaleFactorSpec(type="scale_factor", scale=s.scale_factor, sigma=s.scale_factor_sigma)),
                  make_piece(BiasSpec(type="bias", bias=s.bias_rad_s, sigma=s.turn_on_bias_sigma_rad_s)),
                  make_piece(GaussMarkovSpec(type="gauss_markov", sigma=s.bias_instability_rad_s, tau_s=s.bias_tau_s))]
        if s.resolution_rad_s is not None:
            pieces.append(make_piece(QuantizationSpec(type="quantization", resolution=s.resolution_rad_s)))
        if s.range_rad_s is not None:
            pieces.append(make_piece(SaturationSpec(type="saturation", min=-s.range_rad_s, max=s.range_rad_s)))
        self._before_white, self._after_white = NoiseChain(pieces[:3]), NoiseChain(pieces[3:])
        self._last_t = None
        self._heading = 0.0
        if s.output == "rate_and_heading":
            self.unit = "rad/s, rad"

    def reset(self, rng):
        self._before_white.reset(rng)
        self._after_white.reset(rng)
        self._last_t, self._heading = None, 0.0

    def _measure(self, truth, world, rng):
        dt = 1.0 / self.spec.rate_hz if self._last_t is None else max(truth.t - self._last_t, 0.0)
        true_rate = float(truth.twist[2]) * self.mount_tf[2, 2]
        rate = self._before_white.apply(true_rate, dt, rng)
        rate += self.spec.arw_rad_per_sqrt_s / np.sqrt(dt if dt > 0 else 1.0 / self.spec.rate_hz) * rng.standard_normal()
        rate = float(self._after_white.apply(rate, dt, rng))
        if self._last_t is not None:
            self._heading += rate * dt
        self._last_t = truth.t
        value = rate if self.spec.output == "rate" else [rate, self._heading]
        return value, True, {}

    def measurement_model(self, world=None):
        return GyroRateModel(self.spec)


__all__ = ["GyroSpec", "Gyro", "GyroRateModel"]
