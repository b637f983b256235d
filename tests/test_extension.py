"""Your own controller and scenario kind through the route the built-ins use (``_target_``), and the
built-in scenario kinds on robots of a user's own (issue 16).

The command-line tests run the installed ``freeflyer`` command from a temporary folder outside the
checkout, with the user's module on ``PYTHONPATH`` and the user's config folder on ``hydra.searchpath``.
"""
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from freeflyer.results.dataset import load_run_table
from freeflyer.scenarios.maneuver import run_maneuver, validate_settings
from freeflyer.model.robot import describe_robot
from run_config import compose_run

REPO = Path(__file__).resolve().parents[1]
FREEFLYER = Path(sys.executable).with_name("freeflyer")

# A planar servicer of the user's: two 2-link arms, no antenna (7 DOF), masses unlike the paper's.
TWO_ARM_PLANAR = """
name: twoarm
planar: true
spacecraft: {name: bus, mass: 60.0, inertia: 12.0, max_force: [25.0, 25.0], max_torque: 12.0}
appendages:
  - name: left
    r0: [0.5, -0.1, 0.0]
    mount_rpy_deg: [0.0, 0.0, 0.0]
    end_effector: left_hand
    links:
      - {name: left_upper, joint: left_shoulder, mass: 4.0, inertia: 0.5, l: [-0.5, 0.0, 0.0], r: [0.5, 0.0, 0.0], max_torque: 8.0, home_deg: 45.0}
      - {name: left_fore, joint: left_elbow, mass: 3.0, inertia: 0.25, l: [-0.5, 0.0, 0.0], r: [0.5, 0.0, 0.0], max_torque: 6.0, home_deg: 90.0}
  - name: right
    r0: [-0.5, -0.1, 0.0]
    mount_rpy_deg: [0.0, 0.0, 0.0]
    end_effector: right_hand
    links:
      - {name: right_upper, joint: right_shoulder, mass: 4.0, inertia: 0.5, l: [-0.5, 0.0, 0.0], r: [0.5, 0.0, 0.0], max_torque: 8.0, home_deg: 135.0}
      - {name: right_fore, joint: right_elbow, mass: 3.0, inertia: 0.25, l: [-0.5, 0.0, 0.0], r: [0.5, 0.0, 0.0], max_torque: 6.0, home_deg: -90.0}
home: {cm_position: [0.0, 0.0], attitude_deg: -30.0}
"""

# A spatial satellite of the user's with one 3-joint arm (names, masses and lengths unlike uy_3dof).
ONE_ARM_SPATIAL = """
name: onearm
planar: false
spacecraft: {name: sat, mass: 1500.0, inertia: [1000.0, 1100.0, 1500.0], max_force: [100.0, 100.0, 100.0], max_torque: [500.0, 500.0, 500.0]}
appendages:
  - name: manip
    r0: [2.0, -2.0, 0.0]
    mount_rpy_deg: [0.0, 0.0, 0.0]
    end_effector: tool
    links:
      - {name: m1, joint: j1, mass: 15.0, inertia: [0.1, 0.1, 0.1], l: [-0.1, 0.0, 0.0], r: [0.1, 0.0, 0.0], axis: [1.0, 0.0, 0.0], max_torque: 100.0, home_deg: 0.0}
      - {name: m2, joint: j2, mass: 40.0, inertia: [0.2, 20.0, 20.0], l: [-1.2, 0.0, 0.0], r: [1.2, 0.0, 0.0], axis: [0.0, 0.0, 1.0], max_torque: 100.0, home_deg: -120.0}
      - {name: m3, joint: j3, mass: 40.0, inertia: [0.2, 20.0, 20.0], l: [-1.2, 0.0, 0.0], r: [1.2, 0.0, 0.0], axis: [0.0, 0.0, 1.0], max_torque: 100.0, home_deg: -80.0}
home: {cm_position: [0.0, 0.0, 0.0], attitude_rpy_deg: [0.0, 0.0, 0.0]}
"""

