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
import json as _json
import math as _math
import os
import re
import warnings as _warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Mapping

import numpy as _np

from .. import anthropometry as _an
from .. import contact as _ct
from .. import fit as _fit
from .. import kinematics as _km
from .. import matching as _mt
from .. import planar as _pl
from ..matching import phase_score
from ..book.scorecard import Outcome, find_shared, published, reproduces, target, tolerance
from ..constants import G as _G

__all__ = ["PAPER_FILENAME", "TOTALS_ID", "OBJECTIVE_ID", "PHASES", "CONDITIONS", "COMPONENTS",
           "ALTERNATIVE_SCORES", "PrintedRow", "RestoredRow", "RestoredTable", "MisreadingCheck",
           "phase_score", "detect_misreadings",
           "TABLE1_FILE", "find_paper", "parse_table1", "printed_table1", "write_printed_table1",
           "placements", "restore_row", "restore_table1",
           "totals_outcome", "table1_arithmetic"]

#: File name of the paper's text, looked for in ``../shared/seeds/``.
PAPER_FILENAME = "allen-king-yeadon-2012-pin-joints.txt"
#: Table 1's cells as printed in the paper's text (points lost as there), shipped
#: with the package so that the chapter runs without the text: written from the
#: text by :func:`write_printed_table1`, read by :func:`printed_table1`;
#: ``tests/test_study_pin_linked.py`` checks it against the parse of the text.
TABLE1_FILE = Path(__file__).with_name("pin_linked_table1.csv")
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
    found, searched = find_shared("seeds", PAPER_FILENAME)
    if found is not None:
        return found
    raise FileNotFoundError(
        f"the text of Allen, King & Yeadon (2012), {PAPER_FILENAME!r}, was not found: place the "
        f"shared material (../shared/seeds/) beside the repository or pass its path; searched: "
        f"{', '.join(searched)}")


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


_TABLE1_COLUMNS = ("phase", "condition") + COMPONENTS + ("total", "line")


def write_printed_table1(dest: str | os.PathLike = TABLE1_FILE, paper: str | os.PathLike | None = None) -> Path:
    """Write Table 1's printed cells, parsed from the paper's text, to a CSV file.

    The cells are copied as printed (strings, points possibly lost), with
    the line of the text each row comes from; nothing is restored or typed.

    Parameters
    ----------
    dest : str or path-like, optional
        Output file (default :data:`TABLE1_FILE`, the package's copy).
    paper : str or path-like, optional
        The paper's text file (default: located by :func:`find_paper`).

    Returns
    -------
    pathlib.Path
        ``dest``.

    Raises
    ------
    FileNotFoundError
        If the paper's text is not found.
    ValueError
        If the text holds no well-formed Table 1.
    """
    import csv
    rows = parse_table1(find_paper(paper).read_text(encoding="utf-8"))
    dest = Path(dest)
    with dest.open("w", encoding="utf-8", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(_TABLE1_COLUMNS)
        for r in rows:
            w.writerow((r.phase, r.condition) + r.cells + (r.total, r.line))
    return dest


def printed_table1(path: str | os.PathLike | None = None) -> tuple[PrintedRow, ...]:
    """Table 1's printed cells from the package's copy (:data:`TABLE1_FILE`).

    Parameters
    ----------
    path : str or path-like, optional
        A CSV file written by :func:`write_printed_table1` (default
        :data:`TABLE1_FILE`).

    Returns
    -------
    tuple of PrintedRow
        The nine rows, as :func:`parse_table1` returns them from the text.

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    ValueError
        If its columns, a cell or the rows' layout are not those of Table 1
        (the message names the file and the row).
    """
    import csv
    p = Path(TABLE1_FILE if path is None else path)
    if not p.is_file():
        raise FileNotFoundError(f"Table 1's printed cells (Allen, King & Yeadon 2012) not found: {p}")
    with p.open(encoding="utf-8", newline="") as f:
        reader = csv.DictReader(f)
        if tuple(reader.fieldnames or ()) != _TABLE1_COLUMNS:
            raise ValueError(f"{p}: columns {reader.fieldnames} are not {list(_TABLE1_COLUMNS)}")
        rows = []
        for k, d in enumerate(reader, start=2):
            cells = tuple(d[c] for c in COMPONENTS)
            if not all(_CELL.fullmatch(c) for c in cells + (d["total"],)) or not d["line"].isdigit():
                raise ValueError(f"{p}, row {k}: cells must be printed numbers, got {dict(d)}")
            rows.append(PrintedRow(d["phase"], d["condition"], cells, d["total"], int(d["line"])))
    layout = [(ph, c) for ph in PHASES for c in CONDITIONS]
    found = [(r.phase, r.condition) for r in rows]
    if found != layout:
        raise ValueError(f"{p}: rows {found} are not the expected phases x conditions {layout}")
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
        Where the printed cells came from: the paper's text file, ``"<text>"``,
        or the package's copy (:data:`TABLE1_FILE`).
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

    By default the printed cells come from the package's copy
    (:func:`printed_table1`), so no text of the paper is needed; given
    ``path`` or ``text``, they are parsed from the paper's text
    (:func:`parse_table1`).

    Parameters
    ----------
    path : str or path-like, optional
        The paper's text file (:func:`find_paper`).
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
        If the text (or the package's copy) holds no well-formed Table 1.
    """
    if text is not None:
        rows, source = parse_table1(text), "<text>"
    elif path is not None:
        p = find_paper(path)
        rows, source = parse_table1(p.read_text(encoding="utf-8")), str(p)
    else:
        rows, source = printed_table1(), str(TABLE1_FILE)
    return RestoredTable(tuple(restore_row(r, score) for r in rows), source)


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
        If the package's copy of the printed cells is missing (the
        scorecard shows an error).
    """
    return {TOTALS_ID: totals_outcome(restore_table1())}


# ===========================================================================
# The designed experiment: how much foot compression does a rigid
# pin-linked model need to match a body with internal compliance?
# ===========================================================================
#
# Allen, King & Yeadon's claims (akyy12.claim.ordering, .internal_loading)
# rest on recorded triple jumps, which are not public.  This part of the
# study tests them on a DESIGNED EXPERIMENT WITH KNOWN TRUTH, and says so
# wherever it reports:
#
# - the "truth" is a planar running stance (trunk+head+arms+swing leg,
#   thigh, shank, foot; de Leva's segments scaled to Allen's athlete), with
#   angle-driven hip, knee and ankle, a free trunk, Allen wobbling masses in
#   the trunk, thigh and shank, and Allen foot contacts at heel, ball and toe
#   that compress at most 20 mm (:func:`truth_model`);
# - its joint angles are designed inputs (:func:`designed_motion`): inverse
#   kinematics of a designed centre-of-mass path (the double integral of a
#   designed running GRF: a heel-strike impact and an active peak), with
#   small corrections (:data:`DESIGN_CORRECTIONS`, found once by
#   :func:`refine_design`) so that the truth's own simulated GRF follows the
#   designed one;
# - the target is the truth's simulated GRF on a 1 ms grid
#   (:func:`truth_target`), exactly as a recorded contact would be;
# - the RIGID pin-linked model (the same body, wobbling masses fixed to their
#   segments, :meth:`runimpact.planar.PlanarModel.rigid`) is fitted with
#   Allen's objective under each foot-compression limit
#   (:func:`compression_experiment`), and the wobbling model itself is fitted
#   to show that the search recovers the truth (:func:`recovery_experiment`).
#
# Every function takes the target and the model as arguments, so that the
# real-runner version of the study can reuse them with recorded curves.

#: Scorecard targets decided by the designed experiment.
ORDERING_ID = "akyy12.claim.ordering"
INTERNAL_LOADING_ID = "akyy12.claim.internal_loading"
#: The stored full fits of the designed experiment (a few kB), next to this module.
EXPERIMENT_FILE = Path(__file__).with_name("pin_linked_experiment_fits.json")


@dataclass(frozen=True)
class StanceDesign:
    """The designed inputs of the truth's running stance (SI units; DESIGNED, not measured).

    Attributes
    ----------
    mass, stature : float
        Body mass [kg] and stature [m] (Allen et al.'s athlete, 72.6 kg, 1.82 m).
    speed : float
        Forward COM velocity at touchdown [m/s].
    contact_time : float
        Contact time of the designed GRF [s].
    v_down, v_up : float
        Downward COM velocity at touchdown and upward at take-off [m/s].
    impact : (float, float, float)
        Impact bump of the designed vertical GRF: amplitude [BW], time [s]
        and standard deviation [s] of a Gaussian, added to a half-sine
        active force whose amplitude gives the vertical impulse.
    braking : float
        Amplitude of the designed horizontal GRF ``-A sin(2 pi t / T)`` [BW].
    lean : float
        Trunk angle at touchdown [rad] (negative: leaning forward).
    knee_touchdown : float
        Knee flexion at touchdown of the uncorrected design [rad].
    heel_ahead : float
        Horizontal distance of the heel contact ahead of the COM at touchdown [m].
    foot_strike, foot_toeoff : float
        Foot angle to the ground at touchdown (toes up, > 0) and at take-off [rad].
    t_flat, t_heeloff : float
        Times of foot flat and heel off [s]; the foot turns about the heel
        before heel off and about the toe after it.
    t_end : float
        End of the drives [s] (after the contact time the joint angles come
        to rest, :func:`designed_motion`).
    knot_interval : float
        Interval of the drives' spline knots [s].
    wobbling_fraction : float
        Fraction of the trunk+head, thigh and shank mass in their wobbling
        masses [-] (Allen et al.: about two thirds of the body).
    heel, ball, toe : (float, float)
        Foot contact points in the foot frame (origin at the ankle) [m].
    heel_back : float
        x of the heel landmark (de Leva's HEEL) in the foot frame [m].
    foot_com_z : float
        z of the foot's centre of mass in the foot frame [m].
    arms_height, arms_radius, swing_height, swing_radius : float
        The arms and the swing leg are lumped into the trunk segment as
        bodies at these heights above the hip (the swing leg below it) [m]
        with these radii of gyration [m].
    couplings : tuple
        (wobbling mass, frequency [Hz], damping ratio [-]) of the three
        Allen couplings, matched at ``coupling_amplitude``
        (:meth:`runimpact.planar.AllenCoupling.coefficients`): the thigh and
        shank from Miller & Hamill's (2009) longitudinal couplings (16.9 Hz,
        0.32; 22.4 Hz, 0.20: the chapter notes' X7), the trunk designed
        (8 Hz, 0.30).
    coupling_amplitude : float
        [m].
    foot : mapping
        Allen contact coefficients of the truth: ``k1h ... k6h`` (heel),
        ``k1f ... k6f`` (ball and toe) [N/m, N/m^2, N s/m^2, 1/m, 1/m^2,
        s/m^2], designed so that the foot compresses at most 20 mm.
    """

    mass: float = 72.6
    stature: float = 1.82
    speed: float = 3.5
    contact_time: float = 0.22
    v_down: float = 0.35
    v_up: float = 0.35
    impact: tuple = (0.8, 0.025, 0.008)
    braking: float = 0.30
    lean: float = _math.radians(-5.0)
    knee_touchdown: float = _math.radians(10.0)
    heel_ahead: float = 0.20
    foot_strike: float = _math.radians(15.0)
    foot_toeoff: float = _math.radians(-35.0)
    t_flat: float = 0.035
    t_heeloff: float = 0.10
    t_end: float = 0.33
    knot_interval: float = 0.005
    wobbling_fraction: float = 2.0 / 3.0
    heel: tuple = (-0.045, -0.085)
    ball: tuple = (0.14, -0.085)
    toe: tuple = (0.20, -0.085)
    heel_back: float = -0.055
    foot_com_z: float = -0.05
    arms_height: float = 0.38
    arms_radius: float = 0.15
    swing_height: float = -0.25
    swing_radius: float = 0.20
    couplings: tuple = (("trunk", 8.0, 0.30), ("thigh", 16.9, 0.32), ("shank", 22.4, 0.20))
    coupling_amplitude: float = 0.01
    foot: tuple = (("k1h", 3.0e4), ("k2h", 4.0e6), ("k3h", 6.0e4), ("k4h", 5.0), ("k5h", 2000.0),
                   ("k6h", 50.0), ("k1f", 4.0e4), ("k2f", 6.0e6), ("k3f", 6.0e4), ("k4f", 8.0),
                   ("k5f", 3500.0), ("k6f", 50.0))

    @property
    def body_weight(self) -> float:
        """[N]."""
        return self.mass * _G


#: Time constant [s] with which the joint rates decay after the designed contact.
_AFTER = 0.01

#: Corrections of the designed COM path and trunk angle (cubic B-spline
#: coefficients: 8 for height [cm], 8 for forward position [cm], 8 for the
#: trunk angle [0.02 rad]), found once by :func:`refine_design` (least
#: squares: the truth's simulated GRF against the designed GRF) and typed
#: here: the designed input of the truth's joint angles.
DESIGN_CORRECTIONS = (
    -1.5252, -2.0289, -1.2482, -2.8247, -2.1853, -1.4611, -1.7201, -2.1541,
    2.9087, 1.8575, 3.9399, 3.5735, -2.8798, -1.2075, -0.6621, 0.4333,
    -1.2320, -1.2847, -0.9897, -1.9702, 2.3145, -1.1794, 0.3265, 1.5095,
)


def _rot(phi, v):
    c, s = _math.cos(phi), _math.sin(phi)
    return _np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])


def _smoother(u):
    u = _np.clip(u, 0.0, 1.0)
    return u ** 3 * (10.0 - 15.0 * u + 6.0 * u ** 2)


@dataclass(frozen=True)
class _Body:
    """Inertia of the designed body (see :func:`designed_body`)."""

    thigh: object
    shank: object
    foot: object
    head_trunk: object
    trunk_length: float
    m_hat: float
    z_hat: float
    i_hat: float
    z_head_trunk: float
    foot_com: tuple


def _inertia(design: StanceDesign) -> _Body:
    d = design
    length = {s: _an.mean_length(s, "male", d.stature)
              for s in ("head", "trunk", "upper_arm", "forearm", "hand", "thigh", "shank", "foot")}
    seg = {s: _an.segment_parameters(s, d.mass, length[s]) for s in length}
    ht = _an.combine([(seg["head"], 0.0), (seg["trunk"], seg["head"].length)])   # from the vertex
    m_arms = 2.0 * sum(seg[s].mass for s in ("upper_arm", "forearm", "hand"))
    m_swing = seg["thigh"].mass + seg["shank"].mass + seg["foot"].mass
    z_ht = ht.length - ht.com                       # head+trunk CM above the hip
    m_hat = ht.mass + m_arms + m_swing
    z_hat = (ht.mass * z_ht + m_arms * d.arms_height + m_swing * d.swing_height) / m_hat
    i_hat = (ht.inertia + ht.mass * (z_ht - z_hat) ** 2
             + m_arms * (d.arms_radius ** 2 + (d.arms_height - z_hat) ** 2)
             + m_swing * (d.swing_radius ** 2 + (d.swing_height - z_hat) ** 2))
    foot_com = (d.heel_back + seg["foot"].com, d.foot_com_z)
    return _Body(seg["thigh"], seg["shank"], seg["foot"], ht, seg["trunk"].length, m_hat, z_hat, i_hat,
                 z_ht, foot_com)


