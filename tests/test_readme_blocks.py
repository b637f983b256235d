"""Every code block of the README, fmu/README.md and the documentation pages runs.

Convention (also in the README's "Checks" section), by the HTML comment on the line before a block:

* ```` ```python ```` blocks are executed, in order, in one namespace per file;
* ```` ```bash ```` blocks run their ``freeflyer ...`` commands (a block with any other command
  must be skipped: installing packages is not what this test checks);
* ``<!-- ci-overrides: KEY=VALUE ... -->``: the overrides are appended to each ``freeflyer run``
  of the block (a short ``sim.t_final`` keeps the test to seconds);
* ``<!-- skip: reason -->``: not run here; the reason is required (too slow, cluster-only, ...);
* ``<!-- query:<engine> -->``: run by tests/test_sweep.py against a sweep it makes;
* ``<!-- test: <name> -->``: run by a dedicated test that finds the block by this marker
  (e.g. tests/test_readme_derivatives.py), which must exist;
* a block without a language is sample output or a layout, not code; ``{directive}`` blocks are
  the documentation's own markup.

Each file's blocks run in one scratch folder, in order, so a block can read what an earlier one
wrote; ``DIR`` there is a results folder that already holds one short run (as in the README's
"DIR is the results folder").
"""
from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCUMENTS = [ROOT / "README.md", ROOT / "fmu" / "README.md",
             *sorted(p for p in (ROOT / "docs").rglob("*.md") if "_build" not in p.parts and p.name != "README.md")]
RUN_LANGS = {"python", "bash"}
_FENCE = re.compile(r"^(`{3,})(\S*)(?:\s.*)?$")   # an opening fence: ```lang [arguments]
_MARKER = re.compile(r"^<!--\s*([a-z-]+)(?::(.*?))?\s*-->\s*$")


@dataclass
class Block:
    path: Path
    line: int              # 1-based line of the opening fence
    lang: str
    code: str
    marker: str | None     # skip, ci-overrides, query, or None
    argument: str          # the text after "marker:"

    @property
    def where(self) -> str:
        return f"{self.path.relative_to(ROOT)}:{self.line}"


def blocks(path: Path) -> list[Block]:
    """The fenced blocks of a Markdown file with the marker comment just above each."""
    lines = path.read_text().splitlines()
    found, i = [], 0
    while i < len(lines):
        m = _FENCE.match(lines[i])
        if not m:
            i += 1
            continue
        fence, lang = m.group(1), m.group(2)
        j = i + 1
        while j < len(lines) and lines[j].strip() != fence:
            j += 1
        k = i - 1
        while k >= 0 and not lines[k].strip():
            k -= 1
        mk = _MARKER.match(lines[k]) if k >= 0 else None
        marker, argument = (mk.group(1), (mk.group(2) or "").strip()) if mk else (None, "")
        if marker and marker.startswith("query"):
            marker = "query"
        found.append(Block(path, i + 1, lang, "\n".join(lines[i + 1:j]), marker, argument))
        i = j + 1
    return found


ALL = [b for doc in DOCUMENTS for b in blocks(doc)]


def commands(code: str) -> list[str]:
    """The shell commands of a bash block, backslash continuations joined."""
    out, current = [], ""
    for line in code.splitlines():
        if line.rstrip().endswith("\\"):
            current += line.rstrip()[:-1] + " "
            continue
        current += line
        if current.strip() and not current.lstrip().startswith("#"):
            out.append(current.strip())
        current = ""
    return out


def with_overrides(command: str, overrides: str) -> str:
    """``freeflyer run ...`` with ``overrides`` appended before any trailing comment."""
    words = shlex.split(command, comments=True)
    if words[:1] != ["freeflyer"] or "run" not in words[1:3]:
        return command
    head = command.split(" #", 1)[0].rstrip()
    return f"{head} {overrides}"


