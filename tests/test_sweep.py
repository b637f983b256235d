"""Sweeps through the run pipeline into one results folder (issue 9): the record layout as any
Parquet client reads it (DuckDB, Polars, pyarrow.dataset, pandas) with typed parameters, the
README's queries against load_results, what a rerun does with each status, bad configs recorded,
Submitit with several runs per array element, an Optuna study."""
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.dataset as pads
import pyarrow.parquet as pq
import pytest

import freeflyer
from freeflyer.results import records
from freeflyer.results.dataset import DatasetError, load_results, load_run_table

REPO = Path(__file__).resolve().parents[1]

# One folder, overrides mixed as people type them: no scenario= (default), 0 and 0.0 (one run),
# a config-group value that does not exist (recorded, the sweep goes on) ...
# sim.t_final=15: the capture ends at scenario.t_f = 15 s; a run stopped before is `missed`, not ok
SWEEP_A = ("controller=mb1,tj,nope", "uncertainty.level=0,0.0,0.1", "uncertainty.seed=0,1", "sim.t_final=15")
# ... then scenario= typed, planner.decel_ratio in these runs only (0.2 is the default: the
# (mb1, 0.1, seed 0) run is A's, skipped), and an infeasible t_f (failed: deterministic).
SWEEP_B = ("scenario=pm_capture", "controller=mb1", "uncertainty.level=0.1", "planner.decel_ratio=0.2,1.0",
           "scenario.t_f=15,0", "sim.t_final=15")


def _sweep(root, *overrides, launcher="parallel", rc=0):
    cmd = [sys.executable, "-m", "pipelines.run", "-m", f"hydra/launcher={launcher}", *overrides,
           f"hydra.sweep.dir={root}"]
    if launcher == "parallel":
        cmd.append("hydra.launcher.n_jobs=2")
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd=REPO, timeout=600)
    assert proc.returncode == rc, proc.stdout[-2000:] + proc.stderr[-3000:]
    return proc


def _summary(proc) -> str:
    (line,) = [ln for ln in proc.stdout.splitlines() if ln.startswith("sweep: ")]
    return line


@pytest.fixture(scope="module")
def root(tmp_path_factory):
    d = tmp_path_factory.mktemp("results")
    a = _sweep(d, *SWEEP_A, rc=1)     # bad configs: the sweep goes on, exits 1
    assert "sweep: 14 runs: 8 ok, 6 failed, 0 error, 0 timeout; 0 skipped (complete), 4 duplicate jobs" in _summary(a)
    assert "/8 runs" in a.stderr      # progress
    b = _sweep(d, *SWEEP_B, rc=1)
    assert "sweep: 4 runs: 2 ok, 2 failed, 0 error, 0 timeout; 1 skipped (complete)" in _summary(b)
    # a run of another scenario kind (U&Y, rate control) with a value that contains "/"
    single = subprocess.run([sys.executable, "-m", "pipelines.run", "scenario=uy_capture", "sim.t_final=10",
                             "scenario.name=uy/capture", f"hydra.run.dir={d}"], capture_output=True, text=True,
                            cwd=REPO, timeout=300)
    assert single.returncode == 0, single.stderr
    return d


N_RUNS = 8 + 3 + 1          # composed runs: A 8 (2 controllers x 2 levels x 2 seeds), B 3 new, U&Y 1
N_BAD = 6                   # A: controller=nope x 3 level spellings x 2 seeds, recorded by their overrides


def test_layout_is_fixed_and_readers_see_only_records(root):
    recs = sorted(root.glob("runs/*/*/*/*.parquet"))
    assert len(recs) == N_RUNS + N_BAD
    assert {p.name for p in root.iterdir()} <= {"runs", "samples", ".hydra"}
    visible = [p for p in root.rglob("*") if p.is_file() and not any(s.startswith(".") for s in p.relative_to(root).parts)]
    assert all(p.suffix == ".parquet" and re.fullmatch(r"[0-9a-f]{12}|x[0-9a-f]{11}", p.stem) for p in visible)
    for p in visible:   # every record at the same depth, the same keys
        keys = [s.split("=")[0] for s in p.relative_to(root).parts[1:-1]]
        assert keys == (["robot", "scenario", "controller"] if p.parts[len(root.parts)] == "runs"
                        else ["columns", "robot", "scenario", "controller"])
    mask = os.umask(0)
    os.umask(mask)
    assert {p.stat().st_mode & 0o777 for p in visible} == {0o666 & ~mask}
    assert (root / ".hydra" / "multirun.yaml").exists()


