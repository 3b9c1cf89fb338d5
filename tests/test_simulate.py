"""Simulation against answers computed independently of the library.

Known answers come from closed forms (one-body hopping, linear multi-body
modal solutions), from conservation of energy, and from
:func:`scipy.integrate.solve_ivp` driving a right-hand side written here by
hand from the published equations (Liu & Nigg 2000, as recorded in the
project's model notes), never from the library's own derivation.

Conventions (the library's): displacements x_i [m] positive downward and
zero at touchdown; velocities [m/s] downward; GRF [N] upward positive.
"""

import math

import numpy as np
import pytest
import scipy.linalg
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

import runimpact as ri
from runimpact import SimulationError
from reference_models import LN_V0, ln_ground_force, ln_params, ln_rhs

TIGHT = dict(rtol=1e-10, atol=1e-12)


def local_maxima(y):
    """Indices of interior samples larger than the one before and not smaller than the one after."""
    y = np.asarray(y)
    return np.flatnonzero((y[1:-1] > y[:-2]) & (y[1:-1] >= y[2:])) + 1


# ======================================================================
# 1-D hopping: m x'' + c x' + k x = m g during stance, x(0) = 0, x'(0) = v0
# ======================================================================
HOP = dict(m=70.0, k=20.0e3, v0=0.8, g=9.81)


def hop_undamped(t, m, k, v0, g):
    """x(t) = (m g/k)(1 - cos wt) + (v0/w) sin wt, its rate, and the contact time.

    Writing x = A - R cos(wt + phi) with A = m g/k, R cos(phi) = A,
    R sin(phi) = v0/w, x(t_c) = 0 gives cos(w t_c + phi) = cos(phi), i.e.
    t_c = (2 pi - 2 atan2(v0/w, m g/k)) / w; x_max = A + R.
    """
    w = math.sqrt(k / m)
    A, B = m * g / k, v0 / w
    x = A * (1 - np.cos(w * t)) + B * np.sin(w * t)
    v = A * w * np.sin(w * t) + v0 * np.cos(w * t)
    t_c = (2 * math.pi - 2 * math.atan2(B, A)) / w
    x_max = A + math.hypot(A, B)
    return x, v, t_c, x_max


def hop_damped(t, m, k, c, v0, g):
    """Underdamped closed form: x = A + exp(-z w t)(C1 cos wd t + C2 sin wd t)."""
    w = math.sqrt(k / m)
    z = c / (2 * math.sqrt(k * m))
    assert z < 1
    wd = w * math.sqrt(1 - z * z)
    A = m * g / k
    C1 = -A
    C2 = (v0 + z * w * C1) / wd
    ex = np.exp(-z * w * t)
    x = A + ex * (C1 * np.cos(wd * t) + C2 * np.sin(wd * t))
    v = ex * ((-z * w * C1 + wd * C2) * np.cos(wd * t) + (-z * w * C2 - wd * C1) * np.sin(wd * t))
    return x, v


def hopping(**kw):
    p = dict(HOP) | kw
    return ri.model("hopping-1d", mass=p["m"], k_ver=p["k"], v0=p["v0"])


def test_hopping_undamped_matches_closed_form():
    r = ri.simulate(hopping(), t_end=0.5, dt=1e-4, **TIGHT)
    x, v, t_c, x_max = hop_undamped(r.t, **HOP)
    assert r.status == 1                               # stopped at take-off
    n = len(r.t) - 1                                   # grid rows, then the take-off row
    np.testing.assert_allclose(r.t[:n], 1e-4 * np.arange(n), rtol=0, atol=1e-15)
    assert r.t[n - 1] < t_c < r.t[n - 1] + 1e-4
    k = HOP["k"]
    peak = k * x_max
    np.testing.assert_allclose(r.displacement("m1"), x, rtol=0, atol=1e-10)
    np.testing.assert_allclose(r.velocity("m1"), v, rtol=0, atol=1e-9)
    np.testing.assert_allclose(r.grf, k * np.maximum(x, 0), rtol=0, atol=1e-7 * peak)
    np.testing.assert_allclose(r.acceleration("m1"), HOP["g"] - k / HOP["m"] * np.maximum(x, 0),
                               rtol=0, atol=1e-8)
    # Take-off: located by the integrator on its dense output (last row) ...
    assert r.t[-1] == pytest.approx(t_c, abs=1e-9)
    # ... and reported as the contact event.
    assert r.takeoffs == [pytest.approx(t_c, abs=1e-9)]
    assert r.touchdowns == [0.0]
    assert r.stance_time == pytest.approx(t_c, abs=1e-9)
    # Peak force k x_max: the grid maximum is within (w dt)^2/8 of it and never above.
    w = math.sqrt(k / HOP["m"])
    assert peak * (1 - (w * 1e-4) ** 2 / 8 - 1e-9) <= r.grf.max() <= peak * (1 + 1e-9)
    # A finer grid brackets the closed-form peak time pi - ... exactly.
    t_peak = (math.pi - math.atan2(HOP["v0"] / w, HOP["m"] * HOP["g"] / k)) / w
    assert r.t[np.argmax(r.grf)] == pytest.approx(t_peak, abs=1e-4)


