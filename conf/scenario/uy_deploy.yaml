# @package _global_
# U&Y simulation A1 (Fig. 3): deployment from folded (0, -135, -90) deg to stretched (0, 0, 0);
# the free-floating base rotates and translates in reaction (rate-level model, Eq. 19 and 9).
defaults:
  - override /robot: uy_3dof
  - override /controller: rmrc
scenario:
  name: uy_deploy
  _target_: freeflyer.scenarios.kinds.JointMotion   # the scenario kind: what it needs from a robot, how it runs
  duration: 25.0                 # s simulated
  t_f: 20.0                      # s, length of the joint motion (Fig. 3b's time axis is not given)
  waypoints_deg: [[0.0, -135.0, -90.0], [0.0, 0.0, 0.0]]
  segment_durations: [20.0]      # rest-to-rest quintic per segment: a bell-shaped joint rate
