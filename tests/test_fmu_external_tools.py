"""The plant FMUs in the FMI tools of the Modelica Association, against ``Robot.integrate``:

* Reference-FMUs' ``fmusim`` (FMI 2 and 3): co-simulation, and Model Exchange with its CVODE solver;
* FMUComplianceChecker ``fmuCheck.linux64`` (FMI 2): its XML and simulation checks, co-simulation
  and Model Exchange (its forward Euler).

Each tool is used when it is on PATH and its tests are skipped otherwise; ``.ci/build_fmi_tools.sh``
builds both from their sources (fmu/README.md, "Checked with").
"""
from __future__ import annotations

import csv
import shutil
import subprocess

import numpy as np
import pytest

import freeflyer
from freeflyer.fmu.builder import cached_fmu
from freeflyer.model import codegen

FMUSIM = shutil.which("fmusim")
FMUCHECK = shutil.which("fmuCheck.linux64")
ROBOTS = ("pm_planar_3arm", "uy_3dof")  # planar, and spatial (quaternion states)

pytestmark = pytest.mark.skipif(codegen.find_c_compiler() is None, reason="building an FMU needs a C compiler")
needs_fmusim = pytest.mark.skipif(FMUSIM is None, reason="fmusim (Reference-FMUs) is not on PATH")
needs_fmucheck = pytest.mark.skipif(FMUCHECK is None, reason="fmuCheck.linux64 (FMUComplianceChecker) is not on PATH")


@pytest.fixture(scope="module")
def robots():
    return {n: freeflyer.load_robot(n) for n in ROBOTS}


def _inputs(robot):
    """Constant inputs at 30 % of the actuator limits, every actuator different."""
    k = np.arange(robot.nu)
    return 0.3 * robot.actuator_limits * np.cos(0.7 + 0.9 * k)


def _state_names(robot):
    return [f"q_{n}" for n in robot.coordinate_names] + [f"v_{n}" for n in robot.velocity_names]


def _read_csv(path, names):
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    return np.array([float(r["time"]) for r in rows]), np.array([[float(r[n]) for n in names] for r in rows])


def _stepped(robot, x0, u, times):
    """Robot.integrate from x0 over the tool's output times, the step size carried as a plant does."""
    x, h, out = np.asarray(x0, dtype=float), 0.0, [np.asarray(x0, dtype=float)]
    for dt in np.diff(times):
        x, h = robot.integrate(x, u, float(dt), h=h)
        out.append(x)
    return np.array(out)


def _fmusim(fmu, tmp_path, mode, start, outputs, stop=2.0):
    out = tmp_path / f"fmusim_{mode}.csv"
    cmd = [FMUSIM, "--interface-type", mode, "--stop-time", str(stop), "--output-interval", "0.1",
           "--output-file", str(out)]
    if mode == "me":
        cmd += ["--solver", "cvode", "--tolerance", "1e-10"]
    for name, value in start.items():
        cmd += ["--start-value", name, repr(float(value))]
    for name in outputs:
        cmd += ["--output-variable", name]
    proc = subprocess.run([*cmd, str(fmu)], capture_output=True, text=True, timeout=300)
    return proc, out


@needs_fmusim
@pytest.mark.parametrize("mode", ["cs", "me"])
@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("name", ROBOTS)
def test_fmusim_follows_robot_integrate(robots, tmp_path, name, version, mode):
    """fmusim over 2 s, constant inputs, moving start: co-simulation runs the library's own
    Dormand-Prince with the step carried between doSteps, so it agrees to rounding (1e-12 over
    20 steps); Model Exchange under CVODE at rtol 1e-10 (its atol = rtol * nominal 1) agrees to
    1e-6 (two adaptive integrators at tight tolerances over 2 s; seen: 4e-8 planar, 4e-9 spatial)."""
    robot = robots[name]
    u = _inputs(robot)
    x0 = np.concatenate([robot.home_configuration(), 0.2 * np.sin(np.arange(robot.nv))])
    start = {f"u_{n}": val for n, val in zip(robot.actuator_names, u)}
    start.update({f"q0_{n}": val for n, val in zip(robot.coordinate_names, x0[:robot.nq])})
    start.update({f"v0_{n}": val for n, val in zip(robot.velocity_names, x0[robot.nq:])})
    names = _state_names(robot)
    proc, out = _fmusim(cached_fmu(name, version), tmp_path, mode, start, names)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    t, X = _read_csv(out, names)
    np.testing.assert_allclose(t, np.linspace(0.0, 2.0, 21), atol=1e-12)
    ref = _stepped(robot, x0, u, t)
    assert np.abs(ref[-1] - x0).max() > 0.1  # it moved: the comparison can fail
    np.testing.assert_allclose(X, ref, rtol=0, atol=1e-12 if mode == "cs" else 1e-6)


