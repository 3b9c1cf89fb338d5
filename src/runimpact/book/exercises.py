"""Checks for the book's exercises: say what is wrong, never print the answer.

An exercise names the variable to assign, its unit and the tolerance of its
check; the check cell after it calls :func:`check` with the same name, unit
and tolerance, so the statement and the check cannot disagree::

    from runimpact.book.exercises import check
    check("tc_closed", tc_closed, r_ex.stance_time, unit="s", atol=1e-6)

A check that passes prints one line (``✓ tc_closed [s]: within ±1e-6 s``).
One that fails raises :class:`CheckFailed` (an :class:`AssertionError`, so
nbval, pytest and otter-grader's tests treat it as a failed test) with a
message that says what is wrong: not answered yet, wrong type or shape, not
finite, too large or too small, which entries are off, or which entries of a
symbolic matrix differ.  The message never contains the expected value.

:func:`check_that` is the check of a condition that is not a comparison with
one expected value (a range, a property of several answers); its message is
the statement of what should hold.

:func:`tolerance_text` renders a tolerance the way checks and statements
print it.

Exercises in a notebook
-----------------------
A chapter writes an exercise in sphinx-exercise's form: a Markdown cell with
``::::{exercise}`` and ``:label: <chapter>-exN`` (the statement, with the
answer's name, unit and tolerance), a placeholder code cell (``name = None``),
the solution between ``::::{solution-start} <label>`` and
``::::{solution-end}`` (prose, and code cells tagged ``solution``, which the
collapsed solution holds with their output), and the check cells.
:func:`exercises_of` finds them; :func:`student_notebook` removes every
solution (the notebook a student downloads, and the assignment pack's).
"""

from __future__ import annotations

import math
from numbers import Number
from typing import Any

import numpy as np

__all__ = ["CheckFailed", "NotAnswered", "check", "check_that", "tolerance_text",
           "student_notebook", "paste_glue", "exercises_of", "run_check"]


class CheckFailed(AssertionError):
    """An exercise's answer does not pass its check (the message says why)."""


class NotAnswered(CheckFailed):
    """An exercise's answer is still the placeholder (``None`` or ``...``)."""


def _num(x: float) -> str:
    """A tolerance as a reader writes it: 1e-6, 0.05, 2."""
    if x == 0:
        return "0"
    if abs(x) >= 1e-3 and abs(x) < 1e5:
        return f"{x:.6g}"
    mant, exp = f"{x:.3e}".split("e")
    mant = mant.rstrip("0").rstrip(".")
    return f"{mant}e{int(exp)}"


def tolerance_text(rtol: float | None = None, atol: float | None = None, unit: str = "") -> str:
    """A tolerance in words: ``"±1e-6 s"``, ``"a relative 1e-3"``, ``"exactly"``.

    Parameters
    ----------
    rtol : float, optional
        Relative tolerance [-].
    atol : float, optional
        Absolute tolerance, in the answer's unit.
    unit : str, optional
        The answer's unit, e.g. ``"N/m"``.

    Returns
    -------
    str
    """
    parts = []
    if atol:
        parts.append(f"±{_num(atol)}" + (f" {unit}" if unit and unit != "-" else ""))
    if rtol:
        parts.append(f"a relative {_num(rtol)}")
    return " or ".join(parts) if parts else "exactly"


def _label(name: str, unit: str) -> str:
    return f"`{name}`" + (f" [{unit}]" if unit else "")


def _is_symbolic(x: Any) -> bool:
    mod = type(x).__module__ or ""
    return mod.startswith("sympy")


def _ok(name: str, unit: str, how: str) -> None:
    print(f"✓ {name}" + (f" [{unit}]" if unit else "") + f": {how}")


