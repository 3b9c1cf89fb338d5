"""Compiled Dormand--Prince 5(4) integrator with dense output and take-off event.

Why not :func:`scipy.integrate.solve_ivp`?  It is the reference this
library is tested against, but each of its steps runs Python code, so one
impact simulation costs milliseconds; sweeps of thousands of simulations,
genetic-algorithm fits and live widgets need microseconds.  This module
runs the same method (the Dormand--Prince pair with the error control and
step-size rules of ``solve_ivp``'s ``RK45``, and the same fourth-order dense
output) compiled with Numba, calling a generated right-hand side
(:mod:`runimpact.codegen`).  ``tests/test_simulate.py`` checks it against
``solve_ivp`` and against analytic solutions; ``benchmarks/`` measures it.

Status codes returned by :func:`dopri5`
---------------------------------------
``0``  reached ``t_end``; ``1`` stopped at take-off (the GRF fell back to
zero after contact); ``-1`` too many steps; ``-2`` step size underflow;
``-3`` non-finite state or derivative; ``-4`` the run could not start (the
first step the initial state and tolerances ask for is below the resolution
of time); ``-6`` the output would exceed :data:`MAX_OUTPUT_BYTES`; ``-5`` the
output grid does not resolve the GRF peak (set by the
callers, :func:`measure_run` and :func:`runimpact.simulate`, which compare
the output with the largest GRF at the integrator's steps).

Besides the output, :func:`dopri5` returns the take-off times it located
(the GRF falling to zero after contact, bisected on the dense output, in
every mode) and the largest GRF it met at the ends of its accepted steps.
Output arrays follow the simulated, not the requested, duration: a run
keeps at most :data:`FIRST_ROWS` rows at first (or the requested grid, if
smaller), and one that needs more is run again with four times as many
(the same steps, so the same numbers).

Sweeps (:func:`runimpact.sweep`) integrate several runs together: in
:func:`sweep_lanes_serial` each of ``lanes`` runs in flight has its own
time, step size and status, and every attempted step evaluates the stages
of all of them with one call of a generated ``rhs_lanes``, whose
logarithms and exponentials are vector operations over the runs
(:mod:`runimpact.vecmath`); the GRF of a whole grid is computed the same
way, by a generated ``grf_batch``.  Per run the operations are those of
:func:`_dopri5_core`, in the same order: with the scalar fallback of
:mod:`runimpact.vecmath` the numbers are the same bits as one run at a
time (:func:`sweep_measures_serial`), and otherwise they differ where the
vector functions differ in the last place (and what follows from that: a
step size changed in its last place; ``tests/test_vecmath.py``).

A corrupt on-disk cache of these kernels (a truncated file, say) is
deleted and the kernels recompiled, with a warning (:func:`_jit`).
"""

from __future__ import annotations

import threading
import warnings
from pathlib import Path

import numba
import numpy as np
from numba import types

__all__ = ["dopri5", "evaluate", "sweep_measures_serial", "sweep_kernels",
           "measure_run", "curve_measures", "MEASURES", "STATUS_MESSAGES", "RunStatus", "MAX_EVENTS",
           "PEAK_RESOLUTION", "RHS_SIGNATURE", "GRF_SIGNATURE", "OUTPUTS_SIGNATURE",
           "GRF_BATCH_SIGNATURE", "RHS_LANES_SIGNATURE", "GRF_LANES_SIGNATURE"]

# The generated functions are compiled with these signatures and passed to
# the kernels below as first-class function pointers: the kernels are then
# compiled once, cached on disk, and shared by every model.
_vec = types.float64[::1]
RHS_SIGNATURE = types.void(types.float64, _vec, _vec, _vec)
GRF_SIGNATURE = types.float64(_vec, _vec)
OUTPUTS_SIGNATURE = types.void(_vec, _vec, _vec)
#: ``grf_batch(Y, p, out, m, W)`` (:func:`runimpact.codegen.generate_batch_source`).
GRF_BATCH_SIGNATURE = types.void(types.float64[:, ::1], _vec, _vec, types.int64,
                                 types.float64[:, ::1])
#: ``rhs_lanes(t, Y, P, DY, m, W)`` (:func:`runimpact.codegen.generate_lanes_source`).
RHS_LANES_SIGNATURE = types.void(_vec, types.float64[:, ::1], types.float64[:, ::1],
                                 types.float64[:, ::1], types.int64, types.float64[:, ::1])
#: ``grf_lanes(Y, P, out, m, W)`` (:func:`runimpact.codegen.generate_grf_lanes_source`).
GRF_LANES_SIGNATURE = types.void(types.float64[:, ::1], types.float64[:, ::1], _vec,
                                 types.int64, types.float64[:, ::1])
_RHS = types.FunctionType(RHS_SIGNATURE)
_GRF = types.FunctionType(GRF_SIGNATURE)
_OUT = types.FunctionType(OUTPUTS_SIGNATURE)
_mat = types.float64[:, ::1]
_DOPRI5_SIGNATURE = types.Tuple((_vec, _mat, types.int64, types.int64, _vec, _vec))(
    _RHS, _GRF, _vec, _vec, types.float64, types.float64, types.float64, types.float64,
    types.float64, types.int64, types.boolean)

STATUS_MESSAGES = {
    0: "reached the end time",
    1: "stopped at take-off",
    -1: "exceeded the maximum number of steps",
    -2: "step size fell below the resolution of time (the problem may be stiff or singular)",
    -3: "the state or its derivative became non-finite (NaN or infinity)",
    -4: ("the run could not start: the first step that the initial state and the tolerances "
         "ask for is below the resolution of time (check the touchdown velocities and atol)"),
    -5: ("the output grid does not resolve the GRF peak: the largest GRF at the integrator's "
         "steps exceeds the largest on the output grid by more than 5 % (reduce dt)"),
    -6: ("the output would exceed 2 GiB (MAX_OUTPUT_BYTES): raise dt, reduce t_end, or stop "
         "at take-off"),
}

#: Largest memory the output of one run may take [bytes] (status ``-6`` beyond).
MAX_OUTPUT_BYTES = 2 * 1024 ** 3

class RunStatus:
    """Per-run status of a sweep: what :attr:`status` (an int array) means."""

    @property
    def ok(self) -> np.ndarray:
        """Boolean mask of the runs that did not fail."""
        return self.status >= 0

    @property
    def failed(self) -> np.ndarray:
        """Indices of the failed runs."""
        return np.flatnonzero(self.status < 0)

    @property
    def messages(self) -> list[str]:
        """The status message of every run."""
        return [STATUS_MESSAGES.get(int(s), f"unknown status {int(s)}") for s in self.status]


#: Take-off times kept per run (later ones are dropped, and the last kept is NaN-marked).
MAX_EVENTS = 256

#: Largest relative shortfall of the output's peak GRF against the peak at the
#: integrator's steps before a run is reported as unresolved (status -5).
PEAK_RESOLUTION = 0.05

