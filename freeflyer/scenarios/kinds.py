"""The built-in scenario kinds (the ``_target_`` of ``conf/scenario/*.yaml``), each stating what it needs from a robot.

=========================  ==================================================================  ==================
``_target_``               needs                                                               controllers
=========================  ==================================================================  ==================
:class:`PlanarCapture`     planar; two arms of >= 2 joints; any other appendage held           generalized_force
                           (an antenna of 1 joint keeps its attitude, others are braked)
:class:`SpatialCapture`    spatial; two arms of >= 3 joints (joints beyond the first three     generalized_force
                           braked while the hand is positioned; with
                           ``scenario.params.hand_orientation`` arms of >= 6 joints, the
                           hand's position and orientation controlled); an antenna of 2
                           joints keeps its boresight, others are braked
:class:`AttitudeSlew`      spatial; tracked arms of 3 joints, pointing appendages of 2         generalized_force
:class:`JointMotion`       spatial; ``scenario.waypoints_deg`` gives one angle per joint       joint_rate
:class:`StraightLine`      spatial; one appendage of 3 joints (RMRC inverts the 3 x 3 ``J*``)  joint_rate
=========================  ==================================================================  ==================

Roles default from the robot's structure, never from its name: the capturing arms are the first
two appendages (description order) with enough joints, the one mounted farther along body +x
taking the +x grasp point; an appendage that is not an arm and has exactly the joints of a
pointing output (1 planar, 2 spatial) is an antenna holding its inertial attitude; any other is
braked at home in joint space. ``scenario.arms`` / ``scenario.pointing`` name them instead.
"""
from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from freeflyer.planning.chase import PlanningError
from freeflyer.scenarios.kind import ClosedLoopKind, RateKind, appendage_summary, numbers, positive

__all__ = ["PlanarCapture", "SpatialCapture", "AttitudeSlew", "JointMotion", "StraightLine", "capture_roles"]


def _names(value, key) -> tuple[str, ...] | None:
    if value is None:
        return None
    if isinstance(value, str) or not all(isinstance(v, str) for v in value):
        raise ValueError(f"{key}: must be a list of appendage names (got {value!r})")
    return tuple(value)


def _joints(app) -> int:
    return len(app.links)


def capture_roles(description, arm_joints: int, pointing_joints: int, arms=None, pointing=None):
    """(arms, pointing, braked) appendage names for a two-arm capture, or a str saying what is missing.

    Parameters
    ----------
    description : RobotDescription
    arm_joints : minimum joints of a capturing arm (2 planar, 3 spatial: the hand's position)
    pointing_joints : joints of an antenna whose attitude is held (1 planar, 2 spatial)
    arms, pointing : names given by the scenario (None: from the structure, see the module doc)
    """
    apps = {a.name: a for a in description.appendages}
    if arms is None:
        able = [a for a in description.appendages if _joints(a) >= arm_joints]
        if len(able) < 2:
            return (f"needs two arms of at least {arm_joints} joints to capture with "
                    f"({description.name} has {appendage_summary(description) or 'no appendages'})")
        # the +x grasp point goes to the arm mounted farther along body +x (arm 1 of P&M on +x)
        arms = tuple(a.name for a in sorted(able[:2], key=lambda a: -float(a.r0[0])))
    else:
        if len(arms) != 2:
            return f"scenario.arms: a capture uses two arms (got {list(arms)})"
        for name in arms:
            if name not in apps:
                return f"scenario.arms: unknown appendage {name!r} (robot {description.name} has {appendage_summary(description)})"
            if _joints(apps[name]) < arm_joints:
                return f"scenario.arms: {name} has {_joints(apps[name])} joints; a capturing arm needs at least {arm_joints}"
    rest = [a for a in description.appendages if a.name not in arms]
    if pointing is None:
        pointing = tuple(a.name for a in rest if _joints(a) == pointing_joints)
    else:
        for name in pointing:
            if name not in apps or name in arms:
                return (f"scenario.pointing: {name!r} is not an appendage other than the arms "
                        f"({description.name} has {appendage_summary(description)})")
            if _joints(apps[name]) != pointing_joints:
                return (f"scenario.pointing: {name} has {_joints(apps[name])} joints; a held antenna has "
                        f"{pointing_joints} (its {'attitude' if pointing_joints == 1 else 'azimuth and elevation'})")
    braked = tuple(a.name for a in rest if a.name not in pointing)
    return tuple(arms), tuple(pointing), braked


