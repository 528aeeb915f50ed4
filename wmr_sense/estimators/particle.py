"""SIR particle filter localization (book Sec 12.8.4, 12.68b-12.70) with map matching (Sec 12.6.4).

- prediction: every particle moves by the odometry increment plus its own draw of the increment
  noise (the prior proposal); weights are then multiplied by the likelihood (12.68b), normalized
  (12.69), and the particles resampled (filterpy.monte_carlo systematic / stratified / residual /
  multinomial) when ESS = 1 / sum w^2 (12.70) falls below ``ess_fraction * M`` (the book's N_max);
- range sensors (laser, sonar, IR: a :class:`~wmr_sense.sensors.range_model.BeamRangeModel`) are matched against the
  mesh map either with a **likelihood field** - the distance from each beam's end point to the
  nearest wall of the world's horizontal section at the sensor height, precomputed on a grid - or
  with the **beam model**, ray-casting every beam from every particle;
- other sensors weigh with their Gaussian model ``N(residual(z, h(x_i)); 0, R)``;
- prior ``gaussian`` around the start belief, or ``uniform`` over the free floor (global localization).
"""
from __future__ import annotations

from contextlib import contextmanager
from typing import Literal, Optional

import numpy as np
from pydantic import Field
from scipy.ndimage import distance_transform_edt

from ..config import NonNegFloat, PositiveFloat, Probability, StrictModel
from ..errors import WmrSenseError
from ..geometry import wrap_angle
from ..kinematics import odometry_step_many
from ..sensors.base import StackedModel
from ..sensors.range_model import BeamRangeModel
from .base import UpdateReport, register_estimator
from .localization import PoseFilter, PoseFilterSpec
from .models import ScaledNoiseModel



def residual_resample(weights) -> np.ndarray:
    """Residual resampling (Liu and Chen 1998): floor(N w_i) copies of each particle, the rest drawn
    multinomially from the residuals ``N w_i - floor(N w_i)``.  Our own because filterpy 1.4.5's
    ``residual_resample`` normalizes ``w_i - floor(N w_i)`` (missing the factor N), which goes
    negative as soon as a particle earns a copy; it draws through the same patched ``random``."""
    w = np.asarray(weights, dtype=float)
    n = len(w)
    copies = np.floor(n * w).astype(int)
    idx = np.repeat(np.arange(n), copies)
    rest = n - len(idx)
    if rest:
        residual = n * w - copies
        cum = np.cumsum(residual / residual.sum())
        cum[-1] = 1.0
        idx = np.concatenate([idx, np.searchsorted(cum, _filterpy_resampling().random(rest))])
    return idx


RESAMPLERS = ("systematic", "stratified", "residual", "multinomial")


def _filterpy_resampling():
    """filterpy's resampling module, imported at the first resampling: filterpy's package imports
    all of its parts, scipy.stats among them (~0.7 s per process)."""
    from filterpy.monte_carlo import resampling
    return resampling


@contextmanager
def _drawing_from(rng: np.random.Generator):
    """filterpy's resamplers call numpy's global ``random``; point it at our generator meanwhile."""
    module = _filterpy_resampling()
    saved = module.random
    module.random = rng.random
    try:
        yield module
    finally:
        module.random = saved


def resample_indexes(weights, method: str, rng: np.random.Generator) -> np.ndarray:
    """Indexes of the particles kept by filterpy's ``method`` resampler, drawn from ``rng``."""
    with _drawing_from(rng) as r:
        resample = {"systematic": r.systematic_resample, "stratified": r.stratified_resample,
                    "residual": residual_resample, "multinomial": r.multinomial_resample}[method]
        return np.asarray(resample(np.asarray(weights, dtype=float)), dtype=int)


def effective_sample_size(weights) -> float:
    """(12.70) ESS = 1 / sum w^2 of normalized weights."""
    w = np.asarray(weights, dtype=float)
    return float(1.0 / np.sum(w * w))


class LikelihoodField:
    """Distance (m) from any floor point to the nearest obstacle of the world section at height z."""

    def __init__(self, world, z: float, resolution_m: float = 0.05, max_distance_m: float = 2.0):
        lo, hi = world.bounds[0, :2] - 1.0, world.bounds[1, :2] + 1.0
        self.origin = lo
        self.resolution = float(resolution_m)
        self.max_distance = float(max_distance_m)
        shape = np.ceil((hi - lo) / self.resolution).astype(int) + 1
        occupied = np.zeros(shape, dtype=bool)
        for a, b in world.section(z):
            n = max(2, int(np.ceil(np.linalg.norm(b - a) / (0.5 * self.resolution))) + 1)
            pts = a + np.linspace(0.0, 1.0, n)[:, None] * (b - a)
            ij = np.round((pts - lo) / self.resolution).astype(int)
            occupied[ij[:, 0], ij[:, 1]] = True
        self.distance = np.minimum(distance_transform_edt(~occupied) * self.resolution, self.max_distance)

    def __call__(self, xy) -> np.ndarray:
        """Distances at (..., 2) points (``max_distance`` outside the grid)."""
        ij = np.round((np.asarray(xy, dtype=float) - self.origin) / self.resolution).astype(int)
        inside = (ij[..., 0] >= 0) & (ij[..., 1] >= 0) & (ij[..., 0] < self.distance.shape[0]) & \
                 (ij[..., 1] < self.distance.shape[1])
        ij = np.where(inside[..., None], ij, 0)
        return np.where(inside, self.distance[ij[..., 0], ij[..., 1]], self.max_distance)