def designed_body(design: StanceDesign | None = None) -> _pl.PlanarModel:
    """The truth's body, with wobbling masses, drives held at zero (DESIGNED).

    Segments (de Leva 1996, male, scaled to ``design.stature``): ``trunk``
    (origin at the hip: head and trunk, with the arms and the swing leg
    lumped in at designed heights), ``thigh``, ``shank`` (origin at the
    proximal joint, hanging along -z) and ``foot`` (origin at the ankle;
    points ``heel``, ``ball``, ``toe``).  Joints ``hip``, ``knee``,
    ``ankle``, angle-driven; the trunk is free (base ``x``, ``z``,
    ``angle``).  Wobbling masses ``trunk_w``, ``thigh_w``, ``shank_w``
    (Allen couplings ``k7_<segment>``, ``k8_<segment>``) hold
    ``design.wobbling_fraction`` of the head+trunk, thigh and shank mass and
    inertia, at their centres of mass.  Contacts: Allen's vertical and
    horizontal laws at the heel (``k1h`` ... ``k6h``) and, sharing
    parameters, at the ball and toe (``k1f`` ... ``k6f``).

    Parameters
    ----------
    design : StanceDesign, optional

    Returns
    -------
    runimpact.planar.PlanarModel
    """
    d = design or StanceDesign()
    b = _inertia(d)
    f = d.wobbling_fraction
    ht = b.head_trunk
    m_w, i_w = f * ht.mass, f * ht.inertia
    m_fix = b.m_hat - m_w
    z_fix = (b.m_hat * b.z_hat - m_w * b.z_head_trunk) / m_fix
    i_fix = b.i_hat - (i_w + m_w * (b.z_head_trunk - b.z_hat) ** 2) - m_fix * (z_fix - b.z_hat) ** 2
    trunk = _pl.Segment("trunk", m_fix, i_fix, com=(0.0, z_fix),
                        points={"proximal": (0.0, 0.0), "distal": (0.0, b.trunk_length)})

    def leg(name, p):
        return _pl.Segment(name, (1 - f) * p.mass, (1 - f) * p.inertia, com=(0.0, -p.com),
                           points={"proximal": (0.0, 0.0), "distal": (0.0, -p.length)})

    thigh, shank = leg("thigh", b.thigh), leg("shank", b.shank)
    foot = _pl.Segment("foot", b.foot.mass, b.foot.inertia, com=b.foot_com,
                       points={"heel": d.heel, "ball": d.ball, "toe": d.toe})
    zero = _pl.Spline.constant(0.0, d.t_end)
    joints = [_pl.Joint("hip", "trunk", "thigh", "origin", drive=zero),
              _pl.Joint("knee", "thigh", "shank", "distal", drive=zero),
              _pl.Joint("ankle", "shank", "foot", "distal", drive=zero)]
    masses = {"trunk": (m_w, i_w, (0.0, b.z_head_trunk)),
              "thigh": (f * b.thigh.mass, f * b.thigh.inertia, (0.0, -b.thigh.com)),
              "shank": (f * b.shank.mass, f * b.shank.inertia, (0.0, -b.shank.com))}
    wob, params = [], dict(d.foot)
    for name, freq, zeta in d.couplings:
        m, i, c = masses[name]
        wob.append(_pl.WobblingMass(f"{name}_w", name, m, i, c,
                                    _pl.AllenCoupling(f"k7_{name}", f"k8_{name}")))
        params[f"k7_{name}"], params[f"k8_{name}"] = _pl.AllenCoupling.coefficients(
            m, freq, zeta, d.coupling_amplitude)
    fore = (_ct.AllenContact({"k1": "k1f", "k2": "k2f", "k3": "k3f"}),
            _ct.AllenHorizontalContact({"k4": "k4f", "k5": "k5f", "k6": "k6f"}))
    heel = (_ct.AllenContact({"k1": "k1h", "k2": "k2h", "k3": "k3h"}),
            _ct.AllenHorizontalContact({"k4": "k4h", "k5": "k5h", "k6": "k6h"}))
    contacts = [_pl.ContactPoint("foot", "heel", *heel), _pl.ContactPoint("foot", "ball", *fore),
                _pl.ContactPoint("foot", "toe", *fore)]
    return _pl.PlanarModel("designed-runner", [trunk, thigh, shank, foot], joints, _pl.Base("trunk"),
                           wob, contacts, params, title="designed running stance (known truth)",
                           citation="designed experiment after Allen, King & Yeadon (2012)")


def designed_grf(design: StanceDesign | None = None, t=None):
    """The designed GRF the truth's motion is designed from (DESIGNED) [N].

    Vertical: a Gaussian impact bump (``design.impact``, switched on
    smoothly over the first 4 ms) plus a half-sine active force whose
    amplitude gives the vertical impulse ``m (v_up + v_down + g T)``;
    horizontal: ``-braking BW sin(2 pi t / T)`` (braking, then propulsion,
    no net impulse).  Zero outside ``[0, T]``.

    Parameters
    ----------
    design : StanceDesign, optional
    t : array_like, optional
        Times [s] (default a 0.1 ms grid over the contact).

    Returns
    -------
    t, fx, fz : ndarray
        [s], [N], [N].
    """
    d = design or StanceDesign()
    T = d.contact_time
    tf = _np.arange(0.0, T + 1e-12, 1e-4)
    t = tf if t is None else _np.asarray(t, dtype=float)
    a1, t1, s1 = d.impact

    def bump(x):
        return a1 * _np.exp(-0.5 * ((x - t1) / s1) ** 2) * _smoother(x / 0.004)

    imp = _np.trapezoid(bump(tf), tf) * d.body_weight
    a2 = (d.mass * (d.v_up + d.v_down + _G * T) - imp) / (d.body_weight * 2.0 * T / _math.pi)
    inside = (t >= 0) & (t <= T)
    tc = _np.clip(t, 0.0, T)
    fz = _np.where(inside, d.body_weight * (bump(tc) + a2 * _np.sin(_math.pi * tc / T)), 0.0)
    fx = _np.where(inside, -d.braking * d.body_weight * _np.sin(2 * _math.pi * tc / T), 0.0)
    return t, fx, fz


class _Kinematics:
    """Inverse kinematics of the designed stance (foot rolling, two-link leg)."""

    def __init__(self, design: StanceDesign):
        self.d = design
        self.b = _inertia(design)
        self.Lt, self.Ls = self.b.thigh.length, self.b.shank.length
        self.heel = _np.array(design.heel)
        self.toe = _np.array(design.toe)

    def foot_angle(self, t):
        d = self.d
        if t < d.t_flat:
            return d.foot_strike * (1.0 - float(_smoother(t / d.t_flat)))
        if t < d.t_heeloff:
            return 0.0
        return d.foot_toeoff * float(_smoother((t - d.t_heeloff) / (d.contact_time - d.t_heeloff)))

    def ankle(self, t):
        """Ankle position [m]: the foot turns about the heel (x = 0), then about the toe."""
        phi = self.foot_angle(t)
        if t < self.d.t_heeloff:
            return -_rot(phi, self.heel)
        return _np.array([self.toe[0] - self.heel[0], 0.0]) - _rot(phi, self.toe)

    def offset(self, thigh, shank, foot, trunk):
        """Whole-body COM relative to the hip [m] (wobbling masses at rest)."""
        b, M = self.b, self.d.mass
        knee = _rot(thigh, (0.0, -self.Lt))
        ankle = knee + _rot(shank, (0.0, -self.Ls))
        c = (b.m_hat * _rot(trunk, (0.0, b.z_hat)) + b.thigh.mass * _rot(thigh, (0.0, -b.thigh.com))
             + b.shank.mass * (knee + _rot(shank, (0.0, -b.shank.com)))
             + b.foot.mass * (ankle + _rot(foot, b.foot_com)))
        return c / M

    def two_link(self, hip, ankle):
        """Thigh and shank angles [rad] putting the ankle at ``ankle`` (knee forward)."""
        dv = ankle - hip
        D = float(_np.hypot(*dv))
        if D > self.Lt + self.Ls:
            raise ValueError(f"designed motion: the ankle is out of the leg's reach "
                             f"({D:.4f} m > {self.Lt + self.Ls:.4f} m)")
        alpha = _math.atan2(dv[0], -dv[1])
        bt = _math.acos(min(1.0, (self.Lt ** 2 + D * D - self.Ls ** 2) / (2 * self.Lt * D)))
        bs = _math.acos(min(1.0, (self.Ls ** 2 + D * D - self.Lt ** 2) / (2 * self.Ls * D)))
        return alpha + bt, alpha - bs

    def pose(self, t, com, trunk, guess):
        """Thigh, shank and foot angles and the hip placing the COM at ``com`` [rad, m]."""
        foot = self.foot_angle(t)
        ankle = self.ankle(t)
        th, sh = guess
        for _ in range(100):
            hip = _np.asarray(com) - self.offset(th, sh, foot, trunk)
            th2, sh2 = self.two_link(hip, ankle)
            done = abs(th2 - th) + abs(sh2 - sh) < 1e-13
            th, sh = th2, sh2
            if done:
                break
        return th, sh, foot, hip

    def touchdown(self):
        """COM at touchdown [m] (heel at the origin) and the pose, from the touchdown knee flexion."""
        d = self.d
        D0 = _math.sqrt(self.Lt ** 2 + self.Ls ** 2 + 2 * self.Lt * self.Ls * _math.cos(d.knee_touchdown))
        ankle = self.ankle(0.0)
        th, sh = 0.3, 0.1
        for _ in range(200):
            off = self.offset(th, sh, d.foot_strike, d.lean)
            hx = -d.heel_ahead - off[0]
            hip = _np.array([hx, ankle[1] + _math.sqrt(D0 ** 2 - (ankle[0] - hx) ** 2)])
            th2, sh2 = self.two_link(hip, ankle)
            done = abs(th2 - th) + abs(sh2 - sh) < 1e-13
            th, sh = th2, sh2
            if done:
                break
        return hip + self.offset(th, sh, d.foot_strike, d.lean), (th, sh)


def _bspline(values, T, t):
    from scipy.interpolate import BSpline
    c = _np.asarray(values, dtype=float)
    knots = _np.concatenate([[0.0] * 3, _np.linspace(0.0, T, c.size - 2), [T] * 3])
    return BSpline(knots, c, 3)(t)


def designed_motion(design: StanceDesign | None = None, corrections=None) -> dict:
    """The truth's joint angles: inverse kinematics of a designed COM path (DESIGNED).

    The designed COM path is the double integral of :func:`designed_grf`
    from the touchdown velocity ``(speed, -v_down)``, starting
    ``heel_ahead`` behind the heel contact at the height the touchdown knee
    flexion gives.  At each knot (``knot_interval``) the hip is placed so
    that the whole-body COM (wobbling masses at rest) is on the path
    raised by the heel's static compression under the designed force
    (the drives then leave room for the foot to compress) plus the
    ``corrections`` (B-splines, :data:`DESIGN_CORRECTIONS`), the trunk at
    ``lean`` plus its correction, the foot at its designed angle rolling
    about the heel then the toe; the thigh and shank follow by two-link
    inverse kinematics.  After the contact the joint angles continue from
    their take-off rates, which decay with a time constant of 10 ms (the
    drives come to rest; a fitted model may stay on the ground longer than
    the truth).

    Parameters
    ----------
    design : StanceDesign, optional
    corrections : sequence of 24 float, optional
        Default :data:`DESIGN_CORRECTIONS`.

    Returns
    -------
    dict
        ``t`` knots [s]; ``hip``, ``knee``, ``ankle`` joint angles [rad]
        (child minus parent, :mod:`runimpact.planar` conventions);
        ``hip_position`` (2,) at touchdown [m]; ``com`` (knots, 2) of the
        designed path [m].
    """
    d = design or StanceDesign()
    c = _np.asarray(DESIGN_CORRECTIONS if corrections is None else corrections, dtype=float)
    if c.shape != (24,):
        raise ValueError(f"corrections must hold 24 numbers, got shape {c.shape}")
    kin = _Kinematics(d)
    T, dt = d.contact_time, d.knot_interval
    tk = dt * _np.arange(int(round(T / dt)) + 1)
    tf, fx, fz = designed_grf(d)
    az, ax = fz / d.mass - _G, fx / d.mass
    vz = -d.v_down + _np.concatenate([[0.0], _np.cumsum(0.5 * (az[1:] + az[:-1]) * _np.diff(tf))])
    vx = d.speed + _np.concatenate([[0.0], _np.cumsum(0.5 * (ax[1:] + ax[:-1]) * _np.diff(tf))])
    z = _np.concatenate([[0.0], _np.cumsum(0.5 * (vz[1:] + vz[:-1]) * _np.diff(tf))])
    x = _np.concatenate([[0.0], _np.cumsum(0.5 * (vx[1:] + vx[:-1]) * _np.diff(tf))])
    com0, guess = kin.touchdown()
    path = _np.column_stack([com0[0] + _np.interp(tk, tf, x), com0[1] + _np.interp(tk, tf, z)])
    p = dict(d.foot)
    fzk = _np.interp(tk, tf, fz)
    delta = (-p["k1h"] + _np.sqrt(p["k1h"] ** 2 + 4 * p["k2h"] * fzk)) / (2 * p["k2h"])
    zk = path[:, 1] + delta + 0.01 * _bspline(c[:8], T, tk)
    xk = path[:, 0] + 0.01 * _bspline(c[8:16], T, tk)
    trunk = d.lean + 0.02 * _bspline(c[16:], T, tk)
    hip, knee, ankle = [], [], []
    hip0 = None
    for t, xc, zc, tr in zip(tk, xk, zk, trunk):
        th, sh, ft, h = kin.pose(float(t), (xc, zc), float(tr), guess)
        guess = (th, sh)
        hip0 = h if hip0 is None else hip0
        hip.append(th - tr)
        knee.append(sh - th)
        ankle.append(ft - sh)
    ext = tk[-1] + dt * _np.arange(1, int(round((d.t_end - T) / dt)) + 1)
    out = {"t": _np.concatenate([tk, ext]), "hip_position": _np.asarray(hip0), "com": path}
    for name, a in (("hip", hip), ("knee", knee), ("ankle", ankle)):
        a = _np.asarray(a)
        rate = (a[-1] - a[-2]) / dt
        tau = ext - T
        out[name] = _np.concatenate([a, a[-1] + rate * _AFTER * (1.0 - _np.exp(-tau / _AFTER))])
    return out


def truth_model(design: StanceDesign | None = None, corrections=None) -> _pl.PlanarModel:
    """The truth: :func:`designed_body` driven by :func:`designed_motion` (DESIGNED).

    Returns
    -------
    runimpact.planar.PlanarModel
    """
    d = design or StanceDesign()
    mo = designed_motion(d, corrections)
    return designed_body(d).with_drives(**{j: _pl.Spline(mo["t"], mo[j], name=j)
                                           for j in ("hip", "knee", "ankle")})


def truth_initial(design: StanceDesign | None = None, corrections=None) -> dict:
    """The truth's initial conditions (DESIGNED): keywords of :func:`runimpact.planar.simulate`.

    Returns
    -------
    dict
        ``q0`` (hip position [m], trunk angle ``lean`` [rad]),
        ``com_velocity`` ``(speed, -v_down)`` [m/s], ``touchdown=True``.
    """
    d = design or StanceDesign()
    h = designed_motion(d, corrections)["hip_position"]
    return {"q0": {"x": float(h[0]), "z": float(h[1]), "angle": float(d.lean)},
            "com_velocity": (float(d.speed), float(-d.v_down)), "touchdown": True}


