"""runimpact.book.exercises: checks that say what is wrong without giving the answer."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sm

from runimpact.book.exercises import CheckFailed, NotAnswered, check, check_that, tolerance_text

ANSWER = 0.2350312


def _message(exc_info) -> str:
    return str(exc_info.value)


def test_passes_within_tolerance(capsys):
    check("tc_closed", ANSWER + 5e-7, ANSWER, unit="s", atol=1e-6)
    out = capsys.readouterr().out
    assert "tc_closed [s]" in out and "±1e-6 s" in out and "0.235" not in out


@pytest.mark.parametrize("value, word", [(0.24, "too large"), (0.23, "too small")])
def test_failure_says_how_without_the_answer(value, word):
    with pytest.raises(CheckFailed) as e:
        check("tc_closed", value, ANSWER, unit="s", atol=1e-6)
    msg = _message(e)
    assert word in msg and "±1e-6 s" in msg and "tc_closed" in msg
    assert "0.235" not in msg and "0.2350" not in msg


def test_placeholder_is_not_answered():
    for blank in (None, ...):
        with pytest.raises(NotAnswered, match="not answered yet"):
            check("k", blank, 1.0, unit="N/m", rtol=1e-3)
    assert issubclass(NotAnswered, CheckFailed) and issubclass(CheckFailed, AssertionError)


def test_arrays_name_the_entries():
    expected = np.array([1.0, 2.0, 3.0])
    check("f", expected * (1 + 1e-10), expected, unit="Hz")
    with pytest.raises(CheckFailed, match=r"entries 1 \(from 0\)") as e:
        check("f", [1.0, 2.5, 3.0], expected, unit="Hz", rtol=1e-3)
    assert "2.0" not in _message(e)
    with pytest.raises(CheckFailed, match="shape"):
        check("f", [1.0, 2.0], expected, rtol=1e-3)
    with pytest.raises(CheckFailed, match="one number"):
        check("f", [1.0, 2.0], 1.0, rtol=1e-3)
    with pytest.raises(CheckFailed, match="not finite"):
        check("f", [1.0, np.nan, 3.0], expected, rtol=1e-3)
    with pytest.raises(CheckFailed, match="number"):
        check("f", "three", 3.0, rtol=1e-3)


def test_exact_bool_and_string():
    check("n", 0, 0, exact=True)
    check("has_root", False, False)
    with pytest.raises(CheckFailed, match="True or False"):
        check("has_root", 0, False)
    with pytest.raises(CheckFailed, match="not the expected value") as e:
        check("n", 3, 0, exact=True)
    assert "0" not in _message(e).replace("`n`", "")
    with pytest.raises(CheckFailed, match="string"):
        check("mode", 1, "bounce")


def test_symbolic_matrices_name_the_wrong_entries():
    k1, k2 = sm.symbols("k1 k2")
    ref = sm.Matrix([[k1 + k2, -k2], [-k2, k2]])
    check("K", sm.Matrix([[k2 + k1, -k2], [-k2, k2]]), ref)
    with pytest.raises(CheckFailed, match=r"\[1,2\]") as e:
        check("K", sm.Matrix([[k1 + k2, k2], [-k2, k2]]), ref)
    assert "k1" not in _message(e)
    with pytest.raises(CheckFailed, match="shape"):
        check("K", sm.Matrix([k1]), ref)
    with pytest.raises(CheckFailed, match="SymPy"):
        check("K", [[1, 2], [3, 4]], ref)


def test_check_that_and_bad_tolerances(capsys):
    check_that(1.5 < 1.8 < 2.5, "kvert_ratio lies between 1.5 and 2.5")
    assert "✓ kvert_ratio" in capsys.readouterr().out
    with pytest.raises(CheckFailed, match="not yet: kvert_ratio"):
        check_that(False, "kvert_ratio lies between 1.5 and 2.5")
    with pytest.raises(ValueError, match="rtol"):
        check("x", 1.0, 1.0, rtol=-1)
    with pytest.raises(ValueError, match="name"):
        check("", 1.0, 1.0)


def test_tolerance_text():
    assert tolerance_text(atol=1e-6, unit="s") == "±1e-6 s"
    assert tolerance_text(rtol=1e-3) == "a relative 0.001"
    assert tolerance_text(rtol=1e-9) == "a relative 1e-9"
    assert tolerance_text(atol=0.05, unit="%") == "±0.05 %"
    assert tolerance_text() == "exactly"


# ----------------------------------------------------------------------
# paste_glue: the values a build glued, pasted into a downloaded notebook
# ----------------------------------------------------------------------
def test_paste_glue_pastes_what_the_book_shows_and_leaves_the_rest():
    from runimpact.book.exercises import paste_glue, student_notebook
    glue = {"m": {"data": {"text/plain": "'70.5 kg'"}},
            "k": {"data": {"text/plain": "20000.0"}},
            "lines": {"data": {"text/plain": ["'a", " b'"]}},
            "fig": {"data": {"image/png": "..."}}}
    text = ("{glue:text}`m`, {glue:text}`k:.1f` N/m, {glue:text}`k`, {glue:text}`lines`, "
            "{glue:text}`fig`, {glue:text}`unknown`")
    assert paste_glue(text, glue) == ("70.5 kg, 20000.0 N/m, 20000.0, a b, {glue:text}`fig`, "
                                      "{glue:text}`unknown`")
    nb = {"cells": [{"cell_type": "markdown", "metadata": {}, "source": "mass {glue:text}`m`"},
                    {"cell_type": "code", "metadata": {}, "source": "x = '{glue:text}`m`'",
                     "outputs": [], "execution_count": None}],
          "metadata": {}, "nbformat": 4, "nbformat_minor": 5}
    out = student_notebook(nb, glue=glue)
    assert out["cells"][0]["source"] == "mass 70.5 kg"
    assert out["cells"][1]["source"] == "x = '{glue:text}`m`'"          # code is not touched
    assert nb["cells"][0]["source"] == "mass {glue:text}`m`"              # the input is unchanged
    assert student_notebook(nb)["cells"][0]["source"] == "mass {glue:text}`m`"