def beam_axes(expected) -> tuple[np.ndarray, np.ndarray]:
    """Per-beam body-frame origin and unit axis: the mean of the beam's rays (one ray for a laser)."""
    starts = expected._starts
    counts = np.diff(np.r_[starts, len(expected.beam)])[:, None]
    o = np.add.reduceat(expected.origins_b, starts, axis=0) / counts
    d = np.add.reduceat(expected.directions_b, starts, axis=0)
    return o, d / np.linalg.norm(d, axis=1, keepdims=True)


class ParticleCore:
    """Particles (M, 3) and normalized weights; the mean and covariance stand in for (x, P)."""

    def __init__(self, particles, rng: np.random.Generator):
        self.particles = np.asarray(particles, dtype=float)
        self.weights = np.full(len(self.particles), 1.0 / len(self.particles))
        self.rng = rng

    @property
    def x(self) -> np.ndarray:
        w, p = self.weights, self.particles
        return np.array([w @ p[:, 0], w @ p[:, 1], np.arctan2(w @ np.sin(p[:, 2]), w @ np.cos(p[:, 2]))])

    @property
    def P(self) -> np.ndarray:
        d = self.particles - self.x
        d[:, 2] = wrap_angle(d[:, 2])
        return (d * self.weights[:, None]).T @ d + 1e-12 * np.eye(3)

    def set(self, x, P) -> None:
        """Restore after a failed step: resample around (x, P)."""
        L = np.linalg.cholesky(0.5 * (P + P.T) + 1e-12 * np.eye(3))
        self.particles = np.asarray(x) + self.rng.standard_normal((len(self.particles), 3)) @ L.T
        self.particles[:, 2] = wrap_angle(self.particles[:, 2])
        self.weights[:] = 1.0 / len(self.weights)

    def predict(self, motion, u, Q_u, Q_x) -> None:
        m = len(self.particles)
        U = np.asarray(u, dtype=float) + self.rng.standard_normal((m, 3)) * np.sqrt(np.diag(Q_u))
        self.particles = odometry_step_many(self.particles, U)
        sx = np.sqrt(np.diag(Q_x))
        if np.any(sx > 0):
            self.particles += self.rng.standard_normal((m, 3)) * sx
            self.particles[:, 2] = wrap_angle(self.particles[:, 2])

    def reweight(self, loglik) -> None:
        """(12.68b)-(12.69): w <- w p(z|x), normalized (in logs, against underflow)."""
        lw = np.log(np.maximum(self.weights, 1e-300)) + np.asarray(loglik, dtype=float)
        if not np.any(np.isfinite(lw)):
            raise FloatingPointError("every particle has zero likelihood")
        lw = np.where(np.isfinite(lw), lw, -np.inf)
        w = np.exp(lw - np.max(lw))
        self.weights = w / np.sum(w)

    def resample(self, method: str, keep: int | None = None, fresh=None) -> None:
        """Draw the new set with filterpy's ``method``; ``keep`` < M thins it evenly (a systematic
        subsample of a resampled set: the large initial cloud of a global search shrinks to the
        working size); ``fresh`` (k, 3) replaces k random members (augmented MCL injection)."""
        idx = resample_indexes(self.weights, method, self.rng)
        if keep is not None and keep < len(idx):
            idx = idx[np.linspace(0, len(idx) - 1, keep).round().astype(int)]
        parts = self.particles[idx]
        if fresh is not None and len(fresh):
            parts[self.rng.choice(len(parts), size=len(fresh), replace=False)] = fresh
        self.particles = parts
        self.weights = np.full(len(parts), 1.0 / len(parts))


class PriorSpec(StrictModel):
    type: Literal["gaussian", "uniform"] = "gaussian"
    clearance_m: NonNegFloat = 0.2       # uniform: keep particles this far from obstacles


class RangeLikelihoodSpec(StrictModel):
    """Range-sensor likelihood (probabilistic-robotics mixture of a hit and a random term)."""

    model: Literal["likelihood_field", "beam"] = "likelihood_field"
    sigma_hit_m: PositiveFloat = 0.2
    z_hit: Probability = 0.9
    max_beams: int = Field(30, ge=1, le=100_000)
    field_resolution_m: float = Field(0.05, ge=0.01, le=10.0)   # cells of the likelihood field


