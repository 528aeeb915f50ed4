"""What every ray-cast range sensor shares: the range gate, range noise, beams, lines of sight.

A range sensor reports one range per beam.  A beam without a detectable return reads the
maximum range with ``valid = false`` (REP-117 would say +inf; the book says "no obstacle is
detected within the corresponding distance", so the device's maximum is what it outputs).
Noise: ``sigma_fraction`` adds white noise proportional to the range (the noise library's
``proportional`` piece: Stage's proportional ranger noise; the book's 98-99.1 % sonar accuracy),
then the ``noise:`` chain of the noise library is applied in its order (e.g. white, quantization).
"""
from __future__ import annotations

import weakref

import numpy as np
from pydantic import model_validator

from ..config import NonNegFloat, PositiveFloat
from .base import SensorSpec
from .noise import NoiseChain, NoiseList, ProportionalSpec, make_noise, make_piece

#: Secondary rays start this far off the surface (m) so they do not hit it again.
SURFACE_OFFSET_M = 1e-5


class RangeSpec(SensorSpec):
    """Fields of every range sensor (metres)."""

    min_range_m: NonNegFloat = 0.0
    max_range_m: PositiveFloat
    sigma_fraction: NonNegFloat = 0.0
    noise: NoiseList = []

    @model_validator(mode="after")
    def _gate(self):
        if self.max_range_m <= self.min_range_m:
            raise ValueError("max_range_m must be greater than min_range_m")
        return self


class RangeNoise:
    """Proportional white noise then the noise chain, per beam; NaN or out-of-gate -> invalid."""

    def __init__(self, spec: RangeSpec, n_beams: int):
        self.spec = spec
        self.proportional = make_piece(ProportionalSpec(type="proportional", sigma_fraction=spec.sigma_fraction),
                                       (n_beams,))
        self.chain: NoiseChain = make_noise(spec.noise, shape=(n_beams,))
        self.dt = 1.0 / spec.rate_hz

    def reset(self, rng: np.random.Generator) -> None:
        self.proportional.reset(rng)
        self.chain.reset(rng)

    def apply(self, ranges: np.ndarray, detected: np.ndarray, rng: np.random.Generator):
        """(readings, valid): noise is drawn for every beam (valid or not) so the stream of
        random numbers does not depend on what the beams hit.  A beam without a return enters
        the chain as NaN, so a ``latency`` piece delays its validity with its value."""
        r = np.asarray(ranges, dtype=float)
        base = self.proportional.apply(np.where(detected, r, np.nan), self.dt, rng)
        noisy = np.asarray(self.chain.apply(base, self.dt, rng), dtype=float).reshape(r.shape)
        valid = np.isfinite(noisy)
        noisy = np.where(valid, noisy.clip(self.spec.min_range_m, self.spec.max_range_m), self.spec.max_range_m)
        return noisy, valid

    def variance(self, ranges) -> np.ndarray:
        """Stationary variance of a reading of true range ``ranges`` (for R)."""
        r = np.asarray(ranges, dtype=float)
        return (self.spec.sigma_fraction * r) ** 2 + self.chain.variance()


_TABLES: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def material_table(world, key: str, build):
    """Per-material arrays derived once per world (``build(world)``), cached while the world lives."""
    per_world = _TABLES.setdefault(world, {})
    if key not in per_world:
        per_world[key] = build(world)
    return per_world[key]


def axis_reading_point(sensor, measurement, truth) -> np.ndarray:
    """World point of a single-beam reading along the sensor's x axis ((0, 3) when invalid; plots)."""
    if not measurement.valid:
        return np.zeros((0, 3))
    tf = sensor.sensor_tf(truth)
    return (tf[:3, 3] + tf[:3, 0] * float(measurement.value))[None, :]


def planar_directions(angles: np.ndarray) -> np.ndarray:
    """Unit vectors in the sensor's x-y plane at the given angles (rad, CCW from x)."""
    a = np.asarray(angles, dtype=float)
    return np.stack([np.cos(a), np.sin(a), np.zeros_like(a)], axis=-1)


def visible(world, frm: np.ndarray, to: np.ndarray, tol_m: float = 1e-3) -> np.ndarray:
    """True where the straight segment frm -> to (N, 3 each) is not blocked by geometry."""
    d = to - frm
    length = np.linalg.norm(d, axis=1)
    if len(length) == 0:
        return np.zeros(0, dtype=bool)
    hits = world.cast(frm, d, np.inf)
    return hits.distance >= length - tol_m


__all__ = ["RangeSpec", "RangeNoise", "planar_directions", "visible",
           "SURFACE_OFFSET_M", "material_table"]
