# TJ, P&M Eq. (28).
_target_: freeflyer.control.tj.TJController
name: tj
# Gains of §IV.2 (heuristic in the paper) per output group: on pm_planar_3arm, in Eq. (39) order,
# kp = [100, 100, 80, 80, 80, 80, 80, 80], kd = [150, 150, 100, 100, 100, 100, 100, 100]; on
# pm_spatial_2arm the same per axis (position 100 / 150, attitude, arms and antenna 80 / 100).
# braked: the arms' gains, our choice (no such appendage on the papers' robots).
kp: {spacecraft_position: 100, spacecraft_attitude: 80, arms: 80, pointing: 80, braked: 80}
kd: {spacecraft_position: 150, spacecraft_attitude: 100, arms: 100, pointing: 100, braked: 100}
ki: {}
gains_by_scenario:
  # pm_3d_singularity: as MB1's (kp = kd = 4, 2 s settling with critical damping).
  pm_3d_singularity:
    kp: {spacecraft_position: 4, spacecraft_attitude: 4, arms: 4, pointing: 4, braked: 4}
    kd: {spacecraft_position: 4, spacecraft_attitude: 4, arms: 4, pointing: 4, braked: 4}
  # pm_spatial_6dof (6-DOF arms, hands' position and orientation): the paper's TJ gains on every row
  # but each arm's rows 4-6 -- its wrist joints in the chase, its hand's Euler angles (delta_E of
  # Eq. 20) in the capture -- which get kp 1, kd 0.5: Eq. (28) sampled at 100 Hz is stable on a
  # body of inertia I only while Kd dt / I < 2, and the hand is ~0.01 kg m^2 (the paper's 80/100 are
  # for its 0.25-0.5 kg m^2 links). Row order: spacecraft x y z, alpha beta gamma; arm1 (6); arm2 (6);
  # antenna azimuth, elevation.
  pm_spatial_6dof_capture:
    kp: {rows: [100, 100, 100, 80, 80, 80, 80, 80, 80, 1, 1, 1, 80, 80, 80, 1, 1, 1, 80, 80]}
    kd: {rows: [150, 150, 150, 100, 100, 100, 100, 100, 100, 0.5, 0.5, 0.5, 100, 100, 100, 0.5, 0.5, 0.5, 100, 100]}

