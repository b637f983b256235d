"""``python -m pipelines.run scenario=pm_capture controller=mb1 hydra.run.dir=DIR``: one run, recorded
under DIR (``DIR/runs/.../<run>.parquet`` and ``DIR/samples/.../<run>.parquet``, see
:mod:`freeflyer.results.records`).

With ``-m`` (multirun) every combination of the swept values is a run of one results folder
(``hydra.sweep.dir``). A run that fails is recorded with its status and message and the sweep
goes on; rerunning the sweep skips complete runs and reruns ``error``/``timeout`` ones (and
``failed`` ones with ``retry_failed=true``). The task returns ``objective.metric`` of the run
(what ``hydra/sweeper=optuna`` minimises).
"""
from __future__ import annotations

import math
import os
import sys
import time
import traceback
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig, OmegaConf

from freeflyer.pipelines.schema import register
from freeflyer.pipelines import CONF_DIR
from freeflyer.pipelines.watchdog import watch_parent
from freeflyer.results import records

register()


class ObjectiveError(RuntimeError):
    """A run whose objective is not a number (it did not end ok, or the metric is NaN)."""


def _log_path() -> str | None:
    """This run's own log when a packed Submitit element runs it (its stdout and stderr), else
    the Submitit log of the job running this process (None outside Submitit)."""
    if not os.environ.get("SUBMITIT_EXECUTOR"):
        return None
    if os.environ.get("FREEFLYER_RUN_LOG"):
        return os.environ["FREEFLYER_RUN_LOG"]
    try:
        import submitit

        return str(submitit.JobEnvironment().paths.stdout.resolve())
    except Exception:  # noqa: BLE001 -- the link is a convenience; the run is recorded regardless
        return None


def objective_columns() -> list[str]:
    """The run-table columns ``objective.metric`` may name: the numeric metrics of a record."""
    import pyarrow as pa

    return [name for name, kind, _ in records._METRICS if pa.types.is_floating(kind) or pa.types.is_integer(kind)]


def check_objective(cfg: DictConfig) -> None:
    metric = cfg.objective.metric
    columns = objective_columns()
    if metric not in columns:
        raise ValueError(f"objective.metric: {metric!r} is not a numeric run-table column (have {', '.join(columns)})")


def _choice_source(choices: dict | None, cfg: DictConfig) -> str:
    """How the checks' messages name the robot: the file of the ``robot`` choice (a robot file
    given by its path, else ``conf/robot/<choice>.yaml``), not the ``name`` inside it."""
    from freeflyer.pipelines.robots import is_robot_path

    choice = (choices or {}).get("robot")
    if choice and is_robot_path(str(choice)):
        return str(choice)
    if choice:
        return f"conf/robot/{choice}.yaml"
    return f"conf/robot ({cfg.robot.get('name', '?')})"


def _seed_problem(cfg: DictConfig) -> None:
    seed = cfg.uncertainty.seed
    if not 0 <= seed < 2**32:  # numpy's SeedSequence range for one word; a larger one is a typo
        raise ValueError(f"uncertainty.seed: an integer in [0, 2^32) (got {seed})")


def check_config(cfg: DictConfig, *, choices: dict | None = None, sweeping: bool = False) -> None:
    """Every check of a run's settings that needs no simulation and no compiled model, before
    Hydra creates any folder (:func:`freeflyer.cli.check_command`): the objective, and for a single
    run the robot description (read, not compiled), the robot-scenario fit, every value's range and
    the FMU. One-line ValueError naming the key or file. A sweep's jobs are checked by the sweeper
    (a job with a bad value is recorded ``failed`` and the others run)."""
    from freeflyer.model.description import parse_robot
    from freeflyer.scenarios.maneuver import validate_settings

    check_objective(cfg)
    for group in ("robot", "scenario", "controller"):
        if OmegaConf.is_missing(cfg, group) or cfg.get(group) is None:
            raise ValueError(f"{group}: a {group} is required (removed by ~{group}?); give {group}=<name>")
    if sweeping:
        return
    _seed_problem(cfg)
    try:
        plain = OmegaConf.to_container(cfg, resolve=True)
    except Exception as exc:  # noqa: BLE001 -- an interpolation that does not resolve
        raise ValueError(f"config: {type(exc).__name__}: {exc}".splitlines()[0]) from None
    robot = plain.get("robot")
    if not isinstance(robot, dict):
        return  # a robot named by a path: read and checked by the run itself
    desc = parse_robot(robot, source=_choice_source(choices, cfg))
    validate_settings(plain, desc)   # the robot-scenario fit and every value's range
    fmu = plain["sim"].get("fmu")
    if fmu:
        from freeflyer.scenarios.maneuver import fmu_robot_name

        made_for = fmu_robot_name(fmu)
        ident = "freeflyer_" + "".join(ch if ch.isalnum() else "_" for ch in desc.name)
        if made_for is not None and made_for != ident:
            raise ValueError(f"sim.fmu={fmu}: an FMU of model {made_for!r}, not of this run's robot {desc.name!r} "
                             f"(expected {ident}; build it with freeflyer fmu robot=...)")


