"""Behaviour of the task-space controllers (P&M §III, Eq. 20-37), judged by physics.

The controllers' outputs are *measured* here from the body and end-effector poses (the
kinematics that ``test_against_pinocchio`` checks) along the plant's true motion, never
from the controllers' own output functions:

* MB1 with an exact model makes every output obey Eq. (25)-(26): y_ddot = Kp e + Kd e_dot
  (+ Ki int e) + y_ddot_des -- in Euler angles, at an attitude where Euler rates differ from
  body rates, so the bias term J_dot q_dot and Eq. (15)/(19) are exercised.
* MB2 with an exact model: linear outputs obey Eq. (34)-(36); the spacecraft attitude error
  in Euler parameters obeys eps_e'' + Kv eps_e' + Kp eps_e = 0 (Eq. B7).
* TJ is Eq. (28): by virtual work, Q . dv = (Kp e + Kd e_dot) . dy for every velocity
  direction dv (so Q = J_v^T f with the measured J_v, whatever the coordinates).
* The analytic J_dot q_dot of the task rows equals a finite difference of the Jacobian.
"""
import numpy as np
import pytest

from freeflyer.control.common import OutputSelection, Reference, allocate, saturate, state_in_model, wrap_angle
from freeflyer.control.mb1 import MB1Controller
from freeflyer.control.mb2 import MB2Controller, attitude_acceleration_command, quaternion_error
from freeflyer.control.tj import TJController
from freeflyer.model.rotations import np_euler_to_matrix, np_matrix_to_euler, np_matrix_to_quat, np_quat_to_matrix, \
    np_rot_axis
from freeflyer.model.uncertainty import perturbed_description

H_FD = 1e-4  # s: central differences of smooth motions, truncation ~h^2 y'''' ~ 1e-7 here


def expm_so3(w):
    a = float(np.linalg.norm(w))
    return np.eye(3) if a == 0.0 else np_rot_axis(w / a, a)


def advance(robot, q, v, v_dot, t):
    """q(t) to second order along (v, v_dot): positions and joints by Taylor, attitude by
    R(t) = R exp([omega t + omega_dot t^2 / 2]^x) with the body rate omega (P&M Eq. 9 v)."""
    nt = robot.layout.n_trans
    if robot.planar:
        return q + t * v + 0.5 * t * t * v_dot
    out = q.copy()
    out[:nt] = q[:nt] + t * v[:nt] + 0.5 * t * t * v_dot[:nt]
    R = np_quat_to_matrix(q[3:7]) @ expm_so3(t * v[3:6] + 0.5 * t * t * v_dot[3:6])
    out[3:7] = np_matrix_to_quat(R)
    out[7:] = q[7:] + t * v[6:] + 0.5 * t * t * v_dot[6:]
    return out


def measured_task_rows(robot, q):
    """All task rows (Robot.task_row_index order) from body / end-effector poses; returns
    (values, angular mask)."""
    poses = robot.body_poses(q)
    p_sc, R_sc = poses[robot.body_names[0]]
    ee = robot.end_effector_poses(q)
    if robot.planar:
        y = [p_sc[0], p_sc[1], np.arctan2(R_sc[1, 0], R_sc[0, 0])]
        ang = [False, False, True]
        for name in robot.end_effector_names:
            y += list(ee[name][0][:2])
            ang += [False, False]
        for name in robot.end_effector_names:  # appendage attitude = its end-effector frame angle
            R = ee[name][1]
            y.append(np.arctan2(R[1, 0], R[0, 0]))
            ang.append(True)
        return np.array(y), np.array(ang)
    y = list(p_sc) + list(np_matrix_to_euler(R_sc))
    ang = [False] * 3 + [True] * 3
    for name in robot.end_effector_names:
        y += list(ee[name][0])
        ang += [False] * 3
    for name in robot.end_effector_names:  # pointing of the tip frame's x axis: azimuth, elevation
        b = ee[name][1][:, 0]
        y += [np.arctan2(b[1], b[0]), np.arctan2(b[2], np.hypot(b[0], b[1]))]
        ang += [True, True]
    for name in robot.end_effector_names:  # orientation of the tip frame: Euler angles delta_E (Eq. 20)
        y += list(np_matrix_to_euler(ee[name][1]))
        ang += [True] * 3
    return np.array(y), np.array(ang)


def measured_outputs(robot, sel, q):
    rows, ang = measured_task_rows(robot, q)
    nb = robot.nv - robot.layout.n_joints
    joint0 = robot.nq - robot.layout.n_joints
    y = np.array([rows[i] if kind == "task" else q[joint0 + i] for kind, i in sel.rows])
    return y, np.array(sel.angular)