def test_run_table_in_every_reader_with_typed_parameters(root):
    import duckdb
    import polars as pl

    table = load_run_table(root)
    n = len(table)
    runs = f"{root}/runs/**/*.parquet"
    con = duckdb.connect()
    assert con.execute(f"select count(*) from read_parquet('{runs}')").fetchone()[0] == n   # no union_by_name
    types = dict(con.execute(f"select column_name, column_type from (describe select * from read_parquet('{runs}'))").fetchall())
    assert types["uncertainty_level"] == "DOUBLE" and types["uncertainty_seed"] == "BIGINT"
    assert types["planner_decel_ratio"] == "DOUBLE" and types["peak_ee_err"] == "DOUBLE"
    level0 = con.execute(f"select count(*) from read_parquet('{runs}') where uncertainty_level = 0").fetchone()[0]
    assert level0 == 2 * 2 + 1   # mb1/tj x 2 seeds at 0 (typed 0 and 0.0: one run each), U&Y's default 0
    assert con.execute(f"select count(*) from read_parquet('{runs}') where uncertainty_level > 0.05").fetchone()[0] == 4 + 3
    statuses = dict(con.execute(f"select status, count(*) from read_parquet('{runs}') group by status").fetchall())
    assert statuses == {"ok": N_RUNS - 2, "failed": N_BAD + 2}
    lf = pl.scan_parquet(runs)
    assert lf.collect_schema()["uncertainty_level"] == pl.Float64 and lf.collect_schema()["uncertainty_seed"] == pl.Int64
    assert lf.filter(pl.col("uncertainty_level") == 0).select(pl.len()).collect().item() == level0
    ds = pads.dataset(root / "runs", partitioning="hive")
    assert ds.schema.field("uncertainty_level").type == pa.float64() and ds.count_rows() == n
    pdf = pd.read_parquet(root / "runs")
    assert len(pdf) == n and pdf["uncertainty_level"].dtype == np.float64
    # failed runs are rows with their message; configs that did not compose keep their overrides
    bad = table[table.controller_name.isna()]
    assert len(bad) == N_BAD and all("controller=nope" in o for o in bad.overrides.map(list).map(" ".join))
    assert bad.message.str.contains("Could not find 'controller/nope'").all()
    infeasible = table[table.scenario_t_f == 0.0]
    assert len(infeasible) == 2 and infeasible.message.str.startswith("scenario.t_f: must be > 0").all()
    assert (table.git_commit.str.len() > 0).all() and table.loc[table.status == "ok", "wall_time_s"].gt(0).all()


def test_samples_in_every_reader(root):
    import duckdb
    import polars as pl

    df = load_results(root)
    with_samples = df[df.t.notna()]
    samples = f"{root}/samples/**/*.parquet"
    con = duckdb.connect()
    got = con.execute(f"select count(*), count(distinct run) from read_parquet('{samples}', union_by_name=true)").fetchone()
    assert got == (len(with_samples), with_samples.run.nunique())
    pm = f"{root}/samples/*/robot=pm_planar_3arm/**/*.parquet"     # one scenario kind: no union_by_name
    assert con.execute(f"select count(*) from read_parquet('{pm}') where uncertainty_level = 0").fetchone()[0] == \
        len(with_samples[(with_samples.uncertainty_level == 0) & (with_samples.robot_name == "pm_planar_3arm")])
    assert pl.scan_parquet(pm).select(pl.len()).collect().item() == (with_samples.robot_name == "pm_planar_3arm").sum()
    lf = pl.scan_parquet(samples, missing_columns="insert", extra_columns="ignore")
    assert lf.select(pl.len()).collect().item() == len(with_samples)
    ds = freeflyer.results_dataset(root)        # unified by name across kinds
    assert ds.count_rows() == len(with_samples) and "ee_pos_err_hand" in ds.schema.names
    assert ds.schema.field("uncertainty_seed").type == pa.int64()
    assert sum(len(pd.read_parquet(f)) for f in freeflyer.results.dataset.sample_kinds(root).values()) == len(with_samples)
    assert df.uncertainty_level.dtype == np.float64 and str(df.uncertainty_seed.dtype) == "Int64"
    counts = df.groupby("run").t.count()[with_samples.run.unique()]
    # 15 s (pm_capture) and 10 s (the U&Y line) at 20 Hz, both ends
    expected = with_samples.groupby("run").scenario_name.first().map({"pm_capture": 301, "uy/capture": 201})
    assert (counts == expected[counts.index]).all(), counts


