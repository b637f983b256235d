"""Sweep support for the run pipeline (used by ``hydra/sweeper=freeflyer``, the default).

Before anything is launched every job's config is composed in the submitting process: a job
whose config cannot be composed or validated is recorded ``failed`` with its overrides and the
message; a run that is complete (:func:`freeflyer.results.records.record_state`) is skipped; only
the rest go to the launcher (joblib, Submitit). After the launcher returns, a run that left no
record is recorded ``timeout`` (the cluster time limit) or ``error``; then one summary line, and
a non-zero exit when any run did not end ok.

Composition is Hydra's for each distinct set of config-group choices (``controller=tj``) and
``OmegaConf.update`` -- what Hydra does for a value override -- for the values
(``uncertainty.seed=3``): ~1 ms a job instead of ~0.1 s.
"""
from __future__ import annotations

import copy
import json
import logging
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Optional, Sequence

from hydra.experimental.callback import Callback
from omegaconf import DictConfig, OmegaConf

from freeflyer.results import records

__all__ = ["JobPlan", "plan_jobs", "record_unfinished", "finish", "summarize", "SweepProgress", "progress_line",
           "register_sweeper", "PROGRESS_FILE"]

PROGRESS_FILE = "progress.json"   # in <root>/.hydra/


@dataclass
class JobPlan:
    """One job of a sweep: its overrides, composed config (None if it could not be composed),
    run id, record path and state ``pending`` / ``complete`` / ``invalid`` / ``duplicate``."""
    overrides: list[str]
    cfg: Optional[dict] = None
    run: str = ""
    record: Optional[Path] = None
    state: str = "pending"
    status: Optional[str] = None
    message: str = ""
    before: Optional[tuple] = None   # (mtime_ns, inode) of the record when planned: not rewritten since?


def _one_line(exc: BaseException) -> str:
    lines = [line.strip() for line in str(exc).splitlines() if line.strip()]
    if any(line.startswith("Traceback") for line in lines):   # Submitit's report: keep the exception line
        tail = [ln for ln in lines if not ln.startswith(("-----", "File ", "^", "You can check", "or at paths", "- /"))]
        lines = tail[-1:] if tail else lines[-1:]
    text = " ".join(lines)
    text = text.split(" Config search path:")[0].split(" full_key:")[0]   # Hydra's/OmegaConf's long tails
    return text or type(exc).__name__


def _is_fast(ov, choices: dict, base: DictConfig) -> bool:
    """A plain value override of a key the composed config has (not a group, not hydra.*)."""
    from hydra.core.override_parser.types import OverrideType

    key = ov.get_key_element()
    if ov.type != OverrideType.CHANGE or ov.package is not None or key.startswith("hydra") or key in choices:
        return False
    return OmegaConf.select(base, key, default="__absent__", throw_on_missing=False) != "__absent__"


def _task_dict(cfg: DictConfig) -> dict:
    return {k: OmegaConf.to_container(cfg[k], resolve=True) if OmegaConf.is_config(cfg[k]) else cfg[k]
            for k in cfg if k != "hydra"}


def _set_path(plain: dict, key: str, value) -> None:
    parts = key.split(".")
    node = plain
    for part in parts[:-1]:
        node = node[int(part)] if isinstance(node, list) else node[part]
    if isinstance(node, list):
        node[int(parts[-1])] = value
    else:
        node[parts[-1]] = value


class _Base:
    """A composition for one set of structural overrides: the task config (typed, to validate
    value overrides on) and its resolved plain dict (to copy per job)."""

    def __init__(self, cfg: DictConfig):
        self.task = OmegaConf.masked_copy(cfg, [k for k in cfg if k != "hydra"])
        self.plain = _task_dict(cfg)
        self.choices = dict(cfg.hydra.runtime.choices)
        # an interpolation could make one value depend on another: then copy and resolve per job
        self.plain_ok = "${" not in OmegaConf.to_yaml(self.task)

    def job(self, fast) -> dict:
        if not self.plain_ok or any(isinstance(ov.value(), dict) for ov in fast):
            cfg = self.task.copy()
            for ov in fast:
                OmegaConf.update(cfg, ov.get_key_element(), ov.value(), merge=True)
            return _task_dict(cfg)
        plain = copy.deepcopy(self.plain)
        for ov in fast:   # validated and converted (0 -> 0.0 for a float) by the typed config
            key = ov.get_key_element()
            OmegaConf.update(self.task, key, ov.value(), merge=True)
            value = OmegaConf.select(self.task, key)
            _set_path(plain, key, OmegaConf.to_container(value, resolve=True) if OmegaConf.is_config(value) else value)
        return plain


