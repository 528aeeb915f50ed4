"""Trajectory tracking of the rear-drive car (2.52): C10 dynamic extension through the (2,4) chain
(Example 6.7, 6.61-6.75) and C11 static linearization at a point ahead (Example 6.8).

:func:`flat_inputs` is the open-loop flatness map (6.61)-(6.65) from the flat output (x, y) to the
car's state and inputs; C10 does not need it (its (6.56) feedback works on the output's
derivatives directly), it is the corrected (6.62)/(6.65) the tests check against the printed forms
and the way to put a car on a reference (its phi and psi)."""
from __future__ import annotations

from typing import Literal, Optional

import numpy as np

from ..config import Finite, PositiveFloat
from ..errors import ConfigError, NumericalError
from .base import Controller, ControllerSpec, register_controller
from .chained import car_chain, car_inputs


def flat_inputs(dp, ddp, dddp, D: float) -> tuple[float, float, float, float]:
    """(6.61)-(6.65), corrected: phi = atan2(y', x'), v1 = |p'|,
    psi = atan(D (y'' x' - x'' y') / v1^3),
    v2 = D v1 [(y''' x' - x''' y') v1^2 - 3 (y'' x' - x'' y')(x' x'' + y' y'')] / (v1^6 + D^2 (y'' x' - x'' y')^2).
    Returns (phi, v1, psi, v2) of the forward-driving car that follows p(t)."""
    v1 = float(np.hypot(dp[0], dp[1]))
    if v1 < 1e-9:
        raise NumericalError("flat_inputs: the flat output must move (v1 != 0)")
    cross = ddp[1] * dp[0] - ddp[0] * dp[1]
    dcross = dddp[1] * dp[0] - dddp[0] * dp[1]
    num = D * v1 * (dcross * v1**2 - 3.0 * cross * (dp @ ddp))
    return (float(np.arctan2(dp[1], dp[0])), v1, float(np.arctan(D * cross / v1**3)),
            float(num / (v1**6 + D**2 * cross**2)))


class CarDynamicExtensionSpec(ControllerSpec):
    type: Literal["car_dynamic_extension"]
    K0: PositiveFloat = 8.0          # (6.56)/(6.57): lambda^3 + K2 lambda^2 + K1 lambda + K0 (same per output)
    K1: PositiveFloat = 12.0
    K2: PositiveFloat = 6.0
    min_speed_m_s: PositiveFloat = 0.05   # |z1| below it: (6.74) is singular, held at this value


@register_controller
class CarDynamicExtension(Controller):
    """C10, (6.69)-(6.75): chained (x1..x4) = (x, tan psi/(D cos^3 phi), tan phi, y); two
    integrators z1' = z2, z2' = w1 on the chain input u1 = z1; then with (6.73)
    y''' = H0 + H3 [w1; u2], H0 = (0, 3 x2 z1 z2), H3 = [[1, 0], [x3, z1^2]],
    (6.74) u2 = (w2 - x3 w1 - 3 x2 z1 z2)/z1^2 gives y1''' = w1, y2''' = w2 (6.75), and
    w_i = y_di''' + K2 (y_di'' - y_i'') + K1 (y_di' - y_i') + K0 (y_di - y_i) (6.56).
    Gains: the cubic must be Hurwitz, K2 K1 > K0 (checked at load).  The integrators start from
    the reference's x_d', x_d'' (the car should start moving with it); car input (2.68)-(2.69).
    Drive: car_rear.
    """

    type_name = "car_dynamic_extension"
    spec_model = CarDynamicExtensionSpec
    drives = ("car_rear",)

    def __init__(self, spec, robot, file="<inline>"):
        super().__init__(spec, robot, file)
        if not spec.K2 * spec.K1 > spec.K0:
            raise ConfigError(file, "controller.K0", "lambda^3 + K2 lambda^2 + K1 lambda + K0 is not Hurwitz (needs K2 K1 > K0)")
        self.reset()

    def reset(self) -> None:
        self.z: Optional[np.ndarray] = None
        self.t_prev = 0.0
        self.w1_prev = 0.0

    def command(self, belief, reference, t):
        s, D = self.spec, self.robot.wheelbase
        st = np.asarray(belief.state, dtype=float)
        x = car_chain(st, D)
        ref = reference.sample(t)
        if self.z is None:       # start the integrators on the reference's motion
            self.z = np.array([float(ref.dp[0]), float(ref.ddp[0])])
        else:                    # (6.69), (6.72): z1' = z2, z2' = w1, over the last period
            self.z = self.z + (t - self.t_prev) * np.array([self.z[1], self.w1_prev])
        self.t_prev = t
        z1, z2 = self.z
        if abs(z1) < s.min_speed_m_s:
            z1 = s.min_speed_m_s * (1.0 if z1 >= 0 else -1.0)
        dy = np.array([z1, x[2] * z1])
        ddy = np.array([z2, x[1] * z1**2 + x[2] * z2])
        w = ref.dddp + s.K2 * (ref.ddp - ddy) + s.K1 * (ref.dp - dy) + s.K0 * (ref.pose[:2] - st[:2])
        self.w1_prev = float(w[0])
        u2 = (w[1] - x[2] * w[0] - 3.0 * x[1] * z1 * z2) / z1**2
        return np.array(car_inputs(z1, u2, st[2], st[3], D))


