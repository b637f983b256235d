"""C code from the symbolic model, compiled once and called through a small C extension.

The same generated source is what the FMU builder compiles (``fmu/``), so the
Python simulator and the FMU evaluate one derivation.

Cache
-----
Compiled libraries live in ``$FREEFLYER_CACHE_DIR`` (default ``~/.cache/freeflyer``), keyed by
the robot's geometry and a fingerprint of the code generator.  Each library has a metadata
file beside it (``<stem>.json``: function names and shapes, and the library's size and
SHA-256), so a cache hit loads the library without building any symbolic graph; a library
that does not match its record (truncated, empty, overwritten) is rebuilt with a one-line
warning instead of being handed to the dynamic loader.  Builds run in ``tmp-build-<pid>-*``
folders of the cache, removed when the build ends or, after a kill, by the next build.

Compiler
--------
One rule for the model and the FMU (:func:`find_compiler`): ``$CC`` when set (it must exist),
else cc, gcc or clang on PATH.  Large sources are split into several translation units
compiled in parallel at ``-O1``, which keeps gcc's time and memory bounded as the robot grows.
"""
from __future__ import annotations

import contextlib
import ctypes
import fcntl
import functools
import hashlib
import json
import logging
import os
import shlex
import shutil
import subprocess
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

__all__ = ["generate_source", "build_library", "build_lock", "load_library", "CompiledFunction", "CompiledIntegrator",
           "find_compiler", "find_c_compiler", "CompilerError", "cache_dir", "IntegrationError",
           "verified", "record_artifact"]

_LOG = logging.getLogger("freeflyer.cache")

# Flags of every model translation unit (the FMU builder uses CFLAGS too).  -O1, not -O2: on the
# generated straight-line code -O2 costs ~1.8x the compile time and ran no faster (34-DOF forward
# dynamics 32 us at -O1, 35 us at -O2, benchmarks/bench_scaling.py machine).  -fno-math-errno lets
# sqrt inline; no -ffast-math: results must match the reference to 1e-10 and be reproducible.
OPT_FLAGS = ["-O1"]
COMMON_FLAGS = ["-fPIC", "-fno-math-errno"]
CFLAGS = [*OPT_FLAGS, *COMMON_FLAGS, "-shared"]
UNIT_INSTRUCTIONS = 40000  # target size of one translation unit (CasADi instructions)
# The derivative libraries (freeflyer.model.derivatives) add -fno-tree-ter where the compiler takes
# it: on their long straight-line functions gcc's register allocation is ~75 % of the compile time,
# and without temporary-expression replacement it has less to do -- pm_spatial_2arm's
# forward-dynamics derivatives compile in 11.4 s instead of 15.7 s of CPU and run as fast (16.1 vs
# 16.2 us), benchmarks/bench_derivatives.py machine, gcc 12.
DERIVATIVE_EXTRA_FLAGS = ["-fno-tree-ter"]
_META_FORMAT = 2


class CompilerError(RuntimeError):
    """No usable C compiler; the message is one line saying what to install or set."""


def cache_dir() -> Path:
    root = os.environ.get("FREEFLYER_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME", os.path.expanduser("~/.cache")), "freeflyer")
    return Path(root)


# ---------------------------------------------------------------------- compiler

def find_compiler(cc: str | None = None, source: str = "CC") -> list[str]:
    """The C compiler command: ``cc`` if given (named ``source`` in messages), else ``$CC``,
    else cc, gcc or clang on PATH.  A compiler that is named but missing is an error, not a
    reason to pick another one.  Raises :class:`CompilerError` (one line)."""
    if not cc:
        cc, source = os.environ.get("CC") or None, "CC"
    if cc:
        parts = shlex.split(cc)
        exe = shutil.which(parts[0]) if parts else None
        if exe is None:
            raise CompilerError(f"C compiler {cc!r} (from {source}) not found: install gcc "
                                f"(e.g. apt-get install gcc), or set {source} to a working C compiler")
        return [exe, *parts[1:]]
    for name in ("cc", "gcc", "clang"):
        exe = shutil.which(name)
        if exe:
            return [exe]
    raise CompilerError("no C compiler found (looked for $CC, cc, gcc, clang): install one "
                        "(e.g. apt-get install gcc) or set CC")


