"""A user's own robots through the front door: ``robot=<file>`` (YAML or URDF) and ``robot=<name>``
from the user's own config folder, in ``freeflyer run`` (single and ``-m`` over robot files) and
``freeflyer fmu``, run with the venv's ``freeflyer`` command from an empty folder outside the
checkout; bad robot files refused in one line (exit 2, nothing written); the run id follows the
robot's content, not its path.

Until scenario kinds state what they need (issue 16, another part), ``pm_capture`` needs two arms
and an antenna named arm1, arm2, antenna and ``scenario.robot`` names the robot: the robots here
fit that, and the command lines set ``scenario.robot=${robot.name}``.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
import yaml

import freeflyer

FREEFLYER = shutil.which("freeflyer", path=str(Path(sys.executable).parent)) or shutil.which("freeflyer")
CHECKOUT = Path(__file__).resolve().parents[1]
SAME_ROBOT_NAME = "scenario.robot=${robot.name}"   # see the module docstring
SHORT = "sim.t_final=0.3"

# Two arms of two links and a one-link antenna, planar (pm_capture's shape), our own numbers.
PLANAR_ROBOT = """\
name: my_planar
planar: true
spacecraft: {mass: 80.0, inertia: 15.0, max_force: [25.0, 25.0], max_torque: 12.0}
appendages:
  - name: arm1
    r0: [0.6, -0.1, 0.0]
    links:
      - {name: arm1_upper, joint: arm1_shoulder, mass: 5.0, inertia: 0.6, l: [-0.45, 0.0, 0.0], r: [0.45, 0.0, 0.0], max_torque: 8.0, home_deg: 45.0}
      - {name: arm1_fore, joint: arm1_elbow, mass: 3.5, inertia: 0.3, l: [-0.45, 0.0, 0.0], r: [0.45, 0.0, 0.0], max_torque: 6.0, home_deg: 90.0}
  - name: arm2
    r0: [-0.6, -0.1, 0.0]
    links:
      - {name: arm2_upper, joint: arm2_shoulder, mass: 5.0, inertia: 0.6, l: [-0.45, 0.0, 0.0], r: [0.45, 0.0, 0.0], max_torque: 8.0, home_deg: 135.0}
      - {name: arm2_fore, joint: arm2_elbow, mass: 3.5, inertia: 0.3, l: [-0.45, 0.0, 0.0], r: [0.45, 0.0, 0.0], max_torque: 6.0, home_deg: -90.0}
  - name: antenna
    r0: [0.0, -0.5, 0.0]
    links:
      - {name: dish, joint: dish_joint, mass: 4.0, inertia: 1.5, l: [-0.2, 0.0, 0.0], r: [0.2, 0.0, 0.0], max_torque: 6.0, home_deg: 30.0}
home: {attitude_deg: -20.0}
"""

# A spatial one-arm robot as a URDF: base origin off its CM, a fixed mounting flange, revolute
# joints with rpy origins, a massless tool frame (the end effector).
ARM_URDF = """<?xml version="1.0"?>
<robot name="my_arm">
  <link name="bus"><inertial><origin xyz="0.02 0 -0.01" rpy="0 0 0.2"/><mass value="900"/>
    <inertia ixx="700" ixy="0" ixz="0" iyy="750" iyz="0" izz="900"/></inertial></link>
  <link name="flange"><inertial><origin xyz="0 0 0.02"/><mass value="5"/>
    <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/></inertial></link>
  <joint name="flange_fix" type="fixed"><parent link="bus"/><child link="flange"/><origin xyz="1.6 -1.6 0" rpy="0 0 -0.785"/></joint>
  <link name="turret"><inertial><origin xyz="0.1 0 0"/><mass value="15"/>
    <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.12" iyz="0" izz="0.12"/></inertial></link>
  <joint name="roll" type="revolute"><parent link="flange"/><child link="turret"/><origin xyz="0.05 0 0"/>
    <axis xyz="1 0 0"/><limit lower="-3.1" upper="3.1" effort="100" velocity="1"/></joint>
  <link name="upper"><inertial><origin xyz="1.0 0 0" rpy="0 0 0.1"/><mass value="40"/>
    <inertia ixx="0.2" ixy="0" ixz="0" iyy="14" iyz="0" izz="14"/></inertial></link>
  <joint name="shoulder" type="revolute"><parent link="turret"/><child link="upper"/><origin xyz="0.2 0 0" rpy="0.3 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-3.1" upper="3.1" effort="100" velocity="1"/></joint>
  <link name="fore"><inertial><origin xyz="1.0 0 0"/><mass value="30"/>
    <inertia ixx="0.15" ixy="0" ixz="0" iyy="10" iyz="0" izz="10"/></inertial></link>
  <joint name="elbow" type="continuous"><parent link="upper"/><child link="fore"/><origin xyz="2.0 0 0"/>
    <axis xyz="0 0 1"/><limit effort="80" velocity="1"/></joint>
  <link name="tool0"/>
  <joint name="tool_fix" type="fixed"><parent link="fore"/><child link="tool0"/><origin xyz="2.0 0 0"/></joint>
