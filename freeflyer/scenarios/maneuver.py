"""One closed-loop maneuver from plain settings (what the ``run`` pipeline calls)."""
from __future__ import annotations

from typing import Any, Mapping

import numpy as np
import pandas as pd

from freeflyer.scenarios.slew import AttitudeSlewScenario, SlewSettings
from freeflyer.scenarios.capture import CaptureScenario, CaptureSettings, SpatialCaptureScenario, SpatialCaptureSettings
from freeflyer.scenarios.closed_loop import run_closed_loop
from freeflyer.control.mb1 import MB1Controller
from freeflyer.control.mb2 import MB2Controller
from freeflyer.control.tj import TJController
from freeflyer.control.free_floating import ATTITUDE_MODES, FreeFloatingError
from freeflyer.planning.chase import PlanningError
from freeflyer.scenarios.rate_control import JointMotion, LineTask, RMRCSettings, run_joint_motion, run_line
from freeflyer.model.robot import load_robot
from freeflyer.model.uncertainty import PERTURBED_BODIES, perturbed_description

__all__ = ["CONTROLLERS", "MAX_STEPS", "SLEW_TOLERANCE_RAD", "validate_settings", "task_tolerances", "run_maneuver"]

CONTROLLERS = {"mb1": MB1Controller, "mb2": MB2Controller, "tj": TJController}
RATE_CONTROLLERS = ("rmrc",)
SCENARIO_KINDS = {"capture": CONTROLLERS, "slew": CONTROLLERS, "joint_motion": RATE_CONTROLLERS,
                  "line": RATE_CONTROLLERS}


# A run longer than this many controller updates (or output samples for the rate-level U&Y
# scenarios) is refused: at ~0.35 ms per update (pm_capture, 2 cores) 1e6 updates are already
# about 6 minutes of computing and a 1e6-row results file; a longer study is a sweep of shorter runs.
MAX_STEPS = 1_000_000


def _numbers(value, key, size=None, what="numbers"):
    """``value`` as a float array, finite, of ``size`` entries (no broadcasting of short lists)."""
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


def _positive(value, key, allow_zero=False):
    arr = None if isinstance(value, (str, bytes, bool)) else np.atleast_1d(np.asarray(value, dtype=float))
    bad = None if arr is None else (arr < 0 if allow_zero else arr <= 0)
    bound = '>= 0' if allow_zero else '> 0'
    if arr is None or not np.all(np.isfinite(arr)):
        raise ValueError(f"{key}: must be a finite number {bound} (got {value})")
    if np.any(bad):
        raise ValueError(f"{key}: must be {bound} (got {value})")
    return arr


def controller_gains(cfg: Mapping[str, Any]) -> tuple[str, dict]:
    """(config key prefix, gains) for this scenario: ``controller.gains_by_scenario.<name>``
    when present, else ``controller.kp/kd/ki`` (the pm_capture gains of §IV.2)."""
    c = cfg["controller"]
    name = cfg["scenario"]["name"]
    by = c.get("gains_by_scenario") or {}
    if name in by:
        return f"controller.gains_by_scenario.{name}", by[name]
    return "controller", c


