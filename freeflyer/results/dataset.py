"""The results dataset of a results folder (layout: :mod:`freeflyer.results.records`).

:func:`load_run_table` is the run table (one row per run, failed runs included);
:func:`load_results` the samples of every run joined with their run's status and message, one
row per sample; :func:`results_dataset` the same files as a :mod:`pyarrow.dataset`. A run record
or samples file that cannot be read, or samples without a run record (an interrupted run), is
reported by name, never silently read. Folders of the layout before issue 9 (one
``results.parquet`` per run in override-named folders) are refused with how to convert them
(:mod:`freeflyer.results.convert`).
"""
from __future__ import annotations

import os
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.dataset as pads
import pyarrow.parquet as pq

from freeflyer.results import records
from freeflyer.results.writer import write_table_atomic

__all__ = ["DatasetError", "config_value", "find_runs", "read_run", "load_run_table", "load_results",
           "results_dataset", "run_status", "IDENTITY_KEYS", "OLD_RESULTS_FILE"]

OLD_RESULTS_FILE = "results.parquet"   # the layout before issue 9
# Config values the report selects runs by (``scenario.name`` is the column ``scenario_name``).
IDENTITY_KEYS = ("scenario_name", "robot_name", "controller_name", "controller_attitude_mode",
                 "uncertainty_level", "uncertainty_seed", "planner_decel_ratio", "planner_grasp_misalignment_deg")
_RECORD_GLOB = f"{records.RUNS_DIR}/*/*/*/*.parquet"
_CACHE = Path(records.HIDDEN_DIR, "run_table.parquet")   # see _run_table
_SAMPLES_GLOB = f"{records.SAMPLES_DIR}/*/*/*/*.parquet"
_KEY_COLUMNS = ("_mtime_ns", "_size", "_ino", "_ctime_ns")   # a cached row is kept while all four match (_listing)


# integer parameters stay integers when some runs have none (a config that did not compose)
_INT_NULLABLE = {pa.int64(): pd.Int64Dtype()}


class DatasetError(ValueError):
    """A results folder, run record or samples file that is incomplete or corrupt (the message names it)."""


def _check_root(root) -> Path:
    root = Path(root)
    if not root.is_dir():
        raise DatasetError(f"{root}: not a results directory")
    if not (root / records.RUNS_DIR).is_dir():
        old = next(root.rglob(OLD_RESULTS_FILE), None)
        if old is not None:
            raise DatasetError(f"{root}: results in the old layout ({old.relative_to(root)}); convert them with "
                               f"`python -m freeflyer.results.convert {root} NEW_DIR`")
    return root


def find_runs(root) -> list[Path]:
    """The run records under ``root`` (``runs/robot=*/scenario=*/controller=*/<run>.parquet``), sorted."""
    return sorted(_check_root(root).glob(_RECORD_GLOB))


def _orphans(root: Path, record_paths: list[Path]) -> list[Path]:
    """Samples files with no run record: runs interrupted between the two writes (or in progress)."""
    have = {p.relative_to(root / records.RUNS_DIR) for p in record_paths}
    return [p for p in sorted(root.glob(_SAMPLES_GLOB)) if p.relative_to(root / records.SAMPLES_DIR) not in have]


def _problem(on_error: str, problems: list[str], text: str) -> None:
    if on_error == "raise":
        raise DatasetError(text)
    problems.append(text)


def _warn(problems: list[str]) -> None:
    if problems:
        warnings.warn("skipped incomplete or corrupt runs: " + "; ".join(problems), stacklevel=3)


def _read_one(path: str):
    """One run record as a table, or the exception that says why it cannot be read."""
    try:
        table = pq.ParquetFile(path).read(use_threads=False)
        if table.num_rows != 1 or "status" not in table.column_names:
            raise ValueError("not a run record (needs one row with a status)")
        return table
    except Exception as exc:  # noqa: BLE001 -- reported by name by the caller
        return exc


def _conform(table: pa.Table, schema: pa.Schema) -> pa.Table:
    """``table`` with exactly ``schema``'s columns (missing ones null: records of an older layout version)."""
    cols = []
    for field in schema:
        if field.name in table.column_names:
            col = table.column(field.name)
            cols.append(col if col.type == field.type else col.cast(field.type))
        else:
            cols.append(pa.nulls(table.num_rows, field.type))
    return pa.Table.from_arrays(cols, schema=schema)


