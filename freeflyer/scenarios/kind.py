"""What a scenario kind is: the protocol the built-in kinds implement and a user's own follows.

A run's ``scenario._target_`` names a :class:`ScenarioKind` subclass by its dotted import path
(``freeflyer.scenarios.kinds.PlanarCapture`` for ``pm_capture``, ``mymod.HoldStation`` for one of
your own); :func:`freeflyer.scenarios.maneuver.run_maneuver` imports it, and then, in this order:

1. ``kind = Kind(cfg)`` -- :meth:`ScenarioKind.validate` checks the scenario's own settings
   (``scenario.*``, and ``planner.*`` when it plans), each problem one ``ValueError`` line;
2. :meth:`ScenarioKind.check_robot` with the robot's *description* (before any model is compiled):
   :meth:`ScenarioKind.missing` says in words what the robot lacks (planar or spatial, how many
   arms of how many joints, an antenna, reach), and the run is refused in one line;
3. the controller named by ``controller._target_`` must act at :attr:`ScenarioKind.controller_level`;
4. :meth:`ScenarioKind.run` simulates; :meth:`ScenarioKind.task_tolerances` is the "missed" rule:
   an ``ok`` run whose final errors exceed them is recorded ``missed``.

:class:`ClosedLoopKind` is the base of a torque-level kind (P&M): implement :meth:`~ClosedLoopKind.build`,
returning the object the closed loop asks for references (``initial_state``, ``reference``,
``sample``, ``output_groups``; :func:`freeflyer.scenarios.closed_loop.run_closed_loop`).
:class:`RateKind` is the base of a rate-level kind (U&Y): implement :meth:`~RateKind.simulate`.
Settings a user kind needs beyond the common keys go in ``scenario.params`` (validated by the kind).
"""
from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any, ClassVar, Mapping

import numpy as np
import pandas as pd

__all__ = ["ScenarioKind", "ClosedLoopKind", "RateKind", "numbers", "positive", "reach", "appendage_summary"]


def numbers(value, key, size=None, what="numbers") -> np.ndarray:
    """``value`` as a float array, finite, of ``size`` entries (no broadcasting of short lists);
    a one-line ValueError naming ``key`` otherwise."""
    arr = None
    if not isinstance(value, (str, bytes, bool)):
        try:
            arr = np.atleast_1d(np.asarray(value, dtype=float))
        except (TypeError, ValueError):
            arr = None
    if arr is None or arr.ndim != 1 or not np.all(np.isfinite(arr)):
        raise ValueError(f"{key}: must be {'a list of ' + str(size) if size else 'finite'} {what} (got {value!r})")
    if size is not None and arr.size != size:
        raise ValueError(f"{key}: needs {size} {what} (got {arr.size}: {list(value) if isinstance(value, (list, tuple)) else value!r})")
    return arr


def positive(value, key, allow_zero=False) -> np.ndarray:
    """``value`` (a number or list) as a float array, each finite and > 0 (or >= 0); one-line
    ValueError otherwise (a string or a boolean is not a number)."""
    bound = ">= 0" if allow_zero else "> 0"
    try:
        arr = None if isinstance(value, (str, bytes, bool)) else np.atleast_1d(np.asarray(value, dtype=float))
    except (TypeError, ValueError):
        arr = None
    if arr is None or not np.all(np.isfinite(arr)):
        raise ValueError(f"{key}: must be a finite number {bound} (got {value!r})")
    if np.any(arr < 0 if allow_zero else arr <= 0):
        raise ValueError(f"{key}: must be {bound} (got {value})")
    return arr


def reach(appendage) -> float:
    """m, the appendage's stretched length: the sum of its links' joint-to-tip lengths |r - l|."""
    return float(sum(np.linalg.norm(link.r - link.l) for link in appendage.links))


def appendage_summary(description) -> str:
    """``arm1 (2 joints), arm2 (2 joints), antenna (1 joint)`` -- for the one-line messages."""
    return ", ".join(f"{a.name} ({len(a.links)} joint{'s' if len(a.links) != 1 else ''})"
                     for a in description.appendages)


