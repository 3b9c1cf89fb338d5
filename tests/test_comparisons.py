"""The chapters' published-vs-reproduced rows (study modules' comparison()), shown on the scorecard page.

The vibrations and five-body rows are computed and asserted by their chapters (nbval); here the
two- and three-body chapter's, whose verdicts the scorecard page once missed, the equations-of-motion
chapter's (the errata records, recomputed from altered printed matrices) and the LN validation
chapter's (measured, as published, fitted; real data, skipped without the RBDS files).
"""

import importlib

import numpy as np
import pytest

from runimpact.book.report import COMPARISON_MODULES, ComparisonRow
from runimpact.studies import two_three_body as tt


def test_every_registered_chapter_has_a_comparison_function():
    for doc, name in COMPARISON_MODULES.items():
        assert callable(getattr(importlib.import_module(name), "comparison", None)), doc


def test_two_three_body_verdicts():
    rows = tt.comparison()
    assert rows and all(isinstance(r, ComparisonRow) for r in rows)
    for r in rows:
        assert r.model and r.statement and r.published and r.reproduced and r.verdict, r
    v = {(r.model, r.statement): r for r in rows}
    c2 = v["Özgüven & Berme", "review eq 10: c2 with ζ = 0.5"]
    assert c2.verdict == "reproduced" and c2.published == "0.84 kN s/m"
    assert v["Kim et al.", "review Table 2"].verdict == "inferred erratum"
    assert v["Derrick et al.", "original: measured stance time (ms)"].verdict == "inside"
    assert v["Derrick et al.", "original: measured impact peak (BW)"].verdict == "outside"
    miz = [r for r in rows if r.model == "Mizrahi & Susak" and r.statement == "review Table 2"]
    assert [r.published.split(":")[0] for r in miz] == ["subject A", "subject B"]
    assert {r.verdict for r in miz} == {"inferred erratum"}
    assert v["Özgüven & Berme", "review 2.2.2: m1/m2 = 0.19"].verdict == "consistent"
    assert v["Özgüven & Berme", "review text (section 2.2)"].verdict == "erratum"


def test_shared_statements_are_one_row_in_both_chapters():
    """Mizrahi & Susak's 1:6, Özgüven & Berme's lower and upper body, Kim et al.'s k1: the
    two- and three-body chapter and the equations-of-motion chapter show the same statement,
    printed value, derived value, verdict and evidence (one errata record), only the model's
    name as each chapter writes it."""
    import dataclasses

    from runimpact.book import errata as er
    from runimpact.studies import eom

    def key(row):
        return dataclasses.replace(row, model="")

    eom_rows = [key(r) for r in eom.comparison()]
    tt_rows = [key(r) for r in tt.comparison()]
    assert len(er.SHARED) == 4
    for k in er.SHARED:
        row = key(er.comparison_row(er.record(k)))
        assert eom_rows.count(row) == 1 and tt_rows.count(row) == 1, k
    # no other row of either chapter speaks of these statements with another verdict
    shared = {(r.statement, r.published) for r in (key(er.comparison_row(er.record(k))) for k in er.SHARED)}
    for rows in (eom_rows, tt_rows):
        assert len([r for r in rows if (r.statement, r.published) in shared]) == len(er.SHARED)
    assert not [r for r in tt.comparison() if "1:6" in r.statement or "k1 = " in r.statement]
    # the verdicts are the errata's vocabulary
    assert {er.verdict(er.record(k)) for k in er.SHARED} <= {"erratum", "inferred erratum",
                                                             "probable erratum"}


# ---------------------------------------------------------------------------
# the equations-of-motion chapter: the errata records as rows
# ---------------------------------------------------------------------------

def test_eom_rows_are_the_errata_records():
    from runimpact.book import errata as er
    from runimpact.studies import eom

    rows = eom.comparison()
    records = [r for r in er.errata() if r.kind != "OCR-garbled"]
    assert len(rows) == 1 + len(records)
    for row in rows:
        assert row.model and row.statement and row.published and row.reproduced and row.verdict, row
    by_place = {(row.model, row.statement): row for row in rows[1:]}
    c33 = by_place["Four-body Liu & Nigg model", "review Table 1: C[3, 3]"]
    assert (c33.published, c33.reproduced, c33.verdict) == ("c1", "c1 + c4", "probable erratum")
    assert by_place["Five-body model of Ly et al.", "review Table 1: W[1, 1]"].verdict == "convention"
    assert by_place["One-body 1-D hopping model", "review eq (2)"].verdict == "erratum"
    # an original paper keeps its own place; the review's places say "review"
    assert ("Four-body Liu & Nigg model", "Nigg & Liu 1999, prose") in by_place
    assert [row.verdict for row in rows[1:]] == [eom.verdict(r) for r in records]
    assert rows[1:] == [er.comparison_row(r) for r in records]


