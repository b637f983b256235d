"""Umetani & Yoshida's simulations A1, A2, B, C1, C2 (§IV) on a spatial robot: the
rate-level kinematic model driven by joint-rate profiles or by RMRC along a line."""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import pandas as pd

from freeflyer.control.free_floating import (ATTITUDE_MODES, FreeFloatingError, RateCommand, base_rates_from_joint_rates,
                            computed_joint_torques, free_floating_velocity, integrate_rates, manipulability,
                            rmrc_joint_rates,
                            three_axis_rates, two_axis_rates)
from freeflyer.planning.chase import QuinticSegment
from freeflyer.model.rotations import np_matrix_to_euler, np_quat_to_matrix

__all__ = ["JointMotion", "LineTask", "RMRCSettings", "run_joint_motion", "run_line", "sample_times",
           "simulate_dynamic_joint_motion"]


@dataclass(frozen=True)
class JointMotion:
    """Rest-to-rest quintic segments through joint waypoints (rad) with durations (s)."""

    waypoints: tuple        # ((K,), ...) at least two
    durations: tuple        # one per segment

    @cached_property
    def segments(self) -> list:
        """The quintic segments, built once (the integrator asks for the motion at every stage)."""
        t0, out = 0.0, []
        for a, b, d in zip(self.waypoints[:-1], self.waypoints[1:], self.durations):
            z = np.zeros(len(a))
            out.append(QuinticSegment(np.asarray(a), z, z, np.asarray(b), z, z, t0, t0 + d))
            t0 += d
        return out

    def evaluate(self, t):
        """(theta, theta_dot, theta_ddot) at time t."""
        segs = self.segments
        for seg in segs:
            if t <= seg.tf:
                return seg.evaluate(t)
        return segs[-1].evaluate(t)


@dataclass(frozen=True)
class LineTask:
    """End effector along a straight line from its initial position by ``offset`` (m), on a
    rest-to-rest quintic of ``duration`` s (a bell-shaped speed, U&Y Fig. 5b)."""

    initial_joints: tuple
    offset: tuple
    duration: float


@dataclass(frozen=True)
class RMRCSettings:
    attitude_mode: str = "free"          # free (B) | 3axis (C1) | 2axis (C2)
    position_gain: float = 10.0          # 1/s, feedback on the end-effector position error
    dls_threshold: float = 0.05          # m^3: below this manipulability the DLS inverse is used
    min_manipulability: float = 1e-6     # below this the run stops: J* singular
    damping: float = 0.05                # DLS damping at zero manipulability


def sample_times(t_final: float, output_dt: float) -> np.ndarray:
    """Output times (s): every whole multiple of ``output_dt`` before ``t_final``, then ``t_final``
    itself, so a run always ends at ``t_final`` (0.29 s at 20 Hz: 0, 0.05, ..., 0.25, 0.29)."""
    n = max(int(np.ceil(t_final / output_dt - 1e-9)), 0)   # 1e-9: t_final / dt's rounding
    return np.append(np.arange(n) * output_dt, float(t_final))


def _base_columns(robot, q, v, q0):
    R = np_quat_to_matrix(q[3:7])
    R0 = np_quat_to_matrix(q0[3:7])
    sc = robot.body_names[0]
    p0 = robot.body_poses(q)[sc][0]
    a, b, g = np_matrix_to_euler(R)
    dR = R0.T @ R
    angle = float(np.arccos(np.clip((np.trace(dR) - 1) / 2, -1.0, 1.0)))
    return {"base_x": p0[0], "base_y": p0[1], "base_z": p0[2], "base_alpha": a, "base_beta": b,
            "base_gamma": g, "base_rotation": angle}


def _row(robot, t, phase, q, v, q0, extra):
    row = {"t": float(t), "phase": phase}
    row.update({f"q_{n}": x for n, x in zip(robot.coordinate_names, q)})
    row.update({f"v_{n}": x for n, x in zip(robot.velocity_names, v)})
    # rate-level model: no actuator forces are modelled (the dynamic plant's torques: simulate_dynamic_joint_motion)
    row.update({f"u_{n}": np.nan for n in robot.actuator_names})
    p, L = robot.momentum(q, v)
    row.update({"p_x": p[0], "p_y": p[1], "p_z": p[2], "L_x": L[0], "L_y": L[1], "L_z": L[2]})
    row.update(_base_columns(robot, q, v, q0))
    row.update(extra)
    return row


def run_joint_motion(robot, motion: JointMotion, q0, t_final, output_dt, *, L0=None, P0=None, phase="joints"):
    """A1/A2: joints follow ``motion``; the base moves by momentum conservation (Eq. 19, 2).

    Returns (samples, error): error is None or the FreeFloatingError that ended the run early."""
    if robot.planar:
        raise ValueError("scenario: the free-floating scenarios need a spatial robot")

    def v_of(t, q):
        _, theta_dot, _ = motion.evaluate(t)
        omega = base_rates_from_joint_rates(robot, q, theta_dot, L0)
        return free_floating_velocity(robot, q, theta_dot, omega, P0)

    t_eval = sample_times(t_final, output_dt)
    ts, qs, error = integrate_rates(robot, np.asarray(q0, float), v_of, t_final, t_eval)
    ee = robot.end_effector_names[0]
    rows = []
    for t, q in zip(ts, qs):
        v = v_of(t, q)
        theta_des = motion.evaluate(t)[0]
        extra = {"sc_att_err": np.nan, f"ee_pos_err_{ee}": np.nan,
                 "joint_err": float(np.abs(theta_des - q[7:]).max()),
                 "gj_manipulability": manipulability(robot.generalized_jacobian(q, ee)[:3]),
                 "lc_x": 0.0, "lc_y": 0.0, "lc_z": 0.0}
        pos = robot.end_effector_poses(q)[ee][0]
        extra.update({"ee_x": pos[0], "ee_y": pos[1], "ee_z": pos[2]})
        rows.append(_row(robot, t, phase, q, v, q0, extra))
    return pd.DataFrame(rows), error


