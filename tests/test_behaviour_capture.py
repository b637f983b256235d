"""The chase-and-capture end state (P&M §IV), judged against the target's own motion.

The target drifts at constant inertial velocity; its position is computed here from the
scenario's settings (Eq. 40: the measured relative velocity plus the spacecraft's), not
from the planner.  With an exact model (MB1) the run must end with

* the end effectors on the grasp points of the *moving* target at and after t_f, moving
  with it (Eq. 41: the object stationary in the spacecraft frame), the grasp symmetric
  about the target and across its direction of motion;
* the spacecraft CM ``standoff`` from the target on the line from its initial CM (Eq. 40);
* the spacecraft rotation complete at rot_time_fraction * t_f, its symmetry axis (body +y)
  along the target's motion, after a constant deceleration a2_rot (the parabolic profile).

TJ (Eq. 28) over the full run: errors bounded during the chase and decaying after t_f.
"""
import numpy as np
import pytest

from freeflyer.control.common import wrap_angle
from freeflyer.scenarios.maneuver import run_maneuver
from run_config import compose_run

T_F = 15.0


@pytest.fixture(scope="module")
def cfg():
    return compose_run(["controller=mb1"])


@pytest.fixture(scope="module")
def mb1_run(cfg):
    frame, info = run_maneuver(cfg)
    assert info["status"] == "ok", info["message"]
    assert info["replans"] == []  # the target stays on its predicted path: nothing to replan (§IV.1)
    return frame


@pytest.fixture(scope="module")
def tj_run():
    frame, info = run_maneuver(compose_run(["controller=tj"]))
    assert info["status"] == "ok", info["message"]
    return frame


def _rot(a):
    return np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])


def _states(robot, frame):
    q = frame[[f"q_{n}" for n in robot.coordinate_names]].to_numpy(float)
    v = frame[[f"v_{n}" for n in robot.velocity_names]].to_numpy(float)
    return q, v


def _target(cfg, robot):
    """Inertial target position at t and its velocity, from the settings alone."""
    q0 = robot.home_configuration()
    x_sc0 = robot.body_poses(q0)[robot.body_names[0]][0][:2]
    T00 = _rot(q0[2])
    sc = cfg["scenario"]
    x0 = x_sc0 + T00 @ np.asarray(sc["x_obj0"], float)
    v = T00 @ (np.asarray(sc["v_obj0"], float) + np.asarray(sc["v0"], float))
    return (lambda t: x0 + v * t), v, x_sc0


def test_end_effectors_sit_on_the_moving_grasp_points_at_and_after_tf(mb1_run, cfg, pm_robot):
    frame = mb1_run
    robot = pm_robot
    target, v_obj, _ = _target(cfg, robot)
    half = cfg["planner"]["grasp_half_width"]
    across = _rot(-np.pi / 2) @ (v_obj / np.linalg.norm(v_obj))  # body +x when body +y is along v_obj
    after = frame[frame.t >= T_F - 1e-9]
    assert after.t.iloc[0] == pytest.approx(T_F) and after.t.iloc[-1] > T_F + 4.0
    q, v = _states(robot, after)
    for t, qk, vk in zip(after.t, q, v):
        p_obj = target(t)
        for arm, sign in (("arm1_ee", 1.0), ("arm2_ee", -1.0)):
            p = robot.end_effector_poses(qk)[arm][0][:2]
            # 1e-4 m: MB1 with an exact model tracks to ~3e-5 m at t_f (no actuator saturates)
            np.testing.assert_allclose(p, p_obj + sign * half * across, atol=1e-4)
            p_dot = (robot.end_effector_jacobian(qk, arm) @ vk)[:2]
            # 5e-4 m/s right after t_f: the ZOH transient of the chase plan's step in acceleration
            np.testing.assert_allclose(p_dot, v_obj, atol=5e-4 if t < T_F + 2.0 else 1e-6)


