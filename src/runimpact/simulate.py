"""Simulate a model from touchdown: one run (:func:`simulate`) or a sweep (:func:`sweep`).

The right-hand side is generated from the model's SymPy equations
(:mod:`runimpact.codegen`) and integrated by the compiled Dormand--Prince
integrator (:mod:`runimpact.integrate`).  A solver failure raises
:class:`SimulationError`; it is never returned as NaNs.  A sweep reports the
status and message of each run and keeps the good runs (see :func:`sweep`).

What is checked, and where a user sees it
-----------------------------------------
- Settings (``t_end``, ``dt``, tolerances, ``max_steps``): a ``ValueError``
  or ``TypeError`` naming the setting.  ``rtol`` must be at least
  :data:`MIN_RTOL` and ``atol`` at least :data:`MIN_ATOL`: tighter values ask
  for more than double precision resolves (the state is zero at touchdown).
- A run that cannot start, steps below the resolution of time, or becomes
  non-finite: :class:`SimulationError` (status and time in the message).
- An output grid too coarse for the contact (the largest GRF at the
  integrator's steps exceeds the output's largest by more than
  :data:`~runimpact.integrate.PEAK_RESOLUTION`): :class:`SimulationError`
  with status ``-5``, asking for a smaller ``dt``.
- A run that completes but whose motion is meaningless for a runner (a body
  sinking more than a metre into the ground, say): the result's
  ``warnings`` and a :class:`PhysicsWarning`.  Such a run is legitimate
  mechanics of the equations, so it is returned, never silently.
"""

from __future__ import annotations

import difflib
import numbers
import time
import warnings
from dataclasses import dataclass, field
from typing import Callable, Mapping

import numba
import numpy as np

from .codegen import compile_system
from .constants import G
from .integrate import PEAK_RESOLUTION, STATUS_MESSAGES, RunStatus

__all__ = ["SimulationError", "SimulationResult", "SweepResult", "PhysicsWarning", "simulate",
           "sweep", "compiled", "MIN_RTOL", "MIN_ATOL", "MAX_RTOL", "MAX_ATOL", "SWEEP_MEMORY_LIMIT"]

#: Smallest accepted relative tolerance (as ``solve_ivp``: 100 machine epsilons).
MIN_RTOL = 100 * np.finfo(float).eps
#: Smallest accepted absolute tolerance [m, m/s].
MIN_ATOL = 1e-16
#: Largest accepted relative tolerance: looser ones give impact peaks that
#: are wrong by tens of per cent with no sign of it.
MAX_RTOL = 1e-2
#: Largest accepted absolute tolerance [m, m/s] (a millimetre).
MAX_ATOL = 1e-3
#: Largest memory a sweep may allocate for its outputs [bytes] (see ``memory_limit``).
SWEEP_MEMORY_LIMIT = 2 * 1024 ** 3


class PhysicsWarning(RuntimeWarning):
    """A simulation completed, but its motion is meaningless for a runner."""


class SimulationError(RuntimeError):
    """The integrator failed; ``status`` and ``t_reached`` [s] tell where.

    A failed :func:`sweep` sets ``status`` to every run's status and
    ``result`` to the :class:`SweepResult` (good runs intact).
    """

    def __init__(self, message, status=None, t_reached=None, result=None):
        super().__init__(message)
        self.status = status
        self.t_reached = t_reached
        self.result = result


_NO_LOAD = ("the ground reaction force is zero throughout: the body never loads the ground "
            "(check the contact's parameters)")


def _resolve_model(model):
    """A model object from a model or a catalogue name."""
    if isinstance(model, str):
        from .catalogue import model as from_catalogue
        return from_catalogue(model)
    if not (hasattr(model, "system") and hasattr(model, "values")):
        raise TypeError(f"model must be a model (runimpact.model(...)) or a catalogue name, "
                        f"got {type(model).__name__} {model!r:.60}")
    return model


_COMPILED: dict[str, object] = {}


def compiled(model):
    """The model's compiled system (derived and generated once per model structure)."""
    key = repr((type(model).__name__, [p.name for p in model.parameters],
                getattr(model, "bodies", None), getattr(model, "elements", None),
                getattr(model, "gravity", None)))
    if key not in _COMPILED:
        _COMPILED[key] = compile_system(model.system())
    return _COMPILED[key]


