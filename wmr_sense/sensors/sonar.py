"""Ultrasonic range sensor (book Sec 4.4.1): a cone of rays, echo energy, time of flight.

Beam (book L3135-3147): a circular piston of active radius ``a`` at wave number mu = 2 pi / lambda,
lambda = v_s / f, radiates the one-way intensity pattern P(theta) = (2 J1(x) / x)^2,
x = mu a sin(theta).  Its half-power angle satisfies mu a sin(theta_3dB / 2) = 1.616 (the book
rounds it to 1.6: a = 1.6 / (mu sin(theta_3dB / 2))).  The main lobe ends at the first zero of J1
(x = 3.832); the first side lobe reaches the second zero (x = 7.016).  Rays are sampled over the
main lobe (and the first side lobe if ``side_lobes``) and carry P(theta) as their weight.

Echo of a ray that meets a surface at incidence psi (angle to the normal) after a path of
one-way length R: energy E = P_tx P_rx g / R^2 with g = rho cos^2 psi on a diffuse surface
(Lambertian scattering back to the source) and g = rho when psi <= critical angle on a specular
one (0 beyond: the sound is mirrored away and the ray continues as a bounce).  A bounce that
ends on a surface which returns it (the rule above) gives the too-long multipath reading R =
total path; a path that after two or more mirrorings heads back to the transducer (a corner
reflector) gives R = half the closed path.  The echo heard is the first one (shortest R) with
E >= 1 / detection_range_m^2 inside the listening window [blanking, max range]; none -> no echo.

Timing (L3125-3131): the echo returns after t0 = 2 R / v_true with v_true = sqrt(gamma R_air T)
at the world's temperature; the device converts with its assumed speed, reading = v_assumed t0 / 2,
so a temperature mismatch scales every reading by v_assumed / v_true.

Crosstalk: another transducer's ping, scattered at the first hits of its rays
(:func:`crosstalk_echoes`; the rule in :mod:`wmr_sense.sensors.sonar_array`) or, from another
robot, also along the direct path (:func:`hear_pings`), competes with the sonar's own echoes.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from typing import Any, Literal, Optional

import numpy as np
from pydantic import Field, model_validator
from scipy.special import j1

from ..config import PositiveFloat, deg
from . import kernels
from .base import Measurement, MeasurementModel, RayRequest, RaySensor, register_sensor
from .range_model import BeamRangeModel, ExpectedRange
from .ranging import (SURFACE_OFFSET_M, RangeNoise, RangeSpec, axis_reading_point, material_table, planar_directions,
                      visible)

GAMMA_AIR = 1.4            # ratio of specific heats of dry air
R_AIR_J_KG_K = 287.05      # specific gas constant of dry air, J/(kg K)
X_HALF_POWER = 1.6163      # (2 J1(x)/x)^2 = 1/2
X_FIRST_NULL = 3.8317      # first zero of J1: edge of the main lobe
X_SECOND_NULL = 7.0156     # second zero of J1: edge of the first side lobe

KIND_DIRECT, KIND_MULTIPATH, KIND_CROSSTALK, KIND_ROBOT = 0, 1, 2, 3
KIND_NAMES = ("direct", "multipath", "crosstalk", "robot_crosstalk")     # robot_crosstalk: another robot's ping


def speed_of_sound(temperature_K: float) -> float:
    """v_s = sqrt(gamma R T) (book L3129-3131), R the specific gas constant of air (m/s)."""
    return math.sqrt(GAMMA_AIR * R_AIR_J_KG_K * temperature_K)


def piston_pattern(theta, mu_a: float) -> np.ndarray:
    """One-way intensity of a circular piston, normalised to 1 on the axis."""
    x = mu_a * np.sin(np.asarray(theta, dtype=float))
    safe = np.where(np.abs(x) < 1e-9, 1.0, x)
    return np.where(np.abs(x) < 1e-9, 1.0, (2.0 * j1(safe) / safe) ** 2)


def mu_a_from_beam_width(beam_width_rad: float) -> float:
    """mu a from the full 3 dB angle: mu a sin(theta_3dB / 2) = 1.616 (book: 1.6)."""
    return X_HALF_POWER / math.sin(beam_width_rad / 2.0)


def mu_a_from_radius(radius_m: float, frequency_hz: float, speed_m_s: float) -> float:
    """mu a with mu = 2 pi / lambda, lambda = v_s / f."""
    return 2.0 * math.pi * frequency_hz / speed_m_s * radius_m


def equivalent_beam_angle(mu_a: float) -> float:
    """Equivalent (two-way) beam angle delta = 5.78 / (mu a)^2 in steradians (book L3141)."""
    return 5.78 / mu_a ** 2


def _lobe_edge(mu_a: float, x_null: float) -> float:
    return math.asin(x_null / mu_a) if mu_a > x_null else math.pi / 2.0


def cone_directions(half_angle: float, spacing: float, sampling: str):
    """Unit ray directions (R, 3) about the sensor x axis and their off-axis angles (R,).

    ``cone``: rings every ``spacing`` from the axis out to ``half_angle``, each ring with rays
    about ``spacing`` apart; ``fan``: rays every ``spacing`` in the sensor's x-y plane."""
    n = int(math.floor(half_angle / spacing + 1e-9))
    if sampling == "fan":
        a = spacing * np.arange(-n, n + 1)
        return planar_directions(a), np.abs(a)
    dirs, off = [np.array([[1.0, 0.0, 0.0]])], [np.zeros(1)]
    for k in range(1, n + 1):
        th = k * spacing
        m = max(3, int(round(2.0 * math.pi * math.sin(th) / spacing)))
        az = 2.0 * math.pi * (np.arange(m) + 0.5 * (k % 2)) / m
        dirs.append(np.stack([np.full(m, math.cos(th)), math.sin(th) * np.cos(az), math.sin(th) * np.sin(az)], 1))
        off.append(np.full(m, th))
    return np.concatenate(dirs), np.concatenate(off)


