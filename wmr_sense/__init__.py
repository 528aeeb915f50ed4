"""wmr-sense: simulated sensors, pose estimators and the book's controllers for wheeled mobile robots."""
from __future__ import annotations

import ctypes
import sys

__version__ = "0.1.0"

LIBUSB_HINT = (
    "error: wmr-sense needs the system library libusb-1.0 for Open3D; install the Debian package "
    "libusb-1.0-0 (as root: apt-get install -y libusb-1.0-0), or run `make setup`"
)


def libusb_available() -> bool:
    """True when the shared library Open3D loads at import time can be found."""
    try:
        ctypes.CDLL("libusb-1.0.so.0")
        return True
    except OSError:
        return sys.platform != "linux"


if not libusb_available():  # one clear line instead of an ImportError deep inside Open3D
    raise SystemExit(LIBUSB_HINT)
