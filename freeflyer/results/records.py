"""The record layout of a results folder: one record per run, the same for every run.

::

    <root>/runs/robot=<r>/scenario=<s>/controller=<c>/<run>.parquet      one row: the run table
    <root>/samples/robot=<r>/scenario=<s>/controller=<c>/<run>.parquet   one row per output sample
    <root>/.hydra/ , <root>/.submitit/                                    sweep bookkeeping, logs

``<run>`` is the run id: a hash of the canonical resolved config (numbers compared as numbers,
so ``0`` and ``0.0`` are one run; defaults typed or not are one run). Every parameter of the
run schema (:class:`freeflyer.pipelines.schema.RunConf`) is a typed column of both files, named
by its config path with ``_`` (``uncertainty.level`` -> ``uncertainty_level``, DOUBLE;
``uncertainty.seed`` -> ``uncertainty_seed``, BIGINT), so every run has the same parameter
columns. The run record is written after the samples: a run without a readable record is
not complete. Statuses and what a rerun does: :data:`STATUSES`.
"""
from __future__ import annotations

import dataclasses
import datetime as _dt
import functools
import hashlib
import json
import math
import re
import socket
import typing
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from freeflyer.results.writer import provenance, write_table_atomic

__all__ = ["STATUSES", "KEPT", "RETRIED", "RUNS_DIR", "SAMPLES_DIR", "HIDDEN_DIR", "run_id", "canonical_config",
           "parameter_fields", "parameter_values", "run_metrics", "run_schema", "record_paths", "write_run",
           "write_failure", "record_state", "read_record", "overrides_run_id", "NOT_PARAMETERS"]

RUNS_DIR, SAMPLES_DIR, HIDDEN_DIR = "runs", "samples", ".hydra"

# status -> (meaning, what a rerun of the sweep does)
STATUSES = {
    "ok": ("ran to the end and achieved its task", "kept"),
    "missed": ("ran to the end but did not achieve its task (deterministic)", "kept"),
    "diverged": ("non-finite state or integrator failure (deterministic)", "kept"),
    "failed": ("settings, config or plan infeasible (deterministic)", "kept; rerun with retry_failed=true"),
    "error": ("an exception or the environment (corrupt FMU, killed worker ...)", "rerun"),
    "timeout": ("reached the cluster time limit", "rerun"),
}
KEPT = ("ok", "missed", "diverged", "failed")
RETRIED = ("error", "timeout")
# Top-level config keys that say how to run or report a run, not what is run: not in the run id,
# not parameter columns.
NOT_PARAMETERS = ("objective", "retry_failed", "hparams")