def test_hopping_weight_and_result_accessors():
    r = ri.simulate(hopping(), t_end=0.5)
    assert r.body_weight() == pytest.approx(HOP["m"] * HOP["g"])
    assert r.body_names == ["m1"]
    assert r.x.shape == r.v.shape == r.a.shape == (len(r.t), 1)
    with pytest.raises(KeyError, match="m2"):
        r.displacement("m2")


def test_hopping_params_override_equals_with_params():
    m = hopping()
    a = ri.simulate(m, 0.5, params={"k_ver": 30.0e3})
    b = ri.simulate(m.with_params(k_ver=30.0e3), 0.5)
    np.testing.assert_array_equal(a.grf, b.grf)
    assert a.model.params["k_ver"] == 30.0e3


def _damped_take_off(m, k, c, v0, g):
    """Time [s] where F = k x + c x' of the closed form first returns to zero."""
    tt = np.linspace(1e-3, 0.5, 5000)
    xx, vv = hop_damped(tt, m, k, c, v0, g)
    i = np.flatnonzero(k * xx[1:] + c * vv[1:] <= 0)[0]
    t_off = brentq(lambda s: float(np.dot([k, c], hop_damped(np.array(s), m, k, c, v0, g))),
                   tt[i], tt[i + 1], xtol=1e-14)
    assert hop_damped(np.array(t_off), m, k, c, v0, g)[0] > 0     # before x returns to 0
    return t_off


@pytest.mark.parametrize("c", [100.0, 200.0])
def test_hopping_damped_matches_closed_form_until_force_vanishes(c):
    m, k, v0, g = HOP["m"], HOP["k"], HOP["v0"], HOP["g"]
    r = ri.simulate(hopping().with_params(c_ver=c), t_end=0.5, dt=1e-4, **TIGHT)
    x, v = hop_damped(r.t, m, k, c, v0, g)
    F = k * x + c * v
    # Take-off when F = k x + c x' reaches zero (before x does: the damper would pull).
    t_off = _damped_take_off(m, k, c, v0, g)
    assert r.status == 1
    assert r.t[-1] == pytest.approx(t_off, abs=1e-8)        # on the 4th-order dense output
    np.testing.assert_allclose(r.displacement("m1"), x, rtol=0, atol=1e-9)
    np.testing.assert_allclose(r.velocity("m1"), v, rtol=0, atol=2e-8)
    np.testing.assert_allclose(r.grf, np.maximum(F, 0), rtol=0, atol=2e-5)
    assert r.grf.max() == pytest.approx(F[1:].max(), rel=1e-8)
    # Less energy is returned than was brought: rebound speed below v0.
    assert -v[-1] < v0


def test_hopping_heavily_damped_never_takes_off():
    # c = 600 N s/m: F = k x + c x' stays positive and x settles at m g / k.
    m, k, c, v0, g = HOP["m"], HOP["k"], 600.0, HOP["v0"], HOP["g"]
    r = ri.simulate(hopping().with_params(c_ver=c), t_end=2.0, dt=1e-3)
    x, v = hop_damped(r.t, m, k, c, v0, g)
    assert np.all(k * x[1:] + c * v[1:] > 0)
    assert r.status == 0 and r.takeoffs == [] and r.t[-1] == pytest.approx(2.0)
    np.testing.assert_allclose(r.displacement("m1"), x, rtol=0, atol=1e-7)
    assert r.displacement("m1")[-1] == pytest.approx(m * g / k, rel=1e-3)


