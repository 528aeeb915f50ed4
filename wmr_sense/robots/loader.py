"""Robot files (YAML) -> :class:`RobotModel`.  Every problem is a ConfigError naming file and field.

A robot file (``robots/*.yaml``) or an inline mapping in a scenario::

    model: diff_drive            # one of ROBOT_TYPES (each model class registers with @register_robot)
    geometry: {wheel_radius_m: 0.0975, half_track_m: 0.165}
    footprint: {shape: box, length_m: 0.455, width_m: 0.381, height_m: 0.237, offset_x_m: 0.0}
    limits: {wheel_speed_rad_s: 12.3, wheel_accel_rad_s2: 20}    # optional; steered drives also
                                                                  # steer_angle_deg, steer_rate_deg_s

``geometry`` keys per model: diff_drive ``wheel_radius_m, half_track_m``; car_rear
``wheel_radius_m, wheelbase_m, half_track_m``; car_front and tricycle ``wheel_radius_m,
wheelbase_m``; omni3 ``wheel_radius_m, wheel_distance_m, layout (book|watanabe|custom),
drive_directions_deg``; mecanum ``wheel_radius_m, d1_m, d2_m``.
"""
from __future__ import annotations

import math
from collections.abc import Mapping
from functools import lru_cache
from pathlib import Path
from typing import Annotated, Literal, Optional

from pydantic import Field, create_model, model_validator

from ..config import Finite, PositiveFloat, StrictModel, deg, load_yaml, parse, resolve_path
from ..errors import ConfigError, shown
from ..registry import import_all, load_plugins
from .base import ROBOT_TYPES, Footprint, Limits, RobotModel
from .car import PSI_MAX_RAD



class FootprintConfig(StrictModel):
    """YAML ``footprint``: a circle (``radius_m``) or a box (``length_m``, ``width_m``)."""

    shape: Literal["circle", "box"]
    height_m: PositiveFloat
    radius_m: Optional[PositiveFloat] = None
    length_m: Optional[PositiveFloat] = None
    width_m: Optional[PositiveFloat] = None
    offset_x_m: Finite = 0.0

    @model_validator(mode="after")
    def _shape_keys(self):
        box = (self.length_m, self.width_m)
        if self.shape == "circle" and (self.radius_m is None or box != (None, None)):
            raise ValueError("a circle footprint takes radius_m (and no length_m/width_m)")
        if self.shape == "box" and (None in box or self.radius_m is not None):
            raise ValueError("a box footprint takes length_m and width_m (and no radius_m)")
        return self

    def build(self) -> Footprint:
        return Footprint(self.shape, self.height_m, self.radius_m or 0.0, self.length_m or 0.0,
                         self.width_m or 0.0, self.offset_x_m)


class WheelLimitsConfig(StrictModel):
    """YAML ``limits`` of an unsteered drive; a missing key means unlimited."""

    wheel_speed_rad_s: Optional[PositiveFloat] = None
    wheel_accel_rad_s2: Optional[PositiveFloat] = None

    def build(self) -> Limits:
        return Limits(**self._wheel())

    def _wheel(self) -> dict:
        return {"wheel_speed": _or_inf(self.wheel_speed_rad_s), "wheel_accel": _or_inf(self.wheel_accel_rad_s2)}


class SteerLimitsConfig(WheelLimitsConfig):
    """YAML ``limits`` of a steered drive (car_rear, car_front, tricycle)."""

    steer_angle_deg: Optional[Annotated[float, Field(gt=0.0, le=math.degrees(PSI_MAX_RAD))]] = None
    steer_rate_deg_s: Optional[PositiveFloat] = None

    def build(self) -> Limits:
        return Limits(**self._wheel(), steer_angle=_or_inf(self.steer_angle_deg, deg),
                      steer_rate=_or_inf(self.steer_rate_deg_s, deg))


def _or_inf(value, convert=float) -> float:
    return math.inf if value is None else convert(value)


class NamedMount(StrictModel):
    """A named frame on the body (``mounts.<name>``): where sensors can be mounted by name."""

    xyz: tuple[Finite, Finite, Finite] = (0.0, 0.0, 0.0)
    rpy_deg: tuple[Finite, Finite, Finite] = (0.0, 0.0, 0.0)


class RobotFileBase(StrictModel):
    model: str
    footprint: FootprintConfig
    mounts: dict[str, NamedMount] = Field(default_factory=dict)


@lru_cache(maxsize=None)
def file_schema(cls: type[RobotModel]) -> type[RobotFileBase]:
    """The pydantic schema of a whole robot file of type ``cls``."""
    fields = {"model": (Literal[cls.name], ...), "geometry": (cls.Geometry, ...)}
    if not cls.dynamic:        # a dynamic plant clips its torques itself: no kinematic limits to set
        limits = SteerLimitsConfig if cls.steered else WheelLimitsConfig
        fields["limits"] = (limits, Field(default_factory=limits))
    return create_model(f"{cls.__name__}File", __base__=RobotFileBase, **fields)


def _join(prefix: str, name: str) -> str:
    return f"{prefix}.{name}" if prefix else name


def load_robot(source, file: str = "<inline>", prefix: str = "") -> RobotModel:
    """Build a robot from a file path (str/Path, resolved against ``file``'s folder, then the
    project root) or from a mapping that came from ``file`` at field ``prefix``."""
    if isinstance(source, (str, Path)):
        path = resolve_path(source, None if file == "<inline>" else file)
        data, file, prefix = load_yaml(path, file, prefix, "robot file"), str(path), ""
    elif isinstance(source, Mapping):
        data = dict(source)
    else:
        raise ConfigError(file, prefix, "a robot must be a path to a robot file or a mapping")
    import_all("wmr_sense.robots", ("base", "loader"))      # every model registers itself
    load_plugins()
    allowed = ", ".join(sorted(ROBOT_TYPES))
    model = data.get("model")
    if model is None:
        raise ConfigError(file, _join(prefix, "model"), f"required field is missing; allowed: {allowed}")
    if not isinstance(model, str) or model not in ROBOT_TYPES:
        raise ConfigError(file, _join(prefix, "model"), f"unknown robot model {shown(model)}; allowed: {allowed}")
    cls = ROBOT_TYPES[model]
    cfg = parse(file_schema(cls), data, file, prefix)
    limits = Limits() if cls.dynamic else cfg.limits.build()     # file_schema: limits only when not dynamic
    robot = cls.from_geometry(cfg.geometry, cfg.footprint.build(), limits)
    if cfg.mounts:
        robot.mounts = dict(cfg.mounts)
    return robot
