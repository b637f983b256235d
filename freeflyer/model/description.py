"""Robot description: a free-flyer as data, parsed and validated from YAML.

A robot is a spacecraft (body 0) carrying ``n`` appendages, each a chain of
1-DOF revolute links (Papadopoulos & Moosavian, Fig. 1).  Vector conventions,
the reading of P&M Appendix A that makes Eq. (3)-(4) hold:

===========  ===========================================================  ======  ===========
key          meaning                                                      unit    frame
===========  ===========================================================  ======  ===========
``mass``     body mass m_i                                                kg      --
``inertia``  inertia tensor I_i about the body CM                         kg m^2  body
``r0``       r_0^(m): spacecraft CM -> joint 1 of appendage m             m       spacecraft
``l``        l_i^(m): link CM -> its inboard joint i                      m       link i
``r``        r_i^(m): link CM -> outboard joint i+1 (last link: the EE)   m       link i
``axis``     joint axis (unit after normalisation)                        --      link i
``twist``    rotation about the parent frame's x axis before the joint    rad     parent
===========  ===========================================================  ======  ===========

The frame of link i has its origin at joint i; its orientation relative to the
parent frame is ``Rx(twist_i) @ Rot(axis_i, theta_i)`` (for link 1 the parent
frame is the mount frame, ``mount_rpy`` relative to the spacecraft frame).
This is Umetani & Yoshida's Appendix II chain ``E^{z phi} E^{x psi}`` with the
twist grouped with the next joint.

Every error raised here is a one-line ``ValueError`` that names the file and
the key, e.g. ``robot.yaml: appendages[0].links[1].mass: must be > 0 (got -1)``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from freeflyer.model.description_keys import ROBOT_KEYS

__all__ = [
    "Spacecraft",
    "Link",
    "Appendage",
    "RobotDescription",
    "parse_robot",
    "load_description",
    "read_robot_yaml",
]

_INERTIA_REL_TOL = 1e-12

# The keys each mapping may hold (the table in description_keys, which the docs' reference is
# generated from); anything else is a typo (``home_dge``) and is refused with the nearest valid
# key, since a silently ignored key runs a different robot than the file says.
_KEYS = {kind: tuple(spec.key for spec in specs) for kind, specs in ROBOT_KEYS.items()}


@dataclass(frozen=True)
class Spacecraft:
    """Body 0: mass (kg), inertia about its CM in its frame (3, 3) kg m^2,
    actuator limits in the spacecraft frame."""

    name: str
    mass: float
    inertia: np.ndarray
    max_force: np.ndarray  # (3,) N, per axis of the spacecraft frame
    max_torque: np.ndarray  # (3,) N m, per axis of the spacecraft frame


@dataclass(frozen=True)
class Link:
    """One revolute link; vectors in the link frame (origin at its joint)."""

    name: str
    joint: str
    mass: float
    inertia: np.ndarray  # (3, 3) about the CM, link frame
    l: np.ndarray  # (3,) link CM -> inboard joint
    r: np.ndarray  # (3,) link CM -> outboard joint / end effector
    axis: np.ndarray  # (3,) unit
    twist: float  # rad
    max_torque: float  # N m
    home: float  # rad, the paper's initial joint angle


@dataclass(frozen=True)
class Appendage:
    name: str
    r0: np.ndarray  # (3,) spacecraft CM -> joint 1, spacecraft frame
    mount_rpy: np.ndarray  # (3,) rad, mount frame orientation (roll, pitch, yaw)
    links: tuple[Link, ...]
    end_effector: str


@dataclass(frozen=True)
class RobotDescription:
    name: str
    planar: bool
    spacecraft: Spacecraft
    appendages: tuple[Appendage, ...]
    home_attitude: np.ndarray  # (3,) rad roll-pitch-yaw; planar: (0, 0, theta0)
    home_cm_position: np.ndarray  # (3,) m
    source: str = "<dict>"
    raw: Mapping[str, Any] = field(default_factory=dict, repr=False, compare=False)

    @property
    def links(self) -> list[Link]:
        return [link for app in self.appendages for link in app.links]

    @property
    def total_mass(self) -> float:
        return self.spacecraft.mass + sum(link.mass for link in self.links)

    @property
    def n_joints(self) -> int:
        return len(self.links)

    def scaled(self, mass_factors: Sequence[float], inertia_factors: Sequence[float]) -> "RobotDescription":
        """Copy with body masses and inertias multiplied, spacecraft first then links."""
        bodies = 1 + self.n_joints
        if len(mass_factors) != bodies or len(inertia_factors) != bodies:
            raise ValueError(f"{self.source}: scaled: need {bodies} factors per property")
        sc = self.spacecraft
        new_sc = Spacecraft(sc.name, sc.mass * mass_factors[0], sc.inertia * inertia_factors[0],
                            sc.max_force, sc.max_torque)
        k = 1
        apps = []
        for app in self.appendages:
            links = []
            for link in app.links:
                links.append(Link(link.name, link.joint, link.mass * mass_factors[k],
                                  link.inertia * inertia_factors[k], link.l, link.r, link.axis,
                                  link.twist, link.max_torque, link.home))
                k += 1
            apps.append(Appendage(app.name, app.r0, app.mount_rpy, tuple(links), app.end_effector))
        return RobotDescription(self.name, self.planar, new_sc, tuple(apps), self.home_attitude,
                                self.home_cm_position, self.source, self.raw)


class _Reader:
    """Reads typed values from a nested mapping, naming file and key on error."""

    def __init__(self, source: str):
        self.source = source

    def fail(self, key: str, message: str) -> None:
        raise ValueError(f"{self.source}: {key}: {message}")

    def known_keys(self, data: Any, kind: str, path: str) -> None:
        """Refuse a key of ``data`` not in ``_KEYS[kind]``, naming the nearest valid one."""
        import difflib

        if not isinstance(data, Mapping):
            self.fail(path or "<root>", f"must be a mapping (got {type(data).__name__})")
        allowed = _KEYS[kind]
        for key in data:
            if key not in allowed:
                near = difflib.get_close_matches(str(key), allowed, n=1, cutoff=0.6)
                hint = f"did you mean {near[0]!r}? " if near else ""
                self.fail(_join(path, str(key)), f"unknown key ({hint}allowed: {', '.join(allowed)})")

    def get(self, data: Mapping[str, Any], key: str, path: str, default: Any = ...):
        if not isinstance(data, Mapping):
            self.fail(path or "<root>", f"must be a mapping (got {type(data).__name__})")
        if key not in data:
            if default is ...:
                self.fail(_join(path, key), "missing key")
            return default
        return data[key]

    def items(self, data, key, path) -> Sequence:
        """The non-empty list at ``key`` (appendages, links)."""
        value = self.get(data, key, path)
        if not isinstance(value, Sequence) or isinstance(value, (str, bytes)) or len(value) == 0:
            self.fail(_join(path, key), "must be a non-empty list")
        return value

    def text(self, data, key, path, default=...) -> str:
        value = self.get(data, key, path, default)
        if not isinstance(value, str) or not value.strip():
            self.fail(_join(path, key), f"must be a non-empty name (got {value!r})")
        return value

    def number(self, data, key, path, default=..., positive=False, nonnegative=False) -> float:
        value = self.get(data, key, path, default)
        full = _join(path, key)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.fail(full, f"must be a number (got {value!r})")
        value = float(value)
        if not math.isfinite(value):
            self.fail(full, f"must be finite (got {value})")
        if positive and value <= 0:
            self.fail(full, f"must be > 0 (got {value:g})")
        if nonnegative and value < 0:
            self.fail(full, f"must be >= 0 (got {value:g})")
        return value

    def vector(self, data, key, path, size=3, default=..., planar_xy=False) -> np.ndarray:
        """A vector of exactly ``size`` numbers; ``planar_xy``: a position of a planar robot,
        which may also be given as its 2 in-plane coordinates (z = 0, the plane of motion).
        Nothing else is padded: ``r0: [x, y]`` on a spatial robot is refused."""
        value = self.get(data, key, path, default)
        full = _join(path, key)
        arr = _as_float_array(value)
        want = f"{size} numbers" + (" (or x, y: 2 for a planar robot)" if planar_xy else "")
        if arr is None:
            self.fail(full, f"must be a list of {want} (got {value!r})")
        if planar_xy and arr.shape == (2,):
            arr = np.append(arr, 0.0)
        if arr.shape != (size,):
            self.fail(full, f"must be a list of {want} (got {value!r})")
        if not np.all(np.isfinite(arr)):
            self.fail(full, f"must be finite (got {value!r})")
        return arr

    def inertia(self, data, key, path, planar: bool) -> np.ndarray:
        """Scalar (planar: I_zz; the in-plane axes get I_zz/2 each, a thin plate),
        3 principal moments, or a full 3x3 tensor; checked symmetric positive
        definite and satisfying the triangle inequality."""
        value = self.get(data, key, path)
        full = _join(path, key)
        arr = _as_float_array(value)
        if arr is None:
            self.fail(full, f"must be a number, 3 moments or a 3x3 tensor (got {value!r})")
        if arr.ndim == 0:
            if not planar:
                self.fail(full, "a scalar inertia is only allowed for planar robots")
            tensor = np.diag([arr / 2.0, arr / 2.0, arr])
        elif arr.shape == (3,):
            tensor = np.diag(arr)
        elif arr.shape == (3, 3):
            tensor = arr
        else:
            self.fail(full, f"must be a number, 3 moments or a 3x3 tensor (got shape {arr.shape})")
        if not np.all(np.isfinite(tensor)):
            self.fail(full, "must be finite")
        scale = max(np.abs(tensor).max(), 1e-300)
        if np.abs(tensor - tensor.T).max() > _INERTIA_REL_TOL * scale:
            self.fail(full, "inertia tensor is not symmetric")
        tensor = 0.5 * (tensor + tensor.T)
        moments = np.linalg.eigvalsh(tensor)
        if not moments[0] > _INERTIA_REL_TOL * scale:  # zero (to round-off) as well as negative: a body has volume
            self.fail(full, f"inertia tensor is not positive definite (principal moments {moments.tolist()}; "
                            "each must be > 0)")
        a, b, c = moments
        if a + b < c * (1 - 1e-12):
            self.fail(full, f"principal moments {moments.tolist()} violate the triangle inequality")
        if planar and (abs(tensor[0, 2]) > _INERTIA_REL_TOL * scale or abs(tensor[1, 2]) > _INERTIA_REL_TOL * scale):
            self.fail(full, "planar robot: products of inertia with z must be zero")
        return tensor


def _as_float_array(value):
    """``value`` as a float array, or None if it is not numeric (so the caller's one-line
    error is raised outside any exception context)."""
    if isinstance(value, (str, bytes, bool)):
        return None
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return None


def _join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


def parse_robot(data: Mapping[str, Any], source: str = "<dict>") -> RobotDescription:
    """Validate a robot mapping (as loaded from YAML) into a :class:`RobotDescription`.

    Parameters
    ----------
    data : mapping
        The robot description; see ``conf/robot/*.yaml`` for the keys.
    source : str
        File name used in error messages.

    Raises
    ------
    ValueError
        One line, ``"<source>: <key>: <what is wrong>"``.
    """
    rd = _Reader(source)
    if data is None or (isinstance(data, Mapping) and not data):
        rd.fail("<root>", f"empty robot description (a robot is a mapping with {', '.join(_KEYS['<root>'])})")
    if not isinstance(data, Mapping):
        rd.fail("<root>", f"robot description must be a mapping (got {type(data).__name__})")
    rd.known_keys(data, "<root>", "")
    name = rd.text(data, "name", "")
    planar = rd.get(data, "planar", "", default=False)
    if not isinstance(planar, bool):
        rd.fail("planar", f"must be true or false (got {planar!r})")

    scd = rd.get(data, "spacecraft", "")
    rd.known_keys(scd, "spacecraft", "spacecraft")
    sc_mass = rd.number(scd, "mass", "spacecraft", positive=True)
    sc_inertia = rd.inertia(scd, "inertia", "spacecraft", planar)
    max_force = _limits(rd, scd, "max_force", "spacecraft", planar, planar_size=2)
    max_torque = _limits(rd, scd, "max_torque", "spacecraft", planar, planar_size=1)
    spacecraft = Spacecraft(rd.text(scd, "name", "spacecraft", default="spacecraft"), sc_mass,
                            sc_inertia, max_force, max_torque)

    apps_raw = rd.items(data, "appendages", "")
    names: set[str] = {spacecraft.name}
    joint_names: set[str] = set()
    appendages = []
    for a, app in enumerate(apps_raw):
        apath = f"appendages[{a}]"
        rd.known_keys(app, "appendage", apath)
        app_name = rd.text(app, "name", apath)
        r0 = rd.vector(app, "r0", apath, planar_xy=planar)
        mount_rpy = np.deg2rad(rd.vector(app, "mount_rpy_deg", apath, default=[0.0, 0.0, 0.0]))
        if planar and (abs(r0[2]) > 0 or abs(mount_rpy[0]) > 0 or abs(mount_rpy[1]) > 0):
            rd.fail(f"{apath}.r0", "planar robot: mount must lie in the x-y plane with yaw only")
        links_raw = rd.items(app, "links", apath)
        links = []
        for i, ld in enumerate(links_raw):
            lpath = f"{apath}.links[{i}]"
            rd.known_keys(ld, "link", lpath)
            link_name = rd.text(ld, "name", lpath)
            joint_name = rd.text(ld, "joint", lpath)
            if link_name in names:
                rd.fail(f"{lpath}.name", f"duplicate body name {link_name!r}")
            if joint_name in joint_names or joint_name in names:
                rd.fail(f"{lpath}.joint", f"duplicate joint name {joint_name!r}")
            names.add(link_name)
            joint_names.add(joint_name)
            axis = rd.vector(ld, "axis", lpath, default=[0.0, 0.0, 1.0])
            norm = float(np.linalg.norm(axis))
            if norm < 1e-9:
                rd.fail(f"{lpath}.axis", f"joint axis must be non-zero (got {axis.tolist()})")
            axis = axis / norm
            twist = math.radians(rd.number(ld, "twist_deg", lpath, default=0.0))
            if planar and (abs(axis[2] - 1.0) > 1e-12 or twist != 0.0):
                rd.fail(f"{lpath}.axis", "planar robot: joint axes must be +z with zero twist")
            lvec = rd.vector(ld, "l", lpath, planar_xy=planar)
            rvec = rd.vector(ld, "r", lpath, planar_xy=planar)
            if planar and (lvec[2] != 0.0 or rvec[2] != 0.0):
                rd.fail(f"{lpath}.l", "planar robot: link vectors must lie in the x-y plane")
            links.append(Link(
                name=link_name,
                joint=joint_name,
                mass=rd.number(ld, "mass", lpath, positive=True),
                inertia=rd.inertia(ld, "inertia", lpath, planar),
                l=lvec,
                r=rvec,
                axis=axis,
                twist=twist,
                max_torque=rd.number(ld, "max_torque", lpath, positive=True),
                home=math.radians(rd.number(ld, "home_deg", lpath, default=0.0)),
            ))
        ee = rd.text(app, "end_effector", apath, default=f"{app_name}_ee")
        if ee in names:
            rd.fail(f"{apath}.end_effector", f"duplicate name {ee!r}")
        names.add(ee)
        appendages.append(Appendage(app_name, r0, mount_rpy, tuple(links), ee))

    home = rd.get(data, "home", "", default={})
    rd.known_keys(home, "home_planar" if planar else "home_spatial", "home")
    if planar:
        theta0 = math.radians(rd.number(home, "attitude_deg", "home", default=0.0))
        home_att = np.array([0.0, 0.0, theta0])
    else:
        home_att = np.deg2rad(rd.vector(home, "attitude_rpy_deg", "home", default=[0.0, 0.0, 0.0]))
    home_cm = rd.vector(home, "cm_position", "home", default=[0.0, 0.0, 0.0], planar_xy=planar)
    if planar and home_cm[2] != 0.0:
        rd.fail("home.cm_position", "planar robot: z must be 0")
    return RobotDescription(name, planar, spacecraft, tuple(appendages), home_att, home_cm, source, data)


def _limits(rd: _Reader, data, key, path, planar, planar_size) -> np.ndarray:
    value = rd.get(data, key, path)
    full = _join(path, key)
    arr = _as_float_array(value)
    arr = None if arr is None else np.atleast_1d(arr)
    expected = planar_size if planar else 3
    if arr is None or arr.shape != (expected,):
        rd.fail(full, f"must be {expected} number(s) (got {value!r})")
    if np.any(~np.isfinite(arr)) or np.any(arr <= 0):
        rd.fail(full, f"limits must be > 0 (got {value!r})")
    if planar:
        out = np.full(3, np.inf)
        if planar_size == 2:
            out[:2] = arr
        else:
            out[2] = arr[0]
        return out
    return arr


def _unique_key_loader():
    """A safe YAML loader that refuses a key given twice in one mapping (PyYAML keeps the last
    silently: a robot file with two ``mass:`` lines would run the second)."""
    import yaml

    class UniqueKeyLoader(yaml.SafeLoader):
        def construct_mapping(self, node, deep=False):
            seen = set()
            for key_node, _ in node.value:
                key = self.construct_object(key_node, deep=True)
                try:
                    duplicate = key in seen
                except TypeError:  # an unhashable key: PyYAML's own error follows
                    duplicate = False
                if duplicate:
                    mark = key_node.start_mark
                    raise yaml.constructor.ConstructorError(
                        None, None, f"duplicate key {key!r} at line {mark.line + 1}, column {mark.column + 1}", mark)
                seen.add(key)
            return super().construct_mapping(node, deep=deep)

    return UniqueKeyLoader


def yaml_problem(exc) -> str:
    """One line for a PyYAML error: what is wrong and where (line and column, 1-based)."""
    mark = getattr(exc, "problem_mark", None)
    problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
    where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark is not None else ""
    if "duplicate key" in problem:
        where = ""
    return f"{where}{problem}"


def read_yaml(path: str | Path, what: str = "file"):
    """The YAML document in ``path`` (keys unique); one-line ValueError naming the file when it
    cannot be read, is not text, or is not valid YAML (with line and column)."""
    import yaml

    path = Path(path)
    if path.is_dir():
        raise ValueError(f"{path}: is a directory, not a {what}")
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise ValueError(f"{path}: cannot read {what} ({exc.strerror})") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        text = None
    if text is None or "\x00" in text:
        raise ValueError(f"{path}: not a YAML {what} (binary data, not UTF-8 text)")
    try:
        return yaml.load(text, Loader=_unique_key_loader())  # noqa: S506 -- a SafeLoader subclass
    except yaml.YAMLError as exc:
        raise ValueError(f"{path}: not valid YAML ({yaml_problem(exc)})") from None


def load_description(path: str | Path) -> RobotDescription:
    """Read and validate a robot YAML file; every error is one line naming ``path``."""
    data = read_yaml(path, "robot file")
    return parse_robot(data, source=str(path))


def read_robot_yaml(path: str | Path) -> Any:
    """The parsed content of a robot YAML file (not yet validated); one-line ValueError naming
    the file when it cannot be read, is not text or is not YAML (:func:`read_yaml`)."""
    return read_yaml(path, "robot file")
