"""book/_ext/runimpact_book.py on a one-page book: exercises, solutions, downloads.

A small Sphinx project (myst-nb, sphinx-exercise, sphinx-togglebutton and the
book's extension) with one notebook in the book's exercise form is built
twice, normally and as the teacher's build (``RUNIMPACT_NO_SOLUTIONS=1``),
with no warning.  It checks that

* the solution's prose, code *and output* sit inside the collapsed solution
  (a ``dropdown`` admonition), the check's output outside it;
* the teacher's build removes all of the solution and keeps the exercise;
* every notebook page carries the "Download and run this chapter" note, and
  the notebook it links to (and the page source the download button serves)
  holds no solution, and shows the glued values in its statements (Jupyter
  does not render glue roles);
* a figure cell's caption and name go to its image alone, not to a table the
  same cell displays, so ``{numref}`` resolves.

About 20 s (two builds that execute a three-line notebook).
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parents[1]
ANSWER = "ANSWER-0.2350"

CONF = f"""
import sys
sys.path.insert(0, {str(ROOT / "book" / "_ext")!r})
extensions = ["myst_nb", "sphinx_togglebutton", "sphinx_design", "sphinx_exercise", "runimpact_book"]
myst_enable_extensions = ["colon_fence", "dollarmath"]
nb_execution_mode = "force"
numfig = True
html_theme = "sphinx_book_theme"
html_static_path = []
html_copy_source = True
runimpact_wheel = False
suppress_warnings = ["runimpact.assets"]
exclude_patterns = ["_build"]
"""


def _chapter() -> nbformat.NotebookNode:
    md, code = nbformat.v4.new_markdown_cell, nbformat.v4.new_code_cell
    nb = nbformat.v4.new_notebook()
    nb.cells = [
        code("from myst_nb import glue\nglue('ch_mass', '70.5 kg', display=False)\n"
             "glue('ch_k', 20000.0, display=False)", metadata={"tags": ["remove-cell"]}),
        md("# A chapter\n\n## Exercises\n\n::::{exercise} Contact time\n:label: ch-ex1\n\n"
           "Compute the contact time of a {glue:text}`ch_mass` runner on a "
           "{glue:text}`ch_k:.0f` N/m spring.\n\n"
           "**Your answer:** `tc` [s], checked to ±1e-6 s.\n::::"),
        code("tc = None  # [s]"),
        md("::::{solution-start} ch-ex1\n:class: dropdown\n::::\n\nSOLUTION-PROSE"),
        code(f"tc = 0.235\nprint('{ANSWER}')", metadata={"tags": ["solution"]}),
        md("::::{solution-end}\n::::"),
        code("from runimpact.book.exercises import check\n"
             "check('tc', tc, 0.235, unit='s', atol=1e-6)"),
        md("## A figure\n\n{numref}`fig-ch-curve` shows a curve; the table above it comes from the "
           "same cell."),
        code("import matplotlib.pyplot as plt\n"
             "from IPython.display import Markdown, display\n"
             "display(Markdown('| a | b |\\n|---|---|\\n| 1 | 2 |'))\n"
             "fig, ax = plt.subplots(figsize=(3, 2))\nax.plot([0, 1], [0, 1])\ndisplay(fig)\nplt.close(fig)",
             metadata={"mystnb": {"figure": {"caption": "FIGURE-CAPTION", "name": "fig-ch-curve"},
                                  "image": {"alt": "a straight line"}}}),
        md("## Summary\n\nDone."),
    ]
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    return nb


@pytest.fixture(scope="module")
def builds(tmp_path_factory):
    src = tmp_path_factory.mktemp("minibook")
    (src / "conf.py").write_text(CONF, encoding="utf-8")
    (src / "index.md").write_text("# Book\n\n```{toctree}\n:numbered:\nch\n```\n", encoding="utf-8")
    nbformat.write(_chapter(), src / "ch.ipynb")
    sphinx = Path(sys.executable).with_name("sphinx-build")
    out = {}
    for kind, extra in (("normal", {}), ("teacher", {"RUNIMPACT_NO_SOLUTIONS": "1"})):
        env = dict(os.environ, **extra)
        env.pop("RUNIMPACT_NO_SOLUTIONS", None) if kind == "normal" else None
        dest = src / "_build" / kind
        proc = subprocess.run([str(sphinx), "-q", "-E", "-b", "html", str(src), str(dest)],
                              env=env, capture_output=True, text=True, timeout=600)
        assert proc.returncode == 0, proc.stderr[-3000:]
        assert ": WARNING:" not in proc.stderr, proc.stderr[-3000:]
        out[kind] = dest
    return out


def _main(html: str) -> str:
    return html[html.find("<main"):html.find("</main>")]


def _solution_block(html: str) -> str:
    start = re.search(r'<div class="solution[^"]*dropdown[^"]*"', html)
    assert start, "no collapsed solution block"
    depth, i = 0, start.start()
    for m in re.finditer(r"<div\b|</div>", html[i:]):
        depth += 1 if m.group(0) == "<div" else -1
        if depth == 0:
            return html[i:i + m.end()]
    raise AssertionError("unbalanced solution block")


def test_solution_code_and_output_inside_the_collapsed_solution(builds):
    page = _main((builds["normal"] / "ch.html").read_text(encoding="utf-8"))
    block = _solution_block(page)
    assert "SOLUTION-PROSE" in block and "tc</span> <span class=\"o\">=</span> <span class=\"mf\">0.235" in block
    assert ANSWER in block, "the solution's output is not inside the solution"
    outside = page.replace(block, "")
    assert ANSWER not in outside and "SOLUTION-PROSE" not in outside
    assert "✓ tc [s]: within ±1e-6 s" in outside     # the check's output, outside
    assert 'class="exercise admonition"' in page


def test_teacher_build_removes_the_whole_solution(builds):
    page = _main((builds["teacher"] / "ch.html").read_text(encoding="utf-8"))
    assert ANSWER not in page and "SOLUTION-PROSE" not in page and "0.235</span>\n<span" not in page
    assert not re.search(r'class="[^"]*\bsolution\b', page)
    assert "Compute the contact time" in page and 'class="exercise admonition"' in page


def test_download_note_and_student_notebook(builds):
    html = builds["normal"]
    page = _main((html / "ch.html").read_text(encoding="utf-8"))
    assert "Download and run this chapter" in page
    text = re.sub(r"<[^>]+>", "", page)
    assert 'href="downloads/ch.ipynb"' in page and "jupyter lab ch.ipynb" in text
    assert "[lab]" in text
    for nb_path in (html / "downloads" / "ch.ipynb", html / "_sources" / "ch.ipynb"):
        nb = json.loads(nb_path.read_text(encoding="utf-8"))
        text = json.dumps(nb)
        assert "SOLUTION-PROSE" not in text and ANSWER not in text, nb_path
        assert "Compute the contact time" in text and "tc = None" in text and "check('tc'" in text
        # Jupyter does not render glue roles: the values the build glued are pasted.
        assert "a 70.5 kg runner on a 20000 N/m spring" in text, nb_path
        assert "{glue:text}" not in text, nb_path
    # The index page (Markdown) gets no note.
    assert "Download and run this chapter" not in (html / "index.html").read_text(encoding="utf-8")


def test_figure_options_go_to_the_image_only(builds):
    """A figure cell that also shows a table: one figure, its number resolved, the table outside."""
    page = _main((builds["normal"] / "ch.html").read_text(encoding="utf-8"))
    figures = re.findall(r'<figure[^>]*id="fig-ch-curve"', page)
    assert len(figures) == 1, figures
    assert page.count("FIGURE-CAPTION") == 1
    assert re.search(r'href="#fig-ch-curve"[^>]*>.*?Fig\. 1', page, re.S), "numref not resolved"
    fig = page[page.index('id="fig-ch-curve"'):]
    fig = fig[:fig.index("</figure>")]
    assert "<img" in fig and "a straight line" in fig and "<table" not in fig
