"""Controller cost per step as the number of DOF grows, P&M Table I (TJ 3N^2, MB1 2N^3 + 7N^2
multiplications).

Counted, not timed: the operations of one control step are read off a CasADi SX expression
graph (common subexpressions merged), two ways:

* :func:`law_operation_counts_robot` -- Table I's own accounting: the model quantities (H, C, the
  output Jacobian, its inverse and J_dot q_dot) are given ("available symbolically", §III.2),
  only the control law is counted: MB1 Eq. (23)-(24), (26) as the controller evaluates it and as
  Eq. (23) writes it; TJ Eq. (28) -- on a robot's own sparsity (what is judged, ``pm_table1_*``).
  :func:`law_operation_counts` is the same on dense N x N symbols (Table I's formulas recounted).
* :func:`step_operation_counts` -- the whole step on a given robot from its generated model
  graph (:func:`freeflyer.model.dynamics.derive_functions`): output rows, J_q_hat, H, C, the
  solve with J_q_hat, and for a spatial robot S0 (Eq. 15, 19).

Multiplications count OP_MUL and OP_DIV, additions OP_ADD and OP_SUB; everything else (sin,
cos, sqrt, atan2, negation) is reported as ``other``. Counts are deterministic: the same graph
gives the same numbers on every machine. Wall time (:func:`controller_cost_table`) is kept
as a secondary, machine-dependent measure.
"""
from __future__ import annotations

import time

import casadi as ca
import numpy as np

from freeflyer.control.common import OutputSelection, Reference
from freeflyer.control.mb1 import MB1Controller
from freeflyer.control.tj import TJController
from freeflyer.model.description import parse_robot
from freeflyer.model.robot import load_robot
from freeflyer.model.rotations import euler_to_quat

__all__ = ["planar_robot_with_arms", "planar_robot_mapping", "spatial_robot_mapping", "controller_cost_table",
           "table1_operations", "count_operations", "law_operation_counts", "law_operation_counts_robot",
           "step_operation_counts",
           "operation_count_table", "fit_exponent"]


def table1_operations(N: int) -> dict[str, int]:
    """P&M Table I: multiplications and additions per control step for N DOF."""
    return {"tj": 3 * N ** 2, "mb1": 2 * N ** 3 + 7 * N ** 2,
            "tj_add": 3 * N ** 2 - 2 * N, "mb1_add": 2 * N ** 3 + 5 * N ** 2 - 4 * N}


def count_operations(fn: ca.Function) -> dict[str, int]:
    """Multiplications (OP_MUL, OP_DIV), additions (OP_ADD, OP_SUB) and other operations of an SX
    Function's instruction list (inputs, outputs and constants not counted)."""
    mul = add = other = 0
    skip = {ca.OP_INPUT, ca.OP_OUTPUT, ca.OP_CONST, ca.OP_PARAMETER}
    for k in range(fn.n_instructions()):
        op = fn.instruction_id(k)
        if op in (ca.OP_MUL, ca.OP_DIV):
            mul += 1
        elif op in (ca.OP_ADD, ca.OP_SUB):
            add += 1
        elif op not in skip:
            other += 1
    return {"mul": mul, "add": add, "other": other}


def _fn(name, ins, outs):
    return ca.Function(name, ins, outs, {"cse": True})


def law_operation_counts(N: int) -> dict[str, dict[str, int]]:
    """Operations of the MB1 and TJ laws for N outputs with the model quantities given (Table I).

    MB1: ``H_hat = J^-T H J^-1``, ``C_hat = J^-T C - H_hat J_dot q_dot`` (Eq. 23), ``u = Kp e + Kd e_dot +
    q_hat_ddot_des`` with ``e_dot = q_hat_dot_des - J q_dot`` (Eq. 26-27), ``Q = J^T (H_hat u + C_hat)``
    (Eq. 24). TJ: ``Q = J^T (Kp e + Kd e_dot)`` with the same ``e_dot`` (Eq. 28). Kp, Kd diagonal.
    """
    sym = ca.SX.sym
    J, Jinv, H = sym("J", N, N), sym("Jinv", N, N), sym("H", N, N)
    C, jdqd, qdot = sym("C", N), sym("Jdot_qdot", N), sym("qdot", N)
    e, yd_des, ydd_des, kp, kd = sym("e", N), sym("yd_des", N), sym("ydd_des", N), sym("kp", N), sym("kd", N)
    e_dot = yd_des - J @ qdot
    H_hat = Jinv.T @ H @ Jinv
    C_hat = Jinv.T @ C - H_hat @ jdqd
    u = kp * e + kd * e_dot + ydd_des
    Q_mb1 = J.T @ (H_hat @ u + C_hat)
    Q_tj = J.T @ (kp * e + kd * e_dot)
    ins = [J, Jinv, H, C, jdqd, qdot, e, yd_des, ydd_des, kp, kd]
    return {"mb1": count_operations(_fn("mb1_law", ins, [Q_mb1])),
            "tj": count_operations(_fn("tj_law", ins, [Q_tj]))}