# Regression: the damper force c v0 acts from the touchdown instant (x = 0, v > 0).
@pytest.mark.parametrize("rtol, atol", [(1e-10, 1e-12), (1e-8, 1e-10)])
def test_damped_contact_at_touchdown_within_tolerance(rtol, atol):
    m, k, c, v0, g = HOP["m"], HOP["k"], 200.0, HOP["v0"], HOP["g"]
    r = ri.simulate(hopping().with_params(c_ver=c), t_end=0.5, dt=1e-4, rtol=rtol, atol=atol)
    x, v = hop_damped(r.t, m, k, c, v0, g)
    # Global error within 30x the local tolerance (a correct first stage: 1-10x; now ~100x).
    assert np.max(np.abs(r.displacement("m1") - x)) < 30 * rtol * np.max(x)
    assert np.max(np.abs(r.velocity("m1") - v)) < 30 * rtol * v0
    assert r.grf[0] == pytest.approx(c * v0, rel=1e-12)


# ======================================================================
# Multi-hop run: events and ballistic flight
# ======================================================================
def test_multi_hop_events_and_ballistic_flight():
    m, k, v0, g = HOP["m"], HOP["k"], HOP["v0"], HOP["g"]
    _, _, t_c, _ = hop_undamped(np.zeros(1), **HOP)
    t_flight = 2 * v0 / g              # undamped: take-off speed = touchdown speed
    period = t_c + t_flight
    dt = 1e-4
    r = ri.simulate(hopping(), t_end=3.2 * period, dt=dt, stop_at_takeoff=False, **TIGHT)
    assert r.status == 0
    assert r.t[-1] == pytest.approx(3.2 * period)
    n = 4                               # touchdowns at 0, T, 2T, 3T
    assert len(r.touchdowns) == n
    assert len(r.takeoffs) == n - 1
    np.testing.assert_allclose(r.touchdowns, period * np.arange(n), rtol=0, atol=1e-7)
    # Take-offs are read off the output grid (the GRF is exactly 0 in flight),
    # so they are resolved to one output interval dt, late not early.
    exact_off = t_c + period * np.arange(n - 1)
    err = np.asarray(r.takeoffs) - exact_off
    assert np.all(err >= -1e-9) and np.all(err <= dt + 1e-9), err
    # Flight time between take-off (exact) and the next touchdown (event).
    np.testing.assert_allclose(np.asarray(r.touchdowns[1:]) - exact_off, t_flight, atol=1e-7)
    # Flight is ballistic: x = -v0 s + g s^2 / 2 after take-off, GRF = 0, a = g.
    x = r.displacement("m1")
    for t_off in exact_off:
        fl = (r.t > t_off + 1e-6) & (r.t < t_off + t_flight - 1e-6)
        s = r.t[fl] - t_off
        np.testing.assert_allclose(x[fl], -v0 * s + 0.5 * g * s ** 2, rtol=0, atol=1e-8)
        assert np.all(r.grf[fl] == 0.0)
        np.testing.assert_allclose(r.acceleration("m1")[fl], g, rtol=1e-12)
    # Every stance is the same stance (undamped, same touchdown speed).
    peaks = [r.grf[(r.t >= td) & (r.t <= td + t_c)].max() for td in r.touchdowns[:3]]
    np.testing.assert_allclose(peaks, peaks[0], rtol=1e-6)


# ======================================================================
# Energy conservation without damping
# ======================================================================
def _energy_chain(r, masses, springs, g):
    """Kinetic + elastic + gravitational energy [J] of a vertical chain.

    ``springs`` are (k, lower index or None for the ground, upper index).
    Gravity does work m g x (x downward), so its potential is -m g x.
    """
    x, v = r.x, r.v
    E = sum(0.5 * m * v[:, i] ** 2 - m * g * x[:, i] for i, m in enumerate(masses))
    for k, lo, up in springs:
        comp = x[:, up] - (0.0 if lo is None else x[:, lo])
        E = E + 0.5 * k * comp ** 2
    return E


@pytest.mark.parametrize("name, overrides, springs", [
    ("derrick", dict(c1=0.0), [("k1", None, 0), ("k2", 0, 1)]),
    ("kim", dict(c1=0.0, c2=0.0, c3=0.0, k1=150.0e3), [("k1", None, 0), ("k2", 0, 1), ("k3", 1, 2)]),
    ("kim", dict(c1=0.0, c2=0.0, c3=0.0), [("k1", None, 0), ("k2", 0, 1), ("k3", 1, 2)]),
])
def test_energy_conserved_without_damping(name, overrides, springs):
    m = ri.model(name, **overrides)
    p = m.values()
    r = ri.simulate(m, t_end=0.3, **TIGHT)
    stance = r.x[:, 0] >= 0
    assert stance.sum() > 100
    masses = [p[b.mass] for b in m.bodies]
    E = _energy_chain(r, masses, [(p[k], lo, up) for k, lo, up in springs], p["g"])[stance]
    E0 = 0.5 * sum(mi * p[v] ** 2 for mi, v in zip(masses, m.touchdown_velocity))
    assert E[0] == pytest.approx(E0, rel=1e-14)
    assert np.max(np.abs(E - E0)) < 1e-7 * E0


