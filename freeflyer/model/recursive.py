"""Recursive (Featherstone) dynamics of the free-flyer, written once with CasADi symbols.

The fast path of :mod:`freeflyer.model.dynamics`: the same robot, the same barycentric
coordinates and the same outputs as the papers' formulation (:class:`~freeflyer.model.dynamics.
LagrangianCore`, P&M Eq. 8-10 by differentiating the kinetic energy), but obtained from
recursions over the tree whose symbolic size grows like the algorithms' operation count:

* forward kinematics of every body, O(n) (replaces the barycentric sums of P&M Eq. 3-4,
  which are O(n^2) in symbolic size; :func:`tree_kinematics` returns the same quantities),
* the articulated-body algorithm (Featherstone 2008, Table 7.1) for the accelerations, O(n),
* the recursive Newton-Euler algorithm for C of P&M Eq. (10), O(n),
* the composite-rigid-body algorithm for H of P&M Eq. (9), O(n d) for tree depth d.

All spatial quantities are expressed in the spacecraft frame B at the spacecraft CM (the
"world-frame" form of the algorithms, at the instant considered), motion vectors as (omega; v),
force vectors as (n; f).  The floating base is the spacecraft itself, with the base twist
``nu0 = (omega0_B, v0_B)``; the exact linear map to P&M's barycentric velocities
``v = (r_cm_dot_I, omega0_B, theta_dot)`` is ``v0_B = T0^T r_cm_dot + A(theta) w`` (the
actuator Jacobian J_Q of Eq. 14).  Because the system CM motion decouples (Eq. 1,
``r_cm_ddot = T0 f_B / M``), every recursion here runs with ``r_cm_dot = 0``: the base
velocity is the one that gives zero linear momentum.
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from freeflyer.model.description import RobotDescription
from freeflyer.model.kinematics import BodyKinematics, RelativeVelocities
from freeflyer.model.rotations import rot_axis, rot_x, rot_y, rot_z

__all__ = ["tree_kinematics", "RecursiveCore", "ldl_solve"]


def _mount_rotation(rpy: np.ndarray):
    return rot_z(float(rpy[2])) @ rot_y(float(rpy[1])) @ rot_x(float(rpy[0]))


def tree_kinematics(desc: RobotDescription, theta: ca.SX, masses) -> tuple[BodyKinematics, list, list, ca.SX]:
    """Forward kinematics over the tree, all in the spacecraft frame, O(n) symbolic size.

    Returns ``(kin, parent, c_B, rho_B)``: ``kin`` holds the quantities of
    :func:`freeflyer.model.kinematics.body_kinematics` (positions relative to the system
    CM, equal to P&M Eq. 3-4), ``parent[b]`` the parent body of body b (-1 for the
    spacecraft), ``c_B[b]`` body b's CM relative to the spacecraft CM and ``rho_B`` the
    system CM relative to the spacecraft CM, all (3,) SX in the spacecraft frame.
    """
    R_0b, origin, c_B, parent, chain = [ca.SX.eye(3)], [ca.SX.zeros(3)], [ca.SX.zeros(3)], [-1], [[]]
    z_axes, ee_origin, ee_body = [], [], []
    j = 0
    for app in desc.appendages:
        R_par = _mount_rotation(app.mount_rpy)
        o = ca.DM(app.r0)  # joint 1 of the appendage, spacecraft frame
        par = 0
        for link in app.links:
            R_i = R_par @ rot_x(link.twist) @ rot_axis(link.axis, theta[j])
            R_0b.append(R_i)
            origin.append(o)
            c_B.append(o + R_i @ ca.DM(-link.l))
            z_axes.append(R_i @ ca.DM(link.axis))
            parent.append(par)
            chain.append(chain[par] + [j])
            par = len(R_0b) - 1
            o = o + R_i @ ca.DM(link.r - link.l)  # next joint (or the end effector)
            R_par = R_i
            j += 1
        ee_origin.append(o)
        ee_body.append(par)
    M = sum(masses[1:], masses[0])
    rho = sum((masses[b] * c_B[b] for b in range(1, len(c_B))), ca.SX.zeros(3)) / M
    kin = BodyKinematics(R_0b=R_0b, r_C=[c - rho for c in c_B], r_frame=[-rho] + [o - rho for o in origin[1:]],
                         z_axes=z_axes, chain=chain, r_ee=[o - rho for o in ee_origin], ee_body=ee_body)
    return kin, parent, c_B, rho


def ldl_solve(A: ca.SX, b: ca.SX) -> ca.SX:
    """Solve A x = b for a small symmetric positive definite SX matrix (unrolled LDL^T)."""
    n = A.shape[0]
    L = [[None] * n for _ in range(n)]
    D = [None] * n
    for i in range(n):
        for j in range(i):
            s = A[i, j]
            for k in range(j):
                s = s - L[i][k] * L[j][k] * D[k]
            L[i][j] = s / D[j]
        s = A[i, i]
        for k in range(i):
            s = s - L[i][k] * L[i][k] * D[k]
        D[i] = s
    y = [None] * n
    for i in range(n):
        s = b[i]
        for k in range(i):
            s = s - L[i][k] * y[k]
        y[i] = s
    x = [None] * n
    for i in reversed(range(n)):
        s = y[i] / D[i]
        for k in range(i + 1, n):
            s = s - L[k][i] * x[k]
        x[i] = s
    return ca.vertcat(*x)


def _skew(v):
    return ca.vertcat(ca.horzcat(0, -v[2], v[1]), ca.horzcat(v[2], 0, -v[0]), ca.horzcat(-v[1], v[0], 0))


def _spatial_inertia(m, c, Ic):
    """6x6 spatial inertia about the frame origin of a body with mass m, CM c and
    inertia Ic about its CM (all in that frame), motion (omega; v), force (n; f)."""
    cx = _skew(c)
    return ca.vertcat(ca.horzcat(Ic - m * (cx @ cx), m * cx), ca.horzcat(-m * cx, m * ca.SX.eye(3)))


# Symmetric 6x6 matrices (spatial and articulated inertias) as nested lists whose mirrored
# entries are the same SX node: CasADi's common-subexpression elimination does not identify
# x*y with y*x, so a dense SX product would compute both halves.
def _sym(M):
    S = [[None] * 6 for _ in range(6)]
    for i in range(6):
        for j in range(i, 6):
            S[i][j] = S[j][i] = M[i, j]
    return S


def _sym_add(A, B):
    S = [[None] * 6 for _ in range(6)]
    for i in range(6):
        for j in range(i, 6):
            S[i][j] = S[j][i] = A[i][j] + B[i][j]
    return S


def _sym_rank1(A, U, D):
    """A - U U^T / D."""
    Ud = U / D
    S = [[None] * 6 for _ in range(6)]
    for i in range(6):
        for j in range(i, 6):
            S[i][j] = S[j][i] = A[i][j] - U[i] * Ud[j]
    return S


def _sym_mv(A, x):
    return ca.vertcat(*[sum((A[i][j] * x[j] for j in range(1, 6)), A[i][0] * x[0]) for i in range(6)])


def _sym_block(A, rows, cols):
    return ca.vertcat(*[ca.horzcat(*[A[i][j] for j in cols]) for i in rows])


def _cross_motion(v, m):
    """v x m for spatial motion vectors (omega; v)."""
    w, vl = v[:3], v[3:]
    return ca.vertcat(ca.cross(w, m[:3]), ca.cross(w, m[3:]) + ca.cross(vl, m[:3]))


def _cross_force(v, f):
    """v x* f for a spatial motion v and force f (n; f)."""
    w, vl = v[:3], v[3:]
    return ca.vertcat(ca.cross(w, f[:3]) + ca.cross(vl, f[3:]), ca.cross(w, f[3:]))


class RecursiveCore(RelativeVelocities):
    """The model in terms of (theta, omega0_B, theta_dot) by tree recursions.

    Offers what :func:`freeflyer.model.dynamics._derive` asks of a core (the same
    interface as the papers' :class:`~freeflyer.model.dynamics.LagrangianCore`).
    """

    def __init__(self, desc: RobotDescription, theta, omega, theta_dot, params, masses, inertias, layout):
        self.desc, self.lay = desc, layout
        self.theta, self.omega, self.theta_dot, self.params = theta, omega, theta_dot, params
        self.masses = masses
        self.omega3 = ca.vertcat(0, 0, omega) if desc.planar else omega
        self.w = ca.vertcat(omega, theta_dot)
        self.M = sum(masses[1:], masses[0])
        self.kin, self.parent, self.c_B, self.rho = tree_kinematics(desc, theta, masses)
        kin = self.kin
        n_b = len(kin.R_0b)
        # Joint j moves body j + 1; its motion subspace about the spacecraft CM: (z; o x z).
        self.s = [ca.vertcat(z, ca.cross(kin.r_frame[j + 1] + self.rho, z)) for j, z in enumerate(kin.z_axes)]
        self.I6 = [_sym(_spatial_inertia(masses[b], self.c_B[b], kin.R_0b[b] @ inertias[b] @ kin.R_0b[b].T))
                   for b in range(n_b)]
        self.children = [[c for c in range(n_b) if self.parent[c] == b] for b in range(n_b)]
        self._velocities()

    # ------------------------------------------------------------ velocities
    def _velocities(self):
        """Body twists with the base twist that gives zero linear momentum (r_cm_dot = 0)."""
        n_b = len(self.I6)
        v = [ca.vertcat(self.omega3, ca.SX.zeros(3))]
        for b in range(1, n_b):
            v.append(v[self.parent[b]] + self.s[b - 1] * self.theta_dot[b - 1])
        # linear momentum of body b: m_b (v_lin + omega x c_b)
        P = sum((self.masses[b] * (v[b][3:] + ca.cross(v[b][:3], self.c_B[b])) for b in range(n_b)), ca.SX.zeros(3))
        shift = ca.vertcat(ca.SX.zeros(3), -P / self.M)  # a uniform translation removes it
        self.v = [vb + shift for vb in v]
        self.h = [_sym_mv(self.I6[b], self.v[b]) for b in range(n_b)]  # body momenta about the spacecraft CM
        self.T1 = 0.5 * sum((ca.dot(self.v[b], self.h[b]) for b in range(n_b)), 0)

    def angular_momentum_B(self):
        """Angular momentum about the system CM, spacecraft frame (U&Y Eq. 3): with zero
        linear momentum it is the same about every point, here the spacecraft CM."""
        return sum((hb[:3] for hb in self.h), ca.SX.zeros(3))

    # ---------------------------------------------------------------- H (CRBA)
    def _base_rows(self):
        """Indices into the 6 spatial components of the base: (rotational, translational)."""
        return ([2], [3, 4]) if self.lay.planar else ([0, 1, 2], [3, 4, 5])

    def _composite(self):
        Ic = list(self.I6)
        for b in reversed(range(1, len(Ic))):
            Ic[self.parent[b]] = _sym_add(Ic[self.parent[b]], Ic[b])
        return Ic

    @property
    def H_r(self):
        """H_r(theta) of P&M Eq. (9) by the composite-rigid-body algorithm: the floating-base
        mass matrix over (omega0, v0, theta) with the base translation eliminated, i.e. the
        Schur complement ``M_ww - M_wl M_lw / M`` (zero linear momentum)."""
        K = self.lay.n_joints
        rot, lin = self._base_rows()
        Ic = self._composite()
        F = [_sym_mv(Ic[j + 1], self.s[j]) for j in range(K)]  # composite forces of unit joint rates
        nr = len(rot)
        n = nr + K
        Mww = [[None] * n for _ in range(n)]
        Mwl = [[Ic[0][i][l] for l in lin] for i in rot] + [[F[j][l] for l in lin] for j in range(K)]
        for a in range(nr):
            for b in range(a, nr):
                Mww[a][b] = Ic[0][rot[a]][rot[b]]
            for j in range(K):
                Mww[a][nr + j] = F[j][rot[a]]
        for j in range(K):
            for k in self.kin.chain[j + 1]:  # ancestors of joint j, itself included
                Mww[nr + k][nr + j] = ca.dot(self.s[k], F[j])
        # Schur complement, upper triangle, mirrored; entries of unrelated joints are 0 in Mww
        inv_M = 1 / self.M
        Mwl_s = [[x * inv_M for x in row] for row in Mwl]
        H = [[None] * n for _ in range(n)]
        for a in range(n):
            for b in range(a, n):
                corr = sum((Mwl[a][l] * Mwl_s[b][l] for l in range(1, len(lin))), Mwl[a][0] * Mwl_s[b][0])
                base = Mww[a][b] if Mww[a][b] is not None else 0
                H[a][b] = H[b][a] = base - corr
        return ca.vertcat(*[ca.horzcat(*row) for row in H])

    def mass_matrix(self):
        """H of P&M Eq. (9): blkdiag(M 1, H_r(theta))."""
        nt, n = self.lay.n_trans, self.lay.nv
        H = ca.SX.zeros(n, n)
        H[:nt, :nt] = self.M * ca.SX.eye(nt)
        H[nt:, nt:] = self.H_r
        return H

    # --------------------------------------------------------------- C (RNEA)
    def nonlinear_terms(self):
        """C of P&M Eq. (10) by recursive Newton-Euler: the actuation that gives v_dot = 0,
        i.e. omega0_dot = 0, theta_ddot = 0 and zero system-CM acceleration (zero total
        force), mapped by J_Q^T (Eq. 14) -- which with f_B = 0 keeps n_B and tau."""
        n_b = len(self.I6)
        a = [ca.SX.zeros(6)]
        for b in range(1, n_b):
            a.append(a[self.parent[b]] + _cross_motion(self.v[b], self.s[b - 1]) * self.theta_dot[b - 1])
        f = [_sym_mv(self.I6[b], a[b]) + _cross_force(self.v[b], self.h[b]) for b in range(n_b)]
        for b in reversed(range(1, n_b)):
            f[self.parent[b]] = f[self.parent[b]] + f[b]
        # A uniform base acceleration delta (every body gets (0; delta)) cancels the total force;
        # it adds (first moment x delta; subtree mass delta) to each subtree's force.
        delta = -f[0][3:] / self.M
        first = [self.masses[b] * self.c_B[b] for b in range(n_b)]
        mass_sub = list(self.masses)
        for b in reversed(range(1, n_b)):
            first[self.parent[b]] = first[self.parent[b]] + first[b]
            mass_sub[self.parent[b]] = mass_sub[self.parent[b]] + mass_sub[b]
        tau = [ca.dot(self.s[j], f[j + 1] + ca.vertcat(ca.cross(first[j + 1], delta), mass_sub[j + 1] * delta))
               for j in range(self.lay.n_joints)]
        n0 = f[0][:3] + ca.cross(first[0], delta)
        n0 = n0[2] if self.lay.planar else n0
        return ca.vertcat(ca.SX.zeros(self.lay.n_trans), n0, *tau)

    # ------------------------------------------------------- accelerations (ABA)
    def relative_accelerations(self, u, rhs_w):  # noqa: ARG002 -- rhs_w is the Lagrangian core's input
        """w_dot = (omega0_dot_B, theta_ddot) under u = (f_B, n_B, tau) by the articulated-body
        algorithm (Featherstone Table 7.1, world-frame form), O(n)."""
        lay = self.lay
        n_b, K = len(self.I6), lay.n_joints
        nt, nr = lay.n_trans, lay.n_rot
        if lay.planar:
            f_ext = ca.vertcat(0, 0, u[2], u[0], u[1], 0)
        else:
            f_ext = ca.vertcat(u[3:6], u[0:3])
        tau = u[nt + nr:]
        IA = list(self.I6)
        pA = [_cross_force(self.v[b], self.h[b]) for b in range(n_b)]
        c = [None] + [_cross_motion(self.v[b], self.s[b - 1]) * self.theta_dot[b - 1] for b in range(1, n_b)]
        U, D, uu = [None] * n_b, [None] * n_b, [None] * n_b
        for b in reversed(range(1, n_b)):
            s = self.s[b - 1]
            U[b] = _sym_mv(IA[b], s)
            D[b] = ca.dot(s, U[b])
            uu[b] = tau[b - 1] - ca.dot(s, pA[b])
            Ia = _sym_rank1(IA[b], U[b], D[b])
            pa = pA[b] + _sym_mv(Ia, c[b]) + U[b] * (uu[b] / D[b])
            IA[self.parent[b]] = _sym_add(IA[self.parent[b]], Ia)
            pA[self.parent[b]] = pA[self.parent[b]] + pa
        rot, lin = self._base_rows()
        sel = rot + lin
        a0_sel = ldl_solve(_sym_block(IA[0], sel, sel), (f_ext - pA[0])[sel])
        a = [ca.SX.zeros(6)] * n_b
        a0 = ca.SX.zeros(6)
        for k, i in enumerate(sel):
            a0[i] = a0_sel[k]
        a[0] = a0
        theta_ddot = [None] * K
        for b in range(1, n_b):
            ab = a[self.parent[b]] + c[b]
            theta_ddot[b - 1] = (uu[b] - ca.dot(U[b], ab)) / D[b]
            a[b] = ab + self.s[b - 1] * theta_ddot[b - 1]
        return ca.vertcat(a0[rot], *theta_ddot)

    # ----------------------------------------------------------------- J_Q
    def actuator_jacobian(self, T0, r_cm_dot):
        """J_Q of P&M Eq. (14): maps v to (spacecraft-CM velocity in the spacecraft frame,
        omega0_B, theta_dot)."""
        nt = self.lay.n_trans
        v0_B = T0.T @ ca.vertcat(r_cm_dot, 0)[:3] if self.lay.planar else T0.T @ r_cm_dot
        v0_B = v0_B + self._point_velocity(self.kin.r_C[0])
        outputs = ca.vertcat(v0_B[:nt], self.omega, self.theta_dot)
        return ca.jacobian(outputs, ca.vertcat(r_cm_dot, self.w))

    def ee_velocity_jacobian(self, e, T0):
        """Eq. (12)-(13): rows (linear, angular) inertial velocity of end effector ``e``;
        columns w = (omega0_B, theta_dot)."""
        vel = T0 @ self._point_velocity(self.kin.r_ee[e])
        rate = T0 @ self._body_rate(self.kin.ee_body[e])
        return ca.jacobian(ca.vertcat(vel, rate), self.w)
