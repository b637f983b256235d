"""The plant as an FMU (FMI 2.0 / 3.0 co-simulation): build, validation, open and closed loop
against the Python plant, robustness, bad input.

Each FMU is built once per module (a few seconds of C compilation) into a temporary directory.
"""
from __future__ import annotations

import inspect
import math
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

import freeflyer
from freeflyer.fmu.builder import FMUBuildError, build_fmu, cached_fmu
from freeflyer.fmu.model_description import FMU_FUNCTIONS
from freeflyer.model import codegen
from freeflyer.scenarios.closed_loop import run_closed_loop
from freeflyer.model.codegen import IntegrationError
from freeflyer.scenarios.fmu_plant import FMUPlant
from freeflyer.scenarios.maneuver import build_closed_loop, run_maneuver
from freeflyer.model.rotations import np_quat_to_matrix
from freeflyer.model.uncertainty import perturbed_description
from freeflyer.pipelines.schema import register

ROOT = Path(__file__).resolve().parents[1]
CONF = str(ROOT / "conf")
ROBOTS = ("pm_planar_3arm", "uy_3dof")
VERSIONS = (2, 3)
DT = 1e-3  # s, communication step

pytestmark = pytest.mark.skipif(codegen.find_c_compiler() is None, reason="building an FMU needs a C compiler")
register()


@pytest.fixture(scope="module")
def fmu_path():
    """``fmu_path(robot, version)``: the FMU from the code cache (``cached_fmu``, the same files
    test_fmu_hygiene, test_fmu_model_exchange and test_fmu_rebuilt use: built once per test run).
    ``build_fmu`` itself is run by the CLI and pipeline tests below."""
    return cached_fmu


@pytest.fixture(scope="module")
def python_plant():
    """``python_plant(key, robot, x0, u_of, n_steps)``: :func:`_python_plant`, run once per key in
    the module (the FMI 2 and FMI 3 cases compare against the same Python run)."""
    runs: dict = {}

    def get(key, robot, x0, u_of, n_steps):
        if key not in runs:
            runs[key] = _python_plant(robot, x0, u_of, n_steps)
        return runs[key]

    return get


@pytest.fixture(scope="module")
def robots():
    return {name: freeflyer.load_robot(name) for name in ROBOTS}


def _x0(robot):
    return np.concatenate([robot.home_configuration(), np.zeros(robot.nv)])


def _inputs(robot, t):
    """u(t): thrusters and joints at 30 % of their limits, a different sinusoid each."""
    k = np.arange(robot.nu)
    return 0.3 * robot.actuator_limits * np.sin((0.4 + 0.3 * k) * t + 0.9 * k)


def _python_plant(robot, x0, u_of, n_steps, rtol=1e-10, atol=1e-12):
    """The Python plant stepped at the FMU's communication points (h carried over, as the FMU)."""
    xs, x, h = [x0], x0, 0.0
    for k in range(n_steps):
        x, h = robot.integrate(x, u_of(k * DT), DT, rtol=rtol, atol=atol, h=h)
        xs.append(x)
    return np.array(xs)


def _fmu_run(plant, x0, u_of, n_steps):
    xs, x = [x0], x0
    for k in range(n_steps):
        x = plant.step(x, u_of(k * DT), DT)
        xs.append(x)
    return np.array(xs)


# --------------------------------------------------------------------------- export


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("robot_name", ROBOTS)
def test_fmu_validates(fmu_path, robot_name, version):
    assert validate_fmu(str(fmu_path(robot_name, version))) == []


@pytest.mark.parametrize("version", VERSIONS)
def test_archive_carries_binary_sources_and_the_generated_model(fmu_path, robots, version):
    robot = robots["pm_planar_3arm"]
    path = fmu_path("pm_planar_3arm", version)
    names = set(zipfile.ZipFile(path).namelist())
    platform = "linux64" if version == 2 else "x86_64-linux"
    if sys.platform.startswith("linux") and sys.maxsize > 2**32:
        assert f"binaries/{platform}/freeflyer_pm_planar_3arm.so" in names
    md = read_model_description(str(path))
    units = md.buildConfigurations[0].sourceFileSets[0].sourceFiles  # FMI 2 SourceFiles / FMI 3 buildDescription
    assert set(units) == {"model.c", "ff_fmu.c", f"fmi{version}_functions.c"}
    assert {f"sources/{f}" for f in units + ["ff_integrator.c", "ff_fmu.h", "ff_model_config.h"]} <= names
    # The model C is what the Python simulator's code generator emits for the same derivation,
    # and the integrator is the Python plant's file, unchanged.
    with zipfile.ZipFile(path) as zf:
        model_c = zf.read("sources/model.c").decode()
        integrator_c = zf.read("sources/ff_integrator.c").decode()
    from freeflyer.fmu.builder import _HIDDEN, model_functions  # the visibility prelude: internal symbols hidden

    functions = model_functions(robot)  # the model and its directional/adjoint derivatives
    assert set(FMU_FUNCTIONS) | {"fmu_jvp", "fmu_vjp"} == set(functions)
    expected = codegen.generate_source(functions, prefix="freeflyer_pm_planar_3arm")

    assert model_c == _HIDDEN + expected
    assert integrator_c == codegen.integrator_source()


