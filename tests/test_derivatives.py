"""Inverse dynamics and the exact derivatives (freeflyer.model.derivatives) against finite
differences of our own dynamics, against physics, and against Pinocchio's ABA / RNEA derivatives
on the exported URDF.

Pinocchio's coordinates differ from ours (tests/pinocchio_reference.py): its base is the
spacecraft frame origin with a body-frame linear velocity, ours the system CM with an inertial
velocity.  At fixed q the velocity map ``v_pin = A(q) v`` is linear and our accelerations are
``a = P(q) a_pin + b(q, v_pin)`` (CM acceleration from ``pin.centerOfMass``, P linear in a_pin, b
quadratic in v_pin), and the actuators enter linearly (``tau_pin = S u``).  So Pinocchio's
analytic ``ddq/dv``, ``ddq/dtau = M^-1`` and ``dtau/dv``, ``dtau/da = M`` map exactly through
A, P, S and the exact (central-difference of a quadratic) ``db/dv``; ``da/dq`` involves the
nonlinear map q -> q_pin, so there we compare against central differences of Pinocchio-evaluated
dynamics in our coordinates.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import freeflyer

sys.path.insert(0, str(Path(__file__).resolve().parent))
from random_robots import random_robot_dict  # noqa: E402

N_STATES = 4
# 1e-6 relative: central differences at h = 1e-6 have truncation ~h^2 and rounding ~eps/h = 2e-10
# on O(1) quantities; the analytic derivatives must match to far better than the 1e-6 asked.
REL = 1e-6
H_FD = 1e-6


@pytest.fixture(scope="module")
def random_spatial():
    """The random spatial robot of test_against_pinocchio (same seed: its model library is cached)."""
    mapping = random_robot_dict(np.random.default_rng(20240611), n_arms=3, links_per_arm=(2, 3, 4))
    return freeflyer.load_robot(mapping, source="random")


@pytest.fixture(params=["pm_planar_3arm", "uy_3dof", "random"])
def robot(request, pm_robot, uy_robot, random_spatial):
    return {"pm_planar_3arm": pm_robot, "uy_3dof": uy_robot, "random": random_spatial}[request.param]


def _states(robot, seed=7):
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(N_STATES):
        q, v = robot.random_state(rng)
        u = rng.uniform(-1.0, 1.0, robot.nu) * robot.actuator_limits
        out.append((q, v, u))
    return out


def _close(analytic, reference, rel=REL):
    scale = max(np.abs(reference).max(), 1e-12)
    err = np.abs(analytic - reference).max() / scale
    assert err <= rel, f"relative error {err:.2e} > {rel:.0e}"


def _fd(fun, x, n, plus, h=H_FD):
    """Central differences of fun along the n tangent directions of x (plus(x, dx))."""
    cols = []
    for e in np.eye(n):
        cols.append((fun(plus(x, h * e)) - fun(plus(x, -h * e))) / (2 * h))
    return np.column_stack(cols)


# ------------------------------------------------------------------ inverse dynamics
def test_inverse_dynamics_inverts_forward_dynamics(robot):
    for q, v, u in _states(robot):
        a = robot.forward_dynamics(q, v, u)
        _close(robot.inverse_dynamics(q, v, a), u, 1e-10)
        a_target = np.random.default_rng(3).normal(size=robot.nv)
        _close(robot.forward_dynamics(q, v, robot.inverse_dynamics(q, v, a_target)), a_target, 1e-10)


def test_inverse_dynamics_is_mass_matrix_and_velocity_terms(robot):
    """J_Q^T u = H a + C (P&M Eq. 10, 14): the generalized forces of the computed actuators."""
    for q, v, _ in _states(robot):
        a = np.random.default_rng(5).normal(size=robot.nv)
        u = robot.inverse_dynamics(q, v, a)
        _close(robot.generalized_forces(q, u), robot.mass_matrix(q) @ a + robot.nonlinear_terms(q, v), 1e-10)


def test_batch_forms_equal_single_calls(robot):
    states = _states(robot)
    Q = np.array([s[0] for s in states])
    V = np.array([s[1] for s in states])
    U = np.array([s[2] for s in states])
    A = robot.forward_dynamics_batch(Q, V, U)
    np.testing.assert_allclose(robot.inverse_dynamics_batch(Q, V, A), U, rtol=0, atol=1e-9 * np.abs(U).max())
    batch = robot.forward_dynamics_derivatives_batch(Q, V, U)
    ibatch = robot.inverse_dynamics_derivatives_batch(Q, V, A)
    for k, (q, v, u) in enumerate(states):
        for got, want in zip(batch, robot.forward_dynamics_derivatives(q, v, u)):
            np.testing.assert_array_equal(got[k], want)
        for got, want in zip(ibatch, robot.inverse_dynamics_derivatives(q, v, A[k])):
            np.testing.assert_array_equal(got[k], want)
    with pytest.raises(ValueError, match="U must have shape"):
        robot.forward_dynamics_derivatives_batch(Q, V, U[:, :-1])


# ------------------------------------------------------------ finite differences
def test_forward_dynamics_derivatives_match_finite_differences(robot):
    nv = robot.nv
    for q, v, u in _states(robot):
        da_dq, da_dv, da_du = robot.forward_dynamics_derivatives(q, v, u)
        _close(da_dq, _fd(lambda qq: robot.forward_dynamics(qq, v, u), q, nv, robot.integrate_configuration))
        _close(da_dv, _fd(lambda vv: robot.forward_dynamics(q, vv, u), v, nv, np.add))
        _close(da_du, _fd(lambda uu: robot.forward_dynamics(q, v, uu), u, robot.nu, np.add))


def test_inverse_dynamics_derivatives_match_finite_differences(robot):
    nv = robot.nv
    rng = np.random.default_rng(11)
    for q, v, _ in _states(robot):
        a = rng.normal(size=nv)
        du_dq, du_dv, du_da = robot.inverse_dynamics_derivatives(q, v, a)
        _close(du_dq, _fd(lambda qq: robot.inverse_dynamics(qq, v, a), q, nv, robot.integrate_configuration))
        _close(du_dv, _fd(lambda vv: robot.inverse_dynamics(q, vv, a), v, nv, np.add))
        _close(du_da, _fd(lambda aa: robot.inverse_dynamics(q, v, aa), a, nv, np.add))
        # the two are inverse to each other: du/da = (da/du)^-1 at u = ID(q, v, a)
        _, _, da_du = robot.forward_dynamics_derivatives(q, v, robot.inverse_dynamics(q, v, a))
        _close(du_da @ da_du, np.eye(nv), 1e-9)


def test_at_rest_without_actuation_no_configuration_changes_the_accelerations(robot):
    """A free-flyer at rest with u = 0 stays at rest wherever it is: da/dq = 0, and
    da/du = H^-1 J_Q^T (P&M Eq. 10, 14)."""
    for q, _, _ in _states(robot):
        zero = np.zeros(robot.nv)
        da_dq, _, da_du = robot.forward_dynamics_derivatives(q, zero, np.zeros(robot.nu))
        assert np.abs(da_dq).max() <= 1e-10 * max(1.0, np.abs(da_du).max())
        _close(da_du, np.linalg.solve(robot.mass_matrix(q), robot.actuator_jacobian(q).T), 1e-10)


def test_tangent_chart_round_trips(robot):
    rng = np.random.default_rng(2)
    for q, _, _ in _states(robot):
        dq = 0.5 * rng.normal(size=robot.nv)
        q1 = robot.integrate_configuration(q, dq)
        _close(robot.difference_configuration(q, q1), dq, 1e-12)
        if not robot.planar:
            assert abs(np.linalg.norm(q1[3:7]) - 1.0) <= 1e-14
            # a small step along v follows the model's own quaternion kinematics (P&M Eq. 9)
            v = rng.normal(size=robot.nv)
            h = 1e-6
            rate = (robot.integrate_configuration(q, h * v) - robot.integrate_configuration(q, -h * v)) / (2 * h)
            _close(rate, robot.configuration_rate(q, v), 1e-8)


def _chart_rate(robot, x_bar, x):
    """d/dt of x's chart coordinates centred at x_bar, under the model's own dynamics (5-point
    stencils in t, h = 1e-3: truncation ~h^4)."""
    nq, nv = robot.nq, robot.nv
    q, v = x[:nq], x[nq:]
    a = robot.forward_dynamics(q, v, _chart_rate.u)
    h = 1e-3

    def chart(t):
        return robot.difference_configuration(x_bar[:nq], robot.integrate_configuration(q, t * v))

    dq_dot = (-chart(2 * h) + 8 * chart(h) - 8 * chart(-h) + chart(-2 * h)) / (12 * h)
    return np.concatenate([dq_dot, a])


def test_linearize_matches_finite_differences_in_the_tangent_chart(robot):
    nq, nv = robot.nq, robot.nv
    for q, v, u in _states(robot)[:2]:
        x = np.concatenate([q, v])
        A, B = robot.linearize(x, u)
        assert A.shape == (2 * nv, 2 * nv) and B.shape == (2 * nv, robot.nu)
        _chart_rate.u = u

        def plus(xx, dx):
            return np.concatenate([robot.integrate_configuration(xx[:nq], dx[:nv]), xx[nq:] + dx[nv:]])

        h = 1e-3
        cols = []
        for e in np.eye(2 * nv):
            f = [_chart_rate(robot, x, plus(x, s * h * e)) for s in (2, 1, -1, -2)]
            cols.append((-f[0] + 8 * f[1] - 8 * f[2] + f[3]) / (12 * h))
        _close(A, np.column_stack(cols), 1e-6)
        _, _, da_du = robot.forward_dynamics_derivatives(q, v, u)
        np.testing.assert_array_equal(B[nv:], da_du)
        assert not B[:nv].any()


def test_end_effector_jdot_v_is_the_acceleration_at_zero_v_dot(robot):
    """J a + J_dot v is the end effector's acceleration along the motion (P&M Eq. 12)."""
    for q, v, u in _states(robot)[:2]:
        a = robot.forward_dynamics(q, v, u)
        h = 1e-5
        for ee in robot.end_effector_names:
            def twist(t):
                qt = robot.integrate_configuration(q, t * v)
                return robot.end_effector_jacobian(qt, ee) @ (v + t * a)
            acc = (twist(h) - twist(-h)) / (2 * h)
            _close(robot.end_effector_jacobian(q, ee) @ a + robot.end_effector_jdot_v(q, v, ee), acc, 1e-6)


