"""Expected ranges from hypothesised poses, by ray casts on the same world the sensor sees.

An estimator that weighs a range reading (EKF update, particle weights) needs h(x): the range
each beam would read from pose x.  :class:`ExpectedRange` casts every beam's rays from many
planar poses in one call (M poses x N rays) and keeps, per beam, the nearest hit (a sonar beam is
a bundle of rays, a laser beam one ray); no return within the maximum range gives the maximum
range.  Its Jacobian is analytic: a ray from origin O along D meeting a plane of normal n at Q has
r = n.(Q - O) / n.D, so dr/dx = -n_x / n.D, dr/dy = -n_y / n.D and
dr/dphi = -(n.dO/dphi + r n.dD/dphi) / n.D, with dO/dphi, dD/dphi the lever arm and direction
turned by 90 degrees (exact on triangle meshes, away from edges where the nearest hit jumps).
"""
from __future__ import annotations

from typing import Callable, Optional

import numpy as np

from .base import MeasurementModel


def _turn(v: np.ndarray) -> np.ndarray:
    """d/dphi of Rz(phi) v for world vectors v (..., 3): (-v_y, v_x, 0)."""
    return np.stack([-v[..., 1], v[..., 0], np.zeros(v.shape[:-1])], axis=-1)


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

    def _world_rays(self, poses: np.ndarray):
        p = np.atleast_2d(np.asarray(poses, dtype=float))[:, :3]
        c, s = np.cos(p[:, 2])[:, None], np.sin(p[:, 2])[:, None]

        def rot(v):
            return np.stack([c * v[:, 0] - s * v[:, 1], s * v[:, 0] + c * v[:, 1],
                             np.broadcast_to(v[:, 2], c.shape[:1] + v[:, 2].shape)], axis=-1)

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

    def jacobian(self, poses) -> np.ndarray:
        """(M, K, 3) derivatives of the expected ranges by (x, y, phi); zero for beams that see nothing."""
        dist, hits, lever, direction = self._cast(poses)
        m, n = dist.shape
        best = np.minimum.reduceat(dist, self._starts, axis=1)
        lengths = np.diff(np.r_[self._starts, n])
        first_min = np.where(dist == np.repeat(best, lengths, axis=1), np.arange(n), n)
        ray_idx = np.minimum.reduceat(first_min, self._starts, axis=1)      # the ray giving each minimum
        flat = (np.arange(m)[:, None] * n + ray_idx).ravel()
        nrm = hits.normal[flat].reshape(m, self.n_beams, 3)
        rows = np.arange(m)[:, None]
        d = direction[rows, ray_idx]
        lv = lever[rows, ray_idx]
        nd = np.einsum("mkj,mkj->mk", nrm, d)
        hit = np.isfinite(hits.distance[flat].reshape(m, self.n_beams)) & (nd < -1e-9)
        nd = np.where(hit, nd, -1.0)
        jac = np.stack([-nrm[..., 0] / nd, -nrm[..., 1] / nd,
                        -(np.einsum("mkj,mkj->mk", nrm, _turn(lv))
                          + best * np.einsum("mkj,mkj->mk", nrm, _turn(d))) / nd], axis=-1)
        return np.where(hit[..., None], jac, 0.0)


class BeamRangeModel(MeasurementModel):
    """z = expected ranges of the beams + noise; R from the sensor's range-noise variance.

    ``variance(ranges)`` gives each reading's variance at the given true ranges; :meth:`R` takes an
    optional pose (variance at that pose's expected ranges; without one, at the maximum range,
    the largest variance of a range-proportional noise)."""

    def __init__(self, expected: ExpectedRange, variance: Callable[[np.ndarray], np.ndarray]):
        self.expected = expected
        self.variance = variance
        self.dim = expected.n_beams
        self.angular = (False,) * self.dim
        self._last: tuple = (None, None)       # (pose bytes, ranges) of the last h: R(x) at that x casts nothing
        self._last_jac: tuple = (None, None)   # (pose bytes, Jacobian) of the last H

    def h(self, x) -> np.ndarray:
        pose = np.asarray(x, dtype=float)[:3]
        key = pose.tobytes()
        if self._last[0] != key:
            self._last = (key, self.expected(pose[None, :])[0])
        return self._last[1].copy()

    def h_many(self, poses) -> np.ndarray:
        """(M, K) expected readings of M poses (one ray cast): what a particle filter weighs."""
        return self.expected(poses)

    def H(self, x) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        key = x[:3].tobytes()
        if self._last_jac[0] != key:
            self._last_jac = (key, self.expected.jacobian(x[None, :3])[0])
        jac = np.zeros((self.dim, x.size))
        jac[:, :3] = self._last_jac[1]
        return jac

    def R(self, x: Optional[np.ndarray] = None) -> np.ndarray:
        """Each beam's variance at its expected range from ``x`` (where the noise is a fraction
        of the range, a near wall gives a small R); at the maximum range without ``x``."""
        r = self.h(x) if x is not None else np.full(self.dim, self.expected.max_range_m)
        return np.diag(np.broadcast_to(self.variance(r), (self.dim,)).astype(float))


__all__ = ["ExpectedRange", "BeamRangeModel"]
