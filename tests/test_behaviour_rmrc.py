"""Umetani & Yoshida with momentum: RMRC and attitude control when L0, P0 != 0.

Every scenario of the paper starts at rest; the drift term of Eq. (20)-(21) (the base
motion due to L0 != 0, and the CM drift P0 / M) is then zero.  Here the robot carries
momentum: the commanded end-effector velocity must still be the one realised (checked with
the end-effector Jacobian, which test_against_pinocchio verifies), and the motion must
carry exactly the given momenta (checked with Robot.momentum, U&Y Eq. 2-3).
"""
import numpy as np
import pytest

from freeflyer.control.free_floating import (base_rates_from_joint_rates, free_floating_velocity, rmrc_joint_rates,
                                             three_axis_rates, two_axis_rates)
from freeflyer.model.rotations import np_euler_to_matrix, np_matrix_to_quat
from freeflyer.scenarios.rate_control import JointMotion, LineTask, RMRCSettings, run_joint_motion, run_line

L0 = np.array([3.0, -2.0, 5.0])    # N m s, inertial, about the system CM
P0 = np.array([4.0, 1.0, -2.0])    # N s


def _state(robot, rng):
    q = robot.home_configuration()
    q[:3] = rng.normal(size=3)
    q[3:7] = np_matrix_to_quat(np_euler_to_matrix(rng.uniform(-1.0, 1.0, 3)))
    q[7:] = np.array([0.4, -1.1, 1.3]) + rng.normal(scale=0.2, size=3)  # bent: away from singular
    return q


def _ee_velocity(robot, q, v, ee):
    return (robot.end_effector_jacobian(q, ee) @ v)[:3]


def test_base_reaction_carries_the_given_angular_momentum(uy_robot):
    """Eq. (19): omega = I_S^-1 (L0 - I_M theta_dot) gives the system angular momentum L0."""
    rng = np.random.default_rng(1)
    for _ in range(3):
        q = _state(uy_robot, rng)
        theta_dot = rng.normal(size=3)
        omega = base_rates_from_joint_rates(uy_robot, q, theta_dot, L0)
        p, L = uy_robot.momentum(q, free_floating_velocity(uy_robot, q, theta_dot, omega, P0))
        np.testing.assert_allclose(L, L0, atol=1e-10)
        np.testing.assert_allclose(p, P0, atol=1e-10)


def test_rmrc_with_momentum_realises_the_commanded_velocity(uy_robot):
    """Eq. (21)-(22): with L0, P0 != 0, theta_dot = J*^-1 (P_dot_des + K e - P_dot_0) makes the
    end effector move at P_dot_des + K e, and the motion keeps (P0, L0)."""
    rng = np.random.default_rng(2)
    ee = uy_robot.end_effector_names[0]
    for _ in range(3):
        q = _state(uy_robot, rng)
        P_dot_des, P_err = rng.normal(scale=0.2, size=(2, 3))
        gain = 3.0
        c = rmrc_joint_rates(uy_robot, q, ee, P_dot_des, P_err, gain, L0=L0, P0=P0)
        v = free_floating_velocity(uy_robot, q, c.theta_dot, c.omega_I, P0)
        np.testing.assert_allclose(_ee_velocity(uy_robot, q, v, ee), P_dot_des + gain * P_err, atol=1e-10)
        p, L = uy_robot.momentum(q, v)
        np.testing.assert_allclose(L, L0, atol=1e-10)
        np.testing.assert_allclose(p, P0, atol=1e-10)


@pytest.mark.parametrize("free_axis", [0, 1, 2])
def test_attitude_control_with_momentum_realises_velocity_and_balances_momentum(uy_robot, free_axis):
    """Eq. (28)-(31) (3-axis) and §IV.C (2-axis) with L0 != 0: the end effector moves as
    commanded; the base turns only about the free axis (not at all under 3-axis control); the
    robot's angular momentum plus the counter momentum L_c is L0, with no L_c about the free axis."""
    rng = np.random.default_rng(3 + free_axis)
    ee = uy_robot.end_effector_names[0]
    q = _state(uy_robot, rng)
    P_dot_des, P_err = rng.normal(scale=0.2, size=(2, 3))
    for mode, c in (("3axis", three_axis_rates(uy_robot, q, ee, P_dot_des, P_err, 2.0, L0=L0, P0=P0)),
                    ("2axis", two_axis_rates(uy_robot, q, ee, P_dot_des, P_err, 2.0, L0=L0, P0=P0,
                                             free_axis=free_axis))):
        v = free_floating_velocity(uy_robot, q, c.theta_dot, c.omega_I, P0)
        np.testing.assert_allclose(_ee_velocity(uy_robot, q, v, ee), P_dot_des + 2.0 * P_err, atol=1e-10)
        p, L = uy_robot.momentum(q, v)
        np.testing.assert_allclose(L + c.L_c, L0, atol=1e-10)
        np.testing.assert_allclose(p, P0, atol=1e-10)
        held = [k for k in range(3) if k != free_axis] if mode == "2axis" else [0, 1, 2]
        np.testing.assert_allclose(c.omega_I[held], 0.0, atol=1e-14)
        if mode == "2axis":
            assert c.L_c[free_axis] == 0.0
            assert abs(c.omega_I[free_axis]) > 1e-6  # the free axis does turn: not vacuous