def _validate_planner(p: Mapping[str, Any], dim: int) -> None:
    """planner.*: the chase-and-capture planner of P&M §IV.1-2."""
    positive(p["a1"], "planner.a1")
    numbers(p["a1"], "planner.a1", dim, "accelerations (m/s^2, one per axis)")
    positive(p["grasp_half_width"], "planner.grasp_half_width")
    if not abs(float(numbers(p["grasp_misalignment_deg"], "planner.grasp_misalignment_deg")[0])) < 90.0:
        raise ValueError(f"planner.grasp_misalignment_deg: must be in (-90, 90) deg (got {p['grasp_misalignment_deg']})")
    for key in ("a1_rot", "decel_ratio", "decel_ratio_rot", "replan_tolerance"):
        positive(p[key], f"planner.{key}")
    positive(p["standoff"], "planner.standoff", allow_zero=True)
    if not 0 < p["rot_time_fraction"] <= 1:
        raise ValueError(f"planner.rot_time_fraction: must be in (0, 1] (got {p['rot_time_fraction']})")
    if not 0 < p["reach_margin"] <= 1:
        raise ValueError(f"planner.reach_margin: must be in (0, 1] (got {p['reach_margin']})")


def _validate_brake(brake) -> None:
    """scenario.brake.*: the joint-space brake of P&M §IV.1 (:data:`freeflyer.control.brake.BRAKE_KINDS`)."""
    from freeflyer.control.brake import BRAKE_KINDS

    brake = brake or {}
    kind = brake.get("kind")
    if kind is not None and kind not in BRAKE_KINDS:
        raise ValueError(f"scenario.brake.kind: must be one of {', '.join(BRAKE_KINDS)} or null (got {kind!r})")
    for key in ("bandwidth", "damping"):
        if key in brake:
            positive(brake[key], f"scenario.brake.{key}")


def _brake_settings(brake) -> dict:
    brake = brake or {}
    return {"brake": brake.get("kind") or "law", "brake_bandwidth": float(brake.get("bandwidth", 20.0)),
            "brake_damping": float(brake.get("damping", 1.0))}


class _Capture(ClosedLoopKind):
    """Chase and capture of a drifting target with two arms, P&M §IV (planar or spatial); both take
    ``scenario.brake`` (the joint-space brake of §IV.1, :data:`freeflyer.control.brake.BRAKE_KINDS`)."""

    name = "capture"
    task_ends_at_t_f = True
    task_starts_with_capture = True
    planar: bool = True

    @property
    def dim(self) -> int:
        return 2 if self.planar else 3

    def validate(self) -> None:
        sc, dim = self.settings, self.dim
        numbers(sc.get("x_obj0"), "scenario.x_obj0", dim, "coordinates (m, spacecraft frame)")
        numbers(sc.get("v_obj0"), "scenario.v_obj0", dim, "velocity components (m/s)")
        numbers(sc.get("v0"), "scenario.v0", dim, "velocity components (m/s)")
        numbers(sc.get("omega0", 0.0), "scenario.omega0", 1, "rate (rad/s)")
        positive(sc["t_f"], "scenario.t_f")
        positive(sc["duration"], "scenario.duration")
        self.arms = _names(sc.get("arms"), "scenario.arms")
        self.pointing = _names(sc.get("pointing"), "scenario.pointing")
        _validate_planner(self.cfg["planner"], dim)
        _validate_brake(sc.get("brake"))

    #: joints a capturing arm needs (the hand's position; :class:`SpatialCapture` with
    #: ``scenario.params.hand_orientation``: 6, its position and orientation)
    @property
    def arm_joints(self) -> int:
        return self.dim

    def missing(self, description) -> str | None:
        if description.planar != self.planar:
            return (f"needs a {'planar' if self.planar else 'spatial'} robot ({description.name} is "
                    f"{'planar' if description.planar else 'spatial'})")
        roles = capture_roles(description, self.arm_joints, 1 if self.planar else 2, self.arms, self.pointing)
        if isinstance(roles, str):
            return roles
        self.roles = roles
        return None

    def task_tolerances(self, plant) -> dict[str, float]:
        """Each capturing end effector's final ``ee_pos_err_<ee>`` at most ``planner.grasp_half_width``:
        the grasp points lie that far either side of the target, so a hand farther than that from
        its point is not at its side of the target and has not grasped it."""
        arms = self.roles[0]
        half_width = float(self.cfg["planner"]["grasp_half_width"])
        return {f"ee_pos_err_{a.end_effector}": half_width for a in plant.description.appendages if a.name in arms}

    def _plan(self, make, plant, settings):
        try:
            return make(plant, settings)
        except PlanningError as exc:
            raise ValueError(f"planner: {exc}") from None


