"""The `freeflyer` command and bad input: every refused input is one line naming the key or
file and what is allowed, exit status 2, and nothing written.

Most cases call the library or the app in-process (each Hydra subprocess costs 1-2 s); the
command itself, its shell completion and a real SIGKILL of a sweep run as subprocesses."""
from __future__ import annotations

import copy
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from freeflyer import builtin_robot_names
import yaml

from freeflyer.cli import main as cli_main
from freeflyer.model.description import parse_robot
from freeflyer.pipelines import CONF_DIR
from freeflyer.pipelines.overrides import override_problem
from freeflyer.scenarios.maneuver import SLEW_TOLERANCE_RAD, _with_task_outcome, run_maneuver, task_tolerances
from run_config import compose_run

ROOT = Path(__file__).resolve().parents[1]
FREEFLYER = shutil.which("freeflyer", path=str(Path(sys.executable).parent)) or shutil.which("freeflyer")


def _refused(capsys, argv, monkeypatch, cwd):
    """Run ``freeflyer <argv>`` in-process from ``cwd``: (exit code, stderr lines)."""
    monkeypatch.chdir(cwd)
    monkeypatch.setattr(sys, "argv", ["freeflyer", *argv])
    with pytest.raises(SystemExit) as exc:
        cli_main()
    err = capsys.readouterr().err.strip().splitlines()
    return exc.value.code, err


# --------------------------------------------------------------------------- command line
@pytest.mark.parametrize("args,expected", [
    (["scenario=null"], "scenario: a scenario is required, got 'null' (conf/scenario has "),
    (["robot=nope"], f"robot: unknown robot 'nope' (conf/robot has {', '.join(builtin_robot_names())}"),
    (["controller=nope"], "controller: unknown controller 'nope' (conf/controller has mb1, mb2, rmrc, tj)"),
    (["-m", "hydra.sweep.dir={file}/sweep"], "hydra.sweep.dir={file}/sweep: {file} is a file, not a folder"),
    (["hydra.run.dir={file}/x/y"], "hydra.run.dir={file}/x/y: {file} is a file, not a folder"),
])
def test_override_problems_are_one_line(tmp_path, args, expected):
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    args = [a.format(file=blocker) for a in args]
    problem = override_problem(args, CONF_DIR)
    assert problem.startswith(expected.format(file=blocker)) and "\n" not in problem, problem


def test_override_problem_empty_group_file_and_good_lines(tmp_path):
    conf = tmp_path / "conf"
    shutil.copytree(CONF_DIR, conf)
    (conf / "robot" / "empty.yaml").write_text("# nothing here\n")
    assert override_problem(["robot=empty"], conf) == \
        "robot=empty: conf/robot/empty.yaml is empty (a robot config is a mapping of its keys)"
    good = ["scenario=uy_capture", "-m", "controller=mb1,tj", "+experiment=uncertainty_study",
            "uncertainty.seed=range(3)", f"hydra.sweep.dir={tmp_path}/new/dir", "sim.t_final=1"]
    assert override_problem(good, conf) is None
    # in a sweep a bad choice is the sweeper's: it records that job failed and runs the rest (test_sweep.py)
    assert override_problem(["-m", "controller=mb1,nope"], conf) is None


def test_run_refuses_bad_settings_with_one_line_and_writes_nothing(tmp_path, capsys, monkeypatch):
    """Through the app: library validation (a short list) -> exit 2, one line, no run folder."""
    out = tmp_path / "run"
    code, err = _refused(capsys, ["run", "scenario.x_obj0=[3.0]", f"hydra.run.dir={out}"], monkeypatch, tmp_path)
    assert code == 2 and err == ["error: scenario.x_obj0: needs 2 coordinates (m, spacecraft frame) (got 1: [3.0])"]
    assert not out.exists()  # Hydra's .hydra/ copy is removed with the folder it made
    code, err = _refused(capsys, ["run", "scenario=null", f"hydra.run.dir={out}"], monkeypatch, tmp_path)
    assert code == 2 and len(err) == 1 and err[0].startswith("error: scenario: a scenario is required")
    assert list(tmp_path.iterdir()) == []


