"""The FMU as an importer that rebuilds it from ``sources/`` sees it: only fmi* symbols
exported, libm declared, bounds it accepts, one tolerance rule for FMI 2 and FMI 3."""
from __future__ import annotations

import shutil
import subprocess
import sys
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu

import freeflyer
from freeflyer.fmu.builder import cached_fmu
from freeflyer.model import codegen
from freeflyer.scenarios.fmu_plant import FMUPlant

pytestmark = pytest.mark.skipif(codegen.find_c_compiler() is None, reason="building an FMU needs a C compiler")
DT = 1e-3  # s, communication step


def _rebuild(fmu: Path, where: Path) -> Path:
    """``fmpy compile``'s CMake build of ``fmu``'s sources (no freeflyer flags: no
    -fvisibility=hidden), linking the C standard libraries the build description declares;
    returns the extracted folder holding the rebuilt binary."""
    from fmpy.build import build_platform_binary

    unzip = Path(extract(str(fmu), unzipdir=where / "fmu"))
    shutil.rmtree(unzip / "binaries")
    (where / "build").mkdir()
    libs = [lib.get("name") for lib in
            ET.fromstring((unzip / "sources" / "buildDescription.xml").read_bytes()).iter("Library")]
    build_platform_binary(unzip, build_dir=where / "build",
                          cmake_options={"CMAKE_C_STANDARD_LIBRARIES": " ".join(f"-l{n}" for n in libs)})
    return unzip


@pytest.mark.skipif(not sys.platform.startswith("linux") or shutil.which("cmake") is None or shutil.which("nm") is None,
                    reason="needs Linux, cmake (fmpy compile) and nm")
def test_two_rebuilt_fmus_of_different_robots_in_one_process(tmp_path):
    """Both robots' FMUs rebuilt from their sources, loaded at once: each steps its own
    dynamics (the Python plant of that robot to 1e-9), exports only fmi2*, and a plain C host
    without libm dlopens it with RTLD_NOW."""
    robots = {name: freeflyer.load_robot(name) for name in ("pm_planar_3arm", "uy_3dof")}
    plants, dirs = {}, {}
    for name in robots:
        dirs[name] = _rebuild(cached_fmu(name, 2), tmp_path / name)
        lib = next((dirs[name] / "binaries").glob("*/*.so"))
        exported = subprocess.run(["nm", "-D", "--defined-only", str(lib)], capture_output=True, text=True,
                                  check=True).stdout.split()[2::3]
        assert exported and all(s.startswith("fmi2") for s in exported), [s for s in exported if not s.startswith("fmi2")]
        needed = subprocess.run(["readelf", "-d", str(lib)], capture_output=True, text=True, check=True).stdout
        assert "libm.so" in needed
    host = tmp_path / "host"
    (tmp_path / "host.c").write_text('#include <dlfcn.h>\n#include <stdio.h>\nint main(int c, char** v) {\n'
                                     '  void* h = dlopen(v[1], RTLD_NOW | RTLD_LOCAL);\n'
                                     '  if (!h) { puts(dlerror()); return 1; }\n  return dlsym(h, "fmi2Instantiate") ? 0 : 2;\n}\n')
    subprocess.run([codegen.find_c_compiler(), str(tmp_path / "host.c"), "-o", str(host), "-ldl"], check=True)
    for name in robots:
        lib = next((dirs[name] / "binaries").glob("*/*.so"))
        proc = subprocess.run([str(host), str(lib)], capture_output=True, text=True)
        assert proc.returncode == 0, proc.stdout
    try:
        for name in robots:
            plants[name] = FMUPlant(cached_fmu(name, 2), unzip_dir=dirs[name], instance_name=name)
        for name, robot in robots.items():
            rng = np.random.default_rng(7)
            u = rng.uniform(-0.3, 0.3, robot.nu) * np.minimum(robot.actuator_limits, 1.0)
            x0 = np.concatenate([robot.home_configuration(), np.zeros(robot.nv)])
            x_fmu, x_py, h = x0, x0, 0.0
            for _ in range(300):
                x_fmu = plants[name].step(x_fmu, u, DT)
                x_py, h = robot.integrate(x_py, u, DT, rtol=1e-10, atol=1e-12, h=h)
            # 1e-9: the same integrator on the same C at the same tolerances; a swapped model
            # (the other robot's dynamics) is off by orders of magnitude, or not even the same size
            assert x_fmu.shape == x_py.shape
            np.testing.assert_allclose(x_fmu, x_py, rtol=0, atol=1e-9)
            assert np.abs(x_py - x0).max() > 1e-4  # the input moved it: the comparison can fail
    finally:
        for plant in plants.values():
            plant.close()


@pytest.mark.parametrize("version", (2, 3))
def test_declared_bounds_are_what_the_fmu_accepts(version):
    """No min="0" where the FMU needs > 0 (masses, moments of inertia, rtol, atol), so no
    declared-valid value is refused; the build description (FMI 2 and 3) declares libm."""
    path = cached_fmu("uy_3dof", version)
    md = read_model_description(str(path))
    var = {v.name: v for v in md.modelVariables}
    for name in ("m_satellite", "rtol", "atol"):
        assert name in var and var[name].min is None, name
    assert var["Ixx_satellite"].min is None and var["Ixy_satellite"].min is None
    with zipfile.ZipFile(path) as zf:
        build = ET.fromstring(zf.read("sources/buildDescription.xml"))
    assert [lib.get("name") for lib in build.iter("Library")] == ["m"]
    lo = simulate_fmu(str(path), stop_time=0.01, output_interval=0.01, start_values={"Ixy_satellite": -1e-3})
    assert len(lo) == 2  # a (small) negative product of inertia is physical and accepted
    for bad in ({"m_satellite": 0.0}, {"Ixx_satellite": 0.0}):
        with pytest.raises(Exception, match="fmi.*ExitInitializationMode|failed with status 3"):
            simulate_fmu(str(path), stop_time=0.01, output_interval=0.01, start_values=bad)


def test_importer_tolerance_overrides_rtol_alike_in_fmi2_and_fmi3():
    """An experiment tolerance replaces the rtol parameter whatever the call order of the
    version (FMI 2 sets start values after setupExperiment, FMI 3 before enterInitializationMode);
    without one both versions integrate at rtol."""
    finals = {}
    for version in (2, 3):
        path = cached_fmu("pm_planar_3arm", version)
        names = [v.name for v in read_model_description(str(path)).modelVariables if v.name.startswith("v0_")]
        start = {names[3]: 0.5, names[4]: -0.3, "rtol": 1e-12}
        for tol in (None, 1e-3):
            res = simulate_fmu(str(path), stop_time=2.0, output_interval=0.1, relative_tolerance=tol,
                               start_values=start, output=[f"q_{names[3][3:]}"])
            finals[version, tol] = float(res[res.dtype.names[1]][-1])
    assert finals[2, None] == finals[3, None] and finals[2, 1e-3] == finals[3, 1e-3]
    assert finals[2, None] != finals[2, 1e-3]  # the tolerance did replace rtol = 1e-12
