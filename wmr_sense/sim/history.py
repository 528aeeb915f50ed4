"""A short look-back of the true motion, for sensors whose beams are cast over time."""
from __future__ import annotations

from collections import deque

import numpy as np

from ..sensors.base import Truth


class TruthHistory:
    """Keeps the last ``horizon_s`` of truth samples; ``at(t)`` interpolates between them."""

    def __init__(self, horizon_s: float = 2.0):
        self.horizon_s = horizon_s
        self._buf: deque[Truth] = deque()

    def push(self, truth: Truth) -> None:
        self._buf.append(truth)
        while self._buf and truth.t - self._buf[0].t > self.horizon_s:
            self._buf.popleft()

    def at(self, t: float) -> Truth:
        buf = self._buf
        if not buf:
            raise ValueError("no truth recorded yet")
        if t <= buf[0].t:
            return buf[0]
        if t >= buf[-1].t:
            return buf[-1]
        lo, hi = 0, len(buf) - 1
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if buf[mid].t <= t:
                lo = mid
            else:
                hi = mid
        a, b = buf[lo], buf[hi]
        w = (t - a.t) / (b.t - a.t)
        state = a.state + w * (b.state - a.state)
        dphi = (b.state[2] - a.state[2] + np.pi) % (2 * np.pi) - np.pi
        state[2] = a.state[2] + w * dphi
        return Truth(t, state, a.twist + w * (b.twist - a.twist),
                     a.wheel_angles + w * (b.wheel_angles - a.wheel_angles),
                     a.wheel_speeds + w * (b.wheel_speeds - a.wheel_speeds), a.robot, a.floor_material,
                     self.at)