class PlanarCapture(_Capture):
    """``pm_capture``: P&M §IV on a planar robot (:class:`freeflyer.scenarios.capture.CaptureScenario`)."""

    planar = True

    def validate(self) -> None:
        super().validate()
        sc = self.settings
        if sc.get("target_omega") is not None:
            raise ValueError("scenario.target_omega: a tumbling target is a spatial capture's (this capture is "
                             f"planar; got {sc['target_omega']!r}); leave it null")
        if sc.get("target_dv") is not None:
            numbers(sc["target_dv"], "scenario.target_dv", 2, "velocity components (m/s)")
        if sc.get("target_dv_time") is not None:
            positive(sc["target_dv_time"], "scenario.target_dv_time", allow_zero=True)
            if sc.get("target_dv") is None:
                raise ValueError("scenario.target_dv_time: needs scenario.target_dv, the velocity change "
                                 "(2 components, m/s, inertial)")

    def build(self, plant):
        from freeflyer.scenarios.capture import CaptureScenario, CaptureSettings

        sc, p = self.settings, self.cfg["planner"]
        self.check_robot(plant.description)
        arms, pointing, _ = self.roles
        settings = CaptureSettings(
            x_obj0_B=tuple(sc["x_obj0"]), v_obj0_B=tuple(sc["v_obj0"]), v0_B=tuple(sc["v0"]),
            omega0=float(sc["omega0"]), t_f=float(sc["t_f"]), a1=tuple(p["a1"]), decel_ratio=float(p["decel_ratio"]),
            a1_rot=float(p["a1_rot"]), decel_ratio_rot=float(p["decel_ratio_rot"]),
            rot_time_fraction=float(p["rot_time_fraction"]), standoff=float(p["standoff"]),
            grasp_half_width=float(p["grasp_half_width"]), grasp_misalignment_deg=float(p["grasp_misalignment_deg"]),
            reach_margin=float(p["reach_margin"]), replan_tolerance=float(p["replan_tolerance"]),
            target_dv_time=None if sc.get("target_dv_time") is None else float(sc["target_dv_time"]),
            target_dv=tuple(sc.get("target_dv") or (0.0, 0.0)), capture_arms=arms, pointing=pointing,
            control_dt=1.0 / float(self.cfg["sim"]["control_rate"]), **_brake_settings(sc.get("brake")))
        return self._plan(CaptureScenario, plant, settings)


class SpatialCapture(_Capture):
    """``pm_spatial_capture``: P&M §IV in three dimensions (:class:`freeflyer.scenarios.capture.SpatialCaptureScenario`)."""

    planar = False

    def validate(self) -> None:
        super().validate()
        sc = self.settings
        if sc.get("target_omega") is not None:
            numbers(sc["target_omega"], "scenario.target_omega", 3, "rate components (rad/s, inertial)")
        for key in ("target_dv", "target_dv_time"):
            if sc.get(key) is not None:
                raise ValueError(f"scenario.{key}: the spatial capture does not model a change of the target's "
                                 "velocity (pm_capture does); leave it null")
        # scenario.params (not schema keys, so no other run's config -- and run id -- changes):
        # hand_orientation (the 6n+6 outputs of Eq. 20/29) and grasp_rpy_deg
        params = dict(sc.get("params") or {})
        for key in params:
            if key not in ("hand_orientation", "grasp_rpy_deg"):
                raise ValueError(f"scenario.params.{key}: not a setting of the spatial capture (it takes "
                                 "hand_orientation, grasp_rpy_deg)")
        if params.get("hand_orientation") not in (None, True, False):
            raise ValueError("scenario.params.hand_orientation: must be true or false "
                             f"(got {params['hand_orientation']!r})")
        self.hand_orientation = bool(params.get("hand_orientation"))
        self.grasp_rpy_deg = tuple(float(a) for a in numbers(
            params.get("grasp_rpy_deg", [0.0, 0.0, 0.0]), "scenario.params.grasp_rpy_deg", 3,
            "angles (deg: roll, pitch, yaw of the grasp frame from the hand's home frame)"))
        if params.get("grasp_rpy_deg") is not None and not self.hand_orientation:
            raise ValueError("scenario.params.grasp_rpy_deg: a grasp orientation needs scenario.params."
                             f"hand_orientation: true (got {params['grasp_rpy_deg']!r} without it)")

    @property
    def arm_joints(self) -> int:
        return 6 if self.hand_orientation else 3

    def build(self, plant):
        from freeflyer.scenarios.capture import SpatialCaptureScenario, SpatialCaptureSettings

        sc, p = self.settings, self.cfg["planner"]
        self.check_robot(plant.description)
        arms, pointing, _ = self.roles
        settings = SpatialCaptureSettings(
            x_obj0_B=tuple(sc["x_obj0"]), v_obj0_B=tuple(sc["v_obj0"]), v0_B=tuple(sc["v0"]),
            omega0=float(sc["omega0"]), target_omega=tuple(sc.get("target_omega") or (0.0, 0.0, 0.0)),
            t_f=float(sc["t_f"]), a1=tuple(p["a1"]), decel_ratio=float(p["decel_ratio"]),
            a1_rot=float(p["a1_rot"]), decel_ratio_rot=float(p["decel_ratio_rot"]),
            rot_time_fraction=float(p["rot_time_fraction"]), standoff=float(p["standoff"]),
            grasp_half_width=float(p["grasp_half_width"]), reach_margin=float(p["reach_margin"]),
            capture_arms=arms, pointing=pointing, hand_orientation=self.hand_orientation,
            grasp_rpy_deg=self.grasp_rpy_deg, **_brake_settings(sc.get("brake")))
        return self._plan(SpatialCaptureScenario, plant, settings)


