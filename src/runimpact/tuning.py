"""Active models: a controller that retunes soft-tissue couplings when the shoe changes.

Passive mass--spring--damper models keep their stiffness and damping fixed
whatever the footwear.  In the *active* models of Zadpoor & Nikooyan
(reviewed by Nikooyan & Zadpoor 2011, section 3) a controller adjusts the
stiffness and damping of the lower-body soft-tissue package of the four-body
Liu & Nigg model, ``k2`` [N/m] and ``c2`` [N s/m], so that a cost stays
minimal when the shoe changes.  The controller is a bound-constrained
pattern search.  This module holds

* the soft-tissue vibration amplitude Lambda (:func:`soft_tissue_amplitude`)
  and the stance features the costs need (:func:`features`);
* the three costs of the review, eqs 11--13 (:func:`cost`, :data:`COSTS`);
* a bounded compass search (:func:`compass_search`);
* a model whose parameters a controller sets (:class:`ActiveModel`): a
  passive base body, the controlled parameters and their bounds, the default
  shoe, and the controller (:meth:`ActiveModel.tune`), with the tools to
  look at what it does (:meth:`ActiveModel.landscape`,
  :meth:`ActiveModel.level_curve`).

Definitions
-----------
Impact peak p1 [N], active peak p2 [N]
    :func:`runimpact.metrics.impact_peak` with ``rule="simulated"`` and
    :func:`runimpact.metrics.active_peak` of the simulated GRF (the library's
    one rule for model curves).  A run without an impact peak has ``p1`` NaN.
Soft-tissue vibration amplitude Lambda [m]
    Half the peak-to-peak range of ``x2 - x1`` (lower wobbling mass relative
    to the lower rigid mass) after a least-squares quadratic trend is
    removed, over ``0 <= t <= LAMBDA_WINDOW`` after touchdown
    (:func:`runimpact.metrics.vibration_amplitude`).  The review calls Lambda
    "the amplitude of the displacements of the lower-body soft-tissue
    package" without printing its authors' formula; this is the definition
    of the book's chapter on vibrations.
Costs (:func:`cost`), with ``0`` the default shoe and default couplings
    ``J_f  = |p1 - p1_0| + |p2 - p2_0|`` [N] (eq 11);
    ``J_v1 = |Lambda - Lambda_0|`` [m] (eq 12);
    ``J_fv = |p1 - p1_0|/p1_0 + |p2 - p2_0|/p2_0 + |Lambda - Lambda_0|/Lambda_0`` [-] (eq 13).
    A run that fails, or (for ``J_f`` and ``J_fv``) has no impact peak, has
    cost ``+inf``: the search never moves there, and the reason is kept.

Search (:func:`compass_search`)
-------------------------------
The compass search of Kolda, Lewis & Torczon (2003, Algorithm 3.2), here
written for this module (SciPy has no pattern search), on box bounds: from
the current point ``x`` with step ``D`` it evaluates the ``2n`` points
``x +- D e_i`` and, by default, the ``2^n`` diagonal points
``x + D (+-1, ..., +-1)`` (each projected onto the box; a projection that
lands on ``x`` itself is skipped), all in one call of the objective (a
*complete* poll: for the models here, one compiled sweep).  The diagonals
matter for the costs here: sums of absolute values have kinks along
curves, and on such a valley floor the coordinate directions alone stall.  If the best of them is
lower than ``f(x)`` the search moves there and keeps ``D``; otherwise it
halves ``D``.  It stops when

* ``D < min_step`` (converged: for a smooth objective the gradient at ``x``
  is then of the order of ``D``, Kolda et al. Theorem 3.3), or
* ``f(x) <= target`` (the objective cannot go lower: a cost of 0), or
* ``max_evaluations`` is reached (not converged: a ``RuntimeWarning``).

Coordinates are what the objective takes; :meth:`ActiveModel.tune` searches
in the natural logarithms of ``k2`` and ``c2``, so a step ``D`` multiplies a
parameter by ``exp(+-D)``.  A result at a bound is reported (the result's
``at_bound``, and a :class:`runimpact.fit.FitBoundWarning`).

References
----------
- Nikooyan AA, Zadpoor AA (2011). Mass-spring-damper modelling of the human
  body to study running and hopping -- an overview. Proc IMechE H
  225:1121--1135 (section 3, eqs 11--13).
- Kolda TG, Lewis RM, Torczon V (2003). Optimization by direct search: new
  perspectives on some classical and modern methods. SIAM Review
  45:385--482.
- Lewis RM, Torczon V (1999). Pattern search algorithms for bound
  constrained minimization. SIAM J Optim 9:1082--1099.
"""

from __future__ import annotations

import math
import numbers
import warnings
from dataclasses import dataclass, field
from typing import Callable, Mapping, Sequence

import numpy as np

from . import metrics
from .checks import positive as _positive
from .fit import FitBoundWarning, bounds_reached
from .simulate import SimulationError, sweep

__all__ = [
    "LAMBDA_WINDOW",
    "COSTS",
    "COST_UNITS",
    "T_END",
    "DT",
    "soft_tissue_amplitude",
    "Features",
    "features",
    "cost",
    "defined",
    "SearchResult",
    "compass_search",
    "PATTERNS",
    "Tuning",
    "Landscape",
    "ActiveModel",
]

