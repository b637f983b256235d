"""The joint-space brake of P&M §IV.1 and the switch to task-space control (pm_capture)."""
import numpy as np
import pytest

import freeflyer
from freeflyer.control.brake import BrakedController, JointBrake, brake_gains, locking_torques
from freeflyer.control.common import OutputSelection, Reference, allocate
from freeflyer.control.mb1 import MB1Controller
from freeflyer.scenarios.maneuver import run_maneuver, scenario_kind
from run_config import compose_run

ARM_JOINTS = ["q_arm1_joint1", "q_arm1_joint2", "q_arm2_joint1", "q_arm2_joint2"]


@pytest.fixture(scope="module")
def robot():
    return freeflyer.load_robot("pm_planar_3arm")


def _chase(brake, t_final=3.0):
    """MB1 at 10 % model error (seed 0) through the chase's acceleration segments (the planner's a1 ends
    at ~1.3 s): the largest disturbance the held arms see. The run ends in the chase (status missed)."""
    frame, _ = run_maneuver(compose_run(["controller=mb1", "uncertainty.level=0.1", "uncertainty.seed=0",
                                         f"sim.t_final={t_final}", f"scenario.brake.kind={brake}"]))
    assert set(frame.phase) == {"chase"}
    q = frame[ARM_JOINTS].to_numpy()
    return float(np.abs(q - q[0]).max())


def test_locked_brake_keeps_the_arms_at_home():
    """Locked joints (the paper's default, conf/scenario/pm_capture.yaml): every arm joint within
    1e-6 rad of home through the acceleration segments. Bound: the lock's reaction is computed once per
    10 ms hold from the state at its start and lags the required torque within the hold; the PD removes
    the drift. 1e-6 rad is 1.4 um at the arms' 1.4 m reach, two orders below MB1's capture error."""
    assert _chase("locked") < 1e-6


def test_brake_of_its_own_holds_better_than_the_coupled_inversion():
    """The task-space law's joint rows (brake kind ``law``, the model-based inversion with 10 % wrong
    masses) let the spacecraft's acceleration deflect the arms: at least 100x the locked brake's."""
    assert _chase("law") > 100 * _chase("locked")


def test_pd_brake_deflection_scales_with_its_stiffness():
    """A PD brake without a model resists the coupling torque by its stiffness kp = I w^2 alone: the
    arms' deflection falls as 1/w^2 (halving w quadruples it; 2.5 ... 6.5 allows for the damping's part
    and the coupling between joints)."""
    d = {}
    for w in (10.0, 20.0):
        frame, _ = run_maneuver(compose_run(["controller=mb1", "uncertainty.level=0.1", "sim.t_final=3.0",
                                             "scenario.brake.kind=pd", f"scenario.brake.bandwidth={w}"]))
        q = frame[ARM_JOINTS].to_numpy()
        d[w] = float(np.abs(q - q[0]).max())
    assert 2.5 < d[10.0] / d[20.0] < 6.5, d


def test_locked_joints_do_not_accelerate(robot):
    """locking_torques: with them applied, the plant's held joints have zero acceleration (Eq. 10, 14)
    at random states and thruster commands; the other joints do accelerate."""
    rng = np.random.default_rng(3)
    nb = robot.nv - robot.layout.n_joints
    na = len(robot.actuator_names) - robot.layout.n_joints
    for _ in range(5):
        q, v = robot.random_state(rng)
        u = rng.uniform(-1, 1, len(robot.actuator_names)) * robot.actuator_limits * 0.5
        joints = [0, 1, 3]
        u[na + np.array(joints)] = locking_torques(robot, q, v, u, joints, na)
        a = robot.forward_dynamics(q, v, u)
        assert np.abs(a[nb + np.array(joints)]).max() < 1e-9 * max(1.0, np.abs(a).max())
        assert np.abs(a[nb + 2]) > 1e-6


