"""Feature cameras: a camera sensor (``pinhole_feature_camera``, ``omni_feature_camera``: every
field of ``pinhole_camera`` / ``omni_camera`` except ``bearings``) whose reading is an image
feature extracted from the image it renders (:mod:`.features`), with the vision system's
noise, quantization and missed detections (:mod:`.readout`).

Sensor file::

    type: omni_feature_camera
    rate_hz: 30.303030303030305      # the visual loop (N10: 33 ms)
    latency_s: 0.0
    width: 320
    height: 240
    mirror: {...}
    features: {kind: square_corners, colors: [[0.9, 0.1, 0.1], ...], view: {...}}
    noise: {variance_px2: 2.0, round_to_pixel: false, missed_detection_prob: 0.0}
    pan: {joint: psi, arm_m: 0.11}   # optional: the camera turns with a pan joint of the robot

With ``pan`` the camera sits on a pan joint (book Fig. 9.4): its frame is the body frame moved to
the mount's ``xyz`` (the pan axis, L1 ahead of Q), turned about the vertical by the robot state
named ``joint`` (e.g. psi of ``diff_drive_pan``), moved ``arm_m`` (L2) along the turned x axis,
then turned by the mount's ``rpy_deg``.

Readings (``value``, with ``valid`` False when the feature is not seen or the frame is missed):

- ``blobs``: (N, 2) centroids (u, v) px, NaN rows for colours not found (valid if all found);
- ``bearings``: (N,) f = l_f y / x (9.17) of the blobs' rays, l_f = ``l_f``;
- ``ground_line``: [rho, theta] (9.81: rho = mu x distance, mu = 1 / h; theta rad);
- ``square_corners``: [x_1..x_4, y_1..y_4] px in the virtual view (x right, y down from its
  centre); ``extra['view']`` the view's pan, tilt (rad) and focal length (px) used for this
  frame; the view is then re-centred on the square for the next frame.  With ``window: true``
  (the default) only the rectangle of the omnidirectional image that the view samples is
  rendered (:mod:`.window`); the view image is the same as from the whole image;
- ``line_conic``: [h3, h4, y_c, phi] (13.7.3): the normalised conic coefficients, the signed
  lateral position (m) of the viewpoint relative to the line and the heading relative to it
  (rad), for a line ``line_depth_m`` below the viewpoint;
- ``leader_pattern``: [l, varphi, phi] (9.59)-(9.61) of four marks of a square of side ``side_m``
  (colours lower left, lower right, upper right, upper left as seen from the camera): the
  distance (m) of the square's centre, its bearing (rad, tg varphi = x_0 / z_0 with x to the
  image's right) and the square's relative orientation (rad);
- ``floor_edge``: [d, beta] (9.5.2): the perpendicular distance (m) of a straight wall's base
  found by a Sobel gradient along the azimuths of ``sector_deg``, and the heading relative to
  the wall (rad), on a floor ``floor_depth_m`` below the viewpoint.
"""
from __future__ import annotations

from typing import Literal, Optional

import numpy as np
from pydantic import Field, model_validator

from ..config import Finite, NonNegFloat, PositiveFloat, Probability, StrictModel, deg
from ..errors import WmrSenseError
from ..geometry import rot_z
from ..sensors.base import register_sensor
from ..sensors.cameras.render import Renderer
from ..sensors.cameras.sensor import OmniCameraSensor, OmniSpec, PinholeCameraSensor, PinholeSpec
from . import features as F
from .readout import PixelNoise
from .window import CameraWindow, window_size

Color = tuple[Probability, Probability, Probability]


class ViewSpec(StrictModel):
    width: int = Field(96, ge=8, le=2048)
    height: int = Field(72, ge=8, le=2048)
    focal_px: PositiveFloat = 90.0
    pan_deg: Finite = 0.0
    tilt_deg: float = Field(0.0, ge=-89.0, le=89.0)


