# MB2, P&M Eq. (33)-(37). The paper gives no MB2 gains; it reports MB1 and MB2 "almost identical"
# on the planar robot, so MB1's gains are used (spacecraft attitude rows feed Kp, Kv of Eq. 37).
name: mb2
kp: [70, 70, 100, 100, 100, 100, 100, 70]
kd: [15, 15, 15, 15, 15, 15, 15, 15]
ki: null
