"""Warnings about a sweep's plan that are not errors: the sweep runs as asked, but says so."""
from __future__ import annotations

import json
from typing import Any, Sequence

__all__ = ["seed_sweep_warnings"]


def seed_sweep_warnings(configs: Sequence[dict[str, Any] | None]) -> list[str]:
    """One line per group of jobs that differ only in ``uncertainty.seed`` at
    ``uncertainty.level = 0``: the seed only draws the controller's model error, so at level 0
    those runs are identical (distinct run ids, the same numbers).

    Parameters
    ----------
    configs : the composed config (plain dict) of each job of the sweep; None for a job whose
        config could not be composed (ignored)
    """
    groups: dict[str, set] = {}
    for cfg in configs:
        unc = (cfg or {}).get("uncertainty")
        if not isinstance(unc, dict) or float(unc.get("level", 0.0) or 0.0) != 0.0:
            continue
        rest = {**cfg, "uncertainty": {k: v for k, v in unc.items() if k != "seed"}}
        key = json.dumps(rest, sort_keys=True, default=str)
        groups.setdefault(key, set()).add(unc.get("seed"))
    lines = []
    for key, seeds in groups.items():
        if len(seeds) > 1:
            cfg = json.loads(key)
            what = "/".join(str(cfg.get(g, {}).get("name", "?")) for g in ("scenario", "controller"))
            lines.append(f"uncertainty.seed swept over {len(seeds)} values at uncertainty.level=0 ({what}): "
                         f"those runs are identical (the seed only draws the model error; set uncertainty.level > 0)")
    return lines
