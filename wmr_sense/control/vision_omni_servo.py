"""Omnidirectional visual servoing on a virtual perspective view (book 9.9.3 and 13.7.3,
Okamoto and Grassi; vision.md §3.13).

The feature camera re-centres a virtual pan/tilt view of the omnidirectional image on a square
target each frame and reports its four corners f = [x_1..x_4, y_1..y_4] (px, x right, y down)
with the view it used.  The law is the image-based resolved rate (9.34) or its PD variant
(13.7.3),

    r_c' = J^+ [K_p e + K_d e'],   e = f_T,d - f,   f_T,d = [-eta, eta, eta, -eta, eta, eta, -eta, -eta]

with J the stack of four (9.15) blocks at the depth ``z_m`` (the book puts z = 1 "without losing
convergence"), restricted to planar motion: the camera twist (v_x^c, v_z^c, omega_y^c) in the
view frame (y down), with the moving-camera sign (a static target).  A synchro-drive's chassis does
not turn (the book's u = [v, steer]), so the rotation omega_y^c is left to the virtual pan, which
the tracker re-centres on the target every frame; the translation (v_x^c, v_z^c) is turned into
the body frame through the view's pan and drives a holonomic base with omega = 0.  (With a
translation-only Jacobian the law would only centre the square - which the pan already does -
and never correct an oblique view: the omega_y column's x y / l_f terms see the unequal heights of
the square's left and right sides.)
"""
from __future__ import annotations

import numpy as np

from ..config import NonNegFloat, PositiveFloat
from ..vision import ibvs
from ..vision.features import square_target
from ..vision.jacobians import stacked_point_jacobian
from .base import register_controller
from .vision_base import VisionController, VisionControllerSpec


class OmniServoSpec(VisionControllerSpec):
    eta_px: PositiveFloat = 12.0        # half side of the desired square in the view (px)
    Kp: PositiveFloat = 0.8
    Kd: NonNegFloat = 0.0
    z_m: PositiveFloat = 1.0
    max_speed_m_s: PositiveFloat = 0.4


@register_controller
class OmniVisualServo(VisionController):
    type_name = "omni_visual_servo"
    spec_model = OmniServoSpec
    drives = ("omni3", "mecanum")

    def reset(self) -> None:
        super().reset()
        self.law = ibvs.PDImageLaw(self.spec.Kp, self.spec.Kd)
        self.f_d = square_target(self.spec.eta_px)

    def command_from(self, value, frame, belief, t):
        view = frame.extra["view"]
        fpx = view["focal_px"]
        pts = np.stack([value[:4], value[4:]], axis=1) / fpx             # normalised (l_f = 1)
        Jb = stacked_point_jacobian(pts, self.spec.z_m, 1.0)             # rows x1, y1, x2, y2, ...
        order = np.r_[np.arange(0, 8, 2), np.arange(1, 8, 2)]           # -> x1..x4, y1..y4
        L = ibvs.interaction_matrix(Jb[order][:, [0, 2, 4]], ibvs.Convention.MOVING_CAMERA)
        vx_c, vz_c, _ = self.law(L, value / fpx, self.f_d / fpx, frame.time_s)
        pan, tilt = view["pan"], view["tilt"]
        ex = np.array([np.sin(pan), -np.cos(pan)])                      # view x (right), horizontal part
        n = np.array([np.cos(pan), np.sin(pan)]) * np.cos(tilt)          # view axis, horizontal part
        v = vx_c * ex + vz_c * n
        speed = np.hypot(*v)
        if speed > self.spec.max_speed_m_s:
            v *= self.spec.max_speed_m_s / speed
        return np.array([v[0], v[1], 0.0])