@pytest.mark.parametrize("robot_name", ROBOTS)
def test_variables_units_and_start_values(fmu_path, robots, robot_name):
    robot = robots[robot_name]
    md = read_model_description(str(fmu_path(robot_name, 2)))
    v = {var.name: var for var in md.modelVariables}
    assert [n for n in v if n.startswith("u_")] == [f"u_{n}" for n in robot.actuator_names]
    outputs = [n for n in v if v[n].causality == "output"]
    assert outputs[:robot.nq + robot.nv] == ([f"q_{n}" for n in robot.coordinate_names]
                                             + [f"v_{n}" for n in robot.velocity_names])
    for ee in robot.end_effector_names:
        assert {f"r_{ee}_{a}" for a in "xyz"} <= set(outputs)
    assert {"r0_x", "T0_11", "T0_33", "P_x", "L_z"} <= set(outputs)
    assert all(v[n].unit for n in v if v[n].causality in ("input", "output"))
    assert v["u_f_x"].unit == "N" and v["u_n_z"].unit == "N.m" and v[f"u_{robot.joint_names[0]}"].unit == "N.m"
    np.testing.assert_array_equal([float(v[f"q0_{n}"].start) for n in robot.coordinate_names], robot.home_configuration())
    assert all(float(v[f"v0_{n}"].start) == 0.0 for n in robot.velocity_names)
    # every mass and inertia entry is there, with the robot's values; the ones the model uses are parameters
    names = [f"{p}_{b}" for b in robot.body_names for p in ("m", "Ixx", "Ixy", "Ixz", "Iyy", "Iyz", "Izz")]
    np.testing.assert_array_equal([float(v[n].start) for n in names], robot.parameters)
    assert all(v[f"m_{b}"].causality == "parameter" for b in robot.body_names)
    if robot.planar:  # the planar dynamics do not see Ixx, Ixy, Iyy
        assert v[f"Ixx_{robot.body_names[0]}"].variability == "constant"
        assert v[f"Izz_{robot.body_names[0]}"].causality == "parameter"
    else:
        assert all(v[n].causality == "parameter" for n in names)
    assert v["rtol"].variability == "tunable" and v["max_steps"].type == "Integer"


def test_binary_links_only_libc_and_libm(fmu_path, tmp_path):
    if not (sys.platform.startswith("linux") and shutil.which("ldd") and shutil.which("nm")):
        pytest.skip("needs Linux ldd and nm")
    for version in VERSIONS:
        unzip = extract(str(fmu_path("pm_planar_3arm", version)), unzipdir=tmp_path / f"v{version}")
        lib = next(Path(unzip, "binaries").glob("*/*.so"))
        libs = {line.split()[0] for line in subprocess.run(["ldd", str(lib)], capture_output=True, text=True,
                                                            check=True).stdout.splitlines() if line.strip()}
        allowed = ("linux-vdso.so", "libc.so", "libm.so", "/lib64/ld-linux", "ld-linux")
        assert all(name.startswith(allowed) for name in libs), libs
        exported = [line.split()[-1] for line in subprocess.run(["nm", "-D", "--defined-only", str(lib)],
                                                                capture_output=True, text=True, check=True).stdout.splitlines()]
        assert exported and all(s.startswith(f"fmi{version}") for s in exported), exported


