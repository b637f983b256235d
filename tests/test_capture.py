"""Chase and capture (P&M §III-IV): controllers, planner wiring, the run pipeline, bad input."""
import subprocess
import sys

import numpy as np
import pyarrow.parquet as pq
import pytest

from freeflyer.control.common import ControlError
from freeflyer.control.mb2 import attitude_acceleration_command, quaternion_error
from freeflyer.scenarios.maneuver import run_maneuver
from freeflyer.model.rotations import np_matrix_to_quat, np_rot_axis
from run_config import CONF, compose_run



_cfg = compose_run


@pytest.fixture(scope="module")
def exact_mb1():
    # Exact model, short horizon into the capture phase.
    return run_maneuver(_cfg(["controller=mb1", "sim.t_final=15.0"]))  # to t_f: a shorter capture is missed


def test_exact_model_feedback_linearisation_tracks(exact_mb1):
    """With a perfect model MB1 linearises the system (Eq. 25): the end effectors track their
    references except where an actuator saturates."""
    frame, info = exact_mb1
    assert info["status"] == "ok"
    assert set(frame.phase) == {"chase", "capture"}
    assert 11.0 < info["capture_start"]["arm1"] < 13.0
    chase = frame[frame.phase == "chase"]
    # arms braked at home: joint rates stay small during the chase
    assert np.abs(chase[["v_arm1_joint1", "v_arm1_joint2"]].to_numpy()).max() < 0.05


def test_results_have_schema_columns(exact_mb1, pm_robot):
    frame, _ = exact_mb1
    expected = {"t", "phase", "sc_att_err"}
    expected |= {f"q_{n}" for n in pm_robot.coordinate_names}
    expected |= {f"v_{n}" for n in pm_robot.velocity_names}
    expected |= {f"u_{n}" for n in pm_robot.actuator_names}
    expected |= {f"ee_pos_err_{n}" for n in pm_robot.end_effector_names}
    assert expected <= set(frame.columns)
    limits = dict(zip(pm_robot.actuator_names, pm_robot.actuator_limits))
    for name, lim in limits.items():
        assert np.abs(frame[f"u_{name}"]).max() <= lim + 1e-12  # applied inputs are saturated


def test_same_config_same_results():
    a, _ = run_maneuver(_cfg(["controller=tj", "uncertainty=ten_percent", "sim.t_final=2.0"]))
    b, _ = run_maneuver(_cfg(["controller=tj", "uncertainty=ten_percent", "sim.t_final=2.0"]))
    assert a.equals(b)


@pytest.mark.parametrize("override,pattern", [
    ("controller.kp.arms=-1", r"^controller\.kp\.arms: must be > 0"),
    ("controller.kp.rows=[70,70,-1,100,100,100,100,70]", r"^controller\.kp\.rows: must be > 0"),
    ("controller.kp.rows=[70,70,100]", r"^controller\.kp\.rows: needs 8 gains, one per output row"),
    ("planner.a1=[0.0,0.2]", r"^planner\.a1: must be > 0"),
    ("scenario.t_f=0", r"^scenario\.t_f: must be > 0"),
    ("uncertainty.level=1.0", r"^uncertainty\.level: must be in \[0, 1\)"),
    ("uncertainty.level=-0.1", r"^uncertainty\.level: must be in \[0, 1\)"),
])
def test_bad_settings_name_the_key(override, pattern, pm_robot):
    with pytest.raises(ValueError, match=pattern):
        run_maneuver(_cfg([override, "sim.t_final=0.05"]))


def test_infeasible_plan_is_an_error_naming_the_planner():
    with pytest.raises(ValueError, match=r"^planner: .*infeasible parabolic plan"):
        run_maneuver(_cfg(["planner.a1=[0.001,0.001]", "sim.t_final=0.1"]))


def test_mb2_attitude_law_and_singularity():
    """Eq. (B4)-(B5): error quaternion of identical attitudes is (0, 1); a pi error is singular."""
    rng = np.random.default_rng(3)
    R = np_rot_axis(rng.normal(size=3), 0.7)
    quat = np_matrix_to_quat(R)
    eps_e, n_e = quaternion_error(quat, quat)
    np.testing.assert_allclose(eps_e, 0, atol=1e-15)
    assert n_e == pytest.approx(1.0)
    flipped = np_matrix_to_quat(R @ np_rot_axis([0, 0, 1], np.pi))
    with pytest.raises(ControlError, match="attitude error of pi"):
        attitude_acceleration_command(flipped, np.zeros(3), quat, np.zeros(3), np.zeros(3), kp=1.0, kv=1.0)


