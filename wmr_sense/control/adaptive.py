"""Adaptive tracking of the dynamic diff drive: C17 MRAC (Sec 7.3.1) and C17b adaptive
backstepping (Example 7.1, Pourboghrat & Karlsson), both around the kinematic law C1 (5.57)/(7.73)."""
from __future__ import annotations

from typing import Literal, Optional

import numpy as np
from pydantic import model_validator

from ..config import PositiveFloat
from .base import Controller, ControllerSpec, register_controller
from .common import TorqueModel, measured_velocity
from .lyapunov import c1_law, c1_law_rate, robot_frame_error


def kinematic_law(belief, reference, t, K_x, K_phi, K_y):
    """The C1 law (v_d, omega_d of Ch. 7), its exact rate, the robot-frame error and (v, omega)."""
    ref = reference.sample(t)
    err = robot_frame_error(belief.pose, ref.pose)
    vel = np.array(measured_velocity(belief))
    return (c1_law(err, *ref.twist, K_x, K_phi, K_y), c1_law_rate(err, ref.twist, ref.accel, vel, K_x, K_phi, K_y),
            err, vel)


class MracSpec(ControllerSpec):
    type: Literal["mrac"]
    K_x: PositiveFloat = 5.0          # T1
    K_phi: PositiveFloat = 5.0
    K_y: PositiveFloat = 5.0
    gamma: tuple[PositiveFloat, PositiveFloat, PositiveFloat, PositiveFloat] = (10.0, 10.0, 10.0, 10.0)
    mass0_kg: PositiveFloat = 1.0     # initial m^ (T1: 1 true, 4 wrong)
    inertia0_kg_m2: PositiveFloat = 0.5
    K_a0: PositiveFloat = 10.0        # initial feedback gains, tau_a = m^ v_d' + K_a (v_d - v_c)
    K_b0: PositiveFloat = 5.0
    beta_rv: PositiveFloat = 10.0     # reference models (7.37), (7.38): v_m' = v_d' + beta_rv (v_d - v_m)
    beta_romega: PositiveFloat = 10.0
    adapt: bool = True                # false: the non-adaptive comparison of T1


@register_controller
class Mrac(Controller):
    """C17, (7.35)-(7.41): tau_a = m^ v_d' + K_a (v_d - v_c), tau_b = I^ omega_d' + K_b (omega_d - omega_c)
    with (v_d, omega_d) the C1 law and (v_c, omega_c) the measured velocities.  The closed loop is
    v_c' = beta1 v_d' + beta2 (v_d - v_c), beta1 = m^/m, beta2 = K_a/m (7.36); the reference model
    (7.38) gives v_m, e = v_c - v_m, and the MIT/Lyapunov rules (7.40a,b)
    beta1' = -gamma1 v_d' e, beta2' = -gamma2 (v_d - v_c) e act on the adjustable m^, K_a
    (the unknown 1/m is absorbed into gamma, as it only scales the positive adaptation gain);
    likewise (7.41) for I^, K_b.  V' = -beta_rv e^2.  Drive: ``diff_drive_dynamic``.
    """

    type_name = "mrac"
    spec_model = MracSpec
    drives = ("diff_drive_dynamic",)

    def __init__(self, spec, robot, file="<inline>"):
        super().__init__(spec, robot, file)
        self.model = TorqueModel(robot)
        self.reset()

    def reset(self) -> None:
        s = self.spec
        self.theta = np.array([s.mass0_kg, s.K_a0, s.inertia0_kg_m2, s.K_b0])
        self.vm: Optional[np.ndarray] = None
        self.t_prev = 0.0

    def command(self, belief, reference, t):
        s = self.spec
        vd, dvd, _, vc = kinematic_law(belief, reference, t, s.K_x, s.K_phi, s.K_y)
        if self.vm is None:
            self.vm = vc.copy()
        dt = t - self.t_prev
        self.t_prev = t
        e = vc - self.vm
        if s.adapt and dt > 0:
            g = np.asarray(s.gamma)
            self.theta += dt * np.array([-g[0] * dvd[0] * e[0], -g[1] * (vd[0] - vc[0]) * e[0],
                                         -g[2] * dvd[1] * e[1], -g[3] * (vd[1] - vc[1]) * e[1]])
        self.vm = self.vm + dt * (dvd + np.array([s.beta_rv, s.beta_romega]) * (vd - self.vm))
        m, Ka, I, Kb = self.theta
        tau = np.array([m * dvd[0] + Ka * (vd[0] - vc[0]), I * dvd[1] + Kb * (vd[1] - vc[1])])
        return self.model.generalized_input(tau, belief)