def compose_jobs(config_loader, master: DictConfig, jobs: Sequence[Sequence[str]]) -> list[tuple[Any, str]]:
    """(task config dict or None, error message) of each job, as the launcher's workers will compose it."""
    from hydra.core.override_parser.overrides_parser import OverridesParser

    parser = OverridesParser.create(config_loader=config_loader)
    master_choices = dict(master.hydra.runtime.choices)
    bases: dict[tuple, Any] = {}
    parsed_once: dict[str, Any] = {}   # jobs of a sweep share most override strings: parse each once
    out = []
    for job in jobs:
        try:
            for text in job:
                if text not in parsed_once:
                    (parsed_once[text],) = parser.parse_overrides([text])
            parsed = [parsed_once[text] for text in job]
        except Exception as exc:  # noqa: BLE001
            out.append((None, _one_line(exc)))
            continue
        # structure: every override that is not a plain value change (groups, +/~, hydra.*)
        fast = [ov for ov in parsed if _is_fast(ov, master_choices, master)]
        slow = tuple(ov.input_line for ov in parsed if ov not in fast)
        base = bases.get(slow)
        if base is None:
            try:
                base = bases[slow] = _Base(config_loader.load_sweep_config(master, list(slow)))
            except Exception as exc:  # noqa: BLE001 -- recorded for every job with this structure
                base = bases[slow] = exc
        if isinstance(base, Exception):
            out.append((None, _one_line(base)))
            continue
        try:
            if fast and not all(_is_fast(ov, base.choices, base.task) for ov in fast):
                # a key only some group choice has: compose it the slow way
                out.append((_task_dict(config_loader.load_sweep_config(master, list(job))), ""))
            else:
                out.append((base.job(fast), ""))
        except Exception as exc:  # noqa: BLE001 -- a wrong type or value: recorded, the sweep goes on
            out.append((None, _one_line(exc)))
    return out


def plan_jobs(config_loader, master: DictConfig, jobs: Sequence[Sequence[str]], root: Path) -> list[JobPlan]:
    """Compose every job and decide what it needs; records the jobs that cannot be composed."""
    plans = []
    seen: dict[str, int] = {}
    for job, (cfg, error) in zip(jobs, compose_jobs(config_loader, master, jobs)):
        plan = JobPlan(overrides=list(job), cfg=cfg)
        stale, _ = records.record_paths(root, None, records.overrides_run_id(job))
        if cfg is None:
            plan.state, plan.status, plan.message = "invalid", "failed", error
            plan.record = stale
            if not _recorded_as(stale, "failed", f"config: {error}"):   # written once, not on every rerun
                records.write_failure(root, job, "failed", f"config: {error}")
        else:
            stale.unlink(missing_ok=True)   # it composes now: an earlier "cannot compose" record is void
            plan.run = records.run_id(cfg)
            plan.record, _ = records.record_paths(root, cfg, plan.run)
            if plan.run in seen:   # the same run typed differently (0 and 0.0, a default typed or not)
                plan.state, plan.message = "duplicate", f"same run as job #{seen[plan.run]}"
                plans.append(plan)
                continue
            seen[plan.run] = len(plans)
            status, why = records.record_state(root, cfg, retry_failed=bool(cfg.get("retry_failed", False)))
            if status is not None:
                plan.state, plan.status = "complete", status
            else:
                plan.message = why
                plan.before = _stat_key(plan.record)
        plans.append(plan)
    return plans


