# MB1, P&M Eq. (24)-(26). Gains of §IV.2, in the order of Eq. (39):
# x0, y0, theta0, x_E1, y_E1, x_E2, y_E2, delta3 (joint-space brake rows reuse the arm's gains).
name: mb1
kp: [70, 70, 100, 100, 100, 100, 100, 70]
kd: [15, 15, 15, 15, 15, 15, 15, 15]
ki: null          # optional integral gains (the paper uses PD)
gains_by_scenario:
  # pm_3d_singularity (uy_3dof, 9 outputs: x0 y0 z0, alpha beta gamma, joint1-3); the paper gives
  # no gains for Fig. 2: chosen for ~2 s settling of the 2120 kg robot within its 500 N m torque.
  pm_3d_singularity:
    kp: [4, 4, 4, 4, 4, 4, 16, 16, 16]
    kd: [4, 4, 4, 4, 4, 4, 8, 8, 8]