# ======================================================================
# Linear multi-body response vs modal solution
# ======================================================================
def modal_response(t, M, K, W, x0dot, beta=0.0):
    """x(t) of M x'' + beta K x' + K x = W, x(0) = 0, x'(0) = x0dot (underdamped modes)."""
    x_s = np.linalg.solve(K, W)
    w2, Phi = scipy.linalg.eigh(K, M)          # Phi^T M Phi = I
    w = np.sqrt(w2)
    z = beta * w / 2
    assert np.all(z < 1)
    wd = w * np.sqrt(1 - z ** 2)
    eta0 = Phi.T @ M @ (-x_s)
    etad0 = Phi.T @ M @ x0dot
    tt = t[:, None]
    ex = np.exp(-z * w * tt)
    A, B = eta0, (etad0 + z * w * eta0) / wd
    eta = ex * (A * np.cos(wd * tt) + B * np.sin(wd * tt))
    etad = ex * ((-z * w * A + wd * B) * np.cos(wd * tt) + (-z * w * B - wd * A) * np.sin(wd * tt))
    return x_s + eta @ Phi.T, etad @ Phi.T


def test_derrick_undamped_equals_modal_solution():
    m = ri.model("derrick", c1=0.0)
    p = m.values()
    m1, m2, k1, k2, g = p["m1"], p["m2"], p["k1"], p["k2"], p["g"]
    M = np.diag([m1, m2])
    K = np.array([[k1 + k2, -k2], [-k2, k2]])      # written from the topology by hand
    W = g * np.array([m1, m2])
    r = ri.simulate(m, t_end=0.3, **TIGHT)
    assert r.status == 1
    x, v = modal_response(r.t, M, K, W, np.array([p["v1_0"], p["v2_0"]]))
    np.testing.assert_allclose(r.x, x, rtol=0, atol=1e-10)
    np.testing.assert_allclose(r.v, v, rtol=0, atol=1e-8)
    np.testing.assert_allclose(r.grf, k1 * np.maximum(x[:, 0], 0), rtol=0, atol=1e-5)
    # Take-off when x1 returns to 0.
    assert x[-1, 0] == pytest.approx(0.0, abs=1e-10)


def test_kim_proportional_damping_equals_modal_solution():
    beta = 1.0e-3                       # C = beta K: c_i = beta k_i [s]
    base = ri.model("kim", k1=150.0e3).values()
    m = ri.model("kim", k1=150.0e3, **{f"c{i}": beta * base[f"k{i}"] for i in (1, 2, 3)})
    p = m.values()
    k1, k2, k3 = p["k1"], p["k2"], p["k3"]
    M = np.diag([p["m1"], p["m2"], p["m3"]])
    K = np.array([[k1 + k2, -k2, 0.0], [-k2, k2 + k3, -k3], [0.0, -k3, k3]])
    W = p["g"] * np.diag(M)
    r = ri.simulate(m, t_end=0.3, **TIGHT)
    x, v = modal_response(r.t, M, K, W, np.array([p["v1_0"], p["v2_0"], p["v3_0"]]), beta=beta)
    # Looser in v than the undamped case: the touchdown-stage bug above (c1 v1(0) missing).
    np.testing.assert_allclose(r.x, x, rtol=0, atol=1e-10)
    np.testing.assert_allclose(r.v, v, rtol=0, atol=5e-8)
    F = k1 * x[:, 0] + p["c1"] * v[:, 0]
    np.testing.assert_allclose(r.grf[1:], np.maximum(F[1:], 0), rtol=0, atol=1e-5)
    if r.status == 1:                   # stopped where the linear contact force vanished
        assert F[-1] == pytest.approx(0.0, abs=1e-4)


# ======================================================================
# Liu-Nigg: compiled integrator vs solve_ivp on a hand-written RHS
# ======================================================================
# The LN equations and parameter values typed by hand from the model notes, in
# tests/reference_models.py: nothing of the package (derivation, code generation,
# study module) is used.  The typed values are checked against the catalogue's.
ln_ground = ln_ground_force


@pytest.mark.parametrize("shoe", ["hard", "soft"])
def test_liu_nigg_reference_values_equal_the_catalogue(shoe):
    typed = ln_params(shoe) | {f"v{i}_0": LN_V0 for i in range(1, 5)}
    assert ri.model("liu-nigg", shoe=shoe).values() == typed


