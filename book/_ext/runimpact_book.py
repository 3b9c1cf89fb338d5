"""Sphinx extension for the runimpact book.

Solutions
---------
Exercise solutions are marked in one of two ways:

* a notebook **code cell** with the cell tag ``solution`` (myst-nb gives its
  container the class ``tag_solution``);
* a **Markdown block** with the class ``solution``, e.g.::

      :::{admonition} Solution
      :class: dropdown solution
      ...
      :::

  or a sphinx-design ``:::{dropdown}`` with ``:class-container: solution``.

A normal build shows them (collapsed).  A teacher's build without solutions::

    RUNIMPACT_NO_SOLUTIONS=1 scripts/build-book

removes every such node from the doctrees before anything is written or
indexed for search, and does not publish the page sources (``_sources/``,
the download button), which would still contain them.  The notebooks still *execute* their solution cells
(the notebook, and therefore the execution cache, is unchanged), so later
cells that use a solution's result keep working.  The setting is a Sphinx
config value with ``rebuild="env"``, so switching it re-reads every page
instead of reusing doctrees of the other kind of build.

Widget JavaScript only where it is used
---------------------------------------
myst-nb adds RequireJS, the ipywidgets HTML manager (3.6 MB) and the
notebook's whole widget state to every page whose notebook has widget state.
The explorers of :mod:`runimpact.book.widgets` also create a live ipywidgets
view, but the book renders their ``text/html`` instead, so on most pages
that JavaScript and state would be dead weight.  The
extension drops them (at ``html-page-context``, before myst-nb adds them)
from pages that render no widget view.  On pages that
do, it sets ``window.__jupyter_widgets_assets_path__`` so that the manager
finds its icon fonts in ``_static/vendor/html-manager/``.

Offline assets
--------------
At ``builder-inited`` the extension warns (an error under ``-W``) if the
vendored JavaScript that ``_config.yml`` points at is missing from
``book/_static/vendor/``; ``scripts/build-book`` installs it from npm.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from docutils import nodes
from sphinx.application import Sphinx
from sphinx.util import logging

logger = logging.getLogger(__name__)

SOLUTION_CLASSES = frozenset({"solution", "tag_solution"})

#: Files (relative to an html_static_path entry) the pages need offline.
REQUIRED_VENDOR_FILES = (
    "vendor/mathjax/tex-chtml.js",
    "vendor/require.js",
    "vendor/html-manager/embed-amd.js",
)


def _solutions_default() -> bool:
    return os.environ.get("RUNIMPACT_NO_SOLUTIONS", "").strip().lower() not in {
        "1",
        "true",
        "yes",
    }


def remove_solutions(doctree: nodes.Node) -> int:
    """Remove every node whose classes include ``solution``/``tag_solution``.

    Parameters
    ----------
    doctree : docutils.nodes.Node
        Document tree, changed in place.

    Returns
    -------
    int
        Number of nodes removed.
    """
    doomed = [
        n
        for n in doctree.findall(nodes.Element)
        if SOLUTION_CLASSES.intersection(n.get("classes", ()))
    ]
    removed = 0
    for n in doomed:
        # A node inside an already removed one has no parent chain to the root.
        if n.parent is not None:
            n.parent.remove(n)
            removed += 1
    return removed


WIDGET_VIEW_TAG = 'type="application/vnd.jupyter.widget-view+json"'


def _page_js_files(env, docname: str) -> dict:
    return getattr(env, "nb_metadata", {}).get(docname, {}).get("js_files", {})


def renders_widget_view(doctree: nodes.Node) -> bool:
    """Whether any raw HTML node of ``doctree`` is an ipywidgets view."""
    return any(
        WIDGET_VIEW_TAG in n.astext()
        for n in doctree.findall(nodes.raw)
        if "html" in n.get("format", "").split()
    )


def _on_doctree_read(app: Sphinx, doctree: nodes.document) -> None:
    docname = app.env.docname
    if not app.config.runimpact_solutions:
        count = remove_solutions(doctree)
        if count:
            logger.info("runimpact: removed %d solution block(s) from %s", count, docname)


def _on_doctree_resolved(app: Sphinx, doctree: nodes.document, docname: str) -> None:
    # After myst-nb's post-transform has picked one mime type per output.
    pages = app.builder.__dict__.setdefault("_runimpact_widget_view", {})
    pages[docname] = renders_widget_view(doctree)


# ipywidgets' HTML manager typesets widget labels with the MathJax 2 API
# (MathJax.Hub.Queue); the book loads MathJax 3.  Map the call onto
# MathJax 3's typesetPromise before the manager renders (on DOMContentLoaded,
# after the deferred MathJax script ran).
_WIDGET_PAGE_JS = """window.__jupyter_widgets_assets_path__ = %s;
if (typeof window.require === "undefined") { window.require = {baseUrl: %s}; }
document.addEventListener("DOMContentLoaded", function () {
  var M = window.MathJax;
  if (M && !M.Hub) {
    M.Hub = {Queue: function (job) {
      var el = job && job[2];
      if (M.typesetPromise) { M.typesetPromise(el ? [el] : undefined).catch(function () {}); }
    }};
  }
});"""


def _on_html_page_context(app: Sphinx, pagename, templatename, context, doctree) -> None:
    js_files = _page_js_files(app.env, pagename)
    widget_keys = [k for k in js_files if k.startswith("ipywidgets")]
    if not widget_keys:
        return
    if not app.builder.__dict__.get("_runimpact_widget_view", {}).get(pagename, True):
        # No widget view is rendered on this page: skip RequireJS, the
        # manager and the (possibly large) widget state.
        for key in widget_keys:
            del js_files[key]
        return
    path = context["pathto"]("_static/vendor/html-manager/", 1)
    app.add_js_file(
        None, body=_WIDGET_PAGE_JS % (json.dumps(path), json.dumps(path)), priority=400
    )


def _on_config_inited(app: Sphinx, config) -> None:
    if config.runimpact_solutions:
        return
    # The page sources (and the notebook download button) would still
    # carry the solutions: do not publish them in a build without solutions.
    config.html_copy_source = False
    config.html_show_sourcelink = False
    options = dict(config.html_theme_options or {})
    options["use_download_button"] = False
    config.html_theme_options = options


def _on_builder_inited(app: Sphinx) -> None:
    if app.builder.format != "html":
        return
    static_dirs = [Path(app.confdir, p) for p in app.config.html_static_path]
    for rel in REQUIRED_VENDOR_FILES:
        if not any((d / rel).is_file() for d in static_dirs):
            logger.warning(
                "runimpact: offline asset %s is missing from %s; run scripts/build-book "
                "(it installs the assets from npm)",
                rel,
                ", ".join(str(d) for d in static_dirs) or "html_static_path",
                type="runimpact",
                subtype="assets",
            )


def setup(app: Sphinx) -> dict:
    app.add_config_value("runimpact_solutions", _solutions_default(), "env", [bool])
    app.connect("config-inited", _on_config_inited)
    app.connect("doctree-read", _on_doctree_read)
    app.connect("builder-inited", _on_builder_inited)
    app.connect("doctree-resolved", _on_doctree_resolved)
    app.connect("html-page-context", _on_html_page_context, priority=400)
    return {"version": "0.1", "parallel_read_safe": True, "parallel_write_safe": True}
