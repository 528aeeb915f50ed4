"""Runners: where trials execute.  A local process pool (concurrent.futures) or a Dask
``distributed`` cluster (an existing scheduler or a LocalCluster).  Both only map the pure
:func:`run_trial` over tasks and yield results as they finish; the study process alone writes
the store.  Each worker process keeps its own caches (worlds via ``load_world_cached``).

Worker start-up (importing the simulator, seconds) begins in :meth:`Runner.start`, which the
study calls before it validates the study file, so the two overlap."""
from __future__ import annotations

import logging
import multiprocessing as mp
import os
import sys
from concurrent.futures import Future, ProcessPoolExecutor, ThreadPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from typing import Iterable, Iterator

from ..errors import WmrSenseError
from . import lifeline
from .trial import TrialTask, run_trial

# Imported once by the fork server / each Dask worker at start: the simulator, loaded, and the
# hook that ends a Dask worker with the study (lifeline.dask_setup).
PRELOAD = ["wmr_sense.studies.warm", "wmr_sense.studies.lifeline"]
# Dask's statistical profiler samples every worker thread's stack every 10 ms: about a third more
# CPU per trial of pure-Python simulation (benchmarks/study.py).  Off for the workers we start.
# Its monitors (event-loop ticks every 20 ms, system statistics every 0.5 s, worker memory every
# 0.1 s) wake a thread that takes the GIL from the trial: 10-15 % longer trials on two cores.
# Only diagnostics and the dashboard use them; slower for the cluster we start.
DASK_WORKER_CONFIG = {"distributed.worker.profile.enabled": False,
                      "distributed.admin.tick.interval": "2s",
                      "distributed.admin.system-monitor.interval": "5s",
                      "distributed.worker.memory.monitor-interval": "1s"}


CAST_THREADS_ENV = "WMR_SENSE_CAST_THREADS"


def cast_threads_env(workers: int) -> dict:
    """With several worker processes, each casts on one thread (unless the user set
    ``WMR_SENSE_CAST_THREADS``): N processes x all-core casts would oversubscribe the cores."""
    return {CAST_THREADS_ENV: os.environ.get(CAST_THREADS_ENV, "1")} if workers > 1 else {}


def _pool_worker_init(workers: int, study_pid: int) -> None:
    """Pool workers fork from the fork server, whose environment is the one it started with:
    the cast threads are set in each worker instead.  Each worker ends with the study."""
    os.environ.update(cast_threads_env(workers))
    lifeline.bind_to(study_pid)


def default_workers() -> int:
    """The cores this process may run on: its CPU affinity on Linux (a container or ``taskset``
    may allow fewer than the machine has), every core elsewhere (no affinity call there)."""
    if sys.platform.startswith("linux"):
        return max(1, len(os.sched_getaffinity(0)))
    return max(1, os.cpu_count() or 1)


def has_fork_server() -> bool:
    return "forkserver" in mp.get_all_start_methods()


def pool_context():
    """'forkserver' (workers fork from a clean server that preloaded the simulator) where the
    platform has it, else 'spawn'.  Never plain 'fork' of a process that may hold threads."""
    if has_fork_server():
        ctx = mp.get_context("forkserver")
        ctx.set_forkserver_preload(PRELOAD)
        return ctx
    return mp.get_context("spawn")


def start_fork_server(extra: tuple[str, ...] = ()) -> None:
    """Start the fork server now (where the platform has one): it imports the simulator (and
    ``extra`` modules) while the study is validated, and every worker forks from it ready."""
    if has_fork_server():
        from multiprocessing import forkserver

        mp.get_context("forkserver").set_forkserver_preload(PRELOAD + list(extra))
        forkserver.ensure_running()


class Runner:
    """What :func:`run_study` needs of a runner.  ``start`` may begin the slow set-up in the
    background; ``results`` yields each trial's result as it finishes; ``stop`` ends what
    ``start`` began if ``results`` never ran (an invalid study, nothing left to run)."""

    def describe(self) -> str:
        raise NotImplementedError

    def start(self) -> None:
        pass

    def stop(self) -> None:
        pass

    def results(self, tasks: Iterable[TrialTask]) -> Iterator[dict]:
        raise NotImplementedError