class ScenarioKind(ABC):
    """A scenario kind: its settings, what it needs from a robot, how it runs, when it missed.

    Parameters
    ----------
    cfg : the run's plain config (``robot``, ``controller``, ``planner``, ``uncertainty``,
        ``scenario``, ``sim``); the kind reads ``cfg["scenario"]`` (and ``cfg["planner"]``)

    Attributes
    ----------
    name : ClassVar[str] -- the kind's short name, for messages (``capture``)
    controller_level : ClassVar[str] -- the controllers it runs (:data:`freeflyer.control.protocol.COMMAND_LEVELS`):
        ``generalized_force`` or ``joint_rate``
    task_ends_at_t_f : ClassVar[bool] -- its task ends at ``scenario.t_f``: a run that stops before is ``missed``
    task_starts_with_capture : ClassVar[bool] -- a capture: a run that ends in the chase is ``missed``
    """

    name: ClassVar[str] = "scenario"
    controller_level: ClassVar[str] = "generalized_force"
    # The "missed" rule's timing (freeflyer.scenarios.maneuver.unfinished_task): a task that ends at
    # scenario.t_f is missed by a run that stops before it; a capture also by one that never left the chase.
    task_ends_at_t_f: ClassVar[bool] = False
    task_starts_with_capture: ClassVar[bool] = False

    def __init__(self, cfg: Mapping[str, Any]):
        self.cfg = cfg
        self.settings = cfg["scenario"]
        self.validate()

    @property
    def scenario_name(self) -> str:
        return str(self.settings.get("name", self.name))

    @abstractmethod
    def validate(self) -> None:
        """One-line ValueError (``scenario.<key>: <what is allowed>``) for a bad setting of this
        kind; robot-independent (what depends on the robot belongs in :meth:`missing`)."""

    @abstractmethod
    def missing(self, description) -> str | None:
        """What ``description`` (a :class:`freeflyer.model.description.RobotDescription`) lacks
        for this scenario, in words (``needs a planar robot (uy_3dof is spatial)``), else None."""

    def check_robot(self, description) -> None:
        """ValueError ``robot 'x' cannot run scenario s: <missing>`` when :meth:`missing` says so
        (or just the message when it starts with the ``scenario.<key>`` that does not fit the robot)."""
        why = self.missing(description)
        if why and why.startswith("scenario."):  # a setting that does not fit this robot: the key first
            raise ValueError(why)
        if why:
            raise ValueError(f"robot {description.name!r} cannot run scenario {self.scenario_name}: {why}")

    @abstractmethod
    def run(self, plant, model, make_controller, fmu_path=None) -> tuple[pd.DataFrame, dict[str, Any]]:
        """Simulate; returns (samples, info) with info's ``status`` (ok / diverged / failed),
        ``message``, ``saturation_counts``, ``capture_start`` and ``replans``.

        ``plant`` is the true robot, ``model`` the controller's (perturbed) model and
        ``make_controller(model, context)`` builds the run's controller
        (:class:`freeflyer.control.protocol.ControllerContext`)."""

    def task_tolerances(self, plant) -> dict[str, float]:
        """Final-error limits of the task: samples column -> limit (m or rad). Empty: no task-space goal."""
        return {}

    # ------------------------------------------------------------------ shared
    def _t_final(self) -> float:
        s = self.cfg["sim"]
        return float(s["t_final"] if s.get("t_final") is not None else self.settings["duration"])

    @staticmethod
    def _info(status="ok", message="") -> dict[str, Any]:
        return {"status": status, "message": message, "saturation_counts": {}, "capture_start": {}, "replans": []}


