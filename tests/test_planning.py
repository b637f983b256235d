"""Chase and capture planning, P&M §IV.1 Eq. (40)-(43), and the quintic segment.

Expected values come from kinematics written out here (constant-acceleration
integration, the drifting object's own motion, Craig's boundary conditions
solved as a linear system), never from the planner's own output.
"""
import re

import numpy as np
import pytest

from freeflyer.planning.chase import (
    ParabolicProfile,
    PlanningError,
    QuinticSegment,
    chase_final_state,
    first_time_in_reach,
    plan_chase,
    plan_parabolic,
)


def _final_state(x0, v0, t1, t2, tf, acc1, acc3):
    """Forward integration of accelerate (acc1) / coast / accelerate (acc3) segments."""
    x1 = x0 + v0 * t1 + 0.5 * acc1 * t1**2
    vc = v0 + acc1 * t1
    x2 = x1 + vc * (t2 - t1)
    d = tf - t2
    return x2 + vc * d + 0.5 * acc3 * d**2, vc + acc3 * d


def _random_feasible_cases(rng, n):
    """(x0, v0, xf, vf, tf, A1, A2, s, t1, t2) built forward from known switch times."""
    cases = []
    while len(cases) < n:
        x0, v0 = rng.normal(0, 2), rng.normal(0, 0.2)
        tf = rng.uniform(2, 30)
        A1 = rng.uniform(0.01, 1.0)
        A2 = A1 * rng.uniform(0.1, 1.0)
        s = rng.choice([-1.0, 1.0])
        t1, t2 = np.sort(rng.uniform(0, tf, 2))
        # the deceleration must not reverse past the final velocity: vc >= vf in the s-direction
        xf, vf = _final_state(x0, v0, t1, t2, tf, s * A1, -s * A2)
        if np.sign(xf - x0 - v0 * tf) != s:  # planner picks the direction from this sign
            continue
        cases.append((x0, v0, xf, vf, tf, A1, A2, s, t1, t2))
    return cases


# ---------------------------------------------------------------- parabolic


def test_parabolic_hits_final_state_and_recovers_switch_times(rng):
    for x0, v0, xf, vf, tf, A1, A2, s, t1, t2 in _random_feasible_cases(rng, 200):
        prof = plan_parabolic(x0, v0, xf, vf, tf, A1, A2)
        pos, vel, acc = prof.evaluate(tf)
        # 1e-12: the last segment is written backwards from (xf, vf)
        assert abs(pos - xf) <= 1e-12 * max(1.0, abs(xf))
        assert abs(vel - vf) <= 1e-12 * max(1.0, abs(vf))
        p0, w0, _ = prof.evaluate(0.0)
        assert p0 == x0 and w0 == v0
        assert prof.a1 == s * A1 and prof.a2 == s * A2
        # the feasible set holds one root only (vertex of Eq. 42b sits at t1 = t2);
        # 1e-7 * tf: root rounding grows like sqrt(eps) near a double root
        assert abs(prof.t1 - t1) <= 1e-7 * tf
        assert abs(prof.t2 - t2) <= 1e-7 * tf


