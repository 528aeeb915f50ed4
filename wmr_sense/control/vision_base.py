"""The contract between the loop and a controller fed from images (book Chapter 9).

The loop hands every measurement, when it is *delivered* (its time stamp plus the sensor's
latency), to a controller that implements :class:`MeasurementObserver`.  A
:class:`VisionController` keeps the latest valid reading of the one feature camera it names
(``camera``: a scenario sensor name, usually a ``feature_camera``) and commands from it at its own
rate: the visual loop (the camera's rate) and the execution loop (the controller's rate) are
separate (book N10: 33 ms and 7.5 ms), the controller holds the last frame between frames, and a
missed detection leaves the previous frame in place (``frames_missed`` counts them).
"""
from __future__ import annotations

from typing import Optional, Protocol, runtime_checkable

import numpy as np
from pydantic import Field

from .base import Controller, ControllerSpec


@runtime_checkable
class MeasurementObserver(Protocol):
    def observe(self, measurement) -> None:
        """A measurement delivered to the controller (after the sensor's latency)."""


class VisionControllerSpec(ControllerSpec):
    camera: str = Field(min_length=1)          # the scenario's sensor that reads the features
    max_frame_age_s: float = Field(0.5, gt=0.0)  # older frames: stop (zero command)


class VisionController(Controller):
    """Base of the image-based laws: :meth:`command` calls :meth:`command_from` with the latest
    frame, or returns the robot's stop command before the first frame and when the last one is
    older than ``max_frame_age_s``."""

    spec_model = VisionControllerSpec

    def reset(self) -> None:
        self.frame = None
        self.frames_seen = 0
        self.frames_missed = 0

    def reads(self, sensor: str) -> bool:
        """Only its camera's frames change its commands (``protocols.ReadsSensors``)."""
        return sensor == self.spec.camera

    def observe(self, measurement) -> None:
        if measurement.sensor != self.spec.camera:
            return
        if measurement.valid:
            self.frame = measurement
            self.frames_seen += 1
        else:
            self.frames_missed += 1

    def stop(self) -> np.ndarray:
        return np.zeros(len(self.robot.input_names))

    def command(self, belief, reference, t: float) -> np.ndarray:
        f = self.frame
        if f is None or t - f.time_s > self.spec.max_frame_age_s:
            return self.stop()
        return self.command_from(np.asarray(f.value, dtype=float), f, belief, t)

    def command_from(self, value: np.ndarray, frame, belief, t: float) -> np.ndarray:
        raise NotImplementedError

    @property
    def latest(self) -> Optional[object]:
        return self.frame


class SteeredVisionSpec(VisionControllerSpec):
    v_m_s: float = Field(0.4, gt=0.0, le=1.0e3)
    k_steer: float = Field(8.0, gt=0.0, le=1.0e6)


class SteeredVisionController(VisionController):
    """A law for a car (``car_rear``) that computes tan(psi_d) from the frame
    (:meth:`tan_steering`); the car takes the steering *rate*, so the wheel is turned toward
    psi_d with psi' = k_steer (psi_d - psi), psi (the steering joint) from the belief, at the
    constant speed ``v_m_s``."""

    spec_model = SteeredVisionSpec
    drives = ("car_rear",)

    def tan_steering(self, value: np.ndarray) -> float:
        raise NotImplementedError

    def steering_angle(self, value: np.ndarray) -> float:
        m = self.robot.limits.steer_angle
        return float(np.clip(np.arctan(self.tan_steering(value)), -m, m))

    def command_from(self, value, frame, belief, t):
        psi_d = self.steering_angle(value)
        return np.array([self.spec.v_m_s, self.spec.k_steer * (psi_d - belief.state[3])])
