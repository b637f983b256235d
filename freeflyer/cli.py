"""``freeflyer <run|paper|report|fmu> [hydra overrides]``: one command for the Hydra apps."""
from __future__ import annotations

import importlib
import sys

SUBCOMMANDS = {"run": "one maneuver or a sweep (-m)", "paper": "the main job: both papers and the report",
               "report": "the report of a results folder", "fmu": "the plant as an FMU"}


def main(argv: list[str] | None = None) -> None:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help") or argv[0] not in SUBCOMMANDS:
        lines = [f"  {name:7s} {what}" for name, what in SUBCOMMANDS.items()]
        print("usage: freeflyer <command> [overrides] (--help after a command: its options)\n" + "\n".join(lines),
              file=sys.stderr if argv and argv[0] not in ("-h", "--help") else sys.stdout)
        sys.exit(0 if argv and argv[0] in ("-h", "--help") else 2)
    command = argv.pop(0)
    sys.argv = [f"freeflyer {command}", *argv]
    importlib.import_module(f"freeflyer.pipelines.{command}").main()