def robot_source(cfg: DictConfig) -> str | None:
    """Where the run's robot was read from (the run record's ``robot_source``), from Hydra's
    record of the robot choice and its config sources; None outside a Hydra run of ``run``."""
    from freeflyer.pipelines.robots import robot_source as find_source

    try:
        runtime = HydraConfig.get().runtime
    except ValueError:  # not inside a Hydra app (the library, a test composing by hand)
        return None
    choice = runtime.choices.get("robot")
    if choice is None:   # composed outside the run app (the main job's workers): the built-ins
        return f"conf/robot/{cfg.robot.name}.yaml" if "robot" in cfg else None
    return find_source(str(choice), OmegaConf.to_container(runtime.config_sources))

def _element_log() -> str | None:
    """The stderr file of the Submitit array element running this process (None outside)."""
    return os.environ.get("FREEFLYER_ELEMENT_LOG") if os.environ.get("SUBMITIT_EXECUTOR") else None


def _time_limit(exc: BaseException) -> bool:
    """Submitit's signal that the time limit is reached (``UncompletedJobError``): not a run's error."""
    return type(exc).__name__ in ("UncompletedJobError", "TimeLimitReached")


_SUMMARIES: dict = {}   # results folder -> this process's RecordSummary: a write buffer, not results state


def summary_for(root: Path, summaries: dict = _SUMMARIES) -> records.RecordSummary:
    """This process's :class:`~freeflyer.results.records.RecordSummary` of results folder ``root``
    (the copies of its records that let a reader build the run table without opening each one);
    written every 50 records and when the process exits normally."""
    key = str(Path(root).resolve())
    if key not in summaries:
        import atexit

        summaries[key] = records.RecordSummary(root, every=50)
        atexit.register(summaries[key].flush)
    return summaries[key]


def execute(cfg: DictConfig, root: Path, *, overrides=(), log_path: str | None = None, t0: float | None = None,
            plain: dict | None = None, summary: records.RecordSummary | None = None,
            source: str | None = None) -> dict:
    """Run one maneuver and record it under ``root``; returns the run's info (status, message,
    record path, run-table row). A ValueError (bad settings) propagates; the caller decides how
    to record it. ``plain``: ``cfg`` resolved, when the caller has it."""
    from freeflyer.scenarios.maneuver import run_maneuver

    t0 = time.perf_counter() if t0 is None else t0
    plain = OmegaConf.to_container(cfg, resolve=True) if plain is None else plain
    fmu_path = None
    if cfg.sim.plant == "fmu":  # the plant FMU (built once from the true robot, cached)
        from freeflyer.fmu.builder import cached_fmu

        fmu_path = cfg.sim.fmu or cached_fmu(plain["robot"], version=2)
    source = source or robot_source(cfg)
    frame, info = run_maneuver(plain, robot_source=source or f"conf/robot ({cfg.robot.name})", fmu_path=fmu_path)
    record, row = records.write_run(root, plain, frame, info, overrides=overrides, log_path=log_path,
                                    wall_time_s=time.perf_counter() - t0, config_yaml=OmegaConf.to_yaml(cfg),
                                    robot_source=source, summary=summary, element_log=_element_log())
    return {**info, "record": record, "row": row}


def record_failure(cfg: DictConfig | None, root: Path, status: str, message: str, *, overrides=(),
                   log_path: str | None = None, t0: float | None = None,
                   summary: records.RecordSummary | None = None) -> dict:
    """A run that could not run (status failed) or crashed (status error): a record, no samples."""
    plain = None if cfg is None else OmegaConf.to_container(cfg, resolve=True)
    record = records.write_failure(root, overrides, status, message, plain, log_path=log_path,
                                   config_yaml="" if cfg is None else OmegaConf.to_yaml(cfg),
                                   wall_time_s=math.nan if t0 is None else time.perf_counter() - t0,
                                   robot_source=None if cfg is None else robot_source(cfg),
                                   summary=summary, element_log=_element_log())
    return {"status": status, "message": message, "record": record}


