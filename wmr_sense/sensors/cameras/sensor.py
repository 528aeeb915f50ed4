"""Camera sensors: ``pinhole_camera`` and ``omni_camera`` (mirror shape hyperbolic, parabolic,
spherical or unified).  The measurement is the landmark bearings (N, 2) [azimuth, elevation]
(rad, NaN where not seen); :meth:`CameraSensor.render` gives the image and depth.

A frame's errors, in the order they are drawn (each from the noise library, each drawn only
when configured, so a camera without them draws exactly as before): the ``pixel_noise`` pieces
on every landmark's pixel (u, v) before it is lifted (the draws do not depend on which landmarks
are seen); missed detections, each seen landmark lost with ``missed_detection_prob``
(:class:`~wmr_sense.sensors.noise.Dropout`); white bearing noise ``sigma_deg``."""
from __future__ import annotations

from typing import Annotated, Literal, Optional, Union

import numpy as np
from pydantic import Field, model_validator

from ...config import Finite, NonNegFloat, PositiveFloat, Probability, StrictModel, Vec3, deg
from ..base import Observation, Sensor, SensorSpec, register_sensor
from ..noise import DropoutSpec, NoiseList, WhiteSpec, make_noise, make_piece
from .bearings import BearingModel, analytic_bearings, analytic_pixels, detect_blobs, pixel_bearings
from .design import design_hyperbolic
from .hyperbolic import hyperbolic_camera
from .omni import OmniCamera
from .parabolic import parabolic_camera
from .pinhole import PinholeCamera
from .render import Renderer, RenderResult, Shading
from .spherical import spherical_camera
from .unified import UnifiedProjection, table_9_1

PositiveInt = Annotated[int, Field(gt=0)]


class BearingSpec(StrictModel):
    """How landmark bearings are obtained: ``analytic`` (project the centres) or ``blobs``
    (detect the landmark colours in the rendered image); white bearing noise ``sigma_deg``;
    ``pixel_noise`` (noise pieces in px, e.g. ``[{type: white, sigma: 0.5}]``) on each landmark's
    pixel before it is lifted; ``missed_detection_prob``: each seen landmark lost from a frame."""

    mode: Literal["analytic", "blobs"] = "analytic"
    sigma_deg: NonNegFloat = 0.5
    color_tolerance: float = Field(0.06, gt=0.0, le=1.0)
    min_blob_px: PositiveInt = 3
    pixel_noise: NoiseList = Field(default_factory=list)
    missed_detection_prob: Probability = 0.0


class CameraSpec(SensorSpec):
    width: int = Field(640, ge=1, le=8192)
    height: int = Field(480, ge=1, le=8192)
    cx: Optional[Finite] = None          # principal point (px); default the image centre
    cy: Optional[Finite] = None
    supersample: int = Field(1, ge=1, le=8)
    tile_rays: int = Field(1 << 18, ge=1024, le=1 << 24)
    shading: Shading = Shading()
    bearings: BearingSpec = BearingSpec()


class PinholeSpec(CameraSpec):
    """Intrinsics as (10.77) fx = lambda_u, fy = lambda_v (px), or l_f_m with pixel_size_m."""

    type: Literal["pinhole_camera"] = "pinhole_camera"
    fx: Optional[PositiveFloat] = None
    fy: Optional[PositiveFloat] = None
    l_f_m: Optional[PositiveFloat] = None
    pixel_size_m: Optional[PositiveFloat] = None
    distortion: tuple[Finite, Finite, Finite, Finite, Finite] = (0.0, 0.0, 0.0, 0.0, 0.0)   # k1 k2 p1 p2 k3

    @model_validator(mode="after")
    def _intrinsics(self):
        if (self.fx is None) == (self.l_f_m is None):
            raise ValueError("give either fx (and optionally fy) or l_f_m with pixel_size_m")
        if self.l_f_m is not None and self.pixel_size_m is None:
            raise ValueError("l_f_m needs pixel_size_m")
        return self


class HyperbolicDesignSpec(StrictModel):
    """Book Example 4.1 design inputs (4.1)-(4.4)."""

    l_f_m: PositiveFloat
    r_top_m: PositiveFloat
    r_pixel: PositiveFloat
    t_pixel_m: PositiveFloat
    p_over_q: PositiveFloat


