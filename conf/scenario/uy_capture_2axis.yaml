# @package _global_
# U&Y simulation C2 (Fig. 7): 2-axis attitude control, roll (z) free.
# The paper "arbitrarily" assumes the initial state and the straight capture line; ours: joints
# (20, -45, 90) deg and a 1.5 m line (-1, 1, 0.5) m in 10 s, which stays clear of the
# singularities of J* and of the 2-axis system (several other lines cross one).
defaults:
  - override /robot: uy_3dof
  - override /controller: rmrc
scenario:
  name: uy_capture_2axis
  _target_: freeflyer.scenarios.kinds.StraightLine   # the scenario kind: what it needs from a robot, how it runs
  duration: 12.0
  t_f: 10.0                      # s, length of the line (rest-to-rest quintic: bell-shaped speed, Fig. 5b)
  initial_joints_deg: [20.0, -45.0, 90.0]
  target_offset: [-1.0, 1.0, 0.5]  # m, inertial, from the initial end-effector position
controller:
  attitude_mode: 2axis
