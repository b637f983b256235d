"""Results as Parquet: one row per output sample, the run's provenance in the schema metadata."""
from __future__ import annotations

import functools
import json
import os
import subprocess
import tempfile
from importlib import metadata
from pathlib import Path

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

__all__ = ["write_results", "read_results", "provenance", "write_json_atomic"]

_PACKAGES = ("freeflyer", "numpy", "scipy", "casadi", "pandas", "pyarrow", "hydra-core")


@functools.lru_cache(maxsize=1)
def provenance() -> dict[str, str]:
    """Git commit (if any) and package versions (read once per process)."""
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True,
                                cwd=Path(__file__).parent, timeout=5).stdout.strip() or "unknown"
    except (OSError, subprocess.SubprocessError):
        commit = "unknown"
    versions = {}
    for pkg in _PACKAGES:
        try:
            versions[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            versions[pkg] = "not installed"
    return {"git_commit": commit, "package_versions": json.dumps(versions)}


def _chmod_by_umask(path) -> None:
    """mkstemp creates 0600; give the file the mode a plain open() would (0666 & ~umask)."""
    mask = os.umask(0)
    os.umask(mask)
    os.chmod(path, 0o666 & ~mask)


def write_results(path, frame: pd.DataFrame, meta: dict[str, str]) -> Path:
    """Write ``frame`` to ``path`` atomically (temp file + rename): never a partial file."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    table = pa.Table.from_pandas(frame, preserve_index=False)
    merged = dict(table.schema.metadata or {})
    merged.update({f"freeflyer.{k}".encode(): str(v).encode() for k, v in meta.items()})
    table = table.replace_schema_metadata(merged)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".results-", suffix=".parquet.tmp")
    os.close(fd)
    try:
        pq.write_table(table, tmp)
        _chmod_by_umask(tmp)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    return path


def read_results(path) -> tuple[pd.DataFrame, dict[str, str]]:
    """The samples and the ``freeflyer.*`` metadata of one results file."""
    table = pq.read_table(path)
    meta = {k.decode()[len("freeflyer."):]: v.decode() for k, v in (table.schema.metadata or {}).items()
            if k.decode().startswith("freeflyer.")}
    return table.to_pandas(), meta


def write_json_atomic(path, payload) -> Path:
    """JSON to ``path`` via a temp file and rename."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".json.tmp")
    with os.fdopen(fd, "w") as fh:
        json.dump(payload, fh, indent=2, default=float)
    _chmod_by_umask(tmp)
    os.replace(tmp, path)
    return path
