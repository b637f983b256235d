"""``freeflyer <run|paper|report|fmu> [hydra overrides]``: one command for the Hydra apps.

Everything after the sub-command goes to that Hydra app as if it were its own program:
overrides, ``--help``, ``--cfg job``, ``-m`` and Hydra's shell completion. Completion
(``eval "$(freeflyer run -sc install=bash)"``) registers the ``freeflyer`` command; the shell
then calls ``freeflyer -sc query=bash`` with the line typed so far in ``COMP_LINE``, which
names the sub-command: we complete the sub-command itself, or strip it from the line and let
that app's Hydra answer (Hydra's parser expects ``<program> <overrides>``), keeping only the
candidates that sub-command accepts.

One error path: before the app runs, the command line is parsed and composed here and the
app's own checks run on the composed config (:func:`check_command`), so a bad input is refused
before any folder is created or any model compiled. Whatever goes wrong -- there or inside
the app -- ends as one line ``error: <key or file>: <what is allowed>`` with the exit status
of its class (:data:`EXIT_CODES`); ``-v`` (or ``HYDRA_FULL_ERROR=1``) shows the traceback.
"""
from __future__ import annotations

import contextlib
import errno
import importlib
import os
import re
import sys

SUBCOMMANDS = {"run": "one maneuver or a sweep (-m)", "paper": "the main job: both papers and the report",
               "report": "the report of a results folder", "fmu": "the plant as an FMU"}
_COMPLETION_FLAGS = ("-sc", "--shell-completion")
_QUESTION_FLAGS = ("-h", "--help", "--hydra-help", "-c", "--cfg", "--info", "-i", "-p", "--package", "--resolve")
_SWEEP_FLAGS = ("-m", "--multirun")
_VERBOSE_FLAGS = ("-v", "--verbose")
CHECK_FLAG = "--check"  # validate the command line (compose + every check), run nothing, write nothing

# Exit statuses of the command (README "Exit status").
EXIT_OK = 0
EXIT_NOT_OK = 1          # the run (or a run of the sweep) ended other than ok; the record says why
EXIT_INPUT = 2           # bad input: an override, a config value, a robot/study/FMU file; nothing written
EXIT_ENVIRONMENT = 3     # the machine: disk full, folder not writable, file too large, out of memory
EXIT_INTERNAL = 4        # a bug: an unexpected exception (-v prints its traceback)
EXIT_INTERRUPTED = 130   # Ctrl-C (128 + SIGINT, the shell's convention)
EXIT_CODES = {"ok": EXIT_OK, "not ok": EXIT_NOT_OK, "input": EXIT_INPUT, "environment": EXIT_ENVIRONMENT,
              "internal": EXIT_INTERNAL, "interrupted": EXIT_INTERRUPTED}

# errno values that are the machine's fault, not the input's
_ENVIRONMENT_ERRNOS = {errno.ENOSPC, errno.EDQUOT, errno.EFBIG, errno.EROFS, errno.EACCES, errno.EPERM,
                       errno.ENOMEM, errno.EIO, errno.EMFILE, errno.ENFILE, errno.ENOTDIR, errno.EISDIR,
                       errno.EEXIST, errno.ENOENT, errno.EBUSY, errno.ETXTBSY}


class CommandError(ValueError):
    """A bad command line or config value: one line, exit status 2."""

# Global flags, before the sub-command, turned into Hydra overrides of the job's and Hydra's own
# logging (every sub-command logs through Python logging; the result line stays on stdout).
VERBOSITY_OVERRIDES = {
    "quiet": ["hydra.job_logging.root.level=WARNING", "hydra.hydra_logging.root.level=WARNING"],
    "verbose": ["hydra.verbose=freeflyer", "hydra.hydra_logging.root.level=INFO"],
}
_VERBOSITY_FLAGS = {"-q": "quiet", "--quiet": "quiet", "-v": "verbose", "--verbose": "verbose"}


def _usage() -> str:
    lines = [f"  {name:7s} {what}" for name, what in SUBCOMMANDS.items()]
    return ("usage: freeflyer <command> [--check] [overrides] (--help after a command: its options; --check: "
            "validate only, run nothing; eval \"$(freeflyer run -sc install=bash)\": tab completion)\n"
            "       freeflyer -q|-v <command> ...: warnings and results only | debug messages and tracebacks too; "
            "freeflyer --version\n" + "\n".join(lines))


