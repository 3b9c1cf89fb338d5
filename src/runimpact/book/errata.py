"""The review's printed equations of motion, and where they disagree with a derivation.

Nikooyan & Zadpoor (2011), the review the book follows, prints the mass,
damping and stiffness matrices and the weight vectors of every multi-body
model in its Table 1 (``M X'' + C X' + K X = W``, its eq 9) and the one-body
equations in section 2.1.1.  The text available to the project is an OCR of
the paper in which Table 1 is badly garbled: rows are lost, cells are dropped
and fragments of one model's matrices appear in another model's cell.

This module holds

- :data:`PRINTED`: the printed matrices as far as the OCR can be read, as
  SymPy matrices with a ``readable`` mask (an unreadable cell is
  ``sympy.nan``; it is never guessed), each with the verbatim OCR text of
  its table cell and a note on how that text was read;
- :func:`errata`: the comparison of every readable cell with the matrices
  that :meth:`runimpact.models.MSDModel.equations` derives from the
  topology, plus the errata of the review's prose and of its Table 2 that
  concern the equations, each as an :class:`Erratum` record.

Kinds of record
---------------
``'OCR-garbled'``
    The cell cannot be read from the OCR; ``printed`` is ``None``.
``'erratum'``
    The printed entry (or statement) disagrees with the derivation, or with
    the review's own text, beyond any change of convention.
``'convention'``
    The printed entry differs only by a stated convention (sign of a force,
    a linear ground element written in ``K`` rather than in ``W``, a
    library-only parameter that is zero in the source, a renamed symbol).

Rows and columns in the records are **1-based**, as in the review's
matrices (``C[3, 3]`` is ``eq.C[2, 2]`` in Python).

The library's convention (see :mod:`runimpact.models`): displacements
``x_i`` [m] positive downward, zero at touchdown; linear ground contacts in
``K`` and ``C``; nonlinear contact forces [N] in ``W`` as symbols ``F_g``
(ground) and ``F_s`` (Ly et al.'s foot--sole element), positive in
compression.
"""

from __future__ import annotations

import functools
import math
import re
from dataclasses import dataclass, field
from typing import Iterable, Mapping, Sequence

import numpy as np
import sympy as sm

__all__ = [
    "KINDS",
    "Convention",
    "Erratum",
    "PrintedMatrix",
    "PrintedModel",
    "PRINTED",
    "printed",
    "compare",
    "errata",
    "SHARED",
    "record",
    "verdict",
    "reader_name",
    "statement",
    "comparison_row",
]

KINDS = ("OCR-garbled", "erratum", "convention")
"""The kinds of :class:`Erratum` record."""

MATRICES = ("M", "C", "K", "W")

_UNREADABLE = "?"
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def _expr(text: str) -> sm.Expr:
    """Parse ``text`` with every name a real SymPy symbol (the library's)."""
    if text.strip() == _UNREADABLE:
        return sm.nan
    names = {n: sm.Symbol(n, real=True) for n in _NAME.findall(text)}
    return sm.parse_expr(text, local_dict=names, evaluate=True)


@dataclass(frozen=True)
class PrintedMatrix:
    """One matrix (or vector) of the review as far as the OCR can be read.

    Parameters
    ----------
    rows : tuple of tuple of str
        The cells, row by row, as SymPy strings in the library's symbol
        names (``"k1 + k2"``, ``"m1*g - F_g"``); ``"?"`` marks a cell that
        cannot be read.  A vector is a column: one cell per row.
    ocr : str
        The OCR text of the table cell, verbatim (evidence).
    note : str
        How the OCR text was read, and why the unreadable cells are.

    Attributes
    ----------
    value : sympy.Matrix
        The printed matrix; unreadable cells are ``sympy.nan``.
    readable : numpy.ndarray of bool
        Mask of the cells that can be read.
    """

    rows: tuple
    ocr: str = ""
    note: str = ""

    def __post_init__(self):
        widths = {len(r) for r in self.rows}
        if len(widths) != 1:
            raise ValueError(f"printed matrix rows of unequal length: {self.rows!r}")

    @property
    def shape(self) -> tuple[int, int]:
        """(rows, columns) of the printed matrix."""
        return (len(self.rows), len(self.rows[0]))

    @property
    def value(self) -> sm.Matrix:
        return sm.Matrix([[_expr(c) for c in row] for row in self.rows])

    @property
    def readable(self) -> np.ndarray:
        return np.array([[c.strip() != _UNREADABLE for c in row] for row in self.rows], dtype=bool)


def _mat(rows: Sequence[Sequence[str]], ocr: str = "", note: str = "") -> PrintedMatrix:
    return PrintedMatrix(tuple(tuple(r) for r in rows), ocr, note)


def _vec(cells: Sequence[str], ocr: str = "", note: str = "") -> PrintedMatrix:
    return PrintedMatrix(tuple((c,) for c in cells), ocr, note)


def _diag(names: Sequence[str], ocr: str) -> PrintedMatrix:
    n = len(names)
    return _mat([[names[i] if i == j else "0" for j in range(n)] for i in range(n)], ocr,
                "Read in full.")


@dataclass(frozen=True)
class Convention:
    """A stated difference of convention between the review and the library.

    Parameters
    ----------
    side : {'printed', 'derived'}
        Which side the substitution applies to: ``'printed'`` turns the
        review's symbols into the library's (e.g. ``F_s -> -F_s``);
        ``'derived'`` removes a library-only element (e.g. ``c_s -> 0``).
    subs : mapping of str to str
        Symbol name -> replacement (SymPy string, library names).
    note : str
        The convention, in words.

    Notes
    -----
    After a ``'printed'`` substitution, any term of a printed ``W`` entry
    that is linear in a coordinate or a velocity (``F_g = -k_s x_5``) is
    moved to the left-hand side, into ``K`` or ``C``, as the library writes
    linear ground elements.
    """

    side: str
    subs: Mapping[str, str]
    note: str

    def __post_init__(self):
        if self.side not in ("printed", "derived"):
            raise ValueError(f"Convention.side must be 'printed' or 'derived', got {self.side!r}")

    @property
    def substitutions(self) -> dict:
        """The substitution as SymPy symbols (real, as the library's) -> expressions."""
        return {sm.Symbol(k, real=True): _expr(v) for k, v in self.subs.items()}


