"""Free-floating manipulation of Umetani & Yoshida: motion from joint rates by momentum
conservation, resolved motion rate control with the generalized Jacobian, and attitude
control by counter momentum (U&Y §III-IV).

Everything here is kinematic (rates and momenta, U&Y §III.B: "it is sufficient to consider
only motion rates and momenta"); :func:`computed_joint_torques` gives the dynamic plant the
joint torques that realise the same joint motion, so both models can be compared.

Rates of the base are the *inertial* angular velocity omega_I (U&Y's phi_S; J* does not
depend on that choice); the state is the robot's ``q = (r_cm, quat0, theta)``.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from freeflyer.model.rotations import np_quat_to_matrix

__all__ = [
    "RateCommand",
    "FreeFloatingError",
    "base_rates_from_joint_rates",
    "free_floating_velocity",
    "rmrc_joint_rates",
    "three_axis_rates",
    "two_axis_rates",
    "computed_joint_torques",
    "integrate_rates",
    "jstar_fixed_base_gap",
    "fixed_base_jacobian",
    "manipulability",
]

ATTITUDE_MODES = ("free", "3axis", "2axis")


class FreeFloatingError(RuntimeError):
    """Kinematic control cannot continue (singular J*, unknown mode); the run is recorded as failed."""


@dataclass
class RateCommand:
    """One evaluation of the rate-level controller."""

    theta_dot: np.ndarray              # (K,) joint rates
    omega_I: np.ndarray                # (3,) base angular velocity, inertial
    L_c: np.ndarray = field(default_factory=lambda: np.zeros(3))  # counter momentum, inertial (U&Y Eq. 28)
    manipulability: float = np.nan     # sqrt(det(J J^T)) of the Jacobian inverted
    dls: bool = False                  # damped least squares used


def base_rates_from_joint_rates(robot, q, theta_dot, L0=None) -> np.ndarray:
    """Inertial base angular velocity, U&Y Eq. (19): omega = I_S^-1 (L0 - I_M theta_dot)."""
    return robot.base_reaction(q, theta_dot, L0)


def free_floating_velocity(robot, q, theta_dot, omega_I, P0=None) -> np.ndarray:
    """The generalized velocity v = (r_cm_dot, omega0_B, theta_dot) for given joint and base
    rates; the CM moves at P0 / M (U&Y Eq. 2)."""
    R = np_quat_to_matrix(q[3:7])
    r_cm_dot = np.zeros(3) if P0 is None else np.asarray(P0, float) / robot.total_mass
    return np.concatenate([r_cm_dot, R.T @ omega_I, theta_dot])


def manipulability(J: np.ndarray) -> float:
    """Yoshikawa's measure sqrt(det(J J^T)) (column ``gj_manipulability`` for J*)."""
    return float(np.sqrt(max(np.linalg.det(J @ J.T), 0.0)))


def _inverse(J: np.ndarray, dls_threshold: float, min_manipulability: float, damping: float, t: float):
    w = manipulability(J)
    if w < min_manipulability:
        raise FreeFloatingError(f"generalized Jacobian singular at t = {t:.3f} s (manipulability {w:.3e} "
                                f"< controller.min_manipulability = {min_manipulability:g})")
    if w < dls_threshold:
        lam2 = damping ** 2 * (1.0 - w / dls_threshold) ** 2  # Nakamura-Hanafusa style ramp
        return J.T @ np.linalg.inv(J @ J.T + lam2 * np.eye(J.shape[0])), w, True
    return np.linalg.inv(J), w, False


