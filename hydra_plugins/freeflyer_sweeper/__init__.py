"""A Hydra sweeper for freeflyer's sweeps (Hydra loads sweepers only from ``hydra_plugins``)."""
from hydra._internal.core_plugins.basic_sweeper import BasicSweeper


class ParallelValidationSweeper(BasicSweeper):
    """Hydra's basic sweeper, validating one job of each batch instead of all of them.

    The basic sweeper composes every job's config once in the main process, serially, before
    the launcher composes it again in the workers: ~0.1 s a job, a third of a 100-run sweep.
    All jobs of a sweep share the config but the swept values, so one composition catches
    missing files and wrong keys; a job whose own value is bad fails in its worker and is
    recorded as failed like any other failed run.
    """

    def validate_batch_is_legal(self, batch):
        super().validate_batch_is_legal(list(batch)[:1])
