"""Tests of runimpact.studies.liu_nigg_validation (the LN validation chapter's computations).

Known answers:
- the scaled LN model keeps LN's mass proportions and sums to the runner's mass;
- the transform maps the chapter's free parameters to LN parameters exactly
  (k4 + k5 in LN's 10 : 18 split, one velocity for several bodies);
- the splits partition the steps; "feet" separates the alternating feet;
- features of curves with known answers (a half sine, a ramp);
- the stored reference fits: their parameters re-evaluated give the stored
  errors, and re-running the best main fit with its seed reproduces it (the
  cache is consistent with the code); a reduced re-fit comes close;
- the explorer's grid point at the fitted values is the fitted curve;
- every study is a function of its runner: there is no default runner, a
  runner the chapter never uses (RBDS002, 2.5 m/s, 80 kg) goes through the
  whole study with no code change (masses, ballistic velocity, labels are
  its own), the runner cache tells data directories apart, and the stored
  fits (RBDS008's) refuse another runner.

Tests that need the RBDS files are skipped, with the reason, without them.
"""

from __future__ import annotations

import math
import os
import shutil
import warnings

import numpy as np
import pytest

import runimpact as ri
from runimpact import data, fit
from runimpact.constants import G
from runimpact.studies import liu_nigg_validation as lv


def _have_rbds(*names) -> bool:
    try:
        d = data.data_dir()
    except data.DataNotFoundError:
        return False
    return all((d / n).is_file() for n in ("subjects.csv", *names))


_WHY = (f"RBDS files not found: set {data.ENV_VAR} to the directory of the RBDS data set "
        f"(figshare doi:{data.DATA_DOI}) or place it at ../shared/data/rbds")
needs_rbds = pytest.mark.skipif(not _have_rbds("RBDS008runT35forces.txt"), reason=_WHY)
needs_rbds002 = pytest.mark.skipif(not _have_rbds("RBDS002runT25forces.txt"), reason=_WHY)

#: The chapter's runner (the stored reference fits are its own).
SUBJECT, SPEED = "RBDS008", 3.5


@pytest.fixture(scope="module")
def r008():
    return lv.runner(SUBJECT, SPEED)


@pytest.fixture(scope="module")
def r002():
    return lv.runner("RBDS002", 2.5)


# ---------------------------------------------------------------------------
# model set-up (no data needed)
# ---------------------------------------------------------------------------


def test_ln_runner_scales_the_masses_in_ln_proportions():
    ln = ri.model("liu-nigg", shoe="hard")
    m = lv.ln_runner(80.0, k1=7e3)
    total = sum(ln.params[n] for n in lv.LN_MASS_NAMES)
    assert sum(m.params[n] for n in lv.LN_MASS_NAMES) == pytest.approx(80.0, rel=1e-12)
    for n in lv.LN_MASS_NAMES:
        assert m.params[n] / 80.0 == pytest.approx(ln.params[n] / total, rel=1e-12)
    assert m.params["k1"] == 7e3 and m.params["k2"] == ln.params["k2"]
    assert m.params["b"] == ln.params["b"] == 1.38
    with pytest.raises(ValueError, match="mass"):
        lv.ln_runner(-1.0)
    with pytest.raises(ValueError, match="mass"):
        lv.ln_runner(math.nan)


def test_there_is_no_default_runner():
    # every study takes its runner explicitly; a missing or wrong one says so
    for call in (lambda: lv.ln_runner(None), lambda: lv.ln_runner("RBDS008"),
                 lambda: lv.published_model(True)):
        with pytest.raises(TypeError, match="no default runner"):
            call()
    with pytest.raises(TypeError, match="runner must be a Runner"):
        lv.validate("main", "halves")
    with pytest.raises(TypeError, match="runner must be a Runner"):
        lv.stance_features([0, 1])
    with pytest.raises(TypeError, match="runner must be a Runner"):
        lv.evaluate("main", "halves", {}, {})
    for f in (lv.validate, lv.evaluate, lv.reference, lv.stance_features, lv.published_errors,
              lv.runner, lv.ln_runner, lv.published_model):
        with pytest.raises(TypeError):
            f()                                       # no default runner at all
    # the ballistic set needs the runner whose flight fixes v_up
    with pytest.raises(ValueError, match="ballistic.*give the runner"):
        lv.free_set("ballistic")
    free, tf = lv.free_set("main")
    assert "v3_0" not in tf({"v_low": np.array([1.0])})
    with pytest.raises(ValueError, match="integer >= 2"):
        lv.split_indices("halves", None)