@dataclass(frozen=True)
class PrintedModel:
    """The review's printed equations of one catalogue model.

    Parameters
    ----------
    model : str
        Catalogue name (:func:`runimpact.catalogue`).
    reference : str
        Where the review prints it, e.g. ``"Table 1, [39] (Fig. 5(a))"``.
    M, C, K, W : PrintedMatrix
        The printed matrices.
    conventions : tuple of Convention
        Stated differences of convention with the library.
    cell_notes : mapping
        ``(matrix, row, col)`` (1-based) -> evidence for a cell that is an
        erratum.
    """

    model: str
    reference: str
    M: PrintedMatrix
    C: PrintedMatrix
    K: PrintedMatrix
    W: PrintedMatrix
    conventions: tuple = ()
    cell_notes: Mapping = field(default_factory=dict)

    def matrix(self, name: str) -> PrintedMatrix:
        """The printed matrix ``name`` (``'M'``, ``'C'``, ``'K'`` or ``'W'``)."""
        if name not in MATRICES:
            raise ValueError(f"matrix must be one of {MATRICES}, got {name!r}")
        return getattr(self, name)


@dataclass(frozen=True)
class Erratum:
    """One disagreement between the review and the derivation.

    Attributes
    ----------
    model : str
        Catalogue name.
    matrix : str
        ``'M'``, ``'C'``, ``'K'``, ``'W'`` for a cell of Table 1, or where
        else the statement is (``'eq (2)'``, ``'Table 2'``, ``'text'`` ...).
    row, col : int or None
        1-based cell of the matrix (``None`` for a statement, or ``col``
        ``None`` for a whole row).
    printed : sympy expression, str or None
        What the review prints (``None`` when it cannot be read).
    derived : sympy expression, str or None
        What the derivation (or the evidence) gives.
    kind : str
        One of :data:`KINDS`.
    note : str
        The evidence.
    key : str
        A stable name of a statement that another chapter also shows
        (:data:`SHARED`, :func:`record`); empty for the others.
    """

    model: str
    matrix: str
    row: int | None
    col: int | None
    printed: object
    derived: object
    kind: str
    note: str
    key: str = ""

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"Erratum.kind must be one of {KINDS}, got {self.kind!r}")

    @property
    def cell(self) -> str:
        """``'C[3, 3]'``, ``'K row 3'`` or the matrix name."""
        if self.row is None:
            return self.matrix
        if self.col is None:
            return f"{self.matrix} row {self.row}"
        return f"{self.matrix}[{self.row}, {self.col}]"

    def as_dict(self) -> dict:
        """Plain-string fields (for tables)."""
        def text(v):
            return "" if v is None else (v if isinstance(v, str) else sm.sstr(v))
        return {"model": self.model, "cell": self.cell, "printed": text(self.printed),
                "derived": text(self.derived), "kind": self.kind, "note": self.note}


# --------------------------------------------------------------------------
# The printed matrices (review Table 1 and section 2.1.1), from the OCR
# --------------------------------------------------------------------------
_STRAY = ("The first line of the cell (a lone `-c_2`, `-k_2` or `-c_2 & 0`) is a stray fragment "
          "that heads the damping and stiffness cells of every model with a c2 or k2 element "
          "and is not a row of this matrix.")
_LOST_LAST = ("Rows with fewer cells than the matrix has columns lost their last cells: the "
              "stiffness rows show it (e.g. `-k_1 & -k_3 & k_1 + k_3 + k_4 + k_5`, whose lost "
              "fourth cell is -(k4 + k5)), so the lost cells are marked unreadable.")
_W_SHIFT = ("The weight column is misaligned in this part of the table: the cell of Fig. 4(b) "
            "reads `m_1 g, m_2 g, (m_3 + m_4)g, m_1 g - F_g, m_2 g, m_3 g, m_4 g` and the cells "
            "of Figs 5(a) and 5(b) both read `m_1 g, m_2 g, m_3 g, m_4 g`, so whether the first "
            "entry of this model is printed with or without -F_g cannot be told. The other "
            "entries (the weights) agree in every reading.")
_C_ROW1 = ("Probable erratum: the OCR keeps the first three of the four cells of row 1, "
           "`c_1 + c_2 & -c_2 & 0` (the stiffness row beside it keeps `k_1 + k_2 & -k_2 & -k_1`). "
           "The damper c1 joins m1 and m3, so Newton's law for m1 has -c1 (x1' - x3') and "
           "C[1,3] = -c1; the printed row 3 has -c1 in C[3,1], so the printed C is not "
           "symmetric, and the three-body Fig. 4(b) row reads `c_1 + c_2 & -c_2 & -c_1`.")

_LN_M = r"\begin{bmatrix} m_1 & 0 & 0 & 0 \\ 0 & m_2 & 0 & 0 \\ 0 & 0 & m_3 & 0 \\ 0 & 0 & 0 & m_4 \end{bmatrix}"
_LN_K_OCR = (r"\begin{bmatrix} -k_2 \\ k_1 + k_2 & -k_2 & -k_1 \\ -k_2 & k_2 + k_3 & -k_3 \\ "
             r"-k_1 & -k_3 & k_1 + k_3 + k_4 + k_5 \\ 0 & 0 & -(k_4 + k_5) & k_4 + k_5 \end{bmatrix}")
_LN_K = _mat([["k1 + k2", "-k2", "-k1", "?"], ["-k2", "k2 + k3", "-k3", "?"],
              ["-k1", "-k3", "k1 + k3 + k4 + k5", "?"], ["0", "0", "-(k4 + k5)", "k4 + k5"]],
             _LN_K_OCR, _STRAY + " " + _LOST_LAST)
_W4_OCR = r"\begin{bmatrix} m_1 g \\ m_2 g \\ m_3 g \\ m_4 g \end{bmatrix}"
_W4 = _vec(["?", "m2*g", "m3*g", "m4*g"], _W4_OCR, _W_SHIFT)
_M5 = (r"\begin{bmatrix} m_1 & 0 & 0 & 0 & 0 \\ 0 & m_2 & 0 & 0 & 0 \\ 0 & 0 & m_3 & 0 & 0 \\ "
       r"0 & 0 & 0 & m_4 & 0 \\ 0 & 0 & 0 & 0 & m_5 \end{bmatrix}")
