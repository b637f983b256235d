"""Rotation helpers, symbolic (CasADi SX) and numeric (numpy).

Conventions
-----------
* ``T0`` maps spacecraft-frame components to inertial ones (P&M Eq. 13).
* Quaternions are Euler parameters (epsilon, n), scalar last: ``(x, y, z, w)``,
  as in P&M Eq. (30) and Appendix B; ``T0 = R(quat)``.
* Euler angles ``delta = (alpha, beta, gamma)`` follow Umetani & Yoshida,
  Appendix II: ``T0 = Rz(gamma) @ Ry(beta) @ Rx(alpha)``; they are singular at
  ``cos(beta) = 0`` (the representational singularity of P&M Fig. 2).
"""
from __future__ import annotations

import casadi as ca
import numpy as np

__all__ = [
    "skew",
    "rot_x",
    "rot_y",
    "rot_z",
    "rot_axis",
    "quat_to_matrix",
    "quat_rate",
    "euler_to_matrix",
    "euler_rate_matrix",
    "euler_to_quat",
    "np_rot_axis",
    "np_euler_to_matrix",
    "np_matrix_to_quat",
    "np_quat_to_matrix",
    "np_matrix_to_euler",
    "np_matrix_to_euler_near",
]


def skew(v):
    """Cross-product matrix [v]^x, so that ``skew(a) @ b == a x b``."""
    return ca.vertcat(
        ca.horzcat(0, -v[2], v[1]),
        ca.horzcat(v[2], 0, -v[0]),
        ca.horzcat(-v[1], v[0], 0),
    )


def rot_x(a):
    c, s = ca.cos(a), ca.sin(a)
    return ca.vertcat(ca.horzcat(1, 0, 0), ca.horzcat(0, c, -s), ca.horzcat(0, s, c))


def rot_y(a):
    c, s = ca.cos(a), ca.sin(a)
    return ca.vertcat(ca.horzcat(c, 0, s), ca.horzcat(0, 1, 0), ca.horzcat(-s, 0, c))


def rot_z(a):
    c, s = ca.cos(a), ca.sin(a)
    return ca.vertcat(ca.horzcat(c, -s, 0), ca.horzcat(s, c, 0), ca.horzcat(0, 0, 1))


def rot_axis(axis: np.ndarray, angle):
    """Rodrigues rotation about a constant unit ``axis`` (3,) by symbolic ``angle``.

    Axes along x, y or z give the elementary matrices so that the generated
    code carries no multiplications by zero.
    """
    axis = np.asarray(axis, dtype=float)
    for k, fn in enumerate((rot_x, rot_y, rot_z)):
        e = np.zeros(3)
        e[k] = 1.0
        if np.allclose(axis, e, atol=0, rtol=0):
            return fn(angle)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return ca.DM.eye(3) + ca.sin(angle) * ca.DM(K) + (1 - ca.cos(angle)) * ca.DM(K @ K)


def quat_to_matrix(quat):
    """T0 from a quaternion (x, y, z, w); normalised first so drift in the
    integrated state does not scale forces."""
    x, y, z, w = quat[0], quat[1], quat[2], quat[3]
    s = 1.0 / (x * x + y * y + z * z + w * w)
    return ca.vertcat(
        ca.horzcat(1 - 2 * s * (y * y + z * z), 2 * s * (x * y - z * w), 2 * s * (x * z + y * w)),
        ca.horzcat(2 * s * (x * y + z * w), 1 - 2 * s * (x * x + z * z), 2 * s * (y * z - x * w)),
        ca.horzcat(2 * s * (x * z - y * w), 2 * s * (y * z + x * w), 1 - 2 * s * (x * x + y * y)),
    )


def quat_rate(quat, omega_B):
    """Quaternion rate for a body-frame angular velocity: q_dot = 1/2 q (x) (omega, 0)."""
    eps = quat[0:3]
    n = quat[3]
    eps_dot = 0.5 * (n * omega_B + ca.cross(eps, omega_B))
    n_dot = -0.5 * ca.dot(eps, omega_B)
    return ca.vertcat(eps_dot, n_dot)


def euler_to_matrix(delta):
    """T0(delta) = Rz(gamma) Ry(beta) Rx(alpha), U&Y Appendix II."""
    return rot_z(delta[2]) @ rot_y(delta[1]) @ rot_x(delta[0])


