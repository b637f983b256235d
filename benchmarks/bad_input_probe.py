"""A probe of ~120 bad inputs against ``freeflyer`` (not part of the test suite).

``python benchmarks/bad_input_probe.py [--subprocess]``: every case is a command line (or a robot
file) that must be refused with ONE line ``error: ...``, exit status 2 (input) or 3 (environment),
no traceback and nothing written. Each case runs ``freeflyer <command> --check ...`` in-process
(compose and every check, no simulation); ``--subprocess`` runs the installed command instead
(~1-3 s a case). Prints one line per case that is not refused properly and a count per class:
traceback, multi-line, silently accepted (exit 0), wrong exit status, wrote files.
"""
from __future__ import annotations

import argparse
import contextlib
import copy
import io
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
CONF = ROOT / "conf"


def robot_files(folder: Path) -> list[tuple[str, Path]]:
    """(label, path) of broken robot YAML files, one mistake each."""
    base = yaml.safe_load((CONF / "robot" / "pm_spatial_2arm.yaml").read_text())
    planar = yaml.safe_load((CONF / "robot" / "pm_planar_3arm.yaml").read_text())
    cases = []

    def put(label, data=None, raw=None):
        path = folder / f"{label}.yaml"
        if raw is not None:
            path.write_bytes(raw)
        else:
            path.write_text(yaml.safe_dump(data))
        cases.append((label, path))

    def edit(label, src, fn):
        d = copy.deepcopy(src)
        fn(d)
        put(label, d)

    put("not_yaml", raw=b"name: [a, b\nplanar: {\n")
    put("binary", raw=bytes(range(256)))
    put("duplicate_key", raw=b"name: a\nname: b\nplanar: false\n")
    put("top_list", raw=b"- a\n- b\n")
    put("empty", raw=b"")
    put("tab_indent", raw=b"name: x\n\tplanar: true\n")
    edit("no_name", base, lambda d: d.pop("name"))
    edit("name_number", base, lambda d: d.update(name=5))
    edit("short_r0", base, lambda d: d["appendages"][0].update(r0=[2.47, -2.47]))
    edit("long_r0", base, lambda d: d["appendages"][0].update(r0=[1, 2, 3, 4]))
    edit("short_mount", base, lambda d: d["appendages"][0].update(mount_rpy_deg=[0, 0]))
    edit("planar_short_mount", planar, lambda d: d["appendages"][0].update(mount_rpy_deg=[0, 0]))
    edit("short_axis", base, lambda d: d["appendages"][0]["links"][0].update(axis=[0, 1]))
    edit("short_l", base, lambda d: d["appendages"][0]["links"][0].update(l=[0.5]))
    edit("zero_moment", base, lambda d: d["spacecraft"].update(inertia=[1.0, 1.0, 0.0]))
    edit("negative_moment", base, lambda d: d["spacecraft"].update(inertia=[1.0, 1.0, -1.0]))
    edit("triangle", base, lambda d: d["spacecraft"].update(inertia=[1.0, 1.0, 5.0]))
    edit("mass_string", base, lambda d: d["spacecraft"].update(mass="heavy"))
    edit("mass_zero", base, lambda d: d["spacecraft"].update(mass=0))
    edit("mass_inf", base, lambda d: d["spacecraft"].update(mass=float("inf")))
    edit("typo_key", base, lambda d: d["spacecraft"].update(mas=1.0))
    edit("no_appendages", base, lambda d: d.update(appendages=[]))
    edit("links_not_list", base, lambda d: d["appendages"][0].update(links={"a": 1}))
    edit("duplicate_link", base, lambda d: d["appendages"][1]["links"][0].update(
        name=d["appendages"][0]["links"][0]["name"]))
    edit("zero_axis", base, lambda d: d["appendages"][0]["links"][0].update(axis=[0, 0, 0]))
    edit("planar_string", base, lambda d: d.update(planar="yes"))
    edit("max_force_short", base, lambda d: d["spacecraft"].update(max_force=[1.0, 1.0]))
    edit("home_short", base, lambda d: d.setdefault("home", {}).update(cm_position=[0, 0]))
    unreadable = folder / "unreadable.yaml"
    unreadable.write_text(yaml.safe_dump(base))
    unreadable.chmod(0)
    if not os.access(unreadable, os.R_OK):
        cases.append(("unreadable", unreadable))
    directory = folder / "directory.yaml"
    directory.mkdir()
    cases.append(("directory", directory))
    return cases