class HyperbolicMirror(StrictModel):
    shape: Literal["hyperbolic"]
    design: Optional[HyperbolicDesignSpec] = None
    p_m: Optional[PositiveFloat] = None
    q_m: Optional[PositiveFloat] = None
    l_f_m: Optional[PositiveFloat] = None
    t_pixel_m: Optional[PositiveFloat] = None
    r_top_m: Optional[PositiveFloat] = None

    @model_validator(mode="after")
    def _either(self):
        explicit = (self.p_m, self.q_m, self.l_f_m, self.t_pixel_m, self.r_top_m)
        if self.design is None and any(v is None for v in explicit):
            raise ValueError("give 'design' or all of p_m, q_m, l_f_m, t_pixel_m, r_top_m")
        if self.design is not None and any(v is not None for v in explicit):
            raise ValueError("give either 'design' or explicit p_m, q_m, l_f_m, t_pixel_m, r_top_m, not both")
        if self.design is not None:
            d = self.design
            try:
                design_hyperbolic(d.l_f_m, d.r_top_m, d.r_pixel, d.t_pixel_m, d.p_over_q)
            except ValueError as exc:
                raise ValueError(str(exc)) from None
        return self


class ParabolicMirror(StrictModel):
    shape: Literal["parabolic"]
    a_m: PositiveFloat           # latus rectum 4a (9.111)
    r_top_m: PositiveFloat       # rim radius
    r_pixel: PositiveFloat       # rim radius in the image (sets the orthographic scale)


class SphericalMirror(StrictModel):
    shape: Literal["spherical"]
    radius_m: PositiveFloat
    distance_m: PositiveFloat    # pinhole to sphere centre
    l_f_m: PositiveFloat
    t_pixel_m: PositiveFloat
    r_top_m: PositiveFloat       # radius of the mirror cap

    @model_validator(mode="after")
    def _geometry(self):
        if self.distance_m <= self.radius_m:
            raise ValueError("distance_m must exceed radius_m (the camera is outside the sphere)")
        if self.r_top_m > self.radius_m:
            raise ValueError("r_top_m cannot exceed radius_m")
        return self


class UnifiedMirror(StrictModel):
    """The sphere model directly (xi, gamma_px) or from Table 9.1 (corrected) via ``preset``
    (parabolic: a_m, metres_per_px; hyperbolic: a_m, d_m, l_f_m, t_pixel_m)."""

    shape: Literal["unified"]
    max_elevation_deg: float = Field(ge=-89.0, le=89.0)
    xi: Optional[float] = Field(None, ge=0.0, le=1.0)
    gamma_px: Optional[PositiveFloat] = None
    preset: Optional[Literal["parabolic", "hyperbolic"]] = None
    a_m: Optional[PositiveFloat] = None
    d_m: Optional[PositiveFloat] = None
    l_f_m: Optional[PositiveFloat] = None
    t_pixel_m: Optional[PositiveFloat] = None
    metres_per_px: Optional[PositiveFloat] = None

    @model_validator(mode="after")
    def _params(self):
        if self.preset is None and (self.xi is None or self.gamma_px is None):
            raise ValueError("give xi and gamma_px, or a preset")
        need = {"parabolic": ("a_m", "metres_per_px"), "hyperbolic": ("a_m", "d_m", "l_f_m", "t_pixel_m")}
        if self.preset is not None:
            missing = [k for k in need[self.preset] if getattr(self, k) is None]
            if missing or self.xi is not None or self.gamma_px is not None:
                raise ValueError(f"preset {self.preset} needs {', '.join(need[self.preset])} (and no xi/gamma_px)")
        xi, _ = self.xi_gamma()
        if np.sin(deg(self.max_elevation_deg)) >= xi:
            raise ValueError(f"max_elevation_deg must stay below the model's horizon asin(xi) = "
                             f"{np.degrees(np.arcsin(xi)):.2f} deg")
        return self

    def xi_gamma(self) -> tuple[float, float]:
        if self.preset is None:
            return float(self.xi), float(self.gamma_px)
        if self.preset == "parabolic":
            xi, scale = table_9_1("parabolic", a=self.a_m)
            return xi, scale / self.metres_per_px
        xi, scale = table_9_1("hyperbolic", a=self.a_m, d=self.d_m)
        return xi, scale * self.l_f_m / (self.d_m * self.t_pixel_m)


