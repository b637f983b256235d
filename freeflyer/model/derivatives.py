"""Inverse dynamics and exact derivatives of the free-flyer, from the one symbolic derivation.

The functions here are built on the entry points of :func:`freeflyer.model.dynamics.derive_functions`
(the SX forward dynamics, mass matrix, nonlinear terms and actuator Jacobian): CasADi's
algorithmic differentiation of that graph, emitted as C by :mod:`freeflyer.model.codegen`, each
entry point into a library of its own that is compiled on its first call (so a robot pays at build
time only for the derivatives it asks for, and nothing when it asks for none).

Tangent space of the configuration
----------------------------------
Spatial robots carry the attitude as a unit quaternion ``quat0 = (x, y, z, w)`` in q (nq = nv + 1).
Derivatives with respect to q are taken on the configuration manifold: a perturbation
``dq`` (nv,) acts as ::

    q (+) dq = (r_cm + dq[0:3],  quat0 (x) Exp(dq[3:6]),  theta + dq[6:])

with ``Exp(phi) = (sin(|phi|/2) phi/|phi|, cos(|phi|/2))`` -- a rotation by ``phi`` about axes of
the *spacecraft* frame (a right perturbation, the frame ``omega0_B`` is expressed in).  So
``d f / d q`` means ``d/d dq f(q (+) dq)`` at ``dq = 0``, an (n_out, nv) matrix, and a velocity
``v`` moves q along ``q_dot = E(q) v`` with the same ``E = d (q (+) dq) / d dq`` (P&M Eq. 9's
``quat0_dot = 1/2 quat0 (x) (omega0_B, 0)``).  Planar robots: q = v-integral, dq = plain
difference, E = identity.

Inverse dynamics
----------------
``u = J_Q^{-T} (H v_dot + C)`` (P&M Eq. 9, 10, 14): the thruster force and torque (spacecraft frame,
at its CM) and joint torques that produce the accelerations ``v_dot``.  ``J_Q`` has the block form
``[[T0^T, A(theta)], [0, 1]]`` (the spacecraft CM velocity in its frame, then omega0_B and theta_dot),
so its inverse transpose is taken by blocks: ``f_B = T0^T Q_t`` and ``(n_B, tau) = Q_w - A^T f_B``.
"""
from __future__ import annotations

import functools

import casadi as ca

from freeflyer.model.dynamics import PARAMS_PER_BODY, Layout
from freeflyer.model.rotations import quat_rate

__all__ = ["derive_derivatives", "tangent_map", "chart_rate_jacobian", "named_functions",
           "fmu_derivative_functions", "DERIVATIVE_FUNCTIONS"]

# Entry points of the derivative libraries (what :class:`freeflyer.Robot` calls); each takes the
# mass-property vector p last, like the model library's.
DERIVATIVE_FUNCTIONS = ("inverse_dynamics", "forward_dynamics_derivatives", "inverse_dynamics_derivatives",
                        "end_effector_jdot_v_<e>")


def tangent_map(q: ca.SX, lay: Layout) -> ca.SX:
    """E(q) (nq, nv): ``d (q (+) dq) / d dq`` at dq = 0, the map with ``q_dot = E(q) v``.

    Planar: identity.  Spatial: identity on r_cm and theta; on the quaternion
    ``1/2 Xi(quat0)``, i.e. ``d quat0 = 1/2 quat0 (x) (dphi, 0)``.
    """
    if lay.planar:
        return ca.SX.eye(lay.nv)
    phi = ca.SX.sym("phi", 3)
    E = ca.SX.zeros(lay.nq, lay.nv)
    E[0:3, 0:3] = ca.SX.eye(3)
    E[3:7, 3:6] = ca.jacobian(quat_rate(q[3:7], phi), phi)  # linear in phi: no phi left
    E[7:, 6:] = ca.SX.eye(lay.n_joints)
    return E


def chart_rate_jacobian(v: ca.SX, lay: Layout) -> ca.SX:
    """(nv, nv) ``d dq_dot / d dq`` at dq = 0 of the chart ``q = q_bar (+) dq`` centred at the
    linearisation point.  ``dq_dot = J_r(dq)^-1 v`` with the right Jacobian of SO(3),
    ``J_r^-1(phi) = 1 + [phi]x / 2 + O(phi^2)``, so the rotational block is ``-[omega0_B]x / 2``;
    everything else (and planar robots) is 0."""
    A = ca.SX.zeros(lay.nv, lay.nv)
    if not lay.planar:
        w = v[3:6]
        A[3:6, 3:6] = -0.5 * ca.vertcat(ca.horzcat(0, -w[2], w[1]), ca.horzcat(w[2], 0, -w[0]),
                                        ca.horzcat(-w[1], w[0], 0))
    return A


def _stack(*mats) -> ca.SX:
    """One column vector of the matrices' column-major entries (one output -> batch calls)."""
    return ca.vertcat(*[ca.vec(ca.densify(m)) for m in mats])