# A spatial servicer with two 6-joint arms (turret yaw, shoulder and elbow pitch, wrist roll-pitch-roll)
# and no antenna: 18 DOF.
TWO_SIX_DOF_SPATIAL = """
name: sixdof
planar: false
spacecraft: {name: bus, mass: 50.0, inertia: [8.0, 9.0, 10.0], max_force: [20.0, 20.0, 20.0], max_torque: [10.0, 10.0, 10.0]}
appendages:
  - name: port
    r0: [0.5, 0.0, 0.0]
    mount_rpy_deg: [0.0, 0.0, 0.0]
    end_effector: port_ee
    links:
      - {name: port_l1, joint: port_j1, mass: 1.0, inertia: [0.002, 0.002, 0.002], l: [-0.05, 0.0, 0.0], r: [0.05, 0.0, 0.0], axis: [0.0, 0.0, 1.0], max_torque: 7.0, home_deg: 45}
      - {name: port_l2, joint: port_j2, mass: 4.0, inertia: [0.05, 0.5, 0.5], l: [-0.5, 0.0, 0.0], r: [0.5, 0.0, 0.0], axis: [0.0, 1.0, 0.0], max_torque: 7.0, home_deg: -30.0}
      - {name: port_l3, joint: port_j3, mass: 3.0, inertia: [0.025, 0.25, 0.25], l: [-0.4, 0.0, 0.0], r: [0.4, 0.0, 0.0], axis: [0.0, 1.0, 0.0], max_torque: 5.0, home_deg: 90.0}
      - {name: port_l4, joint: port_j4, mass: 0.5, inertia: [0.002, 0.002, 0.002], l: [-0.05, 0.0, 0.0], r: [0.05, 0.0, 0.0], axis: [1.0, 0.0, 0.0], max_torque: 3.0, home_deg: 0.0}
      - {name: port_l5, joint: port_j5, mass: 0.5, inertia: [0.002, 0.002, 0.002], l: [-0.05, 0.0, 0.0], r: [0.05, 0.0, 0.0], axis: [0.0, 1.0, 0.0], max_torque: 3.0, home_deg: 20.0}
      - {name: port_l6, joint: port_j6, mass: 0.3, inertia: [0.001, 0.001, 0.001], l: [-0.05, 0.0, 0.0], r: [0.05, 0.0, 0.0], axis: [1.0, 0.0, 0.0], max_torque: 3.0, home_deg: 0.0}
  - name: starboard
    r0: [-0.5, 0.0, 0.0]
    mount_rpy_deg: [0.0, 0.0, 180.0]
    end_effector: starboard_ee
    links:
      - {name: starboard_l1, joint: starboard_j1, mass: 1.0, inertia: [0.002, 0.002, 0.002], l: [-0.05, 0.0, 0.0], r: [0.05, 0.0, 0.0], axis: [0.0, 0.0, 1.0], max_torque: 7.0, home_deg: -45}
      - {name: starboard_l2, joint: starboard_j2, mass: 4.0, inertia: [0.05, 0.5, 0.5], l: [-0.5, 0.0, 0.0], r: [0.5, 0.0, 0.0], axis: [0.0, 1.0, 0.0], max_torque: 7.0, home_deg: -30.0}
      - {name: starboard_l3, joint: starboard_j3, mass: 3.0, inertia: [0.025, 0.25, 0.25], l: [-0.4, 0.0, 0.0], r: [0.4, 0.0, 0.0], axis: [0.0, 1.0, 0.0], max_torque: 5.0, home_deg: 90.0}
      - {name: starboard_l4, joint: starboard_j4, mass: 0.5, inertia: [0.002, 0.002, 0.002], l: [-0.05, 0.0, 0.0], r: [0.05, 0.0, 0.0], axis: [1.0, 0.0, 0.0], max_torque: 3.0, home_deg: 0.0}
      - {name: starboard_l5, joint: starboard_j5, mass: 0.5, inertia: [0.002, 0.002, 0.002], l: [-0.05, 0.0, 0.0], r: [0.05, 0.0, 0.0], axis: [0.0, 1.0, 0.0], max_torque: 3.0, home_deg: 20.0}
      - {name: starboard_l6, joint: starboard_j6, mass: 0.3, inertia: [0.001, 0.001, 0.001], l: [-0.05, 0.0, 0.0], r: [0.05, 0.0, 0.0], axis: [1.0, 0.0, 0.0], max_torque: 3.0, home_deg: 0.0}
home: {cm_position: [0.0, 0.0, 0.0], attitude_rpy_deg: [0.0, 0.0, -30.0]}
"""

# A user controller module: MB1 unchanged in mode "ok" (so its samples must equal mb1's: the same
# code path), a documented ControllerFailure, a crash, and a non-finite command.
USER_CONTROLLER = '''
import numpy as np
from freeflyer.control.mb1 import MB1Controller
from freeflyer.control.protocol import ControllerFailure, check_params


class Probe(MB1Controller):
    @classmethod
    def from_config(cls, model, config, context):
        params = check_params(config["params"], {"mode": "ok | fail | crash | nonfinite"})
        ctrl = super().from_config(model, {**config, "params": {}}, context)
        ctrl.mode = params.get("mode", "ok")
        return ctrl

    def __call__(self, t, q, v, selection, reference, dt):
        Q, e = super().__call__(t, q, v, selection, reference, dt)
        if t >= 0.2 and self.mode == "fail":
            raise ControllerFailure("probe gave up")
        if t >= 0.2 and self.mode == "crash":
            raise KeyError("probe bug")
        if t >= 0.2 and self.mode == "nonfinite":
            Q = Q * np.nan
        return Q, e
'''