class SonarSpec(RangeSpec):
    """A sonar file (see docs/sensors.md, "Sonar")."""

    rate_hz: PositiveFloat = 20.0
    min_range_m: float = Field(0.12, ge=0.0, allow_inf_nan=False)
    max_range_m: PositiveFloat = 5.0
    frequency_hz: PositiveFloat = 49.4e3
    beam_width_deg: Optional[float] = Field(None, gt=0.0, lt=180.0)
    transducer_radius_m: Optional[PositiveFloat] = None
    sampling: Literal["cone", "fan"] = "cone"
    ray_spacing_deg: float = Field(0.5, ge=0.1, le=10.0)   # within the range noise (docs/sensors.md); >= 0.1 deg: at most ~2.5e6 rays
    coarse_spacing_deg: Optional[float] = Field(None, gt=0.0, le=10.0)   # two-level sampling (docs/sensors.md)
    side_lobes: bool = False
    detection_range_m: PositiveFloat = 10.0
    max_bounces: int = Field(2, ge=0, le=4)
    assumed_temperature_K: float = Field(293.15, gt=150.0, lt=400.0)
    crosstalk: bool = True          # hear the pings of other transducers (of its ring; of other robots)

    @model_validator(mode="after")
    def _one_beam(self):
        if (self.beam_width_deg is None) == (self.transducer_radius_m is None):
            raise ValueError("give exactly one of beam_width_deg (the 3 dB angle) or transducer_radius_m")
        if self.beam_width_deg is not None and "frequency_hz" in self.model_fields_set:
            raise ValueError("frequency_hz only shapes the beam with transducer_radius_m; drop it with beam_width_deg")
        if self.transducer_radius_m is not None and self.mu_a() <= X_HALF_POWER:
            raise ValueError("transducer_radius_m is too small for the wavelength: the beam has no 3 dB edge")
        if self.coarse_spacing_deg is not None:
            if self.sampling != "cone":
                raise ValueError("coarse_spacing_deg refines a cone: it needs sampling: cone")
            if self.coarse_spacing_deg < 2.0 * self.ray_spacing_deg:
                raise ValueError("coarse_spacing_deg must be at least twice ray_spacing_deg")
        return self

    @property
    def assumed_speed_m_s(self) -> float:
        return speed_of_sound(self.assumed_temperature_K)

    @property
    def listening_window_s(self) -> float:
        """2 max_range / v_assumed: how long after the ping an arrival is still read (later ones
        read beyond ``max_range_m``)."""
        return 2.0 * self.max_range_m / self.assumed_speed_m_s

    def mu_a(self) -> float:
        if self.beam_width_deg is not None:
            return mu_a_from_beam_width(deg(self.beam_width_deg))
        return mu_a_from_radius(self.transducer_radius_m, self.frequency_hz, self.assumed_speed_m_s)


