"""MB1: Euler-angle model-based task-space control, P&M Eq. (20)-(27)."""
from __future__ import annotations

import numpy as np

from freeflyer.control.common import ControlError, OutputSelection, Reference, TaskSpaceController, tracking_errors

__all__ = ["MB1Controller"]

_ONE = np.ones((1, 1))  # S0 of a planar robot
_S0_DET_LIMIT = 1e-8  # |det S0| = |cos(beta)| below this: S0(delta) is treated as singular


class MB1Controller(TaskSpaceController):
    """Q_delta = J^T (H_hat u + C_hat) (Eq. 24) with u = Kp e + Kd e_dot + q_hat_ddot_des (Eq. 26).

    Written as ``Q_delta = H_delta J^-1 (u - J_dot q_dot) + C_delta``, which is Eq. (24)
    with Eq. (23) substituted; then Q = S^-T Q_delta (Eq. 19 inverted).

    Gains and model as :class:`~freeflyer.control.common.TaskSpaceController`.
    """

    name = "mb1"

    def euler_state(self, q, v):
        m = self.model
        nt, nr = m.layout.n_trans, m.layout.n_rot
        qd = m.configuration_to_euler(q)
        if m.planar:  # theta0 is its own Euler angle: S0 = 1 (Eq. 15)
            return qd, v, _ONE
        S0 = m.euler_rate_matrix(qd)
        if abs(np.linalg.det(S0)) < _S0_DET_LIMIT:
            raise ControlError(f"MB1: Euler-angle representation singular (beta = {np.degrees(qd[nt + 1]):.4f} deg), "
                               "S0(delta) of Eq. (15) cannot be inverted")
        qd_dot = v.copy()
        qd_dot[nt:nt + nr] = np.linalg.solve(S0, v[nt:nt + nr])
        return qd, qd_dot, S0

    def _to_generalized_forces(self, Q_delta, S0):
        if S0 is _ONE:
            return Q_delta
        nt, nr = self.model.layout.n_trans, self.model.layout.n_rot
        Q = Q_delta.copy()
        Q[nt:nt + nr] = np.linalg.solve(S0.T, Q_delta[nt:nt + nr])  # Eq. (19)
        return Q

    def outputs(self, sel: OutputSelection, q, v):
        qd, qd_dot, S0 = self.euler_state(q, v)
        J = sel.jacobian(self.model.task_jacobian_euler(qd), self.nb)
        y = sel.values(self.model.task_rows_euler(qd), qd, self.nb)
        return qd, qd_dot, S0, J, y, J @ qd_dot

    def __call__(self, t, q, v, sel: OutputSelection, ref: Reference, dt: float = 0.0):
        m = self.model
        qd, qd_dot, S0, J, y, y_dot = self.outputs(sel, q, v)
        e, e_dot = tracking_errors(sel, y, y_dot, ref)
        self._integral += e * dt
        u_aux = self.kp * e + self.kd * e_dot + self.ki * self._integral + ref.y_ddot
        bias = sel.bias(m.task_jdot_qdot_euler(qd, qd_dot))
        try:
            qd_ddot = np.linalg.solve(J, u_aux - bias)
        except np.linalg.LinAlgError:
            raise ControlError("MB1: output Jacobian J_q_hat is singular (Eq. 21)") from None
        Q_delta = m.mass_matrix_euler(qd) @ qd_ddot + m.nonlinear_terms_euler(qd, qd_dot)
        return self._to_generalized_forces(Q_delta, S0), e
