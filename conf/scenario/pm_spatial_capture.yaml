# @package _global_
# P&M §IV in three dimensions: pm_spatial_2arm chases and captures, with both arms, a drifting and
# slowly tumbling target (Eq. 40-43 per axis of the initial spacecraft frame, quintic capture,
# antenna held inertially). The paper's values are planar; the out-of-plane components are ours:
# a target 0.5 m above the spacecraft's x-y plane drifting up at 0.02 m/s (a 3-D chase, still
# within the arms' reach at t_f), tumbling at 0.022 rad/s about an oblique axis (a "slow" tumble:
# the grasp points, 0.1 m from its centre, move at 2 mm/s relative to it).
defaults:
  - override /robot: pm_spatial_2arm
scenario:
  name: pm_spatial_capture
  _target_: freeflyer.scenarios.kinds.SpatialCapture   # the scenario kind: what it needs from a robot, how it runs
  duration: 20.0                 # s simulated: t_f plus 5 s, as pm_capture
  t_f: 15.0                      # s, as §IV.2
  x_obj0: [3.0, 4.0, 0.5]        # m, target relative to the spacecraft, spacecraft frame at t = 0 (x, y of §IV.2)
  v_obj0: [0.05, 0.1, 0.02]      # m/s (x, y of §IV.2)
  v0: [0.01, 0.01, 0.0]          # m/s, spacecraft initial velocity, spacecraft frame (x, y of §IV.2)
  omega0: 0.001                  # rad/s, spacecraft initial rate about its z axis (§IV.2)
  target_omega: [0.01, 0.0, 0.02]  # rad/s, inertial: the target's tumble
  # P&M §IV.1's joint-space brake, as pm_capture (its comment gives the kinds): the arms locked at home
  # during the chase (the paper's arms are "kept fixed at their home positions"; the lock's reaction from
  # the plant's dynamics plus a 20 rad/s, damping 1 joint PD for what the 100 Hz hold lets drift), the
  # capture quintic starting from the home point's desired state. law: the pre-issue-17 coupled hold.
  brake: {kind: locked, bandwidth: 20.0, damping: 1.0}
planner:
  a1: [0.2, 0.2, 0.2]            # m/s^2, §IV.2's in-plane value on all three axes