_KB_K_TAIL = (r"k_2 & -k_2 & 0 & 0 & 0 \\ k_2 + k_3 & -k_3 & 0 & 0 & 0 \\ -k_3 & k_3 + k_4 & -k_4 & 0 & 0 "
              r"\\ 0 & 0 & -k_4 & k_4 + k_5 & -k_5 \end{bmatrix}")
_KB_C_TAIL = (r"c_2 & -c_2 & 0 & 0 & 0 \\ -c_2 & c_2 + c_3 & -c_3 & 0 & 0 \\ 0 & -c_3 & c_3 + c_4 & -c_4 & 0 "
              r"\\ 0 & 0 & -c_4 & c_4 + c_5 & -c_5 \end{bmatrix}")
_KB_K_SHIFT = ("Probable erratum (to be confirmed on the printed page): the OCR reads five cells in "
               "rows 2 and 3, `k_2 + k_3 & -k_3 & 0 & 0 & 0` and `-k_3 & k_3 + k_4 & -k_4 & 0 & 0`, "
               "each shifted one column to the left of the series chain's tridiagonal pattern "
               "(row 2 must be -k2, k2 + k3, -k3, 0, 0 by Newton's law for m2, joined by k2 to m1 "
               "and by k3 to m3); the damping rows of the same cell, with the same pattern, read "
               "correctly (`-c_2 & c_2 + c_3 & -c_3 & 0 & 0`).")