def run_job(cfg: DictConfig, root, *, sweeping: bool, overrides=(), log_path: str | None = None,
            source: str | None = None) -> dict:
    """One run of a sweep (or a single run) recorded under the results folder ``root``.

    Sweeping, a complete run is skipped (``skipped`` True, its recorded status kept). Bad settings
    (ValueError) are recorded ``failed``; any other exception ``error`` (retried by the next sweep),
    the traceback on stderr. A single run re-raises the ValueError without writing anything (the
    caller prints its one line and exits 2)."""
    root = Path(root)
    t0 = time.perf_counter()
    summary = summary_for(root) if sweeping else None
    try:
        plain = OmegaConf.to_container(cfg, resolve=True)
    except Exception as exc:  # noqa: BLE001 -- e.g. an interpolation that does not resolve: a bad config
        message = f"config: {type(exc).__name__}: {exc}".splitlines()[0]
        if not sweeping:
            raise ValueError(message) from None
        return record_failure(None, root, "failed", message, overrides=overrides, log_path=log_path, t0=t0,
                              summary=summary)
    claim = None
    if sweeping:
        status, _ = records.record_state(root, plain, retry_failed=bool(cfg.get("retry_failed", False)))
        rec_path, _ = records.record_paths(root, plain, records.run_id(plain))
        if status is not None:
            return {"status": status, "message": "complete", "record": rec_path, "skipped": True}
        from freeflyer.results.claims import claim_run

        claim = claim_run(rec_path)
        if claim is None:  # an identical sweep running now has this run: it records it
            return {"status": "claimed", "message": "running in another process", "record": rec_path,
                    "skipped": True}
    try:
        return execute(cfg, root, overrides=overrides, log_path=log_path, t0=t0, plain=plain, summary=summary,
                       source=source)
    except ValueError:
        if not sweeping:  # a single run refused: its one line and exit status say it, nothing is written
            raise
        return record_failure(cfg, root, "failed", str(sys.exc_info()[1]), overrides=overrides, log_path=log_path,
                              t0=t0, summary=summary)
    except OSError:
        if not sweeping:  # the machine (full disk, unwritable folder): the command's one line, exit 3
            raise
        traceback.print_exc()
        return record_failure(cfg, root, "error", f"{type(sys.exc_info()[1]).__name__}: {sys.exc_info()[1]}",
                              overrides=overrides, log_path=log_path, t0=t0, summary=summary)
    except Exception as exc:  # noqa: BLE001 -- a crash is recorded (retried next time), the sweep goes on
        if _time_limit(exc):   # the run is left without a record: the sweeper records it timeout
            raise
        traceback.print_exc()
        return record_failure(cfg, root, "error", f"{type(exc).__name__}: {exc}", overrides=overrides,
                              log_path=log_path, t0=t0, summary=summary)
    finally:
        if claim is not None:
            claim.release()


def objective(info: dict, metric: str) -> float:
    """``metric`` of the run's record; ObjectiveError when the run did not end ok or it is NaN."""
    rec = info.get("row") or records.read_record(info["record"])
    if rec["status"] != "ok":
        raise ObjectiveError(f"run {rec['run']} ended {rec['status']} ({rec['message']}): no objective {metric}")
    if metric not in rec:
        raise ObjectiveError(f"objective.metric: {metric!r} is not a run-table column (e.g. peak_ee_err, "
                             "final_ee_err, peak_thrust, thrust_impulse, peak_joint_torque)")
    value = rec[metric]
    if value is None:   # NULL: the measure does not apply to this run
        raise ObjectiveError(f"run {rec['run']}: {metric} is NULL (no such signal in this scenario)")
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise ObjectiveError(f"objective.metric: {metric} of run {rec['run']} is not a number ({value!r})") from None
    if not math.isfinite(value):
        raise ObjectiveError(f"run {rec['run']}: {metric} is {value} (no such signal in this scenario?)")
    return value


def _discard_empty_run_dir(root: Path) -> None:
    """A refused single run leaves nothing: the results folder Hydra created for it is removed
    when it is still empty (a folder holding other runs is left alone)."""
    try:
        root.rmdir()
    except OSError:  # not empty (or gone)
        pass


@hydra.main(version_base="1.3", config_path=CONF_DIR, config_name="run")
def main(cfg: DictConfig) -> float | None:
    hc = HydraConfig.get()
    sweeping = hc.mode == RunMode.MULTIRUN
    if sweeping:  # a worker of a sweep ends when the sweep's main process is killed
        watch_parent()
    root = Path(hc.sweep.dir if sweeping else hc.run.dir)
    overrides = [o for o in hc.overrides.task]
    if sweeping:
        return _task(cfg, hc, root, overrides, sweeping)
    from freeflyer.cli import one_line_errors

    with one_line_errors(str(root)):  # a full disk, an unwritable folder: one line, exit 3
        return _task(cfg, hc, root, overrides, sweeping)


def _task(cfg: DictConfig, hc, root: Path, overrides: list[str], sweeping: bool) -> float | None:
    try:
        info = run_job(cfg, root, sweeping=sweeping, overrides=overrides, log_path=_log_path(),
                       source=robot_source(cfg))
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        _discard_empty_run_dir(root)
        sys.exit(2)
    if sweeping:
        if info["status"] == "claimed":  # another sweep runs it now: no objective here
            return None
        return objective(info, str(cfg.objective.metric))
    print(f"{info['status']}: {info['record']} {info['message']}".rstrip())
    if info["status"] != "ok":  # missed, diverged, failed, error, timeout: the run did not do its task
        sys.exit(1)
    return None


if __name__ == "__main__":  # python -m pipelines.run: the same command-line checks as `freeflyer run`
    from freeflyer.cli import main as cli_main

    cli_main(["run", *sys.argv[1:]])