#: Poll patterns of :func:`compass_search`.
PATTERNS = ("rose", "compass")
#: Window of the vibration amplitude Lambda after touchdown, t [s].
LAMBDA_WINDOW = 0.1
#: The review's three costs (eqs 11, 12, 13).
COSTS = ("J_f", "J_v1", "J_fv")
#: Unit of each cost.
COST_UNITS = {"J_f": "N", "J_v1": "m", "J_fv": "-"}
#: The default features each cost needs.
_NEEDS = {"J_f": ("p1", "p2"), "J_v1": ("lam",), "J_fv": ("p1", "p2", "lam")}
#: Simulated time of a stance, t [s] (the active peak of the Liu--Nigg
#: model at 0.6 m/s comes at about 0.17 s).
T_END = 0.3
#: Output interval of the simulations, dt [s].
DT = 1e-4
#: Runs per compiled sweep when a landscape is computed (keeps the states
#: of a chunk under about 60 MB).
_CHUNK = 250


# ---------------------------------------------------------------------------
# Lambda and the stance features
# ---------------------------------------------------------------------------


def soft_tissue_amplitude(t, relative, *, window: float = LAMBDA_WINDOW) -> float:
    """The soft-tissue vibration amplitude Lambda [m] of one stance.

    Half the peak-to-peak range of ``relative`` over ``0 <= t - t[0] <=
    window`` after a least-squares quadratic trend over the same window is
    removed (:func:`runimpact.metrics.vibration_amplitude`).  For a sinusoid
    of amplitude A on a quadratic trend the result is A plus the part of the
    sinusoid the trend absorbs (about +2 % with 40 periods in the window);
    for a quadratic alone it is 0.

    Parameters
    ----------
    t : array_like, shape (n,)
        Time from touchdown, t [s], strictly increasing.
    relative : array_like, shape (n,)
        Displacement of the wobbling mass relative to its bone, x2 - x1 [m].
    window : float, optional
        Length of the window after ``t[0]`` [s], default :data:`LAMBDA_WINDOW`.

    Returns
    -------
    float
        Lambda [m].

    Raises
    ------
    ValueError
        For a non-positive ``window``, a record shorter than the window, or
        arrays that are not a curve (``metrics.vibration_amplitude``).
    """
    window = _positive("window", window)
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ValueError(f"t must be a 1-D array of at least 2 samples, got shape {t.shape}")
    if not np.all(np.isfinite(t)):
        raise ValueError(f"t must be finite; it holds {np.count_nonzero(~np.isfinite(t))} NaN or infinite value(s)")
    if np.any(np.diff(t) <= 0):
        raise ValueError("t must be strictly increasing (time from touchdown [s])")
    if t[-1] - t[0] < window * (1 - 1e-9):
        raise ValueError(f"the record lasts {t[-1] - t[0]:.4g} s, less than the window of "
                         f"{window:g} s: Lambda needs the whole window")
    return metrics.vibration_amplitude(t, relative, after=float(t[0]), before=float(t[0]) + window)


@dataclass(frozen=True)
class Features:
    """Stance features of a set of runs, as the costs need them.

    Attributes
    ----------
    p1 : ndarray (runs,)
        Impact peak [N] (NaN: no impact peak, or a failed run).
    t1 : ndarray (runs,)
        Time of the impact peak [s] (NaN likewise).
    p2 : ndarray (runs,)
        Active peak [N] (NaN for a failed run).
    t2 : ndarray (runs,)
        Time of the active peak [s].
    lam : ndarray (runs,)
        Lambda [m] (:func:`soft_tissue_amplitude`; NaN for a failed run).
    reason : list of str
        Per run, why a feature is missing ("" when all are there).
    """

    p1: np.ndarray
    t1: np.ndarray
    p2: np.ndarray
    t2: np.ndarray
    lam: np.ndarray
    reason: list = field(default_factory=list)

    def __len__(self) -> int:
        return int(self.p1.size)

    def row(self, i: int) -> dict:
        """Run ``i``'s features as a dict of floats (``p1``, ``t1``, ``p2``, ``t2``, ``lam``, ``reason``)."""
        return {"p1": float(self.p1[i]), "t1": float(self.t1[i]), "p2": float(self.p2[i]),
                "t2": float(self.t2[i]), "lam": float(self.lam[i]), "reason": self.reason[i]}

    @staticmethod
    def concatenate(parts: Sequence["Features"]) -> "Features":
        """One :class:`Features` from several, runs in order."""
        return Features(*(np.concatenate([getattr(p, k) for p in parts])
                          for k in ("p1", "t1", "p2", "t2", "lam")),
                        reason=[r for p in parts for r in p.reason])


def _stance_features(t, f, rel, window):
    p1 = metrics.impact_peak(t, f, rule="simulated")
    p2 = metrics.active_peak(t, f, impact=p1)
    lam = soft_tissue_amplitude(t, rel, window=window)
    if p1 is None:
        return (math.nan, math.nan, p2.value, p2.time, lam, "no impact peak")
    return (p1.value, p1.time, p2.value, p2.time, lam, "")


