"""URDF import (freeflyer/model/urdf.py): round trip through our own export, a third-party-style
URDF against Pinocchio loading the same file, and one-line refusals of what a freeflyer robot
cannot represent."""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

import freeflyer  # noqa: E402
from freeflyer.model.urdf import urdf_string, urdf_to_mapping  # noqa: E402

N_STATES = 10


def _random_inputs(robot, rng):
    q, v = robot.random_state(rng)
    return q, v, rng.uniform(-1.0, 1.0, robot.nu) * robot.actuator_limits


def _rel(a, b) -> float:
    return float(np.abs(np.asarray(a) - np.asarray(b)).max() / max(np.abs(b).max(), 1e-300))


@pytest.mark.parametrize("name", freeflyer.builtin_robot_names())
def test_export_then_import_is_the_same_robot(name, tmp_path):
    """export_urdf -> load_robot(x.urdf): same coordinates, names, limits, home and dynamics."""
    robot = freeflyer.load_robot(name)
    path = robot.export_urdf(tmp_path / f"{name}.urdf")
    back = freeflyer.load_robot(path)
    assert (back.name, back.planar, back.nq, back.nv) == (robot.name, robot.planar, robot.nq, robot.nv)
    assert back.joint_names == robot.joint_names and back.end_effector_names == robot.end_effector_names
    assert [a.name for a in back.description.appendages] == [a.name for a in robot.description.appendages]
    np.testing.assert_array_equal(back.actuator_limits, robot.actuator_limits)
    np.testing.assert_allclose(back.home_configuration(), robot.home_configuration(), rtol=0, atol=1e-14)
    rng = np.random.default_rng(16)
    for _ in range(N_STATES):
        q, v, u = _random_inputs(robot, rng)
        assert _rel(back.mass_matrix(q), robot.mass_matrix(q)) < 1e-12
        assert _rel(back.forward_dynamics(q, v, u), robot.forward_dynamics(q, v, u)) < 1e-12
        for ee, (p, _) in robot.end_effector_poses(q).items():
            assert np.abs(back.end_effector_poses(q)[ee][0] - p).max() < 1e-12


