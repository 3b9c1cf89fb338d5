"""The catalogue: every model builds, simulates, is documented, and refuses bad values.

Invalid values must raise ``ValueError`` naming the parameter, and no valid
parameter set may give a silent NaN: a simulation returns finite numbers or
raises :class:`~runimpact.SimulationError`.
"""

import math

import numpy as np
import pytest
import sympy as sm
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import runimpact as ri
from runimpact import SimulationError
from runimpact.models import Contact, Damper, MSDModel, Spring

NAMES = ["hopping-1d", "spring-mass-2d", "mizrahi-susak", "ozguven-berme", "derrick", "kim",
         "yue-mester-3", "liu-nigg", "yue-mester-4", "ly", "klute-berge"]
MSD_NAMES = [n for n in NAMES if n != "spring-mass-2d"]
NEEDS = {"ozguven-berme": {"c1": 500.0}}           # values the source does not give

def _finite(r):
    arrays = [r.t, r.grf, r.x, r.v, r.a, *r.forces.values()]
    return all(np.all(np.isfinite(a)) for a in arrays)


# ------------------------------------------------------------------ catalogue
def test_catalogue_names_and_descriptions():
    assert ri.catalogue() == NAMES
    d = ri.describe()
    assert list(d) == NAMES
    assert all(isinstance(s, str) and len(s) > 10 for s in d.values())


@pytest.mark.parametrize("name", NAMES)
def test_every_model_is_documented(name):
    m = ri.model(name)
    assert m.name == name
    assert m.citation.strip() and m.source.strip() and m.title.strip()
    assert len(m.sketch.strip().splitlines()) >= 3
    for p in m.parameters:
        assert p.unit.strip(), f"{name}: parameter {p.name} has no unit"
        assert p.description.strip(), f"{name}: parameter {p.name} has no description"
    assert set(m.params) == {p.name for p in m.parameters}
    assert repr(m).startswith(f"<{type(m).__name__} {name!r}")


@pytest.mark.parametrize("name", MSD_NAMES)
def test_units_follow_the_element_kinds(name):
    """Masses in kg, springs in N/m, dampers in N s/m, touchdown velocities in m/s, g in m/s^2."""
    m = ri.model(name)
    unit = {p.name: p.unit for p in m.parameters}
    for b in m.bodies:
        assert unit[b.mass] == "kg"
    for el in m.elements:
        if isinstance(el, Spring):
            assert unit[el.k] == "N/m", el
        elif isinstance(el, Damper):
            assert unit[el.c] == "N s/m", el
        elif isinstance(el, Contact) and el.law.linear:
            assert unit[el.law.param("k")] == "N/m" and unit[el.law.param("c")] == "N s/m"
    for v in m.touchdown_velocity:
        assert unit[v] == "m/s"
    if m.gravity:
        assert unit["g"] == "m/s^2" and m.params["g"] == pytest.approx(9.81)


@pytest.mark.parametrize("name", [n for n in NAMES if n not in NEEDS])
def test_every_model_simulates(name):
    m = ri.model(name)
    r = ri.simulate(m, t_end=0.1)
    assert _finite(r)
    assert r.grf.max() > 0 and np.all(r.grf >= 0)
    assert r.x.shape == (len(r.t), m.n)
    assert r.touchdowns[:1] == [0.0] or name in {"spring-mass-2d"}


def test_missing_value_is_named_then_supplied():
    m = ri.model("ozguven-berme")
    assert m.params["c1"] is None
    with pytest.raises(ValueError, match=r"'c1'.*pass c1=\.\.\. \[N s/m\]"):
        ri.simulate(m, 0.1)
    with pytest.raises(ValueError, match="'c1'"):
        m.values()
    for supplied in (ri.model("ozguven-berme", c1=500.0), m.with_params(c1=500.0)):
        r = ri.simulate(supplied, 0.1)
        assert _finite(r) and r.grf.max() > 0
    assert ri.simulate(m, 0.1, params={"c1": 500.0}).grf.max() > 0


