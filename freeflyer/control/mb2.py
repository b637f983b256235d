"""MB2: Euler-parameter model-based control, P&M Eq. (29)-(37) and Appendix B."""
from __future__ import annotations

import numpy as np

from freeflyer.control.common import (ControlError, OutputSelection, Reference, TaskSpaceController, solve_vector,
                                      tracking_errors)
from freeflyer.model.rotations import np_matrix_to_quat, np_quat_to_matrix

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


def attitude_acceleration_command(quat, omega_B, quat_des, omega_des, omega_dot_des, kp, kv):
    """u_omega of Eq. (37)/(B1): body angular acceleration that makes the Euler-parameter
    error obey eps_e'' + Kv eps_e' + Kp eps_e = 0 (B7).

    ``R_e = T0^T T0_des`` (B2, desired-frame to body components), ``omega_e = omega - R_e omega_des`` (B3).
    Raises ControlError at the only singularity, n_e = 0 (attitude error of pi rad).

    Parameters
    ----------
    quat, quat_des : (4,) Euler parameters (x, y, z, w) of the body and the desired frame
    omega_B : (3,) body angular velocity, body frame
    omega_des, omega_dot_des : (3,) desired angular velocity and acceleration, desired frame
    kp, kv : float or (3,) -- the diagonal K_p, K_v of Eq. (37), one gain per body axis (per
        output row). With equal gains B7 holds exactly; with unequal ones Eq. (37) is applied as
        written (diagonal matrices), and B7 holds to first order in the error.

    Returns
    -------
    u : (3,) body angular acceleration command; eps_e : (3,); n_e : float
    """
    kp, kv = np.asarray(kp, dtype=float), np.asarray(kv, dtype=float)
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
    those rows (per row: the diagonal K_p, K_v): the spatial spacecraft attitude with its
    quaternion, and each end effector whose orientation is an output (rows ``<ee>_orientation``,
    omega_E in its own frame, Eq. 29) with its own quaternion; on a planar robot every
    attitude row -- the spacecraft's theta_0 and each appendage tip attitude (delta^(3) of
    Eq. 39) -- as a rotation about z with Euler parameters (0, 0, sin(a/2), cos(a/2)). For
    small errors Eq. (37) is Eq. (26) (2 eps_e / n_e = 2 tan(e/2) ~ e, omega_e^2 / 4 ~ 0), so the
    planar MB2 is close to MB1 but not identical (P&M §IV: "almost identical").
    """

    name = "mb2"

    def _attitude_rows(self, sel: OutputSelection):
        """Positions in ``sel`` of the spacecraft and (planar) appendage-attitude rows that Eq. (37) controls."""
        idx = self.model.task_row_index
        att = set(idx["spacecraft_attitude"])
        if self.model.planar:
            for app in self.model.description.appendages:
                att |= set(idx[f"{app.name}_attitude"])
        return [k for k, (kind, i) in enumerate(sel.rows) if kind == "task" and i in att]

    def _spatial_attitude_blocks(self, sel: OutputSelection, q, ref: Reference):
        """(positions in ``sel``, quaternion, (quat_des, omega_des, omega_dot_des), name) of each
        3-row attitude block of a spatial selection: the spacecraft's, then each end effector's
        ``<ee>_orientation`` rows (P&M Eq. 29). Rows of a block are all present or none."""
        m = self.model
        where = {i: k for k, (kind, i) in enumerate(sel.rows) if kind == "task"}
        idx = m.task_row_index
        blocks = []
        if all(i in where for i in idx["spacecraft_attitude"]):
            if ref.attitude is None:
                raise ControlError("MB2 needs the desired spacecraft quaternion in the reference")
            blocks.append(([where[i] for i in idx["spacecraft_attitude"]], q[3:7], ref.attitude, "spacecraft"))
        poses = None
        for ee in m.end_effector_names:
            rows = idx[f"{ee}_orientation"]
            if not any(i in where for i in rows):
                continue
            desired = (ref.orientations or {}).get(ee)
            if desired is None or not all(i in where for i in rows):
                raise ControlError(f"MB2: {ee}'s orientation is an output: it needs its three rows and its "
                                   "desired quaternion (Reference.orientations)")
            poses = m.end_effector_poses(q) if poses is None else poses
            blocks.append(([where[i] for i in rows], np_matrix_to_quat(poses[ee][1]), desired, ee))
        return blocks

    def __call__(self, t, q, v, sel: OutputSelection, ref: Reference, dt: float = 0.0):
        m = self.model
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
        else:
            # the spacecraft (Eq. 37 with its quaternion) and each end effector whose orientation is
            # an output (Eq. 29: omega_E in its own frame, Eq. 37 with the hand's quaternion)
            for block, quat, desired, _ in self._spatial_attitude_blocks(sel, q, ref):
                u_w, eps_e, n_e = attitude_acceleration_command(
                    quat, y_dot[block], *desired, kp=self.kp[block], kv=self.kd[block])
                u_aux[block] = u_w
                e[block] = -2.0 * eps_e  # small-angle error vector, rad, sign of Eq. (27)
        try:
            v_dot = solve_vector(J, u_aux - bias)
        except np.linalg.LinAlgError:
            raise ControlError("MB2: output Jacobian J_v_hat is singular (Eq. 30)") from None
        return m.mass_matrix(q) @ v_dot + m.nonlinear_terms(q, v), e
