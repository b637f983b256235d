"""The robot-YAML keys: one table that the reader (:mod:`freeflyer.model.description`) takes its
allowed keys from and the documentation's robot description reference is generated from.

Each mapping of a robot file (the root, ``spacecraft``, each appendage, each link, ``home``) has
one entry per key, in the order the reader lists them in its "allowed:" errors. ``default`` is
None for a required key; otherwise the value the reader uses when the key is absent
(``tests/test_docs.py`` parses robots without each optional key and holds the reader to it).
"""
from __future__ import annotations

from typing import NamedTuple

__all__ = ["KeySpec", "ROBOT_KEYS", "SECTION_TITLES"]


class KeySpec(NamedTuple):
    """One key of a robot-YAML mapping."""

    key: str
    meaning: str
    unit: str = "--"
    frame: str = "--"
    default: str | None = None   # None: required


_MOMENTS = ("inertia about the body CM: 3 principal moments along the body axes, a full 3x3 tensor, "
            "or (planar robots) one number I_zz (the in-plane axes then get I_zz/2 each); "
            "symmetric positive definite, triangle inequality")

ROBOT_KEYS: dict[str, tuple[KeySpec, ...]] = {
    "<root>": (
        KeySpec("name", "robot name (the run table's robot_name, the model cache key)"),
        KeySpec("planar", "true: motion in the x-y plane (P&M Table II robot); false: spatial", default="false"),
        KeySpec("spacecraft", "the spacecraft, body 0 (mapping, below)"),
        KeySpec("appendages", "the manipulators and other appendages (non-empty list of mappings, below)"),
        KeySpec("home", "the initial spacecraft pose (mapping, below)", default="{}"),
    ),
    "spacecraft": (
        KeySpec("name", "body name", default="spacecraft"),
        KeySpec("mass", "spacecraft mass m_0, > 0", "kg"),
        KeySpec("inertia", _MOMENTS, "kg m^2", "spacecraft"),
        KeySpec("max_force", "thruster force limit per axis (planar: 2 numbers, x and y)", "N", "spacecraft"),
        KeySpec("max_torque", "thruster torque limit per axis (planar: 1 number, about z)", "N m", "spacecraft"),
    ),
    "appendage": (
        KeySpec("name", "appendage name"),
        KeySpec("r0", "r_0^(m): spacecraft CM -> joint 1 of this appendage (planar: z = 0)", "m", "spacecraft"),
        KeySpec("mount_rpy_deg", "orientation of the mount frame (roll, pitch, yaw); planar: yaw only", "deg",
                "spacecraft", default="[0, 0, 0]"),
        KeySpec("end_effector", "name of the end-effector point (task rows, ee_* columns)",
                default="<appendage name>_ee"),
        KeySpec("links", "the chain of 1-DOF revolute links, inboard first (non-empty list of mappings, below)"),
    ),
    "link": (
        KeySpec("name", "body name (unique in the robot)"),
        KeySpec("joint", "name of the joint at the link's inboard end (unique in the robot)"),
        KeySpec("mass", "link mass m_i, > 0", "kg"),
        KeySpec("inertia", _MOMENTS, "kg m^2", "link i"),
        KeySpec("l", "l_i^(m): link CM -> its inboard joint i (planar: z = 0)", "m", "link i"),
        KeySpec("r", "r_i^(m): link CM -> outboard joint i+1 (last link: the end effector; planar: z = 0)",
                "m", "link i"),
        KeySpec("axis", "joint axis, normalised on reading (planar: +z)", "--", "link i", default="[0, 0, 1]"),
        KeySpec("twist_deg", "rotation about the parent frame's x axis before the joint (planar: 0)", "deg",
                "parent", default="0"),
        KeySpec("max_torque", "joint torque limit, > 0", "N m"),
        KeySpec("home_deg", "initial joint angle", "deg", default="0"),
    ),
    "home_planar": (
        KeySpec("cm_position", "initial system CM position (planar: z = 0)", "m", "inertial", default="[0, 0, 0]"),
        KeySpec("attitude_deg", "initial spacecraft attitude theta_0", "deg", "inertial", default="0"),
    ),
    "home_spatial": (
        KeySpec("cm_position", "initial system CM position", "m", "inertial", default="[0, 0, 0]"),
        KeySpec("attitude_rpy_deg", "initial spacecraft attitude (roll, pitch, yaw)", "deg", "inertial",
                default="[0, 0, 0]"),
    ),
}

# where each table's mapping sits in a robot file (the reference's section titles)
SECTION_TITLES = {
    "<root>": "The robot file (top level)",
    "spacecraft": "spacecraft",
    "appendage": "appendages[i]",
    "link": "appendages[i].links[j]",
    "home_planar": "home (planar robots)",
    "home_spatial": "home (spatial robots)",
}
