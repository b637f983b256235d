"""The generated documentation says what the code does: the robot-file key table (which the
reader takes its allowed keys from, and the docs' reference is generated from) gives each key's
default as the reader applies it, and the config reference lists every schema key."""
from __future__ import annotations

import copy
import math
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from freeflyer.model.description import parse_robot
from freeflyer.model.description_keys import ROBOT_KEYS

ROOT = Path(__file__).resolve().parents[1]
SPATIAL = yaml.safe_load((ROOT / "conf/robot/uy_3dof.yaml").read_text())
PLANAR = yaml.safe_load((ROOT / "conf/robot/pm_planar_3arm.yaml").read_text())

# where each key of a mapping lives in a robot file, and how to find its parsed value
_PLACES = {
    "<root>": lambda d: d,
    "spacecraft": lambda d: d["spacecraft"],
    "appendage": lambda d: d["appendages"][0],
    "link": lambda d: d["appendages"][0]["links"][1],
    "home_planar": lambda d: d.setdefault("home", {}),
    "home_spatial": lambda d: d.setdefault("home", {}),
}
_PARSED = {
    ("<root>", "planar"): lambda r: r.planar,
    ("<root>", "home"): lambda r: np.concatenate([r.home_cm_position, r.home_attitude]),
    ("spacecraft", "name"): lambda r: r.spacecraft.name,
    ("appendage", "mount_rpy_deg"): lambda r: r.appendages[0].mount_rpy,
    ("appendage", "end_effector"): lambda r: r.appendages[0].end_effector,
    ("link", "axis"): lambda r: r.appendages[0].links[1].axis,
    ("link", "twist_deg"): lambda r: r.appendages[0].links[1].twist,
    ("link", "home_deg"): lambda r: r.appendages[0].links[1].home,
    ("home_planar", "cm_position"): lambda r: r.home_cm_position,
    ("home_planar", "attitude_deg"): lambda r: r.home_attitude[2],
    ("home_spatial", "cm_position"): lambda r: r.home_cm_position,
    ("home_spatial", "attitude_rpy_deg"): lambda r: r.home_attitude,
}


def _expected(kind, spec, robot):
    if spec.default == "<appendage name>_ee":
        return f"{robot['appendages'][0]['name']}_ee"
    value = yaml.safe_load(spec.default)
    if kind == "<root>" and spec.key == "home":
        return np.zeros(6)
    if spec.key.endswith("_deg"):
        value = np.deg2rad(value) if isinstance(value, list) else math.radians(value)
    return value


def _base(kind):
    if kind == "home_planar":
        return PLANAR
    if kind == "<root>":
        return None  # per key below
    return SPATIAL


CASES = [(kind, spec) for kind, specs in ROBOT_KEYS.items() for spec in specs]


@pytest.mark.parametrize("kind, spec", CASES, ids=[f"{k}.{s.key}" for k, s in CASES])
def test_each_key_is_required_or_has_the_documented_default(kind, spec):
    robot = _base(kind) or (PLANAR if spec.key == "planar" else SPATIAL)
    if kind == "<root>" and spec.key == "planar":
        robot = SPATIAL  # a spatial robot without `planar` is read as spatial (default false)
    data = copy.deepcopy(robot)
    place = _PLACES[kind](data)
    place.pop(spec.key, None)
    if spec.default is None:
        with pytest.raises(ValueError, match=rf"{spec.key}: missing key"):
            parse_robot(data, source="robot.yaml")
        return
    parsed = _PARSED[(kind, spec.key)](parse_robot(data, source="robot.yaml"))
    expected = _expected(kind, spec, robot)
    if isinstance(expected, str) or isinstance(expected, bool):
        assert parsed == expected
    else:
        np.testing.assert_allclose(parsed, expected, atol=0)


def test_every_optional_key_has_a_check():
    """A default added to the table without a check here would be documentation unchecked."""
    optional = {(k, s.key) for k, specs in ROBOT_KEYS.items() for s in specs if s.default is not None}
    assert optional == set(_PARSED)


def test_the_built_in_robots_use_only_documented_keys():
    for path in sorted((ROOT / "conf/robot").glob("*.yaml")):
        data = yaml.safe_load(path.read_text())
        allowed = {kind: {s.key for s in specs} for kind, specs in ROBOT_KEYS.items()}
        assert set(data) <= allowed["<root>"]
        for app in data["appendages"]:
            assert set(app) <= allowed["appendage"]
            for link in app["links"]:
                assert set(link) <= allowed["link"]


def test_config_reference_lists_every_schema_leaf():
    sys.path.insert(0, str(ROOT / "docs" / "_ext"))
    try:
        from freeflyer_docs import schema_rows
    finally:
        sys.path.pop(0)
    from freeflyer.pipelines.schema import RunConf, SimConf

    keys = [row[0].strip("`") for row in schema_rows(RunConf)]
    assert len(keys) == len(set(keys))
    for name in ("controller.kp", "uncertainty.level", "uncertainty.seed", "sim.t_final", "sim.plant",
                 "scenario.kind", "objective.metric", "retry_failed"):
        assert name in keys
    import dataclasses

    assert {f"sim.{f.name}" for f in dataclasses.fields(SimConf)} <= set(keys)
    meaning = {row[0].strip("`"): row[3] for row in schema_rows(RunConf)}
    assert "native | fmu" in meaning["sim.plant"]   # the comment beside the field is its meaning