# ------------------------------------------------------------------------ open loop


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("robot_name", ROBOTS)
def test_open_loop_constant_input_equals_python_plant(fmu_path, robots, python_plant, robot_name, version):
    """1e-9: the FMU runs the Python plant's integrator over the same generated model."""
    robot = robots[robot_name]
    u = _inputs(robot, 1.0)
    x0 = _x0(robot)
    with FMUPlant(fmu_path(robot_name, version), rtol=1e-10, atol=1e-12) as plant:
        x_fmu = _fmu_run(plant, x0, lambda t: u, 2000)
    x_py = python_plant(("constant", robot_name), robot, x0, lambda t: u, 2000)
    assert np.abs(x_fmu - x_py).max() <= 1e-9
    assert np.abs(x_py[-1] - x0).max() > 1e-2  # it moved


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("robot_name", ROBOTS)
def test_open_loop_15s_time_varying_inputs_equal_python_plant(fmu_path, robots, python_plant, robot_name, version):
    """The issue's bound: a 15 s maneuver at 1 ms communication steps within 1e-9 of the Python plant."""
    robot = robots[robot_name]
    x0 = _x0(robot)
    with FMUPlant(fmu_path(robot_name, version), rtol=1e-10, atol=1e-12) as plant:
        x_fmu = _fmu_run(plant, x0, lambda t: _inputs(robot, t), 15000)
        assert plant.t == pytest.approx(15.0, abs=1e-9)
    x_py = python_plant(("15s", robot_name), robot, x0, lambda t: _inputs(robot, t), 15000)
    assert np.abs(x_fmu - x_py).max() <= 1e-9
    if not robot.planar:  # the quaternion inside stays a unit quaternion
        assert np.abs(np.linalg.norm(x_fmu[:, 3:7], axis=1) - 1.0).max() < 1e-9


@pytest.mark.parametrize("version", VERSIONS)
def test_fmpy_simulate_fmu_drives_it(fmu_path, robots, version):
    """FMPy's generic co-simulation master (start values, fixed step) gives the Python plant's run."""
    from fmpy import simulate_fmu

    robot = robots["pm_planar_3arm"]
    joint = robot.actuator_names[3]
    res = simulate_fmu(str(fmu_path("pm_planar_3arm", version)), stop_time=0.5, step_size=DT, output_interval=DT,
                       start_values={"u_f_x": 2.0, f"u_{joint}": 1.0}, output=["q_x_cm", f"q_{joint}"])
    u = np.zeros(robot.nu)
    u[0], u[3] = 2.0, 1.0
    x = _python_plant(robot, _x0(robot), lambda t: u, 500)[-1]
    assert res["time"][-1] == pytest.approx(0.5)
    np.testing.assert_allclose([res["q_x_cm"][-1], res[f"q_{joint}"][-1]], [x[0], x[3]], rtol=0, atol=1e-12)


@pytest.mark.parametrize("robot_name", ROBOTS)
def test_open_loop_against_scipy_dop853(fmu_path, robots, robot_name):
    """Another engine: scipy's DOP853 on the state derivative, 2 s of constant input.
    1e-10: both at tight tolerances (FMU rtol 1e-12, DOP853 rtol 1e-13)."""
    from scipy.integrate import solve_ivp

    robot = robots[robot_name]
    x0, u = _x0(robot), _inputs(robot, 0.5)
    with FMUPlant(fmu_path(robot_name, 3), rtol=1e-12, atol=1e-14) as plant:
        x_fmu = _fmu_run(plant, x0, lambda t: u, 2000)
    sol = solve_ivp(lambda _t, x: robot.state_derivative(x, u), (0.0, 2.0), x0, method="DOP853",
                    rtol=1e-13, atol=1e-15, t_eval=np.arange(2001) * DT)
    assert np.abs(x_fmu - sol.y.T).max() <= 1e-10


@pytest.mark.parametrize("robot_name", ROBOTS)
def test_outputs_are_the_model_at_the_fmu_state(fmu_path, robots, robot_name):
    robot = robots[robot_name]
    x0 = _x0(robot)
    names = (["r0_x", "r0_y", "r0_z"] + [f"T0_{i}{j}" for i in (1, 2, 3) for j in (1, 2, 3)]
             + [f"r_{e}_{a}" for e in robot.end_effector_names for a in "xyz"]
             + ["P_x", "P_y", "P_z", "L_x", "L_y", "L_z"])
    with FMUPlant(fmu_path(robot_name, 2)) as plant:
        x = _fmu_run(plant, x0, lambda t: _inputs(robot, t), 500)[-1]
        got = plant.get(names)
    q, v = x[:robot.nq], x[robot.nq:]
    r0, T0 = robot.body_poses(q)[robot.body_names[0]]
    ee = np.concatenate([robot.end_effector_poses(q)[e][0] for e in robot.end_effector_names])
    P, L = robot.momentum(q, v)
    np.testing.assert_allclose(got, np.concatenate([r0, T0.ravel(), ee, P, L]), rtol=0, atol=1e-12)
    if not robot.planar:
        np.testing.assert_allclose(T0, np_quat_to_matrix(q[3:7]), atol=1e-12)


