# Chase-and-capture planner, P&M §IV.1-2.
a1: [0.2, 0.2]              # m/s^2, maximum acceleration per axis (initial spacecraft frame)
decel_ratio: 0.2            # a2 / a1 (Fig. 6 compares 0.2 and 1.0)
a1_rot: 0.05                # rad/s^2
decel_ratio_rot: 0.5        # a2 / a1 for the rotation
rot_time_fraction: 0.7      # rotation final time = 0.7 t_f
grasp_misalignment_deg: 0.0 # deg; Fig. 5(b) uses 5
standoff: 1.0               # m, |^0r| of Eq. (40); not given in the paper: capture then starts at ~11.5 s, as the paper's 11 < t < 15 s
grasp_half_width: 0.1       # m, grasp points either side of the point target (not given in the paper)
reach_margin: 0.95          # fraction of the arm length that counts as reachable workspace
replan_tolerance: 0.02      # m: replan the chase when the measured target is this far off its predicted path