def validate_settings(cfg: Mapping[str, Any], n_outputs: int, n_joints: int | None = None,
                      planar: bool | None = None) -> None:
    """One-line ValueError naming the key and what is allowed, for every run setting.

    Parameters
    ----------
    cfg : the plain run config (robot, controller, planner, uncertainty, scenario, sim)
    n_outputs : controlled outputs of the task-space controllers (the robot's nv)
    n_joints, planar : the robot's joint count and kind, for the lengths of joint lists and
        of the capture vectors (2 planar, 3 spatial); default from ``cfg["robot"]``.

    Lists must have exactly their length (nothing is stretched), numbers must be finite and in
    range, ``sim.t_final`` at most ``MAX_STEPS`` controller updates, and ``sim.fmu`` an FMU file.
    """
    robot = cfg.get("robot") if isinstance(cfg.get("robot"), Mapping) else {}
    if planar is None:
        planar = bool(robot.get("planar", False))
    if n_joints is None:
        n_joints = n_outputs - (3 if planar else 6)
    sc = cfg.get("scenario")
    if not isinstance(sc, Mapping):
        raise ValueError(f"scenario: a scenario is required (got {sc!r})")
    _validate_sim(cfg, sc)
    _validate_scenario(sc, n_joints, planar)
    c = cfg["controller"]
    kind = cfg["scenario"]["kind"]
    if kind not in SCENARIO_KINDS:
        raise ValueError(f"scenario.kind: unknown scenario kind {kind!r} (have {', '.join(SCENARIO_KINDS)})")
    if c["name"] not in SCENARIO_KINDS[kind]:
        raise ValueError(f"controller.name: scenario {cfg['scenario']['name']!r} ({kind}) runs with "
                         f"{', '.join(SCENARIO_KINDS[kind])}, not {c['name']!r}")
    if c["name"] in RATE_CONTROLLERS:
        _validate_rate(cfg)
        return
    prefix, gains = controller_gains(cfg)
    for key in ("kp", "kd"):
        arr = _positive(gains[key], f"{prefix}.{key}")
        if arr.size != n_outputs:
            raise ValueError(f"{prefix}.{key}: needs {n_outputs} gains (got {arr.size})")
    if gains.get("ki") is not None:
        arr = _positive(gains["ki"], f"{prefix}.ki", allow_zero=True)
        if arr.size != n_outputs:
            raise ValueError(f"{prefix}.ki: needs {n_outputs} gains (got {arr.size})")
    p = cfg["planner"]
    _positive(p["a1"], "planner.a1")
    if kind == "capture":
        _numbers(p["a1"], "planner.a1", 2 if planar else 3, "accelerations (m/s^2, one per axis)")
    _positive(p["grasp_half_width"], "planner.grasp_half_width")
    if not abs(float(_numbers(p["grasp_misalignment_deg"], "planner.grasp_misalignment_deg")[0])) < 90.0:
        raise ValueError(f"planner.grasp_misalignment_deg: must be in (-90, 90) deg (got {p['grasp_misalignment_deg']})")
    _positive(p["a1_rot"], "planner.a1_rot")
    _positive(p["decel_ratio"], "planner.decel_ratio")
    _positive(p["decel_ratio_rot"], "planner.decel_ratio_rot")
    _positive(p["standoff"], "planner.standoff", allow_zero=True)
    _positive(p["replan_tolerance"], "planner.replan_tolerance")
    if not 0 < p["rot_time_fraction"] <= 1:
        raise ValueError(f"planner.rot_time_fraction: must be in (0, 1] (got {p['rot_time_fraction']})")
    if not 0 < p["reach_margin"] <= 1:
        raise ValueError(f"planner.reach_margin: must be in (0, 1] (got {p['reach_margin']})")
    _positive(cfg["scenario"]["t_f"], "scenario.t_f")
    _positive(cfg["scenario"]["duration"], "scenario.duration")
    level = cfg["uncertainty"]["level"]
    if not 0.0 <= level < 1.0:
        raise ValueError(f"uncertainty.level: must be in [0, 1) (got {level})")
    bodies = cfg["uncertainty"].get("bodies", "all")
    if bodies not in PERTURBED_BODIES:
        raise ValueError(f"uncertainty.bodies: must be one of {', '.join(PERTURBED_BODIES)} (got {bodies!r})")


def _validate_sim(cfg: Mapping[str, Any], sc: Mapping[str, Any]) -> None:
    """sim.*: rates, tolerance, run length (``MAX_STEPS``), plant and its FMU file."""
    s = cfg["sim"]
    rate_level = cfg["controller"]["name"] in RATE_CONTROLLERS
    for key in ("output_rate",) if rate_level else ("control_rate", "output_rate", "rtol"):
        _positive(s[key], f"sim.{key}")
    if not rate_level and not float(s["rtol"]) < 1.0:
        raise ValueError(f"sim.rtol: must be in (0, 1) (got {s['rtol']})")
    if s.get("t_final") is not None:
        _positive(s["t_final"], "sim.t_final")
    t_final = float(s["t_final"] if s.get("t_final") is not None else _positive(sc["duration"], "scenario.duration")[0])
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