def test_report_and_paper_arguments(tmp_path, capsys, monkeypatch):
    afile = tmp_path / "afile"
    afile.write_text("x")
    (tmp_path / "res").mkdir()
    cases = [
        (["report", f"results={tmp_path / 'res'}", f"out={tmp_path / 'o'}", "gif_frames=abc"],
         "error: gif_frames: must be an integer (got 'abc')"),  # the schema's type check
        (["report", f"results={tmp_path / 'res'}", f"out={afile}"],
         f"error: out={afile}: {afile} is a file; give a folder for the report"),
        (["paper", "robots=[nope]", f"out_dir={tmp_path / 'p'}", f"runs_dir={tmp_path / 'p/runs'}"],
         f"error: robots: unknown robot 'nope' (built-ins: {', '.join(builtin_robot_names())}; or a robot YAML/URDF file)"),
        (["paper", "study=/nonexistent.yaml", f"out_dir={tmp_path / 'p'}", f"runs_dir={tmp_path / 'p/runs'}"],
         "error: study=/nonexistent.yaml: no such study file (give a YAML path or one of uncertainty_study)"),
        (["paper", "workers=-1", f"out_dir={tmp_path / 'p'}", f"runs_dir={tmp_path / 'p/runs'}"],
         "error: workers: must be an integer >= 1 or null (one per core) (got -1)"),
        (["nope"], "error: unknown command 'nope' (have run, paper, report, fmu; freeflyer --help)"),
    ]
    for argv, line in cases:
        code, err = _refused(capsys, argv, monkeypatch, tmp_path)
        assert (code, err) == (2, [line]), argv
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile", "res"]  # nothing written, here or in cwd


@pytest.mark.skipif(FREEFLYER is None or shutil.which("bash") is None, reason="needs the installed command and bash")
def test_bash_completion(tmp_path):
    """Hydra's bash completion through the script `freeflyer run -sc install=bash` prints,
    driven as bash would: the sub-command, then that app's groups and keys."""
    env = {**os.environ, "PATH": f"{Path(FREEFLYER).parent}:{os.environ['PATH']}"}
    script = f"""
eval "$(freeflyer run -sc install=bash)"
complete -p freeflyer
for line in "freeflyer r" "freeflyer run scenario=uy_c" "freeflyer fmu fmu.ve"; do
  COMP_LINE="$line"; COMP_POINT=${{#line}}; read -a COMP_WORDS <<< "$line"
  COMP_CWORD=$(( ${{#COMP_WORDS[@]}} - 1 )); [[ "$line" == *" " ]] && COMP_CWORD=${{#COMP_WORDS[@]}}
  hydra_bash_completion; echo "[$line] ${{COMPREPLY[*]}}"
done
"""
    proc = subprocess.run(["bash", "-c", script], capture_output=True, text=True, cwd=tmp_path, env=env, timeout=300)
    assert proc.returncode == 0, proc.stderr
    out = proc.stdout.splitlines()
    assert "hydra_bash_completion freeflyer" in out[0]
    replies = {ln.split("]", 1)[0][1:]: ln.split("] ", 1)[1].split() if "] " in ln else [] for ln in out[1:4]}
    assert replies["freeflyer r"] == ["run", "report"]
    assert replies["freeflyer run scenario=uy_c"] == ["scenario=uy_capture", "scenario=uy_capture_2axis",
                                                      "scenario=uy_capture_3axis", "scenario=uy_cyclic"]
    assert replies["freeflyer fmu fmu.ve"] == ["fmu.version="]
    assert list(tmp_path.iterdir()) == []


