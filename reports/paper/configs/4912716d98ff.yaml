robot:
  name: pm_spatial_2arm
  planar: false
  spacecraft:
    name: spacecraft
    mass: 50.0
    inertia:
    - 8.0
    - 9.0
    - 10.0
    max_force:
    - 20.0
    - 20.0
    - 20.0
    max_torque:
    - 10.0
    - 10.0
    - 10.0
  appendages:
  - name: arm1
    r0:
    - 0.5
    - 0.0
    - 0.0
    mount_rpy_deg:
    - 0.0
    - 0.0
    - 0.0
    end_effector: arm1_ee
    links:
    - name: arm1_link1
      joint: arm1_joint1
      mass: 1.0
      inertia:
      - 0.002
      - 0.002
      - 0.002
      l:
      - -0.05
      - 0.0
      - 0.0
      r:
      - 0.05
      - 0.0
      - 0.0
      axis:
      - 0.0
      - 0.0
      - 1.0
      max_torque: 7.0
      home_deg: 45.0
    - name: arm1_link2
      joint: arm1_joint2
      mass: 4.0
      inertia:
      - 0.05
      - 0.5
      - 0.5
      l:
      - -0.5
      - 0.0
      - 0.0
      r:
      - 0.5
      - 0.0
      - 0.0
      axis:
      - 0.0
      - 1.0
      - 0.0
      max_torque: 7.0
      home_deg: -30.0
    - name: arm1_link3
      joint: arm1_joint3
      mass: 3.0
      inertia:
      - 0.025
      - 0.25
      - 0.25
      l:
      - -0.5
      - 0.0
      - 0.0
      r:
      - 0.5
      - 0.0
      - 0.0
      axis:
      - 0.0
      - 1.0
      - 0.0
      max_torque: 5.0
      home_deg: 90.0
  - name: arm2
    r0:
    - -0.5
    - 0.0
    - 0.0
    mount_rpy_deg:
    - 0.0
    - 0.0
    - 180.0
    end_effector: arm2_ee
    links:
    - name: arm2_link1
      joint: arm2_joint1
      mass: 1.0
      inertia:
      - 0.002
      - 0.002
      - 0.002
      l:
      - -0.05
      - 0.0
      - 0.0
      r:
      - 0.05
      - 0.0
      - 0.0
      axis:
      - 0.0
      - 0.0
      - 1.0
      max_torque: 7.0
      home_deg: -45.0
    - name: arm2_link2
      joint: arm2_joint2
      mass: 4.0
      inertia:
      - 0.05
      - 0.5
      - 0.5
      l:
      - -0.5
      - 0.0
      - 0.0
      r:
      - 0.5
      - 0.0
      - 0.0
      axis:
      - 0.0
      - 1.0
      - 0.0
      max_torque: 7.0
      home_deg: -30.0
    - name: arm2_link3
      joint: arm2_joint3
      mass: 3.0
      inertia:
      - 0.025
      - 0.25
      - 0.25
      l:
      - -0.5
      - 0.0
      - 0.0
      r:
      - 0.5
      - 0.0
      - 0.0
      axis:
      - 0.0
      - 1.0
      - 0.0
      max_torque: 5.0
      home_deg: 90.0
  - name: antenna
    r0:
    - 0.0
    - -0.5
    - 0.0
    mount_rpy_deg:
    - 0.0
    - 0.0
    - -90.0
    end_effector: antenna_tip
    links:
    - name: antenna_pan
      joint: antenna_joint1
      mass: 1.0
      inertia:
      - 0.002
      - 0.002
      - 0.002
      l:
      - -0.05
      - 0.0
      - 0.0
      r:
      - 0.05
      - 0.0
      - 0.0
      axis:
      - 0.0
      - 0.0
      - 1.0
      max_torque: 7.0
      home_deg: 0.0
    - name: antenna_dish
      joint: antenna_joint2
      mass: 5.0
      inertia:
      - 1.0
      - 2.0
      - 2.0
      l:
      - -0.25
      - 0.0
      - 0.0
      r:
      - 0.25
      - 0.0
      - 0.0
      axis:
      - 0.0
      - 1.0
      - 0.0
      max_torque: 7.0
      home_deg: 0.0
  home:
    cm_position:
    - 0.0
    - 0.0
    - 0.0
    attitude_rpy_deg:
    - 0.0
    - 0.0
    - -30.0
controller:
  _target_: freeflyer.control.mb1.MB1Controller
  name: mb1
  kp:
    spacecraft_position: 70.0
    spacecraft_attitude: 100.0
    arms: 100.0
    pointing: 70.0
    braked: 100.0
    rows: null
  kd:
    spacecraft_position: 15.0
    spacecraft_attitude: 15.0
    arms: 15.0
    pointing: 15.0
    braked: 15.0
    rows: null
  ki:
    spacecraft_position: null
    spacecraft_attitude: null
    arms: null
    pointing: null
    braked: null
    rows: null
  gains_by_scenario:
    pm_3d_singularity:
      kp:
        spacecraft_position: 4.0
        spacecraft_attitude: 4.0
        arms: 4.0
        pointing: 4.0
        braked: 4.0
        rows: null
      kd:
        spacecraft_position: 4.0
        spacecraft_attitude: 4.0
        arms: 4.0
        pointing: 4.0
        braked: 4.0
        rows: null
      ki:
        spacecraft_position: null
        spacecraft_attitude: null
        arms: null
        pointing: null
        braked: null
        rows: null
  attitude_mode: free
  dls_threshold: 0.05
  min_manipulability: 1.0e-06
  damping: 0.05
  params: {}
planner:
  a1:
  - 0.2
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
  level: 0.1
  seed: 5
  bodies: all
scenario:
  _target_: freeflyer.scenarios.kinds.SpatialCapture
  name: pm_spatial_capture
  duration: 20.0
  t_f: 15.0
  x_obj0:
  - 3.0
  - 4.0
  - 0.5
  v_obj0:
  - 0.05
  - 0.1
  - 0.02
  v0:
  - 0.01
  - 0.01
  - 0.0
  omega0: 0.001
  target_dv_time: null
  target_dv: null
  target_omega:
  - 0.01
  - 0.0
  - 0.02
  arms: null
  pointing: null
  brake:
    kind: locked
    bandwidth: 20.0
    damping: 1.0
  waypoints_deg: null
  segment_durations: null
  initial_joints_deg: null
  target_offset: null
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
