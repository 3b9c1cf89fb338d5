"""Benchmark of one muscle tuning (runimpact.tuning) against two baselines, measured in one run.

Run from the repository root::

    .venv/bin/python benchmarks/bench_active.py

What is timed
-------------
library
    :meth:`runimpact.tuning.ActiveModel.tune` on the published Liu--Nigg body
    of the active-models chapter (default shoe midway between Liu & Nigg's
    shoes, 0.6 m/s), shoe change to the hard shoe, each of the three costs:
    a 7 x 7 coarse log-grid in one compiled sweep, then the compass search,
    each poll one compiled sweep of up to 8 runs (t_end 0.3 s, dt 0.1 ms).
naive loop
    The same search (same points, same order) with every point one call of
    :func:`runimpact.simulate` (compiled, one run per call) and the features
    computed from the result.
solve_ivp
    The same search with every point integrated by
    ``scipy.integrate.solve_ivp(method="RK45")`` on the equations typed by
    hand (:func:`runimpact.studies.liu_nigg.ln_rhs`), same rtol, atol, max
    step and output grid; timed on the first 30 evaluations of the J_f
    search and scaled to the whole search (the output says so).

The script prints the wall time of each (and the library's CPU time, less
affected by other jobs on a shared machine), the ratios, the load average,
and whether the library's full tuning stays within 1 s of wall time (the
target); exit status 1 if it does not or if the library and the naive loop
disagree on any cost by more than 1e-6 (relative).
"""

from __future__ import annotations

import os
import sys
import time
import warnings

import numpy as np
from scipy.integrate import solve_ivp

import runimpact as ri
from runimpact import metrics
from runimpact import tuning as tu
from runimpact.fit import FitBoundWarning
from runimpact.studies import active_models as am
from runimpact.studies import liu_nigg as ln

TARGET_S = 1.0
N_SUBSET = 30


def _features(t, f, x1, x2):
    p1 = metrics.impact_peak(t, f, rule="simulated")
    p2 = metrics.active_peak(t, f, impact=p1)
    lam = tu.soft_tissue_amplitude(t, x2 - x1)
    return {"p1": np.nan if p1 is None else p1.value, "p2": p2.value, "lam": lam}


def naive_features(active, shoe, X):
    rows = []
    for k2, c2 in X:
        r = ri.simulate(active.model(shoe, {"k2": k2, "c2": c2}), tu.T_END, dt=tu.DT)
        rows.append(_features(r.t, r.grf, r.displacement("m1"), r.displacement("m2")))
    return rows


def ivp_features(active, shoe, X):
    rows = []
    t_eval = np.arange(int(round(tu.T_END / tu.DT)) + 1) * tu.DT
    for k2, c2 in X:
        p = active.model(shoe, {"k2": k2, "c2": c2}).values()
        y0 = [0, 0, 0, 0, p["v1_0"], p["v2_0"], p["v3_0"], p["v4_0"]]
        sol = solve_ivp(ln.ln_rhs(p), (0, tu.T_END), y0, method="RK45", t_eval=t_eval,
                        rtol=1e-8, atol=1e-10, max_step=1e-3)
        f = ln.ln_ground_force(sol.y[0], sol.y[4], p)
        rows.append(_features(sol.t, f, sol.y[0], sol.y[1]))
    return rows


def main() -> int:
    active = am.published_body()
    shoe = am.shoes(active)["harder"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FitBoundWarning)
        active.tune(shoe, "J_f")                       # compile / warm up
        naive_features(active, shoe, [[6e3, 650.0]])
        ivp_features(active, shoe, [[6e3, 650.0]])
        lib = {}
        cpu = {}
        for c in tu.COSTS:
            t0, c0 = time.perf_counter(), time.process_time()
            tn = active.tune(shoe, c)
            lib[c] = (time.perf_counter() - t0, tn)
            cpu[c] = time.process_time() - c0
    print(f"{'cost':6} {'evaluations':>11} {'library (s)':>12} {'(CPU s)':>8} {'naive loop (s)':>15} {'ratio':>6}")
    ok = True
    for c, (dt, tn) in lib.items():
        pts = np.exp(tn.search.points)
        X = np.vstack([[tn.start["k2"], tn.start["c2"]], pts]) if len(pts) else pts
        t0 = time.perf_counter()
        rows = naive_features(active, shoe, X)
        dt_naive = time.perf_counter() - t0
        feats = tu.Features(*(np.array([r[k] for r in rows]) for k in ("p1", "p1", "p2", "p2", "lam")),
                            reason=[""] * len(rows))
        j = tu.cost(c, feats, active.default)
        j_lib = tu.cost(c, active.evaluate(shoe, X), active.default)
        agree = np.allclose(j, j_lib, rtol=1e-6, atol=1e-12)
        ok &= agree and dt <= TARGET_S
        n = tn.search.nfev + 50
        print(f"{c:6} {n:11d} {dt:12.3f} {cpu[c]:8.3f} {dt_naive * n / len(X):15.3f} {dt_naive * n / len(X) / dt:6.1f}"
              f"{'' if agree else '  (costs differ!)'}")
    dt, tn = lib["J_f"]
    X = np.exp(tn.search.points[:N_SUBSET])
    t0 = time.perf_counter()
    rows = ivp_features(active, shoe, X)
    dt_ivp = (time.perf_counter() - t0) / len(X) * (tn.search.nfev + 50)
    ref = naive_features(active, shoe, X)
    dev = max(abs(a["p1"] / b["p1"] - 1) for a, b in zip(rows, ref) if np.isfinite(a["p1"]))
    print(f"J_f with solve_ivp RK45 (first {len(X)} evaluations, scaled to {tn.search.nfev + 50}): "
          f"{dt_ivp:.2f} s, ratio {dt_ivp / dt:.0f}x; largest impact-peak difference {dev:.1e}")
    print(f"target: a full tuning <= {TARGET_S:g} s (wall time): {'met' if ok else 'NOT met'}; "
          f"CPU time of the slowest tuning {max(cpu.values()):.3f} s; load average "
          f"{os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
