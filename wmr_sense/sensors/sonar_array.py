"""Sonar arrays: a ring or a listed layout of transducers, a firing schedule and crosstalk.

The array fires one group of transducers per slot (``rate_hz`` slots per second, the groups in
turn: slot k = round(t rate_hz) fires ``groups[k mod len(groups)]``), so each transducer reads
rate_hz / len(groups) times per second.  A slot must be at least as long as the listening window
2 max_range / v_assumed, so echoes never spill into the next slot.  Transducers fired in the same
slot hear each other (book L13410, "echo interference"): the ping of j, scattered at a first hit
P of one of its rays, reaches receiver i with energy P_tx,j P_rx,i g / R^2, R = (|S_j P| + |P S_i|)/2,
g = rho (n.a)(n.b) on a diffuse surface and g = rho if the bisector of a = P->S_j and b = P->S_i
lies within the critical angle of the normal on a specular one, if P is in sight of S_i; it
competes with i's own echoes for the first audible return.  Each transducer's own echoes follow
the single-sonar rules of :mod:`wmr_sense.sensors.sonar`.
"""
from __future__ import annotations

import math
from typing import Optional

import numpy as np
from pydantic import Field, model_validator

from ..config import Finite, StrictModel, Vec3, deg
from ..geometry import se3
from .base import MeasurementModel, RayRequest, register_sensor
from .range_model import BeamRangeModel, ExpectedRange
from .sonar import KIND_NAMES, FirstEchoes, SonarCore, SonarDevice, SonarSpec, crosstalk_echoes, speed_of_sound


class Ring(StrictModel):
    """``count`` transducers facing outwards, evenly spaced, the first at ``start_deg``."""

    count: int = Field(ge=1, le=64)
    radius_m: float = Field(ge=0.0, allow_inf_nan=False)
    height_m: Finite = 0.0
    start_deg: Finite = 0.0


class Transducer(StrictModel):
    xyz: Vec3
    yaw_deg: Finite


class SonarArraySpec(SonarSpec):
    """A sonar array file (see docs/sensors.md, "Sonar arrays")."""

    ring: Optional[Ring] = None
    transducers: Optional[list[Transducer]] = None
    groups: Optional[list[list[int]]] = None

    @model_validator(mode="after")
    def _layout(self):
        if (self.ring is None) == (self.transducers is None):
            raise ValueError("give exactly one of ring or transducers")
        n = self.count
        if self.groups is not None:
            flat = sorted(i for g in self.groups for i in g)
            if flat != list(range(n)) or any(len(g) == 0 for g in self.groups):
                raise ValueError(f"groups must use every transducer 0..{n - 1} exactly once")
        window = self.listening_window_s
        if 1.0 / self.rate_hz < window:
            raise ValueError(f"a firing slot (1/rate_hz = {1e3 / self.rate_hz:.1f} ms) is shorter than the "
                             f"listening window 2 max_range/v = {1e3 * window:.1f} ms")
        return self

    @property
    def count(self) -> int:
        return self.ring.count if self.ring is not None else len(self.transducers)

    def transducer_tfs(self) -> list[np.ndarray]:
        """Each transducer's frame in the array frame (x = beam axis)."""
        if self.transducers is not None:
            return [se3(t.xyz, (0.0, 0.0, deg(t.yaw_deg))) for t in self.transducers]
        r = self.ring
        yaws = [deg(r.start_deg) + 2.0 * math.pi * i / r.count for i in range(r.count)]
        return [se3((r.radius_m * math.cos(a), r.radius_m * math.sin(a), r.height_m), (0.0, 0.0, a)) for a in yaws]

    def schedule(self) -> list[list[int]]:
        return self.groups if self.groups is not None else [[i] for i in range(self.count)]