_PRINTED_LIST = (
    PrintedModel(
        model="hopping-1d", reference="section 2.1.1, eq (1)",
        M=_mat([["m"]], r"m\ddot{y} + k_{\text{ver}}y = mg", "Read in full (y is x1)."),
        C=_mat([["0"]], r"m\ddot{y} + k_{\text{ver}}y = mg", "Eq (1) has no damping term."),
        K=_mat([["k_ver"]], r"m\ddot{y} + k_{\text{ver}}y = mg", "Read in full."),
        W=_vec(["m*g"], r"m\ddot{y} + k_{\text{ver}}y = mg", "Read in full."),
        conventions=(Convention("derived", {"c_ver": "0"},
                                "The library's hopping model has an optional leg damper c_ver "
                                "(0 by default); eq (1) is undamped."),),
    ),
    PrintedModel(
        model="mizrahi-susak", reference="Table 1, [35] (Fig. 3(a))",
        M=_diag(["m1", "m2"], r"\begin{bmatrix} m_1 & 0 \\ 0 & m_2 \end{bmatrix}"),
        C=_mat([["c1 + c2", "-c2"], ["?", "?"]],
               r"\begin{bmatrix} -c_2 \\ c_1 + c_2 & -c_2 \end{bmatrix}",
               "Row 1 reads `c_1 + c_2 & -c_2`; row 2 is lost. " + _STRAY),
        K=_mat([["k1 + k2", "-k2"], ["?", "?"]],
               r"\begin{bmatrix} -k_2 \\ k_1 + k_2 & -k_2 \end{bmatrix}",
               "Row 1 reads `k_1 + k_2 & -k_2`; row 2 is lost. " + _STRAY),
        W=_vec(["?", "?"], r"\begin{bmatrix} 0 \\ 0 \\ m_1 g \\ m_2 g \end{bmatrix}",
               "Four entries for a two-vector. The cells of Figs 3(b) and 3(c) read the same, and "
               "Kim's cell reads `0, 0, m_1 g, m_2 g, m_3 g`: the leading `0, 0` is a stray pair "
               "there, which would make this model's printed W = [m1 g, m2 g]; the library (gravity=False) "
               "reads W = 0 instead. The OCR cannot decide."),
    ),
    PrintedModel(
        model="ozguven-berme", reference="Table 1, [36] (Fig. 3(b))",
        M=_diag(["m1", "m2"], r"\begin{bmatrix} m_1 & 0 \\ 0 & m_2 \end{bmatrix}"),
        C=_mat([["c1 + c2", "-c2"], ["?", "?"]],
               r"\begin{bmatrix} -c_2 & 0 \\ c_1 + c_2 & -c_2 \end{bmatrix}",
               "Row 1 reads `c_1 + c_2 & -c_2`; row 2 is lost. " + _STRAY),
        K=_mat([["k1 + k2", "-k2"], ["?", "?"]],
               r"\begin{bmatrix} -k_2 \\ k_1 + k_2 & -k_2 \end{bmatrix}",
               "Row 1 reads `k_1 + k_2 & -k_2`; row 2 is lost. " + _STRAY),
        W=_vec(["m1*g", "m2*g"], r"\begin{bmatrix} 0 \\ 0 \\ m_1 g \\ m_2 g \end{bmatrix}",
               "The last two entries are this model's weights; the leading `0, 0` is the stray "
               "pair that also precedes Kim's three weights."),
    ),
    PrintedModel(
        model="derrick", reference="Table 1, [37] (Fig. 3(c))",
        M=_diag(["m1", "m2"], r"\begin{bmatrix} m_1 & 0 \\ 0 & m_2 \end{bmatrix}"),
        C=_mat([["c1", "0"], ["0", "0"]], r"\begin{bmatrix} c_1 & 0 \\ 0 & 0 \end{bmatrix}",
               "Read in full."),
        K=_mat([["k1 + k2", "-k2"], ["?", "?"]],
               r"\begin{bmatrix} -k_2 \\ k_1 + k_2 & -k_2 \end{bmatrix}",
               "Row 1 reads `k_1 + k_2 & -k_2`; row 2 is lost. " + _STRAY),
        W=_vec(["m1*g", "m2*g"], r"\begin{bmatrix} 0 \\ 0 \\ m_1 g \\ m_2 g \end{bmatrix}",
               "The last two entries are this model's weights; the leading `0, 0` is the stray "
               "pair that also precedes Kim's three weights."),
    ),
    PrintedModel(
        model="kim", reference="Table 1, [38] (Fig. 4(a))",
        M=_diag(["m1", "m2", "m3"],
                r"\begin{bmatrix} m_1 & 0 & 0 \\ 0 & m_2 & 0 \\ 0 & 0 & m_3 \end{bmatrix}"),
        C=_mat([["c1 + c2", "-c2", "0"], ["-c2", "c2 + c3", "-c3"], ["0", "-c3", "c3"]],
               r"\begin{bmatrix} -c_2 & 0 \\ c_1 + c_2 & -c_2 & 0 \\ -c_2 & c_2 + c_3 & -c_3 \\ "
               r"0 & -c_3 & c_3 \end{bmatrix}", "Three full rows. " + _STRAY),
        K=_mat([["k1 + k2", "-k2", "0"], ["-k2", "k2 + k3", "-k3"], ["0", "-k3", "k3"]],
               r"\begin{bmatrix} -k_2 \\ k_1 + k_2 & -k_2 & 0 \\ -k_2 & k_2 + k_3 & -k_3 \\ "
               r"0 & -k_3 & k_3 \end{bmatrix}", "Three full rows. " + _STRAY),
        W=_vec(["m1*g", "m2*g", "m3*g"],
               r"\begin{bmatrix} 0 \\ 0 \\ m_1 g \\ m_2 g \\ m_3 g \end{bmatrix}",
               "The last three entries are the weights; the leading `0, 0` is a stray pair."),
    ),
    PrintedModel(
        model="yue-mester-3", reference="Table 1, [40] (Fig. 4(b))",
        M=_diag(["m1", "m2", "m3 + m4"],
                r"\begin{bmatrix} m_1 & 0 & 0 \\ 0 & m_2 & 0 \\ 0 & 0 & m_3 + m_4 \end{bmatrix}"),
        C=_mat([["c1 + c2", "-c2", "-c1"], ["-c2", "c2", "0"], ["-c1", "0", "c1"]],
               r"\begin{bmatrix} -c_2 & 0 \\ c_1 + c_2 & -c_2 & -c_1 \\ -c_2 & c_2 & 0 \\ "
               r"-c_1 & 0 & c_1 \end{bmatrix}", "Three full rows. " + _STRAY),
        K=_mat([["k1 + k2", "-k2", "-k1"], ["-k2", "k2 + k3", "-k3"], ["-k1", "-k3", "k1 + k3"]],
               r"\begin{bmatrix} -k_2 \\ k_1 + k_2 & -k_2 & -k_1 \\ -k_2 & k_2 + k_3 & -k_3 \\ "
               r"-k_1 & -k_3 & k_1 + k_3 \end{bmatrix}", "Three full rows. " + _STRAY),
        W=_vec(["?", "m2*g", "(m3 + m4)*g"],
               r"\begin{bmatrix} m_1 g \\ m_2 g \\ (m_3 + m_4)g \\ m_1 g - F_g \\ m_2 g \\ m_3 g "
               r"\\ m_4 g \end{bmatrix}", _W_SHIFT),
        conventions=(Convention("derived", {"m34": "m3 + m4"},
                                "The library names the single upper-body mass m34 (= m3 + m4 of "
                                "the LN model)."),),
    ),
    PrintedModel(
        model="liu-nigg", reference="Table 1, [39] (Fig. 5(a))",
        M=_diag(["m1", "m2", "m3", "m4"], _LN_M),
        C=_mat([["c1 + c2", "-c2", "0", "?"], ["-c2", "c2", "0", "?"],
                ["-c1", "0", "c1", "?"], ["0", "0", "-c4", "c4"]],
               r"\begin{bmatrix} -c_2 & 0 \\ c_1 + c_2 & -c_2 & 0 \\ -c_2 & c_2 & 0 \\ -c_1 & 0 & "
               r"c_1 \\ 0 & 0 & -c_4 & c_4 \end{bmatrix}", _STRAY + " " + _LOST_LAST),
        K=_LN_K,
        W=_W4,
        cell_notes={
            ("C", 1, 3): _C_ROW1,
            ("C", 3, 3): ("Probable erratum (the same kind of OCR evidence as C[1,3]; to be "
                          "confirmed on the printed page): the OCR reads row 3 as `-c_1 & 0 & c_1`, "
                          "while the same row of "
                          "Yue & Mester's Fig. 5(b) model (same body, same dampers) reads "
                          "`-c_1 & 0 & c_1 + c_4`. The damper c4 joins m3 and m4, so Newton's law "
                          "for m3 has -c1 (x3' - x1') - c4 (x3' - x4'): C[3,3] = c1 + c4. With c1 "
                          "alone, c4 would act on m4 (C[4,4] = c4, printed) but not on m3."),
        },
    ),
    PrintedModel(
        model="yue-mester-4", reference="Table 1, [40] (Fig. 5(b))",
        M=_diag(["m1", "m2", "m3", "m4"], _LN_M),
        C=_mat([["c1 + c2", "-c2", "0", "?"], ["-c2", "c2", "0", "?"],
                ["-c1", "0", "c1 + c4", "?"], ["0", "0", "-c4", "c4"]],
               r"\begin{bmatrix} -c_2 & 0 \\ c_1 + c_2 & -c_2 & 0 \\ -c_2 & c_2 & 0 \\ -c_1 & 0 & "
               r"c_1 + c_4 \\ 0 & 0 & -c_4 & c_4 \end{bmatrix}", _STRAY + " " + _LOST_LAST),
        K=_LN_K,
        W=_W4,
        conventions=(Convention("derived", {"k_p": "0", "c_p": "0"},
                                "Yue & Mester fix m1 to a vibrating platform (prescribed motion); "
                                "the library stands m1 on a stiff linear contact k_p, c_p, which "
                                "adds k_p to K[1,1] and c_p to C[1,1]."),),
        cell_notes={("C", 1, 3): _C_ROW1},
    ),
    PrintedModel(
        model="ly", reference="Table 1, [43] (Fig. 6)",
        M=_diag(["m1", "m2", "m3", "m4", "m5"], _M5),
        C=_mat([["c1 + c2", "-c2", "0", "?", "?"], ["-c2", "c2", "0", "?", "?"],
                ["-c1", "0", "c1 + c4", "?", "?"], ["0", "0", "-c4", "c4", "?"],
                ["0", "0", "0", "0", "?"]],
               r"\begin{bmatrix} -c_2 & 0 \\ c_1 + c_2 & -c_2 & 0 \\ -c_2 & c_2 & 0 \\ -c_1 & 0 & "
               r"c_1 + c_4 \\ 0 & 0 & -c_4 & c_4 \\ 0 & 0 & 0 & 0 \\ " + _KB_C_TAIL,
               _STRAY + " Rows 1-5 are the first five lines after it; the four five-cell lines that "
                        "follow are Klute & Berge's rows, repeated in the next cell. " + _LOST_LAST),
        K=_mat([["k1 + k2", "-k2", "-k1", "?", "?"], ["-k2", "k2 + k3", "-k3", "?", "?"],
                ["-k1", "-k3", "k1 + k3 + k4 + k5", "?", "?"], ["0", "0", "-(k4 + k5)", "k4 + k5", "?"],
                ["0", "0", "0", "0", "?"]],
               r"\begin{bmatrix} -k_2 \\ k_1 + k_2 & -k_2 & -k_1 \\ -k_2 & k_2 + k_3 & -k_3 \\ "
               r"-k_1 & -k_3 & k_1 + k_3 + k_4 + k_5 \\ 0 & 0 & -(k_4 + k_5) & k_4 + k_5 \\ "
               r"0 & 0 & 0 & 0 \\ " + _KB_K_TAIL,
               _STRAY + " Rows 1-5 are the first five lines after it; the four five-cell lines that "
                        "follow are Klute & Berge's rows, repeated in the next cell. " + _LOST_LAST),
        W=_vec(["m1*g + F_s", "m2*g", "m3*g", "m4*g", "m5*g - F_s + F_g"],
               r"\begin{bmatrix} m_1 g + F_s \\ m_2 g \\ m_3 g \\ m_4 g \\ m_5 g - F_s + F_g \\ "
               r"m_1 g - F_g \\ m_2 g \\ m_3 g \\ m_4 g \\ m_5 g \end{bmatrix}",
               "The first five entries; the last five are Klute & Berge's W, repeated in the next cell."),
        conventions=(
            Convention("printed", {"F_s": "-F_s", "F_g": "-k_s*x5"},
                       "The review defines F_s = -k6 (x1 - x5)((x1 - x5)/R0)^(b6 - 1) - c6 (x1' - x5'), "
                       "negative in compression, and F_g = -k_s x5 (Table 3); the library's F_s is "
                       "positive in compression (F_s,library = -F_s,review) and the linear soil "
                       "spring k_s is in K."),
            Convention("derived", {"c_s": "0"},
                       "The library gives the soil an optional damper c_s (0: none in Ly et al.)."),
        ),
        cell_notes={("C", 1, 3): _C_ROW1},
    ),
    PrintedModel(
        model="klute-berge", reference="Table 1, [44] (Fig. 7)",
        M=_diag(["m1", "m2", "m3", "m4", "m5"], _M5),
        C=_mat([["c2", "-c2", "0", "0", "0"], ["-c2", "c2 + c3", "-c3", "0", "0"],
                ["0", "-c3", "c3 + c4", "-c4", "0"], ["0", "0", "-c4", "c4 + c5", "-c5"],
                ["?"] * 5],
               r"\begin{bmatrix} -c_2 & 0 \\ c_1 + c_2 & -c_2 & 0 \\ -c_2 & c_2 + c_3 & -c_3 \\ "
               r"0 & -c_3 & c_3 \\ " + _KB_C_TAIL,
               _STRAY + " The three lines after it are Kim's matrix; this model's rows 1-4 are the "
                        "four five-cell lines; row 5 is lost."),
        K=_mat([["k2", "-k2", "0", "0", "0"], ["k2 + k3", "-k3", "0", "0", "0"],
                ["-k3", "k3 + k4", "-k4", "0", "0"], ["0", "0", "-k4", "k4 + k5", "-k5"],
                ["?"] * 5],
               r"\begin{bmatrix} -k_2 \\ k_1 + k_2 & -k_2 & -k_1 \\ -k_2 & k_2 + k_3 & -k_3 \\ "
               r"-k_1 & -k_3 & k_1 + k_3 + k_4 + k_5 \\ 0 & 0 & -(k_4 + k_5) & k_4 + k_5 \\ "
               r"0 & 0 & 0 & 0 \\ " + _KB_K_TAIL,
               _STRAY + " The five lines after it are Ly et al.'s matrix; this model's rows 1-4 are "
                        "the four five-cell lines; row 5 is lost."),
        W=_vec(["m1*g - F_g", "m2*g", "m3*g", "m4*g", "m5*g"],
               r"\begin{bmatrix} m_1 g - F_g \\ m_2 g \\ m_3 g \\ m_4 g \\ m_5 g \end{bmatrix}",
               "Read in full."),
        cell_notes={("K", 2, c): _KB_K_SHIFT for c in (1, 2, 3)}
                   | {("K", 3, c): _KB_K_SHIFT for c in (1, 2, 3, 4)},
    ),
)

