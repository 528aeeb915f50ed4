"""Rate gyro about the sensor z axis (book Sec 4.6.1; noise terms as IEEE Std 952 / Gazebo).

measured = sat(quant((1 + s) w_z + b0 + b_gm(t) + b_f(t) + b_rw(t) + n)), where w_z is the body
yaw rate projected on the sensor axis (``omega * R_mount[2, 2]``), s the scale-factor error
(fixed + drawn per run), b0 the fixed bias plus a turn-on bias drawn per run, and the rate noise
of the datasheet's Allan-deviation terms, each a piece of the noise library:

- n: white rate noise of angle random walk N = ``arw_rad_per_sqrt_s`` (std N / sqrt(dt) a sample;
  datasheets: deg/sqrt(h) = 60 x deg/sqrt(s), or noise density deg/s/sqrt(Hz), numerically the
  same as deg/sqrt(s));
- b_f: bias instability B = ``bias_instability_rad_s``, a flicker bias whose Allan deviation is
  flat at 0.664 B over ``bias_instability_tau_s`` [tau_min, tau_max] (the datasheet's B read off
  its flat minimum);
- b_rw: rate random walk K = ``rrw_rad_s_per_sqrt_s`` (Allan deviation K sqrt(tau / 3));
- b_gm: optionally a first-order Gauss-Markov bias (``gauss_markov_sigma_rad_s``,
  ``gauss_markov_tau_s``), for a drift with one correlation time.

With ``output: rate_and_heading`` the value is [rate, heading], the heading integrated from the
measured rates since the first reading (rectangle rule), as an integrating gyro reports it.
"""
from __future__ import annotations

from typing import Literal, Optional

import numpy as np
from pydantic import Field, ValidationInfo, field_validator

from ..config import Finite, NonNegFloat, PositiveFloat
from .base import MeasurementModel, Sensor, SensorSpec, register_sensor
from .noise import (BiasInstabilitySpec, BiasSpec, GaussMarkovSpec, NoiseChain, QuantizationSpec, RandomWalkSpec,
                    SaturationSpec, ScaleFactorSpec, WhiteDensitySpec, make_piece)


class GyroSpec(SensorSpec):
    type: Literal["gyro"]
    rate_hz: PositiveFloat = 100.0
    bias_rad_s: Finite = 0.0
    turn_on_bias_sigma_rad_s: NonNegFloat = 0.0
    arw_rad_per_sqrt_s: NonNegFloat = 0.0
    bias_instability_rad_s: NonNegFloat = 0.0
    bias_instability_tau_s: Optional[tuple[PositiveFloat, PositiveFloat]] = Field(default=None, validate_default=True)
    rrw_rad_s_per_sqrt_s: NonNegFloat = 0.0
    gauss_markov_sigma_rad_s: NonNegFloat = 0.0
    gauss_markov_tau_s: PositiveFloat = 100.0
    scale_factor: Finite = 0.0
    scale_factor_sigma: NonNegFloat = 0.0
    resolution_rad_s: Optional[PositiveFloat] = None
    range_rad_s: Optional[PositiveFloat] = None
    output: Literal["rate", "rate_and_heading"] = "rate"

    @field_validator("bias_instability_tau_s")
    @classmethod
    def _flat_range(cls, r, info: ValidationInfo):
        if r is None and info.data.get("bias_instability_rad_s", 0.0) > 0:
            raise ValueError("a bias instability needs the [min, max] tau (s) of its flat Allan deviation "
                             "(the datasheet's Allan plot)")
        if r is not None and r[1] <= r[0]:
            raise ValueError("[min, max] with max greater than min")
        return r

    def rate_noise_specs(self) -> list:
        """The noise-library pieces of the rate noise that are present, in the order applied:
        Gauss-Markov bias, bias instability, rate random walk, white (angle random walk)."""
        out = []
        if self.gauss_markov_sigma_rad_s > 0:
            out.append(GaussMarkovSpec(type="gauss_markov", sigma=self.gauss_markov_sigma_rad_s,
                                       tau_s=self.gauss_markov_tau_s))
        if self.bias_instability_rad_s > 0:
            lo, hi = self.bias_instability_tau_s
            out.append(BiasInstabilitySpec(type="bias_instability", instability=self.bias_instability_rad_s,
                                           tau_min_s=lo, tau_max_s=hi))
        if self.rrw_rad_s_per_sqrt_s > 0:
            out.append(RandomWalkSpec(type="random_walk", sigma_per_sqrt_s=self.rrw_rad_s_per_sqrt_s))
        if self.arw_rad_per_sqrt_s > 0:
            out.append(WhiteDensitySpec(type="white_density", sigma_per_sqrt_s=self.arw_rad_per_sqrt_s))
        return out


class GyroRateModel(MeasurementModel):
    """z = omega + v with omega = x[omega_index] (a state that carries the yaw rate);
    R = arw^2 rate_hz + the stationary variance of the bias pieces (the unmodelled drift as
    noise: the Gauss-Markov sigma^2 and the bias instability's summed component variances)."""

    angular = (False,)

    def __init__(self, spec: GyroSpec, omega_index: int = 3):
        self.spec = spec
        self.omega_index = omega_index
        self._bias_var = NoiseChain([make_piece(p) for p in spec.rate_noise_specs()
                                     if p.type in ("gauss_markov", "bias_instability")]).variance()

    def h(self, x):
        return np.array([np.asarray(x, dtype=float)[self.omega_index]])

    def H(self, x):
        row = np.zeros((1, np.asarray(x).size))
        row[0, self.omega_index] = 1.0
        return row

    def R(self, x=None):
        s = self.spec
        return np.array([[s.arw_rad_per_sqrt_s ** 2 * s.rate_hz + self._bias_var]])


@register_sensor
class Gyro(Sensor):
    type_name = "gyro"
    spec_model = GyroSpec
    unit = "rad/s"

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        s = self.spec
        specs = []
        if s.scale_factor or s.scale_factor_sigma:
            specs.append(ScaleFactorSpec(type="scale_factor", scale=s.scale_factor, sigma=s.scale_factor_sigma))
        if s.bias_rad_s or s.turn_on_bias_sigma_rad_s:
            specs.append(BiasSpec(type="bias", bias=s.bias_rad_s, sigma=s.turn_on_bias_sigma_rad_s))
        specs += s.rate_noise_specs()
        if s.resolution_rad_s is not None:
            specs.append(QuantizationSpec(type="quantization", resolution=s.resolution_rad_s))
        if s.range_rad_s is not None:
            specs.append(SaturationSpec(type="saturation", min=-s.range_rad_s, max=s.range_rad_s))
        self.noise = NoiseChain([make_piece(p) for p in specs])
        self._last_t = None
        self._heading = 0.0
        if s.output == "rate_and_heading":
            self.unit = "rad/s, rad"

    def reset(self, rng):
        self.noise.reset(rng)
        self._last_t, self._heading = None, 0.0

    def _measure(self, truth, world, rng):
        dt = 1.0 / self.spec.rate_hz if self._last_t is None else truth.t - self._last_t
        true_rate = float(truth.twist[2]) * self.mount_tf[2, 2]
        rate = float(self.noise.apply(true_rate, dt if dt > 0 else 1.0 / self.spec.rate_hz, rng))
        if self._last_t is not None:
            self._heading += rate * max(dt, 0.0)
        self._last_t = truth.t
        value = rate if self.spec.output == "rate" else [rate, self._heading]
        return value, True, {}

    def measurement_model(self, world=None):
        return GyroRateModel(self.spec)


__all__ = ["GyroSpec", "Gyro", "GyroRateModel"]
