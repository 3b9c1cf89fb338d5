"""Fit a model's free parameters to measured ground reaction forces.

:func:`fit_grf` adjusts some parameters of a catalogue model (the *free*
parameters, each within bounds) so that its simulated vertical ground
reaction force (GRF) matches one or more measured stance curves;
:func:`cross_validate` fits on some steps and reports the error on the steps
that were not used.

Objective
---------
For a parameter set the model is simulated from touchdown (``t = 0``) to
``t_end``; its GRF is linearly interpolated onto the measured time base and
taken as 0 after the model's take-off (the end of its record).  The cost is
the (optionally weighted) root-mean-square difference over all measured
samples of all curves,

.. math::

    J = \\sqrt{\\frac{\\sum_i w_i\\,(F_{model}(t_i) - F_i)^2}{\\sum_i w_i}}
    \\quad [\\mathrm{N}],

with weights ``w_i = 1`` by default.  Two options make the model curve
comparable with a processed measurement: ``lowpass`` filters it like the
data (so that a model cannot hide a force spike shorter than the sampling
interval between two samples) and ``align`` times it from the instant it
first exceeds the force threshold that cut the measured steps (the measured
``t = 0``) instead of from touchdown (:func:`process`, :func:`model_view`).
Every evaluation of a set of candidates (a generation of the genetic search,
or the finite-difference Jacobian of the local polish) is one
:func:`runimpact.sweep` call, so a fit of a four-body model takes seconds.

Search
------
``method="differential_evolution"`` (default): the global, genetic-style
search of :func:`scipy.optimize.differential_evolution` (population,
mutation, crossover, selection), vectorised over the population, then a
bound-constrained :func:`scipy.optimize.least_squares` polish from the best
member.  ``method="least_squares"``: the local polish alone, from ``x0``
(default the middle of the bounds).  Internally every free parameter is
mapped linearly onto [0, 1] so that parameters of very different magnitude
(a stiffness in N/m, a velocity in m/s) are searched alike.

Failed simulations
------------------
A parameter set for which the integrator fails (e.g. too many steps or a
non-finite state) is never dropped silently: it gets the cost
``failure_cost`` (default 100 times the weighted RMS of the measured force,
far above any working model) and is recorded; :attr:`FitResult.n_failed`
counts them and :attr:`FitResult.failures` lists them (parameters, status,
message).

Parameters at a bound
---------------------
A free parameter whose fitted value ends within 0.1 % of its bound range
from a bound is *at the bound*: the bound, not the data, may be what
decides its value.  :func:`fit_grf` then issues a :class:`FitBoundWarning`
naming each such parameter, its value and the bound; the result lists them
in :attr:`FitResult.at_bound` (and which bound in
:attr:`FitResult.bound_sides`), and its :meth:`FitResult.summary` (its
``str``) and :attr:`FitResult.message` say so.  ``success`` keeps its
meaning (the searches converged and the solution's simulation did not
fail): an optimum on a bound is a correct answer to the bounded problem,
and some bounds are physical limits (a damping coefficient of 0), where
the value is the answer.  Whether a search bound limits the fit is the
caller's judgement, which the warning asks for: test
``res.success and not res.at_bound`` for an interior optimum.

Example
-------
Fit the foot's touchdown velocity [m/s] and the spring k1 [N/m] of the
Liu--Nigg model to a measured stance ``t`` [s], ``f`` [N] that starts at a
50 N threshold of a 50 Hz-filtered force::

    import runimpact as ri
    from runimpact import fit

    res = fit.fit_grf(ri.model("liu-nigg"), t, f, {"v1_0": (0.2, 2.0), "k1": (1e3, 5e4)},
                      lowpass=50.0, align=50.0, seed=0)
    res.params, res.rmse_bw, res.n_failed
"""

from __future__ import annotations

import math
import multiprocessing
import time
import warnings
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from typing import Callable, Mapping, Sequence

import numpy as np
from scipy import optimize, signal

from .constants import G
from .integrate import STATUS_MESSAGES
from .simulate import SimulationError, simulate, sweep

__all__ = [
    "METHODS",
    "FitBoundWarning",
    "FitResult",
    "GRFObjective",
    "CrossValidation",
    "fit_grf",
    "cross_validate",
    "curve_rmse",
    "onset",
    "process",
    "model_view",
    "FILTER_PAD",
    "BOUND_TOLERANCE",
    "bounds_reached",
]

#: Search methods of :func:`fit_grf`.
METHODS = ("differential_evolution", "least_squares")

#: Largest number of failed evaluations kept in :attr:`FitResult.failures`
#: (all of them are counted in :attr:`FitResult.n_failed`).
MAX_FAILURES_KEPT = 1000

#: A fitted parameter is at a bound when it lies within this fraction of its
#: bound range from the bound.
BOUND_TOLERANCE = 1e-3


class FitBoundWarning(UserWarning):
    """A fitted parameter ended at a bound of its search range.

    The message names each such parameter, its fitted value and the bound
    [SI units].  The fit is not wrong, but its value may be set by the
    bound rather than by the data (see :attr:`FitResult.at_bound`).
    """


# ---------------------------------------------------------------------------
# input checks
# ---------------------------------------------------------------------------


def _curves(t, f):
    """Measured curves as a list of (t, f) float arrays, checked."""
    def is_single(x):
        if isinstance(x, np.ndarray):
            return x.ndim <= 1
        try:
            return all(np.ndim(v) == 0 for v in x)
        except TypeError:
            return True
    single = is_single(t)
    if single:
        ts, fs = [t], [f]
    else:
        ts, fs = list(t), list(f)
        if len(ts) != len(fs):
            raise ValueError(f"t and f must hold the same number of curves, got {len(ts)} and {len(fs)}")
        if not ts:
            raise ValueError("no measured curve given")
    out = []
    for k, (tk, fk) in enumerate(zip(ts, fs)):
        name = "" if single else f" (curve {k})"
        tk = np.asarray(tk, dtype=float)
        fk = np.asarray(fk, dtype=float)
        if tk.ndim != 1 or fk.shape != tk.shape:
            raise ValueError(f"t and f must be 1-D arrays of equal length{name}, "
                             f"got shapes {tk.shape} and {fk.shape}")
        if tk.size < 3:
            raise ValueError(f"a measured curve needs at least 3 samples{name}, got {tk.size}")
        if not np.all(np.isfinite(tk)):
            raise ValueError(f"t contains NaN or infinite values{name}")
        if not np.all(np.isfinite(fk)):
            raise ValueError(f"f contains NaN or infinite values{name}: drop or fill them before fitting")
        if tk[0] < 0 or np.any(np.diff(tk) <= 0):
            raise ValueError(f"t must start at or after touchdown (t >= 0 s) and increase strictly{name}")
        out.append((tk, fk))
    return out, single