def _read_records(root: Path, paths: list[Path], on_error: str, problems: list[str]) -> pa.Table:
    """The records at ``paths`` (with a ``_path`` column relative to ``root/runs``); unreadable
    ones are reported by name. Files are read by a thread pool (pyarrow releases the GIL): about
    twice as fast as one dataset scan for many one-row files."""
    from concurrent.futures import ThreadPoolExecutor

    schema = records.run_schema()
    base = root / records.RUNS_DIR
    names = [str(p) for p in paths]
    if len(names) > 8:
        with ThreadPoolExecutor(max_workers=min(8, (os.cpu_count() or 1) * 2)) as pool:
            results = list(pool.map(_read_one, names))
    else:
        results = [_read_one(n) for n in names]
    good, tables = [], []
    for name, res in zip(names, results):
        if isinstance(res, Exception):
            _problem(on_error, problems, f"{name}: corrupt run record ({type(res).__name__}: {res})")
        else:
            good.append(name)
            tables.append(res)
    if tables:
        try:
            table = pa.concat_tables(tables)
        except pa.ArrowInvalid:   # records of different layout versions
            table = pa.concat_tables(tables, promote_options="permissive")
        table = _conform(table.combine_chunks(), schema)
    else:
        table = schema.empty_table()
    return table.append_column("_path", pa.array([str(Path(n).relative_to(base)) for n in good], pa.string()))


def _listing(root: Path) -> dict[str, tuple[int, int, int, int]]:
    """relative path -> (mtime_ns, size, inode, ctime_ns) of every run record (fixed depth: three
    partition folders). A record rewritten under its name is a new file (atomic rename: a new inode
    even where the filesystem's mtime is coarse) or, written in place by another tool, keeps its
    inode and may keep its size and mtime (``touch -d``, ``cp -p``): its ctime changes still, and
    no tool can set it back. (A content hash would also catch a rewrite within one tick of a
    coarse ctime, at the price of reading every record on every call.)"""
    out = {}
    base = root / records.RUNS_DIR

    def dirs(path):
        try:
            return [e for e in os.scandir(path) if e.is_dir() and "=" in e.name]
        except OSError:
            return []

    for robot in dirs(base):
        for scenario in dirs(robot.path):
            for controller in dirs(scenario.path):
                for e in os.scandir(controller.path):
                    if e.name.endswith(".parquet") and not e.name.startswith((".", "_")):
                        st = e.stat()
                        out[f"{robot.name}/{scenario.name}/{controller.name}/{e.name}"] = (
                            st.st_mtime_ns, st.st_size, st.st_ino, st.st_ctime_ns)
    return out


def _run_table(root: Path, on_error: str, problems: list[str]) -> pa.Table:
    """The run records under ``root`` as one table, sorted by path.

    Reading 10 000 one-row files costs ~1 ms each (72 column chunks per file), so the table is
    kept in ``<root>/.hydra/run_table.parquet``, where Parquet readers do not look: each call lists
    the records (name, mtime, size, inode, ctime) and reads only those that are new or changed since the
    cache was written (a sweep's summary refreshes it). The cache is never trusted beyond that
    check; a results folder that cannot be written just goes without."""
    listing = _listing(root)
    cache_path = root / _CACHE
    cached = None
    try:
        cached = pq.read_table(cache_path)
        if cached.schema.remove_metadata() != _cache_schema():
            cached = None
    except Exception:  # noqa: BLE001 -- no, an old or a damaged cache: read the records themselves
        cached = None
    keep, seen = [], set()
    if cached is not None:
        for i, key in enumerate(zip(cached.column("_path").to_pylist(), cached.column("_mtime_ns").to_pylist(),
                                    cached.column("_size").to_pylist(), cached.column("_ino").to_pylist(),
                                    cached.column("_ctime_ns").to_pylist())):
            path = key[0]
            if listing.get(path) == key[1:]:
                keep.append(i)
                seen.add(path)
    fresh = sorted(p for p in listing if p not in seen)
    parts = [cached.take(pa.array(keep, pa.int64()))] if keep else []
    if fresh:
        table = _read_records(root, [root / records.RUNS_DIR / p for p in fresh], on_error, problems)
        names = table.column("_path").to_pylist()
        table = table.append_column("_mtime_ns", pa.array([listing[p][0] for p in names], pa.int64()))
        table = table.append_column("_size", pa.array([listing[p][1] for p in names], pa.int64()))
        table = table.append_column("_ino", pa.array([listing[p][2] for p in names], pa.int64()))
        table = table.append_column("_ctime_ns", pa.array([listing[p][3] for p in names], pa.int64()))
        parts.append(table.select(_cache_schema().names))
    full = pa.concat_tables(parts) if parts else _cache_schema().empty_table()
    full = full.sort_by("_path")
    if fresh or (cached is not None and len(keep) != cached.num_rows) or (cached is None and full.num_rows):
        try:
            write_table_atomic(cache_path, full)
        except OSError:
            pass
    return full.drop_columns(["_path", *_KEY_COLUMNS])


def _cache_schema() -> pa.Schema:
    schema = records.run_schema()
    schema = schema.append(pa.field("_path", pa.string()))
    for name in _KEY_COLUMNS:
        schema = schema.append(pa.field(name, pa.int64()))
    return schema


