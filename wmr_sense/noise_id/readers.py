"""Static sensor logs -> checked columns: CSV, Parquet, and ROS 2 bags / MCAP (``sensor_msgs/Imu``).

A log is a table of named columns and, where it has one, a time column (seconds).  CSV and
Parquet: the time column is the first of ``time_s``, ``t``, ``time``, ``stamp``, ``timestamp``
that the table has; without one the caller gives the sample rate.  A ROS 2 bag (a folder with
``metadata.yaml``, sqlite3 or MCAP storage) or a bare ``.mcap`` file is read with ``rosbags``:
the messages of one ``sensor_msgs/msg/Imu`` topic become the columns ``angular_velocity.x|y|z``
and ``linear_acceleration.x|y|z``, stamped by ``header.stamp`` (the receive time where a stamp is
zero).  Every problem is a :class:`ConfigError` naming the file and the column (or ``time``).
"""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import ConfigError

TIME_COLUMNS = ("time_s", "t", "time", "stamp", "timestamp")
IMU_FIELDS = ("angular_velocity", "linear_acceleration")
GAP_FACTOR = 1.5            # a step longer than this many nominal periods is a gap
MAX_CSV_BYTES = 2 * 1024 ** 3


@dataclass
class Log:
    """A read log: ``time_s`` (None when the file has no time column) and its columns."""

    file: str
    columns: dict[str, np.ndarray]
    time_s: np.ndarray | None = None
    notes: list[str] = field(default_factory=list)

    def column(self, name: str) -> np.ndarray:
        """One numeric column, or ConfigError naming what the log has."""
        if name not in self.columns:
            have = ", ".join(sorted(self.columns)) or "none"
            raise ConfigError(self.file, name, f"no such column (the log has: {have})")
        return self.columns[name]

    def finite_column(self, name: str) -> np.ndarray:
        """A column without NaN/inf, or ConfigError naming the first bad row."""
        v = self.column(name)
        bad = np.flatnonzero(~np.isfinite(v))
        if bad.size:
            raise ConfigError(self.file, name, f"{bad.size} missing or non-finite values (NaN), the first at "
                                               f"row {int(bad[0]) + 1}; a static log must be complete")
        return v


def read_log(path, topic: str | None = None) -> Log:
    """Read ``path`` by its kind: a ROS 2 bag folder or ``.mcap``, ``.parquet``, else CSV."""
    p = Path(path)
    file = str(path)
    if not p.exists():
        raise ConfigError(file, "-", "no such file or folder")
    if p.is_dir() or p.suffix.lower() in (".mcap", ".db3"):
        return _read_bag(p, file, topic)
    if p.suffix.lower() in (".parquet", ".pq"):
        return _read_parquet(p, file)
    return _read_csv(p, file)


def _numeric(values, file: str, name: str) -> np.ndarray:
    try:
        return np.array([float(v) if str(v).strip() != "" else math.nan for v in values], dtype=float)
    except ValueError:
        bad = next(i for i, v in enumerate(values) if not _is_number(v))
        raise ConfigError(file, name, f"row {bad + 1}: {str(values[bad])[:40]!r} is not a number") from None


def _is_number(v) -> bool:
    try:
        float(v)
        return True
    except ValueError:
        return str(v).strip() == ""


def _split_time(file: str, cols: dict[str, np.ndarray], notes: list[str]) -> Log:
    tname = next((c for c in TIME_COLUMNS if c in cols), None)
    time = cols.pop(tname) if tname is not None else None
    if time is not None:
        bad = np.flatnonzero(~np.isfinite(time))
        if bad.size:
            raise ConfigError(file, tname, f"missing or non-finite time stamp at row {int(bad[0]) + 1}")
    return Log(file, cols, time, notes)


def _read_csv(p: Path, file: str) -> Log:
    try:
        if p.stat().st_size > MAX_CSV_BYTES:
            raise ConfigError(file, "-", "file too large for a CSV log (> 2 GiB); use Parquet")
        with open(p, newline="") as f:
            rows = list(csv.reader(line for line in f if not line.lstrip().startswith("#")))
    except UnicodeDecodeError:
        raise ConfigError(file, "-", "not a text CSV file") from None
    except OSError as exc:
        raise ConfigError(file, "-", f"cannot read: {exc.strerror or exc}") from None
    if not rows:
        raise ConfigError(file, "-", "empty file: expected a header row of column names and data rows")
    header = [h.strip() for h in rows[0]]
    if len(set(header)) != len(header) or any(h == "" for h in header):
        raise ConfigError(file, "-", "the header row must name every column once")
    data = rows[1:]
    for i, r in enumerate(data):
        if len(r) != len(header):
            raise ConfigError(file, "-", f"row {i + 1} has {len(r)} fields, the header {len(header)}")
    cols = {h: _numeric([r[j] for r in data], file, h) for j, h in enumerate(header)}
    return _split_time(file, cols, [])


