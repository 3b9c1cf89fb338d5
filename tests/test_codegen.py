"""The code generator (:mod:`runimpact.codegen`), tested directly.

As pydy's ``codegen/tests`` do, the generated source of small systems is
pinned against text written here, so that any change to what runs is seen
and reviewed.  Every branch of the printer (``Max``, ``Min``, ``sign``,
``Abs``, ``Piecewise`` with and without a ``True`` fallback, ``Heaviside``)
is checked as text and as numbers, compiled and as plain Python, against
values computed here in plain Python (never by SymPy from the same
expression).  ``Max``, ``Min``, ``sign`` and ``Heaviside`` print as calls to
the NaN-propagating helpers ``_fmax``, ``_fmin``, ``_sign`` and ``_heaviside``,
whose definitions the source writes after ``import math`` (only those it
calls); NaN must come out of each of them, and of a contact law, never 0.
Right-hand sides of small models are checked against physics typed here, and
the Liu & Nigg one against ``tests/reference_models.py``.

Symbols of the systems below: states ``y = [q, u]`` print as ``_y0, _y1, ...``
and parameters as ``_p0, _p1, ...``, in order.
"""

import itertools
import math
import textwrap

import numpy as np
import pytest
import sympy as sm

import runimpact as ri
from runimpact import codegen
from runimpact.contact import LinearContact, LiuNiggContact
from runimpact.models import GROUND, Body, Contact, MSDModel, Parameter, System

import reference_models as ref


def pinned(text):
    return textwrap.dedent(text).lstrip("\n")


def pure_python(source):
    """The generated functions, executed as plain Python (not compiled)."""
    namespace = {}
    exec(compile(source, "<generated>", "exec"), namespace)
    return namespace["rhs"], namespace["grf"], namespace["outputs"]


def call(functions, y, p, n_out):
    """``(dy, grf, outputs)`` of ``(rhs, grf, outputs)`` at state ``y``, parameters ``p``."""
    rhs, grf, outputs = functions
    y, p = np.ascontiguousarray(y, dtype=float), np.ascontiguousarray(p, dtype=float)
    dy, out = np.full(len(y), np.nan), np.full(n_out, np.nan)
    rhs(0.0, y, p, dy)
    outputs(y, p, out)
    return dy, float(grf(y, p)), out


def compiled_functions(compiled):
    return compiled.rhs, compiled.grf, compiled.outputs


# ======================================================================
# Small systems and their pinned source
# ======================================================================
def oscillator(names=("m", "k", "c", "g"), output_names=("grf", "spring", "damper")):
    """One mass on a (bilateral) spring and damper: m x'' = m g - k x - c v."""
    m, k, c, g = (sm.Symbol(n, real=True) for n in names)
    x, v = sm.symbols("x v", real=True)
    outs = dict(zip(output_names, [k * x + c * v, k * x, c * v]))
    return System(q=[x], u=[v], qdd=[g - (k * x + c * v) / m], outputs=outs, params=[m, k, c, g])


OSCILLATOR_SOURCE = pinned('''
    import math

    def rhs(t, y, p, dy):
        _y0 = y[0]
        _y1 = y[1]
        _p0 = p[0]
        _p1 = p[1]
        _p2 = p[2]
        _p3 = p[3]
        dy[0] = _y1
        dy[1] = _p3 - (_p1*_y0 + _p2*_y1)/_p0

    def grf(y, p):
        _y0 = y[0]
        _y1 = y[1]
        _p0 = p[0]
        _p1 = p[1]
        _p2 = p[2]
        _p3 = p[3]
        _out = _p1*_y0 + _p2*_y1
        return _out

    def outputs(y, p, out):
        _y0 = y[0]
        _y1 = y[1]
        _p0 = p[0]
        _p1 = p[1]
        _p2 = p[2]
        _p3 = p[3]
        _c0 = _p1*_y0
        _c1 = _p2*_y1
        out[0] = _c0 + _c1
        out[1] = _c0
        out[2] = _c1
''')


def oscillator_physics(y, p):
    (x, v), (m, k, c, g) = y, p
    return [v, g - (k * x + c * v) / m], k * x + c * v, [k * x + c * v, k * x, c * v]


def two_body():
    """Two masses: ground spring k1 (compression only) under m1, spring k2 between m1 and m2."""
    x1, x2, v1, v2 = sm.symbols("x1 x2 v1 v2", real=True)
    m1, m2, k1, k2, g = sm.symbols("m1 m2 k1 k2 g", real=True)
    Fg = sm.Max(0, k1 * x1)
    return System(q=[x1, x2], u=[v1, v2],
                  qdd=[g + (k2 * (x2 - x1) - Fg) / m1, g - k2 * (x2 - x1) / m2],
                  outputs={"grf": Fg, "spring": k2 * (x2 - x1), "lowest": sm.Min(x1, x2, 0)},
                  params=[m1, m2, k1, k2, g])


