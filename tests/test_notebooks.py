"""The chapters as committed: no outputs, and every solution hidden until asked for.

Exercises are written in sphinx-exercise's form (see
:mod:`runimpact.book.exercises`): a labelled ``{exercise}`` whose statement
names every variable its checks compare (with unit and tolerance, e.g. a
``**Your answer:**`` line), a placeholder cell, the solution's prose *and code cells*
between ``{solution-start}`` and ``{solution-end}`` (a collapsed dropdown
that holds the code and its output; the teacher's build removes it), and
check cells that use ``runimpact.book.exercises``.

Chapters still in the older form (a Markdown ``{admonition} Solution``
dropdown, then code cells tagged ``solution`` + ``hide-cell``) are accepted
with the older rules until they are converted; a chapter may not mix the
two forms.  Set ``RUNIMPACT_EXERCISE_FORM=new`` to require the new form
everywhere (once every chapter has been converted this becomes the default).
"""

from __future__ import annotations

import ast
import json
import os
import re
from pathlib import Path

import pytest

from runimpact.book.exercises import exercises_of, student_notebook

BOOK = Path(__file__).resolve().parents[1] / "book"
NOTEBOOKS = sorted(BOOK.glob("*.ipynb"))
OLD_SOLUTION = re.compile(r"^:{3,}\{(?:admonition|dropdown)\} Solution", re.M)


def _any_new_form() -> bool:
    return any(exercises_of(json.loads(p.read_text(encoding="utf-8"))) for p in NOTEBOOKS)


# Once one chapter is in the new form, every chapter must be.
REQUIRE_NEW = (os.environ.get("RUNIMPACT_EXERCISE_FORM", "").strip().lower() == "new"
               or _any_new_form())


def _nb(path):
    return json.loads(path.read_text(encoding="utf-8"))


def _src(cell):
    s = cell.get("source", "")
    return "".join(s) if isinstance(s, list) else s


def _tags(cell):
    return cell.get("metadata", {}).get("tags", [])


def _form(nb):
    old = any(c["cell_type"] == "markdown" and OLD_SOLUTION.search(_src(c)) for c in nb["cells"])
    new = bool(exercises_of(nb))
    return {(False, False): None, (True, False): "old", (False, True): "new",
            (True, True): "mixed"}[(old, new)]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_committed_without_outputs(path):
    nb = _nb(path)
    for i, c in enumerate(nb["cells"]):
        if c["cell_type"] == "code":
            assert c.get("outputs") == [] and c.get("execution_count") is None, f"cell {i}"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_exercise_form(path):
    nb = _nb(path)
    form = _form(nb)
    assert form != "mixed", f"{path.name} mixes the old and the new exercise form"
    if REQUIRE_NEW:
        assert form != "old", f"{path.name} is still in the old exercise form"
    if form == "old":
        # Old form: a solution cell's code *and* output fold behind a toggle.
        for i, c in enumerate(nb["cells"]):
            if "solution" in _tags(c):
                assert "hide-cell" in _tags(c), f"{path.name} cell {i}: solution without hide-cell"