def test_cfg_job_and_help_of_a_sub_command(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(sys, "argv", ["freeflyer", "run", "--cfg", "job", "scenario=uy_capture"])
    cli_main()
    assert yaml.safe_load(capsys.readouterr().out)["scenario"]["name"] == "uy_capture"
    for argv, texts in ((["fmu", "--help"], ("fmu is powered by Hydra", "robot: " + ", ".join(builtin_robot_names()))),
                        (["--help"], ("usage: freeflyer <command>", "  fmu     the plant as an FMU"))):
        monkeypatch.setattr(sys, "argv", ["freeflyer", *argv])
        with pytest.raises(SystemExit) as exc:
            cli_main()
        out = capsys.readouterr().out
        assert exc.value.code in (0, None) and all(t in out for t in texts), out
    assert list(tmp_path.iterdir()) == []


# ------------------------------------------------------------------------- robot YAML
@pytest.fixture(scope="module")
def pm_yaml():
    return yaml.safe_load((ROOT / "conf" / "robot" / "pm_planar_3arm.yaml").read_text())


@pytest.mark.parametrize("edit,message", [
    (lambda d: d["appendages"][0]["links"][0].update(home_dge=45),
     "appendages[0].links[0].home_dge: unknown key (did you mean 'home_deg'? allowed: "),
    (lambda d: d["appendages"][1]["links"][1].update(masss=3.0),
     "appendages[1].links[1].masss: unknown key (did you mean 'mass'? allowed: "),
    (lambda d: d["appendages"][0].update(parent="arm2"), "appendages[0].parent: unknown key (allowed: name, r0, "),
    (lambda d: d["spacecraft"].update(max_force=["a", "b"]), "spacecraft.max_force: must be 2 number(s) (got ['a', 'b'])"),
    (lambda d: d["home"].update(attitude_rpy_deg=[0, 0, 0]),
     "home.attitude_rpy_deg: unknown key (did you mean 'attitude_deg'?"),
    (lambda d: d.update(name=["x"]), "name: must be a non-empty name (got ['x'])"),
    (lambda d: d.clear(), "<root>: empty robot description (a robot is a mapping with name, planar, "),
])
def test_robot_yaml_mistakes_name_file_and_key(pm_yaml, edit, message):
    data = copy.deepcopy(pm_yaml)
    edit(data)
    with pytest.raises(ValueError) as exc:
        parse_robot(data, source="conf/robot/mine.yaml")
    text = str(exc.value)
    assert "\n" not in text and text.startswith(f"conf/robot/mine.yaml: {message}"), text


def test_empty_robot_file(tmp_path):
    from freeflyer.model.description import load_description

    path = tmp_path / "empty.yaml"
    path.write_text("")
    with pytest.raises(ValueError, match=rf"^{path}: <root>: empty robot description"):
        load_description(path)


# --------------------------------------------------------------------------- run settings
@pytest.mark.parametrize("overrides,message", [
    (["scenario=uy_capture", "scenario.initial_joints_deg=[1.0]"],
     "scenario.initial_joints_deg: needs 3 joint angles (deg) (got 1: [1.0])"),
    (["planner.a1=[0.2]"], "planner.a1: needs 2 accelerations (m/s^2, one per axis) (got 1: [0.2])"),
    (["scenario.x_obj0=[3.0]"], "scenario.x_obj0: needs 2 coordinates (m, spacecraft frame) (got 1: [3.0])"),
    (["scenario.v0=[0.01,0.01,0.0]"], "scenario.v0: needs 2 velocity components (m/s) (got 3: [0.01, 0.01, 0.0])"),
    (["scenario=pm_3d_singularity", "scenario.deltaf_deg=[20.0]"], "scenario.deltaf_deg: needs 3 Euler angles"),
    (["scenario=uy_deploy", "scenario.waypoints_deg=[[0.0,1.0],[0.0,0.0]]"], "scenario.waypoints_deg[0]: needs 3 joint"),
    (["planner.grasp_half_width=-0.5"], "planner.grasp_half_width: must be > 0 (got -0.5)"),
    (["planner.grasp_misalignment_deg=95"], "planner.grasp_misalignment_deg: must be in (-90, 90) deg (got 95.0)"),
    (["sim.rtol=2"], "sim.rtol: must be in (0, 1) (got 2.0)"),
    (["sim.control_rate=-1"], "sim.control_rate: must be > 0 (got -1.0)"),
    (["sim.t_final=1e7"], "sim.t_final: 1e+07 s at sim.control_rate 100 Hz is 1e+09 steps; at most 1e+06 per run"),
    (["scenario=uy_deploy", "sim.t_final=1e6"], "sim.t_final: 1e+06 s at sim.output_rate 20 Hz is 2e+07 steps"),
    (["sim.plant=fmu", "sim.fmu=/nonexistent.fmu"], "sim.fmu=/nonexistent.fmu: no such file (give a .fmu, or leave"),
    (["sim.plant=fmu", f"sim.fmu={__file__}"], f"sim.fmu={__file__}: not an FMU (not a zip archive"),
    ([f"sim.fmu={__file__}"], f"sim.fmu={__file__}: only stepped with sim.plant=fmu (sim.plant is 'native')"),
])
def test_bad_run_settings_are_one_line_naming_the_key(overrides, message):
    cfg = compose_run(overrides)
    with pytest.raises(ValueError) as exc:  # refused up front: sim.t_final=1e7 would otherwise run for hours
        run_maneuver(cfg)
    assert "\n" not in str(exc.value) and str(exc.value).startswith(message), str(exc.value)


def test_scenario_null_in_the_library():
    cfg = compose_run([])
    cfg["scenario"] = None
    with pytest.raises(ValueError, match=r"^scenario: a scenario is required \(got None\)$"):
        run_maneuver(cfg)


# --------------------------------------------------------------------------- status missed
def test_run_that_misses_its_task_says_so():
    """A 1 Hz controller cannot hold the capture (the issue's 6.5 m final error): status missed
    with the final errors in the message; the same run at 100 Hz ends within the tolerance."""
    frame, info = run_maneuver(compose_run(["sim.control_rate=1", "sim.output_rate=1"]))
    limits = task_tolerances(compose_run([]), __import__("freeflyer").load_robot("pm_planar_3arm"))
    assert limits == {"ee_pos_err_arm1_ee": 0.1, "ee_pos_err_arm2_ee": 0.1}  # planner.grasp_half_width
    final = {c: float(frame[c].iloc[-1]) for c in limits}
    assert max(final.values()) > 1.0
    assert info["status"] == "missed" and info["message"].startswith("task not achieved at t = 20.000 s: ")
    assert f"final ee_pos_err_arm2_ee {final['ee_pos_err_arm2_ee']:.3g} m > 0.1 m" in info["message"]
    frame, info = run_maneuver(compose_run(["sim.t_final=16"]))  # just past t_f = 15 s
    assert info["status"] == "ok" and frame.ee_pos_err_arm1_ee.iloc[-1] < 0.1


def test_slew_tolerance_judges_the_final_attitude_and_a_failed_run_stays_failed():
    """P&M Fig. 2's slew: MB2 ends on its final attitude (ok). The tolerance, on MB2's samples: a
    final error above it is missed (NaN too), within it ok. A run that failed (a controller's
    computational failure) stays failed whatever its last error. (MB1 through the singularity with
    nothing imposed: tests/test_mb1_singularity.py.)"""
    cfg2 = compose_run(["scenario=pm_3d_singularity", "controller=mb2"])
    f2, mb2 = run_maneuver(cfg2)
    assert mb2["status"] == "ok" and f2.sc_att_err.iloc[-1] <= SLEW_TOLERANCE_RAD
    plant = __import__("freeflyer").load_robot("pm_spatial_2arm")
    assert task_tolerances(cfg2, plant) == {"sc_att_err": SLEW_TOLERANCE_RAD}
    for final, status in ((0.999 * SLEW_TOLERANCE_RAD, "ok"), (1.001 * SLEW_TOLERANCE_RAD, "missed"),
                          (float("nan"), "missed")):
        frame = f2.copy()
        frame.loc[frame.index[-1], "sc_att_err"] = final
        judged = _with_task_outcome(dict(mb2), frame, task_tolerances(cfg2, plant))
        assert judged["status"] == status, (final, judged)
        assert status == "ok" or "final sc_att_err" in judged["message"]
    failed = dict(mb2, status="failed", message="t = 4.750 s: MB1: S0(delta) of Eq. (15) is singular")
    for final in (0.5 * SLEW_TOLERANCE_RAD, 1.0):
        frame = f2.copy()
        frame.loc[frame.index[-1], "sc_att_err"] = final
        judged = _with_task_outcome(dict(failed), frame, task_tolerances(cfg2, plant))
        assert judged["status"] == "failed" and judged["message"] == failed["message"]


# --------------------------------------------------------------------------- worker cleanup
def _children(pid: int) -> list[int]:
    kids = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                stat = (d / "stat").read_text()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                kids.append(int(d.name))
    return kids


def _running(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] not in ("Z", "X")
    except OSError:
        return False


@pytest.mark.skipif(not Path("/proc/self/stat").exists() or FREEFLYER is None, reason="needs Linux /proc")
def test_sigkill_of_a_sweep_ends_its_workers(tmp_path):
    """A real SIGKILL of the sweep's main process while two long runs (300 s simulated, minutes
    of computing) are in the workers: the workers end (polled every 0.2 s; 10 s allowed for a
    loaded machine, against the minutes they would run on) and write no result."""
    sweep = tmp_path / "sweep"
    proc = subprocess.Popen([FREEFLYER, "run", "-m", "controller=mb1,tj", "sim.t_final=300",
                             f"hydra.sweep.dir={sweep}", "hydra.launcher.n_jobs=2"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=tmp_path)
    try:
        deadline = time.time() + 120
        # the launcher's two workers exist once the jobs are handed to them
        while time.time() < deadline and len([w for w in _children(proc.pid) if _running(w)]) < 2:
            time.sleep(0.1)
        time.sleep(3.0)  # both jobs are running in the workers (composing and simulating 300 s takes minutes)
        workers = _children(proc.pid)
        assert len(workers) >= 2 and all(_running(w) for w in workers)
    finally:
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
    killed = time.time()
    while time.time() - killed < 10 and any(_running(w) for w in workers):
        time.sleep(0.05)
    alive = [w for w in workers if _running(w)]
    for w in alive:  # do not leave them behind if the check fails
        os.kill(w, signal.SIGKILL)
    assert not alive, f"workers {alive} still running 10 s after their parent was killed"
    time.sleep(0.5)
    assert [p for p in sweep.rglob("*.parquet") if ".hydra" not in p.parts] == []   # no run record, no samples