@pytest.mark.parametrize("robot_name", ROBOTS)
def test_momentum_conserved_without_thrusters(fmu_path, robots, robot_name):
    """Physics: joint torques alone leave the linear and angular momentum unchanged (U&Y Eq. 2-3);
    1e-9 relative to their scale: rtol 1e-10 over 5 s."""
    robot = robots[robot_name]
    n_base = 3 if robot.planar else 6
    q0, v0 = robot.random_state(np.random.default_rng(7), scale=0.1)
    with FMUPlant(fmu_path(robot_name, 3), rtol=1e-10, atol=1e-12) as plant:
        plant.initialize(np.concatenate([q0, v0]))
        m0 = plant.get(["P_x", "P_y", "P_z", "L_x", "L_y", "L_z"])
        x = np.concatenate([q0, v0])
        for k in range(5000):
            u = _inputs(robot, k * DT)
            u[:n_base] = 0.0
            x = plant.step(x, u, DT)
        m1 = plant.get(["P_x", "P_y", "P_z", "L_x", "L_y", "L_z"])
    scale = max(np.abs(m0).max(), 1.0)
    assert np.abs(m1 - m0).max() <= 1e-9 * scale
    assert np.abs(x[robot.nq:] - v0).max() > 1e-3  # the joints did move


@pytest.mark.parametrize("version", VERSIONS)
def test_perturbed_mass_parameters_reach_the_dynamics(fmu_path, robots, python_plant, version):
    """Setting the FMU's mass and inertia parameters equals the Python plant with those masses
    (Robot.with_mass_properties): the parameters feed the generated code in its p order."""
    robot = robots["uy_3dof"]
    perturbed = robot.with_mass_properties(perturbed_description(robot.description, 0.1, 3))
    names = [f"{p}_{b}" for b in robot.body_names for p in ("m", "Ixx", "Ixy", "Ixz", "Iyy", "Iyz", "Izz")]
    x0, u = _x0(robot), _inputs(robot, 2.0)
    with FMUPlant(fmu_path("uy_3dof", version), rtol=1e-10, atol=1e-12,
                  parameters=dict(zip(names, perturbed.parameters))) as plant:
        x_fmu = _fmu_run(plant, x0, lambda t: u, 1000)
    x_pert = python_plant("perturbed", perturbed, x0, lambda t: u, 1000)
    x_nominal = python_plant("nominal", robot, x0, lambda t: u, 1000)
    assert np.abs(x_fmu - x_pert).max() <= 1e-9
    assert np.abs(x_fmu - x_nominal).max() > 1e-3


# ---------------------------------------------------------------------- closed loop


def _cfg(overrides):
    with initialize_config_dir(config_dir=CONF, version_base="1.3"):
        return OmegaConf.to_container(compose(config_name="run", overrides=overrides), resolve=True)


@pytest.fixture(scope="module")
def native_runs():
    """The run pipeline's native pm_capture runs, whole scenario (chase, then capture)."""
    return {c: run_maneuver(_cfg([f"controller={c}"])) for c in ("mb1", "tj")}


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("controller_name", ["mb1", "tj"])
def test_closed_loop_through_fmpy_equals_native(fmu_path, native_runs, controller_name, version):
    """MB1 and TJ in Python drive the FMU through pm_capture; 1e-6 m in end-effector error."""
    native, info = native_runs[controller_name]
    cfg = _cfg([f"controller={controller_name}"])
    plant = freeflyer.load_robot(cfg["robot"])
    scenario, controller = build_closed_loop(cfg, plant)
    s = cfg["sim"]
    atol = inspect.signature(run_closed_loop).parameters["atol"].default  # what run_maneuver uses
    t_final = float(s["t_final"] if s.get("t_final") is not None else cfg["scenario"]["duration"])
    with FMUPlant(fmu_path("pm_planar_3arm", version), rtol=float(s["rtol"]), atol=atol) as fmu:
        result = run_closed_loop(plant, controller, scenario, t_final, 1.0 / float(s["control_rate"]),
                                 1.0 / float(s["output_rate"]), rtol=float(s["rtol"]), stepper=fmu.step)
    frame = pd.DataFrame(result.columns)
    assert result.status == info["status"] == "ok"
    assert set(frame.phase) == {"chase", "capture"}
    assert len(frame) == len(native)
    ee_cols = [c for c in native.columns if c.startswith("ee_pos_err_")]
    assert ee_cols
    assert np.abs(frame[ee_cols].to_numpy() - native[ee_cols].to_numpy()).max() <= 1e-6
    q_cols = [c for c in native.columns if c.startswith("q_")]
    assert np.abs(frame[q_cols].to_numpy() - native[q_cols].to_numpy()).max() <= 1e-9