def ln_reference(shoe, t_grid, method="DOP853", rtol=1e-12, atol=1e-14, **kw):
    p = ln_params(shoe, **kw)
    sol = solve_ivp(ln_rhs(p), (0.0, t_grid[-1]), [0.0] * 4 + [LN_V0] * 4, method=method,
                    rtol=rtol, atol=atol, max_step=1e-3, t_eval=t_grid)
    assert sol.success, sol.message
    return sol, ln_ground(sol.y[0], sol.y[4], p)


def impact_peak(t, grf, before=0.050):
    """First local maximum of the GRF before ``before`` [s]: (time [s], force [N])."""
    idx = [i for i in local_maxima(grf) if t[i] < before]
    assert idx, "no impact peak"
    return t[idx[0]], grf[idx[0]]


@pytest.mark.parametrize("shoe", ["hard", "soft"])
def test_liu_nigg_same_steps_as_scipy_rk45(shoe):
    """Same method and error control as solve_ivp's RK45: same steps, same numbers."""
    t_end, dt = 0.3, 1e-4
    lib = ri.simulate(ri.model("liu-nigg", shoe=shoe), t_end, dt=dt, rtol=1e-8, atol=1e-10, h_max=1e-3)
    sol, F = ln_reference(shoe, lib.t, method="RK45", rtol=1e-8, atol=1e-10)
    assert lib.nfev == sol.nfev
    np.testing.assert_allclose(lib.x, sol.y[:4].T, rtol=0, atol=1e-13)
    np.testing.assert_allclose(lib.grf, F, rtol=0, atol=1e-9 * F.max())


def test_a_step_at_h_max_with_a_small_error_norm_is_followed_by_h_max():
    """The integrators skip the step factor's power when h == h_max and en < 0.59: the same number.

    min(h * min(10, 0.9 en^-0.2), h_max) with h = h_max is h_max for every
    error norm below the constant, from 0 and subnormals up to just under it,
    and every step size; just above 0.9^5 = 0.59049 the factor is below 1.
    """
    from runimpact import integrate
    limit = integrate._EN_STAYS_AT_H_MAX
    ens = [0.0, 5e-324, 1e-310, 2.2e-308, 1e-300, 1e-30, 1e-12, 1e-6, 5.9e-6, 0.01, 0.3,
           float(np.nextafter(limit, 0.0))] + list(np.linspace(0.0, limit, 4001)[1:-1])
    for h in [5e-324, 1e-300, 1e-9, 1e-4, 1e-3, 0.1, 1.0, 1e300, 1.7e308]:
        for en in map(float, ens):
            assert en < limit
            factor = (integrate._MAX_FACTOR if en == 0.0
                      else min(integrate._MAX_FACTOR, integrate._SAFETY * en ** -0.2))
            assert min(h * factor, h) == h, (h, en)        # (h * factor may be inf)
    assert integrate._SAFETY * 0.5905 ** -0.2 < 1.0     # the constant is not arbitrary


@pytest.mark.parametrize("shoe, peak_range, t_range", [
    ("hard", (880.0, 940.0), (0.0080, 0.0095)),      # ~910 N at 8.7 ms, not the published 1339 N
    ("soft", (640.0, 700.0), (0.0115, 0.0130)),      # ~668 N at 12.3 ms, not the published 1187 N
])
@pytest.mark.parametrize("method, rtol, atol", [("DOP853", 1e-12, 1e-14), ("Radau", 1e-10, 1e-12)])
def test_liu_nigg_impact_peak_matches_tight_reference(shoe, peak_range, t_range, method, rtol, atol):
    dt, t_end = 1e-5, 0.05
    lib = ri.simulate(ri.model("liu-nigg", shoe=shoe), t_end, dt=dt, **TIGHT)
    sol, F = ln_reference(shoe, lib.t, method=method, rtol=rtol, atol=atol)
    t_lib, f_lib = impact_peak(lib.t, lib.grf)
    t_ref, f_ref = impact_peak(sol.t, F)
    assert f_lib == pytest.approx(f_ref, rel=1e-7)
    assert t_lib == pytest.approx(t_ref, abs=dt / 2)
    assert peak_range[0] < f_ref < peak_range[1] and t_range[0] < t_ref < t_range[1]
    np.testing.assert_allclose(lib.grf, F, rtol=0, atol=1e-6 * f_ref)


