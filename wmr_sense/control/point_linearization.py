"""C3: off-axis point linearization of the diff drive (Sec 5.5, 5.60-5.65) with the
computed-torque stage (5.69-5.71, corrected) when the plant has dynamics."""
from __future__ import annotations

from typing import Literal, Optional

import numpy as np

from ..config import PositiveFloat
from ..errors import ConfigError
from .base import Controller, ControllerSpec, register_controller
from .common import TorqueModel, measured_velocity


class PointLinearizationSpec(ControllerSpec):
    type: Literal["point_linearization"]
    c_m: float = 0.2                 # distance of point C ahead of Q (c != 0; negative: behind)
    K_x: PositiveFloat = 1.0
    K_y: PositiveFloat = 1.0
    K_v: PositiveFloat = 10.0        # (5.70) K = diag(K_v, K_omega) of the torque stage
    K_omega: PositiveFloat = 10.0
    model_mass_kg: Optional[PositiveFloat] = None
    model_inertia_kg_m2: Optional[PositiveFloat] = None


def point_ahead(pose, c: float) -> np.ndarray:
    """Point C at distance c ahead of Q on the body x axis."""
    return np.array([pose[0] + c * np.cos(pose[2]), pose[1] + c * np.sin(pose[2])])


def point_velocity(pose, v: float, omega: float, c: float) -> np.ndarray:
    """(5.60b, corrected first line): x_C' = v cos phi - c omega sin phi, y_C' = v sin phi + c omega cos phi."""
    ph = pose[2]
    return np.array([v * np.cos(ph) - c * omega * np.sin(ph), v * np.sin(ph) + c * omega * np.cos(ph)])


def decoupling_inverse(phi: float, c: float) -> np.ndarray:
    """(5.61): [v; omega] = [[cos, sin], [-sin/c, cos/c]] [u_v; u_phi]."""
    cp, sp = np.cos(phi), np.sin(phi)
    return np.array([[cp, sp], [-sp / c, cp / c]])


@register_controller
class PointLinearization(Controller):
    """(5.63)-(5.65): u = p_d' + diag(K_x, K_y)(p_d - p_C), [v; omega] = R^-1(c, phi) u, so the
    point-C error obeys x~' + K_x x~ = 0, y~' + K_y y~ = 0 (the heading is internal dynamics).
    The reference trajectory is the path of point C.

    On a torque plant (``diff_drive_dynamic``) the corrected (5.71) follows:
    tau = E^-1 (D (K v~ + v_d') + C v), v~ = v_d - v, with v_d = (v, omega) of (5.65) and v_d'
    its exact derivative (the book prints E^-1 (D K v~ + v_d' + C v)).
    """

    type_name = "point_linearization"
    spec_model = PointLinearizationSpec
    torque_capable = True

    def __init__(self, spec, robot, file="<inline>"):
        super().__init__(spec, robot, file)
        if spec.c_m == 0.0:
            raise ConfigError(file, "controller.c_m", "point C must be off the axle (c != 0), else (5.61) is singular")
        self.model = (TorqueModel(robot, spec.model_mass_kg, spec.model_inertia_kg_m2)
                      if robot.has_reduced_dynamics else None)

    def kinematic(self, belief, reference, t):
        """(5.65) command (v, omega) and, on a torque plant, its exact derivative and (v, omega)."""
        s, ref, pose = self.spec, reference.sample(t), belief.pose
        K = np.array([s.K_x, s.K_y])
        u = ref.dp + K * (ref.pose[:2] - point_ahead(pose, s.c_m))
        Minv = decoupling_inverse(pose[2], s.c_m)
        if self.model is None:
            return Minv @ u, None, None
        vel = np.array(measured_velocity(belief))
        du = ref.ddp + K * (ref.dp - point_velocity(pose, vel[0], vel[1], s.c_m))
        ph, c = pose[2], s.c_m
        dMinv = np.array([[-np.sin(ph), np.cos(ph)], [-np.cos(ph) / c, -np.sin(ph) / c]]) * vel[1]
        return Minv @ u, dMinv @ u + Minv @ du, vel

    def tracked_point(self, state):
        return point_ahead(state, self.spec.c_m)

    @property
    def tracked_point_label(self) -> str:
        return f"C, {self.spec.c_m:g} m ahead"

    def command(self, belief, reference, t):
        cmd, rate, vel = self.kinematic(belief, reference, t)
        if self.model is None:
            return self.robot.twist_to_input(cmd[0], cmd[1], state=belief.state)
        gains = np.array([self.spec.K_v, self.spec.K_omega])
        return self.model.input_for(gains * (cmd - vel) + rate, belief)
