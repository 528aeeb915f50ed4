"""Kinematic models of the book's drives (Tzafestas 2014, Ch. 2) and their robot files.

``load_robot(path_or_mapping)`` builds one from YAML; ``ROBOT_TYPES`` lists the model types.
"""
from __future__ import annotations

from .base import Footprint, LinearDriveModel, Limits, RobotModel, rk4, se2_exp_step
from .car import PSI_MAX_RAD, BicycleModel, CarFront, CarRear, FrontDriveBicycle, pure_pursuit_steering
from .diff_drive import DiffDrive
from .loader import ROBOT_TYPES, load_robot
from .mecanum import Mecanum
from .omni3 import LAYOUTS_DEG, Omni3
from .tricycle import Tricycle
from . import dynamic_diff_drive, dynamic_omni3  # noqa: E402,F401  (register the dynamic plants)

__all__ = [
    "ROBOT_TYPES", "LAYOUTS_DEG", "PSI_MAX_RAD", "BicycleModel", "CarFront", "CarRear", "DiffDrive",
    "Footprint", "FrontDriveBicycle", "Limits", "LinearDriveModel", "Mecanum", "Omni3", "RobotModel",
    "Tricycle", "load_robot", "pure_pursuit_steering", "rk4", "se2_exp_step",
]
