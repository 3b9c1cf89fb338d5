"""Find a published or computed number typed again in a chapter or a study module.

Each number the book quotes has one source (a row of the targets table, a
library constant, the cell that computes it); the prose glues it
(``{glue:text}``) and the code reads it.  The tests of the chapters look for
the numbers typed out instead, with this module:

* :func:`number`, :func:`value_range` and :func:`target_patterns` build the
  regular expressions of a number, a range and a target's printed value as
  prose or code would print them;
* :func:`typed` searches a notebook's Markdown (prose, figure captions and
  alt texts, without the roles that hold names: glue, citations, references)
  and/or its code cells; :func:`typed_in_text` one text (a study module);
* :func:`typed_floats` finds the float literals of code equal to given values
  (``0.46`` or ``4.6e-1`` alike);
* :func:`other_targets_table` and :func:`run_with_targets` prove that a
  module reads a value: another targets table gives it other values.

Every search returns a list of :class:`Hit`, empty when nothing is typed.
"""

from __future__ import annotations

import csv
import io
import json
import re
import subprocess
import sys
import tokenize
from pathlib import Path
from typing import Iterable, Mapping, NamedTuple, Sequence

from runimpact.book import scorecard

#: Roles whose argument is a name, not text (``{glue:text}`tl.phase` ``, ``{cite:p}`miller2009` ``,
#: ``{numref}`fig-x` ``), MyST targets ``(label)=`` and directive options (``:label: ex1``).
_ROLES = re.compile(r"\{(?:glue(?::\w+)?|cite(?::\w+)?|numref|ref|eq|doc|term|download)\}`[^`]*`")
_TARGET = re.compile(r"^\(\S+\)=\s*$", re.M)
_OPTION = re.compile(r"^:[\w-]+:.*$", re.M)
#: Dashes a printed range may use between its ends.
DASH = r"\s*(?:-|–|—|to)\s*"


class Hit(NamedTuple):
    """One typed number.

    Attributes
    ----------
    where : str
        ``"cell i"`` of a notebook or ``"line n"`` of a text.
    label : str
        What was looked for (a target id, a constant's name, a result's label).
    typed : str
        The text that matched.
    """

    where: str
    label: str
    typed: str

    def __str__(self) -> str:
        return f"{self.where}: {self.label} ({self.typed!r})"


def sig_digits(text: str) -> int:
    """Significant digits of a printed number (``"0.0258"`` -> 3, ``"1339"`` -> 4)."""
    return len(text.replace(".", "").lstrip("+-\u2212").lstrip("0"))


def number(printed: str, *, unit: str | None = None, apart_from_words: bool = False,
           trailing_decimals: bool = False) -> str:
    """Regex of a printed number standing alone, not part of a longer number.

    Parameters
    ----------
    printed : str
        The number as printed (``"58.2"``); matched literally.
    unit : str, optional
        A regex that must follow (after optional spaces): ``"%"``, ``r"g\\b"``.
        For short numbers ("4", "27") that occur in any text unless followed by
        their unit.
    apart_from_words : bool, optional
        Also refuse a number joined to letters (the ``13`` of ``B13``, the ``10``
        of ``gait10dof``).  By default ``23ms`` counts.
    trailing_decimals : bool, optional
        Also count the number followed by decimals (``1000`` in ``1000.0``), to
        catch a value typed in code as a float.  By default ``23`` is not found
        in ``23.5``.

    Returns
    -------
    str
        The regular expression.
    """
    before = r"(?<![\w.])" if apart_from_words else r"(?<![\d.])"
    after = r"(?!\w)" if apart_from_words else r"(?!\d)"
    if not trailing_decimals:
        after += r"(?!\.\d)"
    pat = before + re.escape(printed) + after
    return pat + r"\s*" + unit if unit is not None else pat


def value_range(low: str, high: str) -> str:
    """Regex of a printed range ``low–high`` (hyphen, en or em dash, or "to").

    Parameters
    ----------
    low, high : str
        The ends as printed.

    Returns
    -------
    str
        The regular expression.
    """
    return r"(?<![\d.])" + re.escape(low) + DASH + number(high)


