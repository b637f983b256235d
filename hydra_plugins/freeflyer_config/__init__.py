"""Hydra plugins of freeflyer's config search path (README "Your own robot"):

* :class:`FreeflyerSearchPath` adds the folders of ``FREEFLYER_CONFIG_PATH`` and the
  ``robotfile://`` source to freeflyer's apps (only theirs: other Hydra apps of the same
  environment are left alone);
* :class:`RobotFileSource` (``robotfile://``) composes ``robot=<path to a robot file>``: the
  ``robot`` node is the file's robot mapping (a YAML as written, a URDF converted).
"""
from __future__ import annotations

from pathlib import Path
from typing import List, Optional

from hydra.core.config_search_path import ConfigSearchPath
from hydra.core.object_type import ObjectType
from hydra.plugins.config_source import ConfigLoadError, ConfigResult, ConfigSource
from hydra.plugins.search_path_plugin import SearchPathPlugin
from omegaconf import OmegaConf

ROBOT_FILE_SCHEME = "robotfile"


def _freeflyer_conf() -> Path:
    from freeflyer.pipelines import CONF_DIR

    return Path(CONF_DIR).resolve()


class FreeflyerSearchPath(SearchPathPlugin):
    def manipulate_search_path(self, search_path: ConfigSearchPath) -> None:
        mains = [e.path for e in search_path.get_path() if e.provider == "main"]
        conf = _freeflyer_conf()
        if not any(Path(str(p).removeprefix("file://")).resolve() == conf for p in mains if p):
            return
        from freeflyer.pipelines.robots import CONFIG_PATH_ENV, env_config_dirs

        for folder in env_config_dirs():
            search_path.append(provider=CONFIG_PATH_ENV, path=f"file://{folder}")
        search_path.append(provider="freeflyer robot files", path=f"{ROBOT_FILE_SCHEME}://")


def _robot_file(config_path: str) -> Optional[str]:
    """The file of ``robot/<path>`` when <path> is a robot file's path, else None. Hydra may have
    appended ``.yaml`` to the name (``x.urdf.yaml``); the file without it is meant then."""
    from freeflyer.pipelines.robots import ROBOT_GROUP, is_robot_path

    group, sep, name = config_path.partition("/")
    if group != ROBOT_GROUP or not sep or not is_robot_path(name):
        return None
    if name.endswith(".yaml") and not Path(name).expanduser().exists() and Path(name[:-5]).suffix:
        name = name[:-5]
    return name


class RobotFileSource(ConfigSource):
    def __init__(self, provider: str, path: str) -> None:
        super().__init__(provider=provider, path=path)

    @staticmethod
    def scheme() -> str:
        return ROBOT_FILE_SCHEME

    def load_config(self, config_path: str) -> ConfigResult:
        from freeflyer.model.robot import robot_file_mapping

        name = _robot_file(config_path)
        if name is None:
            raise ConfigLoadError(f"not a robot file: {config_path}")
        try:
            mapping = robot_file_mapping(name)
        except ValueError as exc:
            raise ConfigLoadError(f"robot: {exc}") from None
        if not isinstance(mapping, dict):
            raise ConfigLoadError(f"robot: {name}: not a robot description (a robot is a mapping of its keys)")
        return ConfigResult(config=OmegaConf.create(mapping), path=f"{self.scheme()}://", provider=self.provider,
                            header={"package": None})

    def available(self) -> bool:
        return True

    def is_group(self, config_path: str) -> bool:
        return False

    def is_config(self, config_path: str) -> bool:
        return _robot_file(config_path) is not None

    def list(self, config_path: str, results_filter: Optional[ObjectType]) -> List[str]:
        return []