def load_run_table(root, *, on_error: str = "raise") -> pd.DataFrame:
    """The run table: one row per run record under ``root`` (columns: README "Run table").

    Parameters
    ----------
    on_error : {"raise", "skip"}
        A corrupt record raises :class:`DatasetError` naming it, or is left out with a warning.
    """
    root = _check_root(root)
    problems: list[str] = []
    table = _run_table(root, on_error, problems)
    _warn(problems)
    return table.to_pandas(maps_as_pydicts="strict", types_mapper=_INT_NULLABLE.get)


def read_run(root, record: dict) -> pd.DataFrame:
    """Samples of one run (a run-table row); DatasetError naming the file if missing or not
    matching its record (rows, columns)."""
    if not record.get("n_samples"):
        return pd.DataFrame()
    path = Path(root) / record["samples_path"]
    try:
        table = pq.read_table(path)
    except Exception as exc:  # noqa: BLE001
        raise DatasetError(f"{path}: corrupt or missing samples file ({type(exc).__name__}: {exc})") from None
    if table.num_rows != record["n_samples"] or ",".join(table.column_names) != record["samples_columns"]:
        raise DatasetError(f"{path}: samples do not match the run record ({table.num_rows} rows, "
                           f"record says {record['n_samples']})")
    return table.to_pandas()


def load_results(root, *, on_error: str = "raise") -> pd.DataFrame:
    """Every run under ``root`` as one DataFrame, one row per output sample.

    Columns: ``run`` (run id), ``status``, ``message``, every parameter column (typed as in the
    run schema: ``uncertainty_level`` float, ``uncertainty_seed`` int ...), then the samples. A
    run with no samples (failed before the first one) contributes one row with NaN samples.

    Parameters
    ----------
    on_error : {"raise", "skip"}
        A corrupt record or samples file, or samples without a record (an interrupted run),
        raises :class:`DatasetError` naming it ("raise"), or is left out with a warning ("skip").
    """
    root = _check_root(root)
    problems: list[str] = []
    paths = find_runs(root)
    for orphan in _orphans(root, paths):
        _problem(on_error, problems, f"{orphan}: incomplete run (samples without a run record: interrupted)")
    table = _run_table(root, on_error, problems)
    params = [c for c, _, _ in records.parameter_fields()]
    head = ["run", "status", "message", *params]
    runs = table.select(head).to_pandas(types_mapper=_INT_NULLABLE.get)
    meta = table.select(["run", "n_samples", "samples_path", "samples_columns"]).to_pylist()
    frames = []
    for i, rec in enumerate(meta):
        try:
            frame = read_run(root, rec)
        except DatasetError as exc:
            _problem(on_error, problems, str(exc))
            continue
        ident = runs.iloc[[i]]
        if frame.empty:
            frames.append(ident.assign(t=np.nan))
        else:
            frame.insert(1, "status", ident["status"].iloc[0])
            frame.insert(2, "message", ident["message"].iloc[0])
            frames.append(frame)
    _warn(problems)
    if not frames:
        return pd.DataFrame(columns=head)
    return pd.concat(frames, ignore_index=True, sort=False)


def results_dataset(root, what: str = "samples") -> pads.Dataset:
    """The samples (``what="samples"``) or run records (``"runs"``) under ``root`` as a pyarrow
    dataset with the Hive partitions ``robot``, ``scenario``, ``controller``; samples of
    different scenario kinds are unified by column name."""
    root = _check_root(root)
    if what not in ("samples", "runs"):
        raise ValueError(f"what: 'samples' or 'runs' (got {what!r})")
    files = sorted(root.glob(_SAMPLES_GLOB if what == "samples" else _RECORD_GLOB))
    base = root / (records.SAMPLES_DIR if what == "samples" else records.RUNS_DIR)
    part = pads.partitioning(pa.schema([("robot", pa.string()), ("scenario", pa.string()),
                                        ("controller", pa.string())]), flavor="hive")
    if what == "runs":
        schema = records.run_schema()
    else:
        schema = pa.unify_schemas([pq.read_schema(f) for f in files]) if files else pa.schema([])
    schema = pa.unify_schemas([schema, part.schema])
    return pads.dataset([str(f) for f in files], schema=schema, format="parquet", partitioning=part,
                        partition_base_dir=str(base))


def run_status(record_path) -> str | None:
    """The status in a run record, or None when the record is missing or unreadable."""
    try:
        return records.read_record(record_path)["status"]
    except Exception:  # noqa: BLE001
        return None


def config_value(cfg: dict, dotted: str):
    """``cfg["a"]["b"]`` for ``"a.b"``; None where the path does not exist."""
    node = cfg
    for part in dotted.split("."):
        if not isinstance(node, dict) or part not in node:
            return None
        node = node[part]
    return node