def rmrc_joint_rates(robot, q, ee: str, P_dot_des, P_err, gain, *, L0=None, P0=None, dls_threshold=0.0,
                     min_manipulability=0.0, damping=0.0, t=0.0) -> RateCommand:
    """RMRC, U&Y Eq. (22) with position feedback:
    theta_dot = J*^-1 (P_dot_des + K (P_des - P) - P_dot_0), end-effector position rows.

    ``P_dot_0`` is the drift term of Eq. (20)-(21): ``v_G + J_S I_S^-1 L0``.
    """
    rows = slice(0, 3)
    J_star = robot.generalized_jacobian(q, ee)[rows]
    J_S, _ = robot.extended_jacobian(q, ee)
    I_S, _ = robot.inertia_matrices(q)
    L0 = np.zeros(3) if L0 is None else np.asarray(L0, float)
    drift = J_S[rows] @ np.linalg.solve(I_S, L0)
    if P0 is not None:
        drift = drift + np.asarray(P0, float) / robot.total_mass
    Jinv, w, dls = _inverse(J_star, dls_threshold, min_manipulability, damping, t)
    theta_dot = Jinv @ (np.asarray(P_dot_des) + gain * np.asarray(P_err) - drift)
    omega = base_rates_from_joint_rates(robot, q, theta_dot, L0)
    return RateCommand(theta_dot, omega, np.zeros(3), w, dls)


def three_axis_rates(robot, q, ee, P_dot_des, P_err, gain, *, L0=None, P0=None, dls_threshold=0.0,
                     min_manipulability=0.0, damping=0.0, t=0.0) -> RateCommand:
    """3-axis attitude control, U&Y Eq. (28)-(31): phi_S = 0,
    theta_dot = J_M^-1 (P_dot - P_dot_0) (29), L_c = L0 - I_M theta_dot (28), i.e. Eq. (31) at L0 = 0."""
    rows = slice(0, 3)
    _, J_M = robot.extended_jacobian(q, ee)
    _, I_M = robot.inertia_matrices(q)
    drift = np.zeros(3) if P0 is None else np.asarray(P0, float) / robot.total_mass
    Jinv, w, dls = _inverse(J_M[rows], dls_threshold, min_manipulability, damping, t)
    theta_dot = Jinv @ (np.asarray(P_dot_des) + gain * np.asarray(P_err) - drift)
    L0 = np.zeros(3) if L0 is None else np.asarray(L0, float)
    L_c = L0 - I_M @ theta_dot
    return RateCommand(theta_dot, np.zeros(3), L_c, w, dls)


def two_axis_rates(robot, q, ee, P_dot_des, P_err, gain, *, L0=None, P0=None, dls_threshold=0.0,
                   min_manipulability=0.0, damping=0.0, t=0.0, free_axis: int = 2) -> RateCommand:
    """2-axis attitude control (U&Y §IV.C): the base turns freely about one inertial axis
    (roll, z by default: U&Y's gamma), the other two are held (alpha = beta = 0) and
    L_c about the free axis is 0. Unknowns (theta_dot, omega_free, L_c of the two held axes)
    from Eq. (29)-(30) with phi_S = omega_free e_free:

        [J_M    J_S e_f   0 ] [theta_dot ]   [P_dot - P_dot_0]
        [I_M    I_S e_f   E ] [omega_f   ] = [L0             ],  E = the held axes' unit columns
                              [L_c_held  ]

    solved exactly (the system is square); FreeFloatingError when |det| is below
    ``min_manipulability``.
    """
    rows = slice(0, 3)
    J_S, J_M = robot.extended_jacobian(q, ee)
    I_S, I_M = robot.inertia_matrices(q)
    K = J_M.shape[1]
    held = [k for k in range(3) if k != free_axis]
    A = np.zeros((6, K + 3))
    A[:3, :K] = J_M[rows]
    A[:3, K] = J_S[rows, free_axis]
    A[3:, :K] = I_M
    A[3:, K] = I_S[:, free_axis]
    for j, axis in enumerate(held):
        A[3 + axis, K + 1 + j] = 1.0
    drift = np.zeros(3) if P0 is None else np.asarray(P0, float) / robot.total_mass
    L0 = np.zeros(3) if L0 is None else np.asarray(L0, float)
    b = np.concatenate([np.asarray(P_dot_des) + gain * np.asarray(P_err) - drift, L0])
    w = float(abs(np.linalg.det(A)))
    if w < min_manipulability:
        raise FreeFloatingError(f"2-axis system singular at t = {t:.3f} s (|det| {w:.3e} "
                                f"< controller.min_manipulability = {min_manipulability:g})")
    x = np.linalg.solve(A, b)
    omega = np.zeros(3)
    omega[free_axis] = x[K]
    L_c = np.zeros(3)
    L_c[held] = x[K + 1:]
    return RateCommand(x[:K], omega, L_c, manipulability(J_M[rows]), False)