def _stat_key(path: Path) -> tuple | None:
    try:
        st = path.stat()
    except OSError:
        return None
    return st.st_mtime_ns, st.st_ino


def _recorded_as(record: Path, status: str, message: str) -> bool:
    """Whether ``record`` is readable and says ``status`` with ``message``."""
    try:
        rec = records.read_record(record)
    except Exception:  # noqa: BLE001 -- missing or damaged: (re)write it
        return False
    return rec["status"] == status and rec["message"] == message


def in_progress_at_time_limit(plan: JobPlan) -> bool:
    """Whether the run's record says it was the run in progress when its element reached its last
    time limit (the sweeper launches such runs after the others: a run longer than the limit does
    not keep the rest of an element from starting)."""
    if plan.record is None or not plan.record.exists():
        return False
    try:
        rec = records.read_record(plan.record)
    except Exception:  # noqa: BLE001 -- damaged: rerun as any other
        return False
    return rec["status"] == "timeout" and rec["message"].startswith(TIME_LIMIT_IN_PROGRESS)


TIME_LIMIT_IN_PROGRESS = "reached the time limit: in progress"


def _timeout_like(exc: BaseException | None) -> bool:
    text = f"{type(exc).__name__}: {exc}".lower() if exc is not None else ""
    return "timed-out" in text or "timed out" in text or "timeout" in type(exc).__name__.lower()


def record_unfinished(root: Path, plan: JobPlan, exc: BaseException | None, log_path: str | None = None) -> str:
    """Record a launched run that left no readable record: ``timeout`` when the launcher reports
    the cluster time limit, else ``error`` (both rerun by the next sweep). Returns the status."""
    try:
        return records.read_record(plan.record)["status"]
    except Exception:  # noqa: BLE001 -- no or corrupt record: the job did not finish
        pass
    return _record_unfinished(root, plan, exc, log_path)


def _record_unfinished(root: Path, plan: JobPlan, exc: BaseException | None, log_path: str | None) -> str:
    status = "timeout" if _timeout_like(exc) else "error"
    message = ("reached the time limit" if status == "timeout" else "no record written") + \
        (f": {_one_line(exc)}" if exc is not None else " (worker killed?)")
    records.write_failure(root, plan.overrides, status, message, plan.cfg, log_path=log_path,
                          config_yaml=OmegaConf.to_yaml(OmegaConf.create(plan.cfg)))
    return status


def _recorded(root: Path) -> dict[str, str]:
    """run id -> status of the run table (refreshing its cache for the readers that come next)."""
    import warnings

    from freeflyer.results.dataset import load_run_table

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")   # a corrupt record of another sweep is not this sweep's business
        table = load_run_table(root, on_error="skip")
    return dict(zip(table["run"], table["status"]))


def finish(plans: Sequence[JobPlan], root: Path, outcomes: dict[int, tuple]) -> tuple[str, dict[str, int]]:
    """After the launcher: record launched runs that left no record (``outcomes``: plan index ->
    (exception or None, log path)), then :func:`summarize`."""
    recorded = _recorded(root)
    from freeflyer.results.claims import held_by_live_process

    # a launched run left no record, or only the one it had before this sweep (an error of an
    # earlier sweep, its element killed again at the time limit before reaching it): the newer
    # outcome replaces the older record -- unless an identical concurrent sweep is running it
    # now (its claim): that sweep records it
    missing = [(i, p) for i, p in enumerate(plans) if i in outcomes and
               (p.run not in recorded or (p.before is not None and _stat_key(p.record) == p.before))
               and not (p.record is not None and held_by_live_process(p.record))]
    for i, plan in missing:
        _record_unfinished(root, plan, *outcomes[i])
    return summarize(plans, root, _recorded(root) if missing else recorded)