def test_transform_maps_free_parameters_to_ln_parameters():
    vals = {"v_low": np.array([0.3, 0.4]), "v_up": np.array([0.8, 0.9]), "k45": np.array([28e3, 56e3]),
            "a": np.array([1e5, 2e5])}
    out = lv.transform(vals)
    np.testing.assert_array_equal(out["v1_0"], vals["v_low"])
    np.testing.assert_array_equal(out["v2_0"], vals["v_low"])
    np.testing.assert_array_equal(out["v3_0"], vals["v_up"])
    np.testing.assert_array_equal(out["v4_0"], vals["v_up"])
    np.testing.assert_allclose(out["k4"] + out["k5"], vals["k45"], rtol=1e-15)
    np.testing.assert_allclose(out["k4"], [10e3, 20e3], rtol=1e-12)          # LN: 10 and 18 kN/m
    np.testing.assert_array_equal(out["a"], vals["a"])
    one = lv.transform({"v0": np.array([0.7])})
    assert all(one[f"v{i}_0"][0] == 0.7 for i in range(1, 5))
    fixed = lv.transform({"v_low": np.array([1.0])}, v_up=0.62)
    assert fixed["v3_0"] == fixed["v4_0"] == 0.62
    # the published values of LN are reproduced by its own k4 + k5
    ln = ri.model("liu-nigg")
    t2 = lv.transform({"k45": np.array([ln.params["k4"] + ln.params["k5"]])})
    assert t2["k4"][0] == pytest.approx(ln.params["k4"]) and t2["k5"][0] == pytest.approx(ln.params["k5"])


def test_splits_partition_the_steps():
    for split in lv.SPLITS:
        train, test = lv.split_indices(split, 81)
        assert np.intersect1d(train, test).size == 0
        assert sorted(np.concatenate([train, test]).tolist()) == list(range(81))
    train, test = lv.split_indices("halves", 81)
    assert train.max() < test.min() and train.size == 40
    train, test = lv.split_indices("feet", 81)
    assert np.all(train % 2 == 0) and np.all(test % 2 == 1)
    with pytest.raises(ValueError, match="split must be one of"):
        lv.split_indices("random", 81)


def test_features_of_known_curves():
    # half sine of amplitude A over T: no impact transient, active peak A at T/2,
    # contact time above a threshold F0: T (1 - 2 asin(F0/A)/pi)
    A, T, bw = 1500.0, 0.25, 700.0
    t = np.linspace(0.0, T, 2501)
    f = A * np.sin(np.pi * t / T)
    ft = lv.features(t, f, bw, levels=(300.0, 900.0), t_ref=T / 6)
    assert ft["transient_kind"] == "none" and math.isnan(ft["transient"])
    assert ft["active"] == pytest.approx(A / bw) and ft["t_active"] == pytest.approx(1e3 * T / 2)
    expected_tc = T * (1 - 2 * math.asin(50.0 / A) / math.pi)
    assert ft["contact_time"] == pytest.approx(1e3 * expected_tc, rel=1e-4)
    assert ft["f_ref"] == pytest.approx(A * 0.5 / bw, rel=1e-5)
    # levels 300 and 900 N crossed at T/pi asin(0.2) and asin(0.6): both within 60 ms
    t20, t60 = (T / math.pi * math.asin(x) for x in (0.2, 0.6))
    assert ft["loading_rate"] == pytest.approx(600.0 / (t60 - t20) / bw, rel=1e-4)
    # 1200 N is crossed at 74 ms, after the impact window: no loading rate
    late = lv.features(t, f, bw, levels=(300.0, 1200.0))
    assert math.isnan(late["loading_rate"])
    # a curve still above the threshold at its end has no contact time
    assert math.isnan(lv.features(t[:1500], f[:1500], bw)["contact_time"])


def test_takeoff_state_at_touchdown_is_the_landing():
    m = lv.ln_runner(69.0, v1_0=0.3, v2_0=0.3, v3_0=0.9, v4_0=0.9)
    st = lv.takeoff_state(m, 1e-3)
    vals = m.values()
    masses = np.array([vals[n] for n in lv.LN_MASS_NAMES])
    v_com0 = float(masses @ np.array([0.3, 0.3, 0.9, 0.9]) / masses.sum())
    # within 1 ms gravity and the small contact force change it by less than 1 cm/s
    assert st["v_com"] == pytest.approx(v_com0, abs=0.01)
    assert not st["took_off"]


