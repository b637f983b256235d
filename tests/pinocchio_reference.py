"""Pinocchio as an independent reference for a :class:`freeflyer.Robot`.

The Pinocchio model is built from the robot's own URDF export with a free-flyer
root joint and zero gravity.  Coordinates:

=========  ==========================================  ============================================
           freeflyer                                   Pinocchio
=========  ==========================================  ============================================
q spatial  (r_cm (system CM, inertial), quat0 xyzw,    (p_0 (spacecraft frame origin = spacecraft CM),
           theta)                                      quat0 xyzw, (cos, sin) per joint)
v spatial  (r_cm_dot inertial, omega0 body, theta_dot) (v_0 in the spacecraft frame, omega0 body,
                                                       theta_dot)
planar     q = (x_cm, y_cm, theta0, theta), v = q_dot  embedded in 3-D: z = 0, rotation about z
u          (f_B, n_B, tau), f and n at the spacecraft  f, n as ``fext`` on the root joint (its local
           CM in the spacecraft frame                  frame = spacecraft frame at its CM), tau
=========  ==========================================  ============================================

Joints are matched by name (Pinocchio orders them depth-first by URDF tree,
freeflyer by appendage).  ``urdf=`` builds the reference from another URDF of the same robot
(a third-party file that freeflyer imported): its revolute joints have one coordinate (the
angle) instead of (cos, sin), and its root link frame need not sit at the spacecraft CM (the
thrust then also has a moment about the root origin, from Pinocchio's own root-body CM).  The map q -> q_pin only uses Pinocchio itself (the
spacecraft position is the system CM minus Pinocchio's CM offset), so comparing
body poses, momenta etc. against freeflyer is a real cross-check.
"""
from __future__ import annotations

import numpy as np
import pinocchio as pin

from freeflyer.model.urdf import urdf_string

__all__ = ["PinocchioReference", "quat_to_matrix", "wrap_angle"]


def quat_to_matrix(quat) -> np.ndarray:
    """Rotation matrix of a quaternion (x, y, z, w), normalised first."""
    x, y, z, w = np.asarray(quat, dtype=float) / np.linalg.norm(quat)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def wrap_angle(a):
    """Angles mapped to [-pi, pi)."""
    return (np.asarray(a) + np.pi) % (2.0 * np.pi) - np.pi


