"""``freeflyer <run|paper|report|fmu> [hydra overrides]``: one command for the Hydra apps.

Everything after the sub-command goes to that Hydra app as if it were its own program:
overrides, ``--help``, ``--cfg job``, ``-m`` and Hydra's shell completion. Completion
(``eval "$(freeflyer run -sc install=bash)"``) registers the ``freeflyer`` command; the shell
then calls ``freeflyer -sc query=bash`` with the line typed so far in ``COMP_LINE``, which
names the sub-command: we complete the sub-command itself, or strip it from the line and let
that app's Hydra answer (Hydra's parser expects ``<program> <overrides>``).
"""
from __future__ import annotations

import importlib
import os
import sys

SUBCOMMANDS = {"run": "one maneuver or a sweep (-m)", "paper": "the main job: both papers and the report",
               "report": "the report of a results folder", "fmu": "the plant as an FMU"}
_COMPLETION_FLAGS = ("-sc", "--shell-completion")
# Global flags, before the sub-command, turned into Hydra overrides of the job's and Hydra's own
# logging (every sub-command logs through Python logging; the result line stays on stdout).
VERBOSITY_OVERRIDES = {
    "quiet": ["hydra.job_logging.root.level=WARNING", "hydra.hydra_logging.root.level=WARNING"],
    "verbose": ["hydra.verbose=freeflyer", "hydra.hydra_logging.root.level=INFO"],
}
_VERBOSITY_FLAGS = {"-q": "quiet", "--quiet": "quiet", "-v": "verbose", "--verbose": "verbose"}


def _usage() -> str:
    lines = [f"  {name:7s} {what}" for name, what in SUBCOMMANDS.items()]
    return ("usage: freeflyer <command> [overrides] (--help after a command: its options; "
            "eval \"$(freeflyer run -sc install=bash)\": tab completion)\n"
            "       freeflyer -q|-v <command> ...: warnings and results only | debug messages too; "
            "freeflyer --version\n" + "\n".join(lines))


def _completion_target(argv: list[str]) -> str | None:
    """The sub-command a bare ``freeflyer -sc ...`` (the shell's completion call) is about.

    None when the word being completed is the sub-command itself (the candidates are then
    printed here). For ``query``, ``COMP_LINE`` is rewritten without the sub-command."""
    if not any(a.startswith("install") or a.startswith("uninstall") for a in argv):
        line = os.environ.get("COMP_LINE", "")
        words = line.split()
        typing_command = len(words) < 2 or (len(words) == 2 and not line[-1:].isspace())
        if typing_command:
            prefix = words[1] if len(words) == 2 else ""
            print("\n".join(name for name in SUBCOMMANDS if name.startswith(prefix)))
            return None
        if words[1] not in SUBCOMMANDS:
            return None  # nothing to offer after an unknown command
        # Hydra reads only the words and whether the line ends in a space (a new word)
        os.environ["COMP_LINE"] = " ".join([words[0], *words[2:]]) + (" " if line[-1:].isspace() else "")
        return words[1]
    return "run"  # any app installs the same script: it registers the `freeflyer` command


def app_argv_problem(command: str, args: list[str]) -> str | None:
    """A one-line problem with the overrides given to ``command``, checked before Hydra runs."""
    from freeflyer.pipelines import CONF_DIR
    from freeflyer.pipelines.overrides import override_problem
    from freeflyer.pipelines.robots import config_dirs

    if any(a in ("-h", "--help", "--hydra-help", "-c", "--cfg", "--info", "-i") or a.startswith("--info")
           for a in args):
        return None  # a question about the config, not a run
    return override_problem(args, config_dirs(args, CONF_DIR))


def _config_dir_first(argv: list[str]) -> list[str]:
    """``--config-dir DIR`` (``-cd DIR``, ``--config-dir=DIR``) moved before the overrides: Hydra's
    argument parser takes it only there (after an override it is "unrecognized")."""
    front, rest, i = [], [], 0
    while i < len(argv):
        if argv[i] in ("--config-dir", "-cd") and i + 1 < len(argv):
            front += argv[i:i + 2]
            i += 2
            continue
        (front if argv[i].startswith("--config-dir=") else rest).append(argv[i])
        i += 1
    return front + rest


def main(argv: list[str] | None = None) -> None:
    """Console entry point ``freeflyer``."""
    argv = list(sys.argv[1:] if argv is None else argv)
    program = sys.argv[0]
    verbosity = None
    while argv and argv[0] in _VERBOSITY_FLAGS:
        verbosity = _VERBOSITY_FLAGS[argv.pop(0)]  # the last one given wins
    if argv and argv[0] in _COMPLETION_FLAGS:
        command = _completion_target(argv[1:])
        if command is None:
            return
    elif argv and argv[0] in SUBCOMMANDS:
        command = argv.pop(0)
    elif argv and argv[0] in ("-V", "--version"):
        from freeflyer._version import version_line

        print(version_line())
        return
    else:
        asked = bool(argv) and argv[0] in ("-h", "--help")
        if asked or not argv:
            print(_usage(), file=sys.stdout if asked else sys.stderr)
        else:
            print(f"error: unknown command {argv[0]!r} (have {', '.join(SUBCOMMANDS)}; freeflyer --help)",
                  file=sys.stderr)
        sys.exit(0 if asked else 2)
    if not any(a in _COMPLETION_FLAGS for a in argv):
        from freeflyer.pipelines.robots import absolute_robot_args

        argv = absolute_robot_args(_config_dir_first(argv))   # robot=<file>: absolute, ~ expanded
        problem = app_argv_problem(command, argv)
        if problem:
            print(f"error: {problem}", file=sys.stderr)
            sys.exit(2)
        # argparse's usage lines then read "freeflyer run ..."; completion keeps the program
        # itself (Hydra names the command to register after basename(argv[0])).
        program = f"{os.path.basename(program)} {command}"
    if verbosity and not any(a in _COMPLETION_FLAGS for a in argv):
        argv += VERBOSITY_OVERRIDES[verbosity]
    sys.argv = [program, *argv]
    importlib.import_module(f"freeflyer.pipelines.{command}").main()


if __name__ == "__main__":
    main()
