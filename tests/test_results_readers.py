"""Samples and run records of a results folder that mixes every scenario kind, read by every
reader the README names (issue 19): each ``samples/columns=<kind>/`` folder is read whole in one
call by pandas, pyarrow.dataset, Polars and DuckDB (the same columns and values as
``load_results``); across kinds DuckDB's ``union_by_name`` and ``results_dataset`` see every
column; metrics that do not apply are NULL, so the README's queries agree with ``load_results``."""
import re
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.dataset as pads
import pytest

from freeflyer.results import records
from freeflyer.results.dataset import load_results, load_run_table, results_dataset, sample_kinds

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "tests"))
from run_config import compose_run  # noqa: E402

SCENARIOS = ("pm_capture", "pm_3d_singularity", "pm_spatial_capture", "uy_deploy", "uy_cyclic", "uy_capture",
             "uy_capture_3axis", "uy_capture_2axis")
HIVE = {"columns", "robot", "scenario", "controller"}


@pytest.fixture(scope="module")
def mixed(tmp_path_factory):
    from freeflyer.pipelines.run import run_job

    root = tmp_path_factory.mktemp("mixed")
    # the U&Y lines run to their t_f (rate-level: cheap), so ok runs with end-effector errors exist;
    # the rest stop at 0.3 s (a capture or slew that short is missed, its samples as complete)
    jobs = [[f"scenario={s}", "sim.t_final=10" if s.startswith("uy_capture") else "sim.t_final=0.3"] for s in SCENARIOS]
    jobs.append(["scenario=pm_capture", "controller=tj", "sim.t_final=0.3"])   # two controllers in one kind
    for overrides in jobs:
        cfg = compose_run(overrides, plain=False)
        info = run_job(cfg, root, sweeping=True, overrides=overrides)
        # 0.3 s ends a capture, slew or line before its t_f (missed); the samples are what is read here
        assert info["status"] in ("ok", "missed"), info
    return root


def _kind_runs(root, kind):
    table = load_run_table(root)
    return table[table.samples_path.fillna("").str.startswith(f"samples/columns={kind}/")]


def test_every_reader_reads_each_kind_folder_whole(mixed):
    import duckdb
    import polars as pl

    kinds = sample_kinds(mixed)
    assert len(kinds) == 5        # pm planar, 3-D slew, spatial capture, U&Y joint motion, U&Y line
    df = load_results(mixed)
    for kind, folder in kinds.items():
        runs = _kind_runs(mixed, kind)
        (columns,) = set(runs.samples_columns)       # one kind: one set of columns
        columns = columns.split(",")
        expected = df[df.run.isin(runs.run)].dropna(axis=1, how="all")
        assert set(expected.columns) - {"status", "message"} <= set(columns)
        readers = {
            "pandas": pd.read_parquet(folder),
            "pyarrow": pads.dataset(folder, partitioning="hive").to_table().to_pandas(),
            "polars": pl.scan_parquet(f"{folder}/**/*.parquet").collect().to_pandas(),
            "duckdb": duckdb.connect().execute(f"select * from read_parquet('{folder}/**/*.parquet')").df(),
        }
        for name, got in readers.items():
            assert [c for c in got.columns if c not in HIVE] == columns, name
            got = got.sort_values(["run", "t"]).reset_index(drop=True)
            want = expected.sort_values(["run", "t"]).reset_index(drop=True)
            for col in want.columns.drop(["status", "message"]):
                a, b = got[col].to_numpy(), want[col].to_numpy()
                if a.dtype.kind == "f" or b.dtype.kind == "f":
                    np.testing.assert_array_equal(a.astype(float), b.astype(float), err_msg=f"{name}: {col}")
                else:
                    assert [str(x) for x in a] == [str(x) for x in b], f"{name}: {col}"


def test_across_kinds_every_column_is_read(mixed):
    import duckdb

    df = load_results(mixed)
    every = set(df.columns) - {"status", "message"}
    got = duckdb.connect().execute(f"select * from read_parquet('{mixed}/samples/**/*.parquet', union_by_name=true)").df()
    assert set(got.columns) - HIVE == every and len(got) == len(df)
    ds = results_dataset(mixed)
    assert set(ds.schema.names) - HIVE == every and ds.count_rows() == len(df)
    import polars as pl   # the README's Polars form across kinds
    lf = pl.concat([pl.scan_parquet(f"{d}/**/*.parquet") for d in sample_kinds(mixed).values()], how="diagonal")
    assert set(lf.collect_schema().names()) - HIVE == every and lf.select(pl.len()).collect().item() == len(df)
    uy = ds.to_table(filter=pads.field("scenario") == "uy_capture_3axis").to_pandas()
    assert uy.lc_x.notna().all() and uy.target_x.isna().all()   # its own columns kept, pm_capture's null


