"""The time-stamped log of a run: signals at the log rate, every measurement, every event."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


COV_TERMS = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)]
COV_COLUMNS = ["est_cov_xx", "est_cov_xy", "est_cov_xphi", "est_cov_yy", "est_cov_yphi", "est_cov_phiphi"]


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
        if belief_cov is None:
            cov = np.full(len(COV_TERMS), np.nan)
        else:
            c = np.asarray(belief_cov, dtype=float)
            cov = np.array([c[i, j] for i, j in COV_TERMS])
        self.rows.append(np.concatenate([[t], truth_state, belief_state, cov, ref_pose, u]))

    def measurement(self, m) -> None:
        self.measurements.append(m)

    def event(self, t: float, kind: str, **info) -> None:
        self.events.append({"time_s": float(t), "kind": kind, **info})

    def signal_columns(self) -> list[str]:
        s, u = self.state_names, self.input_names
        return (["time_s"] + [f"true_{n}" for n in s] + [f"est_{n}" for n in s]
                + COV_COLUMNS + ["ref_x", "ref_y", "ref_phi"] + [f"u_{n}" for n in u])

    def pose_covariances(self) -> np.ndarray:
        """(N, 3, 3) pose covariances of the estimate at the log ticks (nan without one)."""
        sig = self.signals()
        n = sig["time_s"].shape[0]
        out = np.empty((n, 3, 3))
        for (i, j), col in zip(COV_TERMS, COV_COLUMNS):
            out[:, i, j] = out[:, j, i] = sig[col]
        return out

    def signals(self) -> dict[str, np.ndarray]:
        arr = np.asarray(self.rows, dtype=float).reshape(-1, len(self.signal_columns()))
        return {c: arr[:, i] for i, c in enumerate(self.signal_columns())}

    def write_parquet(self, folder: Path) -> list[Path]:
        import pyarrow as pa          # only when writing: a study's trials never write (~0.1 s)
        import pyarrow.parquet as pq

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