PRINTED: dict[str, PrintedModel] = {p.model: p for p in _PRINTED_LIST}
"""Catalogue name -> the review's printed equations (:class:`PrintedModel`)."""


def printed(name: str) -> PrintedModel:
    """The review's printed equations of catalogue model ``name``.

    Raises
    ------
    KeyError
        If the review prints no equations for ``name``.
    """
    try:
        return PRINTED[name]
    except KeyError:
        raise KeyError(f"the review prints no equations for {name!r}; "
                       f"printed models are {sorted(PRINTED)}") from None


# --------------------------------------------------------------------------
# Comparison
# --------------------------------------------------------------------------
@functools.lru_cache(maxsize=None)
def _equations(name: str):
    """Derived equations of a catalogue model with its default options (cached)."""
    from ..catalogue import model
    return model(name).equations()


def _zero(e) -> bool:
    e = sm.expand(e)
    return e == 0 or sm.simplify(e) == 0


def _linear_part(expr, q, u):
    """Split ``expr`` into (terms linear in q, u) and the rest."""
    lin = sum((sm.diff(expr, s) * s for s in list(q) + list(u)), sm.Integer(0))
    return sm.expand(lin), sm.expand(expr - lin)


def compare(p: PrintedModel, eq=None) -> list[Erratum]:
    """Compare every cell of one printed model with the derivation.

    Parameters
    ----------
    p : PrintedModel
        The printed equations.
    eq : runimpact.models.Equations, optional
        The derived equations (default: ``model(p.model).equations()``).

    Returns
    -------
    list of Erratum
        One record per unreadable cell (``'OCR-garbled'``) and per readable
        cell that differs from the derivation (``'convention'`` when a
        stated :class:`Convention` accounts for the difference, else
        ``'erratum'``).  Cells that agree give no record.
    """
    if eq is None:
        eq = _equations(p.model)
    derived = {"M": eq.M, "C": eq.C, "K": eq.K, "W": eq.W}
    n = eq.M.shape[0]
    q = list(eq.q)
    u = [sm.Symbol(f"v{i + 1}", real=True) for i in range(n)]
    psubs, dsubs = {}, {}
    for cv in p.conventions:
        (psubs if cv.side == "printed" else dsubs).update(cv.substitutions)

    def notes_for(symbols):
        return " ".join(cv.note for cv in p.conventions
                        if set(cv.substitutions) & symbols) or "Stated convention."

    # Printed W with the review's symbols converted: its linear terms go to K, C.
    Wp = p.W.value
    Wt = [sm.expand(w.subs(psubs)) if p.W.readable[i, 0] else sm.nan for i, w in enumerate(Wp)]
    moved = {i: _linear_part(w, q, u) for i, w in enumerate(Wt) if p.W.readable[i, 0]}

    out = []
    for name in MATRICES:
        pm = p.matrix(name)
        if pm.shape != derived[name].shape:
            raise ValueError(f"{p.model}: printed {name} has shape {pm.shape}, derived "
                             f"{derived[name].shape}")
        val, mask = pm.value, pm.readable
        for i in range(pm.shape[0]):
            for j in range(pm.shape[1]):
                d = derived[name][i, j]
                if not mask[i, j]:
                    out.append(Erratum(p.model, name, i + 1, j + 1, None, d, "OCR-garbled", pm.note))
                    continue
                pv = val[i, j]
                if _zero(pv - d):
                    continue
                if name == "W":
                    pc = moved[i][1]
                elif name in ("K", "C") and i in moved:
                    var = q[j] if name == "K" else u[j]
                    pc = pv.subs(psubs) - sm.diff(moved[i][0], var)
                else:
                    pc = pv.subs(psubs)
                dc = d.subs(dsubs)
                used = (pv.free_symbols | d.free_symbols
                        | (Wp[i].free_symbols if name in ("K", "C", "W") and i in moved else set()))
                if _zero(pc - dc):
                    out.append(Erratum(p.model, name, i + 1, j + 1, pv, d, "convention",
                                       notes_for(used)))
                else:
                    out.append(Erratum(p.model, name, i + 1, j + 1, pv, d, "erratum",
                                       p.cell_notes.get((name, i + 1, j + 1),
                                                        "The printed entry differs from the "
                                                        "derivation from the topology.")))
    return out