def output_derivatives(robot, sel, q, v, v_dot, h=H_FD):
    """(y, y_dot, y_ddot) measured along the motion by central differences."""
    y0, ang = measured_outputs(robot, sel, q)
    yp, _ = measured_outputs(robot, sel, advance(robot, q, v, v_dot, h))
    ym, _ = measured_outputs(robot, sel, advance(robot, q, v, v_dot, -h))
    dp, dm = yp - y0, ym - y0
    dp[ang], dm[ang] = wrap_angle(dp[ang]), wrap_angle(dm[ang])
    return y0, (dp - dm) / (2 * h), (dp + dm) / h ** 2


def planar_selection(robot):
    """Capture-like outputs (Eq. 39) with arm2 braked in joint space: exercises task and joint rows."""
    idx = robot.task_row_index
    rows = [("task", i) for i in idx["spacecraft_position"] + idx["spacecraft_attitude"] + idx["arm1_ee_position"]]
    rows += [("joint", j) for j in robot.appendage_joint_indices("arm2")]
    rows += [("task", idx["antenna_attitude"][0])]
    angular = (False, False, True, False, False, True, True, True)
    return OutputSelection(tuple(rows), angular, tuple(str(r) for r in rows))


def spatial_selection(robot):
    """Spacecraft position, Euler angles and the hand position (9 outputs, Eq. 20)."""
    idx = robot.task_row_index
    rows = idx["spacecraft_position"] + idx["spacecraft_attitude"]
    rows += [i for name in robot.end_effector_names for i in idx[f"{name}_position"]]
    assert len(rows) == robot.nv  # a square output set: one arm of 3 joints
    angular = tuple(i in idx["spacecraft_attitude"] for i in rows)
    return OutputSelection(tuple(("task", i) for i in rows), angular, tuple(str(i) for i in rows))


def planar_state(robot, rng, v_scale=0.2):
    q = robot.home_configuration()
    q[:3] += rng.normal(scale=0.3, size=3)
    q[3:] += rng.uniform(-0.4, 0.4, size=q.size - 3)  # near the paper's q(0): arms well away from singular
    return q, v_scale * rng.normal(size=robot.nv)


def spatial_state(robot, rng):
    """An attitude with beta far from 0 (Euler rates differ from body rates) and a bent arm."""
    q = robot.home_configuration()
    q[:3] = rng.normal(size=3)
    q[3:7] = np_matrix_to_quat(np_euler_to_matrix([0.5, 0.7, -0.4] + rng.normal(scale=0.1, size=3)))
    q[7:] = np.array([0.3, -1.2, 1.4]) + rng.normal(scale=0.1, size=3)
    return q, 0.2 * rng.normal(size=robot.nv)


def random_reference(robot, sel, q, rng, scale=0.05):
    y, ang = measured_outputs(robot, sel, q)
    n = len(sel.rows)
    return Reference(y + scale * rng.normal(size=n), scale * rng.normal(size=n), scale * rng.normal(size=n))


def plant_acceleration(robot, q, v, Q):
    """v_dot of the true plant under generalized forces Q (through the actuators, Eq. 14)."""
    return robot.forward_dynamics(q, v, allocate(robot, q, Q))


def gains(n, rng):
    return rng.uniform(2.0, 6.0, n), rng.uniform(1.0, 4.0, n)


@pytest.mark.parametrize("which", ["planar", "spatial"])
def test_mb1_exact_model_decouples_outputs_eq25(which, pm_robot, uy_robot):
    """Eq. (24)-(26) with a perfect model: every output's acceleration, measured along the
    plant's motion, is Kp e + Kd e_dot + Ki int(e) + y_ddot_des."""
    rng = np.random.default_rng(11)
    robot = pm_robot if which == "planar" else uy_robot
    sel = planar_selection(robot) if which == "planar" else spatial_selection(robot)
    for _ in range(3):
        q, v = (planar_state if which == "planar" else spatial_state)(robot, rng)
        ref = random_reference(robot, sel, q, rng)
        kp, kd = gains(len(sel.rows), rng)
        ki = rng.uniform(0.5, 2.0, len(sel.rows))
        ctrl = MB1Controller(robot, kp, kd, ki)
        dt = 0.1
        ctrl(0.0, q, v, sel, ref, dt)            # the integral holds e * dt after one call ...
        Q, _ = ctrl(dt, q, v, sel, ref, dt)      # ... and 2 e dt after the second (same state)
        v_dot = plant_acceleration(robot, q, v, Q)
        y, y_dot, y_ddot = output_derivatives(robot, sel, q, v, v_dot)
        e = ref.y - y
        e[np.array(sel.angular)] = wrap_angle(e[np.array(sel.angular)])
        expected = kp * e + kd * (ref.y_dot - y_dot) + ki * 2 * dt * e + ref.y_ddot
        # 1e-5: central differences at h = 1e-4 s of accelerations of order 1
        np.testing.assert_allclose(y_ddot, expected, atol=1e-5)