@pytest.mark.parametrize("name, options", [
    ("liu-nigg", [dict(shoe="hard"), dict(shoe="soft"), dict(v0=1.0)]),
    ("yue-mester-3", [dict(shoe="hard"), dict(shoe="soft")]),
    ("mizrahi-susak", [dict(subject="A"), dict(subject="B")]),
    ("ly", [dict(shoe=s, soil=g) for s in range(1, 5) for g in range(1, 7)]),
    ("klute-berge", [dict(foot=f) for f in range(1, 11)]),
])
def test_model_options_simulate(name, options):
    peaks = []
    for opt in options:
        r = ri.simulate(ri.model(name, **opt), t_end=0.05)
        assert _finite(r), opt
        peaks.append(r.grf.max())
    assert len(set(np.round(peaks, 9))) == len(options), "options should change the response"


@pytest.mark.parametrize("name, bad", [
    ("liu-nigg", dict(shoe="medium")), ("yue-mester-3", dict(shoe=3)),
    ("mizrahi-susak", dict(subject="C")), ("ly", dict(shoe=5)), ("ly", dict(soil=0)),
    ("klute-berge", dict(foot=11)),
])
def test_bad_option_raises(name, bad):
    (opt, val), = bad.items()
    with pytest.raises(ValueError, match=opt):
        ri.model(name, **bad)


def test_unknown_model_lists_names():
    with pytest.raises(KeyError) as info:
        ri.model("nope")
    msg = str(info.value)
    assert "'nope'" in msg
    assert all(n in msg for n in NAMES)


@pytest.mark.parametrize("name, override", [("derrick", "k9"), ("liu-nigg", "subject"), ("hopping-1d", "c1")])
def test_unknown_override_raises_naming_it(name, override):
    with pytest.raises(ValueError, match=f"'{override}'"):
        ri.model(name, **{override: 1.0})
    with pytest.raises(ValueError, match=f"'{override}'"):
        ri.model(name).with_params(**{override: 1.0})
    with pytest.raises(ValueError, match=f"'{override}'"):
        ri.simulate(ri.model(name), 0.1, params={override: 1.0})


def test_overrides_are_si_and_do_not_mutate():
    base = ri.model("liu-nigg")
    m = ri.model("liu-nigg", k1=1000.0)
    assert m.params["k1"] == 1000.0 and base.params["k1"] == 6000.0
    assert base.with_params(k1=1000.0).params == m.params
    assert m.symbol("k1") == sm.Symbol("k1", real=True)
    assert m.coordinates == [sm.Symbol(f"x{i}", real=True) for i in range(1, 5)]
    assert m.rates == [sm.Symbol(f"v{i}", real=True) for i in range(1, 5)]


# ------------------------------------------------------------------ equations from the topology
def test_liu_nigg_equations_match_the_published_form():
    """M, C, K, W of Liu & Nigg 2000 as written out in the model notes."""
    m = ri.model("liu-nigg")
    eq = m.equations()
    s = {n: m.symbol(n) for n in m.params} | {"F_g": m.symbol("F_g")}
    k45 = s["k4"] + s["k5"]
    K = sm.Matrix([[s["k1"] + s["k2"], -s["k2"], -s["k1"], 0],
                   [-s["k2"], s["k2"] + s["k3"], -s["k3"], 0],
                   [-s["k1"], -s["k3"], s["k1"] + s["k3"] + k45, -k45],
                   [0, 0, -k45, k45]])
    C = sm.Matrix([[s["c1"] + s["c2"], -s["c2"], -s["c1"], 0],
                   [-s["c2"], s["c2"], 0, 0],
                   [-s["c1"], 0, s["c1"] + s["c4"], -s["c4"]],
                   [0, 0, -s["c4"], s["c4"]]])
    M = sm.diag(s["m1"], s["m2"], s["m3"], s["m4"])
    W = sm.Matrix([s["m1"] * s["g"] - s["F_g"], s["m2"] * s["g"], s["m3"] * s["g"], s["m4"] * s["g"]])
    for got, want in ((eq.M, M), (eq.C, C), (eq.K, K), (eq.W, W)):
        assert sm.simplify(got - want) == sm.zeros(*want.shape)


def test_linear_ground_contact_appears_in_k_and_c():
    m = ri.model("derrick")
    eq = m.equations()
    k1, k2, c1, g, m1, m2 = (m.symbol(n) for n in ("k1", "k2", "c1", "g", "m1", "m2"))
    assert eq.K == sm.Matrix([[k1 + k2, -k2], [-k2, k2]])
    assert eq.C == sm.Matrix([[c1, 0], [0, 0]])
    assert sm.simplify(eq.W - sm.Matrix([m1 * g, m2 * g])) == sm.zeros(2, 1)