@dataclass
class SimulationResult:
    """Time histories of one simulation (SI units, library conventions).

    Attributes
    ----------
    t : ndarray (m,)
        Time from touchdown [s].
    grf : ndarray (m,)
        Vertical ground reaction force [N], upward positive.
    x, v, a : ndarray (m, n)
        Displacement [m], velocity [m/s] and acceleration [m/s^2] of every
        body (columns in ``body_names`` order), downward positive.
    forces : dict
        Output name -> force [N] (every element; see ``model.system().outputs``).
    touchdowns, takeoffs : list of float
        Contact events [s].
    status : int
        Integrator status (0 reached ``t_end``, 1 stopped at take-off).
    nfev : int
        Right-hand-side evaluations.
    model : object
        The simulated model (with the parameter values used).
    body_names : list of str
        Names of the columns of ``x``, ``v``, ``a``.
    warnings : list of str
        Why the motion is meaningless for a runner, if it is (also issued
        as :class:`PhysicsWarning`); empty for a plausible run.
    """

    t: np.ndarray
    grf: np.ndarray
    x: np.ndarray
    v: np.ndarray
    a: np.ndarray
    forces: dict
    touchdowns: list
    takeoffs: list
    status: int
    nfev: int
    model: object
    body_names: list = field(default_factory=list)
    warnings: list = field(default_factory=list)

    def _col(self, body):
        try:
            return self.body_names.index(body)
        except ValueError:
            raise KeyError(f"no body {body!r}; bodies are {self.body_names}") from None

    def displacement(self, body: str) -> np.ndarray:
        """Displacement of ``body`` [m], downward positive."""
        return self.x[:, self._col(body)]

    def velocity(self, body: str) -> np.ndarray:
        """Velocity of ``body`` [m/s], downward positive."""
        return self.v[:, self._col(body)]

    def acceleration(self, body: str) -> np.ndarray:
        """Acceleration of ``body`` [m/s^2], downward positive (deceleration is negative)."""
        return self.a[:, self._col(body)]

    @property
    def stance_time(self):
        """First contact time [s] (take-off minus touchdown), or None without take-off."""
        if self.touchdowns and self.takeoffs:
            return self.takeoffs[0] - self.touchdowns[0]
        return None

    def body_weight(self):
        """Total weight of the model, m g [N]."""
        vals = self.model.values()
        g = vals.get("g", G)
        return g * sum(vals[b.mass] for b in self.model.bodies) if hasattr(self.model, "bodies") \
            else g * vals["m"]


def _real(name, value):
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a number [s or state units], got "
                        f"{type(value).__name__} {value!r}")
    return float(value)


