"""Controller cost per step as the number of DOF grows (P&M Table I: TJ 3N^2, MB1 2N^3 + 7N^2
multiplications). Measured, not counted: wall time of one controller evaluation in this process."""
from __future__ import annotations

import time

import numpy as np

from freeflyer.control.common import OutputSelection, Reference
from freeflyer.control.mb1 import MB1Controller
from freeflyer.control.tj import TJController
from freeflyer.model.robot import load_robot

__all__ = ["planar_robot_with_arms", "controller_cost_table", "table1_operations"]


def table1_operations(N: int) -> dict[str, int]:
    """P&M Table I: multiplications per control step."""
    return {"tj": 3 * N ** 2, "mb1": 2 * N ** 3 + 7 * N ** 2}


def planar_robot_with_arms(n_arms: int):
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
    return load_robot({"name": f"table1_{n_arms}arms", "planar": True,
                       "spacecraft": {"mass": 50.0, "inertia": 10.0, "max_force": [20, 20], "max_torque": 10},
                       "appendages": apps}, source="table1")


def _best_time(fn, repeat: int) -> float:
    best = np.inf
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(repeat):
            fn()
        best = min(best, (time.perf_counter() - t0) / repeat)
    return best


def controller_cost_table(arm_counts=(1, 2, 3, 4, 5), repeat: int = 200) -> list[dict]:
    """Per-step time (microseconds) of TJ and MB1 for planar robots with 1..n arms."""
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
