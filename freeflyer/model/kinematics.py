"""Barycentric-vector kinematics of a multi-arm free-flyer (P&M §II, Appendix A).

All vectors here are body-fixed constants or CasADi SX expressions of the
joint angles ``theta``; positions are relative to the system CM and expressed
in the spacecraft frame, so attitude and CM translation never enter (that is
what makes H depend on theta only, P&M Eq. 9).
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from freeflyer.model.description import RobotDescription
from freeflyer.model.rotations import rot_axis, rot_x, rot_z, rot_y

__all__ = [
    "outboard_mass_ratios",
    "barycentric_vectors",
    "BodyKinematics",
    "body_kinematics",
    "RelativeVelocities",
]


def outboard_mass_ratios(link_masses, total_mass: float) -> np.ndarray:
    """Outboard mass ratios mu_i of one appendage, P&M Eq. (A4).

    Parameters
    ----------
    link_masses : (N_m,) array, kg
    total_mass : float, kg -- the whole system's mass M

    Returns
    -------
    (N_m + 1,) array -- mu_1 ... mu_{N_m}, and mu_{N_m+1} = 0
    """
    m = np.asarray(link_masses, dtype=float)
    return np.append(np.cumsum(m[::-1])[::-1] / total_mass, 0.0)


@dataclass(frozen=True)
class Barycentric:
    """Body-fixed barycentric vectors of one robot (P&M Eq. A1-A3).

    ``e0`` (3,) in the spacecraft frame; per appendage ``mu`` (N_m + 1 entries),
    ``e`` (N_m vectors) and ``v_tilde[i][k]``, the vector of link k that enters
    the CM position of link i (both 0-based), in link k's frame; ``l_tilde[k]`` is
    the vector of link k that enters the CM position of a body on another branch.
    Entries are numpy arrays for numeric masses or CasADi SX for symbolic ones.
    """

    e0: object
    r0_tilde: list
    mu: list
    e: list
    v_tilde: list
    l_tilde: list


def barycentric_vectors(desc: RobotDescription, masses=None) -> Barycentric:
    """Barycentric vectors, P&M Eq. (A1)-(A3).

    ``e_i = l_i (1 - mu_i) + r_i mu_{i+1}`` (A2), ``e_0 = sum_m r_0^(m) mu_1^(m)``
    (A3), and (A1): ``r_k - e_k`` for k < i, ``-e_i`` for k = i, ``l_k - e_k``
    for k > i.  With ``l`` pointing from a link CM to its inboard joint and
    ``r`` to its outboard joint these give Eq. (3)-(4) exactly.

    Parameters
    ----------
    desc : RobotDescription -- geometry
    masses : sequence of float or SX, optional -- body masses (spacecraft first, then the
        links in joint order); default the description's.  Symbolic masses let one
        derivation serve every mass perturbation (model uncertainty, FMU parameters).
    """
    if masses is None:
        masses = [desc.spacecraft.mass] + [link.mass for link in desc.links]
    M = sum(masses[1:], masses[0])
    link_masses = []
    k = 1
    for app in desc.appendages:
        link_masses.append(list(masses[k:k + len(app.links)]))
        k += len(app.links)
    mus, es, vts, lts, r0ts = [], [], [], [], []
    e0 = 0.0 * desc.appendages[0].r0
    for app, ms in zip(desc.appendages, link_masses):
        mu = _outboard(ms, M)
        e0 = e0 + app.r0 * mu[0]
        mus.append(mu)
    for app, mu in zip(desc.appendages, mus):
        n = len(app.links)
        e = [link.l * (1 - mu[k]) + link.r * mu[k + 1] for k, link in enumerate(app.links)]
        vt = [[(link.r - e[k]) if k < i else (-e[k] if k == i else link.l - e[k])
               for k, link in enumerate(app.links)] for i in range(n)]
        es.append(e)
        vts.append(vt)
        lts.append([link.l - e[k] for k, link in enumerate(app.links)])
        r0ts.append(app.r0 - e0)
    return Barycentric(e0=e0, r0_tilde=r0ts, mu=mus, e=es, v_tilde=vts, l_tilde=lts)


def _outboard(link_masses, total_mass):
    """Eq. (A4) for numeric or symbolic masses: [mu_1, ..., mu_N, 0]."""
    out = [0.0]
    acc = 0.0
    for m in reversed(link_masses):
        acc = acc + m
        out.append(acc / total_mass)
    return out[::-1]


@dataclass
class BodyKinematics:
    """Symbolic kinematics in the spacecraft frame, bodies in ``body_names`` order.

    Attributes
    ----------
    R_0b : list of SX (3, 3) -- body frame -> spacecraft frame (spacecraft: I)
    r_C : list of SX (3,) -- body CM relative to the system CM, P&M Eq. (3)-(4)
    r_frame : list of SX (3,) -- body frame origin (its joint) relative to the system CM
    z_axes : list of SX (3,) -- joint axes in the spacecraft frame, q order
    chain : list of list[int] -- joint indices (in q order) from the spacecraft to each body
    r_ee : list of SX (3,) -- end-effector points relative to the system CM
    ee_body : list[int] -- body index carrying each end effector
    """

    R_0b: list
    r_C: list
    r_frame: list
    z_axes: list
    chain: list
    r_ee: list
    ee_body: list


def _vec(x):
    """A 3-vector of floats or of SX scalars as an SX column."""
    if isinstance(x, np.ndarray) and x.dtype != object:
        return ca.DM(x)
    return ca.vertcat(*[x[i] for i in range(3)])


def _mount_rotation(rpy: np.ndarray):
    return rot_z(float(rpy[2])) @ rot_y(float(rpy[1])) @ rot_x(float(rpy[0]))


def body_kinematics(desc: RobotDescription, theta: ca.SX, masses=None) -> BodyKinematics:
    """CM positions by the barycentric sums of P&M Eq. (3)-(4), link rotations,
    joint axes (Eq. 7) and end-effector points, all in the spacecraft frame.
    ``masses`` as in :func:`barycentric_vectors` (symbolic allowed)."""
    bary = barycentric_vectors(desc, masses)
    R_0b = [ca.SX.eye(3)]
    chain = [[]]
    z_axes = []
    R_links = []  # per appendage, list of SX rotations
    j = 0
    for app in desc.appendages:
        R_parent = _mount_rotation(app.mount_rpy)
        Rs = []
        ids = []
        for link in app.links:
            R_i = R_parent @ rot_x(link.twist) @ rot_axis(link.axis, theta[j])
            Rs.append(R_i)
            z_axes.append(R_i @ ca.DM(link.axis))
            ids = ids + [j]
            chain.append(list(ids))
            R_0b.append(R_i)
            R_parent = R_i
            j += 1
        R_links.append(Rs)

    # Eq. (3): r_C0 = e0_tilde + sum_m sum_k l_tilde_k^(m), e0_tilde = -e0.
    def branch_sum(m):
        return sum((R_links[m][k] @ _vec(bary.l_tilde[m][k]) for k in range(len(R_links[m]))), ca.SX.zeros(3))

    branch = [branch_sum(m) for m in range(len(desc.appendages))]
    r_C = [-_vec(bary.e0) + sum(branch, ca.SX.zeros(3))]
    r_frame = [r_C[0]]
    r_ee, ee_body = [], []
    body = 1
    for m, app in enumerate(desc.appendages):
        others = sum((branch[jj] for jj in range(len(branch)) if jj != m), ca.SX.zeros(3))
        for i, link in enumerate(app.links):
            # Eq. (4): r_Ci = r0_tilde + sum_{j != m} sum_k l_tilde + sum_k v_tilde_ki
            own = sum((R_links[m][k] @ _vec(bary.v_tilde[m][i][k]) for k in range(len(app.links))), ca.SX.zeros(3))
            r_ci = _vec(bary.r0_tilde[m]) + others + own
            r_C.append(r_ci)
            r_frame.append(r_ci + R_links[m][i] @ ca.DM(link.l))
            body += 1
        last = app.links[-1]
        r_ee.append(r_C[-1] + R_links[m][-1] @ ca.DM(last.r))
        ee_body.append(body - 1)
    return BodyKinematics(R_0b=R_0b, r_C=r_C, r_frame=r_frame, z_axes=z_axes, chain=chain,
                          r_ee=r_ee, ee_body=ee_body)


class RelativeVelocities:
    """P&M Eq. (5)-(7): velocities relative to the system CM, spacecraft-frame components, shared
    by both model cores (the papers' Lagrangian one and the recursive one). Needs ``omega3``
    (3,), ``theta`` / ``theta_dot`` (K,) symbols and ``kin`` (:class:`BodyKinematics`)."""

    def _point_velocity(self, r_B):
        """Velocity of a point r_B(theta) (spacecraft frame) relative to the system CM."""
        return ca.cross(self.omega3, r_B) + ca.jacobian(r_B, self.theta) @ self.theta_dot

    def _body_rate(self, body):
        """Angular velocity of ``body``: the spacecraft rate plus the joint rates of its chain."""
        rate = self.omega3
        for j in self.kin.chain[body]:
            rate = rate + self.kin.z_axes[j] * self.theta_dot[j]
        return rate