def test_named_casadi_functions_are_the_compiled_dynamics(builtin_robot):
    """(The built-ins only: the named Functions need the symbolic derivation, which a
    cached compiled robot otherwise skips.)"""
    import casadi as ca

    robot = builtin_robot

    fns = robot.casadi_functions
    fd = fns["forward_dynamics"]
    assert fd.name_in() == ["q", "v", "u", "masses", "inertias"] and fd.name_out() == ["a"]
    assert fns["inverse_dynamics"].name_in()[:3] == ["q", "v", "a"]
    masses, inertias = robot.mass_property_inputs()
    assert masses.shape == (1 + len(robot.joint_names),) and inertias.shape == (6, masses.size)
    for q, v, u in _states(robot)[:2]:
        a = np.asarray(fd(q=q, v=v, u=u, masses=masses, inertias=inertias)["a"]).ravel()
        _close(a, robot.forward_dynamics(q, v, u), 1e-12)
        uu = np.asarray(fns["inverse_dynamics"](q, v, a, masses, inertias)).ravel()
        _close(uu, u, 1e-10)
        # a heavier spacecraft through the masses input changes the CM acceleration as 1/M
        heavier = masses.copy()
        heavier[0] += robot.total_mass
        a2 = np.asarray(fd(q, v, u, heavier, inertias)).ravel()
        nt = 2 if robot.planar else 3
        _close(a2[:nt] * 2, a[:nt], 1e-12)
    # exact derivatives of the named function equal the compiled ones
    qs, vs, us = ca.SX.sym("q", robot.nq), ca.SX.sym("v", robot.nv), ca.SX.sym("u", robot.nu)
    jac = ca.Function("j", [qs, vs, us], [ca.jacobian(fd(qs, vs, us, masses, inertias), vs)])
    q, v, u = _states(robot)[0]
    _close(np.asarray(jac(q, v, u)), robot.forward_dynamics_derivatives(q, v, u)[1], 1e-12)