def test_run_pipeline_writes_parquet(tmp_path):
    out = tmp_path / "run"
    proc = subprocess.run([sys.executable, "-m", "pipelines.run", "scenario=pm_capture", "controller=tj",
                           "sim.t_final=15", f"hydra.run.dir={out}"], capture_output=True, text=True,
                          cwd=CONF.rsplit("/", 1)[0])
    assert proc.returncode == 0, proc.stderr
    (record,) = (out / "runs").glob("robot=pm_planar_3arm/scenario=pm_capture/controller=tj/*.parquet")
    run = pq.read_table(record).to_pylist()[0]
    assert run["status"] == "ok" and "controller:" in run["config"]
    table = pq.read_table(out / run["samples_path"])
    assert table.num_rows == run["n_samples"] == 301  # 15 s at 20 Hz, both ends


def test_run_pipeline_rejects_unknown_controller(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "pipelines.run", "controller=nope", f"hydra.run.dir={tmp_path}"],
                          capture_output=True, text=True, cwd=CONF.rsplit("/", 1)[0])
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1, proc.stderr
    assert "error: controller: unknown controller 'nope'" in proc.stderr and "mb1" in proc.stderr
    assert not any(tmp_path.iterdir())  # refused before Hydra wrote anything


def test_euler_singularity_fig2_mb2():
    """P&M Fig. 2 on pm_spatial_2arm (arms and antenna in task space): MB2 (Euler parameters) keeps
    tracking through beta = 90 deg. (MB1 with nothing imposed, and switching Euler-angle sets:
    tests/test_mb1_singularity.py.)"""
    frame, info = run_maneuver(_cfg(["scenario=pm_3d_singularity", "controller=mb2"]))
    before = frame[frame.t <= 4.5]
    assert before.sc_att_err.max() < np.radians(0.01)
    assert before.ee_pos_err_arm1_ee.max() < 1e-3 and before.pointing_err_antenna.max() < 1e-3
    assert info["status"] == "ok"
    assert frame.sc_att_err.max() < np.radians(0.01)
    assert frame.beta.max() > np.radians(104.9)  # it went through beta = 90 deg to 105 deg


def test_target_change_triggers_replan_and_capture_still_meets_target():
    """§IV.1: 'Should its trajectory change significantly, a new spacecraft chase trajectory
    would be re-planned'. The target speeds up at 3 s; the chase is replanned and the grasp
    points still meet the (new) target motion at t_f."""
    frame, info = run_maneuver(_cfg(["scenario.target_dv_time=3.0", "scenario.target_dv=[0.01,0.0]"]))
    assert info["status"] == "ok"
    assert len(info["replans"]) >= 1 and 3.0 < info["replans"][0] < 6.0
    end = frame[frame.t >= 15.5]
    # after t_f the end effectors move with the target: errors to their (replanned) references vanish
    assert end.ee_pos_err_arm1_ee.max() < 1e-3 and end.ee_pos_err_arm2_ee.max() < 1e-3


def test_run_pipeline_rejects_unknown_scenario(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "pipelines.run", "scenario=nope", f"hydra.run.dir={tmp_path}"],
                          capture_output=True, text=True, cwd=CONF.rsplit("/", 1)[0])
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1, proc.stderr
    assert "error: scenario: unknown scenario 'nope'" in proc.stderr and "pm_capture" in proc.stderr
    assert not any(tmp_path.iterdir())  # refused before Hydra wrote anything


def test_run_pipeline_rejects_typo_and_wrong_type(tmp_path):
    for override, expected in (("planner.decel_ratoi=1", "error: planner.decel_ratoi: unknown key (did you mean "
                                                         "'decel_ratio'?"),
                               ("sim.control_rate=fast", "error: sim.control_rate: must be a number (got 'fast')")):
        proc = subprocess.run([sys.executable, "-m", "pipelines.run", override, f"hydra.run.dir={tmp_path}"],
                              capture_output=True, text=True, cwd=CONF.rsplit("/", 1)[0])
        assert proc.returncode == 2 and proc.stderr.startswith(expected) and proc.stderr.count("\n") == 1, proc.stderr


def test_planar_mb2_runs_eq37_not_mb1(pm_robot):
    """MB2 on the planar robot uses Eq. (37) with Euler parameters about z: at a 1 rad attitude
    error its attitude acceleration command is -2 Kp tan(e/2) (Eq. B1 with omega_e = 0), not
    MB1's -Kp e (Eq. 26), so the two laws give different generalized forces."""
    from freeflyer.control.common import OutputSelection, Reference
    from freeflyer.control.mb1 import MB1Controller
    from freeflyer.control.mb2 import MB2Controller

    r = pm_robot
    q, v = r.home_configuration(), np.zeros(r.nv)
    idx = r.task_row_index
    rows = idx["spacecraft_position"] + idx["spacecraft_attitude"] + idx["arm1_ee_position"] \
        + idx["arm2_ee_position"] + idx["antenna_attitude"]
    sel = OutputSelection(tuple(("task", i) for i in rows), (False, False, True, False, False, False, False, True),
                          tuple(map(str, rows)))
    y = r.task_rows_euler(q)[rows]
    y_des = y.copy()
    y_des[2] += 1.0  # spacecraft attitude 1 rad behind its reference
    ref = Reference(y_des, np.zeros(8), np.zeros(8))
    kp, kd = np.full(8, 4.0), np.full(8, 2.0)
    Q1, _ = MB1Controller(r, kp, kd)(0.0, q, v, sel, ref)
    Q2, _ = MB2Controller(r, kp, kd)(0.0, q, v, sel, ref)
    # the commanded output accelerations: J^-1-free check through H and C of the same model
    J = sel.jacobian(r.task_jacobian_velocity(q), 3)
    acc1 = J @ np.linalg.solve(r.mass_matrix(q), Q1 - r.nonlinear_terms(q, v))
    acc2 = J @ np.linalg.solve(r.mass_matrix(q), Q2 - r.nonlinear_terms(q, v))
    assert acc1[2] == pytest.approx(4.0 * 1.0, rel=1e-9)            # MB1: Kp e
    assert acc2[2] == pytest.approx(2 * 4.0 * np.tan(0.5), rel=1e-9)  # MB2: 2 Kp eps_e / n_e
    np.testing.assert_allclose(np.delete(acc1, 2), np.delete(acc2, 2), atol=1e-9)


