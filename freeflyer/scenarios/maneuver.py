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

__all__ = ["CONTROLLERS", "validate_settings", "run_maneuver"]

CONTROLLERS = {"mb1": MB1Controller, "mb2": MB2Controller, "tj": TJController}
RATE_CONTROLLERS = ("rmrc",)
SCENARIO_KINDS = {"capture": CONTROLLERS, "slew": CONTROLLERS, "joint_motion": RATE_CONTROLLERS,
                  "line": RATE_CONTROLLERS}


def _positive(value, key, allow_zero=False):
    arr = np.atleast_1d(np.asarray(value, dtype=float))
    bad = arr < 0 if allow_zero else arr <= 0
    if not np.all(np.isfinite(arr)) or np.any(bad):
        raise ValueError(f"{key}: must be {'>= 0' if allow_zero else '> 0'} (got {value})")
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


def validate_settings(cfg: Mapping[str, Any], n_outputs: int) -> None:
    """One-line ValueError naming the key for gains, planner, uncertainty and sim values."""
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
    s = cfg["sim"]
    for key in ("control_rate", "output_rate", "rtol"):
        _positive(s[key], f"sim.{key}")
    if s.get("t_final") is not None:
        _positive(s["t_final"], "sim.t_final")
    if s["plant"] not in ("native", "fmu"):
        raise ValueError(f"sim.plant: {s['plant']!r} is not available (have: native, fmu)")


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
    if cfg["scenario"]["robot"] != plant.name:
        raise ValueError(f"scenario.robot: scenario {cfg['scenario']['name']!r} needs robot "
                         f"{cfg['scenario']['robot']!r}, got robot {plant.name!r}")
    validate_settings(cfg, plant.nv)
    if cfg["controller"]["name"] in RATE_CONTROLLERS:
        if cfg["sim"]["plant"] == "fmu":
            raise ValueError("sim.plant: fmu steps the dynamic plant; the rate controllers use the kinematic "
                             "model (use sim.plant=native)")
        return _run_rate_scenario(plant, cfg)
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
            raise ValueError("sim.plant: fmu needs an FMU (python -m pipelines.run builds it; from Python pass fmu_path=)")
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
    return frame, info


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