def _validate_scenario(sc: Mapping[str, Any], n_joints: int, planar: bool) -> None:
    """scenario.*: the lengths and ranges of the kind's vectors (no broadcasting of short lists)."""
    kind = sc.get("kind")
    dim = 2 if planar else 3
    if kind == "capture":
        _numbers(sc["x_obj0"], "scenario.x_obj0", dim, "coordinates (m, spacecraft frame)")
        _numbers(sc["v_obj0"], "scenario.v_obj0", dim, "velocity components (m/s)")
        _numbers(sc["v0"], "scenario.v0", dim, "velocity components (m/s)")
        _numbers(sc.get("omega0", 0.0), "scenario.omega0", 1 if planar else None, "rate (rad/s)")
        if sc.get("target_omega") is not None:
            if planar:
                raise ValueError("scenario.target_omega: a tumbling target is a spatial capture's "
                                 f"(robot is planar; got {sc['target_omega']!r})")
            _numbers(sc["target_omega"], "scenario.target_omega", 3, "rate components (rad/s, inertial)")
        if sc.get("target_dv") is not None:
            _numbers(sc["target_dv"], "scenario.target_dv", dim, "velocity components (m/s)")
        if sc.get("target_dv_time") is not None:
            _positive(sc["target_dv_time"], "scenario.target_dv_time", allow_zero=True)
            if sc.get("target_dv") is None:
                raise ValueError(f"scenario.target_dv_time: needs scenario.target_dv, the velocity change "
                                 f"({dim} components, m/s, inertial)")
    elif kind == "slew":
        for key in ("delta0_deg", "deltaf_deg"):
            _numbers(sc[key], f"scenario.{key}", 3, "Euler angles (deg: alpha, beta, gamma)")
    elif kind == "line":
        if sc.get("initial_joints_deg") is not None:
            _numbers(sc["initial_joints_deg"], "scenario.initial_joints_deg", n_joints, "joint angles (deg)")
        if sc.get("target_offset") is not None:
            _numbers(sc["target_offset"], "scenario.target_offset", 3, "coordinates (m, inertial)")
    elif kind == "joint_motion":
        for i, wp in enumerate(sc.get("waypoints_deg") or []):
            _numbers(wp, f"scenario.waypoints_deg[{i}]", n_joints, "joint angles (deg)")


def _validate_rate(cfg: Mapping[str, Any]) -> None:
    c, sc = cfg["controller"], cfg["scenario"]
    if c.get("attitude_mode", "free") not in ATTITUDE_MODES:
        raise ValueError(f"controller.attitude_mode: must be one of {', '.join(ATTITUDE_MODES)} "
                         f"(got {c.get('attitude_mode')!r})")
    _positive(c["kp"], "controller.kp", allow_zero=True)
    for key in ("dls_threshold", "min_manipulability", "damping"):
        _positive(c[key], f"controller.{key}", allow_zero=True)
    _positive(sc["duration"], "scenario.duration")
    _positive(cfg["sim"]["output_rate"], "sim.output_rate")
    if sc["kind"] == "joint_motion":
        wp, durations = sc.get("waypoints_deg"), sc.get("segment_durations")
        if not wp or len(wp) < 2 or not durations or len(durations) != len(wp) - 1:
            raise ValueError("scenario.segment_durations: need one duration per segment between "
                             "at least two scenario.waypoints_deg")
        _positive(durations, "scenario.segment_durations")
    else:
        if sc.get("initial_joints_deg") is None or sc.get("target_offset") is None:
            raise ValueError("scenario.target_offset: a line scenario needs initial_joints_deg and target_offset")
        _positive(sc["t_f"], "scenario.t_f")


