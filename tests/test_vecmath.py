"""Tests of the vector exp/log rows and of the staged (batch) GRF that sweeps use.

Known answers:

- ``vecmath.exp_rows``/``log_rows`` against ``math.exp``/``math.log``: within
  4 units in the last place for finite results, the same special values
  (0, infinities, NaN) exactly, and each number's result independent of its
  position in the row;
- with the scalar fallback (``RUNIMPACT_VECTOR_MATH=scalar``, in a child
  process) the functions, every catalogue model's ``grf_batch`` and a
  sweep's GRF are the scalar code's numbers, bit for bit;
- every catalogue model's ``grf_batch`` against its ``grf`` on random states
  and on the edge cases of contact (x = 0, x < 0, NaN, infinities): the same
  numbers to 1e-13 of the largest force of the sample, bit for bit for the
  models whose laws have no shared powers, and the same NaN/zero pattern;
- the staged source of Liu & Nigg's law takes one vector ``log`` and two
  vector ``exp`` passes (the costs the module docstring counts).
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
import textwrap

import numba
import numpy as np
import pytest

import runimpact as ri
from runimpact import vecmath
from runimpact.catalogue import catalogue
from runimpact.simulate import compiled


@numba.njit
def _exp(x, out, m):
    vecmath.exp_rows(x, out, m)


@numba.njit
def _log(x, out, m):
    vecmath.log_rows(x, out, m)


def _padded(values):
    x = np.ones(vecmath.padded(len(values)))
    x[:len(values)] = values
    return x


SPECIAL = [0.0, -0.0, 1.0, -1.0, math.inf, -math.inf, math.nan, 5e-324, 2.2e-308, 1e-300,
           1e300, 709.0, 709.8, 710.0, -745.0, -746.0, 1e-17, -1e-17]


def _ulps(a, b):
    """|a - b| in units of the last place of b (0 where both are the same non-finite value)."""
    same = (a == b) | (np.isnan(a) & np.isnan(b))
    d = np.where(same, 0.0, np.abs(a - b) / np.spacing(np.abs(np.where(same, 1.0, b))))
    return d


@pytest.mark.parametrize("which", ["exp", "log"])
def test_rows_agree_with_math_to_a_few_units_in_the_last_place(which):
    rng = np.random.default_rng(3)
    if which == "exp":
        values = np.r_[rng.uniform(-20, 20, 2000), rng.uniform(-745, 709, 500), SPECIAL]
        f, ref = _exp, np.exp
    else:
        values = np.r_[rng.uniform(0, 2, 2000), 10.0 ** rng.uniform(-300, 300, 500), SPECIAL]
        f, ref = _log, np.log
    x = _padded(values)
    out = np.full_like(x, -7.0)
    f(x, out, len(values))
    with np.errstate(all="ignore"):
        want = ref(values)
    got = out[:len(values)]
    finite = np.isfinite(want)
    assert np.array_equal(np.isnan(got), np.isnan(want))
    assert np.array_equal(got[~finite & ~np.isnan(want)], want[~finite & ~np.isnan(want)])
    assert _ulps(got[finite], want[finite]).max() <= 4, vecmath.BACKEND
    # The same number gives the same result wherever it stands in a row.
    for shift in (1, 3, 5):
        y = _padded(np.r_[np.full(shift, 0.5), values])
        o = np.empty_like(y)
        f(y, o, len(values) + shift)
        assert np.array_equal(o[shift:shift + len(values)], got, equal_nan=True)
    # In place (out is x) is the same.
    f(x, x, len(values))
    assert np.array_equal(x[:len(values)], got, equal_nan=True)


def test_padded_rounds_up_to_the_width():
    w = vecmath.WIDTH
    assert [vecmath.padded(m) for m in (0, 1, w, w + 1)] == [0, w, w, 2 * w]
    assert vecmath.BACKEND == "scalar" or vecmath.BACKEND.startswith("libmvec")


def _states(n_q, rng, n_random=400):
    q = rng.uniform(-0.02, 0.05, (n_random, n_q))
    u = rng.uniform(-2.0, 2.0, (n_random, n_q))
    rows = [np.hstack([q, u])]
    for x, v in [(0.0, 0.5), (0.0, 0.0), (-0.0, -0.5), (-0.01, 0.5), (0.01, -0.9), (0.03, 0.0),
                 (math.nan, 0.5), (0.01, math.nan), (math.inf, 0.1), (-math.inf, 0.1),
                 (1e-300, 1.0), (5e-324, 0.2), (1e3, 1.0)]:
        rows.append(np.r_[np.full(n_q, x), np.full(n_q, v)][None, :])
    return np.ascontiguousarray(np.vstack(rows))


@pytest.mark.parametrize("name", catalogue())
def test_grf_batch_equals_grf_for_every_catalogue_model(name):
    model = ri.model(name)
    c = compiled(model)
    p = np.array([model.params[k] for k in c.param_names], dtype=float)
    Y = _states(c.n_state // 2, np.random.default_rng(11))
    m = Y.shape[0]
    work = np.full((max(1, c.batch_rows), vecmath.padded(m)), 1.0)
    got = np.full(m, -1.0)
    Yc = np.ascontiguousarray(Y[:, list(c.grf_columns)].T)     # the entries the GRF reads
    c.grf_batch(Yc, p, got, m, work)
    want = np.array([c.grf(Y[i], p) for i in range(m)])
    assert np.array_equal(np.isnan(got), np.isnan(want))
    assert np.array_equal(got == 0.0, want == 0.0)
    assert np.array_equal(np.isinf(got), np.isinf(want))
    ok = np.isfinite(want)
    scale = max(1.0, np.max(np.abs(want[ok])))
    assert np.max(np.abs(got[ok] - want[ok])) <= 1e-13 * scale
    if c.batch_rows == 0 or vecmath.WIDTH == 1:
        assert np.array_equal(got, want, equal_nan=True)     # the same operations, bit for bit
    # Rows beyond m are left alone.
    short = np.full(m, -1.0)
    c.grf_batch(Yc, p, short, m - 3, work)
    assert np.all(short[m - 3:] == -1.0)
    assert np.array_equal(short[:m - 3], got[:m - 3], equal_nan=True)


def test_liu_nigg_batch_takes_one_log_and_two_exp_passes():
    c = compiled(ri.model("liu-nigg"))
    assert c.batch_rows >= 3
    assert c.batch_source.count("_vlog_rows(") == 1
    assert c.batch_source.count("_vexp_rows(") == 2
    # three levels, the last also run exactly for the rows its fast loop flags
    # (after a loop that counts them, and only if there are any)
    assert c.batch_source.count("for i in range(m):") == 5
    assert c.batch_source.count("if _nf > 0:") == 1
    body = c.batch_source[c.batch_source.index("def grf_batch"):]
    assert body.count("_powlvf(") == 2 and body.count("_powlv(") == 2
    # A model without shared powers is one loop and no vector pass.
    one = compiled(ri.model("hopping-1d"))
    assert one.batch_rows == 0 and "_v" not in one.batch_source
    assert one.batch_source.count("for i in range(m):") == 1


_SCALAR_CHILD = textwrap.dedent("""
    import math
    import numpy as np
    import numba
    import runimpact as ri
    from runimpact import vecmath
    from runimpact.catalogue import catalogue
    from runimpact.simulate import compiled
    assert vecmath.WIDTH == 1 and vecmath.BACKEND == "scalar", vecmath.BACKEND

    @numba.njit
    def e(x, o, m):
        vecmath.exp_rows(x, o, m)

    x = np.linspace(-30, 30, 101)
    o = np.empty_like(x)
    e(x, o, 101)
    assert all(o[i] == math.exp(x[i]) for i in range(101))
    rng = np.random.default_rng(5)
    for name in catalogue():
        model = ri.model(name)
        c = compiled(model)
        p = np.array([model.params[k] for k in c.param_names], dtype=float)
        n = c.n_state // 2
        Y = np.ascontiguousarray(np.hstack([rng.uniform(-0.02, 0.05, (300, n)),
                                            rng.uniform(-2, 2, (300, n))]))
        w = np.ones((max(1, c.batch_rows), 300))
        g = np.empty(300)
        c.grf_batch(np.ascontiguousarray(Y[:, list(c.grf_columns)].T), p, g, 300, w)
        assert np.array_equal(g, [c.grf(Y[i], p) for i in range(300)], equal_nan=True), name
    ln = ri.model("liu-nigg", shoe="hard", v0=0.6)
    sw = ri.sweep(ln, {"k1": [4e3, 6e3, 9e3], "c1": [200.0, 300.0, 800.0]}, 0.3)
    for i, (k1, c1) in enumerate([(4e3, 200.0), (6e3, 300.0), (9e3, 800.0)]):
        r = ri.simulate(ln, 0.3, params={"k1": k1, "c1": c1})
        assert np.array_equal(sw.grf[i, :r.t.size], r.grf), i
    check_lanes(same_bits=True)
    check_staged_odd_laws()
    print("scalar fallback: same bits")
