"""Submitit launchers that pack several runs into one job-array element.

``hydra/launcher=slurm`` (conf/hydra/launcher/slurm.yaml) and ``submitit_local_small`` use them.
One pm_capture run takes ~0.5 s but an element costs ~3 s to start (interpreter, imports,
compiled-model load); ``runs_per_job=20`` amortises that.

Time limits (issue 19): Submitit sends the checkpoint signal (USR2) ``signal_delay_s`` before
the limit (derived from ``timeout_min`` unless set). Before the last requeue the element is
requeued and resumes: the runs it had recorded are skipped, the rest run, the one that was in
progress last (:meth:`_PackedSubmititLauncher.checkpoint`). At the last one,
Submitit's ``UncompletedJobError`` is re-raised from the signal as :class:`TimeLimitReached`
(a ``BaseException``: neither a run's ``except Exception`` nor logging's error handler can
swallow it), so the run in progress is left without a record and the rest of the chunk is not
started (``<element>_time_limit.json`` says which was which); the sweeper records them
``timeout``, replacing any older record. Each run's stdout and stderr go to its own file
(``<element>_run<k>.log``, ``k`` its job number, the record's ``log_path``; the element's
``.err`` is ``element_log``). While the array runs, the submitting terminal shows runs done /
total and an ETA, counted from the run records on disk.
"""

import contextlib
import json
import logging
import os
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Optional, Sequence

from hydra.core.singleton import Singleton
from hydra.core.utils import JobReturn, filter_overrides
from hydra_plugins.hydra_submitit_launcher.config import BaseQueueConf, LocalQueueConf, SlurmQueueConf
from hydra_plugins.hydra_submitit_launcher.submitit_launcher import BaseSubmititLauncher
from omegaconf import OmegaConf

log = logging.getLogger(__name__)

_OWN = ("runs_per_job", "progress_interval")
MARKER = "array.json"   # <sweep dir>/.submitit/array.json: the array this results folder's launcher waits for


class TimeLimitReached(BaseException):
    """The element's last time-limit signal arrived: the run in progress stops without a record."""


class ElementTimeout(RuntimeError):
    """What the sweeper records for one run of an element that reached its last time limit: the
    run that was in progress, or one the element had not started yet."""


def _time_limit_file(stdout: Path) -> Path:
    """``<element>_time_limit.json`` beside the element's logs: which run was in progress at the
    last time-limit signal and which were not started (read by the submitting launcher)."""
    return stdout.with_name(stdout.name.replace("_log.out", "_time_limit.json"))


def _run_log_file(stdout: Path, num: int) -> Path:
    """The run's own log: ``<element>_run<num>.log``, ``num`` the run's job number in the sweep
    (stable across the element's requeues, which may reorder its chunk)."""
    return stdout.with_name(stdout.name.replace("_log.out", f"_run{num}.log"))


def derived_signal_delay_s(timeout_min: float) -> int:
    """Seconds before the time limit at which Submitit signals the element: 10 % of the limit,
    at least 2 s and at most 120 s (Submitit's default, far longer than a 1-minute limit)."""
    return int(max(2, min(120, round(0.1 * 60 * float(timeout_min)))))


def _guard_time_limit(state: dict) -> None:
    """Wrap Submitit's USR2 handler: its ``UncompletedJobError`` (last requeue used up) becomes
    :class:`TimeLimitReached` and is remembered in ``state["exc"]`` (checked between runs too, in
    case some library swallowed it)."""
    usr = getattr(signal, "SIG" + os.environ.get("SUBMITIT_PREEMPT_SIGNAL", "USR2"), signal.SIGUSR2)
    original = signal.getsignal(usr)
    if not callable(original) or getattr(original, "_freeflyer", False):
        return

    def handler(signum, frame):
        try:
            original(signum, frame)
        except Exception as exc:  # noqa: BLE001 -- Submitit's UncompletedJobError
            state["exc"] = exc
            raise TimeLimitReached(str(exc)) from None

    handler._freeflyer = True
    signal.signal(usr, handler)


@contextlib.contextmanager
def _run_log(path: Path, header: str):
    """This run's stdout and stderr (file descriptors 1 and 2, so C code and subprocesses too)
    into ``path``; the element's own logs get one line naming the run and the file."""
    print(f"[freeflyer] {header} -> {path}", file=sys.stderr, flush=True)
    print(f"[freeflyer] {header} -> {path}", flush=True)
    sys.stdout.flush()
    sys.stderr.flush()
    saved = os.dup(1), os.dup(2)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o666)
    try:
        os.write(fd, f"[freeflyer] {header}\n".encode())
        os.dup2(fd, 1)
        os.dup2(fd, 2)
        yield
    finally:
        sys.stdout.flush()
        sys.stderr.flush()
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for f in (fd, *saved):
            os.close(f)


