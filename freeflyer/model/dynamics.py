"""The free-flyer's equations of motion, derived once, symbolically (CasADi SX).

The entry points (:func:`derive_functions`) are the papers' quantities:

* H of P&M Eq. (9), the nonlinear terms C (Eq. 10), the actuator Jacobian J_Q and
  Q = J_Q^T u (Eq. 14), the accelerations v_dot = H^-1 (Q - C),
* the Euler-angle form H_delta, C_delta, Q_delta (Eq. 15-19),
* momenta (U&Y Eq. 2-3), the extended Jacobian, the inertia matrices and the
  generalized Jacobian J* (U&Y Eq. 15-20), task rows for the controllers.

They are written once (:func:`_derive`) over a *core* that supplies H_r, C, the body
kinematics and momenta in the barycentric coordinates.  Two cores exist:

* :class:`freeflyer.model.recursive.RecursiveCore` (the default, what is compiled): tree
  recursions -- articulated-body, Newton-Euler, composite-rigid-body -- whose symbolic size
  grows about linearly with the joints;
* :class:`LagrangianCore`, the papers' formulation: barycentric vectors
  (:func:`freeflyer.model.kinematics.body_kinematics`), kinetic energy T = T0 + T1 (Eq. 8),
  H as its Hessian, C quasi-Lagrangian; the reference the fast path is tested against
  (``method="lagrangian"``).

The resulting :class:`casadi.Function` objects are evaluated directly or emitted as C
(:mod:`freeflyer.model.codegen`) for fast evaluation and for the FMU; the Python simulator,
the controllers and the FMU evaluate the same generated code.

Coordinates
-----------
planar : ``q = v-integral = (x_cm, y_cm, theta0, theta)``  (P&M Eq. 38), ``v = q_dot``
spatial: ``q = (r_cm_I (3), quat0 (x, y, z, w), theta)``, ``v = (r_cm_dot_I, omega0_B, theta_dot)`` (Eq. 9)
actuators ``u = (f_B, n_B, tau)`` (Eq. 14): thruster force and torque in the spacecraft frame at
its CM, then joint torques.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from freeflyer.model.description import RobotDescription
from freeflyer.model.kinematics import RelativeVelocities, body_kinematics
from freeflyer.model.rotations import euler_rate_matrix, euler_to_matrix, euler_to_quat, quat_rate, quat_to_matrix, rot_z

__all__ = ["Layout", "derive_functions", "LagrangianCore", "cholesky_solve", "mass_parameters", "PARAMS_PER_BODY"]

PARAMS_PER_BODY = 7  # mass, Ixx, Ixy, Ixz, Iyy, Iyz, Izz (about the body CM, body frame)


def mass_parameters(desc: RobotDescription) -> np.ndarray:
    """The mass-property vector p that every derived function takes as its last input:
    per body (spacecraft first, then links in joint order) ``PARAMS_PER_BODY`` values."""
    rows = []
    for body in [desc.spacecraft] + desc.links:
        I = body.inertia
        rows.append([body.mass, I[0, 0], I[0, 1], I[0, 2], I[1, 1], I[1, 2], I[2, 2]])
    return np.asarray(rows, dtype=float).ravel()


def _inertia_from(p):
    return ca.vertcat(ca.horzcat(p[1], p[2], p[3]), ca.horzcat(p[2], p[4], p[5]), ca.horzcat(p[3], p[5], p[6]))


@dataclass(frozen=True)
class Layout:
    """Sizes of the state and input vectors of one robot."""

    planar: bool
    n_joints: int

    @property
    def n_trans(self) -> int:
        return 2 if self.planar else 3

    @property
    def n_rot(self) -> int:
        return 1 if self.planar else 3

    @property
    def nq(self) -> int:
        return (3 if self.planar else 7) + self.n_joints

    @property
    def nv(self) -> int:
        return self.n_trans + self.n_rot + self.n_joints

    @property
    def nu(self) -> int:
        return self.nv


def cholesky_solve(A: ca.SX, b: ca.SX) -> ca.SX:
    """Solve A x = b for a symmetric positive definite SX matrix by an unrolled
    Cholesky factorisation (no pivoting needed; keeps the generated C small)."""
    n = A.shape[0]
    L = [[None] * n for _ in range(n)]
    for i in range(n):
        for j in range(i + 1):
            s = A[i, j]
            for k in range(j):
                s = s - L[i][k] * L[j][k]
            L[i][j] = ca.sqrt(s) if i == j else s / L[j][j]
    y = [None] * n
    for i in range(n):
        s = b[i]
        for k in range(i):
            s = s - L[i][k] * y[k]
        y[i] = s / L[i][i]
    x = [None] * n
    for i in reversed(range(n)):
        s = y[i]
        for k in range(i + 1, n):
            s = s - L[k][i] * x[k]
        x[i] = s / L[i][i]
    return ca.vertcat(*x)


class _Symbols:
    """The symbols every core is written in: theta, omega0_B, theta_dot and the masses p."""

    def __init__(self, desc: RobotDescription):
        self.lay = Layout(desc.planar, desc.n_joints)
        K = desc.n_joints
        self.theta = ca.SX.sym("theta", K)
        self.theta_dot = ca.SX.sym("theta_dot", K)
        self.omega = ca.SX.sym("omega", self.lay.n_rot)
        n_bodies = 1 + K
        self.params = ca.SX.sym("p", PARAMS_PER_BODY * n_bodies)
        P = PARAMS_PER_BODY
        self.masses = [self.params[P * b] for b in range(n_bodies)]
        self.inertias = [_inertia_from(self.params[P * b:P * (b + 1)]) for b in range(n_bodies)]


class LagrangianCore(RelativeVelocities):
    """The papers' formulation in terms of (T0, theta, r_cm_dot_I, omega0_B, theta_dot):
    barycentric vectors (P&M Eq. 3-4), T1 (Eq. 8c), H as its Hessian (Eq. 9), C
    quasi-Lagrangian (Eq. 10).  The reference the recursive fast path is tested against;
    its symbolic size grows steeply with the number of joints (DOF^4 or so)."""

    def __init__(self, desc: RobotDescription, sym: "_Symbols | None" = None):
        sym = sym or _Symbols(desc)
        self.desc = desc
        self.lay = sym.lay
        self.theta, self.theta_dot, self.omega, self.params = sym.theta, sym.theta_dot, sym.omega, sym.params
        self.omega3 = ca.vertcat(0, 0, self.omega) if desc.planar else self.omega
        self.w = ca.vertcat(self.omega, self.theta_dot)  # relative-motion velocities
        self.masses, self.inertias = sym.masses, sym.inertias
        self.kin = body_kinematics(desc, self.theta, self.masses)
        self.M = sum(self.masses[1:], self.masses[0])
        self._build_body_velocities()
        self._build_mass_matrix()

    def relative_accelerations(self, u, rhs_w):  # noqa: ARG002 -- u is the recursive core's input
        """w_dot = H_r^-1 (Q - C)_w, P&M Eq. (10), by an unrolled Cholesky solve."""
        return cholesky_solve(self.H_r, rhs_w)

    def _build_body_velocities(self):
        self.v_C = [self._point_velocity(r) for r in self.kin.r_C]
        self.omega_b = [self._body_rate(b) for b in range(len(self.kin.r_C))]
        self.I_B = [R @ I @ R.T for R, I in zip(self.kin.R_0b, self.inertias)]

    def _build_mass_matrix(self):
        """T1 of P&M Eq. (8c) from the body velocities (Eq. 5-7); p_w = dT1/dw and
        H_r(theta) = d^2 T1 / dw^2, so that T1 = w^T H_r w / 2 (Eq. 9)."""
        T1 = 0
        for m, v, om, I in zip(self.masses, self.v_C, self.omega_b, self.I_B):
            T1 = T1 + 0.5 * (m * ca.dot(v, v) + ca.dot(om, I @ om))
        self.T1 = T1
        self.p_w = ca.gradient(T1, self.w)  # generalized momenta of the relative motion
        self.H_r = ca.jacobian(self.p_w, self.w)

    def mass_matrix(self):
        """H of P&M Eq. (9): blkdiag(M 1, H_r(theta)) -- the CM block decouples (Eq. 1)."""
        nt = self.lay.n_trans
        n = self.lay.nv
        H = ca.SX.zeros(n, n)
        H[:nt, :nt] = self.M * ca.SX.eye(nt)
        H[nt:, nt:] = self.H_r
        return H

    def nonlinear_terms(self):
        """C of P&M Eq. (10), quasi-Lagrangian (Meirovitch): for the body-frame
        rate, d/dt(dT/d omega) + omega x dT/d omega; for the joints,
        d/dt(dT/d theta_dot) - dT/d theta; the velocity-dependent parts of both."""
        nr = self.lay.n_rot
        p_dot_vel = ca.jtimes(self.p_w, self.theta, self.theta_dot)  # forward mode: d p_w/d theta . theta_dot
        C_rot = p_dot_vel[:nr]
        if not self.lay.planar:
            C_rot = C_rot + ca.cross(self.omega3, self.p_w[:nr])
        C_joint = p_dot_vel[nr:] - ca.gradient(self.T1, self.theta)
        return ca.vertcat(ca.SX.zeros(self.lay.n_trans), C_rot, C_joint)

    def actuator_jacobian(self, T0, r_cm_dot):
        """J_Q of P&M Eq. (14): maps v to (spacecraft-CM velocity in the spacecraft
        frame, omega0_B, theta_dot), the points and rates where u acts (Eq. 12-13)."""
        nt = self.lay.n_trans
        v0_B = T0.T @ ca.vertcat(r_cm_dot, 0)[:3] if self.lay.planar else T0.T @ r_cm_dot
        v0_B = v0_B + self.v_C[0]
        outputs = ca.vertcat(v0_B[:nt], self.omega, self.theta_dot)
        inputs = ca.vertcat(r_cm_dot, self.w)
        return ca.jacobian(outputs, inputs)

    def angular_momentum_B(self):
        """Angular momentum about the system CM, spacecraft frame, U&Y Eq. (3)."""
        L = ca.SX.zeros(3)
        for m, r, v, om, I in zip(self.masses, self.kin.r_C, self.v_C, self.omega_b, self.I_B):
            L = L + I @ om + m * ca.cross(r, v)
        return L

    def ee_velocity_jacobian(self, e, T0):
        """Eq. (12)-(13): rows (linear velocity, angular velocity) of end effector
        ``e``, inertial; columns the relative velocities w = (omega0_B, theta_dot)."""
        r = self.kin.r_ee[e]
        vel = T0 @ self._point_velocity(r)
        rate = T0 @ self._body_rate(self.kin.ee_body[e])
        return ca.jacobian(ca.vertcat(vel, rate), self.w)


def _T0_planar(theta0):
    return rot_z(theta0)


def derive_functions(desc: RobotDescription, prefix: str = "ff_", method: str = "recursive") -> dict[str, ca.Function]:
    """All numeric entry points of one robot as CasADi Functions (name -> Function).

    Every function takes the mass-property vector p (:func:`mass_parameters`) as its
    last input, so one derivation (and one compiled library) serves every perturbed
    model and the FMU's mass parameters.

    Parameters
    ----------
    method : {"recursive", "lagrangian"}
        ``recursive`` (default): tree recursions (:mod:`freeflyer.model.recursive`: ABA,
        RNEA, CRBA), symbolic size ~linear in the joints; ``lagrangian``: the papers'
        formulation (P&M Eq. 8-10 by differentiation), the reference for tests.
    """
    if method == "recursive":
        from freeflyer.model.recursive import RecursiveCore

        sym = _Symbols(desc)
        core = RecursiveCore(desc, sym.theta, sym.omega, sym.theta_dot, sym.params, sym.masses, sym.inertias, sym.lay)
    elif method == "lagrangian":
        core = LagrangianCore(desc)
    else:
        raise ValueError(f"derive_functions: method must be 'recursive' or 'lagrangian', got {method!r}")
    return _derive(desc, core, prefix)


def _derive(desc: RobotDescription, core, prefix: str) -> dict[str, ca.Function]:
    def Function(name, ins, outs):  # noqa: N802 -- every entry point takes p last
        """C symbol ``<prefix><name>``; dense outputs so the C buffers hold full matrices."""
        return ca.Function(prefix + name, [*ins, core.params], [ca.densify(o) for o in outs], {"cse": True})

    def Composition(name, ins, outs):  # noqa: N802 -- MX graph calling other entry points
        return ca.Function(prefix + name, ins, [ca.densify(o) for o in outs])

    lay = core.lay
    K = lay.n_joints
    nt, nr = lay.n_trans, lay.n_rot
    q = ca.SX.sym("q", lay.nq)
    v = ca.SX.sym("v", lay.nv)
    u = ca.SX.sym("u", lay.nu)
    if lay.planar:
        r_cm = ca.vertcat(q[0], q[1], 0)
        T0 = _T0_planar(q[2])
        theta = q[3:]
    else:
        r_cm = q[0:3]
        T0 = quat_to_matrix(q[3:7])
        theta = q[7:]
    r_cm_dot = v[:nt]
    omega = v[nt:nt + nr]
    theta_dot = v[nt + nr:]
    sub_from = [core.theta, core.omega, core.theta_dot]
    sub_to = [theta, omega, theta_dot]

    def S(expr):
        return ca.substitute([expr], sub_from, sub_to)[0]

    H = S(core.mass_matrix())
    C = S(core.nonlinear_terms())
    J_Q = S(core.actuator_jacobian(T0, r_cm_dot))
    Q = J_Q.T @ u
    rhs = Q - C
    acc_cm = rhs[:nt] / core.M
    w_dot = S(core.relative_accelerations(u, rhs[nt:]))
    v_dot = ca.vertcat(acc_cm, w_dot)

    if lay.planar:
        q_dot = v
    else:
        q_dot = ca.vertcat(r_cm_dot, quat_rate(q[3:7], omega), theta_dot)

    r_cm_dot3 = ca.vertcat(r_cm_dot, 0) if lay.planar else r_cm_dot
    p_lin = core.M * r_cm_dot3
    L_I = T0 @ S(core.angular_momentum_B())
    ke = 0.5 * core.M * ca.dot(r_cm_dot, r_cm_dot) + S(core.T1)

    kin = core.kin
    body_pos = ca.horzcat(*[r_cm + T0 @ S(r) for r in kin.r_frame]).T
    body_rot = ca.horzcat(*[ca.reshape(T0 @ S(R), 9, 1) for R in kin.R_0b]).T
    body_cm = ca.horzcat(*[r_cm + T0 @ S(r) for r in kin.r_C]).T
    ee_pos = ca.horzcat(*[r_cm + T0 @ S(r) for r in kin.r_ee]).T
    ee_rot = ca.horzcat(*[ca.reshape(T0 @ S(kin.R_0b[b]), 9, 1) for b in kin.ee_body]).T

    x = ca.vertcat(q, v)
    f = {
        "mass_matrix": Function("mass_matrix", [q], [H]),
        "nonlinear_terms": Function("nonlinear_terms", [q, v], [C]),
        "actuator_jacobian": Function("actuator_jacobian", [q], [ca.jacobian(Q, u)]),
        "generalized_forces": Function("generalized_forces", [q, u], [Q]),
        "forward_dynamics": Function("forward_dynamics", [q, v, u], [v_dot]),
        "configuration_rate": Function("configuration_rate", [q, v], [q_dot]),
        "momentum": Function("momentum", [q, v], [p_lin, L_I]),
        "kinetic_energy": Function("kinetic_energy", [q, v], [ke]),
        "body_poses": Function("body_poses", [q], [body_pos, body_rot]),
        "body_cm_positions": Function("body_cm_positions", [q], [body_cm]),
        "end_effector_poses": Function("end_effector_poses", [q], [ee_pos, ee_rot]),
    }

    x_mx = ca.MX.sym("x", lay.nq + lay.nv)
    u_mx = ca.MX.sym("u", lay.nu)
    p_mx = ca.MX.sym("p", core.params.shape[0])
    q_part, v_part = x_mx[:lay.nq], x_mx[lay.nq:]
    f["state_derivative"] = Composition("state_derivative", [x_mx, u_mx, p_mx], [ca.vertcat(
        f["configuration_rate"](q_part, v_part, p_mx), f["forward_dynamics"](q_part, v_part, u_mx, p_mx))])

    # U&Y Eq. (15)-(20), per end effector; attitude rates phi_S are taken as the
    # inertial base angular velocity (J* does not depend on that choice).
    L_B = S(core.angular_momentum_B())
    dL_domega = ca.jacobian(L_B, omega)  # (3, nr)
    I_S = T0 @ dL_domega if lay.planar else T0 @ dL_domega @ T0.T
    I_M = T0 @ ca.jacobian(L_B, theta_dot)
    rows = [0, 1, 5] if lay.planar else list(range(6))
    if lay.planar:
        IS_out, IM_out = I_S[2, 0], I_M[2, :]  # planar: omega0_B == inertial rate about z
    else:
        IS_out, IM_out = I_S, I_M
    f["inertia_matrices"] = Function("inertia_matrices", [q], [IS_out, IM_out])
    # J* = J_M - J_S I_S^-1 I_M (Eq. 20) as a composition calling inertia_matrices and
    # extended_jacobian_<e>, so the generated C holds one copy of I_S, I_M for all end effectors.
    n_rows = len(rows)
    JS_sym, JM_sym = ca.SX.sym("J_S", n_rows, nr), ca.SX.sym("J_M", n_rows, K)
    IS_sym, IM_sym = ca.SX.sym("I_S", nr, nr), ca.SX.sym("I_M", nr, K)
    solve_IS = (lambda b: b / IS_sym) if lay.planar else (lambda b: ca.solve(IS_sym, b))
    j_star = ca.Function(prefix + "generalized_jacobian_from_parts", [JS_sym, JM_sym, IS_sym, IM_sym],
                         [ca.densify(JM_sym - JS_sym @ solve_IS(IM_sym))], {"cse": True})
    q_mx, p_mx = ca.MX.sym("q", lay.nq), ca.MX.sym("p", core.params.shape[0])
    IS_mx, IM_mx = f["inertia_matrices"](q_mx, p_mx)
    for e, name in enumerate(d.end_effector for d in desc.appendages):
        Jw = S(core.ee_velocity_jacobian(e, T0))  # (6, nr + K), columns omega0_B, theta_dot
        J_M = Jw[:, nr:]
        J_S = Jw[:, :nr] if lay.planar else Jw[:, :nr] @ T0.T  # columns: inertial omega
        f[f"extended_jacobian_{e}"] = Function(f"extended_jacobian_{e}", [q], [J_S[rows, :], J_M[rows, :]])
        JS_mx, JM_mx = f[f"extended_jacobian_{e}"](q_mx, p_mx)
        f[f"generalized_jacobian_{e}"] = Composition(f"generalized_jacobian_{e}", [q_mx, p_mx],
                                                     [j_star(JS_mx, JM_mx, IS_mx, IM_mx)])
        ee_twist = ca.vertcat(r_cm_dot3 + S(T0 @ core._point_velocity(kin.r_ee[e])),
                              S(T0 @ core._body_rate(kin.ee_body[e])))
        J_full = ca.jacobian(ee_twist, v)
        f[f"ee_jacobian_{e}"] = Function(f"ee_jacobian_{e}", [q], [J_full[rows, :]])

    # P&M Eq. (15)-(19): Euler-angle form, q_delta = (r_cm, delta, theta).  H_delta, C_delta and
    # Q_delta are compositions that *call* mass_matrix / nonlinear_terms / generalized_forces,
    # so the generated C holds one copy of H and C.
    qd = ca.SX.sym("q_delta", lay.nv)
    qd_dot = ca.SX.sym("q_delta_dot", lay.nv)
    if lay.planar:
        S0 = ca.SX.eye(1)
        S0_dot_delta_dot = ca.SX.zeros(1)
        q_of = qd
        T0d = _T0_planar(qd[2])
    else:
        delta = qd[3:6]
        delta_dot = qd_dot[3:6]
        S0 = euler_rate_matrix(delta)
        S0_dot_delta_dot = ca.jtimes(S0 @ delta_dot, delta, delta_dot)
        q_of = ca.vertcat(qd[:3], euler_to_quat(delta), qd[6:])
        T0d = euler_to_matrix(delta)
    Tmap = ca.SX.eye(lay.nv)
    Tmap[nt:nt + nr, nt:nt + nr] = S0
    theta_d = qd[nt + nr:]
    v_of = Tmap @ qd_dot  # generalized velocities from Euler rates, Eq. (15)
    acc_bias = ca.vertcat(ca.SX.zeros(nt), S0_dot_delta_dot, ca.SX.zeros(K))
    euler_pos = Function("euler_map_position", [qd], [Tmap, q_of])
    euler_vel = Function("euler_map_velocity", [qd, qd_dot], [v_of, acc_bias])

    p_mx = ca.MX.sym("p", core.params.shape[0])
    qd_mx = ca.MX.sym("q_delta", lay.nv)
    qdd_mx = ca.MX.sym("q_delta_dot", lay.nv)
    u_mx = ca.MX.sym("u", lay.nu)
    T_mx, q_mx = euler_pos(qd_mx, p_mx)
    v_mx, bias_mx = euler_vel(qd_mx, qdd_mx, p_mx)
    H_mx = f["mass_matrix"](q_mx, p_mx)
    C_mx = f["nonlinear_terms"](q_mx, v_mx, p_mx)
    Q_mx = f["generalized_forces"](q_mx, u_mx, p_mx)
    f["mass_matrix_euler"] = Composition("mass_matrix_euler", [qd_mx, p_mx], [T_mx.T @ H_mx @ T_mx])
    f["nonlinear_terms_euler"] = Composition("nonlinear_terms_euler", [qd_mx, qdd_mx, p_mx],
                                             [T_mx.T @ (C_mx + H_mx @ bias_mx)])
    f["generalized_forces_euler"] = Composition("generalized_forces_euler", [qd_mx, u_mx, p_mx],
                                                [T_mx.T @ Q_mx])  # Eq. (19)
    f["euler_rate_matrix"] = Function("euler_rate_matrix", [qd], [S0])

    # Task-space rows for the controllers: P&M Eq. (20)-(21) in q_delta (MB1, TJ) and
    # Eq. (29)-(30) in v (MB2).  Row order: spacecraft CM position (nt), spacecraft
    # attitude (nr), each end-effector position (nt), and per appendage, planar: its tip
    # attitude (1); spatial: its pointing (2, azimuth and elevation of the last link's x
    # axis, :func:`_pointing_angles`), then per end effector its orientation (3): the Euler
    # angles delta_E of Eq. (20) (:func:`_euler_angles`) in q_delta, its angular velocity in its
    # own frame ^m omega_E of Eq. (29) in v.  Joint-space rows are identity rows and need no function.
    def pad(vec):
        return ca.vertcat(vec, 0) if lay.planar else vec

    def task_rows_delta():
        rc, R = pad(qd[:nt]), T0d
        Sd = lambda e: ca.substitute(e, core.theta, theta_d)  # noqa: E731
        rows = [(rc + R @ Sd(kin.r_C[0]))[:nt], qd[nt:nt + nr]]
        rows += [(rc + R @ Sd(r))[:nt] for r in kin.r_ee]
        if lay.planar:
            rows += [_tip_angle(desc, app_i, qd[2], theta_d) for app_i in range(len(desc.appendages))]
        else:
            rows += [_pointing_angles(R @ Sd(kin.R_0b[b])[:, 0]) for b in kin.ee_body]
            rows += [_euler_angles(R @ Sd(kin.R_0b[b])) for b in kin.ee_body]
        return ca.vertcat(*rows)

    y_delta = task_rows_delta()
    J_delta = ca.jacobian(y_delta, qd)
    f["task_rows_euler"] = Function("task_rows_euler", [qd], [y_delta])
    f["task_jacobian_euler"] = Function("task_jacobian_euler", [qd], [J_delta])
    f["task_jdot_qdot_euler"] = Function("task_jdot_qdot_euler", [qd, qd_dot],
                                            [ca.jtimes(J_delta @ qd_dot, qd, qd_dot)])

    vel_rows = [r_cm_dot3[:nt] + S(T0 @ core._point_velocity(kin.r_C[0]))[:nt], omega]
    vel_rows += [r_cm_dot3[:nt] + S(T0 @ core._point_velocity(r))[:nt] for r in kin.r_ee]
    if lay.planar:
        vel_rows += [omega + sum((theta_dot[j] for j in kin.chain[b]), 0) for b in kin.ee_body]
    else:  # pointing rates: d/dt of the same angles, through q_dot(q, v) (quaternion rate)
        for b in kin.ee_body:
            angles = _pointing_angles(T0 @ S(kin.R_0b[b])[:, 0])
            vel_rows.append(ca.jacobian(angles, q) @ q_dot)
        # end-effector angular velocity in the end-effector frame (Eq. 29: ^m omega_E^(m))
        vel_rows += [S(kin.R_0b[b]).T @ S(core._body_rate(b)) for b in kin.ee_body]
    y_dot_v = ca.vertcat(*vel_rows)
    J_v = ca.jacobian(y_dot_v, v)
    f["task_jacobian_velocity"] = Function("task_jacobian_velocity", [q], [J_v])
    f["task_jdot_v"] = Function("task_jdot_v", [q, v], [ca.jtimes(J_v @ v, q, q_dot)])
    return f


def _tip_angle(desc: RobotDescription, app_index: int, theta0, theta):
    """Absolute angle of appendage ``app_index``'s last link (planar), e.g. delta^(3) of Eq. (39)."""
    start = sum(len(a.links) for a in desc.appendages[:app_index])
    app = desc.appendages[app_index]
    return theta0 + float(app.mount_rpy[2]) + sum((theta[start + k] for k in range(len(app.links))), 0)


