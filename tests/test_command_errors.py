"""The command's one error path, one test per class of bad input or fault (issue 20).

Bad inputs are checked in-process with ``freeflyer <command> --check ...`` (compose and every
check, nothing simulated or written): each case is a fraction of a second. A few cases that only
a real process can show (Ctrl-C, a closed pipe, an orphaned worker, a second process's claim) run
as subprocesses."""
from __future__ import annotations

import io
import os
import signal
import subprocess
import sys
import textwrap
import time
import zipfile
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from freeflyer.cli import EXIT_INPUT, EXIT_INTERRUPTED, main as cli_main
from freeflyer.model.description import parse_robot
from freeflyer.model.robot import load_robot
from freeflyer.pipelines import CONF_DIR

ROOT = Path(__file__).resolve().parents[1]
FREEFLYER = str(Path(sys.executable).parent / "freeflyer")


def _command(capsys, monkeypatch, cwd, *argv) -> tuple[int, list[str], str]:
    """``freeflyer <argv>`` in-process from ``cwd``: (exit status, stderr lines, stdout)."""
    monkeypatch.chdir(cwd)
    monkeypatch.setattr(sys, "argv", ["freeflyer", *argv])
    code = 0
    try:
        cli_main()
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    out = capsys.readouterr()
    return code, out.err.strip().splitlines(), out.out


def _one_line_refusal(code, err, key):
    assert code == EXIT_INPUT, (code, err)
    assert len(err) == 1 and err[0].startswith(f"error: {key}"), err
    assert "Traceback" not in err[0]


# ------------------------------------------------------------------ 1. composition, overrides, types
@pytest.mark.parametrize("argv,key", [
    (["run", "contoller=mb1"], "contoller: unknown key (did you mean 'controller'?"),  # misspelt group
    (["run", "sim.t_finl=1"], "sim.t_finl: unknown key (did you mean 't_final'?"),      # misspelt key
    (["run", "foo=1"], "foo: unknown key"),
    (["run", "+sim.foo=1"], "sim.foo: unknown key"),                                     # also with +
    (["run", "sim.output_rate=abc"], "sim.output_rate: must be a number"),              # wrong types
    (["run", "uncertainty.seed=1.5"], "uncertainty.seed: must be an integer"),
    (["run", "controller.kp=5"], "controller.kp: "),   # gains are a mapping of output groups (GainsConf)
    (["run", "retry_failed=maybe"], "retry_failed: must be true or false"),
    (["run", "controller=mb9"], "controller: unknown controller 'mb9'"),
    (["run", "sim.t_final=[1"], "sim.t_final=[1: not a valid override"),               # override syntax
    (["run", "uncertainty.seed=0,1"], "uncertainty.seed: 0,1 is a sweep"),             # a sweep without -m
    (["fmu", "controller=mb1"], "controller: 'freeflyer fmu' has no controller"),       # another app's group
    (["fmu", "fmu.verison=3"], "fmu.verison: unknown key (did you mean 'version'?"),
    (["fmu", "fmu.rtol=true"], "fmu.rtol: must be a number"),
    (["paper", "+foo=1"], "foo: unknown key"),
    (["report", "results=.", "out=o", "gif_frames=abc"], "gif_frames: must be an integer"),
    (["run", "-m", "sim.t_finl=0,1"], "sim.t_finl: unknown key"),                      # a sweep's keys too
])
def test_composition_and_type_errors_are_one_line_and_write_nothing(tmp_path, capsys, monkeypatch, argv, key):
    code, err, _ = _command(capsys, monkeypatch, tmp_path, *argv)
    _one_line_refusal(code, err, key)
    assert list(tmp_path.iterdir()) == []


def test_a_refused_run_creates_no_folder_and_compiles_nothing(tmp_path, capsys, monkeypatch):
    """Without --check too: the checks run before Hydra makes hydra.run.dir (or ./outputs/run)."""
    import freeflyer.model.robot as robot_module

    monkeypatch.setattr(robot_module.Robot, "__init__", lambda *a, **k: pytest.fail("a model was built"))
    for argv, key in ((["run", "robot=pm_spatial_2arm"], "robot 'pm_spatial_2arm' cannot run scenario pm_capture: needs a planar robot"),
                      (["run", "scenario.x_obj0=[3.0]"], "scenario.x_obj0: needs 2 coordinates"),
                      (["run", "sim.t_final=inf"], "sim.t_final: must be a finite number > 0")):
        code, err, _ = _command(capsys, monkeypatch, tmp_path, *argv)
        _one_line_refusal(code, err, key)
    assert list(tmp_path.iterdir()) == []


