# Local parallel sweeps (the default): Hydra's joblib launcher, one worker process per core.
defaults:
  - joblib
n_jobs: -1
