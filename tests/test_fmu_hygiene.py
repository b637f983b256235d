"""The plant FMU refuses what is not physical or not allowed, applies the actuator limits it
declares, keeps every sub-step within h_max, loads on old glibc, and its cache key covers
everything that goes into it (issues 18 and 22).

FMUs come from the shared content-keyed cache (``cached_fmu``): built once per content.
"""
from __future__ import annotations

import math
import platform
import re
import shutil
import subprocess
import sys
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.fmi1 import FMICallException

import freeflyer
from freeflyer.fmu import builder
from freeflyer.fmu.builder import cached_fmu, package_fmu
from freeflyer.model import codegen
from freeflyer.model.codegen import IntegrationError
from freeflyer.scenarios.fmu_plant import FMUError, FMUPlant

pytestmark = pytest.mark.skipif(codegen.find_c_compiler() is None, reason="building an FMU needs a C compiler")
VERSIONS = (2, 3)
DT = 1e-3


@pytest.fixture(scope="module")
def robots():
    return {n: freeflyer.load_robot(n) for n in ("pm_planar_3arm", "uy_3dof")}


def _x0(robot):
    return np.concatenate([robot.home_configuration(), np.zeros(robot.nv)])


def _init_error(path, parameters) -> str:
    """The logged error of an FMU initialized with ``parameters`` (FMUError expected)."""
    with FMUPlant(path, parameters=parameters) as plant:
        with pytest.raises(FMUError, match="exitInitializationMode") as err:
            plant.initialize(_x0_of(plant))
    return str(err.value)


def _x0_of(plant):
    names = [f"q0_{n}" for n in plant.coordinate_names] + [f"v0_{n}" for n in plant.velocity_names]
    return np.array([float(plant.variables[n].start) for n in names])


# --------------------------------------------------------------- mass properties
@pytest.mark.parametrize("version", VERSIONS)
def test_inertia_that_is_not_physical_is_refused_naming_the_body(robots, version):
    """Spatial robot: a tensor not positive definite (Ixy = 9), one violating the triangle
    inequality, and a zero moment are refused at exitInitializationMode, for every body, with
    the body's variables named; the nominal tensors and a valid perturbed one are accepted."""
    robot = robots["uy_3dof"]
    path = cached_fmu("uy_3dof", version)
    for b, body in enumerate(robot.body_names):
        I = robot.description.links[b - 1].inertia if b else robot.description.spacecraft.inertia
        moments = np.linalg.eigvalsh(I)
        msg = _init_error(path, {f"Ixy_{body}": 9.0 * moments.max() + 9.0})
        assert f"Ixx_{body}..Izz_{body}" in msg and "not positive definite" in msg, msg
        big = float(I[0, 0] + I[1, 1] + abs(I[0, 1]) + 1.0)
        msg = _init_error(path, {f"Izz_{body}": big + I[2, 2] + 2 * (abs(I[0, 2]) + abs(I[1, 2]))})
        assert f"Ixx_{body}..Izz_{body}" in msg and "triangle inequality" in msg, msg
        msg = _init_error(path, {f"Ixx_{body}": 0.0, f"Ixy_{body}": 0.0, f"Ixz_{body}": 0.0})
        assert "not positive definite" in msg, msg
    with FMUPlant(path, parameters={f"Izz_{robot.body_names[0]}": 1.1 * robot.description.spacecraft.inertia[2, 2]}) as p:
        p.initialize(_x0(robot))  # a physical perturbation is fine


@pytest.mark.parametrize("version", VERSIONS)
def test_planar_inertia_needs_a_positive_izz_only(robots, version):
    """Planar robot: the model depends on Izz alone; Izz = 0 is refused naming it, a large
    Izz (which the fixed in-plane constants would not 'satisfy') is accepted."""
    robot = robots["pm_planar_3arm"]
    path = cached_fmu("pm_planar_3arm", version)
    msg = _init_error(path, {"Izz_spacecraft": 0.0})
    assert "Izz_spacecraft = 0: a principal moment of inertia must be > 0" in msg, msg
    with FMUPlant(path, parameters={"Izz_spacecraft": 10 * robot.description.spacecraft.inertia[2, 2]}) as p:
        p.initialize(_x0(robot))


def test_no_min_on_products_of_inertia_and_none_that_the_fmu_refuses(robots):
    """Products of inertia may be negative: no min; masses and moments: no min either, since
    FMI's min is inclusive and 0 is refused."""
    for name in robots:
        for version in VERSIONS:
            md = read_model_description(str(cached_fmu(name, version)))
            for v in md.modelVariables:
                if re.match(r"(I(xx|xy|xz|yy|yz|zz)|m)_", v.name):
                    assert v.min is None, (name, version, v.name, v.min)


# --------------------------------------------------------------- actuator limits
@pytest.mark.parametrize("version", VERSIONS)
def test_actuator_limits_declared_on_inputs_and_applied_by_saturate_inputs(robots, version):
    robot = robots["pm_planar_3arm"]
    path = cached_fmu("pm_planar_3arm", version)
    md = read_model_description(str(path))
    var = {v.name: v for v in md.modelVariables}
    for n, lim in zip(robot.actuator_names, robot.actuator_limits):
        assert float(var[f"u_{n}"].max) == lim and float(var[f"u_{n}"].min) == -lim, n
    assert var["saturate_inputs"].start in ("1", 1) and var["saturate_inputs"].causality == "parameter"
    x0 = _x0(robot)
    u = 0.5 * robot.actuator_limits
    u[0] = 1e6  # far beyond the 20 N of Table II
    u[4] = -1e3
    for saturate, applied in ((1, np.clip(u, -robot.actuator_limits, robot.actuator_limits)), (0, u)):
        with FMUPlant(path, parameters={"saturate_inputs": saturate}) as plant:
            x = plant.step(x0, u, 0.05)
        x_py, _ = robot.integrate(x0, applied, 0.05)
        # 1e-12: the same integrator on the same generated C
        np.testing.assert_allclose(x, x_py, rtol=0, atol=1e-12)
    with FMUPlant(path) as plant:
        plant.initialize(x0)
        with pytest.raises(FMUError, match="saturate_inputs = 2: must be 0 or 1"):
            plant.set({"saturate_inputs": 2})


