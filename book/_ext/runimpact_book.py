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

Download and run a chapter
--------------------------
Every page made from a notebook gets a collapsed note, right under its
title, that says how to run the chapter outside the repository: download the
notebook and the library's wheel from the book, ``pip install`` the wheel
with the ``lab`` extra (JupyterLab and jupyterlab-myst), fetch the RBDS
trials with :func:`runimpact.data.download` where the chapter reads them,
and open it in JupyterLab.  At ``build-finished`` the extension writes

* ``downloads/<chapter>.ipynb``: the student's notebook
  (:func:`runimpact.book.exercises.student_notebook`: statements,
  placeholders and checks, no solution), and the same file over the page
  source ``_sources/<docname>.ipynb`` that the theme's download button
  serves, so no download carries the solutions;
* ``downloads/runimpact-<version>-py3-none-any.whl``: the package, built from
  a copy of ``src/`` (``pip wheel --no-deps``), with everything a chapter
  needs but the RBDS data (the targets table, the explorer's JavaScript, the
  stored fits).  ``RUNIMPACT_BOOK_WHEEL=0`` skips it (the note then says to
  install from the repository).

Offline assets
--------------
At ``builder-inited`` the extension warns (an error under ``-W``) if the
vendored JavaScript that ``_config.yml`` points at is missing from
``book/_static/vendor/``; ``scripts/build-book`` installs it from npm.
"""

from __future__ import annotations

import json
import os
import posixpath
import shutil
import subprocess
import sys
import tempfile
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


DOWNLOADS = "downloads"
_ROOT = Path(__file__).resolve().parents[2]


def _version() -> str:
    import tomllib

    try:
        return tomllib.loads((_ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]["version"]
    except (OSError, KeyError, ValueError):
        return "0"


def wheel_name() -> str:
    """File name of the package's wheel that the book publishes."""
    return f"runimpact-{_version()}-py3-none-any.whl"


def _wheel_enabled() -> bool:
    return os.environ.get("RUNIMPACT_BOOK_WHEEL", "1").strip().lower() not in {"0", "false", "no"}


