# TJ, P&M Eq. (28). Gains of §IV.2 (heuristic in the paper), Eq. (39) order.
name: tj
kp: [100, 100, 80, 80, 80, 80, 80, 80]
kd: [150, 150, 100, 100, 100, 100, 100, 100]
ki: null
gains_by_scenario:
  # pm_3d_singularity (pm_spatial_2arm, 14 outputs: x0 y0 z0, alpha beta gamma, arm1 xyz, arm2 xyz,
  # antenna azimuth, elevation); the paper gives no gains for Fig. 2: MB1's (Eq. 26) rows for the
  # spacecraft and the arms at 2 s settling with critical damping (kp = 4, kd = 4), as the pointing.
  pm_3d_singularity:
    kp: [4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4]
    kd: [4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4]
  # pm_spatial_capture (pm_spatial_2arm, 14 outputs as MB1's): §IV.2's TJ gains extended per axis --
  # position 100 / 150, attitude, arms and antenna 80 / 100.
  pm_spatial_capture:
    kp: [100, 100, 100, 80, 80, 80, 80, 80, 80, 80, 80, 80, 80, 80]
    kd: [150, 150, 150, 100, 100, 100, 100, 100, 100, 100, 100, 100, 100, 100]
