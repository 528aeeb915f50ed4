"""Study workers end when the study's main process dies, even by SIGKILL.

A worker forks from the fork server, so its parent is the server, not the study; and every
child of the server holds the server's "alive" pipe, so the server outlives the study while any
worker lives (and the resource tracker while either does).  Each worker therefore

- asks the kernel for SIGKILL when its parent dies (``prctl(PR_SET_PDEATHSIG)``, Linux), and
- watches the study's main process itself (a pidfd, or polling where there is none) and exits
  the moment it is gone - the check the parent-death signal cannot make, since the parent is the
  fork server.

With the workers gone the fork server reads the end of its pipe and exits, and the resource
tracker follows.  Nothing happens on import (the fork server imports this module too).
"""
from __future__ import annotations

import ctypes
import os
import select
import signal
import threading
import time

#: Environment variable naming the study's main process, for Dask workers we start.
STUDY_PID_ENV = "WMR_SENSE_STUDY_PID"
_PR_SET_PDEATHSIG = 1


def set_parent_death_signal() -> bool:
    """SIGKILL this process when its parent dies (Linux); False where the system cannot."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        return libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _wait_for_exit(pid: int) -> None:
    try:
        fd = os.pidfd_open(pid)
    except ProcessLookupError:
        return
    except (AttributeError, OSError):         # no pidfd (old kernel, not Linux): poll
        while _alive(pid):
            time.sleep(0.5)
        return
    select.select([fd], [], [])               # readable when the process has exited


def _exit_when_gone(pid: int) -> None:
    _wait_for_exit(pid)
    os._exit(1)


def bind_to(pid: int) -> None:
    """Make this (worker) process exit when process ``pid`` (the study) or its parent dies."""
    set_parent_death_signal()
    if pid != os.getpid():
        threading.Thread(target=_exit_when_gone, args=(pid,), name="wmr-lifeline", daemon=True).start()


def dask_setup(worker) -> None:
    """Dask preload hook: a worker of the LocalCluster a study started binds to the study."""
    pid = os.environ.get(STUDY_PID_ENV)
    if pid and pid.isdigit():
        bind_to(int(pid))
