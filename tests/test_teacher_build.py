"""The teacher's build: the book without exercise solutions.

Runs after the normal build (``scripts/test`` stage "built book"): builds the
book again with ``RUNIMPACT_NO_SOLUTIONS=1`` into a temporary directory,
reusing the jupyter-cache (no notebook executes again), and checks that every
solution block of the normal build is gone while the exercises remain.

It also checks the normal build: on a page whose exercises are in
sphinx-exercise's form, every solution cell (code and output) lies inside a
collapsed solution; and the book publishes each chapter's student notebook
(no solution) and the package's wheel under ``downloads/``.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
HTML = ROOT / "_build" / "html"
SOLUTION = re.compile(r'class="[^"]*\b(?:tag_)?solution\b')

pytestmark = pytest.mark.book


def _pages_with_solutions():
    pages = {}
    for page in sorted((HTML / "book").glob("*.html")):
        n = len(SOLUTION.findall(page.read_text(encoding="utf-8")))
        if n:
            pages[page.name] = n
    return pages


@pytest.fixture(scope="module")
def teacher_html(tmp_path_factory):
    if not (HTML / "book").is_dir():
        pytest.skip("build the book first (scripts/build-book)")
    out = tmp_path_factory.mktemp("teacher")
    env = dict(os.environ, RUNIMPACT_NO_SOLUTIONS="1", RUNIMPACT_EXPLORER_JS="external")
    jb = Path(sys.executable).with_name("jupyter-book")
    proc = subprocess.run([str(jb), "build", str(ROOT), "--path-output", str(out), "-W", "-n", "--keep-going"],
                          cwd=ROOT, env=env, capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert "Executing notebook" not in proc.stdout, "the teacher's build re-executed notebooks"
    return out / "_build" / "html"


def test_normal_build_has_solutions():
    pages = _pages_with_solutions()
    assert "one-body-models.html" in pages and "eom.html" in pages, pages


def _blocks(html: str, start: re.Pattern) -> list[tuple[int, int]]:
    """Spans of the <div> elements whose opening tag matches ``start``."""
    spans = []
    for m in start.finditer(html):
        depth = 0
        for t in re.finditer(r"<div\b|</div>", html[m.start():]):
            depth += 1 if t.group(0) == "<div" else -1
            if depth == 0:
                spans.append((m.start(), m.start() + t.end()))
                break
    return spans


def test_solution_cells_inside_collapsed_solutions():
    if not (HTML / "book").is_dir():
        pytest.skip("build the book first (scripts/build-book)")
    new_form = 0
    for page in sorted((HTML / "book").glob("*.html")):
        html = page.read_text(encoding="utf-8")
        solutions = _blocks(html, re.compile(r'<div class="solution[^"]*\bdropdown\b'))
        if not solutions:
            continue
        new_form += 1
        for m in re.finditer(r'<div class="cell tag_solution', html):
            assert any(a <= m.start() < b for a, b in solutions), (
                f"{page.name}: a solution cell (code and output) outside the collapsed solution")
    if not new_form:
        pytest.skip("no chapter in sphinx-exercise's form yet")


def test_downloads_hold_no_solutions():
    if not (HTML / "book").is_dir():
        pytest.skip("build the book first (scripts/build-book)")
    chapters = sorted((ROOT / "book").glob("*.ipynb"))
    for nb_path in chapters:
        student = HTML / "downloads" / nb_path.name
        assert student.is_file(), f"no student notebook {student}"
        nb = json.loads(student.read_text(encoding="utf-8"))
        tags = [t for c in nb["cells"] for t in c.get("metadata", {}).get("tags", [])]
        text = json.dumps(nb)
        assert "solution" not in tags and "{solution-start}" not in text, student
        assert "{admonition} Solution" not in text, student
        # Jupyter does not render glue roles: every value the build glued is pasted.
        roles = [m for c in nb["cells"] if c["cell_type"] == "markdown"
                 for m in re.findall(r"\{glue:text\}`[^`]*`", "".join(c["source"]))]
        assert not roles, (student, roles[:5])
        page = HTML / "book" / (nb_path.stem + ".html")
        if page.is_file():
            assert "Download and run this chapter" in page.read_text(encoding="utf-8"), page
    assert list((HTML / "downloads").glob("runimpact-*-py3-none-any.whl")), "no wheel in downloads/"


def test_teacher_build_has_no_solutions_but_keeps_exercises(teacher_html):
    built = {p.name for p in (teacher_html / "book").glob("*.html")}
    checked = [name for name in _pages_with_solutions() if name in built]   # skip stale pages
    assert {"one-body-models.html", "eom.html"} <= set(checked), checked
    for name in checked:
        text = (teacher_html / "book" / name).read_text(encoding="utf-8")
        assert not SOLUTION.search(text), f"{name}: a solution survived the teacher's build"
        assert "Exercise" in text, f"{name}: the exercises disappeared too"
    # Page sources (which contain the solutions) are not published.
    assert not list((teacher_html / "_sources").rglob("*.ipynb"))
