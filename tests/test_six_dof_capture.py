"""6-DOF arms and end-effector orientation (P&M Eq. 20, 29-37, App. B; issue 17): pm_spatial_6dof
captures the tumbling target of pm_spatial_capture with both hands' position AND orientation
controlled (pm_spatial_6dof_capture). The robot is compiled once for this module (one
module-scoped fixture runs MB1, MB2 and TJ); the dynamics against Pinocchio are
tests/test_against_pinocchio.py's (every built-in robot)."""
import numpy as np
import pytest

from freeflyer.control.mb2 import attitude_acceleration_command
from freeflyer.model.rotations import np_euler_to_matrix, np_matrix_to_quat, np_quat_to_matrix, np_rot_axis
from freeflyer.scenarios.capture import rotation_angle
from freeflyer.scenarios.maneuver import run_maneuver, validate_settings
from run_config import compose_run

SCENARIO = "scenario=pm_spatial_6dof_capture"
HANDS = ("arm1_ee", "arm2_ee")


@pytest.fixture(scope="module")
def runs():
    """(frame, info, cfg) of MB1, MB2 (exact model) and TJ on pm_spatial_6dof_capture."""
    out = {}
    for ctrl in ("mb1", "mb2", "tj"):
        cfg = compose_run([SCENARIO, f"controller={ctrl}"])
        frame, info = run_maneuver(cfg)
        out[ctrl] = (frame, info, cfg)
    return out


def _task_space(frame, info):
    """Rows from the first capture switch on: the hands under task-space control."""
    return frame[frame.t >= min(info["capture_start"].values())]


@pytest.mark.parametrize("ctrl", ["mb1", "mb2"])
def test_model_based_control_tracks_hand_position_and_orientation_exactly(runs, ctrl):
    """Exact model: MB1 (delta_E, Eq. 20-27) and MB2 (Euler parameters per hand, Eq. 29-37)
    linearise and decouple the 20 outputs, so both hands follow their quintics to the grasp
    points and grasp frames and then move with the tumbling target: peak position error
    <= 1e-4 m and orientation error <= 1e-3 rad (the issue's bounds), no actuator saturated."""
    frame, info, _ = runs[ctrl]
    assert info["status"] == "ok", info["message"]
    assert set(info["capture_start"]) == {"arm1", "arm2"}
    task = _task_space(frame, info)
    assert task.t.max() - task.t.min() > 8.0          # capture (~4.5 s) and 5 s after t_f
    assert int(frame.n_saturated.max()) == 0
    for ee in HANDS:
        assert task[f"ee_pos_err_{ee}"].max() <= 1e-4, (ee, task[f"ee_pos_err_{ee}"].max())
        assert task[f"ee_att_err_{ee}"].max() <= 1e-3, (ee, task[f"ee_att_err_{ee}"].max())
    print(f"{ctrl}: peak hand position error {task[[f'ee_pos_err_{e}' for e in HANDS]].to_numpy().max():.3g} m, "
          f"orientation {task[[f'ee_att_err_{e}' for e in HANDS]].to_numpy().max():.3g} rad")


def _hand_frames(frame, cfg, ee):
    import freeflyer

    robot = freeflyer.load_robot("pm_spatial_6dof")
    qcols = [f"q_{n}" for n in robot.coordinate_names]
    return robot, [robot.end_effector_poses(q)[ee] for q in frame[qcols].to_numpy()]


def test_hands_end_with_the_grasp_orientation_on_the_tumbling_target(runs):
    """From the poses (not the scenario's error columns): after t_f each hand is rigidly attached
    to the target -- its frame relative to the target's (identity at t = 0, turning at
    scenario.target_omega) is constant -- and it sits at its grasp point, 0.1 m from the target's
    centre along the target's own x axis; the grasp frame is the hand's home frame turned by
    scenario.params.grasp_rpy_deg, so the hand has turned by that much relative to the spacecraft."""
    frame, info, cfg = runs["mb1"]
    sc = cfg["scenario"]
    w = np.asarray(sc["target_omega"], float)
    after = frame[frame.t >= sc["t_f"]]
    robot, poses = _hand_frames(after, cfg, "arm1_ee")
    _, home = _hand_frames(frame.iloc[:1], cfg, "arm1_ee")
    target = [np_rot_axis(w / np.linalg.norm(w), np.linalg.norm(w) * t) for t in after.t]
    rel = [T.T @ R for T, (_, R) in zip(target, poses)]
    assert max(rotation_angle(rel[0], r) for r in rel) < 1e-3
    centre = np.column_stack([after[f"target_{c}"] for c in "xyz"])
    offsets = np.array([T.T @ (p - c) for T, (p, _), c in zip(target, poses, centre)])
    np.testing.assert_allclose(offsets, np.tile([0.1, 0.0, 0.0], (len(offsets), 1)), atol=1e-4)
    # relative to the spacecraft, the hand turned from its home frame by the grasp turn
    qcols = [f"q_{n}" for n in robot.coordinate_names]
    T0_home = np_quat_to_matrix(frame[qcols].to_numpy()[0][3:7])
    T0_end = np_quat_to_matrix(after[qcols].to_numpy()[0][3:7])
    turn = (T0_home.T @ home[0][1]).T @ (T0_end.T @ poses[0][1])   # hand home -> hand at t_f, spacecraft frame
    expected = np_euler_to_matrix(np.radians(sc["params"]["grasp_rpy_deg"]))
    # the target has turned relative to the spacecraft's planned final attitude only by |w| (t - t_f) = 0
    assert rotation_angle(expected, turn) < 2e-3, rotation_angle(expected, turn)


