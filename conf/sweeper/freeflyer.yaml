# @package _global_
# The run pipeline's sweeper: composes every job up front, skips complete runs, records bad configs.
# A group of its own (not an override in conf/run.yaml) so that hparams_search=NAME, later in the
# defaults list, can select the Optuna sweeper instead (overrides in the primary config always win).
defaults:
  - override /hydra/sweeper: freeflyer