Mirror = Annotated[Union[HyperbolicMirror, ParabolicMirror, SphericalMirror, UnifiedMirror],
                   Field(discriminator="shape")]


class OmniSpec(CameraSpec):
    type: Literal["omni_camera"] = "omni_camera"
    mirror: Mirror
    camera_radius_m: NonNegFloat = 0.0        # the camera body whose reflection hides the centre
    camera_offset_m: Vec3 = (0.0, 0.0, 0.0)   # real camera displaced from its nominal place
    camera_rpy_deg: Vec3 = (0.0, 0.0, 0.0)    # ... and tilted (then rendered by physical tracing)


def build_pinhole(spec: PinholeSpec) -> PinholeCamera:
    if spec.l_f_m is not None:
        fx = fy = spec.l_f_m / spec.pixel_size_m
    else:
        fx, fy = spec.fx, spec.fy if spec.fy is not None else spec.fx
    cx = (spec.width - 1) / 2.0 if spec.cx is None else spec.cx
    cy = (spec.height - 1) / 2.0 if spec.cy is None else spec.cy
    return PinholeCamera(fx, fy, cx, cy, spec.width, spec.height, tuple(spec.distortion))


def build_omni(spec: OmniSpec) -> OmniCamera:
    m = spec.mirror
    common = dict(width=spec.width, height=spec.height, u0=spec.cx, v0=spec.cy)
    phys = dict(camera_radius_m=spec.camera_radius_m, camera_offset_m=spec.camera_offset_m,
                camera_rpy=tuple(deg(a) for a in spec.camera_rpy_deg))
    if m.shape == "hyperbolic":
        if m.design is not None:
            d = m.design
            des = design_hyperbolic(d.l_f_m, d.r_top_m, d.r_pixel, d.t_pixel_m, d.p_over_q)
            p, q, l_f, t_px, r_top = des.p, des.q, d.l_f_m, d.t_pixel_m, d.r_top_m
        else:
            p, q, l_f, t_px, r_top = m.p_m, m.q_m, m.l_f_m, m.t_pixel_m, m.r_top_m
        return hyperbolic_camera(p, q, l_f, t_px, r_top, **common, **phys)
    if m.shape == "parabolic":
        return parabolic_camera(m.a_m, m.r_top_m, m.r_pixel, **common, **phys)
    if m.shape == "spherical":
        return spherical_camera(m.radius_m, m.distance_m, m.l_f_m, m.t_pixel_m, m.r_top_m, **common, **phys)
    xi, gamma = m.xi_gamma()
    u0 = (spec.width - 1) / 2.0 if spec.cx is None else spec.cx
    v0 = (spec.height - 1) / 2.0 if spec.cy is None else spec.cy
    return OmniCamera(spec.width, spec.height, None, None, UnifiedProjection(xi, gamma, gamma, u0, v0),
                      kind="unified", max_elevation=deg(m.max_elevation_deg))