@dataclass(frozen=True)
class Refinement:
    """Two-level sampling of a cone: coarse rays (a subset of the fine rays) cast first, and each
    one's cell, the fine rays nearer to it than to any other coarse ray, cast only where the
    coarse pass says a cell may hold an echo earlier than the first one heard (see
    :func:`refine_rows`).  Indices are into the beam's fine rays."""

    coarse: np.ndarray       # (C,) fine index of each coarse ray
    cell_ptr: np.ndarray     # (C + 1,) cell c holds cell_rays[cell_ptr[c]:cell_ptr[c + 1]]
    cell_rays: np.ndarray    # the other fine rays of each cell
    delta: np.ndarray        # (C,) largest angle (rad) from a coarse ray to a ray of its cell
    w_max: np.ndarray        # (C,) largest weight P(theta) in the cell
    nb_ptr: np.ndarray       # (C + 1,) neighbouring cells of c: nb[nb_ptr[c]:nb_ptr[c + 1]]
    nb: np.ndarray

    @classmethod
    def of(cls, directions: np.ndarray, weight: np.ndarray, extent: float,
           spacing: float, coarse_spacing: float) -> "Refinement":
        target, _ = cone_directions(extent, coarse_spacing, "cone")
        coarse = np.unique(np.argmax(directions @ target.T, axis=0))
        cell = np.argmax(directions @ directions[coarse].T, axis=1)
        cell[coarse] = np.arange(len(coarse))
        order = np.argsort(cell, kind="stable")
        counts = np.bincount(cell, minlength=len(coarse))
        cos_to_coarse = np.einsum("ij,ij->i", directions, directions[coarse][cell])
        angle = np.arccos(np.clip(cos_to_coarse, -1.0, 1.0))
        delta = np.zeros(len(coarse))
        np.maximum.at(delta, cell, angle)
        w_max = np.zeros(len(coarse))
        np.maximum.at(w_max, cell, weight)
        members = order[~np.isin(order, coarse)]
        ptr = np.concatenate([[0], np.cumsum(counts - 1)])
        c_dirs = directions[coarse]
        gap = np.arccos(np.clip(c_dirs @ c_dirs.T, -1.0, 1.0))
        near = (gap <= delta[:, None] + delta[None, :] + 1.5 * spacing) & ~np.eye(len(coarse), dtype=bool)
        nb_ptr = np.concatenate([[0], np.cumsum(near.sum(1))])
        return cls(coarse, ptr.astype(np.int64), members.astype(np.int64), delta, w_max, nb_ptr.astype(np.int64),
                   np.nonzero(near)[1].astype(np.int64))


@dataclass(frozen=True)
class SonarBeam:
    """The sampled beam of one transducer (sensor frame, axis +x)."""

    mu_a: float
    half_3db: float          # rad
    half_extent: float       # rad: main-lobe null, or side-lobe null with side lobes
    spacing: float           # rad
    directions: np.ndarray   # (R, 3)
    off_axis: np.ndarray     # (R,)
    weight: np.ndarray       # (R,) one-way intensity P(theta)
    refinement: Optional[Refinement] = None

    @classmethod
    def from_spec(cls, spec: SonarSpec) -> "SonarBeam":
        mu_a = spec.mu_a()
        extent = _lobe_edge(mu_a, X_SECOND_NULL if spec.side_lobes else X_FIRST_NULL)
        spacing = deg(spec.ray_spacing_deg)
        dirs, off = cone_directions(extent, spacing, spec.sampling)
        weight = piston_pattern(off, mu_a)
        refinement = None
        if spec.coarse_spacing_deg is not None:
            refinement = Refinement.of(dirs, weight, extent, spacing, deg(spec.coarse_spacing_deg))
        return cls(mu_a, math.asin(X_HALF_POWER / mu_a), extent, spacing, dirs, off, weight, refinement)

    @property
    def primary(self) -> np.ndarray:
        """Fine indices of the rays cast first: the coarse rays, or every ray."""
        if self.refinement is None:
            return np.arange(len(self.weight))
        return self.refinement.coarse

    def receive_weight(self, cos_off_axis: np.ndarray) -> np.ndarray:
        """P(theta) for arrivals at angle theta from the axis; 0 outside the sampled lobes."""
        th = np.arccos(np.clip(cos_off_axis, -1.0, 1.0))
        return np.where(th <= self.half_extent + 1e-12, piston_pattern(th, self.mu_a), 0.0)


