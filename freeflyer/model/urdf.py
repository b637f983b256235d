"""URDF export: the spacecraft is the root link, each end effector a massless link.

Link frames are this model's (spacecraft frame at its CM, link i frame at joint i),
so an independent engine loading the file with a floating base sees exactly the
robot that :mod:`freeflyer.model.dynamics` derives.
"""
from __future__ import annotations

import os
import tempfile
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from freeflyer.model.description import RobotDescription
from freeflyer.model.rotations import np_euler_to_matrix, np_matrix_to_euler, np_rot_axis

__all__ = ["urdf_string", "write_urdf"]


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
    out.append("</robot>\n")
    return "".join(out)


def write_urdf(desc: RobotDescription, path) -> Path:
    """Write the URDF atomically; returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".tmp")
    with os.fdopen(fd, "w") as fh:
        fh.write(urdf_string(desc))
    os.replace(tmp, path)
    return path
