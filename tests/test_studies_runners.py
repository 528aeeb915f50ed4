"""Studies on real runners: local pools and a Dask LocalCluster give the store an in-process run
gives; a study killed with SIGKILL resumes to exactly the uninterrupted result."""
from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import time

import pytest

from study_helpers import InProcessRunner, comparable, write_study
from wmr_sense.studies import DaskRunner, LocalPool, Store, run_study


def stored(out):
    with Store.read(out / "study.sqlite") as store:
        return store.trials()


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """A 4-trial study run uninterrupted, one trial after the other, in this process."""
    folder = tmp_path_factory.mktemp("reference")
    path = write_study(folder, trials_per_point=2)
    run_study(path, folder / "out", InProcessRunner(), report=False)
    rows = stored(folder / "out")
    assert len(rows) == 4 and len({r["metrics"]["position_rmse_m"] for r in rows}) == 4
    return path, comparable(rows)


@pytest.mark.parametrize("runner", [LocalPool(1), LocalPool(2)], ids=["pool-1", "pool-2"])
def test_local_pools_give_the_in_process_store(reference, tmp_path, runner):
    path, expected = reference
    res = run_study(path, tmp_path / "out", runner, report=False)
    assert res.ran == 4 and res.failed == 0
    rows = stored(tmp_path / "out")
    assert comparable(rows) == expected
    assert all(r["attempts"] == 1 for r in rows)
    assert all(str(os.getpid()) != r["worker"].rsplit(":", 1)[1] for r in rows)   # ran in worker processes


@pytest.mark.slow
def test_a_dask_local_cluster_gives_the_in_process_store(reference, tmp_path):
    path, expected = reference
    res = run_study(path, tmp_path / "out", DaskRunner(workers=2), report=False)
    assert res.ran == 4 and res.failed == 0
    assert comparable(stored(tmp_path / "out")) == expected


@pytest.mark.slow
def test_an_existing_dask_scheduler_gives_the_in_process_store(reference, tmp_path):
    from distributed import LocalCluster

    path, expected = reference
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        runner = DaskRunner(scheduler=cluster.scheduler_address)
        res = run_study(path, tmp_path / "out", runner, report=False)
    assert res.ran == 4
    assert comparable(stored(tmp_path / "out")) == expected


def test_an_unreachable_dask_scheduler_is_a_clear_error(reference, tmp_path):
    from wmr_sense.errors import WmrSenseError

    path, _ = reference
    with pytest.raises(WmrSenseError, match="cannot reach the Dask scheduler at tcp://127.0.0.1:9"):
        run_study(path, tmp_path / "out", DaskRunner(scheduler="tcp://127.0.0.1:9"), report=False)


def test_kill_9_mid_study_then_resume_equals_the_uninterrupted_run(reference, tmp_path):
    path, expected = reference
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "wmr_sense.cli", "study", str(path), "--out", str(out),
                             "--workers", "1", "--quiet"], start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    db = out / "study.sqlite"
    deadline = time.time() + 180
    n = 0
    try:
        while time.time() < deadline and proc.poll() is None:
            if db.exists():
                try:
                    with sqlite3.connect(f"file:{db}?mode=ro", uri=True) as conn:
                        n = conn.execute("SELECT COUNT(*) FROM trials").fetchone()[0]
                except sqlite3.OperationalError:
                    n = 0
                if n >= 1:
                    break
            time.sleep(0.05)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)           # the study process, its fork server and worker
        proc.wait(timeout=30)
    assert proc.returncode == -signal.SIGKILL, proc.stderr.read().decode()
    killed_with = len(stored(out))
    assert 1 <= killed_with < 4, "the kill must land in the middle of the study"
    assert comparable(stored(out)).items() <= expected.items()      # what was stored is right
    resumed = InProcessRunner()
    res = run_study(path, out, resumed, report=False)
    assert res.skipped == killed_with and len(resumed.ran) == 4 - killed_with
    rows = stored(out)
    assert comparable(rows) == expected                         # nothing lost, nothing changed
    assert len(rows) == 4 and all(r["attempts"] == 1 for r in rows)   # nothing doubled


def test_pool_workers_cast_on_one_thread_even_from_a_fork_server_started_without_it(monkeypatch):
    """The fork server keeps the environment it started with; a multi-worker pool sets the
    cast threads in each worker (unless the user chose them)."""
    from concurrent.futures import ProcessPoolExecutor

    from wmr_sense.studies.runners import CAST_THREADS_ENV, _pool_worker_init, pool_context

    monkeypatch.delenv(CAST_THREADS_ENV, raising=False)
    LocalPool(1).start()                # the server now runs without the variable
    for workers, want in ((2, "1"), (1, None)):
        with ProcessPoolExecutor(workers, mp_context=pool_context(), initializer=_pool_worker_init,
                                 initargs=(workers, os.getpid())) as ex:
            assert ex.submit(os.getenv, CAST_THREADS_ENV).result() == want


def _worker_state():
    import sys as _sys

    import dask

    quiet = (dask.config.get("distributed.worker.profile.enabled"), dask.config.get("distributed.admin.tick.interval"))
    return os.getenv("WMR_SENSE_CAST_THREADS"), "wmr_sense.studies.warm" in _sys.modules, quiet


@pytest.mark.slow
def test_dask_local_workers_start_with_the_simulator_loaded_single_threaded_casts_and_quiet_monitors(monkeypatch):
    monkeypatch.delenv("WMR_SENSE_CAST_THREADS", raising=False)
    runner = DaskRunner(workers=2)
    runner.start()
    try:
        client, _ = runner._connecting.result()
        assert sorted(client.run(_worker_state).values()) == [("1", True, (False, "2s"))] * 2
    finally:
        runner.stop()
    assert runner._connecting is None
