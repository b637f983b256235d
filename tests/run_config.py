"""Compose the run pipeline's config in tests, as ``python -m pipelines.run`` would."""
from pathlib import Path

from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from freeflyer.pipelines.schema import register

REPO = Path(__file__).resolve().parents[1]
CONF = str(REPO / "conf")
register()


def compose_run(overrides, *, plain: bool = True):
    """The resolved run config for ``overrides`` (a plain dict by default, else a DictConfig)."""
    with initialize_config_dir(config_dir=CONF, version_base="1.3"):
        cfg = compose(config_name="run", overrides=list(overrides))
    return OmegaConf.to_container(cfg, resolve=True) if plain else cfg