def test_run_closed_loop_without_stepper_is_unchanged(robots):
    """The optional stepper leaves the default path as it was: stepping ``plant.integrate``
    by hand gives the same states."""
    cfg = _cfg(["controller=mb1", "sim.t_final=0.5"])
    plant = robots["pm_planar_3arm"]
    runs = []
    for use_stepper in (False, True):
        scenario, controller = build_closed_loop(cfg, plant)
        state = {"h": 0.0}

        def step(x, u, dt):
            x_next, state["h"] = plant.integrate(x, u, dt, rtol=1e-10, atol=1e-11, h=state["h"])
            return x_next

        res = run_closed_loop(plant, controller, scenario, 0.5, 0.01, 0.05, rtol=1e-10,
                              stepper=step if use_stepper else None)
        runs.append(pd.DataFrame(res.columns))
    assert runs[0].equals(runs[1])


# ----------------------------------------------------------------------- robustness


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
@pytest.mark.parametrize("version", VERSIONS)
def test_non_finite_input_is_an_error_with_a_message(fmu_path, robots, version, bad):
    robot = robots["pm_planar_3arm"]
    name = f"u_{robot.actuator_names[4]}"
    x0 = _x0(robot)
    with FMUPlant(fmu_path("pm_planar_3arm", version)) as plant:
        # raw FMI through FMPy: doStep returns fmi2Error / fmi3Error and logs why
        plant.initialize(x0)
        setter = plant.fmu.setReal if version == 2 else plant.fmu.setFloat64
        setter([plant.variables[name].valueReference], [bad])
        with pytest.raises(FMICallException, match="status 3"):
            plant.fmu.doStep(0.0, DT)
        status, category, message = plant.messages[-1]
        assert status == 3 and category == "logStatusError"
        assert f"input {name} = " in message and "is not finite" in message
        # through the stepper: IntegrationError, which run_closed_loop reports as diverged
        plant.initialize(x0)
        x = plant.step(x0, np.zeros(robot.nu), DT)
        u = np.zeros(robot.nu)
        u[4] = bad
        with pytest.raises(IntegrationError, match=rf"input {name} = -?(nan|inf) is not finite"):
            plant.step(x, u, DT)


@pytest.mark.parametrize("dt", [0.0, -1e-3, math.nan])
@pytest.mark.parametrize("version", VERSIONS)
def test_step_size_not_positive_is_an_error(fmu_path, robots, version, dt):
    robot = robots["pm_planar_3arm"]
    with FMUPlant(fmu_path("pm_planar_3arm", version)) as plant:
        x = plant.step(_x0(robot), np.zeros(robot.nu), DT)
        with pytest.raises(IntegrationError, match="communicationStepSize = .* must be > 0"):
            plant.step(x, np.zeros(robot.nu), dt)
        assert any("must be > 0" in m for s, _, m in plant.messages if s == 3)


@pytest.mark.parametrize("version", VERSIONS)
def test_reset_and_second_instantiation_repeat_the_run(fmu_path, robots, version):
    robot = robots["uy_3dof"]
    path = fmu_path("uy_3dof", version)
    x0 = _x0(robot)
    u_of = lambda t: _inputs(robot, t)  # noqa: E731
    with FMUPlant(path, rtol=1e-10, atol=1e-12) as plant:
        first = _fmu_run(plant, x0, u_of, 300)
        # an error, then reset and a new initialization at t = 0
        u_bad = np.full(robot.nu, np.nan)
        with pytest.raises(IntegrationError):
            plant.step(first[-1], u_bad, DT)
        plant.t = 0.0
        again = _fmu_run(plant, x0, u_of, 300)  # the state differs from the FMU's: it restarts (reset)
        # restart from a given state in the middle of a run
        plant.t = 100 * DT
        middle = _fmu_run(plant, first[100], lambda t: u_of(t + 100 * DT), 200)
    np.testing.assert_array_equal(again, first)
    np.testing.assert_allclose(middle, first[100:], rtol=0, atol=1e-12)  # h restarts: round-off only
    with FMUPlant(path, rtol=1e-10, atol=1e-12) as second:  # a new instance of the same FMU
        np.testing.assert_array_equal(_fmu_run(second, x0, u_of, 300), first)


