"""Table 1 of Allen, King & Yeadon (2012): its arithmetic, reproduced.

Allen, King & Yeadon matched a planar pin-linked model of a triple jumper to
recorded ground reaction forces (GRF) of the hop, step and jump phases, with
foot-ground compression limited to 20 mm, to 40 mm, or unrestricted.  Their
Table 1 prints, for each of the nine optimisations, six differences between
simulated and recorded forces and the objective ("total").  This module
recomputes the totals from the printed differences.  It reproduces the
table's arithmetic, not the simulations: those need the recorded
triple-jump data, which are not public.

The objective
-------------
For one phase (the paper's objective function),

.. math:: S_i = \\sqrt{\\tfrac14\\left(f_x^2 + f_z^2 + \\left(\\tfrac{t_x + m_x}{2}\\right)^2
          + \\left(\\tfrac{t_z + m_z}{2}\\right)^2\\right)}

with ``fx, fz`` the RMS differences of the horizontal and vertical force
time histories, as % of the peak force, ``tx, tz`` the differences in time
to peak force [%] and ``mx, mz`` the differences in the magnitude of peak
force [%] (:func:`phase_score`).  The score of a condition is the mean of
the three phase scores (the paper's abstract quotes these means).

Restoring the decimal points
----------------------------
The text of the table available here (OCR of the paper) lost most decimal
points: ``27.4`` reads ``274``.  They are restored by one rule, without
typing a value: every cell printed without a point is read in each possible
way -- as printed, or with a point after any of its digits (``274`` -> 274,
2.74 or 27.4); cells printed with a point are read as printed.  A row's
placement is accepted when its recomputed score equals the printed total
to the printed precision (half a unit in the total's last digit, the
scorecard's rule with ``rtol = 0``: :func:`runimpact.book.scorecard.tolerance`).
The placement is *unique* when exactly one of all the combinations of a
row is accepted.  :class:`RestoredRow` keeps the evidence: the number of
placements tried and every accepted one.

Honesty
-------
The totals of the paper are used twice: to choose the placement and, by
the scorecard, to judge the recomputed totals.  A row therefore comes out
"reproduced" whenever an accepted placement exists; what the check shows is
that *some* reading of the printed digits reproduces every printed total
with the paper's formula, that the reading is unique, and (in the note)
that the recomputed scores average to the abstract's three means, which
take no part in the restoration.  Other formulas of the same components
(:data:`ALTERNATIVE_SCORES`) find no accepted placement in most rows, which
is what makes the test discriminating.  The totals, printed to 0.1 %, fix
the decimal points but not every last digit: :func:`detect_misreadings`
counts the single-digit misreadings of the cells that the rule would catch.
A row without an accepted placement keeps its closest placement and the
scorecard entry then ``differs``.

The scorecard target ``akyy12.objective`` (the three means) is defined as
needing the recorded triple-jump data and is left to the study that
simulates it; this module only compares the means with its published
values, in the note of ``akyy12.table1.totals``.
"""

from __future__ import annotations

import itertools
import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Mapping

from ..book.scorecard import Outcome, published, reproduces, target, tolerance

__all__ = ["PAPER_FILENAME", "TOTALS_ID", "OBJECTIVE_ID", "PHASES", "CONDITIONS", "COMPONENTS",
           "ALTERNATIVE_SCORES", "PrintedRow", "RestoredRow", "RestoredTable", "MisreadingCheck",
           "phase_score", "detect_misreadings",
           "find_paper", "parse_table1", "placements", "restore_row", "restore_table1",
           "totals_outcome", "table1_arithmetic"]

#: File name of the paper's text, looked for in ``../shared/seeds/``.
PAPER_FILENAME = "allen-king-yeadon-2012-pin-joints.txt"
#: Scorecard target of the nine recomputed totals (project targets file).
TOTALS_ID = "akyy12.table1.totals"
#: Scorecard target of the three condition means (needs simulations; not computed here).
OBJECTIVE_ID = "akyy12.objective"
#: Phases of the triple jump, in the order of Table 1 and of the targets.
PHASES = ("hop", "step", "jump")
#: Foot-compression conditions, in the order of Table 1 and of the targets.
CONDITIONS = ("20 mm", "40 mm", "unrestricted")
#: Table 1's components, in printed order (all in %).
COMPONENTS = ("fx", "fz", "tx", "tz", "mx", "mz")

_CONDITION = r"\d+\s*mm|unrestricted"
_ROW = re.compile(rf"^\s*(?:(?P<phase>[a-z]+)\s+)?(?P<condition>{_CONDITION})\s+(?P<cells>.*?)\s*$",
                  re.IGNORECASE)
