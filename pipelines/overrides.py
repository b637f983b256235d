"""One-line checks of a command line's overrides, before Hydra composes anything.

Hydra reports an unknown config-group option in a multi-line block ("Could not find ...",
the search path, ...), a ``null`` group choice as a traceback and an output directory under a
file as an OSError traceback from deep inside a launcher.  These checks give the one line
instead and run before Hydra creates any output directory, so a refused command writes nothing.
"""
from __future__ import annotations

import re
from pathlib import Path

__all__ = ["override_problem"]

_OUTPUT_DIR_KEYS = ("hydra.run.dir", "hydra.sweep.dir")
_PLAIN_CHOICE = re.compile(r"^[\w.\-]+(,[\w.\-]+)*$")  # a choice or a sweep list, no function / glob


def _group_choices(conf_dirs: list[Path], group: str) -> dict[str, Path] | None:
    """choice -> its YAML file, over the package's config folder and the user's search path
    (the first folder holding a choice wins, as in Hydra); None when no folder has the group."""
    folders = [d / group for d in conf_dirs if (d / group).is_dir()]
    if not folders:
        return None
    out: dict[str, Path] = {}
    for folder in folders:
        for f in sorted(folder.glob("*.yaml")):
            out.setdefault(f.stem, f)
    return dict(sorted(out.items()))


def _search_dirs(args: list[str]) -> list[Path]:
    """Config folders the command line adds: ``hydra.searchpath=[file://DIR,...]`` and
    ``--config-dir DIR`` / ``-cd DIR`` (``pkg://`` entries are left to Hydra)."""
    dirs = []
    for i, arg in enumerate(args):
        if arg.lstrip("+").startswith("hydra.searchpath="):
            for item in arg.split("=", 1)[1].strip("[]").split(","):
                item = item.strip().strip("'\"")
                if item.startswith("file://"):
                    dirs.append(Path(item[len("file://"):]).expanduser())
        elif arg in ("--config-dir", "-cd") and i + 1 < len(args):
            dirs.append(Path(args[i + 1]).expanduser())
        elif arg.startswith("--config-dir="):
            dirs.append(Path(arg.split("=", 1)[1]).expanduser())
    return dirs


def _is_empty(path: Path) -> bool:
    """A YAML file with nothing in it (Hydra would compose it to an empty node and the app
    fail on its first key); invalid YAML is left to Hydra's own one-line report."""
    import yaml

    try:
        return yaml.safe_load(path.read_text()) in (None, {})
    except (OSError, yaml.YAMLError):
        return False


def _file_ancestor(path: Path) -> Path | None:
    """The first existing ancestor (or the path itself) that is not a directory."""
    for p in [path, *path.parents]:
        if p.exists():
            return None if p.is_dir() else p
    return None


def override_problem(args: list[str], conf_dir: str | Path) -> str | None:
    """The one-line problem with ``args`` (Hydra command-line overrides), else None.

    Checked: ``group=choice`` (and sweeps ``group=a,b``) for every config group folder in
    ``conf_dir`` (robot, controller, scenario, ...) and in the folders of ``hydra.searchpath=[file://DIR]``
    / ``--config-dir``: the choice must name a YAML file in one of them, and
    ``null`` is refused; ``hydra.run.dir`` / ``hydra.sweep.dir`` must not lie under a file.
    In a sweep (``-m``) unknown choices are left to the sweeper, which records each job it cannot
    compose as ``failed`` (with its overrides and the message) and runs the rest (README, Sweeps).
    Anything else is left to Hydra and the app."""
    conf_dirs = [*_search_dirs(args), Path(conf_dir)]   # the user's first: they may shadow a package choice
    sweeping = any(a in ("-m", "--multirun") for a in args)
    for arg in args:
        if arg.startswith("-") or "=" not in arg:
            continue
        key, value = arg.split("=", 1)
        key = key.lstrip("+~")
        if key in _OUTPUT_DIR_KEYS:
            blocker = _file_ancestor(Path(value).expanduser())
            if blocker is not None:
                return f"{key}={value}: {blocker} is a file, not a folder; give a folder path"
            continue
        if key.startswith("hydra") or "@" in key or "." in key:
            continue
        options = _group_choices(conf_dirs, key)
        if options is None:
            continue
        if value.strip().lower() in ("null", "none", "~", ""):
            return f"{key}: a {key} is required, got {value or 'nothing'!r} (conf/{key} has {', '.join(options)})"
        if not _PLAIN_CHOICE.match(value):
            continue
        for name in value.split(","):
            if sweeping:
                break
            if name not in options:
                return (f"{key}: unknown {key} {name!r} (conf/{key} has {', '.join(options)}); "
                        f"pick one or add conf/{key}/{name}.yaml (or {key}/{name}.yaml in a folder of "
                        f"hydra.searchpath=[file://DIR])")
            if _is_empty(options[name]):
                where = (f"conf/{key}/{name}.yaml" if options[name].parent.parent == Path(conf_dir)
                         else str(options[name]))
                return f"{key}={name}: {where} is empty (a {key} config is a mapping of its keys)"
    return None