def test_parabolic_continuous_at_switches_and_bounded_acceleration(rng):
    h = 1e-7
    for x0, v0, xf, vf, tf, A1, A2, s, _t1, _t2 in _random_feasible_cases(rng, 50):
        prof = plan_parabolic(x0, v0, xf, vf, tf, A1, A2)
        vmax = max(abs(v0), abs(vf), abs(prof.v_coast))
        for tb in (prof.t1, prof.t2, tf):
            (pm, pp), (vm, vp), _ = prof.evaluate(np.array([tb - h, tb + h]))
            # a jump would show as a gap larger than what |v| or |a| can cover in 2h
            assert abs(pp - pm) <= vmax * 2 * h + 1e-11 * max(1.0, abs(xf))
            assert abs(vp - vm) <= max(A1, A2) * 2 * h + 1e-12
        t = np.linspace(-1.0, tf + 5.0, 4001)
        pos, vel, acc = prof.evaluate(t)
        assert np.all(np.isfinite(pos)) and np.all(np.isfinite(vel))
        assert np.all((acc == s * A1) | (acc == 0.0) | (acc == -s * A2))
        assert np.abs(acc).max() <= max(A1, A2)
        assert np.all(acc[(t > 0) & (t < prof.t1)] == s * A1)
        assert np.all(acc[(t > prof.t2) & (t < tf)] == -s * A2)
        # hold the final velocity after tf
        after = t > tf
        np.testing.assert_allclose(vel[after], vf, rtol=0, atol=1e-15)
        np.testing.assert_allclose(pos[after], xf + vf * (t[after] - tf), rtol=0, atol=1e-12 * max(1, abs(xf)))
        # velocity is the derivative of position, acceleration that of velocity
        tm = np.linspace(0.0, tf, 301)[1:-1]
        tm = tm[np.min(np.abs(tm[:, None] - np.array([prof.t1, prof.t2])), axis=1) > 1e-3]
        dt = 1e-5
        (pa, va, _), (pb, vb, _), (_, vm_, am) = prof.evaluate(tm - dt), prof.evaluate(tm + dt), prof.evaluate(tm)
        # 1e-8: central difference of a piecewise quadratic is exact up to rounding/(2 dt)
        np.testing.assert_allclose((pb - pa) / (2 * dt), vm_, rtol=0, atol=1e-8 * max(1, abs(xf)))
        np.testing.assert_allclose((vb - va) / (2 * dt), am, rtol=0, atol=1e-8)


def _brute_force_t1(x0, v0, xf, vf, tf, acc1, acc3, n=400001):
    """All feasible t1 on a fine grid, with t2 from the velocity balance; root of x(tf) - xf."""
    t1 = np.linspace(0.0, tf, n)
    t2 = tf - (vf - v0 - acc1 * t1) / acc3  # vf = v0 + acc1 t1 + acc3 (tf - t2)
    ok = (t2 >= t1) & (t2 <= tf)
    x, _ = _final_state(x0, v0, t1, t2, tf, acc1, acc3)
    r = x - xf
    roots = []
    for i in np.flatnonzero(ok[:-1] & ok[1:] & (np.sign(r[:-1]) != np.sign(r[1:]))):
        roots.append(t1[i] - r[i] * (t1[i + 1] - t1[i]) / (r[i + 1] - r[i]))
    return roots


@pytest.mark.parametrize(
    "x0, v0, xf, vf, tf, a1, ratio",
    [
        (0.0, 0.0, 3.0, 0.0, 15.0, 0.2, 0.2),
        (0.0, 0.01, 3.33, 0.06, 15.0, 0.2, 0.2),  # the paper's x axis, Eq. (40) with |r| = 1 m
        (1.0, -0.3, -4.0, 0.1, 12.0, 0.5, 0.5),
        (0.0, 0.001, 0.82, 0.0, 10.5, 0.05, 0.5),  # the paper's rotation axis
    ],
)
def test_smaller_root_is_the_feasible_one(x0, v0, xf, vf, tf, a1, ratio):
    a2 = ratio * a1
    prof = plan_parabolic(x0, v0, xf, vf, tf, a1, a2)
    s = np.sign(prof.a1)
    roots = _brute_force_t1(x0, v0, xf, vf, tf, s * a1, -s * a2)
    assert len(roots) >= 1
    # 1e-6 s: grid spacing tf/4e5 with linear interpolation of a quadratic
    assert abs(prof.t1 - min(roots)) <= 1e-6
    # both roots of Eq. (42b) are positive here; the larger one has t2 < t1
    A, B = 0.5 * (prof.a1 + prof.a1**2 / prof.a2), -prof.a1 * tf + (v0 - vf) * prof.a1 / prof.a2
    C = xf - x0 - v0 * tf + 0.5 * (v0 - vf) ** 2 / prof.a2
    r_small, r_large = sorted(np.roots([A, B, C]).real)
    assert abs(prof.t1 - r_small) <= 1e-9 and r_large > 0
    t2_large = (vf - v0 - prof.a1 * r_large) / prof.a2 + tf
    assert t2_large < r_large


