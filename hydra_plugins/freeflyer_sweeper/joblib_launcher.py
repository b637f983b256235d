"""The local sweep launcher (``hydra/launcher=parallel``, the default): Hydra's joblib launcher
with the per-job work of its workers cut down (issue 23).

Hydra's joblib launcher sends every job to a loky worker as its own task (its config loader,
master config and Hydra's singletons pickled each time) and composes each job's config from
the YAML files in the worker (~0.1-0.3 s a job, as long as a short run's simulation). Here:

* jobs go to the workers in chunks (``runs_per_task``, default: about four tasks per worker),
  so the loky workers -- reused for the whole sweep, compiled model loaded once -- receive the
  shared objects once per chunk;
* a worker composes a job whose overrides differ from an earlier one's only by plain values
  (``uncertainty.seed=3``) from a copy of that earlier composition with the values set as Hydra
  sets them (:func:`compose_job`); anything else (a group choice, ``+``/``~``, ``hydra.*``) is
  composed by Hydra from the files. The result is the config Hydra composes (tested against
  ``load_sweep_config``), so records, run ids, statuses and reruns are unchanged.
"""
# No ``from __future__ import annotations`` here: Hydra's plugin scan executes this module without
# entering it in sys.modules, and a dataclass with postponed (string) annotations then fails, as
# dataclasses looks its module up there (seen in tab completion).
import copy
import logging
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, List, Sequence

from hydra.core.hydra_config import HydraConfig
from hydra.core.singleton import Singleton
from hydra.core.utils import JobReturn, configure_log, filter_overrides, run_job, setup_globals
from hydra_plugins.hydra_joblib_launcher.config import JobLibLauncherConf
from hydra_plugins.hydra_joblib_launcher.joblib_launcher import JoblibLauncher
from omegaconf import DictConfig, OmegaConf, open_dict

log = logging.getLogger(__name__)

_BASES: dict = {}   # (master identity, structural overrides) -> a composed sweep config of this worker


def _master_key(master: DictConfig) -> tuple:
    h = master.hydra
    return (str(h.job.config_name), tuple(OmegaConf.to_container(h.overrides.hydra)),
            tuple(OmegaConf.to_container(h.overrides.task)), str(h.sweep.dir))


def compose_job(config_loader, master: DictConfig, overrides: Sequence[str], bases: dict = _BASES) -> DictConfig:
    """The sweep config of one job, equal to ``config_loader.load_sweep_config(master, overrides)``.

    Hydra composes from the files once per set of structural overrides (everything that is not
    a plain value change of a key the config has); a job that differs only by values is a deep
    copy of that composition with the values applied as Hydra applies them
    (``OmegaConf.update(..., merge=True)`` in order) and the two fields Hydra derives from a job's
    overrides (``hydra.overrides.task``, ``hydra.job.override_dirname``) set as Hydra sets them.
    """
    from hydra.core.override_parser.overrides_parser import OverridesParser
    from hydra._internal.config_loader_impl import get_overrides_dirname

    from freeflyer.pipelines.sweep import _is_fast

    parsed = OverridesParser.create().parse_overrides(list(overrides))
    choices = dict(master.hydra.runtime.choices)
    fast = [ov for ov in parsed if _is_fast(ov, choices, master)]
    if not fast:
        return config_loader.load_sweep_config(master, list(overrides))
    slow = [ov.input_line for ov in parsed if ov not in fast]
    key = (_master_key(master), tuple(slow))
    base = bases.get(key)
    if base is None:
        if len(bases) > 32:
            bases.clear()
        base = bases[key] = config_loader.load_sweep_config(master, slow)
    if not all(_is_fast(ov, dict(base.hydra.runtime.choices), base) for ov in fast):
        return config_loader.load_sweep_config(master, list(overrides))   # a key only some group choice has
    cfg = copy.deepcopy(base)
    try:
        for ov in fast:   # ConfigLoaderImpl._apply_overrides_to_config, a value change
            OmegaConf.update(cfg, ov.key_or_group, ov.value(), merge=True)
    except Exception:  # noqa: BLE001 -- a value the config refuses: Hydra's own composition raises its error
        return config_loader.load_sweep_config(master, list(overrides))
    task = [ov for ov in parsed if not ov.is_hydra_override()]
    cfg.hydra.overrides.task = [ov.input_line for ov in task]
    dirname = cfg.hydra.job.config.override_dirname
    cfg.hydra.job.override_dirname = get_overrides_dirname(overrides=task, kv_sep=dirname.kv_sep,
                                                           item_sep=dirname.item_sep,
                                                           exclude_keys=dirname.exclude_keys)
    OmegaConf.copy_cache(from_config=master, to_config=cfg)
    return cfg


