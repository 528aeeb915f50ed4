"""C21: Lyapunov-robust tracking (Sec 7.6, Zhang et al.): computed torque on a point of the dynamic
diff drive plus a robustifying term against a bounded unknown force (T3's push)."""
from __future__ import annotations

from typing import Literal, Optional

import numpy as np
from scipy.linalg import solve_continuous_lyapunov

from ..config import NonNegFloat, PositiveFloat
from ..errors import ConfigError
from ..geometry import rot2
from .base import Controller, ControllerSpec, register_controller
from .common import TorqueModel, measured_velocity
from .point_linearization import point_ahead


class RobustSpec(ControllerSpec):
    type: Literal["lyapunov_robust"]
    c_m: float = 0.2                   # tracked point C ahead of Q (c != 0) makes (7.101) fully actuated
    K1: PositiveFloat = 0.96           # (7.109) v^ = -K e, K = [K1 I, K2 I]  (T3: 0.16 nominal, 0.96 robust)
    K2: PositiveFloat = 0.96
    rho_m_s2: NonNegFloat = 0.0        # rho-bar of (7.112): bound on the unknown acceleration; 0 = nominal
    smoothing: NonNegFloat = 0.01      # delta of sigma = z/(|z| + delta) (L6995); 0 = the pure unit vector
    model_mass_kg: Optional[PositiveFloat] = None
    model_inertia_kg_m2: Optional[PositiveFloat] = None


@register_controller
class LyapunovRobust(Controller):
    """z1 = point C = Q + c (cos phi, sin phi), z2 = z1'.  Then (7.101) z2' = R(phi)[u + delta]
    with u = (v', c omega') and the known delta = (-c omega^2, v omega) (the point's centripetal
    terms).  (7.104): u = R^-1(phi)[z2d' + w] - delta; e = (z1 - z1d, z2 - z2d), e' = A e + B w (7.105);
    w = -K e (7.109) + w_r, w_r = -rho B^T P e / (|B^T P e| + delta) (7.112 with the smoothing of
    L6995), P from A_c^T P + P A_c = -I (7.111), A_c = A - B K.  Then V = e^T P e decreases while
    the unknown acceleration stays below rho.  Drive: ``diff_drive_dynamic``.
    """

    type_name = "lyapunov_robust"
    spec_model = RobustSpec
    drives = ("diff_drive_dynamic",)

    def __init__(self, spec, robot, file="<inline>"):
        super().__init__(spec, robot, file)
        if spec.c_m == 0.0:
            raise ConfigError(file, "controller.c_m", "point C must be off the axle (c != 0)")
        self.model = TorqueModel(robot, spec.model_mass_kg, spec.model_inertia_kg_m2)
        I2 = np.eye(2)
        self.A = np.block([[np.zeros((2, 2)), I2], [np.zeros((2, 2)), np.zeros((2, 2))]])
        self.B = np.vstack([np.zeros((2, 2)), I2])
        self.K = np.hstack([spec.K1 * I2, spec.K2 * I2])
        Ac = self.A - self.B @ self.K
        self.P = solve_continuous_lyapunov(Ac.T, -np.eye(4))

    def tracked_point(self, state):
        return point_ahead(state, self.spec.c_m)

    @property
    def tracked_point_label(self) -> str:
        return f"C, {self.spec.c_m:g} m ahead"

    def error(self, belief, reference, t):
        c, pose = self.spec.c_m, belief.pose
        v, w = measured_velocity(belief)
        R = rot2(pose[2])
        z1 = point_ahead(pose, c)
        z2 = R @ np.array([v, c * w])
        ref = reference.sample(t)
        return np.concatenate([z1 - ref.pose[:2], z2 - ref.dp]), ref, R, v, w

    def command(self, belief, reference, t):
        s = self.spec
        e, ref, R, v, w = self.error(belief, reference, t)
        ctl = -self.K @ e
        if s.rho_m_s2 > 0.0:
            z = self.B.T @ self.P @ e
            ctl = ctl - s.rho_m_s2 * z / (np.linalg.norm(z) + s.smoothing) if np.any(z) else ctl
        u = R.T @ (ref.ddp + ctl) - np.array([-s.c_m * w * w, v * w])
        return self.model.input_for(np.array([u[0], u[1] / s.c_m]), belief)