# ------------------------------------------------------------------------------ completion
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


def command_groups(command: str) -> set[str]:
    """The config groups of ``command``: those of its config's defaults list (read from
    ``conf/<command>.yaml``, no composition), and for ``run`` the ``+experiment=`` style groups."""
    from pathlib import Path

    import yaml

    from freeflyer.pipelines import CONF_DIR

    defaults = (yaml.safe_load((Path(CONF_DIR) / f"{command}.yaml").read_text()) or {}).get("defaults") or []
    groups = {next(iter(d)) for d in defaults if isinstance(d, dict)}
    groups = {g.lstrip("/") for g in groups if not g.startswith("override") and not g.startswith("hydra")}
    if command == "run":
        groups |= {"experiment", "hparams_search"}
    return groups


def accepted_names(command: str) -> tuple[set[str], set[str]]:
    """(config groups, top-level keys) that ``command`` accepts on its command line: the
    groups of its defaults list (``robot``, ``controller``, ...; ``+experiment`` style groups
    for ``run``) and its config's keys. Tab completion offers only these."""
    cfg = _compose(command, [])
    return command_groups(command), {k for k in cfg if k != "hydra"}


def _accepted_candidate(word: str, groups: set[str], keys: set[str]) -> bool:
    name = word.lstrip("+~")
    if name.startswith("-") or name.startswith("hydra"):
        return True
    head = re.split(r"[.=/]", name, maxsplit=1)[0]
    return head in groups or head in keys


def _complete(command: str, argv: list[str]) -> None:
    """Hydra's completion for ``command``, filtered to what that sub-command accepts (Hydra
    offers every group folder of the shared config tree, e.g. ``controller=`` to ``fmu``)."""
    import contextlib
    import io

    buffer = io.StringIO()
    sys.argv = [os.path.basename(sys.argv[0] or "freeflyer"), *argv]
    with contextlib.redirect_stdout(buffer):
        try:
            importlib.import_module(f"freeflyer.pipelines.{command}").main()
        except SystemExit:
            pass
    out = buffer.getvalue()
    if not any(a.startswith("query") for a in argv):
        sys.stdout.write(out)  # install / uninstall: the shell script
        return
    groups, keys = accepted_names(command)
    words = [w for w in out.split() if _accepted_candidate(w, groups, keys)]
    sys.stdout.write(" ".join(words) + ("\n" if words else ""))


# ------------------------------------------------------------------------------ checks
def _compose(command: str, overrides: list[str]):
    from hydra import compose, initialize_config_dir

    from freeflyer.pipelines import CONF_DIR
    from freeflyer.pipelines.app_schemas import register_app_schemas
    from freeflyer.pipelines.schema import register

    register()
    register_app_schemas()
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        return compose(config_name=command, overrides=overrides, return_hydra_config=True)


def _node(cfg, key: str):
    """The OmegaConf node at dotted ``key`` (None when there is none)."""
    node = cfg
    for part in key.split("."):
        try:
            node = node._get_node(part)
        except Exception:  # noqa: BLE001 -- not a container, a list index ...: no typed node
            return None
        if node is None:
            return None
    return node


def _schema_fields(node) -> set[str] | None:
    """Field names of the dataclass behind a config node (None when it is a free mapping)."""
    import dataclasses

    from omegaconf import OmegaConf

    try:
        kind = OmegaConf.get_type(node)
    except Exception:  # noqa: BLE001
        return None
    if kind is None or not dataclasses.is_dataclass(kind):
        return None
    return {f.name for f in dataclasses.fields(kind)}


def _nearest(word: str, options) -> str:
    import difflib

    near = difflib.get_close_matches(word, sorted(options), n=1, cutoff=0.6)
    return f"did you mean {near[0]!r}? " if near else ""


