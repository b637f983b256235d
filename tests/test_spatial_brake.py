"""The joint-space brake of P&M §IV.1 on the spatial capture (pm_spatial_capture, pm_spatial_6dof_capture):
the arms locked at home during the chase, the capture quintic starting from the home point's desired
state, the chase error measured against the home posture on the spacecraft's desired pose. One
module-scoped run per case (tests/test_brake.py holds the planar ones)."""
import numpy as np
import pytest

import freeflyer
from freeflyer.scenarios.capture import euler_motion, rotation_angle
from freeflyer.scenarios.maneuver import run_maneuver, scenario_kind
from run_config import compose_run

SPATIAL = "scenario=pm_spatial_capture"
SIX_DOF = "scenario=pm_spatial_6dof_capture"


@pytest.fixture(scope="module")
def locked_chase():
    """MB1 at 10 % model error (seed 0) on pm_spatial_capture's default brake (locked), through the
    chase's acceleration segments (a1 ends at ~1.3 s): the largest disturbance the held arms see."""
    cfg = compose_run([SPATIAL, "controller=mb1", "uncertainty.level=0.1", "uncertainty.seed=0", "sim.t_final=3.0"])
    assert cfg["scenario"]["brake"]["kind"] == "locked"
    frame, info = run_maneuver(cfg)
    return frame, info, cfg


def test_locked_brake_keeps_the_spatial_arms_at_home(locked_chase):
    """Every arm joint within 1e-6 rad of home through the chase, model error or not (the lock is the
    plant's reaction; bound as tests/test_brake.py's planar one: the reaction is computed once per 10 ms
    hold, the PD removes the drift; 1e-6 rad is ~1 um at the arms' reach)."""
    frame = locked_chase[0]
    assert set(frame.phase) == {"chase"}
    cols = [c for c in frame.columns if c.startswith("q_arm")]
    assert len(cols) == 6
    q = frame[cols].to_numpy()
    assert np.abs(q - q[0]).max() < 1e-6, np.abs(q - q[0]).max()


@pytest.fixture(scope="module")
def law_chase():
    """The same chase with brake kind ``law``: the task-space law's joint rows hold the arms."""
    frame, _ = run_maneuver(compose_run([SPATIAL, "controller=mb1", "uncertainty.level=0.1", "uncertainty.seed=0",
                                         "sim.t_final=3.0", "scenario.brake.kind=law"]))
    return frame


def _deflection(frame):
    q = frame[[c for c in frame.columns if c.startswith("q_arm")]].to_numpy()
    return float(np.abs(q - q[0]).max())


def test_spatial_brake_holds_better_than_the_coupled_inversion(locked_chase, law_chase):
    """With 10 % wrong masses the law's model-based inversion lets the spacecraft's acceleration deflect
    the arms (~6e-4 rad): at least 100x the locked brake's (as tests/test_brake.py's planar case)."""
    assert _deflection(law_chase) > 100 * _deflection(locked_chase[0])


def test_braked_hand_chase_error_is_the_spacecraft_pose_error(locked_chase):
    """Chase error against the home posture on the spacecraft's *desired* pose (Fig. 7a): with the arms
    locked, each hand's error is what the spacecraft's pose error carries it by -- nonzero under 10 %
    model error (the actual-pose definition would give ~0), and no larger than position error plus
    attitude error times the hand's distance from the spacecraft CM."""
    frame, _, cfg = locked_chase
    robot = freeflyer.load_robot(cfg["robot"]["name"])
    sc = scenario_kind(cfg).build(robot)
    qcols = [f"q_{n}" for n in robot.coordinate_names]
    e_pos = np.array([np.linalg.norm(robot.body_poses(q)[robot.body_names[0]][0] - sc.plan.evaluate(t)[0])
                      for t, q in zip(frame.t, frame[qcols].to_numpy())])
    for arm, ee in (("arm1", "arm1_ee"), ("arm2", "arm2_ee")):
        err = frame[f"ee_pos_err_{ee}"].to_numpy()
        reach = np.linalg.norm(sc._ee_home_B[arm])
        assert err.max() > 1e-5, err.max()
        assert np.all(err <= e_pos + frame.sc_att_err.to_numpy() * reach + 1e-6)


def _scenario(overrides):
    cfg = compose_run(overrides)
    robot = freeflyer.load_robot(cfg["robot"]["name"])
    return robot, scenario_kind(cfg).build(robot)


def _fd(f, t, h=1e-4):
    return (f(t + h) - f(t - h)) / (2 * h), (f(t + h) - 2 * f(t) + f(t - h)) / h ** 2


