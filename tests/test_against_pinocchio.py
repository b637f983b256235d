"""freeflyer against Pinocchio, an independent rigid-body engine (ABA, CRBA, RNEA-style
kinematics) fed with freeflyer's own URDF export.

Robots: both built-ins and two random ones (:mod:`random_robots`): a spatial robot with
three arms of 2, 3 and 4 links (oblique joint axes, twists, rotated mounts, full inertia
tensors) and a planar robot with two arms of 3 links.  Each quantity is compared at 20
random states and inputs from a generator seeded per robot; trajectories are integrated
for 2 s in both engines' own coordinates.

Every robot uses the default (compiled) backend; the random spatial robot's code (recursive
fast path, ~1 MB of C) compiles in seconds.  ``FF_PIN_RANDOM_BACKEND=casadi`` evaluates it
through CasADi's virtual machine instead (the same SX graph the C is generated from).
"""
from __future__ import annotations

import os
import sys
import zlib
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

pin = pytest.importorskip("pinocchio")

sys.path.insert(0, str(Path(__file__).resolve().parent))

import freeflyer  # noqa: E402
from freeflyer.model.simulate import simulate  # noqa: E402
from pinocchio_reference import PinocchioReference, quat_to_matrix, wrap_angle  # noqa: E402
from random_robots import random_robot_dict  # noqa: E402

N_SAMPLES = 20
T_FINAL = 2.0
RANDOM_SPATIAL_BACKEND = os.environ.get("FF_PIN_RANDOM_BACKEND", "auto")


def _builtin(name):
    return lambda: freeflyer.load_robot(name)


def _random_spatial():
    mapping = random_robot_dict(np.random.default_rng(20240611), n_arms=3, links_per_arm=(2, 3, 4))
    return freeflyer.load_robot(mapping, source="random", backend=RANDOM_SPATIAL_BACKEND)


def _random_planar():
    mapping = random_robot_dict(np.random.default_rng(20240612), n_arms=2, links_per_arm=3, planar=True)
    return freeflyer.load_robot(mapping, source="random")


CASES = {   # every built-in robot (conf/robot/*.yaml), then two random ones
    **{name: _builtin(name) for name in freeflyer.builtin_robot_names()},
    "random_spatial_3arm_234": _random_spatial,
    "random_planar_2arm_33": _random_planar,
}


class Case:
    def __init__(self, name, robot):
        self.name = name
        self.robot = robot
        self.ref = PinocchioReference(robot)
        rng = np.random.default_rng(zlib.crc32(name.encode()))
        self.samples = []
        for _ in range(N_SAMPLES):
            q, v = robot.random_state(rng)
            u = rng.uniform(-1.0, 1.0, robot.nu) * robot.actuator_limits
            self.samples.append((q, v, u))
        self.rng = rng


@pytest.fixture(scope="module", params=list(CASES))
def case(request) -> Case:
    return Case(request.param, CASES[request.param]())


def _rel(err, scale):
    return err / max(scale, 1e-300)


# ------------------------------------------------------------------------ adapter
def test_adapter_state_map_round_trips(case):
    """The adapter itself: ours -> Pinocchio -> ours is the identity (CM, attitude, angles)."""
    robot, ref = case.robot, case.ref
    for q, v, _ in case.samples:
        q2, v2 = ref.to_ours(*ref.to_pinocchio(q, v))
        dq = q2 - q
        k = 2 if robot.planar else 7  # angles start here
        dq[k:] = wrap_angle(dq[k:])
        # 1e-12: a few roundings of O(1) positions, angles and rates.
        assert np.abs(dq).max() <= 1e-12, (q, dq)
        assert np.abs(v2 - v).max() <= 1e-12 * max(1.0, np.abs(v).max()), (v, v2 - v)


# ---------------------------------------------------------------- (a) dynamics
def test_forward_dynamics_matches_aba(case):
    robot, ref = case.robot, case.ref
    worst = 0.0
    for q, v, u in case.samples:
        ours = robot.forward_dynamics(q, v, u)
        theirs = ref.forward_dynamics(q, v, u)
        rel = _rel(np.abs(ours - theirs).max(), np.abs(theirs).max())
        worst = max(worst, rel)
        # 1e-9 relative to the largest acceleration component: two different O(n) / O(n^3)
        # algorithms in double precision agree to ~1e-14; the margin covers ill-conditioned
        # random mass matrices (light distal links on a 500 kg spacecraft).
        assert rel <= 1e-9, (case.name, q, v, u, ours, theirs)
    print(f"{case.name}: worst relative acceleration difference {worst:.1e}")