def test_every_block_is_run_or_says_why_not():
    assert ALL, "no code blocks found"
    problems = []
    for b in ALL:
        if b.marker == "skip" and len(b.argument) < 10:
            problems.append(f"{b.where}: a skip needs a reason (<!-- skip: why -->)")
        if b.marker not in (None, "skip", "ci-overrides", "query", "test"):
            problems.append(f"{b.where}: unknown marker {b.marker!r}")
        if b.lang == "bash" and b.marker not in ("skip", "test"):   # a test: block is run by its own test
            for cmd in commands(b.code):
                if not cmd.startswith("freeflyer "):
                    problems.append(f"{b.where}: {cmd.split()[0]}: only freeflyer commands run here (skip it, with a reason)")
        if b.lang and b.lang not in RUN_LANGS and not b.lang.startswith("{") and b.marker not in ("skip", "query", "test"):
            problems.append(f"{b.where}: a {b.lang} block is neither run, skipped nor a query")
    assert not problems, "\n".join(problems)


def test_blocks_marked_test_have_their_test():
    tests = " ".join(p.read_text() for p in (ROOT / "tests").glob("test_*.py") if p.name != Path(__file__).name)
    for b in ALL:
        if b.marker == "test":
            assert f"<!-- test: {b.argument} -->" in tests, f"{b.where}: no test finds <!-- test: {b.argument} -->"


def test_queries_are_the_ones_test_sweep_runs():
    queries = [b for b in ALL if b.marker == "query"]
    sweep_test = (ROOT / "tests" / "test_sweep.py").read_text()
    for b in queries:
        engine = b.argument
        assert f'"query:{engine}"' in sweep_test, f"{b.where}: tests/test_sweep.py does not run query:{engine}"


@pytest.fixture(scope="module")
def env():
    bin_dir = str(Path(sys.executable).parent)
    return {**os.environ, "PATH": bin_dir + os.pathsep + os.environ.get("PATH", "")}


@pytest.fixture(scope="module")
def results_dir(tmp_path_factory, env):
    """One run (to the capture's t_f: a shorter one is missed): the ``DIR`` the README's examples read."""
    root = tmp_path_factory.mktemp("dir")
    with pytest.MonkeyPatch.context() as mp:
        mp.chdir(root)
        code, output = run_command(f"freeflyer -q run scenario=pm_capture controller=tj sim.t_final=15 "   # to t_f: else missed
                                   f"hydra.run.dir={root}", root, env, mp)
    assert code == 0, output
    return root


_SHELL = re.compile(r"[|&;<>$`*?(){}\[\]]")


def run_command(cmd: str, folder: Path, env, monkeypatch) -> tuple[int, str]:
    """Run one command of a block: a plain ``freeflyer ...`` in this process (the command's own
    entry point, :func:`freeflyer.cli.main`; a Python start-up per command would cost more than
    most of the runs), anything with shell syntax through bash."""
    from freeflyer.cli import main as cli_main

    words = shlex.split(cmd, comments=True)
    plain = not _SHELL.search(" ".join(words[1:]).replace("'range(", "").replace(")'", ""))
    if words[0] == "freeflyer" and plain and "=" not in words[0]:
        monkeypatch.setattr(sys, "argv", words)
        try:
            cli_main(words[1:])
        except SystemExit as exc:
            return (exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)), ""
        return 0, ""
    proc = subprocess.run(["bash", "-c", cmd], cwd=folder, env=env, capture_output=True, text=True)
    return proc.returncode, proc.stdout[-1500:] + proc.stderr[-1500:]


def _run_document(path: Path, folder: Path, env, monkeypatch) -> list[str]:
    ran = []
    namespace: dict = {"__name__": "__readme__"}
    monkeypatch.chdir(folder)
    for b in blocks(path):
        if b.marker in ("skip", "query", "test") or b.lang not in RUN_LANGS:
            continue
        if b.lang == "python":
            try:
                exec(compile(b.code, b.where, "exec"), namespace)
            except Exception as exc:  # noqa: BLE001 -- name the block
                pytest.fail(f"{b.where}: {type(exc).__name__}: {exc}")
        else:
            for cmd in commands(b.code):
                if b.marker == "ci-overrides":
                    cmd = with_overrides(cmd, b.argument)
                code, output = run_command(cmd, folder, env, monkeypatch)
                assert code == 0, f"{b.where}: {cmd}\n{output}"
        ran.append(b.where)
    return ran


@pytest.mark.parametrize("path", DOCUMENTS, ids=[str(p.relative_to(ROOT)) for p in DOCUMENTS])
def test_blocks_of_each_document_run(path, tmp_path, results_dir, env, monkeypatch):
    (tmp_path / "DIR").symlink_to(results_dir, target_is_directory=True)
    _run_document(path, tmp_path, env, monkeypatch)