def find_c_compiler() -> str | None:
    """The compiler executable :func:`find_compiler` picks (without extra ``$CC`` words),
    or None when there is none."""
    try:
        return find_compiler()[0]
    except CompilerError:
        return None


def _check_compiler_works(compiler: list[str], tmp: Path) -> None:
    """Raise CompilerError if ``compiler`` cannot build a trivial shared library."""
    src = tmp / "probe.c"
    src.write_text("int ff_probe(void) { return 0; }\n")
    try:
        proc = subprocess.run([*compiler, *CFLAGS, str(src), "-o", str(tmp / "probe.so")], capture_output=True, text=True)
    except OSError as exc:
        raise CompilerError(f"C compiler {compiler[0]} could not run ({exc.strerror or exc}): install gcc or set CC") from None
    if proc.returncode != 0:
        raise CompilerError(f"C compiler {' '.join(compiler)} cannot build a trivial shared library: install gcc "
                            f"(e.g. apt-get install gcc) or set CC to a working C compiler")


# ---------------------------------------------------------------------- integrity

def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def record_artifact(path: Path, extra: dict | None = None, built: Path | None = None) -> dict:
    """Write ``<path>.json`` with the size and SHA-256 of the artifact (plus ``extra``), atomically.

    With ``built`` (the freshly built file, not yet moved to ``path``) the record is written
    first and the file then moved into place, so a concurrent reader never finds a new
    artifact without its record.
    """
    path = Path(path)
    src = Path(built) if built is not None else path
    meta = {"format": _META_FORMAT, "file": path.name, "size": src.stat().st_size, "sha256": _sha256(src),
            **(extra or {})}
    _atomic_write(path.with_name(path.name + ".json"), json.dumps(meta, indent=1).encode())
    if built is not None:
        os.replace(built, path)  # atomic: concurrent workers never load a partial file
    return meta


def verified(path: Path, what: str) -> dict | None:
    """The metadata of a cached artifact if the artifact matches it, else None.

    A missing artifact is a plain miss; one that exists but does not match its record
    (or has none) gets a one-line warning and is removed, so the caller rebuilds it.
    """
    path = Path(path)
    meta_path = path.with_name(path.name + ".json")
    if not path.exists():
        return None  # a plain miss (or a build that has written its record but not moved the file yet)
    problem = None
    try:
        meta = json.loads(meta_path.read_text())
        if meta.get("format") != _META_FORMAT:
            problem = "has a record of another format"
        elif path.stat().st_size != meta["size"]:
            problem = f"has {path.stat().st_size} bytes, {meta['size']} recorded"
        elif _sha256(path) != meta["sha256"]:
            problem = "does not match its recorded SHA-256"
    except (OSError, ValueError, KeyError, TypeError):
        problem = "has no readable size/hash record"
    if problem is None:
        return meta
    _LOG.warning("cached %s %s %s; rebuilding it", what, path, problem)
    for p in (path, meta_path):
        try:
            p.unlink()
        except OSError:
            pass
    return None


def _atomic_write(path: Path, data: bytes) -> None:
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def build_dir(root: Path):
    """A fresh ``tmp-build-<pid>-*`` folder in ``root`` (a context manager removing it);
    leftovers of killed builds (their process gone, or older than a day) are removed first."""
    root.mkdir(parents=True, exist_ok=True)
    for old in root.glob("tmp-build-*"):
        try:
            pid = int(old.name.split("-")[2])
            stale = not _alive(pid) or time.time() - old.stat().st_mtime > 86400
        except (ValueError, IndexError, OSError):
            stale = True
        if stale:
            shutil.rmtree(old, ignore_errors=True)
    return tempfile.TemporaryDirectory(dir=root, prefix=f"tmp-build-{os.getpid()}-")


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


# ---------------------------------------------------------------------- sources

def generate_source(functions: dict, prefix: str = "model") -> str:
    """C source of ``functions`` (CasADi Functions); each C symbol is the Function's name.
    Functions that call others (compositions) share their code instead of repeating it."""
    import casadi as ca

    with tempfile.TemporaryDirectory() as tmp:
        cg = ca.CodeGenerator(f"{prefix}.c", {"with_header": False})
        for fn in functions.values():
            cg.add(fn)
        cg.generate(tmp + os.sep)
        return Path(tmp, f"{prefix}.c").read_text()


