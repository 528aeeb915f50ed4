"""Sliding-mode tracking of the dynamic diff drive: C19 in Cartesian errors of the desired frame
(Sec 7.4, Yang & Kim / Solea et al.) and C20 in polar coordinates (Sec 7.5, Chwa 2004).

Both use the reaching law s' = -H s - K sat(s/U) (7.84, (7.85) with the boundary layer U against
chattering; U = 0 is the pure sgn law) and map the wanted accelerations (v', omega') to torques
through the nominal model (the beta^ of (7.86) / the inner loop (7.94))."""
from __future__ import annotations

from typing import Literal, Optional

import numpy as np

from ..config import NonNegFloat, PositiveFloat, Vec2
from ..errors import NumericalError
from ..geometry import wrap_angle
from .base import Controller, ControllerSpec, register_controller
from .common import TorqueModel, measured_velocity, sat


class _SlidingSpec(ControllerSpec):
    H1: PositiveFloat = 2.0
    H2: PositiveFloat = 2.0
    K1: NonNegFloat = 0.5            # switching gains (> the disturbance bounds, 7.97)
    K2: NonNegFloat = 0.5
    Lambda1: PositiveFloat = 2.0
    Lambda2: PositiveFloat = 2.0
    boundary_layer: NonNegFloat = 0.05   # U of (7.85); 0 = sgn
    model_mass_kg: Optional[PositiveFloat] = None
    model_inertia_kg_m2: Optional[PositiveFloat] = None


class _Sliding(Controller):
    drives = ("diff_drive_dynamic",)

    def __init__(self, spec, robot, file="<inline>"):
        super().__init__(spec, robot, file)
        self.model = TorqueModel(robot, spec.model_mass_kg, spec.model_inertia_kg_m2)

    def reaching(self, s) -> np.ndarray:
        """-H s - K sat(s/U)."""
        sp = self.spec
        return -np.array([sp.H1, sp.H2]) * s - np.array([sp.K1, sp.K2]) * sat(s, sp.boundary_layer)


class CartesianSlidingSpec(_SlidingSpec):
    type: Literal["sliding_mode"]
    Lambda0: NonNegFloat = 1.0


def desired_frame_error(pose, ref_pose) -> np.ndarray:
    """(7.78): e = Rot(-phi_d) (p - p_d), e3 = phi - phi_d (actual minus desired, wrapped)."""
    c, s = np.cos(ref_pose[2]), np.sin(ref_pose[2])
    dx, dy = pose[0] - ref_pose[0], pose[1] - ref_pose[1]
    return np.array([c * dx + s * dy, -s * dx + c * dy, float(wrap_angle(pose[2] - ref_pose[2]))])


@register_controller
class CartesianSliding(_Sliding):
    """C19: surfaces (7.80b,c) s1 = e1' + L1 e1, s2 = e3' + L2 e3 + L0 |e2| sgn(e3) with the error
    rates (7.79) e1' = v cos e3 + omega_d e2 - v_d, e2' = v sin e3 - omega_d e1, e3' = omega - omega_d;
    equivalent control derived from s' = -H s - K sat(s/U) (the notes' corrected (7.86a,b)):
    v'  = [v_d' + v e3' sin e3 - omega_d' e2 - omega_d e2' - L1 e1' + reaching_1] / cos e3,
    omega' = omega_d' - L2 e3' - L0 sgn(e3) sgn(e2) e2' + reaching_2.  Needs |e3| < pi/2."""

    type_name = "sliding_mode"
    spec_model = CartesianSlidingSpec

    def surfaces(self, belief, reference, t):
        sp = self.spec
        ref = reference.sample(t)
        v, w = measured_velocity(belief)
        vd, wd = ref.twist
        e = desired_frame_error(belief.pose, ref.pose)
        de = np.array([v * np.cos(e[2]) + wd * e[1] - vd, v * np.sin(e[2]) - wd * e[0], w - wd])
        s = np.array([de[0] + sp.Lambda1 * e[0], de[2] + sp.Lambda2 * e[2] + sp.Lambda0 * abs(e[1]) * np.sign(e[2])])
        return s, e, de, ref, v

    def command(self, belief, reference, t):
        sp = self.spec
        s, e, de, ref, v = self.surfaces(belief, reference, t)
        if np.cos(e[2]) < 1e-3:
            raise NumericalError("sliding_mode: heading error reached pi/2 (7.79 assumes |e3| < pi/2)")
        (dvd, dwd), wd = ref.accel, ref.twist[1]
        r = self.reaching(s)
        av = (dvd + v * de[2] * np.sin(e[2]) - dwd * e[1] - wd * de[1] - sp.Lambda1 * de[0] + r[0]) / np.cos(e[2])
        aw = dwd - sp.Lambda2 * de[2] - sp.Lambda0 * np.sign(e[2]) * np.sign(e[1]) * de[1] + r[1]
        return self.model.input_for(np.array([av, aw]), belief)