@needs_fmusim
@pytest.mark.parametrize("mode", ["cs", "me"])
@pytest.mark.parametrize("version", [2, 3])
def test_fmusim_reports_unphysical_parameters(tmp_path, version, mode):
    """The FMU's refusal at exitInitializationMode reaches fmusim's user: non-zero exit, the
    variables named (uy_3dof's satellite: Ixx = Iyy = 1400, so Ixy = 1500 is not positive definite)."""
    fmu = cached_fmu("uy_3dof", version)
    for start, named in (({"Ixy_satellite": 1500.0}, "Ixx_satellite..Izz_satellite"),
                         ({"m_satellite": -1.0}, "m_satellite")):
        proc, _ = _fmusim(fmu, tmp_path, mode, start, [], stop=0.1)
        assert proc.returncode != 0
        assert named in proc.stdout + proc.stderr


def _fmucheck(fmu, tmp_path, mode, robot, u, h):
    inputs = tmp_path / "inputs.csv"
    inputs.write_text("time," + ",".join(f"u_{n}" for n in robot.actuator_names) + "\n"
                      + "".join(f"{t}," + ",".join(repr(float(x)) for x in u) + "\n" for t in (0.0, 2.0)))
    out, log = tmp_path / f"fmucheck_{mode}.csv", tmp_path / f"fmucheck_{mode}.log"
    proc = subprocess.run([FMUCHECK, "-k", mode, "-l", "3", "-s", "1", "-h", repr(h), "-n", "10", "-i", str(inputs),
                           "-o", str(out), "-e", str(log), "-t", str(tmp_path), str(fmu)],
                          capture_output=True, text=True, timeout=300)
    return proc, out, log.read_text()


@needs_fmucheck
@pytest.mark.parametrize("name", ROBOTS)
def test_fmucheck_reports_nothing_and_simulates_like_robot_integrate(robots, tmp_path, name):
    """FMUComplianceChecker (FMI 2): XML, co-simulation and Model Exchange checks without a warning
    or error.  Co-simulation at 1 ms communication steps from rest under constant inputs ends where
    Robot.integrate does (1e-10: the same integrator, restarted step sizes); Model Exchange is its
    fixed-step forward Euler, so the end-state error is first order in h: quartering h divides it
    by 4 (3.5..4.5: the O(h^2) remainder at h = 1 ms and 0.25 ms)."""
    robot = robots[name]
    u = _inputs(robot)
    fmu = cached_fmu(name, 2)
    x0 = np.concatenate([robot.home_configuration(), np.zeros(robot.nv)])
    x_ref, _ = robot.integrate(x0, u, 1.0)
    assert np.abs(x_ref - x0).max() > 0.1  # it moved
    errors = {}
    for mode, h in (("cs", 1e-3), ("me", 1e-3), ("me", 2.5e-4)):
        proc, out, log = _fmucheck(fmu, tmp_path, mode, robot, u, h)
        assert proc.returncode == 0, log[-2000:]
        summary = log[log.rindex("FMU check summary"):]
        assert "0 warning(s) and error(s)" in summary and "0 Warning(s)" in summary and "0 Error(s)" in summary, summary
        t, X = _read_csv(out, _state_names(robot))
        assert t[-1] == pytest.approx(1.0)
        errors[mode, h] = np.abs(X[-1] - x_ref).max()
    assert errors["cs", 1e-3] < 1e-10
    assert 3.5 < errors["me", 1e-3] / errors["me", 2.5e-4] < 4.5, errors
