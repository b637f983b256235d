"""What a controller is, and how one is found: the route the built-ins and a user's own share.

A run's ``controller._target_`` names a class by its dotted import path (``freeflyer.control.mb1.MB1Controller``
for the built-in MB1, ``mymod.MyController`` for one of your own on ``PYTHONPATH``);
:func:`resolve_target` imports it and :meth:`Controller.from_config` builds it from the run's
``controller`` config. Nothing here knows a controller by name.

Two command levels exist, because the papers' controllers act at two levels:

``generalized_force`` (P&M MB1, MB2, TJ; Eq. 24, 28, 33)
    Called at every control update of the closed loop (:func:`freeflyer.scenarios.closed_loop.run_closed_loop`)
    with the measured state and the scenario's desired outputs; returns generalized forces ``Q``
    in the v-coordinates of Eq. (10), which the loop maps to actuator commands by inverting
    Eq. (14), ``J_Q^T u = Q``, and clips to the actuator limits (Table II).
``joint_rate`` (U&Y RMRC with J*, Eq. 22, 28-31)
    Called by the rate-level kinematic model with the end-effector error; returns joint rates
    and the base rate (:class:`~freeflyer.control.free_floating.RateCommand`).

A scenario kind states which level it runs (:attr:`freeflyer.scenarios.kind.ScenarioKind.controller_level`);
a controller of another level is refused in one line before anything is computed.
"""
from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import Any, ClassVar, Mapping, Protocol, runtime_checkable

import numpy as np

from freeflyer.control.common import ControlError, OutputSelection, Reference

__all__ = ["COMMAND_LEVELS", "ControllerContext", "ControllerFailure", "Controller", "RateController",
           "resolve_target", "check_params"]

COMMAND_LEVELS = {"generalized_force": "torque-level task-space control (generalized forces Q, P&M Eq. 10/14)",
                  "joint_rate": "rate-level control (joint rates, U&Y Eq. 22)"}

#: Raise this (or return a non-finite command) when your controller cannot produce a command:
#: the run stops and is recorded ``failed`` with your message, as MB1 at the Euler-angle
#: singularity (P&M Fig. 2). Any other exception is recorded ``error``.
ControllerFailure = ControlError


@dataclass(frozen=True)
class ControllerContext:
    """What a scenario tells a controller when it is built.

    Attributes
    ----------
    scenario : the scenario's name (``scenario.name``), e.g. for per-scenario gains
    output_groups : (n_outputs,) tuple of str -- the group of each output row the scenario's
        :class:`~freeflyer.control.common.OutputSelection` holds, in its order:
        ``spacecraft_position``, ``spacecraft_attitude``, ``arms`` (a tracked or capturing arm:
        end-effector position rows, or its joints while braked), ``pointing`` (an antenna's
        attitude / azimuth-elevation rows) and ``braked`` (an appendage held at home in joint
        space). Empty for rate-level scenarios. Gains given per group are expanded with it.
    control_dt : s, the control period (0 for rate-level scenarios)
    """

    scenario: str
    output_groups: tuple[str, ...] = ()
    control_dt: float = 0.0


