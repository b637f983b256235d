"""One closed-loop maneuver from plain settings (what the ``run`` pipeline calls).

The scenario kind and the controller are the classes ``scenario._target_`` and
``controller._target_`` name (:func:`freeflyer.control.protocol.resolve_target`): the built-ins
(``freeflyer.scenarios.kinds.PlanarCapture``, ``freeflyer.control.mb1.MB1Controller`` ...) and a
user's own go the same way; nothing here knows one by name. The protocols:
:class:`freeflyer.scenarios.kind.ScenarioKind`, :class:`freeflyer.control.protocol.Controller`.
"""
from __future__ import annotations

from typing import Any, Mapping

import pandas as pd

from freeflyer.control.protocol import COMMAND_LEVELS, resolve_target
from freeflyer.model.robot import Robot, describe_robot
from freeflyer.model.uncertainty import PERTURBED_BODIES, perturbed_description
from freeflyer.scenarios.kind import ScenarioKind, positive
from freeflyer.scenarios.kinds import SLEW_TOLERANCE_RAD

__all__ = ["MAX_STEPS", "SLEW_TOLERANCE_RAD", "scenario_kind", "controller_class", "validate_settings",
           "build_closed_loop", "task_tolerances", "run_maneuver"]


# A run longer than this many controller updates (or output samples for the rate-level U&Y
# scenarios) is refused: at ~0.35 ms per update (pm_capture, 2 cores) 1e6 updates are already
# about 6 minutes of computing and a 1e6-row results file; a longer study is a sweep of shorter runs.
MAX_STEPS = 1_000_000


def scenario_kind(cfg: Mapping[str, Any]) -> ScenarioKind:
    """The scenario kind ``scenario._target_`` names, built from ``cfg`` (its settings checked)."""
    sc = cfg.get("scenario")
    if not isinstance(sc, Mapping):
        raise ValueError(f"scenario: a scenario is required (got {sc!r})")
    cls = resolve_target(sc.get("_target_"), "scenario._target_")
    if not (isinstance(cls, type) and issubclass(cls, ScenarioKind)):
        raise ValueError(f"scenario._target_: {sc.get('_target_')!r} is not a scenario kind (a subclass of "
                         "freeflyer.scenarios.kind.ScenarioKind)")
    return cls(cfg)


def controller_class(cfg: Mapping[str, Any], kind: ScenarioKind):
    """The class ``controller._target_`` names, checked to act at the kind's command level."""
    c = cfg["controller"]
    cls = resolve_target(c.get("_target_"), "controller._target_")
    level = getattr(cls, "command_level", None)
    if level not in COMMAND_LEVELS or not callable(getattr(cls, "from_config", None)):
        raise ValueError(f"controller._target_: {c.get('_target_')!r} is not a controller (it needs a "
                         f"command_level, one of {', '.join(COMMAND_LEVELS)}, and a from_config classmethod; "
                         "see freeflyer.control.protocol)")
    if level != kind.controller_level:
        raise ValueError(f"controller: scenario {kind.scenario_name!r} ({kind.name}) runs "
                         f"{COMMAND_LEVELS[kind.controller_level]}; controller {c.get('name')!r} "
                         f"({c.get('_target_')}) is {COMMAND_LEVELS[level]}")
    return cls


def validate_settings(cfg: Mapping[str, Any], description=None):
    """Check every run setting that can be checked before a model is compiled; returns
    (scenario kind, controller class). One-line ValueError naming the key and what is allowed.

    Lists must have exactly their length (nothing is stretched), numbers must be finite and in
    range, ``sim.t_final`` at most ``MAX_STEPS`` controller updates, ``sim.fmu`` an FMU file,
    both ``_target_`` must import, the controller must act at the scenario's level, and the robot
    (``description``, default ``cfg["robot"]``) must have what the scenario needs.
    The controller's own parameters (gains ...) are checked when it is built (they are sized by
    the scenario's outputs on the robot).
    """
    kind = scenario_kind(cfg)
    controller = controller_class(cfg, kind)
    _validate_sim(cfg, cfg["scenario"], rate_level=kind.controller_level == "joint_rate")
    _validate_uncertainty(cfg)
    kind.check_robot(description if description is not None else describe_robot(cfg["robot"]))
    return kind, controller


def _validate_uncertainty(cfg: Mapping[str, Any]) -> None:
    level = cfg["uncertainty"]["level"]
    if not 0.0 <= level < 1.0:
        raise ValueError(f"uncertainty.level: must be in [0, 1) (got {level})")
    bodies = cfg["uncertainty"].get("bodies", "all")
    if bodies not in PERTURBED_BODIES:
        raise ValueError(f"uncertainty.bodies: must be one of {', '.join(PERTURBED_BODIES)} (got {bodies!r})")