def stance_target(result: _pl.PlanarResult, name: str = "") -> _mt.StanceTarget:
    """A simulated contact as a target: its grid rows up to take-off, GRF, trunk angle, COM height.

    Parameters
    ----------
    result : runimpact.planar.PlanarResult
        A run stopped at take-off (``stop_at_takeoff=True``).
    name : str, optional
    """
    n = len(result.t) - 1 if result.status == 1 else len(result.t)
    root = result.model.root
    return _mt.StanceTarget(result.t[:n], result.grf_x[:n], result.grf_z[:n],
                            trunk_angle=result.segments[root].angle[:n], com_z=result.com[:n, 1],
                            name=name)


def truth_target(design: StanceDesign | None = None, corrections=None, *, dt: float = 1e-3):
    """The truth simulated to take-off, as the target of the fits (DESIGNED EXPERIMENT).

    Parameters
    ----------
    design : StanceDesign, optional
    corrections : optional
        See :func:`designed_motion`.
    dt : float
        Sampling interval of the target [s] (Allen et al.'s force plate: 1 ms).

    Returns
    -------
    target : runimpact.matching.StanceTarget
    result : runimpact.planar.PlanarResult
        The truth's simulation.
    """
    d = design or StanceDesign()
    model = truth_model(d, corrections)
    res = _pl.simulate(model, d.t_end, dt=dt, stop_at_takeoff=True, **truth_initial(d, corrections))
    return stance_target(res, "designed truth"), res


def refine_design(design: StanceDesign | None = None, start=None, max_nfev: int = 80) -> _np.ndarray:
    """Find the design corrections (offline; about 20 s): least squares of the truth's GRF.

    Minimises, over the 24 coefficients of :func:`designed_motion`, the
    differences between the truth's simulated and the designed GRF (1 ms
    samples over the contact, in BW), plus the trunk's deviation from
    ``lean`` (0.3 per 5 degrees at each knot), the take-off time's from the
    contact time (50 per second) and the coefficients themselves (0.1 per
    cm or per 0.02 rad: the corrections stay small).  Its result from zero
    corrections, rounded to four decimals, is :data:`DESIGN_CORRECTIONS`.

    Returns
    -------
    ndarray (24,)
    """
    from scipy import optimize

    d = design or StanceDesign()
    body = designed_body(d)
    T = d.contact_time
    tc = _np.arange(0.0, T + 1e-12, 1e-3)
    _, fx, fz = designed_grf(d, tc)
    bw = d.body_weight

    def resid(p):
        n_bad = 2 * tc.size + int(round(T / d.knot_interval)) + 2 + p.size
        try:
            mo = designed_motion(d, p)
            m = body.with_drives(**{j: _pl.Spline(mo["t"], mo[j]) for j in ("hip", "knee", "ankle")})
            h = mo["hip_position"]
            r = _pl.simulate(m, d.t_end, dt=1e-3, stop_at_takeoff=True, touchdown=True,
                             q0={"x": float(h[0]), "z": float(h[1]), "angle": d.lean},
                             com_velocity=(d.speed, -d.v_down))
        except (ValueError, _pl.PlanarSimulationError):
            return _np.full(n_bad, 10.0)
        gz = _np.interp(tc, r.t, r.grf_z, right=0.0)
        gx = _np.interp(tc, r.t, r.grf_x, right=0.0)
        tr = _np.interp(mo["t"][:int(round(T / d.knot_interval)) + 1], r.t, r.segments["trunk"].angle)
        return _np.concatenate([(gz - fz) / bw, (gx - fx) / bw, 0.3 * _np.degrees(tr - d.lean) / 5.0,
                                [((r.takeoff or d.t_end) - T) * 50.0], 0.1 * p])

    p0 = _np.zeros(24) if start is None else _np.asarray(start, dtype=float)
    return optimize.least_squares(resid, p0, diff_step=1e-3, max_nfev=max_nfev).x


# ---------------------------------------------------------------------------
# the fits of the designed experiment
# ---------------------------------------------------------------------------

#: Search ranges of the foot coefficients (log-scaled; three decades or more
#: around plausible values, not centred on the truth's) [N/m, N/m^2,
#: N s/m^2, 1/m, 1/m^2].  k6 (horizontal damping) stays at the model's value.
FOOT_BOUNDS = {"k1": (1e3, 1e6), "k2": (1e5, 1e8), "k3": (1e3, 1e6), "k4": (0.1, 100.0),
               "k5": (10.0, 1e5)}
#: Search ranges of the wobbling couplings, as the frequency [Hz] and damping
#: ratio [-] of the equivalent linear oscillator at 10 mm
#: (:meth:`runimpact.planar.AllenCoupling.coefficients`): soft-tissue
#: frequencies of a few hertz to a few tens of hertz, damping from light to
#: critical.  Each wobbling mass gets its own k7, k8 ranges (log-scaled).
WOBBLING_BOUNDS = {"frequency": (4.0, 50.0), "damping_ratio": (0.05, 1.0), "amplitude": 0.01}
#: Half-widths of the touchdown velocity ranges around the recorded (here:
#: designed) values: forward and vertical COM velocity [m/s], trunk angular
#: velocity [rad/s] (Allen et al. fitted the initial velocities too).
VELOCITY_SPREAD = (0.2, 0.2, 1.0)
#: Settings of the stored full fits: rigid model (three seeds per limit) and
#: wobbling model (one seed; its sweeps cost three times more).
FIT_SETTINGS = {"popsize": 10, "maxiter": 300, "seeds": (0, 1, 2), "polish_evals": 6000}
RECOVERY_SETTINGS = {"popsize": 10, "maxiter": 150, "seeds": (0,), "polish_evals": 6000}
#: Settings of the reduced fit the book and the tests re-run (:func:`reduced_check`).
REDUCED_SETTINGS = {"popsize": 5, "maxiter": 30, "seed": 0}
#: Tolerances of the recovery of the truth by the wobbling model, stated
#: before the fit: touchdown velocities [m/s] and trunk angular velocity
#: [rad/s] (absolute); k3, k7, k8 (relative); k1 and k2 trade off against
#: each other (both make the static force), so each law's static force
#: ``k1 d + k2 d^2`` at the truth's largest compression of its points is
#: checked instead (relative).
RECOVERY_TOLERANCES = {"velocity": 0.02, "angular_velocity": 0.05, "k3": 0.20, "k7": 0.20,
                       "k8": 0.20, "static_force": 0.05}
#: A Table 2 compression "hits" the limit when within half its printed unit (1 mm) of it [m].
LIMIT_HIT = 0.0005
#: Smallest margin by which one condition's objective must exceed another's
#: [percentage points]: Table 1's printed precision.
ORDER_MARGIN = 0.1


def foot_free(contacts=("h", "f"), *, horizontal: bool = True, bounds: Mapping | None = None) -> dict:
    """Free foot coefficients ``k1<x> ... k5<x>`` of each law suffix ``<x>`` with :data:`FOOT_BOUNDS`.

    Parameters
    ----------
    contacts : sequence of str
        Suffixes of the laws' parameter names (:func:`designed_body`: ``h``
        heel, ``f`` ball and toe).
    horizontal : bool
        Include ``k4``, ``k5`` (else the vertical ``k1``--``k3`` only).
    bounds : mapping, optional
        Role (``"k1"`` ... ``"k5"``) -> ``(low, high)`` [SI]; default :data:`FOOT_BOUNDS`.
    """
    b = FOOT_BOUNDS if bounds is None else bounds
    roles = ("k1", "k2", "k3", "k4", "k5") if horizontal else ("k1", "k2", "k3")
    return {f"{r}{c}": (*b[r], "log") for c in contacts for r in roles}


def velocity_free(initial: Mapping, spread=VELOCITY_SPREAD) -> dict:
    """Free touchdown velocities around those of ``initial`` (:func:`truth_initial`'s keys)."""
    vx, vz = initial["com_velocity"]
    w = float(dict(initial.get("u0") or {}).get("angle", 0.0))
    return {"com_velocity.x": (vx - spread[0], vx + spread[0]),
            "com_velocity.z": (vz - spread[1], vz + spread[1]),
            "u0.angle": (w - spread[2], w + spread[2])}


def rigid_free(initial: Mapping, spread=VELOCITY_SPREAD, *, foot_bounds: Mapping | None = None) -> dict:
    """Free set of the rigid fits: 10 foot coefficients and 3 touchdown velocities.

    ``foot_bounds``: as :func:`foot_free`'s ``bounds`` (default :data:`FOOT_BOUNDS`).
    """
    return {**foot_free(bounds=foot_bounds), **velocity_free(initial, spread)}


def wobbling_free(model: _pl.PlanarModel, initial: Mapping, spread=VELOCITY_SPREAD, *,
                  foot_bounds: Mapping | None = None, wobbling_bounds: Mapping | None = None) -> dict:
    """Free set of the recovery fit: vertical foot laws, every coupling, touchdown velocities.

    The horizontal foot coefficients stay at the model's values (the recovery
    fit asks whether the wobbling couplings are recovered; 15 free values
    keep it within two minutes).  The couplings' ranges follow from
    :data:`WOBBLING_BOUNDS` (or ``wobbling_bounds``, same keys) and each
    wobbling mass; ``foot_bounds`` as :func:`foot_free`'s ``bounds``.
    """
    free = foot_free(horizontal=False, bounds=foot_bounds)
    wb = WOBBLING_BOUNDS if wobbling_bounds is None else wobbling_bounds
    (f0, f1), (z0, z1), amp = wb["frequency"], wb["damping_ratio"], wb["amplitude"]
    for w in model.wobbling:
        k7_lo, k8_lo = _pl.AllenCoupling.coefficients(w.mass, f0, z0, amp)
        k7_hi, k8_hi = _pl.AllenCoupling.coefficients(w.mass, f1, z1, amp)
        free[w.coupling.k7] = (k7_lo, k7_hi, "log")
        free[w.coupling.k8] = (k8_lo, k8_hi, "log")
    return {**free, **velocity_free(initial, spread)}


def fit_condition(target: _mt.StanceTarget, model: _pl.PlanarModel, free: Mapping, limit,
                  initial: Mapping, *, seed: int = 0, popsize: int = 10, maxiter: int = 300,
                  **kwargs) -> _fit.PlanarFitResult:
    """One fit of ``model`` to ``target`` under a foot-compression limit (:func:`runimpact.fit.fit_planar`).

    Parameters
    ----------
    target : runimpact.matching.StanceTarget
    model : runimpact.planar.PlanarModel
    free : mapping
        Free set (e.g. :func:`rigid_free`).
    limit : float, str or None
        ``"20 mm"``, ``"40 mm"``, ``"unrestricted"`` or a length [m].
    initial : mapping
        ``q0``, ``com_velocity``, ``touchdown`` (:func:`truth_initial`).
    seed, popsize, maxiter, **kwargs
        Passed to :func:`runimpact.fit.fit_planar`.
    """
    return _fit.fit_planar(model, target, free, limit=limit, q0=initial.get("q0"),
                           u0=initial.get("u0"), com_velocity=initial["com_velocity"],
                           touchdown=initial.get("touchdown", True), seed=seed, popsize=popsize,
                           maxiter=maxiter, **kwargs)


def compression_experiment(target: _mt.StanceTarget, model: _pl.PlanarModel, initial: Mapping, *,
                           limits=CONDITIONS, seeds=FIT_SETTINGS["seeds"],
                           popsize: int = FIT_SETTINGS["popsize"],
                           maxiter: int = FIT_SETTINGS["maxiter"],
                           polish_evals: int = FIT_SETTINGS["polish_evals"],
                           spread=VELOCITY_SPREAD, foot_bounds: Mapping | None = None) -> dict:
    """Fit a (rigid) model to a target under each foot-compression limit, with several seeds.

    ``spread``: half-widths of the touchdown velocity ranges (:func:`velocity_free`);
    ``foot_bounds``: the foot coefficients' ranges (:func:`foot_free`, default :data:`FOOT_BOUNDS`).

    Returns
    -------
    dict
        Limit -> list of :class:`runimpact.fit.PlanarFitResult` (one per seed).
    """
    free = rigid_free(initial, spread, foot_bounds=foot_bounds)
    return {lim: [fit_condition(target, model, free, lim, initial, seed=s, popsize=popsize,
                                maxiter=maxiter, polish_evals=polish_evals) for s in seeds]
            for lim in limits}


def recovery_experiment(target: _mt.StanceTarget, model: _pl.PlanarModel, initial: Mapping, *,
                        limit="20 mm", seeds=RECOVERY_SETTINGS["seeds"],
                        popsize: int = RECOVERY_SETTINGS["popsize"],
                        maxiter: int = RECOVERY_SETTINGS["maxiter"],
                        polish_evals: int = RECOVERY_SETTINGS["polish_evals"]) -> list:
    """Fit the model of the truth's own structure (wobbling masses) under the 20 mm limit.

    Returns
    -------
    list of runimpact.fit.PlanarFitResult
    """
    free = wobbling_free(model, initial)
    return [fit_condition(target, model, free, limit, initial, seed=s, popsize=popsize,
                          maxiter=maxiter, polish_evals=polish_evals) for s in seeds]


def _row(res: _fit.PlanarFitResult) -> dict:
    out = res.as_dict()
    out["elapsed"] = round(float(out["elapsed"]), 1)
    return out


def target_identity(target: _mt.StanceTarget) -> dict:
    """What identifies a target in the stored fits: length, contact time, peaks and a checksum [SI]."""
    return {"name": target.name, "n": target.n, "dt": target.dt, "contact_time": target.contact_time,
            "peak_fz": float(_np.max(target.grf_z)), "peak_abs_fx": float(_np.max(_np.abs(target.grf_x))),
            "sum_abs_f": float(_np.sum(_np.abs(target.grf_z)) + _np.sum(_np.abs(target.grf_x)))}


def _same_identity(a: Mapping, b: Mapping) -> list:
    bad = []
    for k in ("n", "name"):
        if a.get(k) != b.get(k):
            bad.append(f"{k} {a.get(k)!r} vs {b.get(k)!r}")
    for k in ("dt", "contact_time", "peak_fz", "peak_abs_fx", "sum_abs_f"):
        x, y = a.get(k), b.get(k)
        if not (isinstance(x, (int, float)) and isinstance(y, (int, float))
                and abs(x - y) <= 1e-6 * max(1.0, abs(y))):
            bad.append(f"{k} {x!r} vs {y!r}")
    return bad