TWO_BODY_SOURCE = pinned('''
    import math

    def _fmax(a, b):
        return a if (a > b or a != a) else b


    def _fmin(a, b):
        return a if (a < b or a != a) else b


    def rhs(t, y, p, dy):
        _y0 = y[0]
        _y1 = y[1]
        _y2 = y[2]
        _y3 = y[3]
        _p0 = p[0]
        _p1 = p[1]
        _p2 = p[2]
        _p3 = p[3]
        _p4 = p[4]
        dy[0] = _y2
        dy[1] = _y3
        _c0 = _p3*(_y0 - _y1)
        dy[2] = _p4 - (_c0 + _fmax(0, _p2*_y0))/_p0
        dy[3] = _c0/_p1 + _p4

    def grf(y, p):
        _y0 = y[0]
        _y1 = y[1]
        _y2 = y[2]
        _y3 = y[3]
        _p0 = p[0]
        _p1 = p[1]
        _p2 = p[2]
        _p3 = p[3]
        _p4 = p[4]
        _out = _fmax(0, _p2*_y0)
        return _out

    def outputs(y, p, out):
        _y0 = y[0]
        _y1 = y[1]
        _y2 = y[2]
        _y3 = y[3]
        _p0 = p[0]
        _p1 = p[1]
        _p2 = p[2]
        _p3 = p[3]
        _p4 = p[4]
        out[0] = _fmax(0, _p2*_y0)
        out[1] = -_p3*(_y0 - _y1)
        out[2] = _fmin(_fmin(0, _y0), _y1)
''')


def two_body_physics(y, p):
    (x1, x2, v1, v2), (m1, m2, k1, k2, g) = y, p
    Fg = k1 * x1 if x1 > 0 else 0.0
    spring = k2 * (x2 - x1)                   # tension pulls m1 down, m2 up
    return ([v1, v2, g + (spring - Fg) / m1, g - spring / m2], Fg,
            [Fg, spring, sorted([x1, x2, 0.0])[0]])


def one_body(law, names, values):
    """One mass ``m`` on a ground contact ``law``; parameters ``names`` (m first, g last)."""
    return MSDModel(
        name="one-body", title="one body on a contact", bodies=(Body("m1", names[0]),),
        elements=(Contact("F_g", GROUND, "m1", law),),
        parameters=tuple(Parameter(n, v, "") for n, v in zip(names, values)),
        touchdown_velocity=("v0",), citation="", source="", sketch="", notes=())


LINEAR_NAMES = ("m", "k", "c", "v0", "g")
LINEAR_VALUES = (70.0, 2.0e4, 150.0, 0.8, 9.81)


def linear_one_body():
    return one_body(LinearContact(), LINEAR_NAMES, LINEAR_VALUES)


LINEAR_ONE_BODY_SOURCE = pinned('''
    import math

    def _fmax(a, b):
        return a if (a > b or a != a) else b


    def rhs(t, y, p, dy):
        _y0 = y[0]
        _y1 = y[1]
        _p0 = p[0]
        _p1 = p[1]
        _p2 = p[2]
        _p3 = p[3]
        _p4 = p[4]
        dy[0] = _y1
        dy[1] = (_p0*_p4 - _fmax(0, ((_p1*_y0 + _p2*_y1) if ((_y0 == 0) and (_y1 > 0) or (_y0 > 0)) else (0))))/_p0

    def grf(y, p):
        _y0 = y[0]
        _y1 = y[1]
        _p0 = p[0]
        _p1 = p[1]
        _p2 = p[2]
        _p3 = p[3]
        _p4 = p[4]
        _out = _fmax(0, ((_p1*_y0 + _p2*_y1) if ((_y0 == 0) and (_y1 > 0) or (_y0 > 0)) else (0)))
        return _out

    def outputs(y, p, out):
        _y0 = y[0]
        _y1 = y[1]
        _p0 = p[0]
        _p1 = p[1]
        _p2 = p[2]
        _p3 = p[3]
        _p4 = p[4]
        _c0 = _fmax(0, ((_p1*_y0 + _p2*_y1) if ((_y0 == 0) and (_y1 > 0) or (_y0 > 0)) else (0)))
        out[0] = _c0
        out[1] = _c0
''')


def linear_physics(y, p):
    """Spring-damper pushing only: in contact for x > 0, and at x = 0 while v > 0."""
    (x, v), (m, k, c, _, g) = y, p
    in_contact = x > 0 or (x == 0 and v > 0)
    F = max(k * x + c * v, 0.0) if in_contact else 0.0
    return [v, g - F / m], F, [F, F]