def _weights(weights, curves, single):
    if weights is None:
        return [np.ones_like(tk) for tk, _ in curves]
    if callable(weights):
        ws = [np.asarray(weights(tk), dtype=float) for tk, _ in curves]
    elif single:
        ws = [np.asarray(weights, dtype=float)]
    else:
        ws = [np.asarray(w, dtype=float) for w in weights]
        if len(ws) != len(curves):
            raise ValueError(f"weights must hold one array per curve ({len(curves)}), got {len(ws)}")
    for k, (w, (tk, _)) in enumerate(zip(ws, curves)):
        if w.shape != tk.shape:
            raise ValueError(f"weights of curve {k} have shape {w.shape}, expected {tk.shape}")
        if not np.all(np.isfinite(w)) or np.any(w < 0):
            raise ValueError(f"weights of curve {k} must be finite and >= 0")
    if sum(float(w.sum()) for w in ws) <= 0:
        raise ValueError("the weights are all zero")
    return ws


def _bounds(free):
    if not isinstance(free, Mapping) or not free:
        raise ValueError("free must be a non-empty mapping {parameter name: (low, high)}")
    names, lows, highs = [], [], []
    for name, b in free.items():
        try:
            lo, hi = (float(v) for v in b)
        except (TypeError, ValueError):
            raise ValueError(f"bounds of {name!r} must be a pair (low, high) of numbers, got {b!r}") from None
        if not (math.isfinite(lo) and math.isfinite(hi)):
            raise ValueError(f"bounds of {name!r} must be finite, got ({lo}, {hi})")
        if not lo < hi:
            raise ValueError(f"bounds of {name!r} are inverted or empty: low = {lo} must be below "
                             f"high = {hi}")
        names.append(str(name))
        lows.append(lo)
        highs.append(hi)
    return names, np.array(lows), np.array(highs)


# ---------------------------------------------------------------------------
# the objective
# ---------------------------------------------------------------------------


def _sweep_chunk(args):
    model, params, t_end, settings = args
    return _safe_sweep(model, params, t_end, settings)


def _safe_sweep(model, params, t_end, settings):
    """One sweep in which a failed run is recorded, not raised.

    Returns (t, grf (runs x m, NaN-padded; NaN for a failed run), n_valid,
    status, nfev_total).
    """
    sw = sweep(model, params, t_end, errors="ignore", **settings)
    grf = sw.grf
    failed = sw.status < 0
    if failed.any():
        grf = grf.copy()
        grf[failed] = np.nan        # a failed run's partial curve is never scored
    return sw.t, grf, np.where(failed, 0, sw.n_valid), sw.status, int(sw.nfev.sum())


def onset(t, g, threshold: float):
    """First upward crossing of ``threshold`` by each row of ``g``, interpolated.

    Parameters
    ----------
    t : numpy.ndarray, shape (m,)
        Time [s], increasing.
    g : numpy.ndarray, shape (S, m) or (m,)
        Forces [N].
    threshold : float
        Force level [N].

    Returns
    -------
    numpy.ndarray, shape (S,) (or float for 1-D ``g``)
        Crossing time [s]; ``t[0]`` if a row starts above the level, NaN if
        it never exceeds it.
    """
    g2 = np.atleast_2d(g)
    above = g2 > threshold
    has = above.any(axis=1)
    i = np.argmax(above, axis=1)
    i0 = np.maximum(i - 1, 0)
    rows = np.arange(g2.shape[0])
    f0, f1 = g2[rows, i0], g2[rows, i]
    with np.errstate(invalid="ignore", divide="ignore"):
        frac = np.where(f1 > f0, (threshold - f0) / (f1 - f0), 0.0)
    out = np.where(i == 0, t[0], t[i0] + np.clip(frac, 0.0, 1.0) * (t[i] - t[i0]))
    out = np.where(has, out, np.nan)
    return float(out[0]) if np.ndim(g) == 1 else out


#: Flight time prepended to a model curve before filtering it [s].
FILTER_PAD = 0.1


def process(t, g, *, lowpass: float | None = None, align: float | None = None, order: int = 4):
    """Model GRFs as the measured ones were processed: filtered, then timed.

    Parameters
    ----------
    t : numpy.ndarray, shape (m,)
        Uniform time grid from touchdown [s], ``t[0] = 0``.
    g : numpy.ndarray, shape (S, m) or (m,)
        Model GRFs [N] (0 after take-off).
    lowpass : float or None, optional
        Cutoff [Hz] of a zero-lag Butterworth low-pass of ``order``
        (forward--backward, as :func:`runimpact.data.lowpass`), designed on
        the model grid.  The curve is first extended by :data:`FILTER_PAD`
        s of zero force (flight) before touchdown and by its last value
        after its end; the extension before touchdown is kept, since a
        zero-lag filter spreads the rise of the force to earlier times (as
        it does in the measured data).  ``None``: no filter.
    align : float or None, optional
        Level [N] whose first crossing (:func:`onset`, on the filtered
        curve) defines the measured ``t = 0``; ``None``: touchdown.
    order : int, optional
        Filter order (per pass).

    Returns
    -------
    t : numpy.ndarray
        Time grid of the processed curves [s] from touchdown (starting at
        ``-FILTER_PAD`` with ``lowpass``).
    g : numpy.ndarray, shape (S, m') or (m',)
        Processed forces [N].
    offsets : numpy.ndarray, shape (S,) (or float for 1-D ``g``)
        Model time of the measured ``t = 0`` [s] (0 without ``align`` or
        for a curve that never reaches the level; negative when the
        filtered curve reaches the level before touchdown).
    """
    t = np.asarray(t, dtype=float)
    one = np.ndim(g) == 1
    g2 = np.atleast_2d(np.asarray(g, dtype=float))
    if lowpass is not None:
        dt = t[1] - t[0]
        fs = 1.0 / dt
        if not (np.isfinite(lowpass) and 0 < lowpass < fs / 2):
            raise ValueError(f"lowpass must be a cutoff between 0 and {fs / 2:g} Hz (half the model's "
                             f"output rate 1/dt), got {lowpass!r}")
        n_pad = int(round(FILTER_PAD / dt))
        padded = np.concatenate([np.zeros((g2.shape[0], n_pad)), g2,
                                 np.repeat(g2[:, -1:], n_pad, axis=1)], axis=1)
        sos = signal.butter(int(order), float(lowpass), btype="lowpass", fs=fs, output="sos")
        g2 = signal.sosfiltfilt(sos, padded, axis=1)[:, : n_pad + t.size]
        t = np.concatenate([t[0] - dt * np.arange(n_pad, 0, -1), t])
    off = np.zeros(g2.shape[0])
    if align is not None:
        on = onset(t, g2, align)
        off = np.where(np.isnan(on), 0.0, on)
    if one:
        return t, g2[0], float(off[0])
    return t, g2, off


