"""Build the plant as a co-simulation FMU (FMI 2.0 or 3.0).

The binary is compiled from three pieces, and the same pieces travel in ``sources/``:

* ``model.c`` -- the robot's dynamics, emitted by :func:`freeflyer.model.codegen.generate_source` from
  the one symbolic derivation the Python simulator compiles (functions ``ff_state_derivative``,
  ``ff_body_poses``, ``ff_end_effector_poses``, ``ff_momentum``);
* ``ff_integrator.c`` -- the Dormand-Prince 5(4) integrator the Python plant calls
  (:meth:`freeflyer.Robot.integrate`), unchanged;
* the FMI wrapper in ``fmu/csrc`` (``ff_fmu.c`` core, ``fmi2_functions.c`` / ``fmi3_functions.c``)
  plus the generated variable layout ``ff_model_config.h``.

>>> from freeflyer.fmu.builder import build_fmu
>>> build_fmu("pm_planar_3arm", "pm_planar_3arm.fmu", version=2)   # doctest: +SKIP

No Python at run time: the shared library links libc and libm only.
"""
from __future__ import annotations

import hashlib
import math
import os
import subprocess
import sys
import tempfile
import uuid
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

import casadi as ca
import fmpy

from freeflyer.model import codegen
from freeflyer.model.derivatives import fmu_derivative_functions
from freeflyer.model.dynamics import Layout
from freeflyer.model.robot import Robot, load_robot
from freeflyer.results.writer import file_mode

from .model_description import (FMU_FUNCTIONS, ModelLayout, build_description_xml, config_header,
                                model_description_xml, model_variables)

__all__ = ["FMUBuildError", "SUPPORTED_VERSIONS", "build_fmu", "cached_fmu", "package_fmu", "FMUPackage",
           "parse_version", "find_compiler", "model_identifier"]

SUPPORTED_VERSIONS = (2, 3)
CSRC = Path(__file__).resolve().parent / "csrc"
_WRAPPER = {2: "fmi2_functions.c", 3: "fmi3_functions.c"}
_FMI_HEADERS = {2: ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h"),
                3: ("fmi3Functions.h", "fmi3FunctionTypes.h", "fmi3PlatformTypes.h")}
_FMI_HEADER_DIR = Path(fmpy.__file__).resolve().parent / "c-code"  # the standard headers FMPy ships
# The Python plant's optimisation flags (so both compile the model alike), C99, and only the FMI
# functions exported.
CFLAGS = [*codegen.CFLAGS, "-std=c99", "-fvisibility=hidden", "-DFF_PIN_GLIBC_BASELINE"]
# model.c's functions (ff_state_derivative, ...) are internal: hidden in the source itself, so a
# rebuild from sources/ without -fvisibility=hidden exports only the fmi* API (see ff_fmu.h).
# The C library's declarations come first: they must keep their default visibility.
# Oldest glibc the binary needs: pow and memcpy bound to their GLIBC_2.2.5 versions (see ff_fmu.h).
# Only in the binary built here (-DFF_PIN_GLIBC_BASELINE, with -lm): a rebuild from sources/ by a
# tool that does not link libm (FMPy's CMake) cannot bind a versioned pow, and uses its defaults.
GLIBC_BASELINE_VERSION = "2.2.5"
GLIBC_BASELINE = ("#if defined(FF_PIN_GLIBC_BASELINE) && defined(__GLIBC__) && defined(__x86_64__) && !defined(__ILP32__)\n"
                  '__asm__(".symver pow,pow@GLIBC_2.2.5");\n__asm__(".symver memcpy,memcpy@GLIBC_2.2.5");\n#endif\n')
_HIDDEN = ("/* freeflyer: internal to the FMU (only fmi2* / fmi3* are exported) */\n"
           "#include <math.h>\n#include <stdlib.h>\n#include <string.h>\n"
           "#if defined(__GNUC__) && !defined(_WIN32)\n#pragma GCC visibility push(hidden)\n#endif\n"
           + GLIBC_BASELINE)
_ZIP_DATE = (2000, 1, 1, 0, 0, 0)  # fixed timestamps: the same inputs give the same .fmu


class FMUBuildError(ValueError):
    """A build that cannot go ahead; the message is one line saying what to do."""


# ------------------------------------------------------------------------ checks


