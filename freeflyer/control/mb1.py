"""MB1: Euler-angle model-based task-space control, P&M Eq. (20)-(27)."""
from __future__ import annotations

import numpy as np

from freeflyer.control.common import (MEASUREMENT_PARAMS, ControlError, OutputSelection, Reference, TaskSpaceController,
                                      solve_vector, tracking_errors)
from freeflyer.control.euler_sets import EULER_SETS, EulerSetSwitch
from freeflyer.model.rotations import np_matrix_to_euler, np_matrix_to_euler_near, np_quat_to_matrix

__all__ = ["EULER_PARAMS", "MB1Controller"]

_ONE = np.ones((1, 1))  # S0 of a planar robot
# MB1 runs Eq. (15) and (19) as written: the Euler rates delta_dot = S0^-1 omega0_B and Q = S0^-T Q_delta
# are solved at every update, however ill-conditioned S0 is (cond S0 ~ 1/|cos beta|), and fail only where
# the arithmetic does (S0 exactly singular, or a command that is not finite): the paper's "fails
# computationally" (Fig. 2). No conditioning limit is imposed; what happens near beta = 90 deg is measured
# (README "Fig. 2"). controller.params.euler_switching: true switches to another Euler-angle set there
# (the paper's remedy, freeflyer.control.euler_sets).
EULER_PARAMS = {"euler_switching": "true: switch Euler-angle sets near the singularity (P&M §III)",
                "euler_switch_margin_deg": "deg from beta = +-90 at which the set is switched (default 20, at most 45)"}


class MB1Controller(TaskSpaceController):
    """Q_delta = J^T (H_hat u + C_hat) (Eq. 24) with u = Kp e + Kd e_dot + q_hat_ddot_des (Eq. 26).

    Written as ``Q_delta = H_delta J^-1 (u - J_dot q_dot) + C_delta``, which is Eq. (24)
    with Eq. (23) substituted; then Q = S^-T Q_delta (Eq. 19 inverted).

    Gains and model as :class:`~freeflyer.control.common.TaskSpaceController`; ``params``:
    ``measurement`` / ``inertial_from_s`` (:mod:`~freeflyer.control.measurement`) and
    ``euler_switching`` / ``euler_switch_margin_deg`` (:mod:`~freeflyer.control.euler_sets`).
    """

    name = "mb1"
    PARAMS = {**MEASUREMENT_PARAMS, **EULER_PARAMS}
    _switch = None

    def configure(self, params):
        on = params.get("euler_switching", False)
        if not isinstance(on, bool):
            raise ValueError(f"controller.params.euler_switching: must be true or false (got {on!r})")
        margin = params.get("euler_switch_margin_deg", 20.0)
        if isinstance(margin, bool) or not isinstance(margin, (int, float)) or not 0 < margin <= 45:
            raise ValueError(f"controller.params.euler_switch_margin_deg: a number of degrees in (0, 45] (got {margin!r})")
        if not on and "euler_switch_margin_deg" in params:
            raise ValueError("controller.params.euler_switch_margin_deg: only with euler_switching: true")
        if on and not self.model.planar:  # a planar robot's theta0 has no singularity: nothing to switch
            self._switch = EulerSetSwitch(self.model, float(margin))

    @property
    def euler_switches(self) -> list[tuple[float, int]]:
        """(t in s, index into :data:`~freeflyer.control.euler_sets.EULER_SETS`) of each switch made."""
        return [] if self._switch is None else list(self._switch.switches)

    def _enter_euler_set(self, t, q, v, sel, ref):
        """(q, v, ref, R_set) in the active Euler set's frame (R_set None: the scenario's own set)."""
        sw = self._switch
        if sw is None:
            return q, v, ref, None
        T0 = np_quat_to_matrix(q[3:7])

        def boresights():
            return sw.boresights(sel, self.model.task_rows_euler(self.model.configuration_to_euler(q)))

        if sw.update(t, T0, boresights):
            self._delta_prev = None   # a fresh Euler-angle history in the new set
            self._integral[:] = 0.0   # the integral was of errors in the old coordinates
        if sw.active == 0:
            return q, v, ref, None
        R = EULER_SETS[sw.active]
        q2, v2 = sw.rotate_state(q, v, R)
        T2 = R.T @ T0
        near = np_matrix_to_euler(T2) if self._delta_prev is None else np_matrix_to_euler_near(T2, self._delta_prev)
        return q2, v2, sw.rotate_reference(sel, ref, R, near), R

    @staticmethod
    def _leave_euler_set(Q, R):
        """Q back in the scenario's frame: the CM force rotated, torques and joints frame-free."""
        if R is None:
            return Q
        Q = Q.copy()
        Q[:3] = R @ Q[:3]
        return Q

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
        qd_dot = v.copy()
        qd_dot[nt:nt + nr] = _solve_S0(S0, v[nt:nt + nr], qd[nt + 1], "the Euler rates (Eq. 15)")
        return qd, qd_dot, S0

    def _to_generalized_forces(self, Q_delta, S0):
        if S0 is _ONE:
            return Q_delta
        nt, nr = self.model.layout.n_trans, self.model.layout.n_rot
        Q = Q_delta.copy()
        Q[nt:nt + nr] = _solve_S0(S0.T, Q_delta[nt:nt + nr], None, "Q from Q_delta (Eq. 19)")
        return Q

    def outputs(self, sel: OutputSelection, q, v):
        qd, qd_dot, S0 = self.euler_state(q, v)
        J = sel.jacobian(self.model.task_jacobian_euler(qd), self.nb)
        y = sel.values(self.model.task_rows_euler(qd), qd, self.nb)
        return qd, qd_dot, S0, J, y, J @ qd_dot

    def __call__(self, t, q, v, sel: OutputSelection, ref: Reference, dt: float = 0.0):
        m = self.model
        q, v, ref, R_set = self._enter_euler_set(t, q, v, sel, ref)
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
        return self._leave_euler_set(self._to_generalized_forces(Q_delta, S0), R_set), e


def _solve_S0(A, b, beta, what):
    """``A^-1 b`` for S0 or S0^T (Eq. 15, 19); a ControlError only when the arithmetic fails (S0
    exactly singular in floating point, or a result that is not finite)."""
    try:
        x = solve_vector(A, b)
    except np.linalg.LinAlgError:
        x = None
    if x is None or not np.all(np.isfinite(x)):
        at = "" if beta is None else f" at beta = {np.degrees(beta):.6f} deg"
        raise ControlError(f"MB1: S0(delta) of Eq. (15) is singular{at}: {what} cannot be computed")
    return x