def _plain_overrides(command: str, parsed, sweeping: bool, groups: set[str]) -> list[str]:
    """The overrides to compose for the checks: a sweep's swept values replaced by their first
    (a swept group choice is left to the sweeper, which records a choice it cannot compose)."""
    out = []
    for ov in parsed:
        if ov.is_sweep_override():
            if not sweeping or ov.key_or_group in groups or ov.key_or_group.startswith("hydra"):
                continue
            try:
                first = next(iter(ov.sweep_string_iterator()))
            except Exception:  # noqa: BLE001 -- interval() and other non-enumerable sweeps (Optuna)
                continue
            prefix = ov.get_key_element()
            out.append(f"{prefix}={first}")
        else:
            out.append(ov.input_line)
    return out


def _typed_overrides(args: list[str], parsed, cfg) -> list[str]:
    """``args`` with string settings taken as written: Hydra reads ``fmu.cc=false`` as a boolean
    and ``fmu.out=2`` as a number, which OmegaConf then stores as ``'False'`` / ``'2'``; a path or
    compiler is the text typed, so such a value is passed quoted. A boolean given to a number
    setting (``fmu.rtol=true``, stored as 1.0) is refused."""
    from omegaconf.nodes import BooleanNode, FloatNode, IntegerNode, StringNode

    rewrites = {}
    for ov in parsed:
        if ov.is_sweep_override() or ov.is_delete() or ov.key_or_group.startswith("hydra"):
            continue
        value = ov.value()
        node = _node(cfg, ov.key_or_group)
        if isinstance(node, StringNode) and isinstance(value, (bool, int, float)):
            text = ov.input_line.split("=", 1)[1]
            rewrites[ov.input_line] = f"{ov.get_key_element()}='{text}'"
        elif isinstance(node, (FloatNode, IntegerNode)) and isinstance(value, bool):
            what = "an integer" if isinstance(node, IntegerNode) else "a number"
            raise CommandError(f"{ov.key_or_group}: must be {what} (got {str(value).lower()})")
        elif isinstance(node, BooleanNode) and not isinstance(value, bool) and value is not None:
            raise CommandError(f"{ov.key_or_group}: must be true or false (got {value!r})")
    return [rewrites.get(a, a) for a in args]


def _check_appended_keys(parsed, cfg, groups: set[str]) -> None:
    """``+key=value`` adds a key Hydra's struct mode would refuse without the ``+``: refused
    here when the mapping it lands in has a schema without that field (``+sim.foo=1``)."""
    for ov in parsed:
        if ov.key_or_group.startswith("hydra") or not ov.input_line.lstrip().startswith("+"):
            continue
        key = ov.key_or_group
        if "/" in key or "@" in key or key in groups:
            continue  # +group=choice: a config group appended to the defaults list
        parent_key, _, leaf = key.rpartition(".")
        parent = cfg if not parent_key else _node(cfg, parent_key)
        fields = _schema_fields(parent) if parent is not None else None
        if fields is not None and leaf not in fields:
            where = parent_key or "the config"
            raise CommandError(f"{key}: unknown key ({_nearest(leaf, fields)}{where} has: {', '.join(sorted(fields))})")


def _compose_for(command: str, overrides: list[str], groups: set[str]):
    """:func:`_compose`, a group the sub-command does not have named with the ones it has."""
    from hydra.errors import ConfigCompositionException

    try:
        return _compose(command, overrides)
    except ConfigCompositionException as exc:
        m = re.match(r"Could not override '([^']+)'\. No match in the defaults list", str(exc))
        if not m:
            raise
        have = ", ".join(f"{g}=..." for g in sorted(groups)) or "no config groups"
        raise CommandError(f"{m[1]}: 'freeflyer {command}' has no {m[1]} (it takes {have} and its keys; "
                           f"freeflyer {command} --help)") from None


def _is_free_mapping(node) -> bool:
    """Whether ``node`` is a mapping without a schema (``Dict[str, Any]``, e.g. Submitit's
    ``additional_parameters``): any key is allowed in it."""
    from omegaconf import DictConfig

    return isinstance(node, DictConfig) and _schema_fields(node) is None