class _PackedSubmititLauncher(BaseSubmititLauncher):
    def __init__(self, runs_per_job: int = 1, progress_interval: float = 10.0, **params: Any) -> None:
        super().__init__(**params)
        if int(runs_per_job) < 1:
            raise ValueError(f"hydra.launcher.runs_per_job: must be >= 1 (got {runs_per_job})")
        self.runs_per_job = int(runs_per_job)
        self.progress_interval = float(progress_interval)

    def __call__(self, chunk: list, singleton_state: dict) -> list[JobReturn]:  # type: ignore[override]
        """One array element: its runs one after the other (each skips itself when already recorded),
        each with its own log file. At the last time-limit signal the run in progress is abandoned
        (no record) and Submitit's ``UncompletedJobError`` ends the element: the sweeper records the
        runs without a fresh record ``timeout``."""
        state: dict = {"exc": None}
        self._in_progress = None
        _guard_time_limit(state)
        try:
            import submitit

            env = submitit.JobEnvironment()
            stdout, stderr = Path(env.paths.stdout), Path(env.paths.stderr)
        except Exception:  # noqa: BLE001 -- outside Submitit (tests calling the element directly)
            stdout = stderr = None
        out = []
        for k, (overrides, key, num, job_id) in enumerate(chunk):
            if state["exc"] is not None:
                raise state["exc"]
            header = f"run {k + 1}/{len(chunk)} (job #{num}): {' '.join(filter_overrides(overrides))}"
            log = None if stdout is None else _run_log_file(stdout, num)
            self._in_progress = k
            if log is not None:
                os.environ["FREEFLYER_RUN_LOG"] = str(log)
                os.environ["FREEFLYER_ELEMENT_LOG"] = str(stderr)
            try:
                # the base class by name, not super(): Hydra's plugin scan may re-import this module in
                # the element, making a new class object of which ``self`` is not an instance
                with _run_log(log, header) if log is not None else contextlib.nullcontext():
                    out.append(BaseSubmititLauncher.__call__(self, overrides, key, num, job_id, singleton_state))
            except TimeLimitReached:
                print(f"[freeflyer] {header}: stopped at the time limit (no record; the sweeper records "
                      f"it and the rest of this element timeout)", file=sys.stderr, flush=True)
                if stdout is not None:
                    from freeflyer.results.writer import write_json_atomic

                    write_json_atomic(_time_limit_file(stdout), {
                        "in_progress": num, "not_started": [c[2] for c in chunk[k + 1:]]})
                raise state["exc"] from None
        self._in_progress = None
        return out

    def checkpoint(self, chunk: list, singleton_state: dict):  # type: ignore[override]
        """Submitit's requeue at a time-limit signal (one left): the same chunk, with the run that
        was in progress moved to its end, so that a run longer than the limit does not keep the
        element's other runs from ever starting (recorded runs skip themselves)."""
        import submitit

        k = getattr(self, "_in_progress", None)
        if k is not None and 0 <= k < len(chunk) - 1:
            print(f"[freeflyer] requeued: job #{chunk[k][2]} (in progress) moved to the end of this element",
                  file=sys.stderr, flush=True)
            chunk = [*chunk[:k], *chunk[k + 1:], chunk[k]]
        return submitit.helpers.DelayedSubmission(self, chunk, singleton_state)

    def _executor(self, name: str):
        import submitit

        params = dict(self.params)
        if params.get("signal_delay_s") is None:   # derived from the time limit (issue 19)
            params["signal_delay_s"] = derived_signal_delay_s(params.get("timeout_min", 60))
        # a time-limit signal that arrives while the element is still starting (before Submitit's
        # handler exists) would kill it like any error: ignored until the handler replaces it
        params["setup"] = ["trap '' USR2", *(params.get("setup") or [])]
        if params.get("name") in (None, "", "run", "${hydra.job.name}"):
            params["name"] = name                   # the job is named after the sweep
        if self._EXECUTOR == "local":   # Submitit's own local executor: it takes the delay and a fractional limit
            executor = submitit.LocalExecutor(folder=params["submitit_folder"],
                                              max_num_timeout=int(params.get("max_num_timeout", 0)))
            valid = {"timeout_min", "gpus_per_node", "tasks_per_node", "signal_delay_s", "visible_gpus", "setup"}
            executor.update_parameters(**{k: v for k, v in params.items() if k in valid and v is not None})
            return executor
        init_params = {"folder": params["submitit_folder"]}
        if "max_num_timeout" in params:
            init_params[f"{self._EXECUTOR}_max_num_timeout"] = params["max_num_timeout"]
        executor = submitit.AutoExecutor(cluster=self._EXECUTOR, **init_params)
        baseparams = set(OmegaConf.structured(BaseQueueConf).keys())
        executor.update_parameters(**{k if k in baseparams else f"{self._EXECUTOR}_{k}": v for k, v in params.items()
                                      if k not in ("submitit_folder", "max_num_timeout")})
        return executor

    # ------------------------------------------------------------------ job states
    def _check_accounting(self) -> bool:
        """Whether job states can come from ``sacct`` (Submitit's way); without it they are polled
        with ``squeue``/``scontrol`` (one warning line)."""
        return True

    def _finished(self, jobs) -> bool:
        return all(j.done() for j in jobs)

    def _cancel(self, jobs) -> None:
        for j in jobs:
            try:
                j.cancel(check=False)
            except Exception:  # noqa: BLE001 -- already gone
                pass

    def _results(self, job) -> list:
        return list(job.results()[0])

    @staticmethod
    def _unfinished(job, chunk: list, exc: BaseException) -> list:
        """One exception per run of an element that ended without results: at its last time limit,
        which run was in progress and which were not started (the element's ``_time_limit.json``)."""
        try:
            info = json.loads(_time_limit_file(Path(str(job.paths.stdout))).read_text())
        except (OSError, ValueError):
            return [exc] * len(chunk)
        from freeflyer.pipelines.sweep import _one_line

        text = _one_line(exc)
        out = []
        for _, _, num, _ in chunk:
            if num == info.get("in_progress"):
                out.append(ElementTimeout(f"in progress ({text})"))
            elif num in info.get("not_started", ()):
                out.append(ElementTimeout(f"not started (job #{info['in_progress']} of its element was in progress)"))
            else:
                out.append(exc)
        return out

    # ------------------------------------------------------------------ one array per results folder
    def _claim(self, sweep_dir: Path) -> Path:
        """``<sweep dir>/.submitit/array.json`` names the array this folder's launcher waits for; a
        second launcher while that array still runs is refused in one line (exit 2)."""
        marker = sweep_dir / ".submitit" / MARKER
        try:
            old = json.loads(marker.read_text())
        except (OSError, ValueError):
            old = None
        if old and self._still_running(old):
            print(f"error: {sweep_dir}: array {old.get('job_id')} of another launcher (pid {old.get('pid')} on "
                  f"{old.get('host')}) still runs for this results folder; wait for it, or cancel it "
                  f"(scancel {old.get('job_id')}) and rerun", file=sys.stderr, flush=True)
            sys.exit(2)
        return marker

    def _still_running(self, old: dict) -> bool:
        import socket

        if old.get("host") == socket.gethostname():
            try:
                os.kill(int(old.get("pid")), 0)
                return True
            except (OSError, TypeError, ValueError):
                return False
        return True   # another machine's launcher: trust the marker (delete it to override)

    def launch(self, job_overrides: Sequence[Sequence[str]], initial_job_idx: int) -> Sequence[Any]:
        import socket

        from freeflyer.pipelines.sweep import progress_line
        from freeflyer.results.writer import write_json_atomic

        assert self.config is not None
        sweep_dir = Path(str(self.config.hydra.sweep.dir))
        sweep_dir.mkdir(parents=True, exist_ok=True)
        marker = self._claim(sweep_dir)
        self._check_accounting()
        state = Singleton.get_state()
        items = []
        for k, overrides in enumerate(job_overrides):
            idx = initial_job_idx + k
            log.info(f"\t#{idx} : {' '.join(filter_overrides(overrides))}")
            items.append((list(overrides), "hydra.sweep.dir", idx, f"job_id_for_{idx}"))
        chunks = [items[i:i + self.runs_per_job] for i in range(0, len(items), self.runs_per_job)]
        executor = self._executor(f"freeflyer-{sweep_dir.resolve().name}")
        jobs = executor.map_array(self, chunks, [state] * len(chunks))
        array_id = str(jobs[0].job_id).split("_")[0] if jobs else ""
        write_json_atomic(marker, {"job_id": array_id, "pid": os.getpid(), "host": socket.gethostname(),
                                   "elements": len(jobs), "submitted": time.time()})
        sizes = sorted({len(c) for c in chunks})
        each = f"{sizes[0]} runs each" if len(sizes) == 1 else f"{sizes[-1]} runs each, the last {sizes[0]}"
        elements = f"{len(jobs)} array element" + ("s" if len(jobs) != 1 else "")
        print(f"submitted {len(items)} runs as {elements} ({each}), array {array_id} "
              f"-> logs {Path(str(self.params['submitit_folder'])).parent}", file=sys.stderr, flush=True)
        last = ""

        def on_term(signum, frame):
            raise KeyboardInterrupt

        previous = signal.signal(signal.SIGTERM, on_term)
        try:
            while not self._finished(jobs):
                time.sleep(min(self.progress_interval, 1.0) if not last else self.progress_interval)
                line = progress_line(sweep_dir)
                if line and line != last:
                    print(line, file=sys.stderr, flush=True)
                    last = line
        except KeyboardInterrupt:   # the launcher is stopped: so is its array (no orphaned elements)
            self._cancel(jobs)
            marker.unlink(missing_ok=True)
            print(f"interrupted: array {array_id} cancelled; rerun the sweep to finish it", file=sys.stderr, flush=True)
            sys.exit(130)
        finally:
            signal.signal(signal.SIGTERM, previous)
        out: list[Any] = []
        for job, chunk in zip(jobs, chunks):
            try:
                rets = self._results(job)
                logfile = str(job.paths.stdout)
            except Exception as exc:  # noqa: BLE001 -- timed out too often, cancelled, node failure
                rets = self._unfinished(job, chunk, exc)
                logfile = str(job.paths.stderr)    # the traceback is in the element's .err
            for ret in rets:
                try:
                    ret.log_path = logfile
                except AttributeError:
                    pass
            out.extend(rets + [RuntimeError("element returned fewer results")] * (len(chunk) - len(rets)))
        marker.unlink(missing_ok=True)
        return out