@register_sensor
class SonarArray(SonarDevice):
    """A ring or layout of sonars sharing one beam model; value = (N,) ranges, NaN where the
    transducer did not fire in this slot (see ``extra['fired']``)."""

    type_name = "sonar_array"
    spec_model = SonarArraySpec
    unit = "m"

    def __init__(self, name, spec: SonarArraySpec, mount=None, failures=None):
        super().__init__(name, spec, mount, failures)
        self.n = spec.count
        self.core = SonarCore(spec, self.n)
        self.transducer_tfs = spec.transducer_tfs()
        self.groups = spec.schedule()

    def reset(self, rng):
        self.core.noise.reset(rng)

    def group_at(self, t: float) -> list[int]:
        return self.groups[int(round(t * self.spec.rate_hz)) % len(self.groups)]

    def ray_request(self, truth, rng):
        group = self.group_at(truth.t)
        base = self.sensor_tf(truth)
        tfs = [base @ self.transducer_tfs[i] for i in group]
        rays = self.core.rays(tfs)
        return RayRequest(rays["origins"], rays["directions"], np.inf, {"group": group, "rays": rays, "t": truth.t})

    def ping_frames(self, body_tf: np.ndarray, t: float) -> list[np.ndarray]:
        base = body_tf @ self.mount_tf
        return [base @ self.transducer_tfs[i] for i in self.group_at(t)]

    def echoes(self, request, hits, world) -> FirstEchoes:
        """Each transducer's first audible echo of a cast request (before noise): its own
        echoes and, with crosstalk, those of the other pings of its slot and of the view's pings."""
        core, rays = self.core, request.data["rays"]
        group = np.asarray(request.data["group"])
        first = core.first_echoes(self.n, world)
        heard_by = None
        if self.spec.crosstalk and len(group) > 1:
            rx_origin = np.array([tf[:3, 3] for tf in rays["tfs"]])
            rx_axis = np.array([tf[:3, 0] for tf in rays["tfs"]])

            def heard_by(r, sonar, h, f):
                crosstalk_echoes(world, core.beam, sonar, r["origins"], r["weight"], h, group, rx_origin, rx_axis, f)
        core.fold(world, rays, group[rays["local"]], hits, first, heard_by)
        self.hear(request, first, world, world.pings)
        return first

    def from_echoes(self, request, first, world, rng):
        q = request.data
        value, valid, true_r, entity, kind = self.core.readings(first, world, rng)
        fired = np.zeros(self.n, dtype=bool)
        fired[q["group"]] = True
        valid &= fired
        value = np.where(fired, value, np.nan)
        v_true = speed_of_sound(world.temperature_K)
        extra = {"fired": list(q["group"]), "beam_valid": valid,
                 "echo_kind": [KIND_NAMES[int(kind[i])] if kind[i] >= 0 else None for i in range(self.n)],
                 "time_of_flight_s": np.where(np.isfinite(true_r), 2.0 * true_r / v_true, np.nan)}
        return value, bool(valid.any()), extra

    def reading_points(self, measurement, truth) -> np.ndarray:
        base = self.sensor_tf(truth)
        pts = []
        valid = measurement.extra.get("beam_valid", np.zeros(self.n, dtype=bool))
        for i in measurement.extra.get("fired", []):
            if not valid[i]:
                continue
            tf = base @ self.transducer_tfs[i]
            pts.append(tf[:3, 3] + tf[:3, 0] * float(measurement.value[i]))
        return np.array(pts).reshape(-1, 3)

    def measurement_model(self, world=None) -> Optional[MeasurementModel]:
        """Expected range of every transducer (all N, whichever fired)."""
        if world is None:
            return None
        rays = self.core.model_rays()
        tfs = [self.mount_tf @ t for t in self.transducer_tfs]
        origins = np.concatenate([np.broadcast_to(tf[:3, 3], rays.shape) for tf in tfs])
        dirs = np.concatenate([rays @ tf[:3, :3].T for tf in tfs])
        beam = np.repeat(np.arange(self.n), len(rays))
        return BeamRangeModel(ExpectedRange(world, origins, dirs, beam, self.n, self.spec.max_range_m),
                              self.core.noise.variance)


__all__ = ["Ring", "Transducer", "SonarArraySpec", "SonarArray"]
