"""The public robot object: one model definition, numeric entry points.

>>> import freeflyer
>>> robot = freeflyer.load_robot("pm_planar_3arm")
>>> H = robot.mass_matrix(robot.home_configuration())
"""
from __future__ import annotations

import contextlib
import logging
import resource
import sys
import time
from functools import cached_property
from pathlib import Path
from typing import Any, Mapping

import casadi as ca
import numpy as np

from . import codegen
from freeflyer.model.description import RobotDescription, load_description, parse_robot
from freeflyer.model.dynamics import Layout, derive_functions, mass_parameters
from freeflyer.model.rotations import np_euler_to_matrix, np_matrix_to_euler, np_matrix_to_quat, np_quat_to_matrix

__all__ = ["Robot", "load_robot", "builtin_robot_names", "BUILTIN_ROBOT_DIR", "ROBOT_FILE_READERS", "robot_file_mapping",
           "parse_robot_file"]

def _builtin_robot_dir() -> Path:
    """The one copy of the built-in robot YAMLs, the config group ``robot``: freeflyer/conf/robot
    in a wheel install (conf/ ships as the sub-package freeflyer.conf), repo/conf/robot in a
    checkout and an editable install."""
    package = Path(__file__).resolve().parents[1]
    installed = package / "conf" / "robot"
    return installed if installed.is_dir() else package.parent / "conf" / "robot"


BUILTIN_ROBOT_DIR = _builtin_robot_dir()


def builtin_robot_names() -> list[str]:
    return sorted(p.stem for p in BUILTIN_ROBOT_DIR.glob("*.yaml"))


def _yaml_mapping(path: Path):
    from freeflyer.model.description import read_robot_yaml

    return read_robot_yaml(path)


def _urdf_mapping(path: Path):
    from freeflyer.model.urdf import read_urdf_mapping

    return read_urdf_mapping(path)


def _urdf_parse(mapping, source: str) -> RobotDescription:
    from freeflyer.model.urdf import parse_urdf_mapping

    return parse_urdf_mapping(mapping, source)


# Robot files by suffix: (reader: the file's content as a robot mapping -- the keys of a robot
# YAML --, validator of that mapping). One table for load_robot and the pipelines' robot=<file>.
ROBOT_FILE_READERS = {".yaml": (_yaml_mapping, parse_robot), ".yml": (_yaml_mapping, parse_robot),
                      ".urdf": (_urdf_mapping, _urdf_parse)}


def robot_file_mapping(path: str | Path) -> Any:
    """The robot mapping a robot file holds (YAML as written, URDF converted); not yet validated.

    Raises
    ------
    ValueError
        One line: no such file, a suffix that is not a robot file's, unreadable or not representable.
    """
    path = Path(path).expanduser()
    reader = ROBOT_FILE_READERS.get(path.suffix.lower())
    if reader is None:
        raise ValueError(f"{path}: not a robot file (a robot is a {', '.join(ROBOT_FILE_READERS)} file)")
    if not path.is_file():
        what = "it is a folder" if path.is_dir() else "no such file"
        raise ValueError(f"{path}: cannot read robot file ({what}; give a robot {', '.join(ROBOT_FILE_READERS)} file)")
    return reader[0](path)


def parse_robot_file(path: str | Path, source: str | None = None) -> RobotDescription:
    """The validated description of a robot file (:data:`ROBOT_FILE_READERS`); one-line ValueError."""
    path = Path(path).expanduser()
    mapping = robot_file_mapping(path)
    return ROBOT_FILE_READERS[path.suffix.lower()][1](mapping, source or str(path))


def load_robot(name_or_path: str | Path | Mapping[str, Any], *, backend: str = "auto", source: str | None = None) -> "Robot":
    """A built-in robot by name, a robot YAML or URDF file, or a robot mapping.

    Parameters
    ----------
    name_or_path : str, Path or mapping
        ``"pm_planar_3arm"``, ``"uy_3dof"``, a path to a ``.yaml`` / ``.yml`` / ``.urdf`` file
        (:data:`ROBOT_FILE_READERS`; ``~`` expanded, relative to the current folder), or the
        parsed mapping.
    backend : {"auto", "compiled", "casadi"}
        ``compiled`` emits C and loads it (fast; needs a C compiler), ``casadi``
        evaluates the SX graph, ``auto`` compiles when a compiler exists.
    """
    return Robot(describe_robot(name_or_path, source=source), backend=backend)


def describe_robot(name_or_path: str | Path | Mapping[str, Any], *, source: str | None = None) -> RobotDescription:
    """The :class:`RobotDescription` :func:`load_robot` would build a model of, without building it
    (a scenario checks what it needs from the robot before anything is compiled)."""
    if isinstance(name_or_path, Mapping):
        return parse_robot(name_or_path, source=source or "<dict>")
    path = Path(name_or_path).expanduser()
    if path.suffix.lower() in ROBOT_FILE_READERS or path.exists() or "/" in str(name_or_path):
        return parse_robot_file(path, source)
    candidate = BUILTIN_ROBOT_DIR / f"{name_or_path}.yaml"
    if not candidate.exists():
        raise ValueError(f"{name_or_path}: unknown robot name (built-ins: {', '.join(builtin_robot_names())})")
    return load_description(candidate)


_F64 = np.dtype(np.float64)


def _as_vector(x, n: int, what: str) -> np.ndarray:
    if type(x) is np.ndarray and x.dtype == _F64 and x.shape == (n,):
        return x
    arr = np.asarray(x, dtype=float)
    if arr.shape != (n,):
        raise ValueError(f"{what} must have shape ({n},), got {arr.shape}")
    return arr


