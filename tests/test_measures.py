"""Tests of the per-run measures of a sweep and of the kernels they share with metrics.

Known answers:

- the compiled kernels (``runimpact.integrate``: maxima, prominences,
  gradient, level crossings) against the SciPy/NumPy routines the
  definitions of :mod:`runimpact.metrics` were written in
  (``scipy.signal.find_peaks``, ``numpy.gradient``), on random curves with
  noise, plateaus and ties: the same indices and the same numbers;
- every measure of a Liu & Nigg sweep (the settings of the benchmark: random
  k1, c1, k2, c2, 0.3 s, rtol 1e-8, atol 1e-10, largest step 1 ms, 0.1 ms
  grid) against :mod:`runimpact.metrics` applied to the full curve of the
  same run, and against :func:`runimpact.simulate` of the same parameters.
  Values agree to 1e-9 (relative); a time found on the grid is "identical"
  when it is the same grid instant, i.e. the same sample index, so those
  times must be equal as numbers;
- a measures-only sweep (``keep_grf=False``) gives the same numbers;
- a sweep spread over an executor (thread pool, process pool, a dask
  ``LocalCluster`` when dask.distributed is installed) gives the same
  numbers as the local sweep, and so does a fit objective.
"""

from __future__ import annotations

import multiprocessing
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import numpy as np
import pytest
from scipy import signal

import runimpact as ri
from runimpact import fit, integrate, metrics
from runimpact.models import with_preload
from runimpact.simulate import MEASURES

LN = ri.model("liu-nigg", shoe="hard", v0=0.6)
SETTINGS = dict(dt=1e-4, rtol=1e-8, atol=1e-10, h_max=1e-3)
RTOL = 1e-9


def _ln_sets(n, seed=12):
    rng = np.random.default_rng(seed)
    return {"k1": rng.uniform(1e3, 2e4, n), "c1": rng.uniform(100.0, 1000.0, n),
            "k2": rng.uniform(1e3, 2e4, n), "c2": rng.uniform(100.0, 1000.0, n)}


# ---------------------------------------------------------------- kernels vs SciPy / NumPy
def _scipy_impact(t, f, rule, min_prominence=0.02, max_time=0.1):
    """The impact-peak definition written with scipy.signal.find_peaks (the reference)."""
    fmax = float(np.max(f))
    peaks, _ = signal.find_peaks(f, prominence=max(min_prominence * fmax, np.finfo(float).tiny))
    if peaks.size == 0:
        return -1
    i = int(peaks[0])
    if max_time is not None and t[i] - t[0] > max_time:
        return -1
    if i < int(np.argmax(f)) and f[i] < fmax:
        return i
    if rule == "simulated" and peaks.size > 1:
        return i
    return -1


def _scipy_active(f, i0, frac=0.02):
    if i0 < 0:
        return int(np.argmax(f))
    peaks, _ = signal.find_peaks(f, prominence=max(frac * float(np.max(f)), np.finfo(float).tiny))
    later = peaks[peaks > i0]
    if later.size:
        return int(later[np.argmax(f[later])])
    return i0 + 1 + int(np.argmax(f[i0 + 1:])) if i0 + 1 < f.size else i0


