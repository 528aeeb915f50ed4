"""GPS receiver (book Sec 4.7): a fix from the satellites the world does not hide.

Every reading: the constellation's lines of sight at ``epoch_s + t`` above ``elevation_mask_deg``
are ray-cast from the antenna (mount point) through the world; a satellite counts if the ray
hits nothing within ``los_range_m``.  A fix needs >= ``min_satellites`` (4: three for position,
one for the clock, L3649) and never exists in an ``indoor`` world.  The horizontal error is
e = L (sigma_w z + g), L L^T = Q_EN the east-north block of the DOP matrix of the visible
satellites, z white N(0, I), g a Gauss-Markov vector (``uere_gm_sigma_m``, ``uere_gm_tau_s``) - so
cov(e) = (sigma_w^2 + sigma_gm^2) Q_EN and the error scales with HDOP.  Value: [x, y] (m, world =
local ENU frame); extra: lat_deg/lon_deg around the world's geodetic origin, velocity_m_s (truth +
white ``velocity_sigma_m_s``), hdop, satellites, cov_m2.  No fix: invalid, NaN.
"""
from __future__ import annotations

import math
from typing import Literal

import numpy as np
from pydantic import Field

from ..config import Finite, NonNegFloat, PositiveFloat
from ..geometry import rot2
from .base import MeasurementModel, Observation, PlanarMount, Sensor, SensorSpec, register_sensor
from .constellation import dop, elevation, local_to_geodetic, sky
from .noise import GaussMarkovSpec, NoiseChain, WhiteSpec, make_piece

NOMINAL_HDOP = 1.5      # R before the first fix
RAY_START_M = 1e-3      # rays start this far along their direction (an antenna on a surface)


class GpsSpec(SensorSpec):
    type: Literal["gps"]
    rate_hz: PositiveFloat = 1.0
    elevation_mask_deg: float = Field(10.0, ge=0.0, lt=90.0)
    min_satellites: int = Field(4, ge=4, le=64)
    uere_sigma_m: NonNegFloat = 3.0
    uere_gm_sigma_m: NonNegFloat = 0.0
    uere_gm_tau_s: PositiveFloat = 300.0
    velocity_sigma_m_s: NonNegFloat = 0.1
    epoch_s: Finite = 0.0
    los_range_m: PositiveFloat = 5000.0


def visible_satellites(world, antennas: np.ndarray, los: np.ndarray, mask_rad: float,
                       max_range: float) -> np.ndarray:
    """(N, S) True where satellite s is above the mask and unobstructed from antenna n (one
    batched ray cast for all pairs)."""
    antennas = np.asarray(antennas, dtype=float).reshape(-1, 3)
    up = elevation(los) >= mask_rad
    vis = np.zeros((len(antennas), len(los)), dtype=bool)
    idx = np.flatnonzero(up)
    if idx.size == 0 or len(antennas) == 0:
        return vis
    dirs = np.tile(los[idx], (len(antennas), 1))
    origins = np.repeat(antennas, idx.size, axis=0) + RAY_START_M * dirs   # off the surface it sits on
    hits = world.cast(origins, dirs, max_range)
    vis[:, idx] = ~hits.hit.reshape(len(antennas), idx.size)
    return vis


class GpsPositionModel(MeasurementModel):
    """z = p + R(phi) m_xy + v (the antenna at lever arm m); R = ``cov``, the covariance the
    receiver reported with the fix (uere^2 Q_EN)."""

    dim = 2
    angular = (False, False)

    def __init__(self, mount: PlanarMount, cov):
        self.mount = mount
        self.cov = np.asarray(cov, dtype=float).reshape(2, 2)

    @property
    def lever(self) -> np.ndarray:
        return np.array(self.mount.xy)

    def h(self, x):
        return self.mount.origin(np.asarray(x, dtype=float))

    def H(self, x):
        x = np.asarray(x, dtype=float)
        out = np.zeros((2, x.size))
        out[:, :2] = np.eye(2)
        out[:, 2] = self.mount.dlever_dphi(x[2])
        return out

    def R(self, x=None):
        return self.cov.copy()


@register_sensor
class Gps(Sensor):
    type_name = "gps"
    spec_model = GpsSpec
    unit = "m"

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        s = self.spec
        # the range error sigma_w z + g (m, before the DOP factor) and the velocity noise (m/s)
        self._uere = NoiseChain([make_piece(WhiteSpec(type="white", sigma=s.uere_sigma_m), (2,)),
                                 make_piece(GaussMarkovSpec(type="gauss_markov", sigma=s.uere_gm_sigma_m,
                                                            tau_s=s.uere_gm_tau_s), (2,))])
        self._velocity_noise = make_piece(WhiteSpec(type="white", sigma=s.velocity_sigma_m_s), (2,))
        self.uere_var = self._uere.variance()
        self._last_t = None

    def reset(self, rng):
        self._uere.reset(rng)
        self._velocity_noise.reset(rng)
        self._last_t = None

    def antenna(self, truth) -> np.ndarray:
        return self.sensor_tf(truth)[:3, 3]

    def _measure(self, truth, world, rng):
        s = self.spec
        dt = 0.0 if self._last_t is None else max(truth.t - self._last_t, 0.0)
        self._last_t = truth.t
        uere = self._uere.apply(np.zeros(2), dt, rng)
        vel = self._velocity_noise.apply(rot2(truth.state[2]) @ np.asarray(truth.twist[:2], dtype=float), dt, rng)
        geo = world.spec.geodetic_origin
        nan2 = [math.nan, math.nan]
        ant = self.antenna(truth)
        if world.spec.indoor:
            return nan2, False, {"satellites": 0, "reason": "indoor"}
        los = sky(s.epoch_s + truth.t, geo.lat_deg, geo.lon_deg, geo.alt_m)
        vis = visible_satellites(world, ant, los, math.radians(s.elevation_mask_deg), s.los_range_m)[0]
        n = int(vis.sum())
        if n < s.min_satellites:
            return nan2, False, {"satellites": n, "reason": "too few satellites"}
        d = dop(los[vis])
        q_en = d["Q"][:2, :2]
        err = np.linalg.cholesky(q_en) @ uere
        pos = ant[:2] + err
        cov = self.uere_var * q_en
        lat, lon = local_to_geodetic(pos[0], pos[1], geo.lat_deg, geo.lon_deg)
        return pos.tolist(), True, {"lat_deg": lat, "lon_deg": lon, "velocity_m_s": vel.tolist(),
                                    "hdop": d["hdop"], "satellites": n, "cov_m2": cov.tolist()}

    def _stamp(self, truth, value, valid, extra):
        m = super()._stamp(truth, value, valid, extra)
        if m.valid:
            m.cov = np.array(extra["cov_m2"], dtype=float)   # the receiver reports it with the fix
        return m

    def nominal_cov(self) -> np.ndarray:
        """The covariance at the nominal HDOP (a fix that reports none)."""
        return self.uere_var * NOMINAL_HDOP ** 2 / 2.0 * np.eye(2)

    def measurement_model(self, world=None, cov=None):
        """The antenna-position model with ``cov`` (default: the nominal-HDOP covariance)."""
        return GpsPositionModel(self.planar_mount, self.nominal_cov() if cov is None else cov)

    def observe(self, m, world):
        """The fix with the covariance that came with it (never a later fix's)."""
        return Observation([(self.reading_vector(m), self.measurement_model(world, m.cov))])


__all__ = ["GpsSpec", "Gps", "GpsPositionModel", "visible_satellites"]