def test_spacecraft_meets_eq40_41_at_tf(mb1_run, cfg, pm_robot):
    """Eq. (40)-(41): at t_f the spacecraft CM is ``standoff`` from the target, on the line from
    its initial CM to the target, and moves with the target."""
    robot = pm_robot
    target, v_obj, x_sc0 = _target(cfg, robot)
    row = mb1_run[np.isclose(mb1_run.t, T_F)]
    q, v = _states(robot, row)
    p_sc = robot.body_poses(q[0])[robot.body_names[0]][0][:2]
    v_sc = (robot.task_jacobian_velocity(q[0]) @ v[0])[robot.task_row_index["spacecraft_position"]]
    p_obj = target(T_F)
    d = p_obj - p_sc
    assert np.linalg.norm(d) == pytest.approx(cfg["planner"]["standoff"], abs=1e-4)
    u = (p_obj - x_sc0) / np.linalg.norm(p_obj - x_sc0)
    assert abs(u[0] * d[1] - u[1] * d[0]) < 1e-4 and u @ d > 0  # on that line, object ahead
    np.testing.assert_allclose(v_sc, v_obj, atol=1e-4)


def test_spacecraft_rotation_completes_at_rot_time_fraction(mb1_run, cfg, pm_robot):
    """§IV.2: the rotation ends at 0.7 t_f with the symmetry axis (body +y) along the target's
    motion and stays there; just before, it decelerates at a2_rot = decel_ratio_rot * a1_rot."""
    frame = mb1_run
    _, v_obj, _ = _target(cfg, pm_robot)
    p = cfg["planner"]
    t_rot = p["rot_time_fraction"] * T_F
    a2 = p["decel_ratio_rot"] * p["a1_rot"]
    heading = np.arctan2(v_obj[1], v_obj[0])
    done = frame[frame.t >= t_rot - 1e-9]
    # 1e-4 rad: MB1's attitude tracking error with the exact model is ~1e-5 rad
    assert np.abs(wrap_angle(done.q_theta0 - (heading - np.pi / 2))).max() < 1e-4
    # 5e-4 rad/s: the ZOH transient of the profile's step in acceleration at t_rot, then at rest
    assert np.abs(done.v_theta0).max() < 5e-4
    # 2e-6 rad/s: the switch into the capture (the quintic from the home point's desired state, the
    # hands' offset taken over by the law) stirs the rate at the 1e-6 rad/s level under the hold
    assert np.abs(done[done.t > t_rot + 2.0].v_theta0).max() < 2e-6
    # the rate on the deceleration segment is a2 (t_rot - t): it vanishes exactly at t_rot
    late = frame[(frame.t > t_rot - 1.0) & (frame.t < t_rot - 0.2)]
    np.testing.assert_allclose(np.abs(late.v_theta0), a2 * (t_rot - late.t), atol=2e-4)


def test_tj_full_run_errors_bounded_and_decaying(tj_run, pm_robot):
    """TJ, Eq. (28), on the whole capture. In the chase the braked arms' error is measured against
    the home posture on the spacecraft's *desired* pose (README "The chase in pm_capture"), so it is
    the spacecraft's own lag behind its plan: TJ has no feedforward, so a PD of stiffness Kp on the
    system mass M under the plan's acceleration a1 lags by about M |a1| / Kp (69 kg x 0.28 m/s^2 /
    100 N/m, ~0.2 m); bounded by 1.5 times that. In the capture its errors are those of springs Kp
    loaded by the inertial forces of the maneuver (~2 cm, bounded by 2.5 times that), and after t_f,
    when the spacecraft and the grasp points move uniformly, they decay (P&M §IV: TJ errors larger
    than MB1's but small)."""
    frame = tj_run
    cols = ["ee_pos_err_arm1_ee", "ee_pos_err_arm2_ee"]
    q0 = pm_robot.home_configuration()
    mass = pm_robot.mass_matrix(q0)[0, 0]
    kp = float(compose_run(["controller=tj"])["controller"]["kp"]["spacecraft_position"])
    lag = mass * float(np.linalg.norm(compose_run(["controller=tj"])["planner"]["a1"])) / kp
    chase = frame[frame.phase == "chase"][cols].to_numpy()
    assert 1e-3 < chase.max() < 1.5 * lag
    capture = frame[frame.phase == "capture"][cols].to_numpy()
    peak = capture.max()
    assert 1e-3 < peak < 0.05
    assert frame.sc_att_err.max() < 0.05
    tail = frame[frame.t >= frame.t.max() - 1.0]
    assert tail[cols].to_numpy().max() < 0.05 * peak
    at_tf = frame[np.isclose(frame.t, T_F)][cols].to_numpy().max()
    assert tail[cols].to_numpy().max() < 0.3 * at_tf
    assert tail.sc_att_err.max() < 1e-3


