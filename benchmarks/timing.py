"""Timing helpers and joint-torque inputs shared by the dynamics benchmarks
(bench_dynamics.py, bench_scaling.py)."""
from __future__ import annotations

import time

import numpy as np

__all__ = ["best_per_call", "paired_per_call", "joint_torques"]


def best_per_call(fn, reps: int, batches: int) -> float:
    """Best-of-``batches`` mean time of one call in seconds (``reps`` calls per batch)."""
    fn()
    best = np.inf
    for _ in range(batches):
        t0 = time.perf_counter()
        for _ in range(reps):
            fn()
        best = min(best, (time.perf_counter() - t0) / reps)
    return best


def paired_per_call(fn_a, fn_b, reps: int, rounds: int) -> tuple[float, float]:
    """Best per-call times of two functions timed in ``rounds`` alternating batches (load from
    other processes on a shared machine then hits both alike)."""
    best_a = best_b = np.inf
    for _ in range(rounds):
        best_a = min(best_a, best_per_call(fn_a, reps, 1))
        best_b = min(best_b, best_per_call(fn_b, reps, 1))
    return best_a, best_b


def joint_torques(robot, amplitude=0.3):
    """u(t): zero thrusters, sinusoids on the joints at ``amplitude`` of their limits."""
    n_base = 3 if robot.planar else 6
    k = np.arange(robot.layout.n_joints)
    amp = np.zeros(robot.nu)
    amp[n_base:] = amplitude * robot.actuator_limits[n_base:]
    omega = np.zeros(robot.nu)
    omega[n_base:] = 0.7 + 0.45 * k
    phase = np.zeros(robot.nu)
    phase[n_base:] = 0.9 * k
    return lambda t: amp * np.sin(omega * t + phase)
