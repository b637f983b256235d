# freeflyer run scenario=<name> controller=<mb1|mb2|tj|rmrc> [planner.* uncertainty.* sim.*]
# Sweeps: freeflyer run -m controller=mb1,tj uncertainty.level=0,0.1 uncertainty.seed='range(10)'
# Records: <results>/runs/... (one row per run) and <results>/samples/... (README "Results dataset").
defaults:
  - run_schema          # structured-config schema (pipelines/schema.py): typos and wrong types are rejected
  - robot: pm_planar_3arm
  - controller: mb1
  - planner: default
  - uncertainty: none
  - sim: default
  - scenario: pm_capture   # last: a scenario may select its robot and controller (uy_* -> uy_3dof, rmrc)
  - override hydra/launcher: parallel     # joblib, one worker per core; hydra/launcher=slurm for clusters
  - override hydra/sweeper: freeflyer     # composes every job up front: skips complete runs, records bad configs
  - override hydra/job_logging: stdout    # no per-run log files
  - _self_
objective:
  metric: peak_ee_err   # run-table column the task returns (hydra/sweeper=optuna minimises it)
retry_failed: false     # true: a sweep reruns runs recorded failed as well (error/timeout always rerun)
hydra:
  run:
    dir: outputs/run/${now:%Y-%m-%d_%H-%M-%S}    # the results folder of a single run
  sweep:
    dir: multirun/${now:%Y-%m-%d_%H-%M-%S}       # the results folder of a sweep
    subdir: .hydra/job     # every job's Hydra working folder (nothing is written there): hidden from readers
  output_subdir: null   # the run record keeps the resolved config and the overrides
  hydra_logging:
    root:
      level: WARNING      # no "Launching jobs" / "#k : overrides" line per job: the sweeper prints a summary
                          # and a progress line (freeflyer -v run ... shows them again)
  callbacks:
    progress:
      _target_: freeflyer.pipelines.sweep.SweepProgress
  job:
    chdir: false
