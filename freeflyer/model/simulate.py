"""Open-loop integration of the plant (the dynamics of :mod:`freeflyer.model.dynamics`)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.integrate import solve_ivp

__all__ = ["Trajectory", "simulate"]


@dataclass
class Trajectory:
    """Samples of an integration: ``t`` (n,), ``q`` (n, nq), ``v`` (n, nv), ``u`` (n, nu)."""

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    u: np.ndarray
    n_rhs: int = 0


def simulate(robot, q0, v0, t_final: float, inputs: Callable[[float, np.ndarray], np.ndarray] | np.ndarray | None = None,
             *, t_eval=None, rtol: float = 1e-10, atol: float = 1e-12, method: str = "DOP853") -> Trajectory:
    """Integrate ``x = (q, v)`` from ``(q0, v0)`` over ``[0, t_final]``.

    Parameters
    ----------
    robot : freeflyer.Robot
    q0 : (nq,) array ; v0 : (nv,) array
    inputs : callable ``u(t, x)``, constant (nu,) array, or None (zero input)
    t_eval : (n,) sample times (default 101 points)
    rtol, atol : integrator tolerances (quaternion entries are integrated as is;
        their norm drifts by about rtol over a run and is not projected).

    Returns
    -------
    Trajectory
    """
    q0 = np.asarray(q0, dtype=float)
    v0 = np.asarray(v0, dtype=float)
    if q0.shape != (robot.nq,) or v0.shape != (robot.nv,):
        raise ValueError(f"q0 must be ({robot.nq},) and v0 ({robot.nv},), got {q0.shape} and {v0.shape}")
    if t_final <= 0:
        raise ValueError(f"t_final must be > 0, got {t_final}")
    if inputs is None:
        u_const = np.zeros(robot.nu)
        u_of = lambda t, x: u_const  # noqa: E731
    elif callable(inputs):
        u_of = inputs
    else:
        u_const = np.asarray(inputs, dtype=float)
        if u_const.shape != (robot.nu,):
            raise ValueError(f"inputs must have shape ({robot.nu},), got {u_const.shape}")
        u_of = lambda t, x: u_const  # noqa: E731
    rhs_fn = robot.state_derivative
    count = [0]

    def rhs(t, x):
        count[0] += 1
        return rhs_fn(x, u_of(t, x))

    if t_eval is None:
        t_eval = np.linspace(0.0, t_final, 101)
    sol = solve_ivp(rhs, (0.0, t_final), np.concatenate([q0, v0]), method=method, t_eval=t_eval,
                    rtol=rtol, atol=atol)
    if not sol.success:
        raise RuntimeError(f"integration failed: {sol.message}")
    x = sol.y.T
    u = np.array([u_of(t, xi) for t, xi in zip(sol.t, x)])
    return Trajectory(t=sol.t, q=x[:, :robot.nq], v=x[:, robot.nq:], u=u, n_rhs=count[0])
