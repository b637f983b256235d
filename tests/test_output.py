"""Legible output: one log line per run for actuator saturation (count and first occurrence),
and a warning when seeds are swept where they change nothing (uncertainty.level = 0)."""
from __future__ import annotations

import logging

import numpy as np

from freeflyer.control.mb1 import MB1Controller
from freeflyer.pipelines.sweep_warnings import seed_sweep_warnings
from freeflyer.scenarios.closed_loop import run_closed_loop, saturation_summary
from test_behaviour_closed_loop import BIG_OFFSET, GAINS, HoldScenario


def test_saturation_is_one_line_with_the_count_and_the_first_occurrence(pm_robot, caplog):
    dt = 0.01
    with caplog.at_level(logging.INFO, logger="freeflyer"):
        res = run_closed_loop(pm_robot, MB1Controller(pm_robot, *GAINS), HoldScenario(pm_robot, BIG_OFFSET),
                              0.3, dt, dt)
    lines = [r.getMessage() for r in caplog.records if "saturated" in r.getMessage()]
    assert len(lines) == 1, lines
    n_sat = np.asarray(res.columns["n_saturated"])
    assert n_sat.sum() > len(pm_robot.actuator_names), "the test needs many saturated steps"
    k0 = int(np.argmax(n_sat > 0))
    limits = dict(zip(pm_robot.actuator_names, pm_robot.actuator_limits))
    first = next(n for n in pm_robot.actuator_names if abs(res.columns[f"u_{n}"][k0]) == limits[n])
    # output rate = control rate here, so every control step is a row
    assert lines[0].startswith(f"actuators saturated at {int((n_sat > 0).sum())} control step(s) (")
    assert lines[0].endswith(f"first at t = {res.columns['t'][k0]:.3f} s: {first}")
    for name, count in res.saturation_counts.items():
        assert (f"{name} {count}" in lines[0]) == (count > 0)


def test_no_saturation_line_when_nothing_saturates():
    assert saturation_summary({"a": 0, "b": 0}, 0, None) is None
    assert saturation_summary({"a": 3, "b": 0}, 3, (0.25, "a")) == \
        "actuators saturated at 3 control step(s) (a 3); first at t = 0.250 s: a"


def _cfg(level, seed, controller="mb1"):
    return {"scenario": {"name": "pm_capture"}, "controller": {"name": controller},
            "uncertainty": {"level": level, "seed": seed, "bodies": "all"}}


def test_seeds_swept_at_level_zero_warn_once_per_group():
    sweep = [_cfg(0.0, s) for s in range(3)] + [_cfg(0.1, s) for s in range(3)] + [_cfg(0, s, "tj") for s in (1, 2)]
    lines = seed_sweep_warnings(sweep + [None])
    assert len(lines) == 2
    assert "3 values" in lines[0] and "pm_capture/mb1" in lines[0] and "uncertainty.level=0" in lines[0]
    assert "2 values" in lines[1] and "pm_capture/tj" in lines[1]


def test_no_seed_warning_for_level_above_zero_or_one_seed():
    assert seed_sweep_warnings([_cfg(0.1, s) for s in range(5)]) == []
    assert seed_sweep_warnings([_cfg(0.0, 0, c) for c in ("mb1", "tj")]) == []
    assert seed_sweep_warnings([_cfg(0.0, 0), _cfg(0.1, 1)]) == []