def integrator_source() -> str:
    """C source of the adaptive Dormand-Prince integrator (shared with the FMU)."""
    return (Path(__file__).parent / "csrc" / "ff_integrator.c").read_text()


def code_fingerprint() -> str:
    """Hash of everything that shapes the generated code besides the robot geometry."""
    import casadi as ca

    here = Path(__file__).parent
    flags = " ".join([*CFLAGS, str(UNIT_INSTRUCTIONS)])
    h = hashlib.sha256(ca.__version__.encode() + flags.encode())
    for name in ("kinematics.py", "dynamics.py", "recursive.py", "rotations.py", "codegen.py", "csrc/ff_integrator.c"):
        h.update((here / name).read_bytes())
    return h.hexdigest()


def _callees(fn) -> set:
    """Names of the Functions an MX composition calls (SX functions call none)."""
    if not fn.is_a("MXFunction"):
        return set()
    out = set()
    for k in range(fn.n_instructions()):
        node = fn.instruction_MX(k)
        if node.is_call():
            out.add(node.which_function().name())
    return out


def _units(functions: dict) -> list[list[str]]:
    """Split entry points into translation units of about UNIT_INSTRUCTIONS each, compiled in
    parallel; a composition stays in the unit of the functions it calls, so no code is compiled
    twice."""
    by_symbol = {fn.name(): name for name, fn in functions.items()}
    group = {name: name for name in functions}

    def find(a):
        while group[a] != a:
            group[a] = group[group[a]]
            a = group[a]
        return a

    for name, fn in functions.items():
        for callee in _callees(fn):
            if callee in by_symbol:
                group[find(by_symbol[callee])] = find(name)
    groups: dict[str, list[str]] = {}
    for name in functions:
        groups.setdefault(find(name), []).append(name)
    size = {name: max(functions[name].n_instructions(), 1) for name in functions}
    units: list[list[str]] = []
    current, total = [], 0
    for members in sorted(groups.values(), key=lambda g: -sum(size[m] for m in g)):
        n = sum(size[m] for m in members)
        if current and total + n > UNIT_INSTRUCTIONS:
            units.append(current)
            current, total = [], 0
        current, total = current + members, total + n
    if current:
        units.append(current)
    return units


# ---------------------------------------------------------------------- build / load

def _library_paths(prefix: str, key: str, root: Path | None = None) -> Path:
    digest = hashlib.sha256((key + code_fingerprint() + prefix).encode()).hexdigest()[:20]
    return (root or cache_dir()) / f"{prefix}_{digest}.so"


def fallback_cache_dir() -> Path:
    """Where builds go when :func:`cache_dir` cannot be written (a read-only shared cache):
    a per-user folder of the system's temporary directory."""
    return Path(tempfile.gettempdir()) / f"freeflyer-cache-{os.getuid() if hasattr(os, 'getuid') else 'user'}"


def writable_cache_dir() -> Path:
    """:func:`cache_dir` when it can be created and written, else :func:`fallback_cache_dir`
    (with a one-line warning): an artifact that needs a rebuild never fails on the cache's mode."""
    root = cache_dir()
    try:
        root.mkdir(parents=True, exist_ok=True)
        if os.access(root, os.W_OK | os.X_OK):
            return root
        problem = "is not writable"
    except OSError as exc:
        problem = f"cannot be created ({exc.strerror or exc})"
    fallback = fallback_cache_dir()
    _warn_once(f"model cache {root} {problem}; building in {fallback} instead")
    return fallback


@functools.lru_cache(maxsize=16)
def _warn_once(line: str) -> None:
    """One warning line per process (the model library and the call extension share the cause)."""
    _LOG.warning("%s", line)


def _function_meta(functions: dict) -> dict:
    return {name: {"symbol": fn.name(),
                   "in": [[fn.size1_in(i), fn.size2_in(i)] for i in range(fn.n_in())],
                   "out": [[fn.size1_out(i), fn.size2_out(i)] for i in range(fn.n_out())]}
            for name, fn in functions.items()}


