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
callers, :func:`sweep_kernel` and :func:`runimpact.simulate`, which compare
the output with the largest GRF at the integrator's steps).

Besides the output, :func:`dopri5` returns the take-off times it located
(the GRF falling to zero after contact, bisected on the dense output, in
every mode) and the largest GRF it met at the ends of its accepted steps.
Output arrays grow as the run proceeds: their size follows the simulated,
not the requested, duration.

A corrupt on-disk cache of these kernels (a truncated file, say) is
deleted and the kernels recompiled, with a warning (:func:`_jit`).
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numba
import numpy as np
from numba import types

__all__ = ["dopri5", "evaluate", "sweep_kernel", "STATUS_MESSAGES", "RunStatus", "MAX_EVENTS",
           "PEAK_RESOLUTION", "RHS_SIGNATURE", "GRF_SIGNATURE", "OUTPUTS_SIGNATURE"]

# The generated functions are compiled with these signatures and passed to
# the kernels below as first-class function pointers: the kernels are then
# compiled once, cached on disk, and shared by every model.
_vec = types.float64[::1]
RHS_SIGNATURE = types.void(types.float64, _vec, _vec, _vec)
GRF_SIGNATURE = types.float64(_vec, _vec)
OUTPUTS_SIGNATURE = types.void(_vec, _vec, _vec)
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

_SAFETY, _MIN_FACTOR, _MAX_FACTOR = 0.9, 0.2, 10.0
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


@_jit()
def _dense(y, K, h, theta, out):
    """y(t + theta h) from the stages K (7 x n) of the step [t, t + h]."""
    n = y.shape[0]
    th1, th2, th3, th4 = theta, theta * theta, theta ** 3, theta ** 4
    for j in range(n):
        s = 0.0
        for i in range(7):
            s += K[i, j] * (_P[i, 0] * th1 + _P[i, 1] * th2 + _P[i, 2] * th3 + _P[i, 3] * th4)
        out[j] = y[j] + h * s


