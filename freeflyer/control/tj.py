"""TJ: transposed-Jacobian task-space control, P&M Eq. (28)."""
from __future__ import annotations

import numpy as np

from freeflyer.control.common import OutputSelection, Reference, tracking_errors
from freeflyer.control.mb1 import MB1Controller

__all__ = ["TJController"]


class TJController(MB1Controller):
    """Q_delta = J_q_hat^T (Kp e + Kd e_dot) (Eq. 28); no model terms.

    It shares MB1's output coordinates and Eq. (19) mapping; the model is used
    only for kinematics (J_q_hat), never for H or C.
    """

    name = "tj"

    def __call__(self, t, q, v, sel: OutputSelection, ref: Reference, dt: float = 0.0):
        q, v, ref, R_set = self._enter_euler_set(t, q, v, sel, ref)
        qd, qd_dot, S0, J, y, y_dot = self.outputs(sel, q, v)
        e, e_dot = tracking_errors(sel, y, y_dot, ref)
        self._integral += e * dt
        Q_delta = J.T @ (self.kp * e + self.kd * e_dot + self.ki * self._integral)
        return self._leave_euler_set(self._to_generalized_forces(Q_delta, S0), R_set), e
