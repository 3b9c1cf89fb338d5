"""The review's printed equations of motion against their derivation.

The published-vs-reproduced rows of the chapter "Equations of motion with
SymPy" (``book/eom.ipynb``).  The review (Nikooyan & Zadpoor 2011) prints
the mass, damping and stiffness matrices and the weight vector of every
multi-body model in its Table 1 and the one-body equations in its section
2.1.1; :func:`runimpact.book.errata.errata` compares every cell that the
text available to the book lets one read with the equations that
:meth:`runimpact.models.MSDModel.equations` derives from each model's
topology, and adds the errata of the review's prose, of its eqs (2)--(8)
and of its Tables 2 and 3 that bear on the equations.  :func:`comparison`
turns those records into the rows that the chapter shows and the
scorecard page collects; nothing here is typed by hand.

The chapter has no numeric target of the scorecard: every statement it
checks is a printed symbol or sentence.
"""

from __future__ import annotations

from typing import Mapping

__all__ = ["comparison", "reader_name", "statement", "verdict", "prose_values"]

from ..book.errata import reader_name, statement, verdict  # noqa: E402  (one definition, re-exported)


def prose_values() -> dict[str, str]:
    """The catalogue's numbers that the chapter's prose quotes, as text to glue.

    Glue name -> text, computed from :func:`runimpact.model` (the review's
    Table 2 values as the catalogue declares them), so that the prose never
    types one: Özgüven & Berme's lower mass ``m1`` [kg] and mass ratio
    ``m1/m2`` [-]; Kim et al.'s printed ``k1`` [kN/m], its thousandfold
    [kN/m], the static compression of ``k1`` under the whole body [m], the
    body's bounce on ``k1`` [Hz], the lowest natural frequency with the
    thousandfold ``k1`` [Hz] (:func:`runimpact.linear.modes`) and that ``k1``
    in series with ``k3`` [kN/m]; the LN model's touchdown velocity [m/s] and the damping
    power of the misprinted ``C`` at unit velocities of ``m3`` and ``m4``
    (``c1 - c4``, [W]) with its two terms [N s/m].

    Returns
    -------
    dict of str to str
    """
    import math

    from .. import linear
    from ..catalogue import model

    ob = model("ozguven-berme").params
    kim = model("kim")
    kv = kim.params
    mass = kv["m1"] + kv["m2"] + kv["m3"]
    k1_1000 = 1000 * kv["k1"]
    ln = model("liu-nigg").params
    v0 = {ln[n] for n in model("liu-nigg").touchdown_velocity}
    if len(v0) != 1:
        raise ValueError(f"the LN model's masses touch down at different velocities {sorted(v0)}; "
                         "the chapter quotes one")
    return {
        "eom.ob_m1": f"{ob['m1']:g}",
        "eom.ob_ratio": f"{ob['m1'] / ob['m2']:.2f}",
        "eom.kim_k1": f"{kv['k1'] / 1e3:g}",
        "eom.kim_k1_1000": f"{k1_1000 / 1e3:g}",
        "eom.kim_sag": f"{mass * kv['g'] / kv['k1']:.0f}",
        "eom.kim_f1": f"{math.sqrt(kv['k1'] / mass) / (2 * math.pi):.2f}",
        "eom.kim_series": f"{1 / (1 / k1_1000 + 1 / kv['k3']) / 1e3:.0f}",
        "eom.kim_f1_1000": f"{linear.modes(kim.with_params(k1=k1_1000)).frequencies[0]:.0f}",
        "eom.ln_v0": f"{v0.pop():g}",
        "eom.ln_c1": f"{ln['c1']:g}",
        "eom.ln_c4": f"{ln['c4']:g}",
        "eom.ln_power": f"{ln['c1'] - ln['c4']:g}".replace("-", "\u2212"),
    }


def comparison(printed: Mapping | None = None) -> list:
    """The chapter's published-vs-reproduced rows (:class:`runimpact.book.report.ComparisonRow`).

    The first row counts the cells of Table 1: how many the OCR lets one
    read and how many of those equal the derivation.  Then one row for
    each record of :func:`runimpact.book.errata.errata` that is not an
    unreadable cell: every printed cell that differs from the derivation
    (by a convention or an erratum) and every erratum of the review's text,
    in the order of the review.

    Parameters
    ----------
    printed : mapping of str to runimpact.book.errata.PrintedModel, optional
        The printed equations (default :data:`runimpact.book.errata.PRINTED`).

    Returns
    -------
    list of ComparisonRow
    """
    from ..book import errata as er
    from ..book.report import ComparisonRow

    printed = er.PRINTED if printed is None else printed
    records = er.errata(printed=printed)
    matrices = [p.matrix(name) for p in printed.values() for name in er.MATRICES]
    cells = sum(int(pm.readable.size) for pm in matrices)
    readable = sum(int(pm.readable.sum()) for pm in matrices)
    listed = [r for r in records if r.kind != "OCR-garbled"]
    differ = [r for r in listed if r.matrix in er.MATRICES and r.row is not None and r.col is not None]
    n_conv = sum(r.kind == "convention" for r in differ)
    n_err = sum(r.kind == "erratum" for r in differ)
    agree = readable - len(differ)
    rows = [ComparisonRow(
        "every multi-body model", "review Table 1: the printed M, C, K and W",
        f"{cells} cells, {readable} readable in the OCR",
        f"{agree} of the {readable} readable cells equal the derivation; {n_conv} differ by a "
        f"convention, {n_err} are errata",
        "agrees" if not differ else "partly",
        f"{cells - readable} cells cannot be read and are not guessed; the rows below are the "
        "cells that differ and the errata of the text")]
    rows.extend(er.comparison_row(r) for r in listed)
    return rows