def _compose_open(command: str, args: list[str], parsed, sweeping: bool, groups: set[str]):
    """:func:`_compose_for` of the checks' overrides, returning ``(cfg, args, parsed)``. A plain
    override that sets a free mapping (``hydra.launcher.additional_parameters={constraint: cpu}``)
    or a new key in one (``hydra.launcher.additional_parameters.exclusive=true``) is made ``++``
    (in the returned ``args`` too, which Hydra then gets): Hydra's struct mode refuses both as
    "Could not override", although such a mapping takes any key. Any other error is raised."""
    from hydra.core.override_parser.overrides_parser import OverridesParser
    from hydra.errors import ConfigCompositionException

    while True:
        plain = _plain_overrides(command, parsed, sweeping, groups)
        try:
            return _compose_for(command, plain + _searchpath_of(args), groups), args, parsed
        except ConfigCompositionException as exc:
            m = re.match(r"Could not override '([^']+)'\.", str(exc))
            key = m[1] if m else None
            mine = [ov for ov in parsed if ov.key_or_group == key and not ov.input_line.lstrip().startswith("+")]
            if not mine:
                raise
            try:
                rest = [ov for ov in parsed if ov not in mine]
                cfg = _compose(command, _plain_overrides(command, rest, sweeping, groups) + _searchpath_of(args))
            except ConfigCompositionException:
                raise exc from None
            parent_key = key.rpartition(".")[0]
            target = _node(cfg, key)
            if not ((_is_free_mapping(target) and isinstance(mine[0].value(), dict))
                    or (target is None and parent_key and _is_free_mapping(_node(cfg, parent_key)))):
                raise exc from None
        lines = {ov.input_line for ov in mine}
        args = [f"++{a}" if a in lines else a for a in args]
        parsed = OverridesParser.create().parse_overrides(
            [f"++{ov.input_line}" if ov.input_line in lines else ov.input_line for ov in parsed])


def _open_mapping_args(command: str, args: list[str]) -> list[str]:
    """``args`` with :func:`_compose_open`'s ``++`` for free mappings; unchanged when they do not
    compose (Hydra then says why)."""
    from hydra.core.override_parser.overrides_parser import OverridesParser

    valued = ("-c", "--cfg", "-p", "--package", "--info", "-i")   # their value is not an override
    overrides = [a for i, a in enumerate(_without_config_dir(args)) if not a.startswith("-")
                 and not (i and _without_config_dir(args)[i - 1] in valued and "=" not in a)]
    try:
        parsed = OverridesParser.create().parse_overrides(overrides)
        return _compose_open(command, args, parsed, any(a in _SWEEP_FLAGS for a in args), command_groups(command))[1]
    except Exception:  # noqa: BLE001 -- left to Hydra's own error
        return args


def check_command(command: str, args: list[str]) -> list[str]:
    """Every check of ``freeflyer <command> <args>`` that needs no simulation: the override
    syntax, composition (unknown keys and groups, types), string settings, ``+`` keys, output
    folders and the app's own settings (``check_config`` of the app module: the robot file, the
    robot-scenario fit, every value's range, the objective). Raises a one-line exception (mapped
    by :func:`describe_exception`); returns ``args`` with string settings quoted as typed."""
    from hydra.core.override_parser.overrides_parser import OverridesParser
    from omegaconf import OmegaConf, open_dict

    from freeflyer.pipelines import CONF_DIR
    from freeflyer.pipelines.overrides import override_problem
    from freeflyer.pipelines.robots import config_dirs

    sweeping = any(a in _SWEEP_FLAGS for a in args)
    problem = override_problem(args, config_dirs(args, CONF_DIR))  # group choices (null, unknown, empty file), output folders
    if problem:
        raise CommandError(problem)
    overrides = [a for a in _without_config_dir(args) if not a.startswith("-")]
    parsed = OverridesParser.create().parse_overrides(overrides)
    if not sweeping:
        swept = next((ov for ov in parsed if ov.is_sweep_override()), None)
        if swept is not None:
            raise CommandError(f"{swept.key_or_group}: {swept.input_line.split('=', 1)[1]} is a sweep of several "
                               f"values; add -m (--multirun) to run each, or give one value")
    groups = command_groups(command)
    cfg, args, parsed = _compose_open(command, args, parsed, sweeping, groups)
    overrides = [a for a in _without_config_dir(args) if not a.startswith("-")]
    typed = _typed_overrides(overrides, parsed, cfg)
    if typed != overrides:
        args = [{o: t for o, t in zip(overrides, typed)}.get(a, a) for a in args]
        parsed = OverridesParser.create().parse_overrides(typed)
        plain = _plain_overrides(command, parsed, sweeping, groups)
        cfg = _compose_for(command, plain + _searchpath_of(args), groups)
    _check_appended_keys(parsed, cfg, groups)
    choices = OmegaConf.to_container(cfg.hydra.runtime.choices)
    with open_dict(cfg):
        del cfg["hydra"]
    app = importlib.import_module(f"freeflyer.pipelines.{command}")
    check = getattr(app, "check_config", None)
    if check is not None:
        check(cfg, choices=choices, sweeping=sweeping)
    return args


