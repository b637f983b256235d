"""The plant as an FMU, stepped through FMPy: a stepper for :func:`freeflyer.scenarios.closed_loop.run_closed_loop`.

>>> plant_fmu = FMUPlant("pm_planar_3arm.fmu", rtol=1e-10, atol=1e-11)      # doctest: +SKIP
>>> result = run_closed_loop(robot, controller, scenario, ..., stepper=plant_fmu.step)  # doctest: +SKIP

The FMU (built by ``freeflyer fmu``) holds the state: :meth:`FMUPlant.step` sets the
inputs, calls doStep over ``dt`` and returns the new ``x = (q, v)`` read from its ``q_*``/``v_*``
outputs.  The first step initializes the FMU at the ``x`` it is given; a later ``x`` that differs
from the state the FMU returned restarts it there (reset, new initial state, same time).

Only FMPy and the FMU are needed: this module does not build FMUs.
"""
from __future__ import annotations

import ctypes
import logging
import shutil
import weakref
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException

from freeflyer.model.codegen import IntegrationError

__all__ = ["FMUPlant", "FMUError"]

_LOG = logging.getLogger("freeflyer.fmu")
_LEVELS = {0: logging.INFO, 1: logging.WARNING, 2: logging.WARNING, 3: logging.ERROR, 4: logging.CRITICAL}
_DP = ctypes.POINTER(ctypes.c_double)


class FMUError(RuntimeError):
    """An FMI call failed; the message carries what the FMU logged."""


