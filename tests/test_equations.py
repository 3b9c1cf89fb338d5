"""The derived equations of motion against hand derivations, and the review's errata.

Every catalogue model's ``M, C, K, W`` (``M X'' + C X' + K X = W``) is typed
here by hand from Newton's law for each mass, from the topology in
``shared/notes/models.md`` and the review's text, independently of the
library's code, in the library's convention: ``x_i`` [m] downward from
touchdown, a compressed element pushes its upper body up and its lower body
down, linear ground springs/dampers in ``K``/``C``, nonlinear contact forces
``F_g``/``F_s`` [N] in ``W``, positive in compression.  The comparison is
exact: ``sm.simplify(A - B) == sm.zeros(n, n)``.

A second, independent derivation uses ``sympy.physics.mechanics``
(particles on a vertical axis, explicit force vectors, Kane's and
Lagrange's methods).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
import sympy as sm
from sympy.physics import mechanics as me

import runimpact as ri
from runimpact.book import errata as er
from runimpact.models import MSDModel


def S(names: str):
    """Real symbols, as the library makes them."""
    out = sm.symbols(names, real=True)
    return out if isinstance(out, tuple) else (out,)


def same(A, B) -> bool:
    """Exact symbolic equality of two matrices (False for different shapes)."""
    A, B = sm.Matrix(A), sm.Matrix(B)
    if A.shape != B.shape:
        return False
    return sm.simplify(A - B) == sm.zeros(*A.shape)


_EQ_CACHE: dict = {}


def equations(name):
    """``model(name).equations()``, derived once per test session."""
    if name not in _EQ_CACHE:
        _EQ_CACHE[name] = ri.model(name).equations()
    return _EQ_CACHE[name]


# --------------------------------------------------------------------------
# Hand derivations (Newton's law per mass, typed as matrices)
# --------------------------------------------------------------------------
def hand_hopping_1d():
    m, k, c, g = S("m k_ver c_ver g")
    # m x1'' = m g - k_ver x1 - c_ver x1'
    return dict(M=sm.Matrix([[m]]), C=sm.Matrix([[c]]), K=sm.Matrix([[k]]), W=sm.Matrix([m * g]))


def hand_spring_mass_2d():
    m, k, L0, th, g, x, y = S("m k_leg L0 theta0 g x1 x2")
    # foot at (L0 sin th, L0 cos th) from the touchdown position of the mass (y down);
    # r from foot to mass; leg force k (L0 - |r|) along r, compression only; weight m g down.
    rx, ry = x - L0 * sm.sin(th), y - L0 * sm.cos(th)
    length = sm.sqrt(rx ** 2 + ry ** 2)
    F = sm.Max(0, k * (L0 - length))
    return dict(M=sm.diag(m, m), C=sm.zeros(2, 2), K=sm.zeros(2, 2),
                W=sm.Matrix([F * rx / length, m * g + F * ry / length]))


def _two_body(gravity=True, c2=True):
    m1, m2, k1, k2, c1, c2s, g = S("m1 m2 k1 k2 c1 c2 g")
    c2s = c2s if c2 else 0
    # m1 x1'' = m1 g - k1 x1 - c1 x1' + k2 (x2 - x1) + c2 (x2' - x1')
    # m2 x2'' = m2 g - k2 (x2 - x1) - c2 (x2' - x1')
    return dict(M=sm.diag(m1, m2),
                C=sm.Matrix([[c1 + c2s, -c2s], [-c2s, c2s]]),
                K=sm.Matrix([[k1 + k2, -k2], [-k2, k2]]),
                W=sm.Matrix([m1 * g, m2 * g]) if gravity else sm.zeros(2, 1))


def hand_mizrahi_susak():
    return _two_body(gravity=False)          # review Table 1: no weights (library: gravity=False)


def hand_ozguven_berme():
    return _two_body()


def hand_derrick():
    return _two_body(c2=False)               # m1-m2 joined by the spring k2 only


def hand_kim():
    m1, m2, m3, k1, k2, k3, c1, c2, c3, g = S("m1 m2 m3 k1 k2 k3 c1 c2 c3 g")
    # ground -k1,c1- m1 -k2,c2- m2 -k3,c3- m3
    # m1 x1'' = m1 g - k1 x1 - c1 x1' + k2 (x2 - x1) + c2 (x2' - x1')
    # m2 x2'' = m2 g - k2 (x2 - x1) - c2 (x2' - x1') + k3 (x3 - x2) + c3 (x3' - x2')
    # m3 x3'' = m3 g - k3 (x3 - x2) - c3 (x3' - x2')
    return dict(M=sm.diag(m1, m2, m3),
                C=sm.Matrix([[c1 + c2, -c2, 0], [-c2, c2 + c3, -c3], [0, -c3, c3]]),
                K=sm.Matrix([[k1 + k2, -k2, 0], [-k2, k2 + k3, -k3], [0, -k3, k3]]),
                W=sm.Matrix([m1 * g, m2 * g, m3 * g]))


def hand_yue_mester_3():
    m1, m2, m34, k1, k2, k3, c1, c2, g, Fg = S("m1 m2 m34 k1 k2 k3 c1 c2 g F_g")
    # k1,c1: m1-m3; k2,c2: m1-m2; k3: m2-m3; F_g on m1
    # m1 x1'' = m1 g - F_g - k1 (x1 - x3) - c1 (x1' - x3') - k2 (x1 - x2) - c2 (x1' - x2')
    # m2 x2'' = m2 g + k2 (x1 - x2) + c2 (x1' - x2') - k3 (x2 - x3)
    # m34 x3'' = m34 g + k1 (x1 - x3) + c1 (x1' - x3') + k3 (x2 - x3)
    return dict(M=sm.diag(m1, m2, m34),
                C=sm.Matrix([[c1 + c2, -c2, -c1], [-c2, c2, 0], [-c1, 0, c1]]),
                K=sm.Matrix([[k1 + k2, -k2, -k1], [-k2, k2 + k3, -k3], [-k1, -k3, k1 + k3]]),
                W=sm.Matrix([m1 * g - Fg, m2 * g, m34 * g]))


def _ln_body():
    """LN body (models.md): k1,c1 m1-m3; k2,c2 m1-m2; k3 m2-m3; k4,k5,c4 m3-m4."""
    m1, m2, m3, m4, g = S("m1 m2 m3 m4 g")
    k1, k2, k3, k4, k5, c1, c2, c4 = S("k1 k2 k3 k4 k5 c1 c2 c4")
    # m1 x1'' = m1 g - Fg - k1(x1-x3) - k2(x1-x2) - c1(x1'-x3') - c2(x1'-x2')
    # m2 x2'' = m2 g + k2(x1-x2) - k3(x2-x3) + c2(x1'-x2')
    # m3 x3'' = m3 g + k1(x1-x3) + k3(x2-x3) - (k4+k5)(x3-x4) + c1(x1'-x3') - c4(x3'-x4')
    # m4 x4'' = m4 g + (k4+k5)(x3-x4) + c4(x3'-x4')
    M = sm.diag(m1, m2, m3, m4)
    C = sm.Matrix([[c1 + c2, -c2, -c1, 0],
                   [-c2, c2, 0, 0],
                   [-c1, 0, c1 + c4, -c4],
                   [0, 0, -c4, c4]])
    K = sm.Matrix([[k1 + k2, -k2, -k1, 0],
                   [-k2, k2 + k3, -k3, 0],
                   [-k1, -k3, k1 + k3 + k4 + k5, -(k4 + k5)],
                   [0, 0, -(k4 + k5), k4 + k5]])
    W = sm.Matrix([m1 * g, m2 * g, m3 * g, m4 * g])
    return M, C, K, W


def hand_liu_nigg():
    M, C, K, W = _ln_body()
    (Fg,) = S("F_g")
    return dict(M=M, C=C, K=K, W=W - sm.Matrix([Fg, 0, 0, 0]))


def hand_yue_mester_4():
    M, C, K, W = _ln_body()
    kp, cp = S("k_p c_p")
    # m1 on the stiff linear platform contact k_p, c_p
    return dict(M=M, C=C + sm.diag(cp, 0, 0, 0), K=K + sm.diag(kp, 0, 0, 0), W=W)


def hand_ly():
    M4, C4, K4, W4 = _ln_body()
    m5, ks, cs, Fs, g = S("m5 k_s c_s F_s g")
    # sole element F_s between m5 (below) and m1 (above), compression x1 - x5;
    # linear soil k_s, c_s under m5.
    # m1 x1'' = ... - F_s ;  m5 x5'' = m5 g + F_s - k_s x5 - c_s x5'
    M = sm.diag(M4, m5)
    C = sm.diag(C4, cs)
    K = sm.diag(K4, ks)
    W = sm.Matrix([W4[0] - Fs, W4[1], W4[2], W4[3], m5 * g + Fs])
    return dict(M=M, C=C, K=K, W=W)


def hand_klute_berge():
    m = S("m1 m2 m3 m4 m5")
    k2, k3, k4, k5, c2, c3, c4, c5, g, Fg = S("k2 k3 k4 k5 c2 c3 c4 c5 g F_g")
    # series chain: F_g on m1; k2,c2 m1-m2; k3,c3 m2-m3; k4,c4 m3-m4; k5,c5 m4-m5
    K = sm.Matrix([[k2, -k2, 0, 0, 0],
                   [-k2, k2 + k3, -k3, 0, 0],
                   [0, -k3, k3 + k4, -k4, 0],
                   [0, 0, -k4, k4 + k5, -k5],
                   [0, 0, 0, -k5, k5]])
    C = sm.Matrix([[c2, -c2, 0, 0, 0],
                   [-c2, c2 + c3, -c3, 0, 0],
                   [0, -c3, c3 + c4, -c4, 0],
                   [0, 0, -c4, c4 + c5, -c5],
                   [0, 0, 0, -c5, c5]])
    W = sm.Matrix([mi * g for mi in m]) - sm.Matrix([Fg, 0, 0, 0, 0])
    return dict(M=sm.diag(*m), C=C, K=K, W=W)


HAND = {
    "hopping-1d": hand_hopping_1d,
    "spring-mass-2d": hand_spring_mass_2d,
    "mizrahi-susak": hand_mizrahi_susak,
    "ozguven-berme": hand_ozguven_berme,
    "derrick": hand_derrick,
    "kim": hand_kim,
    "yue-mester-3": hand_yue_mester_3,
    "liu-nigg": hand_liu_nigg,
    "yue-mester-4": hand_yue_mester_4,
    "ly": hand_ly,
    "klute-berge": hand_klute_berge,
}

MSD = [n for n in HAND if isinstance(ri.model(n), MSDModel)]


def test_every_catalogue_model_has_a_hand_derivation():
    assert set(HAND) == set(ri.catalogue())


@pytest.mark.parametrize("name", list(HAND))
@pytest.mark.parametrize("matrix", ["M", "C", "K", "W"])
def test_hand_derivation_matches(name, matrix):
    eq = equations(name)
    hand = HAND[name]()[matrix]
    assert same(getattr(eq, matrix), hand), (
        f"{name}: derived {matrix} = {getattr(eq, matrix)} differs from the hand derivation {hand}")


@pytest.mark.parametrize("name", list(HAND))
def test_coordinates(name):
    eq = equations(name)
    n = eq.M.shape[0]
    assert list(eq.q) == list(S(" ".join(f"x{i}" for i in range(1, n + 1))))


@pytest.mark.parametrize("name", list(HAND))
@pytest.mark.parametrize("matrix", ["M", "C", "K", "W"])
def test_comparison_detects_a_perturbed_element(name, matrix):
    """The exact comparison fails when any single element is changed."""
    eq = equations(name)
    hand = HAND[name]()[matrix]
    (eps,) = S("epsilon")
    rows, cols = hand.shape
    for i in range(rows):
        for j in range(cols):
            wrong = hand.copy()
            wrong[i, j] += eps
            assert not same(getattr(eq, matrix), wrong), f"{name}: {matrix}[{i},{j}] + eps not detected"


def test_comparison_detects_a_dropped_term():
    """Dropping c4 from the LN C[3,3] (the review's misprint) is detected."""
    c1 = S("c1")[0]
    C = hand_liu_nigg()["C"]
    C[2, 2] = c1
    assert not same(equations("liu-nigg").C, C)


def test_comparison_detects_a_shape_change():
    assert not same(equations("kim").M, sm.diag(*S("m1 m2")))


# --------------------------------------------------------------------------
# Independent derivation with sympy.physics.mechanics
# --------------------------------------------------------------------------
# Topologies typed from models.md: (kind, parameter, lower, upper), bodies
# 0-based, None = ground.  "force" is a contact force symbol (compression
# positive).
TOPOLOGY = {
    "liu-nigg": (("m1", "m2", "m3", "m4"),
                 [("force", "F_g", None, 0),
                  ("spring", "k1", 0, 2), ("damper", "c1", 0, 2),
                  ("spring", "k2", 0, 1), ("damper", "c2", 0, 1),
                  ("spring", "k3", 1, 2),
                  ("spring", "k4", 2, 3), ("spring", "k5", 2, 3), ("damper", "c4", 2, 3)]),
    "ly": (("m1", "m2", "m3", "m4", "m5"),
           [("spring", "k_s", None, 4), ("damper", "c_s", None, 4),
            ("force", "F_s", 4, 0),
            ("spring", "k1", 0, 2), ("damper", "c1", 0, 2),
            ("spring", "k2", 0, 1), ("damper", "c2", 0, 1),
            ("spring", "k3", 1, 2),
            ("spring", "k4", 2, 3), ("spring", "k5", 2, 3), ("damper", "c4", 2, 3)]),
    "kim": (("m1", "m2", "m3"),
            [("spring", "k1", None, 0), ("damper", "c1", None, 0),
             ("spring", "k2", 0, 1), ("damper", "c2", 0, 1),
             ("spring", "k3", 1, 2), ("damper", "c3", 1, 2)]),
    "klute-berge": (("m1", "m2", "m3", "m4", "m5"),
                    [("force", "F_g", None, 0)]
                    + [(kind, f"{p}{i}", i - 2, i - 1) for i in range(2, 6)
                       for kind, p in (("spring", "k"), ("damper", "c"))]),
}


def mechanics_equations(bodies, elements, method):
    """M, C, K, W from sympy.physics.mechanics (Kane or Lagrange).

    Particles move along N.x, which points down; each element's force
    vectors are written explicitly: a compressed element (compression
    x_upper - x_lower) pushes the upper particle up (-N.x) and the lower one
    down (+N.x).
    """
    n = len(bodies)
    q = me.dynamicsymbols(f"q1:{n + 1}")
    u = me.dynamicsymbols(f"u1:{n + 1}")
    masses = [S(b)[0] for b in bodies]
    (g,) = S("g")
    N = me.ReferenceFrame("N")
    O = me.Point("O")
    O.set_vel(N, 0)
    rate = u if method == "kane" else [qi.diff(me.dynamicsymbols._t) for qi in q]
    points = []
    for i in range(n):
        P = O.locatenew(f"P{i + 1}", q[i] * N.x)
        P.set_vel(N, rate[i] * N.x)
        points.append(P)
    particles = [me.Particle(f"B{i + 1}", P, m) for i, (P, m) in enumerate(zip(points, masses))]
    loads = [(P, m * g * N.x) for P, m in zip(points, masses)]
    for kind, name, lo, up in elements:
        par = S(name)[0]
        x_lo = 0 if lo is None else q[lo]
        v_lo = 0 if lo is None else rate[lo]
        F = {"spring": par * (q[up] - x_lo), "damper": par * (rate[up] - v_lo), "force": par}[kind]
        loads.append((points[up], -F * N.x))
        if lo is not None:
            loads.append((points[lo], F * N.x))
    if method == "kane":
        km = me.KanesMethod(N, q_ind=q, u_ind=u, kd_eqs=[qi.diff() - ui for qi, ui in zip(q, u)])
        km.kanes_equations(particles, loads)
        Mass, forcing = km.mass_matrix, km.forcing
    else:
        lm = me.LagrangesMethod(me.Lagrangian(N, *particles), q, forcelist=loads, frame=N)
        lm.form_lagranges_equations()
        Mass, forcing = lm.mass_matrix, lm.forcing
    x = list(S(" ".join(f"x{i}" for i in range(1, n + 1))))
    v = list(S(" ".join(f"v{i}" for i in range(1, n + 1))))
    to_plain = dict(zip(rate, v))
    forcing = forcing.subs(to_plain).subs(dict(zip(q, x)))
    Mass = Mass.subs(to_plain).subs(dict(zip(q, x)))
    C = -forcing.jacobian(v)
    K = -forcing.jacobian(x)
    W = (forcing + C * sm.Matrix(v) + K * sm.Matrix(x)).applyfunc(sm.expand)
    return dict(M=Mass, C=C, K=K, W=W)


@pytest.mark.parametrize("method", ["kane", "lagrange"])
@pytest.mark.parametrize("name", list(TOPOLOGY))
def test_mechanics_derivation_matches(name, method):
    bodies, elements = TOPOLOGY[name]
    mech = mechanics_equations(bodies, elements, method)
    eq = equations(name)
    for matrix in ("M", "C", "K", "W"):
        assert same(getattr(eq, matrix), mech[matrix]), (
            f"{name} ({method}): {matrix} derived {getattr(eq, matrix)} vs mechanics {mech[matrix]}")


def test_mechanics_derivation_detects_a_wrong_topology():
    """Moving LN's k3 to join m2 and m4 changes K, and the comparison sees it."""
    bodies, elements = TOPOLOGY["liu-nigg"]
    wrong = [("spring", "k3", 1, 3) if e[1] == "k3" else e for e in elements]
    mech = mechanics_equations(bodies, wrong, "kane")
    assert same(equations("liu-nigg").M, mech["M"])
    assert not same(equations("liu-nigg").K, mech["K"])


# --------------------------------------------------------------------------
# Structure: symmetry, positive semi-definite stiffness
# --------------------------------------------------------------------------
def is_symmetric(A) -> bool:
    return same(A, A.T)


@pytest.mark.parametrize("name", MSD)
def test_msd_matrices_are_symmetric(name):
    eq = equations(name)
    for matrix in ("M", "C", "K"):
        assert is_symmetric(getattr(eq, matrix)), f"{name}: {matrix} is not symmetric"


def test_symmetry_check_can_fail():
    assert not is_symmetric(sm.Matrix([[1, 2], [0, 1]]))


def numeric(model, A) -> np.ndarray:
    vals = {model.symbol(k): v for k, v in model.params.items() if v is not None}
    N = A.subs(vals)
    assert not N.free_symbols, f"{model.name}: unresolved symbols {N.free_symbols}"
    return np.array(N.tolist(), dtype=float)


def is_psd(A: np.ndarray, rtol=1e-10) -> bool:
    w = np.linalg.eigvalsh(0.5 * (A + A.T))
    return bool(w.min() >= -rtol * max(1.0, np.abs(w).max()))


@pytest.mark.parametrize("name", MSD)
def test_stiffness_is_positive_semidefinite(name):
    m = ri.model(name)
    assert is_psd(numeric(m, equations(name).K))


@pytest.mark.parametrize("name", MSD)
def test_damping_and_mass_are_positive_semidefinite(name):
    m = ri.model(name)
    eq = equations(name)
    assert is_psd(numeric(m, eq.M))
    if all(m.params[s.name] is not None for s in eq.C.free_symbols):
        assert is_psd(numeric(m, eq.C))


def test_free_chain_stiffness_is_singular():
    """Klute & Berge have no linear ground spring: K has a rigid-body mode."""
    m = ri.model("klute-berge")
    K = numeric(m, equations("klute-berge").K)
    w = np.linalg.eigvalsh(K)
    assert abs(w[0]) < 1e-9 * w[-1]
    assert np.allclose(K @ np.ones(5), 0.0)


def test_psd_check_can_fail():
    assert not is_psd(np.array([[1.0, 2.0], [2.0, 1.0]]))


def test_negative_stiffness_is_refused():
    with pytest.raises(ValueError, match="k3"):
        ri.model("liu-nigg", k3=-1.0)


# --------------------------------------------------------------------------
# The 2-D spring-mass model reduces to 1-D hopping
# --------------------------------------------------------------------------
def _slip_vertical(theta0):
    slip = ri.model("spring-mass-2d")
    eq = equations("spring-mass-2d")
    y, r, k = sm.Symbol("y", positive=True), sm.Symbol("r", positive=True), sm.Symbol("k", positive=True)
    sym = slip.symbol
    W = eq.W.subs({sym("theta0"): theta0, eq.q[0]: 0})
    # compression y > 0 with the leg still shorter than L0 = y + r
    W = W.subs(sym("L0"), y + r).subs({eq.q[1]: y, sym("k_leg"): k})
    return eq, W, y, k


def test_spring_mass_2d_reduces_to_hopping_at_vertical_leg():
    eq, W, y, k = _slip_vertical(0)
    hop = equations("hopping-1d")
    m, g, k_ver, c_ver = S("m g k_ver c_ver")
    assert same(eq.M[1, 1:2], hop.M)
    assert sm.simplify(W[0]) == 0                       # no horizontal force
    # vertical: m y'' = m g - k y, i.e. hopping with k_ver = k, c_ver = 0
    hop_rhs = (hop.W - hop.C * sm.Matrix([0]) - hop.K * sm.Matrix([y]))[0]
    assert sm.simplify(W[1] - hop_rhs.subs(k_ver, k)) == 0
    assert sm.simplify(W[1] - (m * g - k * y)) == 0
    assert er._slip_reduces_to_eq3(ri.model("spring-mass-2d"))


def test_spring_mass_2d_does_not_reduce_for_an_inclined_leg():
    eq, W, y, k = _slip_vertical(sm.Rational(1, 3))
    m, g = S("m g")
    assert sm.simplify(W[1] - (m * g - k * y)) != 0


def test_spring_mass_2d_matches_hopping_numerically():
    """Along a vertical leg the 2-D acceleration equals the 1-D one, incl. flight (F = 0)."""
    slip = ri.model("spring-mass-2d", theta0=0.0)
    hop = ri.model("hopping-1d").with_params(k_ver=slip.params["k_leg"], m=slip.params["m"])
    eq2, eq1 = slip.equations(), hop.equations()
    vals2 = {slip.symbol(k): v for k, v in slip.params.items()}
    vals1 = {hop.symbol(k): v for k, v in hop.params.items()}
    for yv in (0.0, 0.01, 0.05, 0.2):
        W2 = eq2.W.subs(vals2).subs({eq2.q[0]: 0.0, eq2.q[1]: yv})
        a2 = float(W2[1]) / slip.params["m"]
        a1 = float(((eq1.W - eq1.K * sm.Matrix([yv])).subs(vals1))[0]) / hop.params["m"]
        assert a2 == pytest.approx(a1, rel=1e-12, abs=1e-9)


# --------------------------------------------------------------------------
# The review's printed matrices and errata()
# --------------------------------------------------------------------------
SEED = Path(__file__).resolve().parents[1].parent / "shared" / "seeds" / "nikooyan-zadpoor-2011-msd-review.txt"


@pytest.fixture(scope="module")
def records():
    return er.errata()


def _cells(records, model, matrix, kind):
    return {(e.row, e.col) for e in records if e.model == model and e.matrix == matrix and e.kind == kind}


def test_printed_models_are_catalogue_models_with_derived_shapes():
    for name, p in er.PRINTED.items():
        assert name in ri.catalogue()
        eq = equations(name)
        for matrix in ("M", "C", "K", "W"):
            pm = p.matrix(matrix)
            assert pm.shape == getattr(eq, matrix).shape, (name, matrix)
            assert pm.readable.shape == pm.shape
            # unreadable cells hold NaN, readable ones a finite expression
            for (i, j), ok in np.ndenumerate(pm.readable):
                assert (pm.value[i, j] is sm.nan) != bool(ok), (name, matrix, i, j)


def test_every_table1_model_is_transcribed():
    table1 = {"mizrahi-susak", "ozguven-berme", "derrick", "kim", "yue-mester-3", "liu-nigg",
              "yue-mester-4", "ly", "klute-berge"}
    assert table1 | {"hopping-1d"} == set(er.PRINTED)


@pytest.mark.skipif(not SEED.exists(), reason="the seed text of the review is not beside the repo")
def test_printed_ocr_text_is_verbatim_from_the_seed():
    text = SEED.read_text()
    for name, p in er.PRINTED.items():
        for matrix in ("M", "C", "K", "W"):
            ocr = p.matrix(matrix).ocr
            assert ocr and ocr in text, f"{name} {matrix}: OCR text not found in the seed"


def test_ln_damping_differs_exactly_where_claimed(records):
    """LN C: the review prints c1 for C[3,3] (derived c1 + c4) and 0 for C[1,3] (derived -c1)."""
    assert _cells(records, "liu-nigg", "C", "erratum") == {(1, 3), (3, 3)}
    c1, c4 = S("c1 c4")
    eq = equations("liu-nigg")
    p = er.printed("liu-nigg").C.value
    assert p[2, 2] == c1 and eq.C[2, 2] == c1 + c4
    assert p[0, 2] == 0 and eq.C[0, 2] == -c1
    # Yue & Mester's Fig 5(b), the same body, prints c1 + c4 in that cell
    assert er.printed("yue-mester-4").C.value[2, 2] == c1 + c4
    assert _cells(records, "yue-mester-4", "C", "erratum") == {(1, 3)}
    # every other readable cell of LN agrees
    for matrix in ("M", "K", "W"):
        assert _cells(records, "liu-nigg", matrix, "erratum") == set()
        assert _cells(records, "liu-nigg", matrix, "convention") == set()


def test_every_readable_cell_agrees_or_is_reported(records):
    reported = {(e.model, e.matrix, e.row, e.col) for e in records}
    for name, p in er.PRINTED.items():
        eq = equations(name)
        for matrix in ("M", "C", "K", "W"):
            pm, d = p.matrix(matrix), getattr(eq, matrix)
            for (i, j), ok in np.ndenumerate(pm.readable):
                key = (name, matrix, i + 1, j + 1)
                if not ok:
                    assert key in reported
                elif sm.simplify(pm.value[i, j] - d[i, j]) != 0:
                    assert key in reported, key
                else:
                    assert key not in reported, key


def test_cell_notes_are_used(records):
    """Every cell claimed as an erratum in the transcription is reported as one."""
    for name, p in er.PRINTED.items():
        for (matrix, i, j) in p.cell_notes:
            assert (i, j) in _cells(records, name, matrix, "erratum"), (name, matrix, i, j)


def test_conventions(records):
    conv = {(e.model, e.matrix, e.row, e.col) for e in records if e.kind == "convention"}
    # Ly: the review's F_s is negative in compression, F_g = -k_s x5 in W
    assert ("ly", "W", 1, 1) in conv and ("ly", "W", 5, 1) in conv
    Fs = S("F_s")[0]
    assert er.printed("ly").W.value[0] - equations("ly").W[0] == 2 * Fs
    assert ("yue-mester-3", "M", 3, 3) in conv
    assert ("yue-mester-4", "K", 1, 1) in conv and ("yue-mester-4", "C", 1, 1) in conv
    assert ("hopping-1d", "C", 1, 1) in conv


def test_klute_berge_stiffness_rows_shifted(records):
    assert _cells(records, "klute-berge", "K", "erratum") == {(2, 1), (2, 2), (2, 3),
                                                             (3, 1), (3, 2), (3, 3), (3, 4)}
    assert _cells(records, "klute-berge", "C", "erratum") == set()


def test_only_claimed_cell_errata(records):
    cells = {(e.model, e.matrix) for e in records
             if e.kind == "erratum" and e.matrix in ("M", "C", "K", "W") and e.col is not None}
    assert cells == {("liu-nigg", "C"), ("yue-mester-4", "C"), ("ly", "C"), ("klute-berge", "K")}


def test_known_errata_are_listed(records):
    def has(model, matrix_part, kind="erratum"):
        return any(e.model == model and matrix_part in e.matrix and e.kind == kind for e in records)

    assert has("hopping-1d", "eq (2)")                      # k_leg label for k_ver
    assert has("hopping-1d", "text")                        # inverted stiffness sentence
    assert has("spring-mass-2d", "eq (3)")                  # 1-D equation for a 2-D model
    assert has("mizrahi-susak", "Table 2")                  # masses probably swapped
    assert has("derrick", "GRF")                            # original's sign error
    assert has("kim", "Table 2")                            # k1 = 0.05 kN/m
    assert has("liu-nigg", "Nigg & Liu 1999")               # prose swaps m2 / m3
    assert has("ly", "K")                                   # K row 3 misplaced 0
    assert has("ly", "Table 3", "convention")               # F_s with a leading minus
    assert has("ozguven-berme", "text")                     # upper/lower swapped in prose
    assert _cells(records, "ly", "K", "erratum") == {(3, None)}


def test_text_errata_evidence_is_computed(records):
    kim = next(e for e in records if e.model == "kim" and e.matrix == "Table 2")
    p = ri.model("kim").params
    sag = (p["m1"] + p["m2"] + p["m3"]) * p["g"] / p["k1"]
    assert f"{sag:.1f} m" in kim.derived
    ms = [e for e in records if e.model == "mizrahi-susak" and e.matrix == "Table 2"]
    assert len(ms) == 2 and "m1 = 10.3 kg" in ms[0].derived


def test_errata_detects_an_injected_misprint():
    """A wrong readable entry in a transcription is reported as an erratum."""
    p = er.printed("kim")
    bad_rows = [list(r) for r in p.K.rows]
    bad_rows[1][1] = "k2"                                      # drop k3 from K[2,2]
    bad = dataclasses.replace(p, K=dataclasses.replace(p.K, rows=tuple(map(tuple, bad_rows))))
    recs = er.errata(printed={"kim": bad}, models=["kim"], kinds=["erratum"])
    cells = {(e.matrix, e.row, e.col) for e in recs if e.matrix == "K"}
    assert cells == {("K", 2, 2)}
    assert er.errata(models=["kim"], kinds=["erratum"]) and not any(
        e.matrix == "K" for e in er.errata(models=["kim"], kinds=["erratum"]))


def test_errata_garbled_cells_have_no_printed_value(records):
    garbled = [e for e in records if e.kind == "OCR-garbled"]
    assert garbled and all(e.printed is None and e.note for e in garbled)
    # Mizrahi & Susak's W cannot be read (W = 0 or the weights)
    assert _cells(records, "mizrahi-susak", "W", "OCR-garbled") == {(1, 1), (2, 1)}


def test_errata_arguments_are_validated():
    with pytest.raises(ValueError, match="kind"):
        er.errata(kinds=["typo"])
    with pytest.raises(KeyError, match="no equations"):
        er.printed("spring-mass-3d")
    with pytest.raises(ValueError, match="kind"):
        er.Erratum("kim", "K", 1, 1, None, None, "oops", "")


def test_erratum_as_dict():
    e = er.Erratum("liu-nigg", "C", 3, 3, S("c1")[0], sum(S("c1 c4")), "erratum", "note")
    assert e.as_dict() == {"model": "liu-nigg", "cell": "C[3, 3]", "printed": "c1",
                           "derived": "c1 + c4", "kind": "erratum", "note": "note"}
