"""Where the controller's q_hat comes from, P&M §III.1 (after Eq. 27): "q_hat can be obtained from
inertial measurements of the position and orientation of the spacecraft and of the end-effectors.
If no such measurements are available, the error e can be estimated by integrating the equations
of motion in real time, but then errors due to model uncertainties will be introduced. A mixed
strategy can also be employed, e.g. inertial feedback may be available during a critical or
terminal phase of a maneuver."

``controller.params.measurement``:

``inertial`` (default)
    the measured state at every control update (what every run did before).
``estimated``
    the state is measured once, at t = 0; after that the controller feeds back its own estimate,
    which it propagates over each control period by integrating *its model's* equations of motion
    (Eq. 10) under the actuator command it sent (allocated by Eq. 14 and clipped to the limits of
    Table II, as the loop does). With an exact model the estimate is the plant's state; with model
    error it drifts from it, and nothing corrects the drift.
``mixed``
    estimated until ``controller.params.inertial_from_s`` (s), inertial from then on (the terminal
    phase).
"""
from __future__ import annotations

import numpy as np

from freeflyer.control.common import MEASUREMENT_PARAMS, ControlError, allocate, saturate

__all__ = ["MEASUREMENTS", "MEASUREMENT_PARAMS", "EstimatedFeedback", "with_measurement"]

MEASUREMENTS = ("inertial", "estimated", "mixed")
# The estimator integrates the model as the loop integrates the plant (sim defaults: Dormand-Prince
# 5(4), rtol 1e-10, atol 1e-11), so with an exact model the estimate follows the plant to round-off.
_RTOL, _ATOL = 1e-10, 1e-11


class EstimatedFeedback:
    """A torque-level controller fed back its own model's integrated state (P&M §III.1).

    Parameters
    ----------
    inner : the controller (MB1, TJ, MB2 or one with the same protocol)
    inertial_from_s : s; None = never (``estimated``), else inertial feedback from then (``mixed``)

    Attributes
    ----------
    estimate_error : list of (t, |q_hat - q|, |v_hat - v|) at each update fed back the estimate:
        how far the estimate has drifted from the measured (true) state
    """

    command_level = "generalized_force"

    def __init__(self, inner, inertial_from_s: float | None = None):
        self.inner = inner
        self.model = inner.model
        self.inertial_from_s = inertial_from_s
        self._x = None
        self._h = 0.0
        self.estimate_error: list[tuple[float, float, float]] = []

    def __getattr__(self, name):  # gains, switches ... of the wrapped controller
        inner = self.__dict__.get("inner")
        if inner is None:
            raise AttributeError(name)
        return getattr(inner, name)

    def __call__(self, t, q, v, sel, ref, dt: float = 0.0):
        m = self.model
        inertial = self._x is None or (self.inertial_from_s is not None and t >= self.inertial_from_s - 1e-12)
        if inertial:
            self._x, self._h = np.concatenate([q, v]), 0.0
        q_hat, v_hat = self._x[:m.nq].copy(), self._x[m.nq:].copy()
        if not inertial:
            self.estimate_error.append((float(t), float(np.linalg.norm(m.difference_configuration(q, q_hat))),
                                        float(np.linalg.norm(v_hat - v))))
        Q, e = self.inner(t, q_hat, v_hat, sel, ref, dt)
        if inertial:
            u_cmd = allocate(m, q, Q)
        else:
            # the actuators get the command the controller computed for its estimated state (Eq. 14 at
            # q_hat); returned as the Q that the loop's allocation at the measured q turns into it
            u_cmd = allocate(m, q_hat, Q)
            Q = m.actuator_jacobian(q).T @ u_cmd
        if not np.all(np.isfinite(u_cmd)):
            raise ControlError("actuator command is not finite")
        if dt > 0:  # propagate the estimate over the coming control period, as the plant will move
            u, _ = saturate(u_cmd, m.actuator_limits)
            self._x, self._h = m.integrate(self._x, u, dt, rtol=_RTOL, atol=_ATOL, h=self._h)
        return Q, e


def with_measurement(controller, params: dict, key: str = "controller.params"):
    """``controller`` as ``params['measurement']`` asks (itself for ``inertial``)."""
    how = params.get("measurement", "inertial")
    if how not in MEASUREMENTS:
        raise ValueError(f"{key}.measurement: must be one of {', '.join(MEASUREMENTS)} (got {how!r})")
    start = params.get("inertial_from_s")
    if how == "mixed":
        if isinstance(start, bool) or not isinstance(start, (int, float)) or not np.isfinite(start) or start < 0:
            raise ValueError(f"{key}.inertial_from_s: measurement mixed needs the time (s, >= 0) from which "
                             f"inertial feedback is available (got {start!r})")
    elif start is not None:
        raise ValueError(f"{key}.inertial_from_s: only with measurement: mixed (measurement is {how!r})")
    if how == "inertial":
        return controller
    return EstimatedFeedback(controller, float(start) if how == "mixed" else None)
