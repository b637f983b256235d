# @package _global_
# U&Y simulation A2 (Fig. 4): a closed joint sequence (a square in the joint2-joint3 plane)
# returns the joints to their start while the satellite attitude changes: the non-holonomic effect.
defaults:
  - override /robot: uy_3dof
  - override /controller: rmrc
scenario:
  name: uy_cyclic
  _target_: freeflyer.scenarios.kinds.JointMotion   # the scenario kind: what it needs from a robot, how it runs
  duration: 20.0
  t_f: 20.0
  waypoints_deg: [[0.0, -90.0, 90.0], [0.0, -30.0, 90.0], [0.0, -30.0, 30.0], [0.0, -90.0, 30.0], [0.0, -90.0, 90.0]]
  segment_durations: [5.0, 5.0, 5.0, 5.0]