class Robot:
    """A free-flyer with n appendages; dynamics from one symbolic derivation.

    Coordinates (see :mod:`freeflyer.model.dynamics`): planar ``q = (x_cm, y_cm, theta0, theta)``
    with ``v = q_dot``; spatial ``q = (r_cm_I, quat0 (x, y, z, w), theta)`` and
    ``v = (r_cm_dot_I, omega0_B, theta_dot)``.  Actuators ``u = (f_B, n_B, tau)``.
    """

    def __init__(self, description: RobotDescription, backend: str = "auto"):
        if backend not in ("auto", "compiled", "casadi"):
            raise ValueError(f"backend must be auto, compiled or casadi, got {backend!r}")
        self.description = description
        self.layout = Layout(description.planar, description.n_joints)
        self.nq, self.nv, self.nu = self.layout.nq, self.layout.nv, self.layout.nu
        self._code = _model_code(description, backend)
        self._raw, self.backend = self._code.raw, self._code.backend
        self._bind(mass_parameters(description))

    @property
    def symbolic(self) -> dict[str, ca.Function]:
        """The raw CasADi Functions the C libraries are generated from (name -> SX Function).

        Derived on first use (a compiled robot loaded from the cache does not need them).
        Their C symbols are ``ff_<name>``; their inputs are positional, e.g.
        ``forward_dynamics(q (nq,), v (nv,), u (nu,), p)``, with the mass-property vector
        ``p`` (:func:`freeflyer.model.dynamics.mass_parameters`, 7 values per body) always
        last.  For building your own problems use :attr:`casadi_functions`, which names
        every input and output and splits ``p`` into ``masses`` and ``inertias``.
        """
        return self._code.symbolic

    @property
    def casadi_functions(self) -> dict[str, ca.Function]:
        """CasADi Functions with named inputs and outputs, for optimal control and estimation.

        ``forward_dynamics(q, v, u, masses, inertias) -> a``, ``inverse_dynamics(q, v, a, ...) -> u``,
        ``mass_matrix(q, ...) -> H``, ``nonlinear_terms(q, v, ...) -> C``,
        ``generalized_forces(q, u, ...) -> Q``, ``configuration_rate(q, v, ...) -> q_dot``,
        ``state_derivative(x, u, ...) -> x_dot``, ``end_effector_poses(q, ...) -> (positions,
        rotations)``, ``momentum(q, v, ...) -> (P, L)``.

        Shapes and units: q (nq,), v (nv,), u (nu,) as :class:`Robot`'s docstring (m, rad,
        quaternion; m/s, rad/s; N, N m); ``a = v_dot`` (nv,); ``x = (q, v)``;
        ``masses`` (n_bodies,) kg and ``inertias`` (6, n_bodies) kg m^2, per body (spacecraft first,
        then links in joint order) ``(Ixx, Ixy, Ixz, Iyy, Iyz, Izz)`` about its CM in its frame;
        this robot's values are :meth:`mass_property_inputs`.  The Functions are SX graphs, so
        calling them on MX or SX symbols embeds the exact dynamics in a CasADi problem, and
        ``ca.jacobian``/``jtimes`` on them give exact derivatives (P&M Eq. 9-14).
        """
        return self._code.named

    def mass_property_inputs(self) -> tuple[np.ndarray, np.ndarray]:
        """(masses (n_bodies,) kg, inertias (6, n_bodies) kg m^2): this robot's values of the
        ``masses`` and ``inertias`` inputs of :attr:`casadi_functions`."""
        p = self.parameters.reshape(-1, 7)
        return p[:, 0].copy(), p[:, 1:].T.copy()

    def _bind(self, params: np.ndarray) -> None:
        self.parameters = params
        self._df = {}  # derivative entry points bound to params, filled on first use (_deriv)
        self._f = {name: fn.bound(params) for name, fn in self._raw.items() if name != "integrate"}
        # The C-level bound calls of the hot paths (None for the interpreter backend).
        self._fd_c, self._H_c, self._C_c, self._Q_c = (getattr(self._f[n], "_c", None) for n in (
            "forward_dynamics", "mass_matrix", "nonlinear_terms", "generalized_forces"))

    def with_mass_properties(self, description: RobotDescription) -> "Robot":
        """The same robot (geometry, compiled code) with the masses and inertias of
        ``description`` -- e.g. a controller's perturbed model (P&M §IV.2)."""
        params = mass_parameters(description)
        if params.shape != self.parameters.shape or description.n_joints != self.description.n_joints:
            raise ValueError("with_mass_properties: the description must have the same bodies")
        clone = object.__new__(Robot)
        clone.__dict__.update({k: v for k, v in self.__dict__.items() if k not in ("actuator_limits", "task_row_index")})
        clone.description = description
        clone._bind(params)
        return clone

    # ------------------------------------------------------------------ names
    @property
    def name(self) -> str:
        return self.description.name

    @property
    def planar(self) -> bool:
        return self.description.planar

    @property
    def joint_names(self) -> list[str]:
        return [link.joint for link in self.description.links]

    @property
    def coordinate_names(self) -> list[str]:
        base = ["x_cm", "y_cm", "theta0"] if self.planar else [
            "x_cm", "y_cm", "z_cm", "quat0_x", "quat0_y", "quat0_z", "quat0_w"]
        return base + self.joint_names

    @property
    def velocity_names(self) -> list[str]:
        if self.planar:
            return self.coordinate_names
        return ["x_cm", "y_cm", "z_cm", "omega0_x", "omega0_y", "omega0_z"] + self.joint_names

    @property
    def actuator_names(self) -> list[str]:
        base = ["f_x", "f_y", "n_z"] if self.planar else ["f_x", "f_y", "f_z", "n_x", "n_y", "n_z"]
        return base + self.joint_names

    @property
    def body_names(self) -> list[str]:
        return [self.description.spacecraft.name] + [link.name for link in self.description.links]

    @property
    def end_effector_names(self) -> list[str]:
        return [app.end_effector for app in self.description.appendages]

    @property
    def total_mass(self) -> float:
        return self.description.total_mass

    @cached_property
    def actuator_limits(self) -> np.ndarray:
        """(nu,) magnitude limits of u, Eq. (14) order (Table II for pm_planar_3arm)."""
        sc = self.description.spacecraft
        if self.planar:
            base = [sc.max_force[0], sc.max_force[1], sc.max_torque[2]]
        else:
            base = list(sc.max_force) + list(sc.max_torque)
        return np.array(base + [link.max_torque for link in self.description.links])

    # ------------------------------------------------------------ configurations
    def home_configuration(self) -> np.ndarray:
        """q of the paper's initial posture (the YAML ``home`` and ``home_deg`` keys)."""
        d = self.description
        theta = np.array([link.home for link in d.links])
        if self.planar:
            return np.concatenate([d.home_cm_position[:2], [d.home_attitude[2]], theta])
        quat = np_matrix_to_quat(np_euler_to_matrix(d.home_attitude[[0, 1, 2]]))
        return np.concatenate([d.home_cm_position, quat, theta])

    def neutral_velocity(self) -> np.ndarray:
        return np.zeros(self.nv)

    def configuration_to_euler(self, q) -> np.ndarray:
        """q -> q_delta = (r_cm, delta, theta) of P&M Eq. (15) (planar: unchanged)."""
        q = self._q(q)
        if self.planar:
            return q.copy()
        delta = np_matrix_to_euler(np_quat_to_matrix(q[3:7]))
        return np.concatenate([q[:3], delta, q[7:]])

    def configuration_from_euler(self, q_delta) -> np.ndarray:
        q_delta = _as_vector(q_delta, self.nv, "q_delta")
        if self.planar:
            return q_delta.copy()
        quat = np_matrix_to_quat(np_euler_to_matrix(q_delta[3:6]))
        return np.concatenate([q_delta[:3], quat, q_delta[6:]])

    def random_state(self, rng: np.random.Generator, scale: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
        """A random (q, v): joint angles uniform in [-pi, pi], unit quaternion uniform."""
        theta = rng.uniform(-np.pi, np.pi, self.layout.n_joints)
        if self.planar:
            q = np.concatenate([rng.normal(size=2), [rng.uniform(-np.pi, np.pi)], theta])
        else:
            quat = rng.normal(size=4)
            quat /= np.linalg.norm(quat)
            q = np.concatenate([rng.normal(size=3), quat, theta])
        return q, scale * rng.normal(size=self.nv)

    # ----------------------------------------------------------------- dynamics
    def _q(self, q):
        return _as_vector(q, self.nq, "q")

    def _v(self, v):
        return _as_vector(v, self.nv, "v")

    def _u(self, u):
        return _as_vector(u, self.nu, "u")

    def _a(self, a):
        return _as_vector(a, self.nv, "a")

    # The hot paths call the generated C directly (it checks argument sizes); the Python
    # checks run only when it refuses a call, to convert the arguments or explain the refusal.
    def mass_matrix(self, q) -> np.ndarray:
        """H, P&M Eq. (9): (nv, nv), symmetric positive definite, depends on theta only."""
        if self._H_c is not None:
            try:
                return self._H_c(q)
            except (ValueError, TypeError, BufferError):
                pass
        return self._f["mass_matrix"](self._q(q))

    def nonlinear_terms(self, q, v) -> np.ndarray:
        """C, P&M Eq. (10): (nv,) velocity terms so that ``H v_dot + C = Q``."""
        if self._C_c is not None:
            try:
                return self._C_c(q, v)
            except (ValueError, TypeError, BufferError):
                pass
        return self._f["nonlinear_terms"](self._q(q), self._v(v))

    def actuator_jacobian(self, q) -> np.ndarray:
        """J_Q, P&M Eq. (14): (nu, nv), ``Q = J_Q^T u``."""
        return self._f["actuator_jacobian"](self._q(q)).T

    def generalized_forces(self, q, u) -> np.ndarray:
        """Q = J_Q^T u, P&M Eq. (14): (nv,)."""
        if self._Q_c is not None:
            try:
                return self._Q_c(q, u)
            except (ValueError, TypeError, BufferError):
                pass
        return self._f["generalized_forces"](self._q(q), self._u(u))

    def forward_dynamics(self, q, v, u) -> np.ndarray:
        """v_dot = H^-1 (Q - C), Eq. (10): (nv,)."""
        if self._fd_c is not None:
            try:
                return self._fd_c(q, v, u)
            except (ValueError, TypeError, BufferError):
                pass
        return self._f["forward_dynamics"](self._q(q), self._v(v), self._u(u))

    def forward_dynamics_batch(self, Q, V, U) -> np.ndarray:
        """v_dot of many states at once: Q (n, nq), V (n, nv), U (n, nu) -> (n, nv); any of
        them may be one vector shared by all n states.  One call into C for all of them."""
        arrays = self._batch_arrays("forward_dynamics_batch", (Q, self.nq, "Q"), (V, self.nv, "V"), (U, self.nu, "U"))
        return self._f["forward_dynamics"].batch(*arrays)

    def configuration_rate(self, q, v) -> np.ndarray:
        """q_dot (nq,): identity for planar robots; quaternion kinematics for spatial."""
        return self._f["configuration_rate"](self._q(q), self._v(v))

    def state_derivative(self, x, u) -> np.ndarray:
        """d/dt (q, v) for the state ``x = (q, v)`` (nq + nv,) under actuators u."""
        return self._f["state_derivative"](x, u)

    def integrate(self, x, u, dt: float, *, rtol: float = 1e-10, atol: float = 1e-12, h: float = 0.0):
        """Advance the state ``x = (q, v)`` by ``dt`` with constant ``u``: adaptive
        Dormand-Prince 5(4) in C (the FMU uses the same code).

        Returns ``(x_next, h_next)``; pass ``h_next`` back as ``h`` to keep the step size.
        """
        if "integrate" in self._raw:
            x_next, h_next, _ = self._raw["integrate"](x, u, self.parameters, dt, rtol, atol, h)
            return x_next, h_next
        from scipy.integrate import solve_ivp

        sol = solve_ivp(lambda _t, xx: self.state_derivative(xx, u), (0.0, dt), x, method="RK45",
                        rtol=rtol, atol=atol)
        if not sol.success:
            from freeflyer.model.codegen import IntegrationError

            raise IntegrationError(f"plant integrator: {sol.message}")
        return sol.y[:, -1], 0.0

    # --------------------------------------------- inverse dynamics, derivatives
    def _deriv(self, name: str):
        """A derivative entry point bound to this robot's mass properties; its library is built
        (or loaded from the cache) on its first call."""
        fn = self._df.get(name)
        if fn is None:
            fn = self._df[name] = self._code.derivative(name).bound(self.parameters)
        return fn

    def _batch_arrays(self, what: str, *arrays_sizes) -> list[np.ndarray]:
        arrays = []
        for a, size, label in arrays_sizes:
            a = np.asarray(a, dtype=float)
            if a.ndim not in (1, 2) or a.shape[-1] != size:
                raise ValueError(f"{what}: {label} must have shape (n, {size}) or ({size},), got {a.shape}")
            arrays.append(a)
        rows = {a.shape[0] for a in arrays if a.ndim == 2}
        if len(rows) > 1:
            labels = ", ".join(label for _, _, label in arrays_sizes)
            raise ValueError(f"{what}: {labels} have different numbers of rows {sorted(rows)}")
        return arrays

    def inverse_dynamics(self, q, v, a) -> np.ndarray:
        """The actuators u (nu,) that produce the accelerations ``a = v_dot`` (nv,) at (q, v):
        ``u = J_Q^-T (H a + C)``, P&M Eq. (9), (10), (14); N (thruster force, spacecraft frame),
        N m (thruster torque about the spacecraft CM, spacecraft frame; joint torques).
        ``forward_dynamics(q, v, inverse_dynamics(q, v, a)) == a``."""
        return self._call_deriv("inverse_dynamics", (self._q, self._v, self._a), q, v, a)

    def inverse_dynamics_batch(self, Q, V, A) -> np.ndarray:
        """:meth:`inverse_dynamics` of many states at once: Q (n, nq), V (n, nv), A (n, nv) ->
        (n, nu); any of them may be one vector shared by all n.  One call into C."""
        arrays = self._batch_arrays("inverse_dynamics_batch", (Q, self.nq, "Q"), (V, self.nv, "V"), (A, self.nv, "A"))
        return self._deriv("inverse_dynamics").batch(*arrays)

    def _unstack(self, flat: np.ndarray, shapes) -> tuple[np.ndarray, ...]:
        """Split the column-major stacked matrices of a derivative entry point; flat is
        (size,) or (n, size), a fresh array, so the blocks are views of it (no copies)."""
        out, k = [], 0
        for r, c in shapes:
            out.append(flat[..., k:k + r * c].reshape(*flat.shape[:-1], c, r).swapaxes(-1, -2))
            k += r * c
        return tuple(out)

    def _call_deriv(self, name: str, checks, *args) -> np.ndarray:
        """Hot path: the generated C checks the argument sizes; the Python checks run only
        when it refuses a call (to convert the arguments or explain the refusal)."""
        fn = self._df.get(name) or self._deriv(name)
        try:
            return fn(*args)
        except (ValueError, TypeError, BufferError):
            return fn(*(check(a) for check, a in zip(checks, args)))

    def forward_dynamics_derivatives(self, q, v, u) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Exact derivatives of :meth:`forward_dynamics` ``a = v_dot`` (P&M Eq. 10):
        ``(da/dq (nv, nv), da/dv (nv, nv), da/du (nv, nu))``.

        ``da/dq`` is taken on the configuration manifold (spatial robots: a perturbation
        ``dq`` (nv,) moves q to :meth:`integrate_configuration` ``(q, dq)``, the attitude part a
        rotation about spacecraft-frame axes; planar: a plain difference of q), so its columns
        are ordered like v.  Units follow: 1/s^2 per m or rad, 1/s, 1/(kg) or 1/(kg m^2).
        """
        flat = self._call_deriv("forward_dynamics_derivatives", (self._q, self._v, self._u), q, v, u)
        nv, k = self.nv, self.nv * self.nv
        return flat[:k].reshape(nv, nv).T, flat[k:2 * k].reshape(nv, nv).T, flat[2 * k:].reshape(self.nu, nv).T

    def forward_dynamics_derivatives_batch(self, Q, V, U) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`forward_dynamics_derivatives` of n states at once: (n, nv, nv), (n, nv, nv),
        (n, nv, nu); inputs as :meth:`forward_dynamics_batch`.  One call into C."""
        arrays = self._batch_arrays("forward_dynamics_derivatives_batch", (Q, self.nq, "Q"), (V, self.nv, "V"),
                                    (U, self.nu, "U"))
        flat = self._deriv("forward_dynamics_derivatives").batch(*arrays)
        nv, nu = self.nv, self.nu
        return self._unstack(flat, [(nv, nv), (nv, nv), (nv, nu)])

    def inverse_dynamics_derivatives(self, q, v, a) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Exact derivatives of :meth:`inverse_dynamics`: ``(du/dq (nu, nv), du/dv (nu, nv),
        du/da (nu, nv))``, ``du/dq`` on the configuration manifold as in
        :meth:`forward_dynamics_derivatives`; ``du/da = J_Q^-T H``."""
        flat = self._call_deriv("inverse_dynamics_derivatives", (self._q, self._v, self._a), q, v, a)
        nv, nu, k = self.nv, self.nu, self.nu * self.nv
        return flat[:k].reshape(nv, nu).T, flat[k:2 * k].reshape(nv, nu).T, flat[2 * k:].reshape(nv, nu).T

    def inverse_dynamics_derivatives_batch(self, Q, V, A) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`inverse_dynamics_derivatives` of n states at once: three (n, nu, nv) arrays."""
        arrays = self._batch_arrays("inverse_dynamics_derivatives_batch", (Q, self.nq, "Q"), (V, self.nv, "V"),
                                    (A, self.nv, "A"))
        flat = self._deriv("inverse_dynamics_derivatives").batch(*arrays)
        nv, nu = self.nv, self.nu
        return self._unstack(flat, [(nu, nv), (nu, nv), (nu, nv)])

    def integrate_configuration(self, q, dq) -> np.ndarray:
        """``q (+) dq`` (nq,): the configuration reached from q along the tangent vector dq (nv,).

        Planar: ``q + dq``.  Spatial: ``(r_cm + dq[:3], quat0 (x) Exp(dq[3:6]), theta + dq[6:])``
        with ``Exp(phi) = (sin(|phi|/2) phi/|phi|, cos(|phi|/2))`` (a rotation by |phi| about the
        spacecraft-frame axis phi/|phi|), so ``q (+) v dt`` follows ``omega0_B = v[3:6]`` to first
        order.  The chart in which :meth:`forward_dynamics_derivatives` and :meth:`linearize`
        differentiate.
        """
        q, dq = self._q(q), _as_vector(dq, self.nv, "dq")
        if self.planar:
            return q + dq
        phi = dq[3:6]
        angle = float(np.linalg.norm(phi))
        half = 0.5 * angle
        axis_part = phi * (np.sin(half) / angle if angle > 1e-12 else 0.5 - angle ** 2 / 48)
        e = np.array([*axis_part, np.cos(half)])
        x1, y1, z1, w1 = q[3:7]
        x2, y2, z2, w2 = e
        quat = np.array([w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                         w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
                         w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
                         w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2])
        return np.concatenate([q[:3] + dq[:3], quat, q[7:] + dq[6:]])

    def difference_configuration(self, q0, q1) -> np.ndarray:
        """``dq`` (nv,) with ``integrate_configuration(q0, dq) == q1`` (the inverse chart;
        the rotation part is the shortest one, |phi| <= pi)."""
        q0, q1 = self._q(q0), self._q(q1)
        if self.planar:
            return q1 - q0
        a = q0[3:7] / np.linalg.norm(q0[3:7])
        b = q1[3:7] / np.linalg.norm(q1[3:7])
        # conj(a) (x) b
        x1, y1, z1, w1 = -a[0], -a[1], -a[2], a[3]
        x2, y2, z2, w2 = b
        rel = np.array([w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                        w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
                        w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
                        w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2])
        if rel[3] < 0:
            rel = -rel
        s = float(np.linalg.norm(rel[:3]))
        angle = 2.0 * np.arctan2(s, rel[3])
        phi = rel[:3] * (angle / s if s > 1e-12 else 2.0)
        return np.concatenate([q1[:3] - q0[:3], phi, q1[7:] - q0[7:]])

    def linearize(self, x, u) -> tuple[np.ndarray, np.ndarray]:
        """(A, B) of the state-space model ``x_dot = f(x, u)`` at ``x = (q, v)``, u.

        ``A`` (2 nv, 2 nv), ``B`` (2 nv, nu) act on the tangent state ``dx = (dq, dv)``: rows and
        columns in the FMU's and the samples' state order (``q_*`` then ``v_*``), except that a
        spatial robot's four quaternion entries are replaced by the three components of the
        attitude perturbation ``phi`` of :meth:`integrate_configuration` (spacecraft-frame
        axes), so ``x (+) dx = (integrate_configuration(q, dq), v + dv)``.  The chart is centred
        at x, so ``d dq/dt = J_r(dq)^-1 v`` and

        ``A = [[-[omega0_B]x / 2 (attitude block; else 0), 1], [da/dq, da/dv]]``,
        ``B = [[0], [da/du]]``

        with the derivatives of :meth:`forward_dynamics_derivatives` (P&M Eq. 10).  Planar robots:
        the plain Jacobians of ``(v, a)``.
        """
        nq, nv = self.nq, self.nv
        x = _as_vector(x, nq + nv, "x")
        q, v = x[:nq], x[nq:]
        da_dq, da_dv, da_du = self.forward_dynamics_derivatives(q, v, u)
        A = np.zeros((2 * nv, 2 * nv))
        A[:nv, nv:] = np.eye(nv)
        if not self.planar:
            w = v[3:6]
            A[3:6, 3:6] = -0.5 * np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])
        A[nv:, :nv] = da_dq
        A[nv:, nv:] = da_dv
        B = np.vstack([np.zeros((nv, self.nu)), da_du])
        return A, B

    def end_effector_jdot_v(self, q, v, end_effector) -> np.ndarray:
        """``J_dot v`` of :meth:`end_effector_jacobian` (P&M Eq. 12), (6,) [linear; angular],
        planar (3,): the end effector's acceleration when ``v_dot = 0`` (m/s^2, rad/s^2), so
        its acceleration is ``J a + J_dot v`` -- the bias term of operational-space control."""
        return self._deriv(f"end_effector_jdot_v_{self._ee_index(end_effector)}")(self._q(q), self._v(v))

    def momentum(self, q, v) -> tuple[np.ndarray, np.ndarray]:
        """(linear (3,), angular about the system CM (3,)), inertial, U&Y Eq. (2)-(3)."""
        p, L = self._f["momentum"](self._q(q), self._v(v))
        return p, L

    def kinetic_energy(self, q, v) -> float:
        """T = T0 + T1, P&M Eq. (8)."""
        return float(self._f["kinetic_energy"](self._q(q), self._v(v))[0])

    def body_poses(self, q) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """{body: (p (3,), R (3, 3))} of each URDF link frame (spacecraft at its CM,
        link frames at their joints), inertial."""
        pos, rot = self._f["body_poses"](self._q(q))
        return {n: (pos[i], rot[i].reshape(3, 3, order="F")) for i, n in enumerate(self.body_names)}

    def body_cm_positions(self, q) -> np.ndarray:
        """(n_bodies, 3) inertial CM positions, body_names order; r_Ci of Eq. (3)-(4) plus R_CM."""
        return self._f["body_cm_positions"](self._q(q))

    def end_effector_poses(self, q) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        pos, rot = self._f["end_effector_poses"](self._q(q))
        return {n: (pos[i], rot[i].reshape(3, 3, order="F")) for i, n in enumerate(self.end_effector_names)}

    def _ee_index(self, end_effector) -> int:
        if isinstance(end_effector, (int, np.integer)):
            if not 0 <= end_effector < len(self.end_effector_names):
                raise ValueError(f"end effector index {end_effector} out of range")
            return int(end_effector)
        try:
            return self.end_effector_names.index(end_effector)
        except ValueError:
            raise ValueError(f"unknown end effector {end_effector!r} (have {self.end_effector_names})") from None

    def end_effector_jacobian(self, q, end_effector) -> np.ndarray:
        """Point Jacobian of P&M Eq. (12): (6, nv) [linear; angular] inertial velocity of the
        end-effector point from v; planar (3, nv) rows x_dot, y_dot, omega."""
        J = self._f[f"ee_jacobian_{self._ee_index(end_effector)}"](self._q(q))
        return J.reshape(3 if self.planar else 6, self.nv)

    def generalized_jacobian(self, q, end_effector) -> np.ndarray:
        """J*, U&Y Eq. (20): free-floating, zero momentum.

        Returns (6, K) (planar (3, K)); columns are all joint rates in q order, rows the
        linear then angular inertial velocity of the end-effector point.
        """
        J = self._f[f"generalized_jacobian_{self._ee_index(end_effector)}"](self._q(q))
        return J.reshape(3 if self.planar else 6, self.layout.n_joints)

    def extended_jacobian(self, q, end_effector) -> tuple[np.ndarray, np.ndarray]:
        """(J_S, J_M) of U&Y Eq. (15)-(16); J_S's columns are the inertial base rates."""
        J_S, J_M = self._f[f"extended_jacobian_{self._ee_index(end_effector)}"](self._q(q))
        return J_S.reshape(J_M.shape[0], -1), J_M.reshape(J_M.shape[0], -1)

    def inertia_matrices(self, q) -> tuple[np.ndarray, np.ndarray]:
        """(I_S, I_M) of U&Y Eq. (17)-(18): ``L = I_S omega_I + I_M theta_dot`` about the CM."""
        I_S, I_M = self._f["inertia_matrices"](self._q(q))
        n = 1 if self.planar else 3
        return np.reshape(I_S, (n, n)), np.reshape(I_M, (n, self.layout.n_joints))

    def base_reaction(self, q, theta_dot, L0=None) -> np.ndarray:
        """Inertial base angular velocity from joint rates, U&Y Eq. (19):
        ``omega = I_S^-1 (L0 - I_M theta_dot)``; planar returns (1,)."""
        I_S, I_M = self.inertia_matrices(q)
        theta_dot = _as_vector(theta_dot, self.layout.n_joints, "theta_dot")
        L0 = np.zeros(I_S.shape[0]) if L0 is None else np.atleast_1d(np.asarray(L0, dtype=float))
        return np.linalg.solve(I_S, L0 - I_M @ theta_dot)

    # ------------------------------------------------------- Euler-angle form
    def mass_matrix_euler(self, q_delta) -> np.ndarray:
        """H_delta, P&M Eq. (16)-(18): ``H_delta = T^T H T`` with T = blkdiag(1, S0, 1)."""
        return self._f["mass_matrix_euler"](_as_vector(q_delta, self.nv, "q_delta"))

    def nonlinear_terms_euler(self, q_delta, q_delta_dot) -> np.ndarray:
        """C_delta, P&M Eq. (18)."""
        return self._f["nonlinear_terms_euler"](_as_vector(q_delta, self.nv, "q_delta"),
                                                _as_vector(q_delta_dot, self.nv, "q_delta_dot"))

    def generalized_forces_euler(self, q_delta, u) -> np.ndarray:
        """Q_delta, P&M Eq. (19)."""
        return self._f["generalized_forces_euler"](_as_vector(q_delta, self.nv, "q_delta"), self._u(u))

    def euler_rate_matrix(self, q_delta) -> np.ndarray:
        """S0(delta), P&M Eq. (15): ``omega0_B = S0 delta_dot``."""
        return np.atleast_2d(self._f["euler_rate_matrix"](_as_vector(q_delta, self.nv, "q_delta")))

    # ------------------------------------------------------------- task space
    @cached_property
    def task_row_index(self) -> dict[str, list[int]]:
        """Rows of :meth:`task_rows_euler` / :meth:`task_jacobian_velocity` by name:
        ``spacecraft_position``, ``spacecraft_attitude``, ``<ee>_position`` and, planar,
        ``<appendage>_attitude`` (1 row), spatial, ``<appendage>_pointing`` (2 rows: azimuth and
        elevation of the appendage's last-link x axis, inertial) and ``<ee>_orientation`` (3 rows:
        in :meth:`task_rows_euler` the Euler angles delta_E of the end-effector frame, P&M Eq. 20; in
        :meth:`task_jacobian_velocity` its angular velocity in its own frame, Eq. 29)."""
        nt, nr = self.layout.n_trans, self.layout.n_rot
        index = {"spacecraft_position": list(range(nt)), "spacecraft_attitude": list(range(nt, nt + nr))}
        k = nt + nr
        for ee in self.end_effector_names:
            index[f"{ee}_position"] = list(range(k, k + nt))
            k += nt
        for app in self.description.appendages:  # planar: tip attitude; spatial: pointing (az, el)
            width = 1 if self.planar else 2
            index[f"{app.name}_{'attitude' if self.planar else 'pointing'}"] = list(range(k, k + width))
            k += width
        if not self.planar:
            for ee in self.end_effector_names:
                index[f"{ee}_orientation"] = list(range(k, k + 3))
                k += 3
        return index

    def task_rows_euler(self, q_delta) -> np.ndarray:
        """Candidate output coordinates q_hat of P&M Eq. (20) as functions of q_delta."""
        return self._f["task_rows_euler"](_as_vector(q_delta, self.nv, "q_delta"))

    def task_jacobian_euler(self, q_delta) -> np.ndarray:
        """d q_hat / d q_delta (rows as :attr:`task_row_index`), P&M Eq. (21)."""
        J = self._f["task_jacobian_euler"](_as_vector(q_delta, self.nv, "q_delta"))
        return J.reshape(-1, self.nv)

    def task_jdot_qdot_euler(self, q_delta, q_delta_dot) -> np.ndarray:
        """J_dot q_dot for :meth:`task_jacobian_euler` (the bias of Eq. 23b)."""
        return self._f["task_jdot_qdot_euler"](_as_vector(q_delta, self.nv, "q_delta"),
                                               _as_vector(q_delta_dot, self.nv, "q_delta_dot"))

    def task_jacobian_velocity(self, q) -> np.ndarray:
        """J_v_hat of P&M Eq. (30): output velocities (spacecraft-frame rate for the
        spacecraft attitude rows) from v."""
        return self._f["task_jacobian_velocity"](self._q(q)).reshape(-1, self.nv)

    def task_jdot_v(self, q, v) -> np.ndarray:
        return self._f["task_jdot_v"](self._q(q), self._v(v))

    def appendage_joint_indices(self, appendage: str) -> list[int]:
        """Indices of one appendage's joints within theta (and within tau)."""
        k = 0
        for app in self.description.appendages:
            if app.name == appendage:
                return list(range(k, k + len(app.links)))
            k += len(app.links)
        raise ValueError(f"unknown appendage {appendage!r}")

    # ---------------------------------------------------------------- exports
    def export_urdf(self, path) -> Path:
        from freeflyer.model.urdf import write_urdf

        return write_urdf(self.description, path)

    def summary(self) -> str:
        d = self.description
        lines = [f"{d.name}: {'planar' if d.planar else 'spatial'}, {len(d.appendages)} appendages, "
                 f"{d.n_joints} joints, {self.nv} DOF, total mass {d.total_mass:g} kg ({self.backend} backend)"]
        for app in d.appendages:
            lines.append(f"  {app.name}: {len(app.links)} links -> {app.end_effector}")
        return "\n".join(lines)

    def __repr__(self) -> str:
        return f"Robot({self.name!r}, nq={self.nq}, nv={self.nv}, backend={self.backend!r})"