def model_view(model, t_end: float, *, lowpass: float | None = None, align: float | None = None,
               dt: float = 5e-4, rtol: float = 1e-8, atol: float = 1e-10, h_max: float = 1e-3,
               max_steps: int = 1_000_000):
    """A model's GRF as :class:`GRFObjective` compares it with measurements.

    Simulated from touchdown to ``t_end`` (or take-off), 0 after take-off,
    processed by :func:`process`, and put on the measured time base.

    Parameters
    ----------
    model : runimpact.models.MSDModel
    t_end : float
        Simulated time [s].
    lowpass, align
        As in :func:`process` ([Hz], [N]).
    dt, rtol, atol, h_max, max_steps
        Output interval [s] and integrator settings (:func:`runimpact.simulate`).

    Returns
    -------
    t : numpy.ndarray
        Measured time base [s]: model time minus ``t_offset`` (negative
        before the alignment instant).
    f : numpy.ndarray
        Processed GRF [N].
    t_offset : float
        Model time of the measured ``t = 0`` [s].
    result : runimpact.SimulationResult
        The raw simulation.
    """
    res = simulate(model, t_end, dt=dt, rtol=rtol, atol=atol, h_max=h_max, max_steps=max_steps)
    n = int(np.floor(t_end / dt + 1e-9)) + 1
    grid = np.arange(n) * dt
    g = np.interp(grid, res.t, res.grf, right=0.0)
    if res.status != 1:
        g[grid > res.t[-1]] = res.grf[-1]
    tg, f, off = process(grid, g, lowpass=lowpass, align=align)
    return tg - off, f, off, res