# --------------------------------------------------------------------------
# Errata of the prose, of eq (2)-(8) and of Table 2 that concern the equations
# --------------------------------------------------------------------------
def _slip_reduces_to_eq3(m) -> bool:
    """Whether the 2-D model's vertical equation is eq (3) at theta0 = 0, x = 0."""
    eq = m.equations()
    sym = m.symbol
    y = sm.Symbol("y", positive=True)        # compression [m]
    r = sm.Symbol("r", positive=True)        # leg length L0 - y [m]
    k = sm.Symbol("k_leg", positive=True)
    W = eq.W.subs({sym("theta0"): 0, eq.q[0]: 0}).subs({sym("L0"): y + r}).subs(eq.q[1], y)
    W = W.subs(sym("k_leg"), k)
    return _zero(W[0]) and _zero(W[1] - (sym("m") * sym("g") - k * y))


def _text_errata() -> list[Erratum]:
    from ..catalogue import model
    out = []

    # --- one-body ---------------------------------------------------------
    out.append(Erratum(
        "hopping-1d", "eq (2)", None, None, "k_leg = F_max/Δy_max", "k_ver = F_max/Δy_max", "erratum",
        "Eq (2) is introduced as the formula for k_ver ('where k_ver is the vertical stiffness and "
        "is calculated as') and defines the stiffness of eq (1), but is labelled k_leg, the leg "
        "stiffness of eqs (3)-(4)."))
    out.append(Erratum(
        "hopping-1d", "text (section 2.1)", None, None,
        "vertical stiffness = vertical leg spring compression / peak vertical GRF [m/N]",
        "k_ver = F_max / Δy_max [N/m] (eq 2)", "erratum",
        "The sentence inverts the ratio: a stiffness is force over compression, as eq (2) and "
        "eq (1) (where F = k_ver y) have it."))
    ratio = (2 * math.pi) ** 2
    out.append(Erratum(
        "hopping-1d", "eq (8)", None, None, "ω0 = 1/(step duration)", "ω0 = 2π/T [rad/s]", "erratum",
        f"Inferred: with ω0 = 1/T, eq (8) k_ver = m ω0^2 gives a stiffness {ratio:.1f} times "
        "smaller than eq (7) k_ver = m (2π/T)^2 for the same period; ω0 must be an angular "
        "frequency, 2π/T."))
    slip = model("spring-mass-2d")
    reduces = _slip_reduces_to_eq3(slip)
    out.append(Erratum(
        "spring-mass-2d", "eq (3)", None, None, "m y'' + k_leg y = m g (1-D)",
        "m r'' = k_leg (L0 - |r|) r/|r| + m g e_y (2-D; equations() gives both components)",
        "erratum",
        "Eq (3) is presented as the equation of motion of the 2-D running model but is "
        "one-dimensional. " + ("It is the vertical equation of the 2-D model only for a vertical "
                               "leg (theta0 = 0) and no forward motion (x = 0): checked symbolically."
                               if reduces else
                               "The derived 2-D equations do not reduce to it at theta0 = 0, x = 0.")))

    out.append(Erratum(
        "spring-mass-2d", "eqs (4)-(5)", None, None,
        "ΔL 'the vertical displacement of the mass'",
        "ΔL = Δy + L0 (1 - cos θ): the compression of the leg spring", "erratum",
        "Eq (5) adds to the vertical displacement Δy of the mass the term L0 (1 - cos θ), the "
        "drop of a leg of rest length L0 swept to the angle θ: ΔL is the change of the leg's "
        "length at mid-stance, its compression, which is what k_leg = F_max / ΔL (eq 4) needs. "
        "The vertical displacement of the mass is Δy."))

    # --- two-body ---------------------------------------------------------
    for subject in ("A", "B"):
        ms = model("mizrahi-susak", subject=subject).params
        total = ms["m1"] + ms["m2"]
        out.append(Erratum(
            "mizrahi-susak", "Table 2", None, None,
            f"subject {subject}: m1 ≈ {ms['m1']:g} kg (on the ground spring k1), m2 ≈ {ms['m2']:g} kg "
            f"(m1/m2 = {ms['m1'] / ms['m2']:.1f})",
            f"1:6 lower:upper of {total:g} kg: m1 = {total / 7:.1f} kg, m2 = {6 * total / 7:.1f} kg",
            "erratum",
            "Inferred: section 2.2.2 states a 1:6 ratio between the lower and upper masses m1 and "
            "m2, but Table 2 gives the larger mass to m1, the mass on the ground element: the "
            "masses are probably swapped. The library keeps the printed values and notes it.",
            key=f"mizrahi-susak.mass-ratio.{subject}"))
    ob = model("ozguven-berme").params
    out.append(Erratum(
        "ozguven-berme", "text (section 2.2)", None, None,
        "m1 and m2 'representing the upper and lower body, respectively'",
        f"m1 = {ob['m1']:g} kg lower body (on k1), m2 = {ob['m2']:g} kg upper body", "erratum",
        "Section 2.2.2 says 'the lower- and upper-body masses m1 and m2', Table 2 gives "
        f"m1 = {ob['m1']:g} kg on the ground spring, and the stated mass ratio 0.19 is "
        f"m1/m2 = {ob['m1'] / ob['m2']:.2f}: m1 is the lower body.",
        key="ozguven-berme.body-labels"))
    out.append(Erratum(
        "derrick", "GRF equation (original paper)", None, None,
        "the original's printed GRF equation (sign error)",
        "GRF = k1 x1 + c1 x1' (x down); -K2 P2 - C V2 in the original's upward convention",
        "erratum",
        "From a reading of Derrick et al. 2000, whose text is not among the sources reproduced "
        "in this book. The review's Table 1 entries for this model agree with the derivation."))
    dv = model("derrick").params
    out.append(Erratum(
        "derrick", "touchdown velocity (original paper)", None, None,
        "V1 = -0.73 m/s, V2 = -0.66 m/s (upward positive)",
        f"v1(0) = {dv['v1_0']:g} m/s, v2(0) = {dv['v2_0']:g} m/s (downward positive)", "convention",
        "The original measures positions and velocities upward; the library downward."))

    # --- three-body -------------------------------------------------------
    kv = model("kim").params
    mass = kv["m1"] + kv["m2"] + kv["m3"]
    sag = mass * kv["g"] / kv["k1"]
    f_n = math.sqrt(kv["k1"] / mass) / (2 * math.pi)
    out.append(Erratum(
        "kim", "Table 2", None, None, f"k1 = {kv['k1'] / 1e3:g} kN/m",
        f"static compression of k1 under {mass:g} kg: {sag:.1f} m; natural frequency "
        f"{f_n:.2f} Hz", "erratum",
        f"Inferred typo: a shoe-ground stiffness of {kv['k1']:g} N/m cannot carry the body (it "
        f"would compress by {sag:.1f} m), while k2 = {kv['k2'] / 1e3:g} and k3 = "
        f"{kv['k3'] / 1e3:g} kN/m; the value is kept as printed and its consequence shown in the "
        "book.", key="kim.k1"))

    # --- four-body --------------------------------------------------------
    ln = model("liu-nigg")
    lp = ln.params
    out.append(Erratum(
        "liu-nigg", "Nigg & Liu 1999, prose", None, None,
        "'The upper rigid mass was 6 kg, the upper wobbling mass 50.3 kg, the lower rigid mass "
        "6.1 kg, the lower wobbling mass 12.6 kg.'",
        f"m2 (lower wobbling) = {lp['m2']:g} kg, m3 (upper rigid) = {lp['m3']:g} kg", "erratum",
        "Nigg & Liu 1999 swap the middle two masses in the text; Liu & Nigg 2000 and the review's "
        "Table 2 give m2 = 6.00 and m3 = 12.58 kg (as read in Liu & Nigg 2000)."))
    from ..models import Damper
    n_dampers = sum(isinstance(e, Damper) for e in ln.elements)
    out.append(Erratum(
        "liu-nigg", "text (section 2.2)", None, None, "'four masses, five springs, and four dampers'",
        f"{n_dampers} dampers (c1, c2, c4)", "erratum",
        "Inferred: Table 2 lists c1, c2 and c4 only and Table 1 has no c3 term; unless the shoe "
        "law's damping term is counted (its stiffness term would then make six springs)."))
    out.append(Erratum(
        "liu-nigg", "text (section 2.2)", None, None,
        "F_g relates the GRF 'to the touchdown velocity x1''",
        "F_g = A_c (a x1^b + c x1^d x1'^e): the instantaneous compression and compression rate",
        "erratum",
        "Table 3's law is evaluated at every instant with the current x1 and x1', not the "
        "touchdown velocity."))

    # --- three- and four-body: Table 3 against Table 1 and section 2.2 -------
    out.append(Erratum(
        "yue-mester-3", "W[1] (Table 1) against Table 3", None, None,
        "W = [m1 g, m2 g, (m3 + m4) g] (the first three entries of the cell, no -F_g)",
        "W1 = m1 g - F_g: Table 3 gives Fig. 4(b) the LN shoe law F_g", "erratum",
        "Probable erratum: Table 3 lists [39], [40] (Figs 4(b), 5(a) and 5(b)) under the LN "
        "shoe-ground law, so the three-body model's first equation carries -F_g; its cell in "
        "Table 1 begins `m_1 g, m_2 g, (m_3 + m_4)g`, and the `m_1 g - F_g` that follows belongs "
        "to the next model (the weight column is misaligned). The library derives W1 = m1 g - F_g."))
    out.append(Erratum(
        "yue-mester-4", "Table 3", None, None,
        "Fig. 5(b) listed with the LN shoe-ground law F_g",
        "no shoe-ground element: m1 is fixed to a vibrating platform (section 2.2)", "erratum",
        "Section 2.2: 'the shoe-ground element is replaced by a vibrating platform that is fixed "
        "to the lower-body rigid mass (Fig. 5(b))', while Table 3 gives Figs 4(b), 5(a) and 5(b) "
        "the shoe law. The library stands m1 on a stiff linear contact k_p, c_p so that the model "
        "can be simulated; the vibration chapter fixes m1 to the platform."))

    # --- five-body --------------------------------------------------------
    ly = _equations("ly")
    out.append(Erratum(
        "ly", "K", 3, None, None, str(list(ly.K.row(2))), "erratum",
        "Recorded from a reading of the printed review: its K row 3 misplaces a 0; it must be "
        "[-k1, -k3, k1 + k3 + k4 + k5, -(k4 + k5), 0]. The OCR keeps only the first three cells "
        "of this row, so the misplaced 0 cannot be seen in the text available here."))
    out.append(Erratum(
        "ly", "Table 3, F_s and F_g", None, None,
        "F_s = -k6 (x1 - x5)((x1 - x5)/R0)^(b6 - 1) - c6 (x1' - x5'); F_g = -k_s x5",
        "F_s = k6 R0 ((x1 - x5)/R0)^b6 + c6 (x1' - x5') >= 0; k_s in K", "convention",
        "The review's contact forces are negative in compression (hence W1 = m1 g + F_s and "
        "W5 = m5 g - F_s + F_g); the library's are positive in compression. Same equations."))
    return out