def _validate_sim(cfg: Mapping[str, Any], sc: Mapping[str, Any], rate_level: bool) -> None:
    """sim.*: rates, tolerance, run length (``MAX_STEPS``), plant and its FMU file."""
    s = cfg["sim"]
    for key in ("output_rate",) if rate_level else ("control_rate", "output_rate", "rtol"):
        positive(s[key], f"sim.{key}")
    if not rate_level and not float(s["rtol"]) < 1.0:
        raise ValueError(f"sim.rtol: must be in (0, 1) (got {s['rtol']})")
    if s.get("t_final") is not None:
        positive(s["t_final"], "sim.t_final")
    t_final = float(s["t_final"] if s.get("t_final") is not None else positive(sc["duration"], "scenario.duration")[0])
    rate_key = "output_rate" if rate_level else "control_rate"
    steps = t_final * float(s[rate_key])
    if steps > MAX_STEPS:
        key = "sim.t_final" if s.get("t_final") is not None else "scenario.duration"
        raise ValueError(f"{key}: {t_final:g} s at sim.{rate_key} {float(s[rate_key]):g} Hz is {steps:.3g} steps; "
                         f"at most {MAX_STEPS:.0e} per run (about 6 min of computing): shorten it or lower sim.{rate_key}")
    if s["plant"] not in ("native", "fmu"):
        raise ValueError(f"sim.plant: {s['plant']!r} is not available (have: native, fmu)")
    if s.get("fmu"):
        if s["plant"] != "fmu":
            raise ValueError(f"sim.fmu={s['fmu']}: only stepped with sim.plant=fmu (sim.plant is {s['plant']!r})")
        _check_fmu_file(s["fmu"])


def _check_fmu_file(path) -> None:
    """sim.fmu names an FMU: a readable zip archive holding a well-formed modelDescription.xml."""
    fmu_robot_name(path)


def fmu_robot_name(path) -> str | None:
    """The co-simulation ``modelIdentifier`` of the FMU at ``path`` (``freeflyer_<robot>`` for the
    FMUs freeflyer builds; None when it declares none); one-line ValueError when ``path`` is not
    a readable FMU (missing, a directory, not a zip, no or garbage modelDescription.xml)."""
    import zipfile
    import xml.etree.ElementTree as ET
    from pathlib import Path

    p = Path(str(path)).expanduser()
    if p.is_dir():
        raise ValueError(f"sim.fmu={path}: is a directory, not an .fmu file")
    if not p.is_file():
        raise ValueError(f"sim.fmu={path}: no such file (give a .fmu, or leave sim.fmu null to build the robot's FMU)")
    try:
        with zipfile.ZipFile(p) as z:
            if "modelDescription.xml" not in z.namelist():
                raise ValueError(f"sim.fmu={path}: not an FMU (the archive has no modelDescription.xml)")
            xml = z.read("modelDescription.xml")
    except (zipfile.BadZipFile, OSError) as exc:
        raise ValueError(f"sim.fmu={path}: not an FMU (not a zip archive: {exc})") from None
    try:
        root = ET.fromstring(xml)
    except ET.ParseError as exc:
        raise ValueError(f"sim.fmu={path}: not an FMU (modelDescription.xml is not valid XML: {exc})") from None
    cosim = root.find("CoSimulation")
    if root.tag != "fmiModelDescription" or cosim is None:
        raise ValueError(f"sim.fmu={path}: not a co-simulation FMU (modelDescription.xml has no "
                         "fmiModelDescription/CoSimulation)")
    return cosim.get("modelIdentifier")


def run_maneuver(cfg: Mapping[str, Any], robot_source: str = "<config>",
                 fmu_path=None) -> tuple[pd.DataFrame, dict[str, Any]]:
    """Run the configured scenario; returns (samples, info with status/message/saturation).

    Everything that can be checked is checked before the robot's model is compiled
    (:func:`validate_settings`). With ``sim.plant: fmu`` the closed loop steps the plant FMU at
    ``fmu_path`` through FMPy instead of :meth:`Robot.integrate` (same generated model, same integrator)."""
    description = describe_robot(cfg["robot"], source=robot_source)
    kind, controller_cls = validate_settings(cfg, description)
    plant = Robot(description)
    level = float(cfg["uncertainty"]["level"])
    if level == 0.0:
        model = plant
    else:
        model = plant.with_mass_properties(
            perturbed_description(plant.description, level, int(cfg["uncertainty"]["seed"]),
                                  str(cfg["uncertainty"].get("bodies", "all"))))

    def make_controller(controller_model, context):
        return controller_cls.from_config(controller_model, cfg["controller"], context)

    frame, info = kind.run(plant, model, make_controller, fmu_path=fmu_path)
    return frame, _with_task_outcome(info, frame, kind.task_tolerances(plant),
                                     unfinished_task(kind, cfg, frame, info))


