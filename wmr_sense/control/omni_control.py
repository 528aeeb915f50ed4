"""Omnidirectional tracking on the (3.77) dynamics: C7 resolved-acceleration PI/PD (Sec 5.7) and
C8 computed-torque PD (Example 5.5).  Both invert the dynamics, tau = B(phi)^-1 (p0'' - f(p')),
which is (5.110a-c) written as a matrix solve; they differ in the outer loop that sets p0''.

The reference gives p_d, p_d', p_d'' (world) and phi_d, phi_d', phi_d'' (``pose[2]``, ``twist[1]``,
``accel[1]``): the azimuth line of T7/T8 or any trajectory (heading = tangent)."""
from __future__ import annotations

from typing import Literal

import numpy as np

from ..config import PositiveFloat
from ..geometry import wrap_angle
from .base import Controller, ControllerSpec, register_controller


def desired(reference, t):
    """(p_d, p_d', p_d'') with the heading as third component of each."""
    r = reference.sample(t)
    return (np.array([*r.pose[:2], r.pose[2]]), np.array([*r.dp, r.twist[1]]), np.array([*r.ddp, r.accel[1]]))


class _OmniInverseDynamics(Controller):
    drives = ("omni3_dynamic",)

    def torques(self, accel, state) -> np.ndarray:
        """(5.110): tau = B(phi)^-1 (p0'' - f)."""
        return np.linalg.solve(self.robot.input_matrix_world(state[2]), accel - self.robot.drift(state))


class ResolvedAccelerationSpec(ControllerSpec):
    type: Literal["omni_resolved_acceleration"]
    K_p_phi: PositiveFloat = 2.25      # Table 5.1
    K_v_phi: PositiveFloat = 3.0
    K_p_xdot: PositiveFloat = 10.0
    K_i_xdot: PositiveFloat = 25.0
    K_p_ydot: PositiveFloat = 10.0
    K_i_ydot: PositiveFloat = 25.0


@register_controller
class OmniResolvedAcceleration(_OmniInverseDynamics):
    """C7, (5.111a-c): x0'' = x_d'' + K_px' x~' + K_ix' int x~', likewise y (velocity PI, no
    position feedback), phi0'' = phi_d'' + K_vphi phi~' + K_pphi phi~ (errors desired - actual),
    then (5.110).  The integrals are rectangle sums over the controller period."""

    type_name = "omni_resolved_acceleration"
    spec_model = ResolvedAccelerationSpec

    def __init__(self, spec, robot, file="<inline>"):
        super().__init__(spec, robot, file)
        self.reset()

    def reset(self) -> None:
        self.integral = np.zeros(2)
        self.t_prev: float | None = None

    def command(self, belief, reference, t):
        s, x = self.spec, np.asarray(belief.state, dtype=float)
        p, dp, ddp = desired(reference, t)
        dv = dp[:2] - x[3:5]
        if self.t_prev is not None:
            self.integral += dv * (t - self.t_prev)
        self.t_prev = t
        ax = ddp[0] + s.K_p_xdot * dv[0] + s.K_i_xdot * self.integral[0]
        ay = ddp[1] + s.K_p_ydot * dv[1] + s.K_i_ydot * self.integral[1]
        aphi = ddp[2] + s.K_v_phi * (dp[2] - x[5]) + s.K_p_phi * float(wrap_angle(p[2] - x[2]))
        return self.torques(np.array([ax, ay, aphi]), x)


class ComputedTorqueSpec(ControllerSpec):
    type: Literal["omni_computed_torque"]
    K_px: PositiveFloat = 40.0         # Table 5.2
    K_py: PositiveFloat = 30.0
    K_pphi: PositiveFloat = 20.0
    K_dx: PositiveFloat = 70.0
    K_dy: PositiveFloat = 55.0
    K_dphi: PositiveFloat = 10.0


@register_controller
class OmniComputedTorque(_OmniInverseDynamics):
    """C8, (5.113)-(5.114): u = p_d'' - K_p p~ - K_d p~' with p~ = p - p_d (actual - desired), so
    p~'' + K_d p~' + K_p p~ = 0 (5.116).  Lyapunov (5.117) needs K_p > 0 and K_d > gamma I for
    some gamma > 0 - positive diagonal gains suffice.  Applied to the (3.77) plant (the book uses
    the Example 3.2 model; the outer loop is the same)."""

    type_name = "omni_computed_torque"
    spec_model = ComputedTorqueSpec

    def command(self, belief, reference, t):
        s, x = self.spec, np.asarray(belief.state, dtype=float)
        p, dp, ddp = desired(reference, t)
        e = x[:3] - p
        e[2] = float(wrap_angle(e[2]))
        Kp = np.array([s.K_px, s.K_py, s.K_pphi])
        Kd = np.array([s.K_dx, s.K_dy, s.K_dphi])
        return self.torques(ddp - Kp * e - Kd * (x[3:6] - dp), x)
