"""Chase and capture of a drifting target (P&M §IV): references for the task-space controllers.

Phases: ``chase`` -- spacecraft on the parabolic plan (Eq. 40-43), arms braked at
home in joint space, antenna at constant inertial attitude; ``capture`` -- an arm
whose grasp point (at t_f) has entered its fixed-base reachable workspace follows
a quintic task-space trajectory to it, arriving at t_f with the target's velocity.

Choices the paper leaves open (each a parameter of :class:`CaptureSettings`):
the grasp points lie ``grasp_half_width`` either side of the target along the
spacecraft x axis at the final attitude (arm 1 on +x, arm 2 on -x); the final
attitude puts the spacecraft's symmetry axis (body +y, between the two arms)
along the target's direction of motion, plus ``grasp_misalignment_deg``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from freeflyer.control.common import OutputSelection, Reference, wrap_angle
from freeflyer.planning.chase import PlanningError, QuinticSegment, first_time_in_reach, plan_chase

__all__ = ["CaptureSettings", "CaptureScenario", "SpatialCaptureSettings", "SpatialCaptureScenario", "carried_point"]


@dataclass(frozen=True)
class CaptureSettings:
    """P&M §IV.2 values by default; units SI, angles in rad unless ``_deg``."""

    x_obj0_B: tuple = (3.0, 4.0)           # m, target relative to the spacecraft, initial spacecraft frame
    v_obj0_B: tuple = (0.05, 0.1)          # m/s, target velocity relative to the spacecraft
    v0_B: tuple = (0.01, 0.01)             # m/s, spacecraft initial velocity, spacecraft frame
    omega0: float = 0.001                  # rad/s, spacecraft initial rate
    t_f: float = 15.0                      # s, final time of the linear motion
    a1: tuple = (0.2, 0.2)                 # m/s^2
    decel_ratio: float = 0.2               # a2 / a1
    a1_rot: float = 0.05                   # rad/s^2
    decel_ratio_rot: float = 0.5           # a2 / a1, rotation
    rot_time_fraction: float = 0.7         # rotation ends at 0.7 t_f
    standoff: float = 1.0                  # m, |^0r| of Eq. (40): spacecraft CM to target at t_f (our choice)
    grasp_half_width: float = 0.1          # m, grasp points either side of the target (our choice)
    grasp_misalignment_deg: float = 0.0    # deg, Fig. 5(b) uses 5
    reach_margin: float = 0.95             # fraction of the arm length counted as reachable
    capture_arms: tuple = ("arm1", "arm2")  # +x grasp point first (freeflyer.scenarios.kinds.capture_roles)
    pointing: tuple = ("antenna",)         # 1-joint appendages holding their inertial attitude; others braked
    replan_tolerance: float = 0.02         # m, measured target off its predicted path -> replan (§IV.1)
    target_dv_time: float | None = None    # s, the target's velocity changes by target_dv then (a test of replanning)
    target_dv: tuple = (0.0, 0.0)          # m/s, inertial
    brake: str = "law"                     # what holds a joint at home (freeflyer.control.brake.BRAKE_KINDS)
    brake_bandwidth: float = 20.0          # rad/s, the brake PD's natural frequency
    brake_damping: float = 1.0             # -, the brake PD's damping ratio
    control_dt: float = 0.0                # s, the zero-order hold: the spacecraft's feedforward acceleration is
                                           # the plan's mean over the next period (0: its value at t)


def _output_groups(robot, arms, pointing, pointing_rows: int) -> tuple[str, ...]:
    """Row groups: spacecraft position and attitude, then per appendage (description order) its
    joints' count of ``arms`` rows (the hand's position plus a braked wrist, or its braked joints),
    ``pointing_rows`` ``pointing`` rows, or its joints' count of ``braked`` rows."""
    nt, nr = robot.layout.n_trans, robot.layout.n_rot
    out = ["spacecraft_position"] * nt + ["spacecraft_attitude"] * nr
    for app in robot.description.appendages:
        if app.name in pointing:
            out += ["pointing"] * pointing_rows
        else:
            out += ["arms" if app.name in arms else "braked"] * len(app.links)
    return tuple(out)


def _rot2(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s], [s, c]])


def _cross(w, r):
    """``w x r``: planar (``w`` a scalar rate about the normal, ``r`` (2,)) or spatial (both (3,))."""
    if np.ndim(w) == 0:
        return float(w) * np.array([-r[1], r[0]])
    return np.cross(w, r)


def carried_point(pos, vel, acc, R, omega, alpha, r_B):
    """Position, velocity, acceleration (inertial) of a point fixed at ``r_B`` (body frame) on a body
    whose CM moves at ``pos, vel, acc`` with attitude ``R``, inertial rate ``omega`` and angular
    acceleration ``alpha``: ``p + R r_B``, ``v + omega x r``, ``a + alpha x r + omega x (omega x r)``
    (``r = R r_B``). Planar: (2,) vectors, ``R`` (2, 2), scalar rates; spatial: (3,), (3, 3), (3,).
    Where a braked end effector's home posture puts it on the spacecraft's *desired* motion: the
    desired position of a braked hand (P&M Fig. 7a's chase) and the start of its capture quintic
    (position, velocity and acceleration continuous, §IV.1)."""
    r = np.asarray(R) @ np.asarray(r_B, float)
    wr = _cross(omega, r)
    return pos + r, vel + wr, acc + _cross(alpha, r) + _cross(omega, wr)


