"""Plug-in registries: sensors, estimators and controllers register under their ``type`` name
when their module is imported; a file's ``type:`` picks the class."""
from __future__ import annotations

import importlib
import pkgutil
from typing import Any

from .errors import ConfigError, shown


def import_all(package: str, skip: tuple[str, ...] = ()) -> None:
    """Import every module of ``package`` (except ``skip``) so that its types register."""
    pkg = importlib.import_module(package)
    for info in pkgutil.iter_modules(pkg.__path__):
        if info.name not in skip:
            importlib.import_module(f"{package}.{info.name}")


def find_type(registry: dict[str, type], data: Any, file: str, field: str, what: str) -> type:
    """The class named by ``data['type']``, or a ConfigError at ``field`` listing the allowed names."""
    kind = data.get("type") if isinstance(data, dict) else None
    if not isinstance(kind, str) or kind not in registry:
        allowed = ", ".join(sorted(registry)) or "none registered"
        raise ConfigError(file, f"{field}.type" if field else "type",
                          f"unknown {what} type {shown(kind)} (allowed: {allowed})")
    return registry[kind]