def target_patterns(ids: Iterable[str], *, min_digits: int = 2) -> dict[str, list[str]]:
    """Each target's printed value as regexes, keyed by target id.

    A range is looked for as low-dash-high; a number or a list by each of its
    parts (or the whole when it has no parts) with ``min_digits`` significant
    digits or more, since a one-digit number occurs in any text.

    Parameters
    ----------
    ids : iterable of str
        Target ids (:func:`runimpact.book.scorecard.target`).
    min_digits : int, optional
        Shortest part looked for, in significant digits.

    Returns
    -------
    dict
        Target id -> list of regexes.
    """
    from runimpact.book.report import published_parts
    out = {}
    for tid in ids:
        parts = published_parts(tid)
        if scorecard.target(tid).kind == "range":
            out[tid] = [value_range(parts["low"], parts["high"])]
        else:
            out[tid] = [number(p) for k, p in parts.items()
                        if (k or len(parts) == 1) and sig_digits(p) >= min_digits]
    return out


def strip_roles(markdown: str) -> str:
    """Markdown without what holds names, not text: glue, citation and
    reference roles, ``(label)=`` targets and directive options."""
    return _OPTION.sub(" ", _TARGET.sub(" ", _ROLES.sub(" ", markdown)))


def markdown_texts(cell: Mapping) -> list[str]:
    """The Markdown a reader sees from one cell, roles stripped: a Markdown
    cell's source, and any cell's figure caption and image alt text."""
    out = ["".join(cell["source"])] if cell["cell_type"] == "markdown" else []
    opts = cell.get("metadata", {}).get("mystnb", {})
    out += [opts[k][f] for k, f in (("figure", "caption"), ("image", "alt")) if f in opts.get(k, {})]
    return [strip_roles(t) for t in out]


def _search(text: str, where: str, patterns: Mapping[str, Sequence[str]]) -> list[tuple[int, Hit]]:
    return [(m.start(), Hit(where, label, m.group(0)))
            for label, pats in patterns.items() for pat in pats for m in re.finditer(pat, text)]


def load_notebook(path: str | Path) -> dict:
    """A notebook file as its JSON dict."""
    return json.loads(Path(path).read_text(encoding="utf-8"))


def typed(nb: Mapping | str | Path, patterns: Mapping[str, Sequence[str]], *,
          markdown: bool = True, code: bool = True) -> list[Hit]:
    """Where a notebook types one of the ``patterns`` again.

    Parameters
    ----------
    nb : dict or path
        The notebook (its JSON dict, or its file).
    patterns : mapping
        Label -> regexes to look for (:func:`number`, :func:`value_range`,
        :func:`target_patterns`).
    markdown : bool, optional
        Search the Markdown (:func:`markdown_texts`: prose, captions, alt texts,
        roles stripped).
    code : bool, optional
        Search the code cells' source as written.

    Returns
    -------
    list of Hit
        In the order of the cells and, within a cell, of the text.
    """
    if not isinstance(nb, Mapping):
        nb = load_notebook(nb)
    hits = []
    for i, cell in enumerate(nb["cells"]):
        texts = markdown_texts(cell) if markdown else []
        if code and cell["cell_type"] == "code":
            texts.append("".join(cell["source"]))
        for text in texts:
            hits += [h for _, h in sorted(_search(text, f"cell {i}", patterns), key=lambda p: p[0])]
    return hits


def typed_in_text(text: str, patterns: Mapping[str, Sequence[str]]) -> list[Hit]:
    """Where one text (a study module, a statement) types one of the ``patterns``.

    Parameters
    ----------
    text : str
        The text, searched as written.
    patterns : mapping
        Label -> regexes, as for :func:`typed`.

    Returns
    -------
    list of Hit
        ``where`` is ``"line n"`` (from 1), in the order of the text.
    """
    found = sorted(_search(text, "", patterns), key=lambda p: p[0])
    return [h._replace(where=f"line {text.count(chr(10), 0, pos) + 1}") for pos, h in found]


def float_literals(code: str) -> list[tuple[str, float, str]]:
    """The float literals of Python code: ``(as typed, value, its line)``.

    Integers and complex literals are left out.  Raises ``SyntaxError`` if the
    code cannot be tokenised.
    """
    try:
        tokens = list(tokenize.generate_tokens(io.StringIO(code).readline))
    except (tokenize.TokenError, IndentationError) as err:
        raise SyntaxError(f"cannot tokenise: {code[:60]!r}") from err
    return [(t.string, float(t.string), t.line) for t in tokens
            if t.type == tokenize.NUMBER and re.search(r"[.eE]", t.string) and "j" not in t.string.lower()
            and not t.string.lower().startswith("0x")]