@runtime_checkable
class Controller(Protocol):
    """A torque-level (``generalized_force``) controller: the protocol MB1, MB2 and TJ implement.

    Attributes
    ----------
    command_level : ClassVar[str] -- ``"generalized_force"``
    model : Robot -- the controller's own model of the robot (the plant with its masses and
        inertias perturbed by ``uncertainty.level``, :mod:`freeflyer.model.uncertainty`). The
        closed loop maps the measured state into it (:func:`~freeflyer.control.common.state_in_model`)
        and allocates ``Q`` to actuators with its ``J_Q`` (Eq. 14).
    """

    command_level: ClassVar[str]
    model: Any

    @classmethod
    def from_config(cls, model, config: Mapping[str, Any], context: ControllerContext) -> "Controller":
        """Build the controller from the run's ``controller`` config (a plain dict: ``name``,
        ``_target_``, the built-ins' keys, and ``params`` -- your controller's own parameters,
        which it validates: raise ``ValueError("controller.params.<key>: <what is allowed>")``).
        """

    def __call__(self, t: float, q: np.ndarray, v: np.ndarray, selection: OutputSelection,
                 reference: Reference, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """One control update.

        Parameters
        ----------
        t : s, time since the start of the run
        q : (nq,) configuration as the controller's model sees it: spacecraft position (m,
            inertial), attitude (planar: theta0, rad; spatial: quaternion x, y, z, w) and joint angles (rad)
        v : (nv,) velocities: spacecraft velocity (m/s, inertial), body rate (rad/s, spacecraft
            frame) and joint rates (rad/s)
        selection : the output rows tracked now (:class:`~freeflyer.control.common.OutputSelection`;
            it changes when an arm switches from braking to task space)
        reference : desired outputs y, y_dot, y_ddot in the selection's order (and, spatial, the
            desired spacecraft quaternion, body rate and its derivative)
        dt : s, the control period (zero-order hold until the next call)

        Returns
        -------
        Q : (nv,) generalized forces (N, N m) in the v-coordinates of P&M Eq. (10); the loop turns
            them into actuator commands u by J_Q^T u = Q (Eq. 14) and saturates them
        e : (n_outputs,) tracking errors (for inspection; the loop does not use them)
        """


@runtime_checkable
class RateController(Protocol):
    """A rate-level (``joint_rate``) controller: the protocol RMRC implements (U&Y Eq. 22, 28-31)."""

    command_level: ClassVar[str]

    @classmethod
    def from_config(cls, model, config: Mapping[str, Any], context: ControllerContext) -> "RateController":
        """As :meth:`Controller.from_config`."""

    def rate_command(self, robot, q: np.ndarray, ee: str, P_dot_des: np.ndarray, P_err: np.ndarray, t: float):
        """Joint and base rates for the end effector ``ee`` to move at ``P_dot_des`` (m/s,
        inertial) while correcting the position error ``P_err`` (m, inertial, desired - actual)
        at configuration ``q`` (nq,); returns a :class:`~freeflyer.control.free_floating.RateCommand`.
        Raise :class:`~freeflyer.control.free_floating.FreeFloatingError` when it cannot (the run is
        recorded ``failed``)."""


def resolve_target(path: Any, key: str):
    """The object a dotted import path names (``"package.module.Name"``).

    Raises a one-line ``ValueError`` naming ``key`` (e.g. ``controller._target_``) when ``path``
    is not a dotted path or does not import: ``controller._target_: cannot import 'x.y.Z'
    (ModuleNotFoundError: No module named 'x')``.
    """
    if not isinstance(path, str) or "." not in path.strip(".") or not all(p.isidentifier() for p in path.split(".")):
        raise ValueError(f"{key}: must be a dotted import path such as 'package.module.ClassName' (got {path!r})")
    module_name, _, attr = path.rpartition(".")
    try:
        module = importlib.import_module(module_name)
    except Exception as exc:  # noqa: BLE001 -- any import failure is the user's one line, not a traceback
        text = f"{type(exc).__name__}: {exc}".splitlines()[0]
        raise ValueError(f"{key}: cannot import {path!r} ({text})") from None
    try:
        return getattr(module, attr)
    except AttributeError:
        raise ValueError(f"{key}: cannot import {path!r} (module {module_name!r} has no {attr!r})") from None


def check_params(params: Mapping[str, Any] | None, allowed: Mapping[str, str], key: str = "controller.params") -> dict:
    """``params`` as a dict after checking every key is in ``allowed`` (key -> what it is);
    a one-line ValueError for any other key. For controllers validating their own parameters."""
    params = dict(params or {})
    for name in params:
        if name not in allowed:
            have = ", ".join(f"{k} ({v})" for k, v in allowed.items()) or "none"
            raise ValueError(f"{key}.{name}: not a parameter of this controller (it takes: {have})")
    return params
