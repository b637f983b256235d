"""Physics checks of the derived dynamics: symmetry, definiteness, conservation laws,
CM decoupling (P&M Eq. 1) and the Euler-angle form (Eq. 15-19)."""
import numpy as np
import pytest

import freeflyer
from freeflyer.model.rotations import np_euler_to_matrix, np_quat_to_matrix
from freeflyer.model.simulate import simulate


def _rotation(robot, q):
    if robot.planar:
        c, s = np.cos(q[2]), np.sin(q[2])
        return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    return np_quat_to_matrix(q[3:7])


def test_mass_matrix_symmetric_positive_definite(builtin_robot, rng):
    for _ in range(20):
        q, _v = builtin_robot.random_state(rng)
        H = builtin_robot.mass_matrix(q)
        assert H.shape == (builtin_robot.nv, builtin_robot.nv)
        # 1e-12: H is assembled as sum J^T m J; both triangles round independently
        assert np.abs(H - H.T).max() <= 1e-12 * np.abs(H).max()
        assert np.linalg.eigvalsh(H).min() > 0


def test_cm_block_decouples_and_equals_total_mass(builtin_robot, rng):
    """P&M Eq. (1)/(9): the system CM translation decouples, with the total mass."""
    nt = 2 if builtin_robot.planar else 3
    q, _ = builtin_robot.random_state(rng)
    H = builtin_robot.mass_matrix(q)
    np.testing.assert_allclose(H[:nt, :nt], builtin_robot.total_mass * np.eye(nt), rtol=1e-14)
    assert np.abs(H[:nt, nt:]).max() == 0.0


def test_barycentric_positions_sum_to_system_cm(builtin_robot, rng):
    """Eq. (3)-(4) give CM positions relative to the system CM: sum m_i r_Ci = 0."""
    masses = np.array([builtin_robot.description.spacecraft.mass] + [l.mass for l in builtin_robot.description.links])
    for _ in range(10):
        q, _ = builtin_robot.random_state(rng)
        cms = builtin_robot.body_cm_positions(q)
        r_cm = np.append(q[:2], 0.0) if builtin_robot.planar else q[:3]
        # 1e-13 m: a sum of ~10 products of O(1) numbers
        np.testing.assert_allclose(masses @ cms / masses.sum(), r_cm, atol=1e-13)


def test_body_cm_matches_frame_chain(builtin_robot, rng):
    """Barycentric CMs (Eq. 3-4) agree with the joint-frame chain: C_i = joint_i - R_i l_i."""
    desc = builtin_robot.description
    q, _ = builtin_robot.random_state(rng)
    poses = builtin_robot.body_poses(q)
    cms = builtin_robot.body_cm_positions(q)
    for i, link in enumerate(desc.links, start=1):
        p, R = poses[link.name]
        np.testing.assert_allclose(cms[i], p - R @ link.l, atol=1e-13)


def test_kinetic_energy_is_half_vHv(builtin_robot, rng):
    q, v = builtin_robot.random_state(rng)
    T = builtin_robot.kinetic_energy(q, v)
    np.testing.assert_allclose(T, 0.5 * v @ builtin_robot.mass_matrix(q) @ v, rtol=1e-13)


def test_forward_dynamics_solves_equations_of_motion(builtin_robot, rng):
    for _ in range(10):
        q, v = builtin_robot.random_state(rng)
        u = rng.normal(size=builtin_robot.nu)
        a = builtin_robot.forward_dynamics(q, v, u)
        Ha, C, Q = builtin_robot.mass_matrix(q) @ a, builtin_robot.nonlinear_terms(q, v), builtin_robot.generalized_forces(q, u)
        # rounding is relative to the terms summed (H a and C reach ~1e3 on uy_3dof while Q is ~1)
        scale = max(1.0, np.abs(Ha).max(), np.abs(C).max(), np.abs(Q).max())
        assert np.abs(Ha + C - Q).max() <= 1e-13 * scale


