"""Benchmark of a measures-only Liu & Nigg sweep against solve_ivp and diffrax, on the same sets.

Run from the repository root, in a fresh process::

    .venv/bin/python benchmarks/bench_peers.py              # print the table
    .venv/bin/python benchmarks/bench_peers.py --write      # also update benchmarks/RESULTS.md
    .venv/bin/python benchmarks/bench_peers.py --runs 1000  # fewer sets
    .venv/bin/python benchmarks/bench_peers.py --baseline-src /path/to/other/src
        # also time another version of the library (a checkout's ``src``) on the same
        # sets, in a child process of this run, and check its measures are the same
        # (--baseline-label "commit abc1234" names it in the table)

What is compared (the same random parameter sets for all three)
---------------------------------------------------------------
sets
    ``--runs`` (default 10,000) random (k1, c1, k2, c2): k uniform in
    1--20 kN/m, c uniform in 100--1000 N s/m (fixed seed), the rest of the
    four-body Liu & Nigg model (hard shoe, 0.6 m/s) fixed.  0.3 s of stance,
    rtol 1e-8, atol 1e-10, largest step 1 ms, GRF on a 0.1 ms grid.
library
    :func:`runimpact.sweep` with ``keep_grf=False``: every run's impact
    peak and time, active peak, loading rates and stance time computed in
    the compiled loop (runimpact.metrics' definitions), on every core.
solve_ivp
    The model's equations typed by hand in Python
    (:func:`runimpact.studies.liu_nigg.ln_rhs`), ``scipy.integrate.solve_ivp``
    (RK45, same tolerances and ``max_step``, ``t_eval`` on the grid); the GRF
    from the solution with NumPy and the impact peak by
    :func:`runimpact.metrics.impact_peak`.  Timed on a random subset
    (``--ivp-runs``, default 40) and scaled; the table says so.
diffrax
    (optional: ``pip install jax diffrax``; skipped with a message when
    absent.)  The same equations in JAX, ``diffrax.Dopri5`` with a
    ``PIDController`` at the same rtol, atol and largest step, ``SaveAt`` on
    the grid, ``jax.jit`` of ``jax.vmap`` over chunks of 1,000 sets, 64-bit
    floats, CPU; the GRF is computed inside the compiled function.  Its
    impact peaks are then read with :func:`runimpact.metrics.impact_peak`
    (not timed: this favours diffrax).  Compilation is timed apart.  XLA
    runs a chunk on threads of its own; the chunks are also timed as many
    at a time as there are cores (on threads, since JAX releases the GIL),
    and the wall ratio is taken against the faster of the two.  The goal's
    ratio is then measured interleaved: ``--repeat`` rounds of one library
    sweep followed by one diffrax run of its faster way, so that both see
    the same host, each after a pause of ``BENCH_SETTLE`` seconds (default
    1; so that neither starts while the other's threads wind down: without
    it the library's sweep right after diffrax measured up to 15 % slower);
    the table gives the ratio of the minima and the median of the rounds'
    ratios.

baseline (optional, ``--baseline-src``)
    The library's sweep from another source tree (for instance the commit
    before a change), timed the same way in a child process started by this
    run, between the library's and the peers' timings; its measures must
    agree with the library's to 1e-9 (relative), and whether they are the
    same bits is reported.

The machine is shared, so each implementation's wall time is the minimum of
``--repeat`` runs and its process CPU time is reported beside it (CPU
seconds per run do not depend on how many cores were free); the load
average is printed before and after.  The script exits with status 1 if an
implementation's impact peaks differ from the library's by more than 1e-4
(relative).

Units: SI (k [N/m], c [N s/m], forces [N], times [s]).
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

T_END, DT, RTOL, ATOL, H_MAX = 0.3, 1e-4, 1e-8, 1e-10, 1e-3
SEED = 20261220
V0 = 0.6
CHUNK = 1000            # diffrax: sets per vmapped call (bounds the memory of the states)
PEAK_TOL = 1e-4         # largest relative impact-peak difference accepted between implementations
SETTLE = float(os.environ.get('BENCH_SETTLE', '1.0'))  # pause before each interleaved timing [s]
SAME_TOL = 1e-9         # ... between two versions of the library (the same method, other roundings)


def relative_difference(a, b):
    """Largest |a / b - 1| of two measure arrays (0 where both are NaN, 1 where one is)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    nan_a, nan_b = np.isnan(a), np.isnan(b)
    if np.any(nan_a != nan_b):
        return 1.0
    x, y = a[~nan_a], b[~nan_a]
    if x.size == 0:
        return 0.0
    d = np.abs(x - y) / np.maximum(np.abs(y), np.finfo(float).tiny)
    return float(np.max(np.where(x == y, 0.0, d)))