LN_NAMES = ("m", "A_c", "a", "b", "c", "d", "e", "v0", "g")
LN_VALUES = (6.15, 2.0, 1.0e6, 1.38, 2.0e4, 0.75, 1.0, 0.6, 9.81)


def liu_nigg_one_body():
    return one_body(LiuNiggContact(), LN_NAMES, LN_VALUES)


LIU_NIGG_ONE_BODY_SOURCE = pinned('''
    import math

    def _fmax(a, b):
        return a if (a > b or a != a) else b


    def _pow(a, b):
        return a * 1.0 if b == 1.0 else a ** b


    def _logp(a):
        return math.log(a) if a > 0.0 else 0.0


    def _powl(a, la, b):
        if b == 1.0:
            return a * 1.0
        e = b * la
        if a > 0.0 and a < math.inf and e < 709.0:
            return math.exp(e)
        return a ** b


    def rhs(t, y, p, dy):
        _y0 = y[0]
        _y1 = y[1]
        _p0 = p[0]
        _p1 = p[1]
        _p2 = p[2]
        _p3 = p[3]
        _p4 = p[4]
        _p5 = p[5]
        _p6 = p[6]
        _p7 = p[7]
        _p8 = p[8]
        dy[0] = _y1
        _c0 = _fmax(0, _y0)
        _c1 = _logp(_c0)
        dy[1] = (_p0*_p8 - _fmax(0, _p1*(_p2*_powl(_c0, _c1, _p3) + _p4*_pow(_y1, _p6)*_powl(_c0, _c1, _p5))))/_p0

    def grf(y, p):
        _y0 = y[0]
        _y1 = y[1]
        _p0 = p[0]
        _p1 = p[1]
        _p2 = p[2]
        _p3 = p[3]
        _p4 = p[4]
        _p5 = p[5]
        _p6 = p[6]
        _p7 = p[7]
        _p8 = p[8]
        _c0 = _fmax(0, _y0)
        _c1 = _logp(_c0)
        _out = _fmax(0, _p1*(_p2*_powl(_c0, _c1, _p3) + _p4*_pow(_y1, _p6)*_powl(_c0, _c1, _p5)))
        return _out

    def outputs(y, p, out):
        _y0 = y[0]
        _y1 = y[1]
        _p0 = p[0]
        _p1 = p[1]
        _p2 = p[2]
        _p3 = p[3]
        _p4 = p[4]
        _p5 = p[5]
        _p6 = p[6]
        _p7 = p[7]
        _p8 = p[8]
        _c0 = _fmax(0, _y0)
        _c1 = _logp(_c0)
        _c2 = _fmax(0, _p1*(_p2*_powl(_c0, _c1, _p3) + _p4*_pow(_y1, _p6)*_powl(_c0, _c1, _p5)))
        out[0] = _c2
        out[1] = _c2
''')


def liu_nigg_physics(y, p):
    (x, v), values = y, dict(zip(LN_NAMES, p))
    F = ref.ln_ground_force_scalar(x, v, values)
    return [v, values["g"] - F / values["m"]], F, [F, F]


# name -> (system factory, pinned source, physics typed here, parameter values)
PINNED = {
    "oscillator": (oscillator, OSCILLATOR_SOURCE, oscillator_physics, (70.0, 2.0e4, 150.0, 9.81)),
    "two_body": (two_body, TWO_BODY_SOURCE, two_body_physics, (10.0, 60.0, 5.0e4, 2.0e4, 9.81)),
    "linear_one_body": (lambda: linear_one_body().system(), LINEAR_ONE_BODY_SOURCE, linear_physics,
                        LINEAR_VALUES),
    "liu_nigg_one_body": (lambda: liu_nigg_one_body().system(), LIU_NIGG_ONE_BODY_SOURCE,
                          liu_nigg_physics, LN_VALUES),
}


@pytest.mark.parametrize("name", list(PINNED))
def test_generated_source_is_pinned(name):
    factory, source, _, _ = PINNED[name]
    assert codegen.generate_source(factory()) == source


def states(n_q, rng, n_random=40):
    """Random states ``[q, u]`` and the edge cases of contact: x = 0 with v > 0, = 0, < 0; x < 0."""
    q = rng.uniform(-0.02, 0.05, (n_random, n_q))
    u = rng.uniform(-1.0, 1.0, (n_random, n_q))
    edges = []
    for x, v in [(0.0, 0.5), (0.0, 0.0), (0.0, -0.5), (-0.01, 0.5), (0.01, -0.9), (0.03, 0.0)]:
        edges.append(np.r_[np.full(n_q, x), np.full(n_q, v)])
    return np.vstack([np.hstack([q, u]), edges])