def features(model, params: Mapping[str, object], *, wobbling: str = "m2", rigid: str = "m1",
             window: float = LAMBDA_WINDOW, t_end: float = T_END, dt: float = DT) -> Features:
    """Impact and active peaks and Lambda of many runs: one compiled sweep.

    Parameters
    ----------
    model : runimpact.models.MSDModel
        The body (e.g. ``runimpact.model("liu-nigg")``).
    params : mapping
        Parameter name -> array of values [SI units] (as :func:`runimpact.sweep`).
    wobbling, rigid : str, optional
        The bodies whose relative displacement ``x_wobbling - x_rigid`` [m]
        is the soft-tissue vibration (default ``m2`` and ``m1``, the lower
        body of the Liu--Nigg model).
    window : float, optional
        Lambda's window [s].
    t_end, dt : float, optional
        Simulated time and output interval [s].

    Returns
    -------
    Features
        A run that fails (integrator status < 0) or stops before the window
        ends has NaN features and its reason.

    Raises
    ------
    ValueError
        For an unknown body or parameter (the message names it).
    """
    names = list(model.body_names)
    for role, body in (("wobbling", wobbling), ("rigid", rigid)):
        if body not in names:
            raise ValueError(f"{role} = {body!r} is not a body of {model.name!r}; bodies are {names}")
    window = _positive("window", window)
    if window > t_end:
        raise ValueError(f"window ({window} s) must not exceed t_end ({t_end} s)")
    iw, ir = names.index(wobbling), names.index(rigid)
    sw = sweep(model, params, t_end, dt=dt, keep_states=True, errors="ignore")
    runs = len(sw)
    out = np.full((5, runs), np.nan)
    reason = [""] * runs
    n_win = int(round(window / dt))
    for r in range(runs):
        k = int(sw.n_valid[r])
        if sw.status[r] < 0:
            reason[r] = f"simulation failed: {sw.messages[r]}"
            continue
        if k <= n_win:
            reason[r] = f"the stance ended at {sw.t[max(k - 1, 0)]:.4g} s, before Lambda's window"
            continue
        t, f = sw.t[:k], sw.grf[r, :k]
        rel = sw.states[r, :k, iw] - sw.states[r, :k, ir]
        *vals, why = _stance_features(t, f, rel, window)
        out[:, r] = vals
        reason[r] = why
    return Features(*out, reason=reason)


def _cost_name(name):
    if name not in COSTS:
        raise ValueError(f"cost must be one of {COSTS}, got {name!r}")
    return name


def cost(name: str, feats: Features, reference: Mapping[str, float]) -> np.ndarray:
    """The review's cost of every run of ``feats`` against the default features.

    Parameters
    ----------
    name : {"J_f", "J_v1", "J_fv"}
        Eq 11 [N], eq 12 [m] or eq 13 [-] (module docstring).
    feats : Features
        The runs (:func:`features`).
    reference : mapping
        The default shoe's features ``p1``, ``p2`` [N] and ``lam`` [m]
        (e.g. ``Features.row(0)`` of the default run).

    Returns
    -------
    ndarray (runs,)
        The cost; ``+inf`` where a feature it needs is missing.

    Raises
    ------
    ValueError
        For an unknown cost, or a reference feature that is missing, not
        finite or (for ``J_fv``'s divisions) not positive.
    """
    _cost_name(name)
    if not isinstance(feats, Features):
        raise TypeError(f"feats must be a Features (tuning.features(...)), got {type(feats).__name__}")
    if not isinstance(reference, Mapping):
        raise TypeError(f"reference must be a mapping of the default shoe's features, got {reference!r:.80}")
    ref = {}
    for k in _NEEDS[name]:
        if k not in reference:
            raise ValueError(f"reference lacks {k!r}: {name} needs {_NEEDS[name]} of the default shoe")
        v = _reference_value(k, reference[k])
        if not math.isfinite(v) or v <= 0:
            raise ValueError(f"reference {k} = {reference[k]!r} is not a positive finite number, so "
                             f"{name} is undefined for this body"
                             + (" (the default run has no impact peak)" if k == "p1" else ""))
        ref[k] = v
    if name == "J_f":
        j = np.abs(feats.p1 - ref["p1"]) + np.abs(feats.p2 - ref["p2"])
    elif name == "J_v1":
        j = np.abs(feats.lam - ref["lam"])
    else:
        j = (np.abs(feats.p1 - ref["p1"]) / ref["p1"] + np.abs(feats.p2 - ref["p2"]) / ref["p2"]
             + np.abs(feats.lam - ref["lam"]) / ref["lam"])
    return np.where(np.isfinite(j), j, np.inf)


