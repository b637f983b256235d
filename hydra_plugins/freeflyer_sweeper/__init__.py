"""Hydra plugins of freeflyer (Hydra loads sweepers and launchers only from ``hydra_plugins``):
the ``freeflyer`` sweeper and (``launcher``) the packed Submitit launchers."""
from __future__ import annotations

import logging
import sys
from pathlib import Path
from typing import Any, List, Optional

from hydra._internal.core_plugins.basic_sweeper import BasicSweeper
from hydra.core.override_parser.overrides_parser import OverridesParser
from omegaconf import OmegaConf

log = logging.getLogger(__name__)


class FreeflyerSweeper(BasicSweeper):
    """Hydra's basic sweeper (cartesian product of the swept values) with freeflyer's records.

    Every job is composed up front (:func:`freeflyer.pipelines.sweep.plan_jobs`): a config that
    cannot be composed is recorded ``failed`` and the sweep goes on; complete runs are filtered
    out before anything is submitted; after the launcher, runs without a record are recorded
    ``timeout``/``error``; then one summary line, and exit status 1 when any run did not end ok
    (``hydra.sweeper.nonzero_exit=false`` keeps 0). Hydra's ``multirun.yaml`` goes to
    ``<sweep dir>/.hydra/`` where Parquet readers do not look.
    """

    def __init__(self, max_batch_size: Optional[int] = None, params: Optional[dict] = None,
                 nonzero_exit: bool = True) -> None:
        super().__init__(max_batch_size=max_batch_size, params=params)
        self.nonzero_exit = nonzero_exit

    def sweep(self, arguments: List[str]) -> Any:
        from freeflyer.pipelines import sweep as sw
        from freeflyer.results.records import HIDDEN_DIR

        assert self.config is not None and self.launcher is not None and self.hydra_context is not None
        parser = OverridesParser.create(config_loader=self.hydra_context.config_loader)
        overrides = parser.parse_overrides(self._parse_config() + list(arguments))
        jobs = [list(j) for batch in self.split_arguments(overrides, None) for j in batch]
        root = Path(str(self.config.hydra.sweep.dir))
        (root / HIDDEN_DIR).mkdir(parents=True, exist_ok=True)
        OmegaConf.save(self.config, root / HIDDEN_DIR / "multirun.yaml")

        plans = sw.plan_jobs(self.hydra_context.config_loader, self.config, jobs, root)
        from freeflyer.pipelines.sweep_warnings import seed_sweep_warnings

        for warning in seed_sweep_warnings([p.cfg for p in plans]):
            log.warning(warning)
        pending = [p for p in plans if p.state == "pending"]
        pending.sort(key=sw.in_progress_at_time_limit)   # runs that hit a time limit last (stable)
        n_invalid = sum(p.state == "invalid" for p in plans)
        n_complete = sum(p.state == "complete" for p in plans)
        print(f"sweep: {len(plans)} jobs: {len(pending)} to run, {n_complete} already complete, "
              f"{n_invalid} with a bad config -> {root}", file=sys.stderr, flush=True)
        for p in plans:
            if p.state == "invalid":
                print(f"  failed (config): {' '.join(p.overrides)}: {p.message}", file=sys.stderr)
        sw.write_progress(root, plans)
        size = self.max_batch_size or len(pending) or 1
        index = {id(p): i for i, p in enumerate(plans)}
        outcomes: dict[int, tuple] = {}   # plan index -> (exception or None, Submitit log)
        returns = []
        for start in range(0, len(pending), size):
            batch = pending[start:start + size]
            try:
                results = list(self.launcher.launch([p.overrides for p in batch], initial_job_idx=start))
            except Exception as exc:  # noqa: BLE001 -- the launcher itself failed: record, then report
                log.error(f"launcher failed: {exc}")
                results = [exc] * len(batch)
            for plan, ret in zip(batch, results + [None] * (len(batch) - len(results))):
                exc = ret if isinstance(ret, BaseException) else getattr(ret, "_return_value", None)
                outcomes[index[id(plan)]] = (exc if isinstance(exc, BaseException) else None,
                                             getattr(ret, "log_path", None))
            returns.append(results)
        line, counts = sw.finish(plans, root, outcomes)
        print(line, flush=True)
        if self.nonzero_exit and any(s != "ok" for s in counts):
            sys.exit(1)
        return returns


ParallelValidationSweeper = FreeflyerSweeper   # the name of earlier configs


def register_optuna() -> None:
    """``hydra/sweeper=freeflyer_optuna``: Hydra's Optuna sweeper that ends a study in which every
    trial failed with one line and an ``optimization_results.yaml`` saying so (Hydra's raises
    ``ValueError: No trials are completed yet``). Nothing when the Optuna plugin is not installed."""
    from dataclasses import dataclass

    from hydra.core.config_store import ConfigStore

    try:
        from hydra_plugins.hydra_optuna_sweeper.config import OptunaSweeperConf
    except ImportError:
        return

    @dataclass
    class FreeflyerOptunaConf(OptunaSweeperConf):
        _target_: str = "hydra_plugins.freeflyer_sweeper.FreeflyerOptunaSweeper"

    ConfigStore.instance().store(group="hydra/sweeper", name="freeflyer_optuna", node=FreeflyerOptunaConf,
                                 provider="freeflyer")


try:
    from hydra_plugins.hydra_optuna_sweeper.optuna_sweeper import OptunaSweeper as _OptunaSweeper
except ImportError:   # the optional extra is not installed
    _OptunaSweeper = None

if _OptunaSweeper is not None:
    class FreeflyerOptunaSweeper(_OptunaSweeper):
        """Hydra's Optuna sweeper; a study with no completed trial ends with one line on stderr,
        ``<sweep dir>/optimization_results.yaml`` saying so, and exit status 1."""

        def setup(self, *, hydra_context, task_function, config) -> None:
            self._config = config
            super().setup(hydra_context=hydra_context, task_function=task_function, config=config)

        def sweep(self, arguments: List[str]) -> Any:
            Path(str(self._config.hydra.sweep.dir)).mkdir(parents=True, exist_ok=True)   # the SQLite storage's folder
            try:
                return super().sweep(arguments)
            except ValueError as exc:
                # optuna's words for "no completed trial": in memory, and with an SQLite storage
                if not any(text in str(exc) for text in ("No trials are completed yet", "Record does not exist")):
                    raise
            root = Path(str(self._config.hydra.sweep.dir))
            n = int(self.sweeper.n_trials)
            line = (f"optuna: every trial of study {self.sweeper.study_name!r} failed ({n} this sweep): no best "
                    f"value; why each failed: the run table {root / 'runs'} (status, message)")
            OmegaConf.save(OmegaConf.create({"name": "optuna", "best_params": None, "best_value": None,
                                             "n_trials": n, "n_complete": 0, "message": line}),
                           root / "optimization_results.yaml")
            print(line, file=sys.stderr, flush=True)
            sys.exit(1)