# A URDF as a CAD exporter or a ROS package writes it: the root link's origin away from its CM,
# inertial frames rotated, joint origins with rpy (one a pure x rotation: a twist), fixed links
# with mass on the spacecraft and on the links (merged), a moving joint below a fixed link, a
# joint origin that is a pure x rotation (a twist), a
# continuous joint, revolute joints with position limits, and a massless tool frame.
THIRD_PARTY = """<?xml version="1.0"?>
<robot name="servicer">
  <link name="base_link">
    <inertial><origin xyz="0.05 -0.02 0.03" rpy="0.1 0.2 -0.3"/><mass value="120"/>
      <inertia ixx="14" ixy="0.4" ixz="-0.3" iyy="16" iyz="0.2" izz="18"/></inertial>
  </link>
  <link name="mount_plate">
    <inertial><origin xyz="0.01 0 0.02" rpy="0 0.3 0"/><mass value="3"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.04"/></inertial>
  </link>
  <joint name="plate_fix" type="fixed"><parent link="base_link"/><child link="mount_plate"/>
    <origin xyz="0.6 0.1 0.2" rpy="0.2 -0.1 0.5"/></joint>
  <link name="a1">
    <inertial><origin xyz="0.1 0.01 0" rpy="0.3 0 0.1"/><mass value="6"/>
      <inertia ixx="0.03" ixy="0.001" ixz="0" iyy="0.08" iyz="0" izz="0.09"/></inertial>
  </link>
  <joint name="a_shoulder" type="revolute"><parent link="mount_plate"/><child link="a1"/>
    <origin xyz="0.05 0 0.05" rpy="0.1 0.4 -0.2"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="40" velocity="2"/></joint>
  <link name="a2">
    <inertial><origin xyz="0.3 0 0.02" rpy="0 -0.2 0.4"/><mass value="5"/>
      <inertia ixx="0.02" ixy="0" ixz="0.002" iyy="0.2" iyz="0" izz="0.21"/></inertial>
  </link>
  <joint name="a_elbow" type="revolute"><parent link="a1"/><child link="a2"/>
    <origin xyz="0.2 0.02 0" rpy="0.3 -0.4 0.2"/><axis xyz="0.2 1 0.1"/>
    <limit lower="-2" upper="2" effort="30" velocity="2"/></joint>
  <link name="a2_camera">
    <inertial><origin xyz="0.02 0.03 0" rpy="0 0 0"/><mass value="0.8"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <joint name="camera_fix" type="fixed"><parent link="a2"/><child link="a2_camera"/>
    <origin xyz="0.5 0 0.03" rpy="0 0 0.3"/></joint>
  <link name="a3">
    <inertial><origin xyz="0.1 0 0" rpy="0 0 0"/><mass value="2"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial>
  </link>
  <joint name="a_wrist" type="revolute"><parent link="a2_camera"/><child link="a3"/>
    <origin xyz="0.05 0 0" rpy="0.7 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="3"/></joint>
  <link name="tool0"/>
  <joint name="tool_fix" type="fixed"><parent link="a3"/><child link="tool0"/>
    <origin xyz="0.25 0 0.01" rpy="0 1.57 0"/></joint>
  <link name="b1">
    <inertial><origin xyz="0 0.2 0" rpy="0.5 0.1 0"/><mass value="4"/>
      <inertia ixx="0.06" ixy="0" ixz="0" iyy="0.01" iyz="0.001" izz="0.06"/></inertial>
  </link>
  <joint name="b_shoulder" type="continuous"><parent link="base_link"/><child link="b1"/>
    <origin xyz="-0.5 0.3 0" rpy="0 0 2.5"/><axis xyz="0 0 1"/><limit effort="25" velocity="2"/></joint>
  <link name="b2">
    <inertial><origin xyz="0 0.25 0" rpy="0 0 0"/><mass value="3"/>
      <inertia ixx="0.07" ixy="0" ixz="0" iyy="0.008" iyz="0" izz="0.07"/></inertial>
  </link>
  <joint name="b_elbow" type="revolute"><parent link="b1"/><child link="b2"/>
    <origin xyz="0 0.4 0" rpy="0.6 0 0"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" effort="20" velocity="2"/></joint>
  <link name="gripper">
    <inertial><origin xyz="0 0.05 0" rpy="0 0 0"/><mass value="1.5"/>
      <inertia ixx="0.003" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.003"/></inertial>
  </link>
  <joint name="gripper_fix" type="fixed"><parent link="b2"/><child link="gripper"/>
    <origin xyz="0 0.5 0" rpy="0 0 0"/></joint>
</robot>
"""


@pytest.fixture(scope="module")
def third_party(tmp_path_factory):
    path = tmp_path_factory.mktemp("urdf") / "servicer.urdf"
    path.write_text(THIRD_PARTY)
    return path, freeflyer.load_robot(path)


def test_third_party_urdf_structure(third_party):
    _, robot = third_party
    d = robot.description
    assert robot.joint_names == ["a_shoulder", "a_elbow", "a_wrist", "b_shoulder", "b_elbow"]
    assert robot.end_effector_names == ["tool0", "gripper"]
    assert robot.body_names == ["base_link", "a1", "a2", "a3", "b1", "b2"]
    # fixed links merged: every kilogram is somewhere
    assert d.total_mass == pytest.approx(120 + 3 + 6 + 5 + 0.8 + 2 + 4 + 3 + 1.5, rel=0, abs=1e-12)
    np.testing.assert_array_equal(robot.actuator_limits[6:], [40, 30, 10, 25, 20])
    # the elbow's joint origin is a pure x rotation: kept as the description's twist (its URDF frame)
    assert d.appendages[1].links[1].twist == pytest.approx(0.6, abs=1e-15)
    assert d.appendages[0].links[1].twist == 0.0   # not one: the parent-aligned frame


def test_third_party_urdf_matches_pinocchio(third_party):
    """Pinocchio on the same file (free-flyer root): mass matrix, accelerations, end effectors,
    momenta at random states."""
    pytest.importorskip("pinocchio")
    from pinocchio_reference import PinocchioReference

    path, robot = third_party
    ref = PinocchioReference(robot, urdf=path.read_text())
    assert len(ref.rev) == 4 and len(ref.cont) == 1     # the revolute joints' one-coordinate layout is used
    rng = np.random.default_rng(1616)
    for _ in range(N_STATES):
        q, v, u = _random_inputs(robot, rng)
        assert _rel(robot.mass_matrix(q), ref.mass_matrix_ours(q)) < 1e-10
        assert _rel(robot.forward_dynamics(q, v, u), ref.forward_dynamics(q, v, u)) < 1e-9
        theirs = ref.frame_poses(q)
        for ee, (p, _) in robot.end_effector_poses(q).items():
            assert np.abs(p - theirs[ee][0]).max() < 1e-10
        for body in robot.body_names[1:]:     # link frame origins are the joints in both
            assert np.abs(robot.body_poses(q)[body][0] - theirs[body][0]).max() < 1e-10
        L, _ = robot.momentum(q, v)
        assert np.allclose(L, ref.centroidal_momentum(q, v)[0], rtol=0, atol=1e-9)


