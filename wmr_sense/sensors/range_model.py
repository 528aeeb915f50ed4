"""Expected ranges from hypothesised poses, by ray casts on the same world the sensor sees.

An estimator that weighs a range reading (EKF update, particle weights) needs h(x): the range
each beam would read from pose x.  :class:`ExpectedRange` casts every beam's rays from many
planar poses in one call (M poses x N rays) and keeps, per beam, the nearest hit (a sonar beam is
a bundle of rays, a laser beam one ray); no return within the maximum range gives the maximum
range.  Its Jacobian is analytic: a ray from origin O along D meeting a plane of normal n at Q has
r = n.(Q - O) / n.D, so dr/dx = -n_x / n.D, dr/dy = -n_y / n.D and
dr/dphi = -(n.dO/dphi + r n.dD/dphi) / n.D, with dO/dphi, dD/dphi the lever arm and direction
turned by 90 degrees (exact on triangle meshes, away from edges where the nearest hit jumps).

A sweeping sensor takes its beams one after another: each beam has a time offset from the
reading's time stamp, and :meth:`BeamRangeModel.moved` gives the model whose beams are cast from
the poses x (+) delta_k (delta_k the body motion between the filter's time and beam k's, from the
odometry): its rays are the body rays moved by delta_k, so the same h and analytic Jacobian hold
(the lever arm of beam k is then the motion plus its mount lever).
"""
from __future__ import annotations

from typing import Callable, Optional

import numpy as np

from .base import MeasurementModel