def write_experiment_fits(path=None, design: StanceDesign | None = None) -> Path:
    """Run every full fit of the designed experiment and store them (a few minutes on two cores).

    Nine rigid fits (three limits x :data:`FIT_SETTINGS` seeds) and the
    recovery fit(s) of the wobbling model (:data:`RECOVERY_SETTINGS`), with
    the truth's identity, parameters, initial conditions and compressions.

    Returns
    -------
    pathlib.Path
    """
    d = design or StanceDesign()
    target, truth_res = truth_target(d)
    model = truth_res.model
    initial = truth_initial(d)
    rigid = compression_experiment(target, model.rigid(), initial)
    wob = recovery_experiment(target, model, initial)
    out = {"note": "DESIGNED EXPERIMENT with known truth (not triple-jump data): "
                   "runimpact.studies.pin_linked.write_experiment_fits()",
           "target": target_identity(target),
           "truth": {"params": {k: float(v) for k, v in model.params.items() if k != "g"},
                     "initial": {"q0": initial["q0"], "com_velocity": list(initial["com_velocity"]),
                                 "u0": {"angle": 0.0}},
                     "compression": {c: float(h.compression.max()) for c, h in truth_res.contacts.items()},
                     "horizontal": {c: float(_np.abs(h.s).max()) for c, h in truth_res.contacts.items()},
                     "excursions": {w: float(h.excursion.max()) for w, h in truth_res.wobbling.items()}},
           "settings": {"rigid": {k: (list(v) if isinstance(v, tuple) else v) for k, v in FIT_SETTINGS.items()},
                        "recovery": {k: (list(v) if isinstance(v, tuple) else v)
                                     for k, v in RECOVERY_SETTINGS.items()}},
           "rigid": {lim: [_row(r) for r in rows] for lim, rows in rigid.items()},
           "wobbling": [_row(r) for r in wob]}
    p = Path(EXPERIMENT_FILE if path is None else path)
    p.write_text(_json.dumps(out, indent=1) + "\n", encoding="utf-8")
    return p


def experiment_fits(path=None, *, target: _mt.StanceTarget | None = None) -> dict:
    """The stored fits of the designed experiment (:func:`write_experiment_fits`).

    Parameters
    ----------
    path : path-like, optional
        Default :data:`EXPERIMENT_FILE`.
    target : runimpact.matching.StanceTarget, optional
        If given, check that the fits are of this target.

    Raises
    ------
    FileNotFoundError
        If there is no file (the message says how to make it).
    ValueError
        If the stored fits are of another target (the message names the differences).
    """
    p = Path(EXPERIMENT_FILE if path is None else path)
    if not p.is_file():
        raise FileNotFoundError(f"no stored fits of the designed experiment at {str(p)!r}: run "
                                f"runimpact.studies.pin_linked.write_experiment_fits()")
    stored = _json.loads(p.read_text(encoding="utf-8"))
    if target is not None:
        bad = _same_identity(target_identity(target), stored.get("target", {}))
        if bad:
            raise ValueError(f"the stored fits at {str(p)!r} are of another target: "
                             f"{'; '.join(bad)} (given vs stored); regenerate them with "
                             f"write_experiment_fits()")
    return stored


def best_row(rows) -> dict:
    """The stored fit of lowest objective."""
    return min(rows, key=lambda r: r["objective"])


def evaluate_row(row: Mapping, target: _mt.StanceTarget, model: _pl.PlanarModel,
                 initial: Mapping) -> dict:
    """Re-evaluate a stored fit: Allen's objective of its parameters, now.

    Returns
    -------
    dict
        As :meth:`runimpact.fit.PlanarObjective.evaluate` for one run (floats).
    """
    free = {k: (*v, "log") if k in row["log"] else tuple(v) for k, v in row["free"].items()}
    obj = _fit.PlanarObjective(model, target, free, limit=row["limit"], q0=initial.get("q0"),
                               u0=initial.get("u0"), com_velocity=initial["com_velocity"],
                               touchdown=initial.get("touchdown", True))
    x = _np.array([[row["params"][k]] for k in obj.names])
    ev = obj.evaluate(x)
    return {k: (float(v[0]) if isinstance(v, _np.ndarray) else v) for k, v in ev.items()
            if k not in ("sweep", "excursions")}


def ordering_decision(rigid: Mapping[str, list]) -> dict:
    """Decide ``akyy12.claim.ordering`` on stored rigid fits (rows of :func:`write_experiment_fits`).

    The claim holds when (a) the best objective of each condition exceeds
    the next one's by more than the margin, 20 mm > 40 mm > unrestricted
    (margin: the largest spread of the objective over the seeds of a
    condition, the search's reproducibility, and at least
    :data:`ORDER_MARGIN`); (b) the best 20 mm fit hits its limit (a foot
    displacement within :data:`LIMIT_HIT` of 20 mm); and (c) the best
    unrestricted fit compresses the foot by more than 40 mm.

    Returns
    -------
    dict
        ``value`` (bool), ``best`` (condition -> objective [%]),
        ``margin`` [%], ``ordered``, ``hits_limit``, ``needs_more_than_40mm``,
        ``d_vertical`` / ``d_horizontal`` (condition -> [m]).
    """
    best = {c: best_row(rigid[c]) for c in CONDITIONS}
    J = {c: best[c]["objective"] for c in CONDITIONS}
    spread = max(max(r["objective"] for r in rigid[c]) - min(r["objective"] for r in rigid[c])
                 for c in CONDITIONS)
    margin = max(ORDER_MARGIN, spread)
    ordered = J["20 mm"] > J["40 mm"] + margin and J["40 mm"] > J["unrestricted"] + margin
    b20 = best["20 mm"]
    hits = max(b20["d_vertical"], b20["d_horizontal"]) >= 0.020 - LIMIT_HIT
    more = best["unrestricted"]["d_vertical"] > 0.040
    return {"value": bool(ordered and hits and more), "best": J, "margin": margin, "ordered": ordered,
            "hits_limit": hits, "needs_more_than_40mm": more,
            "d_vertical": {c: best[c]["d_vertical"] for c in CONDITIONS},
            "d_horizontal": {c: best[c]["d_horizontal"] for c in CONDITIONS}}


def match_threshold() -> float:
    """Allen et al.'s own scale of a match [%]: the largest phase score of the fits they say
    "best match[ed] recorded forces" (the unrestricted rows of Table 1, :data:`TOTALS_ID`)."""
    totals = list(published(TOTALS_ID))
    return max(totals[CONDITIONS.index("unrestricted")::len(CONDITIONS)])


def internal_loading_decision(rigid: Mapping[str, list], wobbling: list, joint_loads: Mapping) -> dict:
    """Decide ``akyy12.claim.internal_loading`` on the stored fits of the designed experiment.

    The claim holds when (a) the rigid pin-linked model cannot match the
    truth's GRF with the realistic 20 mm limit (its best objective exceeds
    :func:`match_threshold`, Allen et al.'s scale of a match), (b) the
    model with the truth's internal compliance (its wobbling masses, fitted
    under the same limit) can (objective at most the threshold), and (c)
    the rigid model's best match of the GRF (the limit of lowest objective)
    gets the truth's internal loads wrong: its joint reaction forces differ
    from the truth's by more than the threshold (the largest over hip, knee
    and ankle of :func:`joint_load_difference`'s RMS measure).

    Parameters
    ----------
    rigid : mapping
        Condition -> stored rows of the rigid fits.
    wobbling : list
        Stored rows of the recovery fit.
    joint_loads : mapping
        :func:`designed_joint_loads` (condition -> ``largest`` [%], and ``best``).

    Returns
    -------
    dict
        ``value`` (bool), ``threshold`` [%], ``rigid_20mm``, ``compliant_20mm`` [%],
        ``joint_load_difference`` [%] (of the best rigid match, ``joint_load_condition``),
        ``no_match_20mm``, ``compliant_matches``, ``loads_differ``.
    """
    th = match_threshold()
    r20 = best_row(rigid["20 mm"])["objective"]
    wob = best_row(wobbling)["objective"]
    c = joint_loads["best"]
    jl = float(joint_loads[c]["largest"])
    a, b, d = r20 > th, wob <= th, jl > th
    return {"value": bool(a and b and d), "threshold": th, "rigid_20mm": r20, "compliant_20mm": wob,
            "joint_load_difference": jl, "joint_load_condition": c, "no_match_20mm": a,
            "compliant_matches": b, "loads_differ": d}


def recovery_errors(params: Mapping, truth: Mapping) -> dict:
    """Errors of a recovery fit against the truth, with :data:`RECOVERY_TOLERANCES`.

    Parameters
    ----------
    params : mapping
        Fitted free values [SI] (a stored row's ``params``).
    truth : mapping
        The stored ``truth`` record (``params``, ``initial``, ``compression``).

    Returns
    -------
    dict
        Name -> ``(error, tolerance, ok)``: velocities as absolute errors
        [m/s, rad/s], coefficients and static forces as relative errors [-].
    """
    tp = truth["params"]
    vx, vz = truth["initial"]["com_velocity"]
    w = truth["initial"].get("u0", {}).get("angle", 0.0)
    tol = RECOVERY_TOLERANCES
    out = {}
    for name, ref, t in (("com_velocity.x", vx, tol["velocity"]), ("com_velocity.z", vz, tol["velocity"]),
                         ("u0.angle", w, tol["angular_velocity"])):
        if name in params:
            e = abs(params[name] - ref)
            out[name] = (e, t, e <= t)
    for name, v in params.items():
        if name in tp and name[:2] in ("k3", "k7", "k8"):
            e = abs(v / tp[name] - 1.0)
            out[name] = (e, tol[name[:2]], e <= tol[name[:2]])
    comp = truth["compression"]
    for suffix, points in (("h", ("heel",)), ("f", ("ball", "toe"))):
        if f"k1{suffix}" in params and f"k2{suffix}" in params:
            dmax = max(comp[c] for c in points)

            def force(k1, k2):
                return k1 * dmax + k2 * dmax ** 2

            e = abs(force(params[f"k1{suffix}"], params[f"k2{suffix}"])
                    / force(tp[f"k1{suffix}"], tp[f"k2{suffix}"]) - 1.0)
            out[f"static_force_{suffix}"] = (e, tol["static_force"], e <= tol["static_force"])
    return out


def reduced_check(target: _mt.StanceTarget | None = None, model: _pl.PlanarModel | None = None,
                  initial: Mapping | None = None, *, stored: Mapping | None = None,
                  limit: str = "unrestricted", settings: Mapping | None = None) -> dict:
    """Re-run a reduced rigid fit and compare it with the stored full fit of the same limit.

    The book runs this instead of the full fits (about 5 s).  It passes when
    the reduced fit's objective is at most 1.3 times the stored best (the
    convention of the validation chapter's stored fits) and its largest
    vertical foot compression within 3 mm of the stored best's.

    Parameters
    ----------
    target, model, initial : optional
        Default the designed truth, its rigid model and its initial conditions.
    stored : mapping, optional
        Default :func:`experiment_fits` (checked against ``target``).
    limit : str
    settings : mapping, optional
        Default :data:`REDUCED_SETTINGS`.

    Returns
    -------
    dict
        ``fit`` (PlanarFitResult), ``stored`` (best stored row), ``ok``,
        ``objective_ratio``, ``compression_difference`` [m].
    """
    if target is None:
        target, res = truth_target()
        model = res.model.rigid() if model is None else model
    if initial is None:
        initial = truth_initial()
    if model is None:
        model = truth_model().rigid()
    stored = experiment_fits(target=target) if stored is None else stored
    s = dict(REDUCED_SETTINGS if settings is None else settings)
    res = fit_condition(target, model, rigid_free(initial), limit, initial, seed=s.get("seed", 0),
                        popsize=s["popsize"], maxiter=s["maxiter"])
    best = best_row(stored["rigid"][limit])
    ratio = res.objective / best["objective"]
    dd = res.d_vertical - best["d_vertical"]
    return {"fit": res, "stored": best, "objective_ratio": ratio, "compression_difference": dd,
            "ok": bool(ratio <= 1.3 and abs(dd) <= 0.003)}


def _fmt_mm(x) -> str:
    return f"{1e3 * x:.1f} mm"


def designed_experiment() -> Mapping[str, Outcome]:
    """Decide Allen et al.'s two claims on the designed experiment (stored fits, re-evaluated).

    The stored full fits (:data:`EXPERIMENT_FILE`) are checked against the
    truth computed now (same target) and their best parameters re-evaluated
    (same objective); then :func:`ordering_decision` and
    :func:`internal_loading_decision` (with :func:`designed_joint_loads`)
    decide.  The scorecard combines these with the runner's (:func:`claims`).

    Returns
    -------
    dict
        Both target ids -> :class:`~runimpact.book.scorecard.Outcome` (bool).

    Raises
    ------
    FileNotFoundError, ValueError
        If the stored fits are missing or of another target.
    RuntimeError
        If a stored fit no longer gives its stored objective.
    """
    target, truth_res = truth_target()
    stored = experiment_fits(target=target)
    model = truth_res.model
    initial = truth_initial()
    rigid = model.rigid()
    for label, rows, mdl in [*((f"rigid {c}", stored["rigid"][c], rigid) for c in CONDITIONS),
                             ("wobbling", stored["wobbling"], model)]:
        row = best_row(rows)
        now = evaluate_row(row, target, mdl, initial)["objective"]
        if abs(now - row["objective"]) > 1e-6 * max(1.0, row["objective"]):
            raise RuntimeError(f"the stored {label} fit gives {now:.6g} % now, {row['objective']:.6g} % "
                               f"stored: regenerate the stored fits (write_experiment_fits)")
    o = ordering_decision(stored["rigid"])
    jl = designed_joint_loads(stored, target, truth_res, initial)
    il = internal_loading_decision(stored["rigid"], stored["wobbling"], jl)
    tr = stored["truth"]
    head = ("DESIGNED EXPERIMENT with known truth, not triple-jump data: a planar running stance "
            "(de Leva body, 72.6 kg; designed hip/knee/ankle angles; Allen wobbling masses in trunk, "
            "thigh and shank; Allen foot laws compressing at most "
            f"{_fmt_mm(max(tr['compression'].values()))} vertically, "
            f"{_fmt_mm(max(tr['horizontal'].values()))} horizontally); its simulated GRF on a 1 ms grid "
            "is the target; the RIGID pin-linked model (wobbling masses fixed to their segments) is "
            "fitted with Allen et al.'s score + foot penalty (differential evolution, "
            f"{len(FIT_SETTINGS['seeds'])} independent searches per limit). ")
    bests = ", ".join(f"{c} {o['best'][c]:.2f} % (vertical {_fmt_mm(o['d_vertical'][c])}, "
                      f"horizontal {_fmt_mm(o['d_horizontal'][c])})" for c in CONDITIONS)
    note_o = (head + f"Best objective and foot displacement per limit: {bests}. Test: (a) 20 mm > 40 mm > "
              f"unrestricted by more than {o['margin']:.2f} points (the searches' largest spread, at least "
              f"{ORDER_MARGIN}): {o['ordered']}; (b) the 20 mm fit hits its limit (within "
              f"{_fmt_mm(LIMIT_HIT)}): {o['hits_limit']}; (c) the unrestricted fit compresses the foot "
              f"by more than 40 mm: {o['needs_more_than_40mm']}. The claim holds only if all three do.")
    note_il = (head + f"Test: (a) the rigid model's best objective under the 20 mm limit lies above Allen et "
               f"al.'s own scale of a match, {il['threshold']:.1f} % (the largest score of their 'best match' "
               f"fits, Table 1 unrestricted): {il['rigid_20mm']:.2f} %, {_yn(il['no_match_20mm'])}; (b) the model "
               f"with the truth's internal compliance (its wobbling masses, fitted under the same limit) "
               f"matches: {il['compliant_20mm']:.2f} %, {_yn(il['compliant_matches'])}; (c) the rigid model's best "
               f"GRF match ({il['joint_load_condition']}) gets the truth's joint reaction forces wrong by more "
               f"than the scale of a match (largest RMS difference of hip, knee, ankle in % of the truth's "
               f"peak): {il['joint_load_difference']:.1f} %, {_yn(il['loads_differ'])}. Holds on the designed "
               f"experiment: {_yn(il['value'])}.")
    d_max = max(o["d_vertical"].values())
    if d_max < 0.020 and not o["ordered"]:
        note_o += (f" Here the rigid model compresses its foot by at most {_fmt_mm(d_max)} under "
                   f"every limit (the truth's foot: {_fmt_mm(max(tr['compression'].values()))}): the "
                   f"compliance it lacks shows as a residual of about {o['best']['unrestricted']:.1f} "
                   f"% at any limit, not as a need for more foot compression.")
    note_o += f" Holds on the designed experiment: {_yn(o['value'])}."
    return {ORDERING_ID: Outcome(o["value"], note_o), INTERNAL_LOADING_ID: Outcome(il["value"], note_il)}