def _law_graphs(J, Jinv, H, C, jdqd, qdot, e, yd_des, ydd_des, kp, kd):
    """MB1 and TJ laws on given model quantities: MB1 as the controller evaluates it (Eq. 24 with
    Eq. 23 substituted, ``Q_delta = H J^-1 (u - J_dot q_dot) + C``, :class:`MB1Controller`), MB1 as
    Table I counts it (Eq. 23 literally: ``H_hat = J^-T H J^-1`` formed, then Eq. 24), and TJ (Eq. 28)."""
    e_dot = yd_des - J @ qdot
    u = kp * e + kd * e_dot + ydd_des
    Q_mb1 = H @ (Jinv @ (u - jdqd)) + C
    H_hat = Jinv.T @ H @ Jinv
    Q_eq23 = J.T @ (H_hat @ u + Jinv.T @ C - H_hat @ jdqd)
    Q_tj = J.T @ (kp * e + kd * e_dot)
    return Q_mb1, Q_eq23, Q_tj


def law_operation_counts_robot(desc, seed: int = 0, functions=None) -> dict[str, dict[str, int]]:
    """Operations of the generated MB1 and TJ control-law graphs on robot ``desc``, the model
    quantities given (Table I: "the inverse of the Jacobian matrix and its time derivative ... are
    available symbolically") *with the robot's structure*: J_q_hat and H_delta as symbols of the
    sparsity their generated expressions have (:func:`freeflyer.model.dynamics.derive_functions`),
    J_q_hat^-1 of the sparsity of the inverse at a random state (entries below 1e-12 of the largest
    taken as structural zeros), C, J_dot q_dot and the references dense. CasADi skips structural
    zeros, so the counts are those of this robot, not of dense N x N products.

    Returns
    -------
    {"mb1": ..., "mb1_eq23": ..., "tj": ...} each {"mul", "add", "other"}; N is the number of outputs
    (every output a task row, as :func:`step_operation_counts`). ``functions``: the robot's
    :func:`~freeflyer.model.dynamics.derive_functions`, when already derived.
    """
    from freeflyer.model.dynamics import derive_functions, mass_parameters

    f = functions or derive_functions(desc)
    N = (3 if desc.planar else 6) + desc.n_joints
    p = ca.DM(mass_parameters(desc))
    qd = ca.SX.sym("q_delta", N)
    rows = list(range(N))
    J_expr = f["task_jacobian_euler"](qd, p)[rows, :]
    H_expr = f["mass_matrix_euler"](qd, p)
    rng = np.random.default_rng(seed)
    x = rng.uniform(-0.5, 0.5, N)
    J_num = np.array(ca.Function("J", [qd], [J_expr])(x))
    Jinv = np.linalg.inv(J_num)
    inv_pattern = ca.Sparsity.dense(N, N)
    nz = np.abs(Jinv) > 1e-12 * np.abs(Jinv).max()
    inv_pattern = ca.Sparsity.triplet(N, N, *[list(map(int, a)) for a in np.nonzero(nz.T)[::-1]])
    sym = ca.SX.sym
    J, Ji, H = sym("J", J_expr.sparsity()), sym("Jinv", inv_pattern), sym("H", H_expr.sparsity())
    vecs = [sym(n, N) for n in ("C", "Jdot_qdot", "qdot", "e", "yd_des", "ydd_des", "kp", "kd")]
    Q_mb1, Q_eq23, Q_tj = _law_graphs(J, Ji, H, *vecs)
    ins = [J, Ji, H, *vecs]
    return {"mb1": count_operations(_fn("mb1_law", ins, [Q_mb1])),
            "mb1_eq23": count_operations(_fn("mb1_eq23_law", ins, [Q_eq23])),
            "tj": count_operations(_fn("tj_law", ins, [Q_tj]))}