def test_liu_nigg_default_tolerance_peak_within_1e_5():
    """At the default tolerances the impact peak is within 1e-5 of the tight reference."""
    lib = ri.simulate(ri.model("liu-nigg"), 0.05, dt=1e-4)
    sol, F = ln_reference("hard", lib.t)
    assert impact_peak(lib.t, lib.grf)[1] == pytest.approx(impact_peak(sol.t, F)[1], rel=1e-5)


def test_dense_output_independent_of_output_grid():
    """Output times do not perturb the steps: a finer grid gives the same values at common times."""
    m = ri.model("liu-nigg")
    a = ri.simulate(m, 0.3, dt=1e-4)
    b = ri.simulate(m, 0.3, dt=2.5e-5)
    assert a.nfev == b.nfev
    np.testing.assert_allclose(b.t[::4], a.t, rtol=0, atol=1e-15)
    np.testing.assert_allclose(b.x[::4], a.x, rtol=0, atol=1e-15)
    np.testing.assert_allclose(b.grf[::4], a.grf, rtol=1e-12, atol=1e-9)


def test_dense_output_as_accurate_as_the_steps():
    """The interpolated grid values are as close to the reference as the step values are."""
    t_end = 0.3
    lib = ri.simulate(ri.model("liu-nigg"), t_end, dt=1e-4, rtol=1e-6, atol=1e-8)
    p = ln_params("hard")
    steps = solve_ivp(ln_rhs(p), (0, t_end), [0.0] * 4 + [LN_V0] * 4, method="RK45",
                      rtol=1e-6, atol=1e-8, max_step=1e-3)
    assert steps.nfev == lib.nfev           # the same steps as the library's (see above)
    ref = solve_ivp(ln_rhs(p), (0, t_end), [0.0] * 4 + [LN_V0] * 4, method="DOP853",
                    rtol=1e-12, atol=1e-14, max_step=1e-3, dense_output=True)
    err_steps = np.max(np.abs(steps.y[:4] - ref.sol(steps.t)[:4]))
    err_dense = np.max(np.abs(lib.x.T - ref.sol(lib.t)[:4]))
    assert err_steps > 0
    assert err_dense < 3 * err_steps, (err_dense, err_steps)


def test_sweep_equals_single_runs():
    m = ri.model("liu-nigg")
    K1, C1 = np.meshgrid([2.0e3, 6.0e3, 15.0e3], [150.0, 800.0])
    K1, C1 = K1.ravel(), C1.ravel()
    s = ri.sweep(m, {"k1": K1, "c1": C1}, 0.2, dt=1e-4, keep_states=True)
    assert len(s) == 6 and s.grf.shape == (6, len(s.t))
    for i, (k1, c1) in enumerate(zip(K1, C1)):
        r = ri.simulate(m, 0.2, params={"k1": k1, "c1": c1}, dt=1e-4)
        t, g = s.curve(i)
        assert len(t) == len(r.t)
        np.testing.assert_allclose(t, r.t, rtol=0, atol=1e-15)
        np.testing.assert_allclose(g, r.grf, rtol=1e-9, atol=1e-9 * r.grf.max())
        np.testing.assert_allclose(s.states[i, : len(t)], np.hstack([r.x, r.v]), rtol=1e-9, atol=1e-15)
        assert s.nfev[i] == r.nfev and s.status[i] == r.status
        assert s.peak()[i] == pytest.approx(r.grf.max(), rel=1e-9)


def test_sweep_take_off_runs_are_nan_padded_and_match_single_runs():
    m = hopping()
    ks = np.array([10.0e3, 20.0e3, 40.0e3])
    s = ri.sweep(m, {"k_ver": ks, "v0": 0.8}, 0.6, dt=1e-4)
    assert np.all(s.status == 1)
    for i, k in enumerate(ks):
        r = ri.simulate(m, 0.6, params={"k_ver": k}, dt=1e-4)
        _, _, t_c, _ = hop_undamped(np.zeros(1), m=70.0, k=k, v0=0.8, g=9.81)
        # Grid rows only (the off-grid take-off row of simulate() is dropped).
        n = int(np.floor(t_c / 1e-4)) + 1
        assert s.n_valid[i] == n == len(r.t) - 1
        np.testing.assert_allclose(s.grf[i, :n], r.grf[:n], rtol=1e-9, atol=1e-9)
        assert np.all(np.isnan(s.grf[i, n:]))


# ======================================================================
# 2-D spring-mass runner
# ======================================================================
SLIP = dict(m=70.0, k_leg=10.0e3, L0=0.95, g=9.81)