def summarize(plans: Sequence[JobPlan], root: Path, recorded: dict[str, str] | None = None) -> tuple[str, dict[str, int]]:
    """One line (n per status, skipped, where the run table is) and the counts by final status."""
    recorded = _recorded(root) if recorded is None else recorded
    counts: dict[str, int] = {}
    skipped = dup = 0
    for p in plans:
        if p.state == "duplicate":
            dup += 1
            continue
        skipped += p.state == "complete"
        rid = p.run if p.cfg is not None else records.overrides_run_id(p.overrides)
        status = recorded.get(rid, "error")
        counts[status] = counts.get(status, 0) + 1
    parts = [f"{counts.get(s, 0)} {s}" for s in records.STATUSES
             if counts.get(s, 0) or s in ("ok", "failed", "error", "timeout")]
    line = (f"sweep: {len(plans) - dup} runs: {', '.join(parts)}; {skipped} skipped (complete)"
            + (f", {dup} duplicate jobs" if dup else "") + f"; run table: {Path(root) / records.RUNS_DIR}")
    return line, counts


# ------------------------------------------------------------------------------ progress
def write_progress(root: Path, plans: Sequence[JobPlan]) -> None:
    from freeflyer.results.writer import write_json_atomic

    pending = [str(p.record) for p in plans if p.state == "pending"]
    write_json_atomic(Path(root) / records.HIDDEN_DIR / PROGRESS_FILE,
                      {"start": time.time(), "records": pending})


def progress_line(root: Path) -> str | None:
    """``[####....] k/n runs, elapsed, ETA`` from the records written since the sweep started."""
    try:
        state = json.loads((Path(root) / records.HIDDEN_DIR / PROGRESS_FILE).read_text())
    except (OSError, ValueError):
        return None
    start, paths = state["start"], state["records"]
    done = 0
    for p in paths:
        try:
            done += Path(p).stat().st_mtime >= start
        except OSError:
            pass
    total = len(paths)
    elapsed = time.time() - start
    eta = f"{elapsed / done * (total - done):.0f} s" if done else "?"
    width = 30
    filled = int(width * done / total) if total else width
    return f"[{'#' * filled}{'.' * (width - filled)}] {done}/{total} runs, {elapsed:.0f} s elapsed, ETA {eta}"


class SweepProgress(Callback):
    """Runs done / total and an ETA on stderr after each job of a multirun (joblib's workers)."""

    def on_job_end(self, config: DictConfig, job_return: Any, **kwargs: Any) -> None:
        from hydra.types import RunMode

        if config.hydra.mode != RunMode.MULTIRUN or os.environ.get("SUBMITIT_EXECUTOR"):
            return   # inside a Submitit element: the submitting terminal shows the sweep's progress
        line = progress_line(Path(config.hydra.sweep.dir))
        # the job's logging config is active here: `freeflyer -q` (root at WARNING) drops the line
        if line and logging.getLogger().isEnabledFor(logging.INFO):
            print(line, file=sys.stderr, flush=True)


# ------------------------------------------------------------------------------ registration
@dataclass
class FreeflyerSweeperConf:
    _target_: str = "hydra_plugins.freeflyer_sweeper.FreeflyerSweeper"
    max_batch_size: Optional[int] = None
    params: Optional[dict[str, str]] = None
    nonzero_exit: bool = True     # exit 1 when any run of the sweep did not end ok


def register_sweeper() -> None:
    """``hydra/sweeper=freeflyer`` (the run pipeline's default; ``parallel_validation`` is its old name),
    the local launcher ``hydra/launcher=freeflyer_joblib`` and the packed Submitit launchers ``hydra/launcher=freeflyer_slurm`` / ``freeflyer_submitit_local``."""
    from hydra.core.config_store import ConfigStore

    cs = ConfigStore.instance()
    for name in ("freeflyer", "parallel_validation"):
        cs.store(group="hydra/sweeper", name=name, node=FreeflyerSweeperConf, provider="freeflyer")
    from hydra_plugins.freeflyer_sweeper import register_optuna

    register_optuna()
    try:
        from hydra_plugins.freeflyer_sweeper.joblib_launcher import register_joblib_launcher
    except ImportError:   # hydra-joblib-launcher not installed
        pass
    else:
        register_joblib_launcher()
    try:
        from hydra_plugins.freeflyer_sweeper.launcher import register_launchers
    except ImportError:   # hydra-submitit-launcher not installed: the joblib path still works
        return
    register_launchers()
