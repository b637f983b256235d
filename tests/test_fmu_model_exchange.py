"""The plant FMU as Model Exchange (FMI 2 and 3, beside co-simulation in the same FMU) and its
directional / adjoint derivatives, against the library (Robot.integrate, finite differences of
Robot.state_derivative, Robot.forward_dynamics_derivatives).

Checked with FMPy (simulate_fmu with CVODE, and raw FMI calls); fmusim and FMUComplianceChecker
in tests/test_fmu_external_tools.py (when they are on PATH).
"""
from __future__ import annotations

import ctypes
import zipfile
from xml.etree import ElementTree as ET

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

import freeflyer
from freeflyer.fmu.builder import cached_fmu
from freeflyer.model import codegen

pytestmark = pytest.mark.skipif(codegen.find_c_compiler() is None, reason="building an FMU needs a C compiler")
VERSIONS = (2, 3)
ROBOTS = ("pm_planar_3arm", "uy_3dof")


@pytest.fixture(scope="module")
def robots():
    return {n: freeflyer.load_robot(n) for n in ROBOTS}


def _inputs(robot):
    k = np.arange(robot.nu)
    return 0.3 * robot.actuator_limits * np.cos(0.7 + 0.9 * k)


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("name", ROBOTS)
def test_fmu_with_model_exchange_and_co_simulation_validates(name, version):
    path = cached_fmu(name, version)
    assert validate_fmu(str(path)) == []
    md = read_model_description(str(path))
    assert md.modelExchange is not None and md.coSimulation is not None
    with zipfile.ZipFile(path) as zf:
        root = ET.fromstring(zf.read("modelDescription.xml"))
    for iface in ("ModelExchange", "CoSimulation"):
        attrs = root.find(iface).attrib
        if version == 2:
            assert attrs["providesDirectionalDerivative"] == "true"
        else:
            assert attrs["providesDirectionalDerivatives"] == "true" and attrs["providesAdjointDerivatives"] == "true"
    states = [v.name for v in md.modelVariables if v.name.startswith(("q_", "v_"))]
    derivs = [d.variable for d in md.derivatives]
    assert [d.name for d in derivs] == [f"der({s})" for s in states]
    assert [d.derivative.name for d in derivs] == states


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("name", ROBOTS)
def test_model_exchange_with_cvode_follows_robot_integrate(robots, name, version):
    """FMPy's ME simulation (CVODE at rtol 1e-10) of the plant under constant inputs ends where
    Robot.integrate does; 1e-6: two different adaptive integrators at tight tolerances over 1 s."""
    robot = robots[name]
    u = _inputs(robot)
    start = {f"u_{n}": float(val) for n, val in zip(robot.actuator_names, u)}
    x0 = np.concatenate([robot.home_configuration(), np.zeros(robot.nv)])
    x0[robot.nq:] = 0.2 * np.sin(np.arange(robot.nv))
    names_q = [f"q_{n}" for n in robot.coordinate_names]
    names_v = [f"v_{n}" for n in robot.velocity_names]
    start.update({f"q0_{n}": float(val) for n, val in zip(robot.coordinate_names, x0[:robot.nq])})
    start.update({f"v0_{n}": float(val) for n, val in zip(robot.velocity_names, x0[robot.nq:])})
    res = simulate_fmu(str(cached_fmu(name, version)), fmi_type="ModelExchange", solver="CVode", stop_time=1.0,
                       output_interval=0.5, relative_tolerance=1e-10, start_values=start, output=names_q + names_v)
    x_me = np.array([res[n][-1] for n in names_q + names_v])
    x_py, _ = robot.integrate(x0, u, 1.0)
    assert np.abs(x_py - x0).max() > 1e-2  # it moved: the comparison can fail
    np.testing.assert_allclose(x_me, x_py, rtol=0, atol=1e-6)


def _instance(path, version, kind):
    """A raw FMPy instance (``kind``: "ME" or "CS"), initialized at the start values."""
    from fmpy.fmi2 import FMU2Model, FMU2Slave
    from fmpy.fmi3 import FMU3Model, FMU3Slave

    md = read_model_description(str(path))
    unzip = extract(str(path))
    iface = md.modelExchange if kind == "ME" else md.coSimulation
    cls = {(2, "ME"): FMU2Model, (2, "CS"): FMU2Slave, (3, "ME"): FMU3Model, (3, "CS"): FMU3Slave}[version, kind]
    fmu = cls(guid=md.guid, unzipDirectory=unzip, modelIdentifier=iface.modelIdentifier, instanceName="d")
    fmu.instantiate()
    if version == 2:
        fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    if kind == "ME":
        fmu.enterContinuousTimeMode()
    return fmu, {v.name: v.valueReference for v in md.modelVariables}


def _set_state_and_inputs(fmu, version, vr, robot, x, u):
    setter = fmu.setReal if version == 2 else fmu.setFloat64
    setter([vr[f"u_{n}"] for n in robot.actuator_names], list(u))
    fmu.setContinuousStates((ctypes.c_double * len(x))(*x), len(x))


def _derivatives(fmu, version, nx):
    buf = (ctypes.c_double * nx)()
    (fmu.getDerivatives if version == 2 else fmu.getContinuousStateDerivatives)(buf, nx)
    return np.array(buf)


