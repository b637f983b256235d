# @package _global_
# P&M §IV in three dimensions with the 6n+6 outputs of Eq. (20)/(29): pm_spatial_6dof (two 6-DOF arms
# and the pan/tilt antenna, 20 DOF) chases the drifting, tumbling target of pm_spatial_capture and
# captures it with both hands, each reaching its grasp point with the grasp orientation: the hands'
# position AND orientation are controlled (delta_E of Eq. 20 for MB1/TJ, Euler parameters and Eq. 37
# per hand for MB2). Target, chase and planner as pm_spatial_capture (same reasons); what is new:
defaults:
  - override /robot: pm_spatial_6dof
scenario:
  name: pm_spatial_6dof_capture
  _target_: freeflyer.scenarios.kinds.SpatialCapture
  duration: 20.0                 # s simulated: t_f plus 5 s, as pm_capture
  t_f: 15.0                      # s, as §IV.2
  x_obj0: [3.0, 4.0, 0.5]        # m, as pm_spatial_capture
  v_obj0: [0.05, 0.1, 0.02]      # m/s, as pm_spatial_capture
  v0: [0.01, 0.01, 0.0]          # m/s, §IV.2
  omega0: 0.001                  # rad/s, §IV.2
  target_omega: [0.01, 0.0, 0.02]  # rad/s, inertial: the tumble of pm_spatial_capture
  # P&M §IV.1's joint-space brake, as pm_capture (its comment gives the kinds): the arms locked at home
  # during the chase (the paper's arms are "kept fixed at their home positions"; the lock's reaction from
  # the plant's dynamics plus a 20 rad/s, damping 1 joint PD for what the 100 Hz hold lets drift), the
  # capture quintic starting from the home point's desired state. law: the pre-issue-17 coupled hold.
  brake: {kind: locked, bandwidth: 20.0, damping: 1.0}
  params:   # the spatial capture's own settings (freeflyer.scenarios.kinds.SpatialCapture)
    hand_orientation: true       # the hands' orientation is an output (6 joints per arm in task space)
    # The grasp frame, fixed on the target: the hand's home frame at the planned final attitude,
    # turned by roll 30 deg about the hand's approach (x) axis and pitch 15 deg about its y axis (the
    # paper gives no grasp; ours: a handle not lined up with the hand at home, so the wrist turns
    # during the capture, and a pitch that keeps the hand's beta_E near 15 deg, far from the
    # Euler-angle singularity at 90 deg that MB1's delta_E would meet).
    grasp_rpy_deg: [30.0, 15.0, 0.0]
planner:
  a1: [0.2, 0.2, 0.2]            # m/s^2, §IV.2's in-plane value on all three axes
