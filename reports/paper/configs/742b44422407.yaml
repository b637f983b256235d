robot:
  name: uy_3dof
  planar: false
  spacecraft:
    name: satellite
    mass: 2000.0
    inertia:
    - 1400.0
    - 1400.0
    - 2040.0
    max_force:
    - 100.0
    - 100.0
    - 100.0
    max_torque:
    - 500.0
    - 500.0
    - 500.0
  appendages:
  - name: arm
    r0:
    - 2.4748737341529163
    - -2.4748737341529163
    - 0.0
    mount_rpy_deg:
    - 0.0
    - 0.0
    - 0.0
    end_effector: hand
    links:
    - name: link1
      joint: joint1
      mass: 20.0
      inertia:
      - 0.1
      - 0.1
      - 0.1
      l:
      - -0.125
      - 0.0
      - 0.0
      r:
      - 0.125
      - 0.0
      - 0.0
      axis:
      - 1.0
      - 0.0
      - 0.0
      max_torque: 100.0
      home_deg: 0.0
    - name: link2
      joint: joint2
      mass: 50.0
      inertia:
      - 0.25
      - 26.0
      - 26.0
      l:
      - -1.25
      - 0.0
      - 0.0
      r:
      - 1.25
      - 0.0
      - 0.0
      axis:
      - 0.0
      - 0.0
      - 1.0
      max_torque: 100.0
      home_deg: -135.0
    - name: link3
      joint: joint3
      mass: 50.0
      inertia:
      - 0.25
      - 26.0
      - 26.0
      l:
      - -1.25
      - 0.0
      - 0.0
      r:
      - 1.25
      - 0.0
      - 0.0
      axis:
      - 0.0
      - 0.0
      - 1.0
      max_torque: 100.0
      home_deg: -90.0
  home:
    cm_position:
    - 0.0
    - 0.0
    - 0.0
    attitude_rpy_deg:
    - 0.0
    - 0.0
    - 0.0
controller:
  _target_: freeflyer.control.free_floating.RMRCController
  name: rmrc
  kp:
    spacecraft_position: null
    spacecraft_attitude: null
    arms: 10.0
    pointing: null
    braked: null
    rows: null
  kd:
    spacecraft_position: null
    spacecraft_attitude: null
    arms: null
    pointing: null
    braked: null
    rows: null
  ki:
    spacecraft_position: null
    spacecraft_attitude: null
    arms: null
    pointing: null
    braked: null
    rows: null
  gains_by_scenario: {}
  attitude_mode: free
  dls_threshold: 0.05
  min_manipulability: 1.0e-06
  damping: 0.05
  params: {}
planner:
  a1:
  - 0.2
  - 0.2
  decel_ratio: 0.2
  a1_rot: 0.05
  decel_ratio_rot: 0.5
  rot_time_fraction: 0.7
  grasp_misalignment_deg: 0.0
  standoff: 1.0
  grasp_half_width: 0.1
  reach_margin: 0.95
  replan_tolerance: 0.02
uncertainty:
  level: 0.0
  seed: 0
  bodies: all
scenario:
  _target_: freeflyer.scenarios.kinds.StraightLine
  name: uy_capture
  duration: 12.0
  t_f: 10.0
  x_obj0: null
  v_obj0: null
  v0: null
  omega0: 0.0
  target_dv_time: null
  target_dv: null
  target_omega: null
  arms: null
  pointing: null
  brake:
    kind: null
    bandwidth: 20.0
    damping: 1.0
  waypoints_deg: null
  segment_durations: null
  initial_joints_deg:
  - 20.0
  - -45.0
  - 90.0
  target_offset:
  - -1.0
  - 1.0
  - 0.5
  delta0_deg: null
  deltaf_deg: null
  params: {}
sim:
  t_final: null
  control_rate: 100.0
  output_rate: 20.0
  rtol: 1.0e-10
  plant: native
  fmu: null
objective:
  metric: peak_ee_err
retry_failed: false
hparams: {}
