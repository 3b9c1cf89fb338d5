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
from . import integrate, vecmath
from .integrate import MEASURES, PEAK_RESOLUTION, STATUS_MESSAGES, RunStatus

__all__ = ["SimulationError", "SimulationResult", "SweepResult", "PhysicsWarning", "simulate",
           "sweep", "compiled", "MEASURES", "MIN_RTOL", "MIN_ATOL", "MAX_RTOL", "MAX_ATOL", "SWEEP_MEMORY_LIMIT"]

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
    grf : ndarray (runs, m) or None
        Vertical GRF [N]; NaN after a run stopped (take-off or failure).
        ``None`` for a sweep with ``keep_grf=False`` (measures only).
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
    measures : dict
        Measure name (:data:`MEASURES`) -> array over the runs, computed in
        the compiled loop with the definitions of :mod:`runimpact.metrics`
        applied to each run's GRF on the grid (``t``, ``grf``):

        - ``impact_peak`` [N], ``impact_time`` [s] after touchdown:
          :func:`~runimpact.metrics.impact_peak` (the sweep's ``rule``);
        - ``active_peak`` [N], ``active_time`` [s]:
          :func:`~runimpact.metrics.active_peak` after that impact peak;
        - ``loading_rate_20_80``, ``loading_rate_max``, ``loading_rate_mean``
          [N/s]: :func:`~runimpact.metrics.impact_metrics` (up to the impact
          peak; NaN without one);
        - ``stance_time`` [s]: :func:`~runimpact.metrics.stance_time` above
          the sweep's ``threshold``;
        - ``max_grf`` [N]: the largest GRF on the grid;
        - ``max_deceleration`` [m/s^2], ``max_deceleration_time`` [s]:
          :func:`~runimpact.metrics.max_deceleration` of the body
          ``deceleration`` (NaN when none was asked for).

        Times are grid instants (``i dt``, the same numbers as ``t[i]``).
        NaN for a failed run, and where :mod:`runimpact.metrics` would
        refuse the curve (no positive force, say).
    """

    t: np.ndarray
    grf: np.ndarray | None
    n_valid: np.ndarray
    states: np.ndarray | None
    status: np.ndarray
    nfev: np.ndarray
    params: dict
    warnings: list = field(default_factory=list)
    measures: dict = field(default_factory=dict)

    def __len__(self):
        return self.status.shape[0]

    def _need_grf(self):
        if self.grf is None:
            raise ValueError("this sweep kept no GRF curves (keep_grf=False): its per-run "
                             "measures are in .measures; sweep again with keep_grf=True for "
                             "the curves")

    def curve(self, i):
        """``(t, grf)`` of run ``i`` without padding (a failed run's rows before it failed)."""
        self._need_grf()
        k = int(self.n_valid[i])
        return self.t[:k], self.grf[i, :k]

    def peak(self):
        """Largest GRF of every run [N] (NaN for a failed run)."""
        out = np.full(len(self), np.nan)
        ok = self.ok & (self.n_valid > 0)
        if self.grf is None:
            out[ok] = self.measures["max_grf"][ok]
        elif ok.any():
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


def _param_columns(model, arrays, runs):
    """Validated parameter columns (name -> array of ``runs`` values), without Python per run.

    Each value is checked as :meth:`Parameter.checked` checks it, on the
    whole column at once; the first bad value of a column is passed to
    ``checked`` for its message, prefixed with the run.
    """
    cols = {}
    for par in model.parameters:
        if par.name not in arrays:
            cols[par.name] = np.full(runs, par.checked(par.value))
            continue
        a = np.ascontiguousarray(arrays[par.name], dtype=float)
        bad = ~np.isfinite(a)
        if par.minimum is not None:
            bad |= (a <= par.minimum) if par.strict else (a < par.minimum)
        if par.maximum is not None:
            bad |= a >= par.maximum
        if bad.any():
            r = int(np.flatnonzero(bad)[0])
            try:
                par.checked(a[r])
            except ValueError as err:
                raise ValueError(f"run {r}: {err}") from None
            raise ValueError(f"run {r}: parameter {par.name!r} = {a[r]!r} is invalid")
        cols[par.name] = a
    return cols


def _distinct_rows(cols, names, runs):
    """Index of one run per distinct combination of ``cols[names]`` (all runs' index map)."""
    varying = [n for n in names if np.ptp(cols[n]) != 0.0]
    if not varying:
        return np.zeros(1, dtype=np.int64), np.zeros(runs, dtype=np.int64)
    _, first, inverse = np.unique(np.column_stack([cols[n] for n in varying]), axis=0,
                                  return_index=True, return_inverse=True)
    return first, inverse.ravel()


def _row(cols, r):
    return {k: float(v[r]) for k, v in cols.items()}


def _validate_and_initial_states(model, cols, swept, runs, n_state):
    """Contact-law validation and touchdown states ``Y0`` (runs x n_state), vectorised.

    The laws are validated once per distinct set of their parameters (once
    for a sweep that does not vary them).  The states of the library's
    models are assembled column by column; another model's
    ``initial_state`` is called once per distinct parameter set.
    """
    from .models import MSDModel, SpringMassRunner, _Declared
    cls = type(model)
    if cls._validate_laws is _Declared._validate_laws:
        law_names = []
    elif cls._validate_laws is MSDModel._validate_laws:
        law_names = sorted({n for el in model.contacts for n in el.law.parameters})
    else:
        law_names = sorted(cols)
    if law_names:
        first, _ = _distinct_rows(cols, [n for n in law_names if n in swept] or law_names[:1],
                                  runs)
        for r in first:
            try:
                model._validate_laws(_row(cols, int(r)))
            except ValueError as err:
                raise ValueError(f"run {int(r)}: {err}") from None
    Y0 = np.zeros((runs, n_state))
    if cls.initial_state is MSDModel.initial_state:
        n = model.n
        for i, name in enumerate(model.touchdown_velocity):
            Y0[:, n + i] = cols[name]
    elif cls.initial_state is SpringMassRunner.initial_state:
        Y0[:, 2] = cols["vx0"]
        Y0[:, 3] = cols["vy0"]
    else:
        first, inverse = _distinct_rows(cols, sorted(swept), runs)
        Y0 = np.array([model.initial_state(_row(cols, int(r))) for r in first],
                      dtype=float)[inverse]
    return np.ascontiguousarray(Y0)


def _implausible(model, Y_max, cols, ok):
    """Runs whose extremes are implausible (``model.implausible_extremes``), vectorised
    for the library's models; ``None`` when every ``ok`` run must be checked."""
    from .models import MAX_BODY_DISPLACEMENT, MSDModel, SpringMassRunner
    cls = type(model)
    if cls.implausible_extremes is MSDModel.implausible_extremes:
        flag = np.any(Y_max[:, :model.n] > MAX_BODY_DISPLACEMENT, axis=1)
    elif cls.implausible_extremes is SpringMassRunner.implausible_extremes:
        flag = Y_max[:, 1] - cols["L0"] * np.cos(cols["theta0"]) > 0
    else:
        return None
    return ok & flag


#: Runs a sweep integrates together, per thread
#: (:func:`runimpact.integrate.sweep_lanes_serial`); a value of 1 runs them
#: one at a time (:func:`runimpact.integrate.sweep_measures_serial`).  A
#: chunk of fewer runs uses at most :data:`SMALL_CHUNK_LANES` (idle lanes
#: cost as much as busy ones), and long grids fewer (:func:`lane_count`).
#: 64 was the fastest of 32, 64, 96 and 128 on this project's machine (12 %
#: less CPU a run than 32); the staged loops vectorise from 32 rows on.  From
#: 2 lanes on a run's numbers do not depend on the lane count (each lane
#: computes only its own run); 1 lane (scalar functions) agrees to the last
#: few places, to the bit with the scalar fallback of :mod:`runimpact.vecmath`.
SWEEP_LANES = 64
#: The most lanes a chunk of fewer than :data:`SWEEP_LANES` runs uses.
SMALL_CHUNK_LANES = 32
#: The memory the lanes' output grids of one thread should stay within
#: [bytes] (each lane keeps its run's grid of the GRF's state entries until
#: the run ends); a target, exceeded only when 8 lanes need more.
LANE_GRID_BYTES = 64 * 2 ** 20


def lane_count(runs: int, n_columns: int, n_grid: int) -> int:
    """Lanes for a chunk of ``runs`` runs (:data:`SWEEP_LANES`, fewer for a small chunk).

    At most :data:`SMALL_CHUNK_LANES` for fewer than :data:`SWEEP_LANES`
    runs, and no more than would keep the lanes' grids (``n_columns`` state
    entries of ``n_grid`` instants each) within :data:`LANE_GRID_BYTES`,
    but at least 8 (or :data:`SWEEP_LANES`, if fewer).  The lane count
    changes no number.
    """
    lanes = int(SWEEP_LANES)
    if runs < lanes:
        lanes = min(lanes, SMALL_CHUNK_LANES)
    per_lane = 8 * max(1, n_columns) * max(1, n_grid)
    return min(lanes, max(8, LANE_GRID_BYTES // per_lane))


def _measure_chunk(c, Y0, P, run, S, G, Y_max, M, info):
    """Runs ``Y0``/``P`` of a sweep on the calling thread, into the given arrays.

    :func:`runimpact.integrate.sweep_measures_serial` called from Python
    with the system's compiled ``rhs``, ``grf`` and ``grf_batch``
    (converting them to function pointers costs tens of microseconds, once
    per chunk; there is no per-model wrapper to compile), and a workspace
    for ``grf_batch``.  The kernel releases the GIL.
    """
    work = np.ones((max(1, c.batch_rows), vecmath.padded(run["n_grid"])))
    kernels = integrate.sweep_kernels()
    a = run["args"]
    # The state entries the GRF reads, counted first (the rows grf_batch
    # reads), then those a grid row needs (the lane kernel interpolates only
    # these): the GRF's, the coordinates, or all.
    n = c.n_state
    need = range(n) if (a[10] >= 0 or a[9]) else sorted(set(range(n // 2)) | set(c.grf_columns))
    cols = np.array([len(c.grf_columns), *c.grf_columns, *need], dtype=np.int64)
    if SWEEP_LANES < 2:
        kernels["sweep_measures_serial"](
            c.rhs, c.grf, c.grf_batch, Y0, P, *a[:10], S, G, *a[10:], Y_max, M, info, work, cols)
        return
    lanes = lane_count(Y0.shape[0], len(c.grf_columns), run["n_grid"])
    lane_work = np.ones((max(1, c.lanes_rows, c.grf_lanes_rows), vecmath.padded(lanes)))
    kernels["sweep_lanes_serial"](
        c.rhs, c.grf, c.rhs_lanes, c.grf_lanes, c.grf_batch, Y0, P, *a[:8], a[8], G, *a[10:], Y_max, M, info,
        work, lane_work, lanes, cols, bool(a[9]), S)


def _run_chunk(model, Y0, P, run):
    """Runs ``Y0``/``P`` of a sweep on one thread (what an executor's worker does).

    Returns ``(G, S, M, Y_max, info)`` as :func:`runimpact.integrate.sweep_measures_serial`
    fills them.
    """
    c = compiled(model)
    runs = Y0.shape[0]
    G, S, M, Y_max, info = _chunk_arrays(runs, run, c.n_state)
    _measure_chunk(c, Y0, P, run, S, G, Y_max, M, info)
    return G, S, M, Y_max, info


#: Wall time aimed at by one chunk of a local sweep [s]: Ctrl-C is honoured,
#: and ``progress`` called, between chunks.
SWEEP_CHUNK_SECONDS = 0.1


def _local_sweep(c, Y0, P, run, S, G, Y_max, M, info, progress):
    """A sweep's runs on this process's threads (``numba.get_num_threads()`` of them).

    Chunks of runs go to the threads as they become free (a busy core does
    not hold the others back); the first chunk, run on the calling thread,
    measures the time per run, and chunks are then sized to take about
    :data:`SWEEP_CHUNK_SECONDS`.  Each run writes only its own rows of the
    output arrays, so the numbers do not depend on the threads.
    """
    from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait

    runs = Y0.shape[0]
    keep_grf, keep_states = run["keep_grf"], run["keep_states"]

    def chunk(a, b):
        _measure_chunk(c, Y0[a:b], P[a:b], run, S[a:b] if keep_states else S,
                       G[a:b] if keep_grf else G, Y_max[a:b], M[a:b], info[3 * a:3 * b])
        return b - a

    threads = max(1, int(numba.get_num_threads()))
    # (a first chunk of at least SWEEP_LANES runs, so that it fills the lanes)
    first = min(runs, max(1, 2 * threads, int(SWEEP_LANES)))
    t0 = time.perf_counter()
    chunk(0, first)
    per_run = max(time.perf_counter() - t0, 1e-6) / first
    done = first
    if progress is not None:
        progress(done, runs)
    size = int(min(max(1, runs // (4 * threads)), max(1.0, SWEEP_CHUNK_SECONDS / per_run)))
    if threads == 1 or done >= runs:
        while done < runs:
            stop = min(runs, done + size)
            chunk(done, stop)
            done = stop
            if progress is not None:
                progress(done, runs)
        return
    bounds = [(a, min(runs, a + size)) for a in range(done, runs, size)]
    pool = ThreadPoolExecutor(threads, thread_name_prefix="runimpact-sweep")
    pending = set()
    try:
        queue = iter(bounds)
        for a, b in queue:
            pending.add(pool.submit(chunk, a, b))
            if len(pending) >= 2 * threads:
                break
        while pending:
            finished, pending = wait(pending, return_when=FIRST_COMPLETED)
            for fut in finished:
                done += fut.result()
                nxt = next(queue, None)
                if nxt is not None:
                    pending.add(pool.submit(chunk, *nxt))
            if progress is not None:
                progress(done, runs)
    finally:
        # On Ctrl-C (or an error): drop the chunks not started, wait for the
        # running ones (about SWEEP_CHUNK_SECONDS), then let the exception go.
        for fut in pending:
            fut.cancel()
        pool.shutdown(wait=True, cancel_futures=True)


def _chunk_arrays(runs, run, n_state):
    n_grid = run["n_grid"]
    G = np.full((runs, n_grid) if run["keep_grf"] else (1, 1), np.nan)
    S = np.full((runs, n_grid, n_state) if run["keep_states"] else (1, 1, 1), np.nan)
    M = np.full((runs, len(MEASURES)), np.nan)
    Y_max = np.full((runs, n_state), np.nan)
    info = np.zeros(3 * runs, dtype=np.int64)
    return G, S, M, Y_max, info


def sweep(model, params: Mapping[str, object], t_end=0.3, *, dt=1e-4, rtol=1e-8, atol=1e-10,
          h_max=1e-3, max_steps=1_000_000, stop_at_takeoff=True, keep_states=False,
          keep_grf=True, deceleration: str | None = None, rule: str = "simulated",
          threshold: float = 20.0, errors: str = "raise",
          progress: Callable[[int, int], None] | None = None,
          memory_limit: float = SWEEP_MEMORY_LIMIT, executor=None, chunk_size: int | None = None):
    """Simulate ``model`` for many parameter sets in one compiled loop, with per-run measures.

    Every run's standard measures (impact peak and time, active peak,
    loading rates, stance time, largest GRF and, for one body, the peak
    deceleration) are computed in the compiled loop with the definitions of
    :mod:`runimpact.metrics` (:attr:`SweepResult.measures`).  The GRF curves
    are kept unless ``keep_grf=False``: a measures-only sweep stores a few
    numbers per run.  The parameter sets are assembled and validated as
    arrays (no Python per run).  Each thread integrates :data:`SWEEP_LANES`
    runs together, with the logarithms and exponentials of all of them
    taken as vector operations (:mod:`runimpact.vecmath`), with the same
    method, steps and grid as :func:`simulate`.  For a model whose laws
    call no vector function (no base raised to two parameter exponents)
    the steps are :func:`simulate`'s to the bit, and so are the GRF
    curves where :func:`simulate`'s ``outputs`` compute the GRF with the
    same roundings as ``grf`` (for the two-dimensional spring-mass runner
    they differ in the last place).  Otherwise the vector functions'
    last-place differences move step sizes in their last place: in the
    tests' Liu & Nigg sweeps the GRF curves then agree to 5e-15 of the
    largest force and the measures to 1e-9 (required), but with a stiff law
    an accept/reject decision can change and the runs then differ within
    the integrator's accuracy (Klute & Berge's model: a few more or fewer
    steps, the GRF within 4e-8 of its peak).

    Without ``executor`` the runs go to the compiled kernel in chunks of
    about a tenth of a second, on ``numba.get_num_threads()`` threads (set
    by ``numba.set_num_threads`` or ``NUMBA_NUM_THREADS``; a chunk goes to
    whichever thread is free), so that Ctrl-C stops a long sweep within
    about a second and ``progress`` can report.  With an
    ``executor`` (any :class:`concurrent.futures.Executor`: a thread or
    process pool, a ``dask.distributed`` client's ``get_executor()``, ...)
    chunks of runs are submitted to it and each runs on one thread of a
    worker; the results are the same numbers as a local sweep's.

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
    keep_grf : bool
        Keep every run's GRF on the grid (``SweepResult.grf``; memory: runs
        x m floats).  ``False``: measures only (``grf`` is ``None``).
    deceleration : str, optional
        Name of the body whose peak deceleration [m/s^2] is measured
        (``max_deceleration``; one more right-hand-side evaluation per grid
        row); default none (NaN).
    rule : {"simulated", "measured"}
        Impact-peak rule of the measures (:func:`runimpact.metrics.impact_peak`).
    threshold : float
        Force threshold of the stance time [N] (:func:`runimpact.metrics.stance_time`).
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
    executor : concurrent.futures.Executor, optional
        Where the chunks of runs go (the model must be picklable for a
        process or cluster executor; each worker compiles it once).
    chunk_size : int, optional
        Runs per chunk submitted to ``executor`` (default: a 32nd of the
        runs, at least 1).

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
    for name, flag in (("keep_states", keep_states), ("keep_grf", keep_grf)):
        if not isinstance(flag, (bool, np.bool_)):
            raise TypeError(f"{name} must be True or False, got {flag!r}")
    from .metrics import IMPACT_MAX_TIME, IMPACT_MIN_PROMINENCE, IMPACT_RULES
    if rule not in IMPACT_RULES:
        raise ValueError(f"rule must be one of {IMPACT_RULES}, got {rule!r}")
    threshold = _real("threshold", threshold)
    if not np.isfinite(threshold):
        raise ValueError(f"threshold must be a finite force [N], got {threshold!r}")
    bodies = list(getattr(model, "body_names", []))
    if deceleration is not None and deceleration not in bodies:
        raise ValueError(f"deceleration must be the name of a body of {model.name!r} "
                         f"({bodies}) or None, got {deceleration!r}")
    if executor is not None and not callable(getattr(executor, "submit", None)):
        raise TypeError(f"executor must be a concurrent.futures.Executor (with .submit), got "
                        f"{type(executor).__name__}")
    if chunk_size is not None and (isinstance(chunk_size, (bool, np.bool_))
                                   or not isinstance(chunk_size, numbers.Integral)
                                   or chunk_size < 1):
        raise ValueError(f"chunk_size must be a positive integer or None, got {chunk_size!r}")
    arrays = {}
    for k, v in params.items():
        raw = np.atleast_1d(np.asarray(v))
        if raw.size == 0:
            raise ValueError(f"values of {k!r} are empty: give at least one value")
        if raw.dtype.kind not in "iuf":       # an array of numbers is checked as a whole
            raw = raw.astype(object)
            if any(x is None or isinstance(x, (bool, np.bool_, str, bytes)) for x in raw.ravel()):
                raise ValueError(f"values of {k!r} must be numbers, got {v!r:.80}")
        try:
            arr = np.atleast_1d(np.asarray(v, dtype=float))
        except (TypeError, ValueError):
            raise ValueError(f"values of {k!r} must be numbers, got {v!r:.80}") from None
        if arr.ndim != 1:
            raise ValueError(f"values of {k!r} must be a scalar or a 1-D array, "
                             f"got shape {arr.shape}")
        arrays[k] = arr
    lengths = {len(a) for a in arrays.values() if len(a) != 1}
    if len(lengths) > 1:
        raise ValueError(f"swept parameter arrays differ in length: "
                         f"{ {k: len(a) for k, a in arrays.items()} }")
    runs = lengths.pop() if lengths else 1
    arrays = {k: np.broadcast_to(a, (runs,)) for k, a in arrays.items()}
    c = compiled(model)
    n_grid = int(np.floor(st["t_end"] / st["dt"] + 1e-9)) + 1
    need = 8.0 * runs * n_grid * ((1 if keep_grf else 0) + (c.n_state if keep_states else 0))
    if need > memory_limit:
        raise ValueError(f"the sweep's outputs would take {need / 1024 ** 3:.2f} GiB "
                         f"({runs} runs x {n_grid} samples{' x states' if keep_states else ''}), "
                         f"more than memory_limit = {memory_limit / 1024 ** 3:.2f} GiB: split the "
                         f"sweep, raise dt, reduce t_end or keep_grf=False")
    cols = _param_columns(model, arrays, runs)
    P = np.ascontiguousarray(np.column_stack([cols[n] for n in c.param_names]))
    Y0 = _validate_and_initial_states(model, cols, set(arrays), runs, c.n_state)
    acc_col = -1 if deceleration is None else c.n_state // 2 + bodies.index(deceleration)
    t_grid = np.arange(n_grid) * st["dt"]
    max_time = IMPACT_MAX_TIME if IMPACT_MAX_TIME is not None else np.inf
    run = {"n_grid": n_grid, "keep_grf": bool(keep_grf), "keep_states": bool(keep_states),
           "args": (t_grid, st["t_end"], st["dt"], st["rtol"], st["atol"], st["h_max"],
                    int(max_steps), bool(stop_at_takeoff), bool(keep_grf), bool(keep_states),
                    int(acc_col), rule == "simulated", float(IMPACT_MIN_PROMINENCE),
                    float(max_time), float(threshold))}
    G, S, M, Y_max, info = _chunk_arrays(runs, run, c.n_state)
    if executor is None:
        _local_sweep(c, Y0, P, run, S, G, Y_max, M, info, progress)
    else:
        size = int(chunk_size) if chunk_size is not None else max(1, -(-runs // 32))
        bounds = [(a, min(runs, a + size)) for a in range(0, runs, size)]
        futures = {executor.submit(_run_chunk, model, Y0[a:b], P[a:b], run): (a, b)
                   for a, b in bounds}
        from concurrent.futures import as_completed
        done = 0
        for fut in as_completed(futures):
            a, b = futures[fut]
            g, s_, m, y, inf = fut.result()
            if keep_grf:
                G[a:b] = g
            if keep_states:
                S[a:b] = s_
            M[a:b] = m
            Y_max[a:b] = y
            info[3 * a:3 * b] = inf
            done += b - a
            if progress is not None:
                progress(done, runs)
    n_valid, status, nfev = info[0::3].copy(), info[1::3].copy(), info[2::3].copy()
    measures = {name: M[:, i].copy() for i, name in enumerate(MEASURES)}
    result = SweepResult(t=t_grid, grf=G if keep_grf else None, n_valid=n_valid,
                         states=S if keep_states else None, status=status, nfev=nfev,
                         params=dict(arrays), warnings=[[] for _ in range(runs)],
                         measures=measures)
    ok = status >= 0
    check = getattr(model, "implausible_extremes", None)
    if check is not None:
        flagged = _implausible(model, Y_max, cols, ok)
        n_q = c.n_state // 2
        for r in np.flatnonzero(ok if flagged is None else flagged):
            result.warnings[r].extend(check(Y_max[r, :n_q], _row(cols, int(r))))
    for r in np.flatnonzero(ok & ~(measures["max_grf"] > 0)):
        result.warnings[r].append(_NO_LOAD)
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
