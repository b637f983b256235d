# TJ, P&M Eq. (28). Gains of §IV.2 (heuristic in the paper), Eq. (39) order.
name: tj
kp: [100, 100, 80, 80, 80, 80, 80, 80]
kd: [150, 150, 100, 100, 100, 100, 100, 100]
ki: null
gains_by_scenario:
  # pm_3d_singularity (uy_3dof, 9 outputs: x0 y0 z0, alpha beta gamma, joint1-3); the paper gives
  # no gains for Fig. 2: chosen for ~2 s settling of the 2120 kg robot within its 500 N m torque.
  pm_3d_singularity:
    kp: [4, 4, 4, 4, 4, 4, 16, 16, 16]
    kd: [4, 4, 4, 4, 4, 4, 8, 8, 8]
