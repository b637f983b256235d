"""The planners as the closed loop uses them: one time at a time (the scalar paths of
ParabolicProfile, ChasePlan and QuinticSegment), the derivatives consistent with the
positions, and the workspace-entry time exact (P&M §IV.1, Eq. 42-43; Craig's quintic)."""
import numpy as np
import pytest

from freeflyer.planning.chase import QuinticSegment, first_time_in_reach, plan_chase, plan_parabolic


def _fd(f, t, h=1e-6):
    return (np.asarray(f(t + h)) - np.asarray(f(t - h))) / (2 * h)


def _times(t_end, rng, n=60):
    # inside each segment and beyond both ends (the closed loop asks before 0 and after tf too)
    return np.concatenate([rng.uniform(-1.0, t_end + 2.0, n), [0.0, t_end]])


def test_parabolic_scalar_equals_vector_and_derivatives_agree():
    rng = np.random.default_rng(1)
    for _ in range(10):
        prof = plan_parabolic(0.0, rng.uniform(-0.02, 0.05), rng.uniform(2, 5), rng.uniform(0.0, 0.15), 15.0, 0.2,
                              rng.uniform(0.04, 0.2))
        assert 0 < prof.t1 < prof.t2 < prof.tf  # all three segments present
        ts = _times(prof.tf, rng)
        vec = np.array(prof.evaluate(ts)).T
        for t, row in zip(ts, vec):
            np.testing.assert_allclose([float(c) for c in prof.evaluate(float(t))], row, atol=1e-13)
            if min(abs(t - s) for s in (0.0, prof.t1, prof.t2, prof.tf)) > 1e-4:  # smooth here
                np.testing.assert_allclose(_fd(lambda s: prof.evaluate(s)[0], t), float(prof.evaluate(t)[1]),
                                           atol=1e-7)
                np.testing.assert_allclose(_fd(lambda s: prof.evaluate(s)[1], t), float(prof.evaluate(t)[2]),
                                           atol=1e-7)


@pytest.mark.parametrize("planar", [True, False])
def test_chase_plan_scalar_equals_vector_and_derivatives_agree(planar):
    """Eq. (43): x(t) = x(0) + T0(0) ^0x(t); velocity and acceleration are its derivatives."""
    rng = np.random.default_rng(2)
    if planar:
        x0, att = np.array([-0.05, -0.07]), -np.pi / 6
        v0, xo, vo, a1 = np.array([0.01, 0.01]), np.array([3.0, 4.0]), np.array([0.05, 0.1]), [0.2, 0.2]
    else:
        x0 = rng.normal(size=3)
        th = 0.7
        att = np.array([[np.cos(th), -np.sin(th), 0], [np.sin(th), np.cos(th), 0], [0, 0, 1]])
        v0, xo, vo, a1 = np.array([0.01, -0.02, 0.0]), np.array([3.0, 4.0, -1.0]), np.array([0.05, 0.1, 0.0]), 0.3
    plan = plan_chase(x0, att, v0, xo, vo, 15.0, a1, 0.2 * np.asarray(a1), 1.0, theta_f=0.3, a1_rot=0.05,
                      a2_rot=0.025)
    ts = _times(15.0, rng)
    pos, vel, acc = plan.evaluate(ts)
    for k, t in enumerate(ts):
        p, v, a = plan.evaluate(float(t))
        np.testing.assert_allclose(p, pos[k], atol=1e-13)
        np.testing.assert_allclose(v, vel[k], atol=1e-13)
        np.testing.assert_allclose(a, acc[k], atol=1e-13)
    switches = [s for prof in plan.translation for s in (0.0, prof.t1, prof.t2, prof.tf)]
    for t in ts:
        if min(abs(t - s) for s in switches) > 1e-4:
            np.testing.assert_allclose(_fd(lambda s: plan.evaluate(float(s))[0], t), plan.evaluate(float(t))[1],
                                       atol=1e-7)
            np.testing.assert_allclose(_fd(lambda s: plan.evaluate(float(s))[1], t), plan.evaluate(float(t))[2],
                                       atol=1e-7)


def test_quintic_scalar_equals_vector_and_derivatives_agree():
    rng = np.random.default_rng(3)
    for _ in range(10):
        p0, v0, a0, pf, vf, af = rng.normal(size=(6, 2))
        seg = QuinticSegment(p0, v0, a0, pf, vf, af, 1.0, 1.0 + rng.uniform(1, 4))
        ts = _times(seg.tf, rng)
        pos, vel, acc = seg.evaluate(ts)
        for k, t in enumerate(ts):
            p, v, a = seg.evaluate(float(t))
            np.testing.assert_allclose(p, pos[k], atol=1e-12)
            np.testing.assert_allclose(v, vel[k], atol=1e-12)
            np.testing.assert_allclose(a, acc[k], atol=1e-12)
            if seg.t0 + 1e-4 < t < seg.tf - 1e-4:
                np.testing.assert_allclose(_fd(lambda s: seg.evaluate(float(s))[0], t), v, atol=1e-6)
                np.testing.assert_allclose(_fd(lambda s: seg.evaluate(float(s))[1], t), a, atol=1e-6)
        # after tf the end point moves on at vf (an end effector that caught a drifting object)
        p, v, a = seg.evaluate(seg.tf + 2.0)
        np.testing.assert_allclose(p, seg.pf + 2.0 * seg.vf, atol=1e-12)
        np.testing.assert_allclose(v, seg.vf, atol=0)
        np.testing.assert_allclose(a, 0.0, atol=0)


@pytest.mark.parametrize("direction", ["entering", "inner"])
def test_first_time_in_reach_is_the_boundary_crossing(direction):
    """The target is a point moving at constant speed past a fixed shoulder: the entry time is
    where its distance first equals the workspace boundary (closed form)."""
    speed, r_max, r_min = 0.5, 1.0, 0.3
    if direction == "entering":
        start = np.array([-3.0, 0.4])
        t_exact = (-np.sqrt(r_max ** 2 - 0.4 ** 2) - start[0]) / speed
        lo = r_min
    else:  # heading straight at the shoulder from inside the inner radius's shadow: enters at r_max
        start = np.array([0.0, 0.05])
        t_exact = 0.0
        lo = 0.0
    target = (lambda t: start + np.array([speed, 0.0]) * t)
    t = first_time_in_reach(lambda t: np.zeros(2), target, lo, r_max, np.linspace(0.0, 10.0, 41), xtol=1e-10)
    assert t == pytest.approx(t_exact, abs=1e-9)
    d = np.linalg.norm(target(t))
    assert lo <= d <= r_max
    if t > 0:
        assert np.linalg.norm(target(t - 1e-8)) > r_max  # just before: still outside
