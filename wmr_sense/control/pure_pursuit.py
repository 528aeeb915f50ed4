"""Pure-pursuit path following for the rear-drive car (Example 2.3, (2.57a-c))."""
from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field

from ..config import PositiveFloat
from ..robots.car import pure_pursuit_steering
from .base import Controller, ControllerSpec, register_controller
from .common import steering_input


class PurePursuitSpec(ControllerSpec):
    type: Literal["pure_pursuit"]
    lookahead_m: PositiveFloat = 1.0        # L
    speed_m_s: PositiveFloat | None = None  # default: the reference's speed at the goal point
    search_horizon_s: PositiveFloat = 20.0  # how far along the reference to look for the goal point
    search_points: int = Field(400, ge=2, le=100_000)
    steer_horizon_s: PositiveFloat = 0.1


@register_controller
class PurePursuit(Controller):
    """Goal point: the first reference point at least L from the rear axle (searched along the
    reference from time t); eps its bearing from the heading; (2.57b) psi = atan((2D/L) sin eps),
    i.e. the rear axle moves on the circle of curvature (2.57a) 2 sin(eps)/L = 2 d/L^2 (2.57c)
    through the goal point.  Drive: ``car_rear``; steering limits apply."""

    type_name = "pure_pursuit"
    spec_model = PurePursuitSpec
    drives = ("car_rear",)

    def goal_point(self, pose, reference, t):
        s = self.spec
        times = t + np.linspace(0.0, s.search_horizon_s, s.search_points)
        for tt in times:
            r = reference.sample(tt)
            dist = float(np.hypot(*(r.pose[:2] - pose[:2])))
            if dist >= s.lookahead_m:
                return r, dist
        return r, dist

    def command(self, belief, reference, t):
        s, pose = self.spec, belief.pose
        r, dist = self.goal_point(pose, reference, t)
        eps = float(np.arctan2(r.pose[1] - pose[1], r.pose[0] - pose[0]) - pose[2])
        psi = pure_pursuit_steering(self.robot.wheelbase, max(dist, 1e-9), eps)
        v = s.speed_m_s if s.speed_m_s is not None else float(r.twist[0])
        return steering_input(self.robot, v, psi, belief.state, s.steer_horizon_s)
