# P&M Fig. 2: a spatial maneuver of a free-flyer whose attitude passes through the Euler-angle
# singularity (beta = 90 deg) at t = 4.75 s. The paper does not give the robot or the maneuver:
# we use uy_3dof with its thruster-actuated base, hold position and joints, and slew the
# attitude on a rest-to-rest quintic in Euler angles (T0 = Rz(gamma) Ry(beta) Rx(alpha)).
defaults:
  - override /robot@_global_.robot: uy_3dof
name: pm_3d_singularity
kind: slew
robot: uy_3dof
duration: 12.0                 # s simulated
t_f: 9.5                       # s, end of the slew; beta = 90 deg at t_f / 2 = 4.75 s
delta0_deg: [0.0, 75.0, 0.0]   # alpha, beta, gamma at t = 0
deltaf_deg: [20.0, 105.0, 30.0]