def _reference_value(key, value) -> float:
    """A reference feature as a float; a non-number is refused, naming the feature (NaN is kept)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise ValueError(f"reference {key} must be a number [SI units], got {value!r:.80}")
    return float(value)


def defined(name: str, reference: Mapping[str, float]) -> bool:
    """Whether cost ``name`` is defined against ``reference`` (its features positive and finite)."""
    _cost_name(name)
    if not isinstance(reference, Mapping):
        raise TypeError(f"reference must be a mapping of the default shoe's features, got {reference!r:.80}")
    vals = [_reference_value(k, reference[k]) if k in reference else math.nan for k in _NEEDS[name]]
    return all(math.isfinite(v) and v > 0 for v in vals)


# ---------------------------------------------------------------------------
# the search
# ---------------------------------------------------------------------------


@dataclass
class SearchResult:
    """What :func:`compass_search` found and how it ended.

    Attributes
    ----------
    x : ndarray (n,)
        Best point, in the search's coordinates.
    fun : float
        Objective at ``x``.
    step : float
        Step length at the end.
    nfev : int
        Objective evaluations (points), ``x0`` included.
    n_polls : int
        Polls (calls of the objective after the first).
    n_failed : int
        Evaluations whose value was not finite (never accepted).
    converged : bool
        True if the step fell below ``min_step`` or ``target`` was reached.
    reason : str
        ``"min_step"``, ``"target"`` or ``"max_evaluations"``.
    message : str
        A sentence saying how the search ended (and any bound reached).
    path : ndarray (k, n)
        The accepted points, ``x0`` first.
    path_fun : ndarray (k,)
        Objective along the path.
    points : ndarray (nfev, n)
        Every evaluated point, in order.
    values : ndarray (nfev,)
        Objective at every evaluated point.
    at_bound : dict
        Coordinate index -> ``"lower"`` or ``"upper"`` for the coordinates of
        ``x`` on a bound.
    """

    x: np.ndarray
    fun: float
    step: float
    nfev: int
    n_polls: int
    n_failed: int
    converged: bool
    reason: str
    message: str
    path: np.ndarray
    path_fun: np.ndarray
    points: np.ndarray
    values: np.ndarray
    at_bound: dict = field(default_factory=dict)


def _vector(name, value, n=None):
    if isinstance(value, (bool, np.bool_, str, bytes)) or value is None:
        raise ValueError(f"{name} must be an array of numbers, got {value!r}")
    try:
        a = np.atleast_1d(np.asarray(value, dtype=float))
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be an array of numbers, got {value!r:.80}") from None
    if np.asarray(value).dtype == bool:
        raise ValueError(f"{name} must be an array of numbers, not of booleans, got {value!r}")
    if a.ndim != 1 or a.size == 0:
        raise ValueError(f"{name} must be a non-empty 1-D array, got shape {a.shape}")
    if n is not None and a.size != n:
        raise ValueError(f"{name} must have {n} elements (as x0), got {a.size}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite, got {a}")
    return a


def _count(name, value):
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral) or value < 1:
        raise ValueError(f"{name} must be a positive integer, got {value!r}")
    return int(value)


def compass_search(fun: Callable[[np.ndarray], np.ndarray], x0, lower, upper, *,
                   step: float = 0.5, min_step: float = 1e-3, max_evaluations: int = 500,
                   target: float | None = None, names: Sequence[str] | None = None,
                   pattern: str = "rose") -> SearchResult:
    """Minimise ``fun`` on a box by compass search (module docstring).

    Parameters
    ----------
    fun : callable
        ``fun(X)`` with ``X`` of shape ``(m, n)`` (m points) returns ``m``
        values.  Non-finite values count as failed points, never accepted.
    x0 : array_like (n,)
        Start, inside the box; ``fun`` must be finite there.
    lower, upper : array_like (n,)
        Bounds, ``lower < upper``, finite.
    step : float, optional
        Initial step length (in the coordinates of ``x``), default 0.5.
    min_step : float, optional
        Stop when the step falls below this, default 1e-3.
    max_evaluations : int, optional
        Largest number of points evaluated (``x0`` included), default 500.
    target : float, optional
        Stop as soon as the best value is at most ``target`` (e.g. 0 for a
        cost that cannot be negative).
    names : sequence of str, optional
        Coordinate names, for the messages.
    pattern : {"rose", "compass"}, optional
        Poll directions: ``"compass"``, the ``2n`` coordinate directions
        ``+-e_i``; ``"rose"`` (default), those and the ``2^n`` diagonals
        ``(+-1, ..., +-1)``.  Both span every direction positively, so for a
        smooth objective both converge; on an objective with a kink along
        a diagonal valley (a sum of absolute values, as the costs here) the
        coordinate directions alone stall on the valley floor, away from
        the minimum (``tests/test_tuning.py`` shows one).

    Returns
    -------
    SearchResult

    Raises
    ------
    TypeError
        If ``fun`` is not callable.
    ValueError
        For a bad ``x0``, bounds, ``step``, ``min_step``,
        ``max_evaluations`` or ``names`` (the message names it), ``x0``
        outside the box, a non-finite ``fun(x0)``, or ``fun`` returning the
        wrong number of values.

    Warns
    -----
    RuntimeWarning
        When ``max_evaluations`` stops the search before it converged.
    """
    if not callable(fun):
        raise TypeError(f"fun must be callable fun(X) -> values, got {type(fun).__name__}")
    x0 = _vector("x0", x0)
    n = x0.size
    lo, hi = _vector("lower", lower, n), _vector("upper", upper, n)
    if np.any(lo >= hi):
        i = int(np.flatnonzero(lo >= hi)[0])
        raise ValueError(f"lower must be below upper in every coordinate; coordinate {i}: "
                         f"lower {lo[i]!r} >= upper {hi[i]!r}")
    if np.any(x0 < lo) or np.any(x0 > hi):
        raise ValueError(f"x0 = {x0} lies outside the bounds [{lo}, {hi}]")
    step = _positive("step", step)
    min_step = _positive("min_step", min_step)
    if min_step > step:
        raise ValueError(f"min_step ({min_step!r}) must not exceed step ({step!r})")
    max_evaluations = _count("max_evaluations", max_evaluations)
    if target is not None:
        if isinstance(target, (bool, np.bool_)) or not isinstance(target, numbers.Real) \
                or math.isnan(float(target)):
            raise ValueError(f"target must be a number (or None: no target), got {target!r}")
        target = float(target)
    if not isinstance(pattern, str) or pattern not in PATTERNS:
        raise ValueError(f"pattern must be one of {PATTERNS}, got {pattern!r}")
    dirs = [s * e for e in np.eye(n) for s in (1.0, -1.0)]
    if pattern == "rose":
        if n > 6:
            raise ValueError(f"pattern 'rose' has 2**n diagonal directions; use 'compass' for n = {n} > 6")
        dirs += [np.array(c, dtype=float) for c in np.ndindex(*(2,) * n)]
        dirs = dirs[:2 * n] + [2.0 * c - 1.0 for c in dirs[2 * n:]]
    if isinstance(names, (str, bytes)):
        raise ValueError(f"names must be a sequence of {n} coordinate names, got the string {names!r}")
    names = [f"x[{i}]" for i in range(n)] if names is None else [str(s) for s in names]
    if len(names) != n:
        raise ValueError(f"names must have {n} entries (as x0), got {len(names)}")

    def evaluate(X):
        out = fun(np.array(X, dtype=float))
        try:
            v = np.asarray(out, dtype=float).ravel()
        except (TypeError, ValueError):
            raise ValueError(f"fun must return numbers (one per point), got {out!r:.80}") from None
        if v.size != len(X):
            raise ValueError(f"fun returned {v.size} values for {len(X)} points")
        return np.where(np.isfinite(v), v, np.inf)

    f0 = evaluate(x0[None, :])[0]
    if not math.isfinite(f0):
        raise ValueError(f"fun(x0) is not finite at x0 = {x0}: start from a point where it is")
    x, fx = x0.copy(), float(f0)
    points, values = [x0.copy()], [fx]
    path, path_fun = [x.copy()], [fx]
    n_polls = 0
    reason = None
    while True:
        if target is not None and fx <= target:
            reason = "target"
            break
        if step < min_step:
            reason = "min_step"
            break
        cand = []
        for d in dirs:
            y = np.minimum(np.maximum(x + step * d, lo), hi)
            if np.any(y != x) and not any(np.array_equal(y, c) for c in cand):
                cand.append(y)
        room = max_evaluations - len(points)
        if not cand:                      # every poll point projects onto x
            step *= 0.5
            continue
        if room < len(cand):
            reason = "max_evaluations"
            break
        v = evaluate(cand)
        n_polls += 1
        points.extend(cand)
        values.extend(v.tolist())
        j = int(np.argmin(v))
        if v[j] < fx:
            x, fx = cand[j].copy(), float(v[j])
            path.append(x.copy())
            path_fun.append(fx)
        else:
            step *= 0.5
    at = {}
    for i in range(n):
        if x[i] == lo[i]:
            at[i] = "lower"
        elif x[i] == hi[i]:
            at[i] = "upper"
    values_a = np.array(values)
    converged = reason in ("min_step", "target")
    how = {"min_step": f"converged: the step fell below min_step = {min_step:g}",
           "target": f"reached the target value {target!r}",
           "max_evaluations": f"NOT converged: stopped after {len(points)} of max_evaluations = "
                              f"{max_evaluations} evaluations with step {step:g}"}[reason]
    bound_text = "; ".join(f"{names[i]} at its {side} bound {lo[i] if side == 'lower' else hi[i]:g}"
                           for i, side in at.items())
    message = f"compass search {how} ({len(points)} evaluations, {n_polls} polls, f = {fx:.6g})" \
              + (f"; at a bound: {bound_text}" if at else "")
    if not converged:
        warnings.warn(message, RuntimeWarning, stacklevel=2)
    return SearchResult(x=x, fun=fx, step=step, nfev=len(points), n_polls=n_polls,
                        n_failed=int(np.count_nonzero(~np.isfinite(values_a))), converged=converged,
                        reason=reason, message=message, path=np.array(path), path_fun=np.array(path_fun),
                        points=np.array(points), values=values_a, at_bound=at)


# ---------------------------------------------------------------------------
# the active model
# ---------------------------------------------------------------------------


@dataclass
class Tuning:
    """One retuning of the controlled parameters for one shoe and one cost.

    Attributes
    ----------
    cost : str
        ``"J_f"``, ``"J_v1"`` or ``"J_fv"``.
    shoe : dict
        The new shoe's parameters (e.g. ``{"b": 1.38, "d": 0.75}``).
    start : dict
        Controlled parameters at the start [SI units].
    optimum : dict
        Controlled parameters found [SI units].
    fun : float
        Cost at the optimum (unit :data:`COST_UNITS`).
    fun_start : float
        Cost at the start (the passive body in the new shoe, if started
        from the defaults).
    default : dict
        Features of the default shoe with the default couplings (``p1``,
        ``t1``, ``p2``, ``t2`` [N, s], ``lam`` [m]).
    before : dict
        Features in the new shoe with the start couplings.
    after : dict
        Features in the new shoe with the optimum couplings.
    search : SearchResult
        In the natural logarithms of the controlled parameters.
    at_bound : dict
        Controlled parameter -> ``"lower"`` or ``"upper"`` where the optimum
        lies on (or within :func:`runimpact.fit.bounds_reached`'s tolerance
        of) a bound.
    """

    cost: str
    shoe: dict
    start: dict
    optimum: dict
    fun: float
    fun_start: float
    default: dict
    before: dict
    after: dict
    search: SearchResult
    at_bound: dict = field(default_factory=dict)

    @property
    def path(self) -> np.ndarray:
        """The search's accepted points, ``(k, n)`` [SI units]."""
        return np.exp(self.search.path)


