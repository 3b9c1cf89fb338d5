"""The errata of the review's prose and tables that the derivation settles (runimpact.book.errata)."""

import pytest
import sympy as sm

import runimpact as ri
from runimpact.book import errata as er


def _find(model, where):
    hits = [e for e in er.errata(models=[model], kinds=["erratum"]) if where in e.matrix]
    assert len(hits) == 1, (model, where, hits)
    return hits[0]


def test_leg_compression_erratum_matches_the_geometry():
    e = _find("spring-mass-2d", "eqs (4)-(5)")
    assert "compression" in e.derived and "vertical displacement" in e.printed
    # Delta L = Delta y + L0 (1 - cos theta) is L0 - (leg length at mid-stance) for a mass that
    # drops Delta y while the leg swings from theta to vertical: the leg compression.
    L0, th, dy = sm.symbols("L0 theta dy", positive=True)
    height_td = L0 * sm.cos(th)                 # hip height at touchdown
    leg_mid = height_td - dy                    # leg length at mid-stance (vertical leg)
    assert sm.simplify((L0 - leg_mid) - (dy + L0 * (1 - sm.cos(th)))) == 0


def test_three_body_weight_vector_needs_the_shoe_force():
    e = _find("yue-mester-3", "Table 3")
    eq = ri.model("yue-mester-3").equations()
    m = ri.model("yue-mester-3")
    assert sm.simplify(eq.W[0] - (m.symbol("m1") * m.symbol("g") - m.symbol("F_g"))) == 0
    assert "m1 g - F_g" in e.derived and "no -F_g" in e.printed and e.note.startswith("Probable")


def test_platform_model_has_no_shoe_law():
    e = _find("yue-mester-4", "Table 3")
    assert "platform" in e.derived and "shoe" in e.printed


def test_ln_damping_errata_are_both_probable():
    recs = {(e.row, e.col): e for e in er.errata(models=["liu-nigg"], kinds=["erratum"])
            if e.matrix == "C"}
    assert set(recs) == {(1, 3), (3, 3)}
    assert all(e.note.startswith("Probable erratum") for e in recs.values())


def test_no_internal_words_in_the_evidence():
    for e in er.errata():
        text = e.note.lower()
        for word in ("seed", "models.md", "project's notes"):
            assert word not in text, (e.model, e.cell, word)


def test_shared_records_by_key():
    for key in er.SHARED:
        assert er.record(key).key == key
    with pytest.raises(KeyError, match="kim.k1"):
        er.record("no-such-statement")
    kim = er.record("kim.k1")
    p = ri.model("kim").params
    # the evidence quotes the catalogue's values, not typed copies
    assert f"{p['k1']:g} N/m" in kim.note
    assert f"k2 = {p['k2'] / 1e3:g} and k3 = {p['k3'] / 1e3:g} kN/m" in kim.note
    assert er.verdict(kim) == "inferred erratum"
    row = er.comparison_row(kim)
    assert (row.model, row.statement, row.verdict) == ("Three-body model of Kim et al.", "review Table 2",
                                                       "inferred erratum")
    assert er.comparison_row(kim, "Kim et al.").model == "Kim et al."
