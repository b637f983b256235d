"""The results dataset: a directory tree of ``results.parquet`` files, one per run, in
Hive-style directories named by the run's overrides (``controller=tj/uncertainty.level=0.1/...``).

:func:`load_results` reads them all into one DataFrame; :func:`results_dataset` gives the
same files as a :mod:`pyarrow.dataset` (with Hive partitioning). A run directory without a
complete results file, or with a file that cannot be read, is reported, never silently read.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.dataset as pads
import pyarrow.parquet as pq
import yaml

__all__ = ["RESULTS_FILE", "DatasetError", "config_value", "find_runs", "read_run", "load_results", "results_dataset",
           "run_status", "IDENTITY_KEYS"]

RESULTS_FILE = "results.parquet"
# Config values every run carries as columns (besides the swept keys), typed as in the config.
IDENTITY_KEYS = ("scenario.name", "robot.name", "controller.name", "controller.attitude_mode",
                 "uncertainty.level", "uncertainty.seed", "planner.decel_ratio", "planner.grasp_misalignment_deg")


class DatasetError(ValueError):
    """A run directory that is incomplete or corrupt (the message names it)."""


def find_runs(root) -> list[Path]:
    """Every directory under ``root`` that is a run: it holds results.parquet or a Hydra
    ``.hydra`` folder (a run that started). Sorted, so the order is reproducible."""
    root = Path(root)
    if not root.is_dir():
        raise DatasetError(f"{root}: not a results directory")
    runs = {p.parent for p in root.rglob(RESULTS_FILE)}
    runs |= {p.parent for p in root.rglob(".hydra") if p.is_dir() and (p / "config.yaml").exists()}
    return sorted(runs)


def run_status(run_dir) -> str | None:
    """The status recorded in a run's results file (ok / diverged / failed), or None when the
    run has no complete results file (not started, interrupted, or corrupt)."""
    path = Path(run_dir) / RESULTS_FILE
    if not path.exists():
        return None
    try:
        meta = pq.read_schema(path).metadata or {}
    except Exception:  # noqa: BLE001 -- any unreadable file is an incomplete run
        return None
    status = meta.get(b"freeflyer.status")
    return status.decode() if status else None


def config_value(cfg: dict, dotted: str):
    """``cfg["a"]["b"]`` for ``"a.b"``; None where the path does not exist."""
    node = cfg
    for part in dotted.split("."):
        if not isinstance(node, dict) or part not in node:
            return None
        node = node[part]
    return node


def _swept_values(run_dir: Path, root: Path) -> dict[str, str]:
    """key -> value text of the Hive-style directory names between ``root`` and ``run_dir``."""
    out = {}
    for part in run_dir.relative_to(root).parts:
        if "=" in part:
            key, value = part.split("=", 1)
            out[key] = value
    return out


def read_run(run_dir, root=None) -> tuple[pd.DataFrame, dict]:
    """Samples and metadata of one run. Raises DatasetError naming the directory if the run
    is incomplete or its file corrupt."""
    run_dir = Path(run_dir)
    path = run_dir / RESULTS_FILE
    if not path.exists():
        raise DatasetError(f"{run_dir}: incomplete run (no {RESULTS_FILE}: not finished or interrupted)")
    try:
        table = pq.read_table(path)
    except Exception as exc:  # noqa: BLE001
        raise DatasetError(f"{path}: corrupt results file ({type(exc).__name__}: {exc})") from None
    meta = {k.decode()[len("freeflyer."):]: v.decode() for k, v in (table.schema.metadata or {}).items()
            if k.decode().startswith("freeflyer.")}
    if "status" not in meta or "config" not in meta:
        raise DatasetError(f"{path}: not a freeflyer results file (no status/config metadata)")
    return table.to_pandas(), meta


def load_results(root, *, on_error: str = "raise") -> pd.DataFrame:
    """All runs under ``root`` as one DataFrame, one row per output sample.

    Columns: ``run`` (directory relative to root), ``status``, ``message``, the identity keys
    (:data:`IDENTITY_KEYS`) and every swept key (from the directory names), typed as in the
    run's resolved config (floats stay floats), then the samples. A run with no samples
    (failed before the first one) contributes one row with NaN samples.

    Parameters
    ----------
    on_error : {"raise", "skip"}
        An incomplete or corrupt run raises :class:`DatasetError` naming it ("raise"), or is
        left out with a warning listing it ("skip").
    """
    import warnings

    root = Path(root)
    frames, problems = [], []
    for run_dir in find_runs(root):
        try:
            frame, meta = read_run(run_dir, root)
        except DatasetError as exc:
            if on_error == "raise":
                raise
            problems.append(str(exc))
            continue
        cfg = yaml.safe_load(meta["config"]) or {}
        ident = {"run": str(run_dir.relative_to(root)), "status": meta.get("status"), "message": meta.get("message", "")}
        for key in IDENTITY_KEYS:
            ident[key] = config_value(cfg, key)
        for key, text in _swept_values(run_dir, root).items():
            value = config_value(cfg, key)
            # a config-group override (controller=tj) names an option: keep its name, not its content
            ident[key] = text if value is None or isinstance(value, (dict, list)) else value
        if frame.empty:
            frame = pd.DataFrame({"t": [np.nan]})
        for key, value in reversed(list(ident.items())):
            frame.insert(0, key, [value] * len(frame))
        frames.append(frame)
    if problems:
        warnings.warn("skipped incomplete or corrupt runs: " + "; ".join(problems), stacklevel=2)
    if not frames:
        return pd.DataFrame(columns=["run", "status", "message", *IDENTITY_KEYS])
    out = pd.concat(frames, ignore_index=True, sort=False)
    return out


def results_dataset(root) -> pads.Dataset:
    """The run files under ``root`` as a pyarrow dataset with Hive partitioning (partition
    values come from the directory names; schemas of runs of one sweep agree)."""
    root = Path(root)
    files = [str(p / RESULTS_FILE) for p in find_runs(root) if (p / RESULTS_FILE).exists()]
    return pads.dataset(files, format="parquet", partitioning=pads.partitioning(flavor="hive"),
                        partition_base_dir=str(root))