__all__ += ["ORDERING_ID", "INTERNAL_LOADING_ID", "EXPERIMENT_FILE", "StanceDesign",
            "DESIGN_CORRECTIONS", "designed_body", "designed_grf", "designed_motion", "truth_model",
            "truth_initial", "stance_target", "truth_target", "refine_design", "FOOT_BOUNDS",
            "WOBBLING_BOUNDS", "VELOCITY_SPREAD", "FIT_SETTINGS", "RECOVERY_SETTINGS",
            "REDUCED_SETTINGS", "RECOVERY_TOLERANCES", "LIMIT_HIT", "ORDER_MARGIN", "foot_free",
            "velocity_free", "rigid_free", "wobbling_free", "fit_condition", "compression_experiment",
            "recovery_experiment", "target_identity", "write_experiment_fits", "experiment_fits",
            "best_row", "evaluate_row", "ordering_decision", "match_threshold",
            "internal_loading_decision", "recovery_errors", "reduced_check", "designed_experiment"]


# ---------------------------------------------------------------------------
# the study on a real runner (a running stance, not the triple jump)
# ---------------------------------------------------------------------------
#
# The same structure as :func:`designed_body` -- HAT, thigh, shank, foot,
# angle-driven hip, knee and ankle, wobbling masses in HAT, thigh and shank,
# Allen foot laws at heel, ball and toe -- built for a measured runner
# (:func:`load_runner`): segment lengths from the static calibration, de Leva
# inertias scaled to the runner's mass, the stance leg's joint angles of each
# stance as drives (:func:`runimpact.kinematics.stance_kinematics`), and the
# measured GRF of the same stance as the target.  The fits reuse
# :func:`compression_experiment` and :func:`recovery_experiment`'s free sets.
#
# Choices, stated once:
#
# - the HAT moves with the pelvis (the RBDS marker set has no trunk or arm
#   markers: :mod:`runimpact.kinematics`); its mass is head, trunk, arms and
#   the swing leg lumped at the designed heights (:class:`StanceDesign`);
#   its origin is the stance hip (the midpoint of the hips lies a few mm
#   from it in the sagittal plane);
# - the HAT angle is FREE (the base's angle coordinate, as in the designed
#   body and in Allen et al., whose trunk angle is a degree of freedom and
#   an independent check): it starts at the measured HAT angle and rate,
#   the rate being fitted within :data:`VELOCITY_SPREAD`; the measured HAT
#   angle is the target's ``trunk_angle`` (check only, not in the score);
# - the touchdown COM velocity is measured by the force impulse
#   (:func:`runimpact.kinematics.impulse_velocity`: the step's GRF integrated for the whole
#   body's COM velocity, periodic over the step), in the belt frame, and
#   fitted within :data:`RUNNER_VELOCITY_SPREAD` of it (the pelvis
#   velocity, the first reading, is kept in the stored initial conditions
#   for comparison);
# - foot contact points: the sole lies at the standing ankle height below
#   the ankle; heel under the heel marker, ball under the MTP line, toe at
#   de Leva's foot length ahead of the heel (no toe marker);
# - target: horizontal (anterior) and vertical GRF, both low-pass filtered
#   as :func:`runimpact.data.stances` filters the vertical force (zero-lag
#   Butterworth, 50 Hz, order 4), interpolated on a 1 ms grid from the
#   force-plate touchdown (Allen et al.'s force plate: 1 ms);
# - training and held-out stances: the first stances of one foot
#   (:data:`RUNNER_SPLIT`); a held-out stance is simulated with the
#   coefficients of the best training fit and its OWN measured drives and
#   touchdown velocities (nothing fitted to it).

#: Scorecard target: Table 2's unrestricted vertical compressions.
COMPRESSION_ID = "akyy12.compression"
#: The stored full fits of the runner study, next to this module.
RUNNER_FILE = Path(__file__).with_name("pin_linked_runner_fits.json")
#: The chapter's runner (subject, speed [m/s]) and stance foot.
RUNNER = {"subject": "RBDS008", "speed": 3.5, "side": "R"}
#: (``RUNNER`` is the chapter's choice of runner, passed explicitly where a
#: function is called without one; :func:`load_runner` itself has no default.)
#: Indices among the stances of the chosen foot: fitted (three, in place of
#: Allen's hop, step and jump) and held out.
RUNNER_SPLIT = {"training": (0, 1, 2), "held_out": (3, 4, 5, 6, 7)}
#: Settings of the stored runner fits (two seeds per fit, to show how far
#: the search repeats itself).
RUNNER_SETTINGS = {"rigid": {"popsize": 8, "maxiter": 120, "seeds": (0, 1), "polish_evals": 2000},
                   "wobbling": {"popsize": 6, "maxiter": 80, "seeds": (0, 1), "polish_evals": 1500}}
#: Search ranges of the runner's foot coefficients (:data:`FOOT_BOUNDS`'s
#: meaning and units), wider below than the designed experiment's: the
#: first reading's fits ended at the lower bounds of k2, k3, k4 and k5.
RUNNER_FOOT_BOUNDS = {"k1": (1e3, 1e6), "k2": (1e3, 1e8), "k3": (10.0, 1e6), "k4": (1e-3, 100.0),
                      "k5": (0.1, 1e5)}
#: Search ranges of the runner's wobbling couplings (:data:`WOBBLING_BOUNDS`'s
#: meaning), softer and less damped below: the first reading's fits ended
#: at the lower bounds of k7 (thigh, shank) and k8 (trunk).
RUNNER_WOBBLING_BOUNDS = {"frequency": (1.0, 50.0), "damping_ratio": (0.01, 1.0), "amplitude": 0.01}
#: Half-widths of the runner's touchdown velocity ranges around the measured
#: values (:data:`VELOCITY_SPREAD`'s meaning): forward and vertical COM
#: velocity [m/s], HAT angular velocity [rad/s] -- wider than the designed
#: experiment's: the lumped HAT (swing leg and arms at fixed heights) is
#: not the body, and the pelvis stands in for the HAT's rotation.
RUNNER_VELOCITY_SPREAD = (0.3, 0.4, 2.0)
#: Settings of the held-out fits of the touchdown velocities only (coefficients transferred).
RUNNER_HELD_OUT_SETTINGS = {"popsize": 6, "maxiter": 40, "seed": 0, "polish_evals": 300}
#: Reduced fit of the runner (CI): rigid, unrestricted, first training stance.
RUNNER_REDUCED_SETTINGS = {"popsize": 4, "maxiter": 12, "seed": 0}
#: Sampling interval of the runner's targets [s].
RUNNER_DT = 1e-3


@dataclass(frozen=True)
class Runner:
    """A measured runner: identity, calibration, forces and the stances of one foot.

    Attributes
    ----------
    subject : str
    speed : float
        Treadmill speed [m/s].
    mass, height : float
        [kg], [m].
    sex : str
        ``"male"`` or ``"female"`` (de Leva's tables).
    side : str
        Stance foot modelled (``"R"`` or ``"L"``).
    calibration : runimpact.kinematics.Calibration
    forces : runimpact.data.ForceTrial
    stances : list of runimpact.kinematics.StanceKinematics
        The stances of ``side``, in the trial's order.
    """

    subject: str
    speed: float
    mass: float
    height: float
    sex: str
    side: str
    calibration: object
    forces: object
    stances: list

    def identity(self) -> dict:
        """What identifies the runner in the stored fits."""
        return {"subject": self.subject, "speed": float(self.speed), "mass": float(self.mass),
                "height": float(self.height), "sex": self.sex, "side": self.side,
                "lengths": {k: round(float(v), 6) for k, v in self.calibration.lengths.items()}}


def runner_from_trials(static, markers, forces, info, *, side: str = "R", max_gap: float | None = 0.05,
                       steps=None) -> Runner:
    """A :class:`Runner` from loaded trials.

    Parameters
    ----------
    static, markers : runimpact.data.MarkerTrial
        Static and running marker trials.
    forces : runimpact.data.ForceTrial
        The running trial's forces.
    info : runimpact.data.Subject
        Mass, height, sex.
    side : {"R", "L"}
    max_gap : float or None
        Longest marker gap filled [s] (:func:`runimpact.kinematics.track`).
    steps : sequence of runimpact.data.Step, optional
        Default :func:`runimpact.data.stances` of ``forces``.
    """
    cal = _km.calibrate(static)
    kin = _km.track(markers, cal, max_gap=max_gap)
    with _warnings.catch_warnings():
        _warnings.filterwarnings("ignore", message=".*leaves the record", category=RuntimeWarning)
        st = _km.stance_kinematics(kin, forces, steps=steps, side=side)
    sex = {"M": "male", "F": "female"}.get(str(info.sex).upper()[:1], "male")
    return Runner(str(info.subject), float(forces.speed), float(info.mass), float(info.height), sex, side,
                  cal, forces, st)


def load_runner(subject: str, speed: float, *, side: str = "R",
                path=None, max_gap: float | None = 0.05) -> Runner:
    """Load a runner of the RBDS data set (:mod:`runimpact.data`) as a :class:`Runner`.

    Raises
    ------
    runimpact.data.DataNotFoundError
        If the data are not found.
    """
    from .. import data as _dt
    return runner_from_trials(_dt.load_static(subject, path=path), _dt.load_markers(subject, speed, path=path),
                              _dt.load_forces(subject, speed, path=path), _dt.subject_info(subject, path=path),
                              side=side, max_gap=max_gap)


def _runner_inertia(runner: Runner) -> tuple[_Body, dict]:
    """De Leva segments of the runner (measured thigh and shank lengths) and the foot's points."""
    d = StanceDesign(mass=runner.mass, stature=runner.height)
    s, cal = runner.side, runner.calibration
    length = {k: _an.mean_length(k, runner.sex, runner.height)
              for k in ("head", "trunk", "upper_arm", "forearm", "hand", "foot")}
    length["thigh"] = float(cal.lengths[f"thigh_{s}"])
    length["shank"] = float(cal.lengths[f"shank_{s}"])
    seg = {k: _an.segment_parameters(k, runner.mass, length[k], runner.sex) for k in length}
    ht = _an.combine([(seg["head"], 0.0), (seg["trunk"], seg["head"].length)])
    m_arms = 2.0 * sum(seg[k].mass for k in ("upper_arm", "forearm", "hand"))
    m_swing = seg["thigh"].mass + seg["shank"].mass + seg["foot"].mass
    z_ht = ht.length - ht.com
    m_hat = ht.mass + m_arms + m_swing
    z_hat = (ht.mass * z_ht + m_arms * d.arms_height + m_swing * d.swing_height) / m_hat
    i_hat = (ht.inertia + ht.mass * (z_ht - z_hat) ** 2
             + m_arms * (d.arms_radius ** 2 + (d.arms_height - z_hat) ** 2)
             + m_swing * (d.swing_radius ** 2 + (d.swing_height - z_hat) ** 2))
    pts = cal.planar_points()[f"foot_{s}"]
    sole = -float(cal.centres[f"ankle_{s}"][1])       # the floor at Y = 0 in the static trial
    heel_x, ball_x = pts["heel"][0], pts["mtp"][0]
    foot_pts = {"heel": (heel_x, sole), "ball": (ball_x, sole), "toe": (heel_x + length["foot"], sole)}
    foot_com = (heel_x + seg["foot"].com, 0.5 * sole)
    body = _Body(seg["thigh"], seg["shank"], seg["foot"], ht, seg["trunk"].length, m_hat, z_hat, i_hat,
                 z_ht, foot_com)
    return body, foot_pts


def runner_body(runner: Runner) -> _pl.PlanarModel:
    """The runner's body with wobbling masses, drives held at zero (structure of :func:`designed_body`).

    Segment lengths of thigh and shank from the static calibration, de Leva
    (1996) inertias scaled to the runner's mass and stature, HAT lumped as
    in :func:`designed_body` (arms and swing leg at designed heights); the
    wobbling fractions, couplings and foot coefficients start at the
    designed values (:class:`StanceDesign`), which the fits replace.
    """
    d = StanceDesign(mass=runner.mass, stature=runner.height)
    b, foot_pts = _runner_inertia(runner)
    f = d.wobbling_fraction
    ht = b.head_trunk
    m_w, i_w = f * ht.mass, f * ht.inertia
    m_fix = b.m_hat - m_w
    z_fix = (b.m_hat * b.z_hat - m_w * b.z_head_trunk) / m_fix
    i_fix = b.i_hat - (i_w + m_w * (b.z_head_trunk - b.z_hat) ** 2) - m_fix * (z_fix - b.z_hat) ** 2
    trunk = _pl.Segment("trunk", m_fix, i_fix, com=(0.0, z_fix),
                        points={"proximal": (0.0, 0.0), "distal": (0.0, b.trunk_length)})

    def leg(name, p):
        return _pl.Segment(name, (1 - f) * p.mass, (1 - f) * p.inertia, com=(0.0, -p.com),
                           points={"proximal": (0.0, 0.0), "distal": (0.0, -p.length)})

    thigh, shank = leg("thigh", b.thigh), leg("shank", b.shank)
    foot = _pl.Segment("foot", b.foot.mass, b.foot.inertia, com=b.foot_com, points=foot_pts)
    zero = _pl.Spline.constant(0.0, 1.0)
    joints = [_pl.Joint("hip", "trunk", "thigh", "origin", drive=zero),
              _pl.Joint("knee", "thigh", "shank", "distal", drive=zero),
              _pl.Joint("ankle", "shank", "foot", "distal", drive=zero)]
    masses = {"trunk": (m_w, i_w, (0.0, b.z_head_trunk)),
              "thigh": (f * b.thigh.mass, f * b.thigh.inertia, (0.0, -b.thigh.com)),
              "shank": (f * b.shank.mass, f * b.shank.inertia, (0.0, -b.shank.com))}
    wob, params = [], dict(d.foot)
    for name, freq, zeta in d.couplings:
        m, i, c = masses[name]
        wob.append(_pl.WobblingMass(f"{name}_w", name, m, i, c,
                                    _pl.AllenCoupling(f"k7_{name}", f"k8_{name}")))
        params[f"k7_{name}"], params[f"k8_{name}"] = _pl.AllenCoupling.coefficients(
            m, freq, zeta, d.coupling_amplitude)
    fore = (_ct.AllenContact({"k1": "k1f", "k2": "k2f", "k3": "k3f"}),
            _ct.AllenHorizontalContact({"k4": "k4f", "k5": "k5f", "k6": "k6f"}))
    heel = (_ct.AllenContact({"k1": "k1h", "k2": "k2h", "k3": "k3h"}),
            _ct.AllenHorizontalContact({"k4": "k4h", "k5": "k5h", "k6": "k6h"}))
    contacts = [_pl.ContactPoint("foot", "heel", *heel), _pl.ContactPoint("foot", "ball", *fore),
                _pl.ContactPoint("foot", "toe", *fore)]
    return _pl.PlanarModel(f"runner-{runner.subject}", [trunk, thigh, shank, foot], joints, _pl.Base("trunk"),
                           wob, contacts, params,
                           title=f"{runner.subject} running stance at {runner.speed:g} m/s ({runner.side} foot)",
                           citation="after Allen, King & Yeadon (2012); RBDS data (Fukuchi et al. 2017)")