class FeatureSpec(StrictModel):
    kind: Literal["blobs", "bearings", "ground_line", "square_corners", "line_conic", "floor_edge",
                  "leader_pattern"]
    colors: list[Color] = Field(default_factory=list)
    color_tolerance: float = Field(0.06, gt=0.0, le=1.0)
    min_pixels: int = Field(3, ge=1)
    l_f: PositiveFloat = 1.0                     # bearings: the focal length of f = l_f y / x
    view: Optional[ViewSpec] = None              # square_corners
    window: bool = True                          # square_corners: render only the part of the image the view reads
    line_depth_m: Optional[PositiveFloat] = None  # line_conic: the line's depth below the viewpoint
    floor_depth_m: Optional[PositiveFloat] = None  # floor_edge: the floor's depth below the viewpoint
    sector_deg: tuple[Finite, Finite] = (-130.0, -50.0)   # floor_edge: azimuths searched (sensor frame)
    sector_step_deg: float = Field(2.0, gt=0.0, le=30.0)
    edge_threshold: PositiveFloat = 40.0         # floor_edge: Sobel magnitude (grey levels / px)
    side_m: Optional[PositiveFloat] = None       # leader_pattern: the square's side L

    @model_validator(mode="after")
    def _fits_kind(self):
        need = {"ground_line": 1, "line_conic": 1, "square_corners": 4, "floor_edge": 0, "leader_pattern": 4}
        n = need.get(self.kind)
        if n is not None and len(self.colors) != n:
            raise ValueError(f"features of kind {self.kind} take {n} colour(s), not {len(self.colors)}")
        if n is None and not self.colors:
            raise ValueError(f"features of kind {self.kind} need 'colors'")
        if self.kind == "leader_pattern" and self.side_m is None:
            raise ValueError("leader_pattern needs side_m (the side of the marks' square)")
        if self.kind == "floor_edge" and self.floor_depth_m is None:
            raise ValueError("floor_edge needs floor_depth_m (the floor's depth below the viewpoint)")
        if self.kind == "square_corners" and self.view is None:
            raise ValueError("square_corners needs a 'view' (the virtual perspective camera)")
        if self.kind == "line_conic" and self.line_depth_m is None:
            raise ValueError("line_conic needs line_depth_m (the line's depth below the viewpoint)")
        return self


class PanSpec(StrictModel):
    """A camera on a pan joint: the robot state that holds the pan angle and the arm from the
    pan axis to the camera's centre (book Fig. 9.4: L2)."""

    joint: str = Field("psi", min_length=1)
    arm_m: NonNegFloat = 0.0


OMNI_ONLY = ("square_corners", "line_conic", "floor_edge")
PINHOLE_ONLY = ("ground_line", "leader_pattern")


class FeatureFields(StrictModel):
    """What a feature camera's file adds to a camera file (and the check that the feature
    fits the camera)."""

    rate_hz: PositiveFloat = 30.0
    features: FeatureSpec
    noise: PixelNoise = PixelNoise()
    pan: Optional[PanSpec] = None

    @model_validator(mode="after")
    def _fits(self):
        omni = self.type == "omni_feature_camera"
        if self.features.kind in (PINHOLE_ONLY if omni else OMNI_ONLY):
            other = "pinhole_feature_camera" if omni else "omni_feature_camera"
            raise ValueError(f"features of kind {self.features.kind} need the camera type {other}")
        if "bearings" in self.model_fields_set:
            raise ValueError("a feature camera takes no 'bearings': its reading is the image feature "
                             "('features', 'noise')")
        return self


class PinholeFeatureSpec(FeatureFields, PinholeSpec):
    type: Literal["pinhole_feature_camera"] = "pinhole_feature_camera"


class OmniFeatureSpec(FeatureFields, OmniSpec):
    type: Literal["omni_feature_camera"] = "omni_feature_camera"