def _check_symbolic(name: str, value, expected, unit: str) -> None:
    import sympy as sm

    if not _is_symbolic(value):
        raise CheckFailed(f"{_label(name, unit)} should be a SymPy expression or Matrix, "
                          f"not {type(value).__name__}")
    exp_shape = getattr(expected, "shape", None)
    val_shape = getattr(value, "shape", None)
    if exp_shape != val_shape:
        what = f"shape {val_shape}" if val_shape is not None else "a scalar expression"
        want = f"shape {exp_shape}" if exp_shape is not None else "a scalar expression"
        raise CheckFailed(f"{_label(name, unit)} has {what}; it should have {want}")
    if exp_shape is None:
        if sm.simplify(value - expected) != 0:
            raise CheckFailed(f"{_label(name, unit)} is not equivalent to the expected expression")
        _ok(name, unit, "equivalent to the expected expression")
        return
    wrong = [(i, j) for i in range(exp_shape[0]) for j in range(exp_shape[1])
             if sm.simplify(value[i, j] - expected[i, j]) != 0]
    if wrong:
        where = ", ".join(f"[{i + 1},{j + 1}]" for i, j in wrong[:8])
        more = f" and {len(wrong) - 8} more" if len(wrong) > 8 else ""
        raise CheckFailed(f"{_label(name, unit)}: entries {where}{more} (row, column, from 1) "
                          "are not the expected ones")
    _ok(name, unit, "every entry equivalent to the expected one")


def check(name: str, value: Any, expected: Any, *, unit: str = "", rtol: float | None = None,
          atol: float | None = None, exact: bool = False) -> None:
    """Check an exercise's answer against the expected value, without revealing it.

    Parameters
    ----------
    name : str
        The variable the exercise asks for, e.g. ``"tc_closed"`` (used in
        the messages).
    value : object
        The reader's answer (the variable's value).
    expected : object
        The value to compare with: a number, an array, a bool, a string, or
        a SymPy expression or Matrix (compared entry by entry after
        simplification).
    unit : str, optional
        The answer's unit as the statement gives it, e.g. ``"N/m"``, ``"-"``.
    rtol : float, optional
        Relative tolerance [-] (``|value - expected| <= atol + rtol |expected|``).
    atol : float, optional
        Absolute tolerance, in ``unit``.  With neither tolerance a number
        must agree to a relative 1e-9.
    exact : bool, optional
        Compare with ``==`` (integers, bools, strings, counts).

    Raises
    ------
    NotAnswered
        If ``value`` is ``None`` or ``...`` (the placeholder).
    CheckFailed
        If the answer does not pass (the message says how, not the value
        expected).
    ValueError
        If a tolerance is negative or not finite (a mistake in the check).
    """
    if not isinstance(name, str) or not name:
        raise ValueError(f"name must be the answer's variable name, got {name!r}")
    for tol_name, tol in (("rtol", rtol), ("atol", atol)):
        if tol is not None and (not isinstance(tol, Number) or not math.isfinite(tol) or tol < 0):
            raise ValueError(f"{tol_name} must be a finite number >= 0, got {tol!r}")
    if value is None or value is Ellipsis:
        raise NotAnswered(f"{_label(name, unit)} is not answered yet: assign your answer to "
                          f"{name} in the cell above, then run this check again")
    if _is_symbolic(expected):
        _check_symbolic(name, value, expected, unit)
        return
    if exact or isinstance(expected, (bool, np.bool_, str)):
        if isinstance(expected, (bool, np.bool_)) and not isinstance(value, (bool, np.bool_)):
            raise CheckFailed(f"{_label(name, unit)} should be True or False, "
                              f"not {type(value).__name__}")
        if isinstance(expected, str) and not isinstance(value, str):
            raise CheckFailed(f"{_label(name, unit)} should be a string, not {type(value).__name__}")
        try:
            same = bool(np.all(np.asarray(value == expected)))
        except Exception:                     # noqa: BLE001 - incomparable types
            same = False
        if not same:
            raise CheckFailed(f"{_label(name, unit)} is not the expected value")
        _ok(name, unit, "correct")
        return
    try:
        v = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise CheckFailed(f"{_label(name, unit)} should be a number or an array of numbers, "
                          f"not {type(value).__name__}") from None
    e = np.asarray(expected, dtype=float)
    if v.shape != e.shape:
        if e.ndim == 0:
            raise CheckFailed(f"{_label(name, unit)} should be one number, not an array of shape "
                              f"{v.shape}")
        raise CheckFailed(f"{_label(name, unit)} has shape {v.shape}; it should have shape "
                          f"{e.shape}")
    if not np.all(np.isfinite(v)):
        raise CheckFailed(f"{_label(name, unit)} is not finite (NaN or infinite)")
    if rtol is None and atol is None:
        rtol = 1e-9
    tol = (atol or 0.0) + (rtol or 0.0) * np.abs(e)
    bad = np.abs(v - e) > tol
    how = tolerance_text(rtol, atol, unit)
    if np.any(bad):
        if e.ndim == 0:
            side = "too large" if float(v) > float(e) else "too small"
            raise CheckFailed(f"{_label(name, unit)} = {float(v):.6g} is {side}: it is not within "
                              f"{how} of the expected value")
        idx = [tuple(int(i) for i in ix) for ix in np.argwhere(bad)]
        where = ", ".join(str(i[0]) if len(i) == 1 else str(list(i)) for i in idx[:8])
        more = f" and {len(idx) - 8} more" if len(idx) > 8 else ""
        raise CheckFailed(f"{_label(name, unit)}: entries {where}{more} (from 0) are not within "
                          f"{how} of the expected values")
    _ok(name, unit, f"within {how}")