def step_operation_counts(desc, functions=None) -> dict[str, dict[str, int]]:
    """Operations of one whole MB1 and TJ step on robot ``desc`` (every output a task row: the
    spacecraft position and attitude, each end effector's position, and each appendage's attitude
    (planar) or pointing (spatial), truncated to N rows), from the generated model graph
    (``functions``: its :func:`~freeflyer.model.dynamics.derive_functions`, when already derived)."""
    from freeflyer.model.dynamics import derive_functions, mass_parameters

    f = functions or derive_functions(desc)
    planar = desc.planar
    N = (3 if planar else 6) + desc.n_joints
    nt, nr = (2, 1) if planar else (3, 3)
    sym = ca.SX.sym
    qd, v = sym("q_delta", N), sym("v", N)   # MB1 state: Euler-angle configuration, measured velocities
    y_des, yd_des, ydd_des, kp, kd = (sym(n, N) for n in ("y_des", "yd_des", "ydd_des", "kp", "kd"))
    p = ca.DM(mass_parameters(desc))
    rows = list(range(N))  # the first N task rows: sc position, attitude, EE positions, then attitudes/pointing
    S0 = f["euler_rate_matrix"](qd, p)
    qd_dot = ca.vertcat(v[:nt], ca.solve(S0, v[nt:nt + nr]), v[nt + nr:])  # Eq. (15) inverted
    J = f["task_jacobian_euler"](qd, p)[rows, :]
    y = f["task_rows_euler"](qd, p)[rows]
    e, e_dot = y_des - y, yd_des - J @ qd_dot
    # Eq. (15)-(16): q and v from q_delta, and the S0_dot delta_dot bias of the Euler-angle form
    Tmap = ca.SX.eye(N)
    Tmap[nt:nt + nr, nt:nt + nr] = S0
    if planar:
        q, acc_bias = qd, ca.SX.zeros(N)
    else:
        delta, delta_dot = qd[3:6], qd_dot[3:6]
        q = ca.vertcat(qd[:3], euler_to_quat(delta), qd[6:])
        acc_bias = ca.vertcat(ca.SX.zeros(3), ca.jtimes(S0 @ delta_dot, delta, delta_dot), ca.SX.zeros(N - 6))
    v_of = Tmap @ qd_dot
    H, C = f["mass_matrix"](q, p), f["nonlinear_terms"](q, v_of, p)
    bias = f["task_jdot_qdot_euler"](qd, qd_dot, p)[rows]
    qd_ddot = ca.solve(J, kp * e + kd * e_dot + ydd_des - bias)  # Eq. (24) as H_delta J^-1 (u - J_dot q_dot) + C_delta
    Q_delta_mb1 = Tmap.T @ (H @ (Tmap @ qd_ddot + acc_bias) + C)
    Q_delta_tj = J.T @ (kp * e + kd * e_dot)

    def to_Q(Qd):  # Eq. (19) inverted
        return ca.vertcat(Qd[:nt], ca.solve(S0.T, Qd[nt:nt + nr]), Qd[nt + nr:])

    ins = [qd, v, y_des, yd_des, ydd_des, kp, kd]
    return {"mb1": count_operations(_fn("mb1_step", ins, [to_Q(Q_delta_mb1)])),
            "tj": count_operations(_fn("tj_step", ins, [to_Q(Q_delta_tj)]))}


def planar_robot_mapping(n_arms: int) -> dict:
    """A planar free-flyer with ``n_arms`` two-link arms evenly spaced (N = 3 + 2 n_arms DOF),
    links as P&M Table II's arms."""
    apps = []
    for a in range(n_arms):
        ang = 2 * np.pi * a / n_arms
        apps.append({"name": f"arm{a}", "r0": [0.5 * np.cos(ang), 0.5 * np.sin(ang)],
                     "mount_rpy_deg": [0, 0, float(np.degrees(ang))],
                     "links": [{"name": f"a{a}l{k}", "joint": f"a{a}j{k}", "mass": 4.0 - k, "inertia": 0.5 / (k + 1),
                                "l": [-0.5, 0], "r": [0.5, 0], "max_torque": 7.0, "home_deg": 30.0 + 30 * k}
                               for k in range(2)]})
    return {"name": f"table1_{n_arms}arms", "planar": True,
            "spacecraft": {"mass": 50.0, "inertia": 10.0, "max_force": [20, 20], "max_torque": 10},
            "appendages": apps}