def test_mb1_spatial_state_has_euler_rates_unlike_body_rates(uy_robot):
    """The spatial states above really exercise S0 (Eq. 15): Euler rates != body rates."""
    rng = np.random.default_rng(11)
    q, v = spatial_state(uy_robot, rng)
    S0 = uy_robot.euler_rate_matrix(uy_robot.configuration_to_euler(q))
    assert np.linalg.norm(np.linalg.solve(S0, v[3:6]) - v[3:6]) > 0.1 * np.linalg.norm(v[3:6])


def test_quaternion_error_is_the_rotation_from_desired_to_body():
    """(B4)-(B5): (eps_e, n_e) is the quaternion of R_des^T R (same rotation, either sign)."""
    rng = np.random.default_rng(5)
    for _ in range(20):
        R = expm_so3(rng.normal(size=3))
        R_des = expm_so3(rng.normal(size=3))
        eps_e, n_e = quaternion_error(np_matrix_to_quat(R), np_matrix_to_quat(R_des))
        ref = np_matrix_to_quat(R_des.T @ R)
        s = np.sign(n_e) * np.sign(ref[3])
        np.testing.assert_allclose(np.r_[eps_e, n_e] * s, ref, atol=1e-12)


def _eps_error(quat, quat_des):
    eps, n = quaternion_error(quat, quat_des)
    return -eps if n < 0 else eps


def test_mb2_attitude_law_gives_linear_error_dynamics_B7():
    """Eq. (37) + (34): with omega_dot = u_omega the Euler-parameter error obeys
    eps_e'' + Kv eps_e' + Kp eps_e = 0 (Eq. B7), for a moving desired attitude; also from
    the short-way side (desired quaternion given with the opposite sign)."""
    rng = np.random.default_rng(8)
    for k in range(6):
        R_des = expm_so3(rng.normal(size=3))
        R = R_des @ expm_so3(rng.normal(scale=0.6, size=3))
        w, w_des, wd_des = rng.normal(scale=0.4, size=(3, 3))
        kp, kv = rng.uniform(1, 5), rng.uniform(1, 5)
        quat_des = np_matrix_to_quat(R_des) * (-1 if k % 2 else 1)
        u, _, _ = attitude_acceleration_command(np_matrix_to_quat(R), w, quat_des, w_des, wd_des, kp, kv)

        def eps_at(t):
            Rt = R @ expm_so3(w * t + 0.5 * u * t * t)
            Rdt = R_des @ expm_so3(w_des * t + 0.5 * wd_des * t * t)
            return _eps_error(np_matrix_to_quat(Rt), np_matrix_to_quat(Rdt))

        h = H_FD
        e0, ep, em = eps_at(0.0), eps_at(h), eps_at(-h)
        residual = (ep - 2 * e0 + em) / h ** 2 + kv * (ep - em) / (2 * h) + kp * e0
        assert np.abs(residual).max() < 1e-6, residual


def test_mb2_exact_model_spatial_decouples_eq34_and_B7(uy_robot):
    """MB2 on the spatial robot with a perfect model: position outputs obey Eq. (35)-(36)
    and the spacecraft attitude error obeys (B7), measured along the plant's motion."""
    rng = np.random.default_rng(21)
    robot = uy_robot
    sel = spatial_selection(robot)
    att = robot.task_row_index["spacecraft_attitude"]
    lin = [k for k in range(len(sel.rows)) if k not in att]
    for _ in range(3):
        q, v = spatial_state(robot, rng)
        ref = random_reference(robot, sel, q, rng)
        R_des = np_quat_to_matrix(q[3:7]) @ expm_so3(rng.normal(scale=0.3, size=3))
        w_des, wd_des = rng.normal(scale=0.3, size=(2, 3))
        ref.attitude = (np_matrix_to_quat(R_des), w_des, wd_des)
        kp, kd = gains(len(sel.rows), rng)
        kp[att], kd[att] = kp[att[0]], kd[att[0]]
        Q, _ = MB2Controller(robot, kp, kd)(0.0, q, v, sel, ref, 0.0)
        v_dot = plant_acceleration(robot, q, v, Q)
        y, y_dot, y_ddot = output_derivatives(robot, sel, q, v, v_dot)
        expected = kp * (ref.y - y) + kd * (ref.y_dot - y_dot) + ref.y_ddot
        np.testing.assert_allclose(y_ddot[lin], expected[lin], atol=1e-5)

        def eps_at(t):
            qt = advance(robot, q, v, v_dot, t)
            Rdt = R_des @ expm_so3(w_des * t + 0.5 * wd_des * t * t)
            return _eps_error(qt[3:7], np_matrix_to_quat(Rdt))

        h = H_FD
        e0, ep, em = eps_at(0.0), eps_at(h), eps_at(-h)
        residual = (ep - 2 * e0 + em) / h ** 2 + kd[att[0]] * (ep - em) / (2 * h) + kp[att[0]] * e0
        assert np.abs(residual).max() < 1e-5, residual