# --------------------------------------------------------------- inputs, sub-steps
@pytest.mark.parametrize("version", VERSIONS)
def test_the_fmu_refuses_a_non_finite_value_in_any_input(robots, version):
    for name in robots:
        robot = robots[name]
        x0 = _x0(robot)
        with FMUPlant(cached_fmu(name, version)) as plant:
            for i, act in enumerate(robot.actuator_names):
                u = np.zeros(robot.nu)
                u[i] = math.nan
                with pytest.raises(IntegrationError, match=rf"input u_{re.escape(act)} = nan is not finite"):
                    plant.step(x0, u, DT)


@pytest.mark.parametrize("version", VERSIONS)
def test_no_sub_step_is_longer_than_h_max(robots, version):
    """h_max = dt / 2.5: doStep must take 3 sub-steps of dt / 3 (rounding the count down would
    take 2 of dt / 2 > h_max).  At loose tolerances the step sequence shows in the result, so
    the FMU equals the Python plant over 3 sub-steps and differs from it over 2."""
    robot = robots["uy_3dof"]
    x0 = _x0(robot)
    x0[robot.nq + 3:robot.nq + 6] = [0.3, -0.2, 0.5]
    u = 0.4 * robot.actuator_limits
    dt, rtol, atol = 0.2, 1e-4, 1e-6
    with FMUPlant(cached_fmu("uy_3dof", version), rtol=rtol, atol=atol, parameters={"h_max": dt / 2.5}) as plant:
        x_fmu = plant.step(x0, u, dt)

    def python(n_sub):
        x, h = x0, 0.0
        for _ in range(n_sub):
            x, h = robot.integrate(x, u, dt / n_sub, rtol=rtol, atol=atol, h=h)
        return x

    err3 = np.abs(x_fmu - python(3)).max()
    err2 = np.abs(x_fmu - python(2)).max()
    assert err3 <= 1e-13, err3  # the same integrator, the same sub-steps
    assert err2 > 1e3 * max(err3, 1e-16), (err2, err3)  # the test can tell 2 from 3


# ------------------------------------------------------------------- life cycle
@pytest.mark.parametrize("version", VERSIONS)
def test_a_second_terminate_is_an_error(robots, version):
    robot = robots["pm_planar_3arm"]
    with FMUPlant(cached_fmu("pm_planar_3arm", version)) as plant:
        plant.step(_x0(robot), np.zeros(robot.nu), DT)
        plant.fmu.terminate()
        with pytest.raises(FMICallException):
            plant.fmu.terminate()
        assert "already terminated" in plant.messages[-1][2]
        plant._mode = "terminated"  # the plant's close() must not terminate a third time


# ------------------------------------------------------------------------ binary
@pytest.mark.skipif(not sys.platform.startswith("linux") or platform.machine() != "x86_64"
                    or shutil.which("objdump") is None, reason="glibc symbol versions: Linux x86-64 with objdump")
def test_binary_needs_no_glibc_newer_than_the_stated_baseline(tmp_path):
    baseline = tuple(int(x) for x in builder.GLIBC_BASELINE_VERSION.split("."))
    for name in ("pm_planar_3arm", "uy_3dof"):
        for version in VERSIONS:
            with zipfile.ZipFile(cached_fmu(name, version)) as zf:
                lib = next(n for n in zf.namelist() if n.endswith(".so"))
                so = tmp_path / f"{name}_{version}.so"
                so.write_bytes(zf.read(lib))
            dump = subprocess.run(["objdump", "-T", str(so)], capture_output=True, text=True, check=True).stdout
            versions = {tuple(int(x) for x in m.split(".")) for m in re.findall(r"GLIBC_([0-9.]+)\)", dump)}
            assert versions and max(versions) <= baseline, (name, version, sorted(versions))


# ------------------------------------------------------------------------- cache
def test_cache_key_covers_the_declared_bounds_and_the_builder(robots, monkeypatch):
    """A change of any declared attribute (here an input's max) or of the code that writes the
    model description gives another digest, so a stale FMU is never served from the cache."""
    robot = robots["uy_3dof"]
    base = package_fmu(robot, 2).digest
    assert package_fmu(robot, 2).digest == base  # deterministic
    original = builder.model_variables

    def wider(*args, **kwargs):
        lay = original(*args, **kwargs)
        import dataclasses

        lay.variables = [dataclasses.replace(v, max=2 * v.max) if v.kind == "input" else v for v in lay.variables]
        return lay

    monkeypatch.setattr(builder, "model_variables", wider)
    assert package_fmu(robot, 2).digest != base
    monkeypatch.setattr(builder, "model_variables", original)
    real_read = type(builder.CSRC).read_bytes

    def edited(self):
        data = real_read(self)
        return data + b"\n# edited\n" if self.name == "model_description.py" else data

    monkeypatch.setattr(type(builder.CSRC), "read_bytes", edited)
    assert package_fmu(robot, 2).digest != base
