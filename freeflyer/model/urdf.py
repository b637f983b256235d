"""URDF export and import.

Export: the spacecraft is the root link, each end effector a massless link. Link frames are
this model's (spacecraft frame at its CM, link i frame at joint i), so an independent engine
loading the file with a floating base sees exactly the robot that :mod:`freeflyer.model.dynamics`
derives. What a URDF has no tag for (planar, thruster limits, appendage names, the home state)
goes into a ``<freeflyer>`` element, which URDF parsers ignore and the import reads back.

Import (:func:`urdf_to_mapping`, :func:`load_urdf_description`): a floating spacecraft (the root
link) with chains of revolute/continuous joints; fixed joints merged; anything else refused in
one line naming the file and the joint or link.
"""
from __future__ import annotations

import math
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping
from xml.sax.saxutils import quoteattr

import numpy as np

from freeflyer.model.description import RobotDescription
from freeflyer.model.rotations import np_euler_to_matrix, np_matrix_to_euler, np_rot_axis

__all__ = ["urdf_string", "write_urdf", "urdf_to_mapping", "read_urdf_mapping", "load_urdf_description",
           "parse_urdf_mapping",            "MOVING_JOINT_TYPES"]


def _fmt(v) -> str:
    return " ".join(repr(float(x)) for x in np.ravel(v))


def _inertial(mass: float, inertia: np.ndarray, xyz) -> str:
    I = inertia
    return (f'    <inertial>\n      <origin xyz="{_fmt(xyz)}" rpy="0 0 0"/>\n      <mass value="{float(mass)!r}"/>\n'
            f'      <inertia ixx="{float(I[0, 0])!r}" ixy="{float(I[0, 1])!r}" ixz="{float(I[0, 2])!r}" iyy="{float(I[1, 1])!r}" '
            f'iyz="{float(I[1, 2])!r}" izz="{float(I[2, 2])!r}"/>\n    </inertial>\n')


def urdf_string(desc: RobotDescription) -> str:
    out = [f'<?xml version="1.0"?>\n<robot name={quoteattr(desc.name or "freeflyer")}>\n']
    sc = desc.spacecraft
    out.append(f"  <link name={quoteattr(sc.name)}>\n{_inertial(sc.mass, sc.inertia, np.zeros(3))}  </link>\n")
    for app in desc.appendages:
        parent = sc.name
        xyz = app.r0
        R_fixed = np_euler_to_matrix(app.mount_rpy)
        for link in app.links:
            R = R_fixed @ np_rot_axis([1, 0, 0], link.twist)
            rpy = np_matrix_to_euler(R)
            out.append(f"  <link name={quoteattr(link.name)}>\n{_inertial(link.mass, link.inertia, -link.l)}  </link>\n")
            out.append(
                f'  <joint name={quoteattr(link.joint)} type="continuous">\n'
                f"    <parent link={quoteattr(parent)}/>\n    <child link={quoteattr(link.name)}/>\n"
                f'    <origin xyz="{_fmt(xyz)}" rpy="{_fmt(rpy)}"/>\n    <axis xyz="{_fmt(link.axis)}"/>\n'
                f'    <limit effort="{float(link.max_torque)!r}" velocity="100.0"/>\n  </joint>\n')
            parent = link.name
            xyz = -link.l + link.r
            R_fixed = np.eye(3)
        out.append(f"  <link name={quoteattr(app.end_effector)}/>\n")
        out.append(
            f'  <joint name={quoteattr(app.end_effector + "_fixed")} type="fixed">\n'
            f"    <parent link={quoteattr(parent)}/>\n    <child link={quoteattr(app.end_effector)}/>\n"
            f'    <origin xyz="{_fmt(xyz)}" rpy="0 0 0"/>\n  </joint>\n')
    out.append(_extension_element(desc))
    out.append("</robot>\n")
    return "".join(out)