def euler_to_quat(delta):
    """Quaternion (x, y, z, w) of T0 = Rz(gamma) Ry(beta) Rx(alpha), symbolic."""
    ha, hb, hg = 0.5 * delta[0], 0.5 * delta[1], 0.5 * delta[2]
    ca_, sa = ca.cos(ha), ca.sin(ha)
    cb, sb = ca.cos(hb), ca.sin(hb)
    cg, sg = ca.cos(hg), ca.sin(hg)
    return ca.vertcat(
        sa * cb * cg - ca_ * sb * sg,
        ca_ * sb * cg + sa * cb * sg,
        ca_ * cb * sg - sa * sb * cg,
        ca_ * cb * cg + sa * sb * sg,
    )


def euler_rate_matrix(delta):
    """S0(delta) of P&M Eq. (15): ``omega0_B = S0(delta) @ delta_dot``.

    For ``T0 = Rz(g) Ry(b) Rx(a)`` the body rate is
    ``e_x a_dot + Rx(a)^T e_y b_dot + Rx(a)^T Ry(b)^T e_z g_dot``.
    """
    a, b = delta[0], delta[1]
    ca_, sa = ca.cos(a), ca.sin(a)
    cb, sb = ca.cos(b), ca.sin(b)
    return ca.vertcat(
        ca.horzcat(1, 0, -sb),
        ca.horzcat(0, ca_, sa * cb),
        ca.horzcat(0, -sa, ca_ * cb),
    )


# ----------------------------------------------------------------------------- numeric

def np_rot_axis(axis, angle: float) -> np.ndarray:
    axis = np.asarray(axis, dtype=float)
    axis = axis / np.linalg.norm(axis)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def np_euler_to_matrix(delta) -> np.ndarray:
    a, b, g = delta
    return np_rot_axis([0, 0, 1], g) @ np_rot_axis([0, 1, 0], b) @ np_rot_axis([1, 0, 0], a)


def np_matrix_to_euler(R) -> np.ndarray:
    """Inverse of :func:`np_euler_to_matrix`, beta in [-pi/2, pi/2]."""
    R = np.asarray(R, dtype=float)
    # atan2 keeps full precision near beta = +-90 deg, where arcsin(-R20) loses ~eps/cos(beta)
    beta = np.arctan2(-R[2, 0], np.hypot(R[0, 0], R[1, 0]))
    alpha = np.arctan2(R[2, 1], R[2, 2])
    gamma = np.arctan2(R[1, 0], R[0, 0])
    return np.array([alpha, beta, gamma])


def np_matrix_to_euler_near(R, delta_ref) -> np.ndarray:
    """The Euler angles of ``R`` closest to ``delta_ref`` (3,): a continued Euler-angle history.

    Every rotation has two triples, ``(a, b, g)`` and ``(a + pi, pi - b, g + pi)``, each defined up
    to multiples of 2 pi per angle; :func:`np_matrix_to_euler` returns the one with ``|b| <= pi/2``.
    Taking, of both, the 2-pi shift nearest to the previous triple lets beta pass through +-90 deg
    instead of reflecting there -- what an Euler-angle controller integrating its own angles meets
    (P&M Fig. 2). At ``cos(beta) = 0`` only ``a -+ g`` is defined, so near it the nearest triple
    jumps with the noise in ``R``: the representational singularity itself.
    """
    ref = np.asarray(delta_ref, dtype=float)
    a, b, g = np_matrix_to_euler(R)
    best, best_d = None, np.inf
    for cand in (np.array([a, b, g]), np.array([a + np.pi, np.pi - b, g + np.pi])):
        cand = cand + 2 * np.pi * np.round((ref - cand) / (2 * np.pi))
        d = float(np.abs(cand - ref).max())
        if d < best_d:
            best, best_d = cand, d
    return best


def np_quat_to_matrix(quat) -> np.ndarray:
    x, y, z, w = np.asarray(quat, dtype=float) / np.linalg.norm(quat)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def np_matrix_to_quat(R) -> np.ndarray:
    """Unit quaternion (x, y, z, w) with w >= 0 (Shepperd's method)."""
    R = np.asarray(R, dtype=float)
    tr = np.trace(R)
    if tr > 0:
        s = 2.0 * np.sqrt(tr + 1.0)
        q = [(R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s, 0.25 * s]
    elif R[0, 0] > R[1, 1] and R[0, 0] > R[2, 2]:
        s = 2.0 * np.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2])
        q = [0.25 * s, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s, (R[2, 1] - R[1, 2]) / s]
    elif R[1, 1] > R[2, 2]:
        s = 2.0 * np.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2])
        q = [(R[0, 1] + R[1, 0]) / s, 0.25 * s, (R[1, 2] + R[2, 1]) / s, (R[0, 2] - R[2, 0]) / s]
    else:
        s = 2.0 * np.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1])
        q = [(R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, 0.25 * s, (R[1, 0] - R[0, 1]) / s]
    q = np.asarray(q)
    return q if q[3] >= 0 else -q