class AdaptiveBacksteppingSpec(ControllerSpec):
    type: Literal["adaptive_backstepping"]
    K1: PositiveFloat = 5.0           # (7.73): v_m = v_d cos e3 + K1 e1, omega_m = omega_d + K2 v_d e2 + K3 sin e3
    K2: PositiveFloat = 5.0
    K3: PositiveFloat = 5.0
    K4: PositiveFloat = 100.0         # T2
    K5: PositiveFloat = 100.0
    gamma1: PositiveFloat = 10.0
    gamma2: PositiveFloat = 10.0
    theta0: tuple[PositiveFloat, PositiveFloat] = (1.0, 1.0)   # initial estimates of |1/beta1|, |1/beta2|
    theta_max: PositiveFloat = 10.0   # projection of the estimates onto [theta_min, theta_max]
    theta_min: PositiveFloat = 0.01
    sign_beta: tuple[Literal[-1, 1], Literal[-1, 1]] = (1, 1)

    @model_validator(mode="after")
    def _bounds(self):
        if not self.theta_min < self.theta_max or not all(self.theta_min <= t <= self.theta_max for t in self.theta0):
            raise ValueError("need theta_min < theta_max and theta0 inside [theta_min, theta_max]")
        return self


@register_controller
class AdaptiveBackstepping(Controller):
    """C17b, Example 7.1 on (7.66): v' = beta1 u1, omega' = beta2 u2, u1 = tau_r + tau_l,
    u2 = tau_r - tau_l, beta1 = 1/(m r), beta2 = k a/(I r) unknown with known signs.
    Kinematic law (7.73); (7.77) corrected: u1 = theta1^ a1, a1 = -K4 v~ + e1 + v_m',
    u2 = theta2^ a2, a2 = -K5 omega~ + (1/K2) sin e3 + omega_m', theta1^' = -gamma1 sgn(beta1) a1 v~,
    theta2^' = -gamma2 sgn(beta2) a2 omega~ (v~ = v - v_m, omega~ = omega - omega_m, v_m' and
    omega_m' the exact rates of (7.73), not the book's v_d', omega_d').  Then
    V0' = -(K1 e1^2 + (K3/K2) sin^2 e3 + K4 v~^2 + K5 omega~^2).  The estimates are projected onto
    [theta_min, theta_max] (a standard robustification, not in the book: with T2's K4 = 100 and a
    start at rest the unprojected theta^ grows by ~10^4 /s and makes a sampled loop stiff; the
    projection keeps V' <= 0 as the true 1/|beta| lies inside).  Drive: ``diff_drive_dynamic``.
    """

    type_name = "adaptive_backstepping"
    spec_model = AdaptiveBacksteppingSpec
    drives = ("diff_drive_dynamic",)

    def __init__(self, spec, robot, file="<inline>"):
        super().__init__(spec, robot, file)
        self.model = TorqueModel(robot)
        self.reset()

    def reset(self) -> None:
        self.theta = np.array(self.spec.theta0, dtype=float)   # estimates of |theta_i| = 1/|beta_i|
        self.t_prev = 0.0

    def command(self, belief, reference, t):
        s = self.spec
        vm, dvm, err, vel = kinematic_law(belief, reference, t, s.K1, s.K3, s.K2)
        vt = vel - vm
        alpha = np.array([-s.K4 * vt[0] + err[0] + dvm[0], -s.K5 * vt[1] + np.sin(err[2]) / s.K2 + dvm[1]])
        dt = t - self.t_prev
        self.t_prev = t
        u = np.asarray(s.sign_beta) * self.theta * alpha
        if dt > 0:   # |theta|' = sgn(beta) theta' = -gamma a v~
            self.theta = np.clip(self.theta - dt * np.array([s.gamma1, s.gamma2]) * alpha * vt,
                                 s.theta_min, s.theta_max)
        tau = np.array([(u[0] + u[1]) / 2.0, (u[0] - u[1]) / 2.0])
        return self.model.wheel_input(tau, belief)
