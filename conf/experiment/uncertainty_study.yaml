# @package _global_
# Monte-Carlo model-uncertainty study (beyond P&M, which shows one perturbed model):
#   freeflyer run -m +experiment=uncertainty_study hydra.sweep.dir=DIR
# Every mass and inertia of the controller's model scaled by U[1-p, 1+p]; the plant is exact.
defaults:
  - override /scenario: pm_capture
hydra:
  sweeper:
    params:
      controller: mb1,mb2,tj
      uncertainty.level: 0.0,0.025,0.05,0.1,0.2
      uncertainty.seed: range(20)
