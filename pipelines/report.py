"""``freeflyer report results=DIR out=OUTDIR`` (or ``python -m pipelines.report ...``): the generated paper report.

Reads every run under DIR (``freeflyer.load_results``) and the extra JSON files beside them,
and writes OUTDIR/index.html, OUTDIR/report.md, OUTDIR/claims.json and OUTDIR/figures/
(:func:`freeflyer.report.render_report`). A results directory that does not exist, an ``out``
under a file or a bad ``gif_frames`` is a one-line error (exit status 2).

A folder with no run records, a run record that cannot be read, samples without a record (an
interrupted run) or samples not matching their record: one line per problem on stderr, exit
status 2, nothing written (:func:`freeflyer.report.dataset_problems`); ``on_error=skip`` reports
them as warnings and renders the rest.
"""
from __future__ import annotations

import sys
from pathlib import Path

import hydra
from omegaconf import DictConfig, OmegaConf

from freeflyer.report import dataset_problems, render_report
from freeflyer.results.dataset import DatasetError
from freeflyer.pipelines import CONF_DIR
from freeflyer.pipelines.app_schemas import register_app_schemas

register_app_schemas()


ON_ERROR = ("raise", "skip")


def check_settings(cfg: DictConfig) -> tuple[Path, Path, int]:
    """(results, out, gif_frames) or a one-line ValueError naming the key; nothing is written."""
    for key in ("results", "out"):
        if OmegaConf.is_missing(cfg, key) or cfg[key] is None:
            raise ValueError(f"{key}: required (freeflyer report results=DIR out=OUTDIR)")
    results, out = Path(str(cfg.results)).expanduser(), Path(str(cfg.out)).expanduser()
    if not results.is_dir():
        raise ValueError(f"results={results}: not a results directory")
    blocker = next((p for p in [out, *out.parents] if p.exists()), None)
    if blocker is not None and not blocker.is_dir():
        raise ValueError(f"out={out}: {blocker} is a file; give a folder for the report")
    frames = cfg.gif_frames
    if isinstance(frames, bool) or not isinstance(frames, int) or frames < 2:
        raise ValueError(f"gif_frames: an integer >= 2 (got {frames!r})")
    if cfg.get("on_error", "raise") not in ON_ERROR:
        raise ValueError(f"on_error: one of {', '.join(ON_ERROR)} (got {cfg.get('on_error')!r})")
    return results, out, frames


def check_config(cfg: DictConfig, *, choices=None, sweeping: bool = False) -> None:
    """The command's checks before Hydra runs (:func:`freeflyer.cli.check_command`)."""
    check_settings(cfg)


def _stamp(out: Path, results: Path, generated: str = "") -> None:
    """``out/STAMP``: the commit and the command line (with its overrides) of this report."""
    from hydra.core.hydra_config import HydraConfig

    from freeflyer.report.stamp import stamp_report

    stamp_report(out, results, " ".join(["freeflyer", "report", *HydraConfig.get().overrides.task]), generated)


@hydra.main(version_base="1.3", config_path=CONF_DIR, config_name="report")
def main(cfg: DictConfig) -> None:
    from freeflyer.cli import one_line_errors

    with one_line_errors():  # an unwritable folder, a full disk, a bad file: one line and its exit status
        _main(cfg)


def _main(cfg: DictConfig) -> None:
    try:
        results, out, frames = check_settings(cfg)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(2)
    try:
        problems = dataset_problems(results)
    except DatasetError as exc:   # not a results folder of this layout (e.g. the old one): what it is
        problems = [str(exc)]
    # skip: the damaged runs are left out with a warning; a folder with no run record at all is
    # still an error (there is nothing to report)
    skip = cfg.get("on_error", "raise") == "skip" and any(True for _ in results.glob("runs/*/*/*/*.parquet"))
    for line in problems:
        print(f"{'warning' if skip else 'error'}: {line}", file=sys.stderr)
    if problems and not skip:
        sys.exit(2)
    res = render_report(results, out, gif_frames=frames)
    _stamp(out, results, res.generated)
    held = sum(1 for c in res.claims if c["holds"])
    judged = sum(1 for c in res.claims if c["holds"] is not None)
    print(f"report: {res.index} ({len(res.figures)} figures, {len(res.missing)} not in this dataset; "
          f"{held}/{judged} judged claims hold)")


if __name__ == "__main__":  # python -m pipelines.report: the same checks as `freeflyer report`
    from freeflyer.cli import main as cli_main

    cli_main(["report", *sys.argv[1:]])