def test_zero_displacement_with_velocity_change_uses_reversed_direction():
    # D = xf - x0 - v0 tf = 0 but vf > v0: only accelerating backwards first works
    prof = plan_parabolic(0.0, 0.0, 0.0, 0.5, 10.0, 0.5, 0.5)
    pos, vel, _ = prof.evaluate(10.0)
    assert prof.a1 < 0 and abs(pos) <= 1e-12 and abs(vel - 0.5) <= 1e-12


def _assert_names_inputs(msg, **inputs):
    assert "\n" not in msg
    for k, v in inputs.items():
        assert re.search(rf"\b{k}={re.escape(f'{v:.6g}')}", msg), (k, msg)


@pytest.mark.parametrize(
    "args, reason",
    [
        (dict(x0=0.0, v0=0.0, xf=10.0, vf=0.0, tf=15.0, a1=0.01, a2=0.002), "discriminant < 0"),  # a1 too small
        (dict(x0=0.0, v0=0.0, xf=3.0, vf=0.0, tf=0.0, a1=0.2, a2=0.04), "tf must be > 0"),
        (dict(x0=0.0, v0=0.0, xf=3.0, vf=0.0, tf=-2.0, a1=0.2, a2=0.04), "tf must be > 0"),
        (dict(x0=0.0, v0=0.0, xf=3.0, vf=0.0, tf=15.0, a1=0.0, a2=0.04), "a1 must be > 0"),
        (dict(x0=0.0, v0=0.0, xf=3.0, vf=0.0, tf=15.0, a1=-0.2, a2=0.04), "a1 must be > 0"),
        (dict(x0=0.0, v0=0.0, xf=3.0, vf=0.0, tf=15.0, a1=0.2, a2=0.0), "a2 must be > 0"),
        # final velocity out of reach: vf > a1 tf, both roots beyond tf
        (dict(x0=0.0, v0=0.0, xf=20.0, vf=4.0, tf=15.0, a1=0.2, a2=0.04), "> tf"),
        # a root t1 in [0, tf] exists but its coast speed is below vf, so t2 > tf
        (dict(x0=0.0, v0=0.0, xf=5.0, vf=2.0, tf=15.0, a1=0.2, a2=0.04), "t2 = "),
    ],
)
def test_infeasible_parabolic_raises_naming_inputs(args, reason):
    with pytest.raises(PlanningError) as exc:
        plan_parabolic(**args, axis="y")
    msg = str(exc.value)
    assert msg.startswith("infeasible parabolic plan for axis y:")
    assert reason in msg
    _assert_names_inputs(msg, **args)
    assert isinstance(exc.value, ValueError)


def test_profile_rejects_inconsistent_switch_times():
    with pytest.raises(PlanningError):
        ParabolicProfile(0.0, 0.0, 1.0, 0.0, 3.0, 2.0, 5.0, 1.0, 1.0)


# ---------------------------------------------------------------- chase

PAPER = dict(
    x0_I=np.array([-0.0485, -0.0659]),
    theta0=-np.pi / 6,
    v0_B=np.array([0.01, 0.01]),
    x_obj0_B=np.array([3.0, 4.0]),
    v_obj0_B=np.array([0.05, 0.1]),
    tf=15.0,
    a1=0.2,
    standoff=1.0,
)


def _paper_plan(**over):
    p = {**PAPER, **over}
    return plan_chase(p["x0_I"], p["theta0"], p["v0_B"], p["x_obj0_B"], p["v_obj0_B"], p["tf"],
                      p["a1"], 0.2 * p["a1"], p["standoff"],
                      theta_f=0.3, a1_rot=0.05, a2_rot=0.5 * 0.05, omega0=0.001)