class GRFObjective:
    """Vectorised RMS difference between a model's GRF and measured curves.

    Parameters
    ----------
    model : runimpact.models.MSDModel
        The model, with its fixed parameters set (e.g. by
        ``model.with_params(...)``); the free ones are overridden.
    t : array_like (n,) or sequence of array_like
        Measured time from touchdown, t [s] (one curve, or one array per
        curve); increasing, ``t >= 0``.
    f : array_like (n,) or sequence of array_like
        Measured vertical GRF, F [N], on ``t``.
    free : mapping
        Free parameter name -> ``(low, high)`` bounds in its SI unit
        (e.g. ``{"k1": (2e3, 2e4)}`` [N/m]).  Without ``transform`` the
        names must be parameters of ``model``.
    transform : callable, optional
        ``transform(values) -> overrides``: maps a dict of free-parameter
        arrays (each of shape (S,)) to a dict of model parameter arrays (or
        scalars), for free parameters that are not model parameters
        themselves (one touchdown velocity for several bodies, a common
        scale factor, ...).  Default: the free parameters are model
        parameters.
    weights : array_like, sequence of array_like, callable or None, optional
        Non-negative weight of each measured sample (same shapes as ``t``),
        or ``weights(t) -> array``; default 1.
    t_end : float, optional
        Simulated time [s]; default the last measured time plus ``dt``
        (plus 50 ms with ``align``).
    align : float or None, optional
        Time convention.  ``None`` (default): the measured ``t = 0`` is the
        model's touchdown.  A force level [N] (e.g. 50 N, the threshold that
        cut the measured steps): the measured ``t = 0`` is the instant the
        model's GRF first exceeds that level, so that both curves are timed
        from the same event; a model that never reaches it is compared from
        its touchdown.
    lowpass : float or None, optional
        Filter the model's GRF like the measured one before comparing:
        cutoff [Hz] of a zero-lag 4th-order Butterworth low-pass (see
        :func:`process`).  ``None`` (default): no filter.  Use the cutoff
        that filtered the data, so that a model cannot hide force spikes
        shorter than the measured sampling interval between samples.
    dt : float, optional
        Output interval of the simulations [s], default 0.5 ms (the model
        curve is interpolated linearly from this grid).
    rtol, atol, h_max, max_steps
        Integrator settings, as in :func:`runimpact.simulate`.
    body_weight : float, optional
        Body weight used to express errors in BW [N]; default the model's
        total weight (sum of its masses times ``g``).
    failure_cost : float, optional
        Cost given to a parameter set whose simulation fails [N]; default
        100 times the weighted RMS of the measured force.
    workers : int, optional
        Number of processes that share the runs of one evaluation (default
        1: all in this process).  The processes are started with "spawn"
        and each compiles the model once (a few seconds), so this pays only
        for long fits; the model must be picklable.

    Attributes
    ----------
    names : list of str
        Free parameter names, in the order of the parameter vectors.
    lower, upper : numpy.ndarray
        Bounds [SI units].
    nfev : int
        Parameter sets evaluated (simulations run).
    n_failed : int
        Evaluations whose simulation failed.
    failures : list of dict
        The failed evaluations: ``{"params", "status", "message"}``.
    history : list of dict
        One entry per evaluation call: ``{"stage", "size", "nfev",
        "best_cost", "best_so_far"}`` (costs in N).
    """

    def __init__(self, model, t, f, free, *, transform: Callable | None = None, weights=None,
                 t_end: float | None = None, align: float | None = None,
                 lowpass: float | None = None, dt: float = 5e-4,
                 rtol: float = 1e-8, atol: float = 1e-10, h_max: float = 1e-3,
                 max_steps: int = 1_000_000, body_weight: float | None = None,
                 failure_cost: float | None = None, workers: int = 1):
        self.model = model
        self.curves, self._single = _curves(t, f)
        self.names, self.lower, self.upper = _bounds(free)
        self.transform = transform
        known = set(model.params)
        if transform is None:
            unknown = [n for n in self.names if n not in known]
            if unknown:
                raise ValueError(f"unknown parameter(s) {unknown} of model {model.name!r}; its parameters "
                                 f"are {sorted(known)} (use transform= for derived parameters)")
        self.weights = _weights(weights, self.curves, self._single)
        self._t_all = np.concatenate([tk for tk, _ in self.curves])
        self._f_all = np.concatenate([fk for _, fk in self.curves])
        w_all = np.concatenate(self.weights)
        self._w_norm = w_all / w_all.sum()
        self._sqrt_w = np.sqrt(self._w_norm)
        for name, value in (("dt", dt), ("rtol", rtol), ("atol", atol), ("h_max", h_max)):
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a positive finite number, got {value!r}")
        if align is not None:
            align = float(align)
            if not math.isfinite(align):
                raise ValueError(f"align must be a finite force level [N] or None, got {align!r}")
        self.align = align
        if lowpass is not None:
            lowpass = float(lowpass)
            if not (math.isfinite(lowpass) and 0 < lowpass < 0.5 / dt):
                raise ValueError(f"lowpass must be a cutoff between 0 and {0.5 / dt:g} Hz (half the "
                                 f"model's output rate 1/dt), got {lowpass!r}")
        self.lowpass = lowpass
        if t_end is None:
            t_end = self._t_all.max() + dt + (0.05 if align is not None else 0.0)
        self.t_end = float(t_end)
        if not self.t_end > 0:
            raise ValueError(f"t_end must be positive, got {t_end!r}")
        self.settings = dict(dt=float(dt), rtol=float(rtol), atol=float(atol), h_max=float(h_max),
                             max_steps=int(max_steps), stop_at_takeoff=True)
        if int(workers) != workers or workers < 1:
            raise ValueError(f"workers must be a positive integer, got {workers!r}")
        self.workers = int(workers)
        self._pool = None
        # validate the bounds against the model's parameter limits (messages name the parameter)
        for label, x in (("low", self.lower), ("high", self.upper)):
            try:
                over = self.overrides(x[:, None])
                model.with_params(**{k: float(np.asarray(v).ravel()[0]) for k, v in over.items()}).values()
            except ValueError as err:
                raise ValueError(f"{label} bounds {dict(zip(self.names, x.tolist()))} give an invalid "
                                 f"model: {err}") from None
        self.body_weight = float(self._model_weight() if body_weight is None else body_weight)
        if not (np.isfinite(self.body_weight) and self.body_weight > 0):
            raise ValueError(f"body_weight must be a positive number of newtons, got {body_weight!r}")
        self.measured_rms = float(np.sqrt(np.sum(self._w_norm * self._f_all**2)))
        self.failure_cost = float(100.0 * max(self.measured_rms, 1.0) if failure_cost is None
                                  else failure_cost)
        self.nfev = 0
        self.n_failed = 0
        self.failures: list[dict] = []
        self.history: list[dict] = []
        self._best = math.inf
        self.stage = "evaluate"

    # -- parameters ----------------------------------------------------------
    def _model_weight(self):
        vals = self.model.values()
        return vals.get("g", G) * sum(vals[b.mass] for b in self.model.bodies)

    def _as_matrix(self, X):
        X = np.asarray(X, dtype=float)
        if X.ndim == 1:
            X = X[:, None]
        if X.ndim != 2 or X.shape[0] != len(self.names):
            raise ValueError(f"parameter vectors must have shape ({len(self.names)},) or "
                             f"({len(self.names)}, S) for {self.names}, got {np.shape(X)}")
        return X

    def settings_for_simulate(self) -> dict:
        """Integrator settings as keywords of :func:`runimpact.simulate`."""
        return {k: v for k, v in self.settings.items() if k != "stop_at_takeoff"}

    def overrides(self, X) -> dict:
        """Model parameter arrays for the parameter vectors ``X``.

        Parameters
        ----------
        X : array_like, shape (n_free,) or (n_free, S)
            Free parameter values [SI units], rows in :attr:`names` order.

        Returns
        -------
        dict
            Model parameter name -> array of shape (S,) [SI units].
        """
        X = self._as_matrix(X)
        values = {n: X[i] for i, n in enumerate(self.names)}
        if self.transform is None:
            return values
        out = dict(self.transform(dict(values)))
        unknown = sorted(set(out) - set(self.model.params))
        if unknown:
            raise ValueError(f"transform returned unknown parameter(s) {unknown} of model "
                             f"{self.model.name!r}")
        S = X.shape[1]
        return {k: np.broadcast_to(np.asarray(v, dtype=float), (S,)).copy() for k, v in out.items()}

    def fitted_model(self, x):
        """The model with the free parameters set to ``x`` (shape (n_free,))."""
        over = self.overrides(np.asarray(x, dtype=float))
        return self.model.with_params(**{k: float(v[0]) for k, v in over.items()})

    # -- simulation ----------------------------------------------------------
    def _run(self, params):
        runs = len(next(iter(params.values())))
        if self.workers == 1 or runs < 2 * self.workers:
            return _safe_sweep(self.model, params, self.t_end, self.settings)
        if self._pool is None:
            self._pool = ProcessPoolExecutor(self.workers, mp_context=multiprocessing.get_context("spawn"))
        parts = np.array_split(np.arange(runs), self.workers)
        jobs = [(self.model, {k: v[idx] for k, v in params.items()}, self.t_end, self.settings)
                for idx in parts]
        res = list(self._pool.map(_sweep_chunk, jobs))
        t = res[0][0]
        return (t, np.vstack([r[1] for r in res]), np.concatenate([r[2] for r in res]),
                np.concatenate([r[3] for r in res]), sum(r[4] for r in res))

    def close(self):
        """Shut down the worker processes (if any)."""
        if self._pool is not None:
            self._pool.shutdown()
            self._pool = None

    def model_curves(self, X):
        """Simulate the parameter vectors ``X`` and sample them on the measured times.

        Parameters
        ----------
        X : array_like, shape (n_free,) or (n_free, S)
            Free parameter values [SI units].

        Returns
        -------
        F : numpy.ndarray, shape (S, n_samples)
            Model GRF [N] at the measured times of all curves (concatenated
            in curve order), 0 after the model's take-off; NaN rows for
            failed runs.
        status : numpy.ndarray, shape (S,)
            Integrator status of each run (negative: failed).
        """
        X = self._as_matrix(X)
        params = self.overrides(X)
        t, grf, n_valid, status, nfev = self._run(params)
        S = X.shape[1]
        self.nfev += S
        failed = status < 0
        g = np.where(np.isnan(grf), 0.0, grf)        # 0 after take-off
        F, self.last_offsets = self._sample(t, g)
        F[failed] = np.nan
        if failed.any():
            self.n_failed += int(failed.sum())
            for r in np.flatnonzero(failed):
                if len(self.failures) < MAX_FAILURES_KEPT:
                    st = int(status[r])
                    self.failures.append({
                        "params": {n: float(X[i, r]) for i, n in enumerate(self.names)},
                        "status": st, "message": STATUS_MESSAGES.get(st, "simulation failed"),
                        "stage": self.stage})
        return F, status

    def _sample(self, t, g):
        """Rows of ``g`` (on the uniform grid ``t``) at the measured times."""
        S = g.shape[0]
        t, g, off = process(t, g, lowpass=self.lowpass, align=self.align)
        ti = self._t_all[None, :] + off[:, None]
        dt = t[1] - t[0]
        j = np.clip(np.floor((ti - t[0]) / dt + 1e-9).astype(np.int64), 0, t.size - 2)
        s = np.clip((ti - t[j]) / dt, 0.0, 1.0)
        rows = np.arange(S)[:, None]
        F = g[rows, j] * (1.0 - s) + g[rows, j + 1] * s
        F[ti > t[-1]] = 0.0                          # beyond t_end: counted as 0
        F[ti < t[0]] = 0.0                           # before the record: flight
        return F, off

    def _record(self, costs):
        best = float(np.min(costs)) if costs.size else math.inf
        self._best = min(self._best, best)
        self.history.append({"stage": self.stage, "size": int(costs.size), "nfev": self.nfev,
                             "best_cost": best, "best_so_far": self._best})

    def __call__(self, X) -> np.ndarray:
        """Weighted RMS cost [N] of each parameter vector.

        Parameters
        ----------
        X : array_like, shape (n_free,) or (n_free, S)
            Free parameter values [SI units].

        Returns
        -------
        numpy.ndarray, shape (S,)
            Cost [N]; ``failure_cost`` for failed runs.
        """
        F, status = self.model_curves(X)
        costs = np.sqrt(np.sum(self._w_norm * (F - self._f_all) ** 2, axis=1))
        costs[status < 0] = self.failure_cost
        self._record(costs)
        return costs

    def residuals(self, X) -> np.ndarray:
        """Weighted residuals, ``sqrt(w / sum w) (F_model - F)`` [N], of each vector.

        ``sum(residuals**2) = cost**2``.  A failed run gives residuals of
        equal size whose cost is ``failure_cost``.

        Returns
        -------
        numpy.ndarray, shape (S, n_samples)
        """
        F, status = self.model_curves(X)
        R = self._sqrt_w * (F - self._f_all)
        bad = status < 0
        R[bad] = self.failure_cost / math.sqrt(R.shape[1])
        self._record(np.sqrt(np.sum(R**2, axis=1)))
        return R

    def errors(self, x) -> dict:
        """Errors of one parameter vector: weighted cost and plain RMS [N], per curve too.

        Returns
        -------
        dict
            ``cost`` (weighted RMS over all samples) [N], ``rmse`` (unweighted)
            [N], ``rmse_per_curve`` [N] (one per measured curve) and ``failed``.
        """
        F, status = self.model_curves(np.asarray(x, dtype=float))
        if status[0] < 0:
            return {"cost": self.failure_cost, "rmse": math.nan,
                    "rmse_per_curve": np.full(len(self.curves), np.nan), "failed": True}
        d = F[0] - self._f_all
        per, k = [], 0
        for tk, _ in self.curves:
            per.append(math.sqrt(float(np.mean(d[k:k + tk.size] ** 2))))
            k += tk.size
        return {"cost": float(np.sqrt(np.sum(self._w_norm * d**2))),
                "rmse": float(np.sqrt(np.mean(d**2))), "rmse_per_curve": np.array(per), "failed": False}


