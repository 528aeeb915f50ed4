"""A camera fixed in the world, looking down at the robot from the ceiling (book 9.10,
Fig. 9.30, Example 9.7; vision.md §3.15).

The image plane is parallel to the floor.  The camera's model is the book's (9.135a)::

    x_Q,im = Lambda R(phi_0) (x_Q - c_w) + c_im,   R(phi_0) = [[cos, sin], [-sin, cos]] (9.136)

with Lambda = diag(lambda_1, lambda_2) the scale of the vision system (focal length over depth
times the pixel scale; ``scale`` = lambda_1 = lambda_2 here), c_w the point of the floor on the
optical axis, c_im its image and phi_0 the angle of the image's x axis from the world's x axis.
The reading is f = [x_Q,im, y_Q,im, phi] (9.137b): the image of the robot's reference point Q and
its heading (the book measures phi in the image, f_3 = phi).  The camera does not move with the
robot: the ``mount`` of a scenario's sensor entry is not used.

The image point is projected with (9.135a), not found in a rendered image (a robot body of one
colour would give the position but not the heading f_3 = phi that the law reads); pixel noise
(``noise_std``, image units, and ``heading_noise_deg``) and the field of view (``half_size``,
image units about c_im: outside it the reading is invalid) model the vision system.
"""
from __future__ import annotations

from typing import Literal

import numpy as np

from ..config import Finite, NonNegFloat, PositiveFloat, deg
from ..geometry import wrap_angle
from ..sensors.base import Sensor, SensorSpec, register_sensor


class CeilingCameraSpec(SensorSpec):
    type: Literal["ceiling_camera"] = "ceiling_camera"
    rate_hz: PositiveFloat = 100.0
    scale: PositiveFloat = 1.0                     # lambda (image units per metre; Table 13.5: 1)
    phi0_deg: Finite = -90.0                       # phi_0 (Table 13.5: -pi/2)
    center_world: tuple[Finite, Finite] = (0.0, 0.0)   # c_w (m)
    center_image: tuple[Finite, Finite] = (0.0, 0.0)   # c_im (image units)
    half_size: PositiveFloat = 1.0e3               # the field of view: |x_im - c_im| and |y_im - c_im| below it
    noise_std: NonNegFloat = 0.0                   # on each image coordinate (image units)
    heading_noise_deg: NonNegFloat = 0.0


def image_rotation(phi0: float) -> np.ndarray:
    """R(phi_0) of (9.136)."""
    c, s = np.cos(phi0), np.sin(phi0)
    return np.array([[c, s], [-s, c]])


def ceiling_image(pose, scale: float, phi0: float, c_w, c_im) -> np.ndarray:
    """f = [x_Q,im, y_Q,im, phi] of (9.135a), (9.137b) for the pose (x, y, phi)."""
    pose = np.asarray(pose, dtype=float)
    xy = scale * image_rotation(phi0) @ (pose[:2] - np.asarray(c_w, dtype=float)) + np.asarray(c_im, dtype=float)
    return np.array([xy[0], xy[1], pose[2]])


@register_sensor
class CeilingCamera(Sensor):
    type_name = "ceiling_camera"
    spec_model = CeilingCameraSpec
    unit = "image units, rad"

    def image_of(self, pose) -> np.ndarray:
        s = self.spec
        return ceiling_image(pose, s.scale, deg(s.phi0_deg), s.center_world, s.center_image)

    def _measure(self, truth, world, rng):
        s = self.spec
        f = self.image_of(truth.state[:3])
        noise = rng.standard_normal(3) * np.array([s.noise_std, s.noise_std, deg(s.heading_noise_deg)])
        f = f + noise
        f[2] = float(wrap_angle(f[2]))
        inside = bool(np.all(np.abs(f[:2] - np.asarray(s.center_image)) <= s.half_size))
        return (f if inside else np.full(3, np.nan)), inside, {}
