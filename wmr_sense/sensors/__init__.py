"""Sensors: the noise library and every simulated device."""
from .base import (SENSOR_TYPES, FailureWindow, Measurement, MeasurementModel, MountSpec, RayRequest,
                   RaySensor, Sensor, SensorSpec, Truth, register_sensor)
from .loader import MountEntry, load_sensor_file, mounted_sensor, sensor_from_dict

__all__ = ["SENSOR_TYPES", "FailureWindow", "Measurement", "MeasurementModel", "MountSpec", "RayRequest", "RaySensor", "Sensor",
           "SensorSpec", "Truth", "register_sensor", "MountEntry", "load_sensor_file", "mounted_sensor",
           "sensor_from_dict"]
