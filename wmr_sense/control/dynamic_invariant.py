"""Invariant-manifold stabilizers of the dynamic diff drive (book Sec 6.4.2, Examples 6.9b, 6.10).

Model (6.85): unicycle kinematics with m v' = F, I omega' = N.  Through (6.88a,b) and (6.86) it is
the double (extended) Brockett integrator (6.89)/(6.111):
x1'' = u1, x2'' = u2, x3' = x1 x2' - x2 x1', with x1 = phi, x2 = z2, x3 = -2 z3 + z1 z2 and
y1 = x1' = omega, y2 = x2' = v - omega z3; the plant inputs are N = I u1, F = m (u2 + u1 z3 + omega^2 z2).
Both laws park at the reference's goal pose.
"""
from __future__ import annotations

from typing import Literal, Optional

import numpy as np

from ..config import PositiveFloat
from ..errors import NumericalError
from .base import Controller, ControllerSpec, register_controller
from .chained import brockett_from_chain, unicycle_chain
from .common import TorqueModel, goal_frame_pose, measured_velocity, warn_gain


class _DynamicManifold(Controller):
    """Shared part: goal-frame Brockett state (x1, x2, x3, y1, y2) and the (6.88) input map."""

    drives = ("diff_drive_dynamic",)

    def __init__(self, spec, robot, file="<inline>"):
        super().__init__(spec, robot, file)
        self.model = TorqueModel(robot, spec.model_mass_kg, spec.model_inertia_kg_m2)

    def brockett_state(self, belief, reference, t):
        z = unicycle_chain(goal_frame_pose(belief.pose, reference.sample(t).pose))
        v, w = measured_velocity(belief)
        x = brockett_from_chain(z)
        return x, np.array([w, v - w * z[2]]), z, w

    def plant_input(self, u1, u2, z, w, belief):
        """(6.88b) inverted: N = I u1, F = m (u2 + u1 z3 + omega^2 z2)."""
        m = self.model
        return m.force_input(m.m * (u2 + u1 * z[2] + w * w * z[1]), m.I * u1, belief)

    def command(self, belief, reference, t):
        x, y, z, w = self.brockett_state(belief, reference, t)
        u1, u2 = self.law(x, y)
        return self.plant_input(u1, u2, z, w, belief)


class DynamicInvariantSpec(ControllerSpec):
    type: Literal["dynamic_invariant_manifold"]
    k1: PositiveFloat = 0.25
    k2: PositiveFloat = 0.75
    k3: PositiveFloat = 0.25
    escape_accel_m_s2: PositiveFloat = 1.0   # b of (6.132), here an acceleration u2
    escape_ratio: PositiveFloat = 5.0        # leave the escape once |x3|/sqrt(x1^2+x2^2) < it
    model_mass_kg: Optional[PositiveFloat] = None
    model_inertia_kg_m2: Optional[PositiveFloat] = None


@register_controller
class DynamicInvariantManifold(_DynamicManifold):
    """C14, (6.92a): with P = x1^2 + x2^2,
    u1 = -k1 x1 - k2 x1' + k3 x3 x2 / P,  u2 = -k1 x2 - k2 x2' - k3 x3 x1 / P,
    giving x3'' + k2 x3' + k3 x3 = 0 (6.93) and, on the manifold, x_i'' + k2 x_i' + k1 x_i = 0.
    Conditions (6.92b) k2^2/4 > k1, k2^2/4 > k3 (real roots; Hurwitz needs only k > 0): warned
    at load, as the book's own T5a gains violate them.

    Singular start P = 0 (T5a: (0, 2, 0)): (6.132) u1 = 0, u2 = b sgn(x3) until
    |x3|/sqrt(P) < zeta*; after that the law never switches back (as in the book's run).
    """

    type_name = "dynamic_invariant_manifold"
    spec_model = DynamicInvariantSpec

    def __init__(self, spec, robot, file="<inline>"):
        super().__init__(spec, robot, file)
        for k in ("k1", "k3"):
            if not spec.k2**2 / 4.0 > getattr(spec, k):
                warn_gain(self.type_name, f"k2^2/4 > {k} (6.92b)",
                          f"k2^2/4 = {spec.k2**2 / 4:.4g}, {k} = {getattr(spec, k)}")
        self.reset()

    def reset(self) -> None:
        self.escaping = True

    def law(self, x, y):
        s = self.spec
        P = x[0] ** 2 + x[1] ** 2
        if self.escaping and (P == 0.0 or abs(x[2]) / np.sqrt(P) >= s.escape_ratio):
            return 0.0, s.escape_accel_m_s2 * float(np.sign(x[2]))
        self.escaping = False
        if P == 0.0:
            if x[2] == 0.0:
                return -s.k2 * y[0], -s.k2 * y[1]
            raise NumericalError("dynamic_invariant_manifold: back on the singular set x1 = x2 = 0 with x3 != 0")
        return (-s.k1 * x[0] - s.k2 * y[0] + s.k3 * x[2] * x[1] / P,
                -s.k1 * x[1] - s.k2 * y[1] - s.k3 * x[2] * x[0] / P)


class ExtendedIntegratorSpec(ControllerSpec):
    type: Literal["extended_integrator_manifold"]
    k1: PositiveFloat = 1.5
    k2: PositiveFloat = 9.0
    model_mass_kg: Optional[PositiveFloat] = None
    model_inertia_kg_m2: Optional[PositiveFloat] = None


def invariant_s3(x, y, k1: float) -> float:
    """Corrected (6.123): s3 = x3 + (x1 y2 - y1 x2)/(2 k1) (the book prints it without x3)."""
    return float(x[2] + (x[0] * y[1] - y[0] * x[1]) / (2.0 * k1))


@register_controller
class ExtendedIntegratorManifold(_DynamicManifold):
    """C15, (6.130b): u1 = -2 k1 y1 - k1^2 x1,  u2 = -2 k1 y2 - k1^2 x2 - k2 s3 / x1, with the
    corrected s3 of (6.123); then s3' = -(k2 / 2 k1) s3 (T5c: s3(0) e^{-3t}).  Needs x1 != 0
    (a NumericalError is raised on it).  Condition (6.134) k2 >= 8 k1^2 is warned at load (the
    book's T5c gains sit on k2 = 4 k1^2)."""

    type_name = "extended_integrator_manifold"
    spec_model = ExtendedIntegratorSpec

    def __init__(self, spec, robot, file="<inline>"):
        super().__init__(spec, robot, file)
        if not spec.k2 >= 8.0 * spec.k1**2:
            warn_gain(self.type_name, "k2 >= 8 k1^2 (6.134)", f"k1 = {spec.k1}, k2 = {spec.k2}")

    def law(self, x, y):
        k1, k2 = self.spec.k1, self.spec.k2
        if abs(x[0]) < 1e-12:
            raise NumericalError("extended_integrator_manifold: x1 = phi = 0 is singular for (6.130b)")
        s3 = invariant_s3(x, y, k1)
        return -2 * k1 * y[0] - k1**2 * x[0], -2 * k1 * y[1] - k1**2 * x[1] - k2 * s3 / x[0]