def slip_accel(r, p):
    """Acceleration of the mass, r from the foot to the mass, y downward."""
    L = np.hypot(r[0], r[1])
    F = max(0.0, p["k_leg"] * (p["L0"] - L))
    return np.array([F * r[0] / L / p["m"], F * r[1] / L / p["m"] + p["g"]])


def symmetric_touchdown(u=3.5, L_mid=0.80):
    """Touchdown state of a symmetric stance, found by running mid-stance backwards.

    At mid-stance the mass is above the foot (r = (0, -L_mid)) moving forward
    at ``u`` with no vertical velocity; by time reversal the stance is then
    symmetric.  Integrating backwards to |r| = L0 gives the touchdown angle
    theta0 [rad], velocity (vx0, vy0) [m/s] and half the stance time [s].
    """
    p = SLIP

    def f(t, s):
        return np.concatenate([s[2:], slip_accel(s[:2], p)])

    def leg_at_rest(t, s):
        return np.hypot(s[0], s[1]) - p["L0"]
    leg_at_rest.terminal = True
    sol = solve_ivp(f, (0.0, -1.0), [0.0, -L_mid, u, 0.0], method="DOP853", rtol=1e-13, atol=1e-15,
                    events=leg_at_rest)
    rx, ry, vx, vy = sol.y_events[0][0]
    theta0 = math.atan2(-rx, -ry)
    return dict(theta0=theta0, vx0=vx, vy0=vy), -sol.t_events[0][0]


def test_slip_energy_conserved():
    m = ri.model("spring-mass-2d")
    p = m.values()
    r = ri.simulate(m, t_end=0.5, **TIGHT)
    fx, fy = p["L0"] * math.sin(p["theta0"]), p["L0"] * math.cos(p["theta0"])
    L = np.hypot(r.x[:, 0] - fx, r.x[:, 1] - fy)
    E = (0.5 * p["m"] * (r.v ** 2).sum(axis=1) + 0.5 * p["k_leg"] * np.maximum(p["L0"] - L, 0) ** 2
         - p["m"] * p["g"] * r.x[:, 1])
    E0 = 0.5 * p["m"] * (p["vx0"] ** 2 + p["vy0"] ** 2)
    assert np.max(np.abs(E - E0)) < 1e-7 * E0


def test_slip_symmetric_stance_single_peak():
    L_mid = 0.80                        # leg length at mid-stance [m]: peak GRF k (L0 - L_mid)
    td, half = symmetric_touchdown(L_mid=L_mid)
    assert 0.1 < td["theta0"] < 0.6 and td["vy0"] > 0      # a running touchdown: moving down
    m = ri.model("spring-mass-2d", **td, **{k: v for k, v in SLIP.items() if k != "m"})
    dt = 1e-4
    r = ri.simulate(m, t_end=1.0, dt=dt, **TIGHT)
    assert r.status == 1
    # Take-off mirrors touchdown.
    assert r.t[-1] == pytest.approx(2 * half, abs=1e-8)
    x_to, y_to = r.x[-1]
    assert x_to == pytest.approx(2 * SLIP["L0"] * math.sin(td["theta0"]), abs=1e-8)
    assert y_to == pytest.approx(0.0, abs=1e-8)
    np.testing.assert_allclose(r.v[-1], [td["vx0"], -td["vy0"]], rtol=0, atol=1e-7)
    # The vertical GRF is symmetric about mid-stance.
    grid = r.t[:-1]
    mirror = np.interp(2 * half - grid, r.t, r.grf)
    np.testing.assert_allclose(r.grf[:-1], mirror, rtol=0, atol=1e-3 * r.grf.max())
    # One-body models give a single GRF peak (review.claim.one_body_single_peak), at mid-stance.
    peaks = local_maxima(r.grf)
    assert len(peaks) == 1
    assert r.t[peaks[0]] == pytest.approx(half, abs=dt)
    assert r.grf.max() == pytest.approx(SLIP["k_leg"] * (SLIP["L0"] - L_mid), rel=1e-5)


def test_one_body_single_peak_multi_body_two():
    """review.claim.one_body_single_peak: one GRF peak for one body; impact and active for LN."""
    hop = ri.simulate(hopping(), 0.5)
    assert len(local_maxima(hop.grf)) == 1
    ln = ri.simulate(ri.model("liu-nigg"), 0.3)
    peaks = local_maxima(ln.grf)
    assert len(peaks) == 2
    assert ln.t[peaks[0]] < 0.05 < ln.t[peaks[1]]          # impact, then active peak