def _without_config_dir(argv: list[str]) -> list[str]:
    """``argv`` without ``--config-dir DIR`` / ``-cd DIR`` / ``--config-dir=DIR`` (Hydra flags)."""
    out, i = [], 0
    while i < len(argv):
        if argv[i] in ("--config-dir", "-cd") and i + 1 < len(argv):
            i += 2
            continue
        if not argv[i].startswith("--config-dir="):
            out.append(argv[i])
        i += 1
    return out


def _searchpath_of(argv: list[str]) -> list[str]:
    """``--config-dir`` folders as the ``hydra.searchpath`` override the checks compose with (the
    app gets the flag itself); none when the command line sets hydra.searchpath already."""
    if any(a.lstrip("+").startswith("hydra.searchpath=") for a in argv):
        return []
    dirs, i = [], 0
    while i < len(argv):
        if argv[i] in ("--config-dir", "-cd") and i + 1 < len(argv):
            dirs.append(argv[i + 1])
            i += 1
        elif argv[i].startswith("--config-dir="):
            dirs.append(argv[i].split("=", 1)[1])
        i += 1
    from pathlib import Path

    return [f"hydra.searchpath=[{','.join('file://' + str(Path(d).expanduser().absolute()) for d in dirs)}]"] if dirs else []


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


# ------------------------------------------------------------------------------ errors
def _omegaconf_line(exc) -> str | None:
    """One line for an OmegaConf error (an unknown key, a wrong type), naming its key."""
    from omegaconf.errors import ConfigAttributeError, ConfigKeyError, ValidationError

    key = getattr(exc, "full_key", None) or ""
    msg = str(getattr(exc, "msg", None) or exc).splitlines()[0]
    if isinstance(exc, (ConfigAttributeError, ConfigKeyError)) and ("not in" in msg or "struct" in msg):
        fields = _schema_fields(exc.parent_node) if getattr(exc, "parent_node", None) is not None else None
        if not fields and getattr(exc, "parent_node", None) is not None:
            try:
                fields = {str(k) for k in exc.parent_node.keys()}
            except Exception:  # noqa: BLE001
                fields = None
        leaf = key.rpartition(".")[2]
        allowed = f"{_nearest(leaf, fields)}allowed: {', '.join(sorted(fields))}" if fields else "no such key"
        return f"{key}: unknown key ({allowed})"
    if isinstance(exc, ValidationError):
        m = re.match(r"Value '(.*)' of type '(\w+)' could not be converted to (\w+)", msg)
        if m:
            want = {"Float": "a number", "Integer": "an integer", "Boolean": "true or false"}.get(m[3], m[3])
            return f"{key}: must be {want} (got {m[1]!r})"
        m = re.match(r"Value '(.*)' is not a valid bool", msg)
        if m:
            return f"{key}: must be true or false (got {m[1]!r})"
        m = re.match(r"Invalid value assigned: (\w+) is not a ListConfig", msg)
        if m:
            got = {"int": "an integer", "float": "a number", "str": "a string", "bool": "a boolean"}.get(m[1], m[1])
            return f"{key}: must be a list, e.g. {key}=[1.0,2.0] (got {got})"
        m = re.match(r"Value (.*) \((\w+)\) is incompatible with type hint '(\w+)'", msg)
        if m:
            return f"{key}: entries must be {m[3]} (got {m[1]} of type {m[2]})"
        return f"{key}: {msg}"
    return f"{key}: {msg}" if key else None


