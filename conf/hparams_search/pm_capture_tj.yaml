# @package _global_
# Optuna study of the TJ gains (P&M Eq. 28; §IV.2 gives them as heuristic) on pm_capture with the
# paper's 10 % model error (Figs. 4-7's setting, our seed 0). Minimises the run's peak end-effector
# error (run-table column peak_ee_err: max over the arms' tips and the antenna, m).
#   freeflyer run -m hydra/sweeper=optuna +hparams_search=pm_capture_tj hydra.sweep.dir=DIR [hydra.sweeper.n_trials=N]
# (hydra/sweeper=optuna on the command line: conf/run.yaml's choice of the freeflyer sweeper takes
# precedence over an override in this file)
# Needs the optional extra: pip install -e ".[optuna]". README "Tuning gains" has what it found.
defaults:
  - override /scenario: pm_capture
  - override /controller: tj
  - override /uncertainty: ten_percent
objective:
  metric: peak_ee_err
hparams:             # the paper's gains (conf/controller/tj.yaml); the study moves them
  kp_base: 100.0     # the two spacecraft-position outputs (Eq. 39 order)
  kp_rest: 80.0      # attitude and the end-effector outputs
  kd_base: 150.0
  kd_rest: 100.0
controller:
  kp: ["${hparams.kp_base}", "${hparams.kp_base}", "${hparams.kp_rest}", "${hparams.kp_rest}", "${hparams.kp_rest}",
       "${hparams.kp_rest}", "${hparams.kp_rest}", "${hparams.kp_rest}"]
  kd: ["${hparams.kd_base}", "${hparams.kd_base}", "${hparams.kd_rest}", "${hparams.kd_rest}", "${hparams.kd_rest}",
       "${hparams.kd_rest}", "${hparams.kd_rest}", "${hparams.kd_rest}"]
hydra:
  sweeper:
    direction: minimize
    study_name: pm_capture_tj
    storage: null
    n_trials: 40
    n_jobs: 2            # trials launched at once (the joblib launcher runs them in parallel)
    max_failure_rate: 1.0  # a trial whose run does not end ok fails (says why); the study goes on
    sampler:
      seed: 0            # same study, same trials
    params:
      hparams.kp_base: interval(20.0, 400.0)
      hparams.kp_rest: interval(20.0, 400.0)
      hparams.kd_base: interval(20.0, 600.0)
      hparams.kd_rest: interval(20.0, 600.0)