class InjectionSpec(StrictModel):
    """Augmented MCL (Thrun et al., Probabilistic Robotics, Table 8.3): short- and long-term averages
    of the measurement likelihood; at resampling a share max(0, 1 - w_fast/w_slow) of the particles
    is redrawn uniformly over the free floor, which recovers from a wrong convergence."""

    alpha_slow: float = Field(0.001, gt=0.0, lt=1.0)
    alpha_fast: float = Field(0.1, gt=0.0, lt=1.0)
    clearance_m: NonNegFloat = 0.2


class PFSpec(PoseFilterSpec):
    type: Literal["pf"]
    particles: int = Field(2000, ge=10, le=1_000_000)
    initial_particles: Optional[int] = Field(None, ge=10, le=1_000_000)   # a larger first cloud (global search)
    injection: Optional[InjectionSpec] = None
    resampling: Literal["systematic", "stratified", "residual", "multinomial"] = "systematic"
    ess_fraction: float = Field(0.5, gt=0.0, le=1.0)
    prior: PriorSpec = PriorSpec()
    range_likelihood: RangeLikelihoodSpec = RangeLikelihoodSpec()
    gate_probability: Optional[float] = Field(None, gt=0.0, le=1.0)   # PF: no NIS gate by default


def uniform_free_poses(world, n: int, clearance_m: float, rng: np.random.Generator, z: float = 0.3) -> np.ndarray:
    """``n`` poses uniform over the floor area at least ``clearance_m`` from every obstacle."""
    lo, hi = world.bounds[0, :2], world.bounds[1, :2]
    out = np.zeros((0, 3))
    while len(out) < n:
        xy = lo + rng.random((4 * n, 2)) * (hi - lo)
        d = world.obstacle_distance(np.column_stack([xy, np.full(len(xy), z)]))
        xy = xy[d >= clearance_m]
        out = np.vstack([out, np.column_stack([xy, rng.uniform(-np.pi, np.pi, len(xy))])])
    return out[:n]


def _range_model(model) -> Optional[BeamRangeModel]:
    """The beam model of a range scan, under an ``r_scale`` wrapper too (range likelihoods use
    ``sigma_hit_m``); None for any other model."""
    if isinstance(model, ScaledNoiseModel):
        model = model.model
    return model if isinstance(model, BeamRangeModel) else None


