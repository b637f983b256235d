"""Umetani & Yoshida's free-floating kinematics: J*, its H-block form, the closed-form
planar 2-DOF example (Eq. 23-26) and the fixed-base limit (Eq. 27)."""
import numpy as np
import pytest

import freeflyer
from freeflyer.model.rotations import np_quat_to_matrix


def test_J_star_equals_H_block_form(builtin_robot, rng):
    """J* = J_m - J_b H_b^-1 H_bm at zero momentum: the momentum route (U&Y Eq. 3, 17-20)
    and the kinetic-energy route (P&M Eq. 9) are independent expressions."""
    robot = builtin_robot
    nb = robot.nv - robot.layout.n_joints
    for _ in range(10):
        q, _ = robot.random_state(rng)
        H = robot.mass_matrix(q)
        for ee in robot.end_effector_names:
            J = robot.end_effector_jacobian(q, ee)
            J_b, J_m = J[:, :nb], J[:, nb:]
            expected = J_m - J_b @ np.linalg.solve(H[:nb, :nb], H[:nb, nb:])
            J_star = robot.generalized_jacobian(q, ee)
            np.testing.assert_allclose(J_star, expected, atol=1e-12 * max(1, np.abs(expected).max()))


def test_J_star_predicts_free_floating_motion(uy_robot, rng):
    """Eq. (21): with zero momentum, a joint-rate vector and the base reaction of Eq. (19)
    move the end effector at J* theta_dot."""
    robot = uy_robot
    q, _ = robot.random_state(rng)
    theta_dot = rng.normal(size=robot.layout.n_joints)
    omega_I = robot.base_reaction(q, theta_dot)
    R = np_quat_to_matrix(q[3:7])
    v = np.concatenate([np.zeros(3), R.T @ omega_I, theta_dot])
    p, L = robot.momentum(q, v)
    np.testing.assert_allclose(L, 0, atol=1e-10)
    twist = robot.end_effector_jacobian(q, "hand") @ v
    np.testing.assert_allclose(twist, robot.generalized_jacobian(q, "hand") @ theta_dot, atol=1e-12)


def _uy_two_link(m0, I0, b0, m1, I1, a1, b1, m2, I2, a2, b2):
    """U&Y §III.E example as a freeflyer robot: joint 1 at b0 on the base x axis; a_i joint -> CM,
    b_i CM -> next joint, links along their x axes."""
    return freeflyer.load_robot({
        "name": "uy_example", "planar": True,
        "spacecraft": {"mass": m0, "inertia": I0, "max_force": [1, 1], "max_torque": 1},
        "appendages": [{"name": "arm", "r0": [b0, 0], "links": [
            {"name": "l1", "joint": "j1", "mass": m1, "inertia": I1, "l": [-a1, 0], "r": [b1, 0], "max_torque": 1},
            {"name": "l2", "joint": "j2", "mass": m2, "inertia": I2, "l": [-a2, 0], "r": [b2, 0], "max_torque": 1},
        ]}],
    }, source="uy_example")


def _uy_closed_form(p, phi0, phi1, phi2):
    """U&Y Eq. (23)-(26) with l_0 = b_0 (the base has no inboard joint)."""
    m0, I0, b0, m1, I1, a1, b1, m2, I2, a2, b2 = p
    w = m0 + m1 + m2
    l0, l1, l2 = b0, a1 + b1, a2 + b2
    Ka = (m0 * b0 / l0) / w
    Kb = (m0 + m1 * b1 / l1) / w
    Kc = (m0 + m1 + m2 * b2 / l2) / w
    ang = np.cumsum([phi0, phi1, phi2])
    S, C = np.sin(ang), np.cos(ang)
    L = np.array([[-l0 * S[0], -l1 * S[1], -l2 * S[2]], [l0 * C[0], l1 * C[1], l2 * C[2]]])
    Kmat = np.array([[Ka, 0, 0], [Kb, Kb, 0], [Kc, Kc, Kc]])
    J_bar = L @ Kmat
    M0 = m0 * (m1 + m2) / w
    M1 = m0 * m2 / w
    M2 = (m0 + m1) * m2 / w
    h0 = I0 + M0 * b0 ** 2
    h1 = I1 + M0 * a1 ** 2 + M2 * b1 ** 2 + 2 * M1 * a1 * b1
    h2 = I2 + M2 * a2 ** 2
    hc1 = (M0 * b0 * a1 + M1 * b0 * b1) * np.cos(phi1)
    hc2 = (M1 * a1 * a2 + M2 * b1 * a2) * np.cos(phi2)
    hc3 = M1 * b0 * a2 * np.cos(phi1 + phi2)
    I_bar = np.array([h0, h1, h2, hc1, hc2, hc3]) @ np.array(
        [[1, 0, 0], [1, 1, 0], [1, 1, 1], [2, 1, 0], [2, 2, 1], [2, 1, 1]])
    J_star = J_bar[:, 1:] - np.outer(J_bar[:, 0], I_bar[1:] / I_bar[0])
    return J_bar, I_bar, J_star


