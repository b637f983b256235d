"""Build hook only (the metadata is in pyproject.toml): record the git commit a wheel is built
from in ``freeflyer/_build_commit.txt``, so an installed ``freeflyer --version`` and the run
records can name it ("unknown" when the source is not a git checkout)."""
import subprocess
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py


def _source_commit() -> str:
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True,
                             cwd=Path(__file__).resolve().parent, timeout=10)
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], capture_output=True,
                               text=True, cwd=Path(__file__).resolve().parent, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    head = out.stdout.strip() if out.returncode == 0 else ""
    return (head + ("-dirty" if dirty else "")) if head else "unknown"


class BuildPyWithCommit(build_py):
    def run(self):
        super().run()
        if not self.editable_mode:  # an editable install asks git at run time
            target = Path(self.build_lib) / "freeflyer" / "_build_commit.txt"
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_text(_source_commit() + "\n")


setup(cmdclass={"build_py": BuildPyWithCommit})