@pytest.mark.parametrize("name", list(PINNED))
def test_pinned_systems_compute_the_physics_typed_here(name):
    factory, _, physics, values = PINNED[name]
    system = factory()
    compiled = codegen.compile_system(system)
    assert compiled.source == PINNED[name][1]
    assert compiled.n_state == 2 * len(system.q)
    assert compiled.param_names == [s.name for s in system.params]
    assert compiled.output_names == list(system.outputs)
    rng = np.random.default_rng(0)
    for y in states(len(system.q), rng):
        dy_ref, grf_ref, out_ref = physics(y, values)
        for functions in (compiled_functions(compiled), pure_python(compiled.source)):
            dy, grf, out = call(functions, y, values, len(out_ref))
            np.testing.assert_allclose(dy, dy_ref, rtol=1e-13, atol=1e-12, err_msg=f"y = {y}")
            assert grf == pytest.approx(grf_ref, rel=1e-13, abs=1e-9), y
            np.testing.assert_allclose(out, out_ref, rtol=1e-13, atol=1e-9, err_msg=f"y = {y}")


# ======================================================================
# Printer branches: text and numbers
# ======================================================================
# x, y are the state (_y0, _y1), z the parameter (_p0).
X, Y, Z = sm.symbols("x y z", real=True)


def _pw_fallback(x, y, z):
    if x > 0:
        return x * y
    return z


def _pw_no_fallback(x, y, z):
    if x > 0:
        return x
    if y > 0:
        return y
    return math.nan                            # no condition holds: undefined


def _pw_three_branch(x, y, z):
    if x > 0 and y < 1:
        return 0
    if x == 0 or y > 1:
        return 1
    return 2


def _pw_three(x, y, z):
    return (x, z, 0.0)[_pw_three_branch(x, y, z)]


def _heaviside_here(d):
    if d > 0:
        return 1.0
    if d < 0:
        return 0.0
    return 0.5                                 # SymPy's default value at zero (H0 = 1/2)


# name -> (expression, printed text, value computed here in plain Python)
BRANCHES = {
    "max2": (sm.Max(X, Y), "_fmax(_y0, _y1)",
             lambda x, y, z: (x + y + abs(x - y)) / 2),
    "max3": (sm.Max(X, Y, Z), "_fmax(_fmax(_p0, _y0), _y1)",
             lambda x, y, z: sorted([x, y, z])[2]),
    "max_zero": (sm.Max(0, X - Y), "_fmax(0, _y0 - _y1)",
                 lambda x, y, z: x - y if x > y else 0.0),
    "min2": (sm.Min(X, Y), "_fmin(_y0, _y1)",
             lambda x, y, z: (x + y - abs(x - y)) / 2),
    "min3": (sm.Min(Z, Y, X), "_fmin(_fmin(_p0, _y0), _y1)",
             lambda x, y, z: sorted([x, y, z])[0]),
    "sign": (sm.sign(X - Y), "_sign(_y0 - _y1)",
             lambda x, y, z: math.copysign(1.0, x - y) if x != y else 0.0),
    "abs": (sm.Abs(X - Y), "abs(_y0 - _y1)",
            lambda x, y, z: math.fabs(x - y)),
    "piecewise_fallback": (sm.Piecewise((X * Y, X > 0), (Z, True)),
                           "((_y0*_y1) if ((_y0 > 0)) else (_p0))", _pw_fallback),
    "piecewise_no_fallback": (sm.Piecewise((X, X > 0), (Y, Y > 0)),
                              "((_y0) if ((_y0 > 0)) else ((_y1) if ((_y1 > 0)) else (float('nan'))))",
                              _pw_no_fallback),
    "piecewise_three": (sm.Piecewise((X, (X > 0) & (Y < 1)), (Z, sm.Eq(X, 0) | (Y > 1)), (0, True)),
                        "((_y0) if ((_y0 > 0) and (_y1 < 1)) else "
                        "((_p0) if ((_y0 == 0) or (_y1 > 1)) else (0)))", _pw_three),
    # H0 = 1/2 (SymPy's default) is printed as a float; ties x == y are on the grid.
    "heaviside": (sm.Heaviside(X - Y), "_heaviside(_y0 - _y1, 1/2)",
                  lambda x, y, z: _heaviside_here(x - y)),
}