def _extension_element(desc: RobotDescription) -> str:
    """``<freeflyer>``: the description's values a URDF has no tag for, read back by the import."""
    sc = desc.spacecraft
    if desc.planar:
        force, torque = sc.max_force[:2], sc.max_torque[2:]
        home = (f'cm_position="{_fmt(desc.home_cm_position[:2])}" '
                f'attitude_deg="{float(np.degrees(desc.home_attitude[2]))!r}"')
    else:
        force, torque = sc.max_force, sc.max_torque
        home = (f'cm_position="{_fmt(desc.home_cm_position)}" '
                f'attitude_rpy_deg="{_fmt(np.degrees(desc.home_attitude))}"')
    lines = [f'  <freeflyer planar="{str(desc.planar).lower()}">\n',
             f'    <spacecraft max_force="{_fmt(force)}" max_torque="{_fmt(torque)}"/>\n',
             f"    <home {home}/>\n"]
    for app in desc.appendages:
        lines.append(f"    <appendage name={quoteattr(app.name)} joint={quoteattr(app.links[0].joint)}/>\n")
    for link in desc.links:
        lines.append(f'    <joint name={quoteattr(link.joint)} home_deg="{float(np.degrees(link.home))!r}"/>\n')
    lines.append("  </freeflyer>\n")
    return "".join(lines)


