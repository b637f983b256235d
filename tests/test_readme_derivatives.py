"""README "Derivatives and linearisation": the example block runs verbatim (it asserts its own
results: controllability of the linearisation, IPOPT success, and the plan reaching the goal
on the compiled plant)."""
from __future__ import annotations

import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"
MARKER = "<!-- test: derivatives-example -->"


def _example() -> str:
    text = README.read_text()
    assert MARKER in text, "the README lost its derivatives example"
    block = re.search(re.escape(MARKER) + r"\s*```python\n(.*?)```", text, re.S)
    assert block, "no python block after the marker"
    return block.group(1)


def test_readme_derivatives_example_runs_verbatim(capsys):
    exec(compile(_example(), str(README) + ":derivatives-example", "exec"), {"__name__": "__readme__"})
    assert "final joint error" in capsys.readouterr().out