class ClosedLoopKind(ScenarioKind):
    """A torque-level kind: the controller closes the loop at ``sim.control_rate`` on the dynamic plant."""

    controller_level = "generalized_force"

    @abstractmethod
    def build(self, plant):
        """The reference object of one run on ``plant`` (a compiled :class:`freeflyer.model.robot.Robot`):
        ``initial_state() -> (q, v)``, ``reference(t, q, v) -> (OutputSelection, Reference, phase)``,
        ``sample(t, q, v, plant) -> dict`` of extra columns (``ee_pos_err_<ee>`` ...), and
        ``output_groups`` (the group of each output row, :class:`freeflyer.control.protocol.ControllerContext`).
        A plan that cannot be made is a ValueError (``planner: ...``)."""

    @staticmethod
    def with_brake(controller, scenario, plant, model):
        """``controller`` with the scenario's joint-space brake on the joints it holds (P&M §IV.1:
        "a joint-space controller acting as a brake"), as ``scenario.brake`` = (kind, omega_b, zeta)
        asks; itself when the scenario has none or its kind is ``law`` (the law's own inversion).
        ``locked`` computes the lock's reaction on ``plant`` (the true dynamics: a mechanical lock),
        ``pd`` is the joint PD alone, designed on ``model``."""
        brake = getattr(scenario, "brake", None)
        if brake is None or brake[0] == "law":
            return controller
        from freeflyer.control.brake import BrakedController, JointBrake
        from freeflyer.control.measurement import EstimatedFeedback

        def braked(law):
            return BrakedController(law, JointBrake.design(model, *brake[1:]), plant if brake[0] == "locked" else None)

        # An estimator (P&M §III.1) propagates its model under the command the actuators get,
        # so the brake goes inside it: its torques are part of that command.
        if isinstance(controller, EstimatedFeedback):
            controller.inner = braked(controller.inner)
            return controller
        return braked(controller)

    def run(self, plant, model, make_controller, fmu_path=None):
        from freeflyer.control.protocol import ControllerContext
        from freeflyer.scenarios.closed_loop import run_closed_loop

        scenario = self.scenario = self.build(plant)
        s = self.cfg["sim"]
        control_dt = 1.0 / float(s["control_rate"])
        controller = make_controller(model, ControllerContext(self.scenario_name, tuple(scenario.output_groups),
                                                              control_dt))
        controller = self.with_brake(controller, scenario, plant, model)
        fmu_plant = None
        if s["plant"] == "fmu":
            if fmu_path is None:
                raise ValueError("sim.plant: fmu needs an FMU (freeflyer run builds it; from Python pass fmu_path=)")
            from freeflyer.scenarios.fmu_plant import FMUPlant

            fmu_plant = FMUPlant(fmu_path, rtol=float(s["rtol"]), atol=1e-11)  # run_closed_loop's default atol
        try:
            result = run_closed_loop(plant, controller, scenario, self._t_final(), control_dt,
                                     1.0 / float(s["output_rate"]), rtol=float(s["rtol"]),
                                     stepper=None if fmu_plant is None else fmu_plant.step)
        finally:
            if fmu_plant is not None:
                fmu_plant.close()
        info = {"status": result.status, "message": result.message,
                "saturation_counts": result.saturation_counts,
                "capture_start": {k: float(v) for k, v in getattr(scenario, "t_switch", {}).items()},
                "replans": list(getattr(scenario, "replans", []))}
        return pd.DataFrame(result.columns), info


class RateKind(ScenarioKind):
    """A rate-level kind (U&Y): the kinematic model integrated at ``sim.output_rate``."""

    controller_level = "joint_rate"

    @abstractmethod
    def simulate(self, plant, controller, t_final: float, output_dt: float):
        """(samples, error): error None or the :class:`~freeflyer.control.free_floating.FreeFloatingError`
        that ended the run early (recorded ``failed``)."""

    def run(self, plant, model, make_controller, fmu_path=None):
        from freeflyer.control.free_floating import FreeFloatingError
        from freeflyer.control.protocol import ControllerContext

        if self.cfg["sim"]["plant"] == "fmu":
            raise ValueError("sim.plant: fmu steps the dynamic plant; the rate controllers use the kinematic "
                             "model (use sim.plant=native)")
        nt = plant.layout.n_trans
        controller = make_controller(plant, ControllerContext(self.scenario_name, ("arms",) * nt, 0.0))
        info = self._info()
        try:
            frame, error = self.simulate(plant, controller, self._t_final(), 1.0 / float(self.cfg["sim"]["output_rate"]))
        except FreeFloatingError as exc:
            frame, error = pd.DataFrame(), exc
        if error is not None:
            info.update(status="failed", message=str(error))
        return frame, info
