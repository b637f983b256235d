"""``python -m pipelines.run scenario=pm_capture controller=mb1 hydra.run.dir=DIR`` -> DIR/results.parquet.

With ``-m`` (multirun) every combination of the swept values runs (in parallel by default),
each into ``<sweep dir>/<key=value/...>/results.parquet``. A run that fails is recorded with its
status and message and the sweep goes on; re-running the same sweep skips complete runs.
"""
from __future__ import annotations

import json
import shutil
import sys
import traceback
from pathlib import Path

import hydra
import pandas as pd
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig, OmegaConf

from freeflyer.scenarios.maneuver import run_maneuver
from freeflyer.results.writer import provenance, write_results
from freeflyer.pipelines.schema import register
from freeflyer.pipelines.sweep import is_complete
from freeflyer.pipelines import CONF_DIR
from freeflyer.pipelines.watchdog import watch_parent

register()


def _meta(cfg: DictConfig, info: dict) -> dict:
    return {"config": OmegaConf.to_yaml(cfg), "status": info["status"], "message": info["message"],
            "seed": str(cfg.uncertainty.seed), "saturation_counts": json.dumps(info.get("saturation_counts", {})),
            "capture_start": json.dumps(info.get("capture_start", {})), "replans": json.dumps(info.get("replans", [])),
            **provenance()}


def execute(cfg: DictConfig, out_dir: Path) -> dict:
    """Run one maneuver and write ``out_dir/results.parquet``; returns the run's info.
    A ValueError (bad settings) propagates; the caller decides whether to record it."""
    plain = OmegaConf.to_container(cfg, resolve=True)
    fmu_path = None
    if cfg.sim.plant == "fmu":  # the plant FMU (built once from the true robot, cached)
        from freeflyer.fmu.builder import cached_fmu

        fmu_path = cfg.sim.fmu or cached_fmu(plain["robot"], version=2)
    frame, info = run_maneuver(plain, robot_source=f"conf/robot ({cfg.robot.name})", fmu_path=fmu_path)
    write_results(out_dir / "results.parquet", frame, _meta(cfg, info))
    return info


def record_failure(cfg: DictConfig, out_dir: Path, message: str) -> dict:
    """A run that could not run at all: an empty results file with status failed."""
    info = {"status": "failed", "message": message}
    write_results(out_dir / "results.parquet", pd.DataFrame({"t": pd.Series([], dtype=float)}), _meta(cfg, info))
    return info


def run_job(cfg: DictConfig, out_dir: Path, *, sweeping: bool) -> dict:
    """One job of a run or a sweep: skip when complete (sweeps), record failures (sweeps)."""
    if sweeping and is_complete(out_dir):
        return {"status": "skipped", "message": "complete"}
    try:
        return execute(cfg, out_dir)
    except ValueError as exc:
        if not sweeping:
            raise
        return record_failure(cfg, out_dir, str(exc))
    except Exception as exc:  # noqa: BLE001 -- a crash is recorded, the sweep goes on
        record_failure(cfg, out_dir, f"internal error: {type(exc).__name__}: {exc}")
        if not sweeping:
            raise
        traceback.print_exc()
        return {"status": "failed", "message": str(exc)}


def _discard_run_dir(out_dir: Path, output_subdir: str | None) -> None:
    """A refused run leaves nothing: remove what Hydra wrote before the task (its config copy)
    and the run folder if that leaves it empty."""
    if (out_dir / "results.parquet").exists():
        return
    if output_subdir:
        shutil.rmtree(out_dir / output_subdir, ignore_errors=True)
    try:
        out_dir.rmdir()
    except OSError:  # not empty (or gone): leave it
        pass


@hydra.main(version_base="1.3", config_path=CONF_DIR, config_name="run")
def main(cfg: DictConfig) -> None:
    hc = HydraConfig.get()
    out_dir = Path(hc.runtime.output_dir)
    sweeping = hc.mode == RunMode.MULTIRUN
    if sweeping:  # a worker of a sweep ends when the sweep's main process is killed
        watch_parent()
    try:
        info = run_job(cfg, out_dir, sweeping=sweeping)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        _discard_run_dir(out_dir, hc.output_subdir)
        sys.exit(2)
    if not sweeping:
        print(f"{info['status']}: {out_dir / 'results.parquet'} {info['message']}".rstrip())


if __name__ == "__main__":  # python -m pipelines.run: the same command-line checks as `freeflyer run`
    from freeflyer.cli import main as cli_main

    cli_main(["run", *sys.argv[1:]])