def test_thrust_accelerates_cm_by_force_over_mass(builtin_robot, rng):
    """With thrusters: R_CM_ddot = T0 f / M (Eq. 1), whatever the joints do."""
    nt = 2 if builtin_robot.planar else 3
    q, v = builtin_robot.random_state(rng)
    u = rng.normal(size=builtin_robot.nu)
    a = builtin_robot.forward_dynamics(q, v, u)
    f_B = np.zeros(3)
    f_B[:nt] = u[:nt]
    expected = (_rotation(builtin_robot, q) @ f_B)[:nt] / builtin_robot.total_mass
    np.testing.assert_allclose(a[:nt], expected, rtol=1e-13, atol=1e-16)


def _joint_torques(robot):
    K = robot.layout.n_joints
    amp = 0.3 * np.array([l.max_torque for l in robot.description.links])
    freq = 0.2 + 0.1 * np.arange(K)
    nb = robot.nu - K

    def u_of(t, x):
        u = np.zeros(robot.nu)
        u[nb:] = amp * np.sin(2 * np.pi * freq * t)
        return u

    return u_of


@pytest.mark.parametrize("start", ["rest", "moving"])
def test_momentum_conserved_without_thrusters(builtin_robot, start, rng):
    """No external force: linear and angular momentum constant over 15 s under joint torques."""
    robot = builtin_robot
    q0 = robot.home_configuration()
    v0 = np.zeros(robot.nv) if start == "rest" else 0.05 * rng.normal(size=robot.nv)
    traj = simulate(robot, q0, v0, 15.0, _joint_torques(robot), t_eval=np.linspace(0, 15, 61), rtol=1e-12, atol=1e-13)
    p = np.array([robot.momentum(q, v)[0] for q, v in zip(traj.q, traj.v)])
    L = np.array([robot.momentum(q, v)[1] for q, v in zip(traj.q, traj.v)])
    # Scale: the largest internal angular momentum that the joints exchange with the base.
    nt = 2 if robot.planar else 3
    nr = 1 if robot.planar else 3
    scale_L = max(np.abs(L).max(), max(np.linalg.norm(robot.mass_matrix(q)[nt:nt + nr, nt + nr:] @ v[nt + nr:])
                                        for q, v in zip(traj.q, traj.v)))
    assert scale_L > 1e-3  # the joints really moved
    # 1e-9 relative: DOP853 at rtol 1e-12 over 15 s
    assert np.abs(L - L[0]).max() <= 1e-9 * scale_L
    scale_p = max(np.abs(p).max(), 1e-12)
    assert np.abs(p - p[0]).max() <= 1e-9 * scale_p or np.abs(p).max() == 0.0


def test_system_cm_fixed_without_thrusters(builtin_robot, rng):
    """Eq. (1): with no external force the system CM (from the bodies) moves uniformly."""
    robot = builtin_robot
    masses = np.array([robot.description.spacecraft.mass] + [l.mass for l in robot.description.links])
    q0 = robot.home_configuration()
    traj = simulate(robot, q0, np.zeros(robot.nv), 15.0, _joint_torques(robot), t_eval=np.linspace(0, 15, 31))
    cm = np.array([masses @ robot.body_cm_positions(q) / masses.sum() for q in traj.q])
    spacecraft_path = np.array([robot.body_poses(q)[robot.body_names[0]][0] for q in traj.q])
    assert np.ptp(spacecraft_path, axis=0).max() > 1e-3  # the base did move in reaction
    np.testing.assert_allclose(cm, np.repeat(cm[:1], len(cm), axis=0), atol=1e-12)


def test_energy_conserved_with_zero_input(builtin_robot, rng):
    robot = builtin_robot
    q0, _ = robot.random_state(rng)
    v0 = 0.3 * rng.normal(size=robot.nv)
    traj = simulate(robot, q0, v0, 15.0, None, t_eval=np.linspace(0, 15, 31), rtol=1e-12, atol=1e-13)
    T = np.array([robot.kinetic_energy(q, v) for q, v in zip(traj.q, traj.v)])
    # 1e-9 relative: DOP853 at rtol 1e-12 over 15 s
    assert np.abs(T - T[0]).max() <= 1e-9 * T[0]


