"""Sweep and results-dataset timings (issue 9 targets on 2 cores):

* a 100-run pm_capture sweep through the CLI: <= 30 s wall;
* building the run table of 10 000 runs (:func:`freeflyer.load_run_table`): <= 5 s;
* the README's DuckDB query on the main job's runs folder: <= 1 s.

    python benchmarks/bench_sweep.py [--runs-dir reports/paper/runs] [--skip-sweep]
"""
import argparse
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
QUERY = """SELECT controller_name, uncertainty_level, median(peak_ee_err) AS median_peak_ee_err, count(*) AS runs
FROM read_parquet('{runs}/**/*.parquet') WHERE status = 'ok' GROUP BY ALL ORDER BY ALL"""


def sweep_100(tmp: Path) -> tuple[float, float, str]:
    """Wall time, CPU time (the command and its workers: user + system) and the summary line."""
    import resource

    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    cmd = [sys.executable, "-m", "pipelines.run", "-m", "scenario=pm_capture", "controller=mb1,tj",
           "uncertainty.level=0.1", "uncertainty.seed=range(50)", f"hydra.sweep.dir={tmp}"]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if proc.returncode:
        sys.exit(proc.stdout[-1000:] + proc.stderr[-2000:])
    return wall, cpu, next(ln for ln in proc.stdout.splitlines() if ln.startswith("sweep: "))


def run_table_10k(source: Path, tmp: Path, n: int = 10_000) -> tuple[float, float, float, int]:
    """Copies of one real run record under n ids (3 controllers); the run table built without
    its cache (every record read), then after 100 more records (what a sweep's summary does:
    only those are read), then again (what a reader after a sweep does)."""
    import freeflyer

    rec = next(source.glob("runs/*/*/*/*.parquet"))

    def copies(start, stop):
        for k in range(start, stop):
            d = tmp / "runs" / "robot=pm_planar_3arm" / "scenario=pm_capture" / f"controller={('mb1', 'mb2', 'tj')[k % 3]}"
            d.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(rec, d / f"{k:012x}.parquet")

    copies(0, n - 100)
    t0 = time.perf_counter()
    freeflyer.load_run_table(tmp)
    cold = time.perf_counter() - t0
    copies(n - 100, n)
    t0 = time.perf_counter()
    freeflyer.load_run_table(tmp)
    refresh = time.perf_counter() - t0
    t0 = time.perf_counter()
    table = freeflyer.load_run_table(tmp)
    return cold, refresh, time.perf_counter() - t0, len(table)


def duckdb_query(runs_dir: Path) -> tuple[float, int, int]:
    import duckdb

    con = duckdb.connect()
    sql = QUERY.format(runs=runs_dir / "runs")
    t0 = time.perf_counter()
    rows = con.execute(sql).fetchall()
    wall = time.perf_counter() - t0
    n = con.execute(f"select count(*) from read_parquet('{runs_dir / 'runs'}/**/*.parquet')").fetchone()[0]
    return wall, len(rows), n


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs-dir", type=Path, default=REPO / "reports" / "paper" / "runs",
                    help="the main job's runs folder (python -m pipelines.paper)")
    ap.add_argument("--skip-sweep", action="store_true")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        sweep_dir = Path(tmp, "sweep")
        if not args.skip_sweep:
            wall, cpu, summary = sweep_100(sweep_dir)
            print(f"100-run pm_capture sweep (20 s maneuvers, joblib, 1 worker per core): {wall:.1f} s wall, "
                  f"{cpu:.1f} s CPU (process and workers), including interpreter start and composition\n  {summary}")
        source = sweep_dir if sweep_dir.exists() else args.runs_dir
        cold, refresh, warm, n = run_table_10k(source, Path(tmp, "10k"))
        print(f"run table of {n} runs (freeflyer.load_run_table): {cold:.2f} s reading every record, "
              f"{refresh:.2f} s with 100 new records since the cache, {warm:.2f} s cached")
    if (args.runs_dir / "runs").is_dir():
        wall, groups, n = duckdb_query(args.runs_dir)
        print(f"README DuckDB query on {args.runs_dir} ({n} runs, {groups} groups): {wall * 1e3:.0f} ms")
    else:
        print(f"{args.runs_dir}: no runs/ folder (run python -m pipelines.paper first); DuckDB query not timed")


if __name__ == "__main__":
    main()
