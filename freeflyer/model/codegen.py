"""C code from the symbolic model, compiled once and called through ctypes.

The same generated source is what the FMU builder compiles (``fmu/``), so the
Python simulator and the FMU evaluate one derivation.

Compiled libraries are cached by the SHA-256 of their source in
``$FREEFLYER_CACHE_DIR`` (default ``~/.cache/freeflyer``).  Without a C
compiler, evaluation falls back to CasADi's own virtual machine.
"""
from __future__ import annotations

import ctypes
import hashlib
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import casadi as ca
import numpy as np

__all__ = ["generate_source", "compile_functions", "CompiledFunction", "find_c_compiler", "cache_dir"]

CFLAGS = ["-O2", "-fPIC", "-shared", "-fno-math-errno"]


def cache_dir() -> Path:
    root = os.environ.get("FREEFLYER_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME", os.path.expanduser("~/.cache")), "freeflyer")
    return Path(root)


def find_c_compiler() -> str | None:
    for name in (os.environ.get("CC"), "cc", "gcc", "clang"):
        if name and shutil.which(name):
            return shutil.which(name)
    return None


def generate_source(functions: dict[str, ca.Function], prefix: str = "model") -> str:
    """C source of ``functions``; each C symbol is the Function's name.  Functions that
    call others (compositions) share their code instead of repeating it."""
    with tempfile.TemporaryDirectory() as tmp:
        cg = ca.CodeGenerator(f"{prefix}.c", {"with_header": False})
        for fn in functions.values():
            cg.add(fn)
        cg.generate(tmp + os.sep)
        return Path(tmp, f"{prefix}.c").read_text()


def integrator_source() -> str:
    """C source of the adaptive Dormand-Prince integrator (shared with the FMU)."""
    return (Path(__file__).parent / "csrc" / "ff_integrator.c").read_text()


def _code_fingerprint() -> str:
    """Hash of everything that shapes the generated code besides the robot geometry."""
    here = Path(__file__).parent
    h = hashlib.sha256(ca.__version__.encode() + " ".join(CFLAGS).encode())
    for name in ("kinematics.py", "dynamics.py", "rotations.py", "codegen.py", "csrc/ff_integrator.c"):
        h.update((here / name).read_bytes())
    return h.hexdigest()


def compile_functions(functions: dict[str, ca.Function], prefix: str = "ff",
                      key: str | None = None) -> dict[str, "CompiledFunction"] | None:
    """Compile ``functions`` to a shared library and wrap each; None without a compiler.

    ``key`` identifies the model (e.g. a hash of its geometry); with it, a cached
    library is loaded without generating the source again.
    """
    cc = find_c_compiler()
    if cc is None:
        return None
    source = None
    if key is None:
        source = generate_source(functions, prefix) + "\n" + integrator_source()
        key = source
    digest = hashlib.sha256((key + _code_fingerprint() + prefix).encode()).hexdigest()[:20]
    lib_path = cache_dir() / f"{prefix}_{digest}.so"
    if not lib_path.exists():
        if source is None:
            source = generate_source(functions, prefix) + "\n" + integrator_source()
        lib_path.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=lib_path.parent) as tmp:
            src = Path(tmp, f"{prefix}.c")
            src.write_text(source)
            out = Path(tmp, "lib.so")
            proc = subprocess.run([cc, *CFLAGS, str(src), "-o", str(out), "-lm"],
                                  capture_output=True, text=True)
            if proc.returncode != 0:
                raise RuntimeError(f"C compilation of the model failed: {proc.stderr.strip().splitlines()[:3]}")
            os.replace(out, lib_path)  # atomic: concurrent workers never load a partial library
    lib = ctypes.CDLL(str(lib_path))
    wrapped = {name: CompiledFunction(lib, fn.name(), fn) for name, fn in functions.items()}
    if "state_derivative" in functions:
        wrapped["integrate"] = CompiledIntegrator(lib, functions["state_derivative"].name(), functions["state_derivative"])
    return wrapped