def _random_point(robot, seed=3):
    rng = np.random.default_rng(seed)
    q, v = robot.random_state(rng)
    u = rng.uniform(-0.5, 0.5, robot.nu) * robot.actuator_limits
    return np.concatenate([q, v]), u


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("name", ROBOTS)
def test_directional_derivatives_are_the_jacobian_of_the_state_derivative(robots, name, version):
    """d der(x) / d (x, u) from getDirectionalDerivative equals central differences of
    Robot.state_derivative (raw coordinates, 1e-6 relative), its v and u blocks equal
    Robot.forward_dynamics_derivatives (1e-10), and (FMI 3) the adjoint is its transpose."""
    robot = robots[name]
    fmu, vr = _instance(cached_fmu(name, version), version, "ME")
    try:
        x, u = _random_point(robot)
        states = [f"q_{n}" for n in robot.coordinate_names] + [f"v_{n}" for n in robot.velocity_names]
        ders = [vr[f"der({s})"] for s in states]
        knowns = [vr[s] for s in states] + [vr[f"u_{n}"] for n in robot.actuator_names]
        _set_state_and_inputs(fmu, version, vr, robot, x, u)
        n_k = len(knowns)
        J = np.column_stack([fmu.getDirectionalDerivative(ders, knowns, list(e)) for e in np.eye(n_k)])
        h = 1e-6
        nx = len(x)
        cols = []
        for j in range(n_k):
            e = np.zeros(n_k)
            e[j] = h
            f = [robot.state_derivative(x + s * e[:nx], u + s * e[nx:]) for s in (1, -1)]
            cols.append((f[0] - f[1]) / (2 * h))
        J_fd = np.column_stack(cols)
        assert np.abs(J - J_fd).max() <= 1e-6 * np.abs(J_fd).max()
        q, v = x[:robot.nq], x[robot.nq:]
        _, da_dv, da_du = robot.forward_dynamics_derivatives(q, v, u)
        np.testing.assert_allclose(J[robot.nq:, nx - robot.nv:nx], da_dv, rtol=0, atol=1e-10 * np.abs(da_dv).max())
        np.testing.assert_allclose(J[robot.nq:, nx:], da_du, rtol=0, atol=1e-10 * np.abs(da_du).max())
        # the FMU's derivatives are those of the model it simulates: getDerivatives = state_derivative
        np.testing.assert_allclose(_derivatives(fmu, version, nx), robot.state_derivative(x, u), rtol=0, atol=1e-12)
        if version == 3:
            rng = np.random.default_rng(1)
            w = rng.normal(size=len(ders))
            adj = np.asarray(fmu.getAdjointDerivative(ders, knowns, list(w), nSensitivity=len(knowns)))
            np.testing.assert_allclose(adj, J.T @ w, rtol=0, atol=1e-10 * np.abs(J).max() * np.abs(w).max())
    finally:
        fmu.terminate()
        fmu.freeInstance()


@pytest.mark.parametrize("version", VERSIONS)
def test_co_simulation_directional_derivatives_of_outputs(robots, version):
    """A CS instance serves d(outputs)/d(states, inputs): the end-effector positions w.r.t. the
    state (central differences of Robot.end_effector_poses), no feedthrough from the inputs,
    and the state outputs' identity."""
    robot = robots["uy_3dof"]
    fmu, vr = _instance(cached_fmu("uy_3dof", version), version, "CS")
    try:
        q0 = robot.home_configuration()
        states = [f"q_{n}" for n in robot.coordinate_names] + [f"v_{n}" for n in robot.velocity_names]
        ee = robot.end_effector_names[0]
        unknowns = [vr[f"r_{ee}_{a}"] for a in "xyz"] + [vr[states[-1]]]
        knowns = [vr[s] for s in states] + [vr[f"u_{n}"] for n in robot.actuator_names]
        J = np.column_stack([fmu.getDirectionalDerivative(unknowns, knowns, list(e)) for e in np.eye(len(knowns))])
        h = 1e-6
        cols = []
        for j in range(robot.nq):
            e = np.zeros(robot.nq)
            e[j] = h
            cols.append((robot.end_effector_poses(q0 + e)[ee][0] - robot.end_effector_poses(q0 - e)[ee][0]) / (2 * h))
        np.testing.assert_allclose(J[:3, :robot.nq], np.column_stack(cols), rtol=0, atol=1e-8)
        assert not J[:3, robot.nq:].any()  # positions depend on q only (no v, no u)
        expected = np.zeros(len(knowns))
        expected[len(states) - 1] = 1.0
        np.testing.assert_array_equal(J[3], expected)
    finally:
        fmu.terminate()
        fmu.freeInstance()


def test_model_exchange_refuses_co_simulation_calls_and_the_reverse(robots):
    me, _ = _instance(cached_fmu("pm_planar_3arm", 2), 2, "ME")
    cs, _ = _instance(cached_fmu("pm_planar_3arm", 2), 2, "CS")
    try:
        do_step = me.dll.fmi2DoStep  # FMPy binds no doStep for ME instances: call the binary's
        do_step.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int]
        assert do_step(me.component, 0.0, 1e-3, 1) == 3  # fmi2Error
        get_derivatives = cs.dll.fmi2GetDerivatives
        get_derivatives.argtypes = [ctypes.c_void_p, ctypes.POINTER(ctypes.c_double), ctypes.c_size_t]
        assert get_derivatives(cs.component, (ctypes.c_double * 16)(), 16) == 3
    finally:
        for f in (me, cs):
            f.terminate()
            f.freeInstance()
