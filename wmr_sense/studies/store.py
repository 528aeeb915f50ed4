"""The result store: one SQLite file per study (WAL mode), one transaction per finished trial.

A trial is stored the moment it finishes, so a killed study loses at most the trials that were
running.  One writer at a time (an exclusive lock file next to the store); readers (reports)
may read while a study runs.  The study hash is kept so a changed study is not mixed with the
results of the old one.  A new store appears whole (schema and meta) in one rename; an existing
file that is not a wmr-sense store - an empty one included - is refused, never taken for new.
"""
from __future__ import annotations

import errno
import fcntl
import json
import os
import sqlite3
import time
from pathlib import Path
from typing import Optional

import numpy as np

from .. import __version__
from ..errors import WmrSenseError

FORMAT_VERSION = "1"

SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS trials (
    key TEXT PRIMARY KEY,
    point_index INTEGER NOT NULL,
    point_key TEXT NOT NULL,
    params TEXT NOT NULL,
    replicate INTEGER NOT NULL,
    seed INTEGER NOT NULL,
    status TEXT NOT NULL CHECK (status IN ('ok', 'failed')),
    metrics TEXT NOT NULL,
    summary TEXT,
    error TEXT,
    wall_time_s REAL,
    cpu_time_s REAL,
    started_at REAL,
    finished_at REAL,
    worker TEXT,
    attempts INTEGER NOT NULL DEFAULT 1
);
"""


class StoreError(WmrSenseError):
    """The store cannot be opened or written (locked, corrupt, a different study, disk full)."""


def _json_default(o):
    """numpy scalars as Python numbers, arrays as lists, anything else by its text."""
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    return str(o)


def dumps(obj, sort_keys: bool = True) -> str:
    return json.dumps(obj, sort_keys=sort_keys, separators=(",", ":"), default=_json_default)


def _is_disk_full(exc: BaseException) -> bool:
    return (isinstance(exc, OSError) and exc.errno == errno.ENOSPC) or "full" in str(exc).lower()


def move_aside(path: Path) -> Optional[Path]:
    """Rename a store (and its -wal/-shm companions) out of the way; return the new name."""
    if not path.exists():
        return None
    stamp = time.strftime("%Y%m%dT%H%M%S", time.gmtime())
    target = path.with_name(f"{path.name}.replaced-{stamp}")
    for suffix in ("-wal", "-shm", ""):
        src = Path(str(path) + suffix)
        if src.exists():
            src.rename(Path(str(target) + suffix))
    return target


class Store:
    """A study's SQLite store.  Use :meth:`create_or_resume` to write, :meth:`read` to read."""

    def __init__(self, path: Path, conn: sqlite3.Connection, lock_fd: Optional[int] = None):
        self.path = path
        self.conn = conn
        self._lock_fd = lock_fd

    # ------------------------------------------------------------------ opening
    @staticmethod
    def _connect(path: Path, readonly: bool) -> sqlite3.Connection:
        try:
            if readonly:
                conn = sqlite3.connect(f"file:{path}?mode=ro", uri=True, timeout=5.0, isolation_level=None)
            else:
                conn = sqlite3.connect(str(path), timeout=2.0, isolation_level=None)
                conn.execute("PRAGMA journal_mode=WAL")
                conn.execute("PRAGMA synchronous=FULL")
            ok = conn.execute("PRAGMA quick_check").fetchone()[0]
        except sqlite3.OperationalError as exc:
            if "locked" in str(exc) or "busy" in str(exc):
                raise StoreError(f"{path} is locked by another process (another study or a tool "
                                 f"holding it open); wait for it to finish or close it") from None
            raise StoreError(f"cannot open the study store {path}: {exc}") from None
        except sqlite3.DatabaseError as exc:
            raise StoreError(f"{path} is not a readable study store ({exc}); it was left untouched - "
                             f"move it aside, or run the study with --new to start afresh") from None
        if ok != "ok":
            conn.close()
            raise StoreError(f"{path} is damaged (integrity check: {ok}); it was left untouched - "
                             f"run `wmr-sense study-report` to read what survives, or --new to start afresh")
        return conn

    @classmethod
    def read(cls, path: str | Path) -> "Store":
        path = Path(path)
        if not path.is_file():
            raise StoreError(f"no study store at {path}")
        conn = cls._connect(path, readonly=True)
        try:
            cls._verify(conn, path)
        except BaseException:
            conn.close()
            raise
        return cls(path, conn)

    @staticmethod
    def _verify(conn: sqlite3.Connection, path: Path) -> None:
        """Refuse an SQLite file that is not a wmr-sense store (an empty file is one too)."""
        try:
            tables = {r[0] for r in conn.execute("SELECT name FROM sqlite_master WHERE type='table'")}
            row = conn.execute("SELECT value FROM meta WHERE key='study_hash'").fetchone() if "meta" in tables else None
        except sqlite3.DatabaseError:
            tables, row = set(), None
        if row is None or "trials" not in tables:
            raise StoreError(f"{path} is not a wmr-sense study store (empty, or written by something else); "
                             f"it was left untouched - move it aside, or run the study with --new to start afresh")

    @classmethod
    def create_or_resume(cls, path: str | Path, study_hash: str, meta: dict, new: bool = False) -> "Store":
        """Open the store of a study for writing.  An existing store of the same study is
        resumed; one of a different study (or a damaged one) is refused unless ``new``, which
        moves it aside (nothing is deleted)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        lock_fd = cls._lock(path)
        try:
            if new:
                old = move_aside(path)
                if old is not None:
                    meta = dict(meta, replaced_store=str(old))
            if path.exists():
                probe = cls._connect(path, readonly=True)
                try:
                    cls._verify(probe, path)
                finally:
                    probe.close()
            else:
                cls._create(path, study_hash, meta)
            conn = cls._connect(path, readonly=False)
            store = cls(path, conn, lock_fd)
            stored = store._stored_hash()
        except BaseException:
            os.close(lock_fd)
            raise
        if stored != study_hash:
            store.close()
            raise StoreError(f"{path} holds the results of a different version of this study "
                             f"(stored hash {stored}, the study file now gives {study_hash}); "
                             f"run with --new to move the old store aside and start again, or use another --out")
        return store

    @staticmethod
    def _lock(path: Path) -> int:
        fd = os.open(str(path) + ".lock", os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.read(fd, 64).decode(errors="replace").strip() or "?"
            os.close(fd)
            raise StoreError(f"{path} is in use by another running study (pid {holder}); "
                             f"wait for it to finish or stop it") from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, str(os.getpid()).encode(), 0)
        return fd

    def _stored_hash(self) -> str:
        try:
            return self.conn.execute("SELECT value FROM meta WHERE key='study_hash'").fetchone()[0]
        except sqlite3.DatabaseError as exc:
            raise self._write_error(exc, "read the store") from None

    @classmethod
    def _create(cls, path: Path, study_hash: str, meta: dict) -> None:
        """A new store, complete with its schema and meta, appears at ``path`` in one rename
        (a store that exists is always a whole one)."""
        tmp = path.with_name(f".{path.name}.new-{os.getpid()}")
        entries = {"format_version": FORMAT_VERSION, "study_hash": study_hash,
                   "created_at": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
                   "package_version": __version__, **{k: dumps(v, sort_keys=False) for k, v in meta.items()}}
        try:
            tmp.unlink(missing_ok=True)
            conn = sqlite3.connect(str(tmp), isolation_level=None)
            try:
                conn.executescript(SCHEMA)
                with cls._Tx(conn):
                    conn.executemany("INSERT INTO meta (key, value) VALUES (?, ?)", entries.items())
            finally:
                conn.close()
            os.replace(tmp, path)
        except (sqlite3.DatabaseError, OSError) as exc:
            tmp.unlink(missing_ok=True)
            if _is_disk_full(exc):
                raise StoreError(f"the disk holding {path} is full: could not create the study store") from None
            raise StoreError(f"could not create the study store {path} ({exc})") from None

    # ------------------------------------------------------------------ writing
    class _Tx:
        def __init__(self, conn):
            self.conn = conn

        def __enter__(self):
            self.conn.execute("BEGIN IMMEDIATE")

        def __exit__(self, kind, exc, tb):
            if kind is None:
                self.conn.execute("COMMIT")
            elif self.conn.in_transaction:
                self.conn.execute("ROLLBACK")
            return False

    def transaction(self):
        return self._Tx(self.conn)

    def _write_error(self, exc: BaseException, what: str) -> StoreError:
        n = self.count()
        if _is_disk_full(exc):
            return StoreError(f"the disk holding {self.path} is full: could not {what}; the {n} trials "
                              f"stored before are safe - free some space and run the study again to resume")
        if "locked" in str(exc) or "busy" in str(exc):
            return StoreError(f"{self.path} is locked by another process: could not {what}; "
                              f"the {n} trials stored before are safe")
        return StoreError(f"could not {what} in {self.path} ({exc}); the {n} trials stored before are safe")

    def write_trial(self, trial, result: dict) -> None:
        """Store one finished trial (ok or failed) in its own transaction."""
        row = (trial.key, trial.point.index, trial.point.key, dumps(trial.point.params), trial.replicate,
               trial.seed, result["status"], dumps(result["metrics"]),
               None if result.get("summary") is None else dumps(result["summary"]), result.get("error"),
               result.get("wall_time_s"), result.get("cpu_time_s"), result.get("started_at"),
               result.get("finished_at"), result.get("worker"))
        try:
            with self.transaction():
                self._insert(row)
        except (sqlite3.DatabaseError, OSError) as exc:
            raise self._write_error(exc, f"store trial {trial.key}") from None

    def _insert(self, row: tuple) -> None:
        self.conn.execute(
            "INSERT INTO trials (key, point_index, point_key, params, replicate, seed, status, metrics, summary,"
            " error, wall_time_s, cpu_time_s, started_at, finished_at, worker) VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)"
            " ON CONFLICT(key) DO UPDATE SET status=excluded.status, metrics=excluded.metrics,"
            " summary=excluded.summary, error=excluded.error, wall_time_s=excluded.wall_time_s, cpu_time_s=excluded.cpu_time_s,"
            " started_at=excluded.started_at, finished_at=excluded.finished_at, worker=excluded.worker,"
            " attempts=trials.attempts + 1", row)

    def set_meta(self, key: str, value) -> None:
        try:
            with self.transaction():
                self.conn.execute("INSERT OR REPLACE INTO meta (key, value) VALUES (?, ?)", (key, dumps(value, sort_keys=False)))
        except (sqlite3.DatabaseError, OSError) as exc:
            raise self._write_error(exc, f"record '{key}'") from None

    # ------------------------------------------------------------------ reading
    def meta(self) -> dict:
        out = {}
        for k, v in self.conn.execute("SELECT key, value FROM meta"):
            try:
                out[k] = json.loads(v)
            except ValueError:
                out[k] = v
        return out

    def count(self) -> int:
        try:
            return int(self.conn.execute("SELECT COUNT(*) FROM trials").fetchone()[0])
        except sqlite3.DatabaseError:
            return 0

    def statuses(self) -> dict:
        return dict(self.conn.execute("SELECT key, status FROM trials"))

    def trials(self) -> list[dict]:
        """Every stored trial as a dict (params/metrics/summary decoded), in plan order."""
        cur = self.conn.execute("SELECT * FROM trials ORDER BY point_index, replicate")
        names = [d[0] for d in cur.description]
        rows = []
        for values in cur:
            row = dict(zip(names, values))
            for k in ("params", "metrics", "summary"):
                row[k] = json.loads(row[k]) if row[k] is not None else None
            rows.append(row)
        return rows

    def close(self) -> None:
        try:
            self.conn.close()
        finally:
            if self._lock_fd is not None:
                os.close(self._lock_fd)
                self._lock_fd = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False
