"""A quick dynamics self-check that any robot can run (used by the main pipeline)."""
from __future__ import annotations

import numpy as np

from freeflyer.model.simulate import simulate

__all__ = ["dynamics_self_check"]


def dynamics_self_check(robot, seed: int = 0, t_final: float = 15.0) -> dict[str, float]:
    """Physics residuals of one robot.

    Returns
    -------
    dict with
        ``H_asymmetry`` : max |H - H^T| / max |H| over random states
        ``H_min_eigenvalue`` : smallest eigenvalue of H over random states
        ``eom_residual`` : max |H v_dot + C - Q| / max |Q|
        ``J_star_route_gap`` : max |J*(momentum route) - (J_m - J_b H_b^-1 H_bm)|
        ``momentum_drift`` : relative angular-momentum drift over a free-floating run
        ``energy_drift`` : relative kinetic-energy drift with zero input
    """
    rng = np.random.default_rng(seed)
    nb = robot.nv - robot.layout.n_joints
    asym, min_eig, eom, gap = 0.0, np.inf, 0.0, 0.0
    for _ in range(20):
        q, v = robot.random_state(rng)
        u = rng.normal(size=robot.nu)
        H = robot.mass_matrix(q)
        asym = max(asym, np.abs(H - H.T).max() / np.abs(H).max())
        min_eig = min(min_eig, np.linalg.eigvalsh(H).min())
        Q = robot.generalized_forces(q, u)
        res = H @ robot.forward_dynamics(q, v, u) + robot.nonlinear_terms(q, v) - Q
        eom = max(eom, np.abs(res).max() / max(np.abs(Q).max(), 1e-300))
        for ee in robot.end_effector_names:
            J = robot.end_effector_jacobian(q, ee)
            J_h = J[:, nb:] - J[:, :nb] @ np.linalg.solve(H[:nb, :nb], H[:nb, nb:])
            gap = max(gap, np.abs(robot.generalized_jacobian(q, ee) - J_h).max())

    K = robot.layout.n_joints
    amp = 0.3 * np.array([link.max_torque for link in robot.description.links])

    def joint_torques(t, x):
        u = np.zeros(robot.nu)
        u[robot.nu - K:] = amp * np.sin(0.4 * np.pi * t * (1 + np.arange(K) / K))
        return u

    q0 = robot.home_configuration()
    traj = simulate(robot, q0, np.zeros(robot.nv), t_final, joint_torques, t_eval=np.linspace(0, t_final, 31),
                    rtol=1e-12, atol=1e-13)
    L = np.array([robot.momentum(q, v)[1] for q, v in zip(traj.q, traj.v)])
    internal = max(np.linalg.norm(robot.mass_matrix(q)[nb - robot.layout.n_rot:nb, nb:] @ v[nb:])
                   for q, v in zip(traj.q, traj.v))
    momentum_drift = np.abs(L - L[0]).max() / max(internal, 1e-300)

    q1, v1 = robot.random_state(rng, scale=0.3)
    traj0 = simulate(robot, q1, v1, t_final, None, t_eval=np.linspace(0, t_final, 31), rtol=1e-12, atol=1e-13)
    T = np.array([robot.kinetic_energy(q, v) for q, v in zip(traj0.q, traj0.v)])
    return {
        "H_asymmetry": float(asym),
        "H_min_eigenvalue": float(min_eig),
        "eom_residual": float(eom),
        "J_star_route_gap": float(gap),
        "momentum_drift": float(momentum_drift),
        "energy_drift": float(np.abs(T - T[0]).max() / T[0]),
    }