class _CasadiCall:
    """Evaluate a CasADi Function with numpy in/out (the no-compiler fallback)."""

    def __init__(self, fn: ca.Function, bound=()):
        self.fn = fn
        self._bound = bound

    def bound(self, p: np.ndarray) -> "_CasadiCall":
        """This function with its last input (the mass properties) fixed to ``p``."""
        return _CasadiCall(self.fn, (p,))

    def __call__(self, *args):
        outs = self.fn(*args, *self._bound)
        if not isinstance(outs, tuple):
            outs = (outs,)
        arrs = [np.array(o.full()) for o in outs]
        arrs = [a.ravel() if a.shape[1] == 1 else a for a in arrs]
        return arrs[0] if len(arrs) == 1 else arrs

    def batch(self, *args) -> np.ndarray:
        args = args + self._bound
        n = max((np.shape(a)[0] for a in args if np.ndim(a) == 2), default=1)
        cols = [np.asarray(a, dtype=float).T if np.ndim(a) == 2 else np.asarray(a, dtype=float) for a in args]
        return np.asarray(self.fn.map(n)(*cols).full()).T


class _ModelCode:
    """The callables of one robot geometry; the symbolic Functions are derived only when
    asked for (a compiled cache hit needs none)."""

    def __init__(self, desc: RobotDescription, raw: dict, backend: str, symbolic: dict | None = None):
        self._desc, self.raw, self.backend = desc, raw, backend
        if symbolic is not None:
            self.__dict__["symbolic"] = symbolic

    @cached_property
    def symbolic(self) -> dict:
        return derive_functions(self._desc)

    def derivative(self, name: str):
        """One derivative entry point (:mod:`freeflyer.model.derivatives`), derived and compiled
        into a library of its own on its first call (or interpreted for the casadi backend), so a
        robot pays at build time only for the derivatives it asks for."""
        hit = self._derivatives.get(name)
        if hit is not None:
            return hit
        if self.backend == "compiled":
            prefix = f"ff_{_c_ident(self._desc.name)}_d_{name}"
            key = _geometry_key(self._desc) + "|" + _derivatives_fingerprint()
            raw = codegen.load_library(prefix, key)
            if raw is None:
                with codegen.build_lock(prefix, key):  # another process building it: wait, then load
                    raw = codegen.load_library(prefix, key)
                    if raw is None:
                        compiler = codegen.find_compiler()
                        flags = codegen.supported_flags(compiler, codegen.DERIVATIVE_EXTRA_FLAGS)
                        raw = codegen.build_library(self._derivative_functions([name]), prefix, key, compiler,
                                                    extra_flags=flags)
            fn = raw[name]
        else:
            fn = _CasadiCall(self._derivative_functions([name])[name])
        self._derivatives[name] = fn
        return fn

    @cached_property
    def _derivatives(self) -> dict:
        return {}

    def _derivative_functions(self, names) -> dict:
        from freeflyer.model import derivatives as deriv

        d = self._desc
        return deriv.derive_derivatives(self.symbolic, Layout(d.planar, d.n_joints), len(d.appendages), names=names)

    @cached_property
    def derivative_functions(self) -> dict:
        """Every derivative entry point as a CasADi Function."""
        return self._derivative_functions(None)

    @cached_property
    def named(self) -> dict:
        from freeflyer.model import derivatives as deriv

        d = self._desc
        return deriv.named_functions(self.symbolic, Layout(d.planar, d.n_joints), 1 + d.n_joints,
                                     self._derivative_functions(["inverse_dynamics"]))


