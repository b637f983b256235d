# MB1, P&M Eq. (24)-(26). Gains of §IV.2, in the order of Eq. (39):
# x0, y0, theta0, x_E1, y_E1, x_E2, y_E2, delta3 (joint-space brake rows reuse the arm's gains).
name: mb1
kp: [70, 70, 100, 100, 100, 100, 100, 70]
kd: [15, 15, 15, 15, 15, 15, 15, 15]
ki: null          # optional integral gains (the paper uses PD)
gains_by_scenario:
  # pm_3d_singularity (pm_spatial_2arm, 14 outputs: x0 y0 z0, alpha beta gamma, arm1 xyz, arm2 xyz,
  # antenna azimuth, elevation); the paper gives no gains for Fig. 2: MB1's (Eq. 26) rows for the
  # spacecraft and the arms at 2 s settling with critical damping (kp = 4, kd = 4), as the pointing.
  pm_3d_singularity:
    kp: [4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4]
    kd: [4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4]
  # pm_spatial_capture (pm_spatial_2arm, 14 outputs: x0 y0 z0, alpha beta gamma, arm1 xyz | joints,
  # arm2 xyz | joints, antenna azimuth, elevation): §IV.2's gains extended per axis -- position 70,
  # attitude and arms 100, antenna 70 (as delta^(3)); kd 15 throughout.
  pm_spatial_capture:
    kp: [70, 70, 70, 100, 100, 100, 100, 100, 100, 100, 100, 100, 70, 70]
    kd: [15, 15, 15, 15, 15, 15, 15, 15, 15, 15, 15, 15, 15, 15]
