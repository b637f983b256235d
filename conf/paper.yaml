# The main job: reproduce both papers on the built-in robots (python -m pipelines.paper).
# For now (foundation issue) it builds the built-in robots, prints their summaries and a
# dynamics self-check; later issues add the scenarios, the sweep and the report.
robots: [pm_planar_3arm, uy_3dof]
seed: 0
self_check_horizon: 15.0   # s, free-floating run used for the momentum/energy drift check
out_dir: reports/paper
hydra:
  run:
    dir: outputs/paper/${now:%Y-%m-%d_%H-%M-%S}
  job:
    chdir: false