def _run_rate_scenario(plant, cfg: Mapping[str, Any]) -> tuple[pd.DataFrame, dict[str, Any]]:
    """U&Y A1/A2 (joint motion) and B/C1/C2 (line) with the rate-level kinematic model."""
    c, sc = cfg["controller"], cfg["scenario"]
    s = cfg["sim"]
    t_final = float(s["t_final"] if s.get("t_final") is not None else sc["duration"])
    dt = 1.0 / float(s["output_rate"])
    info = {"status": "ok", "message": "", "saturation_counts": {}, "capture_start": {}, "replans": []}
    try:
        if sc["kind"] == "joint_motion":
            waypoints = tuple(np.radians(np.asarray(w, float)) for w in sc["waypoints_deg"])
            q0 = plant.home_configuration()
            q0[7:] = waypoints[0]
            frame, error = run_joint_motion(plant, JointMotion(waypoints, tuple(sc["segment_durations"])), q0,
                                            t_final, dt)
        else:
            task = LineTask(tuple(np.radians(np.asarray(sc["initial_joints_deg"], float))),
                            tuple(sc["target_offset"]), float(sc["t_f"]))
            settings = RMRCSettings(attitude_mode=c["attitude_mode"], position_gain=float(np.mean(c["kp"])),
                                    dls_threshold=float(c["dls_threshold"]),
                                    min_manipulability=float(c["min_manipulability"]), damping=float(c["damping"]))
            frame, error = run_line(plant, task, settings, t_final, dt)
    except FreeFloatingError as exc:
        frame, error = pd.DataFrame(), exc
    if error is not None:
        info.update(status="failed", message=str(error))
    return frame, info


def run_maneuver(cfg: Mapping[str, Any], robot_source: str = "<config>",
                 fmu_path=None) -> tuple[pd.DataFrame, dict[str, Any]]:
    """Run the configured scenario; returns (samples, info with status/message/saturation).

    With ``sim.plant: fmu`` the closed loop steps the plant FMU at ``fmu_path`` through FMPy
    instead of :meth:`Robot.integrate` (same generated model, same integrator)."""
    plant = load_robot(cfg["robot"], source=robot_source)
    validate_settings(cfg, plant.nv, plant.description.n_joints, plant.planar)
    if cfg["scenario"]["robot"] != plant.name:
        raise ValueError(f"scenario.robot: scenario {cfg['scenario']['name']!r} needs robot "
                         f"{cfg['scenario']['robot']!r}, got robot {plant.name!r}")
    if cfg["controller"]["name"] in RATE_CONTROLLERS:
        if cfg["sim"]["plant"] == "fmu":
            raise ValueError("sim.plant: fmu steps the dynamic plant; the rate controllers use the kinematic "
                             "model (use sim.plant=native)")
        frame, info = _run_rate_scenario(plant, cfg)
        return frame, _with_task_outcome(info, frame, cfg, plant)
    level = float(cfg["uncertainty"]["level"])
    if level == 0.0:
        model = plant
    else:
        model = plant.with_mass_properties(
            perturbed_description(plant.description, level, int(cfg["uncertainty"]["seed"]),
                                  str(cfg["uncertainty"].get("bodies", "all"))))
    _, gains = controller_gains(cfg)
    controller = CONTROLLERS[cfg["controller"]["name"]](model, gains["kp"], gains["kd"], gains.get("ki"))
    scenario = build_scenario(plant, cfg)
    s = cfg["sim"]
    t_final = float(s["t_final"] if s.get("t_final") is not None else cfg["scenario"]["duration"])
    fmu_plant = None
    if s["plant"] == "fmu":
        if fmu_path is None:
            raise ValueError("sim.plant: fmu needs an FMU (freeflyer run builds it; from Python pass fmu_path=)")
        from freeflyer.scenarios.fmu_plant import FMUPlant

        fmu_plant = FMUPlant(fmu_path, rtol=float(s["rtol"]), atol=1e-11)  # run_closed_loop's default atol
    try:
        result = run_closed_loop(plant, controller, scenario, t_final, 1.0 / float(s["control_rate"]),
                                 1.0 / float(s["output_rate"]), rtol=float(s["rtol"]),
                                 stepper=None if fmu_plant is None else fmu_plant.step)
    finally:
        if fmu_plant is not None:
            fmu_plant.close()
    frame = pd.DataFrame(result.columns)
    info = {"status": result.status, "message": result.message,
            "saturation_counts": result.saturation_counts,
            "capture_start": {k: float(v) for k, v in getattr(scenario, "t_switch", {}).items()},
            "replans": list(getattr(scenario, "replans", []))}
    return frame, _with_task_outcome(info, frame, cfg, plant, scenario)