def _derivatives_fingerprint() -> str:
    """Hash of the derivative module (the model library's fingerprint covers the rest)."""
    import hashlib

    return hashlib.sha256((Path(__file__).parent / "derivatives.py").read_bytes()).hexdigest()


_CODE_CACHE: dict = {}  # geometry key -> derived and compiled functions; see _model_code
_LOG = logging.getLogger("freeflyer.model")


def _model_code(desc: RobotDescription, backend: str) -> _ModelCode:
    """The compiled (or interpreted) entry points of a robot's geometry.

    The derivation depends on the geometry only (masses and inertias are inputs), so robots
    of one geometry -- every job of a sweep in a worker process -- share it. The cache holds
    pure functions keyed by content: it never carries results from one job to the next.
    A compiled library in the disk cache is loaded without deriving anything.
    """
    key = (_geometry_key(desc), backend)
    hit = _CODE_CACHE.get(key)
    if hit is not None:
        return hit
    entry = None
    if backend in ("auto", "compiled"):
        prefix = f"ff_{_c_ident(desc.name)}"
        raw = codegen.load_library(prefix, key[0])
        if raw is not None:
            entry = _ModelCode(desc, raw, "compiled")
        else:
            with codegen.build_lock(prefix, key[0]):
                raw = codegen.load_library(prefix, key[0])  # built meanwhile by the lock's holder?
                if raw is not None:
                    entry = _ModelCode(desc, raw, "compiled")
                else:
                    try:
                        compiler = codegen.find_compiler()
                        with _build_notice(desc):
                            symbolic = derive_functions(desc)
                            entry = _ModelCode(desc, codegen.build_library(symbolic, prefix, key[0], compiler),
                                               "compiled", symbolic)
                    except codegen.CompilerError as exc:
                        if backend == "compiled":
                            raise codegen.CompilerError(f"backend='compiled': {exc}") from None
                        _LOG.warning("%s -- evaluating %s with the CasADi interpreter instead (slower)", exc,
                                     desc.name)
    if entry is None:
        symbolic = derive_functions(desc)
        entry = _ModelCode(desc, {k: _CasadiCall(f) for k, f in symbolic.items()}, "casadi", symbolic)
    if len(_CODE_CACHE) > 64:
        _CODE_CACHE.clear()
    _CODE_CACHE[key] = entry
    return entry