# A slew ends "achieved" within 1 deg of its final attitude: the paper gives no number; 1 deg is
# far above what a tracking controller leaves (MB2 ends Fig. 2's slew at ~1e-6 rad) and far
# below the tens of degrees MB1 is off after the Euler-angle singularity, so the verdict does not
# hang on the integrator or the gains.
SLEW_TOLERANCE_RAD = float(np.radians(1.0))


class AttitudeSlew(ClosedLoopKind):
    """``pm_3d_singularity``: an attitude slew through the Euler-angle singularity, P&M Fig. 2
    (:class:`freeflyer.scenarios.slew.AttitudeSlewScenario`). ``scenario.arms`` (3 joints each)
    follow their home positions round with the body, ``scenario.pointing`` (2 joints) hold their
    boresight; null: every 3-joint / 2-joint appendage; any other appendage is braked."""

    name = "slew"
    task_ends_at_t_f = True

    def validate(self) -> None:
        sc = self.settings
        for key in ("delta0_deg", "deltaf_deg"):
            numbers(sc.get(key), f"scenario.{key}", 3, "Euler angles (deg: alpha, beta, gamma)")
        positive(sc["t_f"], "scenario.t_f")
        positive(sc["duration"], "scenario.duration")
        self.arms = _names(sc.get("arms"), "scenario.arms")
        self.pointing = _names(sc.get("pointing"), "scenario.pointing")

    def missing(self, description) -> str | None:
        if description.planar:
            return f"needs a spatial robot ({description.name} is planar)"
        apps = {a.name: a for a in description.appendages}
        for key, given, joints in (("arms", self.arms, 3), ("pointing", self.pointing, 2)):
            for name in given or ():
                if name not in apps:
                    return f"scenario.{key}: unknown appendage {name!r} (robot {description.name} has {appendage_summary(description)})"
                if _joints(apps[name]) != joints:
                    return f"scenario.{key}: {name} has {_joints(apps[name])} joints; scenario.{key} take {joints}"
        self.roles = (self.arms if self.arms is not None else tuple(n for n, a in apps.items() if _joints(a) == 3),
                      self.pointing if self.pointing is not None else tuple(n for n, a in apps.items() if _joints(a) == 2))
        return None

    def build(self, plant):
        from freeflyer.scenarios.slew import AttitudeSlewScenario, SlewSettings

        sc = self.settings
        self.check_robot(plant.description)
        arms, pointing = self.roles
        return AttitudeSlewScenario(plant, SlewSettings(delta0_deg=tuple(sc["delta0_deg"]),
                                                        deltaf_deg=tuple(sc["deltaf_deg"]), t_f=float(sc["t_f"]),
                                                        arms=arms, pointing=pointing))

    def task_tolerances(self, plant) -> dict[str, float]:
        """Final ``sc_att_err`` at most :data:`SLEW_TOLERANCE_RAD`."""
        return {"sc_att_err": SLEW_TOLERANCE_RAD}


