# P&M §IV: planar chase and capture of a drifting point target.
name: pm_capture
_target_: freeflyer.scenarios.kinds.PlanarCapture   # the scenario kind: what it needs from a robot, how it runs
duration: 20.0         # s simulated: t_f plus 5 s to show the errors vanish
t_f: 15.0              # s
x_obj0: [3.0, 4.0]     # m, target relative to the spacecraft, spacecraft frame at t = 0
v_obj0: [0.05, 0.1]    # m/s, target velocity relative to the spacecraft
v0: [0.01, 0.01]       # m/s, spacecraft initial velocity, spacecraft frame
omega0: 0.001          # rad/s, spacecraft initial rate
# P&M §IV.1: "The manipulators remain in their home configuration as long as the final position of
# the object is not in their fixed-base reachable workspace. During that period, a joint-space
# controller acting as a brake, is used." locked: each held joint is locked at home -- its torque is
# the reaction that keeps it still (from the plant's dynamics, the ideal brake: the paper's arms are
# "kept fixed at their home positions"), plus a joint PD of bandwidth 20 rad/s, damping 1 (kp = H_jj w^2,
# kd = 2 H_jj w at home) for what the 100 Hz zero-order hold lets drift; pd: that PD alone, no model
# (stiffer than 20 rad/s chatters at the 7 N m joint limit at 100 Hz); law: no brake of its own, the
# task-space law's joint rows hold the arms (the coupled model-based inversion, before issue 17).
brake: {kind: locked, bandwidth: 20.0, damping: 1.0}