def _lowpassed_forces(forces):
    from .. import data as _dt
    fx = _dt.lowpass(_np.asarray(forces.fx, dtype=float), forces.fs, _dt.DEFAULT_CUTOFF, 4)
    fz = _dt.lowpass(_np.asarray(forces.fy, dtype=float), forces.fs, _dt.DEFAULT_CUTOFF, 4)
    return _np.asarray(forces.t, dtype=float), fx, fz


def runner_stance(runner: Runner, k: int, body: _pl.PlanarModel | None = None, *, _filtered=None):
    """Stance ``k`` of the runner's foot: the driven model, the target and the initial conditions.

    Returns
    -------
    model : runimpact.planar.PlanarModel
        :func:`runner_body` (wobbling) driven by the stance's hip, knee and
        ankle splines; ``model.rigid()`` is the pin-linked model.
    target : runimpact.matching.StanceTarget
        The stance's filtered GRF on a 1 ms grid, with the measured HAT angle.
    initial : dict
        ``q0`` (HAT angle), ``u0`` (HAT rate), ``com_velocity`` (force
        impulse, belt frame: :func:`runimpact.kinematics.impulse_velocity`), ``touchdown=True``,
        and ``pelvis_velocity`` (the pelvis markers', for comparison) [m, rad, m/s, rad/s].

    Raises
    ------
    ValueError
        If the stance is the trial's last (no next touchdown for the impulse).
    """
    st = runner.stances[k]
    s = runner.side
    body = runner_body(runner) if body is None else body
    samples = st.drive_samples()
    drives = {j: _pl.Spline(*samples[f"{j}_{s}"], name=f"{j}_{s}") for j in ("hip", "knee", "ankle")}
    model = body.with_drives(**drives)
    t, fx, fz = _lowpassed_forces(runner.forces) if _filtered is None else _filtered
    n = int(_math.floor(st.contact_time / RUNNER_DT + 1e-9)) + 1
    tk = RUNNER_DT * _np.arange(n)
    from scipy.interpolate import make_interp_spline
    hs = make_interp_spline(st.t, st.segment_angles["hat"], k=5)
    target = _mt.StanceTarget(tk, _np.interp(st.t_on + tk, t, fx), _np.interp(st.t_on + tk, t, fz),
                              trunk_angle=hs(tk), name=f"{runner.subject} {runner.speed:g} m/s stance "
                                                      f"{st.index} ({s})")
    pel = st.belt_frame()["pelvis"]
    vx = float(make_interp_spline(st.t, pel[:, 0], k=5)(0.0, 1))
    vz = float(make_interp_spline(st.t, pel[:, 1], k=5)(0.0, 1))
    if st.step.flight_time is None:
        raise ValueError(f"stance {k} is the trial's last: no next touchdown for the force impulse")
    v_imp = _km.impulse_velocity(t, fx, fz, st.t_on, st.t_on + st.contact_time + st.step.flight_time,
                             runner.mass, runner.speed)
    initial = {"q0": {"x": 0.0, "z": 1.0, "angle": float(hs(0.0))}, "u0": {"angle": float(hs(0.0, 1))},
               "com_velocity": v_imp, "touchdown": True, "pelvis_velocity": (vx, vz)}
    return model, target, initial


def runner_stances(runner: Runner, indices) -> list:
    """:func:`runner_stance` of several stances (one body, forces filtered once)."""
    body = runner_body(runner)
    filt = _lowpassed_forces(runner.forces)
    return [runner_stance(runner, k, body, _filtered=filt) for k in indices]


_HORIZONTAL = ("k4h", "k5h", "k4f", "k5f")
_VELOCITIES = ("com_velocity.x", "com_velocity.z", "u0.angle")


def _settings(s: Mapping) -> dict:
    return {k: (list(v) if isinstance(v, tuple) else v) for k, v in s.items()}


def runner_stance_fits(model: _pl.PlanarModel, target: _mt.StanceTarget, initial: Mapping, *,
                       limits=CONDITIONS, settings: Mapping | None = None) -> dict:
    """The fits of one stance: the rigid model (:func:`compression_experiment`) and the wobbling model
    under each limit.

    The wobbling model's free set is :func:`wobbling_free` (vertical foot
    laws, every coupling, touchdown velocities); its horizontal foot
    coefficients are those of the best rigid fit under the same limit
    (stored as the row's ``fixed``).

    Returns
    -------
    dict
        ``rigid``, ``wobbling``: limit -> list of stored rows (:func:`_row`).
    """
    s = RUNNER_SETTINGS if settings is None else settings
    r, w = s["rigid"], s["wobbling"]
    rigid = compression_experiment(target, model.rigid(), initial, limits=limits, seeds=r["seeds"],
                                   popsize=r["popsize"], maxiter=r["maxiter"], polish_evals=r["polish_evals"],
                                   spread=RUNNER_VELOCITY_SPREAD, foot_bounds=RUNNER_FOOT_BOUNDS)
    rows = {lim: [_row(x) for x in fits] for lim, fits in rigid.items()}
    wob = {}
    for lim in limits:
        fixed = {k: best_row(rows[lim])["params"][k] for k in _HORIZONTAL}
        m = model.with_params(**fixed)
        free = wobbling_free(m, initial, RUNNER_VELOCITY_SPREAD, foot_bounds=RUNNER_FOOT_BOUNDS,
                             wobbling_bounds=RUNNER_WOBBLING_BOUNDS)
        wob[lim] = []
        for seed in w["seeds"]:
            row = _row(fit_condition(target, m, free, lim, initial, seed=seed, popsize=w["popsize"],
                                     maxiter=w["maxiter"], polish_evals=w["polish_evals"]))
            row["fixed"] = fixed
            wob[lim].append(row)
    return {"rigid": rows, "wobbling": wob}


def _initial_record(initial: Mapping) -> dict:
    out = {"q0": dict(initial["q0"]), "u0": dict(initial.get("u0") or {}),
           "com_velocity": [float(v) for v in initial["com_velocity"]]}
    if "pelvis_velocity" in initial:
        out["pelvis_velocity"] = [float(v) for v in initial["pelvis_velocity"]]
    return out


def _fit_one(args):
    runner, k, settings = args
    model, target, initial = runner_stance(runner, k)
    return k, target_identity(target), _initial_record(initial), runner_stance_fits(model, target, initial,
                                                                                     settings=settings)


def write_runner_fits(runner: Runner | None = None, path=None, *, split: Mapping | None = None,
                      settings: Mapping | None = None, processes: int = 1) -> Path:
    """Run the full fits of the runner study on the training stances and store them (minutes).

    Per training stance (:data:`RUNNER_SPLIT`): the rigid model under each
    limit, then the wobbling model under each limit
    (:func:`runner_stance_fits`, :data:`RUNNER_SETTINGS`); stored with the
    runner's identity (:meth:`Runner.identity`) and each stance's target
    identity and measured initial conditions.

    Parameters
    ----------
    runner : Runner, optional
        Default :func:`load_runner` (:data:`RUNNER`).
    path : path-like, optional
        Default :data:`RUNNER_FILE`.
    processes : int
        Stances fitted in parallel.

    Returns
    -------
    pathlib.Path
    """
    runner = load_runner(**RUNNER) if runner is None else runner  # the chapter's runner
    split = dict(RUNNER_SPLIT if split is None else split)
    settings = RUNNER_SETTINGS if settings is None else settings
    jobs = [(runner, k, settings) for k in split["training"]]
    if processes > 1:
        import multiprocessing as _mp
        from concurrent.futures import ProcessPoolExecutor
        with ProcessPoolExecutor(processes, mp_context=_mp.get_context("spawn")) as ex:
            done = list(ex.map(_fit_one, jobs))
    else:
        done = [_fit_one(j) for j in jobs]
    out = {"note": "REAL RUNNER (a running stance on a treadmill, not triple-jump phases): "
                   "runimpact.studies.pin_linked.write_runner_fits()",
           "runner": runner.identity(),
           "split": {k: list(v) for k, v in split.items()},
           "settings": {k: _settings(v) for k, v in settings.items()},
           "stances": [{"k": k, "index": int(runner.stances[k].index), "target": ident, "initial": ini,
                        **fits} for k, ident, ini, fits in done]}
    out["held_out"] = held_out_fits(runner, out)
    out["settings"]["held_out"] = _settings(RUNNER_HELD_OUT_SETTINGS)
    out["settings"]["velocity_spread"] = list(RUNNER_VELOCITY_SPREAD)
    out["settings"]["foot_bounds"] = {k: list(v) for k, v in RUNNER_FOOT_BOUNDS.items()}
    out["settings"]["wobbling_bounds"] = {k: (list(v) if isinstance(v, tuple) else v)
                                          for k, v in RUNNER_WOBBLING_BOUNDS.items()}
    out["joint_loads"] = runner_joint_loads(runner, out)
    p = Path(RUNNER_FILE if path is None else path)
    p.write_text(_json.dumps(out, indent=1) + "\n", encoding="utf-8")
    return p


def runner_fits(path=None, *, runner: Runner | None = None) -> dict:
    """The stored fits of the runner study (:func:`write_runner_fits`).

    Parameters
    ----------
    path : path-like, optional
        Default :data:`RUNNER_FILE`.
    runner : Runner, optional
        If given, check that the fits are of this runner and of its stances' targets.

    Raises
    ------
    FileNotFoundError
        If there is no file.
    ValueError
        If the stored fits are of another runner or another stance.
    """
    p = Path(RUNNER_FILE if path is None else path)
    if not p.is_file():
        raise FileNotFoundError(f"no stored fits of the runner study at {str(p)!r}: run "
                                f"runimpact.studies.pin_linked.write_runner_fits()")
    stored = _json.loads(p.read_text(encoding="utf-8"))
    if runner is not None:
        ident = runner.identity()
        bad = [f"{k} {ident[k]!r} vs {stored['runner'].get(k)!r}" for k in ident
               if ident[k] != stored["runner"].get(k)]
        body = runner_body(runner)
        filt = _lowpassed_forces(runner.forces)
        for st in stored["stances"]:
            _, target, _ = runner_stance(runner, st["k"], body, _filtered=filt)
            bad += [f"stance {st['k']}: {b}" for b in _same_identity(target_identity(target), st["target"])]
        if bad:
            raise ValueError(f"the stored fits at {str(p)!r} are of another runner or stance: "
                             f"{'; '.join(bad)} (given vs stored); regenerate them with write_runner_fits()")
    return stored


def evaluate_params(params: Mapping, target: _mt.StanceTarget, model: _pl.PlanarModel, initial: Mapping,
                    limit) -> dict:
    """Allen's objective of a model with given coefficients and the stance's own initial conditions.

    ``params`` keys that are touchdown velocities (``com_velocity.x`` ...)
    are ignored: the velocities are ``initial``'s (measured).  Nothing is fitted.

    Returns
    -------
    dict
        As :func:`evaluate_row` (objective, score, fx ... mz [%], d_vertical, d_horizontal [m], ...).
    """
    coef = {k: float(v) for k, v in params.items() if k not in _VELOCITIES}
    m = model.with_params(**coef)
    name = next(iter(coef))
    v = coef[name]
    free = {name: (0.5 * v, 2.0 * v)}
    obj = _fit.PlanarObjective(m, target, free, limit=limit, q0=initial.get("q0"), u0=initial.get("u0"),
                               com_velocity=initial["com_velocity"], touchdown=initial.get("touchdown", True))
    ev = obj.evaluate(_np.array([[v]]))
    return {k: (float(x[0]) if isinstance(x, _np.ndarray) else x) for k, x in ev.items()
            if k not in ("sweep", "excursions")}


#: Joints whose reaction loads are compared (:attr:`runimpact.planar.PlanarResult.joints`).
JOINTS = ("hip", "knee", "ankle")


def row_simulation(row: Mapping, model: _pl.PlanarModel, target: _mt.StanceTarget,
                   initial: Mapping) -> _pl.PlanarResult:
    """Simulate a stored fit (its coefficients, ``fixed`` ones and fitted touchdown velocities).

    Touchdown velocities not in the row are ``initial``'s.  Simulated on the
    target's grid to take-off, over the fit's own time span
    (:class:`runimpact.fit.PlanarObjective`'s ``t_end``).
    """
    p = {**row.get("fixed", {}), **row["params"]}
    vx = float(p.pop("com_velocity.x", initial["com_velocity"][0]))
    vz = float(p.pop("com_velocity.z", initial["com_velocity"][1]))
    w = float(p.pop("u0.angle", dict(initial.get("u0") or {}).get("angle", 0.0)))
    m = model.with_params(**p)
    name = next(iter(p))
    obj = _fit.PlanarObjective(m, target, {name: (0.5 * p[name], 2.0 * p[name])}, q0=initial.get("q0"),
                               u0={"angle": w}, com_velocity=(vx, vz), touchdown=True)
    return _pl.simulate(m, obj.t_end, q0=initial.get("q0"), u0={"angle": w}, com_velocity=(vx, vz),
                        touchdown=True, stop_at_takeoff=True, **obj.settings)


def joint_load_difference(result: _pl.PlanarResult, reference: _pl.PlanarResult, joints=JOINTS) -> dict:
    """How far a simulation's joint reaction forces are from a reference's.

    For each joint, the RMS over the common samples of the vector
    difference of the reaction forces (:attr:`runimpact.planar.JointHistory.force`,
    the force the parent exerts on the subtree) as % of the reference's
    peak resultant, the measure Allen et al. use for the GRF (``fx``,
    ``fz``); and the difference of the peak resultants [% of the reference's].

    Returns
    -------
    dict
        ``rms``, ``peak``: joint -> [%]; ``largest``: the largest ``rms`` [%];
        ``peak_reference``: joint -> [N]; ``grf_rms``: the same RMS measure of
        the two GRFs (x, z) [%], to compare with.

    Raises
    ------
    ValueError
        If a joint is missing from either result or the results share no sample.
    """
    out = {"rms": {}, "peak": {}, "peak_reference": {}}
    for j in joints:
        if j not in result.joints or j not in reference.joints:
            raise ValueError(f"joint {j!r} is not in both results (joints: {sorted(result.joints)})")
        a, b = _np.asarray(result.joints[j].force), _np.asarray(reference.joints[j].force)
        n = min(len(a), len(b))
        if n < 2:
            raise ValueError("the results share fewer than two samples")
        pa, pb = _np.hypot(*a.T).max(), _np.hypot(*b.T).max()
        d = a[:n] - b[:n]
        out["rms"][j] = float(100.0 * _np.sqrt(_np.mean(_np.sum(d * d, axis=1))) / pb)
        out["peak"][j] = float(100.0 * (pa - pb) / pb)
        out["peak_reference"][j] = float(pb)
    out["largest"] = max(out["rms"].values())
    n = min(len(result.t), len(reference.t))
    fa = _np.stack([result.grf_x[:n], result.grf_z[:n]], axis=1)
    fb = _np.stack([reference.grf_x, reference.grf_z], axis=1)
    d = fa - fb[:n]
    out["grf_rms"] = float(100.0 * _np.sqrt(_np.mean(_np.sum(d * d, axis=1))) / _np.hypot(*fb.T).max())
    return out


