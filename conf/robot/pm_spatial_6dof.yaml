# Papadopoulos & Moosavian, Eq. (20)/(29) as written: "If all manipulators have six DOF, then a system
# of n manipulators will have 6n+6 DOF". A spacecraft with two 6-DOF manipulators and the 2-DOF
# (pan/tilt) communications antenna of pm_spatial_2arm: N = 6 + 6 + 6 + 2 = 20 DOF, and 20 outputs --
# spacecraft position and Euler angles (6), each end effector's position and orientation (6 + 6, the
# delta_E of Eq. 20 / omega_E of Eq. 29), the antenna's pointing (2) -- so J_q_hat (Eq. 21) is square.
# The paper's robot is planar (Table II); values from Table II are marked so, every other value is
# our choice with its reason. Spacecraft, mounts, the first three links of each arm and the antenna
# are pm_spatial_2arm's (same reasons, repeated briefly); what is new is the wrist.
# Vectors per freeflyer/model/description.py: l = link CM -> inboard joint, r = link CM -> outboard
# joint (or end effector), both in the link frame whose x axis runs along the link.
name: pm_spatial_6dof
planar: false
spacecraft:
  name: spacecraft
  mass: 50.0                    # kg, m_0, Table II-a
  # I_z = 10 kg m^2 is Table II-a's I_0; I_x, I_y (not in the planar paper) 8 and 9, as pm_spatial_2arm:
  # about a 1 m cube of 50 kg, unequal so the attitude axes couple.
  inertia: [8.0, 9.0, 10.0]
  # Table II-a's F_x = F_y = 20 N and t_0 = 10 N m; the out-of-plane force and the roll/pitch torques
  # are ours, equal to the in-plane values (same thruster pods on every axis).
  max_force: [20.0, 20.0, 20.0]
  max_torque: [10.0, 10.0, 10.0]
