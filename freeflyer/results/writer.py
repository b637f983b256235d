"""Atomic writes with the process umask, Parquet results and run provenance."""
from __future__ import annotations

import functools
import json
import os
import tempfile
from importlib import metadata
from pathlib import Path

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

__all__ = ["write_results", "read_results", "provenance", "write_json_atomic", "atomic_path", "file_mode",
           "write_table_atomic"]

_PACKAGES = ("freeflyer", "numpy", "scipy", "casadi", "pandas", "pyarrow", "hydra-core")


@functools.lru_cache(maxsize=1)
def provenance() -> dict[str, str]:
    """Git commit (if any) and package versions (read once per process)."""
    from freeflyer._version import git_commit

    commit = git_commit()  # the checkout's HEAD, or the commit a wheel was built from
    versions = {}
    for pkg in _PACKAGES:
        try:
            versions[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            versions[pkg] = "not installed"
    return {"git_commit": commit, "package_versions": json.dumps(versions)}


def _umask() -> int:
    """The process umask, read without changing it where Linux allows (/proc), else set and restored."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def file_mode() -> int:
    """Mode a plain ``open()`` would give a new file: 0666 minus the umask (0644 by default).
    mkstemp's 0600 would hide results from the rest of a shared cluster folder."""
    return 0o666 & ~_umask()


class atomic_path:
    """``with atomic_path(dest) as tmp:`` write ``tmp``; on success it is renamed onto ``dest``
    (readers never see a partial file) with :func:`file_mode`; on error it is removed.
    The temporary name starts with ``.`` so Parquet readers skip it meanwhile."""

    def __init__(self, dest, suffix: str = ".tmp"):
        self.dest = Path(dest)
        self.suffix = suffix

    def __enter__(self) -> Path:
        self.dest.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=self.dest.parent, prefix=f".{self.dest.name}-", suffix=self.suffix)
        os.fchmod(fd, file_mode())
        os.close(fd)
        self.tmp = Path(tmp)
        return self.tmp

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            os.replace(self.tmp, self.dest)
        else:
            self.tmp.unlink(missing_ok=True)


def write_table_atomic(path, table: pa.Table, **options) -> Path:
    """A pyarrow table to ``path`` (Parquet; ``options`` of ``pq.write_table``), atomically, with the umask's mode."""
    with atomic_path(path) as tmp:
        pq.write_table(table, tmp, **options)
    return Path(path)


def write_results(path, frame: pd.DataFrame, meta: dict[str, str]) -> Path:
    """``frame`` to ``path`` (Parquet) with ``meta`` as ``freeflyer.*`` schema metadata, atomically."""
    table = pa.Table.from_pandas(frame, preserve_index=False)
    merged = dict(table.schema.metadata or {})
    merged.update({f"freeflyer.{k}".encode(): str(v).encode() for k, v in meta.items()})
    return write_table_atomic(path, table.replace_schema_metadata(merged))


def read_results(path) -> tuple[pd.DataFrame, dict[str, str]]:
    """The samples and the ``freeflyer.*`` metadata of one Parquet file."""
    table = pq.read_table(path)
    meta = {k.decode()[len("freeflyer."):]: v.decode() for k, v in (table.schema.metadata or {}).items()
            if k.decode().startswith("freeflyer.")}
    return table.to_pandas(), meta


def write_json_atomic(path, payload) -> Path:
    """JSON to ``path`` via a temp file and rename, with the umask's mode."""
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(payload, indent=2, default=float))
    return Path(path)
