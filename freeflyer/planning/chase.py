"""Chase and capture trajectory planning (P&M §IV.1, Eq. 40-43).

The spacecraft motion is planned axis by axis as *parabolic* profiles
(constant acceleration, coast, constant deceleration) in the spacecraft frame
at initial time and mapped to inertial space with Eq. (43).  End-effectors get
a quintic task-space segment (Craig) once the object enters their fixed-base
reachable workspace.

Conventions
-----------
* ``_B`` names are components in the spacecraft frame *at initial time*
  (the paper's left superscript 0); ``_I`` names are inertial.  The origin of
  the initial spacecraft frame is the spacecraft CM at t = 0.
* ``T0_0`` maps initial-spacecraft-frame components to inertial ones
  (P&M Eq. 13 at t = 0).
* Times are measured from the start of the plan (t = 0); SI units, radians.

Only numpy is used; everything here is a pure function or a frozen dataclass.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

__all__ = [
    "PlanningError",
    "ParabolicProfile",
    "plan_parabolic",
    "chase_final_state",
    "ChasePlan",
    "plan_chase",
    "QuinticSegment",
    "first_time_in_reach",
]


class PlanningError(ValueError):
    """A requested plan does not exist (or its inputs are invalid)."""


def _g(x) -> str:
    """Short numeric formatting for error messages."""
    a = np.asarray(x, dtype=float)
    if a.ndim == 0:
        return f"{float(a):.6g}"
    return "[" + ", ".join(f"{v:.6g}" for v in a.ravel()) + "]"


# --------------------------------------------------------------------------
# Parabolic (accelerate - coast - decelerate) profile, Eq. (42)
# --------------------------------------------------------------------------


@dataclass(frozen=True)
class ParabolicProfile:
    """One-axis accelerate / coast / decelerate profile, P&M §IV.1.

    Segments (``s = sign(a1)``; ``a1`` and ``a2`` carry the same sign for the paper's
    accelerate / decelerate plan, opposite signs for a replan that pushes the same way twice)::

        0  <= t <= t1 : acceleration  +a1   (velocity v0 -> vc = v0 + a1 t1)
        t1 <= t <= t2 : acceleration  0     (coast at vc)
        t2 <= t <= tf : acceleration  -a2   (velocity vc -> vf)
        t  >  tf      : acceleration  0     (hold the final velocity vf)
        t  <  0       : acceleration  0     (constant-velocity extrapolation with v0)

    i.e. ``a2`` is the *deceleration*, as in P&M Eq. (42a).  The last segment
    is written backwards from (xf, vf), so ``evaluate(tf)`` returns ``xf`` and
    ``vf`` exactly; position and velocity are continuous at t1 and t2 to
    rounding of the root of Eq. (42b).

    Attributes
    ----------
    x0, v0 : float -- initial position (m or rad) and velocity
    xf, vf : float -- final position and velocity, reached at ``tf``
    t1, t2, tf : float, s -- end of acceleration, start of deceleration, final time
    a1, a2 : float -- signed acceleration and deceleration (same sign)
    axis : str -- a name used in messages
    """

    x0: float
    v0: float
    xf: float
    vf: float
    t1: float
    t2: float
    tf: float
    a1: float
    a2: float
    axis: str = "x"

    def __post_init__(self):
        if not (0.0 <= self.t1 <= self.t2 <= self.tf):
            raise PlanningError(
                f"ParabolicProfile for axis {self.axis}: need 0 <= t1 <= t2 <= tf, "
                f"got t1={_g(self.t1)}, t2={_g(self.t2)}, tf={_g(self.tf)}"
            )

    @property
    def v_coast(self) -> float:
        """Coast velocity ``vc = v0 + a1 t1``."""
        return self.v0 + self.a1 * self.t1

    def evaluate(self, t):
        """Position, velocity, acceleration at time(s) ``t``.

        Parameters
        ----------
        t : float or array, s

        Returns
        -------
        pos, vel, acc : arrays of ``np.shape(t)``
        """
        if np.ndim(t) == 0:
            return tuple(np.asarray(c) for c in self._evaluate_scalar(float(t)))
        t = np.asarray(t, dtype=float)
        x0, v0, xf, vf = self.x0, self.v0, self.xf, self.vf
        t1, t2, tf, a1, a2 = self.t1, self.t2, self.tf, self.a1, self.a2
        vc = self.v_coast
        x1 = x0 + v0 * t1 + 0.5 * a1 * t1**2

        tau1 = t
        tauc = t - t1
        taud = tf - t  # time to go, for the backward-written deceleration

        conds = [t < 0.0, t <= t1, t <= t2, t <= tf]
        pos = np.select(
            conds,
            [x0 + v0 * t, x0 + v0 * tau1 + 0.5 * a1 * tau1**2, x1 + vc * tauc,
             xf - vf * taud - 0.5 * a2 * taud**2],
            default=xf + vf * (t - tf),
        )
        vel = np.select(
            conds,
            [np.full_like(t, v0), v0 + a1 * tau1, np.full_like(t, vc), vf + a2 * taud],
            default=vf,
        )
        acc = np.select(
            conds,
            [np.zeros_like(t), np.full_like(t, a1), np.zeros_like(t), np.full_like(t, -a2)],
            default=0.0,
        )
        return pos, vel, acc

    def _evaluate_scalar(self, t: float):
        """The same piecewise formulas for one time (the closed loop asks once per step)."""
        x0, v0, xf, vf = self.x0, self.v0, self.xf, self.vf
        t1, t2, tf, a1, a2 = self.t1, self.t2, self.tf, self.a1, self.a2
        if t < 0.0:
            return x0 + v0 * t, v0, 0.0
        if t <= t1:
            return x0 + v0 * t + 0.5 * a1 * t * t, v0 + a1 * t, a1
        vc = self.v_coast
        if t <= t2:
            return x0 + v0 * t1 + 0.5 * a1 * t1 * t1 + vc * (t - t1), vc, 0.0
        if t <= tf:
            taud = tf - t
            return xf - vf * taud - 0.5 * a2 * taud * taud, vf + a2 * taud, -a2
        return xf + vf * (t - tf), vf, 0.0


def _solve_direction(x0, v0, xf, vf, tf, a1, a2):
    """Roots of Eq. (42b) for signed (a1, a2); returns (t1, t2) or a reason string."""
    w = v0 - vf
    a = 0.5 * (a1 + a1**2 / a2)
    b = -a1 * tf + w * a1 / a2
    c = (xf - x0 - v0 * tf) + 0.5 * w**2 / a2
    disc = b * b - 4.0 * a * c
    if disc < 0.0:
        # 1e-12: rounding of b*b - 4ac when the profile is exactly triangular
        if disc >= -1e-12 * b * b:
            disc = 0.0
        else:
            return f"discriminant < 0 (b^2 - 4ac = {_g(disc)})"
    sq = np.sqrt(disc)
    # numerically stable pair of roots
    q = -0.5 * (b + np.copysign(sq, b)) if b != 0.0 else -0.5 * sq
    roots = sorted({q / a, (c / q) if q != 0.0 else q / a})
    eps = 1e-9 * tf  # root rounding near a double root is ~sqrt(machine eps)
    reasons = []
    for t1 in roots:  # smaller root first (P&M: "to minimize energy consumption")
        t2 = (vf - v0 - a1 * t1) / a2 + tf  # Eq. (42a), general v0
        if t1 < -eps:
            reasons.append(f"t1 = {_g(t1)} < 0")
        elif t1 > tf + eps:
            reasons.append(f"t1 = {_g(t1)} > tf")
        elif t2 > tf + eps:
            reasons.append(f"t2 = {_g(t2)} > tf (t1 = {_g(t1)})")
        elif t2 < t1 - eps:
            reasons.append(f"t1 = {_g(t1)} > t2 = {_g(t2)}")
        else:
            t1c = min(max(t1, 0.0), tf)
            t2c = min(max(t2, t1c), tf)
            return float(t1c), float(t2c)
    return "; ".join(reasons)


def plan_parabolic(x0, v0, xf, vf, tf, a1, a2, *, axis: str = "x") -> ParabolicProfile:
    """Two-point accelerate / coast / decelerate plan for one axis, P&M Eq. (42).

    Finds ``0 <= t1 <= t2 <= tf`` such that accelerating at ``a1`` until
    ``t1``, coasting, and decelerating at ``a2`` from ``t2`` moves the axis from
    (``x0``, ``v0``) at t = 0 to (``xf``, ``vf``) at ``tf``.

    Derivation (general v0).  With ``vc = v0 + a1 t1``, ``vf = vc - a2 (tf - t2)``
    gives Eq. (42a)::

        t2 = (vf - v0 - a1 t1) / a2 + tf

    and ``x(tf) = xf`` gives the quadratic (42b) ``a t1^2 + b t1 + c = 0``,
    with ``w = v0 - vf``::

        a = 0.5 (a1 + a1^2 / a2)
        b = -a1 tf + w a1 / a2
        c = (xf - x0 - v0 tf) + 0.5 w^2 / a2

    Reading of the paper.  This is Eq. (42a-c) written in the frame that
    translates with the initial spacecraft velocity ^0v_0(0): there ``x0 = 0``,
    ``v0 = 0``, ``vf = ^0v_obj(0)`` (Eq. 41 minus ^0v_0(0)) and
    ``xf - v0 tf = ^0x_obj(0) + ^0v_obj(0) tf + ^0r`` (Eq. 40 minus
    ^0v_0(0) tf), which reproduces the paper's a, b and (42a) term by term.
    The only disagreement is the sign of ^0r in (42c) ("- ^0r") against
    Eq. (40) ("+ ^0r"); we take Eq. (40) as authoritative, with ^0r the
    vector from the object to the spacecraft CM (see ``chase_final_state``),
    and pass the final position itself as ``xf``, so that sign never enters.

    Root choice.  The vertex of (42b), ``t1* = (a2 tf - w) / (a1 + a2)``, is
    exactly where ``t2 = t1``; the larger root therefore always has
    ``t2 < t1`` (a coast of negative length) unless it is a double root, and
    the smaller root is the physical one -- the paper's "smaller positive
    root".  We take the smallest root that satisfies ``0 <= t1 <= t2 <= tf``.

    Direction.  ``a1`` and ``a2`` are magnitudes; the signed acceleration is
    ``sign(D) a1`` with ``D = xf - x0 - v0 tf``, the displacement required
    relative to drifting at ``v0`` (``D = 0`` counts as positive).  If that
    direction is infeasible the opposite one is tried (needed e.g. for
    ``D = 0`` with ``vf != v0``); if both fail, PlanningError names the
    reason found for the primary direction.

    Parameters
    ----------
    x0, v0 : float -- initial position (m or rad) and velocity (m/s or rad/s)
    xf, vf : float -- required position and velocity at ``tf``
    tf : float, s -- final time, > 0
    a1 : float -- maximum acceleration magnitude, > 0
    a2 : float -- maximum deceleration magnitude, > 0 (the paper uses 0.2 a1, 0.5 a1)
    axis : str -- name of the axis, for messages

    Returns
    -------
    ParabolicProfile

    Raises
    ------
    PlanningError
        Non-finite inputs, ``tf <= 0``, ``a1 <= 0``, ``a2 <= 0``, negative
        discriminant, or no root with ``0 <= t1 <= t2 <= tf``.
    """
    vals = dict(x0=x0, v0=v0, xf=xf, vf=vf, tf=tf, a1=a1, a2=a2)
    described = ", ".join(f"{k}={_g(v)}" for k, v in vals.items())

    def fail(reason):
        return PlanningError(f"infeasible parabolic plan for axis {axis}: {reason} with {described}")

    try:
        x0, v0, xf, vf, tf, a1, a2 = (float(v) for v in vals.values())
    except (TypeError, ValueError) as exc:
        raise fail(f"non-scalar input ({exc})") from None
    if not all(np.isfinite([x0, v0, xf, vf, tf, a1, a2])):
        raise fail("non-finite input")
    if tf <= 0.0:
        raise fail("tf must be > 0")
    if a1 <= 0.0:
        raise fail("a1 must be > 0 (a magnitude; the sign is chosen from the displacement)")
    if a2 <= 0.0:
        raise fail("a2 must be > 0 (a magnitude; the sign is chosen from the displacement)")

    s = 1.0 if (xf - x0 - v0 * tf) >= 0.0 else -1.0
    primary = _solve_direction(x0, v0, xf, vf, tf, s * a1, s * a2)
    if not isinstance(primary, str):
        return ParabolicProfile(x0, v0, xf, vf, primary[0], primary[1], tf, s * a1, s * a2, axis)
    other = _solve_direction(x0, v0, xf, vf, tf, -s * a1, -s * a2)
    if not isinstance(other, str):
        return ParabolicProfile(x0, v0, xf, vf, other[0], other[1], tf, -s * a1, -s * a2, axis)
    # A replan from a moving state may need both segments to push the same way (e.g. brake,
    # coast, brake again): the same quadratic with the last segment's sign flipped.
    for sa1, sa2 in ((s, -s), (-s, s)):
        mixed = _solve_direction(x0, v0, xf, vf, tf, sa1 * a1, sa2 * a2)
        if not isinstance(mixed, str):
            return ParabolicProfile(x0, v0, xf, vf, mixed[0], mixed[1], tf, sa1 * a1, sa2 * a2, axis)
    raise fail(f"{primary} (and reversed direction: {other})")


# --------------------------------------------------------------------------
# Chase: final state (Eq. 40-41) and inertial plan (Eq. 43)
# --------------------------------------------------------------------------


def chase_final_state(x_obj0_B, v_obj0_B, v0_B, tf, standoff):
    """Final spacecraft CM position and velocity for the chase, P&M Eq. (40)-(41).

    ``^0x_f = ^0x_obj(0) + [^0v_obj(0) + ^0v_0(0)] tf + ^0r``   (40)
    ``^0v_f = ^0v_obj(0) + ^0v_0(0)``                           (41)

    The object drifts at constant velocity; ``x_obj_tf = ^0x_obj(0) +
    [^0v_obj(0) + ^0v_0(0)] tf`` is its position at ``tf`` relative to the
    spacecraft CM at t = 0.  ``^0r`` is the position of the spacecraft CM
    relative to the object at ``tf``: it lies on the line from the initial
    spacecraft CM to ``x_obj_tf`` and points *from the object back towards
    the initial CM*, ``^0r = -standoff * x_obj_tf / |x_obj_tf|``, so the
    spacecraft stops ``standoff`` short of the object (and moves away from it
    if the object is already closer than ``standoff``).  ``v_obj0_B`` is the
    object's velocity relative to the spacecraft CM, as Eq. (40) uses it
    (no frame-rotation term).

    Parameters
    ----------
    x_obj0_B : (d,) array, m -- object position relative to the spacecraft CM at t = 0
    v_obj0_B : (d,) array, m/s -- object velocity relative to the spacecraft at t = 0
    v0_B : (d,) array, m/s -- spacecraft CM velocity at t = 0
    tf : float, s -- chase final time, > 0
    standoff : float, m -- |^0r| >= 0, chosen so the manipulators reach the object

    Returns
    -------
    xf_B, vf_B : (d,) arrays, components in the initial spacecraft frame
    """
    x_obj0_B, v_obj0_B, v0_B = (np.atleast_1d(np.asarray(v, dtype=float)) for v in (x_obj0_B, v_obj0_B, v0_B))
    described = (f"x_obj0_B={_g(x_obj0_B)}, v_obj0_B={_g(v_obj0_B)}, v0_B={_g(v0_B)}, "
                 f"tf={_g(tf)}, standoff={_g(standoff)}")
    if not (x_obj0_B.shape == v_obj0_B.shape == v0_B.shape and x_obj0_B.ndim == 1):
        raise PlanningError(f"chase_final_state: vectors must share one shape (d,) with {described}")
    tf, standoff = float(tf), float(standoff)
    if not (np.isfinite(tf) and tf > 0.0):
        raise PlanningError(f"chase_final_state: tf must be > 0 with {described}")
    if not (np.isfinite(standoff) and standoff >= 0.0):
        raise PlanningError(f"chase_final_state: standoff must be >= 0 with {described}")
    vf_B = v_obj0_B + v0_B  # Eq. (41)
    x_obj_tf = x_obj0_B + vf_B * tf
    dist = np.linalg.norm(x_obj_tf)
    if standoff > 0.0 and dist <= 1e-12 * max(1.0, standoff):
        raise PlanningError(
            f"chase_final_state: object at tf coincides with the initial spacecraft CM, "
            f"direction of ^0r undefined with {described}"
        )
    r_B = -standoff * x_obj_tf / dist if standoff > 0.0 else np.zeros_like(x_obj_tf)
    return x_obj_tf + r_B, vf_B  # Eq. (40)


def _rodrigues(axis, angle):
    """(n, 3, 3) rotation matrices about unit ``axis`` by ``angle`` (n,)."""
    k = np.asarray(axis, dtype=float)
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    s = np.sin(angle)[:, None, None]
    c = np.cos(angle)[:, None, None]
    return np.eye(3) + s * K + (1.0 - c) * (K @ K)


@dataclass(frozen=True, eq=False)
class ChasePlan:
    """Spacecraft chase trajectory: per-axis parabolic profiles mapped by Eq. (43).

    Attributes
    ----------
    x0_I : (d,) array, m -- inertial spacecraft CM position at t = 0
    T0_0 : (d, d) array -- initial spacecraft frame -> inertial
    translation : tuple of d ParabolicProfile -- ^0x(t) per axis, initial frame
    rotation : ParabolicProfile -- ^0theta(t), angle about ``rot_axis_B`` from the initial attitude
    theta_ref : float, rad -- theta(0): the planar attitude, 0 in the spatial case
    rot_axis_B : (3,) array or None -- unit rotation axis (None in the planar case: z)
    xf_B, vf_B : (d,) arrays -- Eq. (40)-(41) targets in the initial frame
    """

    x0_I: np.ndarray
    T0_0: np.ndarray
    translation: tuple
    rotation: ParabolicProfile
    theta_ref: float
    rot_axis_B: np.ndarray | None
    xf_B: np.ndarray
    vf_B: np.ndarray

    @property
    def dim(self) -> int:
        return len(self.translation)

    def evaluate(self, t):
        """Inertial spacecraft CM position, velocity, acceleration, Eq. (43).

        ``x(t) = x(0) + T0(0) ^0x(t)``; velocity and acceleration are
        ``T0(0) ^0v(t)`` and ``T0(0) ^0a(t)``.

        Parameters
        ----------
        t : float or (n,) array, s

        Returns
        -------
        pos, vel, acc : (n, d) arrays (``(d,)`` for scalar ``t``), inertial
        """
        if np.ndim(t) == 0:
            p, v, a = (np.array(c) for c in zip(*(prof._evaluate_scalar(float(t)) for prof in self.translation)))
            return self.x0_I + self.T0_0 @ p, self.T0_0 @ v, self.T0_0 @ a
        scalar = False
        tt = np.atleast_1d(np.asarray(t, dtype=float))
        p, v, a = (np.stack(c, axis=-1) for c in zip(*(prof.evaluate(tt) for prof in self.translation)))
        pos = self.x0_I + p @ self.T0_0.T
        vel = v @ self.T0_0.T
        acc = a @ self.T0_0.T
        if scalar:
            return pos[0], vel[0], acc[0]
        return pos, vel, acc

    def evaluate_rotation(self, t):
        """Attitude angle, rate and angular acceleration about the rotation axis.

        ``theta(t) = theta(0) + ^0theta(t)`` (the rotational analogue of Eq. 43);
        in the planar case ``theta`` is the inertial attitude theta_0.

        Returns
        -------
        angle (rad), rate (rad/s), acc (rad/s^2) : arrays of ``np.shape(t)``
        """
        th, w, a = self.rotation.evaluate(t)
        return self.theta_ref + th, w, a

    def attitude(self, t):
        """Spacecraft-to-inertial rotation ``T0(t) = T0(0) R(k, ^0theta(t))``.

        Returns
        -------
        (n, d, d) array (``(d, d)`` for scalar ``t``)
        """
        scalar = np.ndim(t) == 0
        tt = np.atleast_1d(np.asarray(t, dtype=float))
        th, _, _ = self.rotation.evaluate(tt)
        if self.rot_axis_B is None:
            c, s = np.cos(th), np.sin(th)
            R = np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)
        else:
            R = _rodrigues(self.rot_axis_B, th)
        T = self.T0_0 @ R
        return T[0] if scalar else T


def _per_axis(value, d, name):
    a = np.broadcast_to(np.asarray(value, dtype=float), (d,))
    return [float(v) for v in a]


def plan_chase(x0_I, attitude0, v0_B, x_obj0_B, v_obj0_B, tf, a1, a2, standoff, *,
               theta_f, a1_rot, a2_rot, omega0=0.0, omega_f=0.0, tf_rot=None,
               rot_axis_B=None) -> ChasePlan:
    """Plan the spacecraft chase of a drifting object, P&M Eq. (40)-(43).

    Each translational axis of the initial spacecraft frame gets a parabolic
    profile (Eq. 42) from (0, ``v0_B[i]``) to the Eq. (40)-(41) final state at
    ``tf``; the attitude gets its own profile about one fixed axis, from
    (0, ``omega0``) to (``theta_f - theta(0)``, ``omega_f``) at ``tf_rot``.
    Positions, velocities and accelerations are mapped to inertial by Eq. (43).

    Parameters
    ----------
    x0_I : (d,) array, m -- inertial spacecraft CM position at t = 0, d = 2 or 3
    attitude0 : float (planar, rad), (2, 2) or (3, 3) array -- T0(0), or theta_0(0) when planar
    v0_B : (d,) array, m/s -- spacecraft CM velocity at t = 0, initial spacecraft frame
    x_obj0_B, v_obj0_B : (d,) arrays -- object position / velocity relative to the spacecraft
    tf : float, s -- final time of the translation
    a1, a2 : float or (d,) arrays, m/s^2 -- acceleration / deceleration magnitudes per axis
    standoff : float, m -- |^0r| of Eq. (40)
    theta_f : float, rad -- final angle about the rotation axis, in the measure of
        ``evaluate_rotation``: planar, the inertial attitude theta_0(tf_rot);
        spatial, the rotation from the initial attitude (theta(0) = 0)
    a1_rot, a2_rot : float, rad/s^2 -- rotational acceleration / deceleration magnitudes
    omega0, omega_f : float, rad/s -- initial / final rate about the axis (the spatial
        plan is an eigen-axis rotation: other components of the initial rate are ignored)
    tf_rot : float, s -- final time of the rotation; default 0.7 tf (P&M §IV.2)
    rot_axis_B : (3,) array -- spatial only: rotation axis in the initial frame (default z)

    Returns
    -------
    ChasePlan

    Raises
    ------
    PlanningError -- any axis infeasible (the message names the axis and inputs)
    """
    x0_I = np.atleast_1d(np.asarray(x0_I, dtype=float))
    d = x0_I.shape[0]
    if x0_I.ndim != 1 or d not in (2, 3):
        raise PlanningError(f"plan_chase: x0_I must have 2 or 3 components, got x0_I={_g(x0_I)}")
    att = np.asarray(attitude0, dtype=float)
    if att.ndim == 0:
        if d != 2:
            raise PlanningError(f"plan_chase: a scalar attitude0={_g(att)} needs a planar x0_I, got {_g(x0_I)}")
        theta_ref = float(att)
        c, s = np.cos(theta_ref), np.sin(theta_ref)
        T0_0 = np.array([[c, -s], [s, c]])
    else:
        if att.shape != (d, d):
            raise PlanningError(f"plan_chase: attitude0 shape {att.shape} does not match x0_I={_g(x0_I)}")
        # 1e-9: a rotation matrix assembled from rounded angles or quaternions
        if np.abs(att.T @ att - np.eye(d)).max() > 1e-9 or np.linalg.det(att) < 0.0:
            raise PlanningError(f"plan_chase: attitude0 is not a rotation matrix: {_g(att)}")
        T0_0 = att
        theta_ref = float(np.arctan2(att[1, 0], att[0, 0])) if d == 2 else 0.0
    if d == 2:
        if rot_axis_B is not None:
            raise PlanningError("plan_chase: rot_axis_B is only for spatial plans (planar rotates about z)")
        axis_B = None
    else:
        k = np.asarray((0.0, 0.0, 1.0) if rot_axis_B is None else rot_axis_B, dtype=float)
        nk = np.linalg.norm(k)
        if k.shape != (3,) or not nk > 0.0:
            raise PlanningError(f"plan_chase: rot_axis_B must be a nonzero 3-vector, got {_g(k)}")
        axis_B = k / nk

    xf_B, vf_B = chase_final_state(x_obj0_B, v_obj0_B, v0_B, tf, standoff)
    if xf_B.shape != (d,):
        raise PlanningError(f"plan_chase: object vectors have {xf_B.shape[0]} components, x0_I has {d}")
    v0_B = np.atleast_1d(np.asarray(v0_B, dtype=float))
    a1s, a2s = _per_axis(a1, d, "a1"), _per_axis(a2, d, "a2")
    names = "xyz"
    translation = tuple(
        plan_parabolic(0.0, v0_B[i], xf_B[i], vf_B[i], tf, a1s[i], a2s[i], axis=names[i])
        for i in range(d)
    )
    tf_rot = 0.7 * float(tf) if tf_rot is None else float(tf_rot)
    rotation = plan_parabolic(0.0, omega0, float(theta_f) - theta_ref, omega_f, tf_rot, a1_rot, a2_rot,
                              axis="theta")
    return ChasePlan(x0_I, T0_0, translation, rotation, theta_ref, axis_B, xf_B, vf_B)


# --------------------------------------------------------------------------
# Capture: quintic task-space segment and workspace entry
# --------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class QuinticSegment:
    """Vector quintic polynomial between two full states (Craig, P&M ref. [19]).

    ``p(t) = sum_k c_k (t - t0)^k`` with, for ``T = tf - t0``::

        c0 = p0, c1 = v0, c2 = a0 / 2
        c3 = (20 (pf - p0) - (8 vf + 12 v0) T - (3 a0 - af) T^2) / (2 T^3)
        c4 = (30 (p0 - pf) + (14 vf + 16 v0) T + (3 a0 - 2 af) T^2) / (2 T^4)
        c5 = (12 (pf - p0) - 6 (vf + v0) T - (a0 - af) T^2) / (2 T^5)

    so position, velocity and acceleration equal (p0, v0, a0) at t0 and
    (pf, vf, af) at tf and are continuous in between.

    Outside [t0, tf] both ends are extrapolated at constant velocity with zero
    acceleration: ``p0 + v0 (t - t0)`` before t0 (a hold when v0 = 0) and
    ``pf + vf (t - tf)`` after tf -- an end-effector that has caught the object
    keeps moving with it.  Acceleration is therefore continuous across t0 / tf
    only when a0 / af are zero.

    Parameters
    ----------
    p0, v0, a0, pf, vf, af : (d,) arrays (or scalars), broadcast to one shape
    t0, tf : float, s, with tf > t0
    """

    p0: np.ndarray
    v0: np.ndarray
    a0: np.ndarray
    pf: np.ndarray
    vf: np.ndarray
    af: np.ndarray
    t0: float
    tf: float

    def __post_init__(self):
        try:
            arrs = np.broadcast_arrays(*(np.asarray(getattr(self, n), dtype=float)
                                         for n in ("p0", "v0", "a0", "pf", "vf", "af")))
        except ValueError as exc:
            raise PlanningError(f"QuinticSegment: boundary vectors do not broadcast ({exc})") from None
        for n, a in zip(("p0", "v0", "a0", "pf", "vf", "af"), arrs):
            object.__setattr__(self, n, np.array(a))
        object.__setattr__(self, "t0", float(self.t0))
        object.__setattr__(self, "tf", float(self.tf))
        if not (np.isfinite(self.t0) and np.isfinite(self.tf) and self.tf > self.t0):
            raise PlanningError(f"QuinticSegment: need tf > t0, got t0={_g(self.t0)}, tf={_g(self.tf)}")
        if not all(np.isfinite(a).all() for a in arrs):
            raise PlanningError("QuinticSegment: non-finite boundary values")
        object.__setattr__(self, "_coef", self._coefficients())
        # c0 ... c5 of each component as Python floats: one time's evaluation (the closed loop's,
        # every control step) in float arithmetic, the same operations as the array formula
        object.__setattr__(self, "_coef_rows", tuple(map(tuple, self._coef.reshape(6, -1).T.tolist())))

    @property
    def coefficients(self) -> np.ndarray:
        """``(6, *shape)`` array of c0 ... c5 in powers of (t - t0)."""
        return self._coef

    def _coefficients(self) -> np.ndarray:
        T = self.tf - self.t0
        p0, v0, a0, pf, vf, af = self.p0, self.v0, self.a0, self.pf, self.vf, self.af
        dp = pf - p0
        c3 = (20 * dp - (8 * vf + 12 * v0) * T - (3 * a0 - af) * T**2) / (2 * T**3)
        c4 = (-30 * dp + (14 * vf + 16 * v0) * T + (3 * a0 - 2 * af) * T**2) / (2 * T**4)
        c5 = (12 * dp - 6 * (vf + v0) * T - (a0 - af) * T**2) / (2 * T**5)
        return np.stack([p0, v0, 0.5 * a0, c3, c4, c5])

    def evaluate(self, t):
        """Position, velocity, acceleration at time(s) ``t``.

        Returns
        -------
        pos, vel, acc : arrays of shape ``np.shape(t) + shape`` (shape of p0)
        """
        if np.ndim(t) == 0:
            return self._evaluate_scalar(float(t))
        t = np.asarray(t, dtype=float)
        c = self.coefficients
        shape = self.p0.shape
        tb = t.reshape(t.shape + (1,) * len(shape))
        tau = np.clip(tb, self.t0, self.tf) - self.t0
        pos = c[0] + tau * (c[1] + tau * (c[2] + tau * (c[3] + tau * (c[4] + tau * c[5]))))
        vel = c[1] + tau * (2 * c[2] + tau * (3 * c[3] + tau * (4 * c[4] + tau * 5 * c[5])))
        acc = 2 * c[2] + tau * (6 * c[3] + tau * (12 * c[4] + tau * 20 * c[5]))
        before = np.broadcast_to(tb < self.t0, pos.shape)
        after = np.broadcast_to(tb > self.tf, pos.shape)
        # at t == tf return the boundary values exactly
        at_end = np.broadcast_to(tb == self.tf, pos.shape)
        pos = np.where(before, self.p0 + self.v0 * (tb - self.t0), pos)
        vel = np.where(before, self.v0, vel)
        acc = np.where(before, 0.0, acc)
        pos = np.where(after, self.pf + self.vf * (tb - self.tf), np.where(at_end, self.pf, pos))
        vel = np.where(after, self.vf, np.where(at_end, self.vf, vel))
        acc = np.where(after, 0.0, np.where(at_end, self.af, acc))
        return pos, vel, acc

    def _evaluate_scalar(self, t: float):
        """The same piecewise polynomial at one time (the closed loop asks once per step)."""
        if t < self.t0:
            return self.p0 + self.v0 * (t - self.t0), self.v0.copy(), np.zeros_like(self.p0)
        if t >= self.tf:
            return self.pf + self.vf * (t - self.tf), self.vf.copy(), (self.af.copy() if t == self.tf
                                                                       else np.zeros_like(self.p0))
        tau = float(t - self.t0)
        pos, vel, acc = [], [], []
        for c0, c1, c2, c3, c4, c5 in self._coef_rows:   # the array formula of evaluate(), per component
            pos.append(c0 + tau * (c1 + tau * (c2 + tau * (c3 + tau * (c4 + tau * c5)))))
            vel.append(c1 + tau * (2 * c2 + tau * (3 * c3 + tau * (4 * c4 + tau * 5 * c5))))
            acc.append(2 * c2 + tau * (6 * c3 + tau * (12 * c4 + tau * 20 * c5)))
        shape = self.p0.shape
        if not shape:   # numbers, as the array formula gives for scalar boundary values
            return np.float64(pos[0]), np.float64(vel[0]), np.float64(acc[0])
        return np.array(pos).reshape(shape), np.array(vel).reshape(shape), np.array(acc).reshape(shape)


def first_time_in_reach(center_of: Callable[[float], np.ndarray], target_of: Callable[[float], np.ndarray],
                        reach_min: float, reach_max: float, t_grid, *, xtol: float = 1e-10) -> float:
    """First time the target lies in an annular fixed-base workspace (P&M §IV.1).

    The workspace of a fixed-base arm is ``reach_min <= |target - shoulder| <= reach_max``.
    The grid is scanned for the first sample inside; the entry is then refined
    by bisection between that sample and the previous one to ``xtol``.  Visits
    shorter than the grid spacing can be missed.

    Parameters
    ----------
    center_of : callable t -> (d,) array, m -- shoulder position at time t
    target_of : callable t -> (d,) array, m -- target position at time t (same frame)
    reach_min, reach_max : float, m -- 0 <= reach_min < reach_max
    t_grid : (n,) increasing array, s
    xtol : float, s -- bisection tolerance

    Returns
    -------
    float, s -- first time in reach (``t_grid[0]`` if already inside)

    Raises
    ------
    PlanningError -- invalid inputs, or the target never enters the workspace on the grid
    """
    t_grid = np.asarray(t_grid, dtype=float)
    reach_min, reach_max = float(reach_min), float(reach_max)
    if t_grid.ndim != 1 or t_grid.size == 0 or np.any(np.diff(t_grid) <= 0) or not np.isfinite(t_grid).all():
        raise PlanningError(f"first_time_in_reach: t_grid must be a non-empty increasing 1-D array, got shape {t_grid.shape}")
    if not (0.0 <= reach_min < reach_max):
        raise PlanningError(f"first_time_in_reach: need 0 <= reach_min < reach_max, got "
                            f"reach_min={_g(reach_min)}, reach_max={_g(reach_max)}")

    def dist(t):
        return float(np.linalg.norm(np.asarray(target_of(t), dtype=float) - np.asarray(center_of(t), dtype=float)))

    def inside(r):
        return reach_min <= r <= reach_max

    dists = np.array([dist(t) for t in t_grid])
    hits = np.flatnonzero((dists >= reach_min) & (dists <= reach_max))
    if hits.size == 0:
        k = int(np.argmin(dists))
        raise PlanningError(
            f"target never enters the reachable workspace [{_g(reach_min)}, {_g(reach_max)}] m "
            f"over t in [{_g(t_grid[0])}, {_g(t_grid[-1])}] s ({t_grid.size} samples); "
            f"closest distance {_g(dists[k])} m at t={_g(t_grid[k])} s, farthest {_g(dists.max())} m"
        )
    i = int(hits[0])
    if i == 0:
        return float(t_grid[0])
    lo, hi = float(t_grid[i - 1]), float(t_grid[i])
    while hi - lo > xtol:
        mid = 0.5 * (lo + hi)
        if inside(dist(mid)):
            hi = mid
        else:
            lo = mid
    return hi
