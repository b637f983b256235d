"""Sweep support for the run pipeline: skip complete runs, record failures, show progress."""
from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path
from dataclasses import dataclass
from typing import Any, Dict, Optional

from hydra.experimental.callback import Callback
from omegaconf import DictConfig

from freeflyer.results.dataset import RESULTS_FILE, run_status

__all__ = ["SweepProgress", "is_complete", "sweep_size"]

_STATE = ".progress.json"


def is_complete(run_dir: Path) -> bool:
    """A run whose results file exists and records a status (ok, diverged or failed)."""
    return run_status(run_dir) is not None


def sweep_size(config: DictConfig) -> int:
    """Number of jobs of a multirun: the product of the sizes of every sweep override
    (command line and ``hydra.sweeper.params``)."""
    from hydra.core.override_parser.overrides_parser import OverridesParser

    parser = OverridesParser.create()
    texts = list(config.hydra.overrides.task)
    params = config.hydra.sweeper.get("params") or {}
    texts += [f"{k}={v}" for k, v in params.items()]
    sizes: dict[str, int] = {}
    for ov in parser.parse_overrides(texts):
        if ov.is_sweep_override():
            sizes[ov.get_key_element()] = len(list(ov.sweep_string_iterator()))
    return math.prod(sizes.values()) if sizes else 1


class SweepProgress(Callback):
    """Runs done / total and an ETA on stderr after each job of a multirun."""

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        sweep_dir = Path(config.hydra.sweep.dir)
        sweep_dir.mkdir(parents=True, exist_ok=True)
        total = sweep_size(config)
        done = sum(1 for p in sweep_dir.rglob(RESULTS_FILE) if is_complete(p.parent))
        (sweep_dir / _STATE).write_text(json.dumps({"total": total, "start": time.time(), "done_at_start": done}))
        print(f"sweep: {total} runs ({done} already complete) -> {sweep_dir}", file=sys.stderr, flush=True)

    def on_job_end(self, config: DictConfig, job_return: Any, **kwargs: Any) -> None:
        from hydra.types import RunMode

        hc = config.hydra
        if hc.mode != RunMode.MULTIRUN:
            return
        sweep_dir = Path(hc.sweep.dir)
        try:
            state = json.loads((sweep_dir / _STATE).read_text())
        except (OSError, ValueError):
            return
        done = sum(1 for p in sweep_dir.rglob(RESULTS_FILE) if is_complete(p.parent))
        total = max(state["total"], done)
        new = done - state["done_at_start"]
        elapsed = time.time() - state["start"]
        eta = elapsed / new * (total - done) if new > 0 else float("nan")
        width = 30
        filled = int(width * done / total) if total else width
        print(f"[{'#' * filled}{'.' * (width - filled)}] {done}/{total} runs, {elapsed:.0f} s elapsed, "
              f"ETA {eta:.0f} s", file=sys.stderr, flush=True)


@dataclass
class ParallelValidationSweeperConf:
    _target_: str = "hydra_plugins.freeflyer_sweeper.ParallelValidationSweeper"
    max_batch_size: Optional[int] = None
    params: Optional[Dict[str, str]] = None


def register_sweeper() -> None:
    """``hydra/sweeper=parallel_validation`` (the run pipeline's default)."""
    from hydra.core.config_store import ConfigStore

    ConfigStore.instance().store(group="hydra/sweeper", name="parallel_validation",
                                 node=ParallelValidationSweeperConf, provider="freeflyer")

