"""The one version source of freeflyer, and the git commit of the code that is running.

``pyproject.toml`` reads ``__version__`` from here (setuptools dynamic version, parsed without
importing the package); ``freeflyer --version``, the run records' provenance and the FMU's
``generationTool`` read it at run time.
"""
from __future__ import annotations

import functools
import subprocess
from pathlib import Path

__all__ = ["__version__", "git_commit", "version_line"]

__version__ = "0.1.0"

# Written into the wheel by setup.py's build_py at build time (the commit the wheel was built
# from); absent in a checkout, where git answers instead.
BUILD_COMMIT_FILE = "_build_commit.txt"


def _checkout_root() -> Path | None:
    """The freeflyer repository this module lives in (checkout or editable install), else None.

    Only our own repository counts: a wheel installed into a virtual environment inside some
    other git repository must not report that repository's commit."""
    root = Path(__file__).resolve().parents[1]
    if (root / ".git").exists() and (root / "pyproject.toml").is_file() and (root / "conf").is_dir():
        return root
    return None


@functools.lru_cache(maxsize=1)
def git_commit() -> str:
    """40-hex commit of the running code: ``git rev-parse HEAD`` of the checkout, with
    ``-dirty`` when tracked files outside ``reports/`` (committed outputs) differ from it; in a wheel, the commit recorded at build time;
    ``"unknown"`` when neither is known."""
    root = _checkout_root()
    if root is not None:
        try:
            head = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, cwd=root,
                                  timeout=5).stdout.strip()
            # reports/ holds committed outputs (the paper's report, which freeflyer paper rewrites
            # while it runs): a change there is not a change of the code that runs
            dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no", "--", ".",
                                    ":(exclude)reports"], capture_output=True,
                                   text=True, cwd=root, timeout=5).stdout.strip()
            if head:
                return head + ("-dirty" if dirty else "")
        except (OSError, subprocess.SubprocessError):
            pass
    recorded = Path(__file__).with_name(BUILD_COMMIT_FILE)
    try:
        return recorded.read_text().strip() or "unknown"
    except OSError:
        return "unknown"


def version_line() -> str:
    """``freeflyer 0.1.0 (git <commit>)``: what ``freeflyer --version`` prints."""
    return f"freeflyer {__version__} (git {git_commit()})"