def _readme_block(tag: str) -> str:
    text = (REPO / "README.md").read_text()
    m = re.search(rf"<!-- {tag} -->\s*```\w*\n(.*?)```", text, re.S)
    assert m, f"README has no block marked {tag}"
    return m.group(1)


def test_readme_queries_give_load_results_numbers(root):
    import duckdb
    import polars as pl

    df = load_results(root)
    ok = df[df.status == "ok"]
    ee = [c for c in ok.columns if c.startswith("ee_pos_err_")]
    peak = ok.assign(e=ok[ee].max(axis=1)).groupby(["run", "controller_name", "uncertainty_level"]).e.max()
    expected = peak.groupby(["controller_name", "uncertainty_level"]).median().sort_index()
    sql = _readme_block("query:duckdb").replace("DIR", str(root))
    got = duckdb.connect().execute(sql).df().set_index(["controller_name", "uncertainty_level"]).sort_index()
    np.testing.assert_allclose(got.iloc[:, 0].to_numpy(), expected.to_numpy(), rtol=1e-12)
    assert list(got.index) == list(expected.index)
    code = _readme_block("query:polars").replace("DIR", str(root))
    scope = {"pl": pl}
    exec(code, scope)   # the README's statement, assigned to `out`
    out = scope["out"].to_pandas().set_index(["controller_name", "uncertainty_level"]).sort_index()
    np.testing.assert_allclose(out.iloc[:, 0].to_numpy(), expected.to_numpy(), rtol=1e-12)


def _set_status(record: Path, status: str) -> None:
    table = pq.read_table(record)
    pq.write_table(table.set_column(table.schema.get_field_index("status"), "status", pa.array([status])), record)


def test_rerun_retries_exactly_the_right_runs(root, tmp_path):
    d = tmp_path / "again"
    shutil.copytree(root, d)
    table = load_run_table(d).set_index("run")
    a_ok = sorted(table[(table.status == "ok") & table.planner_decel_ratio.eq(0.2) & table.controller_name.notna()
                        & table.scenario_name.eq("pm_capture")].index)
    assert len(a_ok) == 8
    rec = {r: next(d.glob(f"runs/*/*/*/{r}.parquet")) for r in table.index}
    smp = {r: next(d.glob(f"samples/*/*/*/*/{r}.parquet"), None) for r in table.index}
    interrupted, corrupt, errored, timed_out, wrong_cols, *kept = a_ok
    rec[interrupted].unlink()                       # samples written, record not: interrupted
    rec[corrupt].write_bytes(rec[corrupt].read_bytes()[:100])   # truncated
    _set_status(rec[errored], "error")
    _set_status(rec[timed_out], "timeout")
    pq.write_table(pq.read_table(smp[wrong_cols]).drop_columns(["q_x_cm"]), smp[wrong_cols])
    infeasible = sorted(table[table.scenario_t_f == 0.0].index)
    before = {r: p.stat().st_mtime_ns for r, p in rec.items() if p.exists()}
    proc = _sweep(d, *SWEEP_A, rc=1)
    assert "5 to run, 3 already complete" in proc.stderr
    assert "8 ok" in _summary(proc) and "3 skipped" in _summary(proc)
    after = {r: p.stat().st_mtime_ns for r, p in rec.items() if p.exists()}
    rerun = {r for r in before if after[r] != before[r]} | {interrupted}
    # exactly these; the records of configs that cannot be composed are written once, not on every rerun
    assert rerun == {interrupted, corrupt, errored, timed_out, wrong_cols}
    assert len(list(d.glob("runs/*/*/*/*.parquet"))) == len(table)        # never a duplicate
    cols = [c for c in load_results(root).columns if c != "message"]
    pd.testing.assert_frame_equal(load_results(root)[cols].sort_values(["run", "t"]).reset_index(drop=True),
                                  load_results(d)[cols].sort_values(["run", "t"]).reset_index(drop=True))
    # failed runs are kept ... unless retry_failed=true
    proc = _sweep(d, *SWEEP_B, "retry_failed=true", rc=1)
    assert "2 to run, 2 already complete" in proc.stderr
    assert all(rec[r].stat().st_mtime_ns != after[r] for r in infeasible)
    assert set(load_run_table(d).set_index("run").loc[infeasible, "status"]) == {"failed"}


