"""Chase and capture (P&M §III-IV): controllers, planner wiring, the run pipeline, bad input."""
import subprocess
import sys

import numpy as np
import pyarrow.parquet as pq
import pytest

from freeflyer.control.common import ControlError
from freeflyer.control.mb2 import attitude_acceleration_command, quaternion_error
from freeflyer.scenarios.maneuver import run_maneuver, validate_settings
from freeflyer.model.rotations import np_matrix_to_quat, np_rot_axis
from run_config import CONF, compose_run



_cfg = compose_run


@pytest.fixture(scope="module")
def exact_mb1():
    # Exact model, short horizon into the capture phase.
    return run_maneuver(_cfg(["controller=mb1", "sim.t_final=13.0"]))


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
    ("controller.kp=[70,70,-1,100,100,100,100,70]", r"^controller\.kp: must be > 0"),
    ("planner.a1=[0.0,0.2]", r"^planner\.a1: must be > 0"),
    ("scenario.t_f=0", r"^scenario\.t_f: must be > 0"),
    ("uncertainty.level=1.0", r"^uncertainty\.level: must be in \[0, 1\)"),
    ("uncertainty.level=-0.1", r"^uncertainty\.level: must be in \[0, 1\)"),
])
def test_bad_settings_name_the_key(override, pattern, pm_robot):
    with pytest.raises(ValueError, match=pattern):
        validate_settings(_cfg([override]), pm_robot.nv)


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
                           "sim.t_final=1.0", f"hydra.run.dir={out}"], capture_output=True, text=True,
                          cwd=CONF.rsplit("/", 1)[0])
    assert proc.returncode == 0, proc.stderr
    table = pq.read_table(out / "results.parquet")
    meta = table.schema.metadata
    assert meta[b"freeflyer.status"] == b"ok"
    assert b"controller:" in meta[b"freeflyer.config"]
    assert table.num_rows == 21  # 1 s at 20 Hz, both ends


def test_run_pipeline_rejects_unknown_controller(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "pipelines.run", "controller=nope", f"hydra.run.dir={tmp_path}"],
                          capture_output=True, text=True, cwd=CONF.rsplit("/", 1)[0])
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1, proc.stderr
    assert "error: controller: unknown controller 'nope'" in proc.stderr and "mb1" in proc.stderr
    assert not any(tmp_path.iterdir())  # refused before Hydra wrote anything


@pytest.mark.parametrize("controller", ["mb1", "mb2"])
def test_euler_singularity_fig2(controller):
    """P&M Fig. 2: through the beta = 90 deg representational singularity at 4.75 s MB1's
    attitude error grows (or MB1 fails), MB2 keeps tracking."""
    frame, info = run_maneuver(_cfg(["scenario=pm_3d_singularity", f"controller={controller}"]))
    before = frame[frame.t <= 4.5].sc_att_err.max()
    after = frame[frame.t >= 5.0].sc_att_err.max() if len(frame[frame.t >= 5.0]) else np.inf
    assert before < np.radians(0.01)  # both track before the singularity
    if controller == "mb1":
        assert info["status"] == "failed" or after > np.radians(1.0)
    else:
        assert info["status"] == "ok" and after < np.radians(0.01)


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
    for override, expected in (("planner.decel_ratoi=1", "Key 'decel_ratoi' not in 'PlannerConf'"),
                               ("sim.control_rate=fast", "could not be converted to Float")):
        proc = subprocess.run([sys.executable, "-m", "pipelines.run", override, f"hydra.run.dir={tmp_path}"],
                              capture_output=True, text=True, cwd=CONF.rsplit("/", 1)[0])
        assert proc.returncode != 0 and expected in proc.stderr, proc.stderr
