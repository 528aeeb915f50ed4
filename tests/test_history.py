"""TruthHistory: the vectorized look-back equals the one-at-a-time interpolation bit for bit."""
from __future__ import annotations

import numpy as np
import pytest

from wmr_sense.sensors.base import Truth
from wmr_sense.sim.history import TruthHistory


def _truth(t: float, x: float, y: float, phi: float) -> Truth:
    return Truth(t, np.array([x, y, phi, 0.1 * t]), np.array([0.4, 0.0, 1.3]), np.array([t, -t]),
                 np.array([2.0, 2.1]))


def _filled(n: int, horizon_s: float = 2.0, dt: float = 0.01) -> TruthHistory:
    """A loop-like history: a fast turn whose yaw crosses +-pi (wrapped samples)."""
    h = TruthHistory(horizon_s)
    for k in range(n):
        t = k * dt
        phi = (2.9 + 1.7 * t + np.pi) % (2 * np.pi) - np.pi
        h.push(_truth(t, 1.0 + 0.4 * t + 0.01 * np.sin(7 * t), -2.0 + 0.3 * t * t, phi))
    return h


def _reference(h: TruthHistory, times) -> np.ndarray:
    return np.array([h.at(float(t)).pose for t in times])


@pytest.mark.parametrize("n", [2, 3, 64, 65, 130, 500])
def test_poses_at_equals_at_bit_for_bit(n):
    h = _filled(n)
    ts = np.array([tr.t for tr in h._buf])
    rng = np.random.default_rng(n)
    times = np.concatenate([
        rng.uniform(ts[0] - 0.05, ts[-1] + 0.05, 300),       # between samples, before and after
        ts, ts[:1] - 1.0, ts[-1:] + 1.0,                     # exactly on samples, far outside
        np.nextafter(ts, np.inf), np.nextafter(ts, -np.inf)])
    got = h.poses_at(times)
    ref = _reference(h, times)
    assert got.shape == (len(times), 3)
    assert np.array_equal(got.view(np.uint64), ref.view(np.uint64))


def test_the_window_keeps_the_horizon():
    h = _filled(500, horizon_s=1.0)       # 5 s pushed, 1 s kept
    ts = np.array([tr.t for tr in h._buf])
    assert ts[-1] - ts[0] <= 1.0 + 1e-12 and len(ts) == 101
    early = h.poses_at([0.0, ts[0] - 0.5])
    assert np.array_equal(early, np.repeat(h._buf[0].pose[None], 2, axis=0))


def test_one_sample_and_none():
    h = TruthHistory()
    with pytest.raises(ValueError):
        h.poses_at([0.0])
    tr = _truth(3.0, 1.0, 2.0, 0.5)
    h.push(tr)
    assert np.array_equal(h.poses_at([0.0, 3.0, 9.0]), np.repeat(tr.pose[None], 3, axis=0))


def test_at_hands_on_the_history():
    h = _filled(10)
    assert h.at(0.035).history is h
