"""Pose stabilization with a pan camera that keeps the target in view (book Sec 9.5.1 on the robot
of Example 9.1, Fig. 9.4; vision.md §3.3, §3.6; numbers N9).

The robot (``diff_drive_pan``) carries a camera on a pan joint psi at L1 ahead of Q, its centre
L2 along the camera axis from the pan axis.  The target S stands at ``target_distance_m`` (d)
along the goal frame's x axis; its three points D, E, F (``marks``, in S) give the 1-D features
f_m = l_f y_m / x_m (9.17).  The state x = (x_Q, y_Q, phi, psi) (9.43) is driven to x_d = 0 (the
goal pose, camera looking at S).

- **Pose from the image** (9.52a)-(9.53): x^ = J_im^-1(x_d) (f - f_d), J_im = J_im^c J_0 of
  (9.21) x (9.24b) with the -L1 sin psi erratum, psi from its own sensor (the belief's psi).
  ``pose_estimate: linear`` is exactly (9.53); ``newton`` (the default) iterates the same
  Jacobian at the current estimate (Gauss-Newton on the full forward model (9.16), (9.17),
  (9.23)), starting from the last frame's estimate, so that the estimate holds far from x_d too.
  ``pose_from: belief`` uses the belief's pose instead (the nonvision part alone).
- **Stabilizer** (9.45)-(9.47), (9.49): the chained form z = F(x') of (9.46a) and the invariant
  manifold law (6.81a) (the ``invariant_manifold`` law, C13, with its singular-set escape);
  v = u2 + z3 u1, omega = u1.
- **Pan** (9.48a), (9.50a): z4 = psi - theta, theta the direction from the pan axis to S relative
  to the body; omega_psi = -k4 z4 + theta', with theta' = G(x') u of (9.50b) written out:
  theta' = (X Y' - Y X') / (X^2 + Y^2) - omega, (X, Y) = pan axis - S, X' = v cos phi -
  L1 omega sin phi, Y' = v sin phi + L1 omega cos phi.  So z4' = -k4 z4.  The book's theta uses
  tg^-1 of Y / X (defined modulo pi); here the quadrant is the one that points the camera at S.
"""
from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field, model_validator

from ..config import Finite, NonNegFloat, PositiveFloat
from ..geometry import wrap_angle
from ..vision import jacobians as J
from .base import register_controller
from .chained import InvariantManifold, InvariantManifoldSpec, unicycle_chain, unicycle_input
from .common import goal_frame_pose, warn_gain
from .vision_base import VisionController, VisionControllerSpec


class PanCameraSpec(VisionControllerSpec):
    type: Literal["pan_camera_stabilization"]
    target_distance_m: PositiveFloat = 2.95                      # d (N9)
    marks: list[tuple[Finite, Finite]] = [(0.0, -0.5), (-0.5, 0.0), (0.0, 0.5)]   # D, E, F in S (m)
    L1_m: NonNegFloat = 0.51                                      # N9
    L2_m: NonNegFloat = 0.11                                      # N9
    l_f: PositiveFloat = 1.0                                      # N9: the features' focal length
    k1: PositiveFloat = 0.5                                       # (6.81a)
    k2: PositiveFloat = 1.5                                       # (6.81a), k2 > 2 k1
    k4: PositiveFloat = 3.0                                       # (9.50a)
    escape_speed_m_s: PositiveFloat = 0.2                         # (6.132), as invariant_manifold
    escape_ratio: PositiveFloat = 5.0
    stop_tolerance: PositiveFloat = 1e-9
    pose_from: Literal["image", "belief"] = "image"
    pose_estimate: Literal["newton", "linear"] = "newton"
    newton_iterations: int = Field(10, ge=1, le=100)

    @model_validator(mode="after")
    def _three_marks(self):
        if len(self.marks) != 3:
            raise ValueError("marks: give the three points D, E, F of the target (in S, m)")
        return self