def test_chase_final_state_eq40_41():
    xf_B, vf_B = chase_final_state([3.0, 4.0], [0.05, 0.1], [0.01, 0.01], 15.0, 1.0)
    obj_tf = np.array([3.0 + 0.06 * 15.0, 4.0 + 0.11 * 15.0])
    # spacecraft on the segment from its initial CM to the object, `standoff` short of it
    np.testing.assert_allclose(np.linalg.norm(obj_tf - xf_B), 1.0, rtol=1e-14)
    assert obj_tf[0] * xf_B[1] - obj_tf[1] * xf_B[0] == pytest.approx(0.0, abs=1e-13)
    assert np.dot(obj_tf, xf_B) > 0 and np.linalg.norm(xf_B) < np.linalg.norm(obj_tf)
    np.testing.assert_allclose(vf_B, [0.06, 0.11], rtol=1e-15)
    # an object closer than the standoff makes the spacecraft back away along the same line
    xb, _ = chase_final_state([0.3, 0.0], [0.0, 0.0], [0.0, 0.0], 5.0, 1.0)
    np.testing.assert_allclose(xb, [-0.7, 0.0], atol=1e-15)
    with pytest.raises(PlanningError, match="tf must be > 0"):
        chase_final_state([3.0, 4.0], [0.05, 0.1], [0.01, 0.01], 0.0, 1.0)


def test_planar_chase_with_paper_numbers_meets_the_object():
    plan = _paper_plan()
    c, s = np.cos(PAPER["theta0"]), np.sin(PAPER["theta0"])
    T0 = np.array([[c, -s], [s, c]])
    tf = PAPER["tf"]
    # the object, followed in inertial space: it drifts with the spacecraft velocity plus its relative one
    obj0_I = PAPER["x0_I"] + T0 @ PAPER["x_obj0_B"]
    vobj_I = T0 @ (PAPER["v_obj0_B"] + PAPER["v0_B"])
    obj_tf_I = obj0_I + vobj_I * tf

    pos, vel, acc = plan.evaluate(tf)
    # Eq. (40)/(43): standoff from the object on the line from the initial CM
    np.testing.assert_allclose(np.linalg.norm(obj_tf_I - pos), PAPER["standoff"], rtol=1e-12)
    u = (obj_tf_I - PAPER["x0_I"]) / np.linalg.norm(obj_tf_I - PAPER["x0_I"])
    np.testing.assert_allclose(pos, obj_tf_I - PAPER["standoff"] * u, atol=1e-12)
    # Eq. (41): the object is at rest relative to the spacecraft at capture
    np.testing.assert_allclose(vel, vobj_I, atol=1e-12)
    # and stays so afterwards (the final velocity is held)
    p2, v2, a2 = plan.evaluate(tf + 4.0)
    np.testing.assert_allclose(np.linalg.norm(obj_tf_I + 4.0 * vobj_I - p2), PAPER["standoff"], rtol=1e-12)
    np.testing.assert_allclose(a2, 0.0, atol=0)

    # start: at x(0) with the measured initial velocity
    p0, v0, _ = plan.evaluate(0.0)
    np.testing.assert_allclose(p0, PAPER["x0_I"], atol=1e-15)
    np.testing.assert_allclose(v0, T0 @ PAPER["v0_B"], atol=1e-15)

    # accelerations in the initial spacecraft frame stay within a1 per axis
    t = np.linspace(0, tf, 3001)
    _, _, acc = plan.evaluate(t)
    assert acc.shape == (t.size, 2)
    acc_B = acc @ T0  # T0^T a
    assert np.abs(acc_B).max() <= PAPER["a1"] * (1 + 1e-12)

    # rotation: its own final time 0.7 tf
    ang, rate, _ = plan.evaluate_rotation(np.array([0.0, 0.7 * tf, tf]))
    np.testing.assert_allclose(ang, [PAPER["theta0"], 0.3, 0.3], atol=1e-12)
    np.testing.assert_allclose(rate, [0.001, 0.0, 0.0], atol=1e-15)
    R = plan.attitude(0.7 * tf)
    np.testing.assert_allclose(R, [[np.cos(0.3), -np.sin(0.3)], [np.sin(0.3), np.cos(0.3)]], atol=1e-12)