@register_estimator
class ParticleLocalizer(PoseFilter):
    """SIR particle filter with the same prediction sources and update list as the EKF.

    Needs ``reset(rng)`` before the first step (the simulator hands it the estimator's stream)."""

    type_name = "pf"
    spec_model = PFSpec
    adds_beam_pose_variance = False      # range likelihoods use sigma_hit_m, not the beams' R

    def make_core(self, x0, P0):
        self._x0, self._P0 = x0, P0
        self._fields: dict[str, LikelihoodField] = {}     # sensor -> its likelihood field
        return None

    def reset(self, rng: np.random.Generator) -> None:
        super().reset(rng)
        s = self.spec
        if s.prior.type == "uniform":
            if self.world is None:
                raise WmrSenseError("a uniform particle prior needs the world")
            parts = uniform_free_poses(self.world, s.particles, s.prior.clearance_m, rng)
        else:
            parts = self._x0 + rng.standard_normal((s.particles, 3)) * np.sqrt(np.diag(self._P0))
            parts[:, 2] = wrap_angle(parts[:, 2])
        if s.initial_particles is not None and s.prior.type == "uniform":
            parts = np.vstack([parts, uniform_free_poses(self.world, max(0, s.initial_particles - s.particles),
                                                         s.prior.clearance_m, rng)])
        self.core = ParticleCore(parts, rng)
        self._w_slow = self._w_fast = None

    def _need_core(self):
        if self.core is None:
            raise WmrSenseError("the particle filter was used before reset(rng)")

    def _propagate(self, inc, t):
        self._need_core()
        super()._propagate(inc, t)

    def apply_row_gated(self, sensor: str, z, model, t: float, restrict=None) -> UpdateReport:
        """No NIS gate in a particle filter: the whole reading weighs the particles."""
        return self.apply_update(sensor, z, model, t)

    def apply_rows(self, sensor: str, obs, t: float) -> UpdateReport:
        """Landmark observations: one joint likelihood (no NIS gate in a particle filter)."""
        return self.apply_update(sensor, np.concatenate([z for z, _ in obs]), StackedModel([md for _, md in obs]), t)

    def apply_update(self, sensor: str, z, model, t: float, gated: bool = True, pre=None) -> UpdateReport:
        self._need_core()
        core = self.core
        try:
            scan = _range_model(model)
            if scan is not None:
                loglik = self._range_loglik(sensor, scan, z)
            else:
                loglik = self._gaussian_loglik(model, z)
            x, P = core.x.copy(), core.P.copy()
            mean_lik = float(np.sum(core.weights * np.exp(np.clip(loglik, -700.0, 700.0))))
            core.reweight(loglik)
        except (FloatingPointError, np.linalg.LinAlgError, ValueError) as exc:
            self._diverge(t, f"{sensor} particle weights failed: {exc}")
            return UpdateReport(sensor, None, None, False, int(np.size(z)))
        fresh = self._injection(mean_lik)
        n = len(core.weights)
        if n > self.spec.particles or effective_sample_size(core.weights) < self.spec.ess_fraction * n:
            core.resample(self.spec.resampling, self.spec.particles, fresh)
        if not (np.all(np.isfinite(core.x)) and np.all(np.isfinite(core.P))):
            core.set(x, P)
            self._diverge(t, f"{sensor} update gave a non-finite particle cloud")
        return UpdateReport(sensor, None, None, True, int(np.size(z)))

    def _injection(self, mean_lik: float):
        """Augmented MCL: uniform free-floor poses to inject at the next resampling (or None)."""
        inj = self.spec.injection
        if inj is None or not np.isfinite(mean_lik) or self.world is None:
            return None
        if self._w_slow is None:
            self._w_slow = self._w_fast = mean_lik
        self._w_slow += inj.alpha_slow * (mean_lik - self._w_slow)
        self._w_fast += inj.alpha_fast * (mean_lik - self._w_fast)
        share = max(0.0, 1.0 - self._w_fast / self._w_slow) if self._w_slow > 0 else 0.0
        k = int(share * self.spec.particles)
        return uniform_free_poses(self.world, k, inj.clearance_m, self.core.rng) if k else None

    def _gaussian_loglik(self, model, z) -> np.ndarray:
        Rinv = np.linalg.inv(np.atleast_2d(model.R(self.core.x)))
        res = np.array([np.atleast_1d(model.residual(z, model.h(p))) for p in self.core.particles])
        return -0.5 * np.einsum("mi,ij,mj->m", res, Rinv, res)

    def _beams(self, model, z):
        """Valid beams (readings below the maximum range), thinned to ``max_beams``."""
        ex = model.expected
        ok = np.flatnonzero(np.isfinite(z) & (z < ex.max_range_m * 0.999))
        if len(ok) > self.spec.range_likelihood.max_beams:
            ok = ok[np.linspace(0, len(ok) - 1, self.spec.range_likelihood.max_beams).round().astype(int)]
        return ok

    def _range_loglik(self, sensor: str, model: BeamRangeModel, z) -> np.ndarray:
        rl = self.spec.range_likelihood
        ex = model.expected
        z = np.asarray(z, dtype=float)
        beams = self._beams(model, z)
        p = self.core.particles
        if len(beams) == 0:
            return np.zeros(len(p))
        z_rand = (1.0 - rl.z_hit) / ex.max_range_m
        if rl.model == "beam":
            sub = np.asarray(model.h_many(p))[:, beams]
            err = sub - z[beams]
        else:
            err = self._field_distances(sensor, ex, beams, z[beams], p)
        hit = rl.z_hit * np.exp(-0.5 * (err / rl.sigma_hit_m) ** 2) / (np.sqrt(2 * np.pi) * rl.sigma_hit_m)
        return np.sum(np.log(hit + z_rand), axis=1)

    def _field_distances(self, sensor, ex, beams, ranges, p) -> np.ndarray:
        """(M, K) distance from each particle's beam end points to the nearest wall; a beam that
        is a bundle of rays (a sonar cone) ends along its mean ray.  The beams' body-frame axes
        come with the reading's model, so a sweeping sensor's beams start from the poses they
        were taken from (the filter moved them by the odometry within the scan)."""
        if sensor not in self._fields:
            self._fields[sensor] = LikelihoodField(self.world, float(np.mean(ex.origins_b[:, 2])),
                                                   self.spec.range_likelihood.field_resolution_m)
        lf = self._fields[sensor]
        o, d = beam_axes(ex)
        end = o[beams, :2] + ranges[:, None] * d[beams, :2]               # body-frame end points (K, 2)
        c, s = np.cos(p[:, 2])[:, None], np.sin(p[:, 2])[:, None]
        wx = p[:, 0:1] + c * end[None, :, 0] - s * end[None, :, 1]
        wy = p[:, 1:2] + s * end[None, :, 0] + c * end[None, :, 1]
        return lf(np.stack([wx, wy], axis=-1))

    def belief(self, t):
        self._need_core()
        b = super().belief(t)
        b.extra["ess"] = effective_sample_size(self.core.weights)
        return b