def test_line_with_momentum_is_tracked_and_momentum_conserved(uy_robot):
    """U&Y simulation B with the robot tumbling (L0 != 0) and drifting (P0 != 0): the end
    effector still follows the commanded line, and the run carries (P0, L0) throughout."""
    task = LineTask((0.0, -np.radians(60.0), np.radians(100.0)), (0.3, 0.2, 0.1), 2.0)
    settings = RMRCSettings(attitude_mode="free", position_gain=10.0, dls_threshold=0.0)
    L = np.array([0.5, -0.4, 0.8])
    P = np.array([0.2, 0.1, -0.1])
    frame, error = run_line(uy_robot, task, settings, 2.0, 0.1, L0=L, P0=P)
    assert error is None, error
    ee = uy_robot.end_effector_names[0]
    assert frame[f"ee_pos_err_{ee}"].max() < 1e-6  # DOP853 at rtol 1e-12, feedback K = 10 / s
    np.testing.assert_allclose(frame[["L_x", "L_y", "L_z"]].to_numpy(), np.tile(L, (len(frame), 1)), atol=1e-8)
    np.testing.assert_allclose(frame[["p_x", "p_y", "p_z"]].to_numpy(), np.tile(P, (len(frame), 1)), atol=1e-8)
    assert frame.base_rotation.iloc[-1] > 0.01  # the base tumbles: the drift term is exercised
    end = frame[["ee_x", "ee_y", "ee_z"]].iloc[-1].to_numpy()
    start = frame[["ee_x", "ee_y", "ee_z"]].iloc[0].to_numpy()
    np.testing.assert_allclose(end - start, task.offset, atol=1e-6)


def test_joint_motion_with_momentum_conserves_it(uy_robot):
    """Simulation A1 with L0, P0 != 0: the base reacts so that the momenta stay (P0, L0)."""
    q0 = uy_robot.home_configuration()
    motion = JointMotion((np.zeros(3), np.radians([30.0, -40.0, 50.0])), (1.0,))
    L = np.array([0.3, 0.2, -0.6])
    P = np.array([-0.1, 0.2, 0.05])
    frame, error = run_joint_motion(uy_robot, motion, q0, 1.0, 0.25, L0=L, P0=P)
    assert error is None
    np.testing.assert_allclose(frame[["L_x", "L_y", "L_z"]].to_numpy(), np.tile(L, (len(frame), 1)), atol=1e-8)
    np.testing.assert_allclose(frame[["p_x", "p_y", "p_z"]].to_numpy(), np.tile(P, (len(frame), 1)), atol=1e-8)
    # the CM drifts at P0 / M (U&Y Eq. 2)
    r_cm = frame[["q_x_cm", "q_y_cm", "q_z_cm"]].to_numpy()
    np.testing.assert_allclose(r_cm[-1] - r_cm[0], P / uy_robot.total_mass * 1.0, atol=1e-9)


def test_damped_least_squares_near_a_singularity(uy_robot):
    """Below ``dls_threshold`` RMRC uses the damped least-squares inverse (the ramp of
    RMRCSettings): theta_dot minimises |J* theta_dot - x_dot|^2 + lambda^2 |theta_dot|^2, i.e.
    (J*^T J* + lambda^2 1) theta_dot = J*^T x_dot with lambda = damping (1 - w / threshold);
    above the threshold the exact inverse is used."""
    ee = uy_robot.end_effector_names[0]
    q = uy_robot.home_configuration()
    q[7:] = [0.3, -0.6, 0.15]  # elbow almost straight: small manipulability
    J = uy_robot.generalized_jacobian(q, ee)[:3]
    w = float(np.sqrt(np.linalg.det(J @ J.T)))
    x_dot = np.array([0.05, -0.02, 0.03])
    threshold, damping = 10.0 * w, 0.3
    c = rmrc_joint_rates(uy_robot, q, ee, x_dot, np.zeros(3), 0.0, dls_threshold=threshold, damping=damping)
    assert c.dls and c.manipulability == pytest.approx(w)
    lam2 = (damping * (1 - w / threshold)) ** 2
    np.testing.assert_allclose((J.T @ J + lam2 * np.eye(3)) @ c.theta_dot, J.T @ x_dot, atol=1e-12)
    exact = rmrc_joint_rates(uy_robot, q, ee, x_dot, np.zeros(3), 0.0, dls_threshold=0.5 * w, damping=damping)
    assert not exact.dls
    np.testing.assert_allclose(J @ exact.theta_dot, x_dot, atol=1e-12)
    assert np.linalg.norm(c.theta_dot) < np.linalg.norm(exact.theta_dot)  # damping limits the rates


def test_base_rotation_column_is_the_angle_turned(uy_robot):
    """``base_rotation``: the angle of the rotation from the initial base attitude,
    2 acos |q0 . q| for unit quaternions."""
    q0 = uy_robot.home_configuration()
    motion = JointMotion((np.zeros(3), np.radians([60.0, -40.0, 50.0])), (1.0,))
    frame, error = run_joint_motion(uy_robot, motion, q0, 1.0, 0.25)
    assert error is None
    names = uy_robot.coordinate_names[3:7]
    quats = frame[[f"q_{n}" for n in names]].to_numpy()
    angle = 2 * np.arccos(np.clip(np.abs(quats @ quats[0]), 0.0, 1.0))
    assert angle[-1] > 0.02  # the base did turn
    np.testing.assert_allclose(frame.base_rotation.to_numpy(), angle, atol=1e-7)