@dataclass
class Landscape:
    """Features and costs of one shoe over a grid of the two controlled parameters.

    Attributes
    ----------
    names : tuple of str
        The controlled parameters ``(first, second)``, e.g. ``("k2", "c2")``.
    x, y : ndarray
        Grid values of the first and second parameter [SI units].
    features : Features
        Of the ``x.size * y.size`` runs, ``x`` varying slowest.
    costs : dict
        Cost name -> ndarray ``(x.size, y.size)``, for the costs defined
        for the body (:meth:`ActiveModel.defined`).
    default : dict
        The default shoe's features.
    shoe : dict
        The shoe of the grid.
    """

    names: tuple
    x: np.ndarray
    y: np.ndarray
    features: Features
    costs: dict
    default: dict
    shoe: dict

    def field(self, name: str) -> np.ndarray:
        """A feature (``p1``, ``p2``, ``lam``, ...) on the grid, ``(x.size, y.size)``."""
        return getattr(self.features, name).reshape(self.x.size, self.y.size)

    def minimum(self, cost: str) -> tuple[dict, float]:
        """The grid point of lowest cost: ``({name: value}, cost)``."""
        j = self.costs[_cost_name(cost)]
        i, k = np.unravel_index(int(np.argmin(j)), j.shape)
        return {self.names[0]: float(self.x[i]), self.names[1]: float(self.y[k])}, float(j[i, k])


