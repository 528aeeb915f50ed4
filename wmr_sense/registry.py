"""Plug-in registries: sensors, estimators, controllers and references register under their
``type`` name with their kind's class decorator (``register_sensor``, ``register_estimator``,
``register_controller``, ``register_reference``) when their module is imported, robot models
under their ``model`` name with ``register_robot``; a file's ``type:`` (``model:``) picks the
class.

Other packages add types through the entry-point group ``wmr_sense.plugins``: each entry names a
module, imported (once per process) before the first type is looked up, so every command and
the Python interface see the plug-ins (see ``docs/extending.md``)."""
from __future__ import annotations

import functools
import importlib
import pkgutil
from typing import Any

from .errors import ConfigError, WmrSenseError, shown

PLUGIN_GROUP = "wmr_sense.plugins"


def import_all(package: str, skip: tuple[str, ...] = ()) -> None:
    """Import every module of ``package`` (except ``skip``) so that its types register."""
    pkg = importlib.import_module(package)
    for info in pkgutil.iter_modules(pkg.__path__):
        if info.name not in skip:
            importlib.import_module(f"{package}.{info.name}")


@functools.lru_cache(maxsize=None)
def load_plugins() -> tuple[str, ...]:
    """Import the module of every ``wmr_sense.plugins`` entry point (installed packages'
    plug-ins); returns the modules imported.  One that fails to import is a WmrSenseError
    naming it."""
    from importlib.metadata import entry_points

    modules = sorted({ep.value for ep in entry_points(group=PLUGIN_GROUP)})
    for module in modules:
        try:
            importlib.import_module(module.partition(":")[0])
        except Exception as exc:
            raise WmrSenseError(f"the plug-in module '{module}' (entry point group {PLUGIN_GROUP}) failed "
                                f"to import: {type(exc).__name__}: {exc}") from None
    return tuple(modules)


def find_type(registry: dict[str, type], data: Any, file: str, field: str, what: str) -> type:
    """The class named by ``data['type']``, or a ConfigError at ``field`` listing the allowed names
    (installed plug-ins are loaded first, see ``load_plugins``)."""
    load_plugins()
    kind = data.get("type") if isinstance(data, dict) else None
    if not isinstance(kind, str) or kind not in registry:
        allowed = ", ".join(sorted(registry)) or "none registered"
        raise ConfigError(file, f"{field}.type" if field else "type",
                          f"unknown {what} type {shown(kind)} (allowed: {allowed})")
    return registry[kind]