@register_controller
class PanCameraStabilization(VisionController):
    type_name = "pan_camera_stabilization"
    spec_model = PanCameraSpec
    drives = ("diff_drive_pan",)

    def __init__(self, spec, robot, file="<inline>"):
        super().__init__(spec, robot, file)
        if not spec.k2 > 2.0 * spec.k1:
            warn_gain(self.type_name, "k2 > 2 k1 (6.83)", f"k1 = {spec.k1}, k2 = {spec.k2}")
        im = InvariantManifoldSpec(type="invariant_manifold", rate_hz=spec.rate_hz, k1=spec.k1, k2=spec.k2,
                                   escape_speed_m_s=spec.escape_speed_m_s, escape_ratio=spec.escape_ratio,
                                   stop_tolerance=spec.stop_tolerance)
        self.stabilizer = InvariantManifold(im, robot, file)
        self.marks = np.asarray(spec.marks, dtype=float)
        self.reset()

    def reset(self) -> None:
        super().reset()
        self.pose_hat = None          # the last image-based pose estimate (goal frame)

    # -- the model of Example 9.1 ----------------------------------------------------------
    def features(self, state) -> np.ndarray:
        """f = [f_D, f_E, f_F] of the state (x, y, phi, psi) in the goal frame (9.16, 9.17, 9.23)."""
        s = self.spec
        return J.pan_camera_features(state, self.marks, s.target_distance_m, s.L1_m, s.L2_m, s.l_f)[0]

    def jacobian(self, state) -> np.ndarray:
        s = self.spec
        return J.pan_camera_jacobian(state, self.marks, s.target_distance_m, s.L1_m, s.L2_m, s.l_f)

    def pose_from_image(self, f: np.ndarray, psi: float) -> np.ndarray:
        """(x_Q, y_Q, phi) in the goal frame from the three features and psi: (9.53), or
        Gauss-Newton with the same Jacobian from the last estimate."""
        zero = np.zeros(4)
        if self.spec.pose_estimate == "linear":
            dx = np.linalg.solve(self.jacobian(zero), np.r_[f - self.features(zero), psi])
            return dx[:3]
        x = np.zeros(3) if self.pose_hat is None else self.pose_hat.copy()
        for _ in range(self.spec.newton_iterations):
            state = np.r_[x, psi]
            step = np.linalg.solve(self.jacobian(state)[:3, :3], f - self.features(state))
            x = x + step
            if np.abs(step).max() < 1e-12:
                break
        return x

    def theta(self, pose) -> tuple[float, np.ndarray]:
        """theta of (9.48a) (the direction of S from the pan axis, relative to the body) and the
        vector (X, Y) from S to the pan axis."""
        x, y, phi = pose
        L1 = self.spec.L1_m
        X, Y = x + L1 * np.cos(phi) - self.spec.target_distance_m, y + L1 * np.sin(phi)
        return float(wrap_angle(np.arctan2(-Y, -X) - phi)), np.array([X, Y])

    def theta_rate(self, pose, v: float, omega: float) -> float:
        """theta' = G(x') u (9.50b) along the unicycle's motion."""
        _, (X, Y) = self.theta(pose)
        phi, L1 = pose[2], self.spec.L1_m
        Xd = v * np.cos(phi) - L1 * omega * np.sin(phi)
        Yd = v * np.sin(phi) + L1 * omega * np.cos(phi)
        return float((X * Yd - Y * Xd) / (X * X + Y * Y) - omega)

    # -- the law (9.51) ----------------------------------------------------------------------
    def command_from(self, value, frame, belief, t):
        psi = float(belief.state[3])
        if self.spec.pose_from == "image":
            pose = self.pose_from_image(value, psi)
            self.pose_hat = pose
        else:
            pose = goal_frame_pose(belief.pose, self.goal_pose)
        z = unicycle_chain(pose)
        u1, u2 = self.stabilizer.chained_input(z)
        v, omega = unicycle_input(u1, u2, z[2])
        th, _ = self.theta(pose)
        z4 = float(wrap_angle(psi - th))
        omega_psi = -self.spec.k4 * z4 + self.theta_rate(pose, v, omega)
        return np.array([v, omega, omega_psi])

    def command(self, belief, reference, t):
        self.goal_pose = reference.sample(t).pose     # the goal frame (the book's origin)
        return super().command(belief, reference, t)