def test_ly_stiffness_row_three():
    """The review's K row 3 misplaces a 0; the derived row is [-k1, -k3, k1+k3+k4+k5, -(k4+k5), 0]."""
    m = ri.model("ly")
    k1, k3, k4, k5 = (m.symbol(n) for n in ("k1", "k3", "k4", "k5"))
    assert list(m.equations().K.row(2)) == [-k1, -k3, k1 + k3 + k4 + k5, -(k4 + k5), 0]


def test_mizrahi_has_no_gravity():
    eq = ri.model("mizrahi-susak").equations()
    assert eq.W == sm.zeros(2, 1)


# ------------------------------------------------------------------ invalid values (hypothesis)
def _params_of_kind(name, kind):
    m = ri.model(name, **NEEDS.get(name, {}))
    if kind == "mass":
        return [b.mass for b in m.bodies]
    names = []
    for el in m.elements:
        if kind == "stiffness" and isinstance(el, Spring):
            names.append(el.k)
        elif kind == "damping" and isinstance(el, Damper):
            names.append(el.c)
        elif isinstance(el, Contact) and el.law.linear:
            names.append(el.law.param("k" if kind == "stiffness" else "c"))
    return sorted(set(names))


CASES = [(n, kind, p) for n in MSD_NAMES for kind in ("mass", "stiffness", "damping")
         for p in _params_of_kind(n, kind)]


@pytest.mark.parametrize("kind, bad", [
    ("mass", st.floats(max_value=0.0, allow_nan=False)),
    ("stiffness", st.just(float("nan"))),
    ("stiffness", st.floats(max_value=-1e-9, allow_nan=False)),
    ("damping", st.floats(max_value=-1e-9, allow_nan=False)),
    ("damping", st.sampled_from([float("inf"), -float("inf")])),
])
@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_invalid_value_raises_naming_the_parameter(kind, bad, data):
    name, _, param = data.draw(st.sampled_from([c for c in CASES if c[1] == kind]))
    value = data.draw(bad)
    m = ri.model(name, **NEEDS.get(name, {}))
    with pytest.raises(ValueError, match=f"'{param}'"):
        m.with_params(**{param: value})
    with pytest.raises(ValueError, match=f"'{param}'"):
        ri.simulate(m, 0.05, params={param: value})
    with pytest.raises(ValueError, match=rf"run 0: .*'{param}'"):
        ri.sweep(m, {param: [value]}, 0.05)


@settings(max_examples=30, deadline=None)
@given(e=st.floats(-3.0, 3.0).filter(lambda e: not float(e).is_integer()),
       name=st.sampled_from(["liu-nigg", "yue-mester-3"]))
def test_liu_nigg_non_integer_exponent_e_rejected(e, name):
    m = ri.model(name, e=e)                    # a valid number for the parameter ...
    with pytest.raises(ValueError, match="'e'.*integer"):
        m.values()                             # ... but not for the LN law
    with pytest.raises(ValueError, match="'e'"):
        ri.simulate(m, 0.05)


@settings(max_examples=30, deadline=None)
@given(b=st.floats(max_value=0.0, allow_nan=False), which=st.sampled_from(["b", "d"]))
def test_liu_nigg_exponents_must_be_positive(b, which):
    with pytest.raises(ValueError, match=f"'{which}'"):
        ri.model("liu-nigg", **{which: b})
    with pytest.raises(ValueError, match=f"'{which}'"):
        ri.simulate(ri.model("liu-nigg"), 0.05, params={which: b})


@pytest.mark.parametrize("name, param", [("klute-berge", "e"), ("klute-berge", "b"), ("ly", "R0"),
                                         ("ly", "b6"), ("liu-nigg", "A_c")])
def test_other_law_parameters_validated(name, param):
    with pytest.raises(ValueError, match=f"'{param}'"):
        ri.model(name, **{param: 0.0})


def test_non_numeric_value_named():
    with pytest.raises(ValueError, match="'k1'.*number"):
        ri.model("derrick", k1="stiff")


