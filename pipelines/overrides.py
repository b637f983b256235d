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


def _group_choices(conf_dir: Path, group: str) -> list[str] | None:
    folder = conf_dir / group
    if not folder.is_dir():
        return None
    return sorted(p.stem for p in folder.glob("*.yaml"))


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
    ``conf_dir`` (robot, controller, scenario, ...): the choice must name a YAML file there, and
    ``null`` is refused; ``hydra.run.dir`` / ``hydra.sweep.dir`` must not lie under a file.
    Anything else is left to Hydra and the app."""
    conf_dir = Path(conf_dir)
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
        options = _group_choices(conf_dir, key)
        if options is None:
            continue
        if value.strip().lower() in ("null", "none", "~", ""):
            return f"{key}: a {key} is required, got {value or 'nothing'!r} (conf/{key} has {', '.join(options)})"
        if not _PLAIN_CHOICE.match(value):
            continue
        for name in value.split(","):
            if name not in options:
                return (f"{key}: unknown {key} {name!r} (conf/{key} has {', '.join(options)}); "
                        f"pick one or add conf/{key}/{name}.yaml")
            if _is_empty(conf_dir / key / f"{name}.yaml"):
                return f"{key}={name}: conf/{key}/{name}.yaml is empty (a {key} config is a mapping of its keys)"
    return None
