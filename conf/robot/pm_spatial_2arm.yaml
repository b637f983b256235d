# Papadopoulos & Moosavian in three dimensions, in the spirit of Table II and Fig. 1: a spacecraft
# with two 3-DOF manipulators and a 2-DOF (pan/tilt) communications antenna; N = 6 + 3 + 3 + 2 = 14
# DOF and 6n+6-style outputs: spacecraft position (3) and attitude (3), both end-effector positions
# (3 + 3), antenna pointing (2) -- 14 outputs for 14 DOF, a square J_q_hat (Eq. 21).
# Values from Table II are marked so; every other value is our choice, with its reason.
# Vectors per freeflyer/model/description.py: l = link CM -> inboard joint, r = link CM -> outboard
# joint (or end effector), both in the link frame whose x axis runs along the link.
name: pm_spatial_2arm
planar: false
spacecraft:
  name: spacecraft
  mass: 50.0                    # kg, m_0, Table II-a
  # I_z = 10 kg m^2 is Table II-a's I_0; the paper is planar and gives no I_x, I_y. A 1 m cube of
  # 50 kg has 8.3 kg m^2 about each axis: we take 8 and 9, unequal so that no two principal
  # moments coincide and the attitude axes couple in the spatial maneuvers.
  inertia: [8.0, 9.0, 10.0]
  # Table II-a gives F_x = F_y = 20 N and t_0 = 10 N m (planar); the out-of-plane thruster and the
  # roll/pitch torques are ours, equal to the in-plane values (same thruster pods on every axis).
  max_force: [20.0, 20.0, 20.0]
  max_torque: [10.0, 10.0, 10.0]
appendages:
  - name: arm1
    # |r_0| = 0.5 m (Table II-a). Arms on the body's +x and -x faces, mirror images about the body
    # y-z plane, so the body +y axis is the symmetry axis between them (used for the grasp as in the
    # planar capture); in-plane mounts keep the system CM offset from the spacecraft CM small.
    r0: [0.5, 0.0, 0.0]
    mount_rpy_deg: [0.0, 0.0, 0.0]   # link 1's x axis along body +x at theta_1 = 0
    end_effector: arm1_ee
    links:
      # Joint 1 (shoulder yaw, about the body-parallel z axis) turns a short turret link: 0.1 m and
      # 1 kg, our choice (Table II has 2-link arms; a third, light link adds the out-of-plane DOF
      # without changing the reach much). Inertia of a 0.1 m, 1 kg block.
      - {name: arm1_link1, joint: arm1_joint1, mass: 1.0, inertia: [0.002, 0.002, 0.002], l: [-0.05, 0.0, 0.0], r: [0.05, 0.0, 0.0], axis: [0.0, 0.0, 1.0], max_torque: 7.0, home_deg: 45.0}
      # Joints 2 and 3 (shoulder and elbow pitch, about the link y axis) carry Table II-b's two arm
      # links: 1.0 m, 4 kg / 3 kg, transverse inertia 0.50 / 0.25 kg m^2 (Table II-b's I about z),
      # axial inertia a tenth of that (our choice, a slender link), torque limits 7 / 5 N m.
      - {name: arm1_link2, joint: arm1_joint2, mass: 4.0, inertia: [0.05, 0.50, 0.50], l: [-0.5, 0.0, 0.0], r: [0.5, 0.0, 0.0], axis: [0.0, 1.0, 0.0], max_torque: 7.0, home_deg: -30.0}
      - {name: arm1_link3, joint: arm1_joint3, mass: 3.0, inertia: [0.025, 0.25, 0.25], l: [-0.5, 0.0, 0.0], r: [0.5, 0.0, 0.0], axis: [0.0, 1.0, 0.0], max_torque: 5.0, home_deg: 90.0}
      # Home (45, -30, 90) deg: yawed 45 deg toward body +y, upper arm raised 30 deg, forearm bent 90 deg down --
      # folded in front of the spacecraft, away from the arm's singularities (stretched elbow,
      # end effector on the yaw axis), like the planar home (45, 90) deg.
  - name: arm2
    r0: [-0.5, 0.0, 0.0]             # mirror of arm1
    mount_rpy_deg: [0.0, 0.0, 180.0] # link 1's x axis along body -x; with yaw -45 deg the arm also reaches toward +y
    end_effector: arm2_ee
    links:
      - {name: arm2_link1, joint: arm2_joint1, mass: 1.0, inertia: [0.002, 0.002, 0.002], l: [-0.05, 0.0, 0.0], r: [0.05, 0.0, 0.0], axis: [0.0, 0.0, 1.0], max_torque: 7.0, home_deg: -45.0}
      - {name: arm2_link2, joint: arm2_joint2, mass: 4.0, inertia: [0.05, 0.50, 0.50], l: [-0.5, 0.0, 0.0], r: [0.5, 0.0, 0.0], axis: [0.0, 1.0, 0.0], max_torque: 7.0, home_deg: -30.0}
      - {name: arm2_link3, joint: arm2_joint3, mass: 3.0, inertia: [0.025, 0.25, 0.25], l: [-0.5, 0.0, 0.0], r: [0.5, 0.0, 0.0], axis: [0.0, 1.0, 0.0], max_torque: 5.0, home_deg: 90.0}
  - name: antenna
    # |r_0| = 0.5 m (Table II-a), on the body -y face (the planar robot's antenna sits underneath,
    # opposite the grasp side), boresight along body -y at pan = tilt = 0.
    r0: [0.0, -0.5, 0.0]
    mount_rpy_deg: [0.0, 0.0, -90.0]
    end_effector: antenna_tip   # the dish's boresight is its last link's x axis; its pointing is controlled
    links:
      # Pan about the mount z axis: a 0.1 m, 1 kg gimbal (our choice, as the arms' turret).
      - {name: antenna_pan, joint: antenna_joint1, mass: 1.0, inertia: [0.002, 0.002, 0.002], l: [-0.05, 0.0, 0.0], r: [0.05, 0.0, 0.0], axis: [0.0, 0.0, 1.0], max_torque: 7.0, home_deg: 0.0}
      # Tilt about the gimbal y axis: Table II-b's antenna body (0.5 m, 5 kg, 2.0 kg m^2 transverse,
      # 7 N m); axial inertia 1.0 kg m^2 (our choice: a dish is wide about its boresight too).
      - {name: antenna_dish, joint: antenna_joint2, mass: 5.0, inertia: [1.0, 2.0, 2.0], l: [-0.25, 0.0, 0.0], r: [0.25, 0.0, 0.0], axis: [0.0, 1.0, 0.0], max_torque: 7.0, home_deg: 0.0}
      # The pan/tilt gimbal is singular when the boresight lies along the pan axis (body z); the
      # maneuvers keep the inertially held boresight near body -y, 90 deg from it.
home:
  cm_position: [0.0, 0.0, 0.0]          # the inertial origin is the initial system CM (Section IV)
  attitude_rpy_deg: [0.0, 0.0, -30.0]   # yaw -30 deg: theta_0(0) = -pi/6 of Section IV.2, about z