def test_spatial_chase_with_random_attitude(rng):
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    x, y, z, w = q
    T0 = np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])
    x0_I = rng.normal(size=3)
    v0_B, x_obj0_B, v_obj0_B = np.array([0.01, -0.02, 0.005]), np.array([3.0, 4.0, -1.0]), np.array([0.05, 0.1, 0.02])
    axis = np.array([1.0, 2.0, 2.0]) / 3.0
    plan = plan_chase(x0_I, T0, v0_B, x_obj0_B, v_obj0_B, 15.0, [0.2, 0.2, 0.3], [0.04, 0.04, 0.06], 1.2,
                      theta_f=0.4, a1_rot=0.05, a2_rot=0.025, rot_axis_B=axis)
    obj_tf_I = x0_I + T0 @ (x_obj0_B + (v_obj0_B + v0_B) * 15.0)
    pos, vel, _ = plan.evaluate(15.0)
    np.testing.assert_allclose(np.linalg.norm(obj_tf_I - pos), 1.2, rtol=1e-12)
    np.testing.assert_allclose(vel, T0 @ (v_obj0_B + v0_B), atol=1e-12)
    # attitude: rotation by theta_f about the fixed axis, which the rotation leaves unchanged
    Rf = plan.attitude(0.7 * 15.0)
    np.testing.assert_allclose(Rf @ axis, T0 @ axis, atol=1e-12)
    np.testing.assert_allclose(np.trace(T0.T @ Rf), 1 + 2 * np.cos(0.4), atol=1e-12)


def test_chase_infeasible_names_axis_and_inputs():
    with pytest.raises(PlanningError) as exc:
        _paper_plan(a1=0.01)
    msg = str(exc.value)
    assert re.match(r"infeasible parabolic plan for axis [xy]: discriminant < 0", msg)
    assert "a1=0.01" in msg and "tf=15" in msg
    with pytest.raises(PlanningError, match="tf must be > 0"):
        _paper_plan(tf=-1.0)


# ---------------------------------------------------------------- quintic


def test_quintic_matches_craig_boundary_conditions(rng):
    for _ in range(20):
        p0, v0, a0, pf, vf, af = rng.normal(size=(6, 3))
        t0, T = rng.uniform(-5, 5), rng.uniform(0.5, 10)
        seg = QuinticSegment(p0, v0, a0, pf, vf, af, t0, t0 + T)
        # another engine: solve the six boundary conditions as a linear system in c0..c5
        M = np.array([
            [1, 0, 0, 0, 0, 0],
            [0, 1, 0, 0, 0, 0],
            [0, 0, 2, 0, 0, 0],
            [1, T, T**2, T**3, T**4, T**5],
            [0, 1, 2 * T, 3 * T**2, 4 * T**3, 5 * T**4],
            [0, 0, 2, 6 * T, 12 * T**2, 20 * T**3],
        ])
        c_ref = np.linalg.solve(M, np.stack([p0, v0, a0, pf, vf, af]))
        # 1e-9: conditioning of the Vandermonde-like system at T up to 10 s
        np.testing.assert_allclose(seg.coefficients, c_ref, rtol=1e-9, atol=1e-9 * np.abs(c_ref).max())
        for tb, ref in ((t0, (p0, v0, a0)), (t0 + T, (pf, vf, af))):
            for got, want in zip(seg.evaluate(tb), ref):
                np.testing.assert_allclose(got, want, rtol=0, atol=1e-12 * max(1.0, np.abs(want).max()))
        # just inside the end, the polynomial itself lands on (pf, vf, af)
        eps = 1e-9 * T
        for got, want, scale in zip(seg.evaluate(t0 + T - eps), (pf, vf, af), (1, 1, 1)):
            np.testing.assert_allclose(got, want, rtol=0, atol=1e-6 * max(1.0, np.abs(c_ref).max() * T**5))


