"""Which mounted sensors a run must simulate to give what it is asked for.

A reading changes a run only through the consumers it is delivered to: the estimator (its
estimate, update reports and events) and a controller fed with measurements.  Each sensor draws
its noise from its own stream (ARCHITECTURE.md, "Randomness") and sees the world through its own
rays, so leaving out a sensor no consumer reads changes no other sensor's readings, no estimate
and no command, bit for bit.  A study asks only for its metrics, so its trials simulate the
sensors that the consumers read and that its metrics name (``sensors.NAME.COUNT``), nothing else.
"""
from __future__ import annotations

from typing import Iterable

from ..control.vision_base import MeasurementObserver
from ..protocols import ReadsSensors
from .scenario import Scenario


def consumers(sc: Scenario) -> list:
    """What the loop delivers readings to: the estimator, and a controller fed with measurements."""
    out: list = [sc.estimator]
    if isinstance(sc.controller, MeasurementObserver):
        out.append(sc.controller)
    return out


def sensors_read(sc: Scenario, metrics: Iterable[str] = ()) -> frozenset[str]:
    """The names of ``sc``'s sensors whose readings can change its run's estimate, commands,
    update reports and events, or a summary field of ``metrics``.  Every sensor when a consumer
    does not say what it reads (does not implement ``ReadsSensors``), and in a multi-robot run
    (the robots' sonars hear each other's pings)."""
    names = frozenset(sc.sensors)
    if sc.others:
        return names
    needed: set[str] = set()
    for consumer in consumers(sc):
        if not isinstance(consumer, ReadsSensors):
            return names
        needed.update(n for n in names if consumer.reads(n))
    for metric in metrics:
        head, _, rest = metric.partition(".")
        if head == "sensors":
            needed.add(rest.partition(".")[0])
    return frozenset(needed & names)


__all__ = ["consumers", "sensors_read"]
