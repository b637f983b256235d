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

CONF = Path(__file__).resolve().parents[1] / "conf"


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


def check_robot_override(argv: list[str]) -> str | None:
    """The one-line error for ``robot=<name>`` naming no conf/robot file (Hydra would print
    a multi-line "Could not find" report), else None."""
    options = sorted(p.stem for p in (CONF / "robot").glob("*.yaml"))
    for arg in argv:
        if arg.startswith("robot="):
            for name in arg.split("=", 1)[1].split(","):  # a multirun sweep lists several
                if name not in options:
                    return (f"robot: unknown robot {name!r} (conf/robot has {', '.join(options)}); "
                            f"pick one or add conf/robot/{name}.yaml")
    return None


@hydra.main(version_base="1.3", config_path="../conf", config_name="fmu")
def main(cfg: DictConfig) -> None:
    try:
        path = execute(cfg, Path(HydraConfig.get().runtime.output_dir))
    except ValueError as exc:  # FMUBuildError is a ValueError
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(2)
    print(f"FMI {parse_version(cfg.fmu.version)}.0 co-simulation FMU of {cfg.robot.name}: {path}")


if __name__ == "__main__":
    problem = check_robot_override(sys.argv[1:])
    if problem:
        print(f"error: {problem}", file=sys.stderr)
        sys.exit(2)
    main()
