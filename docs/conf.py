"""Sphinx configuration of the gnet documentation site.

Build: ``python -m pip install ".[docs]" && sphinx-build -W --keep-going -b html docs
docs/_build/html`` (``.ci/run`` does this with warnings as errors). Pages are Markdown
(MyST); the API reference is generated from the numpy-style docstrings (autodoc +
napoleon, one page per module by autosummary); the table-schema page is generated from
:mod:`gnet.schema` and the gallery from ``examples/`` (``docs/_ext/gnet_pages.py``).
The user guide is docs/sections/*.md, listed in ``index.md`` (``paper*`` in ``paper.md``):
a new section file that is in no toctree fails the build ("isn't included in any toctree").
"""

import re
import sys
import types
from pathlib import Path

DOCS = Path(__file__).resolve().parent
sys.path.insert(0, str(DOCS.parent))          # gnet from this checkout
sys.path.insert(0, str(DOCS / "_ext"))

import gnet  # noqa: E402

# Autosummary imports every submodule it lists; gnet/__main__.py and gnet/cli/__main__.py
# would then run the command with sphinx-build's arguments. Stand-ins keep them unrun.
for _name in ("gnet.__main__", "gnet.cli.__main__"):
    sys.modules.setdefault(_name, types.ModuleType(_name))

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
exclude_patterns = ["_build", "_generated/gallery/_*", "Thumbs.db", ".DS_Store"]
# Option names stay as typed: no "--min-contacts" turned into an en dash, so a command
# copied from a page works.
smartquotes = False
templates_path = ["_templates"]

myst_enable_extensions = ["dollarmath", "colon_fence"]
myst_heading_anchors = 4

autosummary_generate = True
# ignore-module-all: a package page documents what it defines, not what it re-exports
# (gnet.ForceNetwork is documented once, as gnet.network.ForceNetwork).
autodoc_default_options = {"members": True, "show-inheritance": True,
                           "ignore-module-all": True}
autodoc_member_order = "bysource"
autodoc_typehints = "description"
napoleon_google_docstring = False
napoleon_numpy_docstring = True
napoleon_use_ivar = True

# The sections in docs/sections/ start at "##" (they were written as parts of one page).
suppress_warnings = ["myst.header"]

html_theme = "furo"
html_title = f"gnet {release}"


# ---------------------------------------------------------------------- docstrings
# gnet's docstrings write absolute values as |x| (|δr|, |Σ𝓕 − F_wall|), which
# reStructuredText reads as substitutions. Escape every "|" outside inline literals,
# literal blocks and tables, so that the docstrings stay as they read in the source.
_LITERAL = re.compile(r"(``.*?``)")


def _escape_pipes(line: str) -> str:
    return "".join(part if part.startswith("``") else part.replace("|", "\\|")
                   for part in _LITERAL.split(line))


def escape_absolute_values(app, what, name, obj, options, lines):
    block_indent = None
    for k, line in enumerate(lines):
        indent = len(line) - len(line.lstrip())
        if block_indent is not None:
            if line.strip() and indent <= block_indent:
                block_indent = None
            else:
                continue
        if line.rstrip().endswith("::"):
            block_indent = indent
        stripped = line.rstrip().lstrip()
        if stripped.startswith(("+-", "+=", ">>>", "...")) or (
                stripped.startswith("|") and stripped.endswith("|") and stripped.count("|") > 2):
            continue                                    # grid table, doctest
        lines[k] = _escape_pipes(line)


def setup(app):
    app.connect("autodoc-process-docstring", escape_absolute_values)