def errata(*, printed: Mapping[str, PrintedModel] | None = None, models: Iterable[str] | None = None,
           kinds: Iterable[str] | None = None) -> list[Erratum]:
    """Compare the review's printed equations with the derived ones.

    Parameters
    ----------
    printed : mapping of str to PrintedModel, optional
        The printed equations to check (default :data:`PRINTED`).
    models : iterable of str, optional
        Catalogue names to report (default: all).
    kinds : iterable of str, optional
        Kinds to report, from :data:`KINDS` (default: all).

    Returns
    -------
    list of Erratum
        Cell records from :func:`compare` for every printed model, then the
        errata of the review's prose, eqs (2)-(8), Table 2 and Table 3 that
        concern the equations (with the evidence, computed from the
        catalogue's values where it is a number).

    Raises
    ------
    ValueError
        For an unknown kind.
    """
    printed = PRINTED if printed is None else printed
    wanted = None if models is None else set(models)
    kinds = set(KINDS) if kinds is None else set(kinds)
    bad = kinds - set(KINDS)
    if bad:
        raise ValueError(f"unknown kind(s) {sorted(bad)}; kinds are {KINDS}")
    out = []
    for name, p in printed.items():
        if wanted is None or name in wanted:
            out.extend(compare(p))
    out.extend(e for e in _text_errata() if wanted is None or e.model in wanted)
    return [e for e in out if e.kind in kinds]