# ------------------------------------------------------------------ never a silent NaN
LN_RANGES = dict(m1=(2.0, 15.0), m2=(2.0, 15.0), m3=(5.0, 30.0), m4=(20.0, 80.0),
                 k1=(1e3, 5e4), k2=(1e3, 5e4), k3=(1e3, 5e4), k4=(1e3, 5e4), k5=(1e3, 5e4),
                 c1=(0.0, 3e3), c2=(0.0, 3e3), c4=(0.0, 5e3), A_c=(0.5, 4.0), a=(1e5, 1e7),
                 b=(1.0, 2.5), c=(0.0, 1e5), d=(0.4, 1.5), v1_0=(0.1, 3.0), v2_0=(0.1, 3.0),
                 v3_0=(0.1, 3.0), v4_0=(0.1, 3.0))
KB_RANGES = dict(a=(1e4, 6e6), b=(0.8, 2.2), c=(1e3, 6e5), d=(0.4, 1.9), e=(0.5, 1.0),
                 v1_0=(0.1, 2.0), k3=(1e4, 1e5), c3=(100.0, 1000.0))
LINEAR_RANGES = dict(m1=(5.0, 30.0), m2=(30.0, 80.0), k1=(1e4, 3e5), k2=(1e4, 1e5),
                     c1=(0.0, 2e3), v1_0=(0.1, 3.0), v2_0=(0.1, 3.0))


def _draw(ranges):
    return st.fixed_dictionaries({k: st.floats(lo, hi) for k, (lo, hi) in ranges.items()})


@pytest.mark.parametrize("name, ranges", [("liu-nigg", LN_RANGES), ("klute-berge", KB_RANGES),
                                          ("derrick", LINEAR_RANGES)])
@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_valid_parameters_give_finite_results_or_simulation_error(name, ranges, data):
    values = data.draw(_draw(ranges))
    m = ri.model(name, **values)
    try:
        r = ri.simulate(m, t_end=0.1)
    except SimulationError as err:
        assert str(err) and err.status is not None and err.status < 0
        return
    assert _finite(r), values
    assert np.all(r.grf >= 0)


# ------------------------------------------------------------------ model transforms
from runimpact import models as M                       # noqa: E402
from runimpact.constants import G                        # noqa: E402
from runimpact.contact import LinearContact, LiuNiggContact  # noqa: E402


def test_with_gravity_toggles_exactly_the_weights():
    base = ri.model("mizrahi-susak")                     # declared without gravity
    var = M.with_gravity(base)
    s = var.symbol
    eb, ev = base.equations(), var.equations()
    assert eb.W == sm.zeros(2, 1)
    assert ev.W - eb.W == sm.Matrix([s("m1") * s("g"), s("m2") * s("g")])
    assert (ev.M, ev.C, ev.K) == (eb.M, eb.C, eb.K)
    assert var.params["g"] == G and var.gravity and not base.gravity
    assert "with_gravity" in var.notes[-1] and var.title != base.title
    # idempotent; and off again removes exactly the weights
    assert M.with_gravity(var) is var and M.with_gravity(base, False) is base
    back = M.with_gravity(var, False)
    assert back.equations().W == sm.zeros(2, 1)
    ln = ri.model("liu-nigg")
    off = M.with_gravity(ln, False)
    assert sm.expand(ln.equations().W - off.equations().W) == sm.Matrix(
        [ln.symbol(f"m{i}") * ln.symbol("g") for i in range(1, 5)])
    assert M.with_gravity(off).params["g"] == ln.params["g"]     # an existing g keeps its value
    with pytest.raises(TypeError, match="MSDModel"):
        M.with_gravity(ri.model("spring-mass-2d"))
    for bad in (-1.0, 0.0, math.nan, "x"):
        with pytest.raises(ValueError, match="^g must be"):
            M.with_gravity(base, g=bad)


def test_gravity_variant_settles_at_the_static_deflection():
    m = M.with_gravity(ri.model("mizrahi-susak", m1=10.0, m2=62.0))
    p = m.params
    r = ri.simulate(m, 6.0, dt=1e-3)
    assert r.status == 0                                    # never takes off
    x1, x2 = r.x[-1]
    assert x1 == pytest.approx((p["m1"] + p["m2"]) * G / p["k1"], rel=1e-4)
    assert x2 - x1 == pytest.approx(p["m2"] * G / p["k2"], rel=1e-3)
    assert r.grf[-1] == pytest.approx(r.body_weight(), rel=1e-4)


