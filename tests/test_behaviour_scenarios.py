"""What the scenarios report and command, checked against geometry: the error columns of
a capture and of the attitude slew, and the slew's desired body rate (P&M Eq. 15)."""
import numpy as np
import pytest

from freeflyer.model.rotations import np_euler_to_matrix, np_matrix_to_quat, np_quat_to_matrix, np_rot_axis
from run_config import compose_run


@pytest.fixture(scope="module")
def capture(pm_robot):
    return _build(pm_robot, compose_run([]))


def _chord(radius, angle):
    return 2 * radius * abs(np.sin(angle / 2))


def test_capture_error_columns_are_the_geometric_deviations(capture, pm_robot):
    """At t = 0, home posture: a joint turned by d moves the end point beyond it on a circle
    about the joint, a chord 2 r sin(d / 2), r from the link geometry (Table II: arm links 1 m,
    antenna 0.5 m). The columns compare with the home posture on the spacecraft's *desired* pose
    (the chase, README "The chase in pm_capture"); the coordinates hold the *system* CM, so the
    spacecraft shifts by the moved links' share of the mass (< 10 % of the chord), and every other end
    point is reported off by exactly that shift. A spacecraft attitude off by d is reported as d."""
    q0, v0 = capture.initial_state()
    out = capture.sample(0.0, q0, v0, pm_robot)
    for col in ("sc_att_err", "ee_pos_err_arm1_ee", "ee_pos_err_arm2_ee", "ee_pos_err_antenna_tip"):
        assert out[col] == pytest.approx(0.0, abs=1e-12), col
    joint = {n: i for i, n in enumerate(pm_robot.joint_names)}
    for name, ee, radius in (("arm1_joint2", "arm1_ee", 1.0), ("arm2_joint1", "arm2_ee", None),
                             ("antenna_joint", "antenna_tip", 0.5)):
        q = q0.copy()
        q[3 + joint[name]] += 0.1
        out = capture.sample(0.0, q, v0, pm_robot)
        if radius is None:  # joint 1 of a two-link arm: the radius is the shoulder-to-end-effector distance
            shoulder = pm_robot.body_poses(q0)["arm2_link1"][0]
            radius = np.linalg.norm(pm_robot.end_effector_poses(q0)[ee][0] - shoulder)
        assert out[f"ee_pos_err_{ee}"] == pytest.approx(_chord(radius, 0.1), rel=0.05), name
        sc = pm_robot.body_names[0]
        shift = float(np.linalg.norm(pm_robot.body_poses(q)[sc][0][:2] - pm_robot.body_poses(q0)[sc][0][:2]))
        assert 0.0 < shift < 0.1 * _chord(radius, 0.1), name
        others = [c for c in out if c.startswith("ee_pos_err_") and c != f"ee_pos_err_{ee}"]
        assert all(out[c] == pytest.approx(shift, rel=1e-9, abs=1e-12) for c in others), (name, shift, out)
    q = q0.copy()
    q[2] += 0.02
    assert capture.sample(0.0, q, v0, pm_robot)["sc_att_err"] == pytest.approx(0.02, abs=1e-12)
    p = capture.sample(2.0, q0, v0, pm_robot)
    np.testing.assert_allclose([p["target_x"], p["target_y"]], capture.target_position(2.0), atol=0)


@pytest.fixture(scope="module")
def slew_robot():
    """The Fig. 2 maneuver's robot (conf/scenario/pm_3d_singularity.yaml): pm_spatial_2arm."""
    from freeflyer import load_robot

    return load_robot("pm_spatial_2arm")


@pytest.fixture(scope="module")
def slew(slew_robot):
    return _build(slew_robot, compose_run(["scenario=pm_3d_singularity"]))


