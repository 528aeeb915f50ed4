"""A small closed loop for controller tests: controller + robot step, truth fed as the belief
(no simulator, no sensors), so the tests do not depend on wmr_sense.sim."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from wmr_sense.control.base import make_controller
from wmr_sense.control.references import make_reference
from wmr_sense.robots import Footprint, Limits
from wmr_sense.belief import Belief

FOOT = Footprint("circle", 0.3, radius_m=0.2)


@dataclass
class Run:
    t: np.ndarray
    x: np.ndarray      # states, one row per time (len(t))
    u: np.ndarray      # commands, one row per step (len(t) - 1)


def simulate(controller, robot, reference, x0, duration_s: float, dt: float, control_every: int = 1) -> Run:
    """Zero-order hold at ``dt * control_every``; the plant steps with ``dt``."""
    n = int(round(duration_s / dt))
    xs = np.zeros((n + 1, len(x0)))
    us = []
    x = np.asarray(x0, dtype=float)
    xs[0] = x
    u = None
    controller.reset()
    for k in range(n):
        t = k * dt
        if k % control_every == 0:
            b = Belief(t, x.copy())
            u = np.asarray(controller.command(b, reference, t), dtype=float)
        us.append(u)
        kwargs = {"t": t} if getattr(robot, "step_takes_time", False) else {}
        x = np.asarray(robot.step(x, u, dt, **kwargs), dtype=float)
        xs[k + 1] = x
    return Run(np.arange(n + 1) * dt, xs, np.array(us))


def build(controller: dict, robot, reference: dict):
    return make_controller(controller, robot, "<test>"), make_reference(reference, "<test>")


def diff_drive(r=0.05, a=0.2, limits=None):
    from wmr_sense.robots import DiffDrive

    return DiffDrive(r, a, FOOT, limits or Limits())


def dynamic_diff_drive(**geometry):
    """The (3.30) plant; keyword arguments override the geometry (book yaw gain by default)."""
    from wmr_sense.robots.dynamic_diff_drive import DynamicDiffDrive, DynamicDiffDriveGeometry

    g = dict(wheel_radius_m=0.05, half_track_m=0.2, mass_kg=10.0, inertia_kg_m2=2.0)
    g.update(geometry)
    return DynamicDiffDrive(DynamicDiffDriveGeometry(**g), FOOT, Limits())


def dynamic_omni(**geometry):
    """The (3.77) omni plant with the T7 (Watanabe) parameters unless overridden."""
    from wmr_sense.robots.dynamic_omni3 import DynamicOmni3, DynamicOmni3Geometry

    return DynamicOmni3(DynamicOmni3Geometry(**geometry), FOOT, Limits())


T7_REFERENCE = {"type": "azimuth_line", "start": [0.0, 0.0], "azimuth_deg": 45.0, "speed_m_s": 0.05,
                "ramp_s": 2.0, "duration_s": 20.0, "heading_keyframes": [[0, 0], [10, 0], [20, 90]]}


def rear_car(steer_deg=40.0, rate_deg=200.0):
    """Rear-drive car (2.52), D = 0.5 m, with steering-angle and steering-rate limits."""
    from wmr_sense.robots import CarRear

    return CarRear(0.1, 0.5, 0.2, FOOT, Limits(steer_angle=np.radians(steer_deg), steer_rate=np.radians(rate_deg)))