# Dormand & Prince (1980) coefficients, as in scipy.integrate.RK45.
_C = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0])
_A = np.array([
    [0.0, 0.0, 0.0, 0.0, 0.0],
    [1 / 5, 0.0, 0.0, 0.0, 0.0],
    [3 / 40, 9 / 40, 0.0, 0.0, 0.0],
    [44 / 45, -56 / 15, 32 / 9, 0.0, 0.0],
    [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0.0],
    [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656],
])
_B = np.array([35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84])
_E = np.array([-71 / 57600, 0.0, 71 / 16695, -71 / 1920, 17253 / 339200, -22 / 525, 1 / 40])
_P = np.array([
    [1.0, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
    [0.0, 0.0, 0.0, 0.0],
    [0.0, 131558114200 / 32700410799, -68118460800 / 10900136933, 87487479700 / 32700410799],
    [0.0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
    [0.0, 127303824393 / 49829197408, -318862633887 / 49829197408, 701980252875 / 199316789632],
    [0.0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
    [0.0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423],
])

# The dense output's polynomial skips the second stage (see _dense).
assert not _P[1].any()

_SAFETY, _MIN_FACTOR, _MAX_FACTOR = 0.9, 0.2, 10.0
#: An accepted step of the largest size h_max with an error norm below this
#: is followed by another of h_max: the step factor
#: min(_MAX_FACTOR, _SAFETY * en ** -0.2) is then at least 0.9 * 0.59 ** -0.2
#: = 1.00015 (above 1 by far more than the power's and the product's
#: roundings), so min(h * factor, h_max) = h_max, the same number without
#: computing the power (most steps of a run limited by h_max).
_EN_STAYS_AT_H_MAX = 0.59
assert _SAFETY * _EN_STAYS_AT_H_MAX ** -0.2 > 1.0001 and _MAX_FACTOR > 1.0
# The tableau's entries as scalars, for the lane kernel's written-out stage sums.
(_A10,), (_A20, _A21), (_A30, _A31, _A32) = _A[1, :1], _A[2, :2], _A[3, :3]
(_A40, _A41, _A42, _A43), (_A50, _A51, _A52, _A53, _A54) = _A[4, :4], _A[5, :5]
_B0, _B1, _B2, _B3, _B4, _B5 = _B[:6]
_EPS = 2.220446049250313e-16


def _cache_files(func):
    """This module's on-disk kernel cache files (index ``.nbi`` and data ``.nbc``)."""
    from numba.core.caching import FunctionCache
    root = Path(FunctionCache(func)._impl.locator.get_cache_path())
    stem = Path(__file__).stem + "."
    return [f for f in root.glob(stem + "*") if f.suffix in (".nbi", ".nbc")]


def _jit(*args, **kwargs):
    """``numba.njit(*args, cache=True, **kwargs)`` that survives a damaged cache.

    Numba loads a cached kernel when the decorator runs (these kernels have
    explicit signatures, so at import).  If that fails (a truncated or
    otherwise unreadable cache file), the kernel's cache files are deleted
    and the kernel is compiled again, with a :class:`RuntimeWarning`.
    """
    def deco(func):
        try:
            return numba.njit(*args, cache=True, **kwargs)(func)
        except numba.core.errors.NumbaError:
            raise               # a compilation error, not a damaged cache
        except Exception as err:  # noqa: BLE001 - any failure to load the cache
            removed = []
            for f in _cache_files(func.py_func if hasattr(func, "py_func") else func):
                try:
                    f.unlink()
                    removed.append(f.name)
                except OSError:
                    pass
            warnings.warn(f"runimpact: the compiled-kernel cache of {func.__name__!r} could not "
                          f"be loaded ({type(err).__name__}: {err}); deleted {removed} and "
                          f"recompiled", RuntimeWarning, stacklevel=2)
            return numba.njit(*args, cache=True, **kwargs)(func)
    return deco


@_jit()
def _norm(x):
    return np.sqrt(np.mean(x * x))


@_jit(inline="always")
def _dense(y, Q, theta, out):
    """y(t + theta h) from the dense-output polynomial Q of the step [t, t + h].

    ``Q[k, j] = h sum_i K[i, j] P[i, k]`` (computed once per accepted step
    from its stages K; row 1 of P is zero), evaluated by Horner's rule:
    ``y + theta (Q0 + theta (Q1 + theta (Q2 + theta Q3)))``, four
    multiply-adds per component.  Every output row of both of
    :func:`_dopri5_core`'s modes is evaluated this way, so their grid states
    are the same numbers.
    """
    n = y.shape[0]
    for j in range(n):
        out[j] = y[j] + theta * (Q[0, j] + theta * (Q[1, j] + theta * (Q[2, j] + theta * Q[3, j])))


#: Internal status of :func:`_dopri5_core`: the output arrays are full (never
#: returned by :func:`dopri5`, which runs the core again with more rows).
_MORE_ROWS = -7
#: Output rows that :func:`dopri5` allocates first (at most the requested grid).
FIRST_ROWS = 1 << 16


_CORE_SIGNATURE = types.Tuple((_vec, _mat, types.int64, types.int64, _vec, _vec, types.int64))(
    _RHS, _GRF, _vec, _vec, types.float64, types.float64, types.float64, types.float64,
    types.float64, types.int64, types.boolean, types.boolean, _mat, types.int64, _vec, _vec,
    types.int64, types.int64[::1])


@_jit(_CORE_SIGNATURE, error_model="numpy")
def _dopri5_core(rhs, grf, y0, p, t_end, dt_out, rtol, atol, h_max, max_steps, stop_at_takeoff,
                 store, y_grid, acc_col, a_out, y_max, rows_cap, cols):
    """The integrator of :func:`dopri5`, storing the states or only what is read from them.

    With ``store`` the states on the grid (and the take-off and end rows)
    are returned, as :func:`dopri5` does.  Without it nothing grows: at
    every grid row ``i`` the state entries the GRF reads go to
    ``y_grid[:, i]`` (``y_grid[k, i]`` is entry ``cols[1 + k]``, for
    ``k < cols[0]``; the caller computes the GRF of all rows at once,
    :func:`measure_run`); with ``acc_col >= 0``
    the state derivative ``acc_col`` (``rhs(0, y, p)``, as :func:`evaluate`
    computes it) to ``a_out[i]``, and ``y_max`` receives the largest value
    of each coordinate ``y[:n // 2]`` over the grid rows (the state must be
    ``[q, u]``, as a :class:`~runimpact.models.System`'s is; ``y_max`` must
    start at ``-inf``, and its velocity entries are left as they are).  Both modes take the same steps and evaluate the same dense
    output, so their grid states are the same numbers.  The last returned
    value is the number of rows written (states or grid rows).

    With ``store``, at most ``rows_cap`` rows are kept: a run that needs more
    returns status :data:`_MORE_ROWS`, and :func:`_dopri5_rows` runs it again
    with more (the same steps, so the same numbers).  The output arrays are
    allocated once and never reassigned here: an array variable that is
    reassigned inside the step loop costs Numba's atomic reference counting
    at every pass of every loop it lives through (a third of a measures-only
    run when the arrays grew in place).
    """
    n = y0.shape[0]
    n_out = int(np.floor(t_end / dt_out + 1e-9)) + 2
    max_rows = max(1024, MAX_OUTPUT_BYTES // (8 * (n + 1)))
    cap = max(2, min(n_out, rows_cap)) if store else 1
    t_out = np.empty(cap)
    y_out = np.empty((cap, n))
    ev = np.empty(MAX_EVENTS)
    n_ev = 0
    peak = np.zeros(2)
    K = np.empty((7, n))
    Q = np.empty((4, n))
    y = y0.copy()
    y_new = np.empty(n)
    y_tmp = np.empty(n)
    y_g = np.empty(n)
    d_g = np.empty(n)
    err = np.empty(n)
    scale = np.empty(n)
    t = 0.0
    t_out[0] = 0.0
    y_out[0] = y
    n_gc = cols[0]
    if not store:
        for k in range(n_gc):
            y_grid[k, 0] = y[cols[1 + k]]
        if acc_col >= 0:
            rhs(0.0, y, p, d_g)
            a_out[0] = d_g[acc_col]
        for j in range(n // 2):
            y_max[j] = max(y_max[j], y[j])     # branch-free: a branch here costs 3x
    for j in range(n):
        if not np.isfinite(y[j]):
            return t_out[:1].copy(), y_out[:1].copy(), -3, 0, ev[:0].copy(), peak, 1
    rhs(t, y, p, K[0])
    nfev = 1
    for j in range(n):
        if not np.isfinite(K[0, j]):
            return t_out[:1].copy(), y_out[:1].copy(), -3, nfev, ev[:0].copy(), peak, 1
    # Initial step (Hairer, Norsett & Wanner, as solve_ivp's select_initial_step).
    for j in range(n):
        scale[j] = atol + abs(y[j]) * rtol
    d0 = _norm(y / scale)
    d1 = _norm(K[0] / scale)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h0 = min(h0, t_end)
    if not (h0 > 0.0 and np.isfinite(h0)):
        return t_out[:1].copy(), y_out[:1].copy(), -4, nfev, ev[:0].copy(), peak, 1
    for j in range(n):
        y_tmp[j] = y[j] + h0 * K[0, j]
    rhs(t + h0, y_tmp, p, K[1])
    nfev += 1
    d2 = _norm((K[1] - K[0]) / scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1 / 5)
    h = min(100 * h0, h1, h_max)
    if not (h > 0.0 and np.isfinite(h)):
        return t_out[:1].copy(), y_out[:1].copy(), -4, nfev, ev[:0].copy(), peak, 1

    i_out = 1
    next_out = dt_out
    # The stages' rows, as views made once.
    K1, K2, K3, K4, K5, K6 = K[1], K[2], K[3], K[4], K[5], K[6]
    status = 0
    f0 = grf(y, p)
    in_contact = f0 > 0.0
    if f0 > 0.0:
        peak[0] = f0
    steps = 0
    rejected = False
    err_exp = -1.0 / 5.0
    while t < t_end:
        if steps >= max_steps:
            status = -1
            break
        steps += 1
        # The step must move t: h at least a few units in the last place of t.
        if not (h > 4.0 * _EPS * abs(t)) or h <= 0.0:
            status = -2
            break
        if t + h > t_end:
            h = t_end - t
        for s in range(1, 6):
            # (row by row over the stages, each row a vector loop over the
            # state: every component gets the same operations in the same
            # order as a sum over the stages, so the same bits)
            for j in range(n):
                y_tmp[j] = y[j]
            for r in range(s):
                c = h * _A[s, r]
                for j in range(n):
                    y_tmp[j] += c * K[r, j]
            # (one view per stage, made once: a view taken here, or an element
            # taken from a tuple of them, costs reference counting per call)
            ts = t + _C[s] * h
            if s == 1:
                rhs(ts, y_tmp, p, K1)
            elif s == 2:
                rhs(ts, y_tmp, p, K2)
            elif s == 3:
                rhs(ts, y_tmp, p, K3)
            elif s == 4:
                rhs(ts, y_tmp, p, K4)
            else:
                rhs(ts, y_tmp, p, K5)
        for j in range(n):
            y_new[j] = y[j]
        for r in range(6):
            c = h * _B[r]
            for j in range(n):
                y_new[j] += c * K[r, j]
        rhs(t + h, y_new, p, K6)
        nfev += 6
        finite = True
        for j in range(n):
            err[j] = 0.0
        for r in range(7):
            c = _E[r]
            for j in range(n):
                err[j] += c * K[r, j]
        for j in range(n):
            err[j] = h * err[j]
            scale[j] = atol + max(abs(y[j]), abs(y_new[j])) * rtol
            if not (np.isfinite(y_new[j]) and np.isfinite(K[6, j])):
                finite = False
        if not finite:
            if h > 1e-12:
                h *= 0.25
                continue
            status = -3
            break
        # RMS norm of err / scale (as np.sqrt(np.mean(...)), without an array).
        en = 0.0
        for j in range(n):
            q = err[j] / scale[j]
            en += q * q
        en = np.sqrt(en / n)
        if not np.isfinite(en):
            h *= 0.25
            rejected = True
            continue
        if en > 1.0:
            h *= max(_MIN_FACTOR, _SAFETY * en ** err_exp)
            rejected = True
            continue
        # Accepted step [t, t + h].
        t_new = t + h
        # The step's dense-output polynomial Q (see _dense; written out here:
        # an array passed to an inlined function costs reference counting).
        for k in range(4):
            for j in range(n):
                acc = K[0, j] * _P[0, k]
                for i in range(2, 7):
                    acc += K[i, j] * _P[i, k]
                Q[k, j] = h * acc
        f_new = grf(y_new, p)
        if f_new > peak[0]:
            peak[0] = f_new
            peak[1] = t_new
        stop = False
        t_stop = t_new
        hi = 1.0
        if in_contact and f_new <= 0.0:
            lo, hi = 0.0, 1.0
            for _ in range(60):
                mid = 0.5 * (lo + hi)
                _dense(y, Q, mid, y_tmp)
                if grf(y_tmp, p) > 0.0:
                    lo = mid
                else:
                    hi = mid
            t_stop = t + hi * h
            if n_ev < MAX_EVENTS:
                ev[n_ev] = t_stop
                n_ev += 1
            in_contact = False
            stop = stop_at_takeoff
        elif f_new > 0.0:
            in_contact = True
        t_lim = t_stop if stop else t_new
        full = False
        more = False
        # The grid rows of this step.  Two loops, and the dense output
        # (_dense's Horner rule, the same roundings) written out in each: an
        # array passed to an inlined function costs atomic reference
        # counting at every row.
        if store:
            while next_out <= t_lim + 1e-12 * dt_out and i_out < n_out - 1:
                theta = (next_out - t) / h
                if theta > 1.0:
                    theta = 1.0
                if i_out + 1 >= t_out.shape[0]:
                    if t_out.shape[0] >= max_rows:
                        full = True
                    else:
                        more = True
                    break
                t_out[i_out] = next_out
                for j in range(n):
                    y_out[i_out, j] = y[j] + theta * (Q[0, j] + theta * (
                        Q[1, j] + theta * (Q[2, j] + theta * Q[3, j])))
                i_out += 1
                next_out = i_out * dt_out
        else:
            while next_out <= t_lim + 1e-12 * dt_out and i_out < n_out - 1:
                theta = (next_out - t) / h
                if theta > 1.0:
                    theta = 1.0
                for j in range(n):
                    y_g[j] = y[j] + theta * (Q[0, j] + theta * (
                        Q[1, j] + theta * (Q[2, j] + theta * Q[3, j])))
                for k in range(n_gc):
                    y_grid[k, i_out] = y_g[cols[1 + k]]
                if acc_col >= 0:
                    rhs(0.0, y_g, p, d_g)
                    a_out[i_out] = d_g[acc_col]
                for j in range(n // 2):
                    y_max[j] = max(y_max[j], y_g[j])
                i_out += 1
                next_out = i_out * dt_out
        if full:
            status = -6
            break
        if more:
            status = _MORE_ROWS
            break
        if stop:
            if store and t_out[i_out - 1] < t_stop:
                if i_out >= t_out.shape[0]:
                    status = _MORE_ROWS
                    break
                t_out[i_out] = t_stop
                _dense(y, Q, hi, y_out[i_out])   # the state the bisection found
                i_out += 1
            status = 1
            break
        t = t_new
        for j in range(n):
            y[j] = y_new[j]
            K[0, j] = K[6, j]
        if h == h_max and en < _EN_STAYS_AT_H_MAX and not rejected:
            h = h_max           # (what the factor below gives, without its power)
        else:
            if en == 0.0:
                factor = _MAX_FACTOR
            else:
                factor = min(_MAX_FACTOR, _SAFETY * en ** err_exp)
            if rejected:
                factor = min(1.0, factor)
            h = min(h * factor, h_max)
        rejected = False
    if store and status == 0 and t_out[i_out - 1] < t - 1e-12:
        if i_out >= t_out.shape[0]:
            status = _MORE_ROWS
        else:
            t_out[i_out] = t
            y_out[i_out] = y
            i_out += 1
    rows = min(i_out, t_out.shape[0])
    return t_out[:rows].copy(), y_out[:rows].copy(), status, nfev, ev[:n_ev].copy(), peak, i_out


@_jit(types.Tuple((_vec, _mat, types.int64, types.int64, _vec, _vec, types.int64))(
    _RHS, _GRF, _vec, _vec, types.float64, types.float64, types.float64, types.float64,
    types.float64, types.int64, types.boolean, _vec), error_model="numpy")
def _dopri5_rows(rhs, grf, y0, p, t_end, dt_out, rtol, atol, h_max, max_steps, stop_at_takeoff,
                 y_max):
    """:func:`_dopri5_core` storing the states, run again with more rows until they fit.

    The first run keeps up to :data:`FIRST_ROWS` rows (or the whole
    requested grid if smaller, as for every ordinary run); each further run
    four times as many, up to the grid or :data:`MAX_OUTPUT_BYTES`.  Output
    arrays so follow the simulated, not the requested, duration.
    """
    n = y0.shape[0]
    n_out = int(np.floor(t_end / dt_out + 1e-9)) + 2
    max_rows = max(1024, MAX_OUTPUT_BYTES // (8 * (n + 1)))
    cap = min(n_out, FIRST_ROWS)
    none = np.empty(0)
    no_rows = np.empty((1, n))
    no_cols = np.zeros(1, dtype=np.int64)
    while True:
        res = _dopri5_core(rhs, grf, y0, p, t_end, dt_out, rtol, atol, h_max, max_steps,
                           stop_at_takeoff, True, no_rows, -1, none, y_max, cap, no_cols)
        if res[2] != _MORE_ROWS:
            return res
        cap = max(cap + 2, min(4 * cap, n_out, max_rows))


@_jit(_DOPRI5_SIGNATURE, error_model="numpy")
def dopri5(rhs, grf, y0, p, t_end, dt_out, rtol, atol, h_max, max_steps, stop_at_takeoff):
    """Integrate ``dy/dt = rhs(t, y)`` from 0 to ``t_end``.

    Parameters
    ----------
    rhs : compiled function ``rhs(t, y, p, dy)``
    grf : compiled function ``grf(y, p)`` -> vertical GRF [N]
    y0 : ndarray
        Initial state (SI units).
    p : ndarray
        Parameter vector (SI units).
    t_end : float
        End time [s].
    dt_out : float
        Output interval [s] (dense output on a uniform grid).
    rtol, atol : float
        Relative and absolute tolerances, as in ``solve_ivp``.
    h_max : float
        Largest step [s].
    max_steps : int
        Largest number of accepted plus rejected steps.
    stop_at_takeoff : bool
        Stop when the GRF returns to zero after contact, at the crossing
        located on the dense output (last output row).

    Returns
    -------
    t_out : ndarray (m,)
    y_out : ndarray (m, n)
    status : int
    nfev : int
        Right-hand-side evaluations.
    takeoffs : ndarray (k,)
        Take-off times [s] (GRF falling to zero after contact), located by
        bisection on the dense output; at most :data:`MAX_EVENTS`.
    peak : ndarray (2,)
        Largest GRF at the ends of the accepted steps [N] and its time [s]
        (``[0, 0]`` without contact).
    """
    t, y, status, nfev, ev, peak, _ = _dopri5_rows(
        rhs, grf, y0, p, t_end, dt_out, rtol, atol, h_max, max_steps, stop_at_takeoff,
        np.empty(y0.shape[0]))
    return t, y, status, nfev, ev, peak


@_jit(types.void(_RHS, _OUT, _mat, _vec, _mat, _mat))
def evaluate(rhs, outputs, y, p, outs, deriv):
    """Outputs and state derivatives at every row of ``y`` (in place)."""
    for i in range(y.shape[0]):
        outputs(y[i], p, outs[i])
        rhs(0.0, y[i], p, deriv[i])


# ---------------------------------------------------------------------------
# Measures of a GRF curve, compiled.  runimpact.metrics calls these same
# kernels (after validating its inputs), and the metrics sweep below calls
# them in its compiled loop: one definition of each measure.  Each mirrors
# the SciPy/NumPy routine the definition is written in (scipy.signal's
# find_peaks and peak_prominences, numpy.gradient); tests/test_measures.py
# checks them against those on random curves with plateaus and ties.
# ---------------------------------------------------------------------------

_i64 = types.int64
_f64 = types.float64
_TINY = np.finfo(float).tiny


#: Samples a block scan (:func:`next_maximum`, :func:`run_end`,
#: :func:`first_equal`) tests at once.
_BLOCK = 64


@_jit(types.UniTuple(_i64, 2)(_vec, _i64, _i64), error_model="numpy")
def next_maximum(x, m, i):
    """The next local maximum of ``x[:m]`` scanning from index ``i`` (start at 1).

    As ``scipy.signal.find_peaks`` (its ``_local_maxima_1d``): a maximum is
    a sample or a flat run of equal samples with a lower neighbour on each
    side, reported at the run's middle (rounded down).  Returns ``(index,
    i_next)``, ``index = -1`` when there is none; scan on from ``i_next``.

    The scan can stop only at a sample above the one before and not below
    the one after; blocks of :data:`_BLOCK` samples with none such are
    skipped after counting them in a vector loop (as :func:`run_end`).
    """
    i_max = m - 1
    while i < i_max:
        stop = i_max
        if i >= 1 and i + _BLOCK <= i_max:
            c = 0
            for k in range(i, i + _BLOCK):
                ku = np.uint64(k)
                c += (x[ku - np.uint64(1)] < x[ku]) & (x[ku + np.uint64(1)] <= x[ku])
            if c == 0:
                i += _BLOCK
                continue
            stop = i + _BLOCK
        while i < stop:
            if x[i - 1] < x[i]:
                i_ahead = i + 1
                while i_ahead < i_max and x[i_ahead] == x[i]:
                    i_ahead += 1
                if x[i_ahead] < x[i]:
                    return (i + i_ahead - 1) // 2, i_ahead + 1
            i += 1
    return -1, m


@_jit(_f64(_vec, _i64, _i64), error_model="numpy")
def prominence(x, m, peak):
    """Topographic prominence of the maximum ``x[peak]`` in ``x[:m]``.

    As ``scipy.signal.peak_prominences`` with no window: the drop from the
    peak to the higher of the lowest points on either side before the
    curve rises above the peak (or ends).
    """
    v = x[peak]
    left_min = v
    i = peak
    while i >= 0 and x[i] <= v:
        if x[i] < left_min:
            left_min = x[i]
        i -= 1
    right_min = v
    i = peak
    while i <= m - 1 and x[i] <= v:
        if x[i] < right_min:
            right_min = x[i]
        i += 1
    return v - max(left_min, right_min)


@_jit(types.boolean(_vec, _i64, _i64, _f64), error_model="numpy")
def prominent(x, m, peak, thr):
    """Whether ``prominence(x, m, peak) >= thr``, with walks that stop early.

    The same answer for every input: rounding of ``v - a`` is monotone in
    ``a``, so ``v - max(left_min, right_min) >= thr`` holds exactly when
    ``v - left_min >= thr`` and ``v - right_min >= thr``, and
    ``v - left_min >= thr`` exactly when some sample ``x[i]`` of the left
    walk has ``v - x[i] >= thr`` (``left_min`` is one of them); likewise on
    the right.  Each walk stops at its first such sample, so a tall peak
    costs a few samples, not two walks to the curve's ends.  (NaN and
    infinities answer as :func:`prominence` does: a NaN peak or threshold
    never passes, and ``inf - inf`` fails like the NaN prominence it makes.)
    """
    v = x[peak]
    i = peak
    found = False
    while i >= 0 and x[i] <= v:
        if v - x[i] >= thr:
            found = True
            break
        i -= 1
    if not found:
        return False
    i = peak
    while i <= m - 1 and x[i] <= v:
        if v - x[i] >= thr:
            return True
        i += 1
    return False


@_jit(_i64(_vec, _i64), error_model="numpy")
def argmax(x, m):
    """Index of the first largest value of ``x[:m]`` (``numpy.argmax``; NaN wins)."""
    best = 0
    for i in range(1, m):
        if x[i] > x[best] or (x[i] != x[i] and x[best] == x[best]):
            best = i
        if x[best] != x[best]:
            return best
    return best


@_jit(_i64(_vec, _i64, _i64, _i64, _f64), error_model="numpy")
def _best_maximum(f, m, pos, after, thr):
    """The highest local maximum of ``f[:m]`` after index ``after`` whose
    prominence is at least ``thr`` (the first of equals), scanning the
    maxima from ``pos`` (:func:`next_maximum`); -1 for none."""
    best = -1
    while True:
        pk, pos = next_maximum(f, m, pos)
        if pk < 0:
            return best
        # (the cheap tests first: the same answer)
        if pk > after and (best < 0 or f[pk] > f[best]) and prominent(f, m, pk, thr):
            best = pk


@_jit(types.UniTuple(_i64, 2)(_vec, _vec, _i64, _i64, types.boolean, _f64, _f64),
      error_model="numpy")
def _impact_scan(t, f, m, i_top, simulated, min_prominence, max_time):
    """``(impact, best)`` given ``i_top = argmax(f, m)``: :func:`impact_index`,
    and the highest maximum after the first prominent one whose prominence
    passes the same threshold (:func:`_best_maximum`, -1 for none).  When there is an
    impact peak, ``best`` is the active peak's candidate (:func:`_active_from`):
    the maxima scanned on from where the first one ended are those
    :func:`next_maximum` finds from ``impact + 1``."""
    fmax = f[i_top]
    thr = max(min_prominence * fmax, _TINY)
    first = -1
    pos = 1
    while True:
        pk, pos = next_maximum(f, m, pos)
        if pk < 0:
            return -1, -1
        if prominent(f, m, pk, thr):
            first = pk
            break
    best = _best_maximum(f, m, pos, first, thr)
    if t[first] - t[0] > max_time:
        return -1, best
    if first < i_top and f[first] < fmax:
        return first, best
    if simulated and best >= 0:      # (followed by another prominent maximum)
        return first, best
    return -1, best


@_jit(_i64(_vec, _vec, _i64, types.boolean, _f64, _f64), error_model="numpy")
def impact_index(t, f, m, simulated, min_prominence, max_time):
    """Index of the impact peak of ``(t[:m], f[:m])``, -1 for none.

    The definition of :func:`runimpact.metrics.impact_peak` (which calls
    this kernel): the first local maximum whose prominence is at least
    ``max(min_prominence * max(f), tiny)``, within ``max_time`` [s] of
    ``t[0]`` (``inf``: no limit), before and below the global maximum; or,
    with ``simulated``, followed by another such maximum.
    """
    return _impact_scan(t, f, m, argmax(f, m), simulated, min_prominence, max_time)[0]


@_jit(_i64(_vec, _i64, _i64, _i64, _i64), error_model="numpy")
def _active_from(f, m, i_top, impact, best):
    """:func:`active_index` given ``i_top = argmax(f, m)`` and ``best``, the
    highest prominent maximum after ``impact`` (:func:`_best_maximum`)."""
    if impact < 0:
        return i_top
    if best >= 0:
        return best
    if impact + 1 < m:
        best = impact + 1
        for i in range(impact + 2, m):
            if f[i] > f[best]:
                best = i
        return best
    return impact


@_jit(_i64(_vec, _i64, _i64, _f64), error_model="numpy")
def active_index(f, m, impact, min_prominence):
    """Index of the active peak of ``f[:m]`` (:func:`runimpact.metrics.active_peak`).

    Without an impact peak (``impact < 0``) the global maximum; else the
    highest maximum after it whose prominence passes the impact peak's
    threshold, or, if there is none, the largest sample after it.
    """
    i_top = argmax(f, m)
    if impact < 0:
        return i_top
    # (the maxima after impact scanned from the start: impact may be any
    # index, inside a flat run whose middle lies after it)
    thr = max(min_prominence * f[i_top], _TINY)
    return _active_from(f, m, i_top, impact, _best_maximum(f, m, 1, impact, thr))


@_jit(types.UniTuple(_f64, 2)(_vec, _i64), error_model="numpy")
def _extremes(f, m):
    """``(max, min)`` of a NaN-free ``f[:m]`` (``m >= 1``), with eight
    independent accumulators of each kind (the CPU overlaps them; one
    running value would make each comparison wait for the last)."""
    a0 = a1 = a2 = a3 = a4 = a5 = a6 = a7 = f[0]
    b0 = b1 = b2 = b3 = b4 = b5 = b6 = b7 = f[0]
    i = 0
    while i + 8 <= m:
        v0, v1, v2, v3 = f[i], f[i + 1], f[i + 2], f[i + 3]
        v4, v5, v6, v7 = f[i + 4], f[i + 5], f[i + 6], f[i + 7]
        a0, a1, a2, a3 = max(a0, v0), max(a1, v1), max(a2, v2), max(a3, v3)
        a4, a5, a6, a7 = max(a4, v4), max(a5, v5), max(a6, v6), max(a7, v7)
        b0, b1, b2, b3 = min(b0, v0), min(b1, v1), min(b2, v2), min(b3, v3)
        b4, b5, b6, b7 = min(b4, v4), min(b5, v5), min(b6, v6), min(b7, v7)
        i += 8
    top = max(max(max(a0, a1), max(a2, a3)), max(max(a4, a5), max(a6, a7)))
    low = min(min(min(b0, b1), min(b2, b3)), min(min(b4, b5), min(b6, b7)))
    while i < m:
        top = max(top, f[i])
        low = min(low, f[i])
        i += 1
    return top, low


@_jit(_f64(_vec, _vec, _i64, _i64), error_model="numpy")
def max_gradient(t, f, m, last):
    """Largest ``numpy.gradient(f[:m], t[:m])`` over the indices ``0..last``.

    The formula of ``numpy.gradient`` (second-order central differences,
    first-order at the ends, its uniform-spacing form when every interval is
    exactly equal), so the result is the same number.  NaN propagates.
    """
    d0 = t[1] - t[0]
    uniform = True
    for i in range(1, m - 1):
        if t[i + 1] - t[i] != d0:
            uniform = False
            break
    best = -np.inf
    for i in range(0, last + 1):
        if i == 0:
            g = (f[1] - f[0]) / d0
        elif i == m - 1:
            g = (f[m - 1] - f[m - 2]) / (d0 if uniform else t[m - 1] - t[m - 2])
        elif uniform:
            g = (f[i + 1] - f[i - 1]) / (2.0 * d0)
        else:
            dx1 = t[i] - t[i - 1]
            dx2 = t[i + 1] - t[i]
            a = -dx2 / (dx1 * (dx1 + dx2))
            b = (dx2 - dx1) / (dx1 * dx2)
            c = dx1 / (dx2 * (dx1 + dx2))
            g = a * f[i - 1] + b * f[i] + c * f[i + 1]
        if g != g:
            return g
        if g > best:
            best = g
    return best


@_jit(_f64(_vec, _vec, _f64, _i64), error_model="numpy")
def crossing_up(t, f, level, stop):
    """Time of the first sample ``j <= stop`` with ``f[j] >= level``, linearly
    interpolated from the sample before (``t[0]`` if ``j == 0``, NaN if none)."""
    for j in range(stop + 1):
        if f[j] >= level:
            if j == 0:
                return t[0]
            f0 = f[j - 1]
            f1 = f[j]
            return t[j - 1] + (level - f0) * (t[j] - t[j - 1]) / (f1 - f0)
    return np.nan


@_jit(_f64(_vec, _vec, _i64), error_model="numpy")
def loading_rate_20_80(t, f, peak):
    """Mean slope from 20 % to 80 % of the rise from ``f[0]`` to ``f[peak]`` [N/s]
    (:func:`runimpact.metrics.loading_rate_20_80`); NaN if there is no rise."""
    f_td = f[0]
    rise = f[peak] - f_td
    if not rise > 0.0:
        return np.nan
    lo = f_td + 0.2 * rise
    hi = f_td + 0.8 * rise
    return (hi - lo) / (crossing_up(t, f, hi, peak) - crossing_up(t, f, lo, peak))


@_jit(_i64(_vec, _i64, _i64, _f64, types.boolean), error_model="numpy")
def run_end(f, i, m, level, above):
    """The first index ``j >= i`` of ``f[:m]`` where ``(f[j] > level) != above``
    (``m`` if there is none).

    Blocks of :data:`_BLOCK` samples wholly on the run's side are skipped by
    counting them in a vector loop (unsigned indices: no negative-index
    wraparound to stop it vectorising); the block that ends the run is
    scanned sample by sample.  NaN is never above ``level``.
    """
    while i + _BLOCK <= m:
        c = 0
        for k in range(i, i + _BLOCK):
            c += (f[np.uint64(k)] > level) == above
        if c < _BLOCK:
            break
        i += _BLOCK
    while i < m and (f[i] > level) == above:
        i += 1
    return i


@_jit(_i64(_vec, _i64, _f64), error_model="numpy")
def first_equal(f, m, v):
    """The first index ``i`` of ``f[:m]`` with ``f[i] == v`` (-1 if none), by
    blocks as :func:`run_end`."""
    i = 0
    while i + _BLOCK <= m:
        c = 0
        for k in range(i, i + _BLOCK):
            c += f[np.uint64(k)] == v
        if c > 0:
            break
        i += _BLOCK
    while i < m:
        if f[i] == v:
            return i
        i += 1
    return -1


@_jit(_f64(_vec, _vec, _i64, _i64, _i64, _f64), error_model="numpy")
def _level_crossing(t, f, i_below, i_above, m, level):
    fa = f[i_below]
    fb = f[i_above]
    if fb == fa:
        return t[i_above]
    return t[i_below] + (level - fa) * (t[i_above] - t[i_below]) / (fb - fa)


@_jit(types.UniTuple(_f64, 2)(_vec, _vec, _i64, _f64), error_model="numpy")
def _longest_above_both(t, f, m, level):
    """``(longest_above(t, f, m, level, False), longest_above(t, f, m, level, True))``:
    the longest stretch above ``level`` from its first to its last sample, and
    with its ends interpolated, each the longest by its own measure."""
    best_p = 0.0
    best_i = 0.0
    found = False
    i = 0
    while i < m:
        if f[i] > level:
            a = i
            i = run_end(f, i, m, level, True)
            b = i
            t_on = t[0] if a == 0 else _level_crossing(t, f, a - 1, a, m, level)
            t_off = t[m - 1] if b == m else _level_crossing(t, f, b, b - 1, m, level)
            d_i = t_off - t_on
            d_p = t[b - 1] - t[a]
            if not found or d_p > best_p:
                best_p = d_p
            if not found or d_i > best_i:
                best_i = d_i
            found = True
        else:
            i = run_end(f, i, m, level, False)
    return best_p, best_i


@_jit(_f64(_vec, _vec, _i64, _f64, types.boolean), error_model="numpy")
def longest_above(t, f, m, level, interpolate):
    """Longest stretch of ``f[:m] > level`` [s].

    With ``interpolate``, :func:`runimpact.metrics.stance_time`: ends
    interpolated linearly between the samples either side of the level (a
    stretch touching an end of the record starts at ``t[0]`` or ends at
    ``t[m-1]``); without, from its first to its last sample (the stance
    duration check of :mod:`runimpact.metrics`).  0 if ``f`` never exceeds
    ``level``.
    """
    plain, interpolated = _longest_above_both(t, f, m, level)
    return interpolated if interpolate else plain


#: Names of the per-run measures of :func:`sweep_measures_serial` (columns of its output).
MEASURES = ("impact_peak", "impact_time", "active_peak", "active_time", "loading_rate_20_80",
            "loading_rate_max", "loading_rate_mean", "stance_time", "max_grf",
            "max_deceleration", "max_deceleration_time")
_M = {name: i for i, name in enumerate(MEASURES)}
_IP, _IT, _AP, _AT, _LR2080, _LRMAX, _LRMEAN, _ST, _FMAX, _DEC, _DECT = range(len(MEASURES))

#: Longest plausible stance [s] (as :data:`runimpact.metrics.MAX_STANCE_TIME`).
MAX_STANCE_TIME = 2.0
#: Force level of the stance-duration check [N] (:data:`runimpact.metrics.STANCE_LEVEL`).
STANCE_LEVEL = 20.0


@_jit(types.void(_vec, _vec, _i64, _vec, types.boolean, types.boolean, _f64, _f64, _f64, _vec),
      error_model="numpy")
def curve_measures(t, f, m, a, has_a, simulated, min_prominence, max_time, threshold, out):
    """The measures :data:`MEASURES` of one curve ``(t[:m], f[:m])`` into ``out``.

    As :mod:`runimpact.metrics` defines them: impact peak and its time after
    ``t[0]`` (:func:`~runimpact.metrics.impact_peak`, rule ``"simulated"``
    if ``simulated`` else ``"measured"``), active peak and its time
    (:func:`~runimpact.metrics.active_peak`), the loading rates of
    :func:`~runimpact.metrics.impact_metrics` (NaN without an impact peak),
    :func:`~runimpact.metrics.stance_time` above ``threshold`` [N], the
    largest force, and, with ``has_a``, the peak deceleration ``max(-a)``
    and its time (:func:`~runimpact.metrics.max_deceleration`).  NaN where
    :mod:`runimpact.metrics` would refuse the curve (non-finite, no positive
    force, mostly negative, a stance longer than :data:`MAX_STANCE_TIME`),
    except the largest force, which is reported for any finite curve.
    """
    for k in range(out.shape[0]):
        out[k] = np.nan
    if m < 2:
        return
    # Finite (counted in a vector loop), the largest and smallest values, and
    # the first index of the largest (argmax of a finite curve: the first
    # sample equal to it, +0 and -0 being equal).
    bad = 0
    for i in range(m):
        bad += not np.isfinite(f[i])
    if bad:
        return
    top, fmin = _extremes(f, m)
    i_top = first_equal(f, m, top)
    if has_a:
        ok = True
        for i in range(m):
            if not np.isfinite(a[i]):
                ok = False
        if ok:
            i_d = 0
            for i in range(1, m):
                if -a[i] > -a[i_d]:
                    i_d = i
            out[_DEC] = -a[i_d]
            out[_DECT] = t[i_d]
    fmax = f[i_top]
    out[_FMAX] = fmax
    if not fmax > 0.0 or fmin < -fmax:
        return
    check = min(STANCE_LEVEL, 0.05 * fmax)
    if check == threshold:
        plain, stance = _longest_above_both(t, f, m, threshold)
    else:
        plain = longest_above(t, f, m, check, False)
        stance = longest_above(t, f, m, threshold, True)
    if plain > MAX_STANCE_TIME:
        return
    out[_ST] = stance
    ip, best = _impact_scan(t, f, m, i_top, simulated, min_prominence, max_time)
    ap = _active_from(f, m, i_top, ip, best)
    out[_AP] = f[ap]
    out[_AT] = t[ap] - t[0]
    if ip > 0:
        out[_IP] = f[ip]
        out[_IT] = t[ip] - t[0]
        out[_LR2080] = loading_rate_20_80(t, f, ip)
        out[_LRMAX] = max_gradient(t, f, m, ip)
        out[_LRMEAN] = (f[ip] - f[0]) / (t[ip] - t[0])


_GRFB = types.FunctionType(GRF_BATCH_SIGNATURE)

_RUN_SIGNATURE = types.void(
    _RHS, _GRF, _GRFB, _vec, _vec, _vec, _f64, _f64, _f64, _f64, _f64, _i64, types.boolean,
    types.boolean, _mat, _vec, _i64, _vec, types.boolean, _f64, _f64, _f64,
    _vec, _vec, types.int64[::1], _i64, _mat, _mat, types.int64[::1])


def measure_run(rhs, grf, grf_batch, y0, p, t_grid, t_end, dt, rtol, atol, h_max, max_steps,
                stop, keep_states, s_out, g, acc_col, a, simulated, min_prominence, max_time,
                threshold, y_max, out, info, r, y_grid, work, cols):
    """One run of :func:`sweep_measures_serial`: integrate, fill the grid rows, measure.

    ``g`` (and ``a`` when ``acc_col >= 0``) receive the GRF [N] (and the
    state derivative ``acc_col``) on the grid, ``s_out`` the states when
    ``keep_states``; ``info[3 r: 3 r + 3]`` the number of grid rows, the
    status and the right-hand-side evaluations.  The GRF of all grid rows
    is computed at once by ``grf_batch``
    (:func:`runimpact.codegen.generate_batch_source`) from the state
    entries it reads, kept in ``y_grid`` (a row per entry, ``cols`` as
    :func:`_dopri5_core` reads it); ``work`` is ``grf_batch``'s workspace.
    """
    n = y0.shape[0]
    for j in range(n):
        y_max[j] = -np.inf
    if keep_states:
        tt, yy, st, nf, _, peak, m = _dopri5_rows(
            rhs, grf, y0, p, t_end, dt, rtol, atol, h_max, max_steps, stop, y_max)
        m = min(tt.shape[0], g.shape[0])
        # The take-off row is appended off the grid; keep grid rows only.
        if m > 1 and abs(tt[m - 1] - (m - 1) * dt) > 1e-9 * dt:
            m -= 1
        d = np.empty(n)
        for k in range(cols[0]):
            for i in range(m):
                y_grid[k, i] = yy[i, cols[1 + k]]
        grf_batch(y_grid, p, g, m, work)
        for i in range(m):
            if acc_col >= 0:
                rhs(0.0, yy[i], p, d)
                a[i] = d[acc_col]
            for j in range(n):
                s_out[i, j] = yy[i, j]
            for j in range(n // 2):
                y_max[j] = max(y_max[j], yy[i, j])
    else:
        _, _, st, nf, _, peak, m = _dopri5_core(
            rhs, grf, y0, p, t_end, dt, rtol, atol, h_max, max_steps, stop, False, y_grid,
            acc_col, a, y_max, 1, cols)
        m = min(m, g.shape[0])
        grf_batch(y_grid, p, g, m, work)
    f_max = 0.0
    for i in range(m):
        if g[i] > f_max:
            f_max = g[i]
    if st >= 0 and peak[0] > 0.0 and f_max < (1.0 - PEAK_RESOLUTION) * peak[0]:
        st = -5
    info[3 * r] = m
    info[3 * r + 1] = st
    info[3 * r + 2] = nf
    if st >= 0:
        curve_measures(t_grid, g, m, a, acc_col >= 0, simulated, min_prominence, max_time,
                       threshold, out)
    else:
        for k in range(out.shape[0]):
            out[k] = np.nan


_SWEEP_MEASURES_SIGNATURE = types.void(
    _RHS, _GRF, _GRFB, _mat, _mat, _vec, _f64, _f64, _f64, _f64, _f64, _i64, types.boolean,
    types.boolean, types.boolean, types.float64[:, :, ::1], _mat, _i64, types.boolean, _f64,
    _f64, _f64, _mat, _mat, types.int64[::1], _mat, types.int64[::1])


_ROW_SIGNATURE = types.void(_i64, *_SWEEP_MEASURES_SIGNATURE.args, _vec, _vec, _mat, _mat)


def _measure_row(r, rhs, grf, grf_batch, Y0, P, t_grid, t_end, dt, rtol, atol, h_max, max_steps,
                 stop, keep_grf, keep_states, S_out, G_out, acc_col, simulated, min_prominence,
                 max_time, threshold, Y_max, M_out, info, work, cols, g_scratch, a, s_scratch,
                 y_grid):
    """Run ``r`` of :func:`sweep_measures_serial` (scratch rows for what is not kept)."""
    g = G_out[r] if keep_grf else g_scratch
    s = S_out[r] if keep_states else s_scratch
    measure_run(rhs, grf, grf_batch, Y0[r], P[r], t_grid, t_end, dt, rtol, atol, h_max,
                max_steps, stop, keep_states, s, g, acc_col, a, simulated, min_prominence,
                max_time, threshold, Y_max[r], M_out[r], info, r, y_grid, work, cols)


def sweep_measures_serial(rhs, grf, grf_batch, Y0, P, t_grid, t_end, dt, rtol, atol, h_max,
                          max_steps, stop, keep_grf, keep_states, S_out, G_out, acc_col,
                          simulated, min_prominence, max_time, threshold, Y_max, M_out, info,
                          work, cols):
    """:func:`measure_run` for every row of ``Y0``/``P``, on the calling thread (no GIL).

    The GRF rows go to ``G_out`` when ``keep_grf`` (else to a scratch row),
    the states to ``S_out`` when ``keep_states``, the measures
    (:data:`MEASURES`) to ``M_out``, the largest coordinates on the grid
    to ``Y_max`` (its velocity columns are ``-inf``), and to ``info`` (3
    per run) the rows, status and evaluations.  ``work`` is the workspace
    of ``grf_batch`` (its rows, and :func:`runimpact.vecmath.padded` of the
    grid's length as columns), used by this thread's runs one after the
    other.  Runs are independent: :func:`runimpact.sweep` gives
    chunks of them to threads (or to an executor's workers), each thread
    calling this kernel on its own rows.
    """
    n_grid = t_grid.shape[0]
    n = Y0.shape[1]
    # Scratch rows, allocated once for the chunk (a run's grid states are
    # 3,001 x n numbers for 0.3 s at 0.1 ms: allocating them per run costs
    # page faults).  A run writes every row it reads.
    g_scratch = np.full(n_grid, np.nan)
    a = np.empty(n_grid if acc_col >= 0 else 1)
    s_scratch = np.empty((1, 1))
    y_grid = np.empty((cols[0], n_grid))
    for r in range(Y0.shape[0]):
        _measure_row(r, rhs, grf, grf_batch, Y0, P, t_grid, t_end, dt, rtol, atol, h_max,
                     max_steps, stop, keep_grf, keep_states, S_out, G_out, acc_col, simulated,
                     min_prominence, max_time, threshold, Y_max, M_out, info, work, cols,
                     g_scratch, a, s_scratch, y_grid)


_RHSL = types.FunctionType(RHS_LANES_SIGNATURE)
_GRFL = types.FunctionType(GRF_LANES_SIGNATURE)

_LANE_FINISH_SIGNATURE = types.void(
    _GRFB, _i64, _i64, _i64, _i64, _f64, _mat, _mat, _vec, types.boolean, _mat, _vec, _i64, _vec,
    types.boolean, _f64, _f64, _f64, _mat, types.int64[::1], _mat)

_LANES_SIGNATURE = types.void(
    _RHS, _GRF, _RHSL, _GRFL, _GRFB, _mat, _mat, _vec, _f64, _f64, _f64, _f64, _f64, _i64,
    types.boolean, types.boolean, _mat, _i64, types.boolean, _f64, _f64, _f64, _mat, _mat,
    types.int64[::1], _mat, _mat, _i64, types.int64[::1], types.boolean,
    types.float64[:, :, ::1])


@_jit(_f64(_vec, _i64), error_model="numpy")
def _largest(g, m):
    """The largest of 0 and ``g[:m]``, NaN ignored (that of ``f = 0.0; for v in g:
    if v > f: f = v``, with eight independent accumulators, which the CPU overlaps)."""
    a0 = a1 = a2 = a3 = a4 = a5 = a6 = a7 = 0.0
    i = 0
    while i + 8 <= m:
        v0, v1, v2, v3 = g[i], g[i + 1], g[i + 2], g[i + 3]
        v4, v5, v6, v7 = g[i + 4], g[i + 5], g[i + 6], g[i + 7]
        a0 = v0 if v0 > a0 else a0
        a1 = v1 if v1 > a1 else a1
        a2 = v2 if v2 > a2 else a2
        a3 = v3 if v3 > a3 else a3
        a4 = v4 if v4 > a4 else a4
        a5 = v5 if v5 > a5 else a5
        a6 = v6 if v6 > a6 else a6
        a7 = v7 if v7 > a7 else a7
        i += 8
    while i < m:
        a0 = g[i] if g[i] > a0 else a0
        i += 1
    for a in (a1, a2, a3, a4, a5, a6, a7):
        a0 = a if a > a0 else a0
    return a0


def _lane_finish(grf_batch, r, st, nf, m, peak0, grid, P, t_grid, keep_grf, G_out, g_scratch,
                 acc_col, a, simulated, min_prominence, max_time, threshold, M_out, info, work):
    """The end of run ``r`` of :func:`sweep_lanes_serial` (as :func:`measure_run`'s)."""
    g = G_out[r] if keep_grf else g_scratch
    m = min(m, g.shape[0])
    grf_batch(grid, P[r], g, m, work)
    f_max = _largest(g, m)
    if st >= 0 and peak0 > 0.0 and f_max < (1.0 - PEAK_RESOLUTION) * peak0:
        st = -5
    info[3 * r] = m
    info[3 * r + 1] = st
    info[3 * r + 2] = nf
    out = M_out[r]
    if st >= 0:
        curve_measures(t_grid, g, m, a, acc_col >= 0, simulated, min_prominence, max_time,
                       threshold, out)
    else:
        for k in range(out.shape[0]):
            out[k] = np.nan


def sweep_lanes_serial(rhs, grf, rhs_lanes, grf_lanes, grf_batch, Y0, P, t_grid, t_end, dt, rtol, atol,
                       h_max, max_steps, stop_at_takeoff, keep_grf, G_out, acc_col, simulated,
                       min_prominence, max_time, threshold, Y_max, M_out, info, work, lane_work,
                       lanes, cols, keep_states, S_out):
    """The measures of every row of ``Y0``/``P``, ``lanes`` runs at a time (no GIL).

    What :func:`sweep_measures_serial` computes without ``keep_states``,
    with the steps of ``lanes`` runs taken together: each of the runs in
    flight (a *lane*) has its own time, step size, step count and status,
    and every attempted step evaluates the stages of all lanes with one
    call of ``rhs_lanes`` (:func:`runimpact.codegen.generate_lanes_source`),
    whose logarithms and exponentials are then vector operations over the
    lanes.  A lane whose run ends (at ``t_end``, at take-off, or failing)
    is measured and given the next run.  Per lane, every operation of
    :func:`_dopri5_core` is done in the same order (the prologue of a run,
    its initial step and its take-off search call ``rhs`` and ``grf``
    themselves), so with the scalar vector-math fallback the numbers are
    :func:`measure_run`'s to the bit, and otherwise differ where the vector
    functions differ in the last place.  A run's numbers do not
    depend on its lane or on the other runs.  ``work`` is ``grf_batch``'s
    workspace, ``lane_work`` ``rhs_lanes``'s (``padded(lanes)`` columns).
    ``cols`` lists the GRF's state entries as :func:`_dopri5_core` reads
    it, then the entries a grid row needs (those, the coordinates, and all
    of them with ``keep_states`` or ``acc_col >= 0``).
    """
    runs = Y0.shape[0]
    n = Y0.shape[1]
    n_p = P.shape[1]
    n_grid = t_grid.shape[0]
    n_out = int(np.floor(t_end / dt + 1e-9)) + 2
    L = lanes
    Yl = np.empty((n, L))
    Yn = np.empty((n, L))
    Yt = np.empty((n, L))
    K = np.empty((7, n, L))
    Q = np.empty((4, n, L))
    Pl = np.empty((n_p, L))
    Tl = np.zeros(L)
    cl = np.zeros(L)
    tl = np.zeros(L)
    hl = np.zeros(L)
    pk0 = np.zeros(L)
    pk1 = np.zeros(L)
    run_of = np.full(L, -1, dtype=np.int64)
    steps = np.zeros(L, dtype=np.int64)
    i_out = np.zeros(L, dtype=np.int64)
    nfev = np.zeros(L, dtype=np.int64)
    rejected = np.zeros(L, dtype=np.bool_)
    in_contact = np.zeros(L, dtype=np.bool_)
    n_gc = cols[0]
    grids = np.empty((L, n_gc, n_grid))
    accs = np.empty((L, n_grid if acc_col >= 0 else 1))
    g_scratch = np.full(n_grid, np.nan)
    K1, K2, K3, K4, K5, K6 = K[1], K[2], K[3], K[4], K[5], K[6]
    nL = n * L
    Ylf, Ytf, Ynf = Yl.reshape(nL), Yt.reshape(nL), Yn.reshape(nL)
    K0f, K1f, K2f = K[0].reshape(nL), K1.reshape(nL), K2.reshape(nL)
    K3f, K4f, K5f = K3.reshape(nL), K4.reshape(nL), K5.reshape(nL)
    hv = np.zeros(nL)
    K6f = K[6].reshape(nL)
    Q0f, Q1f, Q2f, Q3f = Q[0].reshape(nL), Q[1].reshape(nL), Q[2].reshape(nL), Q[3].reshape(nL)
    qv = np.zeros(nL)
    badv = np.zeros(nL)
    e0, e1, e2, e3, e4, e5, e6 = _E[0], _E[1], _E[2], _E[3], _E[4], _E[5], _E[6]
    p00, p20, p30, p40, p50, p60 = _P[0, 0], _P[2, 0], _P[3, 0], _P[4, 0], _P[5, 0], _P[6, 0]
    p01, p21, p31, p41, p51, p61 = _P[0, 1], _P[2, 1], _P[3, 1], _P[4, 1], _P[5, 1], _P[6, 1]
    p02, p22, p32, p42, p52, p62 = _P[0, 2], _P[2, 2], _P[3, 2], _P[4, 2], _P[5, 2], _P[6, 2]
    p03, p23, p33, p43, p53, p63 = _P[0, 3], _P[2, 3], _P[3, 3], _P[4, 3], _P[5, 3], _P[6, 3]
    y = np.empty(n)
    y_tmp = np.empty(n)
    k0 = np.empty(n)
    k1 = np.empty(n)
    d_g = np.empty(n)
    scale = np.empty(n)
    yq = np.empty(n)
    ys = np.empty(n)
    pq = np.empty(n_p)
    en_l = np.zeros(L)
    f_l = np.zeros(L)
    th = np.empty(n_grid + 1)
    rows = np.empty((n, n_grid + 1))
    fin_l = np.ones(L, dtype=np.bool_)
    acc_l = np.zeros(L, dtype=np.bool_)
    fin_r = np.full(L, -1, dtype=np.int64)
    fin_st = np.zeros(L, dtype=np.int64)
    fin_m = np.zeros(L, dtype=np.int64)
    Er = np.zeros(L)
    Qq = np.empty((4, n))
    err_exp = -1.0 / 5.0
    # The coordinates whose grid rows are read only for Y_max (not the GRF's
    # entries; every row is needed with keep_states or an acceleration).
    max_only = np.zeros(n, dtype=np.bool_)
    if not keep_states and acc_col < 0:
        for j in range(n // 2):
            max_only[j] = True
        for k in range(n_gc):
            max_only[cols[1 + k]] = False
    # Idle lanes compute with run 0's numbers (finite), never read.
    for l in range(L):
        for j in range(n):
            Yl[j, l] = Y0[0, j]
            Yn[j, l] = Y0[0, j]
            for s in range(7):
                K[s, j, l] = 0.0
        for k in range(n_p):
            Pl[k, l] = P[0, k]
    next_run = 0
    while True:
        # Give each free lane a run, and take every lane's checks before a step.
        active = 0
        for l in range(L):
            while True:
                if run_of[l] < 0:
                    if next_run >= runs:
                        break
                    r = next_run
                    next_run += 1
                    # (the run's parameters copied to pq, never a view in a
                    # variable: an array variable reassigned in a loop costs
                    # atomic reference counting at every pass)
                    for k in range(n_p):
                        pq[k] = P[r, k]
                    # The prologue of _dopri5_core (store=False), for run r.
                    for j in range(n):
                        y[j] = Y0[r, j]
                        Y_max[r, j] = -np.inf
                    for k in range(n_gc):
                        grids[l, k, 0] = y[cols[1 + k]]
                    if keep_states:
                        for j in range(n):
                            S_out[r, 0, j] = y[j]
                    if acc_col >= 0:
                        rhs(0.0, y, pq, d_g)
                        accs[l, 0] = d_g[acc_col]
                    for j in range(n // 2):
                        Y_max[r, j] = max(Y_max[r, j], y[j])
                    bad = False
                    for j in range(n):
                        if not np.isfinite(y[j]):
                            bad = True
                    if bad:
                        _lane_finish(grf_batch, r, -3, 0, 1, 0.0, grids[l], P, t_grid, keep_grf,
                                     G_out, g_scratch, acc_col, accs[l], simulated,
                                     min_prominence, max_time, threshold, M_out, info, work)
                        continue
                    rhs(0.0, y, pq, k0)
                    for j in range(n):
                        if not np.isfinite(k0[j]):
                            bad = True
                    if bad:
                        _lane_finish(grf_batch, r, -3, 1, 1, 0.0, grids[l], P, t_grid, keep_grf,
                                     G_out, g_scratch, acc_col, accs[l], simulated,
                                     min_prominence, max_time, threshold, M_out, info, work)
                        continue
                    for j in range(n):
                        scale[j] = atol + abs(y[j]) * rtol
                    d0 = _norm(y / scale)
                    d1 = _norm(k0 / scale)
                    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
                    h0 = min(h0, t_end)
                    if not (h0 > 0.0 and np.isfinite(h0)):
                        _lane_finish(grf_batch, r, -4, 1, 1, 0.0, grids[l], P, t_grid, keep_grf,
                                     G_out, g_scratch, acc_col, accs[l], simulated,
                                     min_prominence, max_time, threshold, M_out, info, work)
                        continue
                    for j in range(n):
                        y_tmp[j] = y[j] + h0 * k0[j]
                    rhs(0.0 + h0, y_tmp, pq, k1)
                    d2 = _norm((k1 - k0) / scale) / h0
                    if d1 <= 1e-15 and d2 <= 1e-15:
                        h1 = max(1e-6, h0 * 1e-3)
                    else:
                        h1 = (0.01 / max(d1, d2)) ** (1 / 5)
                    h = min(100 * h0, h1, h_max)
                    if not (h > 0.0 and np.isfinite(h)):
                        _lane_finish(grf_batch, r, -4, 2, 1, 0.0, grids[l], P, t_grid, keep_grf,
                                     G_out, g_scratch, acc_col, accs[l], simulated,
                                     min_prominence, max_time, threshold, M_out, info, work)
                        continue
                    f0 = grf(y, pq)
                    in_contact[l] = f0 > 0.0
                    pk0[l] = f0 if f0 > 0.0 else 0.0
                    pk1[l] = 0.0
                    run_of[l] = r
                    tl[l] = 0.0
                    hl[l] = h
                    steps[l] = 0
                    i_out[l] = 1
                    nfev[l] = 2
                    rejected[l] = False
                    for j in range(n):
                        Yl[j, l] = y[j]
                        K[0, j, l] = k0[j]
                    for k in range(n_p):
                        Pl[k, l] = pq[k]
                r = run_of[l]
                # The checks at the top of _dopri5_core's step loop.
                st = 0
                if steps[l] >= max_steps:
                    st = -1
                else:
                    steps[l] += 1
                    t = tl[l]
                    if not (hl[l] > 4.0 * _EPS * abs(t)) or hl[l] <= 0.0:
                        st = -2
                    elif t + hl[l] > t_end:
                        hl[l] = t_end - t
                if st < 0:
                    run_of[l] = -1
                    _lane_finish(grf_batch, r, st, nfev[l], i_out[l], pk0[l], grids[l], P,
                                 t_grid, keep_grf, G_out, g_scratch, acc_col, accs[l], simulated,
                                 min_prominence, max_time, threshold, M_out, info, work)
                    continue
                active += 1
                break
        if active == 0:
            break
        # The stages of every lane (idle lanes too: their numbers are never
        # read), each as one vector loop over the flat (state, lane) numbers:
        # per number the sums of _dopri5_core, term by term in its order
        # (c = h a_sr first, then y + c0 k0 + c1 k1 + ...).
        for j in range(n):
            for l in range(L):
                hv[j * L + l] = hl[l]
        for i in range(nL):
            h_ = hv[i]
            Ytf[i] = Ylf[i] + (h_ * _A10) * K0f[i]
        for l in range(L):
            Tl[l] = tl[l] + _C[1] * hl[l]
        rhs_lanes(Tl, Yt, Pl, K1, L, lane_work)
        for i in range(nL):
            h_ = hv[i]
            Ytf[i] = Ylf[i] + (h_ * _A20) * K0f[i] + (h_ * _A21) * K1f[i]
        for l in range(L):
            Tl[l] = tl[l] + _C[2] * hl[l]
        rhs_lanes(Tl, Yt, Pl, K2, L, lane_work)
        for i in range(nL):
            h_ = hv[i]
            Ytf[i] = Ylf[i] + (h_ * _A30) * K0f[i] + (h_ * _A31) * K1f[i] + (h_ * _A32) * K2f[i]
        for l in range(L):
            Tl[l] = tl[l] + _C[3] * hl[l]
        rhs_lanes(Tl, Yt, Pl, K3, L, lane_work)
        for i in range(nL):
            h_ = hv[i]
            Ytf[i] = (Ylf[i] + (h_ * _A40) * K0f[i] + (h_ * _A41) * K1f[i] + (h_ * _A42) * K2f[i]
                      + (h_ * _A43) * K3f[i])
        for l in range(L):
            Tl[l] = tl[l] + _C[4] * hl[l]
        rhs_lanes(Tl, Yt, Pl, K4, L, lane_work)
        for i in range(nL):
            h_ = hv[i]
            Ytf[i] = (Ylf[i] + (h_ * _A50) * K0f[i] + (h_ * _A51) * K1f[i] + (h_ * _A52) * K2f[i]
                      + (h_ * _A53) * K3f[i] + (h_ * _A54) * K4f[i])
        for l in range(L):
            Tl[l] = tl[l] + _C[5] * hl[l]
        rhs_lanes(Tl, Yt, Pl, K5, L, lane_work)
        for i in range(nL):
            h_ = hv[i]
            Ynf[i] = (Ylf[i] + (h_ * _B0) * K0f[i] + (h_ * _B1) * K1f[i] + (h_ * _B2) * K2f[i]
                      + (h_ * _B3) * K3f[i] + (h_ * _B4) * K4f[i] + (h_ * _B5) * K5f[i])
        for l in range(L):
            Tl[l] = tl[l] + hl[l]
        rhs_lanes(Tl, Yn, Pl, K6, L, lane_work)
        # Error norms and dense-output polynomials of every lane in one vector
        # loop over the flat (state, lane) numbers (each number's sums in
        # _dopri5_core's order), then each lane's sum of squares over its
        # states, in state order.
        for i in range(nL):
            g0, g1, g2, g3, g4, g5, g6 = K0f[i], K1f[i], K2f[i], K3f[i], K4f[i], K5f[i], K6f[i]
            h_ = hv[i]
            er = (((((((0.0 + e0 * g0) + e1 * g1) + e2 * g2) + e3 * g3) + e4 * g4) + e5 * g5)
                  + e6 * g6)
            sc = atol + max(abs(Ylf[i]), abs(Ynf[i])) * rtol
            q = (h_ * er) / sc
            qv[i] = q * q
            badv[i] = 0.0 if (np.isfinite(Ynf[i]) and np.isfinite(g6)) else 1.0
            Q0f[i] = h_ * (((((g0 * p00 + g2 * p20) + g3 * p30) + g4 * p40) + g5 * p50) + g6 * p60)
            Q1f[i] = h_ * (((((g0 * p01 + g2 * p21) + g3 * p31) + g4 * p41) + g5 * p51) + g6 * p61)
            Q2f[i] = h_ * (((((g0 * p02 + g2 * p22) + g3 * p32) + g4 * p42) + g5 * p52) + g6 * p62)
            Q3f[i] = h_ * (((((g0 * p03 + g2 * p23) + g3 * p33) + g4 * p43) + g5 * p53) + g6 * p63)
        for l in range(L):
            en_l[l] = 0.0
            Er[l] = 0.0
        for j in range(n):
            for l in range(L):
                en_l[l] += qv[j * L + l]
                Er[l] += badv[j * L + l]
        for l in range(L):
            fin_l[l] = Er[l] == 0.0
        # Every lane's GRF at the step's end.
        grf_lanes(Yn, Pl, f_l, L, lane_work)
        # Each lane's step: accepted or not, its grid rows, its end (the
        # error norms' roots taken first, as a vector loop).
        for l in range(L):
            en_l[l] = np.sqrt(en_l[l] / n)
            acc_l[l] = False
        for l in range(L):
            r = run_of[l]
            if r < 0:
                continue
            nfev[l] += 6
            t = tl[l]
            h = hl[l]
            en = en_l[l]
            if not fin_l[l]:
                if h > 1e-12:
                    hl[l] = h * 0.25
                    continue
                run_of[l] = -1
                fin_r[l], fin_st[l], fin_m[l] = r, -3, i_out[l]
                continue
            if not np.isfinite(en):
                hl[l] = h * 0.25
                rejected[l] = True
                continue
            if en > 1.0:
                hl[l] = h * max(_MIN_FACTOR, _SAFETY * en ** err_exp)
                rejected[l] = True
                continue
            acc_l[l] = True
            t_new = t + h
            f_new = f_l[l]
            if f_new > pk0[l]:
                pk0[l] = f_new
                pk1[l] = t_new
            stop = False
            t_stop = t_new
            if in_contact[l] and f_new <= 0.0:
                # (the lane's state, polynomial and parameters, contiguous)
                for j in range(n):
                    ys[j] = Yl[j, l]
                    for k in range(4):
                        Qq[k, j] = Q[k, j, l]
                for k in range(n_p):
                    pq[k] = Pl[k, l]
                lo, hi = 0.0, 1.0
                for _ in range(60):
                    mid = 0.5 * (lo + hi)
                    _dense(ys, Qq, mid, y_tmp)
                    if grf(y_tmp, pq) > 0.0:
                        lo = mid
                    else:
                        hi = mid
                t_stop = t + hi * h
                in_contact[l] = False
                stop = stop_at_takeoff
            elif f_new > 0.0:
                in_contact[l] = True
            t_lim = t_stop if stop else t_new
            # The step's grid rows: how many (the rows (io + q) dt <= lim,
            # q = 0, 1, ...: the count _dopri5_core's loop reaches, found
            # from an estimate, since the test is monotone in q), their
            # thetas, then each state entry of all of them (vector loops
            # over the rows; per row the numbers of _dopri5_core).
            io = i_out[l]
            lim = t_lim + 1e-12 * dt
            nr_max = n_out - 1 - io
            nr = int(lim / dt) - io + 1 if lim / dt < 1e15 else nr_max
            nr = max(0, min(nr, nr_max))
            while nr > 0 and not ((io + nr - 1) * dt <= lim):
                nr -= 1
            while nr < nr_max and (io + nr) * dt <= lim:
                nr += 1
            if nr > 0:
                for q in range(nr):
                    theta = ((io + q) * dt - t) / h
                    th[q] = 1.0 if theta > 1.0 else theta
                for jj in range(1 + n_gc, cols.shape[0]):      # the entries read below
                    j = cols[jj]
                    y_j, q0, q1, q2, q3 = Yl[j, l], Q[0, j, l], Q[1, j, l], Q[2, j, l], Q[3, j, l]
                    if max_only[j]:
                        # A coordinate read only for its largest value: its
                        # rows are skipped when none can exceed that value
                        # (|Q's rounding| <= 8 u (|y| + sum |q|) for theta in
                        # [0, 1], far inside the margin), else folded in, in
                        # row order.
                        v = Y_max[r, j]
                        a_q = abs(q0) + abs(q1) + abs(q2) + abs(q3)
                        if y_j + a_q + 1e-14 * (abs(y_j) + a_q) < v:
                            continue
                        for q in range(nr):
                            theta = th[q]
                            v = max(v, y_j + theta * (q0 + theta * (q1 + theta * (
                                q2 + theta * q3))))
                        Y_max[r, j] = v
                        continue
                    for q in range(nr):
                        theta = th[q]
                        rows[j, q] = y_j + theta * (q0 + theta * (q1 + theta * (
                            q2 + theta * q3)))
                # (the grid index as an unsigned integer: without the
                # negative-index wraparound its copies are contiguous vector
                # stores, not scatters)
                io_u = np.uint64(io)
                for k in range(n_gc):
                    j = cols[1 + k]
                    for q in range(nr):
                        grids[l, k, io_u + np.uint64(q)] = rows[j, q]
                for j in range(n // 2):
                    if max_only[j]:
                        continue
                    v = Y_max[r, j]
                    for q in range(nr):
                        v = max(v, rows[j, q])
                    Y_max[r, j] = v
                if keep_states or acc_col >= 0:
                    for k in range(n_p):
                        pq[k] = Pl[k, l]
                    for q in range(nr):
                        for j in range(n):
                            y_tmp[j] = rows[j, q]
                        if keep_states:
                            for j in range(n):
                                S_out[r, io_u + np.uint64(q), j] = y_tmp[j]
                        if acc_col >= 0:
                            rhs(0.0, y_tmp, pq, d_g)
                            accs[l, io_u + np.uint64(q)] = d_g[acc_col]
                io += nr
            i_out[l] = io
            if stop:
                run_of[l] = -1
                fin_r[l], fin_st[l], fin_m[l] = r, 1, io
                continue
            tl[l] = t_new
            if h == h_max and en < _EN_STAYS_AT_H_MAX and not rejected[l]:
                hl[l] = h_max   # (as in _dopri5_core)
            else:
                if en == 0.0:
                    factor = _MAX_FACTOR
                else:
                    factor = min(_MAX_FACTOR, _SAFETY * en ** err_exp)
                if rejected[l]:
                    factor = min(1.0, factor)
                hl[l] = min(h * factor, h_max)
            rejected[l] = False
            if not t_new < t_end:
                run_of[l] = -1
                fin_r[l], fin_st[l], fin_m[l] = r, 0, io
        # The runs that ended at this step, measured (out of the loop above,
        # which the compiler then keeps lighter; a lane keeps its grid, step
        # count and peak until it is given its next run).
        for l in range(L):
            if fin_r[l] >= 0:
                _lane_finish(grf_batch, fin_r[l], fin_st[l], nfev[l], fin_m[l], pk0[l], grids[l],
                             P, t_grid, keep_grf, G_out, g_scratch, acc_col, accs[l], simulated,
                             min_prominence, max_time, threshold, M_out, info, work)
                fin_r[l] = -1
        # The accepted steps' ends become their lanes' states (FSAL: the last
        # stage is the next step's first), as vector loops over the lanes.
        for j in range(n):
            for l in range(L):
                if acc_l[l]:
                    Yl[j, l] = Yn[j, l]
                    K[0, j, l] = K[6, j, l]


# The sweep kernels are compiled (or loaded from Numba's disk cache) on first
# use, not at import: a process that only simulates, or only reads measures
# of curves, does not pay for them (about a fifth of the kernels' compile
# time into an empty cache).
_SWEEP_PY = {f.__name__: f for f in (measure_run, _measure_row, sweep_measures_serial,
                                      _lane_finish, sweep_lanes_serial)}
del measure_run, _measure_row, sweep_measures_serial, _lane_finish, sweep_lanes_serial
_SWEEP_LOCK = threading.Lock()
_SWEEP_SIGNATURES = (("measure_run", _RUN_SIGNATURE, {"error_model": "numpy"}),
                     ("_measure_row", _ROW_SIGNATURE, {"error_model": "numpy"}),
                     ("sweep_measures_serial", _SWEEP_MEASURES_SIGNATURE, {"nogil": True}),
                     ("_lane_finish", _LANE_FINISH_SIGNATURE, {"error_model": "numpy"}),
                     ("sweep_lanes_serial", _LANES_SIGNATURE,
                      {"nogil": True, "error_model": "numpy"}))


def sweep_kernels() -> dict:
    """The compiled sweep kernels, ``{"measure_run": ..., "sweep_measures_serial": ...}``.

    Compiled, or loaded from the disk cache, on the first call (thread-safe);
    later calls return the same dispatchers.
    """
    with _SWEEP_LOCK:
        g = globals()
        if "sweep_measures_serial" not in g:
            # In order: each kernel calls the one before it, which must be
            # compiled when it is.
            for name, sig, kw in _SWEEP_SIGNATURES:
                g[name] = _jit(sig, **kw)(_SWEEP_PY[name])
        return {"measure_run": g["measure_run"], "sweep_measures_serial": g["sweep_measures_serial"],
                "sweep_lanes_serial": g["sweep_lanes_serial"]}


def __getattr__(name):
    if name in ("measure_run", "sweep_measures_serial", "sweep_lanes_serial"):
        return sweep_kernels()[name]
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