# The helpers' definitions, as the generated source writes them after
# ``import math`` (only those its body calls, in this order).
HELPERS = {
    "_fmax": "def _fmax(a, b):\n    return a if (a > b or a != a) else b\n",
    "_fmin": "def _fmin(a, b):\n    return a if (a < b or a != a) else b\n",
    "_sign": "def _sign(a):\n"
             "    return 1.0 if a > 0 else (-1.0 if a < 0 else (0.0 if a == 0 else a))\n",
    "_heaviside": "def _heaviside(a, h0):\n"
                  "    return 1.0 if a > 0 else (0.0 if a < 0 else (h0 if a == 0 else a))\n",
    "_pow": "def _pow(a, b):\n    return a * 1.0 if b == 1.0 else a ** b\n",
}

# Dyadic values (exact in binary, so the identities above are exact), with
# ties, zeros and both signs; every (x, y, z) combination.
GRID = [-1.5, -0.25, 0.0, 0.5, 1.0, 2.0]
POINTS = list(itertools.product(GRID, repeat=3))


def single_output_system(expr):
    return System(q=[X], u=[Y], qdd=[sm.Integer(0)], outputs={"grf": expr}, params=[Z])


def printed(expr):
    """The text ``generate_source`` prints for ``expr`` (the ``_out = ...`` line of ``grf``)."""
    source = codegen.generate_source(single_output_system(expr))
    body = source.split("def grf(y, p):\n")[1].split("\n\n")[0].splitlines()
    assert body[:3] == ["    _y0 = y[0]", "    _y1 = y[1]", "    _p0 = p[0]"]
    assert body[-1] == "    return _out" and len(body) == 5, body     # no temporaries
    assert body[3].startswith("    _out = ")
    return body[3][len("    _out = "):]


def grf_of(expr, how):
    """``f(x, y, z)``: ``grf`` of the generated source of ``expr``, compiled or plain Python."""
    system = single_output_system(expr)
    if how == "compiled":
        grf = codegen.compile_system(system).grf
    else:
        grf = pure_python(codegen.generate_source(system))[1]
    return lambda x, y, z: float(grf(np.array([x, y], dtype=float), np.array([z], dtype=float)))


@pytest.mark.parametrize("name", list(BRANCHES))
def test_printer_branch_text(name):
    expr, text, _ = BRANCHES[name]
    assert printed(expr) == text


@pytest.mark.parametrize("name", list(BRANCHES))
def test_source_defines_exactly_the_helpers_it_calls(name):
    expr, text, _ = BRANCHES[name]
    source = codegen.generate_source(single_output_system(expr))
    header = source[:source.index("def rhs(t, y, p, dy):\n")]
    called = [h for h in HELPERS if f"{h}(" in text]
    assert header == "import math\n\n" + "".join(HELPERS[h] + "\n\n" for h in called)


@pytest.fixture(scope="module")
def branches_system():
    return System(q=[X], u=[Y], qdd=[sm.Integer(0)],
                  outputs={name: e for name, (e, _, _) in BRANCHES.items()}, params=[Z])


@pytest.mark.parametrize("how", ["compiled", "pure_python"])
def test_printer_branch_values(branches_system, how):
    compiled = codegen.compile_system(branches_system)
    functions = compiled_functions(compiled) if how == "compiled" else pure_python(compiled.source)
    names = list(BRANCHES)
    got = np.array([call(functions, [x, y], [z], len(names))[2] for x, y, z in POINTS])
    want = np.array([[BRANCHES[n][2](x, y, z) for n in names] for x, y, z in POINTS])
    for j, name in enumerate(names):
        np.testing.assert_array_equal(got[:, j], want[:, j], err_msg=name)
    # Every branch of every conditional is reached on the grid.
    assert np.isnan(want[:, names.index("piecewise_no_fallback")]).any()
    assert set(want[:, names.index("sign")]) == {-1.0, 0.0, 1.0}
    assert set(want[:, names.index("heaviside")]) == {0.0, 0.5, 1.0}
    assert {_pw_three_branch(*pt) for pt in POINTS} == {0, 1, 2}


@pytest.mark.parametrize("how", ["compiled", "pure_python"])
@pytest.mark.parametrize("H0", [sm.Rational(1, 2), sm.Integer(1), sm.Integer(0)],
                         ids=["H0=1/2", "H0=1", "H0=0"])
def test_printer_heaviside_at_zero_is_sympys_value(H0, how):
    expr = sm.Heaviside(X - Y, H0)
    assert expr.subs({X: 0.5, Y: 0.5}) == H0                     # SymPy's value at zero
    f = grf_of(expr, how)
    assert f(0.5, 0.5, 0.0) == float(H0)
    assert f(0.75, 0.5, 0.0) == 1.0 and f(0.5, 0.75, 0.0) == 0.0