def write_urdf(desc: RobotDescription, path) -> Path:
    """Write the URDF atomically; returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".tmp")
    with os.fdopen(fd, "w") as fh:
        fh.write(urdf_string(desc))
    os.replace(tmp, path)
    return path


# ====================================================================================== import
# What a URDF may hold and what it becomes (README "Your own robot"):
#   the root link (or the child of a `floating` joint from a massless `world` root) -> the spacecraft;
#   revolute / continuous joints -> the description's 1-DOF joints (position and velocity limits are
#   not part of the model: ignored; <limit effort> is the joint torque limit);
#   fixed joints -> merged into the moving link (or spacecraft) they hang from;
#   each chain of moving joints from the spacecraft -> one appendage; its end effector is the first
#   link (file order) fixed to the chain's last link with no joint below it, else that link's origin.
MOVING_JOINT_TYPES = ("revolute", "continuous")
_REFUSED_TYPES = {"prismatic": "a prismatic joint", "planar": "a planar joint", "floating": "a floating joint"}
_ROT_TOL = 1e-12   # |R - Rx(twist)|: a joint rotation that is a pure x rotation keeps the URDF link frame


@dataclass
class _UrdfLink:
    name: str
    mass: float = 0.0
    inertia: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))   # about the CM, link frame
    com: np.ndarray = field(default_factory=lambda: np.zeros(3))              # CM in the link frame
    has_inertial: bool = False


@dataclass
class _UrdfJoint:
    name: str
    type: str
    parent: str
    child: str
    xyz: np.ndarray
    rpy: np.ndarray
    axis: np.ndarray
    effort: float | None
    order: int = 0          # position in the file


class _UrdfError(ValueError):
    pass


def _floats(el, attr: str, n: int, default, where: str, source: str) -> np.ndarray:
    text = None if el is None else el.get(attr)
    if text is None:
        return np.array(default, dtype=float)
    try:
        arr = np.array([float(t) for t in text.split()], dtype=float)
    except ValueError:
        arr = None
    if arr is None or arr.shape != (n,) or not np.all(np.isfinite(arr)):
        raise _UrdfError(f"{source}: {where}: {attr}={text!r} must be {n} finite number(s)")
    return arr


def _read_urdf(text: str, source: str):
    """(robot name, links by name in file order, joints in file order, <freeflyer> element or None)."""
    import xml.etree.ElementTree as ET

    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise _UrdfError(f"{source}: not valid XML ({exc})") from None
    if root.tag != "robot":
        raise _UrdfError(f"{source}: not a URDF (the root element is <{root.tag}>, a URDF's is <robot>)")
    links: dict[str, _UrdfLink] = {}
    for el in root.findall("link"):
        name = el.get("name")
        if not name:
            raise _UrdfError(f"{source}: a <link> without a name")
        if name in links:
            raise _UrdfError(f"{source}: link {name!r}: defined twice")
        link = _UrdfLink(name)
        inertial = el.find("inertial")
        if inertial is not None:
            where = f"link {name!r} <inertial>"
            origin = inertial.find("origin")
            xyz = _floats(origin, "xyz", 3, [0, 0, 0], where, source)
            rpy = _floats(origin, "rpy", 3, [0, 0, 0], where, source)
            mass_el = inertial.find("mass")
            mass = _floats(mass_el, "value", 1, [0.0], f"{where} <mass>", source)[0]
            if mass_el is None:
                raise _UrdfError(f"{source}: {where}: no <mass value=...>")
            if mass < 0:
                raise _UrdfError(f"{source}: link {name!r}: mass must be >= 0 (got {mass:g})")
            iel = inertial.find("inertia")
            keys = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
            ixx, ixy, ixz, iyy, iyz, izz = (_floats(iel, k, 1, [0.0], f"{where} <inertia>", source)[0] for k in keys)
            I_frame = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
            R = np_euler_to_matrix(rpy)
            link.mass, link.com, link.has_inertial = float(mass), xyz, True
            link.inertia = R @ I_frame @ R.T   # the inertial frame's tensor in the link frame
        links[name] = link
    joints = []
    for el in root.findall("joint"):
        name, jtype = el.get("name"), el.get("type")
        if not name:
            raise _UrdfError(f"{source}: a <joint> without a name")
        where = f"joint {name!r}"
        parent, child = el.find("parent"), el.find("child")
        if parent is None or child is None or not parent.get("link") or not child.get("link"):
            raise _UrdfError(f"{source}: {where}: needs <parent link=...> and <child link=...>")
        for end in (parent.get("link"), child.get("link")):
            if end not in links:
                raise _UrdfError(f"{source}: {where}: link {end!r} is not defined")
        if el.find("mimic") is not None:
            raise _UrdfError(f"{source}: {where}: <mimic> cannot be represented (every joint is an independent DOF)")
        origin = el.find("origin")
        limit = el.find("limit")
        effort = None if limit is None or limit.get("effort") is None else \
            float(_floats(limit, "effort", 1, [0.0], f"{where} <limit>", source)[0])
        joints.append(_UrdfJoint(name, jtype or "", parent.get("link"), child.get("link"),
                                 _floats(origin, "xyz", 3, [0, 0, 0], where, source),
                                 _floats(origin, "rpy", 3, [0, 0, 0], where, source),
                                 _floats(el.find("axis"), "xyz", 3, [1, 0, 0], f"{where} <axis>", source), effort,
                                 len(joints)))
    return root.get("name") or "", links, joints, root.find("freeflyer")


def _tree(links: dict, joints: list, source: str):
    """(root link, child joints by parent link) of a URDF that is a tree; one-line refusals otherwise."""
    parent_joint: dict[str, _UrdfJoint] = {}
    children: dict[str, list[_UrdfJoint]] = {name: [] for name in links}
    for joint in joints:
        if joint.type not in MOVING_JOINT_TYPES + ("fixed",) + tuple(_REFUSED_TYPES):
            raise _UrdfError(f"{source}: joint {joint.name!r}: unknown joint type {joint.type!r} "
                             f"(allowed: revolute, continuous, fixed)")
        if joint.child in parent_joint:
            raise _UrdfError(f"{source}: link {joint.child!r}: child of joints {parent_joint[joint.child].name!r} and "
                             f"{joint.name!r} (a closed loop or several parents; a freeflyer robot is a tree)")
        parent_joint[joint.child] = joint
        children[joint.parent].append(joint)
    roots = [name for name in links if name not in parent_joint]
    if len(roots) != 1:
        what = "none (the joints form a closed loop)" if not roots else ", ".join(map(repr, roots))
        raise _UrdfError(f"{source}: a URDF robot needs exactly one root link (the spacecraft); root links: {what}")
    root = roots[0]
    seen, stack = {root}, [root]
    while stack:
        for joint in children[stack.pop()]:
            seen.add(joint.child)
            stack.append(joint.child)
    loose = [j.name for j in joints if j.child not in seen]
    if loose:
        raise _UrdfError(f"{source}: joints {', '.join(map(repr, loose))} form a closed loop not connected to the "
                         f"root link {root!r} (a freeflyer robot is a tree)")
    # A massless `world` root with one floating joint: the floating base is that joint's child.
    kids = children[root]
    if len(kids) == 1 and kids[0].type == "floating" and links[root].mass == 0.0:
        root = kids[0].child
    return root, children


def _merge(parts) -> tuple[float, np.ndarray, np.ndarray]:
    """(mass, CM, inertia about the CM) of rigidly joined bodies (mass, CM, inertia about their
    own CM), all in one frame: the parallel-axis theorem."""
    mass = sum(m for m, _, _ in parts)
    if mass <= 0.0:
        return 0.0, np.zeros(3), np.zeros((3, 3))
    com = sum(m * c for m, c, _ in parts) / mass
    inertia = np.zeros((3, 3))
    for m, c, I in parts:
        d = c - com
        inertia = inertia + I + m * (float(d @ d) * np.eye(3) - np.outer(d, d))
    return mass, com, 0.5 * (inertia + inertia.T)


def _pose(joint: _UrdfJoint) -> tuple[np.ndarray, np.ndarray]:
    return np_euler_to_matrix(joint.rpy), joint.xyz


class _Body:
    """A link that moves (the spacecraft or the child of a moving joint) and the links fixed to
    it: poses (R, p) of each member in the body's URDF link frame."""

    def __init__(self, link: str):
        self.link = link
        self.members: list[tuple[str, np.ndarray, np.ndarray]] = [(link, np.eye(3), np.zeros(3))]
        self.moving: list[tuple[_UrdfJoint, np.ndarray, np.ndarray]] = []   # (joint, R, p of its parent link)
        self.leaves: list[tuple[str, np.ndarray]] = []                      # fixed links with nothing below


