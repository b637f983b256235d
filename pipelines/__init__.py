"""Hydra apps: compose a config, call the library. No dynamics or control lives here."""