def simulate_dynamic_joint_motion(robot, motion: JointMotion, q0, t_final, t_eval, rtol=1e-12, atol=1e-14):
    """The same joint motion through the dynamic plant: joint torques from
    :func:`computed_joint_torques` (base free, no thrusters). Returns (t, q, v, tau)."""
    from scipy.integrate import solve_ivp

    K = robot.layout.n_joints
    nq = robot.nq

    def u_of(t, x):
        q, v = x[:nq], x[nq:]
        tau, _ = computed_joint_torques(robot, q, v, motion.evaluate(t)[2])
        return np.concatenate([np.zeros(robot.nu - K), tau])

    _, theta_dot0, _ = motion.evaluate(0.0)
    v0 = free_floating_velocity(robot, q0, theta_dot0, base_rates_from_joint_rates(robot, q0, theta_dot0))
    sol = solve_ivp(lambda t, x: robot.state_derivative(x, u_of(t, x)), (0.0, t_final),
                    np.concatenate([q0, v0]), method="DOP853", t_eval=t_eval, rtol=rtol, atol=atol)
    if not sol.success:
        raise FreeFloatingError(f"dynamic integration failed: {sol.message}")
    x = sol.y.T
    return sol.t, x[:, :nq], x[:, nq:], np.array([u_of(t, xi)[-K:] for t, xi in zip(sol.t, x)])


_LAWS = {"free": rmrc_joint_rates, "3axis": three_axis_rates, "2axis": two_axis_rates}


def run_line(robot, task: LineTask, settings: RMRCSettings, t_final, output_dt, *, L0=None, P0=None):
    """B / C1 / C2: the end effector follows a straight line by RMRC (Eq. 22), with the base
    free, under 3-axis (Eq. 28-31) or 2-axis attitude control.

    Returns (samples, error): error is None or the FreeFloatingError that ended the run early."""
    if settings.attitude_mode not in ATTITUDE_MODES:
        raise ValueError(f"controller.attitude_mode: must be one of {', '.join(ATTITUDE_MODES)} "
                         f"(got {settings.attitude_mode!r})")
    if robot.planar:
        raise ValueError("scenario: the free-floating scenarios need a spatial robot")
    law = _LAWS[settings.attitude_mode]
    ee = robot.end_effector_names[0]
    q0 = robot.home_configuration()
    q0[7:] = np.asarray(task.initial_joints, float)
    P_start = robot.end_effector_poses(q0)[ee][0]
    P_end = P_start + np.asarray(task.offset, float)
    _check_reach(robot, q0, P_end)
    seg = QuinticSegment(P_start, np.zeros(3), np.zeros(3), P_end, np.zeros(3), np.zeros(3), 0.0, task.duration)
    kw = dict(L0=L0, P0=P0, dls_threshold=settings.dls_threshold, min_manipulability=settings.min_manipulability,
              damping=settings.damping)

    def command(t, q) -> RateCommand:
        P_des, P_dot_des, _ = seg.evaluate(t)
        P = robot.end_effector_poses(q)[ee][0]
        return law(robot, q, ee, P_dot_des, P_des - P, settings.position_gain, t=t, **kw)

    def v_of(t, q):
        c = command(t, q)
        return free_floating_velocity(robot, q, c.theta_dot, c.omega_I, P0)

    t_eval = sample_times(t_final, output_dt)
    ts, qs, error = integrate_rates(robot, q0, v_of, t_final, t_eval)
    rows = []
    for t, q in zip(ts, qs):
        try:
            c = command(t, q)
        except FreeFloatingError:
            break
        v = free_floating_velocity(robot, q, c.theta_dot, c.omega_I, P0)
        P = robot.end_effector_poses(q)[ee][0]
        P_des = seg.evaluate(t)[0]
        extra = {f"ee_pos_err_{ee}": float(np.linalg.norm(P_des - P)), "gj_manipulability": c.manipulability,
                 "dls_active": bool(c.dls), "lc_x": c.L_c[0], "lc_y": c.L_c[1], "lc_z": c.L_c[2],
                 "ee_x": P[0], "ee_y": P[1], "ee_z": P[2], "ee_des_x": P_des[0], "ee_des_y": P_des[1],
                 "ee_des_z": P_des[2]}
        row = _row(robot, t, "line", q, v, q0, extra)
        row["sc_att_err"] = row["base_rotation"] if settings.attitude_mode == "3axis" else np.nan
        rows.append(row)
    return pd.DataFrame(rows), error


def _check_reach(robot, q0, target):
    """A target beyond the stretched arm (from joint 2, the first joint off the roll axis)
    cannot be reached whatever the base does: reject it before running."""
    app = robot.description.appendages[0]
    poses = robot.body_poses(q0)
    shoulder = poses[app.links[0].name][0]
    reach = sum(np.linalg.norm(link.r - link.l) for link in app.links)
    dist = float(np.linalg.norm(target - shoulder))
    if dist > reach:
        raise ValueError(f"scenario.target_offset: the line ends {dist:.3f} m from the shoulder, beyond the "
                         f"arm's reach of {reach:.3f} m")
