# python -m pipelines.run scenario=<name> controller=<mb1|mb2|tj|rmrc> [planner.* uncertainty.* sim.*]
# Sweeps: python -m pipelines.run -m controller=mb1,tj uncertainty.level=0,0.1 uncertainty.seed='range(10)'
defaults:
  - run_schema          # structured-config schema (pipelines/schema.py): typos and wrong types are rejected
  - robot: pm_planar_3arm
  - controller: mb1
  - planner: default
  - uncertainty: none
  - sim: default
  - scenario: pm_capture   # last: a scenario may select its robot and controller (uy_* -> uy_3dof, rmrc)
  - override hydra/launcher: parallel     # joblib, one worker per core; hydra/launcher=slurm for clusters
  - override hydra/sweeper: parallel_validation  # the basic sweeper, composing one job up front instead of all
  - override hydra/job_logging: stdout    # no per-run log files: run directories hold only their results
  - _self_
hydra:
  run:
    dir: outputs/run/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.override_dirname}  # Hive-style: controller=tj/uncertainty.level=0.1/...
  callbacks:
    progress:
      _target_: freeflyer.pipelines.sweep.SweepProgress
  job:
    chdir: false
    config:
      override_dirname:
        kv_sep: "="
        item_sep: "/"
        exclude_keys: [experiment, hydra.sweep.dir, hydra.run.dir, hydra/launcher, hydra.launcher.n_jobs]
