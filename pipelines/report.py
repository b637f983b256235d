"""``python -m pipelines.report results=DIR out=OUTDIR``: the generated paper report.

Reads every run under DIR (``freeflyer.load_results``) and the extra JSON files beside them,
and writes OUTDIR/index.html, OUTDIR/report.md, OUTDIR/claims.json and OUTDIR/figures/
(:func:`freeflyer.report.render_report`). A results directory that does not exist is a
one-line error.
"""
from __future__ import annotations

import sys
from pathlib import Path

import hydra
from omegaconf import DictConfig, OmegaConf

from freeflyer.report import render_report


@hydra.main(version_base="1.3", config_path="../conf", config_name="report")
def main(cfg: DictConfig) -> None:
    for key in ("results", "out"):
        if OmegaConf.is_missing(cfg, key):
            print(f"error: {key}: required (python -m pipelines.report results=DIR out=OUTDIR)", file=sys.stderr)
            sys.exit(2)
    results = Path(str(cfg.results))
    if not results.is_dir():
        print(f"error: results={results}: not a results directory", file=sys.stderr)
        sys.exit(2)
    if int(cfg.gif_frames) < 2:
        print(f"error: gif_frames: must be >= 2 (got {cfg.gif_frames})", file=sys.stderr)
        sys.exit(2)
    res = render_report(results, Path(str(cfg.out)), gif_frames=int(cfg.gif_frames))
    held = sum(1 for c in res.claims if c["holds"])
    judged = sum(1 for c in res.claims if c["holds"] is not None)
    print(f"report: {res.index} ({len(res.figures)} figures, {len(res.missing)} not in this dataset; "
          f"{held}/{judged} judged claims hold)")


if __name__ == "__main__":
    main()
