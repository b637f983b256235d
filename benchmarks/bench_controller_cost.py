"""Controller cost per step as the DOF N grows, against P&M Table I (TJ 3N^2, MB1 2N^3 + 7N^2).

Planar robots with n two-link arms (N = 3 + 2n). For each, the time of one TJ and one MB1
evaluation (model terms included) is measured; the growth exponent d log(t) / d log(N) is
fitted and printed beside the Table I operation counts.

    python benchmarks/bench_controller_cost.py
"""
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import freeflyer  # noqa: E402
from freeflyer.control_common import OutputSelection, Reference  # noqa: E402
from freeflyer.control_mb1 import MB1Controller  # noqa: E402
from freeflyer.control_tj import TJController  # noqa: E402


def planar_robot(n_arms: int) -> freeflyer.Robot:
    apps = []
    for a in range(n_arms):
        ang = 2 * np.pi * a / n_arms
        apps.append({"name": f"arm{a}", "r0": [0.5 * np.cos(ang), 0.5 * np.sin(ang)],
                     "mount_rpy_deg": [0, 0, float(np.degrees(ang))],
                     "links": [{"name": f"a{a}l{k}", "joint": f"a{a}j{k}", "mass": 4.0 - k, "inertia": 0.5 / (k + 1),
                                "l": [-0.5, 0], "r": [0.5, 0], "max_torque": 7.0, "home_deg": 30.0 + 30 * k}
                               for k in range(2)]})
    return freeflyer.load_robot({"name": f"bench_{n_arms}arms", "planar": True,
                                 "spacecraft": {"mass": 50.0, "inertia": 10.0, "max_force": [20, 20], "max_torque": 10},
                                 "appendages": apps}, source="bench")


def time_call(fn, repeat=300):
    best = np.inf
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(repeat):
            fn()
        best = min(best, (time.perf_counter() - t0) / repeat)
    return best


def main():
    rows = []
    for n_arms in (1, 2, 3, 4, 6, 8):
        robot = planar_robot(n_arms)
        N = robot.nv
        idx = robot.task_row_index
        task = idx["spacecraft_position"] + idx["spacecraft_attitude"]
        for ee in robot.end_effector_names:
            task += idx[f"{ee}_position"]
        sel = OutputSelection(tuple(("task", i) for i in task), (False, False, True) + (False,) * (N - 3),
                              tuple(str(i) for i in task))
        q = robot.home_configuration()
        v = 0.01 * np.ones(N)
        y = robot.task_rows_euler(q)[task]
        ref = Reference(y + 0.01, np.zeros(N), np.zeros(N))
        gains = np.full(N, 50.0), np.full(N, 10.0)
        tj, mb1 = TJController(robot, *gains), MB1Controller(robot, *gains)
        t_tj = time_call(lambda: tj(0.0, q, v, sel, ref))
        t_mb1 = time_call(lambda: mb1(0.0, q, v, sel, ref))
        rows.append((N, t_tj, t_mb1))
        print(f"N = {N:2d}: TJ {t_tj * 1e6:7.1f} us   MB1 {t_mb1 * 1e6:7.1f} us   ratio {t_mb1 / t_tj:5.2f}   "
              f"Table I ops ratio (2N^3+7N^2)/(3N^2) = {(2 * N ** 3 + 7 * N ** 2) / (3 * N ** 2):5.2f}")
    N = np.array([r[0] for r in rows], float)
    for k, name in ((1, "TJ"), (2, "MB1")):
        t = np.array([r[k] for r in rows])
        slope = np.polyfit(np.log(N), np.log(t), 1)[0]
        print(f"{name}: fitted growth exponent d log t / d log N = {slope:.2f} "
              f"(Table I: {'2 (3N^2)' if k == 1 else '3 (2N^3 + 7N^2)'}; Python call overhead flattens small N)")


if __name__ == "__main__":
    main()
