"""Hydra apps: compose a config, call the library. No dynamics or control lives here."""
from pathlib import Path

# The config tree: repo/conf beside repo/pipelines in a checkout (and an editable install),
# site-packages/freeflyer/conf beside freeflyer/pipelines in a wheel install. Absolute, so
# Hydra finds it whatever the current folder and however the app was started.
CONF_DIR = str(Path(__file__).resolve().parents[1] / "conf")


def _expose_checkout_plugins() -> None:
    """In a checkout (and an editable install, whose import hook maps packages but not Hydra's
    ``hydra_plugins`` namespace), add repo/hydra_plugins to that namespace so Hydra finds the
    freeflyer sweeper from any folder. A wheel install puts it in site-packages: nothing to do."""
    checkout = Path(__file__).resolve().parents[1] / "hydra_plugins"
    if not (checkout / "freeflyer_sweeper").is_dir():
        return
    try:
        import hydra_plugins
    except ImportError:
        return
    if str(checkout) not in list(hydra_plugins.__path__):
        hydra_plugins.__path__.append(str(checkout))


_expose_checkout_plugins()


def _register_app_schemas() -> None:
    """The paper/fmu/report schemas their configs' defaults lists name: registered with the
    package, so composing ``conf/fmu.yaml`` works whichever module is imported first."""
    from freeflyer.pipelines.app_schemas import register_app_schemas

    register_app_schemas()


_register_app_schemas()


def _watch_if_worker() -> None:
    from freeflyer.pipelines.watchdog import watch_if_worker

    watch_if_worker()


_watch_if_worker()