def test_record_state_and_unfinished_runs(tmp_path):
    """What a rerun does per status, without a sweep; a launched run that left no record is
    recorded timeout when the launcher says the time limit was hit, error otherwise."""
    from submitit.core.utils import UncompletedJobError

    from freeflyer.pipelines.sweep import JobPlan, record_unfinished
    sys.path.insert(0, str(REPO / "tests"))
    from run_config import compose_run

    cfg = compose_run(["controller=tj", "sim.t_final=0.2"])
    rid = records.run_id(cfg)
    record, _ = records.record_paths(tmp_path, cfg, rid)
    plan = JobPlan(overrides=["controller=tj"], cfg=cfg, run=rid, record=record)
    assert records.record_state(tmp_path, cfg) == (None, "no record")
    exc = UncompletedJobError("Job 4242_3 (task: 0) with path /x has timed-out too many times")
    assert record_unfinished(tmp_path, plan, exc) == "timeout"
    assert records.record_state(tmp_path, cfg) == (None, "status timeout")
    record.unlink()
    assert record_unfinished(tmp_path, plan, RuntimeError("node died")) == "error"
    assert records.read_record(record)["message"] == "no record written: node died"
    for status, kept in (("ok", True), ("missed", True), ("diverged", True), ("failed", True), ("error", False)):
        records.write_failure(tmp_path, plan.overrides, status, "x", cfg)
        assert (records.record_state(tmp_path, cfg)[0] == status) is kept
    assert records.record_state(tmp_path, cfg, retry_failed=True)[0] is None   # failed, retried on request
    # equivalent configs, one id; another value, another id
    assert records.run_id(compose_run(["controller=tj", "sim.t_final=0.2", "uncertainty.level=0"])) == rid
    assert records.run_id(compose_run(["controller=tj", "sim.t_final=0.2", "scenario.t_f=15", "planner.decel_ratio=0.2",
                                       "scenario=pm_capture"])) == rid
    assert records.run_id(compose_run(["controller=tj", "sim.t_final=0.2", "uncertainty.seed=1"])) != rid


def test_umask_respected(tmp_path):
    sys.path.insert(0, str(REPO / "tests"))
    from run_config import compose_run

    cfg = compose_run(["controller=tj", "sim.t_final=0.2"])
    old = os.umask(0o002)
    try:
        path = records.write_failure(tmp_path, [], "failed", "x", cfg)
    finally:
        os.umask(old)
    assert path.stat().st_mode & 0o777 == 0o664