def check_that(condition: Any, message: str) -> None:
    """Check a condition on the answers; ``message`` says what should hold.

    Parameters
    ----------
    condition : bool-like
        The condition, evaluated.
    message : str
        What the condition means, e.g. ``"kvert_ratio lies between 1.5 and 2.5"``.

    Raises
    ------
    CheckFailed
        If ``condition`` is false (``"not yet: <message>"``).
    """
    try:
        ok = bool(np.all(condition))
    except Exception as exc:                  # noqa: BLE001
        raise CheckFailed(f"cannot evaluate the check ({exc}); it expects: {message}") from None
    if not ok:
        raise CheckFailed(f"not yet: {message}")
    print(f"✓ {message}")


# ---------------------------------------------------------------------------
# exercises in a notebook
# ---------------------------------------------------------------------------

import re as _re

_EXERCISE = _re.compile(r"^(:{3,})\{exercise\}[^\n]*\n(?::[a-z-]+:[^\n]*\n)*?:label:\s*(\S+)", _re.M)
_SOL_START = _re.compile(r"^(:{3,})\{solution-start\}\s*(\S+)", _re.M)
_SOL_END = _re.compile(r"^(:{3,})\{solution-end\}", _re.M)
_OLD_SOLUTION = _re.compile(
    r"^(?P<fence>:{3,})\{(?:admonition|dropdown)\} Solution[^\n]*\n(?:.*?\n)??^(?P=fence)[ \t]*$\n?",
    _re.M | _re.S)


def _src(cell) -> str:
    s = cell.get("source", "")
    return "".join(s) if isinstance(s, list) else s


def _tags(cell) -> list:
    return list(cell.get("metadata", {}).get("tags", []))


def exercises_of(nb: dict) -> list[dict]:
    """The exercises of a notebook in sphinx-exercise's form.

    Parameters
    ----------
    nb : dict
        The notebook (nbformat 4 JSON as a dict).

    Returns
    -------
    list of dict
        One per exercise, in order: ``label``, ``statement`` (cell index),
        ``solution`` (indices of the cells from ``solution-start`` to
        ``solution-end``, inclusive), ``checks`` (indices of the code cells
        after the solution, up to the next Markdown cell).

    Raises
    ------
    ValueError
        If a solution has no end, or names no exercise of the notebook.
    """
    cells = nb["cells"]
    found: list[dict] = []
    by_label: dict[str, dict] = {}
    i = 0
    while i < len(cells):
        c = cells[i]
        text = _src(c) if c["cell_type"] == "markdown" else ""
        m = _EXERCISE.search(text)
        if m:
            ex = {"label": m.group(2), "statement": i, "solution": [], "checks": []}
            found.append(ex)
            by_label[ex["label"]] = ex
        s = _SOL_START.search(text)
        if s:
            label = s.group(2)
            if label not in by_label:
                raise ValueError(f"cell {i}: solution-start {label!r} names no exercise above it")
            j = i
            while j < len(cells) and not (cells[j]["cell_type"] == "markdown"
                                          and _SOL_END.search(_src(cells[j]))):
                j += 1
            if j == len(cells):
                raise ValueError(f"cell {i}: solution of {label!r} has no solution-end")
            by_label[label]["solution"] = list(range(i, j + 1))
            k = j + 1
            while k < len(cells) and cells[k]["cell_type"] == "code":
                by_label[label]["checks"].append(k)
                k += 1
            i = j + 1
            continue
        i += 1
    return found


