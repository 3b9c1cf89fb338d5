"""Benchmark of the planar multibody layer (runimpact.planar).

Run from the repository root::

    .venv/bin/python benchmarks/bench_planar.py

Every figure is a ratio against a baseline measured in the same run, on
the same generated equations:

1. *Integrator.*  :func:`runimpact.planar.simulate` (compiled Dormand--Prince
   calling the compiled right-hand side) against
   ``scipy.integrate.solve_ivp(method="RK45")`` calling the same compiled
   right-hand side from Python, at the same ``rtol``, ``atol`` and
   ``max_step``, output on the same grid.
2. *Mass-matrix solve.*  The generated Cholesky factorisation against
   ``numpy.linalg.solve`` (LAPACK LU) inside the compiled right-hand side:
   cost of one evaluation (a compiled loop of 100,000 calls) and of one
   simulation.
3. *Stiff contacts.*  Steps and evaluations of the explicit integrator as the
   foot contact stiffens (x1, x10, x100 the base stiffness and damping), with
   and without the 1 ms step limit, against the implicit ``solve_ivp``
   methods (``LSODA``, ``Radau``) on the same right-hand side.
4. *Sweeps.*  :func:`runimpact.planar.sweep` of 200 parameter sets against a
   Python loop of :func:`runimpact.planar.simulate` over the same sets (the
   largest difference of their GRFs is printed).
5. *The pin-linked chapter's designed experiment.*  One stance of its truth
   (angle-driven, three wobbling masses, 12 degrees of freedom) and of its
   rigid model; one reduced rigid fit (the book's) and one full rigid fit
   (the stored fits' settings) with :func:`runimpact.fit.fit_planar`.

The model: a sagittal trunk-thigh-shank-foot chain, 11 degrees of freedom
(free base x, z, trunk angle; hip, knee and ankle driven by quintic splines;
Allen-type wobbling masses in thigh and shank, 3 DOF each; a linear
Miller & Hamill wobbling mass in the trunk, 2 DOF), three foot points with
Allen et al.'s vertical and horizontal laws (illustrative coefficients:
the published powers of ten are lost in the seed's OCR), landing at
5 m/s forward, 0.8 m/s down, until take-off.  Units SI.
"""

from __future__ import annotations

import platform
import sys
import time

import numba
import numpy as np
from scipy.integrate import solve_ivp

from runimpact import contact as ct
from runimpact import planar as pl

RTOL, ATOL, H_MAX, DT = 1e-8, 1e-10, 1e-3, 1e-4
T_END = 0.25
REPEAT = 5

BASE_CONTACT = dict(k1f=5e4, k2f=1e6, k3f=5e4, k4f=8.0, k5f=3000.0, k6f=50.0,
                    k1h=5e4, k2h=1e6, k3h=5e4, k4h=1.0, k5h=500.0, k6h=100.0)


