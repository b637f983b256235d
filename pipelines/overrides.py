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


def _group_choices(conf_dirs: list[Path], group: str) -> dict[Path, list[str]] | None:
    """folder -> options of ``group`` in each config folder that has it (None: no folder has it)."""
    found = {}
    for conf_dir in conf_dirs:
        folder = conf_dir / group
        if folder.is_dir():
            found[conf_dir] = sorted(p.stem for p in folder.glob("*.yaml"))
    return found or None


def _listing(found: dict[Path, list[str]], group: str, package_conf: Path) -> str:
    """``conf/robot has a, b; /home/me/myconf/robot has mine``: every folder's options."""
    parts = []
    for folder, names in found.items():
        where = f"conf/{group}" if folder == package_conf else str(folder / group)
        parts.append(f"{where} has {', '.join(names) if names else 'nothing'}")
    return "; ".join(parts)


def _robot_file_problem(value: str) -> str | None:
    """The one-line problem with ``robot=<file>`` (each file of a list), else None."""
    from freeflyer.model.robot import parse_robot_file
    from freeflyer.pipelines.robots import is_robot_path

    for name in value.split(","):
        if not is_robot_path(name):
            continue
        try:
            parse_robot_file(name)
        except ValueError as exc:
            return str(exc)
    return None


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


def override_problem(args: list[str], conf_dirs: str | Path | list) -> str | None:
    """The one-line problem with ``args`` (Hydra command-line overrides), else None.

    Checked: ``group=choice`` (and sweeps ``group=a,b``) for every config group folder in
    ``conf_dirs`` (the package's ``conf/`` first, then the user's config folders,
    :func:`freeflyer.pipelines.robots.config_dirs`: robot, controller, scenario, ...): the choice
    must name a YAML file in one of them, and ``null`` is refused; ``robot=<file>`` must be a robot
    file that reads and validates (YAML or URDF); ``hydra.run.dir`` / ``hydra.sweep.dir`` must
    not lie under a file. In a sweep (``-m``) unknown choices and bad robot files are left to the
    sweeper, which records each job it cannot compose or run as ``failed`` (with its overrides and
    the message) and runs the rest (README, Sweeps). Anything else is left to Hydra and the app."""
    from freeflyer.pipelines.robots import ROBOT_GROUP, is_robot_path

    dirs = [Path(d) for d in ([conf_dirs] if isinstance(conf_dirs, (str, Path)) else conf_dirs)]
    package_conf = dirs[0]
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
        found = _group_choices(dirs, key)
        if found is None:
            continue
        if value.strip().lower() in ("null", "none", "~", ""):
            return f"{key}: a {key} is required, got {value or 'nothing'!r} ({_listing(found, key, package_conf)})"
        if key == ROBOT_GROUP and any(is_robot_path(v) for v in value.split(",")):
            problem = None if sweeping else _robot_file_problem(value)
            if problem:
                return problem
            value = ",".join(v for v in value.split(",") if not is_robot_path(v))
            if not value:
                continue
        if not _PLAIN_CHOICE.match(value):
            continue
        for name in value.split(","):
            if sweeping:
                break
            home = next((d for d, names in found.items() if name in names), None)
            if home is None:
                more = " or a robot file (.yaml, .urdf) by its path" if key == ROBOT_GROUP else ""
                return (f"{key}: unknown {key} {name!r} ({_listing(found, key, package_conf)}); "
                        f"pick one{more}, or add {key}/{name}.yaml to a config folder (--config-dir, "
                        f"hydra.searchpath or FREEFLYER_CONFIG_PATH)")
            if _is_empty(home / key / f"{name}.yaml"):
                where = f"conf/{key}" if home == package_conf else str(home / key)
                return f"{key}={name}: {where}/{name}.yaml is empty (a {key} config is a mapping of its keys)"
    return None
