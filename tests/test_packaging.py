"""What an adopter checks first: licence, citation, one version, the version command, one copy
of the robot YAMLs, the type-hint marker, and that ``import freeflyer`` is cheap."""
from __future__ import annotations

import ast
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
import yaml

import freeflyer
from freeflyer import cli
from freeflyer._version import git_commit, version_line

ROOT = Path(__file__).resolve().parents[1]


def test_one_version_source_read_by_pyproject_and_citation():
    meta = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert "version" not in meta["project"] and "version" in meta["project"]["dynamic"]
    attr = meta["tool"]["setuptools"]["dynamic"]["version"]["attr"]
    module, name = attr.rsplit(".", 1)
    tree = ast.parse((ROOT / (module.replace(".", "/") + ".py")).read_text())
    literal = next(n.value.value for n in tree.body if isinstance(n, ast.Assign)
                   and any(getattr(t, "id", None) == name for t in n.targets))
    assert literal == freeflyer.__version__
    assert re.fullmatch(r"\d+\.\d+\.\d+", literal)
    citation = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    assert str(citation["version"]) == freeflyer.__version__
    assert f"## [{freeflyer.__version__}]" in (ROOT / "CHANGELOG.md").read_text()


def test_licence_file_and_metadata_agree():
    meta = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    text = (ROOT / "LICENSE").read_text()
    assert meta["license"] == "BSD-3-Clause" and "LICENSE" in meta["license-files"]
    assert text.startswith("BSD 3-Clause License") and "the freeflyer developers" in text
    assert "Neither the name of the copyright holder" in text  # clause 3: what makes it 3-clause
    assert yaml.safe_load((ROOT / "CITATION.cff").read_text())["license"] == "BSD-3-Clause"


def test_citation_cites_both_papers():
    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    assert cff["cff-version"] == "1.2.0" and cff["type"] == "software" and cff["authors"]
    refs = {r["authors"][0]["family-names"]: r for r in cff["references"]}
    assert set(refs) == {"Papadopoulos", "Umetani"}
    uy = refs["Umetani"]
    assert (uy["journal"], uy["volume"], uy["issue"], uy["start"], uy["end"], uy["year"]) == \
        ("IEEE Transactions on Robotics and Automation", 5, 3, 303, 314, 1989)
    # the titles are the papers' own (first heading of each text in the shared paper folder)
    papers = Path("/work/shared/papers")
    if papers.is_dir():
        texts = " ".join(p.read_text()[:400] for p in papers.glob("0*.txt"))
        for ref in refs.values():
            assert ref["title"] in texts, ref["title"]


def test_version_command_prints_version_and_commit(capsys):
    cli.main(["--version"])
    out = capsys.readouterr().out.strip()
    assert out == version_line()
    assert out.startswith(f"freeflyer {freeflyer.__version__} (git ")
    commit = git_commit()
    assert commit == "unknown" or re.fullmatch(r"[0-9a-f]{40}(-dirty)?", commit)
    if (ROOT / ".git").exists():
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True).stdout.strip()
        assert commit.startswith(head)


@pytest.mark.parametrize("flag, level", [("-q", "WARNING"), ("--quiet", "WARNING"), ("-v", None)])
def test_verbosity_flags_become_logging_overrides(monkeypatch, flag, level):
    """``freeflyer -q run ...`` hands the app Hydra overrides of the job's and Hydra's log levels."""
    seen = {}

    class FakeApp:
        @staticmethod
        def main():
            seen["argv"] = list(sys.argv)

    monkeypatch.setattr(cli, "check_command", lambda command, args: args)  # its checks compose with Hydra (real imports)
    monkeypatch.setattr(cli.importlib, "import_module", lambda name: FakeApp)
    monkeypatch.setattr(sys, "argv", ["freeflyer"])
    cli.main([flag, "run", "scenario=pm_capture"])
    argv = seen["argv"]
    assert argv[:2] == ["freeflyer run", "scenario=pm_capture"]
    if level:
        assert f"hydra.job_logging.root.level={level}" in argv
    else:
        assert "hydra.verbose=freeflyer" in argv


def test_builtin_robots_have_one_copy_in_the_config_group():
    from freeflyer.model.robot import BUILTIN_ROBOT_DIR

    assert BUILTIN_ROBOT_DIR.resolve() == (ROOT / "conf" / "robot").resolve()
    assert not (ROOT / "freeflyer" / "robots").exists()
    assert freeflyer.builtin_robot_names() == sorted(p.stem for p in (ROOT / "conf" / "robot").glob("*.yaml"))
    package_data = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["package-data"]
    assert not any("robot" in pattern for pattern in package_data["freeflyer"])
    assert (ROOT / "freeflyer" / "py.typed").is_file() and "py.typed" in package_data["freeflyer"]


def test_import_freeflyer_loads_no_heavy_dependency():
    """pandas, pyarrow, CasADi, matplotlib and scipy load on first use, not at ``import freeflyer``."""
    code = ("import sys, freeflyer; heavy = ['pandas', 'pyarrow', 'casadi', 'matplotlib', 'scipy', 'hydra'];"
            "print(','.join(m for m in heavy if m in sys.modules))")
    loaded = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert loaded == ""
    # and the public names still resolve (lazily)
    code = "import freeflyer, sys; freeflyer.load_robot; print('casadi' in sys.modules, 'pandas' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["True", "False"]  # the model needs CasADi, not pandas
    assert set(freeflyer.__all__) <= set(dir(freeflyer))
    with pytest.raises(AttributeError):
        freeflyer.no_such_name  # noqa: B018


def test_subpackages_and_their_modules_resolve_lazily():
    """``freeflyer.model.robot`` after a bare ``import freeflyer`` (as when the package imported
    everything), and ``from freeflyer.cli import main``, in a fresh interpreter."""
    code = ("import freeflyer; d = freeflyer.model.robot.BUILTIN_ROBOT_DIR; "
            "from freeflyer.cli import main; import freeflyer.results.dataset as ds; "
            "print(d.name, callable(main), callable(freeflyer.results.dataset.load_results), "
            "hasattr(freeflyer.model, 'no_such_module'))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["robot", "True", "True", "False"]