def _collect(link: str, children: dict, source: str) -> _Body:
    """The body of ``link``: walk fixed joints down from it, collecting members and moving joints."""
    body = _Body(link)
    stack = [(link, np.eye(3), np.zeros(3))]
    while stack:
        name, R, p = stack.pop(0)
        for joint in children[name]:
            if joint.type in _REFUSED_TYPES:
                raise _UrdfError(f"{source}: joint {joint.name!r}: {_REFUSED_TYPES[joint.type]} cannot be represented "
                                 f"(allowed: revolute, continuous, fixed; a floating joint only from a massless root)")
            if joint.type == "fixed":
                Rj, pj = _pose(joint)
                R_c, p_c = R @ Rj, p + R @ pj
                body.members.append((joint.child, R_c, p_c))
                if not children[joint.child]:
                    body.leaves.append((joint.order, joint.child, p_c))
                stack.append((joint.child, R_c, p_c))
            else:
                body.moving.append((joint, R, p))
    body.moving.sort(key=lambda item: item[0].order)   # appendages and end effectors in file order
    body.leaves = [(name, p) for _, name, p in sorted(body.leaves, key=lambda item: item[0])]
    return body


def _mass_properties(body: _Body, links: dict, source: str) -> tuple[float, np.ndarray, np.ndarray]:
    parts = []
    for name, R, p in body.members:
        link = links[name]
        parts.append((link.mass, p + R @ link.com, R @ link.inertia @ R.T))
    mass, com, inertia = _merge(parts)
    if mass <= 0.0:
        fixed = [n for n, _, _ in body.members[1:]]
        merged = f" and none in the links fixed to it ({', '.join(fixed)})" if fixed else ""
        what = "no <inertial>" if not links[body.link].has_inertial else "zero mass"
        raise _UrdfError(f"{source}: link {body.link!r}: {what}{merged}; a moving body needs an <inertial> with mass > 0")
    return mass, com, inertia


def _is_x_rotation(R: np.ndarray) -> bool:
    return abs(R[0, 0] - 1.0) < _ROT_TOL and np.abs(R[0, 1:]).max() < _ROT_TOL and np.abs(R[1:, 0]).max() < _ROT_TOL


def _extension(ext, source: str) -> dict:
    """The optional ``<freeflyer>`` element: what a URDF has no tag for (written by the export)."""
    out = {"planar": False, "spacecraft": {}, "appendages": {}, "home": {}, "joint_home": {}}
    if ext is None:
        return out
    planar = ext.get("planar", "false").strip().lower()
    if planar not in ("true", "false"):
        raise _UrdfError(f"{source}: <freeflyer planar={planar!r}>: must be true or false")
    out["planar"] = planar == "true"
    sc = ext.find("spacecraft")
    n_force, n_torque = (2, 1) if out["planar"] else (3, 3)
    if sc is not None:
        for key, n in (("max_force", n_force), ("max_torque", n_torque)):
            if sc.get(key) is not None:
                out["spacecraft"][key] = _floats(sc, key, n, None, "<freeflyer><spacecraft>", source).tolist()
    for el in ext.findall("appendage"):
        if not el.get("joint") or not el.get("name"):
            raise _UrdfError(f"{source}: <freeflyer><appendage>: needs name= and joint= (its first joint)")
        out["appendages"][el.get("joint")] = el.get("name")
    home = ext.find("home")
    if home is not None:
        n_pos = 2 if out["planar"] else 3
        if home.get("cm_position") is not None:
            out["home"]["cm_position"] = _floats(home, "cm_position", n_pos, None, "<freeflyer><home>", source).tolist()
        key, n = ("attitude_deg", 1) if out["planar"] else ("attitude_rpy_deg", 3)
        if home.get(key) is not None:
            value = _floats(home, key, n, None, "<freeflyer><home>", source).tolist()
            out["home"][key] = value[0] if out["planar"] else value
    for el in ext.findall("joint"):
        if el.get("name") is None or el.get("home_deg") is None:
            raise _UrdfError(f"{source}: <freeflyer><joint>: needs name= and home_deg=")
        out["joint_home"][el.get("name")] = float(_floats(el, "home_deg", 1, None, "<freeflyer><joint>", source)[0])
    return out