class PackedLocalLauncher(_PackedSubmititLauncher):
    _EXECUTOR = "local"


class PackedSlurmLauncher(_PackedSubmititLauncher):
    """Without SLURM accounting (no ``sacct``, or ``slurmdbd`` not configured) Submitit cannot
    tell that an element was cancelled or killed and would wait for ever: job states are then
    polled with ``squeue`` (an element that left the queue is over) and ``scontrol show job``
    (why: TIMEOUT, CANCELLED, NODE_FAIL ...), and an element that left the queue without a
    result file is reported at once when SLURM killed it (``KILLED`` states), else after a bounded
    wait (``result_wait_s``, for a shared filesystem's lag)."""
    _EXECUTOR = "slurm"
    result_wait_s = 60.0
    KILLED = ("CANCELLED", "TIMEOUT", "NODE_FAIL", "OUT_OF_MEMORY", "PREEMPTED", "BOOT_FAIL", "DEADLINE")

    def _check_accounting(self) -> bool:
        self._sacct = False
        if shutil.which("sacct"):
            try:
                proc = subprocess.run(["sacct", "-n", "-X", "-j", "1", "-o", "JobID"], capture_output=True,
                                      text=True, timeout=20)
                self._sacct = proc.returncode == 0 and "disabled" not in (proc.stdout + proc.stderr).lower()
            except (OSError, subprocess.SubprocessError):
                self._sacct = False
        if not self._sacct:
            print("warning: SLURM accounting (sacct) is not available: job states are polled with squeue/"
                  "scontrol instead (README 'On a SLURM cluster')", file=sys.stderr, flush=True)
        self._gone_at: dict = {}
        self._gone_state: dict = {}
        return self._sacct

    def _queued(self, jobs) -> set:
        """Job ids (``<array>_<index>``) still in the queue (pending, running, requeued)."""
        ids = sorted({str(j.job_id).split("_")[0] for j in jobs})
        try:
            proc = subprocess.run(["squeue", "-h", "-r", "-o", "%i", "-j", ",".join(ids)], capture_output=True,
                                  text=True, timeout=60)
        except (OSError, subprocess.SubprocessError):
            return {str(j.job_id) for j in jobs}   # cannot tell: assume still there
        if proc.returncode != 0 and "Invalid job id" not in proc.stderr:
            return {str(j.job_id) for j in jobs}
        return set(proc.stdout.split())

    def _finished(self, jobs) -> bool:
        if getattr(self, "_sacct", True):
            return all(j.done() for j in jobs)
        queued = self._queued(jobs)
        now = time.monotonic()
        done = True
        for j in jobs:
            if j.paths.result_pickle.exists():
                continue
            if str(j.job_id) in queued:
                done = False
                continue
            if str(j.job_id) not in self._gone_at:   # why, asked now: slurmctld forgets it after MinJobAge
                self._gone_at[str(j.job_id)] = now
                self._gone_state[str(j.job_id)] = self._slurm_state(j)
            if (self._gone_state[str(j.job_id)].split() or [""])[0] in self.KILLED:
                continue                          # killed by SLURM: no result is coming, no need to wait
            done = done and now - self._gone_at[str(j.job_id)] >= self.result_wait_s
        return done

    @staticmethod
    def _slurm_state(job) -> str:
        """``JobState`` of ``scontrol show job``, else the last ``*** JOB ... CANCELLED ...`` line
        that slurmstepd wrote into the element's ``_log.err`` ("" when neither says)."""
        try:
            proc = subprocess.run(["scontrol", "show", "job", str(job.job_id)], capture_output=True, text=True,
                                  timeout=30)
            state = next((w.split("=", 1)[1] for w in proc.stdout.split() if w.startswith("JobState=")), "")
        except (OSError, subprocess.SubprocessError):
            state = ""
        if state:
            return state
        try:
            lines = [ln for ln in Path(str(job.paths.stderr)).read_text(errors="replace").splitlines()
                     if ln.rstrip().endswith("***") and " JOB " in ln]
        except OSError:
            return ""
        if not lines:
            return ""
        words = lines[-1].split("***")[1].split()   # JOB 11 ON localhost CANCELLED AT <time> [DUE TO TIME LIMIT]
        state = words[4] if len(words) > 4 else ""
        return "TIMEOUT" if "DUE TO TIME LIMIT" in lines[-1] else state

    def _results(self, job) -> list:
        if getattr(self, "_sacct", True) or job.paths.result_pickle.exists():
            return list(job.results()[0])
        state = self._gone_state.get(str(job.job_id)) or self._slurm_state(job)
        if state == "TIMEOUT":
            raise RuntimeError(f"element {job.job_id} timed out (SLURM state TIMEOUT) without a result")
        raise RuntimeError(f"element {job.job_id} left the queue without a result "
                           f"(SLURM state {state or 'unknown'}: cancelled, killed or node failure)")

    def _cancel(self, jobs) -> None:
        ids = sorted({str(j.job_id).split("_")[0] for j in jobs})
        try:
            subprocess.run(["scancel", *ids], capture_output=True, timeout=60)
        except (OSError, subprocess.SubprocessError):
            super()._cancel(jobs)

    def _still_running(self, old: dict) -> bool:
        job_id = str(old.get("job_id") or "")
        if not job_id:
            return False
        try:
            proc = subprocess.run(["squeue", "-h", "-j", job_id, "-o", "%i"], capture_output=True, text=True,
                                  timeout=60)
        except (OSError, subprocess.SubprocessError):
            return super()._still_running(old)
        return bool(proc.stdout.strip())


