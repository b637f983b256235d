"""Pieces shared by the task-space controllers (P&M §III).

A controller sees the state through its *own* model of the robot (which may
differ from the plant, see :mod:`freeflyer.model.uncertainty`) and returns generalized
forces Q in the v-coordinates of Eq. (10); :func:`allocate` inverts Eq. (14).
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Any, Mapping

import numpy as np
from numpy.linalg import _umath_linalg
from numpy.linalg._linalg import _raise_linalgerror_singular as _raise_singular

_solve1 = _umath_linalg.solve1   # what numpy.linalg.solve calls for a vector right-hand side
_F64 = np.dtype(np.float64)

__all__ = ["ControlError", "GAIN_GROUPS", "MEASUREMENT_PARAMS", "OutputSelection", "Reference", "TaskSpaceController",
           "allocate", "expand_gains", "saturate", "solve_vector", "state_in_model", "wrap_angle"]

# The output groups a scenario's rows belong to (freeflyer.control.protocol.ControllerContext):
# gains are given per group and expanded to the robot's rows, so one controller config fits every
# robot a scenario runs on (P&M §IV.2 gives its gains this way: x0, y0 | theta0 | arms | delta^(3)).
GAIN_GROUPS = ("spacecraft_position", "spacecraft_attitude", "arms", "pointing", "braked")
# controller.params of every built-in task-space controller: the measurement strategy of P&M §III.1
# (freeflyer.control.measurement)
MEASUREMENT_PARAMS = {"measurement": "inertial | estimated | mixed (P&M §III.1)",
                      "inertial_from_s": "s, mixed: inertial feedback from this time on"}


class ControlError(RuntimeError):
    """A controller cannot produce a command (a singularity); the run stops with this message."""


def wrap_angle(a):
    """``a`` (rad) wrapped to (-pi, pi]: the signed short way round (+pi, not -pi, for a half turn)."""
    return np.pi - (np.pi - np.asarray(a)) % (2 * np.pi)


@dataclass(frozen=True)
class OutputSelection:
    """Which output coordinates a controller tracks, P&M Eq. (20)/(39).

    ``rows`` are (kind, index) pairs: ``("task", i)`` is row i of the robot's
    task rows (:attr:`Robot.task_row_index`), ``("joint", j)`` is joint j
    (the joint-space brake of §IV.1).  ``angular`` flags rows that are angles.
    """

    rows: tuple[tuple[str, int], ...]
    angular: tuple[bool, ...]
    labels: tuple[str, ...]

    @cached_property
    def _index(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(positions of the task rows, their task-row indices, positions of the joint rows, their
        joint indices, the angular mask): what :meth:`jacobian`, :meth:`values`, :meth:`bias` and
        :func:`tracking_errors` copy by, computed once per selection (a scenario reuses its
        selection while the tracked rows stay the same)."""
        task = [(k, i) for k, (kind, i) in enumerate(self.rows) if kind == "task"]
        joint = [(k, i) for k, (kind, i) in enumerate(self.rows) if kind != "task"]
        def split(pairs):
            return (np.array([k for k, _ in pairs], dtype=np.intp), np.array([i for _, i in pairs], dtype=np.intp))
        return (*split(task), *split(joint), np.array(self.angular, dtype=bool).reshape(len(self.angular)))

    def jacobian(self, J_task: np.ndarray, n_base: int) -> np.ndarray:
        """(n_rows, n) Jacobian of the selected rows: row i of ``J_task`` (n_task, n) for a
        ``("task", i)`` row, the unit row of column ``n_base + j`` for a ``("joint", j)`` row."""
        tk, ti, jk, ji, _ = self._index
        out = np.zeros((len(self.rows), J_task.shape[1]))
        out[tk] = J_task[ti]
        out[jk, n_base + ji] = 1.0
        return out

    def values(self, y_task: np.ndarray, q_delta: np.ndarray, n_base: int) -> np.ndarray:
        """(n_rows,) selected outputs: ``y_task[i]`` for a task row, ``q_delta[n_base + j]`` for a joint row."""
        tk, ti, jk, ji, _ = self._index
        out = np.empty(len(self.rows))
        out[tk] = y_task[ti]
        out[jk] = q_delta[n_base + ji]
        return out

    def bias(self, jdot_task: np.ndarray) -> np.ndarray:
        """(n_rows,) J_dot q_dot of the selected rows (0 for a joint row)."""
        tk, ti, _, _, _ = self._index
        out = np.zeros(len(self.rows))
        out[tk] = jdot_task[ti]
        return out


