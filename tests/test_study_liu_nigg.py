"""Tests of the Liu--Nigg study (runimpact.studies.liu_nigg) on known answers."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from typed_values import computed_patterns, number, target_patterns, typed

from runimpact import metrics
from runimpact.book import scorecard
from runimpact.catalogue import model
from runimpact.constants import G
from runimpact.models import PreloadedMSDModel
from runimpact.studies import liu_nigg as ln


# ------------------------------------------------------------------ models


def test_masses_1999_swap_the_middle_masses():
    m00 = ln.ln_model().values()
    m99 = ln.ln_model(masses="1999").values()
    assert (m99["m2"], m99["m3"]) == (12.6, 6.0)
    assert (m00["m2"], m00["m3"]) == (6.0, 12.58)
    assert sum(m99[f"m{i}"] for i in range(1, 5)) == pytest.approx(75.0)
    assert ln.ln_model(masses="1999", m2=10.0).values()["m2"] == 10.0   # overrides win
    with pytest.raises(ValueError, match="masses"):
        ln.ln_model(masses="2010")


def test_static_deflection_is_the_equilibrium_on_the_foot():
    m = ln.ln_model("hard2", preload=1.0)
    vals = m.values()
    y0 = m.initial_state(vals)
    assert y0[0] == 0.0 and np.all(y0[1:4] > 0) and np.all(y0[4:] == ln.V0)
    # With zero velocities, m2..m4 are in equilibrium and m1 carries the whole weight
    # through its springs (the ground does not push yet at x1 = 0).
    acc = np.array(ln.ln_rhs(vals)(0.0, np.r_[y0[:4], np.zeros(4)])[4:])
    np.testing.assert_allclose(acc[1:], 0.0, atol=1e-9)
    total = sum(vals[f"m{i}"] for i in range(1, 5))
    assert acc[0] * vals["m1"] == pytest.approx(total * vals["g"], rel=1e-9)
    assert np.all(ln.ln_model("hard").initial_state(vals)[:4] == 0.0)
    half = ln.ln_model("hard2", preload=0.5)
    np.testing.assert_allclose(half.initial_state(vals)[:4], 0.5 * y0[:4], rtol=1e-12)
    with pytest.raises(ValueError, match="preload"):
        ln.ln_model(preload=-0.1)


# ------------------------------------------------------------------ sweeps = single runs


@pytest.mark.parametrize("kwargs", [{}, {"preload": 1.0}, {"masses": "1999"}])
def test_sweep_metrics_equal_single_runs(kwargs):
    params = {"k1": np.array([1e3, 6e3, 12e3]), "c2": np.array([250.0, 650.0, 1300.0]),
              "v1_0": np.array([0.4, 0.6, 0.9])}
    s = ln.sweep_ln(params, condition="soft", chunk=2, **kwargs)
    assert len(s) == 3
    for i in range(3):
        r = ln.simulate_ln("soft", **{k: v[i] for k, v in params.items()}, **kwargs)
        one = ln.result_metrics(r)
        got = s.metrics[i]
        for name, value in one.as_dict().items():
            assert getattr(got, name) == pytest.approx(value, rel=1e-9, abs=1e-9), name


def test_condition_arrays_put_the_four_conditions_in_one_sweep():
    s = ln.sweep_ln(ln.condition_arrays(tuple(ln.CONDITIONS)))
    for i, c in enumerate(ln.CONDITIONS):
        assert s.metrics[i].fzi == pytest.approx(ln.fzi_peak(ln.simulate_ln(c)).value, rel=1e-9)


def test_coupling_sweep_grid_and_trends():
    grid = {1: (np.array([1e3, 6e3]), np.array([100.0, 300.0])),
            2: (np.array([2e3, 6e3]), np.array([250.0, 650.0]))}
    sw = ln.coupling_sweeps(grid)
    # the typical system is on both grids: same Fzi as the single run
    typ = ln.result_metrics(ln.simulate_ln("hard"))
    assert sw[1].fzi_bw[1, 1] == pytest.approx(typ.fzi_bw, rel=1e-9)
    assert sw[2].fzi_bw[1, 1] == pytest.approx(typ.fzi_bw, rel=1e-9)
    # hard1 and hard2 are the low corners
    assert sw[1].fzi_bw[0, 0] * typ.bw == pytest.approx(ln.fzi_peak(ln.simulate_ln("hard1")).value)
    assert sw[2].fzi_bw[0, 0] * typ.bw == pytest.approx(ln.fzi_peak(ln.simulate_ln("hard2")).value)
    for s in sw.values():       # Fzi rises with the damping, a_z falls (Nigg & Liu's trends)
        assert np.all(np.diff(s.fzi_bw, axis=1) > 0)
        assert np.all(np.diff(s.az_g, axis=1) < 0)
    with pytest.raises(ValueError, match="pair"):
        ln.coupling_sweeps({3: grid[1]})


def test_ln_metrics_definitions_on_a_synthetic_curve():
    t = np.linspace(0.0, 0.1, 1001)
    f = 1000.0 * np.sin(np.pi * t / 0.02) ** 2 * (t < 0.02) + 1500.0 * np.sin(np.pi * t / 0.2)
    x = np.zeros((t.size, 4))
    x[:, 2] = 0.05 + 0.01 * np.sin(np.pi * t / 0.1)      # m3 starts at 5 cm (preload)
    a = np.zeros((t.size, 4))
    a[:, 0] = -30.0 * np.sin(np.pi * t / 0.1)            # upward = decelerating
    m = ln.ln_metrics(t, f, x, a, body_weight=700.0)
    pk = metrics.impact_peak(t, f, rule="simulated")
    assert m.fzi == pk.value and m.t_fzi == pk.time
    assert m.impact == metrics.impact_metrics(t, f, 700.0, rule="simulated")   # one record type
    assert m.az == pytest.approx(30.0, rel=1e-6) and m.az_g == pytest.approx(30.0 / G, rel=1e-6)
    assert m.dz == pytest.approx(0.01, rel=1e-6)           # from the touchdown position
    assert m.fzi_bw == pytest.approx(pk.value / 700.0)
    assert m.gzi_mean == pytest.approx(pk.value / pk.time)            # N/s
    assert m.gzi_2080 == pytest.approx(metrics.loading_rate_20_80(t, f, peak=pk))   # N/s
    # no impact peak: said by the record, numbers NaN
    smooth = ln.ln_metrics(t, 1500.0 * np.sin(np.pi * (t + 1e-3) / 0.2), x, a, body_weight=700.0)
    assert not smooth.impact.found and math.isnan(smooth.fzi) and math.isnan(smooth.gzi_max)


def test_loading_rates_are_in_newtons_per_second():
    r = ln.simulate_ln("hard")
    m = ln.result_metrics(r)
    pk = ln.fzi_peak(r)
    assert m.gzi_max == pytest.approx(metrics.loading_rate_max(r.t, r.grf, until=pk.time))
    assert 1e4 < m.gzi_2080 < m.gzi_max < 1e6            # tens to hundreds of kN/s
    lrd = ln.loading_rate_definitions(conditions=("hard",), grids=(1e-4,), windows=(1e-3,))
    assert lrd["max dF/dt, 0.1 ms grid"]["hard"] == pytest.approx(m.gzi_max, rel=1e-9)
    assert lrd["20-80 % of the rise"]["hard"] == pytest.approx(m.gzi_2080, rel=1e-12)


def test_fzi_peak_raises_without_an_impact_peak():
    r = ln.simulate_ln("hard")
    assert ln.fzi_peak(r) == metrics.impact_peak(r.t, r.grf, rule="simulated")
    flat = type("R", (), {"t": r.t, "grf": 1000.0 * np.sin(np.pi * (r.t + 1e-3) / 0.3),
                          "model": r.model})()
    with pytest.raises(ValueError, match="has no impact peak"):
        ln.fzi_peak(flat)


# ------------------------------------------------------------------ independent integrator


def test_independent_integrators_agree_with_the_library():
    rows = ln.integrator_check(("hard", "soft"), ("Radau", "DOP853"), t_end=0.1)
    assert len(rows) == 4
    for r in rows:
        assert r["rel_diff"] < 1e-6, r
        assert r["t_lib"] == r["t_ref"]
        assert r["max_diff"] < 1e-3, r                 # N, over the whole record
    peaks = {r["condition"]: r["fzi_ref"] for r in rows}
    assert 880 < peaks["hard"] < 940 and 640 < peaks["soft"] < 700   # not 1339 / 1187 N


def test_independent_integrator_with_preload_and_1999_masses():
    lib = ln.simulate_ln("hard", t_end=0.05, preload=1.0, masses="1999")
    t, f, y = ln.simulate_independent("hard", "DOP853", t_end=0.05, preload=1.0, masses="1999",
                                      rtol=1e-11, atol=1e-13)
    np.testing.assert_allclose(y[:, :4], lib.x, atol=1e-9)
    np.testing.assert_allclose(f, lib.grf, atol=1e-4 * lib.grf.max())


# ------------------------------------------------------------------ claims on synthetic inputs


def test_elasticity_of_a_power_law_is_exact():
    p, rel = 3.0, 0.1
    for k in (0.0, 0.5, -1.3):
        assert ln.elasticity((p * (1 - rel)) ** k, (p * (1 + rel)) ** k, rel) == pytest.approx(k)
    with pytest.raises(ValueError):
        ln.elasticity(1.0, 2.0, 1.5)


def test_damping_dominates_flips():
    e = {"k1": 0.01, "c1": 0.08, "k2": 0.02, "c2": 0.1}
    assert ln.damping_dominates(e)
    assert not ln.damping_dominates({**e, "k2": 0.2})
    assert not ln.damping_dominates({**e, "c1": -0.005})


def test_fzi_elasticities_of_the_model_have_the_published_signs():
    e = ln.fzi_elasticities()
    assert set(e) == {"k1", "c1", "k2", "c2"}
    assert e["c1"] > 0 and e["c2"] > 0           # Fzi increases with the damping (Fig 4)
    # a direct central difference agrees
    base = ln.ln_model().params["c2"]
    lo = ln.fzi_peak(ln.simulate_ln("hard", c2=0.9 * base)).value
    hi = ln.fzi_peak(ln.simulate_ln("hard", c2=1.1 * base)).value
    assert e["c2"] == pytest.approx(ln.elasticity(lo, hi, 0.1), rel=1e-9)


def test_shoe_not_coupling_flips():
    assert ln.shoe_not_coupling(100.0, 50.0, [99.0, 101.0])
    assert not ln.shoe_not_coupling(100.0, 50.0, [80.0, 120.0])     # couplings matter
    assert not ln.shoe_not_coupling(50.0, 100.0, [50.0, 50.5])      # soft shoe higher
    assert not ln.shoe_not_coupling(100.0, 99.9, [100.0])           # no shoe effect
    with pytest.raises(ValueError):
        ln.shoe_not_coupling(1.0, 0.5, [np.nan])


def test_negligible_flips():
    assert ln.negligible(100.0, [101.0, 99.5])
    assert not ln.negligible(100.0, [101.0, 103.0])
    assert ln.negligible(100.0, [104.0], tol=0.05)


def test_published_unreachable_flips():
    pub = {"hard": 1339.0, "soft": 1187.0}
    far = {"hard": 910.0, "soft": 668.0}
    assert ln.published_unreachable(far, far, pub)
    near = {"hard": 1330.0, "soft": 668.0}           # one published value reproduced
    assert not ln.published_unreachable(near, near, pub)
    with pytest.raises(ValueError, match="disagree"):
        ln.published_unreachable(far, {"hard": 950.0, "soft": 668.0}, pub)


# ------------------------------------------------------------------ search


def test_search_recovers_a_known_touchdown_velocity():
    truth = ln.sweep_ln(ln.condition_arrays(("hard", "soft"), **{v: 0.8 for v in ln._VEL}))
    targets = {"hard": truth.metrics[0].fzi, "soft": truth.metrics[1].fzi}
    r = ln.search_conditions(("v0",), targets=targets, report=("hard", "soft"), start={"v0": 0.5})
    assert r.x["v0"] == pytest.approx(0.8, abs=2e-3)
    assert r.reaches and r.plausible and r.max_rel_error < 1e-3
    with pytest.raises(ValueError, match="unknown"):
        ln.search_conditions(("height",))


def test_search_flags_implausible_values():
    r = ln.search_conditions(("A_c",), report=("hard", "soft"))
    assert r.x["A_c"] > ln.PLAUSIBLE["A_c"][1] and not r.plausible and r.implausible == ("A_c",)
    assert "t_hard" in r.checks and "Gzi hard" in r.checks


# ------------------------------------------------------------------ constants, scorecard


def test_published_values_are_read_from_the_targets_file(tmp_path, monkeypatch):
    rows = {t.id: t for t in scorecard.load_targets()}
    pub = ln.published_fzi()
    for c in ln.CONDITIONS:
        assert pub[c] == scorecard.parse_published(rows[f"nl99.{c}.impact_peak"])
    gzi = ln.published_gzi()                                  # N/s, printed in N/ms
    assert gzi["hard"] == 1e3 * scorecard.parse_published(rows["nl99.hard.loading_rate"])
    assert gzi["soft"] == 1e3 * scorecard.parse_published(rows["nl99.soft.loading_rate"])
    assert gzi["hard1"] == gzi["hard2"] == 1e3 * scorecard.parse_published(
        rows["nl99.hard12.loading_rate"])
    assert ln.published_ln00_peak() == scorecard.parse_published(rows["ln00.hard.impact_peak"])
    for key, rng in ln.published_ranges().items():
        assert rng == scorecard.parse_published(rows[f"nl99.sweep.{key}_range"])
    # nothing is typed here: another targets file gives other values
    src = scorecard.find_targets()
    text = src.read_text(encoding="utf-8").replace(
        "nl99.hard.impact_peak,nigg-liu-1999,Results + Fig 2b,vertical impact force peak Fzi hard "
        "shoe typical system,1339,", "nl99.hard.impact_peak,nigg-liu-1999,Results + Fig 2b,vertical "
        "impact force peak Fzi hard shoe typical system,1234,")
    assert "1234" in text
    other = tmp_path / "reproduction-targets.csv"
    other.write_text(text, encoding="utf-8")
    monkeypatch.setenv(scorecard.TARGETS_ENV, str(other))
    assert ln.published_fzi()["hard"] == 1234.0


def test_preload_uses_the_models_transform():
    m = ln.ln_model("hard", preload=1.0)
    assert isinstance(m, PreloadedMSDModel) and m.preload == 1.0
    assert not isinstance(ln.ln_model("hard"), PreloadedMSDModel)


def test_scorecard_rows_of_the_chapter():
    ids = [t.id for t in scorecard.load_targets()
           if t.id.startswith(("nl99.", "ln00.")) or t.id == "review.claim.ln_incorrect"]
    entries = {e.id: e for e in scorecard.compute(ids)}
    assert set(entries) == set(ids)
    for e in entries.values():
        assert e.status not in ("not-yet", "error"), e
        assert e.chapter == "liu-nigg"
    for i in ("nl99.claim.damping_dominates", "nl99.claim.k4_negligible",
              "nl99.claim.lr_insensitive", "review.claim.ln_incorrect"):
        assert entries[i].status == "claim-holds", entries[i]
    for i in ("nl99.sweep.fzi_range", "nl99.sweep.az_range", "nl99.sweep.dz_range"):
        assert entries[i].status == "differs"
        lo, hi = entries[i].reproduced
        assert lo < hi
    assert 1.0 < entries["nl99.sweep.fzi_range"].reproduced[0] < 1.3
    assert math.isfinite(entries["nl99.hard12.loading_rate"].reproduced)


# ------------------------------------------------------------------ no published number typed twice

CHAPTER = Path(__file__).resolve().parents[1] / "book" / "liu-nigg.ipynb"


def typed_numbers(nb: dict, printed: dict[str, list[str]], *, code: bool = True) -> list[str]:
    """Where a notebook types one of the ``printed`` regexes again: "cell i: label ('text')"."""
    return [str(h) for h in typed(nb, printed, code=code)]


def _chapter_targets() -> list[str]:
    """The numeric targets the chapter compares with or quotes."""
    ids = [t.id for t in scorecard.load_targets()
           if scorecard.planned_chapter(t) == "liu-nigg" and t.kind in ("number", "range")]
    return ids + ["fg96.k_leg_range"]


def test_typed_numbers_finds_retyped_values():
    nb = {"cells": [
        {"cell_type": "markdown", "source": ["about 23 ms, {glue:text}`ln00.hard.impact_time` ms"]},
        {"cell_type": "markdown", "source": ["the 6–16 kN/m range; 0.23 s; 123 N; 16.3"]},
        {"cell_type": "code", "source": ["T = 0.023  # s\n", "x = 23e-3\n"]}]}
    k_range = target_patterns(["nl99.k_variation_range"])["nl99.k_variation_range"]
    pats = {"t": [number("23")], "k": k_range}
    assert typed_numbers(nb, pats) == ["cell 0: t ('23')", "cell 1: k ('6–16')", "cell 2: t ('23')"]
    assert typed_numbers(nb, pats, code=False) == ["cell 0: t ('23')", "cell 1: k ('6–16')"]
    assert typed_numbers({"cells": nb["cells"][:1]}, {"glued only": [number("9")]}) == []
    # a figure's caption and alt text are prose too; a cross-reference is not
    fig = {"cell_type": "code", "source": ["plot()\n"], "metadata": {"mystnb": {
        "figure": {"caption": "peaks near 23 ms", "name": "fig-23"}, "image": {"alt": "23 ms"}}}}
    assert typed_numbers({"cells": [fig]}, pats, code=False) == ["cell 0: t ('23')", "cell 0: t ('23')"]
    assert typed_numbers({"cells": [{"cell_type": "markdown", "source": ["{numref}`fig-23`"]}]}, pats) == []


def test_chapter_types_no_publishednumber():
    """The chapter reads every published number from the targets table (glue in
    the prose, scorecard.published in code): none of them is typed in a cell."""
    nb = json.loads(CHAPTER.read_text(encoding="utf-8"))
    ids = _chapter_targets()
    assert {"ln00.hard.impact_time", "nl99.discussion.dz", "nl99.k_variation_range",
            "nl99.masses.prose", "nl99.hard.impact_peak", "nl99.sweep.dz_range"} <= set(ids)
    assert typed_numbers(nb, target_patterns(ids)) == []


def test_chapter_prose_types_no_model_parameter():
    """The catalogue's parameters of the LN model and the study's conditions are
    read from the model in the prose, not typed."""
    nb = json.loads(CHAPTER.read_text(encoding="utf-8"))
    vals = {s: ln.ln_model(s).values() for s in ("hard", "soft")}
    h = vals["hard"]
    texts = {f"{k} [kg]": [f"{h[k]:.2f}", f"{h[k]:g}"] for k in ("m1", "m3", "m4")}
    texts["total mass [kg]"] = [f"{sum(h[f'm{i}'] for i in range(1, 5)):.2f}"]
    texts.update({f"{k} [N s/m]": [f"{h[k]:g}"] for k in ("c1", "c2", "c4")})
    texts.update({f"{k} {s}": [f"{vals[s][k]:g}"] for k in ("b", "d") for s in vals})
    printed = {k: [number(t) for t in v if len(t.replace(".", "").lstrip("0")) >= 2]
               for k, v in texts.items()}
    printed["v0 [m/s]"] = [number(f"{ln.V0:g}")]      # one digit, but no other number here reads so
    assert typed_numbers(nb, printed, code=False) == []


def test_constants_are_the_targets():
    assert ln.LN00_PEAK_TIME == pytest.approx(1e-3 * scorecard.published("ln00.hard.impact_time"))
    assert ln.DZ_DISCUSSION == pytest.approx(scorecard.published("nl99.discussion.dz", si=True))
    assert ln.K_VARIATION == scorecard.published("nl99.k_variation_range", si=True)
    upper_rigid, upper_wob, lower_rigid, lower_wob = scorecard.published("nl99.masses.prose")
    assert ln.MASSES_1999 == {"m1": lower_rigid, "m2": lower_wob, "m3": upper_rigid, "m4": upper_wob}
    assert ln.V0 == model("liu-nigg").values()["v1_0"]
    for i, (k, c) in ln.COUPLING_GRID.items():
        assert k[-1] == ln.K_VARIATION[1] and np.all(np.diff(k) == 1e3)
    assert (ln.K4_GRID["k4"][0], ln.K4_GRID["k4"][-1]) == ln.K_VARIATION


# ------------------------------------------------------------------ no computed result typed

@pytest.fixture(scope="module")
def chapter_results() -> dict[str, tuple]:
    """The results the chapter computes and prints in its prose, recomputed
    with the chapter's calls: label -> (value, format, unit)."""
    from scipy import optimize
    from scipy.integrate import trapezoid

    from runimpact.studies.two_three_body import DERRICK_MEASURED

    runs = {c: ln.simulate_ln(c) for c in ln.CONDITIONS}
    res = {c: ln.result_metrics(r) for c, r in runs.items()}
    bw = runs["hard"].body_weight()
    out: dict[str, tuple] = {}
    for c, m in res.items():
        out[f"Fzi {c} [N]"] = (m.fzi, ".0f", None)
    for c in ("hard", "soft"):
        out[f"Fzi {c} [BW]"] = (res[c].fzi / bw, ".2f", "BW")
    t = [1e3 * m.t_fzi for m in res.values()]
    out["t_fzi of the conditions [ms]"] = ((min(t), max(t)), ".0f", None)
    out["t_fzi hard, soft [ms]"] = ((1e3 * res["hard"].t_fzi, 1e3 * res["soft"].t_fzi), ".0f", None)
    drop = [100 * (1 - res[c].fzi / res["hard"].fzi) for c in ("hard1", "hard2")]
    out["coupling drop [%]"] = ((min(drop), max(drop)), ".0f", None)
    out["shoe drop [%]"] = (100 * (1 - res["soft"].fzi / res["hard"].fzi), ".0f", "%")
    out["a_z hard [g]"] = (res["hard"].az_g, ".0f", r"g\b")
    sw = ln.coupling_sweeps()
    rng = {n: (min(s.range(n)[0] for s in sw.values()), max(s.range(n)[1] for s in sw.values()))
           for n in ("fzi_bw", "az_g", "dz_mm")}
    out["sweep Fzi [BW]"] = (rng["fzi_bw"], ".2f", None)
    out["sweep a_z [g]"] = (rng["az_g"], ".1f", None)
    out["sweep d_z [cm]"] = (tuple(v / 10 for v in rng["dz_mm"]), ".0f", None)
    out["sweep d_z [mm]"] = (rng["dz_mm"], ".0f", None)
    out["d_z typical [mm]"] = (1e3 * res["hard"].dz, ".0f", "mm")
    lrd = ln.loading_rate_definitions()
    for c in ("hard", "soft"):
        out[f"max dF/dt 0.1 ms {c} [N/ms]"] = (lrd["max dF/dt, 0.1 ms grid"][c] / 1e3, ".0f", "N/ms")
        out[f"G 20-80 {c} [N/ms]"] = (lrd["20-80 % of the rise"][c] / 1e3, ".0f", "N/ms")
    out["mean rate to peak hard [N/ms]"] = (lrd["mean touchdown to peak"]["hard"] / 1e3, ".0f", "N/ms")
    V = np.linspace(0.2, 2.0, 37)
    for w in ("all", "foot"):
        vs = ln.velocity_sensitivity(V, which=w)
        for c in ("hard", "soft"):
            v = float(np.interp(ln.published_fzi()[c], vs[c].get("fzi"), V))
            out[f"v for the published {c} peak ({w}) [m/s]"] = (v, ".2f", "m/s")
            if f"{v:.2f}".endswith("0"):                     # printed without its last zero
                out[f"v for the published {c} peak ({w}), one decimal [m/s]"] = (v, ".1f", "m/s")
    var = {r["variant"]: r for r in ln.variant_table()}
    pre = var["springs at static equilibrium"]
    for c in ("hard", "soft"):
        out[f"preload Fzi {c} [N]"] = (pre[c].fzi, ".0f", None)
    out["preload t_fzi hard [ms]"] = (1e3 * pre["hard"].t_fzi, ".0f", "ms")
    out["preload hard-soft gap [N]"] = (pre["hard"].fzi - pre["soft"].fzi, ".0f", None)
    searches = ln.run_searches()
    S = {r.label: r for r in searches}
    err1 = [100 * S[k].max_rel_error for k in ("v0 (all masses)", "v0 of the foot only", "A_c",
                                               "1999 masses, v0")]
    out["one-variable fit errors [%]"] = ((min(err1), max(err1)), ".0f", None)
    vac = [r for r in searches if {"v0", "A_c"} <= set(r.free)]
    ac, v0 = [r.x["A_c"] for r in vac], [r.x["v0"] for r in vac]
    a_typ = ln.ln_model("hard").values()["A_c"]
    out["A_c of the searches"] = ((min(ac), max(ac)), ".2f", None)
    out["how much softer"] = ((a_typ / max(ac), a_typ / min(ac)), ".0f", None)
    out["v0 of the searches [m/s]"] = ((min(v0), max(v0)), ".1f", None)
    out["v0 of the searches, two decimals [m/s]"] = ((min(v0), max(v0)), ".2f", None)
    out["flight time [s]"] = ((2 * min(v0) / G, 2 * max(v0) / G), ".2f", None)
    best = S["1999 masses, v0 + A_c"]
    out["best v0 [m/s]"] = (best.x["v0"], ".2f", None)
    out["best A_c"] = (best.x["A_c"], ".2f", None)
    out["best t hard [ms]"] = (1e3 * best.t_fzi["hard"], ".1f", None)
    for c in ("hard", "soft", "hard1"):
        out[f"best G 20-80 {c} [N/ms]"] = (best.gzi_2080[c] / 1e3, ".0f", None)
    out["best Fzi hard2 [N]"] = (best.fzi["hard2"], ".0f", None)
    other = [S[k] for k in ("v0 + shoe stiffness a", "v0 + shoe damping c", "v0 + spring preload")]
    t_o = [1e3 * r.t_fzi["hard"] for r in other]
    out["other pairs' peak times [ms]"] = ((min(t_o), max(t_o)), ".0f", None)
    pub_g = ln.published_gzi()
    gr = [r.gzi_2080[c] / pub_g[c] for r in other for c in ("hard", "soft")]
    out["other pairs' rate ratios"] = ((min(gr), max(gr)), ".0f", None)
    out["Derrick et al.'s impact peaks [BW]"] = (DERRICK_MEASURED["impact"], ".2f", None)
    # the solutions of the exercises
    pub = ln.published_fzi()
    v_pub = optimize.brentq(lambda v: ln.fzi_peak(ln.simulate_ln("hard", v0=v)).value - pub["hard"],
                            0.6, 1.2, xtol=1e-4)
    soft_at_v = ln.fzi_peak(ln.simulate_ln("soft", v0=v_pub)).value
    out["exercise 1: soft at v_pub [N]"] = (soft_at_v, ".0f", None)
    out["exercise 1: below the published [%]"] = (100 * (1 - soft_at_v / pub["soft"]), ".0f", "%")
    p = ln.ln_model("hard").values()
    for dt in (1e-5, 1e-6, 1e-7):
        rate = p["A_c"] * p["c"] * ln.V0 ** (1 + p["d"]) * dt ** (p["d"] - 1) / 1e3
        out[f"exercise 2: rate at {dt:g} s [N/ms]"] = (rate, ".0f", None)
    r = runs["hard"]
    masses = np.array([r.model.values()[f"m{i}"] for i in range(1, 5)])
    out["exercise 3: impulse [N s]"] = (trapezoid(r.grf - r.body_weight(), r.t), ".2f", None)
    out["exercise 3: momentum [N s]"] = (float(masses @ (r.v[0] - r.v[-1])), ".2f", None)
    out["exercise 4: elasticity of Fzi to c2"] = (ln.fzi_elasticities()["c2"], ".2f", None)
    f0 = ln.sweep_ln({"c2": np.array([0.0])}).get("fzi")[0]
    out["exercise 4: Fzi at c2 = 0 [N]"] = (f0, ".0f", None)
    out["exercise 4: above the soft shoe [%]"] = (100 * (f0 / res["soft"].fzi - 1), ".0f", "%")
    return out


def test_computed_patterns_find_typed_results():
    nb = {"cells": [
        {"cell_type": "markdown", "source": ["gives about 910 N and 668 N at 8–12 ms, 27 % apart"]},
        {"cell_type": "markdown", "source": ["gives {glue:text}`ln.fzi.hard` N; 27 items; 8 g"]}]}
    pats = computed_patterns({"hard": (910.4, ".0f", None), "soft": (668.2, ".0f", None),
                              "t": ((8.2, 12.3), ".0f", None), "drop": (26.6, ".0f", "%"),
                              "a_z": (7.96, ".0f", r"g\b"), "x": (0.11, ".2f", None)})
    assert typed_numbers(nb, pats, code=False) == [
        "cell 0: hard ('910')", "cell 0: soft ('668')", "cell 0: t ('8–12')", "cell 0: drop ('27 %')",
        "cell 1: a_z ('8 g')"]


def test_chapter_prose_types_no_computed_result(chapter_results):
    """Every result the chapter computes reaches its prose through glue from the
    cell that computes it: none of them is typed in the Markdown."""
    nb = json.loads(CHAPTER.read_text(encoding="utf-8"))
    assert len(chapter_results) > 50
    assert typed_numbers(nb, computed_patterns(chapter_results), code=False) == []