def _hydra_line(exc) -> str:
    """One line for a Hydra composition / override error."""
    from omegaconf.errors import OmegaConfBaseException

    text = str(exc)
    first = text.splitlines()[0] if text else type(exc).__name__
    m = re.search(r"Could not find '([^']+)/([^'/]+)'", text)
    if m:
        group, name = m[1], m[2]
        options = re.findall(r"^\t(\S+)$", text, flags=re.M)
        return f"{group}: unknown {group} {name!r} (have {', '.join(options)})"
    m = re.match(r"Could not override '([^']+)'\. No match in the defaults list", first)
    if m:
        return f"{m[1]}: not a setting of this command (no such config group; freeflyer <command> --help lists them)"
    m = re.match(r"Could not (?:override|append to|delete from) '([^']+)'", first)
    cause = exc.__cause__ or exc.__context__
    while cause is not None:
        if isinstance(cause, OmegaConfBaseException):
            line = _omegaconf_line(cause)
            if line:
                return line
        cause = cause.__cause__ or cause.__context__
    if m:
        return f"{m[1]}: {first}"
    m = re.match(r"Error merging override (\S+)", first)
    if m:
        return f"{m[1]}: cannot be set ({first})"
    return first


_VERBOSE_ENV = "FREEFLYER_TRACEBACK"  # set by -v for the apps (and HYDRA_FULL_ERROR=1 by the user)


@contextlib.contextmanager
def one_line_errors(where: str | None = None):
    """Around an app's task: an exception ends the command as :func:`describe_exception`'s one
    line and exit status (Hydra would print "Error executing job ..." and a traceback), or
    propagates with ``-v``. ``where``: the folder named when an OS error names no file."""
    try:
        yield
    except (SystemExit, KeyboardInterrupt):
        raise
    except Exception as exc:  # noqa: BLE001 -- the one error path of the command
        if os.environ.get(_VERBOSE_ENV) == "1":
            raise
        code, line = describe_exception(exc, where)
        _print_error(line)
        sys.exit(code)


def describe_exception(exc: BaseException, where: str | None = None) -> tuple[int, str]:
    """(exit status, one line without ``error: ``) for an exception that ended the command;
    ``where`` names the file or folder of an OS error that names none (pyarrow's)."""
    from hydra.errors import HydraException, OverrideParseException
    from omegaconf.errors import OmegaConfBaseException

    if isinstance(exc, OverrideParseException):
        first = str(exc).splitlines()[0]
        return EXIT_INPUT, f"{getattr(exc, 'override', '') or 'override'}: not a valid override ({first}; " \
                           "a value with spaces or brackets needs quotes: key='[1, 2]')"
    if isinstance(exc, OmegaConfBaseException):
        return EXIT_INPUT, _omegaconf_line(exc) or str(exc).splitlines()[0]
    if isinstance(exc, HydraException):
        return EXIT_INPUT, _hydra_line(exc)
    if isinstance(exc, (UnicodeError, RecursionError)):
        return EXIT_INPUT, f"{type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}"
    if isinstance(exc, OSError):
        number = exc.errno
        if number is None:  # pyarrow: "Error writing bytes to file. Detail: [errno 27] File too large"
            m = re.search(r"\[errno (\d+)\]", str(exc))
            number = int(m[1]) if m else None
        where = exc.filename if exc.filename is not None else (where or "system")
        what = exc.strerror or (os.strerror(number) if number else "") or str(exc).splitlines()[0] or type(exc).__name__
        hint = {errno.ENOSPC: " (free some disk space, or write elsewhere)", errno.EDQUOT: " (disk quota)",
                errno.EFBIG: " (a file-size limit, ulimit -f?)", errno.EACCES: " (choose a folder you can write)",
                errno.EROFS: " (choose a writable folder)"}.get(number, "")
        return EXIT_ENVIRONMENT, f"{where}: {what}{hint}"
    if isinstance(exc, MemoryError):
        return EXIT_ENVIRONMENT, "memory: out of memory (fewer workers, or a shorter run)"
    if isinstance(exc, ValueError):
        text = str(exc).strip()
        return EXIT_INPUT, text.splitlines()[0] if text else type(exc).__name__
    text = str(exc).splitlines()[0] if str(exc) else ""
    return EXIT_INTERNAL, f"internal error: {type(exc).__name__}: {text} (rerun with -v for the traceback)"