def execute_jobs(items: Sequence[tuple[int, Sequence[str]]], hydra_context, config: DictConfig, task_function,
                 singleton_state: Dict[Any, Any]) -> List[JobReturn]:
    """A chunk of jobs in one worker, each as ``hydra_joblib_launcher._core.execute_job`` runs one."""
    out = []
    for idx, overrides in items:
        setup_globals()
        Singleton.set_state(singleton_state)
        sweep_config = compose_job(hydra_context.config_loader, config, overrides)
        with open_dict(sweep_config):
            sweep_config.hydra.job.id = f"{sweep_config.hydra.job.name}_{idx}"
            sweep_config.hydra.job.num = idx
        HydraConfig.instance().set_config(sweep_config)
        out.append(run_job(hydra_context=hydra_context, config=sweep_config, task_function=task_function,
                           job_dir_key="hydra.sweep.dir", job_subdir_key="hydra.sweep.subdir"))
    return out


class FreeflyerJoblibLauncher(JoblibLauncher):
    """Hydra's joblib launcher (loky workers, one per core by default) with chunked tasks and
    composition from a worker's earlier composition (module docstring)."""

    def __init__(self, runs_per_task: int | None = None, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        if runs_per_task is not None and int(runs_per_task) < 1:
            raise ValueError(f"hydra.launcher.runs_per_task: must be >= 1 or null (got {runs_per_task})")
        self.runs_per_task = None if runs_per_task is None else int(runs_per_task)

    def launch(self, job_overrides: Sequence[Sequence[str]], initial_job_idx: int) -> Sequence[JobReturn]:
        from joblib import Parallel, delayed, effective_n_jobs
        from hydra_plugins.hydra_joblib_launcher._core import process_joblib_cfg

        setup_globals()
        assert self.config is not None and self.task_function is not None and self.hydra_context is not None
        configure_log(self.config.hydra.hydra_logging, self.config.hydra.verbose)
        sweep_dir = Path(str(self.config.hydra.sweep.dir))
        sweep_dir.mkdir(parents=True, exist_ok=True)
        joblib_cfg = dict(self.joblib)
        joblib_cfg["backend"] = "loky"   # as Hydra's: the threading backend is incompatible with Hydra
        process_joblib_cfg(joblib_cfg)
        n_workers = max(1, effective_n_jobs(joblib_cfg.get("n_jobs", -1)))
        size = self.runs_per_task or max(1, math.ceil(len(job_overrides) / (4 * n_workers)))
        joblib_cfg["batch_size"] = 1   # a task is already a chunk
        log.info(f"Joblib.Parallel({','.join(f'{k}={v}' for k, v in joblib_cfg.items())}) is launching "
                 f"{len(job_overrides)} jobs, {size} a task")
        items = [(initial_job_idx + k, list(o)) for k, o in enumerate(job_overrides)]
        for idx, overrides in items:
            log.info(f"\t#{idx} : {' '.join(filter_overrides(overrides))}")
        singleton_state = Singleton.get_state()
        chunks = [items[i:i + size] for i in range(0, len(items), size)]
        results = Parallel(**joblib_cfg)(
            delayed(execute_jobs)(chunk, self.hydra_context, self.config, self.task_function, singleton_state)
            for chunk in chunks)
        runs = [ret for chunk in results for ret in chunk]
        assert all(isinstance(r, JobReturn) for r in runs)
        return runs


@dataclass
class FreeflyerJoblibConf(JobLibLauncherConf):
    _target_: str = "hydra_plugins.freeflyer_sweeper.joblib_launcher.FreeflyerJoblibLauncher"
    runs_per_task: Any = None   # jobs a worker gets at once; null: about four tasks per worker


def register_joblib_launcher() -> None:
    from hydra.core.config_store import ConfigStore

    ConfigStore.instance().store(group="hydra/launcher", name="freeflyer_joblib", node=FreeflyerJoblibConf,
                                 provider="freeflyer")