# ---------------------------------------------------------------------------
# fitting
# ---------------------------------------------------------------------------


@dataclass
class FitResult:
    """Result of :func:`fit_grf`.

    Attributes
    ----------
    params : dict
        Fitted free parameters, name -> value [SI units].
    overrides : dict
        Model parameter values the fitted free parameters set [SI units]
        (equal to ``params`` without a ``transform``).
    model : runimpact.models.MSDModel
        The model with the fitted parameters.
    cost : float
        Objective at the solution: weighted RMS difference [N].
    rmse : float
        Unweighted RMS difference over all measured samples [N].
    rmse_bw : float
        ``rmse`` in body weights [BW].
    rmse_per_curve : numpy.ndarray
        RMS difference of each measured curve [N].
    curve : tuple of numpy.ndarray
        ``(t [s], f_model [N])``: the fitted model's GRF as compared with
        the measurements (filtered with ``lowpass``, 0 after take-off) on
        its output grid up to ``t_end``, on the measured time base (``t`` =
        time from the model's touchdown minus ``t_offset``); see
        :func:`model_view`.
    t_offset : float
        Model time of the measured ``t = 0`` [s]: 0, or with ``align`` the
        instant the model's GRF exceeds the alignment level.
    stance_time : float or None
        The fitted model's contact time [s], or None if it has not taken
        off by ``t_end``.
    nfev : int
        Simulations run (all stages).
    n_failed : int
        Simulations that failed (given ``failure_cost``).
    failures : list of dict
        The failed evaluations (at most :data:`MAX_FAILURES_KEPT`).
    success : bool
        Whether the search converged (global stage and polish) and the
        solution's simulation did not fail.  It stays True when parameters
        end at a bound (the bounded problem is solved; see ``at_bound``):
        an interior optimum is ``success and not at_bound``.
    message : str
        The optimisers' messages.
    history : list of dict
        Best cost per evaluation call (see :class:`GRFObjective`).
    method : str
        Search method.
    seed : int or None
        Seed of the global search.
    body_weight : float
        Body weight used for ``rmse_bw`` [N].
    elapsed : float
        Wall-clock time of the fit [s].
    free : dict
        The bounds, name -> (low, high) [SI units].
    at_bound : list of str
        Free parameters whose fitted value lies within 0.1 % of the bound
        range from a bound (the bound may be limiting the fit; a
        :class:`FitBoundWarning` was issued).
    bound_sides : dict
        Parameter of ``at_bound`` -> ``"lower"`` or ``"upper"``.
    """

    params: dict
    overrides: dict
    model: object
    cost: float
    rmse: float
    rmse_bw: float
    rmse_per_curve: np.ndarray
    curve: tuple
    t_offset: float
    stance_time: float | None
    nfev: int
    n_failed: int
    failures: list
    success: bool
    message: str
    history: list = field(repr=False)
    method: str = "differential_evolution"
    seed: int | None = None
    body_weight: float = float("nan")
    elapsed: float = float("nan")
    free: dict = field(default_factory=dict)
    at_bound: list = field(default_factory=list)
    bound_sides: dict = field(default_factory=dict)

    def bound_report(self) -> str:
        """The parameters at a bound, in words (``""`` if none).

        E.g. ``"k1 = 1e+05 at its upper bound 1e+05"`` [SI units].
        """
        return _bound_report(self.params, self.free, self.at_bound, self.bound_sides)

    def summary(self) -> str:
        """A plain-text summary: outcome, errors, parameters, bounds reached.

        Returns
        -------
        str
            Several lines; the first says whether the search converged and
            whether any parameter ended at a bound.
        """
        if not self.success:
            head = "fit did NOT converge"
        elif self.at_bound:
            head = "fit converged, but with parameter(s) at a bound"
        else:
            head = "fit converged, all parameters inside their bounds"
        lines = [f"{head} ({self.method}, seed {self.seed}, {self.elapsed:.1f} s)",
                 f"cost {self.cost:.4g} N; RMS {self.rmse:.4g} N = {self.rmse_bw:.4g} BW; "
                 f"{self.nfev} simulations, {self.n_failed} failed"]
        for k, v in self.params.items():
            lo, hi = self.free.get(k, (math.nan, math.nan))
            mark = f"  <- at its {self.bound_sides.get(k, '')} bound" if k in self.at_bound else ""
            lines.append(f"  {k} = {v:.6g}  [{lo:.4g}, {hi:.4g}]{mark}")
        if self.at_bound:
            lines.append(f"AT A BOUND: {self.bound_report()} (the bound, not the data, may set "
                         f"{'its' if len(self.at_bound) == 1 else 'their'} value)")
        lines.append(f"message: {self.message}")
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.summary()

    def as_dict(self) -> dict:
        """JSON-friendly summary (parameters, errors, counts; no curves)."""
        return {"params": dict(self.params), "overrides": dict(self.overrides), "cost": self.cost,
                "rmse": self.rmse, "rmse_bw": self.rmse_bw, "nfev": self.nfev,
                "n_failed": self.n_failed, "success": self.success, "message": self.message,
                "method": self.method, "seed": self.seed, "body_weight": self.body_weight,
                "free": {k: list(v) for k, v in self.free.items()},
                "stance_time": self.stance_time, "t_offset": self.t_offset,
                "at_bound": list(self.at_bound), "bound_sides": dict(self.bound_sides),
                "elapsed": self.elapsed}