class ExpectedRange:
    """Per-beam expected range of a sensor from planar poses (x, y, phi).

    ``origins_b`` and ``directions_b`` (N, 3) are the rays in the body frame, ``beam`` (N,) the
    beam each ray belongs to (0..n_beams-1); ranges are clipped to ``max_range_m``."""

    def __init__(self, world, origins_b, directions_b, beam, n_beams: int, max_range_m: float):
        self.world = world
        self.origins_b = np.asarray(origins_b, dtype=float).reshape(-1, 3)
        d = np.asarray(directions_b, dtype=float).reshape(-1, 3)
        self.directions_b = d / np.linalg.norm(d, axis=1, keepdims=True)
        self.beam = np.asarray(beam, dtype=int)
        self.n_beams = int(n_beams)
        self.max_range_m = float(max_range_m)
        order = np.argsort(self.beam, kind="stable")
        if np.any(order != np.arange(len(order))):
            raise ValueError("rays must be grouped by beam")
        self._starts = np.searchsorted(self.beam, np.arange(self.n_beams))

    def _like(self, origins_b, directions_b, beam=None, n_beams=None) -> "ExpectedRange":
        """Another ExpectedRange from rays already unit and grouped by beam (no checks)."""
        out = object.__new__(ExpectedRange)
        out.world, out.max_range_m = self.world, self.max_range_m
        out.origins_b, out.directions_b = origins_b, directions_b
        out.beam = self.beam if beam is None else beam
        out.n_beams = self.n_beams if n_beams is None else int(n_beams)
        out._starts = self._starts if beam is None else np.searchsorted(out.beam, np.arange(out.n_beams))
        return out

    def subset(self, beams) -> "ExpectedRange":
        """The same sensor restricted to the beams ``beams`` (increasing), renumbered 0..k-1."""
        beams = np.asarray(beams, dtype=int)
        if len(self.beam) == self.n_beams:         # one ray per beam: rays and beams coincide
            return self._like(self.origins_b[beams], self.directions_b[beams], np.arange(beams.size), beams.size)
        keep = np.isin(self.beam, beams)
        renumber = np.full(self.n_beams, -1)
        renumber[beams] = np.arange(beams.size)
        return ExpectedRange(self.world, self.origins_b[keep], self.directions_b[keep], renumber[self.beam[keep]],
                             beams.size, self.max_range_m)

    def moved(self, deltas) -> "ExpectedRange":
        """The rays of beam k cast from the body pose ``deltas[k]`` = (dx, dy, dphi) relative to the
        pose handed to h: origin d_xy + Rz(dphi) o, direction Rz(dphi) d."""
        dl = np.asarray(deltas, dtype=float).reshape(self.n_beams, 3)[self.beam]
        c, s = np.cos(dl[:, 2]), np.sin(dl[:, 2])
        o, d = self.origins_b, self.directions_b
        o2 = np.column_stack([dl[:, 0] + c * o[:, 0] - s * o[:, 1], dl[:, 1] + s * o[:, 0] + c * o[:, 1], o[:, 2]])
        d2 = np.column_stack([c * d[:, 0] - s * d[:, 1], s * d[:, 0] + c * d[:, 1], d[:, 2]])
        return self._like(o2, d2)

    def _world_rays(self, poses: np.ndarray):
        p = np.atleast_2d(np.asarray(poses, dtype=float))[:, :3]
        c, s = np.cos(p[:, 2])[:, None], np.sin(p[:, 2])[:, None]

        ones = np.ones((len(p), 1))

        def rot(v):
            return np.stack([c * v[:, 0] - s * v[:, 1], s * v[:, 0] + c * v[:, 1], ones * v[:, 2]], axis=-1)

        lever = rot(self.origins_b)                       # (M, N, 3)
        origin = lever + np.stack([p[:, 0], p[:, 1], np.zeros(len(p))], axis=-1)[:, None, :]
        return p, lever, origin, rot(self.directions_b)

    def _cast(self, poses):
        """(M, N) clipped ray distances, the hits, the lever arms and world directions."""
        p, lever, origin, direction = self._world_rays(poses)
        m, n = origin.shape[:2]
        hits = self.world.cast(origin.reshape(-1, 3), direction.reshape(-1, 3), self.max_range_m)
        return np.minimum(hits.distance.reshape(m, n), self.max_range_m), hits, lever, direction

    def __call__(self, poses) -> np.ndarray:
        """(M, K) expected ranges for (M, 3) poses."""
        dist = self._cast(poses)[0]
        return np.minimum.reduceat(dist, self._starts, axis=1)

    def ranges_and_jacobian(self, poses) -> tuple[np.ndarray, np.ndarray]:
        """(M, K) expected ranges and their (M, K, 3) derivatives by (x, y, phi) from one ray cast;
        the derivatives are zero for beams that see nothing."""
        dist, hits, lever, direction = self._cast(poses)
        m, n = dist.shape
        if n == self.n_beams:                      # one ray per beam (a laser): the ray is the beam
            best, nrm, d, lv = dist, hits.normal.reshape(m, n, 3), direction, lever
            seen = np.isfinite(hits.distance.reshape(m, n))
        else:                                      # a bundle per beam: the ray of the nearest hit
            best = np.minimum.reduceat(dist, self._starts, axis=1)
            lengths = np.diff(np.r_[self._starts, n])
            first_min = np.where(dist == np.repeat(best, lengths, axis=1), np.arange(n), n)
            ray_idx = np.minimum.reduceat(first_min, self._starts, axis=1)
            flat = (np.arange(m)[:, None] * n + ray_idx).ravel()
            nrm = hits.normal[flat].reshape(m, self.n_beams, 3)
            rows = np.arange(m)[:, None]
            d, lv = direction[rows, ray_idx], lever[rows, ray_idx]
            seen = np.isfinite(hits.distance[flat].reshape(m, self.n_beams))
        nx, ny = nrm[..., 0], nrm[..., 1]
        nd = nx * d[..., 0] + ny * d[..., 1] + nrm[..., 2] * d[..., 2]
        hit = seen & (nd < -1e-9)
        nd = np.where(hit, nd, -1.0)
        # n . turn(v) = n_y v_x - n_x v_y  (turn(v) = dRz/dphi v = (-v_y, v_x, 0))
        n_turn_lever = ny * lv[..., 0] - nx * lv[..., 1]
        n_turn_dir = ny * d[..., 0] - nx * d[..., 1]
        jac = np.stack([-nx / nd, -ny / nd, -(n_turn_lever + best * n_turn_dir) / nd], axis=-1)
        return best, np.where(hit[..., None], jac, 0.0)