def test_spatial_quintic_starts_at_the_home_points_desired_state():
    """At an arm's switch its position quintic starts at home_point (the home posture on the spacecraft's
    desired motion) with its velocity and acceleration (§IV.1's continuity), which are that position's
    time derivatives (central differences); the acceleration is nonzero (a zero start would be a jump)."""
    robot, sc = _scenario([SPATIAL, "controller=mb1"])
    assert sc.brake[0] == "locked"
    q, v = sc.initial_state()
    for arm in sorted(sc.t_switch, key=sc.t_switch.get):   # each planned at its own switch
        ts = sc.t_switch[arm]
        p, pv, pa = sc.home_point(arm, ts)
        dv, da = _fd(lambda t: sc.home_point(arm, t)[0], ts)
        assert np.allclose(pv, dv, atol=1e-7) and np.allclose(pa, da, atol=1e-4)
        sel, ref, phase = sc.reference(ts, q, v)
        assert phase == "capture"
        rows = [k for k, lab in enumerate(sel.labels) if lab in (f"{arm}_x", f"{arm}_y", f"{arm}_z")]
        assert len(rows) == 3
        np.testing.assert_allclose(ref.y[rows], p, atol=1e-12)
        np.testing.assert_allclose(ref.y_dot[rows], pv, atol=1e-12)
        np.testing.assert_allclose(ref.y_ddot[rows], pa, atol=1e-12)
        assert np.linalg.norm(pa) > 1e-3


def test_spatial_hand_orientation_quintic_starts_at_the_home_frames_desired_state():
    """pm_spatial_6dof_capture: the hand's orientation quintic (delta_E, Eq. 20) starts at the home frame
    on the spacecraft's desired attitude with its Euler rates and accelerations; home_frame's body rate
    is the finite-difference rate of its rotation (R^T dR/dt), its acceleration that rate's derivative."""
    robot, sc = _scenario([SIX_DOF, "controller=mb1"])
    q, v = sc.initial_state()
    arm = "arm1"
    h = 1e-5
    for t in (0.5, 5.0):   # the turn's acceleration and coast (it ends at rot_time_fraction t_f, before the switch)
        R, w, wd = sc.home_frame(arm, t)
        Rp, Rm = sc.home_frame(arm, t + h)[0], sc.home_frame(arm, t - h)[0]
        W = R.T @ (Rp - Rm) / (2 * h)
        np.testing.assert_allclose([W[2, 1], W[0, 2], W[1, 0]], w, atol=1e-8)
        np.testing.assert_allclose((sc.home_frame(arm, t + h)[1] - sc.home_frame(arm, t - h)[1]) / (2 * h), wd,
                                   atol=1e-6)
        assert np.linalg.norm(w) > 1e-3
    ts = sc.t_switch[arm]
    R, w, wd = sc.home_frame(arm, ts)
    sel, ref, _ = sc.reference(ts, q, v)
    rows = [k for k, lab in enumerate(sel.labels) if lab in (f"{arm}_alpha", f"{arm}_beta", f"{arm}_gamma")]
    assert len(rows) == 3
    d, dd, ddd = euler_motion(R, w, wd, ref.y[rows])
    np.testing.assert_allclose(ref.y[rows], d, atol=1e-12)
    np.testing.assert_allclose(ref.y_dot[rows], dd, atol=1e-12)
    np.testing.assert_allclose(ref.y_ddot[rows], ddd, atol=1e-12)


def test_braked_chase_error_is_measured_on_the_desired_pose():
    """sample(): a state with the joints at home and the spacecraft displaced by d from its desired
    position (attitude on plan) gives each braked hand an error |d|, and its orientation error the
    spacecraft's attitude offset (the actual-pose definition would give 0 for both)."""
    from freeflyer.model.rotations import np_matrix_to_quat, np_rot_axis

    robot, sc = _scenario([SIX_DOF, "controller=mb1"])
    t = 0.5 * min(sc.t_switch.values())
    q = robot.home_configuration()
    v = np.zeros(robot.nv)
    sc.reference(t, q, v)
    quat_des = sc.desired_attitude(t)[3]
    q[3:7] = quat_des
    # place the spacecraft body where the plan wants it, then displace it by d
    d = np.array([0.003, -0.002, 0.001])
    p_des = sc.plan.evaluate(t)[0]
    q[:3] += p_des + d - robot.body_poses(q)[robot.body_names[0]][0]
    out = sc.sample(t, q, v, robot)
    for ee in ("arm1_ee", "arm2_ee"):
        assert out[f"ee_pos_err_{ee}"] == pytest.approx(np.linalg.norm(d), rel=1e-6)
        assert out[f"ee_att_err_{ee}"] < 1e-9
    tilt = np_rot_axis(np.array([1.0, 0.0, 0.0]), 2e-3)
    from freeflyer.model.rotations import np_quat_to_matrix

    q[3:7] = np_matrix_to_quat(np_quat_to_matrix(quat_des) @ tilt)
    out = sc.sample(t, q, v, robot)
    for ee in ("arm1_ee", "arm2_ee"):
        assert out[f"ee_att_err_{ee}"] == pytest.approx(2e-3, rel=1e-6)
    assert rotation_angle(np.eye(3), tilt) == pytest.approx(2e-3)
