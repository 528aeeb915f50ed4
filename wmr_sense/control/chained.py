"""Invariant-manifold stabilizers in chained form (book Sec 6.4.1-6.4.3, Example 6.9a, 6.10a).

* C12/C13 (unicycle / diff drive): the (2,3) chain (2.62-2.63) and the Brockett integrator
  (2.64-2.65) give the same law, because the Brockett x3 is the invariant s = z1 z2 - 2 z3 of
  (6.79); (6.81a) with H(s) = -k2 s is (6.117a).  Singular-set escape (6.132).
* C16 (rear-drive car): the (2,4) chain (2.67-2.69) with the enhanced law (6.101) and the
  corrected s4 of (6.98).
Every law parks at the reference's goal pose (the goal frame is the book's origin).
"""
from __future__ import annotations

from typing import Literal, Optional

import numpy as np
from pydantic import model_validator

from ..config import Finite, PositiveFloat
from ..errors import ConfigError
from .base import Controller, ControllerSpec, register_controller
from .common import goal_frame_pose, steering_input, warn_gain


def unicycle_chain(pose) -> np.ndarray:
    """(2.62): z1 = phi, z2 = x cos phi + y sin phi, z3 = x sin phi - y cos phi."""
    x, y, phi = pose
    c, s = np.cos(phi), np.sin(phi)
    return np.array([phi, x * c + y * s, x * s - y * c])


def brockett_from_chain(z) -> np.ndarray:
    """(2.64)/(6.86): x1 = z1, x2 = z2, x3 = -2 z3 + z1 z2 (= the invariant s of (6.79))."""
    return np.array([z[0], z[1], -2.0 * z[2] + z[0] * z[1]])


def unicycle_input(u1: float, u2: float, z3: float) -> tuple[float, float]:
    """(2.63) inverted: omega = u1, v = u2 + z3 u1."""
    return u2 + z3 * u1, u1


class InvariantManifoldSpec(ControllerSpec):
    type: Literal["invariant_manifold"]
    k1: PositiveFloat = 4.0
    k2: PositiveFloat = 10.0
    escape_speed_m_s: PositiveFloat = 0.5    # b of (6.132)
    escape_ratio: PositiveFloat = 5.0        # zeta* of (6.132): escape while |s|/sqrt(z1^2+z2^2) >= it
    stop_tolerance: PositiveFloat = 1e-9     # |s| and z1^2 + z2^2 both below it: at the goal


@register_controller
class InvariantManifold(Controller):
    """(6.81a)/(6.82) = (6.117a): with P = x1^2 + x2^2 and s = x3,
    u1 = -k1 x1 + k2 s x2 / P,  u2 = -k1 x2 - k2 s x1 / P,  so P(t) = P(0) e^{-2 k1 t} and
    s(t) = s(0) e^{-k2 t} (6.117b, 6.83).  Boundedness needs k2 > 2 k1 (warned at load).

    Singular set P = 0 (T5a-like starts): (6.132) u1 = 0, u2 = b sgn(s) while
    |s|/sqrt(P) >= zeta*; (6.133) keeps |s|/sqrt(P) falling once outside.  Unicycle inputs from
    (2.63): omega = u1, v = u2 + z3 u1.
    """

    type_name = "invariant_manifold"
    spec_model = InvariantManifoldSpec

    def __init__(self, spec, robot, file="<inline>"):
        super().__init__(spec, robot, file)
        if not spec.k2 > 2.0 * spec.k1:
            warn_gain(self.type_name, "k2 > 2 k1 (6.83)", f"k1 = {spec.k1}, k2 = {spec.k2}")

    def chained_input(self, z) -> tuple[float, float]:
        """(u1, u2) of the (2,3) chain for chained coordinates z."""
        s = self.spec
        x1, x2, x3 = brockett_from_chain(z)
        P = x1 * x1 + x2 * x2
        if P < s.stop_tolerance and abs(x3) < s.stop_tolerance:
            return 0.0, 0.0
        if P == 0.0 or abs(x3) / np.sqrt(P) >= s.escape_ratio:
            return 0.0, s.escape_speed_m_s * float(np.sign(x3))
        return -s.k1 * x1 + s.k2 * x3 * x2 / P, -s.k1 * x2 - s.k2 * x3 * x1 / P

    def command(self, belief, reference, t):
        z = unicycle_chain(goal_frame_pose(belief.pose, reference.sample(t).pose))
        u1, u2 = self.chained_input(z)
        v, w = unicycle_input(u1, u2, z[2])
        return self.robot.twist_to_input(v, w, state=belief.state)


# --------------------------------------------------------------------------------------- C16
def car_chain(state, D: float) -> np.ndarray:
    """(2.67): x1 = x, x2 = tan psi / (D cos^3 phi), x3 = tan phi, x4 = y (phi, psi != pi/2)."""
    x, y, phi, psi = state[:4]
    return np.array([x, np.tan(psi) / (D * np.cos(phi) ** 3), np.tan(phi), y])