def load():
    try:
        return "{:.1f} {:.1f} {:.1f}".format(*os.getloadavg())
    except OSError:
        return "n/a"


def timed(fn, repeat):
    """(minimum wall [s], CPU [s] of that call, result) of ``repeat`` calls."""
    best = None
    for _ in range(repeat):
        w0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        w, c = time.perf_counter() - w0, time.process_time() - c0
        if best is None or w < best[0]:
            best = (w, c, out)
    return best


def parameter_sets(n):
    rng = np.random.default_rng(SEED)
    return {"k1": rng.uniform(1e3, 2e4, n), "c1": rng.uniform(100.0, 1000.0, n),
            "k2": rng.uniform(1e3, 2e4, n), "c2": rng.uniform(100.0, 1000.0, n)}


# ---------------------------------------------------------------- library
def library_times(n, repeat):
    """Time the library's measures-only sweep of the ``n`` sets (all threads, then one).

    Returns (dict of times, measures dict, model, SweepResult).  Run in this
    process, and in the child process of ``--baseline-src``.
    """
    import numba

    import runimpact as ri
    model = ri.model("liu-nigg", shoe="hard", v0=V0)
    sets = parameter_sets(n)
    opts = dict(dt=DT, rtol=RTOL, atol=ATOL, h_max=H_MAX, keep_grf=False)
    t0 = time.perf_counter()
    ri.sweep(model, {k: v[:4] for k, v in sets.items()}, T_END, **opts)      # compile/bind
    first = time.perf_counter() - t0
    wall, cpu, sw = timed(lambda: ri.sweep(model, sets, T_END, **opts), repeat)
    threads = numba.get_num_threads()
    numba.set_num_threads(1)
    n1 = min(n, 2000)
    one_wall, one_cpu, _ = timed(lambda: ri.sweep(model, {k: v[:n1] for k, v in sets.items()},
                                                  T_END, **opts), repeat)
    numba.set_num_threads(threads)
    times = {"first": first, "wall": wall, "cpu": cpu, "threads": threads, "n1": n1,
             "one_wall": one_wall, "one_cpu": one_cpu}
    return times, sw.measures, model, sw


def baseline_times(src, n, repeat):
    """:func:`library_times` of the library in ``src``, in a child process (times, measures)."""
    import json
    import subprocess
    import tempfile
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "measures.npz"
        code = (f"import sys, json, numpy as np; sys.path.insert(0, {str(Path(__file__).parent)!r}); "
                f"import bench_peers as b; t, m, _, _ = b.library_times({n}, {repeat}); "
                f"np.savez({str(out)!r}, **m); print(json.dumps(t))")
        env = dict(os.environ, PYTHONPATH=str(Path(src).resolve()), PYTHONDONTWRITEBYTECODE="1")
        proc = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                              check=True)
        times = json.loads(proc.stdout.strip().splitlines()[-1])
        with np.load(out) as z:
            measures = {k: z[k] for k in z.files}
    return times, measures


