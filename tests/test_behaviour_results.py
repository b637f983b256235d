"""Results files are written with the process umask (developers' guide: "Results written
atomically with the process umask"), like any file the user's tools create."""
import os
import stat

import pandas as pd
import pytest

from freeflyer.results.writer import read_results, write_json_atomic, write_results


@pytest.fixture
def umask_027():
    old = os.umask(0o027)
    yield 0o027
    os.umask(old)


def test_results_and_json_follow_the_umask(tmp_path, umask_027):
    frame = pd.DataFrame({"t": [0.0, 0.1], "x": [1.0, 2.0]})
    p = write_results(tmp_path / "run" / "results.parquet", frame, {"status": "ok"})
    j = write_json_atomic(tmp_path / "run" / "info.json", {"status": "ok"})
    for f in (p, j):
        assert stat.S_IMODE(os.stat(f).st_mode) == 0o666 & ~umask_027, f
    back, meta = read_results(p)
    assert back.equals(frame) and meta["status"] == "ok"
    assert sorted(x.name for x in (tmp_path / "run").iterdir()) == ["info.json", "results.parquet"]  # no temp left
