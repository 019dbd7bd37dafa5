"""Sphinx configuration of cgalab's reference site (``make docs``: built offline into docs/_build/html, warnings as
errors).

Sphinx, because the API reference is generated from the docstrings as they are written (reST roles such as
:func:`cgalab.cga.point`, which the docstrings use throughout) by autodoc and autosummary, the tool kingdon,
clifford, pinocchio and scipy use; the guide pages stay the Markdown files docs/*.md, read by myst-parser; furo is
the theme. Every module of the package gets a page (autosummary, recursive), so a module added is documented
without an edit here.
"""

from __future__ import annotations

import os
import re
import shutil
import sys

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
sys.path.insert(0, os.path.join(ROOT, "src"))
sys.path.insert(0, os.path.dirname(__file__))  # docs/gallery.py, the extension that takes the gallery's pictures

project = "cgalab"
author = "the cgalab developers"
copyright = "2026, the cgalab developers"  # noqa: A001 (Sphinx's name for it)

extensions = ["sphinx.ext.autodoc", "sphinx.ext.autosummary", "sphinx.ext.mathjax",
              "myst_parser", "gallery"]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build", "Thumbs.db", ".DS_Store", "images"]
templates_path = ["_templates"]

autosummary_generate = True
autosummary_imported_members = False
autodoc_default_options = {"members": True, "undoc-members": False, "show-inheritance": True,
                           "ignore-module-all": True}  # (a package documents what it defines: one target a name)
autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_mock_imports = ["yourdfpy", "dask", "distributed", "anywidget", "scipy"]
myst_heading_anchors = 3
myst_enable_extensions = ["dollarmath"]

html_theme = "furo"
html_title = "cgalab"
# MathJax from the viewer's pinned npm packages (mathjax 3, package-lock.json), copied beside the site: the
# formulas render offline, where the CDN Sphinx defaults to is out of reach
_MATHJAX = os.path.join(ROOT, "src", "cgalab", "viewer", "web", "node_modules", "mathjax", "es5")
_STATIC = os.path.join(os.path.dirname(__file__), "_mathjax")


def _copy_mathjax() -> None:
    """tex-chtml.js and its fonts into docs/_mathjax (a build output, not committed)."""
    if not os.path.isfile(os.path.join(_MATHJAX, "tex-chtml.js")):
        raise RuntimeError(f"MathJax is not installed at {_MATHJAX}: make docs installs the viewer's npm packages")
    fonts = os.path.join("output", "chtml", "fonts", "woff-v2")
    shutil.copytree(os.path.join(_MATHJAX, fonts), os.path.join(_STATIC, "mathjax", fonts), dirs_exist_ok=True)
    shutil.copyfile(os.path.join(_MATHJAX, "tex-chtml.js"), os.path.join(_STATIC, "mathjax", "tex-chtml.js"))


_copy_mathjax()
html_static_path = ["_mathjax"]
mathjax_path = "mathjax/tex-chtml.js"


# ------------------------------------------------------------------ docstrings
# The docstrings write a norm or a magnitude as |x| (|n| = 1, |<A ~A>_0|), which reST would read as a substitution
# reference: a bar outside a literal (``...``) or a role's `...` is escaped, so it is shown as written.
_LITERAL = re.compile(r"(``.+?``|:[\w:.~-]+:`[^`]*`|`[^`]*`_?)")


def escape_bars(line: str) -> str:
    """``line`` with every ``|`` outside literals and roles escaped (``\\|``)."""
    parts = _LITERAL.split(line)
    return "".join(part if k % 2 else part.replace("|", r"\|") for k, part in enumerate(parts))


def _plain_bars(app, what, name, obj, options, lines) -> None:
    lines[:] = [escape_bars(line) for line in lines]


def setup(app) -> None:
    app.connect("autodoc-process-docstring", _plain_bars)
