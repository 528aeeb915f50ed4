"""C6: car-like leader-follower with the bicycle dynamics (book Sec 5.6.2, (5.91)-(5.108)).

The leader's motion is known and independent (the book's assumption): it is the scenario's
reference, read as the leader's centre of gravity G_l with heading phi_l and speed v_l.  With the
leader's rear point B = G_l - d u(phi_l) and the follower's front point A = G_f + d u(phi_f)
(5.92b, c; u(a) = (cos a, sin a)), the relative distance and bearing are L_lf = |B - A| and
theta_lf with A = B + L_lf u(theta_lf + phi_l) (5.92a, d).  The follower must hold
L_lf = ``L_d_m`` and theta_lf = ``theta_d_deg`` (180: straight behind).

- Kinematic stage: A moves with the follower's body-frame velocity (v, v tan psi) (from (3.57):
  A' = G' + d phi' u_perp, y_g' = b phi', D = b + d).  The law makes the front point's error obey
  e_A' = -K_x e_A: A' = A_d' + K_x (A_d - A), with A_d = B + L_d u(theta_d + phi_l) and A_d' from
  the leader's motion; in the follower's frame its first component is the speed v_fd (the form of
  (5.101a): K_x eps_f1 plus the leader's motion seen by the follower) and its second gives
  tan psi_fd = (lateral component) / v_fd.  The printed (5.101b) for the steering is garbled in
  the source text, so it is not used; phi_l - phi_f (5.97c) is the internal dynamics, stable for
  forward motion.
- Dynamic stage (5.102)-(5.107): z_f = (v_f, psi_f) is driven to z_fd with
  z~' = -diag(K1, K2) z~ (the book's A + K = diag(K1, K2)) by computed torque on the model (3.64)
  (its psi' sign corrected): u_s = (T/K) (psi_fd' + K2 (psi_fd - psi) + psi / T), then
  F_d = (a v_des' + (m b^2 + J) tan(psi) psi' v) / (D^2 cos^2 psi), tau_d = r F_d, with
  v_des' = v_fd' + K1 (v_fd - v).  z_fd' is the backward difference between control ticks.
"""
from __future__ import annotations

import math
from typing import Literal, Optional

import numpy as np

from ..config import Finite, PositiveFloat, deg
from ..geometry import rot2
from .base import Controller, ControllerSpec, register_controller


def unit(a: float) -> np.ndarray:
    return np.array([math.cos(a), math.sin(a)])


def perp(a: float) -> np.ndarray:
    return np.array([-math.sin(a), math.cos(a)])


def formation(leader_pose, follower_state, d: float) -> tuple[float, float]:
    """(L_lf, theta_lf) of (5.92a-d)."""
    xl, yl, pl = leader_pose[:3]
    xf, yf, pf = follower_state[:3]
    B = np.array([xl, yl]) - d * unit(pl)
    A = np.array([xf, yf]) + d * unit(pf)
    rel = A - B
    return float(np.hypot(*rel)), float(math.remainder(math.atan2(rel[1], rel[0]) - pl, 2 * math.pi))


class CarLeaderFollowerSpec(ControllerSpec):
    type: Literal["car_leader_follower"]
    rate_hz: PositiveFloat = 100.0
    L_d_m: PositiveFloat = 1.0
    theta_d_deg: Finite = 180.0
    K_x: PositiveFloat = 2.0
    K1: PositiveFloat = 10.0
    K2: PositiveFloat = 10.0
    leader_d_m: Optional[PositiveFloat] = None      # d of the leader (default: the follower's)


@register_controller
class CarLeaderFollower(Controller):
    type_name = "car_leader_follower"
    spec_model = CarLeaderFollowerSpec
    drives = ("car_bicycle_dynamic",)
    torque_capable = True

    def reset(self) -> None:
        self._last = None        # (t, v_fd, psi_fd)

    def desired_front_point(self, ref) -> tuple[np.ndarray, np.ndarray]:
        """A_d and A_d' from the leader's pose and motion."""
        s, rb = self.spec, self.robot
        d_l = rb.d if s.leader_d_m is None else s.leader_d_m
        xl, yl, pl = ref.pose[:3]
        vl, wl = float(ref.twist[0]), float(ref.twist[-1])
        a = deg(s.theta_d_deg) + pl
        B = np.array([xl, yl]) - d_l * unit(pl)
        dB = vl * unit(pl) - d_l * wl * perp(pl)
        return B + s.L_d_m * unit(a), dB + s.L_d_m * wl * perp(a)

    def command(self, belief, reference, t):
        s, rb = self.spec, self.robot
        x = np.asarray(belief.state, dtype=float)
        A = x[:2] + rb.d * unit(x[2])
        A_d, dA_d = self.desired_front_point(reference.sample(t))
        q = rot2(x[2]).T @ (dA_d + s.K_x * (A_d - A))           # (v, v tan psi) wanted, follower frame
        v_fd = float(q[0])
        psi_fd = float(np.clip(math.atan2(q[1], abs(v_fd)) if v_fd != 0.0 else 0.0, -rb.max_steer, rb.max_steer))
        if self._last is None or t <= self._last[0]:
            dv_fd = dpsi_fd = 0.0
        else:
            dt = t - self._last[0]
            dv_fd, dpsi_fd = (v_fd - self._last[1]) / dt, (psi_fd - self._last[2]) / dt
        self._last = (t, v_fd, psi_fd)
        v, psi = x[3], x[4]
        psi_dot = dpsi_fd + s.K2 * (psi_fd - psi)
        u_s = rb.T / rb.K * (psi_dot + psi / rb.T)
        mbj, a, gain = rb.speed_coefficients(psi)
        F_d = (a * (dv_fd + s.K1 * (v_fd - v)) + mbj * math.tan(psi) * psi_dot * v) / gain
        return np.array([rb.r * F_d, u_s])