def load_library(prefix: str, key: str) -> dict | None:
    """The compiled entry points of a cached model (name -> callable), or None on a miss.

    No symbolic graph is built: shapes come from the metadata file beside the library,
    which is verified against its recorded size and SHA-256 before it is loaded.
    """
    for root in (cache_dir(), fallback_cache_dir()):   # the fallback: built there when the cache was read-only
        lib_path = _library_paths(prefix, key, root)
        meta = verified(lib_path, "model library")
        if meta is None:
            continue
        _fast_call()   # the call extension first: its failure is its own, never the library's (issue 19)
        try:
            lib = ctypes.CDLL(str(lib_path))
            return _wrap(lib, meta["functions"])
        except (OSError, AttributeError, KeyError, TypeError) as exc:
            _LOG.warning("cached model library %s could not be loaded (%s); rebuilding it", lib_path, exc)
            for p in (lib_path, lib_path.with_name(lib_path.name + ".json")):
                try:
                    p.unlink(missing_ok=True)
                except OSError:   # a read-only cache: the rebuild goes to the fallback
                    pass
    return None


@contextlib.contextmanager
def build_lock(prefix: str, key: str):
    """Held while one process builds the library of ``(prefix, key)``: a second process (another
    pytest-xdist worker, another sweep worker, another SLURM task on the shared cache) that misses
    the same library waits here and then finds it built, instead of deriving and compiling it
    again. An exclusive ``flock`` on a hidden ``.<library>.lock`` beside the library; released by
    the kernel if the holder dies. In the cache the build goes to (:func:`writable_cache_dir`);
    where even that cannot hold a lock file, no lock."""
    lib_path = _library_paths(prefix, key, writable_cache_dir())
    try:
        lib_path.parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(lib_path.with_name(f".{lib_path.name}.lock"), os.O_RDWR | os.O_CREAT, 0o666)
    except OSError:
        yield
        return
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)  # closing the descriptor releases the lock


def supported_flags(compiler: list[str], flags: list[str]) -> list[str]:
    """Those of ``flags`` that ``compiler`` accepts (each tried once per process on a trivial file)."""
    return [f for f in flags if _accepts(tuple(compiler), f)]


@functools.lru_cache(maxsize=32)
def _accepts(compiler: tuple, flag: str) -> bool:
    with tempfile.TemporaryDirectory() as tmp:
        src = Path(tmp, "probe.c")
        src.write_text("int ff_probe(void) { return 0; }\n")
        try:
            proc = subprocess.run([*compiler, flag, "-Werror", "-c", str(src), "-o", str(Path(tmp, "probe.o"))],
                                  capture_output=True, text=True)
        except OSError:
            return False
        return proc.returncode == 0


def build_library(functions: dict, prefix: str, key: str, compiler: list[str] | None = None,
                  extra_flags: list[str] = ()) -> dict:
    """Generate, compile, record and load the entry points ``functions`` (CasADi Functions);
    ``extra_flags`` are added to each unit's compile command (part of the caller's ``key``).

    Raises CompilerError when there is no working C compiler.
    """
    compiler = compiler or find_compiler()
    lib_path = _library_paths(prefix, key, writable_cache_dir())
    t0 = time.perf_counter()
    units = _units(functions)
    with build_dir(lib_path.parent) as tmp:
        tmp = Path(tmp)
        jobs = []
        for k, names in enumerate(units):
            src = tmp / f"{prefix}_{k}.c"
            text = generate_source({n: functions[n] for n in names}, f"{prefix}_{k}")
            if "state_derivative" in names:
                text += "\n" + integrator_source()
            src.write_text(text)
            obj = tmp / f"{prefix}_{k}.o"
            jobs.append([*compiler, *OPT_FLAGS, *extra_flags, *COMMON_FLAGS, "-c", str(src), "-o", str(obj)])
        t1 = time.perf_counter()
        _run_parallel(jobs, compiler, tmp)
        _LOG.debug("%s: %d units generated in %.1f s, compiled in %.1f s", prefix, len(units), t1 - t0,
                   time.perf_counter() - t1)
        out = tmp / "lib.so"
        _run([*compiler, "-shared", *[j[-1] for j in jobs], "-o", str(out), "-lm"], compiler, tmp)
        os.chmod(out, 0o777 & ~_umask())
        lib = ctypes.CDLL(str(out))  # loaded before the move: the mapping survives it
        record_artifact(lib_path, {"functions": _function_meta(functions)}, built=out)
    return _wrap(lib, _function_meta(functions))


