# MB1, P&M Eq. (24)-(26). Gains of §IV.2, in the order of Eq. (39):
# x0, y0, theta0, x_E1, y_E1, x_E2, y_E2, delta3 (joint-space brake rows reuse the arm's gains).
name: mb1
kp: [70, 70, 100, 100, 100, 100, 100, 70]
kd: [15, 15, 15, 15, 15, 15, 15, 15]
ki: null          # optional integral gains (the paper uses PD)