@contextlib.contextmanager
def _build_notice(desc: RobotDescription):
    """One line on stderr before a robot's model is derived and compiled (a first run of a new
    robot takes seconds to minutes; a cached one is loaded in milliseconds) and one after, with the
    wall and CPU time (this process and the compiler processes)."""
    dof = Layout(desc.planar, desc.n_joints).nv
    print(f"freeflyer: compiling robot {desc.name!r} ({dof} DOF) into {codegen.cache_dir()} "
          f"(once; later runs load it)", file=sys.stderr, flush=True)
    wall, cpu = time.perf_counter(), _cpu_seconds()
    yield
    print(f"freeflyer: compiled robot {desc.name!r} ({dof} DOF) in {time.perf_counter() - wall:.1f} s "
          f"({_cpu_seconds() - cpu:.1f} s CPU, compiler included)", file=sys.stderr, flush=True)


def _cpu_seconds() -> float:
    """CPU time of this process and of its finished child processes (the C compiler)."""
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return time.process_time() + children.ru_utime + children.ru_stime


def _geometry_key(desc: RobotDescription) -> str:
    """What the generated code depends on: the geometry (masses and inertias are inputs)."""
    parts = [str(desc.planar)]
    for app in desc.appendages:
        parts.append(repr((app.r0.tolist(), app.mount_rpy.tolist())))
        for link in app.links:
            parts.append(repr((link.l.tolist(), link.r.tolist(), link.axis.tolist(), link.twist)))
    return "|".join(parts)


def _c_ident(name: str) -> str:
    return "".join(ch if ch.isalnum() else "_" for ch in name) or "robot"
