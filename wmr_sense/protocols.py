"""The contracts of the pluggable parts, written down as typing Protocols.

The simulator relies on these methods and attributes only; the base classes
(``wmr_sense.sensors.base.Sensor``, ``wmr_sense.estimators.base.Estimator``,
``wmr_sense.control.base.Controller``, ``wmr_sense.control.references.Reference``) provide them
with defaults, and ``docs/extending.md`` shows each in use.  A class with the same members
satisfies a protocol without subclassing (``isinstance`` works on instances: the protocols are
runtime-checkable).  The measurement model a reading carries for the filters is
``wmr_sense.sensors.base.MeasurementModel`` (re-exported here).

This module imports nothing of the package at run time, so any layer may use it.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Any, Optional, Protocol, Sequence, runtime_checkable

import numpy as np

if TYPE_CHECKING:
    from .control.references import RefSample
    from .estimators.base import UpdateReport
    from .sensors.base import Measurement, MountSpec, Observation, Truth
    from .belief import Belief
    from .world.hits import Hits


@runtime_checkable
class RayCaster(Protocol):
    """The world as the sensors see it: first hits of a batch of rays.  ``World`` implements it
    with Open3D's Embree scene; nothing outside ``wmr_sense.world`` touches that scene, so a view
    with moving bodies (or another backend) that implements these two casts is seen by every
    range sensor and camera."""

    def cast(self, origins: Any, directions: Any, max_range: float = np.inf) -> Hits:
        """Cast (N, 3) rays from (N, 3) or one origin; the first hit of each within ``max_range``
        metres: distance, point, normal, material and entity ids (``wmr_sense.world.hits.Hits``)."""
        ...

    def cast_rays32(self, rays: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The raw cast renderers take: (N, 6) float32 rays (origin, unit direction) -> float32
        distances (inf: miss), int32 entity ids (index into ``entities``; -1: miss) and int32
        triangle ids within that entity's mesh (-1: miss), with none of :meth:`cast`'s float64
        post-processing."""
        ...


@runtime_checkable
class Sensor(Protocol):
    """A device mounted on the body, sampled every ``1 / rate_hz`` s, delivered after ``latency_s``."""

    name: str
    mount: MountSpec

    @property
    def rate_hz(self) -> float: ...

    @property
    def latency_s(self) -> float: ...

    def reset(self, rng: np.random.Generator) -> None:
        """Start of a run: draw the per-run constants (turn-on biases) from ``rng``."""
        ...

    def measure(self, truth: Truth, world: Any, rng: np.random.Generator) -> Measurement:
        """One reading of ``truth`` at ``truth.t``, with noise drawn from ``rng`` only."""
        ...

    def observe(self, m: Measurement, world: Any) -> Optional[Observation]:
        """What a filter takes from reading ``m``: its vector and its measurement model (None:
        nothing a filter can use)."""
        ...


@runtime_checkable
class Estimator(Protocol):
    """A filter: predicts with the input, updates with measurements, never steps the robot.
    ``uses_truth`` is True only for the truth pass-through of comparison runs (the simulator then
    hands it a ``truth_source``); a run's summary takes ``gate.counts()`` (``gate`` None: no gate)
    and ``events``, the divergence events the filter raised itself."""

    uses_truth: bool
    gate: Any
    events: Sequence[dict[str, Any]]

    def reset(self, rng: np.random.Generator) -> None:
        """Start of a run: the estimator's own random stream (particle filters draw from it)."""
        ...

    def predict(self, u: np.ndarray, dt: float, t: float) -> None:
        """Propagate over ``dt`` seconds under input ``u``, to time ``t``."""
        ...

    def update(self, measurement: Measurement) -> Optional[UpdateReport]:
        """Take one delivered measurement; the report (innovation, NIS, accepted) or None when the
        reading is not used."""
        ...

    def belief(self, t: float) -> Belief:
        """The estimate at ``t`` (a query: it changes nothing)."""
        ...


@runtime_checkable
class ReadsSensors(Protocol):
    """A consumer of readings (an estimator, a controller fed with measurements) that says which
    sensors' readings can change what it does.  A study simulates only the sensors some consumer
    reads (or its metrics name); a consumer that does not implement this is taken to read every
    sensor."""

    def reads(self, sensor: str) -> bool:
        """Whether a reading of the mounted sensor named ``sensor`` can change this consumer:
        its estimate, its commands, its update reports or its events."""
        ...


@runtime_checkable
class Controller(Protocol):
    """A control law: the robot model's inputs from the belief and the reference."""

    @property
    def rate_hz(self) -> float: ...

    def reset(self) -> None:
        """Start of a run: clear internal states (integrators, adaptive estimates)."""
        ...

    def command(self, belief: Belief, reference: Reference, t: float) -> np.ndarray:
        """The input vector (``robot.input_names``) at time ``t``."""
        ...


@runtime_checkable
class Reference(Protocol):
    """A reference trajectory: pose, twist and acceleration at any time."""

    def sample(self, t: float) -> RefSample:
        """The reference at ``t``: pose (x, y, phi), twist (v, omega), their rates, p', p'', p'''."""
        ...


def __getattr__(name: str) -> Any:
    if name == "MeasurementModel":      # defined with the sensors; loaded on first use
        from .sensors.base import MeasurementModel

        return MeasurementModel
    raise AttributeError(f"module 'wmr_sense.protocols' has no attribute {name!r}")


__all__ = ["RayCaster", "Sensor", "Estimator", "Controller", "ReadsSensors", "Reference", "MeasurementModel"]
