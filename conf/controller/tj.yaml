# TJ, P&M Eq. (28). Gains of §IV.2 (heuristic in the paper), Eq. (39) order.
name: tj
kp: [100, 100, 80, 80, 80, 80, 80, 80]
kd: [150, 150, 100, 100, 100, 100, 100, 100]
ki: null
