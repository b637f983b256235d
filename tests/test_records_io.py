"""Properties of the files the results layer writes and reads back (no runs simulated).

* A reader's glob never sees a temporary file: while every results writer is writing (and after),
  ``**/*.parquet`` -- pathlib's (which matches dot files) and glob's -- and a pyarrow dataset
  discovery see only complete, final files; the temporary name is hidden (leading ".") and does
  not end in ``.parquet``; nothing is left behind.
* The run table's cache rereads a record rewritten under the same name, also in place with the
  same size and the same mtime (what ``cp -p`` or ``touch -d`` leave).
* The old-layout converter keeps each run's overrides (folder names), values containing "/" too.
* A cached library damaged anywhere -- also after its first mebibyte -- fails its record check.
"""
from __future__ import annotations

import copy
import glob
import os
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.dataset as pads
import pyarrow.parquet as pq
import pytest
import yaml

from freeflyer.model import codegen
from freeflyer.results import records, writer
from freeflyer.results.convert import convert_old_layout
from freeflyer.results.dataset import load_results, load_run_table
from run_config import compose_run


@pytest.fixture(scope="module")
def cfg():
    return compose_run(["controller=tj", "sim.t_final=0.5"])


def _frame(n=5):
    t = np.linspace(0.0, 0.2, n)
    return pd.DataFrame({"t": t, "phase": ["chase"] * n, "ee_pos_err_arm1_ee": 1e-3 * t, "u_f_x": t, "u_f_y": -t})


def _visible(root: Path) -> dict[str, list[str]]:
    """What three kinds of reader glob for Parquet files under ``root``."""
    return {"pathlib": sorted(str(p) for p in root.rglob("*.parquet")),
            "glob": sorted(glob.glob(str(root / "**" / "*.parquet"), recursive=True)),
            "pyarrow": sorted(pads.dataset(str(root), format="parquet").files) if root.is_dir() else []}


def test_globs_during_and_after_a_write_see_only_final_files(tmp_path, monkeypatch, cfg):
    """Every write of write_run, write_failure, write_results and the run-table cache, observed
    from inside pyarrow's write (the temporary file complete but not yet renamed)."""
    root = tmp_path / "results"
    seen = []
    real_write = pq.write_table

    def observed_write(table, where, *args, **kwargs):
        real_write(table, where, *args, **kwargs)
        seen.append((Path(where), _visible(root)))

    monkeypatch.setattr(writer.pq, "write_table", observed_write)
    records.write_run(root, cfg, _frame(), {"status": "ok", "message": ""}, overrides=["controller=tj"])
    records.write_failure(root, ["controller=nope"], "failed", "no such controller")
    writer.write_results(root / "extra" / "results.parquet", _frame(), {"status": "ok"})
    load_run_table(root)   # writes its cache under .hydra
    assert len(seen) == 5, [str(w) for w, _ in seen]
    for tmp, visible in seen:
        assert tmp.name.startswith(".") and not tmp.name.endswith(".parquet"), tmp.name
        for reader, files in visible.items():
            assert str(tmp) not in files, (reader, tmp)
            for f in files:   # every file a reader finds is a complete Parquet file under its final name
                assert not Path(f).name.startswith("."), (reader, f)
                pq.read_metadata(f)
    assert [p for p in root.rglob("*") if p.is_file() and p.name.startswith(".")] == []   # no temp file left
    assert len(load_results(root)["run"].unique()) == 2


def test_run_table_rereads_a_record_rewritten_in_place_with_same_size_and_mtime(tmp_path, cfg):
    a, b = tmp_path / "a", tmp_path / "b"
    path = records.write_failure(a, [], "failed", "first message", cfg)
    other = records.write_failure(b, [], "failed", "other message", cfg)   # same id, same length
    assert path.relative_to(a) == other.relative_to(b)
    new_bytes = other.read_bytes()
    assert len(new_bytes) == path.stat().st_size
    assert load_run_table(a)["message"].tolist() == ["first message"]   # now cached
    st = path.stat()
    with open(path, "r+b") as fh:   # in place: the inode stays
        fh.write(new_bytes)
    os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns))
    after = path.stat()
    assert (after.st_ino, after.st_size, after.st_mtime_ns) == (st.st_ino, st.st_size, st.st_mtime_ns)
    assert load_run_table(a)["message"].tolist() == ["other message"]
    # and a rewrite by rename (the writers' way) with the old file's mtime
    third = records.write_failure(b, [], "failed", "third message", cfg)
    shutil.copyfile(third, path.with_name(".incoming"))
    os.utime(path.with_name(".incoming"), ns=(st.st_atime_ns, st.st_mtime_ns))
    os.replace(path.with_name(".incoming"), path)
    assert load_run_table(a)["message"].tolist() == ["third message"]


def test_converter_keeps_each_runs_overrides(tmp_path, cfg):
    """Old layout: ``<sweep>/<override_dirname>/results.parquet`` (item separator "/"), and a
    single run's ``outputs/run/<time>/results.parquet`` (no overrides)."""
    old = tmp_path / "old"
    cases = [["controller=tj", "uncertainty.level=0.1", "uncertainty.seed=3"], ["controller=mb1"],
             ["scenario.name=uy/capture", "uncertainty.seed=4"], []]
    expected = {}
    for k, overrides in enumerate(cases):
        run_cfg = copy.deepcopy(cfg)
        run_cfg["uncertainty"]["seed"] = k   # a run id of its own
        where = old / "multirun" / "2024-01-01_00-00-00" / "/".join(overrides) if overrides else \
            old / "outputs" / "run" / "2024-01-01_00-00-00"
        writer.write_results(where / "results.parquet", _frame(),
                             {"config": yaml.safe_dump(run_cfg), "status": "ok", "message": ""})
        expected[records.run_id(run_cfg)] = overrides
    assert convert_old_layout(old, tmp_path / "new") == {"ok": len(cases)}
    table = load_run_table(tmp_path / "new")
    assert {r: list(o) for r, o in zip(table["run"], table["overrides"])} == expected


@pytest.mark.parametrize("offset", [0, (1 << 20) - 1, 1 << 20, (1 << 20) + 12345, "last"])
def test_cached_artifact_damaged_anywhere_fails_its_record(tmp_path, offset):
    """One flipped byte at any offset of a 2.5 MiB artifact (the hash reads it in 1 MiB blocks)."""
    path = tmp_path / "lib.so"
    data = bytearray(np.random.default_rng(5).bytes(5 << 19))
    path.write_bytes(bytes(data))
    codegen.record_artifact(path)
    assert codegen.verified(path, "test artifact") is not None
    at = len(data) - 1 if offset == "last" else offset
    data[at] ^= 0x01
    path.write_bytes(bytes(data))   # same size, one bit off
    assert codegen.verified(path, "test artifact") is None
    assert not path.exists()   # removed, so the caller rebuilds it