@dataclass
class Reference:
    """Desired outputs at one instant (same order as the selection): position,
    velocity and acceleration.  ``attitude`` optionally carries the spacecraft's
    desired quaternion (x, y, z, w), rate and acceleration in the desired frame (MB2);
    ``orientations`` the same per end effector (name -> triple) whose orientation rows
    (``<ee>_orientation``, P&M Eq. 20/29) are outputs. For those rows ``y``, ``y_dot``,
    ``y_ddot`` hold the desired Euler angles delta_E and their rates (MB1, TJ)."""

    y: np.ndarray
    y_dot: np.ndarray
    y_ddot: np.ndarray
    attitude: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
    orientations: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]] | None = None


def tracking_errors(sel: OutputSelection, y, y_dot, ref: Reference):
    """e = q_hat_des - q_hat (Eq. 27), angles wrapped to (-pi, pi]."""
    e = ref.y - y
    ang = sel._index[4]
    e[ang] = wrap_angle(e[ang])
    return e, ref.y_dot - y_dot


def state_in_model(plant, model, q, v):
    """The plant state as the controller's model sees it.

    The controller measures the spacecraft pose and velocity and the joints (P&M §III.1:
    "inertial measurements"); it does not know the true system CM.  Its own CM estimate
    follows from the measured spacecraft position through its own barycentric vectors, so
    forward kinematics of the spacecraft and the end effectors stays exact under model error.
    """
    if model is plant:
        return q, v
    nt = plant.layout.n_trans
    q_m = q.copy()
    q_m[:nt] += (plant.body_cm_positions(q)[0] - model.body_cm_positions(q)[0])[:nt]
    rows = plant.task_row_index["spacecraft_position"]
    v_m = v.copy()
    v_m[:nt] += (plant.task_jacobian_velocity(q)[rows] - model.task_jacobian_velocity(q_m)[rows]) @ v
    return q_m, v_m