@dataclass
class PackedSlurmConf(SlurmQueueConf):
    _target_: str = "hydra_plugins.freeflyer_sweeper.launcher.PackedSlurmLauncher"
    runs_per_job: int = 1            # runs one after the other in one array element
    progress_interval: float = 10.0  # s between progress lines in the submitting terminal
    signal_delay_s: Optional[int] = None   # None: derived_signal_delay_s(timeout_min)
    name: str = "run"                # "run" (Hydra's job name): freeflyer-<results folder name>


@dataclass
class PackedLocalConf(LocalQueueConf):
    _target_: str = "hydra_plugins.freeflyer_sweeper.launcher.PackedLocalLauncher"
    runs_per_job: int = 1
    progress_interval: float = 10.0
    timeout_min: float = 60          # float: the tests' time limits are seconds
    max_num_timeout: int = 0         # requeues of an element that reaches the time limit
    signal_delay_s: Optional[int] = None
    name: str = "run"


def register_launchers() -> None:
    from hydra.core.config_store import ConfigStore

    cs = ConfigStore.instance()
    cs.store(group="hydra/launcher", name="freeflyer_slurm", node=PackedSlurmConf, provider="freeflyer")
    cs.store(group="hydra/launcher", name="freeflyer_submitit_local", node=PackedLocalConf, provider="freeflyer")
