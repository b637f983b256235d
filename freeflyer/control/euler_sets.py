"""Switching the Euler-angle set near the representational singularity, P&M §III ("To avoid this
situation, a different set of Euler angles must be used at such points"; "The latter can be avoided
by switching to a different set of Euler angles", after Eq. 21).

The project's Euler angles are ``T0 = Rz(gamma) Ry(beta) Rx(alpha)`` (Eq. 15), singular where
``cos(beta) = 0``: the spacecraft's body x axis along the inertial +-z axis. A *different set* is
the same sequence taken from a rotated reference frame I' (``T0 = R_set E(delta')``, ``R_set``
constant): its singularity is the body x axis along ``+-R_set e_z``, another attitude. The body
rate is unchanged (``omega0_B = S0(delta') delta'_dot``, the same S0 of Eq. 15, because R_set is
constant), and a free-flyer in zero gravity has the same equations of motion in I' as in I, so the
controller's generated Euler-angle model (H_delta, C_delta, J_q_hat of Eq. 18-21) applies unchanged
to the state and the desired outputs expressed in I'. :class:`EulerSetSwitch` does that
bookkeeping: when the active set comes within ``margin`` of its singularity it picks, of the
candidate sets, the one farthest from its own singularity (and whose pointing rows are far from
theirs), rotates the state and the reference into it, and rotates the translational generalized
force back (the body-frame torques and joint torques are frame-free).
"""
from __future__ import annotations

import numpy as np

from freeflyer.control.common import ControlError, OutputSelection, Reference
from freeflyer.model.rotations import np_matrix_to_euler_near, np_matrix_to_quat, np_quat_to_matrix, np_rot_axis

__all__ = ["EULER_SETS", "EulerSetSwitch", "euler_rate_matrix_np", "euler_rate_matrix_dot_np"]

#: The candidate reference frames R_set (T0 = R_set E(delta')): I itself, and I turned so that its
#: z axis lies along inertial x, and along inertial y. Their singular body-x directions (R_set e_z)
#: are mutually orthogonal, so at most one is near any attitude.
EULER_SETS = (np.eye(3), np_rot_axis([0, 1, 0], np.pi / 2), np_rot_axis([1, 0, 0], -np.pi / 2))


def euler_rate_matrix_np(delta) -> np.ndarray:
    """S0(delta) (3, 3) of P&M Eq. (15) for T0 = Rz(gamma) Ry(beta) Rx(alpha): omega0_B = S0 delta_dot."""
    a, b = delta[0], delta[1]
    return np.array([[1, 0, -np.sin(b)], [0, np.cos(a), np.sin(a) * np.cos(b)],
                     [0, -np.sin(a), np.cos(a) * np.cos(b)]])


def euler_rate_matrix_dot_np(delta, delta_dot) -> np.ndarray:
    """dS0/dt (3, 3) along delta_dot (rad/s)."""
    a, b = delta[0], delta[1]
    sa, ca_, sb, cb = np.sin(a), np.cos(a), np.sin(b), np.cos(b)
    dA = np.array([[0, 0, 0], [0, -sa, ca_ * cb], [0, -ca_, -sa * cb]])
    dB = np.array([[0, 0, -cb], [0, 0, -sa * sb], [0, 0, -ca_ * sb]])
    return dA * delta_dot[0] + dB * delta_dot[1]


def _boresight(az, el):
    return np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])


def _pointing(b):
    return np.array([np.arctan2(b[1], b[0]), np.arctan2(b[2], np.hypot(b[0], b[1]))])


