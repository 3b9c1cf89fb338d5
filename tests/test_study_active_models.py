"""Tests of runimpact.studies.active_models.

Known answers:
- the published body's harder and softer shoes are Liu & Nigg's hard and soft shoes;
- the fitted body equals the validation chapter's fitted model (its own mapping of
  the stored parameters, runimpact.studies.liu_nigg_validation);
- the claim's test on hand-made tunings (each part can fail);
- the review's Fig 2 rows stay not-yet, saying why.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from runimpact.book import scorecard
from runimpact.catalogue import LN_SHOES
from runimpact.studies import active_models as am
from runimpact.studies import liu_nigg_validation as lnv


@pytest.fixture(scope="module")
def published():
    return am.published_body()


def test_published_shoes_are_liu_nigg_shoes(published):
    s = am.shoes(published)
    assert s["harder"] == LN_SHOES["hard"] and s["softer"] == LN_SHOES["soft"]
    assert published.model().values()["v1_0"] == am.V0


def test_fitted_body_is_the_validation_chapters_model():
    row = lnv.best_stored("main", "halves")
    _, transform = lnv.free_set("main")
    over = {k: float(v) for k, v in row["params"].items()}
    over = {k: float(v) for k, v in transform(over).items()}
    theirs = lnv.ln_runner(lnv.reference_fits()["runner"]["mass"]).with_params(**over).values()
    mine = am.fitted_body().model().values()
    assert mine.keys() == theirs.keys()
    for k in mine:
        assert mine[k] == pytest.approx(theirs[k], rel=1e-12), k
    assert am.shoes(am.fitted_body())["harder"] == {"b": 1.29, "d": 0.76}


def test_fitted_parameters_bad_inputs(tmp_path):
    with pytest.raises(FileNotFoundError):
        am.fitted_parameters(tmp_path / "none.json")
    with pytest.raises(KeyError, match="stored"):
        am.fitted_parameters(key="main/thirds")
    bad = tmp_path / "fits.json"
    bad.write_text('{"runner": {}, "fits": {"main/halves": [{"cost": 1, "params": {}}]}}')
    with pytest.raises(ValueError, match="mass"):
        am.fitted_parameters(bad)
    with pytest.raises(ValueError, match="body"):
        am.body("other")
    with pytest.raises(ValueError, match="n must"):
        am.landscape_grid(1)


def _tuning(p1, p2, lam):
    return SimpleNamespace(after={"p1": p1, "p2": p2, "lam": lam})


def _fake(defined=True):
    ref = {"p1": 800.0, "p2": 1200.0, "lam": 1e-3}
    act = SimpleNamespace(default=ref, defined=lambda c: defined or c == "J_v1")
    return act, ref


def test_claim_test_by_hand():
    act, ref = _fake()
    good = {(ch, "J_f"): _tuning(810.0, 1200.0, 2e-3) for ch in ("harder", "softer")}
    good.update({(ch, "J_v1"): _tuning(900.0, 1300.0, 1e-3) for ch in ("harder", "softer")})
    good.update({(ch, "J_fv"): _tuning(820.0, 1210.0, 1.02e-3) for ch in ("harder", "softer")})
    t = am.claim_test({"a": good}, {"a": act})
    assert t.verdict and t.body_verdicts == {"a": True}
    # each part can fail
    for key, bad in ((("harder", "J_f"), _tuning(900.0, 1200.0, 2e-3)),
                     (("softer", "J_v1"), _tuning(900.0, 1300.0, 1.2e-3)),
                     (("harder", "J_fv"), _tuning(820.0, 1210.0, 1.2e-3))):
        t = am.claim_test({"a": {**good, key: bad}}, {"a": act})
        assert not t.verdict and key[1] in t.note() and "fails" in t.note()
    # a body without impact peak is tested on J_v1 alone, and says so
    act2, _ = _fake(defined=False)
    only = {k: v for k, v in good.items() if k[1] == "J_v1"}
    t = am.claim_test({"a": good, "b": only}, {"a": act, "b": act2})
    assert t.verdict and "untestable: J_f, J_fv" in t.note()
    with pytest.raises(ValueError, match="same bodies"):
        am.claim_test({"a": good}, {"b": act})
    with pytest.raises(ValueError, match="J_v1"):
        am.claim_test({"b": {}}, {"b": act2})


def test_retune_published_body(published):
    tunings = am.retune(published, costs=("J_f",))
    assert set(tunings) == {("harder", "J_f"), ("softer", "J_f")}
    for (change, _), t in tunings.items():
        assert t.shoe == am.shoes(published)[change]
        assert t.fun < t.fun_start and t.search.converged
        # before = the passive body in the new shoe
        assert t.start == {"k2": 6e3, "c2": 650.0}


def test_fig2_rows_stay_not_yet():
    out = am.fig2_peaks()
    for k in ("review.fig2.impact_peak", "review.fig2.active_peak"):
        assert out[k].status == "not-yet" and "Zadpoor" in out[k].note and "nor available" in out[k].note
        assert math.isfinite(out[k].value)
    entries = {e.id: e for e in scorecard.compute(["review.fig2.impact_peak"])}
    assert entries["review.fig2.impact_peak"].status == "not-yet"


def test_explorer_identity_point(published):
    ex = am.TuningExplorer(published, b=(1.47,), d=(0.74,))
    assert len(ex) == 3
    m = ex(1.47, 0.74, "J_f")["metrics"]
    assert m["tuned k2 (kN/m)"] == 6.0 and m["tuned c2 (N s/m)"] == 650.0 and m["cost after"] == 0.0
    assert m["impact peak after (BW)"] == m["default impact peak (BW)"]


def test_study_functions_refuse_bad_inputs(published):
    with pytest.raises(TypeError, match="active must be a runimpact.tuning.ActiveModel"):
        am.shoes("published")
    with pytest.raises(TypeError, match="active must be a runimpact.tuning.ActiveModel"):
        am.retune(None)
    with pytest.raises(ValueError, match="costs must be a sequence of cost names"):
        am.retune(published, costs="J_f")
    with pytest.raises(ValueError, match="costs: 'J' is not one of"):
        am.retune(published, costs=["J"])
    with pytest.raises(ValueError, match="n must be an integer of at least 2"):
        am.landscape_grid(True)
    assert am.landscape_grid(np.int64(3))[0].size == 3