def test_quintic_continuity_and_extrapolation(rng):
    p0, pf = np.array([0.2, -0.1]), np.array([1.0, 0.6])
    v0, vf = np.zeros(2), np.array([0.06, 0.11])
    a0, af = np.zeros(2), np.zeros(2)
    seg = QuinticSegment(p0, v0, a0, pf, vf, af, 2.0, 6.0)
    t = np.linspace(0.0, 9.0, 9001)
    pos, vel, acc = seg.evaluate(t)
    assert pos.shape == (t.size, 2)
    # acceleration continuous everywhere (a0 = af = 0 so also across t0 and tf): bounded jerk
    jerk = np.diff(acc, axis=0) / np.diff(t)[:, None]
    assert np.abs(jerk).max() < 1.0
    # derivatives consistent: central differences on the interior
    dt = 1e-5
    tm = np.linspace(2.1, 5.9, 50)
    (pa, va, _), (pb, vb, _), (_, vm, am) = seg.evaluate(tm - dt), seg.evaluate(tm + dt), seg.evaluate(tm)
    np.testing.assert_allclose((pb - pa) / (2 * dt), vm, atol=1e-8)
    np.testing.assert_allclose((vb - va) / (2 * dt), am, atol=1e-8)
    # outside: hold before t0 (v0 = 0), constant velocity vf after tf
    before, after = t < 2.0, t > 6.0
    np.testing.assert_allclose(pos[before], np.broadcast_to(p0, pos[before].shape), atol=0)
    np.testing.assert_allclose(pos[after], pf + np.outer(t[after] - 6.0, vf), atol=1e-14)
    np.testing.assert_allclose(vel[after], np.broadcast_to(vf, vel[after].shape), atol=0)
    assert np.all(acc[after] == 0)
    with pytest.raises(PlanningError, match="tf > t0"):
        QuinticSegment(p0, v0, a0, pf, vf, af, 3.0, 3.0)


# ---------------------------------------------------------------- workspace entry


def test_first_time_in_reach_outer_boundary_moving_shoulder():
    # shoulder moves with the spacecraft at 0.1 m/s along x; target drifts at 0.02 m/s, 1 m off the line
    center = lambda t: np.array([0.1 * t, 0.0])
    target = lambda t: np.array([5.0 + 0.02 * t, 1.0])
    t_star = (5.0 - np.sqrt(1.5**2 - 1.0)) / 0.08  # |target - shoulder| = reach_max
    t_grid = np.linspace(0.0, 100.0, 77)
    assert not np.any(np.isclose(t_grid, t_star, atol=1e-3))
    got = first_time_in_reach(center, target, 0.5, 1.5, t_grid)
    assert abs(got - t_star) <= 1e-9


def test_first_time_in_reach_inner_boundary_and_already_inside():
    center = lambda t: np.zeros(2)
    target = lambda t: np.array([0.1 + 0.05 * t, 0.0])  # starts too close, moves out through reach_min
    got = first_time_in_reach(center, target, 0.5, 1.5, np.linspace(0.0, 30.0, 31 * 3 + 1))
    assert abs(got - 8.0) <= 1e-9
    assert first_time_in_reach(center, target, 0.05, 1.5, np.linspace(0.0, 30.0, 11)) == 0.0


def test_first_time_in_reach_raises_when_never_reachable():
    center = lambda t: np.zeros(2)
    target = lambda t: np.array([-10.0 + 0.5 * t, 2.0])  # passes 2 m from the shoulder
    with pytest.raises(PlanningError) as exc:
        first_time_in_reach(center, target, 0.5, 1.5, np.linspace(0.0, 40.0, 401))
    msg = str(exc.value)
    assert msg.startswith("target never enters the reachable workspace")
    assert "[0.5, 1.5]" in msg and "[0, 40]" in msg and "closest distance 2 m at t=20" in msg