def _refusal(tmp_path, text, name="bad.urdf") -> str:
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(ValueError) as info:
        freeflyer.load_robot(path)
    message = str(info.value)
    assert "\n" not in message and message.startswith(str(path))
    return message


def _swap(old, new):
    assert old in THIRD_PARTY
    return THIRD_PARTY.replace(old, new)


@pytest.mark.parametrize("edit, words", [
    (('name="a_elbow" type="revolute"', 'name="a_elbow" type="prismatic"'), ["joint 'a_elbow'", "prismatic"]),
    (('name="b_elbow" type="revolute"', 'name="b_elbow" type="planar"'), ["joint 'b_elbow'", "planar"]),
    (('name="b_elbow" type="revolute"', 'name="b_elbow" type="floating"'), ["joint 'b_elbow'", "floating"]),
    (('name="b_elbow" type="revolute"', 'name="b_elbow" type="screw"'), ["joint 'b_elbow'", "unknown joint type"]),
    (("</robot>", '<joint name="loop" type="continuous"><parent link="b2"/><child link="a1"/>'
                  '<limit effort="1"/></joint></robot>'), ["link 'a1'", "closed loop"]),
    (('<link name="a3">\n    <inertial><origin xyz="0.1 0 0" rpy="0 0 0"/><mass value="2"/>\n'
      '      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial>\n  </link>',
      '<link name="a3"/>'), ["link 'a3'", "<inertial>"]),
    (('<mass value="4"/>', '<mass value="0"/>'), ["link 'b1'", "mass > 0"]),
    (('<mass value="4"/>', '<mass value="-4"/>'), ["link 'b1'", "mass must be >= 0"]),
    (('<limit effort="25" velocity="2"/>', ''), ["joint 'b_shoulder'", "effort"]),
    (('rpy="0.5 0.1 0"/><mass value="4"/>\n      <inertia ixx="0.06"',
      'rpy="0.5 0.1 0"/><mass value="4"/>\n      <inertia ixx="0.0001"'), ["link 'b1'", "inertia"]),
    (('<parent link="a2"/><child link="a2_camera"/>', '<parent link="a1"/><child link="a2_camera"/>'),
     ["link 'a1'", "chain"]),
    (('type="revolute"><parent link="a1"/>', 'type="revolute"><mimic joint="a_shoulder"/><parent link="a1"/>'),
     ["joint 'a_elbow'", "mimic"]),
])
def test_unrepresentable_urdf_refused_in_one_line(tmp_path, edit, words):
    message = _refusal(tmp_path, _swap(*edit))
    for word in words:
        assert word in message, message


def test_closed_loop_without_root_refused(tmp_path):
    text = """<robot name="ring"><link name="a"/><link name="b"/>
      <joint name="ab" type="continuous"><parent link="a"/><child link="b"/><limit effort="1"/></joint>
      <joint name="ba" type="continuous"><parent link="b"/><child link="a"/><limit effort="1"/></joint></robot>"""
    assert "closed loop" in _refusal(tmp_path, text)


def test_not_a_urdf_refused(tmp_path):
    assert "not valid XML" in _refusal(tmp_path, "name: x\nplanar: true\n")
    assert "not a URDF" in _refusal(tmp_path, "<sdf version='1.6'><model name='x'/></sdf>")


def test_floating_world_root_is_skipped(tmp_path):
    """``world -floating-> base_link`` (a common way to write a floating base): the same robot."""
    text = THIRD_PARTY.replace('<link name="base_link">', '<link name="world"/>\n  <joint name="float" type="floating">'
                               '<parent link="world"/><child link="base_link"/></joint>\n  <link name="base_link">')
    a = urdf_to_mapping(THIRD_PARTY, "a.urdf")
    b = urdf_to_mapping(text, "b.urdf")
    assert a == b