def derive_derivatives(symbolic: dict, lay: Layout, n_end_effectors: int, prefix: str = "ff_",
                       names=None) -> dict:
    """The derivative entry points of one robot as CasADi Functions (name -> Function).

    Parameters
    ----------
    symbolic : the Functions of :func:`freeflyer.model.dynamics.derive_functions` (SX, p last)
    lay : the robot's :class:`~freeflyer.model.dynamics.Layout`
    n_end_effectors : number of end effectors (one ``end_effector_jdot_v_<e>`` each)
    names : the entry points to derive (default: all); each is derived on its own, so a
        robot that asks for one pays for that one only (:class:`freeflyer.Robot` compiles each into
        its own library on its first call)

    Returns
    -------
    dict of Functions, every one taking p last and returning ONE column vector (so the
    compiled library offers batch calls); the Python wrappers unpack the matrices, stored
    column-major in the order listed:

    * ``inverse_dynamics(q, v, a) -> u`` (nu,)
    * ``forward_dynamics_derivatives(q, v, u)``: ``da/dq`` (nv, nv, tangent), ``da/dv`` (nv, nv),
      ``da/du`` (nv, nu)
    * ``inverse_dynamics_derivatives(q, v, a)``: ``du/dq`` (nu, nv, tangent), ``du/dv``, ``du/da``
    * ``end_effector_jdot_v_<e>(q, v)``: ``J_dot v`` of :meth:`Robot.end_effector_jacobian` (6,),
      planar (3,): the end-effector acceleration at ``v_dot = 0``
    """
    nq, nv, nu, nt = lay.nq, lay.nv, lay.nu, lay.n_trans
    n_p = symbolic["forward_dynamics"].size1_in(3)
    q, v, u, a = ca.SX.sym("q", nq), ca.SX.sym("v", nv), ca.SX.sym("u", nu), ca.SX.sym("a", nv)
    p = ca.SX.sym("p", n_p)
    E = tangent_map(q, lay)
    def fn(name, ins, out):
        return ca.Function(prefix + name, [*ins, p], [ca.densify(out)], {"cse": True})

    def inverse_dynamics():
        H = symbolic["mass_matrix"](q, p)
        C = symbolic["nonlinear_terms"](q, v, p)
        J_Q = symbolic["actuator_jacobian"](q, p).T  # (nu, nv): the Function returns dQ/du = J_Q^T
        Qgen = H @ a + C
        T0t = J_Q[:nt, :nt]  # T0^T (planar: its 2x2 block, a rotation)
        A_off = J_Q[:nt, nt:]
        f_B = T0t @ Qgen[:nt]
        return ca.vertcat(f_B, Qgen[nt:] - A_off.T @ f_B)

    def forward_dynamics_derivatives():
        acc = symbolic["forward_dynamics"](q, v, u, p)
        return fn("forward_dynamics_derivatives", [q, v, u],
                  _stack(ca.jtimes(acc, q, E), ca.jacobian(acc, v), ca.jacobian(acc, u)))

    def inverse_dynamics_derivatives():
        u_id = inverse_dynamics()
        return fn("inverse_dynamics_derivatives", [q, v, a],
                  _stack(ca.jtimes(u_id, q, E), ca.jacobian(u_id, v), ca.jacobian(u_id, a)))

    def jdot_v(e):
        J = symbolic[f"ee_jacobian_{e}"](q, p)
        return fn(f"end_effector_jdot_v_{e}", [q, v], ca.jtimes(J @ v, q, symbolic["configuration_rate"](q, v, p)))

    builders = {"inverse_dynamics": lambda: fn("inverse_dynamics", [q, v, a], inverse_dynamics()),
                "forward_dynamics_derivatives": forward_dynamics_derivatives,
                "inverse_dynamics_derivatives": inverse_dynamics_derivatives,
                **{f"end_effector_jdot_v_{e}": functools.partial(jdot_v, e) for e in range(n_end_effectors)}}
    names = list(builders) if names is None else list(names)
    unknown = sorted(set(names) - set(builders))
    if unknown:
        raise ValueError(f"derive_derivatives: names must be among {list(builders)}, got {unknown}")
    return {name: builders[name]() for name in names}