def typed_floats(code: str, values: Mapping[float, str], *, allowed_lines: Iterable[str] = ()) -> list[Hit]:
    """Float literals of code equal to one of ``values``.

    Parameters
    ----------
    code : str
        Python source (a code cell, a module).
    values : mapping
        Value -> label (where the value comes from).
    allowed_lines : iterable of str, optional
        Lines (stripped, without their comment) whose literal equals a value by
        coincidence.

    Returns
    -------
    list of Hit
        ``where`` is the line (stripped), ``typed`` the literal.
    """
    allowed = set(allowed_lines)
    return [Hit(line.strip(), values[v], s) for s, v, line in float_literals(code)
            if v in values and line.split("#")[0].strip() not in allowed]


def other_targets_table(tmp_path: Path, changes: Mapping[str, str]) -> Path:
    """A copy of the project's targets table with the published values of ``changes`` replaced.

    Parameters
    ----------
    tmp_path : Path
        Folder to write ``targets.csv`` into.
    changes : mapping
        Target id -> published value as it would be printed.

    Returns
    -------
    Path
        The new table.
    """
    with open(scorecard.PROJECT_TARGETS, newline="", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    missing = set(changes) - {r["id"] for r in rows}
    if missing:
        raise ValueError(f"changes: not rows of the project's targets table: {sorted(missing)}")
    for r in rows:
        r["published"] = changes.get(r["id"], r["published"])
    out = Path(tmp_path) / "targets.csv"
    with open(out, "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=list(scorecard.TARGET_COLUMNS))
        w.writeheader()
        w.writerows(rows)
    return out


def run_with_targets(table: Path, code: str, *, check: bool = True) -> subprocess.CompletedProcess:
    """Run ``code`` in a fresh interpreter whose project targets table is ``table``.

    The table is set before ``code`` runs, so a module that ``code`` imports
    reads its constants from it.

    Parameters
    ----------
    table : Path
        The targets table (:func:`other_targets_table`).
    code : str
        Python source; it may print its results as JSON on its last line.
    check : bool, optional
        Raise if the interpreter exits with an error.

    Returns
    -------
    subprocess.CompletedProcess
        With text ``stdout`` and ``stderr``.
    """
    head = ("import sys, pathlib\nimport runimpact.book.scorecard as _s\n"
            "_s.PROJECT_TARGETS = pathlib.Path(sys.argv[1])\n")
    return subprocess.run([sys.executable, "-c", head + code, str(table)], capture_output=True,
                          text=True, check=check, cwd=Path(table).parent)


def last_json(out: subprocess.CompletedProcess):
    """The JSON printed on the last line of a run's ``stdout``."""
    return json.loads(out.stdout.strip().splitlines()[-1])


def computed_patterns(values: Mapping[str, tuple]) -> dict[str, list[str]]:
    """Regexes of computed results as prose would print them.

    Parameters
    ----------
    values : mapping
        Label -> ``(value, fmt, unit)`` for a number or ``((low, high), fmt,
        unit)`` for a range: the value in the unit it is printed in, its format
        spec (``".0f"``), and a regex of its unit (``"%"``, ``r"g\\b"``) or
        ``None``.

    Returns
    -------
    dict
        Label -> regexes.  A range is looked for as low-dash-high; a number with
        three significant digits or more alone, one with two alone if ``unit``
        is ``None``; a shorter one only followed by its ``unit`` (since "8" or
        "27" alone occur in any text); one digit without a unit not at all.
    """
    out = {}
    for label, (value, fmt, unit) in values.items():
        if isinstance(value, tuple):
            lo, hi = (format(v, fmt) for v in value)
            out[label] = [value_range(lo, hi)]
            continue
        text = format(value, fmt)
        if sig_digits(text) >= 3 or (unit is None and sig_digits(text) >= 2):
            out[label] = [number(text)]
        elif unit is not None:
            out[label] = [number(text, unit=unit)]
    return out