appendages:
  - name: arm1
    # |r_0| = 0.5 m (Table II-a); arms on the body's +x and -x faces, mirror images, so body +y is the
    # symmetry axis between them (the symmetric grasp of §IV.2), as pm_spatial_2arm.
    r0: [0.5, 0.0, 0.0]
    mount_rpy_deg: [0.0, 0.0, 0.0]
    end_effector: arm1_ee
    links:
      # Joints 1-3 place the wrist: shoulder yaw (z) on a 0.1 m, 1 kg turret (ours, as pm_spatial_2arm),
      # shoulder and elbow pitch (y) carrying Table II-b's two links (1.0 m, 4 kg / 3 kg, transverse
      # inertia 0.50 / 0.25 kg m^2, axial a tenth of it -- a slender link, ours -- torque limits 7 / 5 N m).
      - {name: arm1_link1, joint: arm1_joint1, mass: 1.0, inertia: [0.002, 0.002, 0.002], l: [-0.05, 0.0, 0.0], r: [0.05, 0.0, 0.0], axis: [0.0, 0.0, 1.0], max_torque: 7.0, home_deg: 45.0}
      - {name: arm1_link2, joint: arm1_joint2, mass: 4.0, inertia: [0.05, 0.50, 0.50], l: [-0.5, 0.0, 0.0], r: [0.5, 0.0, 0.0], axis: [0.0, 1.0, 0.0], max_torque: 7.0, home_deg: -30.0}
      - {name: arm1_link3, joint: arm1_joint3, mass: 3.0, inertia: [0.025, 0.25, 0.25], l: [-0.5, 0.0, 0.0], r: [0.5, 0.0, 0.0], axis: [0.0, 1.0, 0.0], max_torque: 5.0, home_deg: 90.0}
      # Joints 4-6, the wrist (not in the paper, which gives no 6-DOF arm; all ours): roll (x, along
      # the forearm), pitch (y), roll (x) -- the usual roll-pitch-roll wrist, which orients the hand
      # in any direction and is singular only at pitch 0 (the two roll axes aligned). Two 0.05 m,
      # 0.5 kg wrist bodies (inertia of a 5 cm block, rounded up) and a 0.1 m hand of 1 kg: short, so
      # the wrist centre is almost a point (nearly spherical: orientation and position nearly
      # decouple) yet every body has a length; light (2 kg against the arm's 7 kg). The hand's
      # 0.01 kg m^2 about each axis is a gripper's (a 1 kg tool spread over ~0.2 m), not a 10 cm
      # block's 0.001: with TJ's sampled PD (Eq. 28 at 100 Hz) a wrist joint is stable only while
      # Kd dt / I < 2, and the hand-position rows act on the wrist through J^T with Kd ~ 100 N s/m at
      # ~0.1 m, i.e. ~1 N m s -- stable at I ~ 0.01-0.03 kg m^2, not at 0.001-0.004.
      # Torque limits 0.5 N m: about ten times the most a wrist joint is asked for in
      # pm_spatial_6dof_capture (0.04 N m under MB1, MB2 and TJ), far below the shoulder's 7 N m.
      - {name: arm1_link4, joint: arm1_joint4, mass: 0.5, inertia: [0.0005, 0.0005, 0.0005], l: [-0.025, 0.0, 0.0], r: [0.025, 0.0, 0.0], axis: [1.0, 0.0, 0.0], max_torque: 0.5, home_deg: 0.0}
      - {name: arm1_link5, joint: arm1_joint5, mass: 0.5, inertia: [0.0005, 0.0005, 0.0005], l: [-0.025, 0.0, 0.0], r: [0.025, 0.0, 0.0], axis: [0.0, 1.0, 0.0], max_torque: 0.5, home_deg: -60.0}
      - {name: arm1_link6, joint: arm1_joint6, mass: 1.0, inertia: [0.01, 0.01, 0.01], l: [-0.05, 0.0, 0.0], r: [0.05, 0.0, 0.0], axis: [1.0, 0.0, 0.0], max_torque: 0.5, home_deg: 0.0}
      # Home (45, -30, 90, 0, -60, 0) deg: the first three as pm_spatial_2arm (folded in front of the
      # spacecraft, away from the stretched-elbow and on-axis singularities); wrist pitch -60 deg
      # levels the hand (forearm 60 deg down, hand horizontal along the turret's 45 deg yaw), which
      # keeps the wrist 60 deg from its singularity and the hand's Euler angles (delta_E of Eq. 20)
      # at beta_E = 0, 90 deg from theirs.
  - name: arm2
    r0: [-0.5, 0.0, 0.0]             # mirror of arm1
    mount_rpy_deg: [0.0, 0.0, 180.0] # link 1's x axis along body -x; with yaw -45 deg the arm also reaches toward +y
    end_effector: arm2_ee
    links:
      - {name: arm2_link1, joint: arm2_joint1, mass: 1.0, inertia: [0.002, 0.002, 0.002], l: [-0.05, 0.0, 0.0], r: [0.05, 0.0, 0.0], axis: [0.0, 0.0, 1.0], max_torque: 7.0, home_deg: -45.0}
      - {name: arm2_link2, joint: arm2_joint2, mass: 4.0, inertia: [0.05, 0.50, 0.50], l: [-0.5, 0.0, 0.0], r: [0.5, 0.0, 0.0], axis: [0.0, 1.0, 0.0], max_torque: 7.0, home_deg: -30.0}
      - {name: arm2_link3, joint: arm2_joint3, mass: 3.0, inertia: [0.025, 0.25, 0.25], l: [-0.5, 0.0, 0.0], r: [0.5, 0.0, 0.0], axis: [0.0, 1.0, 0.0], max_torque: 5.0, home_deg: 90.0}
      - {name: arm2_link4, joint: arm2_joint4, mass: 0.5, inertia: [0.0005, 0.0005, 0.0005], l: [-0.025, 0.0, 0.0], r: [0.025, 0.0, 0.0], axis: [1.0, 0.0, 0.0], max_torque: 0.5, home_deg: 0.0}
      - {name: arm2_link5, joint: arm2_joint5, mass: 0.5, inertia: [0.0005, 0.0005, 0.0005], l: [-0.025, 0.0, 0.0], r: [0.025, 0.0, 0.0], axis: [0.0, 1.0, 0.0], max_torque: 0.5, home_deg: -60.0}
      - {name: arm2_link6, joint: arm2_joint6, mass: 1.0, inertia: [0.01, 0.01, 0.01], l: [-0.05, 0.0, 0.0], r: [0.05, 0.0, 0.0], axis: [1.0, 0.0, 0.0], max_torque: 0.5, home_deg: 0.0}
  - name: antenna
    # pm_spatial_2arm's antenna: |r_0| = 0.5 m (Table II-a) on the body -y face, boresight along body -y.
    r0: [0.0, -0.5, 0.0]
    mount_rpy_deg: [0.0, 0.0, -90.0]
    end_effector: antenna_tip   # the dish's boresight (its last link's x axis) is controlled: 2 outputs for 2 DOF
    links:
      # Pan (z): a 0.1 m, 1 kg gimbal (ours). Tilt (y): Table II-b's antenna body (0.5 m, 5 kg,
      # 2.0 kg m^2 transverse, 7 N m), axial 1.0 kg m^2 (ours: a dish is wide about its boresight too).
      # A pan/tilt antenna has no DOF about its boresight: its rotation about it is not an output.
      - {name: antenna_pan, joint: antenna_joint1, mass: 1.0, inertia: [0.002, 0.002, 0.002], l: [-0.05, 0.0, 0.0], r: [0.05, 0.0, 0.0], axis: [0.0, 0.0, 1.0], max_torque: 7.0, home_deg: 0.0}
      - {name: antenna_dish, joint: antenna_joint2, mass: 5.0, inertia: [1.0, 2.0, 2.0], l: [-0.25, 0.0, 0.0], r: [0.25, 0.0, 0.0], axis: [0.0, 1.0, 0.0], max_torque: 7.0, home_deg: 0.0}
home:
  cm_position: [0.0, 0.0, 0.0]          # the inertial origin is the initial system CM (Section IV)
  attitude_rpy_deg: [0.0, 0.0, -30.0]   # yaw -30 deg: theta_0(0) = -pi/6 of Section IV.2, about z
