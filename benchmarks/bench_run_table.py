"""The run table of 10 000 runs built from nothing (no run-table cache), issue 19's target
<= 5 s on 2 cores.

10 000 run records are fabricated with the writer (``records.write_failure`` with status ok,
3 controllers x 3334 seeds of one composed config), through a
:class:`~freeflyer.results.records.RecordSummary` as a sweep's workers write them; then
``load_run_table`` without its cache (from the summaries, each row verified against its
record's name, mtime, size and inode), and, for comparison, a sample of the records read one
by one without summaries (extrapolated to 10 000); and the README's DuckDB and Polars queries
(the blocks marked ``query:duckdb`` / ``query:polars``) over the same 10 000 record files.
Wall and CPU time (all threads of this process) are printed for each.

    python benchmarks/bench_run_table.py [--runs 10000] [--direct-sample 300] [--dir DIR]

``--dir DIR`` keeps the fabricated folder in DIR and reuses it when it already holds the runs
(fabricating 10 000 records takes minutes).
"""
import argparse
import re
import shutil
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "tests"))


def fabricate(root: Path, n: int, summarize: bool = True) -> float:
    from run_config import compose_run

    from freeflyer.results import records

    base = compose_run(["sim.t_final=1"])
    summary = records.RecordSummary(root, every=50) if summarize else None
    t0 = time.perf_counter()
    for k in range(n):
        cfg = {**base, "controller": {**base["controller"], "name": ("mb1", "mb2", "tj")[k % 3]},
               "uncertainty": {**base["uncertainty"], "seed": k}}
        records.write_failure(root, [f"uncertainty.seed={k}"], "ok", "", cfg, summary=summary)
    if summary is not None:
        summary.flush()
    return time.perf_counter() - t0


def readme_block(tag: str) -> str:
    m = re.search(rf"<!-- {tag} -->\s*```\w*\n(.*?)```", (REPO / "README.md").read_text(), re.S)
    return m.group(1)


def readme_queries(root: Path) -> None:
    """The README's DuckDB and Polars queries over ``root``'s run records, timed."""
    import duckdb
    import polars as pl

    sql = readme_block("query:duckdb").replace("DIR", str(root))
    rows, wall, cpu = timed(lambda: duckdb.connect().sql(sql).fetchall())
    print(f"README DuckDB query over {root / 'runs'}: {len(rows)} groups, {wall:.2f} s wall, {cpu:.2f} s CPU")
    code = readme_block("query:polars").replace("DIR", str(root))

    def polars_query():
        scope = {"pl": pl}
        exec(code, scope)
        return scope["out"]
    out, wall, cpu = timed(polars_query)
    print(f"README Polars query: {len(out)} groups, {wall:.2f} s wall, {cpu:.2f} s CPU")
    cache = sql.replace(f"'{root}/runs/**/*.parquet'", f"'{root}/.hydra/run_table.parquet'")
    assert cache != sql
    again, wall, cpu = timed(lambda: duckdb.connect().sql(cache).fetchall())
    assert again == rows
    print(f"the same DuckDB query over the run-table cache (one file, load_run_table refreshed it): "
          f"{wall:.2f} s wall, {cpu:.2f} s CPU")


def timed(fn):
    t0, c0 = time.perf_counter(), time.process_time()
    out = fn()
    return out, time.perf_counter() - t0, time.process_time() - c0


def main():
    import freeflyer
    from freeflyer.results.dataset import _CACHE

    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=10_000)
    ap.add_argument("--direct-sample", type=int, default=300, help="records read one by one, no summaries")
    ap.add_argument("--dir", type=Path, help="keep (and reuse) the fabricated folder here")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        root = args.dir or Path(tmp, "10k")
        if len(list(root.glob("runs/**/*.parquet"))) != args.runs:
            shutil.rmtree(root, ignore_errors=True)
            wall = fabricate(root, args.runs)
            print(f"fabricated {args.runs} records with summaries in {wall:.1f} s")
        (root / _CACHE).unlink(missing_ok=True)
        table, wall, cpu = timed(lambda: freeflyer.load_run_table(root))
        assert len(table) == args.runs
        print(f"run table of {len(table)} runs from nothing (no cache, {len(list((root / '.hydra/summaries').glob('*')))} "
              f"summaries): {wall:.2f} s wall, {cpu:.2f} s CPU")
        _, wall, cpu = timed(lambda: freeflyer.load_run_table(root))
        print(f"  again (run-table cache): {wall:.2f} s wall, {cpu:.2f} s CPU")
        readme_queries(root)
        if args.dir is not None:
            return
        (root / _CACHE).unlink()
        shutil.rmtree(root / ".hydra" / "summaries")
        direct = Path(tmp, "direct")
        fabricate(direct, args.direct_sample, summarize=False)
        _, wall, cpu = timed(lambda: freeflyer.load_run_table(direct))
        per = wall / args.direct_sample
        print(f"without summaries: {args.direct_sample} records read one by one in {wall:.2f} s wall, {cpu:.2f} s CPU "
              f"({per * 1e3:.1f} ms each: ~{per * args.runs:.0f} s wall for {args.runs})")


if __name__ == "__main__":
    main()