</robot>
"""


def _spatial_yaml(name: str, upper_mass: float = 45.0) -> str:
    """A spatial one-arm robot YAML (3 joints: the U&Y scenarios' joint lists fit it)."""
    return f"""\
name: {name}
spacecraft: {{mass: 1500.0, inertia: [1000.0, 1100.0, 1500.0], max_force: [80.0, 80.0, 80.0], max_torque: [400.0, 400.0, 400.0]}}
appendages:
  - name: arm
    r0: [2.0, -2.0, 0.0]
    end_effector: hand
    links:
      - {{name: l1, joint: j1, mass: 15.0, inertia: [0.1, 0.1, 0.1], l: [-0.1, 0.0, 0.0], r: [0.1, 0.0, 0.0], axis: [1.0, 0.0, 0.0], max_torque: 100.0}}
      - {{name: l2, joint: j2, mass: {upper_mass}, inertia: [0.2, 20.0, 20.0], l: [-1.1, 0.0, 0.0], r: [1.1, 0.0, 0.0], axis: [0.0, 0.0, 1.0], max_torque: 100.0, home_deg: -120.0}}
      - {{name: l3, joint: j3, mass: 40.0, inertia: [0.2, 18.0, 18.0], l: [-1.1, 0.0, 0.0], r: [1.1, 0.0, 0.0], axis: [0.0, 0.0, 1.0], max_torque: 100.0, home_deg: -80.0}}
"""


def freeflyer_cmd(cwd: Path, *args: str, env: dict | None = None) -> subprocess.CompletedProcess:
    """``freeflyer <args>`` run from ``cwd`` (outside the checkout)."""
    assert FREEFLYER, "the venv's freeflyer command"
    full_env = {**os.environ, **(env or {})}
    return subprocess.run([FREEFLYER, *args], cwd=cwd, capture_output=True, text=True, timeout=900, env=full_env)


@pytest.fixture(scope="module")
def work(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("user_robots")
    assert CHECKOUT not in folder.parents
    (folder / "my_planar.yaml").write_text(PLANAR_ROBOT)
    (folder / "my_arm.urdf").write_text(ARM_URDF)
    (folder / "arm_b.yaml").write_text(_spatial_yaml("arm_b"))
    conf = folder / "myconf" / "robot"
    conf.mkdir(parents=True)
    (conf / "mine.yaml").write_text(_spatial_yaml("mine"))
    return folder


def _record(out: Path) -> dict:
    table = freeflyer.load_run_table(out)
    assert len(table) == 1, table
    return table.iloc[0].to_dict()


def test_run_a_planar_robot_yaml(work):
    proc = freeflyer_cmd(work, "run", "robot=my_planar.yaml", "scenario=pm_capture", SAME_ROBOT_NAME, SHORT,
                         "hydra.run.dir=planar")
    row = _record(work / "planar")
    # 0.3 s of a 15 s capture: the run ends before the grasp (missed, exit 1) -- it ran on our robot
    assert row["status"] in ("ok", "missed"), (row["message"], proc.stderr)
    assert proc.returncode == (0 if row["status"] == "ok" else 1)
    assert row["robot_name"] == "my_planar" and row["robot_source"] == str(work / "my_planar.yaml")
    assert yaml.safe_load(row["config"])["robot"]["spacecraft"]["mass"] == 80.0


def test_run_a_urdf_then_fmu(work):
    proc = freeflyer_cmd(work, "run", "robot=my_arm.urdf", "scenario=uy_deploy", SAME_ROBOT_NAME, SHORT,
                         "hydra.run.dir=urdf")
    assert proc.returncode == 0, proc.stderr
    row = _record(work / "urdf")
    assert row["status"] == "ok" and row["robot_name"] == "my_arm"
    assert row["robot_source"] == str(work / "my_arm.urdf")
    # the run's robot is the URDF's content: the bus and the fixed flange merged, 905 kg
    assert yaml.safe_load(row["config"])["robot"]["spacecraft"]["mass"] == pytest.approx(905.0)
    proc = freeflyer_cmd(work, "fmu", "robot=my_arm.urdf", "fmu.out=arm.fmu")
    assert proc.returncode == 0, proc.stderr
    with zipfile.ZipFile(work / "arm.fmu") as fmu:
        description = fmu.read("modelDescription.xml").decode()
    for joint in ("roll", "shoulder", "elbow"):
        assert f"q_{joint}" in description


def test_sweep_over_robot_files_and_content_identity(work):
    sweep = freeflyer_cmd(work, "run", "-m", "robot=my_arm.urdf,arm_b.yaml", "scenario=uy_deploy", SAME_ROBOT_NAME,
                          SHORT, "hydra.sweep.dir=sweep")
    assert sweep.returncode == 0, sweep.stderr
    assert "sweep: 2 runs: 2 ok" in sweep.stdout
    table = freeflyer.load_run_table(work / "sweep").set_index("robot_name")
    assert sorted(table.index) == ["arm_b", "my_arm"]
    assert table.loc["arm_b", "robot_source"] == str(work / "arm_b.yaml")
    # the same content at another path is the same run (skipped as complete); an edit is a new run
    other = work / "elsewhere"
    other.mkdir()
    shutil.copy(work / "arm_b.yaml", other / "copy_of_b.yaml")
    again = freeflyer_cmd(work, "run", "-m", "robot=elsewhere/copy_of_b.yaml", "scenario=uy_deploy", SAME_ROBOT_NAME,
                          SHORT, "hydra.sweep.dir=sweep")
    assert again.returncode == 0 and "1 skipped (complete)" in again.stdout, again.stdout
    (other / "copy_of_b.yaml").write_text(_spatial_yaml("arm_b", upper_mass=46.0))
    edited = freeflyer_cmd(work, "run", "-m", "robot=elsewhere/copy_of_b.yaml", "scenario=uy_deploy", SAME_ROBOT_NAME,
                           SHORT, "hydra.sweep.dir=sweep")
    assert edited.returncode == 0 and "0 skipped" in edited.stdout, edited.stdout
    table = freeflyer.load_run_table(work / "sweep")
    b_runs = table[table.robot_name == "arm_b"]
    assert len(b_runs) == 2 and b_runs.run.nunique() == 2
    assert set(b_runs.robot_source) == {str(work / "arm_b.yaml"), str(other / "copy_of_b.yaml")}


def test_robot_from_the_users_config_folder(work):
    """``robot=mine`` from the user's folder: hydra.searchpath, --config-dir and FREEFLYER_CONFIG_PATH."""
    conf = work / "myconf"
    for route, env in (([f"hydra.searchpath=[file://{conf}]"], None), (["--config-dir", str(conf)], None),
                       ([], {"FREEFLYER_CONFIG_PATH": str(conf)})):
        proc = freeflyer_cmd(work, "run", "robot=mine", *route, "--cfg", "job", env=env)
        assert proc.returncode == 0, (route, proc.stderr)
        assert yaml.safe_load(proc.stdout)["robot"]["name"] == "mine"
    proc = freeflyer_cmd(work, "run", "robot=mine", "scenario=uy_deploy", SAME_ROBOT_NAME, SHORT, "hydra.run.dir=mine",
                         env={"FREEFLYER_CONFIG_PATH": str(conf)})
    assert proc.returncode == 0, proc.stderr
    assert _record(work / "mine")["robot_source"] == str(conf / "robot" / "mine.yaml")
    # the pre-check knows the user's folder: an unknown name lists both folders' robots
    proc = freeflyer_cmd(work, "run", "robot=mien", env={"FREEFLYER_CONFIG_PATH": str(conf)})
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1
    assert "conf/robot has pm_planar_3arm" in proc.stderr and f"{conf / 'robot'} has mine" in proc.stderr


def _bad_files(work: Path) -> dict[str, tuple[str, str]]:
    bad = work / "bad"
    bad.mkdir(exist_ok=True)
    (bad / "slider.urdf").write_text(ARM_URDF.replace('name="elbow" type="continuous"', 'name="elbow" type="prismatic"'))
    (bad / "loop.urdf").write_text(ARM_URDF.replace("</robot>", '<joint name="loop" type="continuous"><parent link="fore"/>'
                                                    '<child link="upper"/><limit effort="1"/></joint></robot>'))
    (bad / "scenario.yaml").write_text("name: pm_capture\nkind: capture\n")
    (bad / "notes.txt").write_text("hello\n")
    return {"slider": ("bad/slider.urdf", "joint 'elbow': a prismatic joint cannot be represented"),
            "loop": ("bad/loop.urdf", "link 'upper': child of joints 'shoulder' and 'loop' (a closed loop"),
            "missing": ("bad/absent.yaml", "cannot read robot file (no such file"),
            "not_a_robot": ("bad/scenario.yaml", "kind: unknown key"),
            "not_a_robot_file": ("bad/notes.txt", "not a robot file")}


@pytest.mark.parametrize("case", ["slider", "loop", "missing", "not_a_robot", "not_a_robot_file"])
def test_bad_robot_file_is_one_line_exit_2_nothing_written(work, case):
    path, words = _bad_files(work)[case]
    before = sorted(p.name for p in work.iterdir())
    proc = freeflyer_cmd(work, "run", f"robot={path}", f"hydra.run.dir=out_{case}")
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2 and len(lines) == 1, proc.stderr
    assert lines[0].startswith(f"error: {work / path}: ") and words in lines[0], lines[0]
    assert sorted(p.name for p in work.iterdir()) == before


def test_robot_paths_made_absolute_before_hydra(tmp_path, monkeypatch):
    """Relative to the current folder, ``~`` expanded, in single choices and sweep lists; names,
    sweep functions and other keys untouched."""
    from freeflyer.pipelines.robots import absolute_robot_args, is_robot_path

    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    args = ["robot=a.yaml,~/r/b.urdf,pm_planar_3arm", "-m", "scenario=x.yaml", "robot=choice(a.yaml,b.yaml)"]
    assert absolute_robot_args(args, cwd=tmp_path / "cwd") == [
        f"robot={tmp_path / 'cwd' / 'a.yaml'},{tmp_path / 'home' / 'r' / 'b.urdf'},pm_planar_3arm",
        "-m", "scenario=x.yaml", "robot=choice(a.yaml,b.yaml)"]
    assert not is_robot_path("uy_3dof") and is_robot_path("./x") and is_robot_path("sub/x")


def test_precheck_lists_every_config_folder(tmp_path, monkeypatch):
    from freeflyer.pipelines import CONF_DIR
    from freeflyer.pipelines.overrides import override_problem
    from freeflyer.pipelines.robots import config_dirs

    for name in ("env", "cd", "sp"):
        (tmp_path / name / "robot").mkdir(parents=True)
        (tmp_path / name / "robot" / f"{name}_bot.yaml").write_text(_spatial_yaml(f"{name}_bot"))
    monkeypatch.setenv("FREEFLYER_CONFIG_PATH", str(tmp_path / "env"))
    args = ["--config-dir", str(tmp_path / "cd"), f"hydra.searchpath=[file://{tmp_path / 'sp'}]"]
    dirs = config_dirs(args, CONF_DIR)
    assert dirs == [Path(CONF_DIR), tmp_path / "env", tmp_path / "cd", tmp_path / "sp"]
    for name in ("env", "cd", "sp"):
        assert override_problem([*args, f"robot={name}_bot"], dirs) is None
    problem = override_problem([*args, "robot=nobody"], dirs)
    for name in ("env", "cd", "sp"):
        assert f"{tmp_path / name / 'robot'} has {name}_bot" in problem