def test_forward_dynamics_thrusters_only_at_rest(case):
    """v = 0, only spacecraft force and torque: isolates J_Q of Eq. (14) from C."""
    robot, ref = case.robot, case.ref
    n_base = 3 if robot.planar else 6
    for q, _, u in case.samples[:5]:
        u_b = np.zeros(robot.nu)
        u_b[:n_base] = u[:n_base]
        v0 = np.zeros(robot.nv)
        ours = robot.forward_dynamics(q, v0, u_b)
        theirs = ref.forward_dynamics(q, v0, u_b)
        # 1e-9 relative: as above.
        assert np.abs(ours - theirs).max() <= 1e-9 * np.abs(theirs).max(), (case.name, q, ours, theirs)


# -------------------------------------------------------------- (b) mass matrix
def test_kinetic_energy_matches(case):
    """0.5 v^T H v (ours) == pin.computeKineticEnergy at the mapped state."""
    robot, ref = case.robot, case.ref
    for q, v, _ in case.samples:
        T_H = 0.5 * v @ robot.mass_matrix(q) @ v
        T_pin = ref.kinetic_energy(q, v)
        # 1e-12 relative: a positive sum of O(n^2) products, no cancellation.
        assert abs(T_H - T_pin) <= 1e-12 * T_pin, (case.name, q, v, T_H, T_pin)
        assert abs(robot.kinetic_energy(q, v) - T_pin) <= 1e-12 * T_pin, (case.name, q, v)


def test_mass_matrix_is_pinocchio_metric_pulled_back(case):
    """H == A^T M_pin A with v_pin = A(q) v: the same kinetic-energy metric in both charts."""
    robot, ref = case.robot, case.ref
    for q, _, _ in case.samples:
        H = robot.mass_matrix(q)
        H_pin = ref.mass_matrix_ours(q)
        # 1e-12 relative to the largest entry (the total mass): entry-wise sums of products.
        assert np.abs(H - H_pin).max() <= 1e-12 * np.abs(H_pin).max(), (case.name, q, np.abs(H - H_pin).max())
        # Symmetry to round-off (1e-14: the generated code is symmetric by construction).
        assert np.abs(H - H.T).max() <= 1e-14 * np.abs(H).max()


# --------------------------------------------------------------------- (c) poses
def test_body_and_end_effector_poses_match_frames(case):
    robot, ref = case.robot, case.ref
    for q, _, _ in case.samples:
        ours = {**robot.body_poses(q), **robot.end_effector_poses(q)}
        theirs = ref.frame_poses(q)
        assert set(ours) == set(theirs)
        for name, (p_pin, R_pin) in theirs.items():
            p, R = ours[name]
            # 1e-12 m on positions of O(1-10) m (chains of up to 4 links of <= 1.5 m plus a
            # mount offset plus |r_cm| ~ 1): a few roundings per link.
            assert np.abs(p - p_pin).max() <= 1e-12 * max(1.0, np.abs(p_pin).max()), (case.name, name, q, p, p_pin)
            # 1e-12 on rotation entries (|.| <= 1): products of up to 10 rotations.
            assert np.abs(R - R_pin).max() <= 1e-12, (case.name, name, q, R, R_pin)


# ------------------------------------------------------------------ (d) momentum
def test_momentum_matches_centroidal_momentum(case):
    """Linear and angular momentum about the system CM, inertial (world-aligned)."""
    robot, ref = case.robot, case.ref
    for q, v, _ in case.samples:
        p, L = robot.momentum(q, v)
        p_pin, L_pin = ref.centroidal_momentum(q, v)
        # 1e-12 relative to the momentum's magnitude: sums of m r x v and I omega.
        # 1e-11 for the angular part: it is computed about the CM, i.e. it cancels the
        # moment of the linear momentum about the origin (|r| |p| can exceed |L|).
        assert np.abs(p - p_pin).max() <= 1e-12 * max(np.abs(p_pin).max(), 1e-12), (case.name, q, v, p, p_pin)
        assert np.abs(L - L_pin).max() <= 1e-11 * max(np.abs(L_pin).max(), 1e-12), (case.name, q, v, L, L_pin)


# -------------------------------------------------------------- (e) trajectories
def _input_function(robot, rng):
    """u(t): sinusoids on every actuator (thrusters and joints), half the limits."""
    amp = 0.5 * robot.actuator_limits * rng.uniform(0.5, 1.0, robot.nu)
    omega = rng.uniform(0.5, 4.0, robot.nu)
    phase = rng.uniform(0.0, 2 * np.pi, robot.nu)
    return lambda t: amp * np.sin(omega * t + phase)