def test_old_layout_refused_and_converted(tmp_path):
    from freeflyer.results.convert import convert_old_layout
    from freeflyer.results.writer import write_results
    sys.path.insert(0, str(REPO / "tests"))
    from run_config import compose_run
    import yaml

    old = tmp_path / "old"
    cfg = compose_run(["controller=tj", "uncertainty.level=0.1"])
    frame = pd.DataFrame({"t": [0.0, 0.05], "ee_pos_err_arm1_ee": [0.0, 1e-3], "u_f_x": [1.0, 2.0], "u_f_y": [0.0, 0.0]})
    write_results(old / "controller=tj/uncertainty.level=0.1/results.parquet", frame,
                  {"config": yaml.safe_dump(cfg), "status": "ok", "message": ""})
    write_results(old / "controller=mb1/results.parquet", pd.DataFrame({"t": pd.Series([], dtype=float)}),
                  {"config": yaml.safe_dump(compose_run(["controller=mb1"])), "status": "failed",
                   "message": "internal error: RuntimeError: corrupt FMU"})
    with pytest.raises(DatasetError, match="old layout.*python -m freeflyer.results.convert"):
        load_results(old)
    assert convert_old_layout(old, tmp_path / "new") == {"ok": 1, "error": 1}
    table = load_run_table(tmp_path / "new").set_index("controller_name")
    assert table.loc["tj", "run"] == records.run_id(cfg) and table.loc["tj", "peak_ee_err"] == 1e-3
    assert table.loc["mb1", "status"] == "error"       # retried by the next sweep


@pytest.mark.skipif(os.environ.get("FREEFLYER_SKIP_SUBMITIT") == "1", reason="explicitly disabled")
def test_submitit_local_packs_runs(tmp_path):
    """The cluster path (hydra/launcher=slurm) through submitit's local executor, 2 runs an element."""
    proc = _sweep(tmp_path, "scenario=pm_capture", "controller=mb1,tj,mb2", "sim.t_final=15",
                  launcher="submitit_local_small")
    assert "submitted 3 runs as 2 array elements (2 runs each, the last 1), array " in proc.stderr
    assert "3/3 runs" in proc.stderr and "3 ok" in _summary(proc)
    table = load_run_table(tmp_path)
    assert (table.status == "ok").all() and table.log_path.nunique() == 3 and table.element_log.nunique() == 2
    assert all(Path(p).exists() for p in table.log_path) and all(Path(p).exists() for p in table.element_log)
    for row in table.itertuples():   # each run's own log names it; no sweep-wide progress bars in elements
        text = Path(row.log_path).read_text()
        assert " ".join(row.overrides) in text.splitlines()[0]
    assert not any("runs, " in Path(p).read_text() for p in table.element_log)


def test_optuna_study_of_five_trials(tmp_path):
    pytest.importorskip("hydra_plugins.hydra_optuna_sweeper")
    cmd = [sys.executable, "-m", "pipelines.run", "-m", "hparams_search=pm_capture_tj", "hydra.sweeper.n_trials=5",
           "sim.t_final=15", "hydra.launcher.n_jobs=2", f"hydra.sweep.dir={tmp_path}"]   # to t_f: else missed, no objective
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd=REPO, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    import yaml

    best = yaml.safe_load((tmp_path / "optimization_results.yaml").read_text())
    table = load_run_table(tmp_path)
    assert len(table) == 5 and table.controller_name.eq("tj").all()
    ok = table[table.status == "ok"]
    assert best["best_value"] == pytest.approx(ok.peak_ee_err.min())     # the objective is the record's metric
    assert table.uncertainty_level.eq(0.1).all()
    import optuna   # the study is kept in the results folder (SQLite): a rerun resumes it

    assert len(optuna.load_study(study_name="pm_capture_tj", storage=f"sqlite:///{tmp_path}/optuna.db").trials) == 5