def _bound_report(params, free, at_bound, sides) -> str:
    parts = []
    for k in at_bound:
        side = sides.get(k, "")
        lo, hi = free.get(k, (math.nan, math.nan))
        b = lo if side == "lower" else hi
        parts.append(f"{k} = {params[k]:.4g} at its {side} bound {b:.4g}")
    return "; ".join(parts)


def bounds_reached(params: Mapping[str, float], free: Mapping[str, tuple],
                   tol: float = BOUND_TOLERANCE) -> dict:
    """Free parameters within ``tol`` of their bound range from a bound.

    Parameters
    ----------
    params : mapping
        Parameter name -> value [SI units].
    free : mapping
        Parameter name -> ``(low, high)`` [SI units].
    tol : float, optional
        Fraction of the bound range (default :data:`BOUND_TOLERANCE`).

    Returns
    -------
    dict
        Name -> ``"lower"`` or ``"upper"``, in the order of ``free``.
    """
    out = {}
    for k, (lo, hi) in free.items():
        v = float(params[k])
        if v - lo < tol * (hi - lo):
            out[k] = "lower"
        elif hi - v < tol * (hi - lo):
            out[k] = "upper"
    return out


def _polish(obj, u0, *, max_nfev, diff_step, ftol, xtol):
    """least_squares in the unit cube with a Jacobian from one sweep per call."""
    lo, span = obj.lower, obj.upper - obj.lower
    n = len(obj.names)
    cache = {}

    def to_x(U):
        return lo[:, None] + span[:, None] * U

    def fun(u):
        key = u.tobytes()
        if key not in cache:
            cache.clear()
            cache[key] = obj.residuals(to_x(u[:, None]))[0]
        return cache[key]

    def jac(u):
        r0 = fun(u)
        h = np.where(u + diff_step <= 1.0, diff_step, -diff_step)
        U = np.repeat(u[:, None], n, axis=1) + np.diag(h)
        R = obj.residuals(to_x(U))
        return ((R - r0[None, :]) / h[:, None]).T

    u0 = np.clip(np.asarray(u0, dtype=float), 0.0, 1.0)
    res = optimize.least_squares(fun, u0, jac=jac, bounds=(0.0, 1.0), method="trf",
                                 max_nfev=max_nfev, ftol=ftol, xtol=xtol, x_scale=1.0)
    return res


