"""Tests of runimpact.studies.two_three_body against answers known independently.

Known answers:
- eq 10 of the review, ``c = 2 zeta k / omega`` with ``omega = sqrt(k/m)``,
  is ``2 zeta sqrt(k m)``; with zeta = 0.5 it gives Ozguven & Berme's printed
  c2 = 0.84 kN s/m, and the coupled modes (the roots of the characteristic
  quadratic, solved here by hand) do not;
- the gravity variant of a model has ``W = [m_i g]`` and comes to rest at the
  static deflections ``x1 = M g / k1``, ``x2 - x1 = m2 g / k2``;
- without gravity and damping a two-body landing is elastic: the energy at
  take-off equals the kinetic energy at touchdown;
- a linear ground damper makes the GRF jump to ``c1 v1(0)`` at touchdown;
- Kim et al.'s printed k1 gives a static compression ``M g / k1`` = 10.79 m;
- a two-body model whose masses are rigidly linked is a one-body
  spring-damper and never makes two peaks;
- the bisected threshold separates runs with and without an impact peak, and
  the map, the explorer and the Derrick comparison agree with single
  simulations.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import sympy as sm

import runimpact as ri
from runimpact.constants import G
from runimpact.studies import two_three_body as tt
from runimpact.metrics import impact_peak
from runimpact.models import with_gravity


# ------------------------------------------------------------------ eq 10 and modes
def test_damping_from_ratio_is_zeta_times_critical():
    for zeta, k, m in ((0.5, 11.22e3, 63.45), (0.1, 122e3, 12.05), (0.0, 1e3, 1.0)):
        assert tt.damping_from_ratio(zeta, k, m) == pytest.approx(2 * zeta * math.sqrt(k * m), rel=1e-14)
    with pytest.raises(ValueError, match="zeta"):
        tt.damping_from_ratio(-0.1, 1e3, 1.0)
    with pytest.raises(ValueError, match="^k "):
        tt.damping_from_ratio(0.1, 0.0, 1.0)
    with pytest.raises(ValueError, match="^m "):
        tt.damping_from_ratio(0.1, 1e3, float("nan"))


def test_modal_frequencies_match_the_characteristic_quadratic():
    m = ri.model("ozguven-berme", c1=0.0)
    p = m.params
    # m1 m2 w^4 - (m1 k2 + m2 (k1 + k2)) w^2 + k1 k2 = 0
    a, b, c = p["m1"] * p["m2"], -(p["m1"] * p["k2"] + p["m2"] * (p["k1"] + p["k2"])), p["k1"] * p["k2"]
    roots = np.sqrt(np.sort(np.roots([a, b, c]).real))
    np.testing.assert_allclose(tt.modal_frequencies(m), roots, rtol=1e-10)
    # A nonlinear ground contact is not in K: the model floats freely (a zero frequency).
    assert tt.modal_frequencies(ri.model("yue-mester-3"))[0] == pytest.approx(0.0, abs=1e-5)
    no_k2 = dataclasses.replace(m, parameters=tuple(
        dataclasses.replace(q, value=None) if q.name == "k2" else q for q in m.parameters))
    with pytest.raises(ValueError, match="k2"):
        tt.modal_frequencies(no_k2)


def test_eq10_reproduces_the_printed_c2_only_with_the_uncoupled_frequency():
    chk = tt.eq10_check()
    assert chk["printed"] == 840.0
    assert round(chk["uncoupled"] / 1e3, 2) == 0.84
    assert chk["omega_uncoupled"] == pytest.approx(math.sqrt(11.22e3 / 63.45))
    assert all(round(c / 1e3, 2) != 0.84 for c in chk["modes"])
    assert tt.ozguven_c1(0.3) == pytest.approx(0.6 * math.sqrt(122e3 * 12.05))


# ------------------------------------------------------------------ gravity variant
def test_mizrahi_readings_use_the_models_gravity_transform():
    readings = tt.mizrahi_readings("A", t_end=0.05)
    assert [r.gravity for r in readings] == [False, True, False, True]
    for r in readings:
        assert r.model.gravity is r.gravity
        if r.gravity:
            assert r.model.notes[-1].startswith("Variant built by with_gravity()")
    with_g = readings[1].model
    assert with_g.equations().W == with_gravity(readings[0].model).equations().W


def test_elastic_landing_without_gravity_conserves_energy():
    m = ri.model("mizrahi-susak", c1=0.0, c2=0.0)
    p = m.params
    r = ri.simulate(m, 1.0)
    assert r.status == 1
    (x1, x2), (v1, v2) = r.x[-1], r.v[-1]
    e_off = 0.5 * p["m1"] * v1**2 + 0.5 * p["m2"] * v2**2 + 0.5 * p["k2"] * (x2 - x1) ** 2 + 0.5 * p["k1"] * x1**2
    e_on = 0.5 * (p["m1"] * p["v1_0"] ** 2 + p["m2"] * p["v2_0"] ** 2)
    assert e_off == pytest.approx(e_on, rel=1e-6)


# ------------------------------------------------------------------ the published models
def test_mizrahi_readings():
    readings = tt.mizrahi_readings("A", t_end=0.4)
    assert [(rd.masses, rd.gravity) for rd in readings] == [
        ("printed", False), ("printed", True), ("swapped", False), ("swapped", True)]
    for rd in readings:
        p = rd.model.params
        assert rd.summary.touchdown_force == pytest.approx(p["c1"] * p["v1_0"], rel=1e-9)
        assert rd.summary.body_weight == pytest.approx(72.0 * G)
        assert rd.model.gravity == rd.gravity
        assert not rd.summary.two_peaks
    assert readings[2].model.params["m1"] == 10.0 and readings[2].model.params["m2"] == 62.0
    with pytest.raises(ValueError, match="subject"):
        tt.mizrahi_readings("C")


def test_mass_ratio_check():
    rows = {(r["model"], r["statement"]): r for r in tt.mass_ratio_check()}
    assert not rows["mizrahi-susak", "subject A: lower:upper = 1:6"]["agrees"]
    assert rows["mizrahi-susak", "subject A: lower:upper = 1:6"]["printed"] == pytest.approx(6.2)
    assert rows["ozguven-berme", "m1/m2 = 0.19"]["agrees"]
    assert rows["kim", "total mass about 55 kg"]["printed"] == pytest.approx(55.0)


def test_ozguven_impact_peak_lost_near_half_critical_damping():
    cases = {z: s for z, _, _, s in tt.ozguven_cases((0.1, 0.5), t_end=0.3)}
    assert cases[0.1].two_peaks and cases[0.1].impact.value > cases[0.1].active.value
    assert not cases[0.5].two_peaks


def test_kim_static_compression():
    assert tt.static_compression(ri.model("kim")) == pytest.approx(55.0 * G / 50.0, rel=1e-12)
    assert tt.static_compression(ri.model("kim", k1=tt.kim_k1_plausible())) == pytest.approx(55.0 * G / 214e3)
    with pytest.raises(ValueError, match="k1"):
        tt.static_compression(ri.model("kim", k1=0.0))


def test_derrick_comparison_and_investigation():
    s, rows = tt.derrick_comparison()
    inside = {r["quantity"]: r for r in rows}
    st = inside["stance time (ms)"]
    assert st["low"] == 228.0 and st["high"] == 243.0
    assert st["model"] == pytest.approx(1e3 * ri.simulate(ri.model("derrick"), 0.6).stance_time)
    assert st["inside"] and not inside["impact peak (BW)"]["inside"]
    assert s.touchdown_force == pytest.approx(760.0 * 0.73)
    v1 = tt.derrick_v1_for_impact(1.59)
    _, s1 = tt.run(ri.model("derrick", v1_0=v1))
    assert s1.impact_bw == pytest.approx(1.59, abs=2e-3)
    with pytest.raises(ValueError, match="bracket"):
        tt.derrick_v1_for_impact(10.0)


def test_summary_without_impact_or_takeoff():
    _, s = tt.run(ri.model("kim"), t_end=0.2)
    assert s.impact is None and math.isnan(s.impact_bw) and math.isnan(s.impact_ms)
    assert s.stance_time is None and math.isnan(s.stance_ms)
    assert s.deceleration_g("m1") == pytest.approx((170.0 * 1.0 / 1.12 - G) / G, rel=1e-6)


# ------------------------------------------------------------------ two peaks
def test_rigidly_linked_masses_never_make_two_peaks():
    m = ri.model("derrick", k2=1e8, v2_0=0.73)          # one touchdown velocity: no internal vibration
    th = tt.first_two_peaks(m, "k1", 20e3, 300e3, n=8, log=True, t_end=0.4)
    assert th.value is None and not th.has_peak.any()


def test_threshold_separates_one_and_two_peaks():
    m = ri.model("derrick")
    th = tt.first_two_peaks(m, "k1", 20e3, 200e3, n=10, log=True, xtol=1e-3)
    a, b = th.bracket
    assert th.value == b and a < b <= a * (1 + 1.01e-3)
    for k1, expected in ((a, False), (b, True)):
        r = ri.simulate(m.with_params(k1=k1), tt.T_END)
        assert (impact_peak(r.t, r.grf, rule="simulated") is not None) == expected
    assert 50e3 < th.value < 65e3
    low = tt.first_two_peaks(m, "k1", 100e3, 200e3, n=3)
    assert low.at_bound and low.value == 100e3 and low.bracket is None


def test_ratio_parameter_and_errors():
    m = ri.model("derrick")
    grid = tt._grid(m, "ratio", [0.25])
    assert grid["m1"][0] == pytest.approx(19.0) and grid["m2"][0] == pytest.approx(57.0)
    with pytest.raises(ValueError, match="two-body"):
        tt._grid(ri.model("kim"), "ratio", [0.2])
    with pytest.raises(ValueError, match=r"\(0, 1\)"):
        tt._grid(m, "ratio", [1.0])
    with pytest.raises(KeyError, match="k9"):
        tt.first_two_peaks(m, "k9", 1.0, 2.0)
    with pytest.raises(ValueError, match="lo < hi"):
        tt.first_two_peaks(m, "k1", 2.0, 1.0)
    with pytest.raises(ValueError, match="positive"):
        tt.first_two_peaks(m, "k1", 0.0, 1e5, log=True)


def test_two_peak_map_agrees_with_single_runs():
    m = ri.model("derrick")
    k1 = np.array([30e3, 100e3, 1000e3])
    ratio = np.array([0.1, 0.2])
    mp = tt.two_peak_map(m, "k1", k1, "ratio", ratio)
    assert mp.kind.shape == (2, 3)
    for j, rr in enumerate(ratio):
        for i, kk in enumerate(k1):
            r = ri.simulate(m.with_params(k1=kk, m1=rr * 76.0, m2=(1 - rr) * 76.0), tt.T_END)
            if r.stance_time is not None and r.stance_time < 0.1:
                assert mp.kind[j, i] == 3
                continue
            ip = impact_peak(r.t, r.grf, rule="simulated")
            assert (mp.kind[j, i] in (1, 2)) == (ip is not None)
            if ip is not None:
                assert mp.impact_bw[j, i] == pytest.approx(ip.value / r.body_weight(), rel=1e-6)
    assert mp.kind[1, 1] == 1 and mp.kind[1, 0] == 0 and mp.kind[1, 2] == 3
    assert mp.first_x()[1] == 100e3
    with pytest.raises(ValueError, match="differ"):
        tt.two_peak_map(m, "k1", k1, "k1", k1)


def test_lowest_threshold_refines_below_the_coarse_grid():
    m = ri.model("derrick")
    low = tt.lowest_threshold(m, "k1", 20e3, 1000e3, "ratio", [0.15, 0.19, 0.23], n=30, n_fine=30)
    # Refined: never above the coarse map's best row, and a real crossing on its row.
    assert low.x <= np.nanmin(low.coarse.first_x())
    a, b = low.threshold.bracket
    for k1, expected in ((a, False), (b, True)):
        mm = m.with_params(k1=k1, m1=low.y * 76.0, m2=(1 - low.y) * 76.0)
        r = ri.simulate(mm, tt.T_END)
        assert (impact_peak(r.t, r.grf, rule="simulated") is not None) == expected
    assert 0.15 <= low.y <= 0.23 and 44e3 < low.x < 50e3
    # On a very stiff ground the lower mass bounces off: two peaks are lost again.
    assert low.lost_above is not None and low.lost_above > 200e3
    with pytest.raises(ValueError, match="no point"):
        tt.lowest_threshold(m, "k1", 1e3, 5e3, "ratio", [0.1, 0.2], n=4)
    with pytest.raises(ValueError, match="increasing"):
        tt.lowest_threshold(m, "k1", 20e3, 100e3, "ratio", [0.2, 0.1])


def test_threshold_by_touchdown_sets_every_velocity():
    kim = ri.model("kim")
    out = tt.threshold_by_touchdown(kim, "k1", 50e3, 400e3, (0.8, 1.6), n=8)
    (v1, t1), (v2, t2) = out
    assert (v1, v2) == (0.8, 1.6) and t1.value > t2.value
    one = tt.first_two_peaks(kim.with_params(v1_0=1.6, v2_0=1.6, v3_0=1.6), "k1", 50e3, 400e3, n=8, log=True)
    assert one.value == pytest.approx(t2.value, rel=1e-12)
    with pytest.raises(ValueError, match="velocities"):
        tt.threshold_by_touchdown(kim, "k1", 50e3, 400e3, (0.0,))


# ------------------------------------------------------------------ Yue & Mester
def test_yue_mester_impact_peak_is_the_lower_body_s():
    res = tt.upper_body_load("hard", t_end=0.2)
    y3, ln = res["yue-mester-3"], res["liu-nigg"]
    assert y3["summary"].impact.value == pytest.approx(ln["summary"].impact.value, rel=0.01)
    assert y3["result"].model.params["m34"] == pytest.approx(12.58 + 50.34)
    assert ln["deceleration"] < y3["deceleration"]


def test_first_bounce_end_on_a_piecewise_constant_force():
    # F = 2 M g until the centre of mass moves up at v0, then no force: v = v0 - g t, then
    # -v0 + g (t - 2 v0/g); the centre of mass stops again at t = 3 v0 / g.
    mass, v0, dt = 70.0, 0.5, 1e-4
    t = np.arange(0.0, 0.3, dt)
    f = np.where(t < 2 * v0 / G, 2 * mass * G, 0.0)
    end = tt.first_bounce_end(t, f, mass, v0, g=G)
    assert t[end] == pytest.approx(3 * v0 / G, abs=2 * dt)
    assert tt.first_bounce_end(t, np.zeros_like(t), mass, v0, g=G) == len(t) - 1   # never moves up
    with pytest.raises(ValueError, match="mass"):
        tt.first_bounce_end(t, f, 0.0, v0)


# ------------------------------------------------------------------ numbers the prose pastes
def test_prose_values_are_the_printed_table_2():
    """The chapter's glued numbers: the review's Table 2 as printed (read by hand from the review),
    the catalogue's assumed touchdown velocities and Derrick et al.'s measured ranges."""
    v = tt.prose_values()
    assert (v["tt.p.ob_m1"], v["tt.p.ob_m2"], v["tt.p.ob_k1"], v["tt.p.ob_k2"], v["tt.p.ob_c2"]) == (
        "12.05", "63.45", "122", "11.22", "0.84")
    assert (v["tt.p.kim_k1"], v["tt.p.kim_k1_N"], v["tt.p.kim_k2"], v["tt.p.kim_k3"], v["tt.p.kim_m1"]) == (
        "0.05", "50", "94.1", "40.1", "1.12")
    assert (v["tt.p.der_m1"], v["tt.p.der_M"], v["tt.p.der_share"], v["tt.p.der_k1"], v["tt.p.der_c1"],
            v["tt.p.der_c1_double"], v["tt.p.der_k2"]) == ("15", "76", "0.197", "78.4", "760", "1520", "34.1")
    assert (v["tt.p.ms_m1"], v["tt.p.ms_m2"], v["tt.p.ms_k1.A"], v["tt.p.ms_k1.B"]) == ("62", "10", "8.45", "5.32")
    assert (v["tt.p.two_k1.low"], v["tt.p.two_k1.high"]) == ("78", "122")
    assert (v["tt.p.v_assumed"], v["tt.p.der_v1"], v["tt.p.der_v2"], v["tt.p.ym_v0"]) == ("1.0", "0.73", "0.66", "0.6")
    assert v["tt.p.kim_c1v0"] == "170" and v["tt.p.ym_upper"] == "62.92"
    for name, (lo, hi) in tt.DERRICK_MEASURED.items():
        scale = 1e3 if name == "stance" else 1.0
        assert float(v[f"tt.p.measured_{name}.low"]) == pytest.approx(scale * lo)
        assert float(v[f"tt.p.measured_{name}.high"]) == pytest.approx(scale * hi)
    assert all(isinstance(t, str) and t for t in v.values())


def test_shared_statements_read_the_errata_records():
    """Kim et al.'s k1, Mizrahi & Susak's 1:6, Özgüven & Berme's lower and upper body: the rows of
    comparison() are the errata records' (verdict and evidence written once)."""
    from runimpact.book import errata as er

    rows = tt.comparison()
    for key in er.SHARED:
        rec = er.record(key)
        mine = [r for r in rows if r.note == rec.note and r.published == rec.as_dict()["printed"]]
        assert len(mine) == 1, key
        assert mine[0].verdict == er.verdict(rec) and mine[0].reproduced == rec.as_dict()["derived"]
    assert "implausible" not in {r.verdict for r in rows}


