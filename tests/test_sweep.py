"""Sweeps through the run pipeline: Hive-style run directories, the dataset, failure recording,
resuming, corrupt runs, and the SLURM path through submitit's local executor."""
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import freeflyer
from freeflyer.results.dataset import DatasetError, load_results

REPO = Path(__file__).resolve().parents[1]


def _sweep(sweep_dir, *overrides, launcher="parallel"):
    cmd = [sys.executable, "-m", "pipelines.run", "-m", f"hydra/launcher={launcher}", *overrides,
           f"hydra.sweep.dir={sweep_dir}"]
    if launcher == "parallel":
        cmd.append("hydra.launcher.n_jobs=2")
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd=REPO, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return proc


SWEEP = ("scenario=pm_capture", "controller=mb1,tj", "uncertainty.level=0,0.1", "sim.t_final=0.5")


@pytest.fixture(scope="module")
def sweep_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("sweep")
    proc = _sweep(d, *SWEEP)
    assert "4/4 runs" in proc.stderr  # the progress bar
    return d


def _frame(d):
    df = load_results(d)
    keep = [c for c in df.columns if c not in ("message",)]
    return df[keep].sort_values(["run", "t"]).reset_index(drop=True)


def test_runs_land_in_hive_style_directories(sweep_dir):
    runs = sorted(str(p.parent.relative_to(sweep_dir)) for p in sweep_dir.rglob("results.parquet"))
    assert len(runs) == 4
    assert "controller=tj/scenario=pm_capture/sim.t_final=0.5/uncertainty.level=0.1" in runs


def test_load_results_types_swept_keys(sweep_dir):
    df = load_results(sweep_dir)
    assert df["uncertainty.level"].dtype == np.float64  # "0" stays a float: typed from the config
    assert set(df["uncertainty.level"]) == {0.0, 0.1}
    assert set(df["controller.name"]) == {"mb1", "tj"}
    assert (df.status == "ok").all()
    assert df.groupby("run").t.count().eq(11).all()  # 0.5 s at 20 Hz, both ends
    table = freeflyer.results_dataset(sweep_dir).to_table(columns=["t", "controller"])
    assert table.num_rows == len(df)


def test_failed_run_is_recorded_and_sweep_goes_on(tmp_path):
    _sweep(tmp_path, "scenario=pm_capture", "controller=mb1", "scenario.t_f=15,0", "sim.t_final=0.5")
    df = load_results(tmp_path)
    status = df.groupby("scenario.t_f").status.first()
    assert status[15.0] == "ok" and status[0.0] == "failed"
    assert df[df["scenario.t_f"] == 0.0].message.iloc[0].startswith("scenario.t_f: must be > 0")


def test_resumed_sweep_equals_uninterrupted(sweep_dir, tmp_path):
    """Interrupt halfway (two runs have no results yet), re-run: complete runs are skipped,
    the rest run, and the dataset equals the uninterrupted one."""
    import shutil

    resumed = tmp_path / "resumed"
    shutil.copytree(sweep_dir, resumed)
    files = sorted(resumed.rglob("results.parquet"))
    for f in files[:2]:
        f.unlink()
    kept_mtime = files[2].stat().st_mtime_ns
    _sweep(resumed, *SWEEP)
    assert files[2].stat().st_mtime_ns == kept_mtime  # complete run not redone
    a, b = _frame(sweep_dir), _frame(resumed)
    pd.testing.assert_frame_equal(a, b)


def test_corrupt_and_partial_runs_are_reported(sweep_dir, tmp_path):
    import shutil

    bad = tmp_path / "bad"
    shutil.copytree(sweep_dir, bad)
    files = sorted(bad.rglob("results.parquet"))
    files[0].write_bytes(b"not parquet at all")
    files[1].unlink()  # a run that started (its .hydra exists) but never finished
    with pytest.raises(DatasetError, match="corrupt results file|incomplete run"):
        load_results(bad)
    with pytest.warns(UserWarning, match="skipped incomplete or corrupt runs"):
        df = load_results(bad, on_error="skip")
    assert df.run.nunique() == 2


@pytest.mark.skipif(os.environ.get("FREEFLYER_SKIP_SUBMITIT") == "1", reason="explicitly disabled")
def test_submitit_local_launcher_runs_a_small_sweep(tmp_path):
    """The cluster path (hydra/launcher=slurm) tested through submitit's local executor."""
    _sweep(tmp_path, "scenario=pm_capture", "controller=mb1,tj", "sim.t_final=0.5", launcher="submitit_local_small")
    df = load_results(tmp_path)
    assert df.run.nunique() == 2 and (df.status == "ok").all()
