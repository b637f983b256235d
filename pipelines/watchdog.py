"""Worker processes end when the process that started them is gone.

A sweep's workers (joblib/loky, Submitit-local, the main job's process pool) are children of
the sweep's main process. If that process is killed (SIGKILL, an out-of-memory kill) nothing
tells them: they would run their current job -- and loky the queued ones -- to the end and
write results nobody collects. The watchdog is a daemon thread that notices the parent has
changed (the orphan is re-parented to init or a subreaper) or that the main process is gone,
and ends the worker at once.

The main process marks itself (:func:`mark_main_process`: its pid, host and start time in the
environment the workers inherit), and the watchdog starts when a worker starts -- from the
pool's initializer, or when the worker first imports ``freeflyer.pipelines`` to unpickle its
task -- not inside the task: a worker orphaned before it reaches a task (its parent already
pid 1) is stopped too. A process on another host (a cluster job inheriting the environment)
cannot see the main process and is not watched by this rule.
"""
from __future__ import annotations

import os
import socket
import sys
import threading

__all__ = ["watch_parent", "mark_main_process", "watch_if_worker"]

_THREAD_NAME = "freeflyer-parent-watchdog"
_ENV = "FREEFLYER_MAIN_PROCESS"   # "<pid> <host> <start time>" of the sweep's main process
POLL_S = 0.2  # s between checks: a killed sweep's workers are gone within this, far below a run's length
EXIT_ORPHANED = 3


def _start_time(pid: int) -> str:
    try:
        return open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()[19]
    except (OSError, IndexError):
        return ""


def _running(pid: int, started: str) -> bool:
    """``pid`` is the process that started at ``started`` and is not a zombie."""
    try:
        fields = open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()
    except OSError:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return False
        except PermissionError:
            return True
        return True
    return fields[0] != "Z" and (not started or fields[19] == started)


def mark_main_process() -> None:
    """Record this process as the main process its workers watch (inherited environment)."""
    pid = os.getpid()
    os.environ[_ENV] = f"{pid} {socket.gethostname()} {_start_time(pid)}"


def _main_process() -> tuple[int, str] | None:
    """(pid, start time) of the marked main process when it is on this host and is not us."""
    parts = os.environ.get(_ENV, "").split()
    if len(parts) < 2 or not parts[0].isdigit() or parts[1] != socket.gethostname():
        return None
    pid = int(parts[0])
    if pid == os.getpid():
        return None
    return pid, (parts[2] if len(parts) > 2 else "")


def _stop(why: str) -> None:
    try:  # the reader of stderr may be gone too (the main was killed with its pipes): stop anyway
        print(f"worker {os.getpid()}: {why}; stopping", file=sys.stderr, flush=True)
    except (OSError, ValueError):
        pass
    os._exit(EXIT_ORPHANED)  # no cleanup handlers: results are written atomically, a half run leaves nothing


def _watch(parent_pid: int, main: tuple[int, str] | None, poll_s: float) -> None:
    import time

    while True:
        if os.getppid() != parent_pid:
            _stop(f"the sweep's main process {parent_pid} is gone")
        if main is not None and not _running(*main):
            _stop(f"the sweep's main process {main[0]} is gone")
        time.sleep(poll_s)


def _kernel_kills_me_with(parent_pid: int) -> None:
    """Linux: ask the kernel for SIGKILL when the parent ends (``PR_SET_PDEATHSIG``). Immediate
    even while this worker's main thread holds the GIL in a long computation (the watchdog thread
    then waits for it: seconds on a loaded machine). The signal follows the parent *thread* that
    spawned the worker, so this is asked only by pools that spawn from the main thread (the main
    job's ProcessPoolExecutor); joblib/loky spawn from short-lived threads and keep the thread."""
    if not sys.platform.startswith("linux"):
        return
    import ctypes
    import signal

    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, int(signal.SIGKILL), 0, 0, 0)  # 1 = PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        return
    if os.getppid() != parent_pid:  # the parent ended before the request: orphaned already
        _stop(f"the sweep's main process {parent_pid} is gone")


def watch_parent(poll_s: float = POLL_S, *, kernel_signal: bool = False) -> bool:
    """Start the watchdog in this process (once; later calls do nothing). Returns True when a
    watchdog runs after the call. A worker of a marked main process (:func:`mark_main_process`)
    that is already orphaned -- its main process gone -- stops at once; an unmarked process whose
    parent is already init (pid 1) is not watched."""
    if any(t.name == _THREAD_NAME for t in threading.enumerate()):
        return True
    main = _main_process()
    parent = os.getppid()
    if main is not None and not _running(*main):
        _stop(f"the sweep's main process {main[0]} is gone")
    if parent == 1 and main is None:
        return False
    if kernel_signal and main is not None and parent == main[0]:
        _kernel_kills_me_with(parent)
    threading.Thread(target=_watch, args=(parent, main, poll_s), name=_THREAD_NAME, daemon=True).start()
    return True


def watch_if_worker() -> None:
    """At import of ``freeflyer.pipelines``: start the watchdog in a worker of a marked main
    process (a loky or Submitit-local worker unpickling its first task); nothing elsewhere."""
    if _main_process() is not None:
        watch_parent()


# What a loky worker runs first (``exec``, nothing imported beyond the standard library): stop at
# once when already orphaned, else a daemon thread that stops the worker when its parent changes.
_EARLY_WATCH_SOURCE = """
import os, sys, threading, time

def _stop():
    try:
        print(f"worker {os.getpid()}: the sweep's main process {MAIN} is gone; stopping", file=sys.stderr, flush=True)
    except (OSError, ValueError):
        pass
    os._exit(3)

def _watch():
    while True:
        if os.getppid() != MAIN:
            _stop()
        time.sleep(POLL_S)

if os.getppid() != MAIN:
    _stop()
threading.Thread(target=_watch, name="freeflyer-parent-watchdog", daemon=True).start()
"""


def start_in_worker() -> None:
    """A pool's worker initializer: the watchdog from the worker's first moment (module-level,
    so a pool can pickle it by reference)."""
    watch_parent()


def watch_loky_workers() -> None:
    """Give the joblib/loky workers of this process's sweeps :func:`start_in_worker` as their
    initializer, so they are watched before their first task (a worker whose sweep is killed
    while it waits for a task would otherwise idle until loky's 300 s timeout). Hydra's joblib
    launcher asks joblib for the backend by its name ``loky``: the name is registered here to
    a LokyBackend that adds the initializer and is otherwise the same."""
    try:
        from joblib import parallel
        from joblib._parallel_backends import LokyBackend
    except ImportError:
        return

    main = os.getpid()

    class WatchedLokyBackend(LokyBackend):
        def configure(self, *args, **kwargs):
            # exec of a few lines, not start_in_worker: unpickling that would import freeflyer
            # (pandas, pyarrow, casadi: seconds on a loaded machine) before the watch begins
            kwargs.setdefault("initializer", exec)
            kwargs.setdefault("initargs", (_EARLY_WATCH_SOURCE, {"MAIN": main, "POLL_S": POLL_S}))
            return super().configure(*args, **kwargs)

    if getattr(parallel.BACKENDS.get("loky"), "__name__", "") != "WatchedLokyBackend":
        parallel.register_parallel_backend("loky", WatchedLokyBackend)