@pytest.mark.parametrize("how", ["compiled", "pure_python"])
def test_printer_heaviside_at_zero_keeps_a_non_dyadic_h0_exact(how):
    assert grf_of(sm.Heaviside(X - Y, sm.Rational(1, 3)), how)(0.5, 0.5, 0.0) == 1 / 3


@pytest.mark.parametrize("how", ["compiled", "pure_python"])
def test_printer_heaviside_with_a_parameter_at_zero(how):
    f = grf_of(sm.Heaviside(X - Y, Z), how)
    assert f(0.5, 0.5, 0.25) == 0.25 and f(0.75, 0.5, 0.25) == 1.0


# name -> (expression, (x, y, z) with a NaN in an argument of the expression)
NAN_CASES = {
    "Max(0, x)": (sm.Max(0, X), (math.nan, 0.0, 0.0)),
    "Max(x, 0)": (sm.Max(X, 0), (math.nan, 0.0, 0.0)),
    "Min(0, x)": (sm.Min(0, X), (math.nan, 0.0, 0.0)),
    "Min(x, 0)": (sm.Min(X, 0), (math.nan, 0.0, 0.0)),
    "sign(x)": (sm.sign(X), (math.nan, 0.0, 0.0)),
    "Heaviside(x)": (sm.Heaviside(X), (math.nan, 0.0, 0.0)),
    # SymPy orders the arguments (Max(x, 0) is Max(0, x)): NaN in each place of _fmax, _fmin.
    "Max(x, y), x = nan": (sm.Max(X, Y), (math.nan, 1.0, 0.0)),
    "Max(x, y), y = nan": (sm.Max(X, Y), (1.0, math.nan, 0.0)),
    "Min(x, y), x = nan": (sm.Min(X, Y), (math.nan, -1.0, 0.0)),
    "Min(x, y), y = nan": (sm.Min(X, Y), (-1.0, math.nan, 0.0)),
}


@pytest.mark.parametrize("how", ["compiled", "pure_python"])
@pytest.mark.parametrize("name", list(NAN_CASES))
def test_printer_propagates_nan(name, how):
    """Python's max(0, nan) is 0 (max(nan, 0) is nan): a NaN force must not become 0 N."""
    expr, point = NAN_CASES[name]
    assert math.isnan(grf_of(expr, how)(*point))


# A power with a parameter exponent prints as _pow(x, e): x itself for e = 1
# (no pow call for Liu & Nigg's v^e), x ** e otherwise; the same bits as
# x ** e for every x, NaN, infinities and -0 included.
POW_BASES = [-2.5, -1.0, -0.0, 0.0, 1e-300, 5e-324, 0.013, 0.6, 1.0, 7.0, math.inf, -math.inf,
             math.nan]


def test_printer_power_with_a_parameter_exponent_text_and_helper():
    assert printed(X ** Z) == "_pow(_y0, _p0)"
    assert printed(X ** 1.5) == "_y0**1.5"              # numeric exponents print as before
    assert printed(sm.sqrt(X)) == "math.sqrt(_y0)"
    source = codegen.generate_source(single_output_system(X ** Z))
    assert source.startswith("import math\n\n" + HELPERS["_pow"] + "\n\n")


@pytest.mark.parametrize("how", ["compiled", "pure_python"])
@pytest.mark.parametrize("e", [1.0, 1.38, 0.75, 2.0, -1.0, 0.0, math.nan])
def test_printer_power_is_bitwise_the_power(e, how):
    f = grf_of(X ** Z, how)       # state and parameters are float64 arrays in both ways
    for x in POW_BASES:
        with np.errstate(all="ignore"):
            want = float(np.float64(x) ** np.float64(e))
            got = f(x, 0.0, e)
        assert (math.isnan(got) and math.isnan(want)) or (
            got == want and math.copysign(1.0, got) == math.copysign(1.0, want)), (x, e, got, want)


# Two parameter exponents of one base (the contact laws' x^b and x^d) share
# the base's logarithm: _powl(x, _logp(x), e) is exp(e log x) for finite
# x > 0 (a few units in the last place from x ** e), and exactly x ** e for
# every other base and for e = 1.
W = sm.Symbol("w", real=True)


def shared_power_grf(how):
    """``f(x, b, d)``: ``x^b + 2 x^d`` generated with one logarithm of ``x``."""
    system = System(q=[X], u=[Y], qdd=[sm.Integer(0)], outputs={"grf": X ** Z + 2 * X ** W},
                    params=[Z, W])
    source = codegen.generate_source(system)
    grf = (codegen.compile_system(system).grf if how == "compiled" else pure_python(source)[1])
    return source, lambda x, b, d: float(grf(np.array([x, 0.0]), np.array([b, d])))