@pytest.mark.parametrize("seed", range(5))
def test_uy_planar_two_link_closed_form(seed):
    rng = np.random.default_rng(seed)
    p = (rng.uniform(50, 500), rng.uniform(5, 50), rng.uniform(0.3, 1.5),
         rng.uniform(2, 20), rng.uniform(0.1, 2), rng.uniform(0.2, 1), rng.uniform(0.2, 1),
         rng.uniform(2, 20), rng.uniform(0.1, 2), rng.uniform(0.2, 1), rng.uniform(0.2, 1))
    robot = _uy_two_link(*p)
    phi = rng.uniform(-np.pi, np.pi, 3)
    q = np.array([0.0, 0.0, *phi])
    J_bar, I_bar, J_star = _uy_closed_form(p, *phi)
    J_S, J_M = robot.extended_jacobian(q, 0)
    I_S, I_M = robot.inertia_matrices(q)
    np.testing.assert_allclose(J_S[:2, 0], J_bar[:, 0], rtol=1e-12, atol=1e-13)
    np.testing.assert_allclose(J_M[:2], J_bar[:, 1:], rtol=1e-12, atol=1e-13)
    np.testing.assert_allclose(I_S.ravel(), I_bar[:1], rtol=1e-12)
    np.testing.assert_allclose(I_M.ravel(), I_bar[1:], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(robot.generalized_jacobian(q, 0)[:2], J_star, rtol=1e-11, atol=1e-12)


def _fixed_base_jacobian(robot, q, ee, h=1e-7):
    """Conventional Jacobian: d(EE position)/d(theta) with the spacecraft pose held."""
    def ee_in_base(theta):
        qq = q.copy()
        qq[-robot.layout.n_joints:] = theta
        p0, R0 = robot.body_poses(qq)[robot.body_names[0]]
        pe = robot.end_effector_poses(qq)[ee][0]
        return R0.T @ (pe - p0)

    theta = q[-robot.layout.n_joints:]
    R0 = robot.body_poses(q)[robot.body_names[0]][1]
    cols = []
    for k in range(robot.layout.n_joints):
        d = np.zeros_like(theta)
        d[k] = h
        cols.append(R0 @ (ee_in_base(theta + d) - ee_in_base(theta - d)) / (2 * h))
    return np.array(cols).T


@pytest.mark.parametrize("name", ["pm_planar_3arm", "uy_3dof"])
def test_J_star_tends_to_fixed_base_jacobian(name):
    """U&Y Eq. (27): as the base mass and inertia grow, J* -> the ground-fixed Jacobian."""
    base = freeflyer.load_robot(name)
    q = base.home_configuration()
    ee = base.end_effector_names[0]
    n_bodies = 1 + base.layout.n_joints
    diffs = []
    for scale in (1.0, 10.0, 100.0, 1000.0, 1e6):
        factors = [scale] + [1.0] * (n_bodies - 1)
        robot = freeflyer.Robot(base.description.scaled(factors, factors), backend="casadi")
        J_star = robot.generalized_jacobian(q, ee)[:3 if not robot.planar else 2]
        J_fixed = _fixed_base_jacobian(robot, q, ee)[: J_star.shape[0]]
        diffs.append(np.linalg.norm(J_star - J_fixed))
    assert all(b < a for a, b in zip(diffs, diffs[1:])), diffs
    assert diffs[-1] < 1e-5 * max(diffs[0], 1.0)  # 1e-5: O(1/scale) + finite differences