@pytest.mark.parametrize("version", VERSIONS)
def test_two_instances_at_once_are_independent(fmu_path, robots, version, tmp_path):
    """Two instances of one loaded library, stepped alternately with different inputs and
    masses, give each its own solo run: no shared state in the FMU."""
    robot = robots["pm_planar_3arm"]
    path = fmu_path("pm_planar_3arm", version)
    unzip = extract(str(path), unzipdir=tmp_path / "shared")
    x0 = _x0(robot)
    ua, ub = _inputs(robot, 1.0), -0.5 * _inputs(robot, 2.0)
    heavy = {"m_spacecraft": 80.0}
    with FMUPlant(path) as p:
        solo_a = _fmu_run(p, x0, lambda t: ua, 400)
    with FMUPlant(path, parameters=heavy) as p:
        solo_b = _fmu_run(p, x0, lambda t: ub, 400)
    a = FMUPlant(path, unzip_dir=unzip, instance_name="a")
    b = FMUPlant(path, unzip_dir=unzip, instance_name="b", parameters=heavy)
    try:
        xa, xb = x0, x0
        for _ in range(400):
            xa = a.step(xa, ua, DT)
            xb = b.step(xb, ub, DT)
        np.testing.assert_array_equal(xa, solo_a[-1])
        np.testing.assert_array_equal(xb, solo_b[-1])
    finally:
        a.close()
        b.close()


@pytest.mark.parametrize("version", VERSIONS)
def test_fmu_state_save_restore_and_serialize(fmu_path, robots, version):
    """get/set FMU state and its serialization (canGetAndSetFMUstate, canSerializeFMUstate)."""
    robot = robots["pm_planar_3arm"]
    state_names = [f"q_{n}" for n in robot.coordinate_names] + [f"v_{n}" for n in robot.velocity_names]
    with FMUPlant(fmu_path("pm_planar_3arm", version)) as plant:
        plant.initialize(_x0(robot))
        f = plant.fmu
        setter = f.setReal if version == 2 else f.setFloat64
        setter([plant.variables[f"u_{n}"].valueReference for n in robot.actuator_names], list(_inputs(robot, 3.0)))

        def run(t0, n):
            for k in range(n):
                f.doStep(t0 + k * DT, DT)
            return plant.get(state_names)

        x = run(0.0, 50)
        get, put = (f.getFMUstate, f.setFMUstate) if version == 2 else (f.getFMUState, f.setFMUState)
        ser, deser = ((f.serializeFMUstate, f.deSerializeFMUstate) if version == 2
                      else (f.serializeFMUState, f.deserializeFMUState))
        saved = get()
        blob = ser(saved)
        ahead = run(50 * DT, 50)
        assert np.abs(ahead - x).max() > 1e-6
        put(saved)
        np.testing.assert_array_equal(plant.get(state_names), x)
        np.testing.assert_array_equal(run(50 * DT, 50), ahead)
        put(deser(blob))
        np.testing.assert_array_equal(run(50 * DT, 50), ahead)
        with pytest.raises(FMICallException):
            deser(blob[:-1])  # not a state of this FMU


@pytest.mark.parametrize("version", VERSIONS)
def test_integrator_parameters_h_max_and_max_steps(fmu_path, robots, version):
    robot = robots["pm_planar_3arm"]
    x0, u = _x0(robot), _inputs(robot, 1.0)
    x_py = _python_plant(robot, x0, lambda t: u, 200)
    # h_max splits each doStep into internal steps <= h_max: another step sequence, same solution;
    # 1e-9: two runs of Dormand-Prince at rtol 1e-10 over 0.2 s
    with FMUPlant(fmu_path("pm_planar_3arm", version), rtol=1e-10, atol=1e-12, parameters={"h_max": 2.5e-4}) as plant:
        x_fmu = _fmu_run(plant, x0, lambda t: u, 200)
    assert 0 < np.abs(x_fmu - x_py).max() <= 1e-9
    # too few internal steps for a long communication step: an error naming max_steps
    with FMUPlant(fmu_path("pm_planar_3arm", version), parameters={"max_steps": 2}) as plant:
        plant.initialize(x0)
        get_int = plant.fmu.getInteger if version == 2 else plant.fmu.getInt32
        assert list(get_int([plant.variables["max_steps"].valueReference])) == [2]
        with pytest.raises(IntegrationError, match="more than max_steps internal steps"):
            plant.step(x0, u, 2.0)