def test_optuna_study_in_which_every_trial_fails_ends_in_one_line_and_resumes(tmp_path):
    pytest.importorskip("hydra_plugins.hydra_optuna_sweeper")
    import optuna
    import yaml

    # pm_capture has no counter momentum: every trial's objective is NULL, every trial fails
    cmd = [sys.executable, "-m", "pipelines.run", "-m", "hparams_search=pm_capture_tj", "hydra.sweeper.n_trials=2",
           "objective.metric=peak_counter_momentum", "sim.t_final=15", "hydra.launcher.n_jobs=2",
           f"hydra.sweep.dir={tmp_path}"]
    for attempt in (1, 2):
        proc = subprocess.run(cmd, capture_output=True, text=True, cwd=REPO, timeout=600)
        assert proc.returncode == 1, proc.stderr[-3000:]
        assert "No trials are completed yet" not in proc.stderr and "Record does not exist" not in proc.stderr
        assert "peak_counter_momentum is NULL" in proc.stdout + proc.stderr     # each trial says why it failed
        (line,) = [ln for ln in proc.stderr.splitlines() if ln.startswith("optuna: every trial")]
        assert "pm_capture_tj" in line
        result = yaml.safe_load((tmp_path / "optimization_results.yaml").read_text())
        assert result["best_value"] is None and result["n_complete"] == 0 and result["message"] == line
        study = optuna.load_study(study_name="pm_capture_tj", storage=f"sqlite:///{tmp_path}/optuna.db")
        assert len(study.trials) == 2 * attempt     # the second sweep continued the stored study


def test_objective_of_a_run_that_did_not_end_ok_is_a_clear_failure(tmp_path):
    from freeflyer.pipelines.run import ObjectiveError, objective
    sys.path.insert(0, str(REPO / "tests"))
    from run_config import compose_run

    cfg = compose_run(["controller=tj"])
    path = records.write_failure(tmp_path, [], "diverged", "t = 3.000 s: speed above 1e3", cfg)
    with pytest.raises(ObjectiveError, match="ended diverged .*speed above"):
        objective({"record": path}, "peak_ee_err")


def test_main_job_runs_folder_passes_the_readers(tmp_path):
    """The main job (pipelines.paper) records its runs like a sweep: a few of its runs, shortened."""
    import duckdb
    import polars as pl
    import yaml

    from freeflyer.pipelines import paper

    listed = yaml.safe_load((REPO / "conf/paper.yaml").read_text())["runs"]
    picked = [listed[0], listed[1], next(o for o in listed if "scenario=uy_capture" in o),
              next(o for o in listed if "scenario=uy_deploy" in o),
              next(o for o in paper.study_runs(REPO / "conf/experiment/uncertainty_study.yaml", 1)
                   if "controller=mb1" in o and "uncertainty.level=0.1" in o)]   # = listed[0]
    jobs = [list(o) + ["sim.t_final=0.5"] for o in picked]
    statuses = [paper._job(o, str(tmp_path))[1] for o in jobs]
    # 0.5 s: the captures and the line end before their task (missed), the joint motion ends ok
    assert sorted(statuses) == ["missed"] * 3 + ["ok", "skipped"], statuses   # the study's mb1/0.1/seed 0 run is Fig. 4's
    runs = f"{tmp_path}/runs/**/*.parquet"
    n = len(jobs) - 1
    assert duckdb.connect().execute(f"select count(*) from read_parquet('{runs}')").fetchone()[0] == n
    assert pl.scan_parquet(runs).select(pl.len()).collect().item() == n
    assert pads.dataset(tmp_path / "runs", partitioning="hive").count_rows() == n == len(pd.read_parquet(tmp_path / "runs"))
    samples = duckdb.connect().execute(f"select count(distinct run) from read_parquet('{tmp_path}/samples/**/*.parquet', "
                                       "union_by_name=true)").fetchone()[0]
    assert samples == n == load_results(tmp_path).run.nunique()


def test_single_run_that_does_not_end_ok_exits_nonzero(tmp_path):
    """RMRC stopping at a singular J* (a run that starts, then fails): exit 1 and a record."""
    proc = subprocess.run([sys.executable, "-m", "pipelines.run", "scenario=uy_capture", "sim.t_final=0.5",
                           "controller.min_manipulability=100", f"hydra.run.dir={tmp_path}"],
                          capture_output=True, text=True, cwd=REPO, timeout=300)
    assert proc.returncode == 1 and proc.stdout.startswith("failed: "), proc.stdout + proc.stderr
    (row,) = load_run_table(tmp_path).itertuples()
    assert row.status == "failed" and "singular" in row.message
