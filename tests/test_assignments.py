"""The assignment pack (scripts/make-assignments): otter-grader scores what it should.

For one chapter (``eom``: four exercises, SymPy only, no data) the pack is
generated into a temporary directory and graded with otter's
non-containerised grader (``otter.api.grade_submission``, what ``otter run``
does) three times:

* the solution key scores full marks;
* the blank student notebook scores zero;
* the key with one planted wrong answer (exercise 2's checked variable
  changed after its solution) loses exactly that exercise's point, and no
  other.

Each grading executes the chapter (about 20-40 s on the 2-core machine), so
the test runs in the "built book" stage of ``scripts/test`` (marker ``book``).
``RUNIMPACT_ASSIGNMENT_BOOK`` points it at another folder of chapters.
"""

from __future__ import annotations

import importlib.machinery
import importlib.util
import json
import os
import re
from pathlib import Path

import pytest

from runimpact.book.exercises import exercises_of

ROOT = Path(__file__).resolve().parents[1]
BOOK = Path(os.environ.get("RUNIMPACT_ASSIGNMENT_BOOK") or ROOT / "book")
CHAPTER = "eom"

pytestmark = [pytest.mark.book, pytest.mark.slow]


def _make_assignments():
    loader = importlib.machinery.SourceFileLoader("make_assignments",
                                                  str(ROOT / "scripts" / "make-assignments"))
    spec = importlib.util.spec_from_loader("make_assignments", loader)
    mod = importlib.util.module_from_spec(spec)
    loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def pack(tmp_path_factory):
    pytest.importorskip("otter")
    chapter = BOOK / f"{CHAPTER}.ipynb"
    if not exercises_of(json.loads(chapter.read_text(encoding="utf-8"))):
        pytest.skip(f"{chapter.name} is not in sphinx-exercise's form yet")
    out = tmp_path_factory.mktemp("assignments")
    summary = _make_assignments().build(chapter, out)
    return out / CHAPTER, summary


def _grade(path: Path, pack_dir: Path):
    import otter.api

    zip_path = pack_dir / "autograder" / f"{CHAPTER}-autograder.zip"
    results = otter.api.grade_submission(str(path), str(zip_path), quiet=True)
    return {name: (r.score, r.possible) for name, r in results.results.items()}, results


def test_pack_contents(pack):
    base, summary = pack
    student = json.loads((base / "student" / f"{CHAPTER}.ipynb").read_text(encoding="utf-8"))
    text = json.dumps(student)
    assert "{solution-start}" not in text
    assert not [c for c in student["cells"] if "solution" in c.get("metadata", {}).get("tags", [])]
    assert "otter.Notebook" in text
    labels = list(summary["exercises"])
    assert labels and all(f"grader.check({label!r})" in text for label in labels)
    assert sorted(p.stem for p in (base / "student" / "tests").glob("*.py")) == sorted(labels)
    assert (base / "autograder" / f"{CHAPTER}-autograder.zip").is_file()


def test_solution_scores_full_marks(pack):
    base, summary = pack
    scores, res = _grade(base / "solution" / f"{CHAPTER}.ipynb", base)
    assert set(scores) == set(summary["exercises"])
    assert all(s == p == 1 for s, p in scores.values()), scores
    assert res.total == res.possible == len(summary["exercises"])


def test_blank_student_notebook_scores_zero(pack):
    base, summary = pack
    scores, res = _grade(base / "student" / f"{CHAPTER}.ipynb", base)
    assert set(scores) == set(summary["exercises"])
    assert res.total == 0 and res.possible == len(summary["exercises"]), scores


def test_planted_wrong_answer_loses_exactly_its_points(pack, tmp_path):
    import nbformat

    base, summary = pack
    key = json.loads((base / "solution" / f"{CHAPTER}.ipynb").read_text(encoding="utf-8"))
    ex = exercises_of(key)[1]
    statement = "".join(key["cells"][ex["statement"]]["source"])
    # The first variable the statement asks for.
    name = re.search(r"\*\*Your answer:\*\*\s*`(\w+)`", statement).group(1)
    wrong = nbformat.v4.new_code_cell(f"{name} = {name} * 1.37 + 1.0   # planted wrong answer",
                                      metadata={"tags": ["solution"]})
    key["cells"].insert(ex["solution"][-1], json.loads(json.dumps(wrong)))
    planted = base / "solution" / "planted.ipynb"
    planted.write_text(json.dumps(key), encoding="utf-8")
    scores, res = _grade(planted, base)
    lost = {k for k, (s, p) in scores.items() if s < p}
    assert lost == {ex["label"]}, scores
    assert res.total == res.possible - 1