@pytest.mark.parametrize("version", VERSIONS)
def test_misuse_of_variables_is_refused(fmu_path, robots, version):
    robot = robots["pm_planar_3arm"]
    with FMUPlant(fmu_path("pm_planar_3arm", version)) as plant:
        plant.step(_x0(robot), np.zeros(robot.nu), DT)
        with pytest.raises(Exception, match="fixed parameter"):
            plant.set({"m_spacecraft": 60.0})  # after initialization
        with pytest.raises(Exception, match="an output"):
            plant.set({"q_x_cm": 1.0})
        with pytest.raises(Exception, match="constant"):
            plant.set({"Ixx_spacecraft": 1.0})  # the planar model does not depend on it
        plant.set({"rtol": 1e-8})  # tunable: fine between steps
        x = plant.step(plant.get([f"q_{n}" for n in robot.coordinate_names] + [f"v_{n}" for n in robot.velocity_names]),
                       np.zeros(robot.nu), DT)
        plant.set({"rtol": -1.0})
        with pytest.raises(IntegrationError, match="rtol = -1: must be > 0"):
            plant.step(x, np.zeros(robot.nu), DT)


def test_bad_initial_state_and_quaternion(fmu_path, robots):
    robot = robots["uy_3dof"]
    x0 = _x0(robot)
    with FMUPlant(fmu_path("uy_3dof", 2)) as plant:
        x = x0.copy()
        x[3:7] *= 2.0  # not a unit quaternion: normalized, with a warning
        plant.initialize(x)
        assert any(s == 1 and "normalized" in m for s, _, m in plant.messages)
        np.testing.assert_allclose(plant.get([f"q_{n}" for n in robot.coordinate_names[3:7]]), x0[3:7], atol=1e-15)
        x[3:7] = 0.0
        with pytest.raises(Exception, match="has norm 0: give a unit quaternion"):
            plant.initialize(x)


# ---------------------------------------------------------------- rebuild elsewhere


@pytest.mark.parametrize("version", VERSIONS)
def test_sources_rebuild_with_fmpy_compile(fmu_path, robots, version, tmp_path):
    """``fmpy compile`` (CMake over SourceFiles / buildDescription.xml) rebuilds the binary,
    and the rebuilt FMU steps like the original."""
    if shutil.which("cmake") is None:
        pytest.skip("fmpy compile needs cmake")
    build_platform_binary = pytest.importorskip("fmpy.build").build_platform_binary

    robot = robots["pm_planar_3arm"]
    path = fmu_path("pm_planar_3arm", version)
    unzip = extract(str(path), unzipdir=tmp_path / "rebuilt")
    shutil.rmtree(Path(unzip, "binaries"))
    (tmp_path / "build").mkdir()
    build_platform_binary(unzip, build_dir=tmp_path / "build")
    assert list(Path(unzip, "binaries").glob("*/*"))
    u = _inputs(robot, 1.0)
    rebuilt = FMUPlant(path, unzip_dir=unzip)
    try:
        x_rebuilt = _fmu_run(rebuilt, _x0(robot), lambda t: u, 200)
    finally:
        rebuilt.close()
    with FMUPlant(path) as original:
        x_original = _fmu_run(original, _x0(robot), lambda t: u, 200)
    np.testing.assert_allclose(x_rebuilt, x_original, rtol=0, atol=1e-12)


# ------------------------------------------------------------------------ bad input


def _one_line(exc) -> str:
    msg = str(exc.value)
    assert "\n" not in msg and msg
    return msg


def test_unknown_robot(tmp_path):
    with pytest.raises(FMUBuildError) as exc:
        build_fmu("no_such_robot", tmp_path / "x.fmu")
    assert "robot: no_such_robot: unknown robot name" in _one_line(exc) and "built-in" in str(exc.value)


@pytest.mark.parametrize("version", [1, "1.0", 4, "2.1", "fmi2"])
def test_unsupported_fmi_version(tmp_path, version):
    with pytest.raises(FMUBuildError) as exc:
        build_fmu("pm_planar_3arm", tmp_path / "x.fmu", version)
    assert "use 2 for FMI 2.0 or 3 for FMI 3.0" in _one_line(exc)


def test_unwritable_output_path(tmp_path):
    a_file = tmp_path / "file.txt"
    a_file.write_text("")
    (tmp_path / "dir.fmu").mkdir()
    cases = {a_file / "x.fmu": "is not a directory", tmp_path / "missing" / "x.fmu": "does not exist",
             tmp_path / "dir.fmu": "is a directory", tmp_path / "x.zip": "must end in .fmu"}
    for out, reason in cases.items():
        with pytest.raises(FMUBuildError) as exc:
            build_fmu("pm_planar_3arm", out)
        assert _one_line(exc).startswith("fmu.out: ") and reason in str(exc.value)