def test_table2_statements_are_the_printed_arithmetic():
    """The section 2.2.2 targets, recomputed by hand from Table 2 as printed."""
    from runimpact.book import scorecard

    out = tt.table2_statements()
    assert set(out) == {i for ids in tt.TABLE2_IDS.values() for i in ids} | {tt.ZETA2_ID}
    assert out["review.ozguven.mass_ratio"].value == pytest.approx(12.05 / 63.45)
    assert out["review.ozguven.mean_mass"].value == pytest.approx(75.5)
    assert out[tt.ZETA2_ID].value == pytest.approx(840 / (2 * math.sqrt(11220 * 63.45)))
    assert out["review.derrick.lower_share"].value == pytest.approx(100 * 15 / 76)
    assert out["review.kim.total_mass"].value == pytest.approx(1.12 + 3.26 + 50.62)
    assert all(o.rtol == 0.0 for o in out.values())
    # the stated values come from the targets table, as mass_ratio_check reads them
    stated = {r["statement"]: r["stated"] for r in tt.mass_ratio_check()}
    assert stated["m1/m2 = 0.19"] == scorecard.published("review.ozguven.mass_ratio")
    assert tt.eq10_check()["uncoupled"] == pytest.approx(
        2 * scorecard.published(tt.ZETA2_ID) * math.sqrt(11220 * 63.45))
