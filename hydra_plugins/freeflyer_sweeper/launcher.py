"""Submitit launchers that pack several runs into one job-array element.

``hydra/launcher=slurm`` (conf/hydra/launcher/slurm.yaml) and ``submitit_local_small`` use them.
One pm_capture run takes ~0.5 s but an element costs ~3 s to start (interpreter, imports,
compiled-model load); ``runs_per_job=20`` amortises that. An element that reaches the time limit
is requeued by Submitit (``max_num_timeout`` times) and resumes: the runs it had recorded are
skipped, the rest run. After the last requeue its unfinished runs are recorded ``timeout`` by
the sweeper (rerun by the next sweep). While the array runs, the submitting terminal shows
runs done / total and an ETA, counted from the run records on disk.
"""

import logging
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

from hydra.core.singleton import Singleton
from hydra.core.utils import JobReturn, filter_overrides
from hydra_plugins.hydra_submitit_launcher.config import BaseQueueConf, LocalQueueConf, SlurmQueueConf
from hydra_plugins.hydra_submitit_launcher.submitit_launcher import BaseSubmititLauncher
from omegaconf import OmegaConf

log = logging.getLogger(__name__)

_OWN = ("runs_per_job", "progress_interval")


class _PackedSubmititLauncher(BaseSubmititLauncher):
    def __init__(self, runs_per_job: int = 1, progress_interval: float = 10.0, **params: Any) -> None:
        super().__init__(**params)
        if int(runs_per_job) < 1:
            raise ValueError(f"hydra.launcher.runs_per_job: must be >= 1 (got {runs_per_job})")
        self.runs_per_job = int(runs_per_job)
        self.progress_interval = float(progress_interval)

    def __call__(self, chunk: list, singleton_state: dict) -> list[JobReturn]:  # type: ignore[override]
        """One array element: its runs one after the other (each skips itself when already recorded)."""
        # the base class by name, not super(): Hydra's plugin scan may re-import this module in the
        # element, making a new class object of which ``self`` is not an instance
        return [BaseSubmititLauncher.__call__(self, overrides, key, num, job_id, singleton_state)
                for overrides, key, num, job_id in chunk]

    def _executor(self):
        import submitit

        params = dict(self.params)
        init_params = {"folder": params["submitit_folder"]}
        if "max_num_timeout" in params:
            init_params[f"{self._EXECUTOR}_max_num_timeout"] = params["max_num_timeout"]
        executor = submitit.AutoExecutor(cluster=self._EXECUTOR, **init_params)
        baseparams = set(OmegaConf.structured(BaseQueueConf).keys())
        executor.update_parameters(**{k if k in baseparams else f"{self._EXECUTOR}_{k}": v for k, v in params.items()
                                      if k not in ("submitit_folder", "max_num_timeout")})
        return executor

    def launch(self, job_overrides: Sequence[Sequence[str]], initial_job_idx: int) -> Sequence[Any]:
        from freeflyer.pipelines.sweep import progress_line

        assert self.config is not None
        sweep_dir = Path(str(self.config.hydra.sweep.dir))
        sweep_dir.mkdir(parents=True, exist_ok=True)
        state = Singleton.get_state()
        items = []
        for k, overrides in enumerate(job_overrides):
            idx = initial_job_idx + k
            log.info(f"\t#{idx} : {' '.join(filter_overrides(overrides))}")
            items.append((list(overrides), "hydra.sweep.dir", idx, f"job_id_for_{idx}"))
        chunks = [items[i:i + self.runs_per_job] for i in range(0, len(items), self.runs_per_job)]
        executor = self._executor()
        jobs = executor.map_array(self, chunks, [state] * len(chunks))
        print(f"submitted {len(items)} runs as {len(jobs)} array elements ({self.runs_per_job} runs each) "
              f"-> logs {Path(str(self.params['submitit_folder'])).parent}", file=sys.stderr, flush=True)
        last = ""
        while not all(j.done() for j in jobs):
            time.sleep(min(self.progress_interval, 1.0) if not last else self.progress_interval)
            line = progress_line(sweep_dir)
            if line and line != last:
                print(line, file=sys.stderr, flush=True)
                last = line
        out: list[Any] = []
        for job, chunk in zip(jobs, chunks):
            logfile = str(job.paths.stdout)
            try:
                rets = list(job.results()[0])
            except Exception as exc:  # noqa: BLE001 -- timed out too often, cancelled, node failure
                rets = [exc] * len(chunk)
            for ret in rets:
                try:
                    ret.log_path = logfile
                except AttributeError:
                    pass
            out.extend(rets)
        return out


class PackedLocalLauncher(_PackedSubmititLauncher):
    _EXECUTOR = "local"


class PackedSlurmLauncher(_PackedSubmititLauncher):
    _EXECUTOR = "slurm"


@dataclass
class PackedSlurmConf(SlurmQueueConf):
    _target_: str = "hydra_plugins.freeflyer_sweeper.launcher.PackedSlurmLauncher"
    runs_per_job: int = 1            # runs one after the other in one array element
    progress_interval: float = 10.0  # s between progress lines in the submitting terminal


@dataclass
class PackedLocalConf(LocalQueueConf):
    _target_: str = "hydra_plugins.freeflyer_sweeper.launcher.PackedLocalLauncher"
    runs_per_job: int = 1
    progress_interval: float = 10.0


def register_launchers() -> None:
    from hydra.core.config_store import ConfigStore

    cs = ConfigStore.instance()
    cs.store(group="hydra/launcher", name="freeflyer_slurm", node=PackedSlurmConf, provider="freeflyer")
    cs.store(group="hydra/launcher", name="freeflyer_submitit_local", node=PackedLocalConf, provider="freeflyer")