@_jit()
def _grow(t_out, y_out, used, limit):
    """Output arrays of twice the size (at most ``limit`` rows), first ``used`` rows kept."""
    cap = min(max(2 * t_out.shape[0], used + 2), limit)
    t2 = np.empty(cap)
    y2 = np.empty((cap, y_out.shape[1]))
    t2[:used] = t_out[:used]
    y2[:used] = y_out[:used]
    return t2, y2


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
    n = y0.shape[0]
    n_out = int(np.floor(t_end / dt_out + 1e-9)) + 2
    max_rows = max(1024, MAX_OUTPUT_BYTES // (8 * (n + 1)))
    cap = min(n_out, 1024)
    t_out = np.empty(cap)
    y_out = np.empty((cap, n))
    ev = np.empty(MAX_EVENTS)
    n_ev = 0
    peak = np.zeros(2)
    K = np.empty((7, n))
    y = y0.copy()
    y_new = np.empty(n)
    y_tmp = np.empty(n)
    err = np.empty(n)
    scale = np.empty(n)
    t = 0.0
    t_out[0] = 0.0
    y_out[0] = y
    for j in range(n):
        if not np.isfinite(y[j]):
            return t_out[:1].copy(), y_out[:1].copy(), -3, 0, ev[:0].copy(), peak
    rhs(t, y, p, K[0])
    nfev = 1
    for j in range(n):
        if not np.isfinite(K[0, j]):
            return t_out[:1].copy(), y_out[:1].copy(), -3, nfev, ev[:0].copy(), peak
    # Initial step (Hairer, Norsett & Wanner, as solve_ivp's select_initial_step).
    for j in range(n):
        scale[j] = atol + abs(y[j]) * rtol
    d0 = _norm(y / scale)
    d1 = _norm(K[0] / scale)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h0 = min(h0, t_end)
    if not (h0 > 0.0 and np.isfinite(h0)):
        return t_out[:1].copy(), y_out[:1].copy(), -4, nfev, ev[:0].copy(), peak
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
        return t_out[:1].copy(), y_out[:1].copy(), -4, nfev, ev[:0].copy(), peak

    i_out = 1
    next_out = dt_out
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
            for j in range(n):
                acc = y[j]
                for r in range(s):
                    acc += h * _A[s, r] * K[r, j]
                y_tmp[j] = acc
            rhs(t + _C[s] * h, y_tmp, p, K[s])
        for j in range(n):
            acc = y[j]
            for r in range(6):
                acc += h * _B[r] * K[r, j]
            y_new[j] = acc
        rhs(t + h, y_new, p, K[6])
        nfev += 6
        finite = True
        for j in range(n):
            e = 0.0
            for r in range(7):
                e += _E[r] * K[r, j]
            err[j] = h * e
            scale[j] = atol + max(abs(y[j]), abs(y_new[j])) * rtol
            if not (np.isfinite(y_new[j]) and np.isfinite(K[6, j])):
                finite = False
        if not finite:
            if h > 1e-12:
                h *= 0.25
                continue
            status = -3
            break
        en = _norm(err / scale)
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
                _dense(y, K, h, mid, y_tmp)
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
        while next_out <= t_lim + 1e-12 * dt_out and i_out < n_out - 1:
            if i_out + 1 >= t_out.shape[0]:
                if t_out.shape[0] >= max_rows:
                    full = True
                    break
                t_out, y_out = _grow(t_out, y_out, i_out, min(n_out, max_rows))
            theta = (next_out - t) / h
            if theta > 1.0:
                theta = 1.0
            t_out[i_out] = next_out
            _dense(y, K, h, theta, y_out[i_out])
            i_out += 1
            next_out = i_out * dt_out
        if full:
            status = -6
            break
        if stop:
            if t_out[i_out - 1] < t_stop:
                if i_out >= t_out.shape[0]:
                    t_out, y_out = _grow(t_out, y_out, i_out, n_out)
                t_out[i_out] = t_stop
                _dense(y, K, h, hi, y_out[i_out])   # the state the bisection found
                i_out += 1
            status = 1
            break
        t = t_new
        for j in range(n):
            y[j] = y_new[j]
            K[0, j] = K[6, j]
        if en == 0.0:
            factor = _MAX_FACTOR
        else:
            factor = min(_MAX_FACTOR, _SAFETY * en ** err_exp)
        if rejected:
            factor = min(1.0, factor)
        rejected = False
        h = min(h * factor, h_max)
    if status == 0 and t_out[i_out - 1] < t - 1e-12:
        if i_out >= t_out.shape[0]:
            t_out, y_out = _grow(t_out, y_out, i_out, n_out)
        t_out[i_out] = t
        y_out[i_out] = y
        i_out += 1
    return t_out[:i_out].copy(), y_out[:i_out].copy(), status, nfev, ev[:n_ev].copy(), peak


@_jit(types.void(_RHS, _OUT, _mat, _vec, _mat, _mat))
def evaluate(rhs, outputs, y, p, outs, deriv):
    """Outputs and state derivatives at every row of ``y`` (in place)."""
    for i in range(y.shape[0]):
        outputs(y[i], p, outs[i])
        rhs(0.0, y[i], p, deriv[i])


@_jit(types.void(_RHS, _GRF, _mat, _mat, types.float64, types.float64, types.float64,
                       types.float64, types.float64, types.int64, types.boolean, types.boolean,
                       _mat, types.float64[:, :, ::1], types.int64[::1], types.int64[::1],
                       types.int64[::1], _mat), parallel=True)
def sweep_kernel(rhs, grf, Y0, P, t_end, dt, rtol, atol, h_max, max_steps, stop, keep, G_out,
                 S_out, n_valid, status, nfev, Y_max):
    """Run :func:`dopri5` for every row of ``Y0``/``P``; GRF (and states) on the grid.

    Runs are independent and spread over the available cores (``numba.prange``;
    ``numba.set_num_threads`` or ``NUMBA_NUM_THREADS`` limits them).  A run
    whose output grid misses its GRF peak (see :data:`PEAK_RESOLUTION`) gets
    status ``-5``; a failed run keeps the rows it computed.  ``Y_max``
    receives each run's largest value of every state component on the grid
    (for plausibility checks without keeping the states).
    """
    for r in numba.prange(Y0.shape[0]):
        t, y, st, nf, _, peak = dopri5(rhs, grf, Y0[r], P[r], t_end, dt, rtol, atol, h_max,
                                       max_steps, stop)
        m = min(t.shape[0], G_out.shape[1])
        # The take-off row is appended off the grid; keep grid rows only.
        if m > 1 and abs(t[m - 1] - (m - 1) * dt) > 1e-9 * dt:
            m -= 1
        f_max = 0.0
        for j in range(Y_max.shape[1]):
            Y_max[r, j] = -np.inf
        for i in range(m):
            f = grf(y[i], P[r])
            G_out[r, i] = f
            if f > f_max:
                f_max = f
            for j in range(Y_max.shape[1]):
                if y[i, j] > Y_max[r, j]:
                    Y_max[r, j] = y[i, j]
            if keep:
                S_out[r, i] = y[i]
        if st >= 0 and peak[0] > 0.0 and f_max < (1.0 - PEAK_RESOLUTION) * peak[0]:
            st = -5
        n_valid[r] = m
        status[r] = st
        nfev[r] = nf
