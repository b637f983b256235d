# MB2, P&M Eq. (33)-(37). The paper gives no MB2 gains; it reports MB1 and MB2 "almost identical"
# on the planar robot, so MB1's gains are used (spacecraft attitude rows feed Kp, Kv of Eq. 37).
_target_: freeflyer.control.mb2.MB2Controller
name: mb2
# per output group as conf/controller/mb1.yaml (which lists the rows they give on the papers' robots)
kp: {spacecraft_position: 70, spacecraft_attitude: 100, arms: 100, pointing: 70, braked: 100}
kd: {spacecraft_position: 15, spacecraft_attitude: 15, arms: 15, pointing: 15, braked: 15}
ki: {}
gains_by_scenario:
  # pm_3d_singularity: as MB1's (kp = kd = 4, 2 s settling with critical damping).
  pm_3d_singularity:
    kp: {spacecraft_position: 4, spacecraft_attitude: 4, arms: 4, pointing: 4, braked: 4}
    kd: {spacecraft_position: 4, spacecraft_attitude: 4, arms: 4, pointing: 4, braked: 4}
