"""A run's tables as pandas DataFrames: the same columns as ``signals.parquet`` and
``measurements.parquet``, with each column's unit in ``DataFrame.attrs["units"]``."""
from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    import pandas as pd

    from .log import RunLog

# a state, input or reference name -> its unit (the robots' names: robots/*.py); covariance
# columns get the product of their two components' units
_UNITS = {"x": "m", "y": "m", "phi": "rad", "psi": "rad", "theta": "rad",
          "v": "m/s", "v1": "m/s", "vx": "m/s", "vy": "m/s", "vx_world": "m/s", "vy_world": "m/s",
          "omega": "rad/s", "psi_dot": "rad/s", "theta_w_dot": "rad/s",
          "volt_r": "V", "volt_l": "V", "tau_r": "N m", "tau_l": "N m",
          "tau1": "N m", "tau2": "N m", "tau3": "N m"}


def column_unit(column: str) -> str:
    """The unit of a signals column (``""`` for a name without a known unit)."""
    if column == "time_s":
        return "s"
    if column.startswith("est_cov_"):
        pair = column[len("est_cov_"):]
        a, b = (pair[0], pair[1:]) if pair[0] in "xy" else (pair[:3], pair[3:])
        ua, ub = _UNITS.get(a, ""), _UNITS.get(b, "")
        return f"{ua}^2" if ua == ub else f"{ua} {ub}"
    for prefix in ("true_", "est_", "ref_", "u_"):
        if column.startswith(prefix):
            return _UNITS.get(column[len(prefix):], "")
    return ""


def signals_frame(log: RunLog) -> pd.DataFrame:
    """One row per log tick: time, truth, estimate, its pose covariance, reference, input."""
    import pandas as pd

    frame = pd.DataFrame(log.signals())
    frame.attrs["units"] = {c: column_unit(c) for c in frame.columns}
    return frame


def measurements_frame(log: RunLog, sensors: dict[str, Any]) -> pd.DataFrame:
    """One row per reading: ``time_s`` (s), ``sensor``, ``valid``, ``unit`` (of that reading's
    values), ``value``, ``value_shape``, ``extra``, ``cov``; ``attrs["sensors"]`` describes each
    sensor (type, unit, mount, beams) as the Parquet file's metadata does."""
    import json

    from .log import SENSORS_METADATA_KEY, measurement_table

    table = measurement_table(log.measurements, sensors)
    frame: pd.DataFrame = table.to_pandas()
    frame.attrs["units"] = {"time_s": "s"}
    frame.attrs["sensors"] = json.loads(table.schema.metadata[SENSORS_METADATA_KEY])
    return frame