class BeamRangeModel(MeasurementModel):
    """z = expected ranges of the beams + noise; R from the sensor's range-noise variance.

    ``variance(ranges)`` gives each reading's variance at the given true ranges; :meth:`R` takes an
    optional pose (variance at that pose's expected ranges; without one, at the maximum range,
    the largest variance of a range-proportional noise).  ``time_offsets`` (K,) are the beams'
    times relative to the reading's stamp (0 for a sensor that takes all beams at once);
    ``pose_variance`` (K,) is added to each beam's variance: the uncertainty of the pose a beam
    is cast from, beyond the state's (a moved beam's odometry)."""

    def __init__(self, expected: ExpectedRange, variance: Callable[[np.ndarray], np.ndarray],
                 time_offsets: Optional[np.ndarray] = None, pose_variance: Optional[np.ndarray] = None):
        self.expected = expected
        self.variance = variance
        self.dim = expected.n_beams
        self.angular = (False,) * self.dim
        self.time_offsets = np.zeros(self.dim) if time_offsets is None else np.zeros(self.dim) + time_offsets
        self.pose_variance = None if pose_variance is None else np.zeros(self.dim) + pose_variance
        self._last: tuple = (None, None)       # (pose bytes, ranges) of the last h: R(x) at that x casts nothing
        self._last_jac: tuple = (None, None)   # (pose bytes, Jacobian) of the last H

    @property
    def sweeps(self) -> bool:
        """True when the beams are taken at different times."""
        return bool(np.any(self.time_offsets != self.time_offsets[0])) if self.dim else False

    def subset(self, rows) -> "BeamRangeModel":
        """The model of the beams ``rows`` only (casts just their rays; the last cast's ranges and
        Jacobian carry over, so asking again at the same pose casts nothing)."""
        rows = np.asarray(rows, dtype=int)
        part = BeamRangeModel(self.expected.subset(rows), self.variance, self.time_offsets[rows],
                              None if self.pose_variance is None else self.pose_variance[rows])
        if self._last[0] is not None and self._last[0] == self._last_jac[0]:
            part._last = (self._last[0], self._last[1][rows])
            part._last_jac = (self._last[0], self._last_jac[1][rows])
        return part

    def residual(self, z, zhat) -> np.ndarray:
        """z - zhat (ranges do not wrap)."""
        return np.asarray(z, dtype=float) - np.asarray(zhat, dtype=float)

    def moved(self, deltas) -> "BeamRangeModel":
        """The model with beam k cast from x (+) ``deltas[k]`` (see :meth:`ExpectedRange.moved`)."""
        return BeamRangeModel(self.expected.moved(deltas), self.variance, self.time_offsets)

    def with_pose_variance(self, pose_variance) -> "BeamRangeModel":
        """The same beams (and their last cast) with ``pose_variance`` added to their variances."""
        out = BeamRangeModel(self.expected, self.variance, self.time_offsets, pose_variance)
        out._last, out._last_jac = self._last, self._last_jac
        return out

    def h(self, x) -> np.ndarray:
        pose = np.asarray(x, dtype=float)[:3]
        key = pose.tobytes()
        if self._last[0] != key:
            self._cast_at(pose)
        return self._last[1].copy()

    def _cast_at(self, pose: np.ndarray) -> None:
        """One cast for the ranges and the Jacobian at ``pose`` (an EKF asks for h, H and R there)."""
        key = pose.tobytes()
        ranges, jac = self.expected.ranges_and_jacobian(pose[None, :])
        self._last, self._last_jac = (key, ranges[0]), (key, jac[0])

    def h_many(self, poses) -> np.ndarray:
        """(M, K) expected readings of M poses (one ray cast): what a particle filter weighs."""
        return self.expected(poses)

    def H(self, x) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        key = x[:3].tobytes()
        if self._last_jac[0] != key:
            self._cast_at(x[:3].copy())
        jac = np.zeros((self.dim, x.size))
        jac[:, :3] = self._last_jac[1]
        return jac

    def R(self, x: Optional[np.ndarray] = None) -> np.ndarray:
        """Each beam's variance at its expected range from ``x`` (where the noise is a fraction
        of the range, a near wall gives a small R); at the maximum range without ``x``."""
        r = self.h(x) if x is not None else np.full(self.dim, self.expected.max_range_m)
        var = np.zeros(self.dim) + self.variance(r)
        return np.diag(var if self.pose_variance is None else var + self.pose_variance)


__all__ = ["ExpectedRange", "BeamRangeModel"]
