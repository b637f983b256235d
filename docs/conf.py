"""Sphinx configuration of the freeflyer documentation (offline; ``sphinx-build -W -b html docs docs/_build/html``).

Choice: Sphinx (autodoc + numpydoc, MyST for Markdown) rather than MkDocs, because the library's
docstrings are numpydoc and Sphinx's autodoc imports the code it documents, so the API reference,
the robot-YAML key reference, the config schema and the FMU variables are generated from the
code at build time (``docs/_ext/freeflyer_docs.py``) and cannot drift from it.
"""
from __future__ import annotations

import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
sys.path.insert(0, str(DOCS / "_ext"))

import freeflyer  # noqa: E402  (the installed package: pip install -e ".[docs]")

project = "freeflyer"
author = "the freeflyer developers"
copyright = "the freeflyer developers; BSD-3-Clause"  # noqa: A001
release = version = freeflyer.__version__

extensions = [
    "sphinx.ext.autodoc",
    "numpydoc",
    "myst_parser",
    "freeflyer_docs",
]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "README.md"]
templates_path: list[str] = []

html_theme = "alabaster"       # ships with Sphinx: the site builds offline, no theme download
html_static_path: list[str] = []
html_show_sourcelink = False

# autodoc: document what each module exports; members in source order, signatures with hints
autodoc_default_options = {"members": True, "undoc-members": True, "member-order": "bysource", "show-inheritance": True}
autodoc_typehints = "signature"
autodoc_mock_imports: list[str] = []
numpydoc_show_class_members = False     # autodoc lists the members itself (no duplicate tables)
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False        # types are prose here ("(n,) array, kg"), not cross-references

myst_heading_anchors = 3                # links to README sections by their heading
myst_enable_extensions = ["colon_fence"]
# README sections are included into pages below their own heading level
suppress_warnings = ["myst.header"]
nitpicky = False