def parse_version(version: Any) -> int:
    """2 or 3 from ``2``, ``"2"``, ``2.0``, ``"3.0"`` ...; FMUBuildError otherwise."""
    table = {"2": 2, "2.0": 2, "3": 3, "3.0": 3}
    key = str(version).strip()
    if key not in table:
        raise FMUBuildError(f"fmu.version: FMI {version!r} is not supported (use 2 for FMI 2.0 or 3 for FMI 3.0)")
    return table[key]


def resolve_robot(robot: Robot | str | os.PathLike | Mapping[str, Any], source: str | None = None) -> Robot:
    """A :class:`Robot` as given, or loaded from a built-in name, a YAML path or a mapping
    (symbolic only: the FMU build compiles its own C)."""
    if isinstance(robot, Robot):
        return robot
    try:
        return load_robot(robot, backend="casadi", source=source)
    except OSError as exc:
        raise FMUBuildError(f"robot: cannot read {robot}: {exc.strerror or exc} (give a built-in name or a robot YAML file)") from None
    except ValueError as exc:
        raise FMUBuildError(f"robot: {exc} -- give a built-in name or a robot YAML file") from None


def check_output_path(out: str | os.PathLike | None) -> Path:
    """The absolute .fmu path, after checking that its directory takes a new file."""
    if out is None or str(out).strip() == "":
        raise FMUBuildError("fmu.out: give the .fmu file to write (fmu.out=PATH.fmu)")
    path = Path(out).expanduser().absolute()
    if path.is_dir():
        raise FMUBuildError(f"fmu.out: {path} is a directory; give a file name ending in .fmu")
    if path.suffix.lower() != ".fmu":
        raise FMUBuildError(f"fmu.out: {path} must end in .fmu")
    parent = path.parent
    if not parent.is_dir():
        what = "is not a directory" if parent.exists() or _under_file(parent) else "does not exist"
        raise FMUBuildError(f"fmu.out: cannot write {path}: {parent} {what} (create the directory or choose another path)")
    try:
        fd, probe = tempfile.mkstemp(dir=parent, prefix=".freeflyer-write-test-")
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise FMUBuildError(f"fmu.out: cannot write {path}: {exc.strerror or exc} (choose a writable directory)") from None
    return path


def _under_file(p: Path) -> bool:
    return any(a.is_file() for a in p.parents)


def find_compiler(cc: str | None = None) -> list[str]:
    """The C compiler command: ``cc`` if given, else ``$CC``, else cc, gcc or clang on PATH --
    the rule the model compilation uses (:func:`freeflyer.model.codegen.find_compiler`)."""
    try:
        return codegen.find_compiler(cc, source="fmu.cc")
    except codegen.CompilerError as exc:
        raise FMUBuildError(str(exc)) from None


def model_identifier(robot: Robot) -> str:
    """C identifier and file name of the FMU's binary: ``freeflyer_<robot>``."""
    ident = "".join(ch if ch.isalnum() else "_" for ch in robot.name)
    return f"freeflyer_{ident}"


# ----------------------------------------------------------------------- package


@dataclass
class FMUPackage:
    """Everything in the FMU except the binary, plus how to compile it."""

    layout: ModelLayout
    version: int
    token: str
    files: dict[str, bytes]  # archive name -> content
    source_files: list[str]  # translation units, relative to sources/
    digest: str

    @property
    def model_identifier(self) -> str:
        return self.layout.model_identifier

    @property
    def binary_dir(self) -> str:
        """``binaries/<platform>``: linux64 (FMI 2.0) or x86_64-linux (FMI 3.0) here."""
        return f"binaries/{fmpy.platform if self.version == 2 else fmpy.platform_tuple}"

    @property
    def library_name(self) -> str:
        return f"{self.binary_dir}/{self.model_identifier}{fmpy.sharedLibraryExtension}"

    def write(self, path: Path, compiler: list[str]) -> Path:
        """Compile the binary and write the .fmu to ``path`` (atomically)."""
        # Build folder in the cache: removed at the end, or by the next build after a kill.
        with codegen.build_dir(codegen.cache_dir() / "fmu") as tmp:
            root = Path(tmp)
            for name, data in self.files.items():
                (root / name).parent.mkdir(parents=True, exist_ok=True)
                (root / name).write_bytes(data)
            lib = root / self.library_name
            lib.parent.mkdir(parents=True, exist_ok=True)
            compile_binary(compiler, root / "sources", self.source_files, lib)
            members = {**self.files, self.library_name: lib.read_bytes()}
            fd, tmp_zip = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
            os.fchmod(fd, file_mode())   # mkstemp's 0600 would hide the FMU from others on a shared folder
            os.close(fd)
            try:
                with zipfile.ZipFile(tmp_zip, "w", zipfile.ZIP_DEFLATED) as zf:
                    for name in sorted(members):
                        info = zipfile.ZipInfo(name, date_time=_ZIP_DATE)
                        info.compress_type = zipfile.ZIP_DEFLATED
                        info.external_attr = (0o755 if name == self.library_name else 0o644) << 16
                        zf.writestr(info, members[name])
                os.replace(tmp_zip, path)
            except BaseException:
                if os.path.exists(tmp_zip):
                    os.unlink(tmp_zip)
                raise
        return path


