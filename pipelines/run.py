"""``python -m pipelines.run scenario=pm_capture controller=mb1 hydra.run.dir=DIR`` -> DIR/results.parquet."""
from __future__ import annotations

import json
import sys
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from freeflyer.maneuver import run_maneuver
from freeflyer.results import provenance, write_results
from pipelines.schema import register

register()


def execute(cfg: DictConfig, out_dir: Path) -> dict:
    """Run one maneuver and write ``out_dir/results.parquet``; returns the run's info."""
    plain = OmegaConf.to_container(cfg, resolve=True)
    frame, info = run_maneuver(plain, robot_source=f"conf/robot ({cfg.robot.name})")
    meta = {"config": OmegaConf.to_yaml(cfg), "status": info["status"], "message": info["message"],
            "seed": str(cfg.uncertainty.seed), "saturation_counts": json.dumps(info["saturation_counts"]),
            "capture_start": json.dumps(info["capture_start"]), "replans": json.dumps(info["replans"]),
            **provenance()}
    write_results(out_dir / "results.parquet", frame, meta)
    return info


@hydra.main(version_base="1.3", config_path="../conf", config_name="run")
def main(cfg: DictConfig) -> None:
    out_dir = Path(HydraConfig.get().runtime.output_dir)
    try:
        info = execute(cfg, out_dir)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(2)
    print(f"{info['status']}: {out_dir / 'results.parquet'} {info['message']}".rstrip())


if __name__ == "__main__":
    main()
