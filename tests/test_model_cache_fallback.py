"""A model cache that cannot be written falls back to a temporary cache with one line, and a
call extension that cannot be built or loaded never costs a good model library (issue 19)."""
import logging
import tempfile

import numpy as np
import pytest

import freeflyer
from freeflyer.model import codegen, robot as robot_mod


@pytest.fixture
def fresh(monkeypatch, tmp_path):
    """An empty process-level model cache, the system temporary folder in ``tmp_path``."""
    monkeypatch.setattr(robot_mod, "_CODE_CACHE", {})
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path / "systmp"))
    (tmp_path / "systmp").mkdir()
    return tmp_path




def test_unwritable_cache_builds_in_a_temporary_cache_with_one_line(fresh, monkeypatch, caplog):
    if not codegen.find_c_compiler():
        pytest.skip("no C compiler")
    blocker = fresh / "a_file"
    blocker.write_text("not a folder")
    monkeypatch.setenv("FREEFLYER_CACHE_DIR", str(blocker / "cache"))   # cannot be created
    with caplog.at_level(logging.WARNING, logger="freeflyer.cache"):
        r = freeflyer.load_robot("uy_3dof", backend="compiled")
    assert r.backend == "compiled"
    lines = [rec.getMessage() for rec in caplog.records if "model cache" in rec.getMessage()]
    assert len(lines) == 1 and "\n" not in lines[0] and str(codegen.fallback_cache_dir()) in lines[0]
    built = list(codegen.fallback_cache_dir().glob("ff_uy_3dof_*.so"))
    assert len(built) == 1
    # the next process (here: an empty process cache) loads it from the fallback, no rebuild
    monkeypatch.setattr(robot_mod, "_CODE_CACHE", {})
    mtime = built[0].stat().st_mtime_ns
    assert freeflyer.load_robot("uy_3dof", backend="compiled").backend == "compiled"
    assert built[0].stat().st_mtime_ns == mtime


def test_call_extension_failure_keeps_a_good_model_library(fresh, monkeypatch, caplog):
    if not codegen.find_c_compiler():
        pytest.skip("no C compiler")
    monkeypatch.setenv("FREEFLYER_CACHE_DIR", str(fresh / "cache"))
    freeflyer.load_robot("uy_3dof", backend="compiled")           # builds the library
    (lib,) = (fresh / "cache").glob("ff_uy_3dof_*.so")

    def broken():
        raise OSError(30, "Read-only file system")

    monkeypatch.setattr(codegen, "_load_fast_call", broken)
    monkeypatch.setattr(codegen, "_FAST_CALL", [])
    monkeypatch.setattr(robot_mod, "_CODE_CACHE", {})
    with caplog.at_level(logging.WARNING, logger="freeflyer.cache"):
        r = freeflyer.load_robot("uy_3dof", backend="compiled")
    assert r.backend == "compiled" and lib.exists() and lib.with_name(lib.name + ".json").exists()
    assert any("call extension unavailable" in rec.getMessage() for rec in caplog.records)
    assert not any("rebuilding" in rec.getMessage() for rec in caplog.records)