_CELL = re.compile(r"\d+(?:\.\d+)?|\.\d+")


def phase_score(fx, fz, tx, tz, mx, mz):
    """The objective of one phase, ``S_i = RMS(fx, fz, (tx+mx)/2, (tz+mz)/2)``.

    Parameters
    ----------
    fx, fz : float or array_like
        RMS differences of the horizontal / vertical force histories, as %
        of peak force [%].
    tx, tz : float or array_like
        Differences in time to peak horizontal / vertical force [%].
    mx, mz : float or array_like
        Differences in the magnitude of peak horizontal / vertical force [%].

    Returns
    -------
    float or ndarray
        S_i [%].
    """
    return ((fx ** 2 + fz ** 2 + ((tx + mx) / 2) ** 2 + ((tz + mz) / 2) ** 2) / 4) ** 0.5


#: Other ways of combining the six components, for the chapter's contrast
#: (name -> function of fx, fz, tx, tz, mx, mz [%], returning %).
ALTERNATIVE_SCORES: dict[str, Callable[..., float]] = {
    "RMS of the six components":
        lambda fx, fz, tx, tz, mx, mz: ((fx**2 + fz**2 + tx**2 + tz**2 + mx**2 + mz**2) / 6) ** 0.5,
    "mean of fx, fz, (tx+mx)/2, (tz+mz)/2":
        lambda fx, fz, tx, tz, mx, mz: (fx + fz + (tx + mx) / 2 + (tz + mz) / 2) / 4,
    "RMS of fx, fz, (tx+tz)/2, (mx+mz)/2":
        lambda fx, fz, tx, tz, mx, mz: phase_score(fx, fz, tx, mx, tz, mz),
}


# ---------------------------------------------------------------------------
# the paper's text
# ---------------------------------------------------------------------------


def _search_roots() -> tuple[Path, ...]:
    """Directories whose ``../shared`` (or a parent's) may hold the paper."""
    return (Path.cwd(), Path(__file__).resolve().parents[3])


def find_paper(path: str | os.PathLike | None = None) -> Path:
    """Locate the text of Allen, King & Yeadon (2012).

    Like :func:`runimpact.book.scorecard.find_targets`: ``path`` if given, else
    ``../shared/seeds/`` + :data:`PAPER_FILENAME` relative to the current
    directory or any of its parents, else relative to the repository root
    of this package or any of its parents.

    Parameters
    ----------
    path : str or path-like, optional
        Explicit location of the text file.

    Returns
    -------
    pathlib.Path
        The existing file.

    Raises
    ------
    FileNotFoundError
        If ``path`` does not exist or the search finds no file; the message
        names the file and the places searched.
    """
    if path is not None:
        p = Path(path).expanduser()
        if not p.is_file():
            raise FileNotFoundError(f"the text of Allen, King & Yeadon (2012) does not exist: {p}")
        return p
    searched = []
    for start in _search_roots():
        for d in (start, *start.parents):
            candidate = (d / ".." / "shared" / "seeds" / PAPER_FILENAME).resolve()
            if candidate.is_file():
                return candidate
            searched.append(str(candidate))
    raise FileNotFoundError(
        f"the text of Allen, King & Yeadon (2012), {PAPER_FILENAME!r}, was not found: place the "
        f"shared material (../shared/seeds/) beside the repository or pass its path; searched: "
        f"{', '.join(dict.fromkeys(searched))}")


@dataclass(frozen=True)
class PrintedRow:
    """One row of Table 1 as printed in the text (strings, points possibly lost).

    Attributes
    ----------
    phase : str
        ``"hop"``, ``"step"`` or ``"jump"``.
    condition : str
        ``"20 mm"``, ``"40 mm"`` or ``"unrestricted"``.
    cells : tuple of str
        The six components as printed (order :data:`COMPONENTS`) [%].
    total : str
        The printed total [%].
    line : int
        Line number in the text (1-based).
    """

    phase: str
    condition: str
    cells: tuple[str, ...]
    total: str
    line: int


