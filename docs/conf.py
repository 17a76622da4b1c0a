"""Sphinx configuration of the gnet documentation site.

Build: ``python -m pip install ".[docs]" && sphinx-build -W --keep-going -b html docs
docs/_build/html`` (``.ci/run`` does this with warnings as errors). Pages are Markdown
(MyST); the API reference is generated from the numpy-style docstrings (autodoc +
napoleon, one page per module by autosummary); the table-schema page is generated from
:mod:`gnet.schema` and the gallery from ``examples/`` (``docs/_ext/gnet_pages.py``).
"""

import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
sys.path.insert(0, str(DOCS.parent))          # gnet from this checkout
sys.path.insert(0, str(DOCS / "_ext"))

import gnet  # noqa: E402

project = "gnet"
author = "the gnet developers"
copyright = "2026, the gnet developers"
release = version = gnet.__version__

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "gnet_pages",
]
source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
root_doc = "index"
exclude_patterns = ["_build", "_generated/README*", "Thumbs.db", ".DS_Store"]
templates_path = ["_templates"]

myst_enable_extensions = ["dollarmath", "colon_fence"]
myst_heading_anchors = 4

autosummary_generate = True
autodoc_default_options = {"members": True, "show-inheritance": True}
autodoc_member_order = "bysource"
autodoc_typehints = "description"
napoleon_google_docstring = False
napoleon_numpy_docstring = True
napoleon_use_ivar = True

html_theme = "furo"
html_title = f"gnet {release}"