def command_cases(folder: Path) -> list[list[str]]:
    afile = folder / "afile"
    afile.write_text("x")
    fake = folder / "other.fmu"
    import zipfile

    with zipfile.ZipFile(fake, "w") as z:
        z.writestr("modelDescription.xml", '<fmiModelDescription fmiVersion="2.0"><CoSimulation '
                   'modelIdentifier="freeflyer_pm_spatial_2arm"/></fmiModelDescription>')
    junk = folder / "junk.fmu"
    with zipfile.ZipFile(junk, "w") as z:
        z.writestr("modelDescription.xml", "<<<")
    p = [f"out_dir={folder}/p", f"runs_dir={folder}/p/runs"]
    run = [
        "contoller=mb1", "sim.t_finl=1", "foo=1", "+foo=1", "+sim.foo=1", "~robot", "robot=", "controller=null",
        "controller=mb9", "scenario=nope", "planner=nope", "uncertainty=nope", "sim.output_rate=abc",
        "sim.control_rate=[1]", "sim.rtol=true", "sim.t_final=abc", "sim.t_final=-1", "sim.t_final=0",
        "sim.t_final=inf", "sim.t_final=nan", "sim.t_final=1e400", "sim.t_final=1e9", "sim.plant=other",
        "sim.plant=fmu sim.fmu=/nonexistent.fmu", f"sim.plant=fmu sim.fmu={folder}",
        f"sim.plant=fmu sim.fmu={afile}", f"sim.plant=fmu sim.fmu={fake}", f"sim.plant=fmu sim.fmu={junk}",
        f"sim.fmu={fake}", "uncertainty.seed=1.5", "uncertainty.seed=-1", "uncertainty.seed=abc",
        "uncertainty.seed=99999999999999999999999", "uncertainty.level=1", "uncertainty.level=-0.1",
        "uncertainty.level=abc", "uncertainty.bodies=arms", "controller.kp=5", "controller.kp=[1,2]",
        "controller.kp=[-1,1,1,1,1,1,1,1]", "controller.kd=[a,b]", "controller.ki=[1]", "retry_failed=maybe",
        "retry_failed=2", "objective.metric=nope", "objective.metric=peak_ee_err_by_ee", "scenario.x_obj0=[3.0]",
        "scenario.x_obj0=[1,2,3]", "scenario.v_obj0=[]", "scenario.v0=abc", "scenario.t_f=0", "scenario.t_f=-5",
        "scenario.duration=0", "scenario.omega0=[1,2]", "scenario.target_omega=[0.1,0.2,0.3]",
        "scenario=pm_spatial_capture scenario.target_omega=[0.1,0.2]", "scenario.target_dv_time=3",
        "scenario.target_dv=[1] scenario.target_dv_time=3", "scenario.kind=dance", "scenario=uy_deploy scenario.waypoints_deg=[[0,1],[0,0,0]]",
        "scenario=uy_deploy scenario.segment_durations=[-1]", "scenario=uy_capture scenario.initial_joints_deg=[0]",
        "scenario=uy_capture scenario.target_offset=[1,2]", "scenario=uy_capture controller=mb1",
        "scenario=pm_capture controller=rmrc", "robot=pm_spatial_2arm", "robot=uy_3dof",
        "planner.a1=[0.1]", "planner.a1=[-1,1]", "planner.decel_ratio=0", "planner.rot_time_fraction=2",
        "planner.reach_margin=0", "planner.grasp_misalignment_deg=95", "planner.grasp_half_width=-1",
        "planner.standoff=-1", "controller.attitude_mode=spin scenario=uy_capture",
        f"hydra.run.dir={afile}/x", "-m hydra.sweep.dir=" + f"{afile}/s", "uncertainty.seed=0,1",
        "sim.t_final=[1", "sim.t_final='1", "scenario.x_obj0=[1,2", "-m sim.t_finl=0,1",
        "-m objective.metric=nope uncertainty.seed=0,1", "--multirun contoller=mb1,tj",
    ]
    cases = [["run", *c.split()] for c in run]
    cases += [["fmu", *c.split()] for c in (
        "controller=mb1", "scenario=pm_capture", "fmu.verison=3", "+fmu.foo=1", "fmu.version=4", "fmu.version=abc",
        "fmu.rtol=true", "fmu.rtol=0", "fmu.atol=2", "fmu.cc=/nonexistent/cc", f"fmu.out={afile}/x.fmu",
        "fmu.out=/nonexistent/dir/x.fmu", "fmu.out=x.txt", "robot=nope")]
    cases += [["paper", *c.split(), *p] for c in (
        "fig7_seeds=-5", "study_seeds=-1", "table1_spatial_arms=[0]", "table1_arms=[]", "table1_arms=[a]",
        "workers=0", "workers=abc", "seed=-1", "robots=[]", "robots=[nope]", "robots=[/nonexistent.yaml]",
        "study=nope", "+foo=1", "controller=mb1", f"robots=[{folder}/robots/binary.yaml]",
        f"robots=[{folder}/robots/short_r0.yaml]")]
    cases += [["paper", f"out_dir={afile}/p", f"runs_dir={afile}/p/runs"]]
    cases += [["report", *c.split()] for c in (
        "", f"results={folder}/nope out={folder}/o", f"results={folder} out={afile}", f"results={folder} out={folder}/o gif_frames=1",
        f"results={folder} out={folder}/o gif_frames=abc", "+foo=1", "controller=mb1")]
    return cases


