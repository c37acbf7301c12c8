"""Sphinx configuration of the Polyform manual (``make docs``: docs/_build/html)."""

from __future__ import annotations

import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
sys.path.insert(0, str(DOCS / "_ext"))

from polyform_gui import __version__  # noqa: E402

project = "Polyform"
author = "The Polyform developers"
copyright = "The Polyform developers, MIT licence"
version = release = __version__

extensions = [
    "myst_nb",  # MyST Markdown, and the tutorials executed as notebooks
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "polyform_reference",
]

# .rst first: autosummary names the pages it generates with the first suffix.
source_suffix = {".rst": "restructuredtext", ".md": "myst-nb"}
root_doc = "index"
exclude_patterns = [
    "_build",
    "_generated",  # included by the reference pages, not pages of their own
    "examples",
    "fig10/*.py",
    "pypi.md",  # the package index's long description
    "Thumbs.db",
    ".DS_Store",
]

# --------------------------------------------------------------------------- MyST
# The tutorials (tutorials/*.md, MyST notebooks) run afresh at every build, in the
# environment building the manual; an error in a cell fails the build.
nb_execution_mode = "force"
nb_execution_timeout = 300
nb_execution_raise_on_error = True
nb_execution_show_tb = True
nb_merge_streams = True
myst_enable_extensions = ["colon_fence", "deflist", "dollarmath"]
myst_heading_anchors = 3

# --------------------------------------------------------------------------- autodoc
autosummary_generate = True
templates_path = ["_templates"]
autosummary_imported_members = True
autodoc_default_options = {"members": True, "show-inheritance": True}
autodoc_typehints = "description"
autodoc_member_order = "bysource"
napoleon_google_docstring = False
napoleon_numpy_docstring = True
napoleon_use_rtype = False
# polyform_gui.api re-exports core types (Scenario, ScenarioError, ...), and the obstacle
# classes share field names, so an unqualified name in a docstring or an annotation can
# match two documented objects; Sphinx then links the first, which is the same type.
suppress_warnings = ["ref.python"]
# JSON examples that elide with "..." are not valid JSON; Pygments then highlights them in
# its relaxed mode, which is what a reader wants.
suppress_warnings += ["misc.highlighting_failure"]

# --------------------------------------------------------------------------- HTML
html_theme = "pydata_sphinx_theme"
html_title = f"Polyform {release}"
html_static_path: list[str] = []
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
    "secondary_sidebar_items": ["page-toc"],
    "footer_start": ["copyright"],
    "footer_end": ["sphinx-version"],
}
html_sidebars = {"**": ["sidebar-nav-bs"]}
html_show_sourcelink = False
