"""What the importers share: reading an XML file with one-line errors, poses for a YAML file."""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from ..errors import ConfigError
from ..geometry import rpy_of


def xml_root(path: Path, file: str) -> ET.Element:
    """The root element of the XML file at ``path``; a broken or unreadable file is a ConfigError."""
    try:
        return ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise ConfigError(file, "", f"not valid XML: {exc}") from None
    except OSError as exc:
        raise ConfigError(file, "", f"cannot read: {exc.strerror or exc}") from None


def rpy_deg(R: np.ndarray) -> list[float]:
    """R = Rz(yaw) Ry(pitch) Rx(roll) -> [roll, pitch, yaw] in degrees, rounded for a YAML file."""
    return [round(math.degrees(a), 9) + 0.0 for a in rpy_of(R)]      # + 0.0: no -0.0