# --------------------------------------------------------------------------
# The records as rows of a chapter's published-vs-reproduced table
# --------------------------------------------------------------------------

#: The statements that the chapter "Two- and three-body models" shows as well as the
#: chapter "Equations of motion with SymPy": keys of :func:`record`.  Both chapters
#: build their rows for them with :func:`comparison_row` from the same record, so the
#: verdict and the evidence are written once.
SHARED = ("mizrahi-susak.mass-ratio.A", "mizrahi-susak.mass-ratio.B",
          "ozguven-berme.body-labels", "kim.k1")

#: Words in an erratum's place that name a source other than the review.
_OTHER_SOURCES = ("original", "Nigg & Liu", "Liu & Nigg")


def record(key: str) -> Erratum:
    """The record of :func:`errata` whose :attr:`Erratum.key` is ``key``.

    Parameters
    ----------
    key : str
        One of :data:`SHARED` (or any other record's key).

    Raises
    ------
    KeyError
        For a key no record has (the message lists the keys).
    """
    found = [e for e in _text_errata() if e.key == key]
    if len(found) != 1:
        keys = sorted(e.key for e in _text_errata() if e.key)
        raise KeyError(f"no single erratum record has the key {key!r}; the keys are {keys}")
    return found[0]


def verdict(rec: Erratum) -> str:
    """The record's kind, qualified as its evidence states it.

    An ``'erratum'`` whose evidence begins "Probable" reads ``"probable
    erratum"`` (it rests on the OCR, to be confirmed on the printed page),
    one whose evidence begins "Inferred" reads ``"inferred erratum"`` (it
    follows from the review's other statements, not from a derivation); a
    ``'convention'`` and an ``'OCR-garbled'`` cell stay as they are.
    """
    kind = rec.kind
    note = rec.note.lstrip()
    if kind == "erratum" and note.startswith("Probable"):
        return "probable erratum"
    if kind == "erratum" and note.startswith("Inferred"):
        return "inferred erratum"
    return kind


def reader_name(name: str) -> str:
    """A catalogue model's name for readers, without its variant.

    ``"liu-nigg"`` -> ``"Four-body Liu & Nigg model"`` (the catalogue
    title up to its first comma: the printed equations are the same for
    every shoe, subject or soil).
    """
    from ..catalogue import model

    return model(name).title.split(",")[0].strip()


def statement(rec: Erratum) -> str:
    """Where the review (or the paper it cites) states what a record compares.

    A cell of Table 1 reads ``"review Table 1: C[3, 3]"``; a statement of the
    prose or of another table ``"review eq (2)"``, ``"review Table 2"``;
    a statement of an original paper keeps its own place (``"Nigg & Liu
    1999, prose"``).
    """
    if rec.matrix in MATRICES:
        return f"review Table 1: {rec.cell}"
    place = rec.cell
    if any(word in place for word in _OTHER_SOURCES):
        return place
    return f"review {place}"


def comparison_row(rec: Erratum, model: str | None = None):
    """One record as a row of a chapter's table (:class:`runimpact.book.report.ComparisonRow`).

    Parameters
    ----------
    rec : Erratum
    model : str, optional
        The model's name as the chapter writes it (default
        :func:`reader_name`).

    Returns
    -------
    ComparisonRow
        Statement :func:`statement`, published the printed entry, reproduced
        the derived one (``"—"`` when there is none), verdict :func:`verdict`,
        note the evidence.
    """
    from .report import ComparisonRow

    d = rec.as_dict()
    return ComparisonRow(reader_name(rec.model) if model is None else model, statement(rec),
                         d["printed"] or "—", d["derived"] or "—", verdict(rec), rec.note)
