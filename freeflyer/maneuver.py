"""One closed-loop maneuver from plain settings (what the ``run`` pipeline calls)."""
from __future__ import annotations

from typing import Any, Mapping

import numpy as np
import pandas as pd

from .capture import CaptureScenario, CaptureSettings
from .closed_loop import run_closed_loop
from .control_mb1 import MB1Controller
from .control_mb2 import MB2Controller
from .control_tj import TJController
from .planning import PlanningError
from .robot import load_robot
from .uncertainty import perturbed_description

__all__ = ["CONTROLLERS", "validate_settings", "run_maneuver"]

CONTROLLERS = {"mb1": MB1Controller, "mb2": MB2Controller, "tj": TJController}


def _positive(value, key, allow_zero=False):
    arr = np.atleast_1d(np.asarray(value, dtype=float))
    bad = arr < 0 if allow_zero else arr <= 0
    if not np.all(np.isfinite(arr)) or np.any(bad):
        raise ValueError(f"{key}: must be {'>= 0' if allow_zero else '> 0'} (got {value})")
    return arr


def validate_settings(cfg: Mapping[str, Any], n_outputs: int) -> None:
    """One-line ValueError naming the key for gains, planner, uncertainty and sim values."""
    c = cfg["controller"]
    if c["name"] not in CONTROLLERS:
        raise ValueError(f"controller.name: unknown controller {c['name']!r} (have {', '.join(CONTROLLERS)})")
    for key in ("kp", "kd"):
        arr = _positive(c[key], f"controller.{key}")
        if arr.size != n_outputs:
            raise ValueError(f"controller.{key}: needs {n_outputs} gains (got {arr.size})")
    if c.get("ki") is not None:
        arr = _positive(c["ki"], "controller.ki", allow_zero=True)
        if arr.size != n_outputs:
            raise ValueError(f"controller.ki: needs {n_outputs} gains (got {arr.size})")
    p = cfg["planner"]
    _positive(p["a1"], "planner.a1")
    _positive(p["a1_rot"], "planner.a1_rot")
    _positive(p["decel_ratio"], "planner.decel_ratio")
    _positive(p["decel_ratio_rot"], "planner.decel_ratio_rot")
    _positive(p["standoff"], "planner.standoff", allow_zero=True)
    if not 0 < p["rot_time_fraction"] <= 1:
        raise ValueError(f"planner.rot_time_fraction: must be in (0, 1] (got {p['rot_time_fraction']})")
    if not 0 < p["reach_margin"] <= 1:
        raise ValueError(f"planner.reach_margin: must be in (0, 1] (got {p['reach_margin']})")
    _positive(cfg["scenario"]["t_f"], "scenario.t_f")
    level = cfg["uncertainty"]["level"]
    if not 0.0 <= level < 1.0:
        raise ValueError(f"uncertainty.level: must be in [0, 1) (got {level})")
    s = cfg["sim"]
    for key in ("t_final", "control_rate", "output_rate", "rtol"):
        _positive(s[key], f"sim.{key}")
    if s["plant"] not in ("native",):
        raise ValueError(f"sim.plant: {s['plant']!r} is not available (have: native)")


def run_maneuver(cfg: Mapping[str, Any], robot_source: str = "<config>") -> tuple[pd.DataFrame, dict[str, Any]]:
    """Run the configured scenario; returns (samples, info with status/message/saturation)."""
    plant = load_robot(cfg["robot"], source=robot_source)
    if cfg["scenario"]["robot"] != plant.name:
        raise ValueError(f"scenario.robot: scenario {cfg['scenario']['name']!r} needs robot "
                         f"{cfg['scenario']['robot']!r}, got robot {plant.name!r}")
    validate_settings(cfg, plant.nv)
    level = float(cfg["uncertainty"]["level"])
    if level == 0.0:
        model = plant
    else:
        model = plant.with_mass_properties(
            perturbed_description(plant.description, level, int(cfg["uncertainty"]["seed"])))
    c = cfg["controller"]
    controller = CONTROLLERS[c["name"]](model, c["kp"], c["kd"], c.get("ki"))
    sc, p = cfg["scenario"], cfg["planner"]
    settings = CaptureSettings(
        x_obj0_B=tuple(sc["x_obj0"]), v_obj0_B=tuple(sc["v_obj0"]), v0_B=tuple(sc["v0"]),
        omega0=float(sc["omega0"]), t_f=float(sc["t_f"]), a1=tuple(p["a1"]), decel_ratio=float(p["decel_ratio"]),
        a1_rot=float(p["a1_rot"]), decel_ratio_rot=float(p["decel_ratio_rot"]),
        rot_time_fraction=float(p["rot_time_fraction"]), standoff=float(p["standoff"]),
        grasp_half_width=float(p["grasp_half_width"]), grasp_misalignment_deg=float(p["grasp_misalignment_deg"]),
        reach_margin=float(p["reach_margin"]))
    try:
        scenario = CaptureScenario(plant, settings)
    except PlanningError as exc:
        raise ValueError(f"planner: {exc}") from None
    s = cfg["sim"]
    result = run_closed_loop(plant, controller, scenario, float(s["t_final"]), 1.0 / float(s["control_rate"]),
                             1.0 / float(s["output_rate"]), rtol=float(s["rtol"]))
    frame = pd.DataFrame(result.columns)
    info = {"status": result.status, "message": result.message,
            "saturation_counts": result.saturation_counts,
            "capture_start": {k: float(v) for k, v in scenario.t_switch.items()}}
    return frame, info