# ======================================================================
# Failures are reported, never returned as numbers
# ======================================================================
def test_blow_up_raises_simulation_error():
    m = hopping().with_params(k_ver=1.0e12)
    with pytest.raises(SimulationError, match="hopping-1d.*maximum number of steps") as info:
        ri.simulate(m, 0.3, max_steps=20)
    assert info.value.status == -1
    assert 0 <= info.value.t_reached < 0.3


def test_sweep_failure_names_the_runs():
    with pytest.raises(SimulationError,
                       match=r"1 of 2 runs failed: exceeded the maximum number of steps \(runs \[1\]\)"):
        # k = 1e12 N/m: a 26 us stance in ~50 steps (resolved by dt = 1 us);
        # k = 20 kN/m needs > 260 steps of h_max.
        ri.sweep(hopping(), {"k_ver": [1.0e12, 2.0e4]}, 0.3, dt=1e-6, max_steps=100)


@pytest.mark.parametrize("setting, kwargs", [
    ("dt", dict(dt=0.0)),
    ("dt", dict(dt=-1e-4)),
    ("dt", dict(dt=float("nan"))),
    ("rtol", dict(rtol=float("nan"))),
    ("rtol", dict(rtol=0.0)),
    ("atol", dict(atol=-1e-10)),
    ("atol", dict(atol=float("inf"))),
    ("h_max", dict(h_max=0.0)),
    ("t_end", dict(t_end=0.0)),
    ("t_end", dict(t_end=float("nan"))),
])
@pytest.mark.parametrize("run", ["simulate", "sweep"])
def test_bad_settings_raise_value_error_naming_them(setting, kwargs, run):
    kwargs = dict(kwargs)
    t_end = kwargs.pop("t_end", 0.3)
    with pytest.raises(ValueError, match=rf"^{setting} must be"):
        if run == "simulate":
            ri.simulate(hopping(), t_end, **kwargs)
        else:
            ri.sweep(hopping(), {"k_ver": [2.0e4]}, t_end, **kwargs)


def test_dt_larger_than_t_end_rejected():
    with pytest.raises(ValueError, match=r"dt .*must not exceed t_end"):
        ri.simulate(hopping(), 0.01, dt=0.02)


def test_sweep_bad_parameter_names_run_and_parameter():
    with pytest.raises(ValueError, match=r"run 1: .*'k_ver'"):
        ri.sweep(hopping(), {"k_ver": [2.0e4, -1.0]}, 0.3)
    with pytest.raises(ValueError, match="differ in length"):
        ri.sweep(hopping(), {"k_ver": [2.0e4, 3.0e4], "v0": [0.5, 0.6, 0.7]}, 0.3)


def test_stopped_at_takeoff_reports_the_takeoff():
    # Derrick: the GRF k1 x1 + c1 v1 vanishes while x1 > 0 (the damper would pull).
    r = ri.simulate(ri.model("derrick"), 0.3)
    assert r.status == 1
    assert r.displacement("m1")[-1] > 0
    assert len(r.takeoffs) == 1 and r.takeoffs[0] == pytest.approx(r.t[-1], abs=1e-9)
    assert r.stance_time is not None and 0.2 < r.stance_time < 0.25
    assert r.grf[-1] == pytest.approx(0.0, abs=1e-9)


# Regression: the take-off row is the state the bisection found.
def test_takeoff_row_has_no_positive_grf():
    r = ri.simulate(ri.model("derrick"), 0.3)
    assert r.status == 1
    assert r.grf[-1] <= 0.0


def test_models_sharing_generated_source_keep_their_own_parameter_names():
    # Same structure (one body on a linear contact), different parameter names:
    # the generated source is identical, the parameter vectors are not.
    from runimpact.contact import LinearContact
    from runimpact.models import GROUND, Body, Contact, MSDModel, Parameter

    def one_body(mass, k, c, v, g="g"):
        return MSDModel(
            name=f"drop-{mass}", title="drop", bodies=(Body("m1", mass),),
            elements=(Contact("F_g", GROUND, "m1", LinearContact({"k": k, "c": c})),),
            parameters=(Parameter(mass, 70.0, "kg", "", 0.0, True), Parameter(k, 2e4, "N/m", "", 0.0),
                        Parameter(c, 0.0, "N s/m", "", 0.0), Parameter(v, 0.8, "m/s"),
                        Parameter(g, 9.81, "m/s^2", "", 0.0)),
            touchdown_velocity=(v,), citation="", source="", sketch="", notes=())

    a = ri.simulate(one_body("m", "k", "c", "v0"), 0.5)
    b = ri.simulate(one_body("mass", "stiffness", "damping", "speed"), 0.5)
    np.testing.assert_array_equal(a.grf, b.grf)
