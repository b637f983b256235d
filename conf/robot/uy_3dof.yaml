# Umetani & Yoshida, Section IV and Table I: 2000 kg robot satellite with a 3-DOF arm (spatial, 9 DOF).
# Link frames: x along the link; l = link CM -> inboard joint, r = link CM -> outboard joint / tip.
name: uy_3dof
planar: false
spacecraft:
  name: satellite
  mass: 2000.0                     # kg, Table I
  inertia: [1400.0, 1400.0, 2040.0]  # kg m^2, I_x I_y I_z, Table I (principal axes = satellite axes)
  # U&Y's satellite is free-floating and has no actuator limits; these are our choice for the
  # thruster-actuated variant (pm_3d_singularity): 100 N and 500 N m per axis.
  max_force: [100.0, 100.0, 100.0]
  max_torque: [500.0, 500.0, 500.0]
appendages:
  - name: arm
    # Table I gives l = 3.5 m for link 0: read as |satellite CM -> joint 1|. Direction not given:
    # -45 deg in the x-y plane, so the folded posture (0, -135, -90) deg wraps around the body's
    # -y side instead of passing through the satellite (its box is ~2.5 x 2.5 x 1.5 m by Table I).
    r0: [2.4748737341529163, -2.4748737341529163, 0.0]
    mount_rpy_deg: [0.0, 0.0, 0.0]  # the stretched arm (0, 0, 0) points along the satellite +x axis
    end_effector: hand
    links:
      # Joint 1 rolls about the arm's own axis (x), joints 2 and 3 pitch about z: with phi_1 = 0 the
      # arm moves in the x-y plane and the satellite reacts about z only (U&Y §IV.A, "roll" axis).
      - {name: link1, joint: joint1, mass: 20.0, inertia: [0.10, 0.10, 0.10], l: [-0.125, 0.0, 0.0], r: [0.125, 0.0, 0.0], axis: [1.0, 0.0, 0.0], max_torque: 100.0, home_deg: 0.0}
      - {name: link2, joint: joint2, mass: 50.0, inertia: [0.25, 26.0, 26.0], l: [-1.25, 0.0, 0.0], r: [1.25, 0.0, 0.0], axis: [0.0, 0.0, 1.0], max_torque: 100.0, home_deg: -135.0}
      - {name: link3, joint: joint3, mass: 50.0, inertia: [0.25, 26.0, 26.0], l: [-1.25, 0.0, 0.0], r: [1.25, 0.0, 0.0], axis: [0.0, 0.0, 1.0], max_torque: 100.0, home_deg: -90.0}
      # CM at mid-link (Table I gives no CM offsets); link inertias are Table I's I_x, I_y, I_z.
      # Joint torque limits (100 N m) are ours: U&Y's joints are rate-controlled.
home:
  cm_position: [0.0, 0.0, 0.0]
  attitude_rpy_deg: [0.0, 0.0, 0.0]   # folded initial posture of simulation A1 (Fig. 3a)
