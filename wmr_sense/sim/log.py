"""The time-stamped log of a run: signals at the log rate, every measurement, every event."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq


@dataclass
class RunLog:
    """Columns of signals (one row per log tick), measurements (one row each) and events."""

    state_names: tuple[str, ...]
    input_names: tuple[str, ...]
    rows: list = field(default_factory=list)
    measurements: list = field(default_factory=list)
    updates: list = field(default_factory=list)
    events: list = field(default_factory=list)

    def signal(self, t, truth_state, belief_state, belief_cov, ref_pose, u) -> None:
        cov = np.full(3, np.nan) if belief_cov is None else np.diag(belief_cov)[:3]
        self.rows.append(np.concatenate([[t], truth_state, belief_state, cov, ref_pose, u]))

    def measurement(self, m) -> None:
        self.measurements.append(m)

    def event(self, t: float, kind: str, **info) -> None:
        self.events.append({"time_s": float(t), "kind": kind, **info})

    def signal_columns(self) -> list[str]:
        s, u = self.state_names, self.input_names
        return (["time_s"] + [f"true_{n}" for n in s] + [f"est_{n}" for n in s]
                + ["est_var_x", "est_var_y", "est_var_phi", "ref_x", "ref_y", "ref_phi"] + [f"u_{n}" for n in u])

    def signals(self) -> dict[str, np.ndarray]:
        arr = np.asarray(self.rows, dtype=float).reshape(-1, len(self.signal_columns()))
        return {c: arr[:, i] for i, c in enumerate(self.signal_columns())}

    def write_parquet(self, folder: Path) -> list[Path]:
        sig = pa.table({k: pa.array(v) for k, v in self.signals().items()})
        p1 = folder / "signals.parquet"
        pq.write_table(sig, p1)
        meas = pa.table({
            "time_s": pa.array([m.time_s for m in self.measurements], pa.float64()),
            "sensor": pa.array([m.sensor for m in self.measurements], pa.string()),
            "valid": pa.array([m.valid for m in self.measurements], pa.bool_()),
            "unit": pa.array([m.unit for m in self.measurements], pa.string()),
            "value": pa.array([np.atleast_1d(np.asarray(m.value, dtype=float)).ravel().tolist()
                               for m in self.measurements], pa.list_(pa.float64())),
        })
        p2 = folder / "measurements.parquet"
        pq.write_table(meas, p2)
        return [p1, p2]
