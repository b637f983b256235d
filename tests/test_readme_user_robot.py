"""README "Your own robot": its example runs verbatim from an empty folder outside the checkout
(with the venv's ``freeflyer`` and ``python`` first on PATH), and its YAML keys table lists exactly
the keys the robot reader accepts."""
from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import freeflyer
from freeflyer.model.description import _KEYS

README = Path(__file__).resolve().parents[1] / "README.md"


def _section() -> str:
    text = README.read_text()
    start = text.index("## Your own robot")
    return text[start:text.index("\n## ", start + 1)]


def _example() -> str:
    match = re.search(r"<!-- test: your-own-robot -->\n```bash\n(.*?)\n```", _section(), re.S)
    assert match, "the fenced example of README 'Your own robot'"
    return match.group(1)


def test_readme_example_runs_verbatim(tmp_path):
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}"}
    proc = subprocess.run(["bash", "-e", "-c", _example()], cwd=tmp_path, env=env, capture_output=True, text=True,
                          timeout=900)
    assert proc.returncode == 0, proc.stderr[-3000:]
    one = freeflyer.load_run_table(tmp_path / "out" / "one")
    assert list(one.status) == ["ok"] and list(one.robot_source) == [str(tmp_path / "myrobots" / "my_arm.yaml")]
    sweep = freeflyer.load_run_table(tmp_path / "out" / "sweep")
    assert sorted(sweep.robot_source) == [str(tmp_path / "myrobots" / f"my_arm.{s}") for s in ("urdf", "yaml")]
    assert set(sweep.status) == {"ok"}
    by_name = freeflyer.load_run_table(tmp_path / "out" / "by_name")
    assert list(by_name.robot_source) == [str(tmp_path / "myconf" / "robot" / "my_arm.yaml")]
    # the same file content by name and by path: one run id
    assert list(by_name.run) == list(one.run)
    assert (tmp_path / "out" / "my_arm.fmu").stat().st_size > 0


def test_readme_keys_table_is_the_readers():
    rows = re.findall(r"^\| `(\w+)` \| ([^|]+) \|", _section(), re.M)
    documented = {}
    for key, where in rows:
        for place in where.split(","):
            place = place.strip()
            kind = {"robot": "<root>", "home (planar)": "home_planar", "home (spatial)": "home_spatial"}.get(place, place)
            kinds = ("home_planar", "home_spatial") if kind == "home" else (kind,)
            for k in kinds:
                documented.setdefault(k, set()).add(key)
    assert documented == {kind: set(keys) for kind, keys in _KEYS.items()}