# ---------------------------------------------------------------------------
# with the data
# ---------------------------------------------------------------------------


@needs_rbds
def test_runner_and_processed_model_curves(r008):
    r = r008
    assert r.subject == "RBDS008" and r.mass == 69.0 and len(r.steps) > 60
    assert r.v_ballistic == pytest.approx(G * r.flight_time / 2)
    assert 0.23 < r.contact_time < 0.26
    assert r.path == data.data_dir()
    assert lv.runner(8, 3.5) is r                      # same data: the cached runner
    t, f = lv.model_curve(lv.published_model(r), 0.3)
    assert t[0] == pytest.approx(0.0, abs=1e-12) and f[0] == pytest.approx(lv.THRESHOLD, rel=1e-6)
    # the filter lowers the published model's sharp impact peak
    t_raw, f_raw = lv.model_curve(lv.published_model(r), 0.3, processed=False)
    assert f[t < 0.03].max() < 0.97 * f_raw[t_raw < 0.03].max()
    err = lv.published_errors(r, range(len(r.steps)))
    assert 0.7 < err.mean() < 1.1


@needs_rbds
def test_stored_parameters_reproduce_the_stored_errors(r008):
    stored = lv.reference_fits(runner=r008)
    assert stored["runner"] == lv.runner_identity(r008)       # the file says whose fits they are
    assert stored["runner"]["subject"] == "RBDS008" and stored["runner"]["speed"] == 3.5
    assert stored["settings"] == {k: v for k, v in lv.FIT_SETTINGS.items() if k != "seed"}
    assert set(stored["fits"]) == {f"{a}/{b}" for a in lv.FREE_SETS for b in lv.SPLITS}
    for key in stored["fits"]:                 # every stored fit still simulates and gives its errors
        free, split = key.split("/")
        row = lv.best_stored(free, split, runner=r008)
        v = lv.evaluate(r008, free, split, row["params"], seed=row["seed"])
        assert v.cost == pytest.approx(row["cost"], rel=1e-6), key
        s = v.summary()
        for name in ("train", "test", "baseline", "published"):
            np.testing.assert_allclose(s[name], row[f"{name}_rmse_bw"], rtol=1e-6, err_msg=key)
        assert v.at_bound == row["at_bound"], key
        assert row["success"], key
        if free in ("main", "ballistic"):
            assert row["n_failed"] == 0, key


@needs_rbds
def test_rerunning_the_best_main_fit_reproduces_the_stored_one(r008):
    row = lv.best_stored("main", "halves", runner=r008)
    with pytest.warns(fit.FitBoundWarning, match=r"\bc = .* at its lower bound 0"):
        v = lv.validate(r008, "main", "halves", seed=row["seed"])
    assert v.fit.success and v.fit.n_failed == 0
    assert v.at_bound == row["at_bound"] == v.fit.at_bound
    assert v.cost == pytest.approx(row["cost"], rel=1e-3)
    for k, (lo, hi) in lv.FREE_SETS["main"][1].items():
        assert abs(v.params[k] - row["params"][k]) <= 1e-3 * (hi - lo), k
    # the chapter's claims on this fit
    s = v.summary()
    assert s["test"][0] < 0.15 and s["test"][0] < 1.25 * s["baseline"][0]
    assert s["test"][0] < 0.2 * s["published"][0]
    # the fitted curve is what cross-validation compared with the steps
    r = r008
    i = int(v.test[0])
    assert v.test_rmse_bw[0] == pytest.approx(
        fit.curve_rmse(r.steps[i].t, r.steps[i].f, *v.curve) / r.body_weight, rel=1e-12)


@needs_rbds
def test_a_reduced_refit_comes_close_to_the_stored_fit(r008):
    row = lv.best_stored("main", "feet", runner=r008)
    with pytest.warns(fit.FitBoundWarning):
        v = lv.validate(r008, "main", "feet", popsize=6, maxiter=60, seed=0)
    assert v.fit.n_failed == 0
    assert v.cost < 1.3 * row["cost"]
    assert v.summary()["test"][0] < 0.2