def test_perturbed_mass_model_has_its_own_derivatives(pm_robot):
    """with_mass_properties rebinds the derivative entry points too."""
    import dataclasses

    d = pm_robot.description
    heavy = dataclasses.replace(d, spacecraft=dataclasses.replace(d.spacecraft, mass=2 * d.spacecraft.mass))
    other = pm_robot.with_mass_properties(heavy)
    q, v, u = _states(pm_robot)[0]
    for rob in (pm_robot, other):
        a = rob.forward_dynamics(q, v, u)
        _close(rob.inverse_dynamics(q, v, a), u, 1e-10)
    assert not np.allclose(pm_robot.forward_dynamics_derivatives(q, v, u)[2],
                           other.forward_dynamics_derivatives(q, v, u)[2])


# ------------------------------------------------------------------------ Pinocchio
pin = None


@pytest.fixture(scope="module")
def pinocchio():
    global pin
    pin = pytest.importorskip("pinocchio")
    from pinocchio_reference import PinocchioReference

    return PinocchioReference


class _Maps:
    """A (velocity map), P, b(v_pin) and S of the module docstring at one configuration."""

    def __init__(self, ref, q):
        self.ref = ref
        robot = ref.robot
        self.q_pin, _ = ref.to_pinocchio(q, np.zeros(robot.nv))
        self.A = ref.velocity_map(q)
        n = ref.nv
        self.P = np.column_stack([self.ours(np.zeros(n), e) - self.ours(np.zeros(n), np.zeros(n)) for e in np.eye(n)])
        cols = []
        for e in np.eye(robot.nu):
            tau, fext = ref.inputs_to_pinocchio(e)
            col = tau.copy()
            col[:3] += fext[1].linear
            col[3:6] += fext[1].angular
            cols.append(col)
        self.S = np.column_stack(cols)

    def ours(self, v_pin, a_pin):
        """Our accelerations from Pinocchio's (CM acceleration by pin.centerOfMass)."""
        ref = self.ref
        pin.centerOfMass(ref.model, ref.data, self.q_pin, v_pin, a_pin)
        acom = ref.data.acom[0]
        if ref.planar:
            return np.concatenate([acom[:2], [a_pin[5]], a_pin[ref.idx_v]])
        return np.concatenate([acom, a_pin[3:6], a_pin[ref.idx_v]])

    def db_dv(self, v_pin):
        """d b / d v_pin: b is quadratic in v_pin, so central differences are exact."""
        z = np.zeros(self.ref.nv)
        return np.column_stack([(self.ours(v_pin + e, z) - self.ours(v_pin - e, z)) / 2 for e in np.eye(self.ref.nv)])