class FirstEchoes:
    """Each transducer's earliest audible echo so far, the one it hears: one-way true range (inf:
    none), the entity that returned it and how (KIND_*).  Candidates are folded in as the
    physics produces them (direct, then each bounce, then crosstalk); of equal ranges the
    earlier stays.  Audible: energy >= ``threshold``, range in [``lo_m``, ``hi_m``]."""

    def __init__(self, n: int, threshold: float, lo_m: float, hi_m: float):
        self.range_m = np.full(n, np.inf)
        self.entity = np.full(n, -1, dtype=np.int64)
        self.kind = np.full(n, -1, dtype=np.int64)
        self.threshold, self.lo_m, self.hi_m = threshold, lo_m, hi_m

    def take(self, sonar, range_m, energy, entity, kind: int) -> None:
        kernels.take_first(self.range_m, self.entity, self.kind, sonar, range_m, energy, entity, kind,
                           self.threshold, self.lo_m, self.hi_m)


def _sonar_table(world):
    mats = [m.sonar for m in world.materials]
    return (np.array([m.surface == "specular" for m in mats]),
            np.cos(np.radians([m.critical_angle_deg for m in mats])),
            np.array([m.reflectivity for m in mats]))


def sonar_surface_table(world):
    """Per material: specular flag, cos(critical angle), reflectivity."""
    return material_table(world, "sonar", _sonar_table)


def trace_echoes(world, beam: SonarBeam, sonar: np.ndarray, origin: np.ndarray, axis: np.ndarray,
                 direction: np.ndarray, weight: np.ndarray, hits, max_path_m: float, max_bounces: int,
                 first: FirstEchoes) -> None:
    """Fold the echoes of primary rays (one row per ray: transducer index, origin, transducer
    axis, direction, transmit weight) with first ``hits`` into ``first``; specular bounces are
    cast here, one cast per bounce (and one for the corner paths' lines of sight)."""
    specular, cos_crit, rho = sonar_surface_table(world)
    n = len(hits)
    ids, path, gain = np.arange(n), np.zeros(n), np.ones(n)
    d = np.ascontiguousarray(direction, dtype=float)
    cos_back = math.cos(beam.spacing)
    for bounce in range(max_bounces + 1):
        ids, path, gain, d, p, ahead, ent = kernels.echo_phase(
            sonar, weight, ids, path, gain, d, bounce > 0, hits.distance, hits.point, hits.normal, hits.material_id,
            hits.mesh_id, specular, cos_crit, rho, max_path_m if bounce else np.inf, SURFACE_OFFSET_M,
            KIND_DIRECT if bounce == 0 else KIND_MULTIPATH, first.threshold, first.lo_m, first.hi_m,
            first.range_m, first.entity, first.kind)
        if len(ids) == 0:
            break
        if bounce >= 1:   # after two mirrorings a path can head straight back (corner reflector)
            back, off, rng_m = kernels.corner_geometry(origin, axis, ids, d, p, path)
            rx = beam.receive_weight(off)
            ok = (back >= cos_back) & (rx > 0) & (rng_m <= 0.5 * max_path_m)
            if np.any(ok):
                ok[ok] = visible(world, origin[ids[ok]], ahead[ok])
                first.take(sonar[ids[ok]], rng_m[ok], weight[ids[ok]] * rx[ok] * gain[ok] / rng_m[ok] ** 2,
                           ent[ok], KIND_MULTIPATH)
        if bounce == max_bounces:
            break
        hits = world.cast(ahead, d, max(max_path_m - float(path.min()), 0.0))