class PolarSlidingSpec(_SlidingSpec):
    type: Literal["polar_sliding_mode"]
    origin: Vec2 = (0.0, 0.0)        # pole of the polar coordinates; the paths must keep away from it
    min_radius_m: PositiveFloat = 0.05


def polar_state(p, heading, v, w, origin):
    """(7.87), corrected: l = |p - o|, psi = atan2(y, x) of p - o; l' = v cos(psi - phi),
    psi' = -(v/l) sin(psi - phi), and F = (v^2/l) sin^2(psi - phi) + v omega sin(psi - phi)
    (7.93a, sin not cos), so that l'' = v' cos(psi - phi) + F."""
    d = np.asarray(p[:2], dtype=float) - origin
    l = float(np.hypot(d[0], d[1]))
    psi = float(np.arctan2(d[1], d[0]))
    a = psi - heading
    return l, psi, v * np.cos(a), -(v / l) * np.sin(a), (v * v / l) * np.sin(a) ** 2 + v * w * np.sin(a)


@register_controller
class PolarSliding(_Sliding):
    """C20: surfaces (7.92a,b) s1 = l~' + L1 l~, s2 = phi~' + L2 phi~ + |psi~| sgn(phi~) (l~ = l - l_d,
    phi~ = phi - phi_d, psi~ = psi - psi_d); inner loop (7.94) v' = v_d' + v1, omega' = omega_d' + v2
    (friction compensated by the nominal model), outer laws (7.96a,b) with the rates the notes
    restore: v1 = [-v_d' cos(psi - phi) - F + F_d + v_d' cos(psi_d - phi_d) - L1 l~' + reaching_1]
    / cos(psi - phi),  v2 = -L2 phi~' + reaching_2 - (d/dt |psi~|) sgn(phi~).
    Assumptions (7.90): l, l_d >= l_min > 0 and the heading never tangent to a circle about the pole."""

    type_name = "polar_sliding_mode"
    spec_model = PolarSlidingSpec

    def command(self, belief, reference, t):
        sp = self.spec
        ref = reference.sample(t)
        o = np.asarray(sp.origin, dtype=float)
        v, w = measured_velocity(belief)
        vd, wd = ref.twist
        dvd, dwd = ref.accel
        l, psi, dl, dpsi, F = polar_state(belief.pose, belief.pose[2], v, w, o)
        ld, psid, dld, dpsid, Fd = polar_state(ref.pose, ref.pose[2], vd, wd, o)
        if min(l, ld) < sp.min_radius_m:
            raise NumericalError("polar_sliding_mode: the robot or the reference came too close to the pole (7.90)")
        c = np.cos(psi - belief.pose[2])
        if abs(c) < 1e-3:
            raise NumericalError("polar_sliding_mode: heading tangent to the circle about the pole (7.90)")
        phit = float(wrap_angle(belief.pose[2] - ref.pose[2]))
        psit = float(wrap_angle(psi - psid))
        dphit, dpsit = w - wd, dpsi - dpsid
        s = np.array([dl - dld + sp.Lambda1 * (l - ld), dphit + sp.Lambda2 * phit + abs(psit) * np.sign(phit)])
        r = self.reaching(s)
        v1 = (-dvd * c - F + Fd + dvd * np.cos(psid - ref.pose[2]) - sp.Lambda1 * (dl - dld) + r[0]) / c
        v2 = -sp.Lambda2 * dphit + r[1] - np.sign(psit) * dpsit * np.sign(phit)
        return self.model.input_for(np.array([dvd + v1, dwd + v2]), belief)