def build_closed_loop(cfg: Mapping[str, Any], plant, model=None):
    """(reference object, controller) of a torque-level run, as :func:`run_maneuver` builds them:
    for stepping :func:`~freeflyer.scenarios.closed_loop.run_closed_loop` yourself (another plant,
    another stepper). ``model``: the controller's model (default ``plant``)."""
    from freeflyer.control.protocol import ControllerContext

    kind, controller_cls = validate_settings(cfg, plant.description)
    if kind.controller_level != "generalized_force":
        raise ValueError(f"scenario: {kind.scenario_name!r} ({kind.name}) is not a closed-loop (torque-level) scenario")
    scenario = kind.build(plant)
    context = ControllerContext(kind.scenario_name, tuple(scenario.output_groups), 1.0 / float(cfg["sim"]["control_rate"]))
    model = plant if model is None else model
    controller = controller_cls.from_config(model, cfg["controller"], context)
    return scenario, kind.with_brake(controller, scenario, plant, model)


def task_tolerances(cfg: Mapping[str, Any], plant) -> dict[str, float]:
    """Final-error limits of the scenario's task on ``plant``: column of the results -> limit (m or
    rad) (:meth:`freeflyer.scenarios.kind.ScenarioKind.task_tolerances` of ``scenario._target_``)."""
    kind = scenario_kind(cfg)
    kind.check_robot(plant.description)
    return kind.task_tolerances(plant)


def unfinished_task(kind: ScenarioKind, cfg: Mapping[str, Any], frame: pd.DataFrame,
                    info: Mapping[str, Any]) -> str | None:
    """Why a run of a task scenario did not finish its task, or None.

    A kind whose task ends at ``scenario.t_f`` (:attr:`ScenarioKind.task_ends_at_t_f`: the
    capture's arrival at the grasp points, the end of the line, the final attitude of the slew)
    must reach it with its last sample (within half an output interval, the sampling's
    resolution); a capture (:attr:`ScenarioKind.task_starts_with_capture`) must have entered its
    capture phase (an arm's ``capture_start``) by its end: ``sim.t_final=2`` on pm_capture ends in
    the chase, and a capture that never happened is not a success."""
    if not kind.task_ends_at_t_f or frame.empty or "t" not in frame:
        return None
    t_end = float(frame["t"].iloc[-1])
    t_f = float(cfg["scenario"]["t_f"])
    half_sample = 0.5 / float(cfg["sim"]["output_rate"])
    if kind.task_starts_with_capture:
        starts = (info.get("capture_start") or {}).values()
        if not [t for t in starts if t <= t_end + half_sample]:
            first = min(starts, default=None)
            when = f"at t = {first:.3f} s" if first is not None else "never (no arm reaches its grasp point)"
            return (f"task not started: the run ended at t = {t_end:.3f} s in the chase; the capture phase "
                    f"starts {when} (sim.t_final too short?)")
    if t_end < t_f - half_sample:
        return (f"task not finished: the run ended at t = {t_end:.3f} s, before the {kind.name} ends at "
                f"scenario.t_f = {t_f:g} s (sim.t_final too short?)")
    return None


def _with_task_outcome(info: dict[str, Any], frame: pd.DataFrame, tolerances: Mapping[str, float],
                       unfinished: str | None = None) -> dict[str, Any]:
    """Status ``missed`` for an ``ok`` run that ended before its task did (``unfinished``, from
    :func:`unfinished_task`), or whose final task errors exceed ``tolerances`` (the final errors
    in the message)."""
    if info["status"] != "ok" or frame.empty:
        return info
    if unfinished:
        return {**info, "status": "missed", "message": unfinished}
    misses = []
    for column, limit in tolerances.items():
        if column not in frame:
            continue
        final = float(frame[column].iloc[-1])
        if not final <= limit:  # NaN counts as missed
            unit = "rad" if column == "sc_att_err" else "m"
            misses.append(f"final {column} {final:.3g} {unit} > {limit:.3g} {unit}")
    if misses:
        info = {**info, "status": "missed",
                "message": f"task not achieved at t = {float(frame['t'].iloc[-1]):.3f} s: " + "; ".join(misses)}
    return info
