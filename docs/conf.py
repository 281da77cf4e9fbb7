"""Sphinx configuration of the floes documentation (built by scripts/docs.sh)."""

from __future__ import annotations

import importlib.metadata

project = "floes"
author = "floes developers"
copyright = "floes developers"
try:
    release = importlib.metadata.version("floes")
except importlib.metadata.PackageNotFoundError:  # not installed: autodoc would fail anyway
    release = "unknown"
version = release

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "sphinxarg.ext",
]

source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
root_doc = "index"
exclude_patterns = ["_build", "_generated/README.md"]

# MyST: $...$ and $$...$$ math, ::: fences, anchors for "model.md §N"-style section links
myst_enable_extensions = ["dollarmath", "colon_fence"]
myst_heading_anchors = 3

# autodoc: the public API, in source order, with the type hints in the descriptions
autodoc_default_options = {"members": True, "member-order": "bysource", "show-inheritance": False}
autodoc_typehints = "description"
autodoc_typehints_format = "short"
autodoc_preserve_defaults = True
autoclass_content = "class"
napoleon_google_docstring = True
napoleon_numpy_docstring = False
napoleon_use_rtype = False
napoleon_use_ivar = True
napoleon_preprocess_types = False

html_theme = "furo"
html_title = f"floes {release}"
html_static_path: list[str] = []

# Links in docstrings and pages point to files of the repository (examples/, scripts/), which are
# not part of the site; cross-references that cannot resolve would otherwise be silent.
nitpicky = False
