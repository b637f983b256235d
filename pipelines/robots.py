"""Robots from anywhere on the command line: ``robot=<name>`` from any config folder of the search
path, or ``robot=<file>`` (a robot YAML or a URDF).

Why a config source and not a generated config folder: Hydra composes ``robot=<choice>`` by asking
each config source of its search path for ``robot/<choice>``. The ``robotfile://`` source
(``hydra_plugins/freeflyer_config``) answers for a choice that is a robot file's path by reading
the file (:func:`freeflyer.model.robot.robot_file_mapping`: YAML as written, URDF converted), so
the composed ``robot`` node is the robot's content -- what the run id hashes -- and nothing is
written anywhere. The command line is rewritten first (:func:`absolute_robot_args`): a relative
path becomes absolute (relative to the folder the command was typed in, whatever folder a worker
or a cluster job later runs in) and ``~`` is expanded.

The config folders (:func:`config_dirs`), in Hydra's order: the package's ``conf/``,
``FREEFLYER_CONFIG_PATH`` (folders separated by ``:``; what works with the installed wheel without
typing it every time), ``--config-dir``/``-cd`` and ``hydra.searchpath=[...]``. A name the package
has is the package's (Hydra takes the first folder that has it).
"""
from __future__ import annotations

import os
import re
from pathlib import Path

__all__ = ["ROBOT_GROUP", "CONFIG_PATH_ENV", "is_robot_path", "absolute_robot_args", "config_dirs",
           "env_config_dirs", "robot_source"]

ROBOT_GROUP = "robot"
CONFIG_PATH_ENV = "FREEFLYER_CONFIG_PATH"
_ROBOT_KEYS = (ROBOT_GROUP, "+" + ROBOT_GROUP, "++" + ROBOT_GROUP)
_SWEEP_FUNCTION = re.compile(r"^\w+\(")     # choice(...), range(...), glob(...): left to Hydra


def _suffixes() -> tuple[str, ...]:
    from freeflyer.model.robot import ROBOT_FILE_READERS

    return tuple(ROBOT_FILE_READERS)


def is_robot_path(value: str) -> bool:
    """A robot choice that names a file: it has a folder separator, starts with ``~`` or ``.``,
    ends like a robot file (``.yaml``, ``.yml``, ``.urdf``) or is a file of the current folder.
    Anything else is a config name."""
    value = value.strip()
    return bool(value) and ("/" in value or value.startswith(("~", ".")) or value.lower().endswith(_suffixes())
                            or ("." in value and Path(value).is_file()))


def _absolute(value: str, cwd: Path) -> str:
    path = Path(value.strip()).expanduser()
    return str(path if path.is_absolute() else (cwd / path))


def absolute_robot_args(args: list[str], cwd: str | Path | None = None) -> list[str]:
    """``args`` with every robot-file choice of ``robot=...`` (also in a sweep list ``robot=a,b``)
    made absolute and ``~``-expanded; everything else unchanged."""
    cwd = Path.cwd() if cwd is None else Path(cwd)
    out = []
    for arg in args:
        key, sep, value = arg.partition("=")
        if sep and key in _ROBOT_KEYS and not _SWEEP_FUNCTION.match(value) and not value.startswith(("'", '"', "[")):
            value = ",".join(_absolute(v, cwd) if is_robot_path(v) else v for v in value.split(","))
            arg = f"{key}={value}"
        out.append(arg)
    return out


def env_config_dirs() -> list[Path]:
    """The folders of ``FREEFLYER_CONFIG_PATH`` (``:``-separated; empty entries ignored)."""
    text = os.environ.get(CONFIG_PATH_ENV, "")
    return [Path(p).expanduser().absolute() for p in text.split(os.pathsep) if p.strip()]


def _searchpath_entries(value: str) -> list[str]:
    """The entries of a ``hydra.searchpath=[a,b]`` override value (quotes stripped)."""
    value = value.strip()
    if value.startswith("[") and value.endswith("]"):
        value = value[1:-1]
    return [v.strip().strip("'\"") for v in value.split(",") if v.strip()]


def _folder(entry: str) -> Path | None:
    """A search-path entry as a folder: ``file://``/plain paths as given, ``pkg://`` resolved."""
    if entry.startswith("pkg://"):
        import importlib.util

        module = entry[len("pkg://"):].replace("/", ".")
        try:
            spec = importlib.util.find_spec(module)
        except (ImportError, ValueError):
            return None
        locations = list(spec.submodule_search_locations or []) if spec else []
        return Path(locations[0]) if locations else None
    if entry.startswith("file://"):
        entry = entry[len("file://"):]
    elif "://" in entry:
        return None
    return Path(entry).expanduser().absolute()


def config_dirs(args: list[str], package_conf: str | Path) -> list[Path]:
    """The config folders a command line composes from, in Hydra's search order: the package's,
    ``FREEFLYER_CONFIG_PATH``, ``--config-dir``, ``hydra.searchpath``."""
    dirs = [Path(package_conf), *env_config_dirs()]
    for i, arg in enumerate(args):
        if arg in ("--config-dir", "-cd") and i + 1 < len(args):
            dirs.append(Path(args[i + 1]).expanduser().absolute())
        elif arg.startswith("--config-dir="):
            dirs.append(Path(arg.split("=", 1)[1]).expanduser().absolute())
    for arg in args:
        key, sep, value = arg.partition("=")
        if sep and key.lstrip("+") == "hydra.searchpath":
            dirs.extend(d for d in map(_folder, _searchpath_entries(value)) if d is not None)
    unique = []
    for d in dirs:
        if d not in unique:
            unique.append(d)
    return unique


def robot_source(choice: str | None, config_sources) -> str | None:
    """Where a composed run's robot came from, for the run record's ``robot_source``: the file for
    ``robot=<file>``, else the first config folder's ``robot/<name>.yaml`` (the package's as
    ``conf/robot/<name>.yaml``). ``config_sources``: Hydra's ``hydra.runtime.config_sources``."""
    if not choice:
        return None
    if is_robot_path(choice):
        return str(Path(choice).expanduser().absolute())
    from freeflyer.pipelines import CONF_DIR

    for src in config_sources or ():
        folder = _folder(f"{src['schema']}://{src['path']}") if src.get("schema") in ("file", "pkg") else None
        if folder is None or not (folder / ROBOT_GROUP / f"{choice}.yaml").is_file():
            continue
        if folder.resolve() == Path(CONF_DIR).resolve():
            return f"conf/{ROBOT_GROUP}/{choice}.yaml"
        return str(folder / ROBOT_GROUP / f"{choice}.yaml")
    return choice