def runner_joint_loads(runner: Runner, stored: Mapping, *, limit: str = "unrestricted") -> dict:
    """Joint reaction loads of the two models that match each training stance's GRF.

    For each training stance, the best rigid and the best wobbling fit under
    ``limit`` are simulated (:func:`row_simulation`) and the rigid model's
    joint reaction forces compared with the wobbling model's
    (:func:`joint_load_difference`): how far the internal loads of two
    pin-linked models that match the same measured GRF differ.

    Returns
    -------
    dict
        ``limit``, and ``stances``: list of ``{k, index, objective_rigid,
        objective_wobbling, rms, peak, largest, grf_rms}`` [%].
    """
    body = runner_body(runner)
    filt = _lowpassed_forces(runner.forces)
    rows = []
    for st in stored["stances"]:
        model, target, initial = runner_stance(runner, st["k"], body, _filtered=filt)
        r, w = best_row(st["rigid"][limit]), best_row(st["wobbling"][limit])
        d = joint_load_difference(row_simulation(r, model.rigid(), target, initial),
                                  row_simulation(w, model, target, initial))
        rows.append({"k": st["k"], "index": st["index"], "objective_rigid": r["objective"],
                     "objective_wobbling": w["objective"], "rms": d["rms"], "peak": d["peak"],
                     "largest": d["largest"], "grf_rms": d["grf_rms"]})
    return {"limit": limit, "stances": rows}


def _transfer(stored: Mapping, kind: str, limit: str) -> tuple[dict, int]:
    """Coefficients of the best training fit of ``kind`` under ``limit`` and its stance."""
    best = min(((best_row(st[kind][limit]), st["k"]) for st in stored["stances"]),
               key=lambda x: x[0]["objective"])
    row, k = best
    return {**row.get("fixed", {}), **{n: v for n, v in row["params"].items() if n not in _VELOCITIES}}, k


def velocity_correction(stored: Mapping, kind: str, limit: str) -> dict:
    """What the best training fit of ``kind`` under ``limit`` changed in the measured touchdown velocities.

    The fitted minus the measured (stored ``initial``) forward and vertical
    COM velocity [m/s] and HAT angular velocity [rad/s] of the training fit
    whose coefficients :func:`_transfer` passes on: the model's own bias
    (a lumped HAT, a pelvis-driven trunk), learnt on the training stance.
    """
    _, src = _transfer(stored, kind, limit)
    st = next(x for x in stored["stances"] if x["k"] == src)
    p, ini = best_row(st[kind][limit])["params"], st["initial"]
    return {"com_velocity.x": p["com_velocity.x"] - ini["com_velocity"][0],
            "com_velocity.z": p["com_velocity.z"] - ini["com_velocity"][1],
            "u0.angle": p["u0.angle"] - float(ini["u0"].get("angle", 0.0))}


def held_out_evaluation(runner: Runner, stored: Mapping, *, held_out=None, velocities: str = "measured") -> dict:
    """Simulate the held-out stances with the best training coefficients (no fit).

    For each model (rigid, wobbling) and limit, the coefficients of the best
    training fit (:func:`_transfer`) are used on each held-out stance with
    its own drives and its own measured touchdown velocities
    (``velocities="measured"``), or those measured velocities corrected by
    what the training fit changed in its own (``"corrected"``,
    :func:`velocity_correction`).  Nothing is fitted to a held-out stance.

    Returns
    -------
    dict
        ``kind -> limit -> list`` of dicts (``k``, ``index``, the evaluation of :func:`evaluate_params`),
        ``source``: ``kind -> limit ->`` training stance of the coefficients, and ``velocities``.

    Raises
    ------
    ValueError
        For ``velocities`` other than ``"measured"`` or ``"corrected"``.
    """
    if velocities not in ("measured", "corrected"):
        raise ValueError(f"velocities must be 'measured' or 'corrected', got {velocities!r}")
    held = list(stored["split"]["held_out"] if held_out is None else held_out)
    held = [k for k in held if k < len(runner.stances)]
    cases = runner_stances(runner, held)
    out = {"rigid": {}, "wobbling": {}, "source": {"rigid": {}, "wobbling": {}}, "velocities": velocities}
    for kind in ("rigid", "wobbling"):
        for lim in CONDITIONS:
            params, src = _transfer(stored, kind, lim)
            out["source"][kind][lim] = src
            dv = velocity_correction(stored, kind, lim) if velocities == "corrected" else None
            rows = []
            for k, (model, target, initial) in zip(held, cases):
                mdl = model.rigid() if kind == "rigid" else model
                if dv is not None:
                    vx, vz = initial["com_velocity"]
                    initial = {**initial, "com_velocity": (vx + dv["com_velocity.x"], vz + dv["com_velocity.z"]),
                               "u0": {"angle": initial["u0"]["angle"] + dv["u0.angle"]}}
                rows.append({"k": k, "index": int(runner.stances[k].index),
                             **evaluate_params(params, target, mdl, initial, lim)})
            out[kind][lim] = rows
    return out


def held_out_fits(runner: Runner, stored: Mapping, *, held_out=None, settings: Mapping | None = None) -> dict:
    """Held-out stances with the best training coefficients, fitting only their touchdown velocities.

    As :func:`held_out_evaluation`, but the three touchdown velocities of
    each held-out stance are fitted (within :data:`RUNNER_VELOCITY_SPREAD`
    of the measured ones, :data:`RUNNER_HELD_OUT_SETTINGS`): the foot laws
    and couplings are transferred, the initial conditions (which the
    markers give only roughly) are not.

    Returns
    -------
    dict
        ``kind -> limit -> list`` of stored rows (with ``k``, ``index``, ``fixed``: the transferred
        coefficients), and ``source``.
    """
    held = list(stored["split"]["held_out"] if held_out is None else held_out)
    held = [k for k in held if k < len(runner.stances)]
    s = dict(RUNNER_HELD_OUT_SETTINGS if settings is None else settings)
    cases = runner_stances(runner, held)
    out = {"rigid": {}, "wobbling": {}, "source": {"rigid": {}, "wobbling": {}}}
    for kind in ("rigid", "wobbling"):
        for lim in CONDITIONS:
            params, src = _transfer(stored, kind, lim)
            out["source"][kind][lim] = src
            rows = []
            for k, (model, target, initial) in zip(held, cases):
                mdl = (model.rigid() if kind == "rigid" else model).with_params(**params)
                with _warnings.catch_warnings():
                    _warnings.simplefilter("ignore", _fit.FitBoundWarning)
                    res = fit_condition(target, mdl, velocity_free(initial, RUNNER_VELOCITY_SPREAD), lim,
                                        initial, seed=s["seed"], popsize=s["popsize"], maxiter=s["maxiter"],
                                        polish_evals=s["polish_evals"])
                rows.append({"k": k, "index": int(runner.stances[k].index), **_row(res), "fixed": params})
            out[kind][lim] = rows
    return out


#: Names of the stance sets in the runner's tables and summary.
RUNNER_SETS = ("training", "held-out, v measured", "held-out, v corrected", "held-out, v fitted")


def _held_sets(stored: Mapping, held) -> list:
    """(set name, kind -> limit -> rows) of the held-out evaluations given and the stored held-out fits."""
    if held is None:
        held = []
    elif isinstance(held, Mapping):
        held = [held]
    out = [(f"held-out, v {h.get('velocities', 'measured')}", h) for h in held]
    if "held_out" in stored:
        out.append(("held-out, v fitted", stored["held_out"]))
    return out


def runner_tables(stored: Mapping, held=None) -> dict:
    """Tables like Allen et al.'s Tables 1 and 2, from stored fits (and held-out evaluations).

    Parameters
    ----------
    stored : mapping
        :func:`runner_fits`.
    held : mapping or sequence of mappings, optional
        :func:`held_out_evaluation` results (``velocities`` "measured" or
        "corrected"); the stored held-out fits (velocities fitted) are
        always included.

    Returns
    -------
    dict
        ``table1``: rows ``(model, set, stance, limit, fx, fz, tx, tz, mx, mz, score, objective)``
        [%]; ``table2``: rows ``(model, set, stance, limit, vertical, horizontal)`` [mm];
        ``coefficients``: rows ``(model, stance, limit, name -> value)`` [SI], training fits;
        ``seeds``: rows ``(model, stance, limit, objectives of the seeds)`` [%].  Set names:
        :data:`RUNNER_SETS`.
    """
    t1, t2, co, sd = [], [], [], []
    for kind in ("rigid", "wobbling"):
        for st in stored["stances"]:
            for lim in CONDITIONS:
                r = best_row(st[kind][lim])
                c = r["components"]
                t1.append((kind, "training", st["index"], lim, *(c[x] for x in COMPONENTS), r["score"],
                           r["objective"]))
                t2.append((kind, "training", st["index"], lim, 1e3 * r["d_vertical"], 1e3 * r["d_horizontal"]))
                co.append((kind, st["index"], lim, {**r.get("fixed", {}), **r["params"]}))
                sd.append((kind, st["index"], lim, [x["objective"] for x in st[kind][lim]]))
        for name, h in _held_sets(stored, held):
            for lim in CONDITIONS:
                for r in h[kind][lim]:
                    c = r["components"] if "components" in r else r
                    t1.append((kind, name, r["index"], lim, *(c[x] for x in COMPONENTS), r["score"],
                               r["objective"]))
                    t2.append((kind, name, r["index"], lim, 1e3 * r["d_vertical"], 1e3 * r["d_horizontal"]))
    return {"table1": t1, "table2": t2, "coefficients": co, "seeds": sd}


def runner_summary(stored: Mapping, held=None) -> dict:
    """Means over the stances: ``kind -> set -> limit -> {objective, d_vertical}`` [%, m].

    ``held`` as :func:`runner_tables`; ``d_vertical`` lists each stance's
    largest vertical foot compression [m].
    """
    out = {}
    for kind in ("rigid", "wobbling"):
        out[kind] = {"training": {}}
        for lim in CONDITIONS:
            rows = [best_row(st[kind][lim]) for st in stored["stances"]]
            out[kind]["training"][lim] = {"objective": float(_np.mean([r["objective"] for r in rows])),
                                          "d_vertical": [r["d_vertical"] for r in rows]}
        for name, h in _held_sets(stored, held):
            out[kind][name] = {lim: {"objective": float(_np.mean([r["objective"] for r in h[kind][lim]])),
                                     "d_vertical": [r["d_vertical"] for r in h[kind][lim]]}
                               for lim in CONDITIONS}
    return out


def runner_reduced_check(runner: Runner | None = None, stored: Mapping | None = None, *,
                         limit: str = "unrestricted", settings: Mapping | None = None) -> dict:
    """A reduced rigid fit of the first training stance against its stored full fit (CI, a few s).

    Passes when the stored best row, re-evaluated now, gives its stored
    objective (it belongs to this model and target) and the reduced
    objective is at least the stored one less 1 point (the full fit is not
    beaten by a much shorter search: the stored fit is sound).  The ratio
    of the objectives is reported, not tested (a 12-generation search stays
    well above the full fit).

    Returns
    -------
    dict
        ``fit``, ``stored`` (best stored row), ``objective_ratio``, ``ok``.
    """
    runner = load_runner(**RUNNER) if runner is None else runner  # the chapter's runner
    stored = runner_fits(runner=runner) if stored is None else stored
    st = stored["stances"][0]
    model, target, initial = runner_stance(runner, st["k"])
    s = dict(RUNNER_REDUCED_SETTINGS if settings is None else settings)
    with _warnings.catch_warnings():
        _warnings.simplefilter("ignore", _fit.FitBoundWarning)
        res = fit_condition(target, model.rigid(),
                            rigid_free(initial, RUNNER_VELOCITY_SPREAD, foot_bounds=RUNNER_FOOT_BOUNDS), limit, initial,
                            seed=s.get("seed", 0), popsize=s["popsize"], maxiter=s["maxiter"],
                            polish_evals=s.get("polish_evals", 300))
    best = best_row(st["rigid"][limit])
    now = evaluate_row(best, target, model.rigid(), initial)["objective"]
    same = abs(now - best["objective"]) <= 1e-6 * max(1.0, best["objective"])
    ratio = res.objective / best["objective"]
    return {"fit": res, "stored": best, "objective_ratio": ratio, "stored_now": now,
            "ok": bool(same and res.objective >= best["objective"] - 1.0)}


def _fmt_list(xs, fmt="{:.1f}") -> str:
    return "/".join(fmt.format(x) for x in xs)


def verified_runner_fits(runner: Runner, stored: Mapping | None = None) -> dict:
    """The stored runner fits, checked against ``runner`` and re-evaluated now.

    Every best row (per stance, model and limit) must give its stored
    objective again with the runner's data (same model, target and
    initial conditions).

    Raises
    ------
    ValueError
        If the stored fits are of another runner or stance (:func:`runner_fits`).
    RuntimeError
        If a stored fit no longer gives its stored objective.
    """
    stored = runner_fits(runner=runner) if stored is None else stored
    body = runner_body(runner)
    filt = _lowpassed_forces(runner.forces)
    for st in stored["stances"]:
        model, target, initial = runner_stance(runner, st["k"], body, _filtered=filt)
        for kind, mdl in (("rigid", model.rigid()), ("wobbling", model)):
            for lim in CONDITIONS:
                row = best_row(st[kind][lim])
                m = mdl.with_params(**row["fixed"]) if row.get("fixed") else mdl
                now = evaluate_row(row, target, m, initial)["objective"]
                if abs(now - row["objective"]) > 1e-6 * max(1.0, row["objective"]):
                    raise RuntimeError(f"the stored {kind} {lim} fit of stance {st['k']} gives {now:.6g} % "
                                       f"now, {row['objective']:.6g} % stored: regenerate the stored fits "
                                       f"(write_runner_fits)")
    return stored


def _load_stored_runner():
    """(stored fits, runner or None): the runner of the stored fits, if its data are found."""
    from .. import data as _dt
    stored = runner_fits()
    who = stored["runner"]
    try:
        runner = load_runner(who["subject"], who["speed"], side=who["side"])
    except _dt.DataNotFoundError:
        return stored, None
    return stored, runner


