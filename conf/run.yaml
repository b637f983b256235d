# python -m pipelines.run scenario=<name> controller=<mb1|mb2|tj|rmrc> [planner.* uncertainty.* sim.*]
defaults:
  - run_schema          # structured-config schema (pipelines/schema.py): typos and wrong types are rejected
  - robot: pm_planar_3arm
  - controller: mb1
  - planner: default
  - uncertainty: none
  - sim: default
  - scenario: pm_capture   # last: a scenario may select its robot and controller (uy_* -> uy_3dof, rmrc)
  - _self_
hydra:
  run:
    dir: outputs/run/${now:%Y-%m-%d_%H-%M-%S}
  job:
    chdir: false