class CarPointLinearizationSpec(ControllerSpec):
    type: Literal["car_point_linearization"]
    L_m: Finite = 0.3               # point C at L beyond the front wheel, along it (L != 0)
    k_p1: PositiveFloat = 1.0
    k_p2: PositiveFloat = 1.0


def steering_point(state, D: float, L: float) -> np.ndarray:
    """Example 6.8: y = (x + D cos phi + L cos(phi + psi), y + D sin phi + L sin(phi + psi))."""
    x, y, phi, psi = state[:4]
    return np.array([x + D * np.cos(phi) + L * np.cos(phi + psi), y + D * np.sin(phi) + L * np.sin(phi + psi)])


def steering_point_jacobian(phi: float, psi: float, D: float, L: float) -> np.ndarray:
    """y' = H(phi, psi) (v1, v2):  H = [[cos phi - (sin phi + L sin(phi+psi)/D) tan psi, -L sin(phi+psi)],
    [sin phi + (cos phi + L cos(phi+psi)/D) tan psi, L cos(phi+psi)]], det H = L / cos psi."""
    t = np.tan(psi)
    return np.array([[np.cos(phi) - (np.sin(phi) + L * np.sin(phi + psi) / D) * t, -L * np.sin(phi + psi)],
                     [np.sin(phi) + (np.cos(phi) + L * np.cos(phi + psi) / D) * t, L * np.cos(phi + psi)]])


@register_controller
class CarPointLinearization(Controller):
    """C11 (Example 6.8): (v1, psi') = H^-1 u, u_i = y_di' + k_pi (y_di - y_i), so the point error
    obeys e_i' + k_pi e_i = 0; heading and steering are internal dynamics.  The reference is the
    path of point C.  Drive: ``car_rear`` (the steering rate and angle limits apply)."""

    type_name = "car_point_linearization"
    spec_model = CarPointLinearizationSpec
    drives = ("car_rear",)

    def __init__(self, spec, robot, file="<inline>"):
        super().__init__(spec, robot, file)
        if spec.L_m == 0.0:
            raise ConfigError(file, "controller.L_m", "L must be non-zero (det H = L / cos psi)")

    def tracked_point(self, state):
        return steering_point(state, self.robot.wheelbase, self.spec.L_m)

    @property
    def tracked_point_label(self) -> str:
        return f"C, {self.spec.L_m:g} m beyond the front wheel"

    def command(self, belief, reference, t):
        s, D, st = self.spec, self.robot.wheelbase, np.asarray(belief.state, dtype=float)
        ref = reference.sample(t)
        u = ref.dp + np.array([s.k_p1, s.k_p2]) * (ref.pose[:2] - steering_point(st, D, s.L_m))
        return np.linalg.solve(steering_point_jacobian(st[2], st[3], D, s.L_m), u)
