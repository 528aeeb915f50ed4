"""Fuzzy tracking: the crisp kinematic law (8.18) with the nine-rule Mamdani dynamic stage of
book Sec 8.4.1 (Table 8.2, Fig. 8.16), the T11 example of Sec 13.15.

The Mamdani stage (:class:`Mamdani9`): inputs v~ and omega~ and outputs u1, u2 on the universe
[-1, 1], each with three sets N, Z, P (Fig. 8.15: trapezoids at the ends, a triangle in the
middle; the figure's break points are not printed, so N = trap(-1, -1, -w, 0), Z = tri(-w, 0, w),
P = trap(0, w, 1, 1) with w = ``set_width`` = 0.5); the rules of Table 8.2 (u1 takes the label
of v~, u2 that of omega~), AND = min, aggregation = max, centre-of-gravity defuzzification (8.3)
on a grid of the output universe.

The law (``fuzzy_tracking``): (v_m, omega_m) = (8.18) = C1 with K1 = K_x, K2 = K_y, K3 = K_phi;
the velocity errors v~ = v_m - v, omega~ = omega_m - omega (desired minus actual: the sign
with which Table 8.2's P -> P rules stabilize) are divided by ``v_error_scale_m_s`` and
``omega_error_scale_rad_s`` and clipped to [-1, 1]; the defuzzified outputs times
``force_scale_N`` and ``torque_scale_N_m`` are the generalized inputs (tau_a, tau_b) of (5.49),
turned into wheel torques as the other torque laws do.  It is a fuzzy proportional controller,
as the book says: no model, no feedforward.
"""
from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field

from ..config import PositiveFloat
from .base import Controller, register_controller
from .common import TorqueModel, measured_velocity
from .lyapunov import LyapunovSpec, c1_law, robot_frame_error


def trapezoid(x, a: float, b: float, c: float, d: float) -> np.ndarray:
    """Membership 0 below a, rising to 1 at b, 1 to c, falling to 0 at d (a == b or c == d: a
    vertical side)."""
    x = np.asarray(x, dtype=float)
    up = np.ones_like(x) if b == a else np.clip((x - a) / (b - a), 0.0, 1.0)
    down = np.ones_like(x) if d == c else np.clip((d - x) / (d - c), 0.0, 1.0)
    out = np.minimum(up, down)
    return np.where((x < a) | (x > d), 0.0, out)


class Mamdani9:
    """The 3 x 3 rule base of Table 8.2 on [-1, 1] (see the module docstring)."""

    LABELS = ("N", "Z", "P")

    def __init__(self, set_width: float = 0.5, grid: int = 401):
        w = float(set_width)
        self.sets = {"N": (-1.0, -1.0, -w, 0.0), "Z": (-w, 0.0, 0.0, w), "P": (0.0, w, 1.0, 1.0)}
        self.y = np.linspace(-1.0, 1.0, grid)
        self.out_sets = {k: trapezoid(self.y, *v) for k, v in self.sets.items()}

    def memberships(self, x: float) -> dict[str, float]:
        x = float(np.clip(x, -1.0, 1.0))
        return {k: float(trapezoid(x, *v)) for k, v in self.sets.items()}

    def rules(self):
        """Table 8.2: (label of v~, label of omega~) -> (label of u1, label of u2)."""
        return {(a, b): (a, b) for a in self.LABELS for b in self.LABELS}

    def __call__(self, e_v: float, e_w: float) -> tuple[float, float]:
        mv, mw = self.memberships(e_v), self.memberships(e_w)
        agg1 = np.zeros_like(self.y)
        agg2 = np.zeros_like(self.y)
        for (a, b), (o1, o2) in self.rules().items():
            fire = min(mv[a], mw[b])
            if fire > 0.0:
                agg1 = np.maximum(agg1, np.minimum(fire, self.out_sets[o1]))
                agg2 = np.maximum(agg2, np.minimum(fire, self.out_sets[o2]))
        return self._cog(agg1), self._cog(agg2)

    def _cog(self, mu: np.ndarray) -> float:
        area = float(np.trapezoid(mu, self.y))
        return 0.0 if area == 0.0 else float(np.trapezoid(mu * self.y, self.y) / area)


class FuzzySpec(LyapunovSpec):
    type: Literal["fuzzy_tracking"]
    K_x: PositiveFloat = 5.0                 # K1 of (8.18) (T11: 5)
    K_phi: PositiveFloat = 5.0               # K3
    K_y: PositiveFloat = 5.0                 # K2
    v_error_scale_m_s: PositiveFloat = 0.05
    omega_error_scale_rad_s: PositiveFloat = 0.2
    force_scale_N: PositiveFloat = 20.0
    torque_scale_N_m: PositiveFloat = 10.0
    set_width: float = Field(0.5, gt=0.0, le=1.0)


@register_controller
class FuzzyTracking(Controller):
    type_name = "fuzzy_tracking"
    spec_model = FuzzySpec
    drives = ("diff_drive_dynamic",)

    def __init__(self, spec, robot, file="<inline>"):
        super().__init__(spec, robot, file)
        self.model = TorqueModel(robot)
        self.flc = Mamdani9(spec.set_width)

    def command(self, belief, reference, t):
        s = self.spec
        ref = reference.sample(t)
        err = robot_frame_error(belief.pose, ref.pose)
        v_m, w_m = c1_law(err, *ref.twist, s.K_x, s.K_phi, s.K_y)
        v, w = measured_velocity(belief)
        u1, u2 = self.flc((v_m - v) / s.v_error_scale_m_s, (w_m - w) / s.omega_error_scale_rad_s)
        return self.model.generalized_input([s.force_scale_N * u1, s.torque_scale_N_m * u2], belief)