def integrate_rates(robot, q0, rates: Callable[[float, np.ndarray], np.ndarray], t_final, t_eval, *,
                    rtol=1e-12, atol=1e-14):
    """Integrate ``q_dot = configuration_rate(q, v(t, q))`` for a velocity law v(t, q)
    (the rate-level kinematic model), output interval by output interval, so that a
    failure keeps the samples before it.

    Returns (t (n,), q (n, nq), error) with ``error`` None or the FreeFloatingError that
    stopped the run.
    """
    from scipy.integrate import solve_ivp

    reached = [0.0]

    def f(t, q):
        reached[0] = max(reached[0], t)
        return robot.configuration_rate(q, rates(t, q))

    ts, qs = [float(t_eval[0])], [np.asarray(q0, float)]
    q = qs[0]
    for t0, t1 in zip(t_eval[:-1], t_eval[1:]):
        try:
            sol = solve_ivp(f, (t0, t1), q, method="DOP853", rtol=rtol, atol=atol)
        except FreeFloatingError as exc:
            return np.array(ts), np.array(qs), exc
        if not sol.success:
            return np.array(ts), np.array(qs), FreeFloatingError(
                f"kinematic integration stopped at t = {reached[0]:.3f} s: the rates grow without bound "
                f"(a singularity of the Jacobian being inverted) ({sol.message})")
        q = sol.y[:, -1]
        ts.append(float(t1))
        qs.append(q)
    return np.array(ts), np.array(qs), None


def computed_joint_torques(robot, q, v, theta_ddot) -> tuple[np.ndarray, np.ndarray]:
    """Joint torques that give joint accelerations ``theta_ddot`` with the base free
    (no thrusters): from H v_dot + C = (0, tau),
    v_dot_b = -H_bb^-1 (H_bm theta_ddot + C_b), tau = H_mb v_dot_b + H_mm theta_ddot + C_m.

    Returns (tau (K,), v_dot (nv,)).
    """
    H = robot.mass_matrix(q)
    C = robot.nonlinear_terms(q, v)
    nb = robot.nv - robot.layout.n_joints
    vdot_b = -np.linalg.solve(H[:nb, :nb], H[:nb, nb:] @ theta_ddot + C[:nb])
    tau = H[nb:, :nb] @ vdot_b + H[nb:, nb:] @ theta_ddot + C[nb:]
    return tau, np.concatenate([vdot_b, theta_ddot])


def fixed_base_jacobian(robot, q, ee: str) -> np.ndarray:
    """The conventional ground-fixed Jacobian (U&Y Eq. 13): end-effector velocity from joint
    rates with the spacecraft pose held, i.e. the end-effector point Jacobian minus the
    spacecraft-CM point Jacobian, joint columns (omega0 = 0, so the base does not turn)."""
    nt = robot.layout.n_trans
    nb = robot.nv - robot.layout.n_joints
    J_ee = robot.end_effector_jacobian(q, ee)[:nt, nb:]
    J_sc = robot.task_jacobian_velocity(q)[robot.task_row_index["spacecraft_position"]][:, nb:]
    return J_ee - J_sc


def jstar_fixed_base_gap(robot, q, ee: str, scales=(1.0, 10.0, 100.0, 1000.0)) -> list[float]:
    """||J* - J_fixed|| (position rows) as the base mass and inertia are scaled by ``scales``
    (U&Y Eq. 27: J* tends to the conventional Jacobian for a massive base)."""
    n_bodies = 1 + robot.layout.n_joints
    nt = robot.layout.n_trans
    gaps = []
    for s in scales:
        f = [s] + [1.0] * (n_bodies - 1)
        model = robot.with_mass_properties(robot.description.scaled(f, f))
        gaps.append(float(np.linalg.norm(model.generalized_jacobian(q, ee)[:nt] - fixed_base_jacobian(model, q, ee))))
    return gaps
