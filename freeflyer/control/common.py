"""Pieces shared by the task-space controllers (P&M §III).

A controller sees the state through its *own* model of the robot (which may
differ from the plant, see :mod:`freeflyer.model.uncertainty`) and returns generalized
forces Q in the v-coordinates of Eq. (10); :func:`allocate` inverts Eq. (14).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["ControlError", "OutputSelection", "Reference", "TaskSpaceController", "allocate", "saturate",
           "state_in_model", "wrap_angle"]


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

    def jacobian(self, J_task: np.ndarray, n_base: int) -> np.ndarray:
        n = J_task.shape[1]
        out = np.empty((len(self.rows), n))
        for k, (kind, i) in enumerate(self.rows):
            if kind == "task":
                out[k] = J_task[i]
            else:
                out[k] = 0.0
                out[k, n_base + i] = 1.0
        return out

    def values(self, y_task: np.ndarray, q_delta: np.ndarray, n_base: int) -> np.ndarray:
        return np.array([y_task[i] if kind == "task" else q_delta[n_base + i] for kind, i in self.rows])

    def bias(self, jdot_task: np.ndarray) -> np.ndarray:
        return np.array([jdot_task[i] if kind == "task" else 0.0 for kind, i in self.rows])


@dataclass
class Reference:
    """Desired outputs at one instant (same order as the selection): position,
    velocity and acceleration.  ``attitude`` optionally carries the spacecraft's
    desired quaternion (x, y, z, w), rate and acceleration in the desired frame (MB2)."""

    y: np.ndarray
    y_dot: np.ndarray
    y_ddot: np.ndarray
    attitude: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None


def tracking_errors(sel: OutputSelection, y, y_dot, ref: Reference):
    """e = q_hat_des - q_hat (Eq. 27), angles wrapped to (-pi, pi]."""
    e = ref.y - y
    ang = np.asarray(sel.angular)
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


def allocate(model, q, Q) -> np.ndarray:
    """Actuator vector u from generalized forces by inverting Eq. (14): J_Q^T u = Q."""
    J_Q = model.actuator_jacobian(q)
    try:
        return np.linalg.solve(J_Q.T, Q)
    except np.linalg.LinAlgError:
        raise ControlError("actuator Jacobian J_Q is singular: Eq. (14) cannot be inverted") from None


def saturate(u: np.ndarray, limits: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Clip each actuator to +-limit (Table II); returns (u_applied, bool mask of clipped)."""
    clipped = np.abs(u) > limits
    return np.clip(u, -limits, limits), clipped


class TaskSpaceController:
    """Gains and integral state shared by MB1, TJ and MB2.

    Parameters
    ----------
    model : Robot -- the controller's model (may differ from the plant)
    kp, kd : (n,) positive gains, one per output row
    ki : (n,) optional integral gains (0 = PD as in the paper)
    """

    def __init__(self, model, kp, kd, ki=None):
        self.model = model
        self.kp = np.asarray(kp, dtype=float)
        self.kd = np.asarray(kd, dtype=float)
        self.ki = np.zeros_like(self.kp) if ki is None else np.asarray(ki, dtype=float)
        self.nb = model.nv - model.layout.n_joints
        self._integral = np.zeros_like(self.kp)
        self._delta_prev = None  # MB1/TJ: the previous step's Euler angles (continued history)