def classify(code: int, err: str, wrote: bool) -> str:
    lines = [line for line in err.strip().splitlines() if line.strip()]
    if "Traceback" in err:
        return "traceback"
    if code == 0:
        return "silently accepted"
    if len(lines) != 1 or not lines[0].startswith("error: "):
        return "multi-line"
    if code not in (2, 3):
        return "wrong exit status"
    if wrote:
        return "wrote files"
    return "ok"


def run_in_process(argv: list[str], cwd: Path) -> tuple[int, str]:
    from freeflyer.cli import main

    err, out = io.StringIO(), io.StringIO()
    old = os.getcwd()
    os.chdir(cwd)
    code = 0
    try:
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
            try:
                main(argv)
            except SystemExit as exc:
                code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
            except BaseException:  # noqa: BLE001 -- the probe counts it
                import traceback

                traceback.print_exc(file=err)
                code = 1
    finally:
        os.chdir(old)
    return code, err.getvalue()


def run_subprocess(argv: list[str], cwd: Path) -> tuple[int, str]:
    exe = Path(sys.executable).parent / "freeflyer"
    proc = subprocess.run([str(exe), *argv], capture_output=True, text=True, cwd=cwd, timeout=600)
    return proc.returncode, proc.stderr


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--subprocess", action="store_true", help="drive the installed command (slower)")
    args = ap.parse_args()
    counts: dict[str, int] = {}
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        (folder / "robots").mkdir()
        robots = robot_files(folder / "robots")
        cases = [(" ".join(c), c) for c in command_cases(folder)]
        run = run_subprocess if args.subprocess else run_in_process
        for label, argv in cases:
            work = folder / "cwd"
            work.mkdir(exist_ok=True)
            cmd, rest = argv[0], argv[1:]
            check = [] if args.subprocess and cmd == "report" else ["--check"]
            code, err = run([cmd, *check, *rest], work)
            wrote = any(work.iterdir())
            verdict = classify(code, err, wrote)
            counts[verdict] = counts.get(verdict, 0) + 1
            if verdict != "ok":
                print(f"{verdict:18s} {label}: exit {code}: {err.strip()[:300]!r}")
            for p in work.iterdir():
                subprocess.run(["rm", "-rf", str(p)])
        from freeflyer.model.robot import load_robot

        for label, path in robots:  # the library: load_robot(file) -> one-line ValueError naming the file
            try:
                load_robot(str(path), backend="casadi")
                verdict, text = "silently accepted", ""
            except ValueError as exc:
                text = str(exc)
                verdict = "ok" if "\n" not in text and text.startswith(str(path)) else "multi-line"
            except Exception as exc:  # noqa: BLE001
                verdict, text = "traceback", f"{type(exc).__name__}: {exc}"
            counts[verdict] = counts.get(verdict, 0) + 1
            if verdict != "ok":
                print(f"{verdict:18s} load_robot({label}): {text[:300]!r}")
        (folder / "robots" / "unreadable.yaml").chmod(0o644)
    total = sum(counts.values())
    print(f"{total} cases: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items(), key=lambda kv: -kv[1])))


if __name__ == "__main__":
    main()