# ---------------------------------------------------------------- solve_ivp
def ivp_peaks(values, sets, idx, grid):
    from scipy.integrate import solve_ivp

    from runimpact import metrics
    from runimpact.studies.liu_nigg import ln_ground_force, ln_rhs
    out = []
    for i in idx:
        p = dict(values, **{k: float(v[i]) for k, v in sets.items()})
        sol = solve_ivp(ln_rhs(p), (0.0, T_END), [0.0] * 4 + [V0] * 4, method="RK45", rtol=RTOL,
                        atol=ATOL, max_step=H_MAX, t_eval=grid)
        if not sol.success:
            raise RuntimeError(sol.message)
        f = ln_ground_force(sol.y[0], sol.y[4], p)
        pk = metrics.impact_peak(grid, f, rule="simulated")
        out.append(np.nan if pk is None else pk.value)
    return np.array(out)


# ---------------------------------------------------------------- diffrax
def diffrax_solver(values, grid):
    """A jitted, vmapped diffrax solve: (k1, c1, k2, c2) arrays -> GRF (sets x grid)."""
    import jax
    jax.config.update("jax_enable_x64", True)
    import diffrax
    import jax.numpy as jnp

    p = values
    m1, m2, m3, m4, g = p["m1"], p["m2"], p["m3"], p["m4"], p["g"]
    k3, k45, c4 = p["k3"], p["k4"] + p["k5"], p["c4"]
    A_c, a, b, c, d, e = p["A_c"], p["a"], p["b"], p["c"], p["d"], p["e"]

    def ground(x1, v1):
        xp = jnp.maximum(x1, 0.0)
        F = A_c * (a * xp ** b + c * xp ** d * v1 ** e)
        return jnp.where(x1 > 0, jnp.maximum(F, 0.0), 0.0)

    def f(t, y, args):
        k1, c1, k2, c2 = args
        x1, x2, x3, x4, v1, v2, v3, v4 = y
        Fg = ground(x1, v1)
        a1 = (m1 * g - Fg - k1 * (x1 - x3) - k2 * (x1 - x2) - c1 * (v1 - v3) - c2 * (v1 - v2)) / m1
        a2 = (m2 * g + k2 * (x1 - x2) - k3 * (x2 - x3) + c2 * (v1 - v2)) / m2
        a3 = (m3 * g + k1 * (x1 - x3) + k3 * (x2 - x3) - k45 * (x3 - x4) + c1 * (v1 - v3)
              - c4 * (v3 - v4)) / m3
        a4 = (m4 * g + k45 * (x3 - x4) + c4 * (v3 - v4)) / m4
        return jnp.stack([v1, v2, v3, v4, a1, a2, a3, a4])

    term = diffrax.ODETerm(f)
    solver = diffrax.Dopri5()
    ctrl = diffrax.PIDController(rtol=RTOL, atol=ATOL, dtmax=H_MAX)
    saveat = diffrax.SaveAt(ts=jnp.asarray(grid))
    y0 = jnp.array([0.0] * 4 + [V0] * 4)

    def one(args):
        sol = diffrax.diffeqsolve(term, solver, 0.0, T_END, None, y0, args=args, saveat=saveat,
                                  stepsize_controller=ctrl, max_steps=100_000)
        return ground(sol.ys[:, 0], sol.ys[:, 4])

    batched = jax.jit(jax.vmap(one))

    def chunk(k1, c1, k2, c2, s):
        sl = slice(s, s + CHUNK)
        args = tuple(jnp.asarray(np.resize(v[sl], CHUNK)) for v in (k1, c1, k2, c2))
        return np.asarray(batched(args).block_until_ready())[: len(k1[sl])]

    def run(k1, c1, k2, c2, workers=1):
        """GRF of every set; ``workers`` > 1: that many chunks at a time, on threads
        (JAX releases the GIL while a compiled call runs)."""
        starts = range(0, len(k1), CHUNK)
        if workers == 1:
            return np.vstack([chunk(k1, c1, k2, c2, s) for s in starts])
        from concurrent.futures import ThreadPoolExecutor
        with ThreadPoolExecutor(workers) as pool:
            return np.vstack(list(pool.map(lambda s: chunk(k1, c1, k2, c2, s), starts)))

    return run, jax.__version__, diffrax.__version__


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=10_000)
    ap.add_argument("--ivp-runs", type=int, default=40)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--write", action="store_true", help="update benchmarks/RESULTS.md")
    ap.add_argument("--baseline-src", default=None,
                    help="also time the library in this source tree (a checkout's src/)")
    ap.add_argument("--baseline-label", default=None,
                    help="what the table calls the baseline (default: its path), e.g. a commit")
    args = ap.parse_args(argv)
    load_before = load()

    import numba
    import scipy

    import runimpact as ri
    from runimpact import metrics
    n = args.runs
    sets = parameter_sets(n)

    # -- library ------------------------------------------------------------
    lib, lib_measures, model, sw = library_times(n, args.repeat)
    values = model.values()
    lib_wall, lib_cpu, lib_first = lib["wall"], lib["cpu"], lib["first"]
    threads, n1, one_wall, one_cpu = lib["threads"], lib["n1"], lib["one_wall"], lib["one_cpu"]
    lib_peak = lib_measures["impact_peak"]
    opts = dict(dt=DT, rtol=RTOL, atol=ATOL, h_max=H_MAX, keep_grf=False)
    curves_wall, _, swc = timed(lambda: ri.sweep(model, {k: v[:n1] for k, v in sets.items()},
                                                 T_END, **dict(opts, keep_grf=True)), 1)
    assert np.array_equal(swc.measures["impact_peak"], lib_peak[:n1], equal_nan=True)
    base_rows = []
    base_ok = True
    if args.baseline_src:
        base, base_measures = baseline_times(args.baseline_src, n, args.repeat)
        shared = [k for k in lib_measures if k in base_measures]
        same = all(np.array_equal(lib_measures[k], base_measures[k], equal_nan=True)
                   for k in shared)
        base_diff = max((relative_difference(lib_measures[k], base_measures[k]) for k in shared),
                        default=1.0)
        base_ok = base_diff <= SAME_TOL and set(base_measures) <= set(lib_measures)
        base_rows = [
            ("baseline: the library in", args.baseline_label or str(args.baseline_src)),
            ("baseline: first call", f"{base['first']:.2f} s"),
            (f"baseline: sweep(keep_grf=False), min of {args.repeat}",
             f"{base['wall']:.3f} s wall ({base['wall'] / n * 1e6:.0f} us per run), "
             f"{base['cpu']:.2f} s CPU ({base['cpu'] / n * 1e6:.0f} us CPU per run)"),
            (f"baseline: one thread, {base['n1']} runs",
             f"{base['one_wall']:.3f} s wall, {base['one_cpu']:.3f} s CPU "
             f"({base['one_cpu'] / base['n1'] * 1e6:.0f} us CPU per run)"),
            ("ratio baseline / library (wall, all threads)", f"{base['wall'] / lib_wall:.2f}x"),
            ("ratio baseline / library (CPU per run, one thread)",
             f"{(base['one_cpu'] / base['n1']) / (one_cpu / n1):.2f}x"),
            ("baseline measures equal the library's, bit for bit", str(same)),
            ("largest measure difference, baseline vs library",
             f"{base_diff:.1e} (relative; accepted up to {SAME_TOL:g}; a NaN against a "
             f"number counts as 1)"),
        ]

    # -- solve_ivp -----------------------------------------------------------
    grid = sw.t
    rng = np.random.default_rng(SEED + 1)
    idx = np.sort(rng.choice(n, min(args.ivp_runs, n), replace=False))
    ivp_wall, ivp_cpu, ivp_peak = timed(lambda: ivp_peaks(values, sets, idx, grid), 1)
    ivp_scaled = ivp_wall * n / len(idx)
    ivp_diff = np.max(np.abs(ivp_peak / lib_peak[idx] - 1))

    rows = [
        ("machine", f"{platform.machine()}, {os.cpu_count()} cores (shared), Python "
                    f"{platform.python_version()}, NumPy {np.__version__}, SciPy {scipy.__version__}, "
                    f"Numba {numba.__version__} ({threads} threads)"),
        ("sets", f"{n} random (k1, c1, k2, c2) of liu-nigg (hard, {V0} m/s); t_end {T_END} s, "
                 f"grid {DT:g} s, rtol {RTOL:g}, atol {ATOL:g}, max step {H_MAX:g} s"),
        ("load average before", load_before),
        ("library: first call (binding the kernels to the model)", f"{lib_first:.2f} s"),
        (f"library: sweep(keep_grf=False), min of {args.repeat}",
         f"{lib_wall:.3f} s wall ({lib_wall / n * 1e6:.0f} us per run), {lib_cpu:.2f} s CPU "
         f"({lib_cpu / n * 1e6:.0f} us CPU per run)"),
        (f"library: one thread, {n1} runs, min of {args.repeat}",
         f"{one_wall:.3f} s wall, {one_cpu:.3f} s CPU ({one_cpu / n1 * 1e6:.0f} us CPU per run)"),
        (f"library: with the GRF curves kept, {n1} runs", f"{curves_wall:.3f} s wall"),
        ("library: runs with an impact peak", f"{int(np.sum(np.isfinite(lib_peak)))} of {n}"),
        (f"solve_ivp RK45: {len(idx)} runs, scaled to {n}",
         f"{ivp_scaled:.1f} s ({ivp_wall:.2f} s for {len(idx)}; {ivp_wall / len(idx) * 1e3:.1f} ms "
         f"per run)"),
        (f"ratio solve_ivp / library (wall, library on {threads} threads)",
         f"{ivp_scaled / lib_wall:.0f}x"),
        ("ratio solve_ivp / library (CPU per run)",
         f"{(ivp_cpu / len(idx)) / (lib_cpu / n):.0f}x"),
        ("largest impact-peak difference, solve_ivp vs library", f"{ivp_diff:.1e} (relative)"),
    ] + base_rows
    ok = ivp_diff <= PEAK_TOL and base_ok
    try:
        run, jax_v, dfx_v = diffrax_solver(values, grid)
    except ImportError as err:
        rows.append(("diffrax", f"skipped: {err.name or err} is not installed "
                                f"(pip install jax diffrax)"))
    else:
        k = [sets[name] for name in ("k1", "c1", "k2", "c2")]
        t0 = time.perf_counter()
        run(*[v[:CHUNK] for v in k])
        dfx_compile = time.perf_counter() - t0
        dfx_wall, dfx_cpu, G = timed(lambda: run(*k), args.repeat)
        cores = os.cpu_count() or 1
        dfx2_wall, dfx2_cpu, G2 = timed(lambda: run(*k, workers=cores), args.repeat)
        assert np.array_equal(G, G2)
        best_wall = min(dfx_wall, dfx2_wall)
        best_cpu = min(dfx_cpu, dfx2_cpu)
        # Interleaved: one library sweep, then one diffrax run of its faster
        # way, in turn, so that both see the same host (its speed drifts by
        # tens of per cent over the minutes between the timings above).
        workers = cores if dfx2_wall <= dfx_wall else 1
        rounds = []
        for _ in range(args.repeat):
            time.sleep(SETTLE)
            lw, lc, _ = timed(lambda: ri.sweep(model, sets, T_END, **opts), 1)
            time.sleep(SETTLE)
            dw, dc, _ = timed(lambda: run(*k, workers=workers), 1)
            rounds.append((lw, lc, dw, dc))
        rl = np.array(rounds)
        i_wall = rl[:, 2].min() / rl[:, 0].min()
        i_cpu = rl[:, 3].min() / rl[:, 1].min()
        i_med_wall = float(np.median(rl[:, 2] / rl[:, 0]))
        i_med_cpu = float(np.median(rl[:, 3] / rl[:, 1]))
        dfx_peak = np.array([np.nan if (p := metrics.impact_peak(grid, G[i], rule="simulated"))
                             is None else p.value for i in range(n)])
        dfx_diff = float(np.nanmax(np.abs(dfx_peak / lib_peak - 1)))
        same_found = bool(np.array_equal(np.isnan(dfx_peak), np.isnan(lib_peak)))
        ok = ok and dfx_diff <= PEAK_TOL and same_found
        rows += [
            ("diffrax", f"jax {jax_v}, diffrax {dfx_v}, Dopri5 + PIDController, jit(vmap) over "
                        f"chunks of {CHUNK}, float64, CPU"),
            ("diffrax: compilation + first chunk", f"{dfx_compile:.1f} s"),
            (f"diffrax: {n} runs after compilation, min of {args.repeat}", f"{dfx_wall:.2f} s wall "
             f"({dfx_wall / n * 1e6:.0f} us per run), {dfx_cpu:.2f} s CPU "
             f"(XLA's own threads: {dfx_cpu / dfx_wall:.1f} cores busy)"),
            (f"diffrax: the same, {cores} chunks at a time on {cores} threads, min of {args.repeat}",
             f"{dfx2_wall:.2f} s wall, {dfx2_cpu:.2f} s CPU (the same GRF curves)"),
            ("ratio diffrax / library (wall, diffrax's faster way)",
             f"{best_wall / lib_wall:.1f}x"),
            ("ratio diffrax / library (CPU, diffrax's cheaper way)", f"{best_cpu / lib_cpu:.1f}x"),
            (f"interleaved, {args.repeat} rounds: library sweep, then diffrax's faster way "
             f"({workers} chunk{'s' if workers > 1 else ''} at a time)",
             f"library {rl[:, 0].min():.3f} s wall, {rl[:, 1].min():.2f} s CPU; diffrax "
             f"{rl[:, 2].min():.2f} s wall, {rl[:, 3].min():.2f} s CPU (minima)"),
            ("ratio diffrax / library, interleaved (of the minima; median of the rounds)",
             f"wall {i_wall:.1f}x ({i_med_wall:.1f}x), CPU {i_cpu:.1f}x ({i_med_cpu:.1f}x)"),
            ("goal: >= 5x diffrax (wall and CPU, interleaved)",
             "met" if min(i_wall, i_cpu) >= 5 else "not met"),
            ("largest impact-peak difference, diffrax vs library",
             f"{dfx_diff:.1e} (relative); same runs with an impact peak: {same_found}"),
        ]
    rows += [
        ("goal: 10^4 runs in <= 1 s wall on 2 cores",
         f"{'met' if lib_wall * 1e4 / n <= 1.0 else 'not met'} "
         f"({lib_wall * 1e4 / n:.2f} s for 10^4, from this run)"),
    ]
    rows += [("load average after", load()),
             ("verdict", "PASS" if ok else "FAIL: impact peaks (or the baseline's measures) differ")]
    w = max(len(k) for k, _ in rows)
    text = "\n".join(f"{k:<{w}}  {v}" for k, v in rows)
    print(text)
    if args.write:
        write_section("bench_peers", "Peers: library, solve_ivp and diffrax on the same sets",
                      "Produced by `benchmarks/bench_peers.py --write` (one fresh process, a "
                      "shared machine: see the load average).", rows)
    return 0 if ok else 1


def write_section(name, title, intro, rows):
    """Replace this script's section of RESULTS.md (between its markers), keep the rest."""
    path = Path(__file__).with_name("RESULTS.md")
    begin, end = f"<!-- {name} -->", f"<!-- /{name} -->"
    body = "\n".join([begin, f"## {title}", "", intro, "", "| quantity | value |", "|---|---|"]
                     + [f"| {k.strip()} | {v} |" for k, v in rows] + [end])
    old = path.read_text() if path.exists() else "# Benchmark results\n"
    if begin in old and end in old:
        new = old[:old.index(begin)] + body + old[old.index(end) + len(end):]
    else:
        new = old.rstrip("\n") + "\n\n" + body + "\n"
    path.write_text(new)


if __name__ == "__main__":
    sys.exit(main())
