"""freeflyer: dynamics and control of free-flying space robots with several manipulators.

Implements Papadopoulos & Moosavian (barycentric-vector dynamics, MB1/MB2/TJ
control, chase and capture) and Umetani & Yoshida (generalized Jacobian, RMRC).

The names below are imported on first use (PEP 562), so ``import freeflyer`` loads neither
CasADi nor pandas: ``freeflyer.load_robot`` pulls in the model, ``freeflyer.load_results`` the
results dataset (pandas, pyarrow).
"""
from __future__ import annotations

import importlib

from freeflyer._version import __version__

# public name -> the module that defines it (imported when the name is first used)
_LAZY = {
    "Robot": "freeflyer.model.robot",
    "load_robot": "freeflyer.model.robot",
    "builtin_robot_names": "freeflyer.model.robot",
    "RobotDescription": "freeflyer.model.description",
    "load_description": "freeflyer.model.description",
    "parse_robot": "freeflyer.model.description",
    "load_results": "freeflyer.results.dataset",
    "load_run_table": "freeflyer.results.dataset",
    "results_dataset": "freeflyer.results.dataset",
}

__all__ = ["Robot", "RobotDescription", "load_robot", "load_description", "parse_robot", "builtin_robot_names",
           "load_results", "load_run_table", "results_dataset", "__version__"]


# sub-packages reachable as attributes (``freeflyer.model.robot``) as before, imported on first use
_SUBPACKAGES = ("model", "control", "planning", "scenarios", "results", "report", "fmu", "pipelines", "cli")


def _with_lazy_submodules(package):
    """``package.<module>`` imports that module on first use (as ``freeflyer.model.robot`` worked
    when ``import freeflyer`` imported everything)."""
    if "__getattr__" not in vars(package) and hasattr(package, "__path__"):  # packages only
        def __getattr__(name: str, _prefix: str = package.__name__):
            if name.startswith("__"):  # the import system's own probes (__path__, __spec__ ...)
                raise AttributeError(f"module {_prefix!r} has no attribute {name!r}")
            try:
                return importlib.import_module(f"{_prefix}.{name}")
            except ModuleNotFoundError as exc:
                if exc.name != f"{_prefix}.{name}":
                    raise
                raise AttributeError(f"module {_prefix!r} has no attribute {name!r}") from None

        package.__getattr__ = __getattr__
    return package


def __getattr__(name: str):
    if name in _SUBPACKAGES:
        return _with_lazy_submodules(importlib.import_module(f"freeflyer.{name}"))
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'freeflyer' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value  # later lookups skip this hook
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