def test_tj_tracks_hand_position_and_orientation_and_is_reported(runs):
    """TJ (Eq. 28 on the same 20 outputs, no model): it captures (final errors well inside the
    grasp half width) with larger peak errors than MB1; the numbers are printed for the report."""
    frame, info, _ = runs["tj"]
    assert info["status"] == "ok", info["message"]
    task = _task_space(frame, info)
    mb1 = _task_space(*runs["mb1"][:2])
    pos = [f"ee_pos_err_{e}" for e in HANDS]
    att = [f"ee_att_err_{e}" for e in HANDS]
    final = frame.iloc[-1]
    assert max(final[c] for c in pos) < 0.01 and max(final[c] for c in att) < 0.01
    assert task[pos].to_numpy().max() > 10 * mb1[pos].to_numpy().max()
    print(f"tj: peak hand position error {task[pos].to_numpy().max():.3g} m, orientation "
          f"{task[att].to_numpy().max():.3g} rad; final {max(final[c] for c in pos):.3g} m, "
          f"{max(final[c] for c in att):.3g} rad")


def test_equation_37_takes_one_gain_per_axis():
    """Eq. (37) with the diagonal K_p, K_v of per-output gains: equal gains give the scalar law;
    for a small error about body axis i alone the command is that axis's -2 K_p,i eps_e,i - K_v,i omega_e,i."""
    rng = np.random.default_rng(37)
    quat = np_matrix_to_quat(np_rot_axis(rng.normal(size=3) / 2, 0.4))
    quat_des = np_matrix_to_quat(np_rot_axis(rng.normal(size=3) / 2, 0.7))
    w, wd, wdd = rng.normal(size=3), rng.normal(size=3), rng.normal(size=3)
    a = attitude_acceleration_command(quat, w, quat_des, wd, wdd, kp=5.0, kv=3.0)[0]
    b = attitude_acceleration_command(quat, w, quat_des, wd, wdd, kp=[5.0] * 3, kv=[3.0] * 3)[0]
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-14)
    kp, kv = np.array([1.0, 10.0, 100.0]), np.array([2.0, 20.0, 200.0])
    for i in range(3):
        axis = np.eye(3)[i]
        q_err = np_matrix_to_quat(np_rot_axis(axis, 1e-6))
        u, eps_e, _ = attitude_acceleration_command(q_err, 1e-6 * axis, np.array([0, 0, 0, 1.0]), np.zeros(3),
                                                    np.zeros(3), kp=kp, kv=kv)
        np.testing.assert_allclose(u, -2 * kp[i] * eps_e - kv[i] * 1e-6 * axis, rtol=1e-6, atol=1e-18)


@pytest.mark.parametrize("overrides, message", [
    (["scenario=pm_spatial_capture", "+scenario.params.hand_orientation=true"],
     "needs two arms of at least 6 joints"),
    (["scenario=pm_spatial_capture", "+scenario.params.grasp_rpy_deg=[0,0,10]"],
     "scenario.params.grasp_rpy_deg: a grasp orientation needs scenario.params.hand_orientation: true"),
    ([SCENARIO, "+scenario.params.wrist=1"], "scenario.params.wrist: not a setting of the spatial capture"),
    ([SCENARIO, "scenario.params.hand_orientation=yes"], "scenario.params.hand_orientation: must be true or false"),
])
def test_bad_hand_orientation_settings_are_one_line(overrides, message):
    with pytest.raises(ValueError) as exc:
        validate_settings(compose_run(overrides))
    text = str(exc.value)
    assert "\n" not in text and message in text, text
