"""Claims: which process is running a run now, so two identical sweeps do not both run it.

Before a sweep's worker runs a run that has no complete record it creates the run's claim file
``.<record name>.claim`` beside the record (hidden: the readers' globs never see it) with
``O_CREAT | O_EXCL`` -- atomic, so of two workers only one gets it -- and removes it when the run
is recorded. A worker that finds the claim of a live process skips the run (the other records
it). A claim whose process is gone (killed, out of memory, a node rebooted) is stale and taken
over, under a short lock so that two workers reclaiming at once cannot both win.

Liveness is known only on the host that made the claim (``pid host start-time``; the start time
tells a reused pid apart). A claim made on another host is treated as stale, so a cluster job
that was requeued elsewhere reruns its runs: claims prevent duplicates among the processes of
one machine, and across hosts the run records stay the arbiter as before.
"""
from __future__ import annotations

import os
import socket
from dataclasses import dataclass
from pathlib import Path

__all__ = ["Claim", "claim_run", "claim_path", "held_by_live_process"]


def claim_path(record: str | os.PathLike) -> Path:
    record = Path(record)
    return record.parent / f".{record.name}.claim"


def _start_time(pid: int) -> str:
    """The process's start time in clock ticks since boot (field 22 of /proc/<pid>/stat), or ''."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return ""
    return stat.rsplit(")", 1)[1].split()[19]


def _owner_line() -> str:
    pid = os.getpid()
    return f"{pid} {socket.gethostname()} {_start_time(pid)}\n"


def _alive(line: str) -> bool:
    """Whether the claim ``line`` names a process that is running on this host."""
    parts = line.split()
    if len(parts) < 2 or not parts[0].isdigit():
        return False  # empty (a claimer killed between create and write) or garbage: stale
    pid, host = int(parts[0]), parts[1]
    if host != socket.gethostname():
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass  # another user's live process
    started = parts[2] if len(parts) > 2 else ""
    return not started or started == _start_time(pid)


def held_by_live_process(record: str | os.PathLike) -> bool:
    """True when ``record``'s run is claimed by a live process other than this one."""
    try:
        line = claim_path(record).read_text()
    except OSError:
        return False
    return _alive(line) and not line.startswith(f"{os.getpid()} ")


@dataclass
class Claim:
    path: Path

    def release(self) -> None:
        try:
            if self.path.read_text().startswith(f"{os.getpid()} "):
                self.path.unlink()
        except OSError:
            pass


def _create(path: Path) -> Claim | None:
    try:
        fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o666)
    except FileExistsError:
        return None
    with os.fdopen(fd, "w") as f:
        f.write(_owner_line())
    return Claim(path)


def claim_run(record: str | os.PathLike) -> Claim | None:
    """Claim ``record``'s run for this process; None when a live process holds it."""
    import fcntl

    path = claim_path(record)
    path.parent.mkdir(parents=True, exist_ok=True)
    claim = _create(path)
    if claim is not None:
        return claim
    with open(path.parent / ".claims.lock", "a") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)   # reclaimers one at a time: re-check, remove, create
        try:
            line = path.read_text()
        except FileNotFoundError:
            line = ""
        if line and _alive(line):
            return None
        try:
            path.unlink()
        except FileNotFoundError:
            pass
        return _create(path)
