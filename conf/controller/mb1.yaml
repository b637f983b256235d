# MB1, P&M Eq. (24)-(26).
_target_: freeflyer.control.mb1.MB1Controller
name: mb1
# Gains of §IV.2 per output group (freeflyer.control.common.GAIN_GROUPS), expanded to the rows the
# scenario has on the robot. On pm_planar_3arm, in the order of Eq. (39) (x0, y0, theta0, x_E1, y_E1,
# x_E2, y_E2, delta3): kp = [70, 70, 100, 100, 100, 100, 100, 70], kd = 15 throughout, as §IV.2; the
# joint-space brake rows of an arm reuse the arm's gains. On pm_spatial_2arm (pm_spatial_capture:
# x0 y0 z0, alpha beta gamma, arm1, arm2, antenna azimuth, elevation) the same groups give §IV.2's
# gains per axis. braked (an appendage held at home that is neither arm nor antenna; none on the
# papers' robots): the arms' gains, our choice.
kp: {spacecraft_position: 70, spacecraft_attitude: 100, arms: 100, pointing: 70, braked: 100}
kd: {spacecraft_position: 15, spacecraft_attitude: 15, arms: 15, pointing: 15, braked: 15}
ki: {}            # optional integral gains, same groups (the paper uses PD)
# controller.params (none by default): measurement (inertial | estimated | mixed, P&M §III.1), inertial_from_s,
# euler_switching (switch Euler-angle sets near beta = +-90 deg, §III), euler_switch_margin_deg -- see the README.
gains_by_scenario:
  # pm_3d_singularity: the paper gives no gains for Fig. 2: MB1's (Eq. 26) rows for the spacecraft,
  # the arms and the pointing at 2 s settling with critical damping (kp = 4, kd = 4).
  pm_3d_singularity:
    kp: {spacecraft_position: 4, spacecraft_attitude: 4, arms: 4, pointing: 4, braked: 4}
    kd: {spacecraft_position: 4, spacecraft_attitude: 4, arms: 4, pointing: 4, braked: 4}