class JointMotion(RateKind):
    """``uy_deploy``, ``uy_cyclic`` (U&Y A1, A2): the joints follow rest-to-rest quintics through
    ``scenario.waypoints_deg``; the base reacts by momentum conservation. The joints are
    prescribed, so the controller is not asked for commands (any rate-level one is accepted)."""

    name = "joint_motion"

    def validate(self) -> None:
        sc = self.settings
        wp, durations = sc.get("waypoints_deg"), sc.get("segment_durations")
        if not wp or len(wp) < 2 or not durations or len(durations) != len(wp) - 1:
            raise ValueError("scenario.segment_durations: need one duration per segment between "
                             "at least two scenario.waypoints_deg")
        size = len(wp[0]) if isinstance(wp[0], (list, tuple)) else None
        for i, w in enumerate(wp):
            numbers(w, f"scenario.waypoints_deg[{i}]", size, "joint angles (deg)")
        positive(durations, "scenario.segment_durations")
        positive(sc["duration"], "scenario.duration")

    def missing(self, description) -> str | None:
        if description.planar:
            return f"needs a spatial robot ({description.name} is planar)"
        for i, w in enumerate(self.settings["waypoints_deg"]):
            if len(w) != description.n_joints:   # the waypoints are the robot's joint angles
                return (f"scenario.waypoints_deg[{i}]: needs {description.n_joints} joint angles (deg), one per "
                        f"joint of robot {description.name} ({appendage_summary(description)}) (got {len(w)}: {list(w)})")
        return None

    def simulate(self, plant, controller, t_final, output_dt):
        from freeflyer.scenarios.rate_control import JointMotion as Motion, run_joint_motion

        sc = self.settings
        waypoints = tuple(np.radians(np.asarray(w, float)) for w in sc["waypoints_deg"])
        q0 = plant.home_configuration()
        q0[7:] = waypoints[0]
        return run_joint_motion(plant, Motion(waypoints, tuple(sc["segment_durations"])), q0, t_final, output_dt)


class StraightLine(RateKind):
    """``uy_capture``, ``uy_capture_3axis``, ``uy_capture_2axis`` (U&Y B, C1, C2): the end effector
    moves ``scenario.target_offset`` (m, inertial) along a straight line in ``scenario.t_f`` s under
    the rate-level controller, from ``scenario.initial_joints_deg`` (null: the robot's home)."""

    name = "line"
    task_ends_at_t_f = True

    def validate(self) -> None:
        sc = self.settings
        if sc.get("target_offset") is None:
            raise ValueError("scenario.target_offset: a line scenario needs its end point (3 components, m, "
                             "inertial, from the initial end-effector position)")
        numbers(sc["target_offset"], "scenario.target_offset", 3, "coordinates (m, inertial)")
        if sc.get("initial_joints_deg") is not None:
            numbers(sc["initial_joints_deg"], "scenario.initial_joints_deg", None, "joint angles (deg)")
        positive(sc["t_f"], "scenario.t_f")
        positive(sc["duration"], "scenario.duration")

    def missing(self, description) -> str | None:
        if description.planar:
            return f"needs a spatial robot ({description.name} is planar)"
        if len(description.appendages) != 1 or description.n_joints != 3:
            return (f"needs one arm of 3 joints and no other appendage (RMRC inverts the 3 x 3 generalized "
                    f"Jacobian; {description.name} has {appendage_summary(description)})")
        given = self.settings.get("initial_joints_deg")
        if given is not None and len(given) != description.n_joints:
            return (f"scenario.initial_joints_deg: needs {description.n_joints} joint angles (deg) "
                    f"(got {len(given)}: {list(given)})")
        return None

    def simulate(self, plant, controller, t_final, output_dt):
        from freeflyer.scenarios.rate_control import LineTask, run_line

        sc = self.settings
        joints = (np.radians(np.asarray(sc["initial_joints_deg"], float)) if sc.get("initial_joints_deg") is not None
                  else plant.home_configuration()[7:])
        task = LineTask(tuple(joints), tuple(sc["target_offset"]), float(sc["t_f"]))
        return run_line(plant, task, controller, t_final, output_dt)

    def task_tolerances(self, plant) -> dict[str, float]:
        """The hand's final ``ee_pos_err_<ee>`` at most ``planner.grasp_half_width`` (as a capture's)."""
        return {f"ee_pos_err_{plant.description.appendages[0].end_effector}": float(self.cfg["planner"]["grasp_half_width"])}