PROBE_YAML = """
_target_: userctl.Probe
name: probe
kp: {spacecraft_position: 70, spacecraft_attitude: 100, arms: 100, pointing: 70, braked: 100}
kd: {spacecraft_position: 15, spacecraft_attitude: 15, arms: 15, pointing: 15, braked: 15}
params: {mode: ok}
"""


def _user_folder(tmp_path: Path) -> Path:
    conf = tmp_path / "myconf"
    (conf / "controller").mkdir(parents=True)
    (conf / "robot").mkdir()
    (conf / "controller" / "probe.yaml").write_text(PROBE_YAML)
    (conf / "robot" / "twoarm.yaml").write_text(TWO_ARM_PLANAR)
    (tmp_path / "userctl.py").write_text(USER_CONTROLLER)
    return conf


def _freeflyer(args, cwd: Path, timeout=900) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(cwd), "PATH": f"{FREEFLYER.parent}{os.pathsep}{os.environ['PATH']}"}
    return subprocess.run([str(FREEFLYER), *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)


def _readme_block(tag: str) -> str:
    text = (REPO / "README.md").read_text()
    m = re.search(rf"<!-- test: {tag} -->\s*```bash\n(.*?)```", text, re.S)   # <!-- test: own-controller -->, <!-- test: own-scenario -->
    assert m, f"README has no bash block marked test: {tag}"
    return m.group(1)


def _run_readme(tag: str, tmp_path: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "PATH": f"{FREEFLYER.parent}{os.pathsep}{os.environ['PATH']}"}
    env.pop("PYTHONPATH", None)
    return subprocess.run(["bash", "-e", "-c", _readme_block(tag)], cwd=tmp_path, env=env, capture_output=True,
                          text=True, timeout=1200)


# ------------------------------------------------------------------------------ README, verbatim
def test_readme_own_controller_runs_alone_and_in_a_sweep(tmp_path):
    done = _run_readme("own-controller", tmp_path)
    assert done.returncode == 0, done.stderr[-2000:]
    single = load_run_table(tmp_path / "out" / "jtpd")
    assert list(single.status) == ["ok"] and list(single.controller_name) == ["jtpd"]
    assert list(single.controller_target) == ["mycontrol.JacobianTransposePD"]
    sweep = load_run_table(tmp_path / "out" / "sweep").set_index("controller_name")
    assert set(sweep.index) == {"jtpd", "tj"} and (sweep.status == "ok").all()
    assert sweep.loc["tj", "controller_target"] == "freeflyer.control.tj.TJController"   # the same route
    # the user's run is the same run as the sweep's job of it: one run id for one config
    assert sweep.loc["jtpd", "run"] == single.run.iloc[0]


def test_readme_own_scenario_runs_and_keeps_station(tmp_path):
    done = _run_readme("own-scenario", tmp_path)
    assert done.returncode == 0, done.stderr[-2000:]
    table = load_run_table(tmp_path / "out" / "station")
    assert list(table.status) == ["ok"] and list(table.scenario_target) == ["myscenario.StationKeeping"]
    samples = pd.concat(pd.read_parquet(p) for p in (tmp_path / "out" / "station" / "samples").rglob("*.parquet"))
    err = samples.sort_values("t").sc_pos_err.to_numpy()
    assert err[0] == 0.0 and err.max() > 5e-4   # pushed away (0.9 mm at 0.02 m/s), then brought back (the missed rule: 1 cm)
    assert err[-1] < 1e-2


# ------------------------------------------------------------------------------ user controller
def test_user_controller_statuses_in_a_sweep_match_the_builtins(tmp_path):
    """ok / ControllerFailure / crash / non-finite command -> ok / failed / error / failed, as the
    built-ins' (closed_loop.py); a _target_ that does not import is recorded failed; and the user's
    MB1 subclass gives exactly mb1's samples: it runs through the same code path."""
    conf = _user_folder(tmp_path)
    done = _freeflyer(["run", "-m", "controller=probe", "controller.params.mode=ok,fail,crash,nonfinite",
                       f"hydra.searchpath=[file://{conf}]", "sim.t_final=0.5", "hydra.sweep.dir=sw"], tmp_path)
    assert done.returncode == 1, done.stderr[-2000:]   # not every run ended ok
    table = load_run_table(tmp_path / "sw")
    status = {}
    for _, row in table.iterrows():
        mode = yaml.safe_load(row.config)["controller"]["params"]["mode"]
        status[mode] = (row.status, row.message)
    # 0.5 s ends in pm_capture's chase: a controller that runs to the end is recorded missed (the
    # task not started), as mb1 is; failures keep their own statuses
    assert {m: s for m, (s, _) in status.items()} == {"ok": "missed", "fail": "failed", "crash": "error",
                                                     "nonfinite": "failed"}
    assert "probe gave up" in status["fail"][1]
    assert "KeyError" in status["crash"][1] and "probe bug" in status["crash"][1]
    assert "not finite" in status["nonfinite"][1]

    ok_run = table[table.status == "missed"].run.iloc[0]
    user = pd.concat(pd.read_parquet(p) for p in (tmp_path / "sw" / "samples").rglob(f"{ok_run}.parquet"))
    builtin, info = run_maneuver(compose_run(["controller=mb1", "sim.t_final=0.5"]))
    assert info["status"] == "missed" and "task not started" in info["message"]
    cols = [c for c in builtin.columns if c.startswith(("q_", "v_", "u_"))]
    np.testing.assert_array_equal(user.sort_values("t")[cols].to_numpy(float), builtin[cols].to_numpy(float))

    bad = _freeflyer(["run", "-m", "controller=probe,tj", "controller._target_=userctl.Nope",
                      f"hydra.searchpath=[file://{conf}]", "sim.t_final=0.5", "hydra.sweep.dir=sw2"], tmp_path)
    assert bad.returncode == 1
    table = load_run_table(tmp_path / "sw2")
    assert (table.status == "failed").all() and len(table) == 2
    assert table.message.str.contains("controller._target_: cannot import 'userctl.Nope'", regex=False).all()


def test_target_that_does_not_import_and_robot_that_lacks_are_one_line(tmp_path):
    """Single runs: exit 2, one line, nothing written -- the robot's refusal before any compiling."""
    conf = _user_folder(tmp_path)
    cases = [(["controller._target_=nomodule.Controller"],
              "error: controller._target_: cannot import 'nomodule.Controller' (ModuleNotFoundError: "
              "No module named 'nomodule')"),
             (["robot=uy_3dof", "scenario=pm_capture"],
              "error: robot 'uy_3dof' cannot run scenario pm_capture: needs a planar robot (uy_3dof is spatial)"),
             (["robot=twoarm", "scenario=uy_deploy", f"hydra.searchpath=[file://{conf}]"],
              "error: robot 'twoarm' cannot run scenario uy_deploy: needs a spatial robot (twoarm is planar)")]
    for k, (args, line) in enumerate(cases):
        out = tmp_path / f"out{k}"
        done = _freeflyer(["run", *args, f"hydra.run.dir={out}"], tmp_path)
        assert done.returncode == 2, done.stderr
        assert done.stderr.strip() == line
        assert not out.exists()


# ------------------------------------------------------------------------------ what a kind needs
def _robot(text):
    return yaml.safe_load(text)


@pytest.mark.parametrize("scenario,robot,expected", [
    ("pm_capture", "uy_3dof", "robot 'uy_3dof' cannot run scenario pm_capture: needs a planar robot (uy_3dof is spatial)"),
    ("pm_spatial_capture", ONE_ARM_SPATIAL, "robot 'onearm' cannot run scenario pm_spatial_capture: needs two arms "
     "of at least 3 joints to capture with (onearm has manip (3 joints))"),
    ("uy_deploy", "pm_planar_3arm", "robot 'pm_planar_3arm' cannot run scenario uy_deploy: needs a spatial robot "
     "(pm_planar_3arm is planar)"),
    ("uy_cyclic", "pm_spatial_2arm", "scenario.waypoints_deg[0]: needs 8 joint angles (deg), one per joint of robot "
     "pm_spatial_2arm (arm1 (3 joints), arm2 (3 joints), antenna (2 joints)) (got 3: [0.0, -90.0, 90.0])"),
    ("uy_capture", "pm_spatial_2arm", "robot 'pm_spatial_2arm' cannot run scenario uy_capture: needs one arm of 3 "
     "joints and no other appendage (RMRC inverts the 3 x 3 generalized Jacobian; pm_spatial_2arm has arm1 "
     "(3 joints), arm2 (3 joints), antenna (2 joints))"),
])
def test_robot_that_lacks_what_the_scenario_needs_is_refused_before_compiling(monkeypatch, scenario, robot, expected):
    import freeflyer.scenarios.maneuver as maneuver

    def no_compile(*a, **k):
        raise AssertionError("a model was compiled before the robot was checked")

    monkeypatch.setattr(maneuver, "Robot", no_compile)
    cfg = compose_run([f"scenario={scenario}"] + ([f"robot={robot}"] if "\n" not in robot else []))
    if "\n" in robot:
        cfg["robot"] = _robot(robot)
    with pytest.raises(ValueError) as err:
        run_maneuver(cfg)
    assert str(err.value) == expected


def test_controller_of_the_wrong_level_is_one_line():
    with pytest.raises(ValueError, match=r"^controller: scenario 'uy_capture' \(line\) runs rate-level control .*"
                                         r"controller 'mb2' \(freeflyer\.control\.mb2\.MB2Controller\) is torque-level"):
        validate_settings(compose_run(["scenario=uy_capture", "controller=mb2"]))


def test_pm_capture_on_a_two_arm_planar_robot_without_antenna():
    """P&M §IV on the user's 7-DOF robot: roles from its structure (left, mounted on +x, takes the +x
    grasp point), MB1's per-group gains expanded to its 7 outputs, both hands at their grasp points."""
    cfg = compose_run(["scenario=pm_capture", "controller=mb1"])
    cfg["robot"] = _robot(TWO_ARM_PLANAR)
    kind, _ = validate_settings(cfg)
    assert kind.roles == (("left", "right"), (), ())
    frame, info = run_maneuver(cfg)
    assert info["status"] == "ok", info["message"]
    assert set(info["capture_start"]) == {"left", "right"}
    assert {"ee_pos_err_left_hand", "ee_pos_err_right_hand"} <= set(frame.columns)
    assert not [c for c in frame.columns if "antenna" in c]
    final = frame.iloc[-1]
    # 0.1 m: the grasp half width, the scenario's "achieved" rule; the controller leaves mm
    assert final.ee_pos_err_left_hand < 0.01 and final.ee_pos_err_right_hand < 0.01
    assert {"u_left_shoulder", "u_right_elbow"} <= set(frame.columns)


@pytest.mark.parametrize("scenario", ["uy_capture_3axis", "uy_deploy"])
def test_uy_scenarios_on_a_one_arm_spatial_robot(scenario):
    cfg = compose_run([f"scenario={scenario}"])
    cfg["robot"] = _robot(ONE_ARM_SPATIAL)
    frame, info = run_maneuver(cfg)
    assert info["status"] == "ok", info["message"]
    final = frame.iloc[-1]
    if scenario == "uy_deploy":   # the joints reach the last waypoint (0, 0, 0) deg; the base reacted
        assert max(abs(final[f"q_{j}"]) for j in ("j1", "j2", "j3")) < 1e-9
        assert frame.base_rotation.max() > 1e-3
    else:   # the hand ends on the line's end, the base held (3-axis control, U&Y Eq. 28-31)
        assert final.ee_pos_err_tool < 1e-3
        assert frame.base_rotation.max() < 1e-6
    # U&Y §III: free floating, no external force: the linear momentum stays zero
    assert np.abs(frame[["p_x", "p_y", "p_z"]].to_numpy()).max() < 1e-6


def test_pm_spatial_capture_on_a_robot_with_two_6_joint_arms():
    """Position capture with 6-joint arms: the hand placed by the first three joints, the wrist
    held at home (the square output Jacobian of Eq. 21 without orientation control); both hands
    end on their grasp points of the tumbling target."""
    cfg = compose_run(["scenario=pm_spatial_capture", "controller=mb1", "sim.t_final=15"])   # to t_f: else missed
    cfg["robot"] = _robot(TWO_SIX_DOF_SPATIAL)
    kind, _ = validate_settings(cfg)
    assert kind.roles == (("port", "starboard"), (), ())
    frame, info = run_maneuver(cfg)
    assert info["status"] == "ok", info["message"]
    assert set(info["capture_start"]) == {"port", "starboard"} and min(info["capture_start"].values()) < 11.5
    capture = frame[frame.phase == "capture"]
    assert len(capture) > 5
    # wrist joints held at home through the capture (joint-space rows of the selection)
    for arm in ("port", "starboard"):
        for j in (4, 5, 6):
            col = f"q_{arm}_j{j}"
            assert np.abs(capture[col] - frame[col].iloc[0]).max() < 1e-2, col
    # 1e-3 m: the hands follow their quintics to the grasp points (MB1 with the exact model)
    assert capture[["ee_pos_err_port_ee", "ee_pos_err_starboard_ee"]].to_numpy().max() < 1e-3