class CameraSensor(Sensor):
    """Common part of the camera sensors: rendering and landmark bearings."""

    unit = "rad"

    def __init__(self, name, spec, mount=None, failures=None):
        super().__init__(name, spec, mount, failures)
        self.camera = self._build(spec)
        self.renderer = Renderer(self.camera, spec.shading, spec.supersample, spec.tile_rays)
        self._world = None
        b = spec.bearings
        self._pixel_noise = make_noise(b.pixel_noise)
        self._missed = (make_piece(DropoutSpec(type="dropout", probability=b.missed_detection_prob))
                        if b.missed_detection_prob > 0.0 else None)
        self._bearing_noise = make_piece(WhiteSpec(type="white", sigma=deg(b.sigma_deg)))

    def _build(self, spec):
        raise NotImplementedError

    def render(self, truth, world) -> RenderResult:
        """The image (H, W, 3 uint8), depth (m), validity and entity-id images at ``truth``."""
        return self.renderer.render(world, self.sensor_tf(truth))

    def _landmarks(self, world):
        lms = world.spec.landmarks
        centres = np.array([lm.position for lm in lms], dtype=float).reshape(-1, 3)
        ids = np.array([world.entity_id(lm.name) for lm in lms], dtype=np.int32)
        colors = np.array([lm.color for lm in lms], dtype=float).reshape(-1, 3)
        return centres, ids, colors

    def pixels(self, truth, world) -> np.ndarray:
        """Noise-free pixels (N, 2) (u, v) of the world's landmarks, NaN where not seen: the
        projected centres (``analytic``) or the detected blob centroids (``blobs``)."""
        centres, ids, colors = self._landmarks(world)
        b = self.spec.bearings
        if b.mode == "analytic":
            return analytic_pixels(self.camera, world, self.sensor_tf(truth), ids, centres)
        res = self.render(truth, world)
        return detect_blobs(res.image, colors, res.valid, b.color_tolerance, b.min_blob_px)

    def lift(self, uv: np.ndarray) -> np.ndarray:
        """Bearings (N, 2) of pixels (N, 2), NaN where a pixel is NaN or does not lift."""
        uv = np.asarray(uv, dtype=float).reshape(-1, 2)
        out = np.full(uv.shape, np.nan)
        found = np.isfinite(uv).all(axis=1)
        if found.any():
            bear, ok = pixel_bearings(self.camera, uv[found])
            bear[~ok] = np.nan
            out[found] = bear
        return out

    def bearings(self, truth, world) -> tuple[np.ndarray, dict]:
        """Noise-free bearings (N, 2) of the world's landmarks (NaN where not seen)."""
        if self.spec.bearings.mode == "analytic":
            centres, ids, _ = self._landmarks(world)
            return analytic_bearings(self.camera, world, self.sensor_tf(truth), ids, centres), {}
        uv = self.pixels(truth, world)
        return self.lift(uv), {"pixels": uv.tolist()}

    def reset(self, rng) -> None:
        self._pixel_noise.reset(rng)

    def _measure(self, truth, world, rng):
        self._world = world
        dt = 1.0 / self.spec.rate_hz
        if len(self._pixel_noise):
            uv = self.pixels(truth, world)
            value = self.lift(self._pixel_noise.apply(uv, dt, rng))
            extra = {"pixels": uv.tolist()}
        else:
            value, extra = self.bearings(truth, world)
        if self._missed is not None:
            lost = np.isnan(self._missed.apply(np.ones(len(value)), dt, rng))
            value[lost] = np.nan
        value = self._bearing_noise.apply(value, dt, rng)
        visible = np.flatnonzero(np.isfinite(value[:, 0])) if len(value) else np.zeros(0, dtype=int)
        extra = {**extra, "visible": visible.tolist(),
                 "landmarks": [lm.name for lm in world.spec.landmarks]}
        return value, bool(visible.size), extra

    def measurement_model(self, world=None) -> Optional[BearingModel]:
        """Bearings of all the world's landmarks (use ``.subset(extra['visible'])`` per reading);
        needs the world (given here or seen by a previous measurement).  R holds the white
        bearing noise and the pixel noise carried through the lifting (:class:`BearingModel`)."""
        world = world or self._world
        if world is None:
            return None
        centres, _, _ = self._landmarks(world)
        return BearingModel(centres, self.mount_tf, deg(self.spec.bearings.sigma_deg), self.camera,
                            self._pixel_noise.variance())

    def observe(self, m, world) -> Optional[Observation]:
        """One part (azimuth, elevation) per seen landmark, each gated on its own (a wrong blob
        does not veto the others); ``keys`` are the landmark indices."""
        obs = super().observe(m, world)            # the model of all landmarks, built once per world
        if obs is None:
            return None
        z, model = obs.parts[0]
        z = z.reshape(-1, 2)
        seen = np.flatnonzero(np.isfinite(z).all(axis=1))
        if not seen.size:
            return None
        return Observation([(z[i], model.subset([i])) for i in seen], tuple(int(i) for i in seen), gate_parts=True)


@register_sensor
class PinholeCameraSensor(CameraSensor):
    type_name = "pinhole_camera"
    spec_model = PinholeSpec

    def _build(self, spec):
        return build_pinhole(spec)


@register_sensor
class OmniCameraSensor(CameraSensor):
    type_name = "omni_camera"
    spec_model = OmniSpec

    def _build(self, spec):
        return build_omni(spec)