def test_metrics_that_do_not_apply_are_null(mixed):
    import duckdb

    runs = f"{mixed}/runs/**/*.parquet"
    con = duckdb.connect()
    nan = con.execute(f"select count(*) from read_parquet('{runs}') where isnan(peak_ee_err) or isnan(peak_thrust) "
                      "or isnan(peak_counter_momentum) or isnan(peak_base_rotation) or isnan(thrust_impulse)").fetchone()
    assert nan == (0,)
    deploy = con.execute(f"select peak_ee_err, final_ee_err, peak_thrust from read_parquet('{runs}') "
                         "where scenario_name = 'uy_deploy'").fetchall()
    assert deploy == [(None, None, None)]     # joint motion: no end-effector goal, no thrusters
    counter = dict(con.execute(f"select scenario_name, peak_counter_momentum from read_parquet('{runs}')").fetchall())
    assert counter["uy_capture_3axis"] > 0 and counter["pm_capture"] is None and counter["pm_3d_singularity"] is None


def _readme_block(tag: str) -> str:
    m = re.search(rf"<!-- {tag} -->\s*```\w*\n(.*?)```", (REPO / "README.md").read_text(), re.S)
    assert m, f"README has no block marked {tag}"
    return m.group(1)


def test_readme_queries_agree_with_load_results_on_mixed_kinds(mixed):
    import duckdb
    import polars as pl

    df = load_results(mixed)
    ok = df[df.status == "ok"]
    ee = [c for c in ok.columns if c.startswith("ee_pos_err_")]
    peak = ok.assign(e=ok[ee].max(axis=1)).groupby(["run", "controller_name", "uncertainty_level"]).e.max()
    # a run without end effectors (uy_deploy) has no peak error: left out, as SQL leaves out NULL
    expected = peak.dropna().groupby(["controller_name", "uncertainty_level"]).agg(["median", "count"]).sort_index()
    deploy = load_run_table(mixed).query("scenario_name == 'uy_deploy'")
    assert len(deploy) == 1 and deploy.run.iloc[0] not in peak.dropna().index.get_level_values("run")
    sql = _readme_block("query:duckdb").replace("DIR", str(mixed))
    got = duckdb.connect().execute(sql).df().set_index(["controller_name", "uncertainty_level"]).sort_index()
    np.testing.assert_allclose(got.median_peak_ee_err.to_numpy(), expected["median"].to_numpy(), rtol=1e-12)
    assert got.runs.tolist() == expected["count"].tolist()
    scope = {"pl": pl}
    exec(_readme_block("query:polars").replace("DIR", str(mixed)), scope)
    out = scope["out"].to_pandas().set_index(["controller_name", "uncertainty_level"]).sort_index()
    np.testing.assert_allclose(out.median_peak_ee_err.to_numpy(), expected["median"].to_numpy(), rtol=1e-12)
    assert out.runs.tolist() == expected["count"].tolist()
    assert list(got.index) == list(out.index) == list(expected.index)


def test_run_table_from_summaries_is_the_records_table_and_rereads_rewritten_records(tmp_path, monkeypatch):
    """The summaries (compaction) give the same run table as the records themselves, and a record
    rewritten since its summary (same name) is read from the record, not from the summary."""
    from freeflyer.results import dataset

    base = compose_run(["sim.t_final=0.3"])
    cfgs = [{**base, "uncertainty": {**base["uncertainty"], "seed": k}} for k in range(25)]
    summary = records.RecordSummary(tmp_path, every=10)
    for k, cfg in enumerate(cfgs):
        records.write_failure(tmp_path, [f"uncertainty.seed={k}"], "ok", "", cfg, summary=summary)
    summary.flush()
    assert len(list((tmp_path / records.SUMMARY_DIR).glob("*.parquet"))) == 3     # 10 + 10 + 5
    # rewritten after its summary, under the same name
    records.write_failure(tmp_path, ["uncertainty.seed=3"], "error", "rewritten", cfgs[3])
    reads = []
    real = dataset._read_one
    monkeypatch.setattr(dataset, "_read_one", lambda name: reads.append(name) or real(name))
    from_summaries = load_run_table(tmp_path)
    assert len(reads) == 1 and reads[0].endswith(f"{records.run_id(cfgs[3])}.parquet")   # only the rewritten one
    row = from_summaries.set_index("run").loc[records.run_id(cfgs[3])]
    assert row.status == "error" and row.message == "rewritten"
    # the same table as reading every record (no cache, no summaries)
    import shutil

    (tmp_path / ".hydra" / "run_table.parquet").unlink()
    shutil.rmtree(tmp_path / records.SUMMARY_DIR)
    direct = load_run_table(tmp_path)
    pd.testing.assert_frame_equal(from_summaries.sort_values("run").reset_index(drop=True),
                                  direct.sort_values("run").reset_index(drop=True))