def fit_grf(model, t, f, free: Mapping[str, tuple], *, t_end: float | None = None, weights=None,
            method: str = "differential_evolution", seed: int | None = 0, workers: int = 1,
            transform: Callable | None = None, align: float | None = None,
            lowpass: float | None = None, popsize: int = 15, maxiter: int = 100,
            tol: float = 1e-3, mutation=(0.5, 1.0), recombination: float = 0.7,
            init: str = "latinhypercube", polish: bool = True, polish_max_nfev: int | None = None,
            diff_step: float = 1e-4, x0: Mapping[str, float] | None = None, dt: float = 5e-4,
            rtol: float = 1e-8, atol: float = 1e-10, h_max: float = 1e-3, max_steps: int = 1_000_000,
            body_weight: float | None = None, failure_cost: float | None = None) -> FitResult:
    """Fit a model's free parameters to measured vertical GRF curves.

    Parameters
    ----------
    model : runimpact.models.MSDModel
        The model with its fixed parameters set; e.g.
        ``runimpact.model("liu-nigg", shoe="hard", m1=...)``.
    t : array_like (n,) or sequence of array_like
        Measured time from touchdown, t [s]; one curve or several (the cost
        pools their samples).
    f : array_like (n,) or sequence of array_like
        Measured vertical GRF, F [N].
    free : mapping
        Free parameter name -> ``(low, high)`` in SI units, e.g.
        ``{"k1": (1e3, 3e4), "v1_0": (0.3, 2.0)}`` ([N/m], [m/s]).
    t_end : float, optional
        Simulated time [s]; default the last measured time plus ``dt``.
        The model's force beyond its take-off (or beyond ``t_end``) is 0.
    weights : array_like, sequence, callable or None, optional
        Weight of each measured sample (e.g. larger in the impact window);
        see :class:`GRFObjective`.
    method : {"differential_evolution", "least_squares"}, optional
        Global genetic-style search then local polish (default), or the
        local polish alone from ``x0``.
    seed : int or None, optional
        Seed of the global search (default 0: reproducible).
    workers : int, optional
        Processes sharing each evaluation (default 1).
    transform : callable, optional
        Maps free parameters to model parameters (see :class:`GRFObjective`).
    align : float or None, optional
        Time the measured curves from the instant the model's GRF exceeds
        this level [N] instead of from its touchdown (see
        :class:`GRFObjective`).
    lowpass : float or None, optional
        Low-pass cutoff [Hz] applied to the model's GRF before comparing
        (as the data were filtered; see :class:`GRFObjective`).
    popsize : int, optional
        Population size multiplier of the global search: the population has
        ``popsize * n_free`` members (scipy's convention).
    maxiter : int, optional
        Largest number of generations of the global search.
    tol, mutation, recombination, init
        Passed to :func:`scipy.optimize.differential_evolution`.
    polish : bool, optional
        Polish the global result with :func:`scipy.optimize.least_squares`.
    polish_max_nfev : int, optional
        Largest number of polish iterations (default ``20 * n_free``).
    diff_step : float, optional
        Finite-difference step of the polish's Jacobian, as a fraction of
        each parameter's bound range.
    x0 : mapping, optional
        Start of ``method="least_squares"`` [SI units]; default the middle
        of the bounds.
    dt, rtol, atol, h_max, max_steps
        Output interval [s] and integrator settings of the simulations
        (as in :func:`runimpact.simulate`).
    body_weight : float, optional
        Body weight for errors in BW [N]; default the model's weight.
    failure_cost : float, optional
        Cost of a failed simulation [N] (see :class:`GRFObjective`).

    Returns
    -------
    FitResult

    Raises
    ------
    ValueError
        For an unknown free parameter, inverted or non-finite bounds,
        bounds that make the model invalid, NaN or badly shaped data, or an
        unknown method.
    runimpact.SimulationError
        If the model fails at the fitted parameters themselves.

    Warns
    -----
    FitBoundWarning
        If a fitted parameter ends at a bound (within 0.1 % of its range);
        the message names the parameter(s), value(s) and bound(s).
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    start = time.perf_counter()
    obj = GRFObjective(model, t, f, free, transform=transform, weights=weights, t_end=t_end,
                       align=align, lowpass=lowpass, dt=dt, rtol=rtol, atol=atol, h_max=h_max, max_steps=max_steps,
                       body_weight=body_weight,
                       failure_cost=failure_cost, workers=workers)
    n = len(obj.names)
    lo, span = obj.lower, obj.upper - obj.lower
    messages, ok = [], True
    try:
        if method == "differential_evolution":
            obj.stage = "differential_evolution"

            def de_cost(U):
                U = np.asarray(U, dtype=float)
                return obj(lo[:, None] + span[:, None] * U.reshape(n, -1))

            de = optimize.differential_evolution(
                de_cost, [(0.0, 1.0)] * n, maxiter=int(maxiter), popsize=int(popsize), tol=tol,
                mutation=mutation, recombination=recombination, init=init, polish=False,
                updating="deferred", vectorized=True, rng=np.random.default_rng(seed))
            u = np.asarray(de.x, dtype=float)
            ok = ok and bool(de.success)
            messages.append(f"differential_evolution: {de.message} ({de.nit} generations)")
        else:
            if x0 is None:
                u = np.full(n, 0.5)
            else:
                missing = [k for k in obj.names if k not in x0]
                extra = [k for k in x0 if k not in obj.names]
                if missing or extra:
                    raise ValueError(f"x0 must give exactly the free parameters {obj.names}; "
                                     f"missing {missing}, unknown {extra}")
                u = (np.array([float(x0[k]) for k in obj.names]) - lo) / span
                if np.any((u < 0) | (u > 1)):
                    raise ValueError(f"x0 {dict(x0)} lies outside the bounds")
        if polish or method == "least_squares":
            obj.stage = "least_squares"
            before = float(obj(lo + span * u)[0])
            res = _polish(obj, u, max_nfev=polish_max_nfev or 20 * n, diff_step=diff_step,
                          ftol=1e-10, xtol=1e-10)
            after = float(np.sqrt(2.0 * res.cost))
            if after <= before:
                u = res.x
            ok = ok and bool(res.status > 0)
            messages.append(f"least_squares: {res.message} ({res.nfev} evaluations, cost "
                            f"{before:.4g} -> {min(after, before):.4g} N)")
    finally:
        obj.close()
    x = lo + span * u
    obj.stage = "final"
    err = obj.errors(x)
    if err["failed"]:
        where = ", ".join(f"{n} = {float(v):.6g}" for n, v in zip(obj.names, x))
        raise SimulationError(f"the model fails at the fitted parameters ({where}): every run of "
                              f"the search may have failed; check the bounds")
    over = {k: float(np.asarray(v).ravel()[0]) for k, v in obj.overrides(x).items()}
    fitted = model.with_params(**over)
    tc, fc, t_offset, run = model_view(fitted, obj.t_end, lowpass=obj.lowpass, align=obj.align,
                                       **obj.settings_for_simulate())
    stance = run.stance_time if run.status == 1 else None
    params = {k: float(v) for k, v in zip(obj.names, x)}
    free_bounds = {k: (float(a), float(b)) for k, a, b in zip(obj.names, obj.lower, obj.upper)}
    sides = bounds_reached(params, free_bounds)
    at_bound = list(sides)
    if at_bound:
        report = _bound_report(params, free_bounds, at_bound, sides)
        messages.append(f"at a bound: {report}")
        warnings.warn(f"fit_grf: {len(at_bound)} fitted parameter(s) at a bound: {report}; the bound, "
                      f"not the data, may set the value (widen the bounds, or accept a physical "
                      f"limit)", FitBoundWarning, stacklevel=2)
    return FitResult(
        params=params, overrides=over, model=fitted, cost=err["cost"],
        rmse=err["rmse"], rmse_bw=err["rmse"] / obj.body_weight, rmse_per_curve=err["rmse_per_curve"],
        curve=(tc, fc), t_offset=t_offset, stance_time=stance, nfev=obj.nfev, n_failed=obj.n_failed,
        failures=list(obj.failures), success=bool(ok), message="; ".join(messages),
        history=list(obj.history), method=method, seed=seed, body_weight=obj.body_weight,
        elapsed=time.perf_counter() - start,
        free=free_bounds, at_bound=at_bound, bound_sides=sides)


# ---------------------------------------------------------------------------
# cross-validation
# ---------------------------------------------------------------------------


def curve_rmse(t, f, t_ref, f_ref) -> float:
    """RMS difference [N] between a measured curve and a reference curve.

    The reference is interpolated linearly onto ``t`` and taken as 0 after
    its last time (after its take-off), as in the fit's objective.

    Parameters
    ----------
    t, f : array_like
        Curve: time [s], force [N].
    t_ref, f_ref : array_like
        Reference curve: time [s] (increasing), force [N].

    Returns
    -------
    float
        RMS difference [N].
    """
    t = np.asarray(t, dtype=float)
    f = np.asarray(f, dtype=float)
    g = np.interp(t, np.asarray(t_ref, float), np.asarray(f_ref, float), right=0.0)
    return float(np.sqrt(np.mean((g - f) ** 2)))


@dataclass
class CrossValidation:
    """Result of :func:`cross_validate`.

    Attributes
    ----------
    fit : FitResult
        The fit on the training curves.
    train, test : numpy.ndarray of int
        Indices of the training and held-out curves.
    train_rmse, test_rmse : numpy.ndarray
        RMS difference between the fitted model and each training / held-out
        curve [N].
    train_rmse_bw, test_rmse_bw : numpy.ndarray
        The same in body weights [BW].
    baseline_rmse_bw : numpy.ndarray
        RMS difference between each held-out curve and the mean of the
        training curves (absolute time, a step's force 0 after its
        take-off) [BW]: the error of predicting a step by the other steps,
        the floor set by step-to-step variability.
    body_weight : float
        [N].
    """

    fit: FitResult
    train: np.ndarray
    test: np.ndarray
    train_rmse: np.ndarray
    test_rmse: np.ndarray
    train_rmse_bw: np.ndarray
    test_rmse_bw: np.ndarray
    baseline_rmse_bw: np.ndarray
    body_weight: float

    def summary(self) -> dict:
        """Mean and SD (ddof=1) of the per-curve errors [BW]."""
        def ms(a):
            a = np.asarray(a, dtype=float)
            return (float(a.mean()), float(a.std(ddof=1)) if a.size > 1 else 0.0)
        return {"train": ms(self.train_rmse_bw), "test": ms(self.test_rmse_bw),
                "baseline": ms(self.baseline_rmse_bw)}


def _tf(c):
    if hasattr(c, "t") and hasattr(c, "f"):
        return np.asarray(c.t, dtype=float), np.asarray(c.f, dtype=float)
    tk, fk = c
    return np.asarray(tk, dtype=float), np.asarray(fk, dtype=float)


def _mean_curve(curves, dt):
    """Mean of curves on an absolute time grid, each 0 after its end."""
    t_max = max(tk[-1] for tk, _ in curves)
    grid = dt * np.arange(int(np.floor(t_max / dt + 1e-9)) + 1)
    F = np.array([np.interp(grid, tk, fk, right=0.0) for tk, fk in curves])
    return grid, F.mean(axis=0)


def cross_validate(model, curves: Sequence, free: Mapping[str, tuple], *, train, test=None,
                   target: str = "pooled", mean_dt: float = 1.0 / 300.0, **fit_kwargs) -> CrossValidation:
    """Fit on some measured curves and report the error on the others.

    Parameters
    ----------
    model : runimpact.models.MSDModel
        The model with its fixed parameters set.
    curves : sequence
        Measured stance curves: :class:`runimpact.data.Step` objects (or any
        object with ``t`` [s] and ``f`` [N]) or ``(t, f)`` pairs.
    free : mapping
        Free parameters and bounds (see :func:`fit_grf`).
    train : sequence of int, slice or boolean array
        The curves to fit on.
    test : sequence of int, slice, boolean array or None, optional
        The held-out curves; default all curves not in ``train``.  Must not
        overlap ``train``.
    target : {"pooled", "mean"}, optional
        Fit all training curves' samples at once (``"pooled"``, default) or
        their mean on an absolute time base (``"mean"``, step ``mean_dt``
        [s], each curve 0 after its take-off).
    mean_dt : float, optional
        Time step of the mean curve [s].
    **fit_kwargs
        Passed to :func:`fit_grf` (``weights`` must then be a callable of
        time, as the fitted curves are chosen here).

    Returns
    -------
    CrossValidation
    """
    data = [_tf(c) for c in curves]
    idx = np.arange(len(data))

    def pick(sel, name):
        if isinstance(sel, slice):
            out = idx[sel]
        else:
            a = np.asarray(sel)
            if a.dtype == bool:
                if a.shape != idx.shape:
                    raise ValueError(f"{name} mask must have {len(data)} entries, got {a.shape}")
                out = idx[a]
            else:
                out = a.astype(int).ravel()
                if out.size and (out.min() < -len(data) or out.max() >= len(data)):
                    raise ValueError(f"{name} indices out of range for {len(data)} curves")
                out = idx[out]
        return np.unique(out)

    tr = pick(train, "train")
    te = np.setdiff1d(idx, tr) if test is None else pick(test, "test")
    if tr.size == 0 or te.size == 0:
        raise ValueError(f"train and test must both be non-empty (got {tr.size} and {te.size} curves)")
    if np.intersect1d(tr, te).size:
        raise ValueError(f"train and test overlap: curves {np.intersect1d(tr, te).tolist()}")
    w = fit_kwargs.get("weights")
    if w is not None and not callable(w):
        raise ValueError("with cross_validate, weights must be a callable weights(t)")
    train_curves = [data[i] for i in tr]
    if target == "pooled":
        ts, fs = [c[0] for c in train_curves], [c[1] for c in train_curves]
    elif target == "mean":
        tm, fm = _mean_curve(train_curves, mean_dt)
        ts, fs = tm, fm
    else:
        raise ValueError(f"target must be 'pooled' or 'mean', got {target!r}")
    fit = fit_grf(model, ts, fs, free, **fit_kwargs)
    tc, fc = fit.curve
    bw = fit.body_weight
    train_rmse = np.array([curve_rmse(*data[i], tc, fc) for i in tr])
    test_rmse = np.array([curve_rmse(*data[i], tc, fc) for i in te])
    tm, fm = _mean_curve(train_curves, mean_dt)
    base = np.array([curve_rmse(*data[i], tm, fm) for i in te]) / bw
    return CrossValidation(fit=fit, train=tr, test=te, train_rmse=train_rmse, test_rmse=test_rmse,
                           train_rmse_bw=train_rmse / bw, test_rmse_bw=test_rmse / bw,
                           baseline_rmse_bw=base, body_weight=bw)
