"""Tests of runimpact.studies.tibial_loading: Miller & Hamill's appendices on the scorecard."""

from __future__ import annotations

import pytest

from runimpact import wobbling as wb
from runimpact.book import scorecard
from runimpact.studies import tibial_loading as tl

IDS = [tl.SEC_ID, *tl.WOBBLE_IDS.values()]


@pytest.fixture(scope="module")
def entries():
    return {e.id: e for e in scorecard.compute(IDS)}


def test_rows_registered_for_the_chapter():
    for i in IDS:
        assert scorecard.REGISTRY[i].chapter == tl.CHAPTER == "tibial-loading"


def test_sec_row_reproduced_at_the_printed_precision(entries):
    e = entries[tl.SEC_ID]
    assert e.status == "reproduced"
    assert e.reproduced == pytest.approx(1.00036, abs=1e-5)
    # the test can fail: another C_K misses F_o at 4 % by more than the printed precision
    t = scorecard.target(tl.SEC_ID)
    bad = scorecard.Outcome(tl.sec_force_at_four_percent(ck=0.0262), rtol=0.0)
    assert scorecard.judge(t, bad)[0] == "differs"


@pytest.mark.parametrize("segment", ["thigh", "calf"])
def test_wobble_rows(entries, segment):
    e = entries[tl.WOBBLE_IDS[segment]]
    assert e.status == "reproduced"
    assert len(e.reproduced) == 12
    for i, s in enumerate(tl.SUBJECTS):
        z1, z2, k1, k2, c1, c2 = e.reproduced[6 * i:6 * i + 6]
        m = wb.wobbling_mass(s.mass, segment, s.sex)
        for (f_dn, sigma), z, k, c in zip(wb.MH09_VIBRATION[segment].values(), (z1, z2), (k1, k2), (c1, c2)):
            # hand derivation: k = m (omega_d^2 + sigma^2), c = 2 m sigma
            assert k == pytest.approx(m * ((2 * 3.141592653589793 * f_dn) ** 2 + sigma ** 2), rel=1e-12)
            assert c == pytest.approx(2 * m * sigma, rel=1e-12)
            assert 0.19 < z < 0.33
    assert "iteration" in e.note and "Hz" in e.note


def test_male_values_of_the_notes():
    thigh = tl.wobble_values("thigh")
    assert thigh[2] == pytest.approx(81.2e3, rel=1e-3) and thigh[4] == pytest.approx(490, rel=1e-3)
    calf = tl.wobble_values("calf")
    assert calf[3] == pytest.approx(20.5e3, abs=50) and calf[5] == pytest.approx(70.6, rel=1e-3)


def test_checks_measure_the_paper_iteration_gap():
    chk = tl.wobble_checks("thigh")
    assert chk["passed"]
    assert 0.04 < chk["zeta_gap"] < 0.05 and 0.04 < chk["decay_gap"] < 0.05


def test_wobble_status_differs_when_a_check_fails(monkeypatch):
    monkeypatch.setattr(tl._wb, "free_vibration", lambda m, k, c: (1.0, 1.0))
    assert tl.wobble_outcome("calf").status == "differs"


def test_table_rows():
    rows = tl.wobble_table()
    assert len(rows) == 8
    assert all(r[7] < r[6] < r[8] for r in rows)   # paper's iteration < closed form < Hz reading


def test_bad_subject_is_named():
    with pytest.raises(ValueError, match="subject"):
        tl.subject_wobbling("male", "thigh")
    with pytest.raises(ValueError, match="segment"):
        tl.subject_wobbling(tl.SUBJECTS[0], "hat")


def test_comparison_rows():
    from runimpact.book.report import ComparisonRow
    rows = tl.comparison()
    assert all(isinstance(r, ComparisonRow) for r in rows) and len(rows) == 4
    # the literal B9 shortens under a lengthening load; the adopted reading lengthens at the same speed
    assert tl.literal_eccentric_velocity(1.2) < 0
    p = tl._mu.opensim_parameters("soleus")
    assert tl._mu.cc_velocity(1.2 * p.f_max, p.f_max, p.l_opt) == pytest.approx(-tl.literal_eccentric_velocity(1.2))
    with pytest.raises(ValueError, match="force_ratio"):
        tl.literal_eccentric_velocity(0.9)


def test_chapter_page_has_its_label():
    from runimpact.book import report
    page = report.chapter_page(tl.CHAPTER)
    assert page is not None and page["href"] == "tibial-loading.html#tibial-loading-published-vs-reproduced"
    assert page["title"] == "Cushioning and tibial loading (Miller & Hamill 2009)"