class SonarCore:
    """The physics shared by a single sonar and an array: rays, echoes, timing, noise."""

    def __init__(self, spec: SonarSpec, n_sonars: int):
        self.spec = spec
        self.beam = SonarBeam.from_spec(spec)
        self.noise = RangeNoise(spec, n_sonars)
        self.threshold = 1.0 / spec.detection_range_m ** 2

    def rays(self, sensor_tfs: list[np.ndarray], fine: Optional[list[np.ndarray]] = None) -> dict:
        """Rays of the transducers whose frames are ``sensor_tfs`` (world): the beam's ``fine``
        rays of each (default: its primary rays), as origins, directions, transducer row,
        transducer axis, weight and fine index per ray, and the frames' origins and rotations."""
        beam = self.beam
        fine = fine if fine is not None else [beam.primary] * len(sensor_tfs)
        counts = [len(f) for f in fine]
        d = np.empty((sum(counts), 3))
        at = 0
        for tf, f in zip(sensor_tfs, fine):            # each transducer's cone rotated into the world
            np.matmul(beam.directions[f], tf[:3, :3].T, out=d[at:at + len(f)])
            at += len(f)
        tx = np.array([tf[:3, 3] for tf in sensor_tfs])
        axes = np.array([tf[:3, 0] for tf in sensor_tfs])
        local = np.repeat(np.arange(len(sensor_tfs)), counts)
        idx = np.concatenate(fine) if fine else np.zeros(0, np.int64)
        return {"origins": tx[local], "directions": d, "local": local, "axis": axes[local],
                "weight": beam.weight[idx], "fine": idx, "tfs": sensor_tfs}

    def fold(self, world, rays: dict, sonar: np.ndarray, hits, first: "FirstEchoes", heard_by=None) -> None:
        """Fold the echoes of cast ``rays`` (``sonar``: each ray's transducer index, ``hits``
        their first hits) into ``first``: bounces and corner paths, then ``heard_by(rays,
        sonar, hits, first)`` (crosstalk) if given.  With two-level sampling, the cells that may
        hold an earlier echo (:func:`kernels.refine_rows`) are cast next, in one cast, and folded
        the same way."""
        self._fold_pass(world, rays, sonar, hits, first, heard_by)
        ref = self.beam.refinement
        if ref is None or len(hits) == 0:
            return
        more = self.refined_rays(world, rays, sonar, hits, first, heard_by)
        if more is None:
            return
        rays2, sonar2 = more
        self._fold_pass(world, rays2, sonar2, world.cast(rays2["origins"], rays2["directions"]), first, heard_by)

    def _fold_pass(self, world, rays, sonar, hits, first, heard_by) -> None:
        trace_echoes(world, self.beam, sonar, rays["origins"], rays["axis"], rays["directions"], rays["weight"],
                     hits, self.max_path_m(world), self.spec.max_bounces, first)
        if heard_by is not None:
            heard_by(rays, sonar, hits, first)

    def refined_rays(self, world, rays, sonar, hits, first, heard_by):
        """The fine rays of the cells the coarse pass cannot rule out, and their transducer
        indices; None when there are none."""
        ref, tfs = self.beam.refinement, rays["tfs"]
        specular, _, rho = sonar_surface_table(world)
        n_cells = len(ref.coarse)
        cell = np.tile(np.arange(n_cells), len(tfs))
        if heard_by is not None:
            rx_origin = np.array([tf[:3, 3] for tf in tfs])
            rx_axis = np.array([tf[:3, 0] for tf in tfs])
            rx_sonar = sonar[::n_cells]
        else:
            rx_sonar, rx_origin, rx_axis = np.zeros(0, np.int64), np.zeros((0, 3)), np.zeros((0, 3))
        keep = kernels.refine_rows(sonar, cell, hits.distance, rays["directions"], hits.normal, hits.material_id,
                                   rays["origins"], specular, rho, ref.delta, ref.w_max, first.range_m,
                                   first.threshold, first.hi_m, rx_sonar, rx_origin, rx_axis, self.beam.half_extent,
                                   ref.nb_ptr, ref.nb)
        rows = np.flatnonzero(keep)
        if len(rows) == 0:
            return None
        local = rows // n_cells
        fine, frames, owners = [], [], []
        for row in np.unique(local):
            cells = rows[local == row] - row * n_cells
            f = kernels.gather_cells(ref.cell_ptr, ref.cell_rays, cells)
            if len(f):
                fine.append(f)
                frames.append(tfs[row])
                owners.append(sonar[row * n_cells])
        if not fine:
            return None
        rays2 = self.rays(frames, fine)
        return rays2, np.asarray(owners)[rays2["local"]]

    def speed_ratio(self, world) -> float:
        """v_assumed / v_true: the factor from true range to reading."""
        return self.spec.assumed_speed_m_s / speed_of_sound(world.temperature_K)

    def max_path_m(self, world) -> float:
        """Longest acoustic path (out and back) inside the listening window."""
        return 2.0 * self.spec.max_range_m / self.speed_ratio(world)

    def first_echoes(self, n: int, world) -> FirstEchoes:
        """An empty fold for ``n`` transducers: audible inside the listening window."""
        k = self.speed_ratio(world)
        return FirstEchoes(n, self.threshold, self.spec.min_range_m / k, self.spec.max_range_m / k)

    def readings(self, first: FirstEchoes, world, rng):
        """(readings, valid, true range, entity, kind) of the transducers of ``first``."""
        true_r, entity, kind = first.range_m, first.entity, first.kind
        detected = np.isfinite(true_r)
        value, valid = self.noise.apply(np.where(detected, true_r * self.speed_ratio(world), self.spec.max_range_m),
                                        detected, rng)
        return value, valid, true_r, entity, kind

    def model_rays(self):
        """Sensor-frame rays an estimator's expected range uses: the fan of the beam's 3 dB cone
        in the transducer's x-y plane (the floor and ceiling, grazed by the 3-D cone, return too
        weakly to count)."""
        return cone_directions(self.beam.half_3db, self.beam.spacing, "fan")[0]