def test_initial_state_is_the_papers(mb1_run, pm_robot):
    """§IV.2: q(0) = (0, 0, -30 deg, 45, 90, 135, -90, 30 deg), the spacecraft CM at
    (-0.0485, -0.0659) m (1 mm: the arm mounts are fitted to it, robot YAML), moving at
    (0.01, 0.01) m/s in the spacecraft frame and turning at 0.001 rad/s, joints at rest."""
    robot = pm_robot
    q, v = _states(robot, mb1_run.iloc[:1])
    q, v = q[0], v[0]
    np.testing.assert_allclose(q, np.radians([0, 0, -30, 45, 90, 135, -90, 30]) * [0, 0, 1, 1, 1, 1, 1, 1],
                               atol=1e-12)
    p_sc = robot.body_poses(q)[robot.body_names[0]][0][:2]
    np.testing.assert_allclose(p_sc, [-0.0485, -0.0659], atol=1e-3)
    v_sc = (robot.task_jacobian_velocity(q) @ v)[robot.task_row_index["spacecraft_position"]]
    np.testing.assert_allclose(_rot(q[2]).T @ v_sc, [0.01, 0.01], atol=1e-12)
    assert v[2] == pytest.approx(0.001)
    np.testing.assert_allclose(v[3:], 0.0, atol=0)


def test_every_setting_reaches_the_scenario(pm_robot):
    """Each scenario/planner key of the run config lands in its own CaptureSettings field
    (distinct values, so a swapped or dropped key shows)."""
    over = {"planner.a1": "[0.31,0.29]", "planner.decel_ratio": "0.23", "planner.a1_rot": "0.061",
            "planner.decel_ratio_rot": "0.47", "planner.rot_time_fraction": "0.66", "planner.standoff": "1.05",
            "planner.grasp_half_width": "0.09", "planner.grasp_misalignment_deg": "2.5",
            "planner.reach_margin": "0.93", "planner.replan_tolerance": "0.021", "scenario.t_f": "14.5",
            "scenario.x_obj0": "[3.1,3.9]", "scenario.v_obj0": "[0.051,0.099]", "scenario.v0": "[0.011,0.009]",
            "scenario.omega0": "0.0012", "scenario.target_dv_time": "3.3", "scenario.target_dv": "[0.002,0.001]"}
    cfg = compose_run([f"{k}={v}" for k, v in over.items()])
    s = _build(pm_robot, cfg).s
    expected = {"a1": (0.31, 0.29), "decel_ratio": 0.23, "a1_rot": 0.061, "decel_ratio_rot": 0.47,
                "rot_time_fraction": 0.66, "standoff": 1.05, "grasp_half_width": 0.09,
                "grasp_misalignment_deg": 2.5, "reach_margin": 0.93, "replan_tolerance": 0.021, "t_f": 14.5,
                "x_obj0_B": (3.1, 3.9), "v_obj0_B": (0.051, 0.099), "v0_B": (0.011, 0.009), "omega0": 0.0012,
                "target_dv_time": 3.3, "target_dv": (0.002, 0.001)}
    for field, value in expected.items():
        assert getattr(s, field) == pytest.approx(value), field


def test_misaligned_grasp_turns_the_final_attitude(pm_robot):
    """Fig. 5(b): grasp_misalignment_deg rotates the planned final attitude by that angle."""
    a = _build(pm_robot, compose_run([]))
    b = _build(pm_robot, compose_run(["planner.grasp_misalignment_deg=5.0"]))
    assert float(wrap_angle(b.theta_f - a.theta_f)) == pytest.approx(np.radians(5.0), abs=1e-12)
    th_a, _, _ = a.plan.evaluate_rotation(10.5)
    th_b, _, _ = b.plan.evaluate_rotation(10.5)
    assert float(wrap_angle(th_b - th_a)) == pytest.approx(np.radians(5.0), abs=1e-9)


def _build(plant, cfg):
    """The scenario's reference object on ``plant``, through its ``scenario._target_`` (as run_maneuver)."""
    from freeflyer.scenarios.maneuver import scenario_kind

    return scenario_kind(cfg).build(plant)
