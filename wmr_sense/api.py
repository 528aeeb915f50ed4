"""The Python interface: load shipped or own files by name or path, step a simulation, take
single readings.  Everything here is exported from ``wmr_sense`` (see ``docs/python.md``).

Names resolve as on the command line, from any working folder: an existing path first, else a
shipped file (``default`` or ``scenarios/default.yaml`` for a scenario, ``office`` for a world,
``laser_sick_lms200`` or ``sensors/laser_sick_lms200.yaml`` for a sensor specification).
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, Union

from .config import load_yaml, resolve_shipped
from .errors import ConfigError
from .sensors.base import Measurement, MountSpec, Sensor
from .sim.scenario import Scenario

PathLike = Union[str, Path]


def load_scenario(path_or_name: PathLike, seed: int | None = None, **overrides: Any) -> Scenario:
    """Load, check and build a scenario.

    ``path_or_name`` is a scenario file or a shipped scenario's name (``"default"``).
    ``seed`` replaces the scenario's run seed.  Each keyword in ``overrides`` changes one field,
    named by its dotted path with ``__`` for the dots: ``duration_s=5``,
    ``controller__K_x=2.0``, ``sensors__gyro__arw_rad_per_sqrt_s=1e-4`` (or pass
    ``**{"controller.K_x": 2.0}``).  A bad file or value raises ``ConfigError`` naming the
    file and the field."""
    from .sim.scenario import load_scenario as _load

    changes = {key.replace("__", "."): value for key, value in overrides.items()}
    if seed is not None:
        changes["seed"] = seed
    return _load(path_or_name, changes)


def load_world(path_or_name: PathLike) -> Any:
    """A ``wmr_sense.world.World`` from a shipped world's name (``"office"``), a world
    folder or a world file."""
    from .world import World, resolve_world

    path = resolve_world(str(path_or_name))
    return World.load(path)


def load_robot(path_or_name: PathLike | Mapping[str, Any]) -> Any:
    """A robot model from a robot file, a shipped robot's name (``"pioneer"``) or a mapping with
    the file's keys."""
    from .robots import load_robot as _load

    if isinstance(path_or_name, Mapping):
        return _load(dict(path_or_name))
    return _load(resolve_shipped(path_or_name, "robots"))


def load_sensor(spec: PathLike | Mapping[str, Any], name: str | None = None,
                mount_xyz: Sequence[float] = (0.0, 0.0, 0.0),
                mount_rpy_deg: Sequence[float] = (0.0, 0.0, 0.0)) -> Sensor:
    """A sensor from a specification file, a shipped one's name (``"laser_sick_lms200"``) or a
    mapping with the file's keys, mounted at ``mount_xyz`` (m) and ``mount_rpy_deg`` (degrees)
    on the body.  ``name`` names its noise stream (default: the file's stem, or ``"sensor"``)."""
    from .config import parse
    from .sensors.loader import sensor_from_dict

    if isinstance(spec, Mapping):
        data, file = dict(spec), "<mapping>"
    else:
        path = resolve_shipped(spec, "sensors")
        data, file = load_yaml(path, what="sensor file"), str(path)
    mount = parse(MountSpec, {"xyz": list(mount_xyz), "rpy_deg": list(mount_rpy_deg)}, "<arguments>", "mount")
    default_name = "sensor" if file == "<mapping>" else Path(file).stem
    return sensor_from_dict(name or default_name, data, file, "", mount)


def sense(world: Any, spec: Sensor | PathLike | Mapping[str, Any], pose: Sequence[float], *,
          robot: Any = None, seed: int = 0, mount_xyz: Sequence[float] = (0.0, 0.0, 0.0)) -> Measurement:
    """One reading of a sensor with the robot standing still at ``pose`` = (x m, y m, yaw rad)
    in ``world`` (a World or a world's name), no scenario needed.

    ``spec`` is a Sensor (see ``load_sensor``) or what ``load_sensor`` takes (then
    mounted at ``mount_xyz``).  ``robot`` (a robot model or what ``load_robot`` takes)
    defaults to the shipped differential drive; the noise is the stream of run seed ``seed``."""
    from .sensing import reading_at, standing_truth

    w = load_world(world) if isinstance(world, (str, Path)) else world
    sensor = spec if isinstance(spec, Sensor) else load_sensor(spec, mount_xyz=mount_xyz)
    if robot is None:
        robot = "diff_drive"
    bot = load_robot(robot) if isinstance(robot, (str, Path, Mapping)) else robot
    if len(pose) != 3:
        raise ConfigError("<arguments>", "pose", f"expected (x, y, yaw_rad), got {len(pose)} values")
    x, y, yaw = (float(v) for v in pose)
    return reading_at(sensor, w, standing_truth(bot, w, x, y, yaw), seed)
