"""``python -m pipelines.fmu robot=<name> fmu.version=<2|3> fmu.out=PATH.fmu`` -> a co-simulation FMU.

The FMU is compiled from the C the symbolic model generates plus the wrapper in ``fmu/``
(see fmu/README.md).  A bad robot, version, output path or a missing C compiler ends with a
one-line ``error: ...`` on stderr and exit status 2.
"""
from __future__ import annotations

import sys
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from freeflyer.fmu.builder import FMUBuildError, build_fmu, model_identifier, parse_version, resolve_robot
from freeflyer.pipelines import CONF_DIR
from freeflyer.pipelines.app_schemas import register_app_schemas

register_app_schemas()


def execute(cfg: DictConfig, run_dir: Path | None = None) -> Path:
    """Build the FMU ``cfg`` describes; returns its path.  Raises FMUBuildError (one line)."""
    version = parse_version(cfg.fmu.version)
    robot = OmegaConf.to_container(cfg.robot, resolve=True)
    out = cfg.fmu.out
    if out is None:
        if run_dir is None:
            raise FMUBuildError("fmu.out: give the .fmu file to write (fmu.out=PATH.fmu)")
        robot = resolve_robot(robot, source=f"conf/robot ({cfg.robot.name})")
        out = run_dir / f"{model_identifier(robot)}_fmi{version}.fmu"
    return build_fmu(robot, out, version, rtol=cfg.fmu.rtol, atol=cfg.fmu.atol, cc=cfg.fmu.cc)


def check_config(cfg: DictConfig, *, choices=None, sweeping: bool = False) -> None:
    """The command's checks before Hydra runs (:func:`freeflyer.cli.check_command`): version,
    tolerances, output path and compiler; the robot is read (not compiled)."""
    import math

    from freeflyer.fmu.builder import check_output_path, find_compiler

    parse_version(cfg.fmu.version)
    for key in ("rtol", "atol"):
        value = cfg.fmu[key]
        if not (math.isfinite(value) and 0 < value < 1):
            raise FMUBuildError(f"fmu.{key}: must be in (0, 1) (got {value})")
    if cfg.fmu.out is not None:
        check_output_path(cfg.fmu.out)
    find_compiler(cfg.fmu.cc)
    robot = OmegaConf.to_container(cfg.robot, resolve=True)
    choice = (choices or {}).get("robot")
    from freeflyer.model.description import parse_robot

    if isinstance(robot, dict):  # a robot given as a file path is read by the build itself
        parse_robot(robot, source=f"conf/robot/{choice}.yaml" if choice else "robot")


@hydra.main(version_base="1.3", config_path=CONF_DIR, config_name="fmu")
def main(cfg: DictConfig) -> None:
    from freeflyer.cli import one_line_errors

    with one_line_errors():  # an unwritable folder, a full disk, a bad file: one line and its exit status
        _main(cfg)


def _main(cfg: DictConfig) -> None:
    try:
        path = execute(cfg, Path(HydraConfig.get().runtime.output_dir))
    except ValueError as exc:  # FMUBuildError is a ValueError
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(2)
    print(f"FMI {parse_version(cfg.fmu.version)}.0 FMU (co-simulation and Model Exchange) of {cfg.robot.name}: {path}")


if __name__ == "__main__":  # python -m pipelines.fmu: the same checks as `freeflyer fmu`
    from freeflyer.cli import main as cli_main

    cli_main(["fmu", *sys.argv[1:]])