def test_trajectories_match(case):
    robot, ref = case.robot, case.ref
    rng = np.random.default_rng(zlib.crc32(b"trajectory " + case.name.encode()))
    q0, v0 = robot.random_state(rng, scale=0.5)
    u_of = _input_function(robot, rng)
    t_eval = np.linspace(0.0, T_FINAL, 21)
    ours = simulate(robot, q0, v0, T_FINAL, inputs=lambda t, x: u_of(t), t_eval=t_eval,
                    rtol=1e-12, atol=1e-12, method="DOP853")

    q_pin0, v_pin0 = ref.to_pinocchio(q0, v0)
    sol = solve_ivp(lambda t, x: ref.state_derivative_pin(x, u_of(t)), (0.0, T_FINAL),
                    np.concatenate([q_pin0, v_pin0]), method="DOP853", t_eval=t_eval, rtol=1e-12, atol=1e-12)
    assert sol.success, sol.message

    worst = {"theta": 0.0, "r_cm": 0.0, "attitude": 0.0, "v": 0.0}
    nt = 2 if robot.planar else 3
    for k, t in enumerate(t_eval):
        x_pin = sol.y[:, k]
        q_ref, v_ref = ref.to_ours(x_pin[:ref.nq], x_pin[ref.nq:])
        q = ours.q[k]
        if robot.planar:
            d_theta = wrap_angle(q[3:] - q_ref[3:])
            d_att = abs(wrap_angle(q[2] - q_ref[2]))
            R, R_ref = None, None
        else:
            d_theta = wrap_angle(q[7:] - q_ref[7:])
            R = quat_to_matrix(q[3:7])
            R_ref = quat_to_matrix(q_ref[3:7])
            d_att = np.abs(R - R_ref).max()
        d_r = np.abs(q[:nt] - q_ref[:nt]).max()
        d_v = np.abs(ours.v[k] - v_ref).max()
        worst["theta"] = max(worst["theta"], np.abs(d_theta).max())
        worst["r_cm"] = max(worst["r_cm"], d_r)
        worst["attitude"] = max(worst["attitude"], d_att)
        worst["v"] = max(worst["v"], d_v)
        # 1e-9 (rad, m, rotation-matrix entries) after 2 s: both integrations run at
        # rtol = atol = 1e-12 in different coordinates (ours: CM + quaternion + angles;
        # Pinocchio: spacecraft origin + quaternion + (cos, sin)), so their global errors
        # are independent, ~1e-11 each over 2 s of O(1) motion.
        assert np.abs(d_theta).max() <= 1e-9, (case.name, t, d_theta)
        assert d_r <= 1e-9, (case.name, t, q[:nt], q_ref[:nt])
        assert d_att <= 1e-9, (case.name, t, R, R_ref)
        # Velocities: 1e-8 (rates of O(1) rad/s and m/s; one derivative further from the
        # integrated quantity than the positions).
        assert d_v <= 1e-8, (case.name, t, ours.v[k], v_ref)
    print(f"{case.name}: trajectory worst differences " + ", ".join(f"{k} {v:.1e}" for k, v in worst.items()))


# ------------------------------------------------- mass properties as code inputs
def test_changed_mass_properties_match(case):
    """``Robot.with_mass_properties`` (same compiled geometry, new masses and inertias)
    against a Pinocchio model built from the scaled description's own URDF."""
    robot = case.robot
    rng = np.random.default_rng(zlib.crc32(b"masses " + case.name.encode()))
    n_bodies = 1 + robot.description.n_joints
    desc = robot.description.scaled(rng.uniform(0.5, 2.0, n_bodies), rng.uniform(0.5, 2.0, n_bodies))
    other = robot.with_mass_properties(desc)
    ref = PinocchioReference(other)
    for q, v, u in case.samples[:5]:
        ours = other.forward_dynamics(q, v, u)
        theirs = ref.forward_dynamics(q, v, u)
        # 1e-9 relative: as in test_forward_dynamics_matches_aba.
        assert np.abs(ours - theirs).max() <= 1e-9 * np.abs(theirs).max(), (case.name, q, v, u, ours, theirs)
        T_pin = ref.kinetic_energy(q, v)
        # 1e-12 relative: as in test_kinetic_energy_matches.
        assert abs(other.kinetic_energy(q, v) - T_pin) <= 1e-12 * T_pin
        p, L = other.momentum(q, v)
        p_pin, L_pin = ref.centroidal_momentum(q, v)
        # 1e-11 relative: as in test_momentum_matches_centroidal_momentum.
        assert np.abs(L - L_pin).max() <= 1e-11 * np.abs(L_pin).max()
        assert np.abs(p - p_pin).max() <= 1e-12 * np.abs(p_pin).max()
    # The original robot is untouched (its parameters are bound separately).
    q, v, u = case.samples[0]
    assert np.abs(robot.forward_dynamics(q, v, u) - case.ref.forward_dynamics(q, v, u)).max() <= \
        1e-9 * np.abs(case.ref.forward_dynamics(q, v, u)).max()