def _tool_version() -> str:
    from freeflyer._version import __version__  # the one version source, also in a plain checkout

    return __version__


def model_functions(robot: Robot) -> dict:
    """The CasADi Functions compiled into the FMU's ``model.c``: the model (FMU_FUNCTIONS) plus
    its directional and adjoint derivatives (``ff_fmu_jvp``, ``ff_fmu_vjp``) for Model Exchange
    and co-simulation importers that linearise -- one derivation, as the library's."""
    functions = {k: robot.symbolic[k] for k in FMU_FUNCTIONS}
    functions.update(fmu_derivative_functions(robot.symbolic, Layout(robot.planar, len(robot.joint_names)),
                                              len(robot.body_names), len(robot.end_effector_names)))
    return functions


def package_fmu(robot: Robot, version: int, *, rtol: float = 1e-10, atol: float = 1e-12) -> FMUPackage:
    """Generate the sources and model description of ``robot``'s FMU (no compilation)."""
    version = parse_version(version)
    for key, val in (("fmu.rtol", rtol), ("fmu.atol", atol)):
        if not (isinstance(val, (int, float)) and math.isfinite(val) and val > 0):
            raise FMUBuildError(f"{key}: must be a number > 0 (got {val!r})")
    ident = model_identifier(robot)
    layout = model_variables(robot, ident, rtol=float(rtol), atol=float(atol))
    model_c = codegen.generate_source(model_functions(robot), prefix=ident)
    sources: dict[str, str | bytes] = {
        "model.c": _HIDDEN + model_c,
        "ff_integrator.c": codegen.integrator_source(),
        "ff_fmu.h": (CSRC / "ff_fmu.h").read_text(),
        "ff_fmu.c": (CSRC / "ff_fmu.c").read_text(),
        _WRAPPER[version]: (CSRC / _WRAPPER[version]).read_text(),
    }
    for h in _FMI_HEADERS[version]:
        sources[h] = (_FMI_HEADER_DIR / h).read_bytes()
    # The token (and the plant-FMU cache key) identifies this exact model: every attribute of
    # every variable (declared bounds included), the code that writes the model description
    # and the build (this file, model_description.py), the sources and the builder options.
    h = hashlib.sha256(f"fmi{version}|{ident}|{rtol!r}|{atol!r}|{' '.join(CFLAGS)}".encode())
    for v in layout.variables:
        h.update(repr(v).encode())
    h.update(repr(sorted(layout.dependencies.items())).encode())
    for module in ("model_description.py", "builder.py"):
        h.update((Path(__file__).resolve().parent / module).read_bytes())
    h.update((Path(codegen.__file__).resolve().parent / "derivatives.py").read_bytes())
    for name in sorted(sources):
        data = sources[name]
        h.update(name.encode() + b"\0" + (data if isinstance(data, bytes) else data.encode()) + b"\0")
    digest = h.hexdigest()
    token = "{" + str(uuid.uuid5(uuid.NAMESPACE_URL, f"freeflyer-fmu:{digest}")) + "}"
    sources["ff_model_config.h"] = config_header(layout, token)
    units = ["model.c", "ff_fmu.c", _WRAPPER[version]]  # ff_fmu.c includes ff_integrator.c
    kind = "planar" if robot.planar else "spatial"
    description = (f"{robot.name}: free-flying space robot, {kind}, {robot.nv} DOF; dynamics generated by freeflyer "
                   f"from its symbolic model, Dormand-Prince 5(4) integration inside doStep")
    tool = f"freeflyer {_tool_version()} (CasADi {ca.__version__})"
    files = {"modelDescription.xml": model_description_xml(layout, version, token, units, description, tool)}
    # FMI 3.0's build description, also in FMI 2 FMUs (FMI 2.0.4 allows it): it declares libm.
    files["sources/buildDescription.xml"] = build_description_xml(ident, units)
    for name, data in sources.items():
        files[f"sources/{name}"] = data if isinstance(data, bytes) else data.encode()
    return FMUPackage(layout, version, token, files, units, digest)