# A slew ends "achieved" within 1 deg of its final attitude: the paper gives no number; 1 deg is
# far above what a tracking controller leaves (MB2 ends Fig. 2's slew at ~1e-6 rad) and far
# below the tens of degrees MB1 is off after the Euler-angle singularity, so the verdict does not
# hang on the integrator or the gains.
SLEW_TOLERANCE_RAD = float(np.radians(1.0))


def task_tolerances(cfg: Mapping[str, Any], plant, capture_arms=CaptureSettings.capture_arms) -> dict[str, float]:
    """Final-error limits of the scenario's task: column of the results -> limit (m or rad).

    capture (P&M §IV) and line (U&Y B, C1, C2): each capturing end effector's final
    ``ee_pos_err_<ee>`` at most ``planner.grasp_half_width`` -- the grasp points lie that far
    either side of the target, so a hand farther than that from its point is not at its side of
    the target and has not grasped it. slew (P&M Fig. 2): final ``sc_att_err`` at most
    ``SLEW_TOLERANCE_RAD``. joint_motion (U&Y A1, A2) prescribes the joints and has no task-space goal.
    """
    kind = cfg["scenario"]["kind"]
    half_width = float(cfg["planner"]["grasp_half_width"])
    if kind == "capture":
        ees = [a.end_effector for a in plant.description.appendages if a.name in capture_arms]
        return {f"ee_pos_err_{ee}": half_width for ee in ees}
    if kind == "line":
        return {f"ee_pos_err_{plant.description.appendages[0].end_effector}": half_width}
    if kind == "slew":
        return {"sc_att_err": SLEW_TOLERANCE_RAD}
    return {}


# The scenario kinds whose task ends at scenario.t_f (the capture's arrival at the grasp points,
# the end of the line, the final attitude of the slew); joint_motion prescribes joints only.
TASK_KINDS = ("capture", "line", "slew")


def unfinished_task(cfg: Mapping[str, Any], frame: pd.DataFrame, info: Mapping[str, Any]) -> str | None:
    """Why a run of a task scenario did not finish its task, or None.

    The run's last sample must reach ``scenario.t_f`` (within half an output interval, the
    sampling's resolution), and a capture must have entered its capture phase (an arm's
    ``capture_start``) by its end; ``sim.t_final=2`` on pm_capture ends in the chase."""
    sc = cfg["scenario"]
    if sc.get("kind") not in TASK_KINDS or frame.empty or "t" not in frame:
        return None
    t_end = float(frame["t"].iloc[-1])
    t_f = float(sc["t_f"])
    half_sample = 0.5 / float(cfg["sim"]["output_rate"])
    if sc["kind"] == "capture":
        started = [t for t in (info.get("capture_start") or {}).values() if t <= t_end + half_sample]
        if not started:
            first = min((info.get("capture_start") or {}).values(), default=None)
            when = f"at t = {first:.3f} s" if first is not None else "never (no arm reaches its grasp point)"
            return (f"task not started: the run ended at t = {t_end:.3f} s in the chase; the capture phase "
                    f"starts {when} (sim.t_final too short?)")
    if t_end < t_f - half_sample:
        return (f"task not finished: the run ended at t = {t_end:.3f} s, before the {sc['kind']} ends at "
                f"scenario.t_f = {t_f:g} s (sim.t_final too short?)")
    return None