def _uses_rbds(nb_path: Path) -> bool:
    try:
        nb = json.loads(nb_path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return False
    code = "\n".join("".join(c.get("source", "")) for c in nb.get("cells", [])
                     if c.get("cell_type") == "code")
    return any(key in code for key in ("RBDS", "rbds", "load_forces", "data.stances",
                                       "mean_stance", "load_markers", "load_static"))


def run_note(docname: str, nb_path: Path, *, wheel: bool) -> nodes.Element:
    """The collapsed "Download and run this chapter" note of a notebook page."""
    stem = posixpath.basename(docname)
    here = posixpath.dirname(docname)
    nb_link = posixpath.relpath(f"{DOWNLOADS}/{stem}.ipynb", here or ".")
    whl = wheel_name()
    whl_link = posixpath.relpath(f"{DOWNLOADS}/{whl}", here or ".")
    note = nodes.admonition(classes=["runimpact-run", "dropdown", "tip"])
    note += nodes.title(text="Download and run this chapter")
    p = nodes.paragraph()
    p += nodes.Text("Download the notebook ")
    p += nodes.reference("", f"{stem}.ipynb", refuri=nb_link)
    p += nodes.Text(" (its exercises come without their solutions)")
    if wheel:
        p += nodes.Text(" and the library, ")
        p += nodes.reference("", whl, refuri=whl_link)
    p += nodes.Text(", into one folder. Then, in a terminal in that folder (Python 3.10 or newer):")
    note += p
    install = f'pip install "{whl}[lab]"' if wheel else \
        'pip install "path/to/runimpact[lab]"   # a clone of the repository'
    lines = ["python -m venv .venv",
             ". .venv/bin/activate        # Windows: .venv\\Scripts\\activate",
             install]
    if _uses_rbds(nb_path):
        lines.append('python -c "import runimpact.data; runimpact.data.download()"'
                     "   # the RBDS trials this chapter reads")
    lines.append(f"jupyter lab {stem}.ipynb")
    block = nodes.literal_block("\n".join(lines), "\n".join(lines))
    block["language"] = "bash"
    note += block
    tail = nodes.paragraph()
    tail += nodes.Text(
        "JupyterLab renders the chapter's MyST markup (exercises, math, references) through "
        "jupyterlab-myst, which the lab extra installs. Run the cells in order; each "
        "exercise's check cell tells you what is still wrong with your answer.")
    if _uses_rbds(nb_path):
        tail += nodes.Text(
            " The download puts the measured running trials (Fukuchi, Fukuchi & Duarte 2017, "
            "figshare doi:10.6084/m9.figshare.4543435) in your cache directory, checked against "
            "the record's checksums; to use a copy you already have, set RUNIMPACT_DATA to its "
            "folder instead.")
    note += tail
    return note


def _insert_run_note(app: Sphinx, doctree: nodes.document) -> None:
    docname = app.env.docname
    path = Path(app.env.doc2path(docname))
    if path.suffix != ".ipynb":
        return
    section = next(iter(doctree.findall(nodes.section)), None)
    if section is None:
        return
    idx = next((i for i, ch in enumerate(section.children) if isinstance(ch, nodes.title)), -1)
    section.insert(idx + 1, run_note(docname, path, wheel=app.config.runimpact_wheel))


def _build_wheel(dest: Path) -> Path:
    """``pip wheel --no-deps`` of a copy of the package's sources into ``dest``."""
    with tempfile.TemporaryDirectory() as tmp:
        t = Path(tmp)
        shutil.copy(_ROOT / "pyproject.toml", t)
        shutil.copy(_ROOT / "README.md", t)
        shutil.copytree(_ROOT / "src", t / "src", ignore=shutil.ignore_patterns(
            "__pycache__", "*.egg-info", "*.nbi", "*.nbc"))
        proc = subprocess.run(
            [sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "--no-build-isolation",
             "-w", str(t / "dist"), str(t)], capture_output=True, text=True, timeout=600)
        if proc.returncode != 0:
            raise RuntimeError(proc.stderr[-2000:] or proc.stdout[-2000:])
        built = next((t / "dist").glob("runimpact-*.whl"))
        dest.mkdir(parents=True, exist_ok=True)
        target = dest / wheel_name()
        shutil.copy(built, target)
        return target


def _on_build_finished(app: Sphinx, exception) -> None:
    if exception is not None or app.builder.format != "html":
        return
    from runimpact.book.exercises import student_notebook

    out = Path(app.outdir)
    downloads = out / DOWNLOADS
    downloads.mkdir(parents=True, exist_ok=True)
    config = getattr(app.env, "mystnb_config", None)
    glue_dir = Path(getattr(config, "output_folder", None) or out.parent / "jupyter_execute")
    for docname in sorted(app.env.found_docs):
        path = Path(app.env.doc2path(docname))
        if path.suffix != ".ipynb":
            continue
        # What the build glued for the chapter, pasted into the download's
        # Markdown (Jupyter does not render MyST's glue roles).
        glue_file = glue_dir / f"{docname}.glue.json"
        glue = json.loads(glue_file.read_text(encoding="utf-8")) if glue_file.is_file() else None
        nb = student_notebook(json.loads(path.read_text(encoding="utf-8")), glue=glue)
        text = json.dumps(nb, indent=1, ensure_ascii=False) + "\n"
        (downloads / f"{posixpath.basename(docname)}.ipynb").write_text(text, encoding="utf-8")
        source = out / "_sources" / f"{docname}.ipynb"
        if source.is_file():
            source.write_text(text, encoding="utf-8")
    if app.config.runimpact_wheel:
        try:
            _build_wheel(downloads)
        except (RuntimeError, OSError, StopIteration, subprocess.SubprocessError) as exc:
            logger.warning("runimpact: could not build the package's wheel for the book: %s", exc,
                           type="runimpact", subtype="wheel")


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



def _figure_options_on_images_only() -> None:
    """Give a code cell's ``mystnb.figure`` options (caption, name) to its image output only.

    myst-nb wraps *every* display output of a cell with figure metadata in a
    figure with the cell's name and caption, so a figure cell that also shows
    a table, or glues a number, gets the same target twice ("Duplicate
    explicit target name") and its ``{numref}`` breaks.  The figure belongs
    to the image: each output is rendered on its own, with the figure options
    only where the output holds an image (stream and error outputs are not
    wrapped by myst-nb anyway).  Two images in one figure cell still give the
    duplicate-target warning, as they should.
    """
    from myst_nb.sphinx_ import SphinxNbRenderer

    original = SphinxNbRenderer._render_nb_cell_code_outputs
    if getattr(original, "_runimpact_images_only", False):
        return

    def render(self, token, outputs):
        meta = token.meta.get("metadata") or {}
        cell_opts = meta.get("mystnb")
        if not (isinstance(cell_opts, dict) and "figure" in cell_opts):
            return original(self, token, outputs)
        plain = dict(meta)
        plain["mystnb"] = {k: v for k, v in cell_opts.items() if k != "figure"}
        try:
            for output in outputs:
                data = output.get("data", {}) if output.get("output_type") in (
                    "display_data", "execute_result") else {}
                image = any(str(k).startswith("image/") for k in data)
                token.meta["metadata"] = meta if image else plain
                original(self, token, [output])
        finally:
            token.meta["metadata"] = meta

    render._runimpact_images_only = True
    SphinxNbRenderer._render_nb_cell_code_outputs = render


def setup(app: Sphinx) -> dict:
    _figure_options_on_images_only()
    app.add_config_value("runimpact_solutions", _solutions_default(), "env", [bool])
    app.add_config_value("runimpact_wheel", _wheel_enabled(), "env", [bool])
    app.connect("doctree-read", _insert_run_note)
    app.connect("build-finished", _on_build_finished)
    app.connect("config-inited", _on_config_inited)
    app.connect("doctree-read", _on_doctree_read)
    app.connect("builder-inited", _on_builder_inited)
    app.connect("doctree-resolved", _on_doctree_resolved)
    app.connect("html-page-context", _on_html_page_context, priority=400)
    return {"version": "0.1", "parallel_read_safe": True, "parallel_write_safe": True}