class FMUPlant:
    """One co-simulation instance of a plant FMU (FMI 2.0 or 3.0), loaded with FMPy.

    Parameters
    ----------
    fmu_path : the .fmu file
    rtol, atol : the FMU's integrator tolerances (None: the FMU's start values)
    parameters : further start values by variable name, e.g. ``{"m_spacecraft": 55.0}``
    unzip_dir : an already extracted copy of the FMU to load (shared, not deleted);
        default: extract to a private temporary directory removed by :meth:`close`
    instance_name : the FMI instance name
    logging_on : FMI debug logging (info messages); errors and warnings are always logged

    Attributes
    ----------
    coordinate_names, velocity_names, actuator_names : from the FMU's ``q_*``, ``v_*``, ``u_*`` variables
    messages : list of (status, category, message) the FMU logged
    t : the FMU's current time, s
    fmu : the FMPy slave (``FMU2Slave`` / ``FMU3Slave``) for direct FMI calls
    """

    def __init__(self, fmu_path, *, rtol: float | None = None, atol: float | None = None,
                 parameters: Mapping[str, float] | None = None, unzip_dir=None,
                 instance_name: str = "plant", logging_on: bool = False):
        self.path = Path(fmu_path)
        md = read_model_description(str(self.path))
        self.model_description = md
        if md.coSimulation is None:
            raise FMUError(f"{self.path}: not a co-simulation FMU")
        self.fmi_version = int(md.fmiVersion[0])
        if self.fmi_version not in (2, 3):
            raise FMUError(f"{self.path}: FMI {md.fmiVersion} is not supported (FMI 2.0 or 3.0)")
        self.variables = {v.name: v for v in md.modelVariables}
        outputs = [v for v in md.modelVariables if v.causality == "output"]
        self.coordinate_names = [v.name[2:] for v in outputs if v.name.startswith("q_")]
        self.velocity_names = [v.name[2:] for v in outputs if v.name.startswith("v_")]
        self.actuator_names = [v.name[2:] for v in md.modelVariables
                               if v.causality == "input" and v.name.startswith("u_")]
        self.nq, self.nv, self.nu = len(self.coordinate_names), len(self.velocity_names), len(self.actuator_names)
        self.messages: list[tuple[int, str, str]] = []
        self._start: dict[str, float] = dict(parameters or {})
        if rtol is not None:
            self._start["rtol"] = float(rtol)
        if atol is not None:
            self._start["atol"] = float(atol)
        for name in self._start:
            self._vr(name)  # unknown names fail now, not at the first step

        self._own_dir = unzip_dir is None
        self.unzip_dir = Path(extract(str(self.path)) if unzip_dir is None else unzip_dir)
        if self._own_dir:
            self._cleanup = weakref.finalize(self, shutil.rmtree, str(self.unzip_dir), True)
        self._load(instance_name, logging_on)

        state_vrs = [self._vr(f"q_{n}") for n in self.coordinate_names] + [self._vr(f"v_{n}") for n in self.velocity_names]
        self._state_vr = (ctypes.c_uint32 * len(state_vrs))(*state_vrs)
        self._u_vr = (ctypes.c_uint32 * self.nu)(*[self._vr(f"u_{n}") for n in self.actuator_names])
        self._x = np.zeros(self.nq + self.nv)
        self._u = np.zeros(self.nu)
        self._x_ptr = self._x.ctypes.data_as(_DP)
        self._u_ptr = self._u.ctypes.data_as(_DP)
        self._x_last: np.ndarray | None = None
        self.t = 0.0
        self._mode = "instantiated"  # instantiated | stepping | failed | closed

    # ------------------------------------------------------------------ loading

    def _vr(self, name: str) -> int:
        try:
            return self.variables[name].valueReference
        except KeyError:
            raise FMUError(f"{self.path.name}: no variable {name!r}") from None

    def _on_log(self, status: int, category: bytes | None, message: bytes | None) -> None:
        text = (message or b"").decode("utf-8", "replace")
        if self.fmi_version == 2:
            text = text.replace("%%", "%")  # fmi2 messages are printf formats
        cat = (category or b"").decode("utf-8", "replace")
        self.messages.append((int(status), cat, text))
        _LOG.log(_LEVELS.get(int(status), logging.ERROR), "%s: %s", self.path.name, text)

    def _load(self, instance_name: str, logging_on: bool) -> None:
        md = self.model_description
        kw = dict(guid=md.guid, unzipDirectory=str(self.unzip_dir),
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName=instance_name)
        if self.fmi_version == 2:
            from fmpy import calloc, free
            from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                                   fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)

            self.fmu = FMU2Slave(**kw)
            cb = fmi2CallbackFunctions()
            cb.logger = fmi2CallbackLoggerTYPE(lambda env, name, status, cat, msg: self._on_log(status, cat, msg))
            cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
            cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
            self._callbacks = cb
            self.fmu.instantiate(callbacks=cb, loggingOn=logging_on)
            c = self.fmu.component
            f = self.fmu
            self._set_real = lambda vr, n, ptr: f.fmi2SetReal(c, vr, n, ptr)
            self._get_real = lambda vr, n, ptr: f.fmi2GetReal(c, vr, n, ptr)
            self._do_step = lambda t, dt: f.fmi2DoStep(c, t, dt, 1)
        else:
            from fmpy.fmi3 import FMU3Slave

            self.fmu = FMU3Slave(**kw)
            self.fmu.instantiate(loggingOn=logging_on,
                                  logMessage=lambda env, status, cat, msg: self._on_log(status, cat, msg))
            c = self.fmu.component
            f = self.fmu
            flags = [ctypes.c_bool() for _ in range(3)]
            last = ctypes.c_double()
            refs = [ctypes.byref(b) for b in flags] + [ctypes.byref(last)]
            self._set_real = lambda vr, n, ptr: f.fmi3SetFloat64(c, vr, n, ptr, n)
            self._get_real = lambda vr, n, ptr: f.fmi3GetFloat64(c, vr, n, ptr, n)
            self._do_step = lambda t, dt: f.fmi3DoStep(c, t, dt, True, *refs)

    def _last_error(self, default: str) -> str:
        errors = [m for s, _, m in self.messages if s >= 3]
        return errors[-1] if errors else default

    def _call(self, what: str, fn, *args):
        try:
            return fn(*args)
        except FMICallException:
            raise FMUError(f"{self.path.name}: {what}: {self._last_error('the FMU returned an error')}") from None

    # --------------------------------------------------------------- set / get

    def set(self, values: Mapping[str, float]) -> None:
        """Set variables by name (parameters before :meth:`initialize`, inputs, tunables)."""
        if not values:
            return
        ints = {n: v for n, v in values.items() if self.variables[n].type in ("Integer", "Int32")}
        reals = {n: v for n, v in values.items() if n not in ints}
        if reals:
            vrs = (ctypes.c_uint32 * len(reals))(*[self._vr(n) for n in reals])
            buf = np.array(list(reals.values()), dtype=float)
            self._call(f"set {', '.join(reals)}", self._set_real, vrs, len(reals), buf.ctypes.data_as(_DP))
        for n, v in ints.items():
            one = (ctypes.c_uint32 * 1)(self._vr(n))
            val = (ctypes.c_int32 * 1)(int(v))
            fn = self.fmu.fmi2SetInteger if self.fmi_version == 2 else self.fmu.fmi3SetInt32
            args = (self.fmu.component, one, 1, val) + (() if self.fmi_version == 2 else (1,))
            self._call(f"set {n}", fn, *args)

    def get(self, names: Sequence[str]) -> np.ndarray:
        """Float64 values by variable name (outputs are evaluated at the FMU's current time)."""
        vrs = (ctypes.c_uint32 * len(names))(*[self._vr(n) for n in names])
        out = np.zeros(len(names))
        self._call("get", self._get_real, vrs, len(names), out.ctypes.data_as(_DP))
        return out

    # -------------------------------------------------------------- simulation

    def initialize(self, x0, t0: float = 0.0) -> None:
        """(Re)start the FMU at state ``x0 = (q0, v0)`` and time ``t0``."""
        x0 = np.asarray(x0, dtype=float)
        if x0.shape != (self.nq + self.nv,):
            raise ValueError(f"x0 must have shape ({self.nq + self.nv},), got {x0.shape}")
        if self._mode == "closed":
            raise FMUError("the FMU instance is closed")
        if self._mode != "instantiated":
            self._call("reset", self.fmu.reset)
        if self.fmi_version == 2:
            self._call("setupExperiment", self.fmu.setupExperiment, None, t0)
        start = dict(self._start)
        start.update({f"q0_{n}": val for n, val in zip(self.coordinate_names, x0[:self.nq])})
        start.update({f"v0_{n}": val for n, val in zip(self.velocity_names, x0[self.nq:])})
        self.set(start)  # fixed parameters: before (FMI 2) or in (both) initialization mode
        if self.fmi_version == 2:
            self._call("enterInitializationMode", self.fmu.enterInitializationMode)
        else:
            self._call("enterInitializationMode", self.fmu.enterInitializationMode, None, t0)
        self._call("exitInitializationMode", self.fmu.exitInitializationMode)
        self.t = float(t0)
        self._call("get state", self._get_real, self._state_vr, len(self._x), self._x_ptr)
        self._x_last = self._x.copy()
        self._mode = "stepping"

    def step(self, x, u, dt: float) -> np.ndarray:
        """Hold ``u`` for ``dt`` seconds from state ``x``; returns the next state (new array).

        Raises :class:`~freeflyer.model.codegen.IntegrationError` when doStep fails (non-finite
        input, step size <= 0, integrator failure), with the FMU's logged message.
        """
        if self._mode != "stepping" or (x is not self._x_last and not np.array_equal(x, self._x_last)):
            self.initialize(x, self.t)
        self._u[:] = u
        try:
            self._set_real(self._u_vr, self.nu, self._u_ptr)
            self._do_step(self.t, dt)
        except FMICallException:
            self._mode = "failed"
            raise IntegrationError(f"FMU doStep at t = {self.t:.6g} s: {self._last_error('doStep failed')}") from None
        self.t += dt
        self._get_real(self._state_vr, len(self._x), self._x_ptr)
        x_next = self._x.copy()
        self._x_last = x_next
        return x_next

    __call__ = step

    def close(self) -> None:
        """Free the instance (and the private unzip directory)."""
        if self._mode == "closed":
            return
        try:
            if self._mode == "stepping":
                self.fmu.terminate()
        except FMICallException:
            pass
        finally:
            self.fmu.freeInstance()
            self._mode = "closed"
            if self._own_dir:
                self._cleanup()

    def __enter__(self) -> "FMUPlant":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        return (f"FMUPlant({self.path.name!r}, FMI {self.fmi_version}.0, nq={self.nq}, nv={self.nv}, "
                f"t={self.t:g}, {self._mode})")
