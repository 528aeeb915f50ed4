"""Pole and cylinder landmarks from a laser scan: range-bearing observations (book Ex. 12.4, (12.64)).

Extraction (:func:`extract_poles`): the valid beams are split into segments wherever consecutive
ranges jump by more than ``jump_m``; a segment of at least ``min_points`` beams that stands in
front of both neighbours (each neighbour invalid or farther by more than ``jump_m``) and whose
chord is at most 2 ``max_radius_m`` is fitted with a circle (algebraic fit refined by Gauss-Newton
on the geometric distances).  A fit with radius in (0, ``max_radius_m``] whose centre lies behind
the points gives an observation (range, bearing) of the centre in the sensor frame.

Each observation carries the index of the world landmark its middle beam hit (known
correspondence, as simulators give it), or -1 for another round object (a pillar).
:class:`~wmr_sense.sensors.base.RangeBearingModel` is h(x) for one landmark with its analytic
Jacobian; :meth:`LaserLandmarks.observe` gives one such part per associated row.
"""
from __future__ import annotations

import math
from typing import Optional

import numpy as np
from pydantic import Field

from ..config import NonNegFloat, PositiveFloat, deg
from .base import MeasurementModel, Observation, RangeBearingModel, register_sensor
from .laser import LaserScanner, LaserSpec


def _fit_circle(pts: np.ndarray, iterations: int = 10):
    """Centre (2,) and radius of the circle nearest the points (Kasa, then Gauss-Newton)."""
    a = np.column_stack([pts, np.ones(len(pts))])
    b = -(pts ** 2).sum(axis=1)
    sol, *_ = np.linalg.lstsq(a, b, rcond=None)
    c = -0.5 * sol[:2]
    r = math.sqrt(max(c @ c - sol[2], 0.0))
    for _ in range(iterations):
        d = pts - c
        dist = np.linalg.norm(d, axis=1)
        res = dist - r
        jac = np.column_stack([-d / dist[:, None], -np.ones(len(pts))])
        step, *_ = np.linalg.lstsq(jac, -res, rcond=None)
        c, r = c + step[:2], r + step[2]
        if np.abs(step).max() < 1e-10:
            break
    return c, r


def extract_poles(ranges, valid, bearings, jump_m: float, min_points: int, max_radius_m: float):
    """Observations of round objects in one scan: list of (range, bearing, radius, middle beam)."""
    r, ok, b = np.asarray(ranges, float), np.asarray(valid, bool), np.asarray(bearings, float)
    n = len(r)
    out = []
    i = 0
    while i < n:
        if not ok[i]:
            i += 1
            continue
        j = i
        while j + 1 < n and ok[j + 1] and abs(r[j + 1] - r[j]) <= jump_m:
            j += 1
        before = i == 0 or not ok[i - 1] or r[i - 1] - r[i] > jump_m
        after = j == n - 1 or not ok[j + 1] or r[j + 1] - r[j] > jump_m
        pts = np.column_stack([r[i:j + 1] * np.cos(b[i:j + 1]), r[i:j + 1] * np.sin(b[i:j + 1])])
        if j - i + 1 >= min_points and before and after and np.linalg.norm(pts[-1] - pts[0]) <= 2 * max_radius_m:
            c, rad = _fit_circle(pts)
            if 0.0 < rad <= max_radius_m and np.linalg.norm(c) > r[i:j + 1].mean():
                out.append((float(np.linalg.norm(c)), float(math.atan2(c[1], c[0])), float(rad), (i + j) // 2))
        i = j + 1
    return out


class LaserLandmarkSpec(LaserSpec):
    """A laser scanner whose output is pole/cylinder observations (see docs/sensors.md)."""

    jump_m: PositiveFloat = 0.15
    min_points: int = Field(4, ge=3, le=100_000)
    max_radius_m: PositiveFloat = 0.3
    range_sigma_m: NonNegFloat = 0.02        # R of an observation
    bearing_sigma_deg: NonNegFloat = 0.5


@register_sensor
class LaserLandmarks(LaserScanner):
    """Value: (L, 3) rows [range_m, bearing_rad, landmark index or -1]; invalid when L = 0."""

    type_name = "laser_landmarks"
    spec_model = LaserLandmarkSpec
    unit = "m, rad, id"

    def from_hits(self, request, hits, truth, world, rng):
        ranges, _, extra = super().from_hits(request, hits, truth, world, rng)
        sp = self.spec
        found = extract_poles(ranges, extra["beam_valid"], self.bearings, sp.jump_m, sp.min_points, sp.max_radius_m)
        mesh = hits.mesh_id.reshape(self.n_beams, -1)[:, 0]
        names = {lm.name: k for k, lm in enumerate(world.landmarks)}
        ids = [names.get(world.entities[mesh[m]].name, -1) if mesh[m] >= 0 else -1 for *_, m in found]
        value = np.array([[rg, br, i] for (rg, br, _, _), i in zip(found, ids)], dtype=float).reshape(-1, 3)
        return value, len(found) > 0, {"radius_m": [f[2] for f in found]}

    def reading_points(self, measurement, truth) -> np.ndarray:
        tf = self.sensor_tf(truth)
        v = np.asarray(measurement.value).reshape(-1, 3)
        pts = np.column_stack([v[:, 0] * np.cos(v[:, 1]), v[:, 0] * np.sin(v[:, 1]), np.zeros(len(v))])
        return pts @ tf[:3, :3].T + tf[:3, 3]

    def measurement_model(self, world=None, landmark: Optional[int] = None) -> Optional[MeasurementModel]:
        """The range-bearing model of world landmark ``landmark`` (None without one)."""
        if world is None or landmark is None:
            return None
        return self.landmark_model(world.landmarks[landmark].position)

    def landmark_model(self, landmark_xy) -> RangeBearingModel:
        """This sensor's range-bearing model of a landmark at ``landmark_xy`` (None: a state landmark)."""
        pm = self.planar_mount
        return RangeBearingModel(landmark_xy, pm.xy, pm.yaw, self.spec.range_sigma_m, deg(self.spec.bearing_sigma_deg))

    def observe(self, m, world) -> Optional[Observation]:
        """One part (range, bearing) per row with a landmark id (rows with id -1 are other round
        objects, not associated), each modelled against the world's landmark of that id; the parts
        are gated one by one."""
        parts, keys = [], []
        for row in np.asarray(m.value, dtype=float).reshape(-1, 3):
            if row[2] < 0 or not np.isfinite(row).all():
                continue
            lid = int(row[2])
            xy = world.landmarks[lid].position if world is not None else None
            parts.append((row[:2], self.landmark_model(xy)))
            keys.append(lid)
        return Observation(parts, tuple(keys), gate_parts=True) if parts else None


__all__ = ["extract_poles", "LaserLandmarkSpec", "RangeBearingModel", "LaserLandmarks"]   # the model re-exported