class EulerSetSwitch:
    """The active Euler-angle set of one controller and the change of frame into it.

    Parameters
    ----------
    model : Robot -- the controller's model (spatial); its ``task_row_index`` names the rows
    margin_deg : the active set is left when beta' comes within this many degrees of +-90 deg
        (|cos beta'| < sin(margin)); at most 45 deg so that the new set is at least as far from its
        own singularity as the old one is from its

    Attributes
    ----------
    active : index into :data:`EULER_SETS` of the set in use
    switches : list of (t in s, set index) of every switch made
    """

    def __init__(self, model, margin_deg: float = 20.0):
        self.model = model
        self.sin_margin = float(np.sin(np.radians(margin_deg)))
        self.active = 0
        self.switches: list[tuple[float, int]] = []
        self._kinds = {}
        for name, rows in model.task_row_index.items():
            kind = ("position" if name.endswith("_position") else "spacecraft_attitude"
                    if name == "spacecraft_attitude" else "pointing" if name.endswith("_pointing") else name)
            for k, i in enumerate(rows):
                self._kinds[i] = (name, kind, k)

    def _singularity_distance(self, R_set, T0, boresights) -> float:
        """min over the body x axis and the pointing boresights of 1 - |n . b| (n = R_set e_z): how far
        the set is from its own singular directions (0 = singular)."""
        n = R_set[:, 2]
        return min([1.0 - abs(n @ T0[:, 0])] + [1.0 - abs(n @ b) for b in boresights])

    def update(self, t, T0, boresights) -> bool:
        """Switch the active set if it is within the margin; True when the set changed.
        ``boresights`` () -> list of (3,) inertial boresights of the pointing rows (called only then)."""
        x_b = T0[:, 0]
        if abs(EULER_SETS[self.active][:, 2] @ x_b) < np.sqrt(1.0 - self.sin_margin ** 2):
            return False   # |sin(beta')| below cos(margin): far enough from the singularity
        boresights = boresights()
        best = max(range(len(EULER_SETS)), key=lambda s: self._singularity_distance(EULER_SETS[s], T0, boresights))
        if best == self.active:
            return False
        self.active = best
        self.switches.append((float(t), best))
        return True

    def rotate_state(self, q, v, R):
        """(q', v') in frame I' of R (T0 = R T0'): position and velocity of the CM rotated, attitude
        T0' = R^T T0; body rate and joints unchanged."""
        q2, v2 = q.copy(), v.copy()
        q2[:3] = R.T @ q[:3]
        v2[:3] = R.T @ v[:3]
        q2[3:7] = np_matrix_to_quat(R.T @ np_quat_to_matrix(q[3:7]))
        return q2, v2

    def rotate_reference(self, sel: OutputSelection, ref: Reference, R, delta_near) -> Reference:
        """The desired outputs of ``sel`` expressed in I' (position triples R^T y; the spacecraft's
        Euler angles of R^T T0_des with rates from its body rate, Eq. 15; pointing angles of the
        boresight R^T b, rates by central differences over 1e-4 s of the quadratic in time)."""
        y, yd, ydd = ref.y.copy(), ref.y_dot.copy(), ref.y_ddot.copy()
        blocks: dict[str, list[tuple[int, int]]] = {}
        for k, (kind, i) in enumerate(sel.rows):
            if kind != "task":
                continue
            if i not in self._kinds:
                raise ControlError(f"MB1 Euler-set switching: task row {i} is not a known output")
            name, row_kind, offset = self._kinds[i]
            blocks.setdefault(name, []).append((offset, k))
        for name, members in blocks.items():
            ks = [k for _, k in sorted(members)]
            row_kind = self._kinds[sel.rows[ks[0]][1]][1]
            if row_kind == "position":
                if len(ks) != 3:
                    raise ControlError(f"MB1 Euler-set switching: {name} needs all 3 rows selected")
                for arr in (y, yd, ydd):
                    arr[ks] = R.T @ arr[ks]
            elif row_kind == "spacecraft_attitude":
                if ref.attitude is None:
                    raise ControlError("MB1 Euler-set switching: the scenario gives no desired quaternion and body "
                                       "rate (Reference.attitude) to carry the desired attitude into another set")
                quat, w, w_dot = ref.attitude
                d = np_matrix_to_euler_near(R.T @ np_quat_to_matrix(quat), delta_near)
                S0 = euler_rate_matrix_np(d)
                d_dot = np.linalg.solve(S0, w)
                d_ddot = np.linalg.solve(S0, w_dot - euler_rate_matrix_dot_np(d, d_dot) @ d_dot)
                y[ks], yd[ks], ydd[ks] = d, d_dot, d_ddot
            elif row_kind == "pointing":
                if len(ks) != 2:
                    raise ControlError(f"MB1 Euler-set switching: {name} needs both pointing rows selected")
                h = 1e-4

                def g(s):
                    return _pointing(R.T @ _boresight(*(y[ks] + yd[ks] * s + 0.5 * ydd[ks] * s * s)))

                gm, g0, gp = g(-h), g(0.0), g(h)
                dm, dp = (np.pi - (np.pi - (g0 - gm)) % (2 * np.pi)), (np.pi - (np.pi - (gp - g0)) % (2 * np.pi))
                y[ks], yd[ks], ydd[ks] = g0, (dp + dm) / (2 * h), (dp - dm) / (h * h)
            else:
                raise ControlError(f"MB1 Euler-set switching: cannot carry output {name!r} into another Euler set")
        return Reference(y, yd, ydd, attitude=ref.attitude)

    def boresights(self, sel: OutputSelection, y_meas_I):
        """Boresight unit vectors (inertial) of the pointing rows of ``sel`` from their measured values."""
        out, seen = [], set()
        for k, (kind, i) in enumerate(sel.rows):
            if kind == "task" and self._kinds.get(i, ("", "", 0))[1] == "pointing" and self._kinds[i][0] not in seen:
                name = self._kinds[i][0]
                seen.add(name)
                rows = self.model.task_row_index[name]
                out.append(_boresight(*y_meas_I[rows]))
        return out

