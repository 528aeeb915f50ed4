"""The estimator contract: ``predict(u, dt)`` and ``update(measurement) -> UpdateReport``.

Estimators never step the robot and never call sensors: the simulator hands them the
commands and the measurements, and asks for the :class:`~wmr_sense.belief.Belief`.
"""
from __future__ import annotations

import inspect
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar, Optional, Sequence

import numpy as np

from ..belief import Belief
from ..config import StrictModel, parse
from ..registry import Registry, find_type

if TYPE_CHECKING:
    from .gating import NISGate


@dataclass
class UpdateReport:
    """What one update did: the innovation, its NIS, and whether the gate accepted it."""

    sensor: str
    innovation: Optional[np.ndarray] = None
    nis: Optional[float] = None
    accepted: bool = True
    dim: int = 0


class EstimatorSpec(StrictModel):
    type: str


class Estimator:
    """Base class.  ``sensors`` maps mounted sensor names to Sensor objects (for their
    measurement models); ``initial`` is the starting belief."""

    type_name: ClassVar[str] = ""
    spec_model: ClassVar[type[EstimatorSpec]] = EstimatorSpec
    uses_truth: ClassVar[bool] = False   # only the truth pass-through
    gate: Optional[NISGate] = None       # a filter's NIS gate: its counts per sensor go into the run's summary
    events: Sequence[dict[str, Any]] = ()   # divergence events the filter raised itself (steps it refused)

    def __init__(self, spec: EstimatorSpec, robot: Any, sensors: dict, world: Any, initial: Belief,
                 file: str = "<inline>", field: str = "estimator"):
        self.spec = spec
        self.field = field    # dotted path of this estimator's config in ``file`` (for ConfigErrors)
        self.robot = robot
        self.sensors = sensors
        self.world = world
        self.file = file

    def where(self, name: str) -> str:
        """The dotted field path of ``name`` inside this estimator's config."""
        return f"{self.field}.{name}" if self.field else name

    def reset(self, rng: np.random.Generator) -> None:
        """Start of a run: the estimator's own random stream (particle filters draw from it)."""

    def predict(self, u: np.ndarray, dt: float, t: float) -> None:
        raise NotImplementedError

    def update(self, measurement) -> Optional[UpdateReport]:
        raise NotImplementedError

    def belief(self, t: float) -> Belief:
        raise NotImplementedError

    def reads(self, sensor: str) -> bool:
        """Whether a reading of ``sensor`` can change this estimator (``protocols.ReadsSensors``):
        every sensor unless a filter knows better."""
        return True


def fill_velocity_states(state: np.ndarray, names, twist: np.ndarray) -> None:
    """A dynamic plant's velocity states from the estimated body twist (vx, vy, omega), so
    torque-level laws read the estimate, not the start state's velocities."""
    names = tuple(names)
    if names[3:5] == ("v", "omega"):
        state[3], state[4] = twist[0], twist[2]
    elif names[3:6] == ("vx_world", "vy_world", "omega"):
        c, s = np.cos(state[2]), np.sin(state[2])
        state[3], state[4], state[5] = c * twist[0] - s * twist[1], s * twist[0] + c * twist[1], twist[2]


def twist_of_state(state: np.ndarray, names) -> np.ndarray:
    """The body twist (vx, vy, omega) held in a dynamic plant's velocity states (the inverse of
    :func:`fill_velocity_states`); zeros for a kinematic state."""
    names, state = tuple(names), np.asarray(state, dtype=float)
    if names[3:5] == ("v", "omega"):
        return np.array([state[3], 0.0, state[4]])
    if names[3:6] == ("vx_world", "vy_world", "omega"):
        c, s = np.cos(state[2]), np.sin(state[2])
        return np.array([c * state[3] + s * state[4], -s * state[3] + c * state[4], state[5]])
    return np.zeros(3)


def initial_twist(initial) -> np.ndarray:
    """An estimator's starting twist: the initial belief's (the scenario's start velocity)."""
    return np.zeros(3) if initial.twist is None else np.array(initial.twist, dtype=float)


ESTIMATOR_TYPES: Registry[Estimator] = Registry("estimator", (("wmr_sense.estimators", ("base",)),))


def register_estimator(cls: type[Estimator]) -> type[Estimator]:
    ESTIMATOR_TYPES[cls.type_name] = cls
    return cls


def make_estimator(data: dict, robot, sensors: dict, world, initial: Belief, file: str,
                   field: str = "estimator") -> Estimator:
    cls = find_type(ESTIMATOR_TYPES, data, file, field)
    spec = parse(cls.spec_model, data, file, prefix=field)
    if "field" in inspect.signature(cls.__init__).parameters:   # estimators that name their fields
        return cls(spec, robot, sensors, world, initial, file, field=field)
    return cls(spec, robot, sensors, world, initial, file)
