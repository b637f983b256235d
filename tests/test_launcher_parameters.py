"""Every SLURM launcher parameter of the README reaches ``sbatch`` (issue 19).

The README block marked ``<!-- test: slurm-parameters -->`` is the command a cluster user types;
here it passes ``freeflyer run --check`` (``hydra.launcher.additional_parameters={...}`` was
refused at composition as an unknown key: Hydra's struct mode took the free mapping for a
schema), and the submission script that Submitit would hand to ``sbatch`` for it is built and
read back: each ``hydra.launcher.<name>=<value>`` of the block must appear as its ``#SBATCH``
line, and each ``setup`` line in the script's setup section. No cluster is needed.
"""
import re
import shlex
from pathlib import Path

import pytest
from omegaconf import OmegaConf

from freeflyer import cli

REPO = Path(__file__).resolve().parents[1]


def _readme_command(tag: str) -> list[str]:
    m = re.search(rf"<!-- test: {tag} -->\s*```bash\n(.*?)```", (REPO / "README.md").read_text(), re.S)
    assert m, f"README has no block marked test: {tag}"
    words = shlex.split(m.group(1).replace("\\\n", " "))
    assert words[:2] == ["freeflyer", "run"], words
    return words[2:]


def _sbatch_flag(key: str, value) -> str:
    """Submitit's spelling of one sbatch option (``mail_type`` -> ``--mail-type``; True: a bare flag)."""
    flag = "--" + key.replace("_", "-")
    return f"#SBATCH {flag}" if value is True else f"#SBATCH {flag}={value}"


@pytest.fixture(autouse=True)
def as_on_a_cluster(monkeypatch):
    """Submitit's SLURM executor refuses to exist where ``srun`` is not on PATH; the script it
    writes does not depend on it."""
    import submitit.slurm.slurm as slurm

    monkeypatch.setattr(slurm.SlurmExecutor, "affinity", classmethod(lambda cls: 2))


@pytest.fixture(scope="module")
def readme_args(tmp_path_factory):
    sweep = tmp_path_factory.mktemp("sweep")
    args = [re.sub(r"^hydra\.sweep\.dir=.*", f"hydra.sweep.dir={sweep}", a) for a in _readme_command("slurm-parameters")]
    return args


def test_readme_launcher_parameters_pass_the_checks(readme_args):
    checked = cli.check_command("run", list(readme_args))
    # the free mapping is handed to Hydra as ++ (added or merged), everything else as typed
    assert [a.lstrip("+") for a in checked] == readme_args
    assert any(a.startswith("++hydra.launcher.additional_parameters=") for a in checked)


def test_every_readme_launcher_parameter_reaches_the_submission_script(readme_args):
    from hydra.core.override_parser.overrides_parser import OverridesParser

    from hydra_plugins.freeflyer_sweeper.launcher import PackedSlurmLauncher

    checked = cli.check_command("run", list(readme_args))
    parsed = OverridesParser.create().parse_overrides([a for a in checked if not a.startswith("-")])
    plain = [ov.input_line for ov in parsed if not ov.is_sweep_override()]
    cfg = cli._compose("run", plain)
    params = OmegaConf.to_container(cfg.hydra.launcher, resolve=True)
    params.pop("_target_")
    script = PackedSlurmLauncher(**params)._executor("freeflyer-sweep")._executor._make_submission_file_text("CMD", "x")
    lines = script.splitlines()
    given = {ov.key_or_group.removeprefix("hydra.launcher."): ov.value() for ov in parsed
             if ov.key_or_group.startswith("hydra.launcher.")}
    assert {"partition", "account", "qos", "timeout_min", "setup", "additional_parameters"} <= set(given), given
    sbatch_name = {"timeout_min": "time"}      # Submitit's name for the limit, in minutes
    for key, value in given.items():
        if key == "setup":
            setup = lines[lines.index("# setup") + 1:lines.index("# command")]
            assert all(line in setup for line in value), (value, setup)
        elif key == "additional_parameters":
            assert value, "the README example should show at least one additional parameter"
            for k, v in value.items():
                assert _sbatch_flag(k, v) in lines, (k, v, script)
        else:
            assert _sbatch_flag(sbatch_name.get(key, key), value) in lines, (key, value, script)


@pytest.mark.parametrize("override, flag", [
    ("hydra.launcher.additional_parameters={exclusive: true}", "#SBATCH --exclusive"),
    ("hydra.launcher.additional_parameters.mail_type=FAIL", "#SBATCH --mail-type=FAIL"),   # one key, dotted
])
def test_additional_parameters_either_form(override, flag):
    checked = cli.check_command("run", ["-m", "hydra/launcher=slurm", override, "hydra.sweep.dir=/tmp/x"])
    cfg = cli._compose("run", [a for a in checked if not a.startswith("-")])
    params = OmegaConf.to_container(cfg.hydra.launcher, resolve=True)
    params.pop("_target_")
    from hydra_plugins.freeflyer_sweeper.launcher import PackedSlurmLauncher

    script = PackedSlurmLauncher(**params)._executor("freeflyer-x")._executor._make_submission_file_text("CMD", "x")
    assert flag in script.splitlines()


def test_a_misspelt_launcher_parameter_is_still_refused_in_one_line():
    with pytest.raises(Exception) as info:
        cli.check_command("run", ["-m", "hydra/launcher=slurm", "hydra.launcher.partitoin=cpu"])
    code, line = cli.describe_exception(info.value)
    assert line.startswith("hydra.launcher.partitoin: unknown key (did you mean 'partition'?"), line


def test_the_free_mapping_composes_for_cfg_too():
    # --cfg / --info skip the checks; the override is still handed to Hydra in the form it takes
    args = ["hydra/launcher=slurm", "hydra.launcher.additional_parameters={mail_type: FAIL}", "--cfg", "hydra"]
    assert cli._open_mapping_args("run", list(args)) == [args[0], "++" + args[1], *args[2:]]
    assert cli._open_mapping_args("run", ["sim.t_final=2", "--cfg", "job"]) == ["sim.t_final=2", "--cfg", "job"]