def test_eom_count_row_follows_the_printed_matrices():
    """The first row is computed from the printed cells: correcting one misprint moves one cell."""
    import dataclasses

    from runimpact.book import errata as er
    from runimpact.studies import eom

    cells = sum(p.matrix(n).readable.size for p in er.PRINTED.values() for n in er.MATRICES)
    readable = sum(int(p.matrix(n).readable.sum()) for p in er.PRINTED.values() for n in er.MATRICES)
    differ = [r for r in er.errata(kinds=("erratum", "convention"))
              if r.matrix in er.MATRICES and r.row is not None and r.col is not None]
    first = eom.comparison()[0]
    assert first.published == f"{cells} cells, {readable} readable in the OCR"
    assert first.reproduced.startswith(f"{readable - len(differ)} of the {readable} readable cells")
    assert first.verdict == "partly"

    ln = er.PRINTED["liu-nigg"]
    rows_c = [list(row) for row in ln.C.rows]
    rows_c[2][2] = "c1 + c4"                           # as the derivation gives it
    fixed = dict(er.PRINTED, **{"liu-nigg": dataclasses.replace(
        ln, C=dataclasses.replace(ln.C, rows=tuple(tuple(r) for r in rows_c)))})
    rows = eom.comparison(printed=fixed)
    assert rows[0].reproduced.startswith(f"{readable - len(differ) + 1} of the {readable} readable cells")
    assert not [r for r in rows if r.statement == "review Table 1: C[3, 3]" and "Liu & Nigg" in r.model]


# ---------------------------------------------------------------------------
# the LN validation chapter: measured, as published, fitted (real data)
# ---------------------------------------------------------------------------

def _have_rbds008() -> bool:
    from runimpact import data

    try:
        d = data.data_dir()
    except data.DataNotFoundError:
        return False
    return all((d / n).is_file() for n in ("subjects.csv", "RBDS008runT35forces.txt"))


needs_rbds008 = pytest.mark.skipif(not _have_rbds008(), reason="RBDS files of RBDS008 not found "
                                   "(see runimpact.data.data_dir)")


@needs_rbds008
def test_liu_nigg_validation_rows_from_the_stored_fit():
    from runimpact.studies import liu_nigg_validation as lv

    r = lv.runner("RBDS008", 3.5)
    rows = lv.comparison()                          # the runner the stored fits record
    assert rows == lv.comparison(r)                  # ... is RBDS008 at 3.5 m/s
    assert len(rows) == 8 and all(isinstance(row, ComparisonRow) for row in rows)
    verdicts = {(row.model.startswith("LN fitted"), row.statement.rsplit(": ", 1)[1]): row.verdict
                for row in rows}
    assert verdicts == {
        (False, "RMS difference over stance"): "differs", (True, "RMS difference over stance"): "reproduced",
        (False, "impact transient"): "differs", (True, "impact transient"): "differs",
        (False, "active peak"): "differs", (True, "active peak"): "reproduced",
        (False, "contact time"): "differs", (True, "contact time"): "partly"}
    # the measured column is the held-out steps' own mean
    v = lv.reference(r, "main", "halves")
    active = lv.stance_features(r, v.test)["active"]
    assert rows[4].published.startswith(f"{np.mean(active):.2f} ± {np.std(active, ddof=1):.2f} BW")
    assert rows[1].reproduced == f"{np.mean(v.test_rmse_bw):.2f} BW"


@needs_rbds008
def test_liu_nigg_validation_verdicts_are_computed():
    """The as-published parameters in place of the fitted ones: the fitted rows then differ too."""
    from runimpact.studies import liu_nigg_validation as lv

    r = lv.runner("RBDS008", 3.5)
    pub = lv.published_model(r).values()
    params = {"v_low": pub["v1_0"], "v_up": pub["v3_0"], "a": pub["a"], "c": pub["c"], "k1": pub["k1"],
              "k3": pub["k3"], "k45": pub["k4"] + pub["k5"], "c4": pub["c4"]}
    as_published = lv.evaluate(r, "main", "halves", params)
    rows = lv.comparison(r, as_published)
    assert [row.verdict for row in rows] == ["differs"] * 8
    with pytest.raises(ValueError, match="t_takeoff"):
        lv.comparison(r, as_published, t_takeoff=0.0)
    with pytest.raises(TypeError, match="Validation"):
        lv.comparison(r, validation="main")