""")

# Runs a sweep integrates together (the lane kernel) against one at a time.
_LANES = textwrap.dedent("""
    import sys
    import numpy as np
    import runimpact as ri
    SIM = sys.modules["runimpact.simulate"]


    def _sweeps(model, params, t_end, **kw):
        # (each sweep's largest coordinates, Y_max, kept as sweep.y_max: the
        # lane kernel skips rows that cannot raise them)
        out = []
        default, local = SIM.SWEEP_LANES, SIM._local_sweep

        def spy(c, Y0, P, run, S, G, Y_max, M, info, progress):
            local(c, Y0, P, run, S, G, Y_max, M, info, progress)
            kept.append(Y_max.copy())

        for lanes in (1, default, 5):
            SIM.SWEEP_LANES, SIM._local_sweep, kept = lanes, spy, []
            try:
                out.append(ri.sweep(model, params, t_end, errors="ignore", **kw))
                out[-1].y_max = kept[0]
            finally:
                SIM.SWEEP_LANES, SIM._local_sweep = default, local
        return out


    def check_lanes(same_bits):
        rng = np.random.default_rng(8)
        ln = ri.model("liu-nigg", shoe="hard", v0=0.6)
        n = 67                          # more than the lanes, not a multiple of them
        sets = {"k1": rng.uniform(1e3, 2e4, n), "c1": rng.uniform(100.0, 1000.0, n),
                "k2": rng.uniform(1e3, 2e4, n), "c2": rng.uniform(100.0, 1000.0, n)}
        cases = [
            (ln, sets, 0.3, dict(deceleration="m1")),
            (ln, sets, 0.3, dict(keep_states=True, keep_grf=False)),
            (ln, {k: v[:3] for k, v in sets.items()}, 0.3, dict(stop_at_takeoff=False)),
            (ln, sets, 0.3, dict(max_steps=40)),                     # every run fails (-1)
            (ln, sets, 0.3, dict(max_steps=340, keep_grf=False)),  # about half fail (-1)
            (ln, {k: v[:9] for k, v in sets.items()}, 0.02, dict(h_max=2e-5)),  # h_max << dt
            (ln, {"k1": [6e3, 5e4], "c1": [300.0, 1e5]}, 0.05, dict(dt=1e-3)),
            (ri.model("kim"), {"k1": rng.uniform(2e4, 6e4, 9)}, 0.3, {}),
            (ri.model("hopping-1d"), {"k_ver": rng.uniform(1e4, 4e4, 9)}, 0.5,
             dict(deceleration="m1")),
            (ri.model("klute-berge"), {"k3": ri.model("klute-berge").params["k3"]
                                       * rng.uniform(0.8, 1.2, 7)}, 0.3, {}),
        ]
        from runimpact.simulate import compiled
        for model, params, t_end, kw in cases:
            one, *others = _sweeps(model, params, t_end, **kw)
            if kw.get("max_steps") == 340:
                # (runs that fail beside runs that end in the same lanes)
                assert set(one.status.tolist()) == {-1, 0}, one.status
            # From 2 lanes on, the lane count changes no bit (each lane computes
            # only its own run), vector functions or not.
            a, b = others
            for x, y in [(a.measures[k], b.measures[k]) for k in a.measures] + [
                    (a.grf, b.grf), (a.states, b.states), (a.y_max, b.y_max),
                    (a.status, b.status), (a.nfev, b.nfev)]:
                assert (x is None and y is None) or np.array_equal(x, y, equal_nan=True), \
                    (model.name, kw)
            c = compiled(model)
            # Without shared powers no vector function is called: the same bits.
            exact = same_bits or (c.batch_rows == 0 and c.lanes_rows == 0)
            if model.name == "klute-berge" and not exact:
                # A stiff law (k2 = 1e8 N/m with |v|^e): the vector functions'
                # last-place differences change some accept/reject decisions,
                # so the step counts may differ; the measures agree to the
                # integrator's accuracy.
                for other in others:
                    assert np.array_equal(one.status, other.status)
                    for k in one.measures:
                        a, b = one.measures[k], other.measures[k]
                        assert np.array_equal(np.isnan(a), np.isnan(b)), k
                        ok = ~np.isnan(a)
                        assert np.all(np.abs(a[ok] - b[ok]) <= 1e-7 * np.abs(a[ok]) + 1e-12), k
                continue
            for other in others:
                assert np.array_equal(one.status, other.status), (model.name, kw)
                assert np.array_equal(one.nfev, other.nfev), (model.name, kw)
                assert np.array_equal(one.n_valid, other.n_valid), (model.name, kw)
                pairs = [(one.measures[k], other.measures[k]) for k in one.measures]
                if one.grf is not None:
                    pairs.append((one.grf, other.grf))
                if one.states is not None:
                    pairs.append((one.states, other.states))
                pairs.append((one.y_max, other.y_max))
                for a, b in pairs:
                    assert np.array_equal(np.isnan(a), np.isnan(b)), (model.name, kw)
                    if exact:
                        assert np.array_equal(a, b, equal_nan=True), (model.name, kw)
                    else:
                        ok = np.isfinite(a)
                        assert np.array_equal(a[~ok], b[~ok], equal_nan=True), (model.name, kw)
                        scale = max(1.0, float(np.max(np.abs(a[ok])))) if ok.any() else 1.0
                        assert np.max(np.abs(a[ok] - b[ok]), initial=0.0) <= 1e-12 * scale, \
                            (model.name, kw)
        return True


    def check_staged_odd_laws(scalar=True):
        # The staged functions against grf/rhs on laws unlike the catalogue's.
        import math
        import sympy as sm
        from runimpact import codegen, vecmath
        from runimpact.models import System
        x1, x2, v1, v2 = sm.symbols("x1 x2 v1 v2", real=True)
        p = sm.symbols("k c a b d e m g", real=True)
        k, c, a, b, d, e, m, g = p
        pos = sm.Max(0, -x1)
        laws = [sm.Piecewise((k * pos + c * v1, x1 < 0), (0, True)),
                a * pos ** b + c * sm.sign(v1) * sm.Abs(v1) ** e * pos ** d,
                sm.Min(sm.Max(0, a * pos ** b - c * v1 * pos ** d), 1e6),
                a * pos ** (sm.Float(1.5) * b) + c * pos ** b,        # a scaled exponent
                a * pos ** (b * d) + c * pos ** e + k * pos ** (b + d),
                a * pos ** b + c * pos ** d + k * sm.Abs(x2) ** b + k * sm.Abs(x2) ** d,
                # a plain base (recomputed by each loop that reads it) under
                # shared powers, and in a product of the first loop
                a * (x2 - x1) ** b + c * (x2 - x1) ** d + k * (x2 - x1) * v1 * v2,
                k * 1.0 + c]                                          # no state
        rng = np.random.default_rng(0)
        Y = np.hstack([rng.uniform(-0.03, 0.01, (200, 2)), rng.uniform(-2, 2, (200, 2))])
        Y = np.ascontiguousarray(np.vstack([Y, [[0.0, 0, 0, 0], [math.nan, 0, 1, 0],
                                                [-math.inf, 0, 1, 0], [-5e-324, 0, 0.5, 1]]]))
        n = Y.shape[0]
        par = np.array([3e4, 500.0, 1e6, 1.38, 0.75, 2.0, 6.0, 9.81])
        P = np.tile(par, (n, 1))
        P[:, 3] *= rng.uniform(0.5, 1.5, n)
        for law in laws:
            cs = codegen.compile_system(System(
                q=[x1, x2], u=[v1, v2], qdd=[g - (law + k * (x1 - x2)) / m, g + k * (x1 - x2) / m],
                outputs={"grf": law}, params=list(p)))
            want_g = np.array([cs.grf(Y[i], P[i]) for i in range(n)])
            want_d = np.empty((n, 4))
            for i in range(n):
                cs.rhs(0.0, Y[i], np.ascontiguousarray(P[i]), want_d[i])
            wk = np.ones((max(1, cs.batch_rows, cs.lanes_rows, cs.grf_lanes_rows),
                          vecmath.padded(n)))
            Yc = np.ascontiguousarray(Y[:, list(cs.grf_columns)].T).reshape(len(cs.grf_columns), n)
            one_p = np.full(n, np.nan)
            cs.grf_batch(Yc, par, one_p, n, wk)
            want_1 = np.array([cs.grf(Y[i], par) for i in range(n)])
            gl = np.full(n, np.nan)
            cs.grf_lanes(np.ascontiguousarray(Y.T), np.ascontiguousarray(P.T), gl, n, wk)
            dl = np.full((4, n), np.nan)
            cs.rhs_lanes(np.zeros(n), np.ascontiguousarray(Y.T), np.ascontiguousarray(P.T), dl, n,
                         wk)
            for got, want in ((one_p, want_1), (gl, want_g), (dl.T, want_d)):
                assert np.array_equal(np.isnan(got), np.isnan(want)), law
                if scalar:
                    assert np.array_equal(got, want, equal_nan=True), law
                else:
                    ok = np.isfinite(want)
                    scale = max(1.0, float(np.max(np.abs(want[ok]))))
                    assert np.max(np.abs(got[ok] - want[ok]), initial=0.0) <= 1e-13 * scale, law
        return True
