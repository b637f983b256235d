"""What the report reads from the dataset, at the function level (synthetic samples; the
figures and the real short runs are in test_report.py).

* The Monte-Carlo table's median and 95th percentile equal numpy's over the seeds whose run
  ended ok, per controller and level -- on data with several seeds a level, where the 95th
  percentile is not the median (and not the 0.95th).
* A figure's representative run (:func:`select_run`) is an ok run whenever one of the matching
  runs ended ok, whatever the names and the order; otherwise the first by name with samples.
* The index of a frame's runs (:func:`index_runs`, what the report uses) selects the same frames.
"""
from __future__ import annotations

import itertools
import re

import numpy as np
import pandas as pd
import pytest

from freeflyer.report.data import PM_NOMINAL, NotInDataset, monte_carlo_table, select_run

JOINTS = ("arm1_joint1", "arm1_joint2", "arm2_joint1", "arm2_joint2", "antenna_joint")


def _samples(name, keys, status, peak, effort_scale, torque, n=11):
    t = np.linspace(0.0, 1.0, n)
    cols = {"run": name, "status": status, "message": "" if status == "ok" else "t = 0.5 s: stopped",
            **{k.replace(".", "_"): v for k, v in keys.items()}, "t": t, "phase": "chase",
            "ee_pos_err_arm1_ee": peak * np.sin(np.pi * t), "u_f_x": effort_scale * np.ones(n),
            "u_f_y": np.zeros(n)}
    for k, j in enumerate(JOINTS):
        cols[f"u_{j}"] = torque * np.cos(t + k) * (1.0 if k else -1.0)   # max |u| = torque (k = 0, t = 0)
    return pd.DataFrame(cols)


def _mc_dataset(rng, n_seeds=7):
    runs, truth = [], {}
    for ctrl, level in itertools.product(("mb1", "tj"), (0.0, 0.1, 0.2)):
        vals = {"peak_ee_err": [], "effort": [], "torque_peak": []}
        for seed in range(n_seeds):
            status = "failed" if seed == 3 else "ok"   # one failed run a level: left out of the statistics
            peak, effort, torque = rng.lognormal(-6, 1.0), rng.lognormal(2, 0.5), rng.lognormal(0, 0.7)
            keys = {"scenario.name": "pm_capture", "robot.name": "pm_planar_3arm", "controller.name": ctrl,
                    "uncertainty.level": level, "uncertainty.seed": seed, **PM_NOMINAL}
            runs.append(_samples(f"{ctrl}-{level}-{seed}", keys, status, peak, effort, torque))
            if status == "ok":
                vals["peak_ee_err"].append(peak)
                vals["effort"].append(effort * 1.0)   # |f| = effort_scale over 1 s
                vals["torque_peak"].append(torque)
        truth[(ctrl, level)] = vals
    return pd.concat(runs, ignore_index=True), truth


def test_monte_carlo_median_and_p95_are_numpys_over_ok_seeds():
    df, truth = _mc_dataset(np.random.default_rng(95))
    table = monte_carlo_table(df).set_index(["controller", "level"])
    assert len(table) == len(truth)
    for key, vals in truth.items():
        row = table.loc[key]
        assert (row["runs"], row["ok"]) == (7, 6)
        for m, x in vals.items():
            x = np.asarray(x)
            assert row[f"{m}_median"] == pytest.approx(np.median(x), rel=1e-9)
            assert row[f"{m}_p95"] == pytest.approx(np.percentile(x, 95), rel=1e-9)
            assert abs(np.percentile(x, 95) - np.median(x)) > 0.05 * np.median(x)   # the data tells them apart