def _with_task_outcome(info: dict[str, Any], frame: pd.DataFrame, cfg: Mapping[str, Any], plant,
                       scenario=None) -> dict[str, Any]:
    """Status ``missed`` (with the final errors in the message) for an ``ok`` run whose final
    task errors exceed :func:`task_tolerances`, or -- capture, line, slew -- that ended before
    its task did (:func:`unfinished_task`): a capture that never happened is not a success."""
    if info["status"] != "ok" or frame.empty:
        return info
    unfinished = unfinished_task(cfg, frame, info)
    if unfinished:
        return {**info, "status": "missed", "message": unfinished}
    misses = []
    settings = getattr(scenario, "s", None)
    arms = getattr(settings, "capture_arms", CaptureSettings.capture_arms)
    for column, limit in task_tolerances(cfg, plant, arms).items():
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


def build_scenario(plant, cfg: Mapping[str, Any]):
    """The scenario object for ``cfg["scenario"]`` (kind capture or slew)."""
    sc, p = cfg["scenario"], cfg["planner"]
    if sc["kind"] == "slew":
        return AttitudeSlewScenario(plant, SlewSettings(delta0_deg=tuple(sc["delta0_deg"]),
                                                        deltaf_deg=tuple(sc["deltaf_deg"]), t_f=float(sc["t_f"]),
                                                        arms=tuple(sc.get("arms") or ()),
                                                        pointing=tuple(sc.get("pointing") or ())))
    if not plant.planar:
        settings = SpatialCaptureSettings(
            x_obj0_B=tuple(sc["x_obj0"]), v_obj0_B=tuple(sc["v_obj0"]), v0_B=tuple(sc["v0"]),
            omega0=float(sc["omega0"]), target_omega=tuple(sc.get("target_omega") or (0.0, 0.0, 0.0)),
            t_f=float(sc["t_f"]), a1=tuple(p["a1"]), decel_ratio=float(p["decel_ratio"]),
            a1_rot=float(p["a1_rot"]), decel_ratio_rot=float(p["decel_ratio_rot"]),
            rot_time_fraction=float(p["rot_time_fraction"]), standoff=float(p["standoff"]),
            grasp_half_width=float(p["grasp_half_width"]), reach_margin=float(p["reach_margin"]))
        for key in ("x_obj0", "v_obj0", "v0"):
            if len(sc[key]) != 3:
                raise ValueError(f"scenario.{key}: a spatial capture needs 3 components (got {len(sc[key])})")
        if len(p["a1"]) != 3:
            raise ValueError(f"planner.a1: a spatial capture needs 3 components (got {len(p['a1'])})")
        try:
            return SpatialCaptureScenario(plant, settings)
        except PlanningError as exc:
            raise ValueError(f"planner: {exc}") from None
    settings = CaptureSettings(
        x_obj0_B=tuple(sc["x_obj0"]), v_obj0_B=tuple(sc["v_obj0"]), v0_B=tuple(sc["v0"]),
        omega0=float(sc["omega0"]), t_f=float(sc["t_f"]), a1=tuple(p["a1"]), decel_ratio=float(p["decel_ratio"]),
        a1_rot=float(p["a1_rot"]), decel_ratio_rot=float(p["decel_ratio_rot"]),
        rot_time_fraction=float(p["rot_time_fraction"]), standoff=float(p["standoff"]),
        grasp_half_width=float(p["grasp_half_width"]), grasp_misalignment_deg=float(p["grasp_misalignment_deg"]),
        reach_margin=float(p["reach_margin"]), replan_tolerance=float(p["replan_tolerance"]),
        target_dv_time=None if sc.get("target_dv_time") is None else float(sc["target_dv_time"]),
        target_dv=tuple(sc.get("target_dv") or (0.0, 0.0)))
    try:
        return CaptureScenario(plant, settings)
    except PlanningError as exc:
        raise ValueError(f"planner: {exc}") from None