# Without <freeflyer><spacecraft>: thruster limits scaled to the robot, per axis. Our choice (a URDF
# has no thrusters): 0.5 m/s^2 times the total mass and 0.5 rad/s^2 times the spacecraft's largest
# principal moment -- the order of P&M's robot (20 N on 65 kg: 0.3 m/s^2; 10 N m on 10 kg m^2: 1 rad/s^2).
DEFAULT_LINEAR_ACCEL = 0.5    # m/s^2
DEFAULT_ANGULAR_ACCEL = 0.5   # rad/s^2


def _list(a) -> list:
    return [float(x) for x in np.ravel(a)]


def urdf_to_mapping(text: str, source: str = "<urdf>") -> dict:
    """A robot mapping (the keys of a robot YAML, for :func:`parse_robot`) from URDF text.

    The spacecraft frame is the root link's frame moved to the spacecraft's CM (the root link and
    the links fixed to it, merged). A moving link's description frame is its URDF link frame when
    its joint origin's rotation relative to the parent's frame is a pure x rotation (the
    description's ``twist``; always, for a first link, through ``mount_rpy_deg``), else the parent's
    frame at zero joint angle (twist 0, the joint axis expressed in it): the joint angles are the
    URDF's either way. Inertias (URDF: about the CM, in the ``<inertial>`` frame) are rotated into
    the description frame and combined about the merged CM (parallel-axis theorem).

    Raises
    ------
    ValueError
        One line naming ``source`` and the joint or link that cannot be represented.
    """
    try:
        return _to_mapping(text, source)
    except _UrdfError as exc:
        raise ValueError(str(exc)) from None