def _settings(dt, rtol, atol, h_max, t_end, max_steps=1, stop_at_takeoff=True):
    """Validated settings as floats (``ValueError``/``TypeError`` naming the bad one)."""
    vals = {}
    for name, value in (("t_end", t_end), ("dt", dt), ("rtol", rtol), ("atol", atol), ("h_max", h_max)):
        v = _real(name, value)
        if not (np.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be a positive finite number, got {value!r}")
        vals[name] = v
    if vals["dt"] > vals["t_end"]:
        raise ValueError(f"dt ({dt} s) must not exceed t_end ({t_end} s)")
    if vals["rtol"] < MIN_RTOL:
        raise ValueError(f"rtol = {rtol!r} is below {MIN_RTOL:.3g} (100 machine epsilons): "
                         f"double precision cannot meet it")
    if vals["rtol"] > MAX_RTOL:
        raise ValueError(f"rtol = {rtol!r} is above {MAX_RTOL:g}: so loose a tolerance gives "
                         f"force peaks wrong by tens of per cent")
    if vals["atol"] > MAX_ATOL:
        raise ValueError(f"atol = {atol!r} is above {MAX_ATOL:g} [m, m/s]: the error control "
                         f"would not resolve the millimetres of an impact")
    if vals["atol"] < MIN_ATOL:
        raise ValueError(f"atol = {atol!r} is below {MIN_ATOL:g} [m, m/s]: at touchdown the "
                         f"displacements are zero, and the error control would ask for steps "
                         f"below the resolution of time")
    if vals["t_end"] / vals["dt"] > 1e15:
        # Output times are i dt with an integer i; beyond 1e15 they lose precision.
        raise ValueError(f"t_end / dt = {vals['t_end'] / vals['dt']:.3g} output intervals is more "
                         f"than 1e15; increase dt or reduce t_end")
    if isinstance(max_steps, (bool, np.bool_)) or not isinstance(max_steps, numbers.Integral) \
            or not 1 <= max_steps < 2 ** 62:
        raise TypeError(f"max_steps must be a positive integer below 2**62, got {max_steps!r}")
    if not isinstance(stop_at_takeoff, (bool, np.bool_)):
        raise TypeError(f"stop_at_takeoff must be True or False, got {stop_at_takeoff!r}")
    return vals


def _crossings(t, y, rising):
    """Times [s] where ``y`` crosses zero (upward if ``rising``), linearly interpolated."""
    a, b = y[:-1], y[1:]
    idx = np.flatnonzero((a <= 0) & (b > 0) if rising else (a > 0) & (b <= 0))
    s = a[idx] / (a[idx] - b[idx])
    return (t[idx] + s * (t[idx + 1] - t[idx])).tolist()


def _touchdowns(t, grf, delta):
    """Touchdowns [s]: t = 0 when the run starts at touchdown, then the ground
    compression (or, without a ground element, the GRF) rising through 0."""
    touch = []
    if len(t) > 1:
        signal = grf if delta is None else delta
        if (delta is None or delta[0] >= 0) and (grf[0] > 0 or grf[1] > 0):
            touch.append(0.0)
        touch += [x for x in _crossings(t, signal, rising=True) if x > t[1]]
    return touch


def simulate(model, t_end=0.3, *, params: Mapping[str, float] | None = None, dt=1e-4,
             rtol=1e-8, atol=1e-10, h_max=1e-3, max_steps=1_000_000, stop_at_takeoff=True):
    """Simulate ``model`` from touchdown.

    Parameters
    ----------
    model : MSDModel, SpringMassRunner or str
        From :func:`runimpact.model`, or a catalogue name.
    t_end : float
        Largest simulated time [s].
    params : mapping, optional
        Parameter overrides (SI units), validated.
    dt : float
        Output interval [s] (dense output; the integrator's steps are adaptive).
    rtol, atol : float
        Relative and absolute tolerances (``atol`` in state units, m and m/s).
    h_max : float
        Largest integration step [s].
    max_steps : int
        Step limit.
    stop_at_takeoff : bool
        Stop when the GRF returns to zero after contact.

    Returns
    -------
    SimulationResult

    Raises
    ------
    ValueError, TypeError
        For a missing or invalid parameter or setting (the message names it).
    SimulationError
        If the integrator fails, or the output grid does not resolve the
        contact (status ``-5``).

    Warns
    -----
    PhysicsWarning
        If the motion is meaningless for a runner (also in ``warnings``).
    """
    model = _resolve_model(model)
    if params is not None and not isinstance(params, Mapping):
        raise TypeError(f"params must be a mapping {{name: value}}, got {type(params).__name__}")
    if params:
        model = model.with_params(**params)
    values = model.values()
    st = _settings(dt, rtol, atol, h_max, t_end, max_steps, stop_at_takeoff)
    c = compiled(model)
    p = np.array([values[n] for n in c.param_names], dtype=float)
    y0 = model.initial_state(values)
    t, y, status, nfev, takeoffs, peak = c.run(
        y0, p, st["t_end"], st["dt"], st["rtol"], st["atol"], st["h_max"], int(max_steps),
        bool(stop_at_takeoff))
    if status < 0:
        hint = ""
        if status == -4:
            hint = (f" (largest initial state {np.max(np.abs(y0)):.3g} [m or m/s], "
                    f"atol = {st['atol']:g})")
        raise SimulationError(
            f"simulation of {model.name!r} failed at t = {t[-1]:.6g} s: {STATUS_MESSAGES[status]}"
            f"{hint}", status=status, t_reached=float(t[-1]))
    n = model.n
    outs = np.empty((len(t), len(c.output_names)))
    acc = np.empty_like(y)
    c.evaluate(y, p, outs, acc)
    forces = {name: outs[:, i] for i, name in enumerate(c.output_names)}
    grf = forces.pop("grf")
    if peak[0] > 0 and np.max(grf) < (1 - PEAK_RESOLUTION) * peak[0]:
        raise SimulationError(
            f"simulation of {model.name!r}: the output interval dt = {st['dt']:g} s does not "
            f"resolve the ground reaction force: its largest value at the integrator's steps is "
            f"{peak[0]:.6g} N at t = {peak[1]:.6g} s, the output's largest is {np.max(grf):.6g} N. "
            f"Reduce dt (the contact may last less than a few output intervals).",
            status=-5, t_reached=float(t[-1]))
    delta = _ground_compression(model, y)
    touch = _touchdowns(t, grf, delta)
    result = SimulationResult(t=t, grf=grf, x=y[:, :n], v=y[:, n:], a=acc[:, n:], forces=forces,
                              touchdowns=touch, takeoffs=[float(x) for x in takeoffs],
                              status=int(status), nfev=int(nfev), model=model,
                              body_names=list(model.body_names))
    check = getattr(model, "implausible", None)
    if check is not None:
        result.warnings = list(check(result))
    if not np.any(grf > 0):
        result.warnings.append(_NO_LOAD)
    bad = ~(np.isfinite(grf) & np.all(np.isfinite(outs), axis=1) & np.all(np.isfinite(acc), axis=1))
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        why = f" ({'; '.join(result.warnings)})" if result.warnings else ""
        raise SimulationError(f"simulation of {model.name!r}: the outputs are not finite at "
                              f"t = {t[i]:.6g} s (a singular configuration){why}",
                              status=-3, t_reached=float(t[i]))
    for w in result.warnings:
        warnings.warn(f"{model.name!r}: {w}", PhysicsWarning, stacklevel=2)
    return result


def _ground_compression(model, y):
    contacts = getattr(model, "contacts", None)
    if not contacts:
        return None
    from .models import GROUND
    names = model.body_names
    for el in contacts:
        if el.lower == GROUND:
            return y[:, names.index(el.upper)]
    return None


@dataclass
class SweepResult(RunStatus):
    """Results of many simulations of one model on a common time grid.

    Attributes
    ----------
    t : ndarray (m,)
        Output times [s].
    grf : ndarray (runs, m)
        Vertical GRF [N]; NaN after a run stopped (take-off or failure).
    n_valid : ndarray (runs,)
        Number of valid samples of each run (a failed run keeps the rows
        it computed before it failed).
    states : ndarray (runs, m, 2n) or None
        States ``[x, v]`` [m, m/s] when requested.
    status : ndarray (runs,)
        Integrator status of each run (negative: failed; see
        :data:`~runimpact.integrate.STATUS_MESSAGES` and :attr:`messages`).
    nfev : ndarray (runs,)
        Right-hand-side evaluations of each run.
    params : dict
        Parameter name -> array of the swept values.
    warnings : list of list of str
        For each run, why its motion is meaningless for a runner (a body
        sinking more than a metre, no load on the ground), as
        :func:`simulate` would warn; empty lists for plausible runs.  The
        tests that need the whole motion (the spring-mass leg's length) are
        :func:`simulate`'s only.
    """

    t: np.ndarray
    grf: np.ndarray
    n_valid: np.ndarray
    states: np.ndarray | None
    status: np.ndarray
    nfev: np.ndarray
    params: dict
    warnings: list = field(default_factory=list)

    def __len__(self):
        return self.grf.shape[0]

    def curve(self, i):
        """``(t, grf)`` of run ``i`` without padding (a failed run's rows before it failed)."""
        k = int(self.n_valid[i])
        return self.t[:k], self.grf[i, :k]

    def peak(self):
        """Largest GRF of every run [N] (NaN for a failed run)."""
        out = np.full(len(self), np.nan)
        ok = self.ok & (self.n_valid > 0)
        if ok.any():
            out[ok] = np.nanmax(self.grf[ok], axis=1)
        return out


_ERRORS = ("raise", "warn", "ignore")


def _failure_summary(status, runs) -> str:
    failed = np.flatnonzero(status < 0)
    by_status = {}
    for r in failed:
        by_status.setdefault(int(status[r]), []).append(int(r))
    parts = [f"{STATUS_MESSAGES.get(k, k)} (runs {v[:10]}{'...' if len(v) > 10 else ''})"
             for k, v in sorted(by_status.items())]
    return f"{failed.size} of {runs} runs failed: " + "; ".join(parts)


def sweep(model, params: Mapping[str, object], t_end=0.3, *, dt=1e-4, rtol=1e-8, atol=1e-10,
          h_max=1e-3, max_steps=1_000_000, stop_at_takeoff=True, keep_states=False,
          errors: str = "raise", progress: Callable[[int, int], None] | None = None,
          memory_limit: float = SWEEP_MEMORY_LIMIT):
    """Simulate ``model`` for many parameter sets in one compiled loop.

    The runs go to the compiled kernel in chunks of about a fifth of a
    second, so that Ctrl-C stops a long sweep within about a second and
    ``progress`` can report.

    Parameters
    ----------
    model : MSDModel, SpringMassRunner or str
        A model, or a catalogue name.
    params : mapping
        Parameter name -> array of values (SI units); arrays of equal
        length, scalars broadcast.
    t_end, dt, rtol, atol, h_max, max_steps, stop_at_takeoff
        As in :func:`simulate`.
    keep_states : bool
        Also return every state on the grid (memory: runs x m x 2n floats).
    errors : {"raise", "warn", "ignore"}
        What a failed run does: raise :class:`SimulationError` (its
        ``result`` holds the whole :class:`SweepResult`, good runs intact),
        issue a ``RuntimeWarning``, or nothing.  Whatever the choice, every
        run's status and message are in the result.
    progress : callable, optional
        Called as ``progress(done, total)`` after each chunk of runs.
    memory_limit : float
        Largest memory the outputs may take [bytes]; a larger sweep is
        refused before it starts (split it, or raise ``dt``).

    Returns
    -------
    SweepResult

    Raises
    ------
    ValueError, TypeError
        For an unknown or invalid parameter value (message names the run)
        or setting, or a sweep larger than ``memory_limit``.
    SimulationError
        If a run fails and ``errors="raise"``.
    """
    model = _resolve_model(model)
    st = _settings(dt, rtol, atol, h_max, t_end, max_steps, stop_at_takeoff)
    if errors not in _ERRORS:
        raise ValueError(f"errors must be one of {_ERRORS}, got {errors!r}")
    if not isinstance(params, Mapping) or not params:
        raise ValueError("params must be a non-empty mapping {parameter name: values}")
    known = [p.name for p in model.parameters]
    for k in params:
        if k not in known:
            close = difflib.get_close_matches(str(k), known, n=1)
            raise ValueError(f"model {model.name!r} has no parameter {k!r}"
                             f"{f' (did you mean {close[0]!r}?)' if close else ''}; "
                             f"its parameters are {sorted(known)}")
    if progress is not None and not callable(progress):
        raise TypeError(f"progress must be a callable progress(done, total), got {progress!r}")
    if isinstance(memory_limit, (bool, np.bool_)) or not isinstance(memory_limit, numbers.Real) \
            or not memory_limit > 0:
        raise ValueError(f"memory_limit must be a positive number of bytes, got {memory_limit!r}")
    arrays = {}
    for k, v in params.items():
        raw = np.atleast_1d(np.asarray(v, dtype=object))
        if raw.size == 0:
            raise ValueError(f"values of {k!r} are empty: give at least one value")
        if any(x is None or isinstance(x, (bool, np.bool_, str, bytes)) for x in raw.ravel()):
            raise ValueError(f"values of {k!r} must be numbers, got {v!r:.80}")
        try:
            arrays[k] = np.atleast_1d(np.asarray(v, dtype=float))
        except (TypeError, ValueError):
            raise ValueError(f"values of {k!r} must be numbers, got {v!r:.80}") from None
        if arrays[k].ndim != 1:
            raise ValueError(f"values of {k!r} must be a scalar or a 1-D array, "
                             f"got shape {arrays[k].shape}")
    lengths = {len(a) for a in arrays.values() if len(a) != 1}
    if len(lengths) > 1:
        raise ValueError(f"swept parameter arrays differ in length: "
                         f"{ {k: len(a) for k, a in arrays.items()} }")
    runs = lengths.pop() if lengths else 1
    arrays = {k: np.broadcast_to(a, (runs,)) for k, a in arrays.items()}
    c = compiled(model)
    n_grid = int(np.floor(st["t_end"] / st["dt"] + 1e-9)) + 1
    need = 8.0 * runs * n_grid * (1 + (c.n_state if keep_states else 0))
    if need > memory_limit:
        raise ValueError(f"the sweep's outputs would take {need / 1024 ** 3:.2f} GiB "
                         f"({runs} runs x {n_grid} samples{' x states' if keep_states else ''}), "
                         f"more than memory_limit = {memory_limit / 1024 ** 3:.2f} GiB: split the "
                         f"sweep, raise dt or reduce t_end")
    P = np.empty((runs, len(c.param_names)))
    Y0 = np.empty((runs, c.n_state))
    for r in range(runs):
        try:
            m = model.with_params(**{k: a[r] for k, a in arrays.items()})
            vals = m.values()
        except ValueError as err:
            raise ValueError(f"run {r}: {err}") from None
        P[r] = [vals[n] for n in c.param_names]
        Y0[r] = m.initial_state(vals)
    G_out = np.full((runs, n_grid), np.nan)
    S_out = np.full((runs, n_grid, c.n_state) if keep_states else (1, 1, c.n_state), np.nan)
    n_valid = np.zeros(runs, dtype=np.int64)
    status = np.zeros(runs, dtype=np.int64)
    nfev = np.zeros(runs, dtype=np.int64)
    Y_max = np.full((runs, c.n_state), np.nan)
    args = (st["t_end"], st["dt"], st["rtol"], st["atol"], st["h_max"], int(max_steps),
            bool(stop_at_takeoff), bool(keep_states))
    done = 0
    chunk = max(1, 2 * numba.get_num_threads())
    while done < runs:
        stop = min(runs, done + chunk)
        t0 = time.perf_counter()
        c.sweep(Y0[done:stop], P[done:stop], *args, G_out[done:stop],
                S_out[done:stop] if keep_states else S_out, n_valid[done:stop],
                status[done:stop], nfev[done:stop], Y_max[done:stop])
        elapsed = time.perf_counter() - t0
        # Aim at chunks of about 0.2 s: Ctrl-C is honoured between chunks.
        per_run = max(elapsed, 1e-6) / (stop - done)
        chunk = int(min(max(1, 2 * (stop - done)), max(1.0, 0.2 / per_run)))
        done = stop
        if progress is not None:
            progress(done, runs)
    result = SweepResult(t=np.arange(n_grid) * st["dt"], grf=G_out, n_valid=n_valid,
                         states=S_out if keep_states else None, status=status, nfev=nfev,
                         params=dict(arrays), warnings=[[] for _ in range(runs)])
    check = getattr(model, "implausible_extremes", None)
    n_q = c.n_state // 2
    for r in np.flatnonzero(status >= 0):
        w = result.warnings[r]
        if check is not None:
            vals = dict(zip(c.param_names, P[r]))
            w.extend(check(Y_max[r, :n_q], vals))
        if not np.any(G_out[r, :n_valid[r]] > 0):
            w.append(_NO_LOAD)
    flagged = [int(r) for r in range(runs) if result.warnings[r]]
    if flagged:
        warnings.warn(f"sweep of {model.name!r}: {len(flagged)} of {runs} runs are meaningless for "
                      f"a runner (runs {flagged[:10]}{'...' if len(flagged) > 10 else ''}): "
                      f"{result.warnings[flagged[0]][0]}; see SweepResult.warnings",
                      PhysicsWarning, stacklevel=2)
    if (status < 0).any():
        msg = f"sweep of {model.name!r}: " + _failure_summary(status, runs)
        if errors == "raise":
            raise SimulationError(msg, status=status, result=result)
        if errors == "warn":
            warnings.warn(msg, RuntimeWarning, stacklevel=2)
    return result