def parse_table1(text: str) -> tuple[PrintedRow, ...]:
    """Read Table 1 from the paper's text.

    The table starts at the line beginning ``Table 1.``; its header names
    seven columns in % ending with the total; each row holds an optional
    phase, a condition and seven numbers (a phase carries over to the rows
    below it).  Column separators ``|`` are ignored.

    Parameters
    ----------
    text : str
        The paper's text.

    Returns
    -------
    tuple of PrintedRow
        Nine rows, phases in :data:`PHASES` order, each with the conditions
        in :data:`CONDITIONS` order.

    Raises
    ------
    ValueError
        If the table, its header or a row is missing or malformed (the
        message names the line).
    """
    lines = text.splitlines()
    start = next((i for i, ln in enumerate(lines) if ln.strip().startswith("Table 1.")), None)
    if start is None:
        raise ValueError("no line starting 'Table 1.' in the text")
    header = next((i for i in range(start + 1, min(start + 5, len(lines)))
                   if "total" in lines[i].lower()), None)
    if header is None or lines[header].count("(%)") != len(COMPONENTS) + 1:
        raise ValueError(f"Table 1 (line {start + 1}): no header of {len(COMPONENTS) + 1} columns "
                         f"in % ending with the total")
    rows: list[PrintedRow] = []
    phase = None
    for i in range(header + 1, len(lines)):
        raw = lines[i].replace("|", " ")
        if not raw.strip():
            if rows:
                break
            continue
        m = _ROW.match(raw)
        if m is None:
            break
        if m.group("phase"):
            phase = m.group("phase").lower()
        tokens = m.group("cells").split()
        if len(tokens) != len(COMPONENTS) + 1 or not all(_CELL.fullmatch(t) for t in tokens):
            raise ValueError(f"Table 1, line {i + 1}: expected {len(COMPONENTS) + 1} numbers, "
                             f"got {m.group('cells')!r}")
        condition = re.sub(r"\s+", " ", m.group("condition").lower())
        rows.append(PrintedRow(phase, condition, tuple(tokens[:-1]), tokens[-1], i + 1))
    layout = [(p, c) for p in PHASES for c in CONDITIONS]
    found = [(r.phase, r.condition) for r in rows]
    if found != layout:
        raise ValueError(f"Table 1 (line {start + 1}): rows {found} are not the expected "
                         f"phases x conditions {layout}")
    return tuple(rows)


# ---------------------------------------------------------------------------
# the restoration rule
# ---------------------------------------------------------------------------


def placements(cell: str) -> tuple[float, ...]:
    """Every reading of a printed cell: as printed, or with a point inserted.

    Parameters
    ----------
    cell : str
        The printed number (digits, possibly with a decimal point).

    Returns
    -------
    tuple of float
        ``(float(cell),)`` for a cell printed with a point; otherwise the
        cell as printed, then with a point after its first, second, ...
        digit (``"274"`` -> 274.0, 2.74, 27.4).

    Raises
    ------
    ValueError
        If ``cell`` is not a number as printed in the table.
    """
    if not _CELL.fullmatch(cell):
        raise ValueError(f"cell must be digits with at most one point, got {cell!r}")
    if "." in cell:
        return (float(cell),)
    return (float(cell),) + tuple(float(cell[:k] + "." + cell[k:]) for k in range(1, len(cell)))


@dataclass(frozen=True)
class RestoredRow:
    """One row of Table 1 with its decimal points restored, and the evidence.

    Attributes
    ----------
    phase, condition : str
        As in :class:`PrintedRow`.
    printed : tuple of str
        The six components as printed [%].
    total_printed : str
        The printed total [%].
    total : float
        The printed total as a number [%].
    tolerance : float
        Half a unit in the total's last printed digit [%].
    n_placements : int
        Number of readings of the row tried (product over its cells).
    matches : tuple of tuple of float
        Every reading whose recomputed score lies within ``tolerance`` of
        the total [%].
    values : tuple of float
        The restored components [%]: the accepted reading if it is unique,
        otherwise the reading closest to the total (see ``unique``,
        ``matched``).
    score : float
        The recomputed score of ``values`` [%].
    """

    phase: str
    condition: str
    printed: tuple[str, ...]
    total_printed: str
    total: float
    tolerance: float
    n_placements: int
    matches: tuple[tuple[float, ...], ...]
    values: tuple[float, ...]
    score: float

    @property
    def matched(self) -> bool:
        """At least one reading reproduces the printed total."""
        return bool(self.matches)

    @property
    def unique(self) -> bool:
        """Exactly one reading reproduces the printed total."""
        return len(self.matches) == 1

    def component(self, name: str) -> float:
        """The restored value of one component (``"fx"``, ..., ``"mz"``) [%]."""
        return self.values[COMPONENTS.index(name)]


