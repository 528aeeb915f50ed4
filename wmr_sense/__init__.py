"""wmr-sense: simulated sensors, pose estimators and the book's controllers for wheeled mobile robots.

The Python interface (``docs/python.md``)::

    import wmr_sense
    sc = wmr_sense.load_scenario("default", seed=3, duration_s=10)
    sim = wmr_sense.Simulation(sc)
    sim.step(100)            # one second at 100 Hz
    sim.run()                # to the end
    sim.signals()            # a pandas DataFrame

Importing the package loads nothing heavy; the names below are loaded on first use.
"""
from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

# public name -> the module that defines it (loaded on first access: ``import wmr_sense`` stays
# cheap and never needs Open3D)
_EXPORTS = {
    "load_scenario": "wmr_sense.api",
    "load_world": "wmr_sense.api",
    "load_robot": "wmr_sense.api",
    "load_sensor": "wmr_sense.api",
    "sense": "wmr_sense.api",
    "Simulation": "wmr_sense.sim.loop",
    "RunResult": "wmr_sense.sim.loop",
    "Scenario": "wmr_sense.sim.scenario",
    "Measurement": "wmr_sense.sensors.base",
    "Truth": "wmr_sense.sensors.base",
    "Belief": "wmr_sense.belief",
    "ConfigError": "wmr_sense.errors",
    "WmrSenseError": "wmr_sense.errors",
}

__all__ = ["__version__", *_EXPORTS]

if TYPE_CHECKING:
    from .api import load_robot, load_scenario, load_sensor, load_world, sense
    from .errors import ConfigError, WmrSenseError
    from .sensors.base import Measurement, Truth
    from .belief import Belief
    from .sim.loop import RunResult, Simulation
    from .sim.scenario import Scenario


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'wmr_sense' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