def _exit_quietly_on_closed_stdout() -> None:
    """stdout's reader is gone (``freeflyer run --help | head -1``): nothing more can be shown;
    point stdout at /dev/null so the interpreter's final flush does not raise again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass
    os._exit(141)  # 128 + SIGPIPE, what a tool killed by the closed pipe reports


def _print_error(line: str) -> None:
    try:
        print(f"error: {line}", file=sys.stderr, flush=True)
    except (OSError, ValueError):  # stderr's reader is gone too
        pass


# ------------------------------------------------------------------------------ main
def _dispatch(argv: list[str], program: str, verbosity: str | None = None) -> None:
    if argv and argv[0] in _COMPLETION_FLAGS:
        command = _completion_target(argv[1:])
        if command is None:
            return
        _complete(command, argv)
        return
    if argv and argv[0] in SUBCOMMANDS:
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
        sys.exit(0 if asked else EXIT_INPUT)
    if any(a in _COMPLETION_FLAGS for a in argv):
        _complete(command, argv)
        return
    dry = CHECK_FLAG in argv
    argv = [a for a in argv if a != CHECK_FLAG]
    from freeflyer.pipelines.robots import absolute_robot_args

    argv = absolute_robot_args(_config_dir_first(argv))   # robot=<file>: absolute, ~ expanded
    question = any(a in _QUESTION_FLAGS or a.startswith("--info") for a in argv)
    if question:   # --cfg, --info ...: no checks, but a free mapping's override composes as in a run
        argv = _open_mapping_args(command, argv)
    else:
        argv = check_command(command, argv)
        if dry:
            print(f"ok: freeflyer {command} {' '.join(argv)}".rstrip() + " (checked; nothing run)")
            return
    if verbosity:  # -q / -v: the job's and Hydra's logging levels (after the checks: Hydra's own keys)
        argv += VERBOSITY_OVERRIDES[verbosity]
    # argparse's usage lines then read "freeflyer run ..."
    sys.argv = [f"{os.path.basename(program)} {command}", *argv]
    if command in ("run", "paper"):  # the watchdog of every worker watches this process (same host)
        from freeflyer.pipelines.watchdog import mark_main_process, watch_loky_workers

        mark_main_process()
        watch_loky_workers()
    importlib.import_module(f"freeflyer.pipelines.{command}").main()


def main(argv: list[str] | None = None) -> None:
    """Console entry point ``freeflyer``."""
    argv = list(sys.argv[1:] if argv is None else argv)
    program = sys.argv[0]
    verbosity = None
    while argv and argv[0] in _VERBOSITY_FLAGS:
        verbosity = _VERBOSITY_FLAGS[argv.pop(0)]  # the last one given wins
    if len(argv) > 1 and argv[0] in SUBCOMMANDS and argv[1] in _VERBOSE_FLAGS:  # freeflyer run -v ...
        argv.pop(1)
        verbosity = "verbose"
    asked_full = os.environ.get("HYDRA_FULL_ERROR")
    show_traceback = verbosity == "verbose" or asked_full == "1"
    if show_traceback:
        os.environ[_VERBOSE_ENV] = "1"
    # Hydra prints an exception of the app as a traceback block and exits 1; with this set it
    # re-raises instead, so it ends here as one line (or its traceback, when asked for)
    os.environ["HYDRA_FULL_ERROR"] = "1"
    try:
        _main(argv, program, show_traceback, verbosity)
    finally:  # in-process callers (tests) keep their environment
        if show_traceback:
            os.environ.pop(_VERBOSE_ENV, None)
        if asked_full is None:
            os.environ.pop("HYDRA_FULL_ERROR", None)
        else:
            os.environ["HYDRA_FULL_ERROR"] = asked_full


def _main(argv: list[str], program: str, show_traceback: bool, verbosity: str | None) -> None:
    try:
        _dispatch(argv, program, verbosity)
        sys.stdout.flush()
    except KeyboardInterrupt:
        _print_error("interrupted (Ctrl-C): complete runs are kept; the same command resumes the rest")
        sys.exit(EXIT_INTERRUPTED)
    except BrokenPipeError:
        _exit_quietly_on_closed_stdout()
    except SystemExit:
        raise
    except BaseException as exc:  # noqa: BLE001 -- the one error path of the command
        if show_traceback:
            raise
        code, line = describe_exception(exc)
        _print_error(line)
        sys.exit(code)


if __name__ == "__main__":
    main()