class CaptureScenario:
    """References for a planar chase-and-capture run; one instance per run (it keeps the
    quintic segments planned online when an arm switches to task space)."""

    def __init__(self, plant, settings: CaptureSettings):
        if not plant.planar:
            raise ValueError("scenario: the chase-and-capture scenario needs a planar robot")
        self.robot = plant
        self.s = settings
        d = plant.description
        for name in (*settings.capture_arms, *settings.pointing):
            if name not in [a.name for a in d.appendages]:
                raise ValueError(f"scenario.arms: unknown appendage {name!r}")
        self.q0, self.v0 = self._initial_state()
        self.x0_I = plant.body_poses(self.q0)[plant.body_names[0]][0][:2]
        T00 = _rot2(self.q0[2])
        x_obj0 = np.asarray(settings.x_obj0_B, float)
        v_rel = np.asarray(settings.v_obj0_B, float)
        v0_B = np.asarray(settings.v0_B, float)
        # Eq. (40) adds v_0 to the measured relative velocity: the target's inertial velocity.
        self.v_obj_I = T00 @ (v_rel + v0_B)
        self.x_obj_I0 = self.x0_I + T00 @ x_obj0
        y0 = plant.task_rows_euler(self.q0)
        self.pointing_angle = {a: float(y0[plant.task_row_index[f"{a}_attitude"][0]]) for a in settings.pointing}
        self.segments: dict[str, QuinticSegment] = {}
        self._ee_index = {arm: plant.task_row_index[f"{next(a for a in d.appendages if a.name == arm).end_effector}_position"]
                          for arm in settings.capture_arms}
        self.replans: list[float] = []
        self.brake = (settings.brake, settings.brake_bandwidth, settings.brake_damping)
        # each end effector's home position relative to the spacecraft CM, spacecraft frame: where the
        # home posture puts it on the spacecraft's desired pose (the chase's desired position, Fig. 7a)
        self._ee_home_B = {app.name: self._offset_B(self.q0, app) for app in d.appendages}
        # fixed for the run: what reference() and sample() would otherwise derive at every step
        self._appendage_joints = tuple((a.name, plant.appendage_joint_indices(a.name)) for a in d.appendages)
        self._joint_names = plant.joint_names
        self._home = plant.home_configuration()
        self._home_joints = self.q0[3:].copy()
        self._selections: dict[tuple[bool, ...], OutputSelection] = {}
        self._plan(0.0, self.x0_I, self.q0[2], v0_B, settings.omega0, x_obj0, v_rel)

    def _plan(self, t_now, x_sc_I, theta, v_sc_B, omega, x_obj_B, v_obj_rel_B):
        """Chase plan from the current spacecraft state and the target as the camera sees it
        (relative position and velocity in the current spacecraft frame), Eq. (40)-(43)."""
        s = self.s
        T = _rot2(theta)
        v_obj_I = T @ (v_obj_rel_B + v_sc_B)
        x_obj_I = x_sc_I + T @ x_obj_B
        heading = float(np.arctan2(v_obj_I[1], v_obj_I[0]))
        # symmetric grasp: the symmetry axis (body +y, between the arms) along the target motion
        self.theta_f = heading - np.pi / 2 + np.radians(s.grasp_misalignment_deg)
        a1 = np.asarray(s.a1, float)
        remaining = s.t_f - t_now
        rot_remaining = max(s.rot_time_fraction * s.t_f - t_now, 0.5 * remaining)
        self.plan_t0 = t_now
        self.predicted = (t_now, x_obj_I, v_obj_I)
        def chase(decel_ratio, decel_ratio_rot):
            return plan_chase(x_sc_I, theta, v_sc_B, x_obj_B, v_obj_rel_B, remaining, a1, decel_ratio * a1,
                              s.standoff, theta_f=theta + float(wrap_angle(self.theta_f - theta)), a1_rot=s.a1_rot,
                              a2_rot=decel_ratio_rot * s.a1_rot, omega0=omega, omega_f=0.0,
                              tf_rot=rot_remaining)

        try:
            self.plan = chase(s.decel_ratio, s.decel_ratio_rot)
        except PlanningError:
            if t_now == 0.0:
                raise
            # A replan from mid-course may need to brake harder than the gentle a2 chosen for the
            # grasp; a1 is the thrusters' capability, so allow a2 up to a1 before giving up.
            self.plan = chase(1.0, 1.0)
        self.grasp_tf = {}
        self.t_switch = {}
        ex = _rot2(self.theta_f) @ np.array([1.0, 0.0])
        p_obj_tf = x_obj_I + v_obj_I * remaining
        t_grid = np.linspace(t_now, s.t_f, 1501)
        for sign, arm in zip((1.0, -1.0), s.capture_arms):
            app = next(a for a in self.robot.description.appendages if a.name == arm)
            self.grasp_tf[arm] = p_obj_tf + sign * s.grasp_half_width * ex
            reach = s.reach_margin * sum(np.linalg.norm(link.r - link.l) for link in app.links)
            shoulder_B = app.r0[:2]

            def shoulder(t, shoulder_B=shoulder_B):
                pos, _, _ = self.plan.evaluate(t - t_now)
                return pos + _rot2(self.plan.evaluate_rotation(t - t_now)[0]) @ shoulder_B

            grasp = self.grasp_tf[arm]
            try:
                self.t_switch[arm] = first_time_in_reach(shoulder, lambda t, g=grasp: g, 0.0, reach, t_grid)
            except PlanningError as exc:
                raise PlanningError(f"{arm} can never reach its grasp point: {exc}") from None

    def _offset_B(self, q, app):
        """(2,) m: ``app``'s end effector relative to the spacecraft CM, spacecraft frame, at ``q``."""
        r = self.robot
        p_ee = r.task_rows_euler(q)[r.task_row_index[f"{app.end_effector}_position"]]
        return _rot2(q[2]).T @ (p_ee - r.body_poses(q)[r.body_names[0]][0][:2])

    def home_point(self, arm, t):
        """Position, velocity, acceleration (each (2,), inertial) of ``arm``'s end effector in its home
        posture on the spacecraft's *desired* motion: ``x0_des + T0(theta_des) r_B`` and its derivatives
        (``r_B`` its home offset in the spacecraft frame). The desired position of a braked end effector,
        and where its capture quintic starts (position, velocity and acceleration continuous, §IV.1)."""
        pos, vel, acc = self.plan.evaluate(t - self.plan_t0)
        th, w, a = self.plan.evaluate_rotation(t - self.plan_t0)
        return carried_point(pos, vel, acc, _rot2(th), w, a, self._ee_home_B[arm])

    def _maybe_replan(self, t, q, v):
        """Replan the chase when the measured target leaves its predicted path by more than
        ``replan_tolerance`` (only during the chase: once an arm reaches, the plan stands)."""
        t0, x0, v0 = self.predicted
        measured = self.target_position(t)
        if np.linalg.norm(measured - (x0 + v0 * (t - t0))) <= self.s.replan_tolerance or self.segments:
            return
        r = self.robot
        x_sc = r.body_poses(q)[r.body_names[0]][0][:2]
        v_sc = (r.task_jacobian_velocity(q) @ v)[r.task_row_index["spacecraft_position"]]
        T = _rot2(q[2])
        self._plan(t, x_sc, q[2], T.T @ v_sc, v[2], T.T @ (measured - x_sc), T.T @ (self.target_velocity(t) - v_sc))
        self.replans.append(float(t))

    # ------------------------------------------------------------------ setup
    def _initial_state(self):
        """q(0) of §IV.2 and the spacecraft's initial velocities (spacecraft frame), joints at rest."""
        r = self.robot
        q0 = r.home_configuration()
        w = np.zeros(r.nv - 2)
        w[0] = self.s.omega0
        J = r.task_jacobian_velocity(q0)[r.task_row_index["spacecraft_position"]]
        v_sc_I = _rot2(q0[2]) @ np.asarray(self.s.v0_B, float)
        v0 = np.concatenate([v_sc_I - J[:, 2:] @ w, w])
        return q0, v0

    def initial_state(self):
        return self.q0.copy(), self.v0.copy()

    def target_position(self, t):
        """The target's true inertial position (what the camera measures, relative to the spacecraft)."""
        p = self.x_obj_I0 + self.v_obj_I * t
        if self.s.target_dv_time is not None and t > self.s.target_dv_time:
            p = p + np.asarray(self.s.target_dv, float) * (t - self.s.target_dv_time)
        return p

    def target_velocity(self, t):
        v = self.v_obj_I.copy()
        if self.s.target_dv_time is not None and t > self.s.target_dv_time:
            v = v + np.asarray(self.s.target_dv, float)
        return v

    # --------------------------------------------------------------- reference
    def phase_of(self, t) -> str:
        return "capture" if any(t >= ts for ts in self.t_switch.values()) else "chase"

    def reference(self, t, q, v):
        self._maybe_replan(t, q, v)
        pos, vel, acc = self.plan.evaluate(t - self.plan_t0)
        th, w, a = self.plan.evaluate_rotation(t - self.plan_t0)
        dt = self.s.control_dt
        if dt > 0:
            # the parabolic profiles' acceleration steps (Eq. 42) fall inside a hold period: its mean over
            # the period, (v(t + dt) - v(t)) / dt, is the constant acceleration that ends the period at the
            # planned velocity -- the value at t would leave a velocity error a * (step's share of dt)
            acc = (self.plan.evaluate(t + dt - self.plan_t0)[1] - vel) / dt
            a = (self.plan.evaluate_rotation(t + dt - self.plan_t0)[1] - w) / dt
        y, yd, ydd = list(pos), list(vel), list(acc)
        y.append(th); yd.append(w); ydd.append(a)
        active = tuple(t >= self.t_switch[name] for name in self.s.capture_arms)
        sel = self._selections.get(active)
        if sel is None:
            sel = self._selections[active] = self._selection(active)
        for name, joints in self._appendage_joints:  # description order: the rows of output_groups
            if name in self.s.pointing:
                y.append(self.pointing_angle[name]); yd.append(0.0); ydd.append(0.0)
                continue
            if name in self.s.capture_arms and t >= self.t_switch[name]:
                p, pv, pa = self._segment(name, t, q, v).evaluate(t)
                y += list(p); yd += list(pv); ydd += list(pa)
                joints = joints[2:]  # a wrist beyond the two joints that place the hand: held at home
            for j in joints:
                y.append(self._home_joints[j]); yd.append(0.0); ydd.append(0.0)
        return sel, Reference(np.array(y), np.array(yd), np.array(ydd)), self.phase_of(t)

    def _selection(self, active: tuple[bool, ...]) -> OutputSelection:
        """The rows :meth:`reference` tracks while the capture arms flagged in ``active`` (one
        flag per ``capture_arms``) are in their capture phase: x0, y0, theta0, then per appendage
        (description order) its attitude row (pointing), its hand's position rows and a braked
        wrist (capturing), or its joints (braked). One selection per combination, reused."""
        r = self.robot
        idx = r.task_row_index
        in_capture = dict(zip(self.s.capture_arms, active))
        rows, angular, labels = [], [], []
        for k in range(2):
            rows.append(("task", idx["spacecraft_position"][k])); angular.append(False); labels.append("xy"[k] + "0")
        rows.append(("task", idx["spacecraft_attitude"][0])); angular.append(True); labels.append("theta0")
        for name, joints in self._appendage_joints:
            if name in self.s.pointing:
                rows.append(("task", idx[f"{name}_attitude"][0])); angular.append(True); labels.append(f"{name}_attitude")
                continue
            if in_capture.get(name, False):
                for k, row in enumerate(self._ee_index[name]):
                    rows.append(("task", row)); angular.append(False); labels.append(f"{name}_{'xy'[k]}")
                joints = joints[2:]
            for j in joints:
                rows.append(("joint", j)); angular.append(True); labels.append(self._joint_names[j])
        return OutputSelection(tuple(rows), tuple(angular), tuple(labels))

    @property
    def output_groups(self) -> tuple[str, ...]:
        """The group of each output row of :meth:`reference` (x0, y0, theta0, then each appendage
        in description order), for gains given per group (:func:`freeflyer.control.common.expand_gains`)."""
        return _output_groups(self.robot, self.s.capture_arms, self.s.pointing, 1)

    def _segment(self, arm, t, q, v):
        seg = self.segments.get(arm)
        if seg is None:
            # from the desired state the home posture had at the switch: the desired end-effector
            # motion is continuous in position, velocity and acceleration (§IV.1); the actual hand's
            # offset from it (the brake's deflection, the spacecraft's error) is the error the
            # task-space law takes over -- the paper's "transition to the task-space control phase"
            p0, v0, a0 = self.home_point(arm, t)
            t_end = max(self.s.t_f, t + 1e-3)
            v_obj = self.predicted[2]
            seg = QuinticSegment(p0, v0, a0, self.grasp_tf[arm] + v_obj * (t_end - self.s.t_f),
                                 v_obj, np.zeros(2), t, t_end)
            self.segments[arm] = seg
        return seg

    # ----------------------------------------------------------------- samples
    def sample(self, t, q, v, plant):
        """Error columns: ``ee_pos_err_<ee>`` (|desired - actual|, m) and ``sc_att_err`` (rad)."""
        r = plant
        y = r.task_rows_euler(q)
        out = {}
        th_des, _, _ = self.plan.evaluate_rotation(t - self.plan_t0)
        out["sc_att_err"] = float(abs(wrap_angle(th_des - q[2])))
        d = r.description
        for app in d.appendages:
            rows = r.task_row_index[f"{app.end_effector}_position"]
            actual = y[rows]
            if app.name in self.segments:
                desired = self.segments[app.name].evaluate(t)[0]
            elif app.name in self.s.pointing:
                # the antenna at its held inertial attitude on the spacecraft's desired pose
                q_des = self.q0.copy()
                q_des[2] = th_des
                joint = 3 + r.appendage_joint_indices(app.name)[-1]
                q_des[joint] += wrap_angle(self.pointing_angle[app.name]
                                           - r.task_rows_euler(q_des)[r.task_row_index[f"{app.name}_attitude"][0]])
                pos, _, _ = self.plan.evaluate(t - self.plan_t0)
                desired = pos + _rot2(th_des) @ self._offset_B(q_des, app)
            else:   # held at home: the home posture on the spacecraft's desired pose (P&M Fig. 7a's chase)
                desired = self.home_point(app.name, t)[0]
            out[f"ee_pos_err_{app.end_effector}"] = float(np.linalg.norm(desired - actual))
        p_obj = self.target_position(t)
        out["target_x"], out["target_y"] = float(p_obj[0]), float(p_obj[1])
        return out