def _run(cmd: list[str], compiler: list[str], tmp: Path) -> None:
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        _compile_failed(proc.stderr, compiler, tmp)


def _run_parallel(jobs: list[list[str]], compiler: list[str], tmp: Path) -> None:
    """Run the compile commands, at most as many at once as there are cores (each gcc
    works on one bounded unit, so memory stays bounded too)."""
    workers = max(1, min(len(jobs), os.cpu_count() or 1))
    procs: list[subprocess.Popen] = []
    try:
        with ThreadPoolExecutor(workers) as pool:
            def run(cmd):
                p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
                procs.append(p)
                _, err = p.communicate()
                return p.returncode, err

            results = list(pool.map(run, jobs))
    except BaseException:
        for p in procs:
            if p.poll() is None:
                p.kill()
        raise
    for rc, err in results:
        if rc != 0:
            _compile_failed(err, compiler, tmp)


def _compile_failed(stderr: str, compiler: list[str], tmp: Path) -> None:
    _check_compiler_works(compiler, tmp)  # raises CompilerError if the compiler itself is the problem
    lines = [ln for ln in stderr.splitlines() if "error" in ln.lower()] or stderr.splitlines() or ["(no output)"]
    raise RuntimeError(f"C compilation of the model failed with {compiler[0]}: {lines[0].strip()}")


def _wrap(lib: ctypes.CDLL, meta: dict) -> dict:
    wrapped = {name: CompiledFunction(lib, m["symbol"], m["in"], m["out"]) for name, m in meta.items()}
    if "state_derivative" in meta:
        m = meta["state_derivative"]
        wrapped["integrate"] = CompiledIntegrator(lib, m["symbol"], m["in"])
    return wrapped