def test_euler_rate_matrix_matches_rotation_derivative(uy_robot, rng):
    """S0(delta) of Eq. (15): omega0_B = T0^T dT0/dt for T0 = Rz Ry Rx."""
    for _ in range(10):
        delta = rng.uniform(-1.2, 1.2, 3)
        delta_dot = rng.normal(size=3)
        h = 1e-6
        R = np_euler_to_matrix(delta)
        R_dot = (np_euler_to_matrix(delta + h * delta_dot) - np_euler_to_matrix(delta - h * delta_dot)) / (2 * h)
        W = R.T @ R_dot
        omega_fd = np.array([W[2, 1], W[0, 2], W[1, 0]])
        qd = np.concatenate([np.zeros(3), delta, np.zeros(3)])
        # 1e-8: central differences with h = 1e-6
        np.testing.assert_allclose(uy_robot.euler_rate_matrix(qd) @ delta_dot, omega_fd, atol=1e-8)


def test_euler_form_equations_agree_with_quaternion_form(builtin_robot, rng):
    """H_delta q_ddot + C_delta = Q_delta (Eq. 18-19) holds for the motion that Eq. (10) produces."""
    robot = builtin_robot
    for _ in range(10):
        q, v = robot.random_state(rng)
        u = rng.normal(size=robot.nu)
        qd = robot.configuration_to_euler(q)
        if not robot.planar:
            qd[4] = np.clip(qd[4], -1.2, 1.2)  # away from the cos(beta) = 0 singularity
            q = robot.configuration_from_euler(qd)
        nt = 2 if robot.planar else 3
        nr = 1 if robot.planar else 3
        S0 = robot.euler_rate_matrix(qd)
        a = robot.forward_dynamics(q, v, u)
        qd_dot = v.copy()
        qd_dot[nt:nt + nr] = np.linalg.solve(S0, v[nt:nt + nr])
        # delta_ddot from omega_dot = S0 delta_ddot + S0_dot delta_dot, S0_dot by central differences
        h = 1e-6
        S0_dot = (robot.euler_rate_matrix(qd + h * qd_dot) - robot.euler_rate_matrix(qd - h * qd_dot)) / (2 * h)
        qd_ddot = a.copy()
        qd_ddot[nt:nt + nr] = np.linalg.solve(S0, a[nt:nt + nr] - S0_dot @ qd_dot[nt:nt + nr])
        lhs = robot.mass_matrix_euler(qd) @ qd_ddot + robot.nonlinear_terms_euler(qd, qd_dot)
        rhs = robot.generalized_forces_euler(qd, u)
        # 1e-6: S0_dot by finite differences
        np.testing.assert_allclose(lhs, rhs, atol=1e-6 * max(1.0, np.abs(rhs).max()))


def test_home_spacecraft_position_reproduces_paper(pm_robot):
    """P&M §IV.2 gives x0(0), y0(0) = (-0.0485, -0.0659) m for q(0); our chosen mount
    directions (Table II gives only |r_0|) reproduce it to within 1 mm."""
    q0 = pm_robot.home_configuration()
    p0 = pm_robot.body_poses(q0)["spacecraft"][0]
    assert np.linalg.norm(p0[:2] - np.array([-0.0485, -0.0659])) < 1e-3


def test_wrong_shapes_raise_clear_errors(pm_robot):
    with pytest.raises(ValueError, match=r"q must have shape \(8,\)"):
        pm_robot.mass_matrix(np.zeros(7))
    with pytest.raises(ValueError, match=r"u must have shape"):
        pm_robot.forward_dynamics(np.zeros(8), np.zeros(8), np.zeros(3))
    with pytest.raises(ValueError, match="unknown end effector"):
        pm_robot.generalized_jacobian(np.zeros(8), "nope")


def test_casadi_backend_equals_compiled(pm_robot, rng):
    ref = freeflyer.Robot(pm_robot.description, backend="casadi")
    q, v = pm_robot.random_state(rng)
    u = rng.normal(size=pm_robot.nu)
    np.testing.assert_allclose(ref.forward_dynamics(q, v, u), pm_robot.forward_dynamics(q, v, u), rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(ref.mass_matrix(q), pm_robot.mass_matrix(q), rtol=1e-13, atol=1e-15)