def test_slew_desired_body_rate_is_the_rate_of_the_desired_attitude(slew):
    """Eq. (15): omega_des = S0(delta) delta_dot is the body rate of T0(delta(t)),
    [omega]^x = T0^T dT0/dt; its derivative is omega_dot_des. Checked by central differences
    of the attitude itself, across the beta = 90 deg crossing."""
    h = 1e-5
    for t in (1.0, 3.0, 4.75, 6.5, 8.0):
        d, dd, ddd, quat, omega, omega_dot = slew.desired_attitude(t)
        R = lambda s: np_euler_to_matrix(slew.seg.evaluate(s)[0])
        W = R(t).T @ (R(t + h) - R(t - h)) / (2 * h)
        np.testing.assert_allclose(omega, [W[2, 1], W[0, 2], W[1, 0]], atol=1e-8)
        np.testing.assert_allclose(np_quat_to_matrix(quat), R(t), atol=1e-12)
        w_fd = (slew.desired_attitude(t + h)[4] - slew.desired_attitude(t - h)[4]) / (2 * h)
        np.testing.assert_allclose(omega_dot, w_fd, atol=1e-5)
    assert slew.seg.evaluate(slew.s.t_f / 2)[0][1] == pytest.approx(np.pi / 2, abs=1e-12)  # Fig. 2: at 4.75 s


def test_slew_error_columns(slew, slew_robot):
    r = slew_robot
    q0, v0 = slew.initial_state()
    out = slew.sample(0.0, q0, v0, r)
    assert out["sc_att_err"] == pytest.approx(0.0, abs=1e-7)
    q = q0.copy()
    q[3:7] = np_matrix_to_quat(np_quat_to_matrix(q0[3:7]) @ np_rot_axis([0.3, -0.5, 0.8], 0.01))
    assert slew.sample(0.0, q, v0, r)["sc_att_err"] == pytest.approx(0.01, abs=1e-9)
    q = q0.copy()
    j = r.coordinate_names.index("arm1_joint3")
    q[j] += 0.1  # arm 1's last joint: its tip moves by the chord of its circle about that joint,
    ee = "arm1_ee"  # less the shift of the spacecraft at a fixed system CM (< 5 %)
    moved = np.linalg.norm(r.end_effector_poses(q)[ee][0] - r.end_effector_poses(q0)[ee][0])
    assert moved > 0.01
    assert slew.sample(0.0, q, v0, r)[f"ee_pos_err_{ee}"] == pytest.approx(moved, rel=0.05)
    assert slew.sample(0.0, q, v0, r)["ee_pos_err_arm2_ee"] < 0.05 * moved  # the other arm did not move


@pytest.mark.parametrize("controller", ["mb1", "mb2"])
def test_slew_holds_position_and_arm_while_turning(controller, slew_robot):
    """Fig. 2 maneuver up to 4.5 s (before the beta = 90 deg crossing): besides the attitude,
    the tracked positions hold -- the spacecraft CM where it started and the arm at its joint
    angles -- although the turning base and arm are dynamically coupled (Eq. 9)."""
    from freeflyer.scenarios.maneuver import run_maneuver

    frame, info = run_maneuver(compose_run(["scenario=pm_3d_singularity", f"controller={controller}",
                                            "sim.t_final=4.5"]))
    # stopped before the slew's end (t_f = 9.5 s): missed, with nothing diverged or failed
    assert info["status"] == "missed" and info["message"].startswith("task not finished"), info["message"]
    r = slew_robot
    q = frame[[f"q_{n}" for n in r.coordinate_names]].to_numpy(float)
    p0 = r.body_poses(q[0])[r.body_names[0]][0]
    drift = max(np.linalg.norm(r.body_poses(qk)[r.body_names[0]][0] - p0) for qk in q)
    assert drift < 1e-5  # m; exact model, no saturation
    # the hands follow their home positions round with the body: fixed in the body frame, so
    # (spacecraft held in place) the arm joints hold; the antenna turns against the slew
    arms = [7 + j for a in ("arm1", "arm2") for j in r.appendage_joint_indices(a)]
    # 1e-4 rad: the task-space tracking bound below (1e-4 m) over links of about 1 m
    np.testing.assert_allclose(q[:, arms], np.tile(q[0, arms], (len(q), 1)), atol=1e-4)
    antenna = [7 + j for j in r.appendage_joint_indices("antenna")]
    assert np.ptp(q[:, antenna], axis=0).max() > 0.05
    for ee in ("arm1_ee", "arm2_ee"):
        assert frame[f"ee_pos_err_{ee}"].max() < 1e-4
    assert np.degrees(frame.beta_des.iloc[-1]) > 85.0  # the attitude did move most of the way


def _build(plant, cfg):
    """The scenario's reference object on ``plant``, through its ``scenario._target_`` (as run_maneuver)."""
    from freeflyer.scenarios.maneuver import scenario_kind

    return scenario_kind(cfg).build(plant)