def test_mb2_exact_model_planar_tracks_linear_outputs(pm_robot):
    """MB2 on the planar robot (whatever the attitude rows use, Eq. 35 or Eq. 37 about z):
    the position and joint outputs obey Eq. (35)-(36); attitude rows, with small errors and
    rates, obey e'' + Kd e' + Kp e = 0 -- Eq. (37)/(B7) about z differs from it by
    e e'^2 / 4 + Kp e^3 / 12, below 1e-6 here (|e| < 0.01 rad, |e'| < 0.05 rad/s)."""
    rng = np.random.default_rng(31)
    robot = pm_robot
    sel = planar_selection(robot)
    for _ in range(3):
        q, v = planar_state(robot, rng, v_scale=0.01)
        ref = random_reference(robot, sel, q, rng, scale=0.002)
        kp, kd = gains(len(sel.rows), rng)
        Q, _ = MB2Controller(robot, kp, kd)(0.0, q, v, sel, ref, 0.0)
        v_dot = plant_acceleration(robot, q, v, Q)
        y, y_dot, y_ddot = output_derivatives(robot, sel, q, v, v_dot)
        e = ref.y - y
        e[np.array(sel.angular)] = wrap_angle(e[np.array(sel.angular)])
        expected = kp * e + kd * (ref.y_dot - y_dot) + ref.y_ddot
        np.testing.assert_allclose(y_ddot, expected, atol=2e-5)


@pytest.mark.parametrize("which", ["planar", "spatial"])
def test_tj_is_a_spring_damper_by_virtual_work_eq28(which, pm_robot, uy_robot):
    """Eq. (28): Q_delta = J^T (Kp e + Kd e_dot) and Q = S^-T Q_delta (Eq. 19) mean that for
    every velocity direction dv the power Q . dv equals f . (dy/dt along dv), f = Kp e + Kd e_dot,
    with dy measured from the poses; TJ uses no model terms (H, C)."""
    rng = np.random.default_rng(41)
    robot = pm_robot if which == "planar" else uy_robot
    sel = planar_selection(robot) if which == "planar" else spatial_selection(robot)
    zero = np.zeros(robot.nv)
    for _ in range(2):
        q, v = (planar_state if which == "planar" else spatial_state)(robot, rng)
        ref = random_reference(robot, sel, q, rng)
        kp, kd = gains(len(sel.rows), rng)
        Q, _ = TJController(robot, kp, kd)(0.0, q, v, sel, ref, 0.0)
        y, y_dot, _ = output_derivatives(robot, sel, q, v, zero)
        e = ref.y - y
        e[np.array(sel.angular)] = wrap_angle(e[np.array(sel.angular)])
        f = kp * e + kd * (ref.y_dot - y_dot)
        J_measured = np.column_stack([output_derivatives(robot, sel, q, dv, zero)[1] for dv in np.eye(robot.nv)])
        np.testing.assert_allclose(Q, J_measured.T @ f, atol=1e-6 * max(1.0, np.abs(Q).max()))