def model() -> pl.PlanarModel:
    tt = np.linspace(0.0, 0.3, 31)
    trunk = pl.Segment("trunk", 45.0, 2.5, com=(0, 0.3), points={"hip": (0, 0.0)})
    thigh = pl.Segment("thigh", 4.0, 0.15, com=(0, -0.18),
                       points={"proximal": (0, 0), "distal": (0, -0.42)})
    shank = pl.Segment("shank", 1.5, 0.05, com=(0, -0.19),
                       points={"proximal": (0, 0), "distal": (0, -0.43)})
    foot = pl.Segment("foot", 1.0, 0.004, com=(0.05, -0.04),
                      points={"heel": (-0.05, -0.07), "ball": (0.13, -0.07), "toe": (0.19, -0.07)})
    joints = [pl.Joint("hip", "trunk", "thigh", "hip", drive=pl.Spline(tt, 0.3 - 0.5 * tt)),
              pl.Joint("knee", "thigh", "shank", "distal", drive=pl.Spline(tt, -0.2 - 1.0 * tt)),
              pl.Joint("ankle", "shank", "foot", "distal", drive=pl.Spline(tt, 0.1 + 0.2 * tt**2))]
    wob = [pl.WobblingMass("shank_w", "shank", 2.0, 0.02, (0, -0.19), pl.AllenCoupling("k7s", "k8s")),
           pl.WobblingMass("thigh_w", "thigh", 6.0, 0.1, (0, -0.18), pl.AllenCoupling("k7t", "k8t")),
           pl.WobblingMass("trunk_w", "trunk", 15.0, 0.5, (0, 0.3),
                           pl.LinearCoupling("kl", "cl", "kp", "cp"))]
    fore_v = ct.AllenContact({"k1": "k1f", "k2": "k2f", "k3": "k3f"})
    fore_h = ct.AllenHorizontalContact({"k4": "k4f", "k5": "k5f", "k6": "k6f"})
    heel_v = ct.AllenContact({"k1": "k1h", "k2": "k2h", "k3": "k3h"})
    heel_h = ct.AllenHorizontalContact({"k4": "k4h", "k5": "k5h", "k6": "k6h"})
    contacts = [pl.ContactPoint("foot", "heel", heel_v, heel_h),
                pl.ContactPoint("foot", "ball", fore_v, fore_h),
                pl.ContactPoint("foot", "toe", fore_v, fore_h)]
    params = dict(k7s=1e7, k8s=300.0, k7t=1e7, k8t=300.0, eps_wobble=1e-6,
                  kl=2e4, cl=300.0, kp=2e4, cp=300.0, **BASE_CONTACT)
    return pl.PlanarModel("bench-leg", [trunk, thigh, shank, foot], joints, pl.Base("trunk"),
                          wob, contacts, params)


INITIAL = dict(com_velocity=(5.0, -0.8), touchdown=True)


def best(fn, repeat=REPEAT):
    times = []
    out = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def scipy_run(c, p, y0, t_end, method, max_step=H_MAX, rtol=RTOL, atol=ATOL):
    dy = np.empty_like(y0)

    def f(t, y):
        c.rhs(t, np.ascontiguousarray(y), p, dy)
        return dy.copy()

    def takeoff(t, y):
        return c.grf(np.ascontiguousarray(y), p) - 1e-9 if t > 1e-3 else 1.0
    takeoff.terminal = True
    takeoff.direction = -1
    kw = dict(max_step=max_step) if max_step else {}
    return solve_ivp(f, (0.0, t_end), y0, method=method, rtol=rtol, atol=atol,
                     t_eval=np.arange(0.0, t_end, DT), events=takeoff, **kw)


@numba.njit
def rhs_loop(rhs, y, p, n):
    dy = np.empty_like(y)
    s = 0.0
    for i in range(n):
        y[0] += 1e-12
        rhs(0.01, y, p, dy)
        s += dy[-2]
    return s