def _names_loaded(code):
    try:
        tree = ast.parse(code)
    except SyntaxError:
        return set()
    return {n.id for n in ast.walk(tree) if isinstance(n, ast.Name)}


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_new_form_exercises(path):
    nb = _nb(path)
    if _form(nb) != "new":
        pytest.skip("no exercise in the new form")
    cells = nb["cells"]
    exercises = exercises_of(nb)
    labels = [e["label"] for e in exercises]
    assert len(set(labels)) == len(labels), f"repeated exercise labels {labels}"
    in_solution = {i for e in exercises for i in e["solution"]}
    imports_helpers = any(re.search(r"runimpact\.book(\.exercises| import exercises)", _src(c))
                          for c in cells if c["cell_type"] == "code")
    for i, c in enumerate(cells):
        if c["cell_type"] == "code" and "solution" in _tags(c):
            assert i in in_solution, f"{path.name} cell {i}: a solution cell outside a solution block"
    for e in exercises:
        where = f"{path.name} {e['label']}"
        assert e["label"].startswith(path.stem + "-"), f"{where}: label should start with the chapter"
        assert e["solution"], f"{where}: no solution"
        for i in e["solution"][1:-1]:
            c = cells[i]
            assert c["cell_type"] == "markdown" or "solution" in _tags(c), (
                f"{where}: code cell {i} inside the solution is not tagged solution")
            assert "hide-cell" not in _tags(c), (
                f"{where}: cell {i} needs no hide-cell inside the collapsed solution")
        assert e["checks"], f"{where}: no check cell after the solution"
        check_code = "\n".join(_src(cells[i]) for i in e["checks"])
        assert re.search(r"\bcheck(_that|_answer)?\(", check_code) and imports_helpers, (
            f"{where}: the checks do not use runimpact.book.exercises' check/check_that")
        assert not re.search(r"^\s*assert\b", check_code, re.M), (
            f"{where}: a bare assert in a check cell fails without saying what is wrong")
        statement = _src(cells[e["statement"]])
        subjects = re.findall(r"check(?:_answer)?\(\s*['\"](\w+)['\"]", check_code)
        for name in subjects:
            assert f"`{name}`" in statement, (
                f"{where}: the statement does not name `{name}`, which the check compares")


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_student_notebook_has_no_solution(path):
    """What a student downloads: statements, placeholders and checks, no solution."""
    nb = _nb(path)
    student = student_notebook(nb)
    text = json.dumps(student)
    assert not OLD_SOLUTION.search("\n".join(_src(c) for c in student["cells"]))
    assert "{solution-start}" not in text and "{solution-end}" not in text
    assert not [c for c in student["cells"] if "solution" in _tags(c)]
    solutions = [c for c in nb["cells"] if "solution" in _tags(c)]
    for c in solutions:
        assert _src(c) not in [_src(s) for s in student["cells"]]
    # Every exercise statement survives.
    assert len(exercises_of(student)) == len(exercises_of(nb))


# ---------------------------------------------------------------------------
# Numbers in the prose: glued, never typed (chapters whose study module says
# which catalogue values the prose quotes, ``prose_values()``)
# ---------------------------------------------------------------------------

GLUED_PROSE = {"eom": "runimpact.studies.eom", "two-three-body": "runimpact.studies.two_three_body"}
_GLUE_ROLE = re.compile(r"\{glue:text\}`([^`]+)`")


def _glued_names(nb):
    """Regexes of the names a chapter's code cells glue (glue_text literals, f-string
    placeholders as wildcards; glue_targets ids with their parts)."""
    from runimpact.book.report import published_parts

    code = "\n".join(_src(c) for c in nb["cells"] if c["cell_type"] == "code")
    out = []
    for lit in re.findall(r"glue_text\(\s*f?[\"']([^\"']+)[\"']", code):
        out.append(re.compile("".join(".+" if part.startswith("{") else re.escape(part)
                                      for part in re.split(r"(\{[^}]*\})", lit) if part) + "$"))
    for call in re.findall(r"glue_targets\(\s*\[([^\]]*)\]", code):
        for tid in re.findall(r"[\"']([^\"']+)[\"']", call):
            for part in published_parts(tid):
                out.append(re.compile(re.escape(f"{tid}.{part}" if part else tid) + "$"))
    return out


@pytest.mark.parametrize("doc", sorted(GLUED_PROSE))
def test_prose_numbers_are_glued(doc):
    import importlib

    nb = _nb(BOOK / f"{doc}.ipynb")
    values = importlib.import_module(GLUED_PROSE[doc]).prose_values()
    code = "\n".join(_src(c) for c in nb["cells"] if c["cell_type"] == "code")
    assert "prose_values()" in code, f"{doc}: the chapter does not glue its prose_values()"
    markdown = "\n".join(_src(c) for c in nb["cells"] if c["cell_type"] == "markdown")
    used = set(_GLUE_ROLE.findall(markdown))
    glued = _glued_names(nb)
    missing = sorted(n for n in used if n not in values and not any(p.match(n) for p in glued))
    assert not missing, f"{doc}: pasted but never glued: {missing}"
    unused = sorted(set(values) - used)
    assert not unused, f"{doc}: prose_values() the prose never pastes: {unused}"
    # The catalogue's values with a decimal point are not typed beside the glue.
    bare = _GLUE_ROLE.sub("", markdown)
    typed = sorted({v for v in values.values()
                    if "." in v and len(v) >= 4 and re.search(rf"(?<![\d.]){re.escape(v)}(?![\d])", bare)})
    assert not typed, f"{doc}: catalogue values typed in the prose: {typed}"
