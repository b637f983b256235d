"""Hydra apps: compose a config, call the library. No dynamics or control lives here."""
from pathlib import Path

# The config tree: repo/conf beside repo/pipelines in a checkout (and an editable install),
# site-packages/freeflyer/conf beside freeflyer/pipelines in a wheel install. Absolute, so
# Hydra finds it whatever the current folder and however the app was started.
CONF_DIR = str(Path(__file__).resolve().parents[1] / "conf")