def _random_curves(count=400, seed=3):
    """GRF-like curves: two bumps, noise, and rounding that makes plateaus and ties."""
    rng = np.random.default_rng(seed)
    for k in range(count):
        n = int(rng.choice([2, 3, 5, 20, 200, 1500]))
        t = np.arange(n) * 1e-3 if k % 3 else np.sort(rng.uniform(0, 0.3, n))
        t = np.unique(t)
        if t.size < 2:
            continue
        x = np.linspace(0.0, 1.0, t.size)
        f = (rng.uniform(0.2, 1.5) * np.exp(-((x - rng.uniform(0.02, 0.2)) / 0.03) ** 2)
             + np.sin(np.pi * x) + rng.normal(0.0, rng.choice([0.0, 1e-3, 0.05]), t.size))
        f = np.round(f * rng.choice([1e9, 50.0, 10.0])) * 100.0
        if k % 7 == 0:
            f[: t.size // 3] = f[t.size // 3]        # a long flat stretch
        yield np.ascontiguousarray(t), np.ascontiguousarray(f)


def test_kernels_find_the_maxima_and_prominences_of_scipy():
    checked = 0
    for t, f in _random_curves():
        n = f.size
        peaks, props = signal.find_peaks(f)
        got, pos = [], 1
        while True:
            pk, pos = integrate.next_maximum(f, n, pos)
            if pk < 0:
                break
            got.append(pk)
        assert got == peaks.tolist()
        if peaks.size:
            prom = signal.peak_prominences(f, peaks)[0]
            assert [integrate.prominence(f, n, int(p)) for p in peaks] == prom.tolist()
        if np.max(f) > 0 and np.min(f) >= -np.max(f):        # a GRF for metrics
            for rule in ("measured", "simulated"):
                i = _scipy_impact(t, f, rule)
                assert integrate.impact_index(t, f, n, rule == "simulated", 0.02, 0.1) == i
                assert integrate.active_index(f, n, i, 0.02) == _scipy_active(f, i)
                p = metrics.impact_peak(t, f, rule=rule)
                assert (p is None and i < 0) or (p is not None and p.index == i)
            checked += 1
    assert checked > 300


def _plain_next_maximum(x, m, i):
    """next_maximum without its block skipping (the scan of scipy's _local_maxima_1d)."""
    i_max = m - 1
    while i < i_max:
        if x[i - 1] < x[i]:
            i_ahead = i + 1
            while i_ahead < i_max and x[i_ahead] == x[i]:
                i_ahead += 1
            if x[i_ahead] < x[i]:
                return (i + i_ahead - 1) // 2, i_ahead + 1
        i += 1
    return -1, m


def _maxima(scan, x):
    got, pos = [], 1
    while True:
        pk, pos = scan(x, x.size, pos)
        if pk < 0:
            return got
        got.append(int(pk))


def test_early_prominence_test_and_block_scans_give_the_plain_answers():
    """prominent() stops its walks early, next_maximum(), run_end() and first_equal()
    skip blocks of samples, _largest() keeps eight running maxima: each gives the answer of the plain definition, at the
    boundaries too (a threshold equal to the prominence, or one ulp above it; NaN
    samples)."""
    rng = np.random.default_rng(8)
    tested = blocks = 0
    for t, f in _random_curves(250, seed=7):
        n = f.size
        peaks, _ = signal.find_peaks(f)
        for p, pr in zip(peaks, signal.peak_prominences(f, peaks)[0] if peaks.size else []):
            for thr in (0.0, np.finfo(float).tiny, pr, np.nextafter(pr, np.inf), 0.5 * pr,
                        np.inf, np.nan):
                assert integrate.prominent(f, n, int(p), thr) == bool(pr >= thr)
                tested += 1
        g = f.copy()
        if n > 5 and rng.random() < 0.5:
            g[rng.integers(0, n, 3)] = np.nan
        assert _maxima(integrate.next_maximum, g) == _maxima(_plain_next_maximum, g)
        for level in (float(np.nanmedian(g)), float(np.nanmin(g)) - 1.0, float(np.nanmax(g))):
            for start in {0, n // 3, n - 1, n}:
                for above in (True, False):
                    j = start
                    while j < n and bool(g[j] > level) == above:
                        j += 1
                    assert integrate.run_end(g, start, n, level, above) == j
                    blocks += j - start >= 64
        for h in (g, -np.abs(f), f[: n % 8]):
            want = 0.0
            for v in h:
                if v > want:
                    want = v
            assert integrate._largest(np.ascontiguousarray(h), h.size) == want
        for v in (f[int(np.argmax(f))], f[0], f[-1], f[n // 2], np.nan, -np.inf):
            hits = np.flatnonzero(f == v)
            assert integrate.first_equal(f, n, v) == (int(hits[0]) if hits.size else -1)
    assert tested > 1000 and blocks > 100


def test_kernels_compute_numpy_gradient_and_the_stance_definitions():
    for t, f in _random_curves(200, seed=5):
        n = f.size
        g = np.gradient(f, t)
        for last in {0, n // 2, n - 1}:
            assert integrate.max_gradient(t, f, n, last) == np.max(g[:last + 1])
        for level in (0.0, float(np.median(f)), float(np.max(f)) / 3):
            times = metrics.stance_phase_times(t, f, level)
            want = max((b - a for a, b in times), default=0.0)
            assert integrate.longest_above(t, f, n, level, True) == want
            j = np.flatnonzero(f >= level)
            if j.size:
                assert integrate.crossing_up(t, f, level, n - 1) == metrics._crossing_up(t, f, level, n - 1)
    uniform = np.arange(11) * 0.25                    # exactly equal steps: numpy's uniform formula
    f = uniform ** 3
    assert integrate.max_gradient(uniform, f, 11, 10) == np.max(np.gradient(f, uniform))


# ---------------------------------------------------------------- sweep measures vs metrics
@pytest.fixture(scope="module")
def ln_sweep():
    pars = _ln_sets(40)
    return pars, ri.sweep(LN, pars, 0.3, deceleration="m1", **SETTINGS)


def _close(a, b):
    if a is None:
        return np.isnan(b)
    return abs(a - b) <= RTOL * abs(a)


def test_every_measure_equals_metrics_on_the_full_curve(ln_sweep):
    pars, sw = ln_sweep
    assert np.all(sw.status == 0)
    ms = sw.measures
    assert set(ms) == set(MEASURES)
    found = 0
    for i in range(len(sw)):
        t, f = sw.curve(i)
        ip = metrics.impact_peak(t, f, rule="simulated")
        if ip is not None:
            found += 1
            assert _close(ip.value, ms["impact_peak"][i])
            assert ip.time == ms["impact_time"][i]           # the same grid instant
        ap = metrics.active_peak(t, f, impact=ip)
        assert _close(ap.value, ms["active_peak"][i]) and ap.time == ms["active_time"][i]
        im = metrics.impact_metrics(t, f, 1.0, rule="simulated")
        for k in ("loading_rate_20_80", "loading_rate_max", "loading_rate_mean"):
            a = getattr(im, k)
            assert _close(None if np.isnan(a) else a, ms[k][i]), k
        assert _close(metrics.stance_time(t, f), ms["stance_time"][i])
        assert ms["max_grf"][i] == np.max(f)
    assert found == len(sw)             # these sets all have an impact peak


def test_measures_equal_those_of_simulate(ln_sweep):
    pars, sw = ln_sweep
    for i in range(0, len(sw), 8):
        r = ri.simulate(LN, 0.3, params={k: v[i] for k, v in pars.items()}, **SETTINGS)
        k = int(sw.n_valid[i])
        assert k == r.t.size and np.array_equal(r.t, sw.t)
        np.testing.assert_allclose(sw.grf[i, :k], r.grf, rtol=RTOL, atol=0)
        dec = metrics.max_deceleration(r.t, r.acceleration("m1"))
        assert _close(dec.value, sw.measures["max_deceleration"][i])
        assert dec.time == sw.measures["max_deceleration_time"][i]
        ip = metrics.impact_peak(r.t, r.grf, rule="simulated")
        assert _close(ip.value, sw.measures["impact_peak"][i])
        assert ip.time == sw.measures["impact_time"][i]


def test_measures_only_sweep_gives_the_same_numbers(ln_sweep):
    pars, sw = ln_sweep
    only = ri.sweep(LN, pars, 0.3, deceleration="m1", keep_grf=False, **SETTINGS)
    assert only.grf is None
    for k, v in sw.measures.items():
        assert np.array_equal(v, only.measures[k], equal_nan=True), k
    assert np.array_equal(only.peak(), sw.peak())
    with pytest.raises(ValueError, match="keep_grf=False"):
        only.curve(0)
    kept = ri.sweep(LN, {k: v[:5] for k, v in pars.items()}, 0.3, deceleration="m1",
                    keep_states=True, **SETTINGS)
    for k, v in kept.measures.items():
        assert np.array_equal(v, sw.measures[k][:5], equal_nan=True), k
    assert np.all(np.isnan(ri.sweep(LN, {"k1": [6e3]}, 0.3, **SETTINGS)
                           .measures["max_deceleration"]))


def test_measures_of_a_take_off_without_impact_peak_and_of_a_failed_run():
    hop = ri.model("hopping-1d")
    sw = ri.sweep(hop, {"v0": [0.5, 0.8, 1.2]}, 1.0, threshold=50.0)
    for i in range(3):
        t, f = sw.curve(i)
        assert np.isnan(sw.measures["impact_peak"][i])        # a half-sine: no impact peak
        assert np.isnan(sw.measures["loading_rate_20_80"][i])
        assert sw.measures["active_peak"][i] == metrics.active_peak(t, f).value
        assert sw.measures["stance_time"][i] == metrics.stance_time(t, f, 50.0)
    bad = ri.sweep(hop, {"v0": [0.8, 0.8]}, 1.0, max_steps=5, errors="ignore")
    assert np.all(bad.status == -1)
    assert all(np.all(np.isnan(v)) for v in bad.measures.values())


def test_parameter_assembly_and_initial_states_match_simulate():
    pre = with_preload(ri.model("liu-nigg"), 1.0)
    sw = ri.sweep(pre, {"k1": [5e3, 9e3, 5e3], "m3": [12.0, 12.0, 14.0]}, 0.1, keep_states=True)
    for i, (k1, m3) in enumerate([(5e3, 12.0), (9e3, 12.0), (5e3, 14.0)]):
        r = ri.simulate(pre, 0.1, params={"k1": k1, "m3": m3})
        np.testing.assert_allclose(sw.states[i, 0], np.concatenate([r.x[0], r.v[0]]), rtol=0,
                                   atol=0)
        np.testing.assert_allclose(sw.grf[i], r.grf[: sw.grf.shape[1]], rtol=RTOL)
    with pytest.raises(ValueError, match=r"run 2: .*'c1'"):
        ri.sweep(LN, {"c1": [300.0, 400.0, -1.0]}, 0.1)
    with pytest.raises(ValueError, match="deceleration must be the name of a body"):
        ri.sweep(LN, {"k1": [6e3]}, 0.1, deceleration="foot")


# ---------------------------------------------------------------- executors
def _same(a, b):
    assert np.array_equal(a.status, b.status) and np.array_equal(a.nfev, b.nfev)
    assert np.array_equal(a.n_valid, b.n_valid)
    assert np.array_equal(a.grf, b.grf, equal_nan=True)
    for k in a.measures:
        assert np.array_equal(a.measures[k], b.measures[k], equal_nan=True), k
    assert a.warnings == b.warnings


def test_sweep_on_a_thread_and_a_process_pool_equals_the_local_sweep(ln_sweep):
    pars, local = ln_sweep
    with ThreadPoolExecutor(2) as pool:
        _same(local, ri.sweep(LN, pars, 0.3, deceleration="m1", executor=pool, chunk_size=7,
                              **SETTINGS))
    few = {k: v[:6] for k, v in pars.items()}
    with ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as pool:
        remote = ri.sweep(LN, few, 0.3, deceleration="m1", executor=pool, chunk_size=3,
                          **SETTINGS)
    here = ri.sweep(LN, few, 0.3, deceleration="m1", **SETTINGS)
    _same(here, remote)


def test_fit_objective_on_an_executor_equals_the_local_one():
    r = ri.simulate(LN.with_params(k1=8e3), 0.15, dt=1 / 300)
    X = np.array([[3e3, 8e3, 1.5e4, 2.5e4]])
    local = fit.GRFObjective(LN, r.t, r.grf, {"k1": (2e3, 3e4)})(X)
    with ThreadPoolExecutor(2) as pool:
        remote = fit.GRFObjective(LN, r.t, r.grf, {"k1": (2e3, 3e4)}, executor=pool)(X)
    assert np.array_equal(local, remote) and local[1] < 1.0 < 50.0 < local[0]


def test_sweep_on_a_dask_local_cluster_equals_the_local_sweep(ln_sweep):
    distributed = pytest.importorskip(
        "dask.distributed", reason="dask.distributed is not installed (optional extra "
                                   "'cluster': pip install runimpact[cluster])")
    pars, local = ln_sweep
    few = {k: v[:8] for k, v in pars.items()}
    here = ri.sweep(LN, few, 0.3, deceleration="m1", **SETTINGS)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        remote = ri.sweep(LN, few, 0.3, deceleration="m1", executor=client.get_executor(),
                          chunk_size=3, **SETTINGS)
    _same(here, remote)


def test_curve_measures_equal_the_definitions_on_curves_with_plateaus():
    """curve_measures' shortcuts (the maximum and minimum from eight running extremes,
    the two stance scans merged, one scan of the maxima for the impact peak's
    check and the active peak) give the
    definitions' numbers on curves with plateaus and ties."""
    names = integrate.MEASURES
    checked = flat_impact = 0
    for t, f in _random_curves(300, seed=11):
        n = f.size
        fmax = float(np.max(f))
        if not (fmax > 0 and np.min(f) >= -fmax):
            continue
        for rule in ("measured", "simulated"):
            for thr in (20.0, min(20.0, 0.05 * fmax), float(np.median(f))):
                out = np.empty(len(names))
                integrate.curve_measures(t, f, n, np.empty(1), False, rule == "simulated",
                                         0.02, 0.1, thr, out)
                m = dict(zip(names, out))
                i = _scipy_impact(t, f, rule)
                a = _scipy_active(f, i)
                assert m["active_peak"] == f[a] and m["active_time"] == t[a] - t[0]
                if i > 0:
                    assert m["impact_peak"] == f[i] and m["impact_time"] == t[i] - t[0]
                    flat_impact += f[i + 1] == f[i]
                else:
                    assert np.isnan(m["impact_peak"])
                assert m["stance_time"] == metrics.stance_time(t, f, thr)
                assert m["max_grf"] == fmax
                checked += 1
    assert checked > 1000 and flat_impact > 0      # impact peaks on plateaus were seen
