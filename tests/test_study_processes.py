"""A study whose main process is killed (SIGKILL to it alone) leaves no process behind: its
workers, the fork server and the resource tracker all end (bounded waits).  The default suite
kills a bare main process with a bound grandchild; real studies are killed in the slow suite."""
from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from study_helpers import write_study


def session_processes(sid: int) -> dict[int, str]:
    """Live (not zombie) processes of session ``sid``: pid -> command line."""
    found = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
            cmd = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
        except OSError:
            continue
        fields = stat[stat.rindex(")") + 2:].split()
        if fields[0] != "Z" and int(fields[3]) == sid:
            found[int(entry.name)] = cmd
    return found


def stored_trials(db: Path) -> int:
    try:
        with sqlite3.connect(f"file:{db}?mode=ro", uri=True) as conn:
            return conn.execute("SELECT COUNT(*) FROM trials").fetchone()[0]
    except sqlite3.Error:
        return 0


def pool_workers_up(sid: int, out: Path) -> bool:
    """The fork server and two workers forked from it are running."""
    return sum("forkserver" in c for c in session_processes(sid).values()) >= 3


def trials_stored(sid: int, out: Path) -> bool:
    return stored_trials(out / "study.sqlite") >= 1


def kill_main_and_watch(tmp_path, extra: list[str], ready) -> tuple[dict, dict]:
    """Start a study, SIGKILL its main process once ``ready(sid, out)``; return the session's
    processes just before the kill and those still alive 60 s later at most."""
    study = write_study(tmp_path, trials_per_point=40)
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "wmr_sense.cli", "study", str(study), "--out", str(out),
                             "--quiet", *extra], start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.time() + 240
        while time.time() < deadline and proc.poll() is None and not ready(proc.pid, out):
            time.sleep(0.1)
        before = session_processes(proc.pid)
        assert proc.poll() is None, "the study ended before it could be killed"
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
        deadline = time.time() + 60
        while time.time() < deadline and session_processes(proc.pid):
            time.sleep(0.2)
        return before, session_processes(proc.pid)
    finally:
        try:
            os.killpg(proc.pid, signal.SIGKILL)       # whatever survived, so the test leaves nothing
        except ProcessLookupError:
            pass


@pytest.mark.slow
def test_killing_a_local_pool_study_ends_its_workers_fork_server_and_resource_tracker(tmp_path):
    before, after = kill_main_and_watch(tmp_path, ["--workers", "2"], pool_workers_up)
    assert sum("forkserver" in c for c in before.values()) >= 3     # the server and its 2 workers
    assert any("resource_tracker" in c for c in before.values())
    assert after == {}


@pytest.mark.slow
def test_killing_a_dask_local_study_ends_its_workers(tmp_path):
    before, after = kill_main_and_watch(tmp_path, ["--dask-local", "--workers", "2"], trials_stored)
    assert len(before) >= 3
    assert after == {}


LIFELINE = Path(__file__).resolve().parent.parent / "wmr_sense" / "studies" / "lifeline.py"
# A "study" process that starts a "fork server" child, which starts a "worker" grandchild bound
# to the study (as a pool worker is) and then idles like the real fork server does.
WORKER = f"""
import importlib.util, sys, time
spec = importlib.util.spec_from_file_location("lifeline", {str(LIFELINE)!r})
lifeline = importlib.util.module_from_spec(spec)
spec.loader.exec_module(lifeline)
lifeline.bind_to(int(sys.argv[1]))
print("bound", flush=True)
time.sleep(120)
"""
SERVER = """
import subprocess, sys, time
subprocess.Popen([sys.executable, "-c", sys.argv[1], sys.argv[2]])
time.sleep(120)
"""
STUDY = """
import os, subprocess, sys, time
subprocess.Popen([sys.executable, "-c", sys.argv[1], sys.argv[2], str(os.getpid())])
time.sleep(120)
"""


def test_a_bound_worker_ends_when_the_study_is_killed_though_its_parent_lives(tmp_path):
    proc = subprocess.Popen([sys.executable, "-c", STUDY, SERVER, WORKER], start_new_session=True,
                            stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "bound"
        before = session_processes(proc.pid)
        assert len(before) == 3
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
        deadline = time.time() + 30
        while time.time() < deadline and len(session_processes(proc.pid)) > 1:
            time.sleep(0.05)
        left = session_processes(proc.pid)
        assert len(left) == 1 and "time.sleep(120)" in next(iter(left.values()))   # only the "server"
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
