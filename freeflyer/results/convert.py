"""``python -m freeflyer.results.convert OLD_DIR NEW_DIR``: results of the layout before issue 9
(one ``results.parquet`` per run in folders named by the overrides, status in the file's
metadata) rewritten as records of the current layout (:mod:`freeflyer.results.records`).

A run recorded ``failed`` with an ``internal error:`` message becomes ``error`` (the old layout
did not tell the two apart; a sweep reruns it). OLD_DIR is only read.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import yaml

from freeflyer.results import records
from freeflyer.results.writer import read_results

__all__ = ["convert_old_layout"]


def _json(meta: dict, key: str, default):
    try:
        return json.loads(meta.get(key, "")) if meta.get(key) else default
    except ValueError:
        return default


def _overrides_of(folder: Path) -> list[str]:
    """The overrides a run's folder is named by (Hydra's override_dirname with item_sep "/"):
    the parts from the first ``key=value`` one on; a part without "=" after it is the rest of a
    value that contains "/" (``scenario.name=uy/capture``). Parts before it are the sweep folder."""
    out: list[str] = []
    for part in folder.parts:
        if "=" in part:
            out.append(part)
        elif out:
            out[-1] = f"{out[-1]}/{part}"
    return out


def convert_old_layout(old_dir, new_dir) -> dict[str, int]:
    """Convert every ``results.parquet`` under ``old_dir``; returns counts by status (and
    ``unreadable`` for files that could not be read, which are listed on stderr)."""
    old_dir, new_dir = Path(old_dir), Path(new_dir)
    counts: dict[str, int] = {}
    for path in sorted(old_dir.rglob("results.parquet")):
        try:
            frame, meta = read_results(path)
            cfg = yaml.safe_load(meta["config"]) or {}
            status, message = meta["status"], meta.get("message", "")
        except Exception as exc:  # noqa: BLE001 -- reported, the rest converted
            print(f"{path}: unreadable ({type(exc).__name__}: {exc})", file=sys.stderr)
            counts["unreadable"] = counts.get("unreadable", 0) + 1
            continue
        if status == "failed" and message.startswith("internal error"):
            status = "error"
        info = {"status": status, "message": message, "saturation_counts": _json(meta, "saturation_counts", {}),
                "capture_start": _json(meta, "capture_start", {}), "replans": _json(meta, "replans", [])}
        overrides = _overrides_of(path.parent.relative_to(old_dir))
        if len(frame) and frame["t"].notna().any():
            records.write_run(new_dir, cfg, frame, info, overrides=overrides, config_yaml=meta["config"])
        else:
            records.write_failure(new_dir, overrides, status, message, cfg, config_yaml=meta["config"])
        counts[status] = counts.get(status, 0) + 1
    return counts


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 2:
        print("usage: python -m freeflyer.results.convert OLD_DIR NEW_DIR", file=sys.stderr)
        return 2
    if not Path(argv[0]).is_dir():
        print(f"error: {argv[0]}: not a directory", file=sys.stderr)
        return 2
    counts = convert_old_layout(*argv)
    print(f"converted: {', '.join(f'{n} {s}' for s, n in sorted(counts.items())) or 'nothing'} -> {argv[1]}")
    return 1 if counts.get("unreadable") else 0


if __name__ == "__main__":
    sys.exit(main())