def test_braked_controller_applies_the_brake_not_the_law(robot):
    """The held joints' actuator torques are the brake's (PD, plus the lock's reaction when locked);
    the thrusters and the other joints keep the law's commands."""
    kp, kd = brake_gains(robot, 20.0, 1.0)
    assert np.allclose(kp, np.diag(robot.mass_matrix(robot.home_configuration()))[3:] * 400.0)
    law = MB1Controller(robot, np.full(8, 100.0), np.full(8, 15.0))
    q, v = robot.home_configuration(), np.zeros(robot.nv)
    q[3] += 0.01                                    # arm1_joint1 off home
    v[4] = 0.02                                     # arm1_joint2 moving
    idx = robot.task_row_index
    sel = OutputSelection((("task", idx["spacecraft_position"][0]), ("task", idx["spacecraft_position"][1]),
                           ("task", idx["spacecraft_attitude"][0]), ("joint", 0), ("joint", 1), ("joint", 2),
                           ("joint", 3), ("task", idx["antenna_attitude"][0])), (False,) * 2 + (True,) * 6,
                          tuple("abcdefgh"))
    y = sel.values(robot.task_rows_euler(q), q, 3)
    home = robot.home_configuration()[3:7]
    y[3:7] = home
    ref = Reference(y, np.zeros(8), np.zeros(8))
    brake = JointBrake(kp, kd)
    Q_law, _ = law(0.0, q, v, sel, ref)
    for plant in (None, robot):
        Q, _ = BrakedController(law, brake, plant)(0.0, q, v, sel, ref)
        u, u_law = allocate(robot, q, Q), allocate(robot, q, Q_law)
        pd = brake.torques([0, 1, 2, 3], q[3:7], v[3:7], home)
        lock = 0.0 if plant is None else locking_torques(robot, q, v, u_law, [0, 1, 2, 3], 3)
        assert np.allclose(u[3:7], pd + lock, atol=1e-12)
        assert np.allclose(u[[0, 1, 2, 7]], u_law[[0, 1, 2, 7]], atol=1e-12)


def test_capture_quintic_starts_from_the_braked_hand_desired_state(robot):
    """At an arm's switch to task space its quintic starts where the home posture on the spacecraft's
    desired motion is, with its velocity and acceleration (§IV.1: position, velocity and acceleration
    continuity); those are the time derivatives of that position (central differences)."""
    cfg = compose_run(["controller=mb1"])
    sc = scenario_kind(cfg).build(robot)
    q, v = sc.initial_state()
    arm = "arm1"
    ts = sc.t_switch[arm]
    h = 1e-4
    p, pv, pa = sc.home_point(arm, ts)
    pm, pp = sc.home_point(arm, ts - h)[0], sc.home_point(arm, ts + h)[0]
    assert np.allclose(pv, (pp - pm) / (2 * h), atol=1e-7)
    assert np.allclose(pa, (pp - 2 * p + pm) / h ** 2, atol=1e-4)
    sel, ref, phase = sc.reference(ts, q, v)
    assert phase == "capture"
    rows = [k for k, lab in enumerate(sel.labels) if lab in ("arm1_x", "arm1_y")]
    assert np.allclose(ref.y[rows], p, atol=1e-12)
    assert np.allclose(ref.y_dot[rows], pv, atol=1e-12)
    assert np.allclose(ref.y_ddot[rows], pa, atol=1e-12)
    assert np.linalg.norm(pa) > 1e-3   # the hand is accelerating with the spacecraft: zero would be a jump


def test_spacecraft_feedforward_is_the_plans_mean_acceleration_over_the_hold(robot):
    """Across the end of the acceleration segment (an acceleration step, Eq. 42) the fed-forward
    acceleration is (v(t + dt) - v(t)) / dt: the constant acceleration that ends the 10 ms hold at the
    planned velocity."""
    cfg = compose_run(["controller=mb1"])
    sc = scenario_kind(cfg).build(robot)
    q, v = sc.initial_state()
    dt = sc.s.control_dt
    assert dt == pytest.approx(0.01)
    for t in np.arange(0.0, 3.0, dt):
        sel, ref, _ = sc.reference(t, q, v)
        v0, v1 = sc.plan.evaluate(t)[1], sc.plan.evaluate(t + dt)[1]
        assert np.allclose(ref.y_ddot[:2], (v1 - v0) / dt, atol=1e-12)