def named_functions(symbolic: dict, lay: Layout, n_bodies: int, derivatives: dict | None = None) -> dict:
    """The library's CasADi Functions with named inputs and outputs, for building
    optimal-control problems (see :attr:`freeflyer.Robot.casadi_functions`).

    Each takes ``masses`` (n_bodies,) kg and ``inertias`` (6, n_bodies) kg m^2 -- per body
    (spacecraft first, then the links in joint order) the column ``(Ixx, Ixy, Ixz, Iyy, Iyz, Izz)``
    about the body CM in the body frame -- after its state inputs.
    """
    masses = ca.SX.sym("masses", n_bodies)
    inertias = ca.SX.sym("inertias", 6, n_bodies)
    p = ca.vertcat(*[ca.vertcat(masses[b], inertias[:, b]) for b in range(n_bodies)])
    assert p.shape[0] == PARAMS_PER_BODY * n_bodies
    nq, nv, nu = lay.nq, lay.nv, lay.nu
    q, v, u, a = ca.SX.sym("q", nq), ca.SX.sym("v", nv), ca.SX.sym("u", nu), ca.SX.sym("a", nv)
    x = ca.SX.sym("x", nq + nv)
    mp, mp_names = [masses, inertias], ["masses", "inertias"]

    def named(name, ins, in_names, outs, out_names):
        return ca.Function(name, [*ins, *mp], outs, [*in_names, *mp_names], out_names)

    s = symbolic
    out = {
        "forward_dynamics": named("forward_dynamics", [q, v, u], ["q", "v", "u"],
                                  [s["forward_dynamics"](q, v, u, p)], ["a"]),
        "mass_matrix": named("mass_matrix", [q], ["q"], [s["mass_matrix"](q, p)], ["H"]),
        "nonlinear_terms": named("nonlinear_terms", [q, v], ["q", "v"], [s["nonlinear_terms"](q, v, p)], ["C"]),
        "generalized_forces": named("generalized_forces", [q, u], ["q", "u"],
                                    [s["generalized_forces"](q, u, p)], ["Q"]),
        "configuration_rate": named("configuration_rate", [q, v], ["q", "v"],
                                    [s["configuration_rate"](q, v, p)], ["q_dot"]),
        "state_derivative": named("state_derivative", [x, u], ["x", "u"],
                                  [ca.vertcat(s["configuration_rate"](x[:nq], x[nq:], p),
                                              s["forward_dynamics"](x[:nq], x[nq:], u, p))], ["x_dot"]),
        "end_effector_poses": named("end_effector_poses", [q], ["q"], list(s["end_effector_poses"](q, p)),
                                    ["positions", "rotations"]),
        "momentum": named("momentum", [q, v], ["q", "v"], list(s["momentum"](q, v, p)), ["P", "L"]),
    }
    if derivatives is not None:
        out["inverse_dynamics"] = named("inverse_dynamics", [q, v, a], ["q", "v", "a"],
                                        [derivatives["inverse_dynamics"](q, v, a, p)], ["u"])
    return out


def fmu_derivative_functions(symbolic: dict, lay: Layout, n_bodies: int, n_end_effectors: int,
                             prefix: str = "ff_") -> dict:
    """The FMU's directional and adjoint derivatives, of ``z = (x_dot, y)`` with respect to
    ``(x, u)`` in raw coordinates (the quaternion's four components, as the FMU's continuous
    states q, v):

    ``y`` are the FMU's pose and momentum outputs in value-reference order: spacecraft CM
    position r0 (3), attitude T0 row-major (9), end-effector positions (3 each), P (3), L (3).
    (The state outputs q_*, v_* are x itself; the C wrapper takes their derivatives from the seed.)

    * ``fmu_jvp(x, u, dx, du, p) -> dz`` (nq+nv + ny,): ``dz = dz/dx dx + dz/du du``
    * ``fmu_vjp(x, u, wz, p) -> (wx (nq+nv,), wu (nu,))``: ``w^T dz/d(x, u)``
    """
    nq, nv, nu = lay.nq, lay.nv, lay.nu
    n_p = symbolic["forward_dynamics"].size1_in(3)
    x, u, p = ca.SX.sym("x", nq + nv), ca.SX.sym("u", nu), ca.SX.sym("p", n_p)
    q, v = x[:nq], x[nq:]
    xdot = ca.vertcat(symbolic["configuration_rate"](q, v, p), symbolic["forward_dynamics"](q, v, u, p))
    pos, rot = symbolic["body_poses"](q, p)
    T0_row_major = [rot[0, 3 * j + i] for i in range(3) for j in range(3)]
    ee_pos, _ = symbolic["end_effector_poses"](q, p)
    P, L = symbolic["momentum"](q, v, p)
    y = ca.vertcat(pos[0, :].T, *T0_row_major, *[ee_pos[e, :].T for e in range(n_end_effectors)], P, L)
    z = ca.vertcat(xdot, y)
    xu = ca.vertcat(x, u)
    dx, du, wz = ca.SX.sym("dx", nq + nv), ca.SX.sym("du", nu), ca.SX.sym("wz", z.shape[0])
    jvp = ca.jtimes(z, xu, ca.vertcat(dx, du))
    vjp = ca.jtimes(z, xu, wz, True)
    return {"fmu_jvp": ca.Function(prefix + "fmu_jvp", [x, u, dx, du, p], [ca.densify(jvp)], {"cse": True}),
            "fmu_vjp": ca.Function(prefix + "fmu_vjp", [x, u, wz, p],
                                   [ca.densify(vjp[:nq + nv]), ca.densify(vjp[nq + nv:])], {"cse": True})}