def restore_row(row: PrintedRow, score: Callable[..., float] = phase_score) -> RestoredRow:
    """Restore the decimal points of one row by the rule of the module docstring.

    Parameters
    ----------
    row : PrintedRow
    score : callable, optional
        Score of the six components [%] (default :func:`phase_score`).

    Returns
    -------
    RestoredRow
    """
    total = float(row.total)
    tol = tolerance(row.total, 0.0)
    readings = list(itertools.product(*(placements(c) for c in row.cells)))
    scored = [(abs(float(score(*r)) - total), r) for r in readings]
    matches = tuple(r for d, r in scored if d <= tol)
    values = matches[0] if len(matches) == 1 else min(scored, key=lambda x: x[0])[1]
    return RestoredRow(row.phase, row.condition, row.cells, row.total, total, tol, len(readings),
                       matches, values, float(score(*values)))


@dataclass(frozen=True)
class RestoredTable:
    """Table 1 with its decimal points restored.

    Attributes
    ----------
    rows : tuple of RestoredRow
        In the printed order (phases x conditions).
    source : str
        Where the text came from (a path, or ``"<text>"``).
    """

    rows: tuple[RestoredRow, ...]
    source: str

    @property
    def matched(self) -> bool:
        """Every row has a reading that reproduces its total."""
        return all(r.matched for r in self.rows)

    @property
    def unique(self) -> bool:
        """Every row has exactly one such reading."""
        return all(r.unique for r in self.rows)

    @property
    def n_placements(self) -> int:
        """Readings tried over the whole table."""
        return sum(r.n_placements for r in self.rows)

    def row(self, phase: str, condition: str) -> RestoredRow:
        """The row of one phase and condition.

        Raises
        ------
        KeyError
            If the table has no such row.
        """
        for r in self.rows:
            if (r.phase, r.condition) == (phase, condition):
                return r
        raise KeyError(f"no row {phase!r}, {condition!r} in Table 1")

    def scores(self) -> list[float]:
        """Recomputed scores S_i [%], in row order (phases x conditions)."""
        return [r.score for r in self.rows]

    def means(self) -> list[float]:
        """Mean recomputed score of each condition over the phases [%] (:data:`CONDITIONS` order)."""
        return [sum(self.row(p, c).score for p in PHASES) / len(PHASES) for c in CONDITIONS]

    def printed_means(self) -> list[float]:
        """Mean printed total of each condition over the phases [%]."""
        return [sum(self.row(p, c).total for p in PHASES) / len(PHASES) for c in CONDITIONS]


def restore_table1(path: str | os.PathLike | None = None, *, text: str | None = None,
                   score: Callable[..., float] = phase_score) -> RestoredTable:
    """Read Table 1 and restore its decimal points.

    Parameters
    ----------
    path : str or path-like, optional
        The paper's text file (default: located by :func:`find_paper`).
    text : str, optional
        The paper's text itself (then ``path`` is not used).
    score : callable, optional
        Score of the six components [%] (default :func:`phase_score`).

    Returns
    -------
    RestoredTable

    Raises
    ------
    FileNotFoundError
        If the text file is not found (the message names it).
    ValueError
        If the text holds no well-formed Table 1.
    """
    if text is None:
        p = find_paper(path)
        text, source = p.read_text(encoding="utf-8"), str(p)
    else:
        source = "<text>"
    return RestoredTable(tuple(restore_row(r, score) for r in parse_table1(text)), source)


@dataclass(frozen=True)
class MisreadingCheck:
    """How many single-digit misreadings of the printed cells the rule detects.

    Attributes
    ----------
    tried : int
        Misreadings tried: every digit of every printed component replaced
        by each other digit, one at a time.
    detected : int
        Those after which the row no longer has a unique accepted reading.
    undetected : tuple of (str, str, str, str)
        The others: (phase, condition, printed cell, misread cell).
    """

    tried: int
    detected: int
    undetected: tuple[tuple[str, str, str, str], ...]


def detect_misreadings(table: RestoredTable,
                       score: Callable[..., float] = phase_score) -> MisreadingCheck:
    """Apply the rule to every single-digit misreading of the table's components.

    Measures how strongly the printed totals constrain the printed digits:
    a misreading is detected when its row then has no accepted reading, or
    more than one.

    Parameters
    ----------
    table : RestoredTable
        A restored table (its printed cells and totals are used).
    score : callable, optional
        Score of the six components [%] (default :func:`phase_score`).

    Returns
    -------
    MisreadingCheck
    """
    tried, undetected = 0, []
    for r in table.rows:
        for j, cell in enumerate(r.printed):
            for k, ch in enumerate(cell):
                if not ch.isdigit():
                    continue
                for d in "0123456789":
                    if d == ch:
                        continue
                    cells = r.printed[:j] + (cell[:k] + d + cell[k + 1:],) + r.printed[j + 1:]
                    tried += 1
                    row = PrintedRow(r.phase, r.condition, cells, r.total_printed, 0)
                    if restore_row(row, score).unique:
                        undetected.append((r.phase, r.condition, cell, cells[j]))
    return MisreadingCheck(tried, tried - len(undetected), tuple(undetected))