@pytest.mark.parametrize("name", ["liu-nigg", "derrick", "klute-berge"])
def test_preloaded_model_starts_in_static_equilibrium(name):
    # zero velocities: every body above the lowest is at rest and stays there at t = 0;
    # the lowest carries the whole weight through its springs (the ground does not push yet)
    m = ri.model(name)
    m = m.with_params(**{v: 0.0 for v in m.touchdown_velocity})
    pre = M.with_preload(m, 1.0)
    assert isinstance(pre, M.PreloadedMSDModel) and pre.preload == 1.0
    vals = pre.values()
    y0 = pre.initial_state(vals)
    x0 = M.static_deflection(pre)
    assert x0[0] == 0.0 and np.all(x0[1:] > 0) and np.all(y0[: pre.n] == x0)
    r = ri.simulate(pre, 2e-3, dt=1e-4)
    np.testing.assert_allclose(r.x[0], x0, rtol=0, atol=1e-15)
    total = sum(vals[b.mass] for b in pre.bodies)
    m1 = vals[pre.bodies[0].mass]
    assert r.grf[0] == pytest.approx(0.0, abs=1e-9)
    np.testing.assert_allclose(r.a[0, 1:], 0.0, atol=1e-8 * G)
    assert r.a[0, 0] == pytest.approx(total * G / m1, rel=1e-9)
    # half the preload is half the deflection; no preload is the model itself
    np.testing.assert_allclose(M.with_preload(m, 0.5).initial_state(vals)[: m.n], 0.5 * x0)
    assert np.all(M.with_preload(m, 0.0).initial_state(vals) == m.initial_state(vals))
    # a preloaded model keeps its preload through with_params (sweeps rely on it)
    assert pre.with_params(k2=pre.params["k2"] * 2).preload == 1.0


def test_static_deflection_solves_k_x_equals_w():
    m = ri.model("derrick")
    v = m.values()
    x = M.static_deflection(m)
    # two bodies, one spring k2 between them: x2 = m2 g / k2
    assert x[0] == 0.0 and x[1] == pytest.approx(v["m2"] * v["g"] / v["k2"], rel=1e-12)
    assert np.all(M.static_deflection(M.with_gravity(m, False)) == 0.0)


def test_with_preload_rejects_bad_values():
    m = ri.model("liu-nigg")
    for bad in (-0.1, math.nan, math.inf, "half"):
        with pytest.raises(ValueError, match="^preload must be a non-negative number"):
            M.with_preload(m, bad)
    with pytest.raises(TypeError, match="MSDModel"):
        M.with_preload(ri.model("spring-mass-2d"))
    # bodies held by a contact element only: no spring carries them
    with pytest.raises(ValueError, match="singular stiffness"):
        M.with_preload(ri.model("ly"))


def test_rigid_link_merges_two_bodies():
    kb = ri.model("klute-berge")
    rig = M.rigid_link(kb, "m1", "m2", body="m12", velocity="v12_0")
    assert rig.n == kb.n - 1 and rig.body_names == ["m12", "m3", "m4", "m5"]
    vk, vr = kb.values(), rig.values()
    assert vr["m12"] == pytest.approx(vk["m1"] + vk["m2"]) and vr["v12_0"] == vk["v1_0"]
    assert not {"m1", "m2", "k2", "c2", "v1_0", "v2_0"} & set(vr)
    assert sum(vr[b.mass] for b in rig.bodies) == pytest.approx(sum(vk[b.mass] for b in kb.bodies))
    # the elements of m1 and m2 now act on m12; the link between them is gone
    assert {(e.lower, e.upper) for e in rig.elements} == {
        ("ground", "m12"), ("m12", "m3"), ("m3", "m4"), ("m4", "m5")}
    assert "rigid_link" in rig.notes[-1]
    # the equations: M of the merged body is the sum, K and C lose the link
    e = rig.equations()
    assert e.M[0, 0] == rig.symbol("m12")
    assert not (e.K.free_symbols | e.C.free_symbols) & {kb.symbol("k2"), kb.symbol("c2")}


