"""Sonar pings between the robots of a multi-robot run: what one robot's sonars (single sonars and
sonar arrays) hear of the others' (crosstalk between robots, docs/sensors.md "Sonar arrays").

A robot's sonar fires at its due ticks (an array: the group of the slot, :meth:`SonarArray.group_at`)
and listens for its window W = 2 max_range / v_assumed (a later arrival would read beyond its
maximum range).  A receiver firing at tick k hears the pings the other robots' sonars fired at
ticks j <= k no longer ago than the longest audible flight, 2 detection_range / v_true (energy
<= 1 / (L/2)^2 for a path L), and those they fire after it inside its window: each ping is placed
by the emitter's pose at its own firing tick, its rays meet the world as the emitter saw it then
(its own body left out), and a path L arrives at t_j + L / v_true, read as v_true (arrival - t_k) / 2
if the receiver is still listening and nothing of its own came back earlier.

So a listening sonar's reading is made in two steps (:class:`~wmr_sense.sensors.sonar.SonarDevice`):
its own echoes and the earlier pings at tick k, the later pings once they are all known: at the
start of tick k + ``window`` (the first tick at or after the end of W; the pings of that tick are
known then, the robots' poses being taken before any of them moves), or earlier at the start of
the first tick when no other robot with a sonar is still running; when the run ends, with the
pings fired by then.  The reading keeps its firing time and reaches the estimator no earlier than
its completion (its latency is at least the wait).  Whether a robot fires at tick j does not depend
on the order the robots step in: it has sensed at j, or j is the tick now and it was running when
the tick began.  No randomness: a ping is geometry and timing only.
"""
from __future__ import annotations

import math
from typing import Any, Optional

from ..geometry import planar_pose_to_se3
from ..sensors.sonar import Ping, SonarDevice, speed_of_sound
from ..world.moving import WorldView
from .tracks import BodyTrack


class PingBoard:
    """The sonars of every robot of a run and the pings they fired over the last ticks,
    placed by the bodies' ``track`` (each ping built, and its rays cast, once for all receivers);
    a sensor inside one of its failure windows does not ping.  ``horizon``: the ticks an earlier
    ping may still be heard; ``window``: the ticks a listening sonar's reading waits for later ones;
    ``keep``: the ticks of poses the track must hold."""

    def __init__(self, members: list[Any], track: BodyTrack, dt_s: float, base_ns: int, ns_per_s: int):
        self.members, self.track = members, track
        self.base_ns, self.ns_per_s = base_ns, ns_per_s
        self.arrays = [[(s, period) for period, s, _ in m._schedule if isinstance(s, SonarDevice)]
                       for m in members]         # per robot: its sonars and their periods in ticks
        world = members[0].sc.world
        reach_s = max((2.0 * s.spec.detection_range_m for arr in self.arrays for s, _ in arr), default=0.0)
        self.horizon = _ticks(reach_s / speed_of_sound(world.temperature_K), dt_s)
        self.window = _ticks(max((s.spec.listening_window_s for arr in self.arrays for s, _ in arr
                                  if s.spec.crosstalk), default=0.0), dt_s)
        self.keep = max(self.horizon, self.window) + 1
        self._pings: dict[tuple[int, int, int], Optional[Ping]] = {}
        self._running = [True] * len(members)    # which robots were running when this tick began

    @property
    def active(self) -> bool:
        """True when a robot's sonar listens for crosstalk and another robot carries one."""
        listens = [any(s.spec.crosstalk for s, _ in a) for a in self.arrays]
        return any(listens[i] and any(a for j, a in enumerate(self.arrays) if j != i) for i in range(len(listens)))

    def tick(self, k: int) -> None:
        """The start of tick ``k``: note which robots are running; forget the pings no reading
        can hear any more."""
        self._running = [not m._done for m in self.members]
        old = k - self.keep
        for key in [key for key in self._pings if key[2] <= old]:
            del self._pings[key]

    def defers(self, member: Any, sensor: SonarDevice) -> bool:
        """Whether ``member``'s reading of ``sensor`` at this tick waits for later pings: the sonar
        listens, and another robot carrying sonars is still running."""
        return bool(sensor.spec.crosstalk) and self._others_running(member)

    def due(self, member: Any, k: int, c: int) -> bool:
        """Whether ``member``'s reading fired at tick ``k`` is complete at the start of tick ``c``."""
        return c - k >= self.window or not self._others_running(member)

    def _others_running(self, member: Any) -> bool:
        me = self.members.index(member)
        return any(run and arr for i, (run, arr) in enumerate(zip(self._running, self.arrays)) if i != me)

    def heard_by(self, member: Any, k: int) -> tuple[Ping, ...]:
        """The other robots' pings ``member`` may hear at tick ``k``, fired at or before it
        (none unless one of its sonars fires at ``k``)."""
        me = self.members.index(member)
        if not any(k % period == 0 and sensor.spec.crosstalk for sensor, period in self.arrays[me]):
            return ()
        return self._collect(me, max(0, k - self.horizon), k, k)

    def later(self, member: Any, k: int, now: Optional[int]) -> tuple[Ping, ...]:
        """The other robots' pings fired after tick ``k`` inside the window, by the start of tick
        ``now`` (its own pings those of the robots then running) or, ``now`` None, by now."""
        last = k + self.window if now is None else min(k + self.window, now)
        return self._collect(self.members.index(member), k + 1, last, now)

    def _collect(self, me: int, first: int, last: int, now: Optional[int]) -> tuple[Ping, ...]:
        out = []
        for i, (other, arrays) in enumerate(zip(self.members, self.arrays)):
            if i == me:
                continue
            for a, (sensor, period) in enumerate(arrays):
                for j in range(first + (-first) % period, last + 1, period):
                    if not self._fires(i, j, now):
                        continue
                    key = (i, a, j)
                    if key not in self._pings:
                        self._pings[key] = self._ping(other, sensor, j)
                    ping = self._pings[key]
                    if ping is not None:
                        out.append(ping)
        return tuple(out)

    def _fires(self, i: int, j: int, now: Optional[int]) -> bool:
        """Whether robot ``i`` senses at tick ``j`` (<= ``now``, the tick under way)."""
        sensed = self.members[i]._sensed_k
        return j <= sensed or (j == now and sensed == now - 1 and self._running[i])

    def _ping(self, other: Any, sensor: SonarDevice, j: int) -> Optional[Ping]:
        t = j * self.base_ns / self.ns_per_s            # as the loop's tick time, bit for bit
        if sensor.failed_at(t):
            return None
        poses = self.track.poses[j]
        body = other._own_body
        x, y, phi = (float(v) for v in poses[body][:3])
        view = WorldView(other.sc.world, other.sc.bodies, poses, body, t)
        return Ping(t, sensor.core, sensor.ping_frames(planar_pose_to_se3(x, y, phi), t), view, view.offsets[body])


def _ticks(seconds: float, dt_s: float) -> int:
    """The first whole number of ticks at least ``seconds`` long."""
    return int(math.ceil(seconds / dt_s - 1e-9))


__all__ = ["PingBoard"]