def test_shared_log_power_text():
    source, _ = shared_power_grf("pure_python")
    grf = source.split("def grf(y, p):\n")[1]
    assert "    _c0 = _logp(_y0)\n" in grf                  # one logarithm ...
    assert "_powl(_y0, _c0, _p0)" in grf and "_powl(_y0, _c0, _p1)" in grf   # ... read twice
    assert "_pow(" not in grf.split("def outputs")[0]
    # A base with one exponent keeps its power call (no logarithm to share).
    one = codegen.generate_source(single_output_system(X ** Z + Y ** Z))
    assert "_logp" not in one and "_powl" not in one


@pytest.mark.parametrize("how", ["compiled", "pure_python"])
@pytest.mark.parametrize("b, d", [(1.38, 0.75), (1.56, 0.73), (1.0, 0.75), (2.0, 1.0), (0.0, 3.5),
                                  (-1.0, 0.5), (math.nan, 0.75)])
def test_shared_log_power_is_the_power(b, d, how):
    _, f = shared_power_grf(how)
    for x in POW_BASES:
        with np.errstate(all="ignore"):
            want = float(np.float64(x) ** np.float64(b) + 2.0 * np.float64(x) ** np.float64(d))
            exact = (not (0.0 < x < math.inf)) or b == 1.0 and d == 1.0
            got = f(x, b, d)
        if math.isnan(want):
            assert math.isnan(got), (x, b, d, got)
        elif exact or math.isinf(want):
            assert got == want, (x, b, d, got, want)
        else:
            # exp(e log x): relative error about |e log x| times the unit roundoff (for
            # normal results; no point here gives a subnormal one, which may differ by
            # one unit of the subnormal spacing)
            tol = 8 * np.finfo(float).eps * (1.0 + max(abs(b), abs(d)) * abs(math.log(x)))
            assert got == pytest.approx(want, rel=tol, abs=0.0), (x, b, d, got, want)


# ======================================================================
# compile_system: cache, and compiled = plain Python
# ======================================================================
def test_compile_system_caches_by_source_and_names():
    a = codegen.compile_system(oscillator())
    assert codegen.compile_system(oscillator()) is a              # same source and names: cached
    # Same source, other parameter names: its own compiled system.
    b = codegen.compile_system(oscillator(names=("mass", "stiffness", "damping", "gravity")))
    assert b.source == a.source
    assert b is not a and b.rhs is not a.rhs
    assert b.param_names == ["mass", "stiffness", "damping", "gravity"]
    assert a.param_names == ["m", "k", "c", "g"]
    # Same source and parameters, other output names.
    c = codegen.compile_system(oscillator(output_names=("grf", "k_force", "c_force")))
    assert c.source == a.source and c is not a and c is not b
    assert c.output_names == ["grf", "k_force", "c_force"]
    assert a.output_names == ["grf", "spring", "damper"]
    assert c.param_names == ["m", "k", "c", "g"]
    # All three compute the same numbers.
    y, p = [0.01, 0.5], [70.0, 2.0e4, 150.0, 9.81]
    results = [call(compiled_functions(s), y, p, 3) for s in (a, b, c)]
    for dy, grf, out in results[1:]:
        np.testing.assert_array_equal(dy, results[0][0])
        assert grf == results[0][1]
        np.testing.assert_array_equal(out, results[0][2])


def catalogue_system(name):
    m = ri.model(name)
    return m.system(), m.parameter_vector()


# name -> () -> (system, parameter vector)
SYSTEMS = {
    "oscillator": lambda: (oscillator(), np.array(PINNED["oscillator"][3])),
    "two_body": lambda: (two_body(), np.array(PINNED["two_body"][3])),
    "linear_one_body": lambda: (linear_one_body().system(), np.array(LINEAR_VALUES)),
    "liu_nigg_one_body": lambda: (liu_nigg_one_body().system(), np.array(LN_VALUES)),
    "liu-nigg": lambda: catalogue_system("liu-nigg"),
    "spring-mass-2d": lambda: catalogue_system("spring-mass-2d"),
}


@pytest.mark.parametrize("name", list(SYSTEMS))
def test_compiled_functions_equal_pure_python_on_random_states(name):
    system, p = SYSTEMS[name]()
    compiled = codegen.compile_system(system)
    python = pure_python(codegen.generate_source(system))
    rng = np.random.default_rng(1)
    n_out = len(compiled.output_names)
    for y in states(len(system.q), rng):
        dy_c, grf_c, out_c = call(compiled_functions(compiled), y, p, n_out)
        dy_p, grf_p, out_p = call(python, y, p, n_out)
        assert np.all(np.isfinite(dy_c)) and np.all(np.isfinite(out_c))
        np.testing.assert_allclose(dy_c, dy_p, rtol=1e-14, atol=0, err_msg=f"y = {y}")
        assert grf_c == pytest.approx(grf_p, rel=1e-14, abs=0), y
        np.testing.assert_allclose(out_c, out_p, rtol=1e-14, atol=0, err_msg=f"y = {y}")


