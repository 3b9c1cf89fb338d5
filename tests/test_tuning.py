"""Tests of runimpact.tuning against answers known independently.

Known answers:
- Lambda of a sinusoid of amplitude A on a quadratic trend is A (to the
  documented bias of the trend fit), and 0 for the trend alone;
- the compass search on quadratics and on a function with its minimum on a
  bound (exact minimisers known), its stopping rules and its bad inputs;
- the costs of hand-made features (eqs 11-13 by hand);
- the active Liu-Nigg body: identity (the default shoe returns the default
  couplings with J = 0), a planted optimum recovered, the search against a
  dense grid, J_v1's minimisers on the level curve.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import runimpact as ri
from runimpact import tuning as tu
from runimpact.fit import FitBoundWarning


# ---------------------------------------------------------------------------
# Lambda
# ---------------------------------------------------------------------------

def test_lambda_of_a_known_amplitude():
    t = np.arange(0.0, 0.1 + 1e-12, 1e-5)
    trend = 0.02 + 0.3 * t - 2.0 * t ** 2                   # m: the slow stance motion
    amp = 1.5e-3                                            # m
    # the documented bias of the trend fit: about +4 % with 20 periods, +2 % with 40; 0.5 % with 200
    for periods, bias in ((20, 0.05), (40, 0.025), (200, 0.005)):
        x = trend + amp * np.sin(2 * np.pi * periods / 0.1 * t + 0.3)
        lam = tu.soft_tissue_amplitude(t, x)
        assert lam == pytest.approx(amp, rel=bias)
    assert tu.soft_tissue_amplitude(t, trend) == pytest.approx(0.0, abs=1e-12)
    # only the window counts: a large swing after it is ignored
    t2 = np.arange(0.0, 0.3, 1e-4)
    x2 = 1e-3 * np.sin(2 * np.pi * 400 * t2) + np.where(t2 > 0.15, 0.05, 0.0)
    assert tu.soft_tissue_amplitude(t2, x2) == pytest.approx(1e-3, rel=0.025)   # 40 periods


def test_lambda_bad_inputs():
    t = np.linspace(0, 0.05, 51)
    with pytest.raises(ValueError, match="window"):
        tu.soft_tissue_amplitude(t, np.sin(t))              # shorter than the 0.1 s window
    with pytest.raises(ValueError, match="window"):
        tu.soft_tissue_amplitude(t, np.sin(t), window=-1.0)
    with pytest.raises(ValueError, match="x"):
        tu.soft_tissue_amplitude(t, np.sin(t)[:10], window=0.01)


# ---------------------------------------------------------------------------
# the search
# ---------------------------------------------------------------------------

def _batch(f):
    return lambda X: np.array([f(x) for x in X])


def test_compass_search_finds_a_quadratic_minimum():
    xs = np.array([0.7, -1.3])
    res = tu.compass_search(_batch(lambda x: (x[0] - xs[0]) ** 2 + 3 * (x[1] - xs[1]) ** 2 + 1.0),
                            [0.0, 0.0], [-5, -5], [5, 5], step=0.5, min_step=1e-6)
    assert res.converged and res.reason == "min_step" and res.step < 1e-6
    np.testing.assert_allclose(res.x, xs, atol=1e-5)
    assert res.fun == pytest.approx(1.0, abs=1e-9) and not res.at_bound
    # the path descends, and every evaluation is recorded
    assert np.all(np.diff(res.path_fun) < 0) and len(res.values) == res.nfev
    np.testing.assert_array_equal(res.path[0], [0.0, 0.0])


def test_compass_search_reports_a_bound():
    res = tu.compass_search(_batch(lambda x: (x[0] - 3.0) ** 2 + x[1] ** 2), [0.0, 0.5],
                            [-1, -1], [1, 1], names=["a", "b"])
    assert res.x[0] == 1.0 and res.at_bound == {0: "upper"}
    assert abs(res.x[1]) < 1e-3
    assert "a at its upper bound 1" in res.message


def test_compass_search_stops_at_target_and_at_the_budget():
    f = _batch(lambda x: abs(x[0]) + abs(x[1]))
    res = tu.compass_search(f, [0.0, 0.0], [-1, -1], [1, 1], target=0.0)
    assert res.reason == "target" and res.nfev == 1 and res.fun == 0.0
    with pytest.warns(RuntimeWarning, match="NOT converged"):
        res = tu.compass_search(f, [0.9, 0.9], [-1, -1], [1, 1], step=0.01, max_evaluations=9)
    assert not res.converged and res.reason == "max_evaluations" and res.nfev <= 9


def test_coordinate_pattern_stalls_on_a_diagonal_kink_and_the_rose_does_not():
    # f has a kink along the diagonal valley x0 = x1 and its minimum at (1, 1)
    f = _batch(lambda x: abs(x[0] - x[1]) + 0.01 * (x[0] + x[1] - 2.0) ** 2)
    stalled = tu.compass_search(f, [0.0, 0.0], [-3, -3], [3, 3], pattern="compass")
    assert stalled.converged and np.allclose(stalled.x, [0.0, 0.0])     # stops on the valley floor
    rose = tu.compass_search(f, [0.0, 0.0], [-3, -3], [3, 3], pattern="rose", min_step=1e-6)
    np.testing.assert_allclose(rose.x, [1.0, 1.0], atol=1e-5)
    with pytest.raises(ValueError, match="pattern"):
        tu.compass_search(f, [0.0, 0.0], [-3, -3], [3, 3], pattern="star")


def test_compass_search_never_accepts_failed_points():
    # the left half fails (NaN); the minimum of the rest is at x = 0
    f = _batch(lambda x: math.nan if x[0] < 0 else (x[0] + 1.0) ** 2)
    res = tu.compass_search(f, [0.5], [-1], [1])
    assert res.x[0] == 0.0 and res.n_failed > 0 and res.at_bound == {}


@pytest.mark.parametrize("kwargs, match", [
    (dict(x0=[2.0]), "x0"), (dict(lower=[1.0]), "lower"), (dict(upper=[np.nan]), "upper"),
    (dict(step=0.0), "step"), (dict(min_step=1.0, step=0.5), "min_step"),
    (dict(max_evaluations=0), "max_evaluations"), (dict(max_evaluations=True), "max_evaluations"),
    (dict(x0="a"), "x0"), (dict(x0=[0.0, 0.0]), "lower"), (dict(names=["a", "b"]), "names"),
])
def test_compass_search_bad_inputs(kwargs, match):
    args = dict(fun=_batch(lambda x: x[0] ** 2), x0=[0.5], lower=[-1.0], upper=[1.0])
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        tu.compass_search(args.pop("fun"), args.pop("x0"), args.pop("lower"), args.pop("upper"), **args)


def test_compass_search_bad_objectives():
    with pytest.raises(TypeError, match="fun"):
        tu.compass_search(None, [0.0], [-1], [1])
    with pytest.raises(ValueError, match="fun\\(x0\\)"):
        tu.compass_search(_batch(lambda x: math.inf), [0.0], [-1], [1])
    with pytest.raises(ValueError, match="values for"):
        tu.compass_search(lambda X: np.zeros(len(X) + 1), [0.0], [-1], [1])


# ---------------------------------------------------------------------------
# the costs
# ---------------------------------------------------------------------------

def test_costs_by_hand():
    f = tu.Features(p1=np.array([800.0, np.nan]), t1=np.array([0.01, np.nan]),
                    p2=np.array([1100.0, 1200.0]), t2=np.array([0.17, 0.17]),
                    lam=np.array([1.5e-3, 1.0e-3]), reason=["", "no impact peak"])
    ref = {"p1": 700.0, "p2": 1200.0, "lam": 1.2e-3}
    np.testing.assert_allclose(tu.cost("J_f", f, ref), [100 + 100, np.inf])
    np.testing.assert_allclose(tu.cost("J_v1", f, ref), [0.3e-3, 0.2e-3])
    np.testing.assert_allclose(tu.cost("J_fv", f, ref)[0], 100 / 700 + 100 / 1200 + 0.3 / 1.2)
    assert tu.cost("J_fv", f, ref)[1] == np.inf
    with pytest.raises(ValueError, match="cost"):
        tu.cost("J_v2", f, ref)
    with pytest.raises(ValueError, match="p1"):
        tu.cost("J_f", f, {"p1": math.nan, "p2": 1.0, "lam": 1.0})
    with pytest.raises(ValueError, match="lam"):
        tu.cost("J_v1", f, {"p1": 1.0, "p2": 1.0})
    # J_v1 needs no impact peak
    assert np.isfinite(tu.cost("J_v1", f, {"p1": math.nan, "p2": 1.0, "lam": 1.0})).all()
    assert tu.defined("J_v1", {"lam": 1.0}) and not tu.defined("J_f", {"p1": math.nan, "p2": 1.0})


# ---------------------------------------------------------------------------
# the active Liu-Nigg body
# ---------------------------------------------------------------------------

DEFAULT = {"b": 1.47, "d": 0.74}
HARD = {"b": 1.38, "d": 0.75}


@pytest.fixture(scope="module")
def active():
    return tu.ActiveModel(ri.model("liu-nigg", **DEFAULT), coarse=7)


def test_features_match_a_single_simulation(active):
    from runimpact import metrics
    r = ri.simulate(active.model(HARD), tu.T_END, dt=tu.DT)
    p1 = metrics.impact_peak(r.t, r.grf, rule="simulated")
    lam = metrics.vibration_amplitude(r.t, r.displacement("m2") - r.displacement("m1"), before=0.1)
    f = active.evaluate(HARD, [[6e3, 650.0]]).row(0)
    assert f["p1"] == pytest.approx(p1.value, rel=1e-9) and f["t1"] == pytest.approx(p1.time)
    assert f["p2"] == pytest.approx(metrics.active_peak(r.t, r.grf, impact=p1).value, rel=1e-9)
    assert f["lam"] == pytest.approx(lam, rel=1e-7)


@pytest.mark.parametrize("cost", tu.COSTS)
def test_identity_at_the_default_shoe(active, cost):
    t = active.tune(DEFAULT, cost)
    assert t.optimum == {"k2": 6e3, "c2": 650.0}
    assert t.fun == 0.0 and t.fun_start == 0.0 and t.search.converged
    # without the early stop at J = 0 the search only contracts around the default
    t2 = active.tune(DEFAULT, cost, target=None)
    assert t2.optimum == pytest.approx({"k2": 6e3, "c2": 650.0}, rel=1e-12) and t2.fun == 0.0
    assert len(t2.search.path) == 1 and t2.search.reason == "min_step"


@pytest.mark.parametrize("cost", ["J_f", "J_fv"])
def test_planted_optimum_is_recovered(cost):
    # the body whose 'default' is the hard shoe with planted couplings: from the published
    # couplings in the hard shoe the search must find the planted ones
    planted = {"k2": 12e3, "c2": 300.0}
    act = tu.ActiveModel(ri.model("liu-nigg", **HARD, **planted), coarse=7)
    t = act.tune(HARD, cost, start={"k2": 6e3, "c2": 650.0})
    assert t.fun_start > 0 and t.search.converged
    assert t.optimum["k2"] == pytest.approx(planted["k2"], rel=0.02)
    assert t.optimum["c2"] == pytest.approx(planted["c2"], rel=0.02)
    assert t.fun < 1e-3 * t.fun_start


@pytest.mark.filterwarnings("ignore::runimpact.fit.FitBoundWarning")   # J_f's c2 ends on its bound
def test_search_agrees_with_the_dense_grid(active):
    k2, c2 = np.geomspace(1e3, 1e5, 25), np.geomspace(50.0, 5e3, 25)
    land = active.landscape(HARD, k2, c2)
    assert set(land.costs) == set(tu.COSTS) and land.costs["J_f"].shape == (25, 25)
    for cost in ("J_f", "J_fv"):
        best, j_grid = land.minimum(cost)
        t = active.tune(HARD, cost)
        # no grid point beats the search, and the search lies within one grid cell of the grid's best
        assert t.fun <= j_grid * (1 + 1e-9)
        cell = math.log(k2[1] / k2[0])
        assert abs(math.log(t.optimum["k2"] / best["k2"])) <= 1.5 * cell
        assert abs(math.log(t.optimum["c2"] / best["c2"])) <= 1.5 * cell
    # the grid's landscape agrees with a direct evaluation at one of its points
    j = active.costs("J_fv", HARD, [[k2[3], c2[7]]])[0]
    assert land.costs["J_fv"][3, 7] == pytest.approx(j, rel=1e-12)


def test_jv1_minimisers_lie_on_the_level_curve(active):
    k2 = np.array([6e3, 12e3, 24e3])
    c2 = active.level_curve(HARD, k2)
    ok = np.isfinite(c2)
    assert ok.sum() >= 2
    lam = active.evaluate(HARD, np.column_stack([k2[ok], c2[ok]])).lam
    np.testing.assert_allclose(lam, active.default["lam"], rtol=1e-3)
    # and the search's J_v1 optimum has Lambda at its default
    t = active.tune(HARD, "J_v1")
    assert t.after["lam"] == pytest.approx(active.default["lam"], rel=1e-3)


def test_bound_is_reported():
    act = tu.ActiveModel(ri.model("liu-nigg", **DEFAULT), {"k2": (5e3, 7e3), "c2": (600.0, 700.0)})
    with pytest.warns(FitBoundWarning, match="bound"):
        t = act.tune(HARD, "J_v1")
    assert t.at_bound and set(t.at_bound) <= {"k2", "c2"}
    for k, side in t.at_bound.items():
        assert t.optimum[k] == act.bounds[k][0 if side == "lower" else 1]


def test_active_model_bad_inputs(active):
    m = ri.model("liu-nigg")
    with pytest.raises(TypeError, match="base"):
        tu.ActiveModel("liu-nigg")
    with pytest.raises(ValueError, match="no parameter 'k9'"):
        tu.ActiveModel(m, {"k9": (1.0, 2.0), "c2": (1.0, 1e4)})
    with pytest.raises(ValueError, match="bounds\\['k2'\\]"):
        tu.ActiveModel(m, {"k2": (-1.0, 2.0), "c2": (1.0, 1e4)})
    with pytest.raises(ValueError, match="do not contain the default k2"):
        tu.ActiveModel(m, {"k2": (1.0, 2.0), "c2": (1.0, 1e4)})
    with pytest.raises(ValueError, match="two controlled"):
        tu.ActiveModel(m, {"k2": (1.0, 1e5)})
    with pytest.raises(ValueError, match="shoe"):
        tu.ActiveModel(m, shoe=("bb",))
    with pytest.raises(ValueError, match="unknown shoe parameter"):
        active.tune({"k1": 1.0}, "J_f")
    with pytest.raises(ValueError, match="b"):
        active.tune({"b": -1.0}, "J_f")
    with pytest.raises(ValueError, match="cost"):
        active.tune(HARD, "J_g")
    with pytest.raises(ValueError, match="start"):
        active.tune(HARD, "J_f", start={"k2": 1e7})
    with pytest.raises(ValueError, match="controls"):
        active.evaluate(HARD, [1.0, 2.0])
    with pytest.raises(ValueError, match="wobbling"):
        tu.features(m, {"k2": [6e3]}, wobbling="m9")


def test_undefined_force_costs_are_refused():
    # the model fitted to a runner with no impact peak (validation chapter's v_low = 0.1 m/s)
    m = ri.model("liu-nigg", v0=0.1)
    act = tu.ActiveModel(m.with_params(v3_0=0.9, v4_0=0.9, a=7.7e4, c=0.0, k1=3.8e4, k3=7.7e4,
                                       k4=5.2e4, k5=9.4e4, c4=1760.0))
    if act.defined("J_f"):
        pytest.skip("this body has an impact peak")
    with pytest.raises(ValueError, match="J_f is undefined"):
        act.tune(HARD, "J_f")
    t = act.tune({"b": 1.29, "d": 0.76}, "J_v1")
    assert t.after["lam"] == pytest.approx(act.default["lam"], rel=1e-3)


# ---------------------------------------------------------------------------
# bad inputs found by a hostile reading: each refused, naming the parameter
# ---------------------------------------------------------------------------

def _quadratic(X):
    return np.sum((np.asarray(X) - 0.3) ** 2, axis=1)


@pytest.mark.parametrize("kwargs, match", [
    ({"target": float("nan")}, "target must be a number"),
    ({"target": True}, "target must be a number"),
    ({"target": "0"}, "target must be a number"),
    ({"names": "ab"}, "names must be a sequence"),
    ({"x0": [True, False]}, "x0 must be an array of numbers, not of booleans"),
])
def test_compass_search_refuses_disguised_inputs(kwargs, match):
    args = {"x0": [0.5, 0.5], **kwargs}
    x0 = args.pop("x0")
    with pytest.raises(ValueError, match=match):
        tu.compass_search(_quadratic, x0, [0.0, 0.0], [1.0, 1.0], **args)


def test_compass_search_refuses_an_objective_returning_text():
    with pytest.raises(ValueError, match="fun must return numbers"):
        tu.compass_search(lambda X: ["a"] * len(X), [0.5, 0.5], [0.0, 0.0], [1.0, 1.0])


def test_cost_refuses_bad_features_and_references():
    f = tu.Features(*[np.ones(1)] * 5, reason=[""])
    with pytest.raises(TypeError, match="feats must be a Features"):
        tu.cost("J_f", None, {"p1": 1.0, "p2": 1.0})
    with pytest.raises(ValueError, match="reference p1 must be a number"):
        tu.cost("J_f", f, {"p1": "a", "p2": 1.0})
    with pytest.raises(ValueError, match="reference lam must be a number"):
        tu.defined("J_v1", {"lam": True})
    assert not tu.defined("J_f", {"p1": float("nan"), "p2": 1.0})


def test_active_model_refuses_bad_settings_at_construction(active):
    base = active.base
    for kwargs, match in [({"step": 0.0}, "step must be positive"),
                          ({"step": float("nan")}, "step must be positive"),
                          ({"min_step": 1.0}, "min_step .* must not exceed step"),
                          ({"max_evaluations": -1}, "max_evaluations must be a positive integer"),
                          ({"shoe": "bd"}, "shoe must be a sequence of parameter names"),
                          ({"bounds": {"k2": (True, 1e5), "c2": (50.0, 5e3)}}, r"bounds\['k2'\] must be a pair")]:
        with pytest.raises(ValueError, match=match):
            tu.ActiveModel(base, **kwargs)


def test_tune_and_level_curve_refuse_bad_values(active):
    with pytest.raises(ValueError, match="start: k2 must be a finite number"):
        active.tune({"b": 1.4}, "J_v1", start={"k2": float("nan")})
    with pytest.raises(ValueError, match="start: k2 must be a finite number"):
        active.tune({"b": 1.4}, "J_v1", start={"k2": True})
    with pytest.raises(ValueError, match="target must be a number"):
        active.tune({"b": 1.4}, "J_v1", target=float("nan"))
    with pytest.raises(ValueError, match="xtol must be positive"):
        active.level_curve({}, [6e3], xtol=float("nan"))
    with pytest.raises(ValueError, match=r"x \(values of k2\) must be positive and finite"):
        active.level_curve({}, [-6e3])


def test_lambda_refuses_a_time_that_does_not_increase():
    t = np.linspace(0.0, 0.2, 201)
    with pytest.raises(ValueError, match="t must be strictly increasing"):
        tu.soft_tissue_amplitude(t[::-1], np.sin(50 * t))
