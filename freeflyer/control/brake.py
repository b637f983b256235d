"""The joint-space brake of P&M §IV.1: arms held at home by a joint controller of their own.

"The manipulators remain in their home configuration as long as the final position of the object
is not in their fixed-base reachable workspace. During that period, a joint-space controller
acting as a brake, is used. When the object enters the reachable workspace of an end-effector, a
quintic trajectory is planned in the task space for that end-effector [...] During this phase, a
task-space control algorithm is applied."

:class:`JointBrake` is that joint-space controller: a decentralised PD on each held joint,

    tau_j = kp_j (theta_home,j - theta_j) - kd_j theta_dot_j,

outside the task-space law -- it uses no dynamics model, so the spacecraft's acceleration reaches
the arms as a disturbance the brake's stiffness resists, whatever the model error (the task-space
law's inversion, Eq. 24, would cancel it only as far as its masses are right). Its gains follow
from a bandwidth ``omega_b`` and a damping ratio ``zeta`` per joint,

    kp_j = I_j omega_b^2,   kd_j = 2 zeta I_j omega_b,

with ``I_j`` the joint's inertia with every other coordinate held (the diagonal H_jj of the
controller's mass matrix, Eq. 9, at the home configuration): a gain design from the nominal
inertia, not a model-based law.

:class:`BrakedController` wraps a task-space law (MB1, MB2, TJ): the law computes Q for every
coordinate -- its model sees the held joints as outputs held at home (the ``("joint", j)`` rows
of the scenario's :class:`~freeflyer.control.common.OutputSelection`), which is how its thruster
command accounts for the arms -- and the held joints' actuator torques are then the brake's.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from freeflyer.control.common import OutputSelection, Reference, allocate

__all__ = ["BRAKE_KINDS", "JointBrake", "BrakedController", "brake_gains", "locking_torques"]


def brake_gains(model, omega_b: float, zeta: float, q_home=None) -> tuple[np.ndarray, np.ndarray]:
    """Per-joint brake gains from a bandwidth and a damping ratio.

    Parameters
    ----------
    model : Robot -- the controller's model (its nominal masses: a gain design, not a law)
    omega_b : rad/s, the brake's natural frequency on every joint
    zeta : -, its damping ratio
    q_home : (nq,) configuration at which the inertias are taken (default: the model's home)

    Returns
    -------
    kp : (n_joints,) N m/rad -- ``I_j omega_b^2``
    kd : (n_joints,) N m s/rad -- ``2 zeta I_j omega_b``; ``I_j = H_jj`` (Eq. 9) at ``q_home``
    """
    q = model.home_configuration() if q_home is None else np.asarray(q_home, float)
    nb = model.nv - model.layout.n_joints
    inertia = np.diag(model.mass_matrix(q))[nb:]
    return inertia * omega_b ** 2, 2.0 * zeta * inertia * omega_b


@dataclass(frozen=True)
class JointBrake:
    """Decentralised joint PD holding joints at their home angles (P&M §IV.1's brake).

    Attributes
    ----------
    kp : (n_joints,) N m/rad, one per joint of the robot (description order)
    kd : (n_joints,) N m s/rad
    omega_b, zeta : rad/s and -, what the gains were designed from (for the record)
    """

    kp: np.ndarray
    kd: np.ndarray
    omega_b: float = float("nan")
    zeta: float = float("nan")

    @classmethod
    def design(cls, model, omega_b: float, zeta: float) -> "JointBrake":
        """The brake of bandwidth ``omega_b`` (rad/s) and damping ``zeta`` on ``model`` (:func:`brake_gains`)."""
        kp, kd = brake_gains(model, omega_b, zeta)
        return cls(kp, kd, float(omega_b), float(zeta))

    def torques(self, joints, theta, theta_dot, theta_home) -> np.ndarray:
        """Brake torques (N m) of ``joints`` (indices into the joint vector) at angles ``theta``
        and rates ``theta_dot`` (rad, rad/s; one per entry of ``joints``), holding ``theta_home``."""
        j = np.asarray(joints, int)
        return self.kp[j] * (np.asarray(theta_home, float) - theta) - self.kd[j] * np.asarray(theta_dot, float)


def locking_torques(plant, q, v, u, joints, actuator_offset: int) -> np.ndarray:
    """Torques (N m) on ``joints`` that give them zero acceleration on ``plant`` with the other
    actuators at ``u``: a locked joint's reaction, from the plant's dynamics (Eq. 10, 14).

    With ``v_dot = H^-1 (J_Q^T u - C)`` and the joint torques entering only their own rows of
    ``J_Q^T u`` (an internal torque does work on its joint angle alone), ``v_dot_b = 0`` is the
    linear system ``(H^-1)_bb tau_b = -[H^-1 (J_Q^T u_0 - C)]_b`` with ``u_0`` = ``u`` without them.

    Parameters
    ----------
    plant : Robot -- the true robot (the lock is mechanical: its reaction is physics)
    q, v : (nq,), (nv,) state (the system CM's position and velocity do not enter H, C)
    u : (nu,) actuator commands; the entries of ``joints`` are replaced
    joints : (k,) joint indices; ``actuator_offset`` the spacecraft actuators before the joints
    """
    nb = plant.nv - plant.layout.n_joints
    j = np.asarray(joints, int)
    u0 = np.clip(np.array(u, float), -plant.actuator_limits, plant.actuator_limits)  # what the thrusters apply
    u0[actuator_offset + j] = 0.0
    H_inv = np.linalg.inv(plant.mass_matrix(q))
    drift = H_inv @ (plant.actuator_jacobian(q).T @ u0 - plant.nonlinear_terms(q, v))
    rows = nb + j
    return np.linalg.solve(H_inv[np.ix_(rows, rows)], -drift[rows])


#: the brakes a scenario can use (``scenario.brake.kind``): what holds a joint at home
BRAKE_KINDS = {
    "locked": "the joint locked: its torque is the reaction that keeps it still (from the plant's dynamics), "
              "plus the PD for what the zero-order hold lets drift",
    "pd": "a decentralised joint PD (kp = I omega_b^2, kd = 2 zeta I omega_b) at the control rate, no model",
    "law": "no brake of its own: the task-space law's joint rows hold the joints (its model-based inversion)",
}


class BrakedController:
    """A task-space law with the joints it is told to hold (``("joint", j)`` output rows) braked
    by a :class:`JointBrake` instead: the torque-level controller protocol
    (:class:`freeflyer.control.protocol.Controller`).

    Parameters
    ----------
    law : a torque-level controller (MB1, MB2, TJ ...) -- computes Q for every coordinate
    brake : JointBrake -- the held joints' PD torques
    plant : Robot or None -- given: the joints are locked (:func:`locking_torques` on it, plus the
        PD); None: the PD alone
    """

    command_level = "generalized_force"

    def __init__(self, law, brake: JointBrake, plant=None):
        self.law = law
        self.model = law.model
        self.brake = brake
        self.plant = plant
        m = self.model
        self._nb = m.nv - m.layout.n_joints                 # base velocity coordinates
        self._nqb = m.nq - m.layout.n_joints                # base configuration coordinates
        self._na = len(m.actuator_names) - m.layout.n_joints  # spacecraft actuators before the joints

    def __getattr__(self, name):  # the law's own attributes (kp, euler_state ...) stay reachable
        if name == "law":
            raise AttributeError(name)
        return getattr(self.law, name)

    def __call__(self, t, q, v, sel: OutputSelection, ref: Reference, dt: float = 0.0):
        """The law's Q with the held joints' actuator torques replaced by the brake's; same
        signature and returns as :meth:`freeflyer.control.protocol.Controller.__call__`."""
        Q, e = self.law(t, q, v, sel, ref, dt)
        rows = [(k, i) for k, (kind, i) in enumerate(sel.rows) if kind == "joint"]
        if not rows:
            return Q, e
        m = self.model
        joints = np.array([i for _, i in rows], int)
        home = np.array([ref.y[k] for k, _ in rows])
        u = allocate(m, q, Q)
        tau = self.brake.torques(joints, q[self._nqb + joints], v[self._nb + joints], home)
        if self.plant is not None:
            tau = tau + locking_torques(self.plant, q, v, u, joints, self._na)
        u[self._na + joints] = tau
        return m.actuator_jacobian(q).T @ u, e
