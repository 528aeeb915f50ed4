"""C9: dynamic feedback linearization of the diff drive with the output y = Q (Sec 6.3.2,
Yun & Yamamoto, 6.46-6.57).  Static I/O linearization fails: the decoupling matrix (6.46) has
rank 1.  An integrator on the driving channel makes the output's relative degree well defined.

* torque plant (``diff_drive_dynamic``): the compensator state xi = v' (6.49-6.54, an integrator on
  channel 1); with e = (cos phi, sin phi), e_perp = (-sin phi, cos phi),
  y''' = v'' e + v omega' e_perp + 2 v' omega e_perp - v omega^2 e, so
  [v''; omega'] = [e, v e_perp]^-1 (w - 2 xi omega e_perp + v omega^2 e) gives y''' = w (6.55) and
  w = y_d''' + K2 (y_d'' - y'') + K1 (y_d' - y') + K0 (y_d - y) (6.56, third-order errors as the
  notes restore), characteristic polynomial lambda^3 + K2 lambda^2 + K1 lambda + K0 (6.57);
* kinematic drive (any unicycle-commanded model): the notes' derived second-order version,
  xi = v with xi' = a, [a; omega] = [e, xi e_perp]^-1 u, u = y_d'' + K1 (y_d' - y') + K0 (y_d - y).
Both are singular at v = 0; the compensator speed is kept at least ``min_speed_m_s`` in magnitude.
"""
from __future__ import annotations

from typing import Literal, Optional

import numpy as np

from ..config import PositiveFloat
from ..errors import ConfigError
from .base import Controller, ControllerSpec, register_controller
from .common import TorqueModel, measured_velocity


class DynamicLinearizationSpec(ControllerSpec):
    type: Literal["dynamic_linearization"]
    K0: PositiveFloat = 8.0
    K1: PositiveFloat = 12.0
    K2: PositiveFloat = 6.0           # used on the torque plant only (third-order errors)
    min_speed_m_s: PositiveFloat = 0.05
    model_mass_kg: Optional[PositiveFloat] = None
    model_inertia_kg_m2: Optional[PositiveFloat] = None


@register_controller
class DynamicLinearization(Controller):
    """See the module docstring; the compensator state starts from the reference's speed
    (kinematic) or acceleration (torque plant)."""

    type_name = "dynamic_linearization"
    spec_model = DynamicLinearizationSpec
    torque_capable = True

    def __init__(self, spec, robot, file="<inline>"):
        super().__init__(spec, robot, file)
        self.torque = robot.has_reduced_dynamics
        if self.torque and not spec.K2 * spec.K1 > spec.K0:
            raise ConfigError(file, "controller.K0", "(6.57) is not Hurwitz: needs K2 K1 > K0")
        self.model = TorqueModel(robot, spec.model_mass_kg, spec.model_inertia_kg_m2) if self.torque else None
        self.reset()

    def reset(self) -> None:
        self.xi: Optional[float] = None
        self.t_prev = 0.0
        self.rate = 0.0

    def _advance(self, t: float, initial: float) -> float:
        """The compensator integrator xi' = rate over the last controller period."""
        self.xi = initial if self.xi is None else self.xi + (t - self.t_prev) * self.rate
        self.t_prev = t
        return self.xi

    def command(self, belief, reference, t):
        s, ref, pose = self.spec, reference.sample(t), belief.pose
        e = np.array([np.cos(pose[2]), np.sin(pose[2])])
        ep = np.array([-e[1], e[0]])
        if not self.torque:
            xi = self._advance(t, float(np.hypot(*ref.dp)))
            v = xi if abs(xi) >= s.min_speed_m_s else np.copysign(s.min_speed_m_s, xi)
            u = ref.ddp + s.K1 * (ref.dp - v * e) + s.K0 * (ref.pose[:2] - pose[:2])
            a, w = np.linalg.solve(np.column_stack([e, v * ep]), u)
            self.rate = float(a)
            return self.robot.twist_to_input(v, w, state=belief.state)
        v, w = measured_velocity(belief)
        xi = self._advance(t, float(ref.accel[0]))
        vs = v if abs(v) >= s.min_speed_m_s else np.copysign(s.min_speed_m_s, v)
        dy = v * e
        ddy = xi * e + v * w * ep
        cmd = ref.dddp + s.K2 * (ref.ddp - ddy) + s.K1 * (ref.dp - dy) + s.K0 * (ref.pose[:2] - pose[:2])
        jerk, dw = np.linalg.solve(np.column_stack([e, vs * ep]), cmd - 2.0 * xi * w * ep + v * w * w * e)
        self.rate = float(jerk)
        return self.model.input_for(np.array([xi, dw]), belief)