@pytest.mark.parametrize("which", ["planar", "spatial"])
def test_task_jdot_terms_equal_finite_differences(which, pm_robot, uy_robot):
    """J_dot q_dot of Eq. (23b) (Euler form, MB1) and J_v_dot v (MB2) against central
    differences of the analytic Jacobians along the motion; the Jacobians themselves
    against differences of the task rows, and the task rows against the poses."""
    rng = np.random.default_rng(51)
    robot = pm_robot if which == "planar" else uy_robot
    h = 1e-6
    for _ in range(4):
        q, v = (planar_state if which == "planar" else spatial_state)(robot, rng)
        qd = robot.configuration_to_euler(q)
        rows_meas, ang = measured_task_rows(robot, q)
        rows = robot.task_rows_euler(qd)
        d = rows - rows_meas
        d[ang] = wrap_angle(d[ang])
        np.testing.assert_allclose(d, 0.0, atol=1e-12)
        # Euler form: q_delta moves linearly at q_delta_dot
        qd_dot = rng.normal(size=robot.nv)
        J = robot.task_jacobian_euler(qd)
        J_fd = np.column_stack([(robot.task_rows_euler(qd + h * e) - robot.task_rows_euler(qd - h * e)) / (2 * h)
                                for e in np.eye(robot.nv)])
        np.testing.assert_allclose(J, J_fd, atol=1e-7)
        Jdot_fd = (robot.task_jacobian_euler(qd + h * qd_dot) - robot.task_jacobian_euler(qd - h * qd_dot)) / (2 * h)
        np.testing.assert_allclose(robot.task_jdot_qdot_euler(qd, qd_dot), Jdot_fd @ qd_dot, atol=1e-6)
        # velocity form: q moves along v (body rates for the attitude)
        zero = np.zeros(robot.nv)
        Jv = robot.task_jacobian_velocity(q)
        Jv_dot_fd = (robot.task_jacobian_velocity(advance(robot, q, v, zero, h))
                     - robot.task_jacobian_velocity(advance(robot, q, v, zero, -h))) / (2 * h)
        np.testing.assert_allclose(robot.task_jdot_v(q, v), Jv_dot_fd @ v, atol=1e-6)
        sel = OutputSelection(tuple(("task", i) for i in range(len(rows))), tuple(ang), tuple(map(str, range(len(rows)))))
        _, y_dot, _ = output_derivatives(robot, sel, q, v, zero)
        body_rates = [] if which == "planar" else robot.task_row_index["spacecraft_attitude"] + [
            i for ee in robot.end_effector_names for i in robot.task_row_index[f"{ee}_orientation"]]
        lin = ~np.isin(np.arange(len(rows)), body_rates) & (~ang if which == "planar" else True)
        np.testing.assert_allclose((Jv @ v)[lin], y_dot[lin], atol=1e-6)
        # Eq. (29): an end effector's orientation rows are its angular velocity in its own frame,
        # omega_E = R_E^T omega_I, omega_I from the point Jacobian of Eq. (12) (angular rows)
        for e, ee in enumerate([] if which == "planar" else robot.end_effector_names):
            R_E = robot.end_effector_poses(q)[ee][1]
            omega_I = robot.end_effector_jacobian(q, ee)[3:] @ v
            np.testing.assert_allclose((Jv @ v)[robot.task_row_index[f"{ee}_orientation"]], R_E.T @ omega_I,
                                       atol=1e-12)


def test_saturate_clips_each_actuator_to_its_limit_and_flags_it():
    rng = np.random.default_rng(61)
    limits = rng.uniform(1.0, 20.0, 50)
    u = rng.normal(scale=20.0, size=50)
    applied, clipped = saturate(u, limits)
    assert clipped.any() and (~clipped).any()
    np.testing.assert_array_equal(clipped, np.abs(u) > limits)
    assert np.all(np.abs(applied) <= limits)
    np.testing.assert_array_equal(applied[~clipped], u[~clipped])
    np.testing.assert_array_equal(applied[clipped], np.sign(u[clipped]) * limits[clipped])


def test_allocate_inverts_eq14(builtin_robot, rng):
    for _ in range(5):
        q, _ = builtin_robot.random_state(rng)
        Q = rng.normal(size=builtin_robot.nv)
        np.testing.assert_allclose(builtin_robot.generalized_forces(q, allocate(builtin_robot, q, Q)), Q,
                                   atol=1e-10 * max(1.0, np.abs(Q).max()))


def test_state_in_model_keeps_measured_poses_and_velocities(builtin_robot, rng):
    """§III.1: the controller measures the spacecraft and end-effector poses; under model error
    its own state estimate must reproduce them (and their velocities) exactly."""
    plant = builtin_robot
    model = plant.with_mass_properties(perturbed_description(plant.description, 0.3, 7))
    for _ in range(3):
        q, v = plant.random_state(rng)
        q_m, v_m = state_in_model(plant, model, q, v)
        assert np.abs(q_m - q).max() > 1e-6  # the CM estimate moved: the test is not vacuous
        rows = [i for name, idx in plant.task_row_index.items() if "position" in name for i in idx]
        np.testing.assert_allclose(model.task_rows_euler(model.configuration_to_euler(q_m))[rows],
                                   plant.task_rows_euler(plant.configuration_to_euler(q))[rows], atol=1e-12)
        np.testing.assert_allclose((model.task_jacobian_velocity(q_m) @ v_m)[rows],
                                   (plant.task_jacobian_velocity(q) @ v)[rows], atol=1e-10)
