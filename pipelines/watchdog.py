"""Worker processes end when the process that started them is gone.

A sweep's workers (joblib/loky, Submitit-local, the main job's process pool) are children of
the sweep's main process. If that process is killed (SIGKILL, an out-of-memory kill) nothing
tells them: they would run their current job -- and loky the queued ones -- to the end and
write results nobody collects. The watchdog is a daemon thread that notices the parent has
changed (the orphan is re-parented to init or a subreaper) and ends the worker at once.
"""
from __future__ import annotations

import os
import sys
import threading

__all__ = ["watch_parent"]

_THREAD_NAME = "freeflyer-parent-watchdog"
POLL_S = 0.2  # s between checks: a killed sweep's workers are gone within this, far below a run's length


def _watch(parent_pid: int, poll_s: float) -> None:
    import time

    while True:
        time.sleep(poll_s)
        if os.getppid() != parent_pid:
            print(f"worker {os.getpid()}: the sweep's main process {parent_pid} is gone; stopping",
                  file=sys.stderr, flush=True)
            os._exit(3)  # no cleanup handlers: results are written atomically, a half run leaves nothing


def watch_parent(poll_s: float = POLL_S) -> bool:
    """Start the watchdog in this process (once; later calls do nothing). Returns True when a
    watchdog runs after the call. A process whose parent is already init (pid 1) is not watched."""
    if any(t.name == _THREAD_NAME for t in threading.enumerate()):
        return True
    parent = os.getppid()
    if parent == 1:
        return False
    threading.Thread(target=_watch, args=(parent, poll_s), name=_THREAD_NAME, daemon=True).start()
    return True
