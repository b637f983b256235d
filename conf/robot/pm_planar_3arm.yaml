# Papadopoulos & Moosavian, Section IV, Fig. 3 and Table II: planar free-flyer with two
# 2-link manipulators and a 1-link communications antenna (8 DOF, Eq. 38).
# Vectors per freeflyer/description.py: l = link CM -> inboard joint, r = link CM -> outboard
# joint (or end effector), both in the link frame whose x axis runs along the link.
name: pm_planar_3arm
planar: true
spacecraft:
  name: spacecraft
  mass: 50.0                 # kg, m_0, Table II-a
  inertia: 10.0              # kg m^2, I_0 about z, Table II-a
  max_force: [20.0, 20.0]    # N, F_x F_y thruster limits in the spacecraft frame, Table II-a
  max_torque: 10.0           # N m, t_0, Table II-a
appendages:
  - name: arm1
    # |r_0| = 0.5 m (Table II-a); directions are not given. q(0) = (45, 90 | 135, -90) deg is the
    # mirror image of arm 1 in arm 2 about the body y axis when joint-1 angles are measured from the
    # body x axis, so all mounts have zero yaw and the arm mounts are symmetric about body y.
    # Among such mounts, arms at -14 / 194 deg and the antenna at -100 deg reproduce the paper's
    # initial spacecraft CM (-0.0485, -0.0659) m best (0.8 mm; 1-degree grid): arms on the sides
    # reaching forward (+y, the symmetry axis used for the grasp), antenna underneath.
    r0: [0.48514786313799824, -0.12096094779983387, 0.0]   # 0.5 m at -14 deg
    mount_rpy_deg: [0.0, 0.0, 0.0]
    end_effector: arm1_ee
    links:
      - {name: arm1_link1, joint: arm1_joint1, mass: 4.0, inertia: 0.50, l: [-0.5, 0.0, 0.0], r: [0.5, 0.0, 0.0], max_torque: 7.0, home_deg: 45.0}   # Table II-b, q(0)
      - {name: arm1_link2, joint: arm1_joint2, mass: 3.0, inertia: 0.25, l: [-0.5, 0.0, 0.0], r: [0.5, 0.0, 0.0], max_torque: 5.0, home_deg: 90.0}   # Table II-b, q(0)
  - name: arm2
    r0: [-0.48514786313799824, -0.12096094779983375, 0.0]   # 0.5 m at 194 deg, see arm1
    mount_rpy_deg: [0.0, 0.0, 0.0]
    end_effector: arm2_ee
    links:
      - {name: arm2_link1, joint: arm2_joint1, mass: 4.0, inertia: 0.50, l: [-0.5, 0.0, 0.0], r: [0.5, 0.0, 0.0], max_torque: 7.0, home_deg: 135.0}
      - {name: arm2_link2, joint: arm2_joint2, mass: 3.0, inertia: 0.25, l: [-0.5, 0.0, 0.0], r: [0.5, 0.0, 0.0], max_torque: 5.0, home_deg: -90.0}
  - name: antenna
    r0: [-0.08682408883346515, -0.492403876506104, 0.0]   # 0.5 m at -100 deg, see arm1
    mount_rpy_deg: [0.0, 0.0, 0.0]
    end_effector: antenna_tip  # the antenna's tip; only its attitude delta^(3) is controlled (Eq. 39)
    links:
      - {name: antenna_link, joint: antenna_joint, mass: 5.0, inertia: 2.00, l: [-0.25, 0.0, 0.0], r: [0.25, 0.0, 0.0], max_torque: 7.0, home_deg: 30.0}
home:
  cm_position: [0.0, 0.0]    # the inertial origin is the initial system CM (Section IV)
  attitude_deg: -30.0        # theta_0(0) = -pi/6, Section IV.2
