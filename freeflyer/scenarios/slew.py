"""A spatial attitude maneuver through the Euler-angle singularity (P&M Fig. 2).

The spacecraft holds its position and the arm its joint angles while the attitude
follows a rest-to-rest quintic in Euler angles delta = (alpha, beta, gamma)
(T0 = Rz(gamma) Ry(beta) Rx(alpha)) whose pitch passes beta = 90 deg -- where S0(delta)
of Eq. (15) is singular -- at the middle of the maneuver (4.75 s by default, as in Fig. 2).
MB1 works in these Euler angles; MB2 in Euler parameters (Eq. 37) and is unaffected.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from freeflyer.control.common import OutputSelection, Reference
from freeflyer.planning.chase import QuinticSegment
from freeflyer.model.rotations import np_euler_to_matrix, np_matrix_to_quat, np_quat_to_matrix

__all__ = ["SlewSettings", "AttitudeSlewScenario"]


@dataclass(frozen=True)
class SlewSettings:
    delta0_deg: tuple = (0.0, 75.0, 0.0)    # alpha, beta, gamma at t = 0
    deltaf_deg: tuple = (20.0, 105.0, 30.0)  # at t_f; beta crosses 90 deg at t_f / 2
    t_f: float = 9.5                        # s, so the crossing is at 4.75 s


def _S0(delta):
    a, b = delta[0], delta[1]
    return np.array([[1, 0, -np.sin(b)], [0, np.cos(a), np.sin(a) * np.cos(b)],
                     [0, -np.sin(a), np.cos(a) * np.cos(b)]])


class AttitudeSlewScenario:
    def __init__(self, plant, settings: SlewSettings):
        if plant.planar:
            raise ValueError("scenario: the attitude-singularity scenario needs a spatial robot")
        self.robot = plant
        self.s = settings
        d0 = np.radians(settings.delta0_deg)
        df = np.radians(settings.deltaf_deg)
        self.seg = QuinticSegment(d0, np.zeros(3), np.zeros(3), df, np.zeros(3), np.zeros(3), 0.0, settings.t_f)
        q0 = plant.home_configuration()
        q0[3:7] = np_matrix_to_quat(np_euler_to_matrix(d0))
        self.q0 = q0
        self.p0 = plant.body_poses(q0)[plant.body_names[0]][0]
        self.theta_home = q0[7:].copy()

    def initial_state(self):
        return self.q0.copy(), np.zeros(self.robot.nv)

    def desired_attitude(self, t):
        """(delta, delta_dot, delta_ddot) and the quaternion, body rate and its derivative
        (desired frame) that MB2 uses: omega_des = S0 delta_dot."""
        d, dd, ddd = self.seg.evaluate(t)
        h = 1e-6
        S0 = _S0(d)
        S0_dot = (_S0(d + h * dd) - _S0(d - h * dd)) / (2 * h)
        omega = S0 @ dd
        omega_dot = S0 @ ddd + S0_dot @ dd
        return d, dd, ddd, np_matrix_to_quat(np_euler_to_matrix(d)), omega, omega_dot

    def reference(self, t, q, v):
        r = self.robot
        idx = r.task_row_index
        rows = [("task", i) for i in idx["spacecraft_position"]] + [("task", i) for i in idx["spacecraft_attitude"]]
        rows += [("joint", j) for j in range(r.layout.n_joints)]
        angular = (False,) * 3 + (True,) * 3 + (True,) * r.layout.n_joints
        labels = ("x0", "y0", "z0", "alpha", "beta", "gamma", *r.joint_names)
        d, dd, ddd, quat, omega, omega_dot = self.desired_attitude(t)
        K = r.layout.n_joints
        y = np.concatenate([self.p0, d, self.theta_home])
        yd = np.concatenate([np.zeros(3), dd, np.zeros(K)])
        ydd = np.concatenate([np.zeros(3), ddd, np.zeros(K)])
        ref = Reference(y, yd, ydd, attitude=(quat, omega, omega_dot))
        return OutputSelection(tuple(rows), angular, labels), ref, "slew"

    def sample(self, t, q, v, plant):
        _, _, _, quat, _, _ = self.desired_attitude(t)
        R_err = np_quat_to_matrix(quat).T @ np_quat_to_matrix(q[3:7])
        angle = float(np.arccos(np.clip((np.trace(R_err) - 1) / 2, -1.0, 1.0)))
        q_des = q.copy()
        q_des[7:] = self.theta_home
        out = {"sc_att_err": angle}
        for ee in plant.end_effector_names:
            out[f"ee_pos_err_{ee}"] = float(np.linalg.norm(plant.end_effector_poses(q_des)[ee][0]
                                                            - plant.end_effector_poses(q)[ee][0]))
        out["beta_des"] = float(self.seg.evaluate(t)[0][1])
        return out