def crosstalk_echoes(world, beam: SonarBeam, sonar, origin, weight, hits, group, rx_origin, rx_axis,
                     first: FirstEchoes, shift_m: float = 0.0, kind: int = KIND_CROSSTALK) -> None:
    """Fold into ``first`` the echoes of each primary ray's first hit (rays from transducers
    ``sonar`` at ``origin``) heard by the other transducers of the slot (``group``, their origins
    and axes row by row): audible (energy >= threshold) and the scattering point in sight
    (one cast for the whole slot).  ``shift_m``: the receivers started listening this much
    one-way range (v_true dt / 2) after the ping left."""
    specular, cos_crit, rho = sonar_surface_table(world)
    idx, a, la, b, lb = kernels.crosstalk_geometry(origin, hits.point, hits.hit, rx_origin)
    group = np.asarray(group)
    cos_rx = np.stack([-(b[r] @ rx_axis[r]) for r in range(len(group))])
    heard = (sonar[idx][None, :] != group[:, None]) & (cos_rx >= math.cos(beam.half_extent))
    row, col = np.divmod(np.flatnonzero(heard), max(len(idx), 1))     # receiver by receiver, rays in order
    energy, rng_m = kernels.crosstalk_energy(row, col, idx, a, la, b, lb, hits.normal, hits.material_id, weight,
                                             beam.receive_weight(cos_rx[row, col]), specular, cos_crit, rho)
    keep = energy >= first.threshold
    if np.any(keep):
        at = idx[col[keep]]
        keep[keep] = visible(world, rx_origin[row[keep]], hits.point[at] + hits.normal[at] * SURFACE_OFFSET_M)
    first.take(group[row[keep]], rng_m[keep] - shift_m, energy[keep], hits.mesh_id[idx[col[keep]]], kind)


@dataclass
class Ping:
    """Another robot's sonar ping: its firing time (s), the emitting sensor's physics, the world
    frames of the transducers it fired, the world its rays meet (that robot's view at ``t``) and
    the entity id of the emitting robot's body (what a receiver hearing it directly names)."""

    t: float
    core: SonarCore
    tfs: list[np.ndarray]
    world: Any
    entity: int
    _cast: Optional[tuple] = field(default=None, repr=False)

    def scattered(self) -> tuple[dict, Any]:
        """Every ray of the fired beams (all fine rays) and their first hits, cast once."""
        if self._cast is None:
            n = len(self.core.beam.weight)
            rays = self.core.rays(self.tfs, [np.arange(n)] * len(self.tfs))
            h = self.world.cast(rays["origins"], rays["directions"])
            # copied out: a ping outlives its tick, the ray caster's buffers need not
            self._cast = rays, replace(h, **{f.name: np.array(getattr(h, f.name)) for f in fields(h)})
        return self._cast