_GLUE_TEXT = _re.compile(r"\{glue:text\}`([^`:]+)(?::([^`]*))?`")


def _plain_text(text: str, fmt: str) -> str:
    """A glued ``text/plain`` as the book pastes it (myst-nb's formatting when present)."""
    try:
        from myst_nb.core.variables import format_plain_text
    except ImportError:
        import ast
        try:
            value = ast.literal_eval(text)
        except (SyntaxError, ValueError):
            value = text
        return format(value, fmt) if fmt else str(value)
    return format_plain_text(text, fmt)


def paste_glue(text: str, glue: dict) -> str:
    """``text`` with each ``{glue:text}`name``` replaced by the value the book pastes there.

    A downloaded notebook is read in Jupyter, which does not know MyST's
    glue roles: a statement such as "the stiffness {glue:text}`k` ..." would
    show the role instead of the number.  ``glue`` is what the book's build
    glued for the chapter (name -> output, as myst-nb stores it in its
    ``<chapter>.glue.json``: ``{"data": {"text/plain": ...}}``).  Roles
    whose name is not in ``glue``, or whose value has no text, are left as
    they are.
    """
    def paste(match):
        out = glue.get(match.group(1))
        data = out.get("data", {}) if isinstance(out, dict) else {}
        if "text/plain" not in data:
            return match.group(0)
        plain = data["text/plain"]
        return _plain_text("".join(plain) if isinstance(plain, list) else plain,
                           match.group(2) or "")
    return _GLUE_TEXT.sub(paste, text)


def student_notebook(nb: dict, glue: dict | None = None) -> dict:
    """A copy of ``nb`` without solutions: what a student downloads.

    Removes the cells from each ``solution-start`` to its ``solution-end``
    (the solution's prose and code), every other code cell tagged
    ``solution``, and Markdown solution dropdowns of the older form
    (``:::{admonition} Solution``).  Outputs are cleared.  Everything else,
    the statements, the placeholder cells and the checks, is kept.

    Parameters
    ----------
    nb : dict
        The notebook (nbformat 4 JSON as a dict); not changed.
    glue : dict, optional
        The values the book's build glued for this chapter (see
        :func:`paste_glue`): pasted into the Markdown, so that the
        statements read as in the book.

    Returns
    -------
    dict
    """
    import copy

    out = copy.deepcopy(nb)
    drop: set[int] = set()
    for ex in exercises_of(out):
        drop.update(ex["solution"])
    cells = []
    for i, c in enumerate(out["cells"]):
        if i in drop or (c["cell_type"] == "code" and "solution" in _tags(c)):
            continue
        if c["cell_type"] == "markdown":
            text = _OLD_SOLUTION.sub("", _src(c))
            if not text.strip():
                continue
            c["source"] = paste_glue(text, glue) if glue else text
        else:
            c["outputs"] = []
            c["execution_count"] = None
        cells.append(c)
    out["cells"] = cells
    return out


def run_check(code: str, namespace: dict) -> bool:
    """Run an exercise's check cells in ``namespace`` (an autograder's test).

    The checks' printed lines are swallowed; a failing check raises as in
    the notebook, so the autograder shows its message.

    Parameters
    ----------
    code : str
        The source of the exercise's check cells.
    namespace : dict
        The notebook's global variables (the student's answers).

    Returns
    -------
    bool
        True when every check passed.
    """
    import contextlib
    import io

    with contextlib.redirect_stdout(io.StringIO()):
        exec(compile(code, "<exercise check>", "exec"), namespace)   # noqa: S102 - the book's own checks
    return True