def car_inputs(u1: float, u2: float, phi: float, psi: float, D: float) -> tuple[float, float]:
    """(2.68)-(2.69) inverted: v1 = u1 / cos phi,
    v2 = -(3 sin^2 psi sin phi)/(D cos^2 phi) u1 + D cos^2 psi cos^3 phi u2."""
    v1 = u1 / np.cos(phi)
    v2 = -(3.0 * np.sin(psi) ** 2 * np.sin(phi)) / (D * np.cos(phi) ** 2) * u1 \
        + D * np.cos(psi) ** 2 * np.cos(phi) ** 3 * u2
    return float(v1), float(v2)


def manifold_coordinates(x, k1: float, k2: float, k3: float) -> tuple[float, float]:
    """(6.98) with the corrected s4:
    s3 = x3 - (k1/K_b) x1 x2 + (k2/(2 K_b)) x1^2,
    s4 = x4 - x1 x3 + (k1/(k1+K_b)) x1^2 x2 - (k2/(3 (2 k1 + k3))) x1^3, K_b = k1 + k3."""
    Kb = k1 + k3
    x1, x2, x3, x4 = x
    s3 = x3 - (k1 / Kb) * x1 * x2 + k2 / (2.0 * Kb) * x1**2
    s4 = x4 - x1 * x3 + k1 / (k1 + Kb) * x1**2 * x2 - k2 / (3.0 * (2.0 * k1 + k3)) * x1**3
    return s3, s4


def manifold_system(k1: float, k3: float) -> tuple[np.ndarray, np.ndarray]:
    """(6.105)-(6.106): z' = A z + b v with z = (s3/x1, s4/x1^2), A = diag(k1, 2 k1),
    b = (-k1/K_b, k1/(k1+K_b))."""
    Kb = k1 + k3
    return np.diag([k1, 2.0 * k1]), np.array([-k1 / Kb, k1 / (k1 + Kb)])


def place_two_poles(A: np.ndarray, b: np.ndarray, poles) -> np.ndarray:
    """g with eig(A + b g^T) = poles, for diagonal A (trace and determinant are linear in g)."""
    a1, a2 = A[0, 0], A[1, 1]
    p = np.asarray(poles, dtype=complex)
    tr, det = float(np.real(p.sum())), float(np.real(p.prod()))
    M = np.array([[b[0], b[1]], [a2 * b[0], a1 * b[1]]])
    return np.linalg.solve(M, [tr - a1 - a2, det - a1 * a2])


class CarInvariantSpec(ControllerSpec):
    type: Literal["car_invariant_manifold"]
    k1: PositiveFloat = 2.0
    k2: Finite = 0.0
    k3: PositiveFloat = 4.0
    poles: Optional[tuple[Finite, Finite]] = (-2.0, -3.0)   # eigenvalues of A + b g^T (6.108)
    g: Optional[tuple[Finite, Finite]] = None                 # or the gain directly
    min_x1_m: PositiveFloat = 1e-3        # the law needs x1 != 0: closer than this it stops when
                                          # |y|, |tan phi| < 10 min_x1_m, else it rolls forward

    @model_validator(mode="after")
    def _one_of(self):
        if self.k1 == self.k3:
            raise ValueError("(6.95) needs k1 != k3")
        if self.g is not None:
            self.poles = None
        return self


@register_controller
class CarInvariantManifold(Controller):
    """C16, (6.95)-(6.108): u1 = -k1 x1, u2 = -k2 x1 - k3 x2 + v, v = g^T z, z = (s3/x1, s4/x1^2),
    so z' = (A + b g^T) z (6.107); g from the wanted poles (T6: k = (2, 0, 4), poles (-2, -3)
    give g = (-30, -84)).  The car input is (2.68)-(2.69); the steering rate and angle limits of
    the robot apply.  Drive: ``car_rear``.
    """

    type_name = "car_invariant_manifold"
    spec_model = CarInvariantSpec
    drives = ("car_rear",)

    def __init__(self, spec, robot, file="<inline>"):
        super().__init__(spec, robot, file)
        A, b = manifold_system(spec.k1, spec.k3)
        self.g = np.asarray(spec.g, dtype=float) if spec.g is not None else place_two_poles(A, b, spec.poles)
        if np.any(np.real(np.linalg.eigvals(A + np.outer(b, self.g))) >= 0):
            raise ConfigError(file, "controller.g", "A + b g^T is not Hurwitz (6.108)")

    def chained_input(self, x) -> tuple[float, float]:
        s = self.spec
        s3, s4 = manifold_coordinates(x, s.k1, s.k2, s.k3)
        x1 = x[0]
        v = self.g[0] * s3 / x1 + self.g[1] * s4 / x1**2
        return -s.k1 * x1, -s.k2 * x1 - s.k3 * x[1] + v

    def command(self, belief, reference, t):
        st = np.array(belief.state, dtype=float)
        st[:3] = goal_frame_pose(belief.pose, reference.sample(t).pose)
        D = self.robot.wheelbase
        x = car_chain(st, D)
        m = self.spec.min_x1_m
        if abs(x[0]) < m:        # x1 = 0 is singular: parked if y, phi are too, else roll off it
            parked = abs(x[2]) < 10 * m and abs(x[3]) < 10 * m
            return steering_input(self.robot, 0.0 if parked else 10.0 * m * self.spec.k1, 0.0, st)
        u1, u2 = self.chained_input(x)
        v1, v2 = car_inputs(u1, u2, st[2], st[3], D)
        return np.array([v1, v2])