def direct_arrivals(tx_beam: SonarBeam, tx: np.ndarray, tx_axis: np.ndarray, rx_beam: SonarBeam,
                    rx: np.ndarray, rx_axis: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The direct path from each emitter (rows of ``tx``, axes ``tx_axis``) to each receiver:
    (R, n_tx) half path lengths R = |S_i S_j| / 2 and energies E = P_tx(theta_j) P_rx(theta_i) / R^2
    (the echo formula with g = 1: no surface on the way), theta the angles of the line of sight
    from each beam's axis; and the (R, n_tx, 3) lines of sight, receiver to emitter."""
    v = tx[None, :, :] - rx[:, None, :]
    length = np.linalg.norm(v, axis=2)
    u = v / np.maximum(length, 1e-12)[..., None]
    cos_tx = -np.einsum("rjk,jk->rj", u, tx_axis)
    cos_rx = np.einsum("rjk,rk->rj", u, rx_axis)
    half = 0.5 * length
    energy = tx_beam.receive_weight(cos_tx) * rx_beam.receive_weight(cos_rx) / np.maximum(half, 1e-12) ** 2
    return half, energy, v


def hear_pings(world, core: SonarCore, t: float, group, tfs: list[np.ndarray], first: FirstEchoes,
               pings) -> None:
    """Fold into ``first`` the ``pings`` of other robots heard by the transducers ``group`` (world
    frames ``tfs``, in ``world``) that fired at ``t``: each ping's direct path and its rays'
    scattering points (:func:`crosstalk_echoes`), at one-way range R - v_true (t - t_ping) / 2, so
    that a path L arriving at t_ping + L / v_true reads v_true (arrival - t) / 2 (a ping fired
    after ``t`` included).  No path of a ping is shorter than the direct one (a scattered path
    S_j P S_i is at least |S_j S_i|): a ping whose direct arrival at every receiver is no earlier
    than what it already hears, or past its window, is not traced."""
    if not pings:
        return
    group = np.asarray(group)
    rx = np.array([tf[:3, 3] for tf in tfs])
    rx_axis = np.array([tf[:3, 0] for tf in tfs])
    c = speed_of_sound(world.temperature_K)
    for ping in pings:
        shift = 0.5 * c * (t - ping.t)
        tx = np.array([tf[:3, 3] for tf in ping.tfs])
        half, energy, los = direct_arrivals(ping.core.beam, tx, np.array([tf[:3, 0] for tf in ping.tfs]),
                                            core.beam, rx, rx_axis)
        soonest = half.min(axis=1) - shift - 1e-9          # less rounding in the kernels' path sums
        if not np.any((soonest < first.range_m[group]) & (soonest <= first.hi_m)):
            continue
        row, col = np.nonzero(energy >= first.threshold)
        if len(row):
            seen = visible(world.without(ping.world.skip), rx[row], rx[row] + los[row, col])   # past the emitter's body
            first.take(group[row[seen]], half[row[seen], col[seen]] - shift, energy[row[seen], col[seen]],
                       np.full(int(seen.sum()), ping.entity), KIND_ROBOT)
        rays, hits = ping.scattered()
        crosstalk_echoes(world, core.beam, np.full(len(rays["origins"]), -1), rays["origins"], rays["weight"],
                         hits, group, rx, rx_axis, first, shift, KIND_ROBOT)


def describe_echo(world, entity: int, kind: int, true_r: float, world_speed: float) -> dict:
    if kind < 0:
        return {"echo": None}
    return {"echo": world.entities[int(entity)].name, "echo_kind": KIND_NAMES[int(kind)],
            "time_of_flight_s": 2.0 * float(true_r) / world_speed}


class SonarDevice(RaySensor):
    """A single sonar or a sonar array: its reading is made in steps, so that the pings other
    robots fire after its own, inside its listening window, can be folded in before the reading
    is completed (the loop defers it, :mod:`wmr_sense.sim.pings`): :meth:`echoes` (its own
    echoes and the pings of its view, at its firing tick), :meth:`hear` (further pings) and
    :meth:`complete` (noise, the reading).  :meth:`from_hits` does them at once."""

    core: SonarCore

    def ping_frames(self, body_tf: np.ndarray, t: float) -> list[np.ndarray]:
        """World frames of the transducers that fire at ``t`` with the body at ``body_tf``."""
        raise NotImplementedError

    def echoes(self, request, hits, world) -> FirstEchoes:
        """The first audible echoes of a cast request (before noise), the view's pings included."""
        raise NotImplementedError

    def from_echoes(self, request, first: FirstEchoes, world, rng) -> tuple[Any, bool, dict]:
        """Value, validity and extras of the reading whose first echoes are ``first``."""
        raise NotImplementedError

    def hear(self, request, first: FirstEchoes, world, pings) -> None:
        """Fold other robots' ``pings`` into the request's ``first`` echoes (with crosstalk)."""
        if self.spec.crosstalk:
            q = request.data
            hear_pings(world, self.core, q["t"], q["group"], q["rays"]["tfs"], first, pings)

    def from_hits(self, request, hits, truth, world, rng):
        return self.from_echoes(request, self.echoes(request, hits, world), world, rng)

    def complete(self, request, first: FirstEchoes, truth, world, rng) -> Measurement:
        """The reading of a request whose echoes are all in ``first`` (failure windows applied)."""
        return self._stamp(truth, *self.from_echoes(request, first, world, rng))


@register_sensor
class Sonar(SonarDevice):
    """One ultrasonic transducer; its axis is the mount's x axis."""

    type_name = "sonar"
    spec_model = SonarSpec
    unit = "m"

    def __init__(self, name, spec: SonarSpec, mount=None, failures=None):
        super().__init__(name, spec, mount, failures)
        self.core = SonarCore(spec, 1)

    def reset(self, rng):
        self.core.noise.reset(rng)

    def ray_request(self, truth, rng):
        rays = self.core.rays([self.sensor_tf(truth)])
        return RayRequest(rays["origins"], rays["directions"], np.inf, {"group": [0], "rays": rays, "t": truth.t})

    def ping_frames(self, body_tf: np.ndarray, t: float) -> list[np.ndarray]:
        """The world frame of the transducer (it fires at every reading) with the body at ``body_tf``."""
        return [body_tf @ self.mount_tf]

    def echoes(self, request, hits, world) -> FirstEchoes:
        rays = request.data["rays"]
        first = self.core.first_echoes(1, world)
        self.core.fold(world, rays, rays["local"], hits, first)
        self.hear(request, first, world, world.pings)
        return first

    def from_echoes(self, request, first, world, rng):
        value, valid, true_r, entity, kind = self.core.readings(first, world, rng)
        extra = describe_echo(world, entity[0], kind[0], true_r[0], speed_of_sound(world.temperature_K))
        return float(value[0]), bool(valid[0]), extra

    def reading_points(self, measurement, truth) -> np.ndarray:
        """World point of a valid reading along the axis (for plots)."""
        return axis_reading_point(self, measurement, truth)

    def measurement_model(self, world=None) -> Optional[MeasurementModel]:
        if world is None:
            return None
        rays = self.core.model_rays()
        origins = np.broadcast_to(self.mount_tf[:3, 3], rays.shape)
        expected = ExpectedRange(world, origins, rays @ self.mount_tf[:3, :3].T, np.zeros(len(rays), int), 1,
                                 self.spec.max_range_m)
        return BeamRangeModel(expected, self.core.noise.variance)


__all__ = ["speed_of_sound", "piston_pattern", "mu_a_from_beam_width", "mu_a_from_radius", "equivalent_beam_angle",
           "cone_directions", "SonarSpec", "SonarBeam", "FirstEchoes", "trace_echoes", "SonarCore",
           "SonarDevice", "Sonar", "KIND_NAMES", "crosstalk_echoes", "Ping", "direct_arrivals", "hear_pings"]