def main():
    print(f"planar benchmark: Python {platform.python_version()}, numba {numba.__version__}, "
          f"{platform.machine()}, {numba.config.NUMBA_NUM_THREADS} threads")
    m = model()
    t0 = time.perf_counter()
    eq = m.derive()
    t_derive = time.perf_counter() - t0
    t0 = time.perf_counter()
    c = m.compiled()
    t_compile = time.perf_counter() - t0
    print(f"model: {len(eq.q)} coordinates, {len(m.splines)} splines, {len(m.contacts)} contact points; "
          f"derive {t_derive:.2f} s, generate + compile (or load) {t_compile:.2f} s")

    # 1. integrator ------------------------------------------------------
    sim = lambda: pl.simulate(m, T_END, stop_at_takeoff=True, dt=DT, rtol=RTOL, atol=ATOL,  # noqa: E731
                              h_max=H_MAX, **INITIAL)
    r = sim()
    t_lib, r = best(sim)
    p = m.parameter_vector()
    y0 = m.initial_state(**INITIAL)
    t_run, _ = best(lambda: c.run(y0, p, T_END, DT, RTOL, ATOL, H_MAX, 2_000_000, True))
    t_sp, sol = best(lambda: scipy_run(c, p, y0, T_END, "RK45"), repeat=3)
    t_stop = r.t[-1]
    n = min(len(sol.t), len(r.t))
    dz = np.max(np.abs(sol.y[1, :n] - r.q["z"][:n]))
    print("\n1. integrator (same generated rhs, rtol 1e-8, atol 1e-10, max step 1 ms, to take-off)")
    print(f"   library, integration only : {t_run * 1e3:8.2f} ms  ({r.nfev} rhs evaluations, "
          f"take-off {t_stop * 1e3:.1f} ms, peak GRF {r.grf_z.max():.0f} N)")
    print(f"   library simulate (+ all {len(c.output_names)} outputs on {len(r.t)} rows): {t_lib * 1e3:.2f} ms")
    print(f"   solve_ivp RK45            : {t_sp * 1e3:8.2f} ms  ({sol.nfev} rhs evaluations)")
    print(f"   ratio (integration only)  : {t_sp / t_run:8.1f}x   "
          f"(largest base-height difference {dz:.1e} m)")
    print(f"   ratio (simulate)          : {t_sp / t_lib:8.1f}x")

    # 2. Cholesky vs LAPACK -----------------------------------------------
    cl = m.compiled(solver="lapack")
    y = y0.copy()
    rhs_loop(c.rhs, y.copy(), p, 10)
    rhs_loop(cl.rhs, y.copy(), p, 10)
    N = 100_000
    t_ch, _ = best(lambda: rhs_loop(c.rhs, y.copy(), p, N), 3)
    t_la, _ = best(lambda: rhs_loop(cl.rhs, y.copy(), p, N), 3)
    dy1, dy2 = np.empty_like(y0), np.empty_like(y0)
    c.rhs(0.01, y0, p, dy1)
    cl.rhs(0.01, y0, p, dy2)
    run = lambda cc: cc.run(y0, p, T_END, DT, RTOL, ATOL, H_MAX, 2_000_000, True)  # noqa: E731
    run(cl)
    t_rc, _ = best(lambda: run(c))
    t_rl, _ = best(lambda: run(cl))
    print("\n2. mass-matrix solve inside the compiled rhs (11 x 11)")
    print(f"   Cholesky: {t_ch / N * 1e9:7.0f} ns per rhs, {t_rc * 1e3:6.2f} ms per run")
    print(f"   LAPACK  : {t_la / N * 1e9:7.0f} ns per rhs, {t_rl * 1e3:6.2f} ms per run")
    print(f"   ratio   : {t_la / t_ch:7.2f}x per rhs, {t_rl / t_rc:.2f}x per run  "
          f"(largest difference of du/dt {np.max(np.abs(dy1 - dy2)):.1e})")

    # 3. stiff contacts ----------------------------------------------------
    print("\n3. stiffer foot contacts (k1, k2, k3 scaled), to take-off")
    print("   scale  stance | DOP5, 1 ms max step    | DOP5, no max step      | LSODA              | Radau")
    print("            [ms] | evals  per ms    [ms]  | evals  per ms    [ms]  | evals  [ms] ratio  | evals  [ms] ratio")
    for scale in (1.0, 10.0, 100.0, 1000.0):
        ms = m.with_params(**{k: v * scale for k, v in BASE_CONTACT.items() if k[:2] in ("k1", "k2", "k3")})
        ps = ms.parameter_vector()
        ys = ms.initial_state(**INITIAL)
        t1, res1 = best(lambda: c.run(ys, ps, T_END, DT, RTOL, ATOL, H_MAX, 5_000_000, True), 3)
        t2, res2 = best(lambda: c.run(ys, ps, T_END, DT, RTOL, ATOL, 1.0, 5_000_000, True), 3)
        t3, s3 = best(lambda: scipy_run(c, ps, ys, T_END, "LSODA", max_step=None), 1)
        t4, s4 = best(lambda: scipy_run(c, ps, ys, T_END, "Radau", max_step=None), 1)
        stance = res1[0][-1] * 1e3
        print(f"   {scale:5.0f} {stance:7.1f} | {res1[3]:5d} {res1[3] / stance:7.1f} {t1 * 1e3:7.2f}  | "
              f"{res2[3]:5d} {res2[3] / stance:7.1f} {t2 * 1e3:7.2f}  | "
              f"{s3.nfev:5d} {t3 * 1e3:6.1f} {t3 / t1:5.0f}x | {s4.nfev:5d} {t4 * 1e3:6.1f} {t4 / t1:5.0f}x")
    print("   (ratio: implicit solve_ivp time / compiled DOP5 time with the 1 ms step limit, same rhs)")

    # 4. sweeps -------------------------------------------------------------
    n_runs = 200
    k1 = np.linspace(2.5e4, 1.0e5, n_runs)
    vz = np.linspace(-1.0, -0.6, n_runs)
    kw = dict(stop_at_takeoff=True, touchdown=True, dt=DT)
    pl.sweep(m, {"k1f": k1[:2]}, T_END, com_velocity=(5.0, vz[:2]), **kw)
    t_sw, sw = best(lambda: pl.sweep(m, {"k1f": k1}, T_END, com_velocity=(5.0, vz), **kw), 3)
    t0 = time.perf_counter()
    loop = [pl.simulate(m.with_params(k1f=a), T_END, com_velocity=(5.0, b), **kw) for a, b in zip(k1, vz)]
    t_loop = time.perf_counter() - t0
    diff = max(np.max(np.abs(sw.grf_z[i, :sw.n_valid[i]] - r.grf_z[:sw.n_valid[i]])) for i, r in enumerate(loop))
    print(f"\n4. sweep of {n_runs} runs (k1f and touchdown velocity varied, to take-off)")
    print(f"   planar.sweep            : {t_sw:7.3f} s  ({t_sw / n_runs * 1e3:.2f} ms per run, "
          f"{numba.get_num_threads()} threads)")
    print(f"   loop of planar.simulate : {t_loop:7.3f} s  -> ratio {t_loop / t_sw:.1f}x; "
          f"largest GRF difference {diff:.1e} N")

    # 5. the pin-linked chapter's designed experiment ------------------------
    import warnings

    from runimpact import fit
    from runimpact.studies import pin_linked as pk
    target, res = pk.truth_target()
    truth, rigid = res.model, res.model.rigid()
    init = pk.truth_initial()
    sim = dict(dt=1e-3, stop_at_takeoff=True, **init)
    pl.simulate(rigid, 0.3, **sim)
    t_truth, rt = best(lambda: pl.simulate(truth, 0.3, **sim))
    t_rigid, _ = best(lambda: pl.simulate(rigid, 0.3, **sim))
    print(f"\n5. designed experiment: one stance to take-off ({rt.t[-1] * 1e3:.0f} ms, 1 ms output)")
    print(f"   truth ({len(truth.coordinate_names)} coordinates) : {t_truth * 1e3:6.2f} ms "
          f"({rt.nfev} rhs evaluations; target <= 50 ms)")
    print(f"   rigid ({len(rigid.coordinate_names)} coordinates)  : {t_rigid * 1e3:6.2f} ms")
    for label, settings in (("reduced", dict(popsize=pk.REDUCED_SETTINGS["popsize"],
                                             maxiter=pk.REDUCED_SETTINGS["maxiter"])),
                            ("full", dict(popsize=pk.FIT_SETTINGS["popsize"],
                                          maxiter=pk.FIT_SETTINGS["maxiter"]))):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", fit.FitBoundWarning)
            f = pk.fit_condition(target, rigid, pk.rigid_free(init), "unrestricted", init, seed=0,
                                 **settings)
        print(f"   {label} rigid fit (unrestricted): {f.elapsed:6.1f} s, {f.nfev} simulations, "
              f"objective {f.objective:.2f} %  (target <= 120 s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
