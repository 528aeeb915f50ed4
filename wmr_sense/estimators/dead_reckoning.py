"""Dead reckoning from wheel-encoder ticks (book Sec 12.5): the honest estimator without a filter.

Each valid encoder reading is differenced with the previous valid one (ticks are cumulative, so a
lost reading only coarsens the step), turned into a body increment by
:func:`wmr_sense.sensors.odometry.body_increment` and integrated at the midpoint heading.  The
covariance grows as P <- F P F^T + G Q G^T with Q from :class:`OdometryNoise` (growing with the
distance travelled), plus its time floor at every predict.  Commands are not used.
"""
from __future__ import annotations

from typing import Literal, Optional

import numpy as np
from pydantic import Field

from ..belief import Belief
from ..config import PositiveFloat
from ..errors import ConfigError
from ..kinematics import odometry_jacobians
from ..sensors.encoders import WheelEncoders
from ..sensors.odometry import body_increment, integrate, ticks_to_angle
from .base import Estimator, EstimatorSpec, UpdateReport, fill_velocity_states, initial_twist, register_estimator
from .motion import OdometryNoise


class OdometrySpec(EstimatorSpec):
    type: Literal["odometry"]
    encoders: Optional[str] = None          # mounted sensor name; default the only wheel_encoders
    wheelbase_ratio: PositiveFloat = 1.0    # e_b = b_actual / b_nominal assumed by the odometry
    use_steering: bool = False              # car_rear: heading from the steering angle (12.20)
    book_form: bool = False                 # car_rear: the printed (12.19b) with 1/D
    noise: OdometryNoise = Field(default_factory=OdometryNoise)


@register_estimator
class Odometry(Estimator):
    type_name = "odometry"
    spec_model = OdometrySpec

    def __init__(self, spec, robot, sensors, world, initial, file="<inline>"):
        super().__init__(spec, robot, sensors, world, initial, file)
        names = [n for n, s in sensors.items() if isinstance(s, WheelEncoders)]
        if spec.encoders is not None:
            if spec.encoders not in names:
                raise ConfigError(file, "estimator.encoders",
                                  f"no wheel_encoders sensor named {spec.encoders!r} (mounted: {names})")
            names = [spec.encoders]
        if len(names) != 1:
            raise ConfigError(file, "estimator.encoders",
                              f"name the wheel_encoders sensor to use (found {names or 'none'})")
        self.encoder_name = names[0]
        self.counts_per_rev = sensors[self.encoder_name].spec.counts_per_rev
        if spec.noise.wheel_slip_sigma_m_per_sqrt_m > 0.0 and robot.half_track is None:
            raise ConfigError(file, "estimator.noise.wheel_slip_sigma_m_per_sqrt_m",
                              "wheel slip needs a differential drive's half track (this drive has none)")
        self.initial = initial
        self.reset(None)

    def reset(self, rng) -> None:
        """Start of a run: back at the initial belief (a loaded scenario runs again from it)."""
        initial = self.initial
        self.state = np.array(initial.state, dtype=float)
        self.cov = np.zeros((3, 3)) if initial.cov is None else np.array(initial.cov, dtype=float)
        self.last_ticks = None
        self.twist = initial_twist(initial)
        self.last_t = None

    def predict(self, u, dt, t):
        self.cov = self.cov + self.spec.noise.time_cov(dt)

    def update(self, m) -> Optional[UpdateReport]:
        if m.sensor != self.encoder_name:
            return None
        if not m.valid:
            return UpdateReport(m.sensor, accepted=False, dim=0)
        ticks = np.asarray(m.value, dtype=np.int64)
        if self.last_ticks is not None:
            dtheta = ticks_to_angle(ticks - self.last_ticks, self.counts_per_rev)
            inc = body_increment(self.robot, dtheta, m.extra.get("steer_angle_rad"), self.spec.wheelbase_ratio,
                                 self.spec.use_steering, self.spec.book_form)
            F, G = odometry_jacobians(self.state[:3], inc)
            Q = self.spec.noise.increment_cov(inc, half_track=self.robot.half_track)
            self.cov = F @ self.cov @ F.T + G @ Q @ G.T
            self.state[:3] = integrate(self.state[:3], inc)
            if self.last_t is not None and m.time_s > self.last_t:
                self.twist = inc / (m.time_s - self.last_t)
        if "steer_angle_rad" in m.extra and self.state.size > 3:
            self.state[3] = m.extra["steer_angle_rad"]
        self.last_ticks, self.last_t = ticks, m.time_s
        return UpdateReport(m.sensor, accepted=True, dim=0)

    def belief(self, t):
        state = self.state.copy()
        fill_velocity_states(state, self.robot.state_names, self.twist)
        return Belief(t, state, self.cov.copy(), self.twist.copy())