# ----------------------------------------------------------------------------- spatial
@dataclass(frozen=True)
class SpatialCaptureSettings:
    """pm_spatial_capture: P&M §IV in three dimensions (values of conf/scenario/pm_spatial_capture.yaml).

    The paper's chase-and-capture is planar; each spatial value not in it is ours, stated in the
    scenario YAML. Units SI, angles in rad unless ``_deg``.
    """

    x_obj0_B: tuple = (3.0, 4.0, 0.5)      # m, target relative to the spacecraft, initial spacecraft frame
    v_obj0_B: tuple = (0.05, 0.1, 0.02)    # m/s, target velocity relative to the spacecraft
    v0_B: tuple = (0.01, 0.01, 0.0)        # m/s, spacecraft initial velocity, spacecraft frame
    omega0: float = 0.001                  # rad/s, spacecraft initial rate about its z axis
    target_omega: tuple = (0.01, 0.0, 0.02)  # rad/s, the target's (constant) tumbling rate, inertial
    t_f: float = 15.0
    a1: tuple = (0.2, 0.2, 0.2)            # m/s^2 per axis of the initial spacecraft frame
    decel_ratio: float = 0.2
    a1_rot: float = 0.05
    decel_ratio_rot: float = 0.5
    rot_time_fraction: float = 0.7
    standoff: float = 1.0
    grasp_half_width: float = 0.1          # m, grasp points either side of the target centre, target-fixed
    reach_margin: float = 0.95
    capture_arms: tuple = ("arm1", "arm2")  # +x grasp point first (freeflyer.scenarios.kinds.capture_roles)
    pointing: tuple = ("antenna",)         # 2-joint appendages holding their boresight inertially; others braked
    hand_orientation: bool = False         # True: each hand's orientation is an output too (arms of >= 6 joints)
    grasp_rpy_deg: tuple = (0.0, 0.0, 0.0)  # deg, the grasp frame from the hand's home frame (roll, pitch, yaw)
    brake: str = "law"                     # what holds a joint at home (freeflyer.control.brake.BRAKE_KINDS)
    brake_bandwidth: float = 20.0          # rad/s, the brake PD's natural frequency
    brake_damping: float = 1.0             # -, the brake PD's damping ratio