NAN = math.nan

# Contact laws (Max(0, F) each) at a NaN state: (system name, state).
NAN_STATES = {
    "linear, v = nan in contact": ("linear_one_body", [0.01, NAN]),
    "Liu-Nigg one body, x = nan": ("liu_nigg_one_body", [NAN, 0.5]),
    "Liu-Nigg one body, v = nan": ("liu_nigg_one_body", [0.01, NAN]),
    "two body, x1 = nan": ("two_body", [NAN, 0.0, 0.5, 0.5]),
    "liu-nigg, x1 = nan": ("liu-nigg", [NAN, 0.0, 0.0, 0.0, 0.5, 0.5, 0.5, 0.5]),
}


@pytest.mark.parametrize("name", list(NAN_STATES))
def test_compiled_contact_law_at_a_nan_state_gives_a_nan_grf(name):
    """A NaN contact force stays NaN (reaching the integrator's check), never 0 N."""
    system_name, y = NAN_STATES[name]
    system, p = SYSTEMS[system_name]()
    compiled = codegen.compile_system(system)
    n_q = len(system.q)
    for functions in (compiled_functions(compiled), pure_python(compiled.source)):
        dy, grf, out = call(functions, y, p, len(compiled.output_names))
        assert math.isnan(grf) and math.isnan(out[0]), (grf, out)
        assert math.isnan(dy[n_q]), dy                           # the contact body's acceleration


@pytest.mark.xfail(strict=True, reason=(
    "codegen hazard (Piecewise, not Max): LinearContact's in-contact condition "
    "(x == 0 and v > 0) or x > 0 is False for x = NaN, so the Piecewise gives its 0 branch "
    "and the GRF is 0 N (the state itself is NaN, so the integrator still stops)"))
def test_linear_contact_at_nan_position_gives_a_nan_grf():
    system, p = SYSTEMS["linear_one_body"]()
    _, grf, _ = call(compiled_functions(codegen.compile_system(system)), [NAN, 0.5], p, 2)
    assert math.isnan(grf)


@pytest.mark.parametrize("shoe", ["hard", "soft"])
def test_liu_nigg_generated_rhs_equals_hand_typed_reference(shoe):
    """Derivation + code generation against the LN equations typed in tests/reference_models.py."""
    model = ri.model("liu-nigg", shoe=shoe)
    compiled = codegen.compile_system(model.system())
    values = ref.ln_params(shoe)
    p_vec = np.array([(values | {f"v{i}_0": ref.LN_V0 for i in range(1, 5)})[n]
                      for n in compiled.param_names])
    f = ref.ln_rhs(values)
    rng = np.random.default_rng(2)
    for y in states(4, rng, n_random=100):
        dy, grf, _ = call(compiled_functions(compiled), y, p_vec, len(compiled.output_names))
        np.testing.assert_allclose(dy, f(0.0, y), rtol=1e-12, atol=1e-9, err_msg=f"y = {y}")
        assert grf == pytest.approx(ref.ln_ground_force_scalar(y[0], y[4], values),
                                    rel=1e-12, abs=1e-9), y


def test_shared_log_decided_once_for_the_three_functions():
    """A power shared in one function is shared in all three, so ``rhs``, ``grf``
    and ``outputs`` compute the same force to the bit (the GRF that ``simulate``
    reports is the force in the dynamics)."""
    x, v = sm.symbols("x v", real=True)
    k, b, c, d = sm.symbols("k b c d", real=True)
    force = k * sm.Max(0, x) ** b                 # one exponent of max(0, x) in the dynamics
    probe = c * sm.Max(0, x) ** d                 # another only in an output
    system = System(q=[x], u=[v], qdd=[-force], outputs={"grf": force, "probe": probe},
                    params=[k, b, c, d])
    source = codegen.generate_source(system)
    for name in ("rhs", "grf", "outputs"):
        body = source.split(f"def {name}(")[1].split("\ndef ")[0]
        assert "_powl(" in body and "_pow(" not in body, name
    for functions in (compiled_functions(codegen.compile_system(system)), pure_python(source)):
        rhs, grf, outputs = functions
        p = np.array([2e5, 1.38, 1.0, 0.75])
        for xv in np.linspace(1e-4, 0.02, 200):
            y = np.array([xv, 0.0])
            out, dy = np.empty(2), np.empty(2)
            outputs(y, p, out)
            rhs(0.0, y, p, dy)
            assert grf(y, p) == out[0] == -dy[1], xv
