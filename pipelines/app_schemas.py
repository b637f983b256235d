"""Structured-config schemas of the ``paper``, ``fmu`` and ``report`` apps (Hydra ConfigStore).

With a schema, Hydra refuses a misspelt key (``fmu.verison=3``), a key added with ``+`` that the
app does not read, and a value of the wrong type, before the app runs; the ranges are checked by
each app's ``check_config``. (The ``run`` pipeline's schema is :mod:`freeflyer.pipelines.schema`.)
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Optional

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING


@dataclass
class FmuSettings:
    version: Any = 2               # 2 / 3 (also "2.0", "3.0"): checked by fmu.builder.parse_version
    out: Optional[str] = None      # the .fmu to write; a path is text (fmu.out=2 is the file "2")
    rtol: float = 1e-10
    atol: float = 1e-12
    cc: Optional[str] = None       # a command is text (fmu.cc=false is the command "false")


@dataclass
class FmuAppConf:
    robot: Any = MISSING
    fmu: FmuSettings = field(default_factory=FmuSettings)


@dataclass
class PaperConf:
    out_dir: str = "reports/paper"
    runs_dir: str = "reports/paper/runs"
    workers: Optional[int] = None
    study: str = "uncertainty_study"
    study_seeds: int = 10
    fig7_seeds: int = 20
    claim_seeds: int = 10
    table1_arms: list[int] = field(default_factory=lambda: [1, 2, 3, 4, 5])
    table1_spatial_arms: list[int] = field(default_factory=lambda: [1, 2, 3])
    robots: list[str] = field(default_factory=list)
    seed: int = 0
    runs: list[Any] = field(default_factory=list)


@dataclass
class ReportConf:
    results: Optional[str] = MISSING
    out: Optional[str] = MISSING
    gif_frames: int = 48
    on_error: str = "raise"        # raise | skip (damaged runs), checked by the report app


def register_app_schemas() -> None:
    cs = ConfigStore.instance()
    cs.store(name="fmu_schema", node=FmuAppConf)
    cs.store(name="paper_schema", node=PaperConf)
    cs.store(name="report_schema", node=ReportConf)