class CompiledFunction:
    """Callable over a CasADi-generated C function with dense numpy in and out.

    Input buffers are allocated once; a call copies the arguments in, runs the
    C code and returns fresh output arrays (column-major reshaped like CasADi).
    """

    def __init__(self, lib: ctypes.CDLL, symbol: str, in_shapes, out_shapes):
        self.name = symbol
        self._fn = getattr(lib, symbol)
        self._fn.restype = ctypes.c_int
        work = getattr(lib, f"{symbol}_work")
        sz = [ctypes.c_longlong() for _ in range(4)]
        work.argtypes = [ctypes.POINTER(ctypes.c_longlong)] * 4
        work(*[ctypes.byref(s) for s in sz])
        n_arg, n_res, n_iw, n_w = (max(int(s.value), 1) for s in sz)
        self.in_shapes = [tuple(s) for s in in_shapes]
        self.out_shapes = [tuple(s) for s in out_shapes]
        self._inputs = [np.zeros(r * c) for r, c in self.in_shapes]
        self._outputs = [np.zeros(r * c) for r, c in self.out_shapes]
        self._arg = (ctypes.c_void_p * n_arg)(*[a.ctypes.data for a in self._inputs], *([None] * (n_arg - len(self._inputs))))
        self._res = (ctypes.c_void_p * n_res)(*[o.ctypes.data for o in self._outputs], *([None] * (n_res - len(self._outputs))))
        self._iw = (ctypes.c_longlong * n_iw)()
        self._w = (ctypes.c_double * n_w)()
        self._args = (self._arg, self._res, self._iw, self._w, ctypes.c_int(0))
        self._single_vector = len(self.out_shapes) == 1 and self.out_shapes[0][1] == 1
        # Per-output numpy views in the shape to return (CasADi buffers are column-major).
        self._views = tuple(o if c == 1 else o.reshape((c, r)).T for o, (r, c) in zip(self._outputs, self.out_shapes))
        ext = _fast_call()
        self._ext = ext
        self._fast = self._batch = None
        if ext is not None:
            addr = ctypes.cast(self._fn, ctypes.c_void_p).value
            ptrs = (addr, ctypes.addressof(self._arg), ctypes.addressof(self._res), ctypes.addressof(self._iw),
                    ctypes.addressof(self._w))
            self._fast = (ext.call, *ptrs, tuple(self._outputs), tuple(b.size for b in self._inputs))
            self._batch = (getattr(ext, "call_batch", None), *ptrs, tuple(b.size for b in self._inputs),
                           tuple(b.size for b in self._outputs))

    def bound(self, p: np.ndarray) -> "CompiledFunction":
        """A view of this function with its last input (the mass properties) fixed to ``p``."""
        view = object.__new__(type(self))
        view.__dict__.update(self.__dict__)
        view._bound = (np.ascontiguousarray(p, dtype=float),)
        if self._fast is not None and hasattr(self._ext, "Bound"):
            _, fn, arg, res, iw, w, _, sizes = self._fast
            view._c = self._ext.Bound(fn, arg, res, iw, w, sizes, view._bound, self._views)
        return view

    _bound = ()
    _c = None

    def __call__(self, *args):
        if self._c is not None:  # the C-level bound call: float64 vectors of the right size only
            try:
                return self._c(*args)
            except (ValueError, BufferError, TypeError):
                if len(args) != len(self._inputs) - 1:
                    raise
            return self._c(*(_prepare(a, b) for a, b in zip(args, self._inputs)))
        args = args + self._bound
        if self._fast is not None:
            call, fn, arg, res, iw, w, outputs, sizes = self._fast
            try:  # float64 vectors of the right size are used in place (checked in C)
                call(fn, arg, res, iw, w, args, outputs, sizes)
            except (ValueError, BufferError, TypeError):  # anything else is copied into the buffers
                call(fn, arg, res, iw, w, tuple(_prepare(a, b) for a, b in zip(args, self._inputs)), outputs, sizes)
        else:
            for buf, a in zip(self._inputs, args):
                buf[:] = a if np.ndim(a) < 2 else np.asarray(a).ravel(order="F")
            self._fn(*self._args)
        if self._single_vector:
            return self._outputs[0].copy()
        outs = []
        for o, (r, c) in zip(self._outputs, self.out_shapes):
            outs.append(o.reshape((c, r)).T.copy() if c > 1 else o.copy())
        return outs[0] if len(outs) == 1 else outs

    def batch(self, *args) -> np.ndarray:
        """Evaluate over many points at once: each argument (n_points, size) or one (size,)
        vector shared by all points; single vector output only.  Returns (n_points, size_out)."""
        if not self._single_vector:
            raise ValueError(f"{self.name}: batch evaluation needs a single vector output")
        args = args + self._bound
        arrays = [np.ascontiguousarray(a, dtype=float) for a in args]
        n = max((a.shape[0] for a in arrays if a.ndim == 2), default=1)
        for a, (r, c) in zip(arrays, self.in_shapes):
            if a.ndim == 2 and a.shape != (n, r * c) or a.ndim == 1 and a.shape != (r * c,) or a.ndim > 2:
                raise ValueError(f"{self.name}: argument of shape {a.shape}, expected ({n}, {r * c}) or ({r * c},)")
        out = np.empty((n, self.out_shapes[0][0]))
        if self._batch is not None and self._batch[0] is not None:
            call, fn, arg, res, iw, w, in_sizes, out_sizes = self._batch
            call(fn, arg, res, iw, w, tuple(arrays), (out,), in_sizes, out_sizes, n)
            return out
        for k in range(n):
            out[k] = self(*[a[k] if a.ndim == 2 else a for a in arrays[:len(args) - len(self._bound)]])
        return out


def _prepare(a, buf):
    """Copy an argument that is not already a matching float64 vector into its buffer."""
    buf[:] = a if np.ndim(a) < 2 else np.asarray(a).ravel(order="F")
    return buf


class IntegrationError(RuntimeError):
    """The plant integrator could not complete a step (non-finite state, step underflow)."""


_INTEGRATOR_STATUS = {1: "non-finite state", 2: "step size underflow", 3: "too many steps",
                      4: "model evaluation failed"}


