"""Main job: ``python -m pipelines.paper``.

Builds each built-in robot, prints its summary and a dynamics self-check, and
writes the self-check table to ``<out_dir>/selfcheck.json``.
"""
from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

import hydra
from omegaconf import DictConfig

import freeflyer
from freeflyer.selfcheck import dynamics_self_check

_LIMITS = {  # what "passes" means, with the reason
    "H_asymmetry": 1e-12,       # round-off of a sum of J^T m J terms
    "eom_residual": 1e-10,      # Cholesky solve of an 8-9 DOF system
    "J_star_route_gap": 1e-9,   # two independent expressions of J*
    "momentum_drift": 1e-9,     # DOP853 at rtol 1e-12 over 15 s
    "energy_drift": 1e-9,       # same
}


def _write_json_atomic(path: Path, payload) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
    with os.fdopen(fd, "w") as fh:
        json.dump(payload, fh, indent=2)
    os.replace(tmp, path)


@hydra.main(version_base="1.3", config_path="../conf", config_name="paper")
def main(cfg: DictConfig) -> int:
    results = {}
    failed = []
    for name in cfg.robots:
        robot = freeflyer.load_robot(name)
        print(robot.summary())
        check = dynamics_self_check(robot, seed=cfg.seed, t_final=cfg.self_check_horizon)
        for key, value in check.items():
            limit = _LIMITS.get(key)
            verdict = "" if limit is None else ("ok" if value <= limit else f"FAIL (> {limit:g})")
            if limit is not None and value > limit:
                failed.append(f"{name}.{key}")
            print(f"    {key:18s} {value:12.3e}  {verdict}")
        results[name] = check
    _write_json_atomic(Path(cfg.out_dir) / "selfcheck.json", {"checks": results, "limits": _LIMITS})
    print(f"self-check written to {Path(cfg.out_dir) / 'selfcheck.json'}")
    if failed:
        raise SystemExit(f"dynamics self-check failed: {', '.join(failed)}")
    return 0


if __name__ == "__main__":
    main()