def _S0_and_rate(delta, delta_dot):
    """S0(delta) of P&M Eq. (15) (``omega_B = S0 delta_dot``, convention of
    :mod:`freeflyer.model.rotations`) and its time derivative along ``delta_dot``; both (3, 3)."""
    a, b = delta[0], delta[1]
    da, db = delta_dot[0], delta_dot[1]
    sa, ca_, sb, cb = np.sin(a), np.cos(a), np.sin(b), np.cos(b)
    S = np.array([[1.0, 0.0, -sb], [0.0, ca_, sa * cb], [0.0, -sa, ca_ * cb]])
    S_dot = np.array([[0.0, 0.0, -cb * db], [0.0, -sa * da, ca_ * cb * da - sa * sb * db],
                      [0.0, -ca_ * da, -sa * cb * da - ca_ * sb * db]])
    return S, S_dot


def euler_motion(R, omega_B, omega_dot_B, delta_ref):
    """Euler angles (nearest ``delta_ref``), rates and accelerations of a frame moving with body
    rate ``omega_B`` and body acceleration ``omega_dot_B`` (3,) at attitude ``R`` (3, 3):
    ``delta_dot = S0^-1 omega_B``, ``delta_ddot = S0^-1 (omega_dot_B - S0_dot delta_dot)`` (Eq. 15)."""
    from freeflyer.model.rotations import np_matrix_to_euler_near

    delta = np_matrix_to_euler_near(R, delta_ref)
    S, _ = _S0_and_rate(delta, np.zeros(3))
    dd = np.linalg.solve(S, omega_B)
    _, S_dot = _S0_and_rate(delta, dd)
    return delta, dd, np.linalg.solve(S, omega_dot_B - S_dot @ dd)


