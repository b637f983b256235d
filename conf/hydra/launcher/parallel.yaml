# Local parallel sweeps (the default): Hydra's joblib launcher, one worker process per core, with
# chunked tasks and composition reused in the workers (hydra_plugins/freeflyer_sweeper/joblib_launcher.py).
defaults:
  - freeflyer_joblib
n_jobs: -1
runs_per_task: null   # jobs a worker receives at once; null: about four tasks per worker