class CompiledIntegrator:
    """``integrate(x, u, p, dt, rtol, atol, h) -> (x_next, h_next, n_steps)`` in C
    (Dormand-Prince 5(4), :file:`csrc/ff_integrator.c`) over the generated state derivative."""

    def __init__(self, lib: ctypes.CDLL, rhs_symbol: str, in_shapes):
        self._fn = lib.ff_dopri5
        self._fn.restype = ctypes.c_int
        rhs = getattr(lib, rhs_symbol)
        self._rhs = ctypes.cast(rhs, ctypes.c_void_p)
        work = getattr(lib, f"{rhs_symbol}_work")
        sz = [ctypes.c_longlong() for _ in range(4)]
        work.argtypes = [ctypes.POINTER(ctypes.c_longlong)] * 4
        work(*[ctypes.byref(s) for s in sz])
        self.nx = in_shapes[0][0]
        self._x = np.zeros(self.nx)
        self._u = np.zeros(in_shapes[1][0])
        self._p = np.zeros(in_shapes[2][0])
        self._work = np.zeros(9 * self.nx)
        self._arg = (ctypes.c_void_p * max(int(sz[0].value), 3))()
        self._res = (ctypes.c_void_p * max(int(sz[1].value), 1))()
        self._iw = (ctypes.c_longlong * max(int(sz[2].value), 1))()
        self._w = (ctypes.c_double * max(int(sz[3].value), 1))()
        self._mem = (ctypes.c_void_p * 4)(ctypes.addressof(self._arg), ctypes.addressof(self._res),
                                          ctypes.addressof(self._iw), ctypes.addressof(self._w))
        self._h = ctypes.c_double(0.0)
        self._steps = ctypes.c_int(0)
        dp = ctypes.POINTER(ctypes.c_double)
        self._fn.argtypes = [ctypes.c_void_p, ctypes.c_int, dp, dp, dp, ctypes.c_double, ctypes.c_double,
                             ctypes.c_double, dp, ctypes.c_int, dp, ctypes.c_void_p,
                             ctypes.POINTER(ctypes.c_int)]
        self._ptr = [a.ctypes.data_as(dp) for a in (self._u, self._p, self._x, self._work)]

    def __call__(self, x, u, p, dt: float, rtol: float = 1e-10, atol: float = 1e-12, h: float = 0.0,
                 max_steps: int = 100000):
        self._x[:] = x
        self._u[:] = u
        self._p[:] = p
        self._h.value = h
        pu, pp, px, pw = self._ptr
        status = self._fn(self._rhs, self.nx, pu, pp, px, dt, rtol, atol, ctypes.byref(self._h), max_steps,
                          pw, self._mem, ctypes.byref(self._steps))
        if status:
            raise IntegrationError(f"plant integrator: {_INTEGRATOR_STATUS.get(status, status)}")
        return self._x.copy(), self._h.value, self._steps.value


def _load_fast_call():
    """The small C extension of :file:`csrc/ff_call.c`, compiled once into the cache and
    verified like the model libraries (None without a compiler or Python headers: calls
    then go through ctypes)."""
    import importlib.machinery
    import importlib.util
    import sysconfig

    include = sysconfig.get_paths().get("include")
    if not include or not Path(include, "Python.h").exists():
        return None
    src = Path(__file__).parent / "csrc" / "ff_call.c"
    tag = hashlib.sha256(src.read_bytes() + include.encode()).hexdigest()[:16]
    suffix = importlib.machinery.EXTENSION_SUFFIXES[0]
    path = cache_dir() / f"_ff_call_{tag}{suffix}"
    if verified(path, "call extension") is None:
        path = writable_cache_dir() / path.name
    if verified(path, "call extension") is None:
        try:
            cc = find_compiler()
        except CompilerError:
            return None
        with build_dir(path.parent) as tmp:
            out = Path(tmp, "ext.so")
            proc = subprocess.run([*cc, *CFLAGS, f"-I{include}", str(src), "-o", str(out)],
                                  capture_output=True, text=True)
            if proc.returncode != 0:
                return None
            record_artifact(path, built=out)
    spec = importlib.util.spec_from_file_location("_ff_call", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


_FAST_CALL = []  # filled once per process by _fast_call(); a cache, not state that changes results


def _fast_call():
    if not _FAST_CALL:
        try:
            _FAST_CALL.append(_load_fast_call())
        except Exception as exc:  # noqa: BLE001 -- an optional speed-up: calls go through ctypes instead
            _LOG.warning("call extension unavailable (%s: %s); calling the model through ctypes",
                         type(exc).__name__, str(exc).splitlines()[0] if str(exc) else "")
            _FAST_CALL.append(None)
    return _FAST_CALL[0]
