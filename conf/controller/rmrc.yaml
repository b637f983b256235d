# Resolved motion rate control with the generalized Jacobian, U&Y Eq. (22), and attitude control
# by counter momentum (Eq. 28-31). Not given in the paper: feedback gain and singularity handling.
_target_: freeflyer.control.free_floating.RMRCController
name: rmrc
kp: {arms: 10.0}            # 1/s, end-effector position feedback (corrects integration drift)
attitude_mode: free         # free (B) | 3axis (C1) | 2axis (C2)
dls_threshold: 0.05         # m^3, manipulability sqrt(det(J J^T)) below which a damped least-squares inverse is used
min_manipulability: 1.0e-6  # below this the run stops: the line passes through a singularity of J*
damping: 0.05               # DLS damping at zero manipulability
