"""Importing this module loads the whole simulator (world, every sensor, estimator and
controller module).  The local pool's fork server preloads it, so workers fork with it already
imported; Dask workers preload it (``LocalCluster(preload=...)`` here, ``dask worker --preload
wmr_sense.studies.warm`` on a cluster).  Imports dominate a worker's first trial (seconds)."""
from ..control.base import _import_controller_modules
from ..estimators.base import _import_estimator_modules
from ..sensors.loader import _import_sensor_modules
from ..sim import run, scenario  # noqa: F401
from ..world import world  # noqa: F401

_import_sensor_modules()
_import_estimator_modules()
_import_controller_modules()
