# @package _global_
# Optuna study of the TJ gains (P&M Eq. 28; §IV.2 gives them as heuristic) on pm_capture with the
# paper's 10 % model error (Figs. 4-7's setting, our seed 0). Minimises the run's peak end-effector
# error (run-table column peak_ee_err: max over the arms' tips and the antenna, m).
#   freeflyer run -m hparams_search=pm_capture_tj hydra.sweep.dir=DIR [hydra.sweeper.n_trials=N]
# (as in lightning-hydra-template: this file selects the sweeper). The study is kept in
# DIR/optuna.db (SQLite): rerunning the command resumes it (n_trials more trials on its history).
# Needs the optional extra: pip install -e ".[optuna]". README "Tuning gains" has what it found.
defaults:
  - override /hydra/sweeper: freeflyer_optuna   # Hydra's Optuna sweeper; an all-failed study ends in one line
  - override /scenario: pm_capture
  - override /controller: tj
  - override /uncertainty: ten_percent
objective:
  metric: peak_ee_err
hparams:             # the paper's gains (conf/controller/tj.yaml); the study moves them
  kp_base: 100.0     # the spacecraft-position outputs
  kp_rest: 80.0      # attitude and the end-effector outputs
  kd_base: 150.0
  kd_rest: 100.0
controller:          # per output group (conf/controller/tj.yaml): base = spacecraft position, rest = the others
  kp: {spacecraft_position: "${hparams.kp_base}", spacecraft_attitude: "${hparams.kp_rest}", arms: "${hparams.kp_rest}",
       pointing: "${hparams.kp_rest}", braked: "${hparams.kp_rest}"}
  kd: {spacecraft_position: "${hparams.kd_base}", spacecraft_attitude: "${hparams.kd_rest}", arms: "${hparams.kd_rest}",
       pointing: "${hparams.kd_rest}", braked: "${hparams.kd_rest}"}
hydra:
  sweeper:
    direction: minimize
    study_name: pm_capture_tj
    storage: sqlite:///${hydra.sweep.dir}/optuna.db   # the study resumes from here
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
