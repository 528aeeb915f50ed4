"""The world file (YAML) schema: meshes, materials, landmarks, beacons, magnetic zones, air, geodesy."""
from __future__ import annotations

from typing import Any, Literal, Optional, Union

from pydantic import Field, field_validator, model_validator

from ..config import Finite, NonNegFloat, PositiveFloat, Probability, StrictModel, Vec2, Vec3

Color = tuple[Probability, Probability, Probability]


class SonarSurface(StrictModel):
    """Sonar response: specular surfaces return nothing beyond the critical incidence angle."""

    surface: Literal["specular", "diffuse"] = "diffuse"
    critical_angle_deg: float = Field(30.0, gt=0.0, le=90.0)
    reflectivity: Probability = 0.9


class IrSurface(StrictModel):
    """IR response: reflectance 0-1 (Webots' reflection factor) and roughness 0-1."""

    reflectance: Probability = 0.7
    roughness: Probability = 0.5


class LaserSurface(StrictModel):
    reflectivity: Probability = 0.8


class Material(StrictModel):
    color: Color = (0.7, 0.7, 0.7)
    sonar: SonarSurface = SonarSurface()
    ir: IrSurface = IrSurface()
    laser: LaserSurface = LaserSurface()
    friction: NonNegFloat = 0.8


class Pose3(StrictModel):
    xyz: Vec3 = (0.0, 0.0, 0.0)
    rpy_deg: Vec3 = (0.0, 0.0, 0.0)


class BoxShape(StrictModel):
    size: tuple[PositiveFloat, PositiveFloat, PositiveFloat]        # m, centred on the pose


class CylinderShape(StrictModel):
    radius_m: PositiveFloat
    length_m: PositiveFloat                                         # along the local z axis, centred


class SphereShape(StrictModel):
    radius_m: PositiveFloat


class PlaneShape(StrictModel):
    size: tuple[PositiveFloat, PositiveFloat]                       # m, a finite rectangle
    normal: Vec3 = (0.0, 0.0, 1.0)

    @field_validator("normal")
    @classmethod
    def _nonzero(cls, v):
        if sum(c * c for c in v) < 1e-18:
            raise ValueError("the normal must not be the zero vector")
        return v


class ExtrusionShape(StrictModel):
    polygon: list[Vec2] = Field(min_length=3)                       # m, in the local xy plane
    height_m: PositiveFloat                                         # from local z = 0 up

    @field_validator("polygon")
    @classmethod
    def _simple(cls, v):
        import numpy as np

        from .primitives import simple_polygon_problem

        problem = simple_polygon_problem(np.asarray(v, dtype=float))
        if problem:
            raise ValueError(f"the polygon {problem} (a simple polygon without holes is needed)")
        return v


SHAPES = ("box", "cylinder", "sphere", "plane", "extrusion")
UnitName = Literal["m", "cm", "mm", "in", "ft"]


class MeshSpec(StrictModel):
    """One piece of geometry: a mesh ``file`` or exactly one primitive shape."""

    name: str = Field(min_length=1)
    file: Optional[str] = Field(None, min_length=1)
    units: Optional[Union[UnitName, PositiveFloat]] = None     # file units (a name or metres per unit)
    up_axis: Optional[Literal["X", "Y", "Z"]] = None            # the file's up axis, turned to +z
    box: Optional[BoxShape] = None
    cylinder: Optional[CylinderShape] = None
    sphere: Optional[SphereShape] = None
    plane: Optional[PlaneShape] = None
    extrusion: Optional[ExtrusionShape] = None
    pose: Pose3 = Pose3()
    scale: Union[PositiveFloat, tuple[PositiveFloat, PositiveFloat, PositiveFloat]] = 1.0
    material: str = Field(min_length=1)
    obstacle: bool = True     # the robot body collides with it (floors and ceilings: false)
    roof: bool = False        # blocks the sky (GPS) but is no obstacle for the body

    @model_validator(mode="after")
    def _one_geometry(self):
        given = [k for k in ("file",) + SHAPES if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError(f"give exactly one of file, {', '.join(SHAPES)} (got {', '.join(given) or 'none'})")
        if self.file is None and (self.units is not None or self.up_axis is not None):
            raise ValueError("units and up_axis apply to mesh files only")
        return self

    @property
    def shape(self) -> str:
        """'file' or the name of the primitive."""
        return next(k for k in ("file",) + SHAPES if getattr(self, k) is not None)


class LandmarkSpec(StrictModel):
    name: str = Field(min_length=1)
    position: Vec3
    radius_m: PositiveFloat = 0.1
    shape: Literal["sphere", "cylinder"] = "sphere"
    height_m: Optional[PositiveFloat] = None  # cylinders: from position z - height/2 to z + height/2
    color: Color = (1.0, 0.0, 0.0)

    @model_validator(mode="after")
    def _cylinder_height(self):
        if self.shape == "cylinder" and self.height_m is None:
            raise ValueError("a cylinder landmark needs height_m")
        return self


class BeaconSpec(StrictModel):
    id: int = Field(ge=0)
    position: Vec3
    kind: Literal["ultrasonic_range", "optical_bearing"]


class MagneticDisturbance(StrictModel):
    """A zone near steel: the compass heading is deflected by up to ``deflection_deg`` at the centre."""

    center: Vec2
    radius_m: PositiveFloat
    deflection_deg: Finite


class GeodeticOrigin(StrictModel):
    lat_deg: float = Field(ge=-90.0, le=90.0)
    lon_deg: float = Field(ge=-180.0, le=180.0)
    alt_m: Finite = 0.0


class MagneticField(StrictModel):
    declination_deg: float = Field(0.0, ge=-180.0, le=180.0)
    inclination_deg: float = Field(60.0, ge=-90.0, le=90.0)
    strength_uT: PositiveFloat = 48.0


class MovingObjectSpec(StrictModel):
    """A scripted moving object: rigid parts (meshes or primitives with their materials, posed in
    the object's own frame: x forward, z up from the floor) carried along a reference trajectory
    (any ``reference`` type of the scenarios: line, circle, figure_eight, spline, ...; the object
    faces along its path)."""

    name: str = Field(min_length=1)
    parts: list[MeshSpec] = Field(min_length=1)
    reference: dict[str, Any]


class WorldSpec(StrictModel):
    name: str = Field(min_length=1)
    description: str = ""
    temperature_K: float = Field(293.15, gt=150.0, lt=400.0)
    geodetic_origin: GeodeticOrigin = GeodeticOrigin(lat_deg=0.0, lon_deg=0.0)
    magnetic_field: MagneticField = MagneticField()
    indoor: bool = False
    materials: dict[str, Material]
    meshes: list[MeshSpec] = Field(min_length=1)
    landmarks: list[LandmarkSpec] = []
    beacons: list[BeaconSpec] = []
    magnetic_disturbances: list[MagneticDisturbance] = []
    moving: list[MovingObjectSpec] = []
    start_pose: tuple[Finite, Finite, Finite] = (0.0, 0.0, 0.0)   # x, y, yaw_deg: a free place to start

    @field_validator("materials")
    @classmethod
    def _some_materials(cls, v):
        if not v:
            raise ValueError("at least one material is needed")
        return v