def _read_parquet(p: Path, file: str) -> Log:
    import pyarrow as pa
    import pyarrow.parquet as pq

    try:
        table = pq.read_table(p)
    except (OSError, pa.ArrowException) as exc:
        raise ConfigError(file, "-", f"not a readable Parquet file ({str(exc)[:120]})") from None
    cols = {}
    for name in table.column_names:
        col = table.column(name)
        if pa.types.is_integer(col.type) or pa.types.is_floating(col.type) or pa.types.is_boolean(col.type):
            cols[name] = np.asarray(col.to_numpy(zero_copy_only=False), dtype=float)
    return _split_time(file, cols, [])


def _read_bag(p: Path, file: str, topic: str | None) -> Log:
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    try:
        reader = AnyReader([p], default_typestore=get_typestore(Stores.ROS2_HUMBLE))
        reader.open()
    except Exception as exc:       # rosbags raises its own error kinds for a folder or file that is not a bag
        raise ConfigError(file, "-", f"not a readable ROS 2 bag or MCAP file ({str(exc)[:160]})") from None
    try:
        imu = [c for c in reader.connections if c.msgtype == "sensor_msgs/msg/Imu"]
        names = sorted({c.topic for c in imu})
        if topic is not None:
            imu = [c for c in imu if c.topic == topic]
            if not imu:
                raise ConfigError(file, "--topic", f"no sensor_msgs/msg/Imu topic {topic!r} (the bag has: "
                                                   f"{', '.join(names) or 'none'})")
        elif len(names) != 1:
            raise ConfigError(file, "--topic", f"expected one sensor_msgs/msg/Imu topic, found "
                                               f"{', '.join(names) or 'none'}; name one with --topic")
        t, rows = [], []
        for conn, stamp_ns, raw in reader.messages(connections=imu):
            msg = reader.deserialize(raw, conn.msgtype)
            st = msg.header.stamp
            t.append(st.sec + st.nanosec * 1e-9 if (st.sec or st.nanosec) else stamp_ns * 1e-9)
            rows.append([getattr(getattr(msg, f), a) for f in IMU_FIELDS for a in "xyz"])
    finally:
        reader.close()
    arr = np.asarray(rows, dtype=float).reshape(-1, 6)
    cols = {f"{f}.{a}": arr[:, i * 3 + j] for i, f in enumerate(IMU_FIELDS) for j, a in enumerate("xyz")}
    return Log(file, cols, np.asarray(t, dtype=float), [f"topic {imu[0].topic}"])


def sample_times(log: Log, rate_hz: float | None, n: int) -> tuple[np.ndarray, float]:
    """(time stamps, rate) of ``n`` samples: checked stamps of the log (strictly increasing, no
    gaps), or ``n`` samples at ``rate_hz`` when the log has no time column.  With both, the
    stamps must agree with the rate within 1 %."""
    if log.time_s is None:
        if rate_hz is None:
            raise ConfigError(log.file, "time", f"the log has no time column ({', '.join(TIME_COLUMNS)}); "
                                                f"give the sample rate with --rate-hz")
        return np.arange(n) / rate_hz, float(rate_hz)
    t = log.time_s
    if t.size < 2:
        raise ConfigError(log.file, "time", f"{t.size} samples: a static log needs many")
    d = np.diff(t)
    dup = np.flatnonzero(d == 0)
    if dup.size:
        i = int(dup[0])
        raise ConfigError(log.file, "time", f"duplicate time stamp t = {t[i]:.9g} s at rows {i + 1} and {i + 2} "
                                            f"({dup.size} duplicates in all)")
    back = np.flatnonzero(d < 0)
    if back.size:
        i = int(back[0])
        raise ConfigError(log.file, "time", f"time goes back at row {i + 2}: {t[i + 1]:.9g} s after {t[i]:.9g} s "
                                            f"(stamps must increase)")
    period = float(np.median(d))
    gaps = np.flatnonzero(d > GAP_FACTOR * period)
    if gaps.size:
        i = int(gaps[0])
        raise ConfigError(log.file, "time", f"gap of {d[i]:.6g} s ({d[i] / period:.1f} periods) between "
                                            f"t = {t[i]:.9g} s and t = {t[i + 1]:.9g} s (rows {i + 1}-{i + 2}; "
                                            f"{gaps.size} gaps in all); Allan variance needs evenly spaced samples")
    rate = 1.0 / period
    if rate_hz is not None and abs(rate - rate_hz) > 0.01 * rate_hz:
        raise ConfigError(log.file, "--rate-hz", f"{rate_hz:g} Hz disagrees with the log's stamps ({rate:.6g} Hz)")
    return t, rate


__all__ = ["Log", "read_log", "sample_times", "TIME_COLUMNS"]