def _to_mapping(text: str, source: str) -> dict:
    name, links, joints, ext_el = _read_urdf(text, source)
    if not links:
        raise _UrdfError(f"{source}: a URDF robot needs at least one <link>")
    ext = _extension(ext_el, source)
    planar = ext["planar"]
    root, children = _tree(links, joints, source)
    sc_body = _collect(root, children, source)
    sc_mass, sc_com, sc_inertia = _mass_properties(sc_body, links, source)
    if not sc_body.moving:
        raise _UrdfError(f"{source}: root link {root!r} has no revolute or continuous joint below it "
                         f"(a freeflyer robot has at least one appendage)")
    appendages = []
    for k, (joint, R_pl, p_pl) in enumerate(sc_body.moving):
        R_o, p_o = _pose(joint)
        R_rel = R_pl @ R_o                         # first joint's frame at theta = 0, spacecraft axes
        rpy = joint.rpy if np.array_equal(R_pl, np.eye(3)) else np_matrix_to_euler(R_rel)
        app = {"name": ext["appendages"].get(joint.name, f"arm{k + 1}"),
               "r0": _list(p_pl + R_pl @ p_o - sc_com), "mount_rpy_deg": _list(np.degrees(rpy)), "links": []}
        D_parent = np.eye(3)                      # description frame of the parent, in its URDF link frame
        prev_link, prev_com = None, None
        while True:
            body = _collect(joint.child, children, source)
            axis = np.asarray(joint.axis, dtype=float)
            if np.linalg.norm(axis) < 1e-12:
                raise _UrdfError(f"{source}: joint {joint.name!r}: <axis xyz> must be non-zero")
            if joint.effort is None or not joint.effort > 0:
                raise _UrdfError(f"{source}: joint {joint.name!r}: needs <limit effort=...> > 0 (the joint torque "
                                 f"limit, N m; got {joint.effort})")
            twist = 0.0
            if prev_link is None:
                D = np.eye(3)                      # mount_rpy carries the whole rotation
            else:
                R_o, p_o = _pose(joint)
                R_rel = D_parent.T @ R_pl @ R_o   # joint frame at theta = 0 in the parent's description frame
                if _is_x_rotation(R_rel):
                    D, twist = np.eye(3), math.atan2(R_rel[2, 1], R_rel[1, 1])
                else:
                    D = R_rel.T                    # parent-aligned frame; axis R_rel a (same rotation)
                # the parent's r: its CM -> this joint, in its description frame
                prev_link["r"] = _list(D_parent.T @ (p_pl + R_pl @ p_o) - prev_com)
            mass, com, inertia = _mass_properties(body, links, source)
            com_d = D.T @ com
            link_map = {"name": body.link, "joint": joint.name, "mass": float(mass),
                        "inertia": [_list(row) for row in D.T @ inertia @ D], "l": _list(-com_d),
                        "r": None, "axis": _list(D.T @ axis), "twist_deg": math.degrees(twist),
                        "max_torque": float(joint.effort), "home_deg": ext["joint_home"].get(joint.name, 0.0)}
            app["links"].append(link_map)
            if len(body.moving) > 1:
                raise _UrdfError(f"{source}: link {body.link!r}: {len(body.moving)} moving joints below it "
                                 f"({', '.join(j.name for j, _, _ in body.moving)}); appendages branch only at the "
                                 f"spacecraft (each is a chain)")
            if not body.moving:
                if body.leaves:                    # the first fixed leaf: the end effector
                    ee_name, p_ee = body.leaves[0]
                else:
                    ee_name, p_ee = f"{body.link}_ee", np.zeros(3)
                link_map["r"] = _list(D.T @ p_ee - com_d)
                app["end_effector"] = ee_name
                break
            prev_link, prev_com, D_parent = link_map, com_d, D
            joint, R_pl, p_pl = body.moving[0]
        appendages.append(app)
    limits = ext["spacecraft"]
    total = sc_mass + sum(l["mass"] for a in appendages for l in a["links"])
    if planar:
        default_force = [DEFAULT_LINEAR_ACCEL * total] * 2
        default_torque = [DEFAULT_ANGULAR_ACCEL * float(sc_inertia[2, 2])]
    else:
        default_force = [DEFAULT_LINEAR_ACCEL * total] * 3
        default_torque = [DEFAULT_ANGULAR_ACCEL * float(np.linalg.eigvalsh(sc_inertia).max())] * 3
    mapping = {
        "name": name or Path(source).stem,
        "planar": planar,
        "spacecraft": {"name": root, "mass": float(sc_mass), "inertia": [_list(row) for row in sc_inertia],
                       "max_force": limits.get("max_force", default_force),
                       "max_torque": limits.get("max_torque", default_torque)},
        "appendages": appendages,
    }
    if ext["home"]:
        mapping["home"] = ext["home"]
    return mapping


def _link_names(mapping: Mapping) -> dict[str, str]:
    """``appendages[a].links[i]`` -> ``link 'name'``: a description error said in the URDF's words."""
    out = {}
    for a, app in enumerate(mapping.get("appendages", [])):
        for i, link in enumerate(app.get("links", [])):
            out[f"appendages[{a}].links[{i}]"] = f"link {link['name']!r} (appendages[{a}].links[{i}])"
    return out


def parse_urdf_mapping(mapping: Mapping, source: str) -> RobotDescription:
    """:func:`parse_robot` of a mapping made by :func:`urdf_to_mapping`, its errors naming the
    URDF link (``link 'forearm' (appendages[0].links[1]).inertia: ...``)."""
    from freeflyer.model.description import parse_robot

    try:
        return parse_robot(mapping, source=source)
    except ValueError as exc:
        message = str(exc)
        for key, words in sorted(_link_names(mapping).items(), key=lambda kv: -len(kv[0])):
            message = message.replace(f": {key}.", f": {words}.")
        raise ValueError(message) from None


def load_urdf_description(path) -> RobotDescription:
    """Read a URDF file into a validated :class:`RobotDescription` (see :func:`urdf_to_mapping`)."""
    return parse_urdf_mapping(read_urdf_mapping(path), str(path))


def read_urdf_mapping(path) -> dict:
    """The robot mapping of a URDF file (one-line ValueError if it cannot be read or represented)."""
    path = Path(path)
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path}: cannot read URDF file ({getattr(exc, 'strerror', None) or exc})") from None
    return urdf_to_mapping(text, source=str(path))