@needs_rbds
def test_explorer_at_the_fitted_values_is_the_fitted_model(r008):
    v = lv.reference(r008, "main", "halves")
    ex = lv.ValidationExplorer(r008, v, {"k45": (0.5, 1.0), "v_low": (1.0, 2.0), "a": (1.0,)})
    assert len(ex) == 4
    out = ex(k45=1.0, v_low=1.0, a=1.0)
    assert set(out["curves"]) == {"measured mean (RBDS008)", "LN model"}
    t, f = lv.model_curve(v.model, 0.3)
    g = np.interp(out["x"] / 1e3, t, f, right=0.0) / r008.body_weight
    keep = out["x"] < 240.0
    # the explorer's 1 ms grid against the 0.5 ms grid of model_curve
    np.testing.assert_allclose(out["curves"]["LN model"][keep], g[keep], atol=0.02)
    softer = ex(k45=0.5, v_low=1.0, a=1.0)
    assert softer["metrics"]["active peak (BW)"] < out["metrics"]["active peak (BW)"]
    with pytest.raises(ValueError, match="unknown explorer control"):
        lv.ValidationExplorer(r008, v, {"k9": (1.0,)})
    # only a main-set fit (a ballistic one has no v_up: the model would land at LN's 0.6 m/s)
    ball = lv.reference(r008, "ballistic", "halves")
    with pytest.raises(ValueError, match=r"'main' free set.*v_up"):
        lv.ValidationExplorer(r008, ball, {"a": (1.0,)})



# ---------------------------------------------------------------------------
# any runner: RBDS002 (2.5 m/s, 80 kg, midfoot), which the chapter never uses
# ---------------------------------------------------------------------------


@needs_rbds002
def test_a_new_runner_goes_through_the_whole_study(r002):
    r = r002
    assert r.subject == "RBDS002" and r.speed == 2.5 and r.mass == 80.0 and len(r.steps) > 60
    # the model's masses are the runner's, not 69 kg
    for mdl in (lv.ln_runner(r), lv.published_model(r)):
        assert sum(mdl.params[n] for n in lv.LN_MASS_NAMES) == pytest.approx(80.0, rel=1e-12)
    # a reduced main fit (CI budget): works end to end with no code change
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        v = lv.validate(r, "main", "halves", popsize=4, maxiter=10, seed=0)
    assert v.runner is r and len(v.train) + len(v.test) == len(r.steps)
    assert sum(v.model.params[n] for n in lv.LN_MASS_NAMES) == pytest.approx(80.0, rel=1e-12)
    assert v.fit.body_weight == pytest.approx(80.0 * G)
    # parameters at a bound are warned about, by name, and said in the summary
    bound_warnings = [w for w in caught if issubclass(w.category, fit.FitBoundWarning)]
    assert v.at_bound and len(bound_warnings) == 1
    for k in v.at_bound:
        assert k in str(bound_warnings[0].message) and k in v.fit.summary()
    assert "at a bound" in v.fit.summary()
    s = v.summary()
    assert all(np.isfinite(x) for pair in s.values() for x in pair)
    # the fitted model does what it did for RBDS008: near the data's own baseline,
    # far better than the published LN (reduced fit: measured 0.070, 0.061, 0.62 BW)
    assert s["test"][0] < 1.5 * s["baseline"][0] and s["test"][0] < 0.25 * s["published"][0]
    # evaluate() of the fitted parameters on this runner gives the fit's own errors
    e = lv.evaluate(r, "main", "halves", v.params)
    assert e.cost == pytest.approx(v.cost, rel=1e-6)
    np.testing.assert_allclose(e.test_rmse_bw, v.test_rmse_bw, rtol=1e-6)
    # measured features, the training mean and the explorer are the runner's
    feats = lv.stance_features(r, v.test[:5])
    assert feats["active"].shape == (5,) and np.all(feats["active"] > 1.5)
    tm, fm = v.training_mean()
    assert tm[-1] == pytest.approx(max(r.steps[i].contact_time for i in v.train), abs=1 / 300)
    ex = lv.ValidationExplorer(r, v, {"a": (1.0,)})
    out = ex(a=1.0)
    assert set(out["curves"]) == {"measured mean (RBDS002)", "LN model"}
    tmean, fmean, _ = r.mean_curve()
    np.testing.assert_allclose(out["curves"]["measured mean (RBDS002)"],
                               np.interp(out["x"] / 1e3, tmean, fmean, right=0.0) / r.body_weight)


