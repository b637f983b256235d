# P&M Fig. 2: a spatial maneuver of a free-flyer whose attitude passes through the Euler-angle
# singularity (beta = 90 deg) at t = 4.75 s. The paper gives neither the robot nor the maneuver:
# we use pm_spatial_2arm (two 3-DOF arms, pan/tilt antenna) with every appendage active: the
# spacecraft holds its position and slews on a rest-to-rest quintic in Euler angles
# (T0 = Rz(gamma) Ry(beta) Rx(alpha)), both end effectors follow their home positions round with
# the body (task space), and the antenna holds its boresight inertially (pan/tilt against the slew).
defaults:
  - override /robot@_global_.robot: pm_spatial_2arm
name: pm_3d_singularity
kind: slew
robot: pm_spatial_2arm
duration: 12.0                 # s simulated
t_f: 9.5                       # s, end of the slew; beta = 90 deg at t_f / 2 = 4.75 s
delta0_deg: [0.0, 75.0, 0.0]   # alpha, beta, gamma at t = 0
deltaf_deg: [20.0, 105.0, 30.0]
arms: [arm1, arm2]             # end-effector positions tracked (6 outputs)
pointing: [antenna]            # boresight azimuth and elevation held (2 outputs)
