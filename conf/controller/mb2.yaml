# MB2, P&M Eq. (33)-(37). The paper gives no MB2 gains; it reports MB1 and MB2 "almost identical"
# on the planar robot, so MB1's gains are used (spacecraft attitude rows feed Kp, Kv of Eq. 37).
name: mb2
kp: [70, 70, 100, 100, 100, 100, 100, 70]
kd: [15, 15, 15, 15, 15, 15, 15, 15]
ki: null
gains_by_scenario:
  # pm_3d_singularity (uy_3dof, 9 outputs: x0 y0 z0, alpha beta gamma, joint1-3); the paper gives
  # no gains for Fig. 2: chosen for ~2 s settling of the 2120 kg robot within its 500 N m torque.
  pm_3d_singularity:
    kp: [4, 4, 4, 4, 4, 4, 16, 16, 16]
    kd: [4, 4, 4, 4, 4, 4, 8, 8, 8]
