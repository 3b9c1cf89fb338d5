"""Benchmark of the fast core against a naive SciPy baseline (Liu & Nigg model).

Run from the repository root, in a fresh process (the JIT compile time is
measured on the first calls)::

    .venv/bin/python benchmarks/bench_core.py            # prints the table
    .venv/bin/python benchmarks/bench_core.py --write    # also writes benchmarks/RESULTS.md

What is compared
----------------
library
    :func:`runimpact.simulate` and :func:`runimpact.sweep` on the four-body
    Liu & Nigg model (hard shoe, 0.6 m/s): generated, Numba-compiled
    right-hand side and Dormand--Prince 5(4) integrator.
baseline
    The same model typed by hand as a Python right-hand side, integrated
    with ``scipy.integrate.solve_ivp(method="RK45")`` at the same ``rtol``,
    ``atol`` and ``max_step``, evaluated on the same output grid
    (``t_eval``) to the same ``t_end``; the GRF is computed from the
    solution with NumPy (the library computes it too).
reference
    The hand-written right-hand side with ``solve_ivp(method="DOP853",
    rtol=1e-12, atol=1e-14)``, for the accuracy of the impact peak: the
    first local maximum of the sampled GRF before 50 ms (:func:`first_maximum`,
    so that the reference needs only 50 ms), which the script checks is the
    library's impact peak (:func:`runimpact.metrics.impact_peak`,
    ``rule="simulated"``) on every curve of the sweep.

The sweep has 1,000 parameter sets (k1 uniform in 1--20 kN/m, c1 uniform in
100--1000 N s/m, fixed seed).  The baseline is timed on a random subset of
100 of them and scaled by 10 (the output says so).  The script exits with
status 1 if the sweep speed-up is below 20, the library's impact peaks
differ from the reference by more than 0.1 %, or the first maximum is not
the library's impact peak on some curve.

Units: SI (k1 [N/m], c1 [N s/m], forces [N], times [s]).
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np
import scipy
from scipy.integrate import solve_ivp

T_END = 0.3          # simulated time [s]
DT = 1e-4            # output interval [s]
RTOL, ATOL = 1e-8, 1e-10
H_MAX = 1e-3         # largest step [s]
N_SWEEP = 1000
N_SUBSET = 100
PEAK_WINDOW = 0.050  # impact peak: first local maximum before this time [s]
TARGET_RATIO = 20.0
TARGET_ACCURACY = 1e-3
SEED = 20240601

# Liu & Nigg 2000, hard shoe (SI units), as in the model notes.
LN = dict(m1=6.15, m2=6.00, m3=12.58, m4=50.34, k1=6.0e3, k2=6.0e3, k3=10.0e3, k4=10.0e3,
          k5=18.0e3, c1=300.0, c2=650.0, c4=1900.0, A_c=2.0, a=1.0e6, b=1.38, c=2.0e4, d=0.75,
          e=1, g=9.81)
V0 = 0.6             # touchdown velocity of every mass [m/s]


# ---------------------------------------------------------------- baseline
# The naive baseline: the Liu & Nigg equations typed by hand in plain Python
# (runimpact.studies.liu_nigg.ln_rhs, independent of the generated code),
# integrated by scipy's solve_ivp.
# Imported when first used, so that main() times the library's own import.
def ln_rhs(p):
    from runimpact.studies.liu_nigg import ln_rhs as hand_typed
    return hand_typed(p)


def ln_grf(x1, v1, p):
    from runimpact.studies.liu_nigg import ln_ground_force
    return ln_ground_force(x1, v1, p)


def scipy_run(p, t_grid, method="RK45", rtol=RTOL, atol=ATOL):
    sol = solve_ivp(ln_rhs(p), (0.0, t_grid[-1]), [0.0] * 4 + [V0] * 4, method=method,
                    rtol=rtol, atol=atol, max_step=H_MAX, t_eval=t_grid)
    if not sol.success:
        raise RuntimeError(sol.message)
    return ln_grf(sol.y[0], sol.y[4], p), sol.nfev


def first_maximum(t, grf):
    """First local maximum of the sampled GRF before PEAK_WINDOW: (t [s], F [N]) or None.

    A comparison of integrators on the output grid, not the impact-peak rule:
    main() checks that it equals runimpact.metrics.impact_peak (the library's
    one definition) on the sweep's curves.
    """
    g = np.asarray(grf)
    idx = np.flatnonzero((g[1:-1] > g[:-2]) & (g[1:-1] >= g[2:])) + 1
    idx = idx[t[idx] < PEAK_WINDOW]
    return (t[idx[0]], g[idx[0]]) if idx.size else None


def rhs_cost(cs, y, p, n=200_000):
    """Seconds per call of the generated right-hand side, called from compiled code."""
    import numba
    rhs = cs.rhs

    @numba.njit
    def loop(y, p, dy, n):
        for i in range(n):
            y[0] += 1e-12 * dy[0]          # keep the call from being hoisted
            rhs(0.0, y, p, dy)

    y = y.copy()
    y[0] = 1e-3                        # in contact: the contact law is evaluated
    dy = np.zeros_like(y)
    loop(y, p, dy, 10)
    t0 = time.perf_counter()
    loop(y, p, dy, n)
    return (time.perf_counter() - t0) / n


_COLD = """
import time
t0 = time.perf_counter()
import runimpact as ri
m = ri.model("liu-nigg")
t1 = time.perf_counter()
ri.simulate(m, 0.3)
t2 = time.perf_counter()
ri.sweep(m, {"k1": [6e3, 7e3]}, 0.3)
t3 = time.perf_counter()
print(t1 - t0, t2 - t1, t3 - t2)
"""


def cold_compile():
    """First-call times [s] in a fresh process with an empty Numba cache directory.

    Returns (import, first simulate(), first sweep()).
    """
    import subprocess
    import tempfile
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        out = subprocess.run([sys.executable, "-c", _COLD], env=env, capture_output=True, text=True,
                             check=True)
    return tuple(float(x) for x in out.stdout.split())


def timed(fn, repeat):
    """Median and minimum wall time [s] of ``repeat`` calls."""
    ts = []
    out = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        ts.append(time.perf_counter() - t0)
    return float(np.median(ts)), float(np.min(ts)), out


def fmt_t(s):
    return f"{s * 1e3:.3f} ms" if s < 1 else f"{s:.2f} s"


# ---------------------------------------------------------------- main
def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--write", action="store_true", help="write benchmarks/RESULTS.md")
    args = ap.parse_args(argv)

    # -- JIT compile, on the first calls of a fresh process -----------------
    t0 = time.perf_counter()
    import runimpact as ri
    from runimpact.simulate import compiled
    t_import = time.perf_counter() - t0

    model = ri.model("liu-nigg", shoe="hard", v0=V0)
    t0 = time.perf_counter()
    cs = compiled(model)                      # SymPy derivation + code generation
    t_derive = time.perf_counter() - t0
    t0 = time.perf_counter()
    first = ri.simulate(model, T_END, dt=DT, rtol=RTOL, atol=ATOL, h_max=H_MAX)   # Numba compiles
    t_jit_sim = time.perf_counter() - t0
    t0 = time.perf_counter()
    ri.sweep(model, {"k1": [6e3, 7e3]}, T_END, dt=DT, rtol=RTOL, atol=ATOL, h_max=H_MAX)
    t_jit_sweep = time.perf_counter() - t0

    grid = first.t
    p0 = dict(LN)
    cold = cold_compile()

    # -- (a) one simulation ------------------------------------------------
    lib_one, lib_one_min, r = timed(
        lambda: ri.simulate(model, T_END, dt=DT, rtol=RTOL, atol=ATOL, h_max=H_MAX), 200)
    base_one, base_one_min, (g_base, nfev_base_one) = timed(lambda: scipy_run(p0, grid), 10)
    # Where simulate()'s time goes: its two compiled calls, timed alone
    # (CompiledSystem.run = the integrator, .evaluate = outputs and
    # accelerations on the grid); the rest is Python.
    vals = model.values()
    pvec = np.array([vals[n] for n in cs.param_names])
    y0 = model.initial_state(vals)
    t_int, _, (tt, yy, *_) = timed(
        lambda: cs.run(y0, pvec, T_END, DT, RTOL, ATOL, H_MAX, 1_000_000, True), 200)
    t_int_nodense, _, _ = timed(
        lambda: cs.run(y0, pvec, T_END, T_END, RTOL, ATOL, H_MAX, 1_000_000, True), 200)
    outs = np.empty((len(tt), len(cs.output_names)))
    acc = np.empty_like(yy)
    t_eval_rows, _, _ = timed(lambda: cs.evaluate(yy, pvec, outs, acc), 200)
    t_rhs = rhs_cost(cs, y0, pvec)

    # -- (b) sweep of 1,000 parameter sets -----------------------------------
    rng = np.random.default_rng(SEED)
    k1 = rng.uniform(1.0e3, 20.0e3, N_SWEEP)
    c1 = rng.uniform(100.0, 1000.0, N_SWEEP)
    lib_sweep, lib_sweep_min, sw = timed(
        lambda: ri.sweep(model, {"k1": k1, "c1": c1}, T_END, dt=DT, rtol=RTOL, atol=ATOL, h_max=H_MAX), 3)
    subset = np.sort(rng.choice(N_SWEEP, N_SUBSET, replace=False))
    base_curves, base_nfev = {}, []
    t0 = time.perf_counter()
    for i in subset:
        g, nf = scipy_run(p0 | {"k1": k1[i], "c1": c1[i]}, grid)
        base_curves[i] = g
        base_nfev.append(nf)
    base_subset = time.perf_counter() - t0
    base_sweep = base_subset * N_SWEEP / N_SUBSET
    ratio_sweep = base_sweep / lib_sweep
    ratio_one = base_one_min / lib_one_min      # minima: least disturbed by other jobs
    all_to_t_end = bool(np.all(sw.status == 0))

    # -- the first maximum is the library's impact peak on every curve -----
    from runimpact import metrics

    def same_peak(t_i, g_i):
        p, q = metrics.impact_peak(t_i, g_i, rule="simulated"), first_maximum(t_i, g_i)
        return (p is None and q is None) or (p is not None and q is not None
                                             and (p.time, p.value) == (float(q[0]), float(q[1])))

    rule_mismatch = sum(not same_peak(*sw.curve(i)) for i in range(N_SWEEP))

    # -- accuracy of the impact peak vs the tight reference -----------------
    acc_grid = grid[grid <= PEAK_WINDOW + 10 * DT]
    g_ref, _ = scipy_run(p0, acc_grid, method="DOP853", rtol=1e-12, atol=1e-14)
    ref_peak = first_maximum(acc_grid, g_ref)
    err_lib_one = abs(first_maximum(r.t, r.grf)[1] / ref_peak[1] - 1)
    err_base_one = abs(first_maximum(grid, g_base)[1] / ref_peak[1] - 1)
    err_lib, err_base, no_peak, dt_peak = [], [], 0, []
    for i in subset:
        g_ref_i, _ = scipy_run(p0 | {"k1": k1[i], "c1": c1[i]}, acc_grid, method="DOP853",
                               rtol=1e-12, atol=1e-14)
        pr = first_maximum(acc_grid, g_ref_i)
        t_i, g_i = sw.curve(i)
        pl = first_maximum(t_i, g_i)
        pb = first_maximum(grid, base_curves[i])
        if pr is None:
            no_peak += 1
            assert pl is None, f"run {i}: library finds an impact peak the reference does not"
            continue
        err_lib.append(abs(pl[1] / pr[1] - 1))
        err_base.append(abs(pb[1] / pr[1] - 1))
        dt_peak.append(abs(pl[0] - pr[0]))
    err_lib_max = max([err_lib_one] + err_lib)
    err_base_max = max([err_base_one] + err_base)
    curve_diff = max(np.max(np.abs(sw.curve(i)[1] - base_curves[i])) / np.max(base_curves[i])
                     for i in subset)

    ok_ratio = ratio_sweep >= TARGET_RATIO
    ok_acc = err_lib_max <= TARGET_ACCURACY
    ok_rule = rule_mismatch == 0
    rows = [
        ("machine", f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
                    f"NumPy {np.__version__}, SciPy {scipy.__version__}, Numba "
                    f"{__import__('numba').__version__}"),
        ("model", f"liu-nigg (hard shoe, {V0} m/s); t_end {T_END} s, output dt {DT:g} s, "
                  f"rtol {RTOL:g}, atol {ATOL:g}, max step {H_MAX:g} s"),
        ("import runimpact", fmt_t(t_import)),
        ("derive + generate (SymPy, first call)", fmt_t(t_derive)),
        ("JIT compile: first simulate() (kernels from disk cache)", fmt_t(t_jit_sim)),
        ("JIT compile: first sweep() (kernels from disk cache)", fmt_t(t_jit_sweep)),
        ("JIT compile, empty cache: import (kernels compile eagerly)", fmt_t(cold[0])),
        ("JIT compile, empty cache: first simulate() incl. derivation", fmt_t(cold[1])),
        ("JIT compile, empty cache: first sweep()", fmt_t(cold[2])),
        ("(a) one run: library simulate() (median of 200)", f"{fmt_t(lib_one)} (min {fmt_t(lib_one_min)})"),
        ("(a) one run: baseline RK45 (median of 10)", f"{fmt_t(base_one)} (min {fmt_t(base_one_min)})"),
        ("(a) ratio baseline / library (of the minima)", f"{ratio_one:.1f}x (of the medians: "
                                                          f"{base_one / lib_one:.1f}x)"),
        ("    generated RHS, one call (compiled loop)", f"{t_rhs * 1e9:.0f} ns; x nfev "
                                                         f"{r.nfev} = {fmt_t(t_rhs * r.nfev)}"),
        ("    simulate(): integrator incl. dense output", fmt_t(t_int)),
        ("    simulate(): integrator, no grid output", fmt_t(t_int_nodense)),
        ("    simulate(): outputs + accelerations on the grid", fmt_t(t_eval_rows)),
        ("    simulate(): Python (validation, events, result)",
         fmt_t(max(lib_one - t_int - t_eval_rows, 0.0))),
        (f"(b) sweep of {N_SWEEP}: library sweep() (median of 3)", f"{fmt_t(lib_sweep)} "
         f"({lib_sweep / N_SWEEP * 1e6:.0f} us per run)"),
        (f"(b) sweep of {N_SWEEP}: baseline RK45", f"{fmt_t(base_sweep)} (timed on a random subset of "
         f"{N_SUBSET}: {fmt_t(base_subset)}, scaled x{N_SWEEP // N_SUBSET})"),
        ("(b) ratio baseline / library", f"{ratio_sweep:.1f}x (target >= {TARGET_RATIO:g}x)"),
        ("all sweep runs reached t_end (same work as baseline)", str(all_to_t_end)),
        ("nfev per simulation: library (subset mean)", f"{sw.nfev[subset].mean():.1f} (all 1000: "
                                                        f"{sw.nfev.mean():.1f}; default run: {r.nfev})"),
        ("nfev per simulation: baseline (subset mean)", f"{np.mean(base_nfev):.1f} (default run: "
                                                        f"{nfev_base_one})"),
        ("reference impact peak (DOP853, rtol 1e-12)", f"{ref_peak[1]:.3f} N at {ref_peak[0] * 1e3:.1f} ms"),
        ("impact peak error: library (max over default + subset)", f"{err_lib_max:.2e} "
         f"(target <= {TARGET_ACCURACY:g})"),
        ("impact peak error: baseline (max)", f"{err_base_max:.2e}"),
        ("impact peak time difference: library (max)", f"{max(dt_peak, default=0) * 1e3:.3f} ms"),
        ("runs without an impact peak before 50 ms", f"{no_peak} of {N_SUBSET}"),
        ("first maximum != metrics.impact_peak (sweep curves)", f"{rule_mismatch} of {N_SWEEP}"),
        ("GRF curves, library vs baseline (max abs diff / peak)", f"{curve_diff:.1e}"),
        ("verdict", "PASS" if ok_ratio and ok_acc and ok_rule else
         "FAIL: " + ", ".join(x for x, ok in (("speed-up", ok_ratio), ("accuracy", ok_acc),
                                              ("peak rule", ok_rule)) if not ok)),
    ]
    w = max(len(k) for k, _ in rows)
    text = "\n".join(f"{k:<{w}}  {v}" for k, v in rows)
    print(text)
    if args.write:
        from bench_peers import write_section      # the same results file, its own section
        write_section("bench_core", "Core: simulate() and sweep() against a SciPy baseline",
                      "Produced by `benchmarks/bench_core.py --write` (one fresh process). "
                      "Wall times on a shared machine vary by tens of per cent between runs.",
                      rows)
    return 0 if ok_ratio and ok_acc and ok_rule else 1


if __name__ == "__main__":
    sys.exit(main())