# ---------------------------------------------------------------------------
# the scorecard
# ---------------------------------------------------------------------------


def _label(r: RestoredRow) -> str:
    return f"{r.phase} {r.condition}"


def _fmt_reading(values) -> str:
    return "/".join(f"{v:g}" for v in values)


def totals_outcome(table: RestoredTable) -> Outcome:
    """The scorecard outcome of ``akyy12.table1.totals`` for a restored table.

    The value is the nine recomputed scores; the tolerance is the printed
    precision alone (``rtol = 0``).  The note gives the rule's evidence and
    compares the means with the published values of ``akyy12.objective``,
    and counts the misreadings the rule detects (:func:`detect_misreadings`).

    Parameters
    ----------
    table : RestoredTable

    Returns
    -------
    Outcome
    """
    n = table.n_placements
    note = ("S_i = RMS(fx, fz, (tx+mx)/2, (tz+mz)/2) recomputed from Table 1's printed components; "
            "decimal points lost in the text restored by trying every placement of each undotted "
            f"cell ({n} readings in all) and accepting those whose S_i equals the printed total to "
            "its printed precision. Tolerance: the printed precision alone (rtol 0), as this checks "
            "arithmetic; the totals also choose the placement, so the check is that an accepted "
            "reading exists, is unique, and gives the abstract's means. ")
    counts = ", ".join(f"{_label(r)} {len(r.matches)} of {r.n_placements}" for r in table.rows)
    note += f"Accepted readings per row: {counts}. "
    if table.unique:
        note += "The placement is unique in every row. "
    else:
        bad = [r for r in table.rows if not r.unique]
        parts = []
        for r in bad:
            if r.matched:
                readings = "; ".join(_fmt_reading(m) for m in r.matches)
                parts.append(f"{_label(r)}: {len(r.matches)} readings ({readings}), "
                             "cells not determined")
            else:
                parts.append(f"{_label(r)}: no reading reproduces {r.total_printed} %, closest "
                             f"{_fmt_reading(r.values)} gives {r.score:.2f} %")
        note += "Rows without a unique reading: " + "; ".join(parts) + ". "
    check = detect_misreadings(table)
    note += (f"Of {check.tried} single-digit misreadings of the printed components, "
             f"{check.detected} would be detected (no unique accepted reading): the totals fix "
             "the decimal points, not every last digit. ")
    pub_means = published(OBJECTIVE_ID)
    texts = [s.strip() for s in target(OBJECTIVE_ID).published.split("/")]
    means = table.means()
    ok = [abs(m - p) <= tolerance(t, 0.0) for m, p, t in zip(means, pub_means, texts)]
    note += (f"Means over hop, step and jump ({' / '.join(CONDITIONS)}): "
             f"{'/'.join(f'{m:.2f}' for m in means)} % vs {'/'.join(texts)} % published "
             f"({OBJECTIVE_ID}): " + ("all within" if all(ok) else "NOT all within") +
             " the printed precision (the means of the printed totals: "
             f"{'/'.join(f'{m:.2f}' for m in table.printed_means())} %). "
             f"{OBJECTIVE_ID} itself needs simulations of the recorded triple jump and is left to "
             "that study.")
    printed_totals = [r.total for r in table.rows]
    if printed_totals != list(published(TOTALS_ID)):
        note += (" The totals printed in the text (" + "/".join(r.total_printed for r in table.rows)
                 + f") differ from the published values of {TOTALS_ID}.")
    return Outcome(table.scores(), note, rtol=0.0)


@reproduces(TOTALS_ID, chapter="pin-linked")
def table1_arithmetic() -> Mapping[str, Outcome]:
    """Recompute Table 1's nine totals from its printed components.

    Returns
    -------
    dict
        ``{"akyy12.table1.totals": Outcome(nine scores [%], note, rtol=0)}``.

    Raises
    ------
    FileNotFoundError
        If the paper's text is not found (the scorecard shows an error).
    """
    return {TOTALS_ID: totals_outcome(restore_table1())}
