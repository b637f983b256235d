"""Bad robot files: one ValueError line naming the file and the key."""
import copy
from pathlib import Path

import numpy as np
import pytest
import yaml

import freeflyer

BUILTIN = Path(freeflyer.model.robot.BUILTIN_ROBOT_DIR)


def _load_builtin(name):
    return yaml.safe_load((BUILTIN / f"{name}.yaml").read_text())


def _write(tmp_path, data, name="bad_robot.yaml"):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data))
    return path


def _mutate(name, fn):
    data = copy.deepcopy(_load_builtin(name))
    fn(data)
    return data


CASES = [
    ("negative link mass", "pm_planar_3arm", lambda d: d["appendages"][0]["links"][1].__setitem__("mass", -1.0),
     r"appendages\[0\]\.links\[1\]\.mass: must be > 0"),
    ("zero spacecraft mass", "uy_3dof", lambda d: d["spacecraft"].__setitem__("mass", 0.0),
     r"spacecraft\.mass: must be > 0"),
    ("non-symmetric inertia", "uy_3dof",
     lambda d: d["spacecraft"].__setitem__("inertia", [[1400, 5, 0], [0, 1400, 0], [0, 0, 2040]]),
     r"spacecraft\.inertia: inertia tensor is not symmetric"),
    ("non positive definite inertia", "uy_3dof",
     lambda d: d["appendages"][0]["links"][0].__setitem__("inertia", [0.1, -0.1, 0.1]),
     r"appendages\[0\]\.links\[0\]\.inertia: inertia tensor is not positive definite"),
    ("triangle inequality", "uy_3dof",
     lambda d: d["appendages"][0]["links"][1].__setitem__("inertia", [0.25, 1.0, 26.0]),
     r"appendages\[0\]\.links\[1\]\.inertia: .*triangle inequality"),
    ("zero joint axis", "uy_3dof", lambda d: d["appendages"][0]["links"][2].__setitem__("axis", [0, 0, 0]),
     r"appendages\[0\]\.links\[2\]\.axis: joint axis must be non-zero"),
    ("missing key", "pm_planar_3arm", lambda d: d["appendages"][2]["links"][0].pop("l"),
     r"appendages\[2\]\.links\[0\]\.l: missing key"),
    ("missing spacecraft", "pm_planar_3arm", lambda d: d.pop("spacecraft"), r"spacecraft: missing key"),
    ("wrong type", "pm_planar_3arm", lambda d: d["spacecraft"].__setitem__("mass", "heavy"),
     r"spacecraft\.mass: must be a number"),
    ("planar axis", "pm_planar_3arm", lambda d: d["appendages"][0]["links"][0].__setitem__("axis", [1, 0, 0]),
     r"appendages\[0\]\.links\[0\]\.axis: planar robot"),
    ("duplicate joint", "uy_3dof", lambda d: d["appendages"][0]["links"][1].__setitem__("joint", "joint1"),
     r"appendages\[0\]\.links\[1\]\.joint: duplicate joint name"),
    ("negative limit", "pm_planar_3arm", lambda d: d["spacecraft"].__setitem__("max_force", [20.0, -1.0]),
     r"spacecraft\.max_force: limits must be > 0"),
]


@pytest.mark.parametrize("label,name,mutate,pattern", CASES, ids=[c[0] for c in CASES])
def test_bad_robot_file_names_file_and_key(tmp_path, label, name, mutate, pattern):
    path = _write(tmp_path, _mutate(name, mutate))
    with pytest.raises(ValueError) as info:
        freeflyer.load_robot(path)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(str(path) + ": ")
    assert __import__("re").search(pattern, message), message


def test_unknown_robot_name():
    names = sorted(p.stem for p in BUILTIN.glob("*.yaml"))   # the files of conf/robot, read here
    assert {"pm_planar_3arm", "pm_spatial_2arm", "pm_spatial_6dof", "uy_3dof"} <= set(names)
    with pytest.raises(ValueError, match=rf"^no_such_robot: unknown robot name \(built-ins: {', '.join(names)}\)$"):
        freeflyer.load_robot("no_such_robot")


def test_unreadable_and_invalid_yaml(tmp_path):
    missing = tmp_path / "absent.yaml"
    with pytest.raises(ValueError, match=r"absent\.yaml: cannot read robot file"):
        freeflyer.load_robot(missing)
    broken = tmp_path / "broken.yaml"
    broken.write_text("spacecraft: [unclosed\n")
    with pytest.raises(ValueError, match=r"broken\.yaml: not valid YAML"):
        freeflyer.load_robot(broken)


def test_builtins_load_and_have_documented_names(pm_robot, uy_robot):
    assert pm_robot.nv == 8 and uy_robot.nv == 9
    assert pm_robot.coordinate_names == ["x_cm", "y_cm", "theta0", "arm1_joint1", "arm1_joint2",
                                         "arm2_joint1", "arm2_joint2", "antenna_joint"]
    assert pm_robot.velocity_names == pm_robot.coordinate_names
    assert pm_robot.actuator_names[:3] == ["f_x", "f_y", "n_z"]
    assert uy_robot.actuator_names == ["f_x", "f_y", "f_z", "n_x", "n_y", "n_z", "joint1", "joint2", "joint3"]
    assert uy_robot.velocity_names[3:6] == ["omega0_x", "omega0_y", "omega0_z"]
    assert len(uy_robot.coordinate_names) == uy_robot.nq == 10
    assert pm_robot.body_names[0] == "spacecraft" and uy_robot.body_names == ["satellite", "link1", "link2", "link3"]
    np.testing.assert_allclose(pm_robot.actuator_limits, [20, 20, 10, 7, 5, 7, 5, 7])  # Table II


def test_exported_urdf_round_trips_names(tmp_path, uy_robot):
    path = uy_robot.export_urdf(tmp_path / "uy.urdf")
    text = path.read_text()
    for name in uy_robot.body_names + uy_robot.end_effector_names + uy_robot.joint_names:
        assert f'"{name}"' in text