@needs_rbds
@needs_rbds002
def test_the_ballistic_set_uses_the_runners_own_flight(r002, r008):
    assert abs(r002.v_ballistic - r008.v_ballistic) > 0.01       # 0.58 vs 0.62 m/s
    for r in (r002, r008):
        _, tf = lv.free_set("ballistic", r)
        out = tf({"v_low": np.array([1.0])})
        assert out["v3_0"] == out["v4_0"] == r.v_ballistic
    params = lv.best_stored("ballistic", "halves")["params"]
    v = lv.evaluate(r002, "ballistic", "halves", params)
    assert v.model.params["v3_0"] == v.model.params["v4_0"] == r002.v_ballistic
    assert sum(v.model.params[n] for n in lv.LN_MASS_NAMES) == pytest.approx(r002.mass)


@needs_rbds
@needs_rbds002
def test_the_stored_fits_refuse_another_runner(r002, r008):
    with pytest.raises(ValueError, match=r"belong to RBDS008 at 3.5 m/s .*not to the runner given, "
                                         r"RBDS002 at 2.5 m/s"):
        lv.reference(r002, "main", "halves")
    with pytest.raises(ValueError, match="belong to RBDS008"):
        lv.best_stored("main", "halves", runner=r002)
    lv.check_stored_runner(r008, lv.reference_fits())             # the chapter's own: accepted


def test_stored_fits_without_a_runner_record_are_refused(tmp_path):
    p = tmp_path / "fits.json"
    p.write_text('{"settings": {}, "fits": {}}', encoding="utf-8")
    fake = lv.Runner(subject="RBDS999", speed=2.5, mass=70.0, body_weight=70.0 * G, steps=[],
                     flight_time=0.1, v_ballistic=G * 0.05)
    with pytest.raises(ValueError, match="do not record the runner"):
        lv.reference_fits(p, runner=fake)


def _copy_rbds002(dst, mass):
    """A data directory holding RBDS002's forces and a subjects.csv giving it ``mass`` [kg]."""
    dst.mkdir()
    src = data.data_dir()
    shutil.copyfile(src / "RBDS002runT25forces.txt", dst / "RBDS002runT25forces.txt")
    rows = (src / "subjects.csv").read_text(encoding="utf-8").splitlines()
    out = [rows[0]] + [",".join([*row.split(",")[:3], f"{mass:.1f}", *row.split(",")[4:]])
                       if row.startswith("RBDS002") else row for row in rows[1:]]
    (dst / "subjects.csv").write_text("\n".join(out) + "\n", encoding="utf-8")
    return dst


@needs_rbds002
def test_runner_cache_tells_data_directories_apart(tmp_path, r002, monkeypatch):
    a = _copy_rbds002(tmp_path / "a", 90.0)
    ra = lv.runner("RBDS002", 2.5, path=a)
    assert ra is not r002 and ra.path == a.resolve()
    assert ra.mass == 90.0 and r002.mass == 80.0                      # each folder's own metadata
    assert sum(lv.ln_runner(ra).params[n] for n in lv.LN_MASS_NAMES) == pytest.approx(90.0)
    # the same folder, spelled otherwise, is the same runner; the default folder is the other
    monkeypatch.chdir(tmp_path)
    assert lv.runner(2, 2.5, path="a") is ra
    assert lv.runner(2, 2.5) is r002
    assert lv.runner(2, 2.5, path=data.data_dir()) is r002
    # a changed file in the same folder is read again
    b = _copy_rbds002(tmp_path / "b", 75.0)
    rb = lv.runner(2, 2.5, path=b)
    _copy_rbds002(tmp_path / "b2", 85.0)
    shutil.copyfile(tmp_path / "b2" / "subjects.csv", b / "subjects.csv")
    st = os.stat(b / "subjects.csv")
    os.utime(b / "subjects.csv", ns=(st.st_atime_ns, st.st_mtime_ns + 10**9))
    rb2 = lv.runner(2, 2.5, path=b)
    assert rb.mass == 75.0 and rb2.mass == 85.0
    # a folder without the trial says which file and where
    with pytest.raises(data.DataNotFoundError, match="RBDS008runT35forces.txt"):
        lv.runner(8, 3.5, path=a)
