"""C2: dynamic backstepping extension of the Lyapunov tracker C1 (book Sec 5.4.2, Fig 5.11)."""
from __future__ import annotations

from typing import Literal, Optional

import numpy as np

from ..config import PositiveFloat
from .base import Controller, register_controller
from .common import TorqueModel, measured_velocity
from .lyapunov import LyapunovSpec, c1_law, c1_law_rate, robot_frame_error


class BacksteppingSpec(LyapunovSpec):
    type: Literal["lyapunov_backstepping"]
    K_a: PositiveFloat = 5.0
    K_b: PositiveFloat = 5.0
    model_mass_kg: Optional[PositiveFloat] = None       # default: the plant's (no mismatch)
    model_inertia_kg_m2: Optional[PositiveFloat] = None


@register_controller
class LyapunovBackstepping(Controller):
    """(5.59a-c): tau_a = m v_c' + K_a v~_c,  tau_b = I omega_c' + K_b omega~_c, with
    v~_c = v_c - v, omega~_c = omega_c - omega and (v_c, omega_c) the C1 law (5.57)/(5.58a).

    (5.49a,b) turn (tau_a, tau_b) into wheel torques; the plant's friction C v is compensated
    (zero in the book's model).  With the exact model the velocity errors obey
    v~_c' + (K_a/m) v~_c = 0 and omega~_c' + (K_b/I) omega~_c = 0.  v_c', omega_c' are the exact
    derivatives along (5.53) (:func:`c1_law_rate`).  Drive: ``diff_drive_dynamic``.
    """

    type_name = "lyapunov_backstepping"
    spec_model = BacksteppingSpec
    drives = ("diff_drive_dynamic",)

    def __init__(self, spec, robot, file="<inline>"):
        super().__init__(spec, robot, file)
        self.model = TorqueModel(robot, spec.model_mass_kg, spec.model_inertia_kg_m2)

    def kinematic(self, belief, reference, t):
        """(v_c, omega_c), their derivatives and the measured (v, omega)."""
        s = self.spec
        ky = 1.0 if s.K_y is None else s.K_y
        ref = reference.sample(t)
        err = robot_frame_error(belief.pose, ref.pose)
        vel = np.array(measured_velocity(belief))
        cmd = c1_law(err, *ref.twist, s.K_x, s.K_phi, ky)
        rate = c1_law_rate(err, ref.twist, ref.accel, vel, s.K_x, s.K_phi, ky)
        return cmd, rate, vel

    def command(self, belief, reference, t):
        cmd, rate, vel = self.kinematic(belief, reference, t)
        m = self.model
        accel = rate + np.array([self.spec.K_a / m.m, self.spec.K_b / m.I]) * (cmd - vel)
        return m.input_for(accel, belief)