def body_motion(delta, delta_dot, delta_ddot):
    """The inverse of :func:`euler_motion`: (quaternion (x, y, z, w), omega_B, omega_dot_B) of the
    frame at Euler angles ``delta`` moving at ``delta_dot``, ``delta_ddot`` (Eq. 15 and its derivative)."""
    from freeflyer.model.rotations import np_euler_to_matrix, np_matrix_to_quat

    S, S_dot = _S0_and_rate(delta, delta_dot)
    return np_matrix_to_quat(np_euler_to_matrix(delta)), S @ delta_dot, S @ delta_ddot + S_dot @ delta_dot


def rotation_angle(R_des, R) -> float:
    """Angle (rad) of the rotation between two frames (3, 3): the orientation error. From the
    relative rotation's sine and cosine (atan2), so it keeps full precision at small angles where
    arccos of the trace bottoms out near 1e-8 rad."""
    E = R_des.T @ R
    sin = 0.5 * np.linalg.norm([E[2, 1] - E[1, 2], E[0, 2] - E[2, 0], E[1, 0] - E[0, 1]])
    return float(np.arctan2(sin, 0.5 * (np.trace(E) - 1.0)))


def _skew(w):
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


class SpatialCaptureScenario:
    """References for a spatial chase-and-capture run (6n+6-style outputs on pm_spatial_2arm).

    Chase: the spacecraft position follows the per-axis parabolic profiles of Eq. (40)-(43) in the
    initial spacecraft frame (three axes); the attitude turns about the body z axis on its own
    parabolic profile to put the body +y axis (the arms' symmetry axis) along the target's
    horizontal direction of motion (the symmetric grasp of §IV.2, about one eigen-axis); arms braked
    at home in joint space. Capture: an arm whose grasp point at t_f has entered its fixed-base
    reachable workspace follows a quintic in task space to that point, arriving at t_f with the
    grasp point's velocity, then moves with it. The target drifts and tumbles at a constant rate,
    so the two grasp points (``grasp_half_width`` either side of its centre along its own x axis)
    rotate with it. The antenna holds its boresight inertially fixed (azimuth, elevation) throughout.

    With ``hand_orientation`` (arms of >= 6 joints: the 6n+6 outputs of Eq. 20/29) each hand's
    orientation is an output too. Its grasp frame is fixed on the target: the frame the hand would
    have at t_f at its home posture relative to the spacecraft's planned final attitude, turned by
    ``grasp_rpy_deg`` (roll, pitch, yaw about the hand's own axes), and carried with the tumble
    after that. During the capture the hand's Euler angles delta_E (Eq. 20) follow a quintic from
    their measured values and rates at the switch to the grasp frame's at t_f (its angles, rates
    and accelerations), the task-space quintic of §IV.1 on the orientation rows; after t_f they
    follow the grasp frame. MB2 gets the same motion as quaternion, body rate and acceleration.
    """

    def __init__(self, plant, settings: SpatialCaptureSettings):
        from freeflyer.model.rotations import np_matrix_to_euler, np_quat_to_matrix

        if plant.planar:
            raise ValueError("scenario: pm_spatial_capture needs a spatial robot")
        self.robot = plant
        self.s = s = settings
        d = plant.description
        names = [a.name for a in d.appendages]
        for name in (*s.capture_arms, *s.pointing):
            if name not in names:
                raise ValueError(f"scenario.capture_arms: unknown appendage {name!r} (robot has {', '.join(names)})")
        self._ee_of = dict(zip(names, plant.end_effector_names))
        self.q0, self.v0 = self._initial_state()
        self.T00 = np_quat_to_matrix(self.q0[3:7])
        self.x0_I = plant.body_poses(self.q0)[plant.body_names[0]][0]
        poses0 = plant.end_effector_poses(self.q0)
        self._ee_home_B = {a: self.T00.T @ (poses0[ee][0] - self.x0_I) for a, ee in self._ee_of.items()}
        x_obj0 = np.asarray(s.x_obj0_B, float)
        v_rel = np.asarray(s.v_obj0_B, float)
        v0_B = np.asarray(s.v0_B, float)
        self.v_obj_I = self.T00 @ (v_rel + v0_B)  # Eq. (40): the target's inertial velocity
        self.x_obj_I0 = self.x0_I + self.T00 @ x_obj0
        self.w_obj = np.asarray(s.target_omega, float)
        y0 = plant.task_rows_euler(plant.configuration_to_euler(self.q0))
        self.pointing0 = {a: y0[plant.task_row_index[f"{a}_pointing"]] for a in s.pointing}
        self._delta_prev = np_matrix_to_euler(self.T00)
        v_B = self.T00.T @ self.v_obj_I
        heading = float(np.arctan2(v_B[1], v_B[0]))
        self.rot_angle = float(wrap_angle(heading - np.pi / 2))  # about body z: body +y along the motion
        a1 = np.asarray(s.a1, float)
        self.plan = plan_chase(self.x0_I, self.T00, v0_B, x_obj0, v_rel, s.t_f, a1, s.decel_ratio * a1, s.standoff,
                               theta_f=self.rot_angle, a1_rot=s.a1_rot, a2_rot=s.decel_ratio_rot * s.a1_rot,
                               omega0=s.omega0, omega_f=0.0, tf_rot=s.rot_time_fraction * s.t_f,
                               rot_axis_B=(0.0, 0.0, 1.0))
        self.segments: dict[str, QuinticSegment] = {}
        self.t_switch, self.grasp_side = {}, {}
        t_grid = np.linspace(0.0, s.t_f, 1501)
        for sign, arm in zip((1.0, -1.0), s.capture_arms):
            app = next(a for a in d.appendages if a.name == arm)
            self.grasp_side[arm] = sign
            reach = s.reach_margin * sum(np.linalg.norm(link.r - link.l) for link in app.links)
            grasp_tf = self.grasp_point(arm, s.t_f)[0]

            def shoulder(t, r0=app.r0):
                return self.plan.evaluate(t)[0] + self.plan.attitude(t) @ r0

            try:
                self.t_switch[arm] = first_time_in_reach(shoulder, lambda t, g=grasp_tf: g, 0.0, reach, t_grid)
            except PlanningError as exc:
                raise PlanningError(f"{arm} can never reach its grasp point: {exc}") from None
        self.replans: list[float] = []
        self.brake = (s.brake, s.brake_bandwidth, s.brake_damping)   # BrakedController (scenarios.kind)
        self.orientation_segments: dict[str, QuinticSegment] = {}
        self._ee_home_R_B = {a: self.T00.T @ poses0[ee][1] for a, ee in self._ee_of.items()}
        if s.hand_orientation:
            from freeflyer.model.rotations import np_euler_to_matrix

            turn = np_euler_to_matrix(np.radians(np.asarray(s.grasp_rpy_deg, float)))
            R_tf = self.target_attitude(s.t_f).T @ self.plan.attitude(s.t_f)
            # the grasp frame in target components: home hand frame at the final attitude, turned
            self._grasp_R_T = {a: R_tf @ self._ee_home_R_B[a] @ turn for a in s.capture_arms}
            self._hand_delta_prev: dict[str, np.ndarray] = {}

    # ------------------------------------------------------------------ target
    def grasp_orientation(self, arm, t):
        """Rotation (3, 3, grasp frame to inertial), body rate and body acceleration (grasp frame)
        of ``arm``'s grasp frame: fixed on the target, which turns at the constant inertial
        ``target_omega`` (so the body-frame rate is constant and its acceleration zero)."""
        R = self.target_attitude(t) @ self._grasp_R_T[arm]
        return R, R.T @ self.w_obj, np.zeros(3)

    def _hand_reference(self, arm, t, q, v):
        """Desired Euler angles delta_E, rates, accelerations of ``arm``'s hand (Eq. 20): the
        quintic to the grasp frame (planned at the switch from the measured hand), then the grasp frame."""
        if t >= self.s.t_f:
            prev = self._hand_delta_prev.get(arm)
            R, w, w_dot = self.grasp_orientation(arm, t)
            if prev is None:   # continue the quintic's branch of the angles (principal if none was planned)
                seg = self.orientation_segments.get(arm)
                prev = seg.evaluate(self.s.t_f)[0] if seg is not None else np.zeros(3)
            out = euler_motion(R, w, w_dot, prev)
            self._hand_delta_prev[arm] = out[0]
            return out
        seg = self.orientation_segments.get(arm)
        if seg is None:
            # from the home frame's desired motion at the switch (angles, rates, accelerations
            # continuous, §IV.1, as the position's quintic); the measured hand only picks the branch
            r = self.robot
            rows = r.task_row_index[f"{self._ee_of[arm]}_orientation"]
            near = r.task_rows_euler(r.configuration_to_euler(q))[rows]
            d0, dd0, ddd0 = euler_motion(*self.home_frame(arm, t), near)
            df, ddf, dddf = euler_motion(*self.grasp_orientation(arm, self.s.t_f), d0)
            seg = QuinticSegment(d0, dd0, ddd0, df, ddf, dddf, t, max(self.s.t_f, t + 1e-3))
            self.orientation_segments[arm] = seg
        return seg.evaluate(t)

    def target_position(self, t):
        return self.x_obj_I0 + self.v_obj_I * t

    def target_velocity(self, t):
        return self.v_obj_I.copy()

    def target_attitude(self, t):
        """Target-to-inertial rotation: identity at t = 0, turning at ``target_omega``."""
        from freeflyer.model.rotations import np_rot_axis

        w = np.linalg.norm(self.w_obj)
        return np.eye(3) if w == 0 else np_rot_axis(self.w_obj / w, w * t)

    def grasp_point(self, arm, t):
        """Position, velocity, acceleration of ``arm``'s grasp point on the tumbling target."""
        r = self.target_attitude(t) @ np.array([self.grasp_side[arm] * self.s.grasp_half_width, 0.0, 0.0])
        w = self.w_obj
        return (self.target_position(t) + r, self.v_obj_I + np.cross(w, r), np.cross(w, np.cross(w, r)))

    # ------------------------------------------------------------------ setup
    def _initial_state(self):
        from freeflyer.model.rotations import np_quat_to_matrix

        r = self.robot
        q0 = r.home_configuration()
        w = np.zeros(r.nv - 3)
        w[:3] = np.array([0.0, 0.0, self.s.omega0])  # body rate omega0_B about z
        J = r.task_jacobian_velocity(q0)[r.task_row_index["spacecraft_position"]]
        v_sc_I = np_quat_to_matrix(q0[3:7]) @ np.asarray(self.s.v0_B, float)
        return q0, np.concatenate([v_sc_I - J[:, 3:] @ w, w])

    def initial_state(self):
        return self.q0.copy(), self.v0.copy()

    def phase_of(self, t) -> str:
        return "capture" if any(t >= ts for ts in self.t_switch.values()) else "chase"

    def home_point(self, arm, t):
        """Position, velocity, acceleration (each (3,), inertial) of ``arm``'s end effector in its home
        posture on the spacecraft's *desired* motion (:func:`carried_point`): a braked hand's desired
        position and where its capture quintic starts (as :meth:`CaptureScenario.home_point`)."""
        pos, vel, acc = self.plan.evaluate(t)
        _, w, a = self.plan.rotation.evaluate(t)
        R = self.plan.attitude(t)
        k = R[:, 2]          # the fixed body z axis of the planned turn, inertial
        return carried_point(pos, vel, acc, R, k * float(w), k * float(a), self._ee_home_B[arm])

    def home_frame(self, arm, t):
        """Rotation (3, 3, hand to inertial), body rate and body acceleration (hand frame, (3,) each)
        of ``arm``'s hand frame in its home posture on the spacecraft's desired attitude
        ``T0(t) R_home``: the rate ``R_home^T k theta_dot`` about the turn's fixed body axis ``k``."""
        _, w, a = self.plan.rotation.evaluate(t)
        Rh = self._ee_home_R_B[arm]
        k = Rh.T @ np.array([0.0, 0.0, 1.0])
        return self.plan.attitude(t) @ Rh, k * float(w), k * float(a)

    # --------------------------------------------------------------- reference
    def desired_attitude(self, t):
        """Euler angles (continued), their rates and accelerations, and the quaternion, body rate
        and body angular acceleration (desired frame) of the planned attitude T0(0) Rz(theta(t))."""
        from freeflyer.model.rotations import np_matrix_to_euler_near, np_matrix_to_quat

        from freeflyer.scenarios.slew import _S0

        th, w, a = self.plan.rotation.evaluate(t)
        T = self.plan.attitude(t)
        delta = np_matrix_to_euler_near(T, self._delta_prev)
        k = np.array([0.0, 0.0, 1.0])
        omega, omega_dot = k * float(w), k * float(a)   # fixed body axis: omega_dot = k theta_ddot
        S0 = _S0(delta)
        dd = np.linalg.solve(S0, omega)
        h = 1e-6
        S0_dot = (_S0(delta + h * dd) - _S0(delta - h * dd)) / (2 * h)
        ddd = np.linalg.solve(S0, omega_dot - S0_dot @ dd)
        return delta, dd, ddd, np_matrix_to_quat(T), omega, omega_dot

    def reference(self, t, q, v):
        r = self.robot
        idx = r.task_row_index
        pos, vel, acc = self.plan.evaluate(t)
        delta, dd, ddd, quat, omega, omega_dot = self.desired_attitude(t)
        self._delta_prev = delta
        rows = [("task", i) for i in idx["spacecraft_position"] + idx["spacecraft_attitude"]]
        angular = [False] * 3 + [True] * 3
        labels = ["x0", "y0", "z0", "alpha", "beta", "gamma"]
        y, yd, ydd = [pos, delta], [vel, dd], [acc, ddd]
        orientations = {}
        for app in r.description.appendages:  # description order: the rows of output_groups
            name = app.name
            if name in self.s.pointing:
                rows += [("task", i) for i in idx[f"{name}_pointing"]]
                angular += [True, True]
                labels += [f"{name}_azimuth", f"{name}_elevation"]
                y.append(self.pointing0[name]); yd.append(np.zeros(2)); ydd.append(np.zeros(2))
                continue
            joints = list(r.appendage_joint_indices(name))
            if name in self.s.capture_arms and t >= self.t_switch[name]:
                p, pv, pa = self._arm_reference(name, t, q, v)
                rows += [("task", i) for i in idx[f"{self._ee_of[name]}_position"]]
                angular += [False] * 3
                labels += [f"{name}_{c}" for c in "xyz"]
                y.append(p); yd.append(pv); ydd.append(pa)
                if self.s.hand_orientation:   # delta_E of Eq. (20) / omega_E of Eq. (29): 6 joints in task space
                    ee = self._ee_of[name]
                    d, dd_, ddd_ = self._hand_reference(name, t, q, v)
                    rows += [("task", i) for i in idx[f"{ee}_orientation"]]
                    angular += [True] * 3
                    labels += [f"{name}_{c}" for c in ("alpha", "beta", "gamma")]
                    y.append(d); yd.append(dd_); ydd.append(ddd_)
                    orientations[ee] = body_motion(d, dd_, ddd_)
                    joints = joints[6:]  # joints beyond the six that place and orient the hand: held at home
                else:
                    joints = joints[3:]  # a wrist beyond the three joints that place the hand: held at home
            if joints:
                rows += [("joint", j) for j in joints]
                angular += [True] * len(joints)
                labels += [r.joint_names[j] for j in joints]
                y.append(self.q0[7:][joints]); yd.append(np.zeros(len(joints))); ydd.append(np.zeros(len(joints)))
        ref = Reference(np.concatenate(y), np.concatenate(yd), np.concatenate(ydd), attitude=(quat, omega, omega_dot),
                        orientations=orientations or None)
        return OutputSelection(tuple(rows), tuple(angular), tuple(labels)), ref, self.phase_of(t)

    @property
    def output_groups(self) -> tuple[str, ...]:
        """The group of each output row of :meth:`reference` (as the planar capture's; a hand's
        orientation rows, in place of its wrist joints, are ``arms`` rows too)."""
        return _output_groups(self.robot, self.s.capture_arms, self.s.pointing, 2)

    def _arm_reference(self, arm, t, q, v):
        """The quintic to the grasp point (planned when the arm switches), then the grasp point itself."""
        if t >= self.s.t_f:
            return self.grasp_point(arm, t)
        seg = self.segments.get(arm)
        if seg is None:
            # from the home point's desired state at the switch, as pm_capture (CaptureScenario._segment)
            p0, v0, a0 = self.home_point(arm, t)
            pf, vf, af = self.grasp_point(arm, self.s.t_f)
            seg = QuinticSegment(p0, v0, a0, pf, vf, af, t, max(self.s.t_f, t + 1e-3))
            self.segments[arm] = seg
        return seg.evaluate(t)

    # ----------------------------------------------------------------- samples
    def sample(self, t, q, v, plant):
        """Columns as pm_capture: ``ee_pos_err_<ee>`` (m; arms: to their reference, braked arms to
        the home posture on the spacecraft's desired pose, :meth:`home_point`; the antenna tip to where its held pointing puts it), ``sc_att_err``
        (rad), ``target_x/y/z`` (m); and ``pointing_err_<antenna>`` (rad). With ``hand_orientation``
        also ``ee_att_err_<ee>`` (rad) per capturing arm: the angle between the hand's frame and its
        reference (the quintic, then the grasp frame; braked: its home frame on the spacecraft's
        desired attitude, :meth:`home_frame`)."""
        from freeflyer.model.rotations import np_euler_to_matrix, np_quat_to_matrix

        _, _, _, quat, _, _ = self.desired_attitude(t)
        R_err = np_quat_to_matrix(quat).T @ np_quat_to_matrix(q[3:7])
        out = {"sc_att_err": float(np.arccos(np.clip((np.trace(R_err) - 1) / 2, -1.0, 1.0)))}
        poses = plant.end_effector_poses(q)
        for app in plant.description.appendages:
            ee = self._ee_of[app.name]
            if app.name in self.s.capture_arms and (app.name in self.segments or t >= self.s.t_f):
                desired = (self.grasp_point(app.name, t)[0] if t >= self.s.t_f
                           else self.segments[app.name].evaluate(t)[0])
                out[f"ee_pos_err_{ee}"] = float(np.linalg.norm(desired - poses[ee][0]))
                if self.s.hand_orientation:
                    if t >= self.s.t_f:
                        R_des = self.grasp_orientation(app.name, t)[0]
                    else:
                        R_des = np_euler_to_matrix(self.orientation_segments[app.name].evaluate(t)[0])
                    out[f"ee_att_err_{ee}"] = rotation_angle(R_des, poses[ee][1])
            elif app.name in self.s.pointing:
                b = poses[ee][1][:, 0]
                az, el = self.pointing0[app.name]
                b_des = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
                ang = float(np.arccos(np.clip(b @ b_des, -1.0, 1.0)))
                out[f"pointing_err_{app.name}"] = ang
                # the dish tip's displacement about the tilt joint for that boresight error (chord)
                out[f"ee_pos_err_{ee}"] = 2.0 * float(np.linalg.norm(app.links[-1].r - app.links[-1].l)) * np.sin(0.5 * ang)
            else:  # held at home: the home posture on the spacecraft's desired pose (P&M Fig. 7a's chase)
                out[f"ee_pos_err_{ee}"] = float(np.linalg.norm(self.home_point(app.name, t)[0] - poses[ee][0]))
                if self.s.hand_orientation and app.name in self.s.capture_arms:
                    out[f"ee_att_err_{ee}"] = rotation_angle(self.home_frame(app.name, t)[0], poses[ee][1])
        p = self.target_position(t)
        out["target_x"], out["target_y"], out["target_z"] = (float(c) for c in p)
        return out