def _pointing_angles(b_I):
    """Pointing of a boresight unit vector ``b_I`` (3,) inertial: (azimuth, elevation), rad.

    ``az = atan2(b_y, b_x)``, ``el = atan2(b_z, hypot(b_x, b_y))``. Two coordinates for the
    two DOF of a pan/tilt antenna (the 2-row counterpart of an end-effector attitude in Eq. 20);
    singular only for a boresight along inertial +-z, which the maneuvers avoid.
    """
    return ca.vertcat(ca.atan2(b_I[1], b_I[0]), ca.atan2(b_I[2], ca.sqrt(b_I[0] ** 2 + b_I[1] ** 2)))


def _euler_angles(R):
    """Euler angles delta = (alpha, beta, gamma) of a rotation matrix ``R`` (3, 3), P&M Eq. (20)'s
    delta_E: ``R = Rz(gamma) Ry(beta) Rx(alpha)`` (the spacecraft's convention,
    :func:`freeflyer.model.rotations.np_matrix_to_euler`), beta in [-pi/2, pi/2] by atan2 so it
    keeps its precision near the representational singularity cos(beta) = 0.
    """
    return ca.vertcat(ca.atan2(R[2, 1], R[2, 2]), ca.atan2(-R[2, 0], ca.sqrt(R[0, 0] ** 2 + R[1, 0] ** 2)),
                      ca.atan2(R[1, 0], R[0, 0]))