def spatial_robot_mapping(n_arms: int) -> dict:
    """A spatial free-flyer with ``n_arms`` 3-DOF arms (yaw, pitch, pitch) evenly spaced round the
    body, links as pm_spatial_2arm's arms (N = 6 + 3 n_arms DOF)."""
    apps = []
    for a in range(n_arms):
        ang = 2 * np.pi * a / n_arms
        links = [(1.0, [0.002] * 3, 0.05, [0, 0, 1]), (4.0, [0.05, 0.5, 0.5], 0.5, [0, 1, 0]),
                 (3.0, [0.025, 0.25, 0.25], 0.5, [0, 1, 0])]
        apps.append({"name": f"arm{a}", "r0": [0.5 * np.cos(ang), 0.5 * np.sin(ang), 0.0],
                     "mount_rpy_deg": [0, 0, float(np.degrees(ang))],
                     "links": [{"name": f"a{a}l{k}", "joint": f"a{a}j{k}", "mass": m, "inertia": I,
                                "l": [-h, 0, 0], "r": [h, 0, 0], "axis": ax, "max_torque": 7.0,
                                "home_deg": [45.0, -30.0, 90.0][k]}
                               for k, (m, I, h, ax) in enumerate(links)]})
    return {"name": f"table1_spatial_{n_arms}arms", "planar": False,
            "spacecraft": {"mass": 50.0, "inertia": [8.0, 9.0, 10.0], "max_force": [20, 20, 20],
                           "max_torque": [10, 10, 10]},
            "appendages": apps}


def planar_robot_with_arms(n_arms: int):
    """:func:`planar_robot_mapping` as a loaded (compiled) Robot."""
    return load_robot(planar_robot_mapping(n_arms), source="table1")


def fit_exponent(N, counts) -> float:
    """Slope of log(count) against log(N), least squares."""
    return float(np.polyfit(np.log(np.asarray(N, float)), np.log(np.asarray(counts, float)), 1)[0])


def operation_count_table(planar_arms=(1, 2, 3, 4, 5), spatial_arms=(1, 2, 3)) -> list[dict]:
    """One row per robot size: N, family, Table I's counts, the counts of the generated law graphs on that
    robot's structure (:func:`law_operation_counts_robot`: ``law_tj_*``, ``law_mb1_*`` as the controller
    evaluates it, ``law_mb1_eq23_*`` with H_hat formed as Eq. 23 writes it) and the whole-step counts."""
    rows = []
    for family, arms, mapping in (("planar", planar_arms, planar_robot_mapping),
                                  ("spatial", spatial_arms, spatial_robot_mapping)):
        for n in arms:
            desc = parse_robot(mapping(n), source="table1")
            N = (3 if desc.planar else 6) + desc.n_joints
            from freeflyer.model.dynamics import derive_functions

            f = derive_functions(desc)
            law, step, table = (law_operation_counts_robot(desc, functions=f), step_operation_counts(desc, functions=f),
                                table1_operations(N))
            rows.append({"N": N, "family": family, "arms": n,
                         "table_tj_mul": table["tj"], "table_tj_add": table["tj_add"],
                         "table_mb1_mul": table["mb1"], "table_mb1_add": table["mb1_add"],
                         **{f"law_{c}_{k}": law[c][k] for c in ("tj", "mb1", "mb1_eq23") for k in ("mul", "add")},
                         **{f"step_{c}_{k}": step[c][k] for c in ("tj", "mb1") for k in ("mul", "add", "other")}})
    return rows


def _best_time(fn, repeat: int) -> float:
    best = np.inf
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(repeat):
            fn()
        best = min(best, (time.perf_counter() - t0) / repeat)
    return best


def controller_cost_table(arm_counts=(1, 2, 3, 4, 5), repeat: int = 200) -> list[dict]:
    """Per-step wall time (microseconds) of TJ and MB1 for planar robots with 1..n arms
    (secondary to :func:`operation_count_table`: machine- and load-dependent)."""
    rows = []
    for n_arms in arm_counts:
        robot = planar_robot_with_arms(n_arms)
        N = robot.nv
        idx = robot.task_row_index
        task = idx["spacecraft_position"] + idx["spacecraft_attitude"]
        for ee in robot.end_effector_names:
            task += idx[f"{ee}_position"]
        sel = OutputSelection(tuple(("task", i) for i in task), (False, False, True) + (False,) * (N - 3),
                              tuple(str(i) for i in task))
        q = robot.home_configuration()
        v = 0.01 * np.ones(N)
        ref = Reference(robot.task_rows_euler(q)[task] + 0.01, np.zeros(N), np.zeros(N))
        gains = np.full(N, 50.0), np.full(N, 10.0)
        tj, mb1 = TJController(robot, *gains), MB1Controller(robot, *gains)
        ops = table1_operations(N)
        rows.append({"N": N, "tj_us": 1e6 * _best_time(lambda: tj(0.0, q, v, sel, ref), repeat),
                     "mb1_us": 1e6 * _best_time(lambda: mb1(0.0, q, v, sel, ref), repeat),
                     "tj_mults": ops["tj"], "mb1_mults": ops["mb1"], "backend": robot.backend})
    return rows