# ------------------------------------------------------------------------------ identity
def _normalised(x):
    """Numbers as floats (0 == 0.0; a config's 15 and 15.0 are one value), containers recursively."""
    if isinstance(x, bool) or x is None or isinstance(x, str):
        return x
    if isinstance(x, (int, float, np.integer, np.floating)):
        return float(x)
    if isinstance(x, Mapping):
        return {str(k): _normalised(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_normalised(v) for v in x]
    return str(x)


def canonical_config(cfg: Mapping[str, Any]) -> str:
    """The resolved config as canonical JSON (sorted keys, numbers as floats), without
    :data:`NOT_PARAMETERS`: what a run's identity is made of."""
    body = {k: v for k, v in cfg.items() if k not in NOT_PARAMETERS and k != "hydra"}
    return json.dumps(_normalised(body), sort_keys=True, separators=(",", ":"), allow_nan=True)


def run_id(cfg: Mapping[str, Any]) -> str:
    """12 hex digits of the SHA-256 of :func:`canonical_config` (48 bits: a collision among
    10 000 runs has probability ~2e-7)."""
    return hashlib.sha256(canonical_config(cfg).encode()).hexdigest()[:12]


def overrides_run_id(overrides) -> str:
    """Id of a job whose config could not be composed: a hash of its sorted overrides."""
    text = json.dumps(sorted(str(o) for o in overrides))
    return "x" + hashlib.sha256(text.encode()).hexdigest()[:11]


# ------------------------------------------------------------------------------ parameters
_SCALARS = {float: pa.float64(), int: pa.int64(), str: pa.string(), bool: pa.bool_()}


def _arrow_type(tp):
    """pyarrow type of a schema annotation; None for what is not a column (dicts, Any)."""
    origin, args = typing.get_origin(tp), typing.get_args(tp)
    if origin is typing.Union:
        inner = [a for a in args if a is not type(None)]
        return _arrow_type(inner[0]) if len(inner) == 1 else None
    if tp in _SCALARS:
        return _SCALARS[tp]
    if origin is list:
        item = _arrow_type(args[0])
        return None if item is None else pa.list_(item)
    return None


@functools.lru_cache(maxsize=1)
def parameter_fields() -> tuple[tuple[str, tuple[str, ...], pa.DataType], ...]:
    """(column, config path, type) of every parameter column, from the run schema:
    the same columns, in the same order, for every run."""
    from freeflyer.pipelines.schema import RunConf

    out = [("robot_name", ("robot", "name"), pa.string())]

    def walk(cls, path):
        hints = typing.get_type_hints(cls)
        for f in dataclasses.fields(cls):
            tp = hints[f.name]
            if path == () and f.name in NOT_PARAMETERS + ("robot",):
                continue
            if dataclasses.is_dataclass(tp):
                walk(tp, path + (f.name,))
                continue
            at = _arrow_type(tp)
            if at is not None:
                out.append(("_".join(path + (f.name,)), path + (f.name,), at))

    walk(RunConf, ())
    return tuple(out)


def _get(cfg, path):
    node = cfg
    for part in path:
        if not isinstance(node, Mapping) or part not in node:
            return None
        node = node[part]
    return node


def _cast(value, at: pa.DataType):
    if value is None:
        return None
    if pa.types.is_list(at):
        return [_cast(v, at.value_type) for v in value]
    if pa.types.is_floating(at):
        return float(value)
    if pa.types.is_integer(at):
        return int(value)
    if pa.types.is_boolean(at):
        return bool(value)
    return str(value)


def parameter_values(cfg: Mapping[str, Any] | None) -> dict[str, Any]:
    """column -> value (typed) of every parameter column; all None for a config that was not composed.
    ``controller_kp/kd/ki`` are the gains the run used (``controller.gains_by_scenario.<scenario>``
    when the scenario has its own)."""
    out = {col: (None if cfg is None else _cast(_get(cfg, path), at)) for col, path, at in parameter_fields()}
    by = (_get(cfg, ("controller", "gains_by_scenario")) or {}) if cfg is not None else {}
    own = by.get(_get(cfg, ("scenario", "name"))) if isinstance(by, Mapping) else None
    if isinstance(own, Mapping):
        for key in ("kp", "kd", "ki"):
            out[f"controller_{key}"] = _cast(own.get(key), pa.list_(pa.float64()))
    return out


# ------------------------------------------------------------------------------ metrics
_METRICS = [
    ("peak_ee_err", pa.float64(), "m, max over samples and end effectors of |end-effector position error|"),
    ("final_ee_err", pa.float64(), "m, max over end effectors at the last sample"),
    ("peak_ee_err_by_ee", pa.map_(pa.string(), pa.float64()), "m, end effector -> peak error"),
    ("final_ee_err_by_ee", pa.map_(pa.string(), pa.float64()), "m, end effector -> error at the last sample"),
    ("peak_thrust", pa.float64(), "N, max |f| of the base thrusters"),
    ("thrust_impulse", pa.float64(), "N s, integral of |f| dt (trapezoidal)"),
    ("peak_base_torque", pa.float64(), "N m, max |n| of the base torque"),
    ("peak_joint_torque", pa.float64(), "N m, max |u| over joints"),
    ("peak_counter_momentum", pa.float64(), "N m s, U&Y: max |L_c| of the attitude control (NaN without)"),
    ("peak_base_rotation", pa.float64(), "rad, U&Y: max base attitude change (NaN without)"),
    ("capture_start", pa.float64(), "s, P&M: first switch to the capture phase (null without)"),
    ("n_replans", pa.int64(), "chase re-plans"),
    ("saturation_counts", pa.map_(pa.string(), pa.int64()), "actuator -> control steps saturated"),
]


def _norm_peak(frame: pd.DataFrame, prefix: str, axes=("x", "y", "z")) -> tuple[float, np.ndarray | None]:
    cols = [f"{prefix}{a}" for a in axes if f"{prefix}{a}" in frame.columns]
    if not cols:
        return math.nan, None
    mag = np.sqrt(np.sum(frame[cols].to_numpy(float) ** 2, axis=1))
    return (float(np.nanmax(mag)) if len(mag) and np.isfinite(mag).any() else math.nan), mag


def _nanmax(x) -> float:
    x = np.asarray(x, float)
    return float(np.nanmax(x)) if x.size and np.isfinite(x).any() else math.nan


def run_metrics(frame: pd.DataFrame, info: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The run table's headline measures of one run's samples (NaN where a run has no such signal)."""
    info = info or {}
    ee_cols = [c for c in frame.columns if c.startswith("ee_pos_err_")]
    peak_by = {c[len("ee_pos_err_"):]: _nanmax(frame[c]) for c in ee_cols}
    final_by = {c[len("ee_pos_err_"):]: (float(frame[c].iloc[-1]) if len(frame) else math.nan) for c in ee_cols}
    peak_thrust, thrust = _norm_peak(frame, "u_f_")
    impulse = math.nan
    if thrust is not None and len(frame) > 1:
        t = frame["t"].to_numpy(float)
        impulse = float(np.sum(0.5 * (thrust[1:] + thrust[:-1]) * np.diff(t)))
    joints = [c for c in frame.columns if c.startswith("u_") and not c.startswith(("u_f_", "u_n_"))]
    starts = [float(v) for v in (info.get("capture_start") or {}).values()]
    return {
        "peak_ee_err": _nanmax(list(peak_by.values())) if peak_by else math.nan,
        "final_ee_err": _nanmax(list(final_by.values())) if final_by else math.nan,
        "peak_ee_err_by_ee": list(peak_by.items()), "final_ee_err_by_ee": list(final_by.items()),
        "peak_thrust": peak_thrust, "thrust_impulse": impulse,
        "peak_base_torque": _norm_peak(frame, "u_n_")[0],
        "peak_joint_torque": _nanmax(np.abs(frame[joints].to_numpy(float))) if joints and len(frame) else math.nan,
        "peak_counter_momentum": _norm_peak(frame, "lc_")[0],
        "peak_base_rotation": _nanmax(np.abs(frame["base_rotation"])) if "base_rotation" in frame else math.nan,
        "capture_start": min(starts) if starts else None,
        "n_replans": len(info.get("replans") or []),
        "saturation_counts": [(str(k), int(v)) for k, v in (info.get("saturation_counts") or {}).items()],
    }


# ------------------------------------------------------------------------------ the run record
_RECORD_HEAD = [("run", pa.string(), "run id (file name of both records)"),
                ("status", pa.string(), "see the statuses table"),
                ("message", pa.string(), "why a run did not end ok ('' when ok)"),
                ("overrides", pa.list_(pa.string()), "what was typed (Hydra overrides)")]
_RECORD_TAIL = [("n_samples", pa.int64(), "rows in the samples file (0: no samples file)"),
                ("t_end", pa.float64(), "s, last sample time"),
                ("wall_time_s", pa.float64(), "s, compose + simulate + write"),
                ("finished_at", pa.timestamp("us", tz="UTC"), "when the record was written"),
                ("git_commit", pa.string(), "of the code that ran"),
                ("package_versions", pa.string(), "JSON"),
                ("host", pa.string(), "machine"),
                ("log_path", pa.string(), "Submitit log of the job that ran it (null outside Submitit)"),
                ("samples_path", pa.string(), "samples file, relative to the results root"),
                ("samples_columns", pa.string(), "comma-separated sample columns (integrity check)"),
                ("config", pa.string(), "resolved config, YAML"),
                # The robot's content is in `config` and in the run id; where it was read from is
                # not (the same robot at two paths is one run): conf/robot/<name>.yaml, a user
                # config folder's robot/<name>.yaml, or the robot file typed (YAML, URDF).
                ("robot_source", pa.string(), "where the robot came from (not part of the run id)")]


@functools.lru_cache(maxsize=1)
def run_schema() -> pa.Schema:
    """Schema of a run record (one row); identical for every run."""
    fields = [pa.field(n, t) for n, t, _ in _RECORD_HEAD]
    fields += [pa.field(c, t) for c, _, t in parameter_fields()]
    fields += [pa.field(n, t) for n, t, _ in _METRICS]
    fields += [pa.field(n, t) for n, t, _ in _RECORD_TAIL]
    return pa.schema(fields)


def run_table_columns() -> list[tuple[str, str, str]]:
    """(column, type, meaning) of the run table, for the documentation."""
    rows = [(n, str(t), d) for n, t, d in _RECORD_HEAD]
    rows += [(c, str(t), "config " + ".".join(p)) for c, p, t in parameter_fields()]
    rows += [(n, str(t), d) for n, t, d in _METRICS + _RECORD_TAIL]
    return rows


def _part(value) -> str:
    """A Hive partition value safe as a folder name (the column keeps the exact value)."""
    text = "unknown" if value in (None, "") else str(value)
    return re.sub(r"[^A-Za-z0-9_.+-]", "_", text)


def record_paths(root, cfg: Mapping[str, Any] | None, rid: str) -> tuple[Path, Path]:
    """(run record, samples file) of run ``rid`` under ``root``."""
    sub = Path(f"robot={_part(_get(cfg, ('robot', 'name')) if cfg else None)}",
               f"scenario={_part(_get(cfg, ('scenario', 'name')) if cfg else None)}",
               f"controller={_part(_get(cfg, ('controller', 'name')) if cfg else None)}", f"{rid}.parquet")
    root = Path(root)
    return root / RUNS_DIR / sub, root / SAMPLES_DIR / sub


def _samples_table(rid: str, params: dict, frame: pd.DataFrame) -> pa.Table:
    n = len(frame)
    body = pa.Table.from_pandas(frame, preserve_index=False)
    cols = {"run": pa.array([rid] * n, pa.string())}
    for col, _, at in parameter_fields():
        cols[col] = pa.array([params[col]] * n, at)
    head = pa.table(cols)
    return pa.Table.from_arrays(head.columns + body.columns, names=head.column_names + body.column_names)


def write_run(root, cfg: Mapping[str, Any], frame: pd.DataFrame, info: Mapping[str, Any], *,
              overrides=(), wall_time_s: float = math.nan, log_path: str | None = None,
              config_yaml: str = "", robot_source: str | None = None) -> tuple[Path, dict]:
    """Write run ``cfg``'s samples (when it has any), then its run record; returns the record's
    path and its row."""
    rid = run_id(cfg)
    record, samples = record_paths(root, cfg, rid)
    params = parameter_values(cfg)
    columns = ""
    if len(frame):
        table = _samples_table(rid, params, frame)
        columns = ",".join(table.column_names)
        write_table_atomic(samples, table)
    else:
        samples.unlink(missing_ok=True)
    t_end = float(frame["t"].iloc[-1]) if len(frame) and "t" in frame else math.nan
    row = {"run": rid, "status": str(info["status"]), "message": str(info.get("message") or ""),
           "overrides": [str(o) for o in overrides], **params, **run_metrics(frame, info),
           "n_samples": len(frame), "t_end": t_end, "wall_time_s": float(wall_time_s),
           "log_path": log_path, "config": config_yaml, "robot_source": robot_source,
           "samples_path": str(samples.relative_to(root)) if len(frame) else None, "samples_columns": columns}
    return _write_record(record, row), row


def write_failure(root, overrides, status: str, message: str, cfg: Mapping[str, Any] | None = None, *,
                  log_path: str | None = None, config_yaml: str = "", wall_time_s: float = math.nan,
                  robot_source: str | None = None) -> Path:
    """Record a run that produced no samples: a config that could not be composed (``cfg`` None,
    id from the overrides), or a composed run that failed, errored or timed out before writing."""
    rid = run_id(cfg) if cfg is not None else overrides_run_id(overrides)
    record, samples = record_paths(root, cfg, rid)
    samples.unlink(missing_ok=True)
    row = {"run": rid, "status": status, "message": message, "overrides": [str(o) for o in overrides],
           **parameter_values(cfg), **run_metrics(pd.DataFrame(), {}), "n_samples": 0, "t_end": math.nan,
           "wall_time_s": float(wall_time_s), "log_path": log_path, "config": config_yaml,
           "robot_source": robot_source, "samples_path": None, "samples_columns": ""}
    return _write_record(record, row)


def _write_record(path: Path, row: dict) -> Path:
    prov = provenance()
    row = {**row, "finished_at": _dt.datetime.now(_dt.timezone.utc), "git_commit": prov["git_commit"],
           "package_versions": prov["package_versions"], "host": socket.gethostname()}
    schema = run_schema()
    table = pa.Table.from_pylist([{f.name: row.get(f.name) for f in schema}], schema=schema)
    write_table_atomic(path, table, write_statistics=False)   # min/max of one row: half the file, no use
    return path


def read_record(path) -> dict:
    """The one row of a run record as a dict; raises on an unreadable file."""
    table = pq.read_table(path)
    if table.num_rows != 1 or "status" not in table.column_names:
        raise ValueError(f"{path}: not a run record (needs one row with a status)")
    return table.to_pylist()[0]


def record_state(root, cfg: Mapping[str, Any], *, retry_failed: bool = False) -> tuple[str | None, str]:
    """(status, why) of run ``cfg`` under ``root``: its status when the run is complete and kept
    on a rerun, else None and why it (re)runs: no record, a corrupt record, samples missing or not
    matching the record, status error/timeout, or failed with ``retry_failed``."""
    rid = run_id(cfg)
    record, samples = record_paths(root, cfg, rid)
    if not record.exists():
        return None, "no record"
    try:
        rec = read_record(record)
    except Exception as exc:  # noqa: BLE001 -- any unreadable record is rerun, never trusted
        return None, f"corrupt record ({type(exc).__name__})"
    status = rec["status"]
    if status in RETRIED or status not in STATUSES:
        return None, f"status {status}"
    if status == "failed" and retry_failed:
        return None, "failed, retry_failed"
    if rec["n_samples"]:
        try:
            meta = pq.read_metadata(samples)
            names = ",".join(meta.schema.to_arrow_schema().names)
        except Exception as exc:  # noqa: BLE001
            return None, f"samples unreadable ({type(exc).__name__})"
        if meta.num_rows != rec["n_samples"] or names != rec["samples_columns"]:
            return None, "samples do not match the record"
    return status, "complete"
