"""MB2: Euler-parameter model-based control, P&M Eq. (29)-(37) and Appendix B."""
from __future__ import annotations

import numpy as np

from freeflyer.control.common import (ControlError, OutputSelection, Reference, TaskSpaceController, solve_vector,
                                      tracking_errors)
from freeflyer.model.rotations import np_quat_to_matrix

__all__ = ["MB2Controller", "quaternion_error", "attitude_acceleration_command"]

_NE_LIMIT = 1e-6


def quaternion_error(quat, quat_des):
    """(epsilon_e, n_e) of Eq. (B4)-(B5): the rotation from the desired to the body frame.

    ``eps_e = T_des^T eps - eps_des n`` with ``T = n 1 + eps^x`` (B6), ``n_e = eps_des . eps + n_des n``.
    """
    eps, n = np.asarray(quat[:3]), quat[3]
    eps_d, n_d = np.asarray(quat_des[:3]), quat_des[3]
    T_des = n_d * np.eye(3) + np.array([[0, -eps_d[2], eps_d[1]], [eps_d[2], 0, -eps_d[0]], [-eps_d[1], eps_d[0], 0]])
    return T_des.T @ eps - eps_d * n, float(eps_d @ eps + n_d * n)


def attitude_acceleration_command(quat, omega_B, quat_des, omega_des, omega_dot_des, kp: float, kv: float):
    """u_omega of Eq. (37)/(B1): body angular acceleration that makes the Euler-parameter
    error obey eps_e'' + Kv eps_e' + Kp eps_e = 0 (B7).

    ``R_e = T0^T T0_des`` (B2, desired-frame to body components), ``omega_e = omega - R_e omega_des`` (B3).
    Raises ControlError at the only singularity, n_e = 0 (attitude error of pi rad).
    """
    eps_e, n_e = quaternion_error(quat, quat_des)
    if n_e < 0:  # q and -q are the same attitude: take the short way
        eps_e, n_e = -eps_e, -n_e
    if abs(n_e) < _NE_LIMIT:
        raise ControlError(f"MB2: attitude error of pi rad (n_e = {n_e:.2e}), Eq. (37) singular")
    R_e = np_quat_to_matrix(quat).T @ np_quat_to_matrix(quat_des)
    omega_e = omega_B - R_e @ omega_des
    u = (R_e @ omega_dot_des + np.cross(omega_B, omega_e) - kv * omega_e
         - 2.0 * (kp - omega_e @ omega_e / 4.0) * eps_e / n_e)
    return u, eps_e, n_e


def _planar_quat(angle):
    """Euler parameters (x, y, z, w) of a rotation by ``angle`` about z (a planar attitude)."""
    return np.array([0.0, 0.0, np.sin(0.5 * angle), np.cos(0.5 * angle)])


class MB2Controller(TaskSpaceController):
    """Q = J_v^T (H_hat u + C_hat) (Eq. 33) == H J_v^-1 (u - J_v_dot v) + C.

    Linear rows (positions, and a spatial antenna's pointing angles) use
    u = Kp e + Kd e_dot + y_ddot_des (Eq. 35-36). Attitude rows use Eq. (37) with the gains of
    those rows: the spatial spacecraft attitude with its quaternion; on a planar robot every
    attitude row -- the spacecraft's theta_0 and each appendage tip attitude (delta^(3) of
    Eq. 39) -- as a rotation about z with Euler parameters (0, 0, sin(a/2), cos(a/2)). For
    small errors Eq. (37) is Eq. (26) (2 eps_e / n_e = 2 tan(e/2) ~ e, omega_e^2 / 4 ~ 0), so the
    planar MB2 is close to MB1 but not identical (P&M §IV: "almost identical").
    """

    name = "mb2"

    def _attitude_rows(self, sel: OutputSelection):
        """Positions in ``sel`` of the rows that Eq. (37) controls."""
        idx = self.model.task_row_index
        att = set(idx["spacecraft_attitude"])
        if self.model.planar:
            for app in self.model.description.appendages:
                att |= set(idx[f"{app.name}_attitude"])
        return [k for k, (kind, i) in enumerate(sel.rows) if kind == "task" and i in att]

    def __call__(self, t, q, v, sel: OutputSelection, ref: Reference, dt: float = 0.0):
        m = self.model
        nt, nr = m.layout.n_trans, m.layout.n_rot
        J = sel.jacobian(m.task_jacobian_velocity(q), self.nb)
        bias = sel.bias(m.task_jdot_v(q, v))
        y_dot = J @ v
        q_delta = m.configuration_to_euler(q)
        y = sel.values(m.task_rows_euler(q_delta), q_delta, self.nb)
        e, e_dot = tracking_errors(sel, y, y_dot, ref)
        self._integral += e * dt
        u_aux = self.kp * e + self.kd * e_dot + self.ki * self._integral + ref.y_ddot
        att_rows = self._attitude_rows(sel)
        if m.planar:
            for k in att_rows:  # Eq. (37) about z: omega x omega_e = 0, R_e leaves z unchanged
                u_w, eps_e, n_e = attitude_acceleration_command(
                    _planar_quat(y[k]), np.array([0.0, 0.0, y_dot[k]]), _planar_quat(ref.y[k]),
                    np.array([0.0, 0.0, ref.y_dot[k]]), np.array([0.0, 0.0, ref.y_ddot[k]]),
                    kp=float(self.kp[k]), kv=float(self.kd[k]))
                u_aux[k] = u_w[2]
                e[k] = -2.0 * eps_e[2]  # small-angle error, rad, sign of Eq. (27)
        elif att_rows:
            if ref.attitude is None:
                raise ControlError("MB2 needs the desired spacecraft quaternion in the reference")
            quat_des, omega_des, omega_dot_des = ref.attitude
            u_w, eps_e, n_e = attitude_acceleration_command(
                q[3:7], v[nt:nt + nr], quat_des, omega_des, omega_dot_des,
                kp=float(self.kp[att_rows[0]]), kv=float(self.kd[att_rows[0]]))
            u_aux[att_rows] = u_w
            e[att_rows] = -2.0 * eps_e  # small-angle error vector, rad, sign of Eq. (27)
        try:
            v_dot = solve_vector(J, u_aux - bias)
        except np.linalg.LinAlgError:
            raise ControlError("MB2: output Jacobian J_v_hat is singular (Eq. 30)") from None
        return m.mass_matrix(q) @ v_dot + m.nonlinear_terms(q, v), e