class LocalPool(Runner):
    """``--workers N`` processes on this machine."""

    def __init__(self, workers: int | None = None):
        self.workers = workers or default_workers()
        if self.workers < 1:
            raise WmrSenseError("--workers must be at least 1")

    def describe(self) -> str:
        return f"local pool, {self.workers} worker{'s' if self.workers > 1 else ''}"

    def start(self) -> None:
        start_fork_server()

    def results(self, tasks: Iterable[TrialTask]) -> Iterator[dict]:
        tasks = list(tasks)
        if not tasks:
            return
        n = min(self.workers, len(tasks))
        with ProcessPoolExecutor(n, mp_context=pool_context(), initializer=_pool_worker_init,
                                 initargs=(n, os.getpid())) as ex:
            futures = [ex.submit(run_trial, t) for t in tasks]
            try:
                for fut in as_completed(futures):
                    try:
                        yield fut.result()
                    except BrokenProcessPool:
                        raise WmrSenseError("a worker process died (killed or out of memory); the trials "
                                            "stored so far are safe - run the study again to resume") from None
            finally:
                for fut in futures:
                    fut.cancel()


class DaskRunner(Runner):
    """Dask distributed: ``scheduler`` = ``tcp://HOST:PORT`` of a running cluster, or None to
    start a LocalCluster of ``workers`` single-threaded worker processes.  Workers need the
    package installed and the study's files at the same paths (a shared checkout)."""

    def __init__(self, scheduler: str | None = None, workers: int | None = None, prefix: str = "wmr-trial"):
        try:
            import distributed  # noqa: F401  (an optional extra: say so before any work)
        except ImportError:
            raise WmrSenseError("the Dask options need the optional extra: pip install 'wmr-sense[dask]'") from None
        self.scheduler = scheduler
        self.workers = workers or default_workers()
        self.prefix = prefix
        self._connecting: Future | None = None

    def describe(self) -> str:
        if self.scheduler:
            return f"Dask cluster at {self.scheduler}"
        return f"Dask LocalCluster, {self.workers} worker{'s' if self.workers > 1 else ''}"

    def _client(self):
        from distributed import Client, LocalCluster

        if self.scheduler:
            try:
                return Client(self.scheduler, timeout="5s"), None
            except (OSError, TimeoutError, ValueError) as exc:
                raise WmrSenseError(f"cannot reach the Dask scheduler at {self.scheduler}: {exc}") from None
        import dask

        # LocalCluster workers fork from the fork server too (Dask's own option), with the
        # simulator imported: seconds less start-up than spawning fresh interpreters.
        method = "forkserver" if has_fork_server() else "spawn"
        with dask.config.set({**DASK_WORKER_CONFIG, "distributed.worker.multiprocessing-method": method}):
            cluster = LocalCluster(n_workers=self.workers, threads_per_worker=1, processes=True,
                                   dashboard_address=None, silence_logs=logging.ERROR, preload=PRELOAD,
                                   env={**cast_threads_env(self.workers), lifeline.STUDY_PID_ENV: str(os.getpid())})
        return Client(cluster), cluster

    def start(self) -> None:
        """Connect (or start the LocalCluster, whose workers import the simulator) in a
        background thread while the study is validated."""
        if self._connecting is None:
            if not self.scheduler:
                start_fork_server(("distributed",))
            ex = ThreadPoolExecutor(1, thread_name_prefix="wmr-dask-start")
            self._connecting = ex.submit(self._client)
            ex.shutdown(wait=False)          # the thread ends when the connection is made

    def stop(self) -> None:
        if self._connecting is None:
            return
        connecting, self._connecting = self._connecting, None
        try:
            client, cluster = connecting.result()
        except Exception:        # it never came up: nothing to close (results() reports why)
            return
        client.close()
        if cluster is not None:
            cluster.close()

    def results(self, tasks: Iterable[TrialTask]) -> Iterator[dict]:
        from distributed import as_completed as dask_completed

        tasks = list(tasks)
        if not tasks:
            return
        self.start()
        client, _ = self._connecting.result()
        try:
            futures = client.map(run_trial, tasks, key=[f"{self.prefix}-{t.key}" for t in tasks], pure=False)
            key_of = {f.key: t.key for f, t in zip(futures, tasks)}
            for fut in dask_completed(futures):
                if fut.status == "error":     # the worker itself died (run_trial never raises)
                    exc = fut.exception()
                    yield {"key": key_of[fut.key], "status": "failed", "metrics": {m: None for m in tasks[0].metrics},
                           "summary": None, "error": f"{type(exc).__name__}: {exc}", "wall_time_s": None,
                           "cpu_time_s": None, "started_at": None, "finished_at": None, "worker": None}
                else:
                    yield fut.result()
                fut.release()
        finally:
            self.stop()
