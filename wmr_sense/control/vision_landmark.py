"""Keeping a landmark in the field of view while regulating the pose (book 9.6, Gans and
Hutchinson; vision.md §3.9).

A point landmark (the frame's origin, at ``landmark_xy`` in the world) must stay inside the
camera's field of view -psi~ < psi < psi~ (book N5: psi~ = pi/6), psi the landmark's bearing from
the optical axis (= the robot's x axis).  The pointing condition (9.68) is phi + psi = pi + theta
in the polar coordinates (rho, theta) of the robot about the landmark.  The polar model is
rho' = cos(phi - theta) v, theta' = sin(phi - theta) v / rho (the book prints sin(theta - phi),
which contradicts its own (9.70a, b); the derivative of atan2(y, x) gives this sign).  On an image
edge psi = e psi~ (e = +1 left, -1 right), phi - theta = pi - psi and (9.70a, b) read

    rho' = -cos(psi~) v,   theta' = e sin(psi~) v / rho,   phi' = theta'

(the T-curves (9.69)), so moving backward (v < 0) on the edge e = -s or forward on the edge e = s
changes theta with the sign s = sign(theta_d - theta) while rho grows or shrinks.  The switching
scheme (9.70c, Steps 1-5):

- *turn*: rotate until the landmark sits on the edge of the phase (inside it by ``edge_margin``);
- *out*: follow the T-curve with rho increasing (f_0) until rho = rho_max (H_1);
- *in*: the other T-curve, rho decreasing (f_H1), until rho = rho_min (H_2), then *out* again;
- *radial*: on theta = theta_d (H_3) turn to psi = 0 and drive rho to rho_d (f_H3: rho' = -k (rho - rho_d));
- *align*: turn to phi_d (g_2).

On an edge the steering keeps the image point there: omega = theta'_ff + k_psi (psi - e psi~_m),
so that psi' = -k_psi (psi - e psi~_m), with psi from the image (the landmark's blob) and rho,
theta from the belief (the book's homography-based estimate; here the estimator's pose, or the
truth with ``feedback: truth``).  Without the landmark in the frame, psi is predicted from the
belief.  The reading is a ``bearings`` feature f = l_f y / x with l_f = 1, so psi = atan(f).
"""
from __future__ import annotations

import numpy as np
from pydantic import Field

from ..config import Finite, PositiveFloat
from ..geometry import wrap_angle
from .base import register_controller
from .vision_base import VisionController, VisionControllerSpec


class LandmarkFovSpec(VisionControllerSpec):
    landmark_xy: tuple[Finite, Finite]
    frame_yaw_deg: Finite = 0.0               # the landmark frame's x axis in the world
    fov_half_deg: float = Field(30.0, gt=0.0, lt=90.0)    # psi~ (N5: pi/6)
    edge_margin: float = Field(0.8, gt=0.0, lt=1.0)        # the edge tracked: margin x psi~
    rho_min_m: PositiveFloat = 1.0
    rho_max_m: PositiveFloat = 3.0
    rho_d_m: PositiveFloat = 1.2
    theta_d_deg: Finite = 180.0
    phi_d_deg: Finite = 0.0
    speed_m_s: PositiveFloat = 0.25           # v~
    k_rho: PositiveFloat = 0.5
    k_psi: PositiveFloat = 3.0
    k_phi: PositiveFloat = 1.5
    max_frame_age_s: float = Field(1.0e9, gt=0.0)   # frames are optional here: psi falls back on the belief


@register_controller
class LandmarkFovSwitching(VisionController):
    type_name = "landmark_fov_switching"
    spec_model = LandmarkFovSpec
    drives = ("diff_drive",)

    def reset(self) -> None:
        super().reset()
        self.phase = "turn"
        self.after_turn = "out"
        self.phases: list[tuple[float, str]] = []

    # ------------------------------------------------------------------ state
    def polar(self, belief) -> tuple[float, float, float]:
        """(rho, theta, phi) of the robot in the landmark frame."""
        sp = self.spec
        c, s = np.cos(np.radians(sp.frame_yaw_deg)), np.sin(np.radians(sp.frame_yaw_deg))
        dx, dy = belief.state[0] - sp.landmark_xy[0], belief.state[1] - sp.landmark_xy[1]
        x, y = c * dx + s * dy, -s * dx + c * dy
        return float(np.hypot(x, y)), float(np.arctan2(y, x)), float(wrap_angle(belief.state[2] - np.radians(sp.frame_yaw_deg)))

    def bearing(self, rho, theta, phi, t) -> float:
        """psi from the latest frame if it is recent and shows the landmark, else (9.68)."""
        f = self.frame
        if f is not None and t - f.time_s <= 0.25:
            value = np.asarray(f.value, dtype=float).ravel()
            if value.size and np.isfinite(value[0]):
                return float(np.arctan(value[0]))
        return float(wrap_angle(np.pi + theta - phi))

    def command(self, belief, reference, t):
        return self.command_from(None, self.frame, belief, t)

    def _set(self, phase: str, t: float) -> None:
        if phase != self.phase:
            self.phase = phase
            self.phases.append((t, phase))

    def command_from(self, value, frame, belief, t):
        sp = self.spec
        rho, theta, phi = self.polar(belief)
        psi = self.bearing(rho, theta, phi, t)
        e_theta = float(wrap_angle(np.radians(sp.theta_d_deg) - theta))
        s = 1.0 if e_theta > 0 else -1.0
        edge = np.radians(sp.fov_half_deg) * sp.edge_margin
        if self.phase in ("turn", "out", "in") and abs(e_theta) < 0.02:
            self._set("radial", t)
        if self.phase == "radial" and abs(rho - sp.rho_d_m) < 0.01 and abs(psi) < 0.02:
            self._set("align", t)
        if self.phase == "out" and rho >= sp.rho_max_m:
            self.after_turn = "in"
            self._set("turn", t)
        elif self.phase == "in" and rho <= sp.rho_min_m:
            self.after_turn = "out"
            self._set("turn", t)
        if self.phase == "turn":
            e = -s if self.after_turn == "out" else s
            if abs(psi - e * edge) < 0.02:
                self._set(self.after_turn, t)
            else:
                return np.array([0.0, -sp.k_psi * (e * edge - psi)])
        if self.phase in ("out", "in"):
            e = -s if self.phase == "out" else s
            v = -sp.speed_m_s if self.phase == "out" else sp.speed_m_s
            theta_rate = np.sin(psi) * v / max(rho, 1e-3)           # (9.70a, b) with psi from the image
            return np.array([v, theta_rate + sp.k_psi * (psi - e * edge)])
        if self.phase == "radial":
            v = sp.k_rho * (rho - sp.rho_d_m)                        # rho' = -v when facing the landmark
            return np.array([v, sp.k_psi * psi])
        return np.array([0.0, sp.k_phi * float(wrap_angle(np.radians(sp.phi_d_deg) - phi))])