class CompiledFunction:
    """Callable over a CasADi-generated C function with dense numpy in and out.

    Input buffers are allocated once; a call copies the arguments in, runs the
    C code and returns fresh output arrays (column-major reshaped like CasADi).
    """

    def __init__(self, lib: ctypes.CDLL, symbol: str, fn: ca.Function):
        self.name = symbol
        self._fn = getattr(lib, symbol)
        self._fn.restype = ctypes.c_int
        work = getattr(lib, f"{symbol}_work")
        sz = [ctypes.c_longlong() for _ in range(4)]
        work.argtypes = [ctypes.POINTER(ctypes.c_longlong)] * 4
        work(*[ctypes.byref(s) for s in sz])
        n_arg, n_res, n_iw, n_w = (max(int(s.value), 1) for s in sz)
        self.in_shapes = [(fn.size1_in(i), fn.size2_in(i)) for i in range(fn.n_in())]
        self.out_shapes = [(fn.size1_out(i), fn.size2_out(i)) for i in range(fn.n_out())]
        self._inputs = [np.zeros(r * c) for r, c in self.in_shapes]
        self._outputs = [np.zeros(r * c) for r, c in self.out_shapes]
        self._arg = (ctypes.c_void_p * n_arg)(*[a.ctypes.data for a in self._inputs], *([None] * (n_arg - len(self._inputs))))
        self._res = (ctypes.c_void_p * n_res)(*[o.ctypes.data for o in self._outputs], *([None] * (n_res - len(self._outputs))))
        self._iw = (ctypes.c_longlong * n_iw)()
        self._w = (ctypes.c_double * n_w)()
        self._args = (self._arg, self._res, self._iw, self._w, ctypes.c_int(0))
        self._single_vector = len(self.out_shapes) == 1 and self.out_shapes[0][1] == 1
        fast = _fast_call()
        self._fast = None
        if fast is not None:
            addr = ctypes.cast(self._fn, ctypes.c_void_p).value
            self._fast = (fast, addr, ctypes.addressof(self._arg), ctypes.addressof(self._res),
                          ctypes.addressof(self._iw), ctypes.addressof(self._w), tuple(self._outputs),
                          tuple(b.size for b in self._inputs))

    def bound(self, p: np.ndarray) -> "CompiledFunction":
        """A view of this function with its last input (the mass properties) fixed to ``p``."""
        view = object.__new__(type(self))
        view.__dict__.update(self.__dict__)
        view._bound = (np.ascontiguousarray(p, dtype=float),)
        return view

    _bound = ()

    def __call__(self, *args):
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


_F64 = np.dtype(np.float64)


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

    def __init__(self, lib: ctypes.CDLL, rhs_symbol: str, fn: ca.Function):
        self._fn = lib.ff_dopri5
        self._fn.restype = ctypes.c_int
        rhs = getattr(lib, rhs_symbol)
        self._rhs = ctypes.cast(rhs, ctypes.c_void_p)
        work = getattr(lib, f"{rhs_symbol}_work")
        sz = [ctypes.c_longlong() for _ in range(4)]
        work.argtypes = [ctypes.POINTER(ctypes.c_longlong)] * 4
        work(*[ctypes.byref(s) for s in sz])
        self.nx = fn.size1_in(0)
        self._x = np.zeros(self.nx)
        self._u = np.zeros(fn.size1_in(1))
        self._p = np.zeros(fn.size1_in(2))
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
    """The small C extension of :file:`csrc/ff_call.c`, compiled once into the cache
    (None without a compiler or Python headers: calls then go through ctypes)."""
    import importlib.machinery
    import importlib.util
    import sysconfig

    cc = find_c_compiler()
    include = sysconfig.get_paths().get("include")
    if cc is None or not include or not Path(include, "Python.h").exists():
        return None
    src = Path(__file__).parent / "csrc" / "ff_call.c"
    tag = hashlib.sha256(src.read_bytes() + include.encode()).hexdigest()[:16]
    suffix = importlib.machinery.EXTENSION_SUFFIXES[0]
    path = cache_dir() / f"_ff_call_{tag}{suffix}"
    if not path.exists():
        path.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=path.parent) as tmp:
            out = Path(tmp, "ext.so")
            proc = subprocess.run([cc, "-O2", "-fPIC", "-shared", f"-I{include}", str(src), "-o", str(out)],
                                  capture_output=True, text=True)
            if proc.returncode != 0:
                return None
            os.replace(out, path)
    spec = importlib.util.spec_from_file_location("_ff_call", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.call


_FAST_CALL = []  # filled once per process by _fast_call(); a cache, not state that changes results


def _fast_call():
    if not _FAST_CALL:
        _FAST_CALL.append(_load_fast_call())
    return _FAST_CALL[0]
