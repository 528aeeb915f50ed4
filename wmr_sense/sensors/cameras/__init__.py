"""Cameras: pinhole and catadioptric (hyperbolic, parabolic, spherical, unified) models, the
physical mirror tracer, per-pixel rendering in mesh worlds, unwarping and landmark bearings.
Importing the package registers the ``pinhole_camera`` and ``omni_camera`` sensor types."""
from .sensor import CameraSensor, OmniCameraSensor, PinholeCameraSensor, build_omni, build_pinhole

__all__ = ["CameraSensor", "OmniCameraSensor", "PinholeCameraSensor", "build_omni", "build_pinhole"]
