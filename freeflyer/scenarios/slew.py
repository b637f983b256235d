"""A spatial attitude maneuver through the Euler-angle singularity (P&M Fig. 2).

The spacecraft holds its position while the attitude follows a rest-to-rest quintic in
Euler angles delta = (alpha, beta, gamma) (T0 = Rz(gamma) Ry(beta) Rx(alpha)) whose pitch
passes beta = 90 deg -- where S0(delta) of Eq. (15) is singular -- at the middle of the
maneuver (4.75 s by default, as in Fig. 2). Appendages listed in ``arms`` are under
task-space control: their end effectors follow their home positions carried round with the
desired spacecraft attitude; those in ``pointing`` hold their boresight inertially fixed
(pan/tilt moving against the slew); any other appendage is braked at home in joint space.
MB1 works in Euler angles; MB2 in Euler parameters (Eq. 37) and is unaffected.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from freeflyer.control.common import OutputSelection, Reference
from freeflyer.planning.chase import QuinticSegment
from freeflyer.model.rotations import np_euler_to_matrix, np_matrix_to_euler_near, np_matrix_to_quat, np_quat_to_matrix

__all__ = ["SlewSettings", "AttitudeSlewScenario"]


@dataclass(frozen=True)
class SlewSettings:
    delta0_deg: tuple = (0.0, 75.0, 0.0)    # alpha, beta, gamma at t = 0
    deltaf_deg: tuple = (20.0, 105.0, 30.0)  # at t_f; beta crosses 90 deg at t_f / 2
    t_f: float = 9.5                        # s, so the crossing is at 4.75 s
    arms: tuple = ()                        # appendages whose end-effector positions are tracked
    pointing: tuple = ()                    # appendages whose pointing (az, el) is held inertially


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
        names = [a.name for a in plant.description.appendages]
        for key in ("arms", "pointing"):
            for name in getattr(settings, key):
                if name not in names:
                    raise ValueError(f"scenario.{key}: unknown appendage {name!r} (robot {plant.name} has "
                                     f"{', '.join(names)})")
        d0 = np.radians(settings.delta0_deg)
        df = np.radians(settings.deltaf_deg)
        self.seg = QuinticSegment(d0, np.zeros(3), np.zeros(3), df, np.zeros(3), np.zeros(3), 0.0, settings.t_f)
        q0 = plant.home_configuration()
        q0[3:7] = np_matrix_to_quat(np_euler_to_matrix(d0))
        self.q0 = q0
        self.p0 = plant.body_poses(q0)[plant.body_names[0]][0]
        self.theta_home = q0[7:].copy()
        T00 = np_euler_to_matrix(d0)
        ees = dict(zip(names, plant.end_effector_names))
        poses = plant.end_effector_poses(q0)
        self.ee_B = {a: T00.T @ (poses[ees[a]][0] - self.p0) for a in settings.arms}  # body-fixed EE targets
        y0 = plant.task_rows_euler(plant.configuration_to_euler(q0))
        self.pointing0 = {a: y0[plant.task_row_index[f"{a}_pointing"]] for a in settings.pointing}

    def initial_state(self):
        return self.q0.copy(), np.zeros(self.robot.nv)

    @property
    def output_groups(self) -> tuple[str, ...]:
        """The group of each output row of :meth:`reference`: spacecraft position and attitude,
        then per appendage (description order) 3 ``arms``, 2 ``pointing`` or its joints' ``braked`` rows."""
        out = ["spacecraft_position"] * 3 + ["spacecraft_attitude"] * 3
        for app in self.robot.description.appendages:
            if app.name in self.s.arms:
                out += ["arms"] * 3
            elif app.name in self.s.pointing:
                out += ["pointing"] * 2
            else:
                out += ["braked"] * len(app.links)
        return tuple(out)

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

    def _ee_desired(self, arm, t):
        """Home EE position carried by the desired attitude: p = p0 + T r_B, its rate T (w x r_B)
        and acceleration T (w_dot x r_B + w x (w x r_B)) (w the desired body rate)."""
        d, _, _, _, w, w_dot = self.desired_attitude(t)
        T, r = np_euler_to_matrix(d), self.ee_B[arm]
        return self.p0 + T @ r, T @ np.cross(w, r), T @ (np.cross(w_dot, r) + np.cross(w, np.cross(w, r)))

    def reference(self, t, q, v):
        r = self.robot
        idx = r.task_row_index
        d, dd, ddd, quat, omega, omega_dot = self.desired_attitude(t)
        rows = [("task", i) for i in idx["spacecraft_position"]] + [("task", i) for i in idx["spacecraft_attitude"]]
        angular = [False] * 3 + [True] * 3
        labels = ["x0", "y0", "z0", "alpha", "beta", "gamma"]
        y, yd, ydd = [self.p0, d], [np.zeros(3), dd], [np.zeros(3), ddd]
        ees = dict(zip([a.name for a in r.description.appendages], r.end_effector_names))
        for app in r.description.appendages:
            a = app.name
            if a in self.s.arms:
                rows += [("task", i) for i in idx[f"{ees[a]}_position"]]
                angular += [False] * 3
                labels += [f"{a}_{c}" for c in "xyz"]
                for lst, val in zip((y, yd, ydd), self._ee_desired(a, t)):
                    lst.append(val)
            elif a in self.s.pointing:
                rows += [("task", i) for i in idx[f"{a}_pointing"]]
                angular += [True, True]
                labels += [f"{a}_azimuth", f"{a}_elevation"]
                y.append(self.pointing0[a]); yd.append(np.zeros(2)); ydd.append(np.zeros(2))
            else:
                joints = r.appendage_joint_indices(a)
                rows += [("joint", j) for j in joints]
                angular += [True] * len(joints)
                labels += [r.joint_names[j] for j in joints]
                y.append(self.theta_home[joints]); yd.append(np.zeros(len(joints))); ydd.append(np.zeros(len(joints)))
        ref = Reference(np.concatenate(y), np.concatenate(yd), np.concatenate(ydd), attitude=(quat, omega, omega_dot))
        return OutputSelection(tuple(rows), tuple(angular), tuple(labels)), ref, "slew"

    def sample(self, t, q, v, plant):
        """``sc_att_err`` (rad, angle of T0_des^T T0), ``beta_des`` and ``beta`` (rad, the continued
        Euler pitch of the actual attitude), ``S0_cond`` (condition number of S0 at the actual
        attitude), ``ee_pos_err_<ee>`` (m) and ``pointing_err_<appendage>`` (rad)."""
        d_des, _, _, quat, _, _ = self.desired_attitude(t)
        R = np_quat_to_matrix(q[3:7])
        R_err = np_quat_to_matrix(quat).T @ R
        angle = float(np.arccos(np.clip((np.trace(R_err) - 1) / 2, -1.0, 1.0)))
        # the actual attitude in Euler angles, continued along the desired history (for plots)
        delta = np_matrix_to_euler_near(R, d_des)
        out = {"sc_att_err": angle, "beta_des": float(d_des[1]), "beta": float(delta[1]),
               "S0_cond": float(np.linalg.cond(_S0(delta)))}
        ees = dict(zip([a.name for a in plant.description.appendages], plant.end_effector_names))
        poses = plant.end_effector_poses(q)
        q_home = q.copy()
        q_home[7:] = self.theta_home
        home_poses = plant.end_effector_poses(q_home)
        for app in plant.description.appendages:
            a, ee = app.name, ees[app.name]
            desired = self._ee_desired(a, t)[0] if a in self.s.arms else home_poses[ee][0]
            if a in self.s.pointing:  # the tip moves with the pan/tilt: its error is the pointing error
                b = poses[ee][1][:, 0]
                az, el = self.pointing0[a]
                b_des = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
                out[f"pointing_err_{a}"] = float(np.arccos(np.clip(b @ b_des, -1.0, 1.0)))
            else:
                out[f"ee_pos_err_{ee}"] = float(np.linalg.norm(desired - poses[ee][0]))
        return out