def test_traceback_only_when_asked(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(sys, "argv", ["freeflyer", "-v", "run", "--check", "sim.t_finl=1"])
    with pytest.raises(Exception) as exc:  # -v: the exception itself, for its traceback
        cli_main()
    assert "t_finl" in str(exc.value)


# ------------------------------------------------------------------ 2. robot YAML
def _spatial() -> dict:
    return yaml.safe_load((Path(CONF_DIR) / "robot" / "pm_spatial_2arm.yaml").read_text())


def _planar() -> dict:
    return yaml.safe_load((Path(CONF_DIR) / "robot" / "pm_planar_3arm.yaml").read_text())


def _vector_slots(data: dict):
    """(path, container, key) of every 3-vector in a robot mapping."""
    for a, app in enumerate(data["appendages"]):
        for key in ("r0", "mount_rpy_deg"):
            if key in app:
                yield f"appendages[{a}].{key}", app, key
        for i, link in enumerate(app["links"]):
            for key in ("l", "r", "axis"):
                if key in link:
                    yield f"appendages[{a}].links[{i}].{key}", link, key
    for key in ("cm_position", "attitude_rpy_deg"):
        if key in (data.get("home") or {}):
            yield f"home.{key}", data["home"], key


def test_every_robot_vector_has_its_exact_length():
    """No zero padding: every vector of a spatial robot given with 2 (or 4) entries is refused,
    naming the file and the key; a planar robot's positions may be its 2 in-plane coordinates,
    its angles and axes may not."""
    import copy

    base = _spatial()
    slots = list(_vector_slots(base))
    assert len(slots) >= 10
    for path, _, _ in slots:
        for length in (2, 4):
            data = copy.deepcopy(base)
            container, key = next((c, k) for p, c, k in _vector_slots(data) if p == path)
            container[key] = (list(container[key]) * 2)[:length]
            with pytest.raises(ValueError) as exc:
                parse_robot(data, source="robots/arm.yaml")
            assert str(exc.value).startswith(f"robots/arm.yaml: {path}: must be a list of 3 numbers"), exc.value
    planar = _planar()
    planar["appendages"][0]["r0"] = planar["appendages"][0]["r0"][:2]
    assert parse_robot(planar).appendages[0].r0[2] == 0.0
    planar["appendages"][0]["mount_rpy_deg"] = [0, 0]
    with pytest.raises(ValueError, match=r"appendages\[0\]\.mount_rpy_deg: must be a list of 3"):
        parse_robot(planar)


def test_zero_principal_moment_is_refused_like_a_negative_one():
    for moments in ([1.0, 1.0, 0.0], [1.0, 1.0, -0.1], [0.0, 0.0, 0.0]):
        data = _spatial()
        data["spacecraft"]["inertia"] = moments
        with pytest.raises(ValueError, match="spacecraft.inertia: inertia tensor is not positive definite"):
            parse_robot(data, source="r.yaml")


@pytest.mark.parametrize("content,expected", [
    (b"name: [unclosed\n", r"not valid YAML \(line \d+, column \d+: "),
    (b"\x89PNG\r\n\x1a\n\x00\x00binary", "not a YAML robot file (binary data"),
    (b"name: a\nname: b\n", "not valid YAML (duplicate key 'name' at line 2, column 1"),
    (b"- 1\n- 2\n", "<root>: robot description must be a mapping (got list)"),
    (b"planar: true\n", "name: missing key"),
    (b"", "<root>: empty robot description"),
    (None, "(it is a folder"),
    ("chmod", "cannot read robot file"),
])
def test_robot_file_faults_are_one_line_naming_the_file(tmp_path, content, expected):
    path = tmp_path / "mine.yaml"
    if content is None:
        path.mkdir()
    elif content == "chmod":
        path.write_text(yaml.safe_dump(_spatial()))
        path.chmod(0)
        if os.access(path, os.R_OK):
            pytest.skip("running as a user who can read any file")
    else:
        path.write_bytes(content)
    with pytest.raises(ValueError) as exc:
        load_robot(str(path))
    text = str(exc.value)
    assert "\n" not in text and text.startswith(f"{path}: ") and \
        (expected in text or __import__("re").search(expected, text)), text


def test_robot_errors_of_a_config_choice_name_its_file(tmp_path, capsys, monkeypatch):
    """conf/robot/<choice>.yaml, not the ``name`` inside the file."""
    from freeflyer.pipelines.run import check_config
    from run_config import compose_run
    from omegaconf import OmegaConf

    cfg = OmegaConf.create(compose_run([]))
    cfg.robot.spacecraft.mass = -1
    with pytest.raises(ValueError) as exc:
        check_config(cfg, choices={"robot": "pm_planar_3arm"})
    assert str(exc.value).startswith("conf/robot/pm_planar_3arm.yaml: spacecraft.mass: must be > 0")


# ------------------------------------------------------------------ 3. values typed as the schema says
def test_string_settings_are_the_text_typed(tmp_path):
    """fmu.cc=false is the command 'false' and fmu.out=2 the file '2' (Hydra would make them a
    boolean and a number, stored as 'False' / '2.0'); ints are accepted in float lists."""
    from freeflyer.cli import check_command

    checked = check_command("fmu", ["fmu.cc=true", "fmu.out=null"])
    assert checked == ["fmu.cc='true'", "fmu.out=null"]
    assert check_command("run", ["scenario=uy_deploy", "scenario.waypoints_deg=[[0,-135,-90],[0,0,0]]"])


@pytest.mark.parametrize("argv,key", [
    (["paper", "fig7_seeds=-5"], "fig7_seeds: must be an integer >= 0"),
    (["paper", "study_seeds=-1"], "study_seeds: must be an integer >= 0"),
    (["paper", "claim_seeds=-1"], "claim_seeds: must be an integer >= 0"),
    (["run", "scenario.brake.kind=lock"], "scenario.brake.kind: must be one of locked, pd, law or null"),
    (["run", "scenario.brake.bandwidth=0"], "scenario.brake.bandwidth: must be > 0"),
    (["run", "scenario=pm_spatial_capture", "scenario.brake.kind=lock"], "scenario.brake.kind: must be one of locked"),
    (["paper", "table1_spatial_arms=[0]"], "table1_spatial_arms: a list of arm counts >= 1"),
    (["paper", "table1_arms=[]"], "table1_arms: a list of arm counts >= 1"),
    (["paper", "workers=0"], "workers: must be an integer >= 1"),
    (["report", "results=.", "out=o", "gif_frames=1"], "gif_frames: an integer >= 2"),
    (["fmu", "fmu.version=4"], "fmu.version: FMI 4 is not supported"),
    (["fmu", "fmu.atol=0"], "fmu.atol: must be in (0, 1)"),
    (["run", "objective.metric=nope"], "objective.metric: 'nope' is not a numeric run-table column"),
    (["run", "-m", "objective.metric=nope", "uncertainty.seed=0,1"], "objective.metric: 'nope'"),
    (["run", "uncertainty.seed=-1"], "uncertainty.seed: an integer in [0, 2^32)"),
    (["run", "uncertainty.seed=99999999999999999999999"], "uncertainty.seed: an integer in [0, 2^32)"),
    (["run", "sim.t_final=inf"], "sim.t_final: must be a finite number > 0"),
    (["run", "scenario=pm_spatial_capture", "scenario.target_omega=[0.1,0.2]"], "scenario.target_omega: needs 3"),
    (["run", "scenario.target_omega=[0.1,0.2,0.3]"], "scenario.target_omega: a tumbling target is a spatial"),
])
def test_every_option_is_range_checked_naming_its_key(tmp_path, capsys, monkeypatch, argv, key):
    if argv[0] == "paper":
        argv = [*argv, f"out_dir={tmp_path}/p", f"runs_dir={tmp_path}/p/runs"]
    code, err, _ = _command(capsys, monkeypatch, tmp_path, argv[0], "--check", *argv[1:])
    _one_line_refusal(code, err, key)


def test_every_objective_column_is_accepted(tmp_path, capsys, monkeypatch):
    from freeflyer.pipelines.run import objective_columns
    from freeflyer.results.records import _METRICS

    columns = objective_columns()
    assert set(columns) == {n for n, t, _ in _METRICS if "map" not in str(t)}
    for column in columns:
        code, err, _ = _command(capsys, monkeypatch, tmp_path, "run", "--check", f"objective.metric={column}")
        assert code == 0, err


# ------------------------------------------------------------------ 4. outcomes
def _frame(t_end, dt=0.05):
    return pd.DataFrame({"t": np.arange(0.0, t_end + 0.5 * dt, dt)})


@pytest.mark.parametrize("kind", ["PlanarCapture", "SpatialCapture", "StraightLine", "AttitudeSlew"])
def test_a_task_run_that_ends_before_its_task_is_missed(kind):
    from freeflyer.scenarios import kinds
    from freeflyer.scenarios.maneuver import unfinished_task

    kind = getattr(kinds, kind)   # the rule reads the kind's class attributes only
    cfg = {"scenario": {"t_f": 10.0}, "sim": {"output_rate": 20.0}}
    started = {"capture_start": {"arm1": 4.0}}
    assert unfinished_task(kind, cfg, _frame(10.0), started) is None             # reaches t_f: judged by its errors
    assert unfinished_task(kind, cfg, _frame(12.0), started) is None
    assert "task not finished" in unfinished_task(kind, cfg, _frame(9.0), started)
    if kind.task_starts_with_capture:
        assert "task not started" in unfinished_task(kind, cfg, _frame(3.0), started)
        assert "task not started" in unfinished_task(kind, cfg, _frame(12.0), {"capture_start": {}})
    assert unfinished_task(kinds.JointMotion, cfg, _frame(1.0), {}) is None   # joints only: no task to miss


def test_pm_capture_stopped_in_the_chase_is_missed():
    from freeflyer.scenarios.maneuver import run_maneuver
    from run_config import compose_run

    frame, info = run_maneuver(compose_run(["sim.t_final=2"]))
    assert info["status"] == "missed" and "in the chase" in info["message"], info
    assert set(frame.phase) == {"chase"}


@pytest.mark.parametrize("status", ["ok", "missed", "diverged", "failed", "error", "timeout"])
def test_every_status_but_ok_makes_a_single_run_exit_nonzero(tmp_path, capsys, monkeypatch, status):
    import freeflyer.pipelines.run as run_app
    from freeflyer.results.records import STATUSES

    assert status in STATUSES
    monkeypatch.setattr(run_app, "run_job", lambda *a, **k: {"status": status, "message": "m", "record": "r"})
    code, _, out = _command(capsys, monkeypatch, tmp_path, "run", f"hydra.run.dir={tmp_path}/run")
    assert (code == 0) == (status == "ok") and out.startswith(f"{status}: r"), (code, out)


def test_multirun_long_form_is_a_sweep(tmp_path, capsys, monkeypatch):
    """--multirun is -m: a sweep's values are accepted (and a bad group choice in it is left to
    the sweeper, which records that job failed), where a single run refuses them."""
    from freeflyer.pipelines.overrides import override_problem

    for flag in ("-m", "--multirun"):
        code, err, _ = _command(capsys, monkeypatch, tmp_path, "run", "--check", flag, "uncertainty.seed=0,1",
                                "controller=mb1,nope")
        assert code == 0, err
        assert override_problem([flag, "controller=mb1,nope"], CONF_DIR) is None
    assert override_problem(["controller=mb1,nope"], CONF_DIR).startswith("controller: unknown controller 'nope'")


def _fake_fmu(path: Path, identifier: str | None, xml: str | None = None) -> Path:
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("modelDescription.xml", xml if xml is not None else
                   f'<fmiModelDescription fmiVersion="2.0"><CoSimulation modelIdentifier="{identifier}"/>'
                   "</fmiModelDescription>")
    return path


@pytest.mark.parametrize("make,key", [
    (lambda d: _fake_fmu(d / "other.fmu", "freeflyer_pm_spatial_2arm"), "an FMU of model 'freeflyer_pm_spatial_2arm'"),
    (lambda d: d, "is a directory, not an .fmu file"),
    (lambda d: _fake_fmu(d / "junk.fmu", None, xml="<<garbage"), "not an FMU (modelDescription.xml is not valid XML"),
    (lambda d: _fake_fmu(d / "me.fmu", None, xml="<fmiModelDescription/>"), "not a co-simulation FMU"),
])
def test_an_fmu_that_is_not_this_robots_is_one_line(tmp_path, capsys, monkeypatch, make, key):
    fmu_dir = tmp_path / "fmus"
    fmu_dir.mkdir()
    path = make(fmu_dir)
    code, err, _ = _command(capsys, monkeypatch, tmp_path, "run", "--check", "sim.plant=fmu", f"sim.fmu={path}")
    _one_line_refusal(code, err, f"sim.fmu={path}: {key}")


# ------------------------------------------------------------------ 5. faults
def test_environment_faults_have_their_own_exit_status():
    import errno

    from freeflyer.cli import EXIT_ENVIRONMENT, describe_exception

    for number in (errno.ENOSPC, errno.EACCES, errno.EROFS, errno.EFBIG):
        code, line = describe_exception(OSError(number, os.strerror(number), "/results/x.parquet"))
        assert code == EXIT_ENVIRONMENT and line.startswith(f"/results/x.parquet: {os.strerror(number)}")
    code, line = describe_exception(KeyError("boom"))
    assert code == 4 and "internal error: KeyError" in line and "-v" in line


def test_full_disk_is_one_line_exit_3(tmp_path):
    """A file-size limit (ulimit -f, what a full disk looks like to the writer) while the run is
    recorded: one line naming the file, exit 3, no traceback."""
    script = f"ulimit -f 1; exec {FREEFLYER} run scenario=uy_deploy sim.t_final=2 hydra.run.dir={tmp_path}/run"
    proc = subprocess.run(["bash", "-c", script], capture_output=True, text=True, timeout=300, cwd=tmp_path)
    err = proc.stderr.strip().splitlines()
    assert proc.returncode == 3 and len(err) == 1 and err[0].startswith("error: ") and "File too large" in err[0], \
        (proc.returncode, proc.stderr[-2000:])


def test_help_into_a_closed_pipe_and_ctrl_c_are_quiet(tmp_path, pm_robot):
    # pm_robot: the model compiled into the cache first, so the signal finds the run simulating
    # (a cold cache would have it waiting for gcc, which is not what is timed here)
    proc = subprocess.run(["bash", "-c", f"{FREEFLYER} run --help | head -1"], capture_output=True, text=True,
                          timeout=120, cwd=tmp_path)
    assert proc.stdout.count("\n") == 1 and "Error" not in proc.stderr and "Traceback" not in proc.stderr
    run = subprocess.Popen([FREEFLYER, "run", "sim.t_final=300", f"hydra.run.dir={tmp_path}/run"],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path)
    deadline = time.time() + 120
    while time.time() < deadline and not (tmp_path / "run").exists():   # Hydra made the run folder: running
        time.sleep(0.1)
    time.sleep(1.0)
    run.send_signal(signal.SIGINT)
    t0 = time.time()
    out, err = run.communicate(timeout=60)
    assert time.time() - t0 < 5
    assert run.returncode == EXIT_INTERRUPTED and err.strip().splitlines() == [
        "error: interrupted (Ctrl-C): complete runs are kept; the same command resumes the rest"], err


def test_main_job_ctrl_c_stops_its_workers_within_a_second(tmp_path, pm_robot):
    # pm_robot: compiled into the cache first (the workers simulate when the signal comes)
    """freeflyer paper's pool: Ctrl-C cancels the queue and kills the running runs at once."""
    code = textwrap.dedent(f"""
        import sys
        from freeflyer.pipelines.watchdog import mark_main_process
        from freeflyer.pipelines.paper import run_all
        mark_main_process()
        try:
            run_all([["scenario=pm_capture", "sim.t_final=300", f"uncertainty.seed={{k}}"] for k in range(6)],
                    __import__("pathlib").Path({str(tmp_path)!r}), 2)
        except KeyboardInterrupt:
            sys.exit(130)
    """)
    proc = subprocess.Popen([sys.executable, "-c", code], stderr=subprocess.DEVNULL, cwd=tmp_path)
    workers = []
    deadline = time.time() + 120
    while time.time() < deadline and len(workers) < 2:
        workers = [int(p.name) for p in Path("/proc").iterdir() if p.name.isdigit() and _ppid(int(p.name)) == proc.pid
                   and "spawn_main" in _cmdline(int(p.name))]
        time.sleep(0.2)
    time.sleep(2.0)
    proc.send_signal(signal.SIGINT)
    t0 = time.time()
    assert proc.wait(timeout=30) == 130
    assert time.time() - t0 < 3.0   # "within a second" on an idle machine; loaded, the interpreter's exit adds
    time.sleep(0.5)
    assert not [w for w in workers if _alive(w)]


def _ppid(pid: int) -> int | None:
    try:
        return int(Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[1])
    except (OSError, ValueError, IndexError):
        return None


def _cmdline(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_text().replace("\0", " ")
    except OSError:
        return ""


def _alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] not in ("Z", "X")
    except OSError:
        return False


def test_a_worker_already_orphaned_stops_however_its_pipes_are_connected(tmp_path):
    """A worker whose main process is gone before its watchdog starts stops at once (exit 3),
    also with its stderr closed (the reader gone); both the full watchdog and the early one a
    loky worker runs first."""
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    env = {**os.environ, "FREEFLYER_MAIN_PROCESS": f"{dead.pid} {os.uname().nodename} "}
    full = "import os; os.close(2); from freeflyer.pipelines.watchdog import watch_parent; watch_parent(); " \
           "import time; time.sleep(30)"
    early = ("import os, time; os.close(2); from freeflyer.pipelines.watchdog import _EARLY_WATCH_SOURCE; "
             f"exec(_EARLY_WATCH_SOURCE, {{'MAIN': {dead.pid}, 'POLL_S': 0.2}}); time.sleep(30)")
    for code in (full, early):
        t0 = time.time()
        proc = subprocess.run([sys.executable, "-c", code], env=env, timeout=60, stderr=subprocess.PIPE)
        assert proc.returncode == 3 and time.time() - t0 < 25


def test_concurrent_sweeps_claim_each_run_once(tmp_path):
    """A run claimed by a live process is skipped by another; a dead process's claim (or a
    garbage one) is taken over."""
    from freeflyer.results.claims import claim_path, claim_run, held_by_live_process

    record = tmp_path / "runs" / "a=1" / "run1.parquet"
    holder = subprocess.Popen([sys.executable, "-c", textwrap.dedent(f"""
        import sys, time
        from freeflyer.results.claims import claim_run
        assert claim_run({str(record)!r}) is not None
        print("claimed", flush=True)
        time.sleep(60)
    """)], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "claimed"
        assert claim_path(record).name.startswith(".")          # hidden from the readers' globs
        assert held_by_live_process(record) and claim_run(record) is None
    finally:
        holder.kill()
        holder.wait()
    assert not held_by_live_process(record)
    mine = claim_run(record)
    assert mine is not None and claim_run(record) is None        # this process holds it now
    mine.release()
    assert not claim_path(record).exists()
    claim_path(record).write_text("garbage")
    assert claim_run(record) is not None


# ------------------------------------------------------------------ 6. completion
def test_completion_offers_only_what_the_sub_command_accepts(capsys, monkeypatch):
    def candidates(line):
        monkeypatch.setenv("COMP_LINE", line)
        monkeypatch.setattr(sys, "argv", ["freeflyer", "-sc", "query=bash"])
        try:
            cli_main()
        except SystemExit:
            pass
        return capsys.readouterr().out.split()

    fmu = candidates("freeflyer fmu ")
    assert "robot=" in fmu and not any(c.startswith(("controller", "scenario", "sim")) for c in fmu), fmu
    run = candidates("freeflyer run ")
    assert {"controller=", "scenario=", "robot="} <= set(run), run
    assert candidates("freeflyer paper contr") == []