def test_no_c_compiler(tmp_path, monkeypatch):
    monkeypatch.setenv("CC", "/nonexistent/cc")
    with pytest.raises(FMUBuildError) as exc:
        build_fmu("pm_planar_3arm", tmp_path / "x.fmu")
    assert "'/nonexistent/cc' (from CC) not found: install gcc" in _one_line(exc)
    monkeypatch.delenv("CC")
    monkeypatch.setenv("PATH", str(tmp_path))  # nothing on PATH
    with pytest.raises(FMUBuildError) as exc:
        build_fmu("pm_planar_3arm", tmp_path / "x.fmu")
    assert "no C compiler found" in _one_line(exc) and "install" in str(exc.value)
    assert not (tmp_path / "x.fmu").exists()


def _cli(args, tmp_path, env=None):
    import os

    return subprocess.run([sys.executable, "-m", "pipelines.fmu", *args, f"hydra.run.dir={tmp_path / 'run'}"],
                          cwd=ROOT, capture_output=True, text=True, env={**os.environ, **(env or {})})


@pytest.mark.parametrize("args,env,message", [
    (["robot=no_such_robot"], None, "error: robot: unknown robot 'no_such_robot'"),
    (["fmu.version=1"], None, "error: fmu.version: FMI 1 is not supported"),
    (["fmu.out=/nonexistent-dir/x.fmu"], None, "error: fmu.out: cannot write"),
    ([], {"CC": "/nonexistent/cc"}, "error: C compiler '/nonexistent/cc' (from CC) not found"),
])
def test_cli_bad_input_is_one_line(tmp_path, args, env, message):
    proc = _cli(args, tmp_path, env)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(message), proc.stderr


def test_cli_builds_an_fmu(tmp_path):
    out = tmp_path / "uy.fmu"
    proc = _cli(["robot=uy_3dof", "fmu.version=3", f"fmu.out={out}"], tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert str(out) in proc.stdout
    assert read_model_description(str(out)).fmiVersion == "3.0"
    assert validate_fmu(str(out)) == []


def test_pipeline_default_output_is_the_run_directory(tmp_path):
    from freeflyer.pipelines.fmu import execute

    with initialize_config_dir(config_dir=CONF, version_base="1.3"):
        cfg = compose(config_name="fmu", overrides=["fmu.version=3"])
    path = execute(cfg, tmp_path)
    assert path == tmp_path / "freeflyer_pm_planar_3arm_fmi3.fmu" and path.exists()
    mask = os.umask(0)
    os.umask(mask)
    assert path.stat().st_mode & 0o777 == 0o666 & ~mask   # the umask's mode, not mkstemp's 0600


def test_cached_fmu_builds_once(tmp_path, monkeypatch):
    monkeypatch.setenv("FREEFLYER_CACHE_DIR", str(tmp_path))
    first = cached_fmu("pm_planar_3arm", 2)
    stamp = first.stat().st_mtime_ns
    again = cached_fmu("pm_planar_3arm", 2)
    assert again == first and again.stat().st_mtime_ns == stamp
    assert first.parent == tmp_path / "fmu" and validate_fmu(str(first)) == []


def test_run_pipeline_with_fmu_plant(tmp_path):
    """`python -m pipelines.run sim.plant=fmu` steps the FMU instead of the native plant and
    gives the native run's result."""
    repo = Path(__file__).resolve().parents[1]
    outs = {}
    for plant in ("native", "fmu"):
        out = tmp_path / plant
        proc = subprocess.run([sys.executable, "-m", "pipelines.run", "controller=tj", "sim.t_final=2.0",
                               f"sim.plant={plant}", f"hydra.run.dir={out}"], capture_output=True, text=True, cwd=repo)
        # 2 s ends in the chase (missed, exit 1): enough to compare the two plants
        assert proc.returncode == 1 and proc.stdout.startswith("missed: "), proc.stderr[-2000:]
        outs[plant] = pd.read_parquet(out / "samples")
    # 1e-6 m: the tolerance (in practice both step the same integrator on the same C)
    assert np.abs(outs["fmu"].ee_pos_err_arm1_ee - outs["native"].ee_pos_err_arm1_ee).max() <= 1e-6
    assert np.abs(outs["fmu"].q_x_cm - outs["native"].q_x_cm).max() <= 1e-9