class FeatureReading:
    """What a feature camera adds to a camera sensor: its reading is the image feature (so it
    has no bearing model for estimators); rendering, mounts and frame recording are the camera's."""

    unit = "image feature"

    def __init__(self, name, spec, mount=None, failures=None):
        super().__init__(name, spec, mount, failures)
        self.view = self._initial_view()
        self._window = None
        if self.view is not None and spec.features.window:
            self._window = CameraWindow(self.camera, *window_size(self.camera, self.view))
            self._window_renderer = Renderer(self._window, spec.shading, spec.supersample, spec.tile_rays,
                                             cache_rays=0)
        self.frames = 0
        self.render_time_s = 0.0       # wall time spent rendering (benchmarks)

    def _initial_view(self) -> Optional[F.VirtualView]:
        v = self.spec.features.view
        return None if v is None else F.VirtualView(v.width, v.height, v.focal_px, deg(v.pan_deg), deg(v.tilt_deg))

    def reset(self, rng) -> None:
        self.view = self._initial_view()
        self.frames = 0
        self.render_time_s = 0.0

    def measurement_model(self, world=None):
        return None

    def sensor_tf(self, truth) -> np.ndarray:
        """The camera frame in the world; with ``pan``, turned by the robot's pan joint."""
        pan = self.spec.pan
        if pan is None:
            return super().sensor_tf(truth)
        names = () if truth.robot is None else truth.robot.state_names
        if pan.joint not in names:
            raise WmrSenseError(f"sensor {self.name}: pan joint '{pan.joint}' is not a state of the robot "
                                f"(states: {', '.join(names) or 'unknown'})")
        m = self.mount_tf
        joint = np.eye(4)
        joint[:3, :3] = rot_z(float(truth.state[names.index(pan.joint)]))
        joint[:3, 3] = m[:3, 3] + joint[:3, 0] * pan.arm_m
        rot = np.eye(4)
        rot[:3, :3] = m[:3, :3]
        return truth.body_tf() @ joint @ rot

    def _view_image(self, truth, world) -> np.ndarray:
        """The virtual view of this frame, from the whole omnidirectional image or (``window``)
        from only the window of it the view reads."""
        un = self.view.unwarper(self.camera)
        if self._window is None:
            return un(self.render(truth, world).image)
        self._window.place(un.map_x, un.map_y)
        part = self._window_renderer.render(world, self.sensor_tf(truth)).image
        return self._window.remap(part, un.map_x, un.map_y)

    def _measure(self, truth, world, rng):
        import time

        fs, noise = self.spec.features, self.spec.noise
        self._world = world
        t0 = time.perf_counter()
        if fs.kind == "square_corners":
            persp = self._view_image(truth, world)
            res = None
        else:
            res = self.render(truth, world)
        self.render_time_s += time.perf_counter() - t0
        self.frames += 1
        missed = noise.missed(rng)
        kind = fs.kind
        extra: dict = {}
        if kind in ("blobs", "bearings"):
            uv = noise.perturb(F.blob_centroids(res.image, fs.colors, res.valid, fs.color_tolerance, fs.min_pixels), rng)
            value = uv if kind == "blobs" else F.bearing_features(self.camera, uv, fs.l_f)
            ok = bool(np.isfinite(value).all())
        elif kind == "square_corners":
            view = self.view
            extra["view"] = {"pan": view.pan, "tilt": view.tilt, "focal_px": view.focal_px}
            corners = noise.perturb(F.square_corners(persp, view, fs.colors, fs.color_tolerance, fs.min_pixels),
                                    rng)
            value = F.square_features(corners)
            ok = bool(np.isfinite(value).all())
            if ok:
                view.recentre(corners.mean(axis=0))
        elif kind == "ground_line":
            line = F.ground_line(res.image, self.camera, self.mount_tf, fs.colors[0], res.valid,
                                 fs.color_tolerance, fs.min_pixels, self._jitter(rng))
            value = np.array([line.rho, line.theta]) if line else np.full(2, np.nan)
            ok = line is not None
        elif kind == "leader_pattern":
            uv = noise.perturb(F.blob_centroids(res.image, fs.colors, res.valid, fs.color_tolerance, fs.min_pixels), rng)
            ok = bool(np.isfinite(uv).all())
            value = np.full(3, np.nan)
            if ok:
                cam = self.camera
                pose = F.leader_pattern(np.stack([(uv[:, 0] - cam.cx) / cam.fx, (uv[:, 1] - cam.cy) / cam.fy], axis=1),
                                        fs.side_m)
                value = np.array([pose.l, pose.varphi, pose.phi])
        elif kind == "floor_edge":
            az = np.radians(np.arange(fs.sector_deg[0], fs.sector_deg[1] + 1e-9, fs.sector_step_deg))
            uv = noise.perturb(F.floor_edge_pixels(res.image, self.camera, az, fs.edge_threshold), rng)
            wall = F.wall_from_points(F.floor_points(self.camera, uv, fs.floor_depth_m))
            value = np.array([wall.d, wall.beta]) if wall else np.full(2, np.nan)
            ok = wall is not None
        else:
            conic = F.line_conic(res.image, self.camera, fs.colors[0], res.valid, fs.color_tolerance,
                                 fs.min_pixels, self._jitter(rng))
            if conic is None:
                value, ok = np.full(4, np.nan), False
            else:
                y_c, phi = F.line_pose_below(conic.normal, fs.line_depth_m)
                value, ok = np.array([conic.h3, conic.h4, y_c, phi]), True
        if missed:
            value, ok = np.full(np.shape(value), np.nan), False
            extra["missed"] = True
        return value, ok, extra

    def _jitter(self, rng):
        """Pixel noise on the points a line is fitted to (drawn per pixel)."""
        noise = self.spec.noise
        return lambda uv: noise.perturb(uv, rng)


@register_sensor
class PinholeFeatureCamera(FeatureReading, PinholeCameraSensor):
    type_name = "pinhole_feature_camera"
    spec_model = PinholeFeatureSpec


@register_sensor
class OmniFeatureCamera(FeatureReading, OmniCameraSensor):
    type_name = "omni_feature_camera"
    spec_model = OmniFeatureSpec