""")


def test_runs_integrated_together_equal_runs_one_at_a_time():
    """Lanes against one run at a time: equal counts, statuses and NaNs; numbers to 1e-12.

    (The vector functions make the lanes' right-hand sides differ from the
    scalar ones in the last place; the child process below checks that with
    the scalar fallback they are the same bits.)
    """
    namespace = {}
    exec(_LANES, namespace)
    assert namespace["check_lanes"](same_bits=vecmath.WIDTH == 1)


def test_lane_count_fills_the_lanes_and_bounds_their_grids():
    S = sys.modules["runimpact.simulate"]
    assert S.lane_count(10_000, 2, 3001) == S.SWEEP_LANES
    assert S.lane_count(S.SWEEP_LANES - 1, 2, 3001) == min(S.SWEEP_LANES, S.SMALL_CHUNK_LANES)
    n_grid = 200_001                                   # 2 s on a 10 us grid
    k = S.lane_count(10_000, 2, n_grid)
    assert 8 <= k < S.SWEEP_LANES and k * 2 * n_grid * 8 <= S.LANE_GRID_BYTES
    assert S.lane_count(10_000, 4, 10 ** 8) == 8


def test_staged_functions_on_laws_unlike_the_catalogues():
    """Piecewise, sign/Abs, Min/Max, scaled, product and sum exponents, two bases, no state."""
    namespace = {}
    exec(_LANES, namespace)
    assert namespace["check_staged_odd_laws"](scalar=vecmath.WIDTH == 1)


def test_scalar_fallback_gives_the_scalar_codes_numbers_bit_for_bit():
    env = dict(os.environ, RUNIMPACT_VECTOR_MATH="scalar")
    res = subprocess.run([sys.executable, "-c", _LANES + _SCALAR_CHILD], env=env,
                         capture_output=True,
                         text=True, timeout=600)
    assert res.returncode == 0, res.stderr[-3000:]
    assert "scalar fallback: same bits" in res.stdout


@pytest.mark.parametrize("name, param, values", [("kim", "k1", (2.5e4, 4e4, 6e4)),
                                                 ("hopping-1d", "k_ver", (1.5e4, 3e4))])
def test_sweep_of_a_model_without_shared_powers_is_simulate_to_the_bit(name, param, values):
    """No vector function is called, so lanes take simulate's steps and numbers exactly."""
    model = ri.model(name)
    assert compiled(model).lanes_rows == 0
    sw = ri.sweep(model, {param: list(values)}, 0.3)
    for i, v in enumerate(values):
        r = ri.simulate(model, 0.3, params={param: v})
        k = int(sw.n_valid[i])
        on_grid = np.abs(r.t - np.arange(r.t.size) * 1e-4) < 1e-12    # not the take-off row
        assert k == on_grid.sum() and np.all(on_grid[:k])
        assert np.array_equal(sw.grf[i, :k], r.grf[:k])
        assert sw.nfev[i] == r.nfev