@pytest.fixture(params=["pm_planar_3arm", "uy_3dof", "random"])
def pin_case(request, pinocchio, pm_robot, uy_robot, random_spatial):
    robot = {"pm_planar_3arm": pm_robot, "uy_3dof": uy_robot, "random": random_spatial}[request.param]
    return robot, pinocchio(robot)


def test_forward_dynamics_derivatives_match_pinocchio_aba_derivatives(pin_case):
    robot, ref = pin_case
    for q, v, u in _states(robot, seed=21)[:3]:
        maps = _Maps(ref, q)
        _, v_pin = ref.to_pinocchio(q, v)
        tau, fext = ref.inputs_to_pinocchio(u)
        _, ddq_dv, Minv = pin.computeABADerivatives(ref.model, ref.data, maps.q_pin, v_pin, tau, fext)
        Minv = np.triu(Minv) + np.triu(Minv, 1).T
        da_dq, da_dv, da_du = robot.forward_dynamics_derivatives(q, v, u)
        _close(da_du, maps.P @ Minv @ maps.S, 1e-9)
        _close(da_dv, maps.P @ ddq_dv @ maps.A + maps.db_dv(v_pin) @ maps.A, 1e-9)
        ref_dq = _fd(lambda qq: ref.forward_dynamics(qq, v, u), q, robot.nv, robot.integrate_configuration)
        _close(da_dq, ref_dq, REL)


def test_inverse_dynamics_derivatives_match_pinocchio_rnea_derivatives(pin_case):
    """Spatial robots (nv_pin = nv, so P and S are invertible): u = S^-1 RNEA(q_pin, v_pin,
    P^-1 (a - b)); planar robots: through the ABA derivatives, du/dx = -(da/du)^-1 da/dx."""
    robot, ref = pin_case
    rng = np.random.default_rng(4)
    for q, v, _ in _states(robot, seed=22)[:3]:
        a = rng.normal(size=robot.nv)
        maps = _Maps(ref, q)
        _, v_pin = ref.to_pinocchio(q, v)
        du_dq, du_dv, du_da = robot.inverse_dynamics_derivatives(q, v, a)
        if robot.planar:
            u = robot.inverse_dynamics(q, v, a)
            tau, fext = ref.inputs_to_pinocchio(u)
            _, ddq_dv, Minv = pin.computeABADerivatives(ref.model, ref.data, maps.q_pin, v_pin, tau, fext)
            Minv = np.triu(Minv) + np.triu(Minv, 1).T
            da_du = maps.P @ Minv @ maps.S
            da_dv = maps.P @ ddq_dv @ maps.A + maps.db_dv(v_pin) @ maps.A
            _close(du_da, np.linalg.inv(da_du), 1e-9)
            _close(du_dv, -np.linalg.solve(da_du, da_dv), 1e-9)
            continue
        a_pin = np.linalg.solve(maps.P, a - maps.ours(v_pin, np.zeros(ref.nv)))
        _, dtau_dv, M = pin.computeRNEADerivatives(ref.model, ref.data, maps.q_pin, v_pin, a_pin)
        M = np.triu(M) + np.triu(M, 1).T
        S_inv = np.linalg.inv(maps.S)
        P_inv = np.linalg.inv(maps.P)
        _close(du_da, S_inv @ M @ P_inv, 1e-9)
        da_pin_dv = -P_inv @ maps.db_dv(v_pin) @ maps.A
        _close(du_dv, S_inv @ (dtau_dv @ maps.A + M @ da_pin_dv), 1e-9)
        # and the Pinocchio-evaluated inverse dynamics in our coordinates, differentiated on the manifold
        def id_pin(qq):
            m = _Maps(ref, qq)
            _, vp = ref.to_pinocchio(qq, v)
            ap = np.linalg.solve(m.P, a - m.ours(vp, np.zeros(ref.nv)))
            return S_inv @ pin.rnea(ref.model, ref.data, m.q_pin, vp, ap)
        _close(du_dq, _fd(id_pin, q, robot.nv, robot.integrate_configuration), REL)
