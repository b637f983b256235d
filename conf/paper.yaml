# The main job: freeflyer paper
# Runs every scenario of both papers and the uncertainty study on the built-in robots, then the
# report, into reports/paper/. Runs are skipped when their results are complete (resume).
out_dir: reports/paper
runs_dir: reports/paper/runs
workers: null                 # processes; null = one per core
study: uncertainty_study      # conf/experiment/<name>.yaml or a YAML path: its hydra.sweeper.params define the Monte-Carlo sweep
study_seeds: 10               # seeds per (controller, level) in the main job (the CLI study uses 20)
fig7_seeds: 20                # Fig. 7a's TJ/MB1 ratio over seeds 0..19 (MB1, TJ at 10 %; the study's seeds are reused)
claim_seeds: 10               # Fig. 5, 6 and the spatial capture at 10 % over seeds 0..9 (the claims judge the distribution)
table1_arms: [1, 2, 3, 4, 5]  # planar robots with 1..5 two-link arms: N = 5..13 DOF
table1_spatial_arms: [1, 2, 3] # spatial robots with 1..3 three-DOF arms: N = 9, 12, 15 DOF (operation counts only)
robots: [pm_planar_3arm, pm_spatial_2arm, uy_3dof]   # dynamics self-check
seed: 0
runs:
  # P&M §IV: MB1 / TJ / MB2 with 10 % model error (Fig. 4, 7)
  - [scenario=pm_capture, controller=mb1, uncertainty.level=0.1, uncertainty.seed=0]
  - [scenario=pm_capture, controller=tj, uncertainty.level=0.1, uncertainty.seed=0]
  - [scenario=pm_capture, controller=mb2, uncertainty.level=0.1, uncertainty.seed=0]
  # Fig. 5: symmetric vs 5 deg misaligned grasp
  - [scenario=pm_capture, controller=mb1, uncertainty.level=0.1, uncertainty.seed=0, planner.grasp_misalignment_deg=5]
  # Fig. 6: a2 = a1 against a2 = 0.2 a1 (the first run above)
  - [scenario=pm_capture, controller=mb1, uncertainty.level=0.1, uncertainty.seed=0, planner.decel_ratio=1.0]
  # Fig. 2: through the Euler-angle singularity, on pm_spatial_2arm (arms and antenna active)
  - [scenario=pm_3d_singularity, controller=mb1]
  - [scenario=pm_3d_singularity, controller=mb2]
  # ... and what makes MB1's Eq. (15)/(19) inversion hurt there (nothing imposed, README "Fig. 2"):
  # the sample rate (20 Hz), with the model error of Fig. 7 (10 %), and stiff gains (kp 100, kd 20,
  # commands far past the actuator limits at the crossing); then the paper's remedy, switching the
  # Euler-angle set, under the last of these (10 deg from beta = 90: the switch at beta = 80 deg, 2.9 s, mid-slew)
  - [scenario=pm_3d_singularity, controller=mb1, sim.control_rate=20]
  - [scenario=pm_3d_singularity, controller=mb1, sim.control_rate=20, uncertainty.level=0.1, uncertainty.seed=0]
  - [scenario=pm_3d_singularity, controller=mb1, controller.name=mb1_stiff, sim.control_rate=20, uncertainty.level=0.1, uncertainty.seed=0, controller.gains_by_scenario.pm_3d_singularity.kp.spacecraft_position=100, controller.gains_by_scenario.pm_3d_singularity.kd.spacecraft_position=20, controller.gains_by_scenario.pm_3d_singularity.kp.spacecraft_attitude=100, controller.gains_by_scenario.pm_3d_singularity.kd.spacecraft_attitude=20, controller.gains_by_scenario.pm_3d_singularity.kp.arms=100, controller.gains_by_scenario.pm_3d_singularity.kd.arms=20, controller.gains_by_scenario.pm_3d_singularity.kp.pointing=100, controller.gains_by_scenario.pm_3d_singularity.kd.pointing=20]
  - [scenario=pm_3d_singularity, controller=mb1, controller.name=mb1_switch, +controller.params.euler_switching=true, +controller.params.euler_switch_margin_deg=10, sim.control_rate=20, uncertainty.level=0.1, uncertainty.seed=0, controller.gains_by_scenario.pm_3d_singularity.kp.spacecraft_position=100, controller.gains_by_scenario.pm_3d_singularity.kd.spacecraft_position=20, controller.gains_by_scenario.pm_3d_singularity.kp.spacecraft_attitude=100, controller.gains_by_scenario.pm_3d_singularity.kd.spacecraft_attitude=20, controller.gains_by_scenario.pm_3d_singularity.kp.arms=100, controller.gains_by_scenario.pm_3d_singularity.kd.arms=20, controller.gains_by_scenario.pm_3d_singularity.kp.pointing=100, controller.gains_by_scenario.pm_3d_singularity.kd.pointing=20]
  # §III.1 measurement strategies, MB1 at 10 %: the state estimated by integrating the controller's
  # model in real time from t = 0, and mixed (estimated, inertial from 10 s: the terminal phase)
  - [scenario=pm_capture, controller=mb1, controller.name=mb1_estimated, +controller.params.measurement=estimated, uncertainty.level=0.1, uncertainty.seed=0]
  - [scenario=pm_capture, controller=mb1, controller.name=mb1_mixed, +controller.params.measurement=mixed, +controller.params.inertial_from_s=10, uncertainty.level=0.1, uncertainty.seed=0]
  # P&M in three dimensions: pm_spatial_2arm chasing and capturing a tumbling target, 10 % model
  # error as Fig. 7, and MB1 / MB2 with an exact model
  - [scenario=pm_spatial_capture, controller=mb1, uncertainty.level=0.1, uncertainty.seed=0]
  - [scenario=pm_spatial_capture, controller=mb2, uncertainty.level=0.1, uncertainty.seed=0]
  - [scenario=pm_spatial_capture, controller=tj, uncertainty.level=0.1, uncertainty.seed=0]
  - [scenario=pm_spatial_capture, controller=mb1]
  - [scenario=pm_spatial_capture, controller=mb2]
  # 6n+6 outputs (Eq. 20/29): pm_spatial_6dof's two 6-DOF arms capture the tumbling target with the
  # hands' position and orientation controlled, exact model (one run per controller)
  - [scenario=pm_spatial_6dof_capture, controller=mb1]
  - [scenario=pm_spatial_6dof_capture, controller=mb2]
  - [scenario=pm_spatial_6dof_capture, controller=tj]
  # U&Y §IV: A1, A2, B, C1, C2
  - [scenario=uy_deploy]
  - [scenario=uy_cyclic]
  - [scenario=uy_capture]
  - [scenario=uy_capture_3axis]
  - [scenario=uy_capture_2axis]
hydra:
  run:
    dir: .            # the current folder: outputs are where the command says (no Hydra run folder)
  output_subdir: null  # no .hydra/ copy of the config written beside them
  job:
    chdir: false
defaults:
  - paper_schema   # structured schema (pipelines/app_schemas.py): typos, + keys and wrong types are refused
  - _self_
  - override hydra/job_logging: stdout