@reproduces(OBJECTIVE_ID, COMPRESSION_ID, chapter="pin-linked")
def runner_study() -> Mapping[str, Outcome]:
    """Allen et al.'s objective and compressions computed on a real runner: marked ``differs``.

    The stored fits (:data:`RUNNER_FILE`) of their runner (the chapter's,
    :data:`RUNNER`) are checked against the runner's data and their best
    rows re-evaluated (:func:`verified_runner_fits`); the held-out stances
    are evaluated (:func:`held_out_evaluation`, measured and corrected
    touchdown velocities).  Values: ``akyy12.objective`` -- the mean over
    the three training stances of the best objective of the wobbling model
    (Allen et al.'s structure) per limit [%]; ``akyy12.compression`` -- its
    largest vertical foot compression under the unrestricted limit in each
    training stance [mm] (three stances in place of hop, step and jump).
    Both are ``differs`` whatever their values: a running stance is not a
    triple-jump phase.  Without the RBDS data, the stored values are
    reported unchecked (the note says so).

    Returns
    -------
    dict
        ``akyy12.objective``, ``akyy12.compression`` -> :class:`~runimpact.book.scorecard.Outcome`.
    """
    stored, runner = _load_stored_runner()
    held = None
    if runner is not None:
        stored = verified_runner_fits(runner, stored)
        held = [held_out_evaluation(runner, stored, velocities=v) for v in ("measured", "corrected")]
    s = runner_summary(stored, held)
    who = stored["runner"]
    wob, rig = s["wobbling"], s["rigid"]
    J = [wob["training"][c]["objective"] for c in CONDITIONS]
    d_unres = [1e3 * d for d in wob["training"]["unrestricted"]["d_vertical"]]
    n_seeds = len(stored["settings"]["rigid"]["seeds"])
    head = (f"DIFFERS BY CONSTRUCTION: a real runner's treadmill stance ({who['subject']}, {who['speed']:g} m/s, "
            f"{who['mass']:g} kg, {who['side']} foot, RBDS data), not the triple-jump hop/step/jump of the "
            f"paper: the numbers are the paper's quantities computed on another movement, not a reproduction. "
            f"Model: HAT (moving with the pelvis: no trunk markers; free angle), thigh, shank, foot, driven "
            f"by the measured hip/knee/ankle angles, thigh and shank lengths from the static calibration, de "
            f"Leva inertias; touchdown velocities from the force impulse, fitted within a range; target the "
            f"measured GRF (50 Hz low-pass) of stances {[st['index'] for st in stored['stances']]} (training, "
            f"each fitted in place of a phase; {n_seeds} searches each, the best kept). ")
    by = ", ".join(f"{c}: wobbling {wob['training'][c]['objective']:.1f} %, rigid "
                   f"{rig['training'][c]['objective']:.1f} %" for c in CONDITIONS)
    parts = []
    for name, what in (("held-out, v measured", "their own measured touchdown velocities"),
                       ("held-out, v corrected", "their measured touchdown velocities corrected as the "
                                                 "training fit corrected its own"),
                       ("held-out, v fitted", "only the touchdown velocities fitted")):
        if name in wob:
            parts.append(f"with {what}: " + ", ".join(
                f"{c} wobbling {wob[name][c]['objective']:.1f} %, rigid {rig[name][c]['objective']:.1f} %"
                for c in CONDITIONS))
    held_idx = [r["index"] for r in stored["held_out"]["rigid"]["unrestricted"]] if "held_out" in stored else []
    ho = (f"; held-out stances {held_idx} with the best training coefficients, "
          + "; ".join(parts))
    if runner is None:
        ho += "; RBDS data not found: stored values, not re-evaluated, no held-out evaluation without a fit"
    note_j = head + f"Mean best objective of the training stances per limit: {by}{ho}."
    note_d = (head + f"Largest vertical foot compression of the unrestricted wobbling fits, per training stance: "
              f"{_fmt_list(d_unres)} mm (rigid: "
              f"{_fmt_list([1e3 * d for d in rig['training']['unrestricted']['d_vertical']])} mm); under the "
              f"20 mm limit (wobbling): "
              f"{_fmt_list([1e3 * d for d in wob['training']['20 mm']['d_vertical']])} mm.")
    return {OBJECTIVE_ID: Outcome(J, note_j, status="differs"),
            COMPRESSION_ID: Outcome(d_unres, note_d, status="differs")}


# ---------------------------------------------------------------------------
# the two claims, decided on the runner and on the designed experiment
# ---------------------------------------------------------------------------

#: The model of Allen et al.'s structure (wobbling masses in trunk, thigh and
#: shank) decides the ordering claim on the runner, as in their study.
RUNNER_CLAIM_MODEL = "wobbling"


def runner_ordering_decision(stored: Mapping, kind: str = RUNNER_CLAIM_MODEL) -> dict:
    """Decide ``akyy12.claim.ordering`` on the runner's stored fits (training stances).

    Allen et al.'s test on their three phases, on the three training stances
    of the model ``kind``: (a) the mean over the stances of the best
    objective falls from 20 mm to 40 mm and from 40 mm to unrestricted by
    more than the margin (the largest spread of the objective over the
    searches of one stance and limit, at least :data:`ORDER_MARGIN`);
    (b) every stance's best 20 mm fit reaches its limit (within
    :data:`LIMIT_HIT`); (c) every stance's best unrestricted fit compresses
    the foot by more than 40 mm.

    Returns
    -------
    dict
        ``value``, ``best`` (condition -> mean objective [%]), ``margin`` [%],
        ``ordered``, ``hits_limit``, ``needs_more_than_40mm``, ``d_vertical``
        (condition -> list per stance [m]), ``kind``.
    """
    best = {c: [best_row(st[kind][c]) for st in stored["stances"]] for c in CONDITIONS}
    J = {c: float(_np.mean([r["objective"] for r in best[c]])) for c in CONDITIONS}
    spread = max(max(r["objective"] for r in st[kind][c]) - min(r["objective"] for r in st[kind][c])
                 for st in stored["stances"] for c in CONDITIONS)
    margin = max(ORDER_MARGIN, spread)
    ordered = J["20 mm"] > J["40 mm"] + margin and J["40 mm"] > J["unrestricted"] + margin
    hits = all(max(r["d_vertical"], r["d_horizontal"]) >= 0.020 - LIMIT_HIT for r in best["20 mm"])
    more = all(r["d_vertical"] > 0.040 for r in best["unrestricted"])
    return {"value": bool(ordered and hits and more), "best": J, "margin": margin, "ordered": ordered,
            "hits_limit": hits, "needs_more_than_40mm": more, "kind": kind,
            "d_vertical": {c: [r["d_vertical"] for r in best[c]] for c in CONDITIONS}}


def runner_internal_loading_decision(stored: Mapping, joint_loads: Mapping) -> dict:
    """Decide ``akyy12.claim.internal_loading`` on the runner's stored fits.

    The claim holds on the runner when (a) neither pin-linked model (rigid,
    with wobbling masses: neither has joint or bone compliance) matches the
    measured GRF with the realistic 20 mm foot: the mean over the training
    stances of its best objective exceeds :func:`match_threshold`; (b) the
    model of Allen et al.'s structure matches when the foot is unrestricted
    (mean objective at most the threshold: the missing compliance, not the
    model's kinematics, is what fails at 20 mm); and (c) matching the GRF
    does not fix the internal loads: the joint reaction forces of the two
    models matched without a limit differ by more than the threshold (the
    mean over the stances of the largest of hip, knee and ankle,
    :func:`runner_joint_loads`).  There is no measured internal load, so
    (c) tests whether the GRF determines the joint loads, not whether the
    model's are right.

    Returns
    -------
    dict
        ``value``, ``threshold`` [%], ``mean_20mm`` (kind -> [%]),
        ``mean_unrestricted`` (kind -> [%]), ``joint_load_difference`` [%],
        ``grf_difference`` [%] (the same measure between the two models'
        GRFs), ``no_match_20mm``, ``matches_unrestricted``, ``loads_differ``.
    """
    th = match_threshold()
    m20 = {k: float(_np.mean([best_row(st[k]["20 mm"])["objective"] for st in stored["stances"]]))
           for k in ("rigid", "wobbling")}
    mun = {k: float(_np.mean([best_row(st[k]["unrestricted"])["objective"] for st in stored["stances"]]))
           for k in ("rigid", "wobbling")}
    jl = float(_np.mean([r["largest"] for r in joint_loads["stances"]]))
    gd = float(_np.mean([r["grf_rms"] for r in joint_loads["stances"]]))
    a = all(v > th for v in m20.values())
    b = mun[RUNNER_CLAIM_MODEL] <= th
    c = jl > th
    return {"value": bool(a and b and c), "threshold": th, "mean_20mm": m20, "mean_unrestricted": mun,
            "joint_load_difference": jl, "grf_difference": gd, "no_match_20mm": a,
            "matches_unrestricted": b, "loads_differ": c}


def designed_joint_loads(stored: Mapping, target: _mt.StanceTarget, truth_res: _pl.PlanarResult,
                         initial: Mapping) -> dict:
    """Joint reaction loads of the best rigid fit of each limit against the truth's (designed experiment).

    Returns
    -------
    dict
        Condition -> :func:`joint_load_difference` (the rigid fit's against the truth's) [%],
        with ``objective`` [%]; and ``best``: the condition of the lowest objective.
    """
    rigid = truth_res.model.rigid()
    out = {}
    for c in CONDITIONS:
        row = best_row(stored["rigid"][c])
        out[c] = {**joint_load_difference(row_simulation(row, rigid, target, initial), truth_res),
                  "objective": row["objective"]}
    out["best"] = min(CONDITIONS, key=lambda c: out[c]["objective"])
    return out


def runner_claims(runner: Runner | None, stored: Mapping | None = None) -> dict:
    """Both claims decided on the runner (:func:`runner_ordering_decision`,
    :func:`runner_internal_loading_decision`).

    ``runner`` None: the stored fits and their stored joint loads, not
    re-evaluated (no RBDS data).

    Returns
    -------
    dict
        ``ordering``, ``internal_loading`` (the decisions), ``joint_loads``, ``checked`` (bool).
    """
    if runner is None:
        stored = runner_fits() if stored is None else stored
        jl = stored["joint_loads"]
    else:
        stored = verified_runner_fits(runner, stored)
        jl = runner_joint_loads(runner, stored)
    return {"ordering": runner_ordering_decision(stored), "joint_loads": jl, "checked": runner is not None,
            "internal_loading": runner_internal_loading_decision(stored, jl), "stored": stored}


def _yn(x) -> str:
    return "yes" if x else "no"


def combine_claims(runner: Mapping[str, Outcome], designed: Mapping[str, Outcome]) -> dict:
    """One verdict per claim from its test on the runner and on the designed experiment.

    A claim counts as reproduced only if it holds on both (each is a
    separate test of the same claim); the note gives both tests and says
    which held.

    Parameters
    ----------
    runner, designed : mapping
        Target id -> :class:`~runimpact.book.scorecard.Outcome` (bool value, the test's note).

    Returns
    -------
    dict
        Target id -> Outcome (bool).
    """
    out = {}
    for tid in (ORDERING_ID, INTERNAL_LOADING_ID):
        run_ok, des_ok = bool(runner[tid].value), bool(designed[tid].value)
        both = run_ok and des_ok
        if run_ok == des_ok:
            verdict = "holds on both: reproduced." if both else "fails on both: not reproduced."
        else:
            verdict = (f"holds on the {'runner' if run_ok else 'designed experiment'} but not on the "
                       f"{'designed experiment' if run_ok else 'runner'}: not reproduced (the claim counts "
                       f"as reproduced only where every stated test holds).")
        out[tid] = Outcome(both, f"Two tests of the claim, combined: it counts as reproduced only if it holds on "
                                 f"both. {runner[tid].note} || {designed[tid].note} || Verdict: {verdict}")
    return out


def runner_outcomes(rc: Mapping) -> dict:
    """The runner's decisions (:func:`runner_claims`) as outcomes with their stated tests (notes)."""
    who = rc["stored"]["runner"]
    o, il = rc["ordering"], rc["internal_loading"]
    run_head = (f"REAL RUNNER ({who['subject']}, {who['speed']:g} m/s treadmill running, RBDS data; a running "
                f"stance, not triple-jump phases; three training stances in place of the three phases"
                + ("" if rc["checked"] else "; RBDS data not found: stored values, not re-evaluated") + "). ")
    d_txt = {c: _fmt_list([1e3 * d for d in o["d_vertical"][c]]) for c in CONDITIONS}
    run_o = (run_head + f"Test on the model with wobbling masses (Allen et al.'s structure): (a) mean best objective "
             f"20 mm {o['best']['20 mm']:.1f} % > 40 mm {o['best']['40 mm']:.1f} % > unrestricted "
             f"{o['best']['unrestricted']:.1f} % by more than {o['margin']:.2f} points (the searches' largest "
             f"spread, at least {ORDER_MARGIN}): {_yn(o['ordered'])}; (b) every 20 mm fit reaches its limit "
             f"(largest vertical compression {d_txt['20 mm']} mm): {_yn(o['hits_limit'])}; (c) every "
             f"unrestricted fit compresses the foot beyond 40 mm ({d_txt['unrestricted']} mm): "
             f"{_yn(o['needs_more_than_40mm'])}. Holds on the runner: {_yn(o['value'])}.")
    run_il = (run_head + f"Test: (a) neither pin-linked model matches the GRF with the 20 mm foot (mean best "
              f"objective above Allen et al.'s scale of a match, {il['threshold']:.1f} %, the largest score of "
              f"their 'best match' fits): rigid {il['mean_20mm']['rigid']:.1f} %, with wobbling masses "
              f"{il['mean_20mm']['wobbling']:.1f} %: {_yn(il['no_match_20mm'])}; (b) the model with wobbling "
              f"masses matches with the foot unrestricted ({il['mean_unrestricted']['wobbling']:.1f} %): "
              f"{_yn(il['matches_unrestricted'])}; (c) the two models matched without a limit disagree on the "
              f"joint reaction forces (hip, knee, ankle; largest RMS difference in % of the peak) by more than "
              f"the scale of a match: {il['joint_load_difference']:.1f} % (their GRFs differ by "
              f"{il['grf_difference']:.1f} % by the same measure): {_yn(il['loads_differ'])}. No internal load "
              f"is measured, so (c) asks whether matching the GRF fixes the internal loads. Holds on the "
              f"runner: {_yn(il['value'])}.")
    return {ORDERING_ID: Outcome(o["value"], run_o), INTERNAL_LOADING_ID: Outcome(il["value"], run_il)}


@reproduces(ORDERING_ID, INTERNAL_LOADING_ID, chapter="pin-linked")
def claims() -> Mapping[str, Outcome]:
    """Decide Allen et al.'s two claims on the real runner AND on the designed experiment.

    The runner is the one of the stored runner fits (the chapter's,
    :data:`RUNNER`), passed explicitly (:func:`runner_claims`); the designed
    experiment is :func:`designed_experiment`'s; :func:`combine_claims`
    gives the verdict (reproduced only if the claim holds on both).

    Returns
    -------
    dict
        Both target ids -> :class:`~runimpact.book.scorecard.Outcome` (bool).
    """
    des = designed_experiment()
    stored, runner = _load_stored_runner()
    return combine_claims(runner_outcomes(runner_claims(runner, stored)), des)


__all__ += ["COMPRESSION_ID", "RUNNER_FILE", "RUNNER", "RUNNER_SPLIT", "RUNNER_SETTINGS",
            "RUNNER_REDUCED_SETTINGS", "RUNNER_DT", "Runner", "runner_from_trials", "load_runner",
            "runner_body", "runner_stance", "runner_stances", "runner_stance_fits", "write_runner_fits",
            "runner_fits", "evaluate_params", "held_out_evaluation", "held_out_fits",
            "RUNNER_VELOCITY_SPREAD", "RUNNER_HELD_OUT_SETTINGS", "runner_tables", "runner_summary",
            "runner_reduced_check", "runner_study", "RUNNER_FOOT_BOUNDS", "RUNNER_WOBBLING_BOUNDS",
            "RUNNER_SETS", "velocity_correction", "JOINTS", "row_simulation",
            "joint_load_difference", "runner_joint_loads", "verified_runner_fits", "RUNNER_CLAIM_MODEL",
            "runner_ordering_decision", "runner_internal_loading_decision", "designed_joint_loads",
            "runner_claims", "runner_outcomes", "combine_claims", "claims"]