def compile_binary(compiler: list[str], src_dir: Path, units: list[str], lib: Path) -> None:
    """``cc -O2 -fPIC -shared ... -o lib -lm`` over the translation units in ``src_dir``."""
    cmd = [*compiler, *CFLAGS, "-I", str(src_dir), *[str(src_dir / u) for u in units], "-o", str(lib), "-lm"]
    if sys.platform.startswith("linux"):
        cmd.insert(-1, "-Wl,-z,defs")  # every symbol resolved at link time (libc, libm)
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True)
    except OSError as exc:
        raise FMUBuildError(f"C compiler {compiler[0]} could not run ({exc.strerror or exc}): install gcc or set CC") from None
    if proc.returncode != 0:
        lines = [ln for ln in proc.stderr.splitlines() if "error" in ln.lower()] or proc.stderr.splitlines() or ["(no output)"]
        raise FMUBuildError(f"C compilation failed with {compiler[0]}: {lines[0].strip()} -- check that CC is a working C compiler")


# ------------------------------------------------------------------------- build


def build_fmu(robot: Robot | str | os.PathLike | Mapping[str, Any], out: str | os.PathLike, version: Any = 2, *,
              rtol: float = 1e-10, atol: float = 1e-12, cc: str | None = None) -> Path:
    """Build ``robot``'s co-simulation FMU to ``out`` (a .fmu path); returns the path.

    Parameters
    ----------
    robot : Robot, built-in name, robot YAML path or robot mapping
    out : the .fmu file; its directory must exist and be writable
    version : 2 (FMI 2.0) or 3 (FMI 3.0)
    rtol, atol : start values of the FMU's integrator tolerances (tunable in the FMU)
    cc : C compiler command (default ``$CC``, else cc, gcc or clang)

    Raises
    ------
    FMUBuildError (a ValueError) with a one-line message for any input the build cannot use.
    """
    version = parse_version(version)
    path = check_output_path(out)
    compiler = find_compiler(cc)
    pkg = package_fmu(resolve_robot(robot), version, rtol=rtol, atol=atol)
    return pkg.write(path, compiler)


def cached_fmu(robot: Robot | str | os.PathLike | Mapping[str, Any], version: Any = 2, *,
               rtol: float = 1e-10, atol: float = 1e-12, cc: str | None = None) -> Path:
    """The FMU of ``robot`` from the code cache (``freeflyer.model.codegen.cache_dir()/fmu``),
    built on first use; keyed by the package digest, so any change of model or wrapper rebuilds."""
    version = parse_version(version)
    compiler = find_compiler(cc)
    pkg = package_fmu(resolve_robot(robot), version, rtol=rtol, atol=atol)
    # the compiler command is a builder option too (the digest covers everything else)
    key = hashlib.sha256((pkg.digest + "|" + " ".join(compiler)).encode()).hexdigest()
    path = codegen.cache_dir() / "fmu" / f"{pkg.model_identifier}_fmi{version}_{key[:16]}.fmu"
    if codegen.verified(path, "plant FMU") is None:  # missing, or damaged (then warned about)
        # another process (an xdist worker, a sweep worker) building the same FMU: wait, then reuse it
        with codegen.build_lock(f"fmu_{pkg.model_identifier}_fmi{version}", key):
            if codegen.verified(path, "plant FMU") is None:
                path.parent.mkdir(parents=True, exist_ok=True)
                with codegen.build_dir(path.parent) as tmp:
                    built = pkg.write(Path(tmp) / path.name, compiler)
                    codegen.record_artifact(path, built=built)
    return path
