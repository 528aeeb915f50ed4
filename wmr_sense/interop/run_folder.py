"""A run's output folder read back: its signals, its measurements and the sensors' descriptions."""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import ConfigError


@dataclass
class RunFolder:
    path: Path
    summary: dict
    signals: dict[str, np.ndarray]     # column -> values (one row per log tick)
    measurements: list[dict]           # one dict per reading (time_s, sensor, valid, unit, value, extra, cov)
    sensors: dict[str, dict]           # name -> description (type, unit, mount, beams, ...)

    def readings(self, sensor: str) -> list[dict]:
        return [m for m in self.measurements if m["sensor"] == sensor]


def read_run_folder(path: str | Path, option: str = "RUN_DIR") -> RunFolder:
    """A folder ``wmr-sense run`` wrote, or a ConfigError naming what is missing."""
    import pyarrow.parquet as pq

    from ..sim.log import SENSORS_METADATA_KEY

    p = Path(path)
    for name in ("summary.json", "signals.parquet", "measurements.parquet"):
        if not (p / name).is_file():
            raise ConfigError(str(p), option, f"not a run folder (no {name}; give a folder 'wmr-sense run' wrote)")
    try:
        summary = json.loads((p / "summary.json").read_text())
        sig = pq.read_table(p / "signals.parquet")
        meas = pq.read_table(p / "measurements.parquet")
    except (OSError, ValueError) as exc:
        raise ConfigError(str(p), option, f"cannot read the run's logs: {exc.__class__.__name__}") from None
    meta = (meas.schema.metadata or {}).get(SENSORS_METADATA_KEY)
    if meta is None or "value_shape" not in meas.column_names:
        raise ConfigError(str(p), option, "the run's measurements.parquet has no sensor descriptions "
                                          "(written by an older wmr-sense: run the scenario again)")
    rows = meas.to_pylist()
    for r in rows:
        r["value"] = np.asarray(r["value"], dtype=float).reshape(r.pop("value_shape"))
        r["extra"] = json.loads(r["extra"])
        r["cov"] = np.asarray(r["cov"], dtype=float) if r["cov"] else None
    signals = {c: sig.column(c).to_numpy() for c in sig.column_names}
    return RunFolder(p, summary, signals, rows, json.loads(meta))
