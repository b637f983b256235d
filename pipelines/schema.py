"""Structured-config schema of the ``run`` pipeline (Hydra ConfigStore)."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Optional

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING


@dataclass
class GainsConf:
    """Gains per output group (freeflyer.control.common.GAIN_GROUPS), expanded to the rows a
    scenario has on the robot; or ``rows``, one per output row (then the groups are not used)."""
    spacecraft_position: Optional[float] = None
    spacecraft_attitude: Optional[float] = None
    arms: Optional[float] = None          # a capturing / tracked arm: its hand's position, or its braked joints
    pointing: Optional[float] = None      # an antenna's held attitude (planar) / azimuth and elevation (spatial)
    braked: Optional[float] = None        # any other appendage, held at home in joint space
    rows: Optional[list[float]] = None


@dataclass
class ScenarioGainsConf:
    kp: GainsConf = field(default_factory=GainsConf)
    kd: GainsConf = field(default_factory=GainsConf)
    ki: GainsConf = field(default_factory=GainsConf)


@dataclass
class ControllerConf:
    # The controller class (freeflyer.control.protocol): the built-ins' and yours alike.
    _target_: str = MISSING
    name: str = MISSING                   # the run's controller label (record path, run table)
    kp: GainsConf = field(default_factory=GainsConf)
    kd: GainsConf = field(default_factory=GainsConf)
    ki: GainsConf = field(default_factory=GainsConf)   # all null: no integral action (the paper's PD)
    gains_by_scenario: dict[str, ScenarioGainsConf] = field(default_factory=dict)
    # rmrc only (U&Y)
    attitude_mode: str = "free"
    dls_threshold: float = 0.05
    min_manipulability: float = 1e-6
    damping: float = 0.05
    # A controller's own parameters, checked by its from_config (MB1, MB2, TJ: measurement, inertial_from_s;
    # MB1, TJ also euler_switching, euler_switch_margin_deg -- README "Options of the built-in controllers").
    params: dict[str, Any] = field(default_factory=dict)


@dataclass
class PlannerConf:
    a1: list[float] = field(default_factory=lambda: [0.2, 0.2])
    decel_ratio: float = 0.2
    a1_rot: float = 0.05
    decel_ratio_rot: float = 0.5
    rot_time_fraction: float = 0.7
    grasp_misalignment_deg: float = 0.0
    standoff: float = 1.0
    grasp_half_width: float = 0.1
    reach_margin: float = 0.95
    replan_tolerance: float = 0.02


@dataclass
class UncertaintyConf:
    level: float = 0.0
    seed: int = 0
    bodies: str = "all"          # all | spacecraft | links: which bodies' mass properties are perturbed


@dataclass
class BrakeConf:
    # capture (P&M §IV.1): what holds an arm at home until its grasp point is in reach
    kind: Optional[str] = None     # locked | pd | law (freeflyer.control.brake.BRAKE_KINDS); null: law
    bandwidth: float = 20.0        # rad/s, the brake PD's natural frequency (kp = I w^2)
    damping: float = 1.0           # -, its damping ratio (kd = 2 zeta I w)


@dataclass
class ScenarioConf:
    # The scenario kind (freeflyer.scenarios.kind.ScenarioKind): the built-ins' and yours alike.
    _target_: str = MISSING
    name: str = MISSING
    duration: float = MISSING    # s simulated (sim.t_final overrides when set)
    t_f: float = MISSING
    # capture (P&M §IV), planar and spatial
    x_obj0: Optional[list[float]] = None
    v_obj0: Optional[list[float]] = None
    v0: Optional[list[float]] = None
    omega0: float = 0.0
    target_dv_time: Optional[float] = None   # s: the target's velocity changes by target_dv (replanning test)
    target_dv: Optional[list[float]] = None  # m/s, inertial, applied at target_dv_time (planar)
    target_omega: Optional[list[float]] = None  # rad/s, the target's tumbling rate (inertial; spatial)
    # capture and slew: appendage roles; null = from the robot's structure (freeflyer.scenarios.kinds)
    arms: Optional[list[str]] = None         # capture: the two capturing arms (+x grasp first); slew: EEs tracked
    pointing: Optional[list[str]] = None     # antennas whose attitude / boresight is held inertially
    brake: BrakeConf = field(default_factory=BrakeConf)   # capture: the joint-space brake of the held arms
    # joint_motion (U&Y A1, A2)
    waypoints_deg: Optional[list[Any]] = None   # lists of joint angles (deg); Any: OmegaConf refuses ints in nested float lists; checked by the kind
    segment_durations: Optional[list[float]] = None
    # line (U&Y B, C1, C2)
    initial_joints_deg: Optional[list[float]] = None   # null: the robot's home joints
    target_offset: Optional[list[float]] = None
    # slew (P&M Fig. 2)
    delta0_deg: Optional[list[float]] = None
    deltaf_deg: Optional[list[float]] = None
    # A scenario kind of your own: its own settings, checked by its validate (the built-ins take none).
    params: dict[str, Any] = field(default_factory=dict)


@dataclass
class SimConf:
    t_final: Optional[float] = None
    control_rate: float = 100.0
    output_rate: float = 20.0
    rtol: float = 1e-10
    plant: str = "native"        # native | fmu (the plant FMU through FMPy)
    fmu: Optional[str] = None    # plant=fmu: the .fmu to step; None = build the robot's FMI 2.0 FMU (cached)


@dataclass
class ObjectiveConf:
    # run-table column the task returns (Optuna minimises it): peak_ee_err, final_ee_err,
    # peak_thrust, thrust_impulse, peak_joint_torque ... (freeflyer.results.records)
    metric: str = "peak_ee_err"


@dataclass
class RunConf:
    robot: Any = MISSING
    controller: ControllerConf = field(default_factory=ControllerConf)
    planner: PlannerConf = field(default_factory=PlannerConf)
    uncertainty: UncertaintyConf = field(default_factory=UncertaintyConf)
    scenario: ScenarioConf = field(default_factory=ScenarioConf)
    sim: SimConf = field(default_factory=SimConf)
    # How to run, not what is run: not part of the run id nor parameter columns.
    objective: ObjectiveConf = field(default_factory=ObjectiveConf)
    retry_failed: bool = False           # a sweep reruns runs recorded failed too (error/timeout always rerun)
    hparams: dict[str, Any] = field(default_factory=dict)  # free values for studies to interpolate into gains


def register() -> None:
    from freeflyer.pipelines.sweep import register_sweeper

    ConfigStore.instance().store(name="run_schema", node=RunConf)
    register_sweeper()
