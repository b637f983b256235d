# P&M Fig. 2: a spatial maneuver of a free-flyer whose attitude passes through the Euler-angle
# singularity (beta = 90 deg) at t = 4.75 s. The paper gives neither the robot nor the maneuver:
# we use pm_spatial_2arm (two 3-DOF arms, pan/tilt antenna) with every appendage active: the
# spacecraft holds its position and slews on a rest-to-rest quintic in Euler angles
# (T0 = Rz(gamma) Ry(beta) Rx(alpha)), both end effectors follow their home positions round with
# the body (task space), and the antenna holds its boresight inertially (pan/tilt against the slew).
defaults:
  - override /robot@_global_.robot: pm_spatial_2arm
name: pm_3d_singularity
_target_: freeflyer.scenarios.kinds.AttitudeSlew   # the scenario kind: what it needs from a robot, how it runs
duration: 12.0                 # s simulated
t_f: 9.5                       # s, end of the slew; beta = 90 deg at t_f / 2 = 4.75 s
delta0_deg: [0.0, 75.0, 0.0]   # alpha, beta, gamma at t = 0
deltaf_deg: [20.0, 105.0, 30.0]
arms: null                     # null: every 3-joint appendage tracks its end-effector position (arm1, arm2: 6 outputs)
pointing: null                 # null: every 2-joint appendage holds its boresight (antenna: azimuth, elevation)