class PinocchioReference:
    """Pinocchio model of ``robot`` with conversions to and from freeflyer coordinates."""

    def __init__(self, robot, urdf: str | None = None):
        self.robot = robot
        self.planar = robot.planar
        self.urdf = urdf_string(robot.description) if urdf is None else urdf
        model = pin.buildModelFromXML(self.urdf, pin.JointModelFreeFlyer())
        model.gravity.setZero()
        self.model = model
        self.data = model.createData()
        self.nq = model.nq
        self.nv = model.nv
        self.n_joints = len(robot.joint_names)
        if model.nv != 6 + self.n_joints:
            raise ValueError(f"Pinocchio model has nv={model.nv}, expected {6 + self.n_joints}")
        iq, iv, nqs = [], [], []
        for name in robot.joint_names:
            if not model.existJointName(name):
                raise ValueError(f"joint {name!r} not in the Pinocchio model")
            jid = model.getJointId(name)
            if model.nqs[jid] not in (1, 2) or model.nvs[jid] != 1:
                raise ValueError(f"joint {name!r}: expected a revolute (nq=1) or continuous joint (nq=2), nv=1")
            iq.append(model.idx_qs[jid])
            iv.append(model.idx_vs[jid])
            nqs.append(model.nqs[jid])
        nqs = np.array(nqs)
        self.idx_q = np.array(iq, dtype=int)[nqs == 2]  # continuous: cos entries; sin at idx_q + 1
        self.cont = np.flatnonzero(nqs == 2)            # their joints, in our order
        self.idx_angle = np.array(iq, dtype=int)[nqs == 1]  # revolute: the angle itself
        self.rev = np.flatnonzero(nqs == 1)
        self.idx_v = np.array(iv, dtype=int)
        # When every joint is continuous Pinocchio's q is (p, quat, c1, s1, c2, s2, ...) and
        # v is (v_lin, omega, theta_dot...) in its joint order; the integrator code uses slices.
        self.all_continuous = sorted(iq) == list(range(7, model.nq, 2)) and len(self.rev) == 0
        if sorted(iv) != list(range(6, model.nv)):
            raise ValueError("unexpected Pinocchio joint layout")
        # the spacecraft CM in the root joint's frame (0 for our own export): where f_B acts
        self.root_com = np.array(model.inertias[1].lever)
        self.nt = 2 if self.planar else 3
        self.nr = 1 if self.planar else 3
        self.total_mass = float(sum(model.inertias[i].mass for i in range(1, model.njoints)))
        self._fext = pin.StdVec_Force()
        self._fext.extend([pin.Force.Zero() for _ in range(model.njoints)])
        self.frame_ids = {}
        for name in robot.body_names + robot.end_effector_names:
            fid = model.getFrameId(name, pin.FrameType.BODY)
            if fid >= len(model.frames):
                raise ValueError(f"body frame {name!r} not in the Pinocchio model")
            self.frame_ids[name] = fid

    # ------------------------------------------------------------ conversions
    def _split(self, q, v):
        """(r_cm (3,), quat (4,), theta, r_cm_dot (3,), omega (3,), theta_dot) from ours."""
        q = np.asarray(q, dtype=float)
        v = np.asarray(v, dtype=float)
        if self.planar:
            th0 = q[2]
            quat = np.array([0.0, 0.0, np.sin(th0 / 2), np.cos(th0 / 2)])
            r_cm = np.array([q[0], q[1], 0.0])
            r_cm_dot = np.array([v[0], v[1], 0.0])
            omega = np.array([0.0, 0.0, v[2]])
            return r_cm, quat, q[3:], r_cm_dot, omega, v[3:]
        quat = q[3:7] / np.linalg.norm(q[3:7])
        return q[:3], quat, q[7:], v[:3], v[3:6], v[6:]

    def to_pinocchio(self, q, v):
        """(q_pin, v_pin) of our (q, v)."""
        model, data = self.model, self.data
        r_cm, quat, theta, r_cm_dot, omega, theta_dot = self._split(q, v)
        q_pin = np.zeros(self.nq)
        q_pin[3:7] = quat
        q_pin[self.idx_q] = np.cos(theta[self.cont])
        q_pin[self.idx_q + 1] = np.sin(theta[self.cont])
        q_pin[self.idx_angle] = theta[self.rev]
        v_pin = np.zeros(self.nv)
        v_pin[3:6] = omega
        v_pin[self.idx_v] = theta_dot
        # Base at the origin: CM c0; the spacecraft origin is then r_cm - c0.
        c0 = pin.centerOfMass(model, data, q_pin, v_pin).copy()
        vc0 = data.vcom[0].copy()
        q_pin[:3] = r_cm - c0
        # A base linear velocity v_lin (spacecraft frame) translates every body by R v_lin.
        R = quat_to_matrix(quat)
        v_pin[:3] = R.T @ (r_cm_dot - vc0)
        return q_pin, v_pin

    def inputs_to_pinocchio(self, u):
        """(tau_pin (nv,), fext) of our actuators u; fext is reused between calls."""
        u = np.asarray(u, dtype=float)
        if self.planar:
            f = np.array([u[0], u[1], 0.0])
            n = np.array([0.0, 0.0, u[2]])
            tau = u[3:]
        else:
            f, n, tau = u[:3], u[3:6], u[6:]
        tau_pin = np.zeros(self.nv)
        tau_pin[self.idx_v] = tau
        self._fext[1] = pin.Force(f, n + np.cross(self.root_com, f))
        return tau_pin, self._fext

    def normalized(self, q_pin):
        """q_pin with its quaternion and (cos, sin) pairs projected to unit norm."""
        q = np.array(q_pin, dtype=float)
        q[3:7] /= np.linalg.norm(q[3:7])
        c, s = q[self.idx_q], q[self.idx_q + 1]
        r = np.hypot(c, s)
        q[self.idx_q] = c / r
        q[self.idx_q + 1] = s / r
        return q

    def to_ours(self, q_pin, v_pin=None):
        """Our q (and v when v_pin is given) from a Pinocchio state.

        CM from ``pin.centerOfMass``, attitude from the root quaternion (planar:
        theta0 = atan2 of the rotation, in [-pi, pi]), joint angles by atan2
        (in [-pi, pi]; compare with :func:`wrap_angle` of the difference).
        """
        model, data = self.model, self.data
        qn = self.normalized(q_pin)
        theta = np.empty(len(self.idx_v))
        theta[self.cont] = np.arctan2(qn[self.idx_q + 1], qn[self.idx_q])
        theta[self.rev] = qn[self.idx_angle]
        if v_pin is None:
            com = pin.centerOfMass(model, data, qn)
        else:
            com = pin.centerOfMass(model, data, qn, np.asarray(v_pin, dtype=float))
        quat = qn[3:7]
        if self.planar:
            R = quat_to_matrix(quat)
            q = np.concatenate([com[:2], [np.arctan2(R[1, 0], R[0, 0])], theta])
        else:
            q = np.concatenate([com, quat, theta])
        if v_pin is None:
            return q
        v_pin = np.asarray(v_pin, dtype=float)
        vcom = data.vcom[0]
        if self.planar:
            v = np.concatenate([vcom[:2], [v_pin[5]], v_pin[self.idx_v]])
        else:
            v = np.concatenate([vcom, v_pin[3:6], v_pin[self.idx_v]])
        return q, v

    def velocity_map(self, q) -> np.ndarray:
        """A (nv_pin, nv) with v_pin = A v at configuration q (the map is linear in v)."""
        nv = self.robot.nv
        return np.column_stack([self.to_pinocchio(q, e)[1] for e in np.eye(nv)])

    # --------------------------------------------------------------- dynamics
    def aba(self, q_pin, v_pin, u):
        """Pinocchio's joint-space acceleration (nv_pin,) under our actuators u."""
        tau, fext = self.inputs_to_pinocchio(u)
        return pin.aba(self.model, self.data, q_pin, v_pin, tau, fext)

    def forward_dynamics(self, q, v, u) -> np.ndarray:
        """Our v_dot (robot.nv,) computed by Pinocchio's ABA."""
        q_pin, v_pin = self.to_pinocchio(q, v)
        a = self.aba(q_pin, v_pin, u).copy()
        pin.centerOfMass(self.model, self.data, q_pin, v_pin, a)
        acom = self.data.acom[0]
        if self.planar:
            return np.concatenate([acom[:2], [a[5]], a[self.idx_v]])
        return np.concatenate([acom, a[3:6], a[self.idx_v]])

    def mass_matrix(self, q_pin) -> np.ndarray:
        """Pinocchio's joint-space inertia (symmetrised from the upper triangle)."""
        M = pin.crba(self.model, self.data, q_pin)
        U = np.triu(M)
        return U + np.triu(M, 1).T

    def mass_matrix_ours(self, q) -> np.ndarray:
        """Pinocchio's inertia pulled back to our velocities: A^T M A."""
        q_pin, _ = self.to_pinocchio(q, np.zeros(self.robot.nv))
        A = self.velocity_map(q)
        return A.T @ self.mass_matrix(q_pin) @ A

    def kinetic_energy(self, q, v) -> float:
        q_pin, v_pin = self.to_pinocchio(q, v)
        return float(pin.computeKineticEnergy(self.model, self.data, q_pin, v_pin))

    def centroidal_momentum(self, q, v) -> tuple[np.ndarray, np.ndarray]:
        """(linear, angular about the system CM), world-aligned, from Pinocchio."""
        q_pin, v_pin = self.to_pinocchio(q, v)
        h = pin.computeCentroidalMomentum(self.model, self.data, q_pin, v_pin)
        return np.array(h.linear), np.array(h.angular)

    def frame_poses(self, q) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """{body or end-effector name: (p, R)} inertial, from ``data.oMf``."""
        q_pin, _ = self.to_pinocchio(q, np.zeros(self.robot.nv))
        pin.framesForwardKinematics(self.model, self.data, q_pin)
        return {n: (self.data.oMf[f].translation.copy(), self.data.oMf[f].rotation.copy())
                for n, f in self.frame_ids.items()}

    def configuration_rate_pin(self, q_pin, v_pin) -> np.ndarray:
        """d/dt q_pin for Pinocchio's own coordinates (the tangent map, by hand).

        Root: position rate ``R v_lin``, quaternion rate ``1/2 q (x) (omega, 0)``;
        continuous joints: ``(c, s)_dot = (-s, c) theta_dot`` (every joint continuous).  The raw (drifting)
        quaternion and (c, s) are differentiated, so their norms are invariants of
        the exact flow.  Written with scalars: numpy's small-array calls (np.cross
        alone is ~20 us) would dominate an integrator's right-hand side.
        """
        assert self.all_continuous, "configuration_rate_pin: every joint must be continuous"
        x, y, z, w = q_pin[3:7].tolist()
        vx, vy, vz, wx, wy, wz = v_pin[:6].tolist()
        q_dot = np.empty(self.nq)
        s = 2.0 / (x * x + y * y + z * z + w * w)  # R of the normalised quaternion
        q_dot[0] = (1 - s * (y * y + z * z)) * vx + s * (x * y - z * w) * vy + s * (x * z + y * w) * vz
        q_dot[1] = s * (x * y + z * w) * vx + (1 - s * (x * x + z * z)) * vy + s * (y * z - x * w) * vz
        q_dot[2] = s * (x * z - y * w) * vx + s * (y * z + x * w) * vy + (1 - s * (x * x + y * y)) * vz
        q_dot[3] = 0.5 * (w * wx + y * wz - z * wy)
        q_dot[4] = 0.5 * (w * wy + z * wx - x * wz)
        q_dot[5] = 0.5 * (w * wz + x * wy - y * wx)
        q_dot[6] = -0.5 * (x * wx + y * wy + z * wz)
        td = v_pin[6:]  # Pinocchio's joint order: (cos, sin) pairs from q_pin[7] on
        q_dot[7::2] = -q_pin[8::2] * td
        q_dot[8::2] = q_pin[7::2] * td
        return q_dot

    def state_derivative_pin(self, x_pin, u) -> np.ndarray:
        """d/dt (q_pin, v_pin) under our actuators u (Pinocchio's ABA at the projected q)."""
        nq = self.nq
        q_pin = x_pin[:nq]
        v_pin = x_pin[nq:]
        qn = q_pin.copy()
        qn[3:7] *= 1.0 / np.sqrt(qn[3:7] @ qn[3:7])
        c, s = q_pin[7::2], q_pin[8::2]
        r = 1.0 / np.sqrt(c * c + s * s)
        qn[7::2] = c * r
        qn[8::2] = s * r
        tau, fext = self.inputs_to_pinocchio(u)
        out = np.empty(nq + self.nv)
        out[nq:] = pin.aba(self.model, self.data, qn, v_pin, tau, fext)
        out[:nq] = self.configuration_rate_pin(q_pin, v_pin)
        return out
