# P&M §IV: planar chase and capture of a drifting point target.
name: pm_capture
_target_: freeflyer.scenarios.kinds.PlanarCapture   # the scenario kind: what it needs from a robot, how it runs
duration: 20.0         # s simulated: t_f plus 5 s to show the errors vanish
t_f: 15.0              # s
x_obj0: [3.0, 4.0]     # m, target relative to the spacecraft, spacecraft frame at t = 0
v_obj0: [0.05, 0.1]    # m/s, target velocity relative to the spacecraft
v0: [0.01, 0.01]       # m/s, spacecraft initial velocity, spacecraft frame
omega0: 0.001          # rad/s, spacecraft initial rate
