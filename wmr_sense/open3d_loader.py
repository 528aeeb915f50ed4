"""Open3D for the modules that need it (ray casting, occupancy grids, camera rendering).

Open3D loads the system library libusb-1.0 when it is imported; without it the import fails deep
inside Open3D.  Importing ``o3d`` from here raises ``wmr_sense.errors.MissingSystemLibrary``
(an ``ImportError``) with one line naming the Debian package instead, and only in the modules that
need Open3D: ``import wmr_sense`` itself always works.
"""
from __future__ import annotations

import ctypes
import sys

from .errors import MissingSystemLibrary

LIBUSB_HINT = ("wmr-sense needs the system library libusb-1.0 for Open3D; install the Debian package "
               "libusb-1.0-0 (as root: apt-get install -y libusb-1.0-0), or run `make setup`")


def libusb_available() -> bool:
    """True when the shared library Open3D loads at import time can be found."""
    try:
        ctypes.CDLL("libusb-1.0.so.0")
        return True
    except OSError:
        return sys.platform != "linux"


if not libusb_available():
    raise MissingSystemLibrary(LIBUSB_HINT)

import open3d as o3d  # noqa: E402  (after the check, which is the point of this module)

__all__ = ["o3d", "LIBUSB_HINT", "libusb_available"]