@pytest.mark.parametrize("trial", range(12))
def test_representative_run_is_ok_when_one_is(trial):
    """Runs with the same settings in several folders, in random order and with random names and
    statuses: select_run prefers an ok run, then the first by name; never one without samples
    while one with samples matches."""
    rng = np.random.default_rng(trial)
    keys = {"scenario.name": "pm_capture", "controller.name": "mb1"}
    n = int(rng.integers(2, 6))
    statuses = list(rng.choice(["ok", "failed", "diverged", "missed", "timeout"], size=n))
    if trial % 3 == 0:
        statuses = [s if s != "ok" else "failed" for s in statuses]   # no ok run at all
    names = [f"{rng.integers(1 << 30):08x}" for _ in range(n)]
    rows = []
    for name, status in zip(names, statuses):
        rows.append(_samples(name, keys, status, 1e-3, 1.0, 1.0, n=4))
    empty = pd.DataFrame({"run": ["00000000"], "status": ["ok"], "message": [""], "scenario_name": ["pm_capture"],
                          "controller_name": ["mb1"], "t": [np.nan]})   # ended ok with no samples: not drawable
    df = pd.concat([rows[i] for i in rng.permutation(n)] + ([empty] if trial % 2 else []), ignore_index=True)
    run = select_run(df, keys)
    ok_names = sorted(nm for nm, s in zip(names, statuses) if s == "ok")
    if ok_names:
        assert run.attrs["status"] == "ok" and run.attrs["run"] == ok_names[0]
    else:
        assert run.attrs["run"] == sorted(names)[0]
    assert run["t"].notna().all() and (run["run"] == run.attrs["run"]).all()
    assert np.all(np.diff(run["t"].to_numpy()) > 0)


def test_representative_run_missing_says_what_is_missing():
    with pytest.raises(NotInDataset, match="controller.name=mb2"):
        select_run(_samples("a", {"controller.name": "mb1"}, "ok", 1.0, 1.0, 1.0), {"controller.name": "mb2"})


def test_papers_figures_leave_out_a_robot_of_ones_own():
    """A run of a user's robot (not a built-in name) is not in the dataset for the papers'
    figures, which are drawn for the papers' robots: the report leaves them out, it does not fail."""
    from freeflyer.report.data import NotInDataset, robot_for

    run = pd.DataFrame({"run": ["abc"], "robot_name": ["my_servicer"]})
    with pytest.raises(NotInDataset, match="my_servicer"):
        robot_for(run)
    assert robot_for(pd.DataFrame({"run": ["abc"], "robot_name": ["uy_3dof"]})).description.name == "uy_3dof"


@pytest.mark.parametrize("trial", range(6))
def test_indexed_selection_returns_the_same_frames(trial):
    """:func:`index_runs` only changes how the rows are found: on frames whose runs are
    interleaved or contiguous, with times out of order, runs without samples, the same settings
    in two folders and mixed statuses, every selection (select_run, runs_matching,
    monte_carlo_runs) equals the frame-wide one (values, dtypes, order, attrs), also when asked twice."""
    from freeflyer.report.data import index_runs, monte_carlo_runs, runs_matching

    rng = np.random.default_rng(100 + trial)
    parts = []
    for ctrl, seed in itertools.product(("mb1", "tj"), range(3)):
        for copy in range(int(rng.integers(1, 3))):   # the same settings in one or two folders
            keys = {"scenario.name": "pm_capture", "robot.name": "pm_planar_3arm", "controller.name": ctrl,
                    "uncertainty.level": 0.1, "uncertainty.seed": seed, **PM_NOMINAL}
            status = str(rng.choice(["ok", "ok", "failed"]))
            run = _samples(f"{ctrl}-{seed}-{copy}", keys, status, rng.lognormal(-6, 1), 1.0, rng.lognormal(0, 0.5),
                           n=int(rng.integers(3, 9)))
            if rng.random() < 0.3:
                run = run.iloc[rng.permutation(len(run))]   # times out of order
            if rng.random() < 0.2:
                run = run.iloc[:1].assign(t=np.nan)   # a run without samples
            parts.append(run)
    df = pd.concat(parts, ignore_index=True)
    if trial % 2:
        df = df.iloc[rng.permutation(len(df))].reset_index(drop=True)   # runs interleaved
    fast = index_runs(df.copy())
    selections = [{"controller.name": c, "uncertainty.seed": s} for c in ("mb1", "tj", "mb2") for s in range(4)]
    for _ in range(2):
        for keys in selections + [{"scenario.name": "pm_capture"}, {"uncertainty.level": 0.2}]:
            assert runs_matching(fast, keys) == runs_matching(df, keys)
            try:
                want = select_run(df, keys, "x")
            except NotInDataset as exc:
                with pytest.raises(NotInDataset, match=f"^{re.escape(str(exc))}$"):
                    select_run(fast, keys, "x")
                continue
            got = select_run(fast, keys, "x")
            pd.testing.assert_frame_equal(got, want, check_exact=True)
            assert got.attrs == want.attrs
            got["t"] = -1.0   # the caller's own frame: changing it changes no later selection
        pd.testing.assert_frame_equal(monte_carlo_runs(fast), monte_carlo_runs(df), check_exact=True)