def solve_vector(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """x of ``A x = b``: ``numpy.linalg.solve`` (the same LAPACK call, the same result, the same
    ``LinAlgError`` for a singular A) without its argument handling for the one case the closed
    loop has at every step, a float64 (n, n) A and (n,) b (~5 us less a call).

    Parameters
    ----------
    A : (n, n) array
    b : (n,) array

    Returns
    -------
    (n,) array
    """
    if (type(A) is np.ndarray and type(b) is np.ndarray and A.dtype == _F64 and b.dtype == _F64
            and A.ndim == 2 and b.ndim == 1 and A.shape[0] == A.shape[1]):
        with np.errstate(call=_raise_singular, invalid="call", over="ignore", divide="ignore", under="ignore"):
            return _solve1(A, b, signature="dd->d")
    return np.linalg.solve(A, b)


def allocate(model, q, Q) -> np.ndarray:
    """Actuator vector u from generalized forces by inverting Eq. (14): J_Q^T u = Q."""
    J_Q = model.actuator_jacobian(q)
    try:
        return solve_vector(J_Q.T, Q)
    except np.linalg.LinAlgError:
        raise ControlError("actuator Jacobian J_Q is singular: Eq. (14) cannot be inverted") from None


def saturate(u: np.ndarray, limits: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Clip each actuator to +-limit (Table II); returns (u_applied, bool mask of clipped)."""
    clipped = np.abs(u) > limits
    return np.clip(u, -limits, limits), clipped


def expand_gains(gains, groups, key: str, allow_zero: bool = False) -> np.ndarray | None:
    """One gain per output row from ``gains`` as a config gives them.

    Parameters
    ----------
    gains : None; a number (every row); a list (one per row, exactly); or a mapping of
        :data:`GAIN_GROUPS` -> number, optionally with ``rows`` (a list, one per row, which then
        takes precedence over the groups)
    groups : (n,) sequence of str -- the group of each output row (the scenario's ``output_groups``)
    key : config key for the one-line errors (``controller.kp``)
    allow_zero : integral gains may be 0; proportional and derivative gains must be > 0

    Returns
    -------
    (n,) float array, or None when ``gains`` is None (or a mapping with nothing set)
    """
    if gains is None:
        return None
    n = len(groups)
    if isinstance(gains, Mapping):
        for name in gains:
            if name not in (*GAIN_GROUPS, "rows"):
                raise ValueError(f"{key}.{name}: not an output group (have {', '.join(GAIN_GROUPS)}, or rows)")
        if gains.get("rows") is not None:
            out, where = _gain_array(gains["rows"], f"{key}.rows"), f"{key}.rows"
        elif all(gains.get(g) is None for g in GAIN_GROUPS):
            return None
        else:
            out = np.empty(n)
            for g in dict.fromkeys(groups):
                if gains.get(g) is None:
                    raise ValueError(f"{key}.{g}: the scenario has {list(groups).count(g)} {g} output(s) on this "
                                     "robot; give their gain")
                value = float(_gain_array(gains[g], f"{key}.{g}", 1)[0])
                if not (value >= 0 if allow_zero else value > 0):
                    raise ValueError(f"{key}.{g}: must be {'>= 0' if allow_zero else '> 0'} (got {value:g})")
                out[[k for k, h in enumerate(groups) if h == g]] = value
            where = key
    elif isinstance(gains, (list, tuple, np.ndarray)):
        out, where = _gain_array(gains, key), key
    else:
        out, where = np.full(n, _gain_array(gains, key, 1)[0]), key
    if out.size != n:
        raise ValueError(f"{where}: needs {n} gains, one per output row of this scenario on this robot "
                         f"(got {out.size}); or give them per output group ({', '.join(dict.fromkeys(groups))})")
    bad = out < 0 if allow_zero else out <= 0
    if np.any(bad):
        raise ValueError(f"{where}: must be {'>= 0' if allow_zero else '> 0'} (got {[float(x) for x in out]})")
    return out


def _gain_array(value, key, size=None) -> np.ndarray:
    arr = None
    if not isinstance(value, (str, bytes, bool, Mapping)):
        try:
            arr = np.atleast_1d(np.asarray(value, dtype=float))
        except (TypeError, ValueError):
            arr = None
    if arr is None or arr.ndim != 1 or not np.all(np.isfinite(arr)) or (size is not None and arr.size != size):
        raise ValueError(f"{key}: must be {'a number' if size == 1 else 'finite numbers'} (got {value!r})")
    return arr


class TaskSpaceController:
    """Gains and integral state shared by MB1, TJ and MB2: the torque-level controller protocol
    (:class:`freeflyer.control.protocol.Controller`).

    Parameters
    ----------
    model : Robot -- the controller's model (may differ from the plant)
    kp, kd : (n,) positive gains, one per output row
    ki : (n,) optional integral gains (0 = PD as in the paper)
    """

    command_level = "generalized_force"
    #: ``controller.params`` keys -> what they are: the §III.1 measurement strategy (every built-in)
    PARAMS = MEASUREMENT_PARAMS

    @classmethod
    def from_config(cls, model, config: Mapping[str, Any], context) -> "TaskSpaceController":
        """From the run's ``controller`` config: ``kp``, ``kd``, ``ki`` per output group (or
        per row), ``controller.gains_by_scenario.<scenario>`` instead when the scenario has its own
        gains there; ``params``: the keys of :attr:`PARAMS` (``measurement``, ``inertial_from_s``:
        :mod:`freeflyer.control.measurement`; MB1 and TJ also ``euler_switching``). See :func:`expand_gains`."""
        from freeflyer.control.measurement import with_measurement
        from freeflyer.control.protocol import check_params

        params = check_params(config.get("params"), cls.PARAMS)
        by = config.get("gains_by_scenario") or {}
        prefix, gains = ((f"controller.gains_by_scenario.{context.scenario}", by[context.scenario])
                         if context.scenario in by else ("controller", config))
        groups = context.output_groups
        kp = expand_gains(gains.get("kp"), groups, f"{prefix}.kp")
        kd = expand_gains(gains.get("kd"), groups, f"{prefix}.kd")
        for name, value in (("kp", kp), ("kd", kd)):
            if value is None:
                raise ValueError(f"{prefix}.{name}: {config.get('name', cls.__name__)} needs gains "
                                 f"(per output group: {', '.join(dict.fromkeys(groups))})")
        controller = cls(model, kp, kd, expand_gains(gains.get("ki"), groups, f"{prefix}.ki", allow_zero=True))
        controller.configure(params)
        return with_measurement(controller, params)

    def configure(self, params: Mapping[str, Any]) -> None:
        """Apply the controller's own ``controller.params`` (checked against :attr:`PARAMS`);
        the measurement keys are the loop's (:mod:`freeflyer.control.measurement`)."""

    def __init__(self, model, kp, kd, ki=None):
        self.model = model
        self.kp = np.asarray(kp, dtype=float)
        self.kd = np.asarray(kd, dtype=float)
        self.ki = np.zeros_like(self.kp) if ki is None else np.asarray(ki, dtype=float)
        self.nb = model.nv - model.layout.n_joints
        self._integral = np.zeros_like(self.kp)
        self._delta_prev = None  # MB1/TJ: the previous step's Euler angles (continued history)