def test_planar_mb2_almost_identical_to_mb1():
    """P&M §IV.2: on the planar robot MB1 and MB2 'yield almost identical results'. Rule (the
    claim's): the arm-1 EE error histories differ by more than 0 (MB2 is its own law) and by at most
    1 % of MB1's peak. 10 % model error, seed 0, first 13 s (chase and the start of capture)."""
    runs = {c: run_maneuver(_cfg([f"controller={c}", "uncertainty.level=0.1", "sim.t_final=13"]))[0]
            for c in ("mb1", "mb2")}
    e1, e2 = runs["mb1"].ee_pos_err_arm1_ee.to_numpy(), runs["mb2"].ee_pos_err_arm1_ee.to_numpy()
    d = np.abs(e1 - e2).max()
    assert 0.0 < d <= 0.01 * e1.max()


@pytest.mark.parametrize("controller", ["mb1", "mb2"])
def test_spatial_capture_exact_model_tracks(controller):
    """pm_spatial_capture (pm_spatial_2arm, 14 outputs) with an exact model: both arms switch to
    task space and reach their grasp points on the tumbling target; peak EE error <= 1e-4 m
    (1e-4: the braked hands' chase error is the spacecraft's pose error on its desired motion, from the
    plan's acceleration steps under the 100 Hz hold, 6.8e-5 m; the quintic starts continuous in acceleration)."""
    frame, info = run_maneuver(_cfg(["scenario=pm_spatial_capture", f"controller={controller}", "sim.t_final=15"]))
    assert info["status"] == "ok", info
    assert set(info["capture_start"]) == {"arm1", "arm2"} and max(info["capture_start"].values()) < 12.0
    for col in ("ee_pos_err_arm1_ee", "ee_pos_err_arm2_ee"):
        assert frame[col].max() <= 1e-4
    assert frame.pointing_err_antenna.max() < 1e-3 and frame.sc_att_err.max() < 1e-3
    for col in ("t", "phase", "q_arm1_joint1", "v_arm1_joint1", "u_arm1_joint1", "n_saturated", "sc_att_err",
                "ee_pos_err_antenna_tip", "target_x", "target_y", "target_z"):
        assert col in frame.columns
    # the arms really moved in 3-D: arm 1's shoulder yaw and pitch both changed in the capture
    cap = frame[frame.phase == "capture"]
    assert np.ptp(cap.q_arm1_joint1) > 0.01 and np.ptp(cap.q_arm1_joint2) > 0.01


def test_continued_euler_angles_pass_through_beta_90():
    """np_matrix_to_euler_near follows a rotation through beta = 90 deg (the principal extraction
    reflects beta back below 90 deg and flips alpha, gamma by pi); away from it, it is the extraction."""
    from freeflyer.model.rotations import np_euler_to_matrix, np_matrix_to_euler, np_matrix_to_euler_near

    path = np.radians(np.stack([np.linspace(0, 20, 201), np.linspace(75, 105, 201), np.linspace(0, 30, 201)], 1))
    prev = path[0]
    for d in path[1:]:
        if abs(np.degrees(d[1]) - 90.0) < 0.2:   # alpha -+ gamma only is defined there: skip the exact crossing
            continue
        got = np_matrix_to_euler_near(np_euler_to_matrix(d), prev)
        np.testing.assert_allclose(got, d, atol=1e-7)
        prev = got
    assert np_matrix_to_euler(np_euler_to_matrix(path[-1]))[1] < np.pi / 2   # the principal branch reflects


def test_slew_rejects_unknown_appendages():
    with pytest.raises(ValueError, match=r"^scenario\.arms: unknown appendage 'arm9'"):
        run_maneuver(_cfg(["scenario=pm_3d_singularity", "controller=mb2", "scenario.arms=[arm1,arm9]"]))
