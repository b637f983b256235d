"""MB1: Euler-angle model-based task-space control, P&M Eq. (20)-(27)."""
from __future__ import annotations

import numpy as np

from freeflyer.control.common import (ControlError, OutputSelection, Reference, TaskSpaceController, solve_vector,
                                      tracking_errors)
from freeflyer.model.rotations import np_matrix_to_euler_near, np_quat_to_matrix

__all__ = ["MB1Controller"]

_ONE = np.ones((1, 1))  # S0 of a planar robot
# MB1 needs the Euler rates delta_dot = S0^-1 omega0_B (Eq. 15) from the measured body rate and maps
# Q_delta back to Q through S0^-T (Eq. 19). A relative error in the measured rate is amplified by
# cond(S0) (about 1/|cos(beta)| near the singularity); at cond(S0) = 1e3 a rate-gyro scale-factor
# error of 1e-3 (1000 ppm, a common gyro class) is a 100 % error in the Euler rates, so MB1's
# derivative feedback (Eq. 26-27) no longer means anything: we stop it there as failed, the
# "computational failure" of P&M Fig. 2. (Our simulated measurements are exact, so without this
# limit MB1 passes within cos(beta) ~ 1e-5 of the singularity; see the pm_fig2 claims.)
S0_COND_LIMIT = 1e3


class MB1Controller(TaskSpaceController):
    """Q_delta = J^T (H_hat u + C_hat) (Eq. 24) with u = Kp e + Kd e_dot + q_hat_ddot_des (Eq. 26).

    Written as ``Q_delta = H_delta J^-1 (u - J_dot q_dot) + C_delta``, which is Eq. (24)
    with Eq. (23) substituted; then Q = S^-T Q_delta (Eq. 19 inverted).

    Gains and model as :class:`~freeflyer.control.common.TaskSpaceController`.
    """

    name = "mb1"

    def euler_state(self, q, v):
        """q_delta, q_delta_dot and S0 (Eq. 15) of the measured state.

        The controller keeps its own Euler-angle history: each step takes the triple nearest
        the previous one (:func:`~freeflyer.model.rotations.np_matrix_to_euler_near`), so beta
        passes through 90 deg as the attitude does rather than being reflected into
        [-90, 90] deg -- MB1 meets the representational singularity of S0 (P&M Fig. 2).
        """
        m = self.model
        nt, nr = m.layout.n_trans, m.layout.n_rot
        if m.planar:  # theta0 is its own Euler angle: S0 = 1 (Eq. 15)
            return m.configuration_to_euler(q), v, _ONE
        qd = m.configuration_to_euler(q)
        if self._delta_prev is not None:
            qd[nt:nt + nr] = np_matrix_to_euler_near(np_quat_to_matrix(q[nt:nt + 4]), self._delta_prev)
        self._delta_prev = qd[nt:nt + nr].copy()
        S0 = m.euler_rate_matrix(qd)
        if np.linalg.cond(S0) > S0_COND_LIMIT:
            raise ControlError(f"MB1: S0(delta) of Eq. (15) ill-conditioned (cond S0 = {np.linalg.cond(S0):.3g} > "
                               f"{S0_COND_LIMIT:g} at beta = {np.degrees(qd[nt + 1]):.3f} deg): the Euler rates "
                               "cannot be computed")
        qd_dot = v.copy()
        qd_dot[nt:nt + nr] = solve_vector(S0, v[nt:nt + nr])
        return qd, qd_dot, S0

    def _to_generalized_forces(self, Q_delta, S0):
        if S0 is _ONE:
            return Q_delta
        nt, nr = self.model.layout.n_trans, self.model.layout.n_rot
        Q = Q_delta.copy()
        Q[nt:nt + nr] = solve_vector(S0.T, Q_delta[nt:nt + nr])  # Eq. (19)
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
            qd_ddot = solve_vector(J, u_aux - bias)
        except np.linalg.LinAlgError:
            raise ControlError("MB1: output Jacobian J_q_hat is singular (Eq. 21)") from None
        Q_delta = m.mass_matrix_euler(qd) @ qd_ddot + m.nonlinear_terms_euler(qd, qd_dot)
        return self._to_generalized_forces(Q_delta, S0), e