def test_rigid_link_is_the_limit_of_a_stiff_link():
    base = ri.model("derrick")                           # m1 -k2- m2 on a ground contact
    base = base.with_params(v2_0=base.params["v1_0"])   # linked bodies land together
    rig = M.rigid_link(base, "m1", "m2", body="m")
    assert rig.n == 1
    r_rig = ri.simulate(rig, 0.05, dt=1e-4)
    diffs = []
    for k2 in (1e7, 1e8, 1e9):             # the undamped link rings at sqrt(k2/m): ~ k2^-1/2
        r = ri.simulate(base.with_params(k2=k2), 0.05, dt=1e-4)
        n = min(r_rig.t.size, r.t.size)
        diffs.append(np.max(np.abs(r_rig.grf[:n] - r.grf[:n])) / r_rig.body_weight())
    assert diffs[0] > diffs[1] > diffs[2] and diffs[2] < 5e-3


def test_rigid_link_refuses_what_it_cannot_do():
    kb = ri.model("klute-berge")
    with pytest.raises(ValueError, match="v1_0"):
        M.rigid_link(kb.with_params(v1_0=0.5), "m1", "m2", body="m12")
    with pytest.raises(ValueError, match="^lower must be a body"):
        M.rigid_link(kb, "foot", "m2", body="m12")
    with pytest.raises(ValueError, match="^upper must be a body"):
        M.rigid_link(kb, "m1", "m9", body="m12")
    with pytest.raises(ValueError, match="^upper must be another body"):
        M.rigid_link(kb, "m1", "m1", body="m12")
    with pytest.raises(ValueError, match="already names another body"):
        M.rigid_link(kb, "m1", "m2", body="m3")
    with pytest.raises(ValueError, match="already names a parameter"):
        M.rigid_link(kb, "m1", "m2", body="k3")
    ly = ri.model("ly")                                  # m5 (sole) -- F_s contact -- m1 (foot)
    with pytest.raises(ValueError, match="contact element 'F_s'"):
        M.rigid_link(ly, "m5", "m1", body="m15")
    with pytest.raises(TypeError, match="MSDModel"):
        M.rigid_link(ri.model("spring-mass-2d"), "x", "y", body="z")


def test_mass_on_contact_is_a_one_body_impact_model():
    law = LinearContact()
    m = M.mass_on_contact(law, {"k": 2.0e5, "c": 0.0}, mass=10.0, velocity=1.0)
    assert m.n == 1 and not m.gravity and m.params["m"] == 10.0 and m.params["v0"] == 1.0
    r = ri.simulate(m, 0.2, dt=1e-5)
    # undamped linear contact without gravity: half a period sqrt(m/k) pi, rebound at v0
    assert r.stance_time == pytest.approx(math.pi * math.sqrt(10.0 / 2.0e5), rel=1e-3)
    assert r.grf.max() == pytest.approx(1.0 * math.sqrt(2.0e5 * 10.0), rel=1e-3)
    drop = M.mass_on_contact(law, {"k": 2.0e5, "c": 0.0}, mass=10.0, velocity=1.0, gravity=True)
    assert drop.gravity and drop.params["g"] == G
    assert drop.equations().W == sm.Matrix([drop.symbol("m") * drop.symbol("g")])
    named = LinearContact({"k": "k_heel", "c": "c_heel"})
    h = M.mass_on_contact(named, {"k_heel": 1e5, "c_heel": 50.0}, mass=5.0, velocity=0.5)
    assert h.params["k_heel"] == 1e5 and h.parameter("k_heel").unit == "N/m"


def test_mass_on_contact_rejects_bad_values():
    law = LiuNiggContact()
    good = {"A_c": 1.0, "a": 1e6, "b": 1.38, "c": 2e4, "d": 0.75, "e": 1.0}
    with pytest.raises(ValueError, match="'m'"):
        M.mass_on_contact(law, good, mass=0.0, velocity=1.0)
    with pytest.raises(ValueError, match="'v0'"):
        M.mass_on_contact(law, good, mass=1.0, velocity=-1.0)
    with pytest.raises(ValueError, match=r"missing \['e'\]"):
        M.mass_on_contact(law, {k: v for k, v in good.items() if k != "e"}, mass=1.0, velocity=1.0)
    with pytest.raises(ValueError, match=r"unknown \['f'\]"):
        M.mass_on_contact(law, {**good, "f": 1.0}, mass=1.0, velocity=1.0)
    with pytest.raises(ValueError, match="'b'"):
        M.mass_on_contact(law, {**good, "b": -1.0}, mass=1.0, velocity=1.0)
    with pytest.raises(TypeError, match="ContactLaw"):
        M.mass_on_contact("linear", good, mass=1.0, velocity=1.0)