class ActiveModel:
    """A body whose soft-tissue couplings a controller retunes when the shoe changes.

    Parameters
    ----------
    base : runimpact.models.MSDModel
        The passive body with its default couplings and default shoe
        (e.g. ``runimpact.model("liu-nigg", b=1.47, d=0.74)``).
    bounds : mapping
        Controlled parameter -> ``(low, high)`` [SI units], both positive
        (the search is in their logarithms); default ``k2`` in 1--100 kN/m
        and ``c2`` in 50--5000 N s/m.
    shoe : sequence of str
        The shoe parameters a shoe change may set (default ``("b", "d")``,
        the exponents of the Liu--Nigg shoe law).
    wobbling, rigid : str
        Bodies of Lambda (default ``m2`` relative to ``m1``).
    window, t_end, dt : float
        Lambda's window, simulated time and output interval [s].
    step, min_step, max_evaluations
        Settings of :func:`compass_search` (in the logarithms).
    coarse : int
        Default coarse grid of :meth:`tune` (0: none).

    Raises
    ------
    ValueError
        For an unknown parameter, bounds that are not positive increasing
        pairs, a default coupling outside its bounds, a bad search setting
        (``step``, ``min_step``, ``max_evaluations``, ``coarse``), or a default run
        whose Lambda cannot be measured.  A default run without an impact
        peak is accepted: ``J_f`` and ``J_fv`` are then undefined
        (:meth:`defined`) and :meth:`tune` refuses them, naming the reason.
    """

    def __init__(self, base, bounds: Mapping[str, tuple] | None = None, *,
                 shoe: Sequence[str] = ("b", "d"), wobbling: str = "m2", rigid: str = "m1",
                 window: float = LAMBDA_WINDOW, t_end: float = T_END, dt: float = DT,
                 step: float = 0.5, min_step: float = 1e-3, max_evaluations: int = 400,
                 coarse: int = 0):
        if not (hasattr(base, "with_params") and hasattr(base, "values") and hasattr(base, "body_names")):
            raise TypeError(f"base must be a model (runimpact.model(...)), got {type(base).__name__}")
        self.base = base
        known = [p.name for p in base.parameters]
        bounds = {"k2": (1e3, 1e5), "c2": (50.0, 5e3)} if bounds is None else dict(bounds)
        if len(bounds) != 2:
            raise ValueError(f"bounds must name two controlled parameters, got {list(bounds)}")
        vals = base.values()
        self.bounds = {}
        for k, b in bounds.items():
            if k not in known:
                raise ValueError(f"bounds: {base.name!r} has no parameter {k!r}; its parameters are "
                                 f"{sorted(known)}")
            try:
                if isinstance(b, (str, bytes)) or any(isinstance(v, (bool, np.bool_)) for v in b):
                    raise TypeError
                lo, hi = (float(v) for v in b)
            except (TypeError, ValueError):
                raise ValueError(f"bounds[{k!r}] must be a pair (low, high) [SI units], got {b!r}") from None
            if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
                raise ValueError(f"bounds[{k!r}] must satisfy 0 < low < high (finite), got {b!r}")
            if not lo <= vals[k] <= hi:
                raise ValueError(f"bounds[{k!r}] = {b!r} do not contain the default {k} = {vals[k]:g}")
            self.bounds[k] = (lo, hi)
        self.names = tuple(self.bounds)
        if isinstance(shoe, (str, bytes)):
            raise ValueError(f"shoe must be a sequence of parameter names, e.g. ('b', 'd'), got the string {shoe!r}")
        for s in shoe:
            if s not in known:
                raise ValueError(f"shoe: {base.name!r} has no parameter {s!r}; its parameters are "
                                 f"{sorted(known)}")
            if s in self.bounds:
                raise ValueError(f"shoe parameter {s!r} is also a controlled parameter")
        self.shoe_names = tuple(shoe)
        self.default_shoe = {s: float(vals[s]) for s in self.shoe_names}
        self.default_controls = {k: float(vals[k]) for k in self.names}
        self.wobbling, self.rigid = wobbling, rigid
        self.window = _positive("window", window)
        self.t_end, self.dt = _positive("t_end", t_end), _positive("dt", dt)
        step, min_step = _positive("step", step), _positive("min_step", min_step)
        if min_step > step:
            raise ValueError(f"min_step ({min_step!r}) must not exceed step ({step!r})")
        self.settings = {"step": step, "min_step": min_step,
                         "max_evaluations": _count("max_evaluations", max_evaluations)}
        if isinstance(coarse, bool) or not isinstance(coarse, numbers.Integral) or coarse < 0 or coarse == 1:
            raise ValueError(f"coarse must be 0 (no coarse grid) or an integer of at least 2, got {coarse!r}")
        self.coarse = int(coarse)
        self.default = self.evaluate(self.default_shoe, [list(self.default_controls.values())]).row(0)
        if not math.isfinite(self.default["lam"]):
            raise ValueError(f"the default run of {base.name!r} cannot serve as the reference: "
                             f"{self.default['reason']}")

    def defined(self, cost_name: str) -> bool:
        """Whether ``cost_name`` is defined for this body (``J_f``, ``J_fv`` need a default impact peak)."""
        return defined(cost_name, self.default)

    # -- the shoe and the runs ------------------------------------------------
    def _shoe(self, shoe) -> dict:
        if not isinstance(shoe, Mapping):
            raise TypeError(f"shoe must be a mapping {{parameter: value}} of {self.shoe_names}, got {shoe!r}")
        bad = sorted(set(shoe) - set(self.shoe_names))
        if bad:
            raise ValueError(f"shoe: unknown shoe parameter(s) {bad}; a shoe sets {self.shoe_names}")
        out = dict(self.default_shoe)
        for k, v in shoe.items():
            out[k] = float(self.base.parameter(k).checked(v))
        return out

    def model(self, shoe: Mapping[str, float] | None = None, controls: Mapping[str, float] | None = None):
        """The passive body in ``shoe`` with couplings ``controls`` (defaults where omitted)."""
        c = dict(self.default_controls)
        for k, v in (controls or {}).items():
            if k not in self.names:
                raise ValueError(f"controls: {k!r} is not a controlled parameter {self.names}")
            c[k] = float(v)
        return self.base.with_params(**self._shoe(shoe or {}), **c)

    def evaluate(self, shoe: Mapping[str, float], controls) -> Features:
        """Features of the body in ``shoe`` at each row of ``controls`` [SI units]: one sweep.

        ``controls`` is an array ``(m, 2)`` of the controlled parameters in
        the order of :attr:`names`.
        """
        s = self._shoe(shoe)
        X = np.asarray(controls, dtype=float)
        if X.ndim != 2 or X.shape[1] != len(self.names):
            raise ValueError(f"controls must have shape (m, {len(self.names)}) ({self.names}), "
                             f"got {X.shape}")
        params = {**{k: np.full(len(X), v) for k, v in s.items()},
                  **{k: X[:, i] for i, k in enumerate(self.names)}}
        return features(self.base, params, wobbling=self.wobbling, rigid=self.rigid,
                        window=self.window, t_end=self.t_end, dt=self.dt)

    def costs(self, name: str, shoe: Mapping[str, float], controls) -> np.ndarray:
        """Cost ``name`` of the body in ``shoe`` at each row of ``controls``."""
        return cost(name, self.evaluate(shoe, controls), self.default)

    # -- the controller -------------------------------------------------------
    def tune(self, shoe: Mapping[str, float], cost_name: str, *,
             start: Mapping[str, float] | None = None, target: float | None = 0.0,
             coarse: int | None = None) -> Tuning:
        """Retune the controlled parameters for ``shoe`` by compass search on ``cost_name``.

        Parameters
        ----------
        shoe : mapping
            The new shoe's parameters (the others keep their defaults).
        cost_name : {"J_f", "J_v1", "J_fv"}
        start : mapping, optional
            Start of the search [SI units] (default: the default couplings,
            i.e. the passive body in the new shoe).
        target : float or None, optional
            Stop when the cost reaches this (default 0, which only an exact
            match reaches; None to always run until the step is small).
        coarse : int, optional
            If at least 2, first evaluate a ``coarse`` x ``coarse`` grid
            evenly spaced in the logarithms over the bounds (with the start;
            one sweep) and start the compass search from its best point with
            a step of half a grid cell.  The costs have kinks (absolute
            values) and several valleys, where a compass search from one
            start can stop at a local minimum.  0: the search alone, from
            ``start``.  Default: the model's ``coarse`` setting.

        Returns
        -------
        Tuning

        Warns
        -----
        runimpact.fit.FitBoundWarning
            If the optimum lies on a bound (named in the message).
        RuntimeWarning
            If the search ran out of evaluations.
        """
        _cost_name(cost_name)
        if target is not None and (isinstance(target, (bool, np.bool_)) or not isinstance(target, numbers.Real)
                                   or math.isnan(float(target))):
            raise ValueError(f"target must be a number (or None: no target), got {target!r}")
        if not self.defined(cost_name):
            raise ValueError(f"{cost_name} is undefined for this body: its default run has no impact "
                             f"peak ({self.default['reason']}); only J_v1 can be tuned")
        s = self._shoe(shoe)
        x0 = dict(self.default_controls)
        for k, v in (start or {}).items():
            if k not in self.names:
                raise ValueError(f"start: {k!r} is not a controlled parameter {self.names}")
            if isinstance(v, (bool, np.bool_)) or not isinstance(v, numbers.Real) or not math.isfinite(v):
                raise ValueError(f"start: {k} must be a finite number [SI units], got {v!r}")
            x0[k] = float(v)
        for k in self.names:
            lo, hi = self.bounds[k]
            if not lo <= x0[k] <= hi:
                raise ValueError(f"start: {k} = {x0[k]:g} lies outside its bounds ({lo:g}, {hi:g})")
        lo_lin = np.array([self.bounds[k][0] for k in self.names])
        hi_lin = np.array([self.bounds[k][1] for k in self.names])
        lo, hi = np.log(lo_lin), np.log(hi_lin)
        x0_lin = np.array([x0[k] for k in self.names])
        z0 = np.log(x0_lin)

        def linear(z):
            # exp(log(x)) need not be x: the start and the bounds map back exactly
            x = np.exp(z)
            for i in range(len(z)):
                if z[i] == z0[i]:
                    x[i] = x0_lin[i]
                elif z[i] == lo[i]:
                    x[i] = lo_lin[i]
                elif z[i] == hi[i]:
                    x[i] = hi_lin[i]
            return x

        cache = {}

        def objective(Z):
            X = np.array([linear(z) for z in Z])
            f = self.evaluate(s, X)
            j = cost(cost_name, f, self.default)
            for z, jj, i in zip(Z, j, range(len(Z))):
                cache[tuple(z)] = (float(jj), f.row(i))
            return j

        first = z0
        step = self.settings["step"]
        coarse = self.coarse if coarse is None else coarse
        if coarse:
            # a coarse log-grid over the bounds, the start included, in one sweep; the search
            # starts at its best point with a step of half a grid cell
            n = _count("coarse", coarse)
            if n < 2:
                raise ValueError(f"coarse must be 0 (no coarse grid) or at least 2, got {coarse!r}")
            axes = [np.linspace(a, b, n) for a, b in zip(lo, hi)]
            Z = np.array([z0] + [list(p) for p in np.array(np.meshgrid(*axes, indexing="ij")).reshape(
                len(axes), -1).T])
            j = objective(Z)
            first = Z[int(np.argmin(j))]
            step = max(self.settings["min_step"], 0.5 * float(axes[0][1] - axes[0][0]))
        settings = {**self.settings, "step": step}
        res = compass_search(objective, first, lo, hi, target=target, names=self.names, **settings)
        opt = {k: float(v) for k, v in zip(self.names, linear(res.x))}
        at = dict(bounds_reached(opt, self.bounds))
        at.update({self.names[i]: side for i, side in res.at_bound.items()})
        if at:
            warnings.warn(f"{self.base.name!r}, shoe {s}, {cost_name}: the tuned "
                          + "; ".join(f"{k} = {opt[k]:.4g} is at its {side} bound "
                                      f"{self.bounds[k][0 if side == 'lower' else 1]:g}"
                                      for k, side in at.items()), FitBoundWarning, stacklevel=2)
        return Tuning(cost=cost_name, shoe=s, start=x0, optimum=opt, fun=res.fun,
                      fun_start=cache[tuple(z0)][0], default=dict(self.default),
                      before=cache[tuple(z0)][1], after=cache[tuple(res.x)][1], search=res, at_bound=at)

    # -- looking at the controller -------------------------------------------
    def landscape(self, shoe: Mapping[str, float], x, y) -> Landscape:
        """Features and the three costs of ``shoe`` on the grid ``x`` by ``y`` [SI units].

        ``x`` and ``y`` are the values of the first and second controlled
        parameter (:attr:`names`), e.g. ``numpy.geomspace`` over the bounds.
        The runs go to compiled sweeps of at most a few hundred runs each.
        """
        s = self._shoe(shoe)
        x = np.asarray(x, dtype=float).ravel()
        y = np.asarray(y, dtype=float).ravel()
        for name, a in ((self.names[0], x), (self.names[1], y)):
            if a.size < 2 or not np.all(np.isfinite(a)) or np.any(a <= 0):
                raise ValueError(f"grid of {name} must hold at least 2 positive finite values")
        X = np.array([(a, b) for a in x for b in y])
        parts = [self.evaluate(s, X[i:i + _CHUNK]) for i in range(0, len(X), _CHUNK)]
        feats = Features.concatenate(parts)
        costs = {c: cost(c, feats, self.default).reshape(x.size, y.size)
                 for c in COSTS if self.defined(c)}
        return Landscape(names=self.names, x=x, y=y, features=feats, costs=costs,
                         default=dict(self.default), shoe=s)

    def level_curve(self, shoe: Mapping[str, float], x, *, xtol: float = 1e-4) -> np.ndarray:
        """Where Lambda equals its default: for each ``x`` (first parameter), the second one.

        ``J_v1`` is one equation in two unknowns, so its minimisers
        (``J_v1 = 0``) form a curve.  For each value of the first controlled
        parameter the second is found by Brent's method
        (:func:`scipy.optimize.brentq`) on ``log(second)`` within its
        bounds.

        Returns
        -------
        ndarray
            The second parameter [SI units] for each ``x``; NaN where
            Lambda - Lambda_0 does not change sign within the bounds (no
            point of the curve there).
        """
        from scipy.optimize import brentq

        s = self._shoe(shoe)
        xtol = _positive("xtol", xtol)
        lam0 = self.default["lam"]
        lo, hi = np.log(self.bounds[self.names[1]])
        out = []
        xs = np.asarray(x, dtype=float).ravel()
        if not np.all(np.isfinite(xs)) or np.any(xs <= 0):
            raise ValueError(f"x (values of {self.names[0]}) must be positive and finite, got {x!r:.80}")
        for xv in xs:
            def g(z, xv=xv):
                f = self.evaluate(s, [[xv, math.exp(z)]])
                if not math.isfinite(f.lam[0]):
                    raise SimulationError(f"level_curve: {f.reason[0]} at {self.names[0]} = {xv:g}, "
                                          f"{self.names[1]} = {math.exp(z):g}")
                return f.lam[0] - lam0
            g_lo, g_hi = g(lo), g(hi)
            if g_lo == 0:
                out.append(math.exp(lo))
            elif g_hi == 0:
                out.append(math.exp(hi))
            elif g_lo * g_hi > 0:
                out.append(math.nan)
            else:
                out.append(math.exp(brentq(g, lo, hi, xtol=xtol)))
        return np.array(out)
