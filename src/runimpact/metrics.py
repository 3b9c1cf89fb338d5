"""Measures of a vertical ground-reaction-force curve, and stiffness estimators.

Every function works on plain arrays: time ``t`` [s] and vertical ground
reaction force ``f`` [N] (positive upward, the force the ground exerts on the
body), sampled at the same instants.  ``t`` must be strictly increasing but
need not be uniform.  A *stance curve* is one contact: ``t[0]`` is taken as
touchdown and ``t[-1]`` as take-off (see :func:`runimpact.data.stances`, which
cuts measured trials into such curves).

Sign convention: the library's (stated in :mod:`runimpact.models`).  The
vertical ground reaction force is positive **upward**; vertical kinematic
quantities -- displacements, velocities and accelerations of a body or of the
centre of mass -- are positive **downward**, displacements zero at touchdown.
So a landing runner has a touchdown velocity ``v0 > 0``, the lowest point of
the centre of mass is ``+dy`` (:func:`com_displacement`), and
:func:`max_deceleration` takes an acceleration as
``SimulationResult.acceleration(body)`` returns it.  Measured
data in another convention (e.g. the Y-up laboratory frame of the RBDS
markers, :mod:`runimpact.data`) are converted before they come here.

Inputs are validated: arrays must be 1-D, of the same length, finite; masses,
lengths, times and speeds must be positive; a force curve measured for its
peaks, rates or stiffness must have positive force and must not be mostly
negative (a sign-flipped GRF).  A violation raises :class:`ValueError` whose
message begins with the name of the parameter.

Definitions chosen here (each is documented in its function):

- **impact peak** -- the first local maximum of the curve whose topographic
  prominence is at least ``min_prominence`` (default 2 %) of the curve's
  maximum, occurring within ``max_time`` (default 0.1 s) of touchdown and
  before the global (active) maximum (``rule="measured"``) or, for model
  curves whose impact peak may exceed the active peak, followed by another
  such maximum (``rule="simulated"``); ``None`` when there is none
  (:func:`impact_peak`, the library's one definition).
- **active peak** -- the maximum after the impact peak, which for the default
  rule is the global maximum of stance (:func:`active_peak`).
- **impact transient** -- the impact peak, or else a *shoulder* of the rise
  (a local minimum of dF/dt that falls to a quarter of the maximum loading
  rate), which is how the impact shows on many measured treadmill curves
  (:func:`impact_transient`).
- **loading rates** [N/s] -- instantaneous maximum of dF/dt before the impact
  peak, mean slope over a window, and the 20--80 % slope of the rise to the
  impact peak (active peak when there is no impact peak).  Every loading
  rate of the library is returned in N/s; ``*_bw`` values are divided by
  the body weight (so a rate ``*_bw`` is in BW/s, an impulse in BW s).
- **impact metrics** -- the impact peak (or shoulder) of one curve with its
  time and loading rates (:func:`impact_metrics`, :class:`ImpactMetrics`).
- **vertical stiffness** -- ``F_max / dy`` (McMahon & Cheng 1990), with the
  centre-of-mass displacement from double integration of the force, from a
  half-sine model of the force (Morin et al. 2005), or from the period of the
  vertical oscillation (Cavagna et al. 1988).

References
----------
- Cavagna GA, Franzetti P, Heglund NC, Willems P (1988). The determinants of
  the step frequency in running, trotting and hopping in man and other
  vertebrates. J Physiol 399:81--92.
- Cavanagh PR, Lafortune MA (1980). Ground reaction forces in distance
  running. J Biomech 13:397--406.
- McMahon TA, Cheng GC (1990). The mechanics of running: how does stiffness
  couple with speed? J Biomech 23(Suppl 1):65--78.
- Milner CE, Ferber R, Pollard CD, Hamill J, Davis IS (2006). Biomechanical
  factors associated with tibial stress fracture in female runners. Med Sci
  Sports Exerc 38:323--328.
- Morin JB, Dalleau G, Kyrolainen H, Jeannin T, Belli A (2005). A simple
  method for measuring stiffness during running. J Appl Biomech 21:167--180.
- Blum Y, Lipfert SW, Seyfarth A (2009). Effective leg stiffness in running.
  J Biomech 42:2400--2405.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import asdict, dataclass
from typing import NamedTuple

import numpy as np
from scipy import integrate, signal

from . import integrate as _kernels
from .constants import G
from .checks import finite as _finite, nonnegative as _nonnegative, positive as _positive

__all__ = [
    "G",
    "Peak",
    "COMTrajectory",
    "MorinEstimate",
    "StanceMetrics",
    "ImpactMetrics",
    "IMPACT_RULES",
    "impact_peak",
    "active_peak",
    "Transient",
    "impact_transient",
    "impact_metrics",
    "loading_rate_max",
    "loading_rate_mean",
    "loading_rate_20_80",
    "impulse",
    "stance_phases",
    "stance_phase_times",
    "stance_time",
    "effective_contact_time",
    "max_deceleration",
    "in_g",
    "max_displacement",
    "vibration_amplitude",
    "com_displacement",
    "vertical_stiffness_mcmahon",
    "leg_stiffness_mcmahon",
    "leg_compression",
    "vertical_stiffness_cavagna",
    "vertical_stiffness_natural_frequency",
    "morin_sine",
    "stance_metrics",
    "summarise",
]

#: Default prominence threshold of the impact peak, as a fraction of the
#: maximum of the curve (2 % is about 0.05 body weights for a 2.5 BW peak).
IMPACT_MIN_PROMINENCE = 0.02
#: Default latest time of the impact peak after touchdown [s].
IMPACT_MAX_TIME = 0.1
#: Longest plausible stance [s]: a curve whose force stays up longer is
#: rejected (its time is most likely in milliseconds, not seconds).  Running
#: and hopping stances last 0.1--0.4 s, a slow walk's about 1 s.
MAX_STANCE_TIME = 2.0
#: :func:`stance_metrics` warns that a stance is truncated (the record ends
#: before take-off) when its last force exceeds both the threshold and this
#: fraction of its maximum (a stance cut at a 50 N threshold ends near 3 %).
TRUNCATED_FRACTION = 0.1
#: Force level [N] that separates contact from flight in the stance checks
#: (the smaller of this and 5 % of the curve's maximum).
STANCE_LEVEL = 20.0


# ---------------------------------------------------------------------------
# results
# ---------------------------------------------------------------------------


class Peak(NamedTuple):
    """A peak of a sampled curve.

    Attributes
    ----------
    time : float
        Time of the peak, t [s] (a sample instant, not interpolated).
    value : float
        Value of the curve at the peak, in the curve's unit (force [N],
        acceleration [m/s^2] ...).
    index : int
        Index of the peak sample.
    """

    time: float
    value: float
    index: int


class COMTrajectory(NamedTuple):
    """Vertical centre-of-mass motion during stance, from the force.

    Attributes
    ----------
    y : numpy.ndarray
        Vertical displacement of the centre of mass from its touchdown
        position, y [m], positive **downward** (so the lowest point is
        ``+dy``, ``dy = max(y)``).
    v : numpy.ndarray
        Vertical velocity, v [m/s], positive downward.
    v0 : float
        Vertical velocity at touchdown, v0 [m/s], positive downward
        (positive when landing).
    """

    y: np.ndarray
    v: np.ndarray
    v0: float


class MorinEstimate(NamedTuple):
    """Result of :func:`morin_sine` (Morin et al. 2005).

    Attributes
    ----------
    f_max : float
        Peak vertical force, F_max [N].
    dy : float
        Downward displacement of the centre of mass, dy [m].
    k_vert : float
        Vertical stiffness, F_max / dy [N/m].
    dL : float or None
        Leg compression, dL [m]; ``None`` without speed and leg length.
    k_leg : float or None
        Leg stiffness, F_max / dL [N/m]; ``None`` without speed and leg length.
    """

    f_max: float
    dy: float
    k_vert: float
    dL: float | None
    k_leg: float | None


# ---------------------------------------------------------------------------
# validation
# ---------------------------------------------------------------------------


def _array(name: str, x) -> np.ndarray:
    try:
        a = np.asarray(x, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be an array of numbers ({exc})") from None
    if a.ndim != 1:
        raise ValueError(f"{name} must be 1-D, got an array of shape {a.shape}")
    if a.size < 2:
        raise ValueError(f"{name} must have at least 2 samples, got {a.size}")
    if not np.all(np.isfinite(a)):
        n_bad = int(np.count_nonzero(~np.isfinite(a)))
        raise ValueError(f"{name} contains {n_bad} NaN or infinite value(s)")
    if not (a.flags.c_contiguous and a.flags.writeable):
        a = np.array(a)                 # the compiled kernels take contiguous arrays
    return a


def _time(t) -> np.ndarray:
    t = _array("t", t)
    if not np.all(np.diff(t) > 0):
        raise ValueError("t must be strictly increasing")
    return t


def _curve(t, x, name: str = "f") -> tuple[np.ndarray, np.ndarray]:
    t = _time(t)
    x = _array(name, x)
    if x.size != t.size:
        raise ValueError(f"{name} must have the same length as t ({x.size} != {t.size})")
    return t, x


def _grf(t, f, name: str = "f") -> tuple[np.ndarray, np.ndarray]:
    """Validated time and vertical GRF: a curve of positive (upward) force."""
    t, f = _curve(t, f, name)
    fmax, fmin = float(np.max(f)), float(np.min(f))
    if fmin < -fmax:
        raise ValueError(
            f"{name} is mostly negative (min {fmin:.4g} N, max {fmax:.4g} N): the vertical ground "
            f"reaction force is positive upward; is its sign flipped?")
    if fmax <= 0.0:
        raise ValueError(f"{name} has no positive force (max {fmax:.4g} N): not a stance curve")
    _check_stance_duration(t, f, name)
    return t, f


def _contact_time(contact_time) -> float:
    tc = _positive("contact_time", contact_time)
    if tc > MAX_STANCE_TIME:
        raise ValueError(
            f"contact_time = {tc:g} s is longer than any plausible stance ({MAX_STANCE_TIME:g} s): "
            f"it must be in seconds (is it in milliseconds?)")
    return tc


def _segments(f: np.ndarray, level: float) -> list[tuple[int, int]]:
    above = np.concatenate([[False], f > level, [False]])
    edges = np.diff(above.astype(np.int8))
    return list(zip(np.nonzero(edges == 1)[0].tolist(), np.nonzero(edges == -1)[0].tolist()))


def _stance_level(f: np.ndarray, threshold: float = STANCE_LEVEL) -> float:
    return min(float(threshold), 0.05 * float(np.max(f)))


def _check_stance_duration(t: np.ndarray, f: np.ndarray, name: str = "f") -> None:
    """Raise when the force stays above the stance level longer than MAX_STANCE_TIME."""
    longest = _kernels.longest_above(t, f, t.size, _stance_level(f), False)
    if longest > MAX_STANCE_TIME:
        raise ValueError(
            f"t: the stance of {name} lasts {longest:.4g} s, longer than any plausible stance "
            f"({MAX_STANCE_TIME:g} s): t must be in seconds (is it in milliseconds?)")


def _one_stance(t: np.ndarray, f: np.ndarray, threshold: float = STANCE_LEVEL,
                name: str = "f") -> None:
    """Raise when the curve holds more than one stance (:func:`stance_phases`)."""
    level = _stance_level(f, threshold)
    segs = stance_phases(t, f, level)
    if len(segs) > 1:
        starts = ", ".join(f"{t[a]:.4g}" for a, _ in segs[:5])
        raise ValueError(
            f"{name} holds more than one stance ({len(segs)} segments above {level:.4g} N, starting "
            f"at t = {starts} s): cut the record into single stances first (metrics.stance_phases, "
            f"runimpact.data.stances)")


def _crossing_up(t: np.ndarray, f: np.ndarray, level: float, stop: int) -> float:
    """Time of the first upward crossing of ``level`` in ``f[:stop+1]`` (linear)."""
    tc = _kernels.crossing_up(t, f, float(level), int(stop))
    if math.isnan(tc):
        raise ValueError("f never reaches the level")
    return float(tc)


# ---------------------------------------------------------------------------
# peaks
# ---------------------------------------------------------------------------


#: The impact-peak rules of :func:`impact_peak`.
IMPACT_RULES = ("measured", "simulated")


def impact_peak(
    t,
    f,
    *,
    rule: str = "measured",
    min_prominence: float = IMPACT_MIN_PROMINENCE,
    max_time: float | None = IMPACT_MAX_TIME,
) -> Peak | None:
    """Impact (passive) peak of a stance curve, or ``None`` if it has none.

    This is the library's one definition of the impact peak; every chapter
    and study uses it (with one of the two rules below).

    The local maxima of ``f`` are those :func:`scipy.signal.find_peaks`
    finds (a flat maximum at its middle sample), kept when their topographic
    prominence (:func:`scipy.signal.peak_prominences`) is at least
    ``min_prominence * max(f)``.  The search runs in a compiled kernel
    (:func:`runimpact.integrate.impact_index`) that :func:`runimpact.sweep`
    also calls for its per-run measures, so a sweep's impact peaks are this
    definition; ``tests/test_measures.py`` checks the kernel against SciPy.
    For the impact peak, which rises from touchdown, the prominence is the
    drop from the peak to the trough that separates it from the (higher)
    active peak.

    ``rule="measured"`` (default): the impact peak is the **first** kept
    maximum, if it

    - occurs within ``max_time`` of touchdown (``t[0]``), and
    - lies before the global maximum of the curve (the active peak) and
      below it.

    A curve without such a maximum -- a half sine, a forefoot or midfoot
    strike whose rise only shows a shoulder (an inflection, not a maximum),
    or a rise whose wiggles are smaller than the threshold -- has no impact
    peak.  This follows the usual description of the rearfoot-strike curve
    as a distinct first peak followed by a dip and the active peak
    (Cavanagh & Lafortune 1980).

    ``rule="simulated"``: the measured rule or, when it finds no peak, the
    first kept maximum within ``max_time`` that is **followed by another
    kept maximum** (an impact peak higher than the rest of the record).
    Use it for simulated curves (stiff heel, hard ground, hard landings)
    whose impact peak can exceed the active peak.  For a passive landing
    that does not take off, the first maximum of its damped bouncing can
    pass for an impact peak: restrict the curve to the first bounce.

    Parameters
    ----------
    t : array_like, shape (n,)
        Time, t [s], strictly increasing; ``t[0]`` is touchdown.
    f : array_like, shape (n,)
        Vertical ground reaction force, f [N], positive upward.
    rule : {"measured", "simulated"}, optional
        Which maxima count (see above); default ``"measured"``.
    min_prominence : float, optional
        Smallest prominence of the impact peak as a fraction of ``max(f)``
        [-], default 0.02 (about 0.05 body weights for an active peak of
        2.5 BW: above force-plate noise after low-pass filtering, below the
        0.1--0.5 BW dip of a heel strike).
    max_time : float or None, optional
        Latest time of the impact peak after touchdown [s], default 0.1 s
        (measured impact peaks occur 20--50 ms after touchdown); ``None``
        for no limit.

    Returns
    -------
    Peak or None
        ``Peak(time [s], value [N], index)`` of the impact peak (its time is
        a sample instant, not interpolated), or ``None``.

    Raises
    ------
    ValueError
        For an unknown ``rule``, a bad threshold, or a curve that is not a
        GRF (no positive force, or mostly negative: sign flipped).
    """
    if rule not in IMPACT_RULES:
        raise ValueError(f"rule must be one of {IMPACT_RULES}, got {rule!r}")
    t, f = _grf(t, f)
    min_prominence = _nonnegative("min_prominence", min_prominence)
    if max_time is not None:
        max_time = _positive("max_time", max_time)
    # The compiled kernel shared with runimpact.sweep's measures: the maxima
    # and prominences of scipy.signal.find_peaks (tests/test_measures.py).
    i = int(_kernels.impact_index(t, f, t.size, rule == "simulated", float(min_prominence),
                                  math.inf if max_time is None else float(max_time)))
    return None if i < 0 else Peak(float(t[i]), float(f[i]), i)


def active_peak(t, f, *, impact: Peak | None | bool = True, **impact_kwargs) -> Peak:
    """Active peak of a stance curve: the maximum after the impact peak.

    With an impact peak (found by :func:`impact_peak`), the active peak is the
    highest local maximum after it whose prominence passes the same threshold
    (``min_prominence`` of :func:`impact_peak`); without an impact peak, it is
    the global maximum of ``f``.  With the default rule of
    :func:`impact_peak` (impact peak before the global maximum) both are the
    global maximum of stance.

    Parameters
    ----------
    t : array_like, shape (n,)
        Time, t [s], strictly increasing.
    f : array_like, shape (n,)
        Vertical ground reaction force, f [N].
    impact : Peak, None or bool, optional
        The impact peak if already known, ``None`` for "no impact peak", or
        ``True`` (default) to detect it with ``impact_peak(t, f,
        **impact_kwargs)``.
    **impact_kwargs
        Passed to :func:`impact_peak`.

    Returns
    -------
    Peak
        ``Peak(time [s], value [N], index)``.
    """
    t, f = _grf(t, f)
    if impact is True:
        impact = impact_peak(t, f, **impact_kwargs)
    elif impact is False:
        impact = None
    if impact is None:
        i = int(np.argmax(f))
        return Peak(float(t[i]), float(f[i]), i)
    i0 = int(impact.index)
    if not 0 <= i0 < f.size:
        raise ValueError(f"impact.index must lie inside the curve (0 <= index < {f.size}), "
                         f"got {i0}")
    # the highest prominent maximum after the impact peak (same threshold),
    # by the compiled kernel shared with runimpact.sweep's measures
    frac = float(impact_kwargs.get("min_prominence", IMPACT_MIN_PROMINENCE))
    i = int(_kernels.active_index(f, f.size, i0, frac))
    return Peak(float(t[i]), float(f[i]), i)


class Transient(NamedTuple):
    """An impact transient: a peak or a shoulder of the rising force.

    Attributes
    ----------
    time : float
        Time, t [s].
    value : float
        Force at that time, F [N].
    index : int
        Sample index.
    kind : str
        ``"peak"`` (a local maximum, :func:`impact_peak`) or ``"shoulder"``
        (a local minimum of the loading rate dF/dt).
    """

    time: float
    value: float
    index: int
    kind: str


def impact_transient(
    t,
    f,
    *,
    rule: str = "measured",
    min_force: float = 0.0,
    min_prominence: float = IMPACT_MIN_PROMINENCE,
    max_time: float | None = IMPACT_MAX_TIME,
    max_slope_fraction: float = 0.25,
) -> Transient | None:
    """Impact transient of a stance curve: the impact peak, else a shoulder.

    Many measured rearfoot-strike curves show the impact as a *shoulder*
    -- the force keeps rising, but the rise almost stops -- rather than as a
    local maximum.  This function returns

    1. the impact peak of :func:`impact_peak` by its measured rule
       (``kind="peak"``) if there is one, else
    2. the first local minimum of the loading rate ``dF/dt``
       (:func:`numpy.gradient`) after its maximum, within ``max_time`` of
       touchdown and before the active peak, where ``dF/dt`` has fallen to
       at most ``max_slope_fraction`` of that maximum (``kind="shoulder"``),
       else
    3. with ``rule="simulated"``, an impact peak higher than the rest of the
       record (the second half of :func:`impact_peak`'s simulated rule,
       ``kind="peak"``), else
    4. ``None`` (a smooth rise whose slope decreases monotonically, such as
       a half sine or a spring--mass force).

    With ``min_force > 0`` the search starts at the first sample where the
    force reaches ``min_force`` (still within ``max_time`` of ``t[0]``), so
    that the first instants of a contact law whose loading rate is
    unbounded at touchdown (a damping term ``x^d v^e`` with ``d < 1``) do
    not count as a shoulder.

    Parameters
    ----------
    t : array_like, shape (n,)
        Time, t [s], strictly increasing; ``t[0]`` touchdown.
    f : array_like, shape (n,)
        Vertical ground reaction force, f [N].
    rule : {"measured", "simulated"}, optional
        Rule of the impact peak (:func:`impact_peak`), default ``"measured"``.
    min_force : float, optional
        Force from which the transient is searched, F_min [N], default 0.
    min_prominence : float, optional
        Passed to :func:`impact_peak` [-].
    max_time : float or None, optional
        Latest time of the transient after touchdown [s], default 0.1 s.
    max_slope_fraction : float, optional
        Largest loading rate at a shoulder as a fraction of the maximum
        loading rate before it [-], default 0.25.

    Returns
    -------
    Transient or None
        ``Transient(time [s], value [N], index, kind)``; ``index`` counts
        from ``t[0]``.
    """
    return _transient(t, f, rule=rule, shoulders=True, min_force=min_force,
                      min_prominence=min_prominence, max_time=max_time,
                      max_slope_fraction=max_slope_fraction)


def _transient(t, f, *, rule, shoulders, min_force, min_prominence, max_time,
               max_slope_fraction) -> Transient | None:
    """Impact peak (or, with ``shoulders``, shoulder) searched from ``min_force`` on."""
    if rule not in IMPACT_RULES:
        raise ValueError(f"rule must be one of {IMPACT_RULES}, got {rule!r}")
    t, f = _grf(t, f)
    max_slope_fraction = _nonnegative("max_slope_fraction", max_slope_fraction)
    min_force = _nonnegative("min_force", min_force)
    if max_time is not None:
        max_time = _positive("max_time", max_time)
    if min_force > 0.0:
        above = np.flatnonzero(f >= min_force)
        if above.size == 0 or above[0] >= t.size - 3:
            return None
        i0 = int(above[0])
        if i0 > 0:
            rest = None if max_time is None else max_time - float(t[i0] - t[0])
            if rest is not None and rest <= 0.0:
                return None
            tr = _transient(t[i0:], f[i0:], rule=rule, shoulders=shoulders, min_force=0.0,
                            min_prominence=min_prominence, max_time=rest,
                            max_slope_fraction=max_slope_fraction)
            return None if tr is None else Transient(tr.time, tr.value, tr.index + i0, tr.kind)
    p = impact_peak(t, f, min_prominence=min_prominence, max_time=max_time)
    if p is not None:
        return Transient(p.time, p.value, p.index, "peak")
    if shoulders:
        sh = _shoulder(t, f, max_time, max_slope_fraction)
        if sh is not None:
            return sh
    if rule == "simulated":
        p = impact_peak(t, f, rule="simulated", min_prominence=min_prominence, max_time=max_time)
        if p is not None:
            return Transient(p.time, p.value, p.index, "peak")
    return None


def _shoulder(t, f, max_time, max_slope_fraction) -> Transient | None:
    i_act = int(np.argmax(f))
    dfdt = np.gradient(f, t)
    last = i_act if max_time is None else min(i_act, int(np.searchsorted(t, t[0] + max_time, "right")))
    if last < 3:
        return None
    i_lr = int(np.argmax(dfdt[:last]))
    if dfdt[i_lr] <= 0:
        return None
    for i in range(max(i_lr, 1), last - 1):
        if dfdt[i] <= dfdt[i - 1] and dfdt[i] < dfdt[i + 1]:
            if dfdt[i] <= max_slope_fraction * dfdt[i_lr]:
                return Transient(float(t[i]), float(f[i]), i, "shoulder")
    return None


# ---------------------------------------------------------------------------
# loading rates
# ---------------------------------------------------------------------------


def _rise_peak(t, f) -> tuple[Peak, str]:
    p = impact_peak(t, f)
    if p is not None:
        return p, "impact"
    return active_peak(t, f, impact=None), "active"


def loading_rate_max(t, f, *, until: float | None = None) -> float:
    """Maximum instantaneous loading rate, max dF/dt before the impact peak.

    ``dF/dt`` is computed with :func:`numpy.gradient` (second-order central
    differences, one-sided at the ends; non-uniform ``t`` allowed) and its
    maximum taken over the samples with ``t <= until``.

    Parameters
    ----------
    t : array_like, shape (n,)
        Time, t [s], strictly increasing; ``t[0]`` is touchdown.
    f : array_like, shape (n,)
        Vertical ground reaction force, f [N].
    until : float or None, optional
        End of the search window, t [s].  Default: the time of the impact
        peak (:func:`impact_peak`); when the curve has no impact peak, the
        time of the active peak (the whole rise of the force).

    Returns
    -------
    float
        Maximum loading rate [N/s].
    """
    t, f = _grf(t, f)
    if until is None:
        until = _rise_peak(t, f)[0].time
    else:
        until = _finite("until", until)
    last = int(np.searchsorted(t, until, side="right")) - 1     # t[:last + 1] <= until
    if last < 0:
        raise ValueError(f"until must not precede t[0] ({until} < {t[0]})")
    # numpy.gradient's formula, in the compiled kernel shared with runimpact.sweep
    rate = float(_kernels.max_gradient(t, f, t.size, last))
    if not math.isfinite(rate):
        raise ValueError(f"f: the loading rate overflows (|f| up to {float(np.max(np.abs(f))):.4g} N); "
                         f"is f in newtons?")
    return rate


def loading_rate_mean(t, f, t0: float, t1: float) -> float:
    """Mean loading rate over a window, (F(t1) - F(t0)) / (t1 - t0).

    This is the time average of dF/dt over ``[t0, t1]``; the force at the
    window ends is interpolated linearly.

    Parameters
    ----------
    t : array_like, shape (n,)
        Time, t [s], strictly increasing.
    f : array_like, shape (n,)
        Vertical ground reaction force, f [N].
    t0, t1 : float
        Start and end of the window, t [s], with ``t[0] <= t0 < t1 <= t[-1]``.

    Returns
    -------
    float
        Mean loading rate [N/s].
    """
    t, f = _grf(t, f)
    t0 = _finite("t0", t0)
    t1 = _finite("t1", t1)
    if not t1 > t0:
        raise ValueError(f"t1 must be later than t0 ({t1} <= {t0})")
    if t0 < t[0] or t1 > t[-1]:
        raise ValueError(f"t0, t1 must lie within t ([{t[0]}, {t[-1]}])")
    f0, f1 = np.interp([t0, t1], t, f)
    return float((f1 - f0) / (t1 - t0))


def loading_rate_20_80(t, f, *, peak: Peak | None = None) -> float:
    """Average loading rate from 20 % to 80 % of the rise to the impact peak.

    With ``F_td = f[0]`` the force at touchdown and ``F_p`` the peak,
    the levels ``F_20 = F_td + 0.2 (F_p - F_td)`` and
    ``F_80 = F_td + 0.8 (F_p - F_td)`` are located (first upward crossing
    before the peak, linear interpolation between samples) and

    .. math:: LR_{20-80} = (F_{80} - F_{20}) / (t_{80} - t_{20}).

    This is the "vertical average loading rate" between 20 % and 80 % of the
    impact peak (e.g. Milner et al. 2006).  When the curve has no impact peak
    (forefoot/midfoot strike, half sine) the **active peak** is used, i.e.
    the rate is the 20--80 % slope of the whole rise of the force; this value
    is not comparable with a rearfoot striker's impact loading rate and
    :func:`stance_metrics` reports which peak was used.

    Parameters
    ----------
    t : array_like, shape (n,)
        Time, t [s], strictly increasing; ``t[0]`` is touchdown.
    f : array_like, shape (n,)
        Vertical ground reaction force, f [N].
    peak : Peak or None, optional
        The peak to rise to.  Default: :func:`impact_peak`, or
        :func:`active_peak` when there is no impact peak.

    Returns
    -------
    float
        Average loading rate [N/s].
    """
    t, f = _grf(t, f)
    if peak is None:
        peak = _rise_peak(t, f)[0]
    elif not isinstance(peak, Peak):
        raise ValueError(f"peak must be a Peak (e.g. from impact_peak) or None, got "
                         f"{type(peak).__name__} {peak!r}")
    i_p = int(peak.index)
    if i_p == 0:
        raise ValueError("peak lies at touchdown (index 0): the force has no rise to a peak")
    if not 0 < i_p < t.size:
        raise ValueError(f"peak index must lie inside the curve (0 < index < {t.size}), got {i_p}")
    f_td = float(f[0])
    rise = float(f[i_p]) - f_td
    if rise <= 0.0:
        raise ValueError(f"peak ({float(f[i_p]):.4g} N) must be higher than the force at "
                         f"touchdown f[0] = {f_td:.4g} N")
    lo, hi = f_td + 0.2 * rise, f_td + 0.8 * rise
    t20 = _crossing_up(t, f, lo, i_p)
    t80 = _crossing_up(t, f, hi, i_p)
    return float((hi - lo) / (t80 - t20))


# ---------------------------------------------------------------------------
# the impact of one curve
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class ImpactMetrics:
    """The impact of one GRF curve: its impact peak and the loading rates up to it.

    Returned by :func:`impact_metrics`.  When the curve has no impact peak
    (or shoulder), ``kind`` is ``None``, ``index`` is -1 and every number
    but ``body_weight`` is NaN: the record says so explicitly, and sweeps
    can use NaN-aware reductions over many runs.

    Attributes
    ----------
    kind : str or None
        ``"peak"`` (a local maximum, :func:`impact_peak`), ``"shoulder"``
        (:func:`impact_transient`) or ``None`` (no impact).
    peak : float
        Impact peak force, F_i [N].
    time : float
        Its time after touchdown, t_i - t[0] [s] (a sample instant).
    index : int
        Its sample index.
    loading_rate_20_80 : float
        Mean slope from 20 % to 80 % of the rise to the peak
        (:func:`loading_rate_20_80`) [N/s].
    loading_rate_max : float
        Largest instantaneous dF/dt up to the peak (:func:`loading_rate_max`;
        grid-dependent when dF/dt is unbounded at touchdown) [N/s].
    loading_rate_mean : float
        Mean rate from touchdown to the peak, (F_i - f[0]) / (t_i - t[0]) [N/s].
    body_weight : float
        Body weight, BW = m g [N], for the ``*_bw`` properties.
    """

    kind: str | None
    peak: float
    time: float
    index: int
    loading_rate_20_80: float
    loading_rate_max: float
    loading_rate_mean: float
    body_weight: float

    @property
    def found(self) -> bool:
        """Whether the curve has an impact peak (or shoulder)."""
        return self.kind is not None

    @property
    def peak_bw(self) -> float:
        """Impact peak in body weights, F_i / BW [-]."""
        return self.peak / self.body_weight

    @property
    def loading_rate_20_80_bw(self) -> float:
        """20--80 % loading rate in body weights per second [1/s] (BW/s)."""
        return self.loading_rate_20_80 / self.body_weight

    @property
    def loading_rate_max_bw(self) -> float:
        """Maximum loading rate in body weights per second [1/s] (BW/s)."""
        return self.loading_rate_max / self.body_weight

    @property
    def loading_rate_mean_bw(self) -> float:
        """Mean loading rate from touchdown in body weights per second [1/s] (BW/s)."""
        return self.loading_rate_mean / self.body_weight

    def as_dict(self) -> dict:
        """The fields as a plain dict."""
        return asdict(self)


def impact_metrics(
    t,
    f,
    body_weight: float,
    *,
    rule: str = "measured",
    shoulders: bool = False,
    min_force: float = 0.0,
    min_prominence: float = IMPACT_MIN_PROMINENCE,
    max_time: float | None = IMPACT_MAX_TIME,
) -> ImpactMetrics:
    """Impact peak, its time and the loading rates of one GRF curve.

    The impact is :func:`impact_peak` by ``rule`` or, with ``shoulders``,
    :func:`impact_transient` (a peak, else a shoulder of the rise, else,
    for ``rule="simulated"``, a peak above the rest of the record); with
    ``min_force`` the search starts where the force first reaches it.  The
    loading rates are measured from touchdown, ``t[0]``, to that point.

    Parameters
    ----------
    t : array_like, shape (n,)
        Time, t [s], strictly increasing; ``t[0]`` is touchdown.
    f : array_like, shape (n,)
        Vertical ground reaction force, f [N].
    body_weight : float
        Body weight, BW = m g [N] (> 0).
    rule : {"measured", "simulated"}, optional
        Rule of the impact peak (:func:`impact_peak`), default
        ``"measured"``; model curves use ``"simulated"``.
    shoulders : bool, optional
        Whether a shoulder of the rise counts as the impact
        (:func:`impact_transient`), default false.
    min_force : float, optional
        Force from which the impact is searched, F_min [N], default 0.
    min_prominence : float, optional
        Passed to :func:`impact_peak` [-].
    max_time : float or None, optional
        Latest time of the impact after touchdown [s], default 0.1 s.

    Returns
    -------
    ImpactMetrics
        ``kind=None`` and NaN numbers when the curve has no impact.
    """
    t, f = _grf(t, f)
    bw = _positive("body_weight", body_weight)
    tr = _transient(t, f, rule=rule, shoulders=bool(shoulders), min_force=min_force,
                    min_prominence=min_prominence, max_time=max_time, max_slope_fraction=0.25)
    if tr is None or tr.index == 0:
        nan = math.nan
        return ImpactMetrics(None, nan, nan, -1, nan, nan, nan, bw)
    i = int(tr.index)
    peak = Peak(float(t[i]), float(f[i]), i)
    t_rise = float(t[i] - t[0])
    return ImpactMetrics(
        kind=tr.kind, peak=peak.value, time=t_rise, index=i,
        loading_rate_20_80=loading_rate_20_80(t, f, peak=peak),
        loading_rate_max=loading_rate_max(t, f, until=peak.time),
        loading_rate_mean=(peak.value - float(f[0])) / t_rise,
        body_weight=bw)


# ---------------------------------------------------------------------------
# impulse and stance phases
# ---------------------------------------------------------------------------


def impulse(t, f) -> float:
    """Impulse of the force, the trapezoidal integral of f dt.

    .. math:: J = \\int f \\, dt

    Parameters
    ----------
    t : array_like, shape (n,)
        Time, t [s], strictly increasing.
    f : array_like, shape (n,)
        Force, f [N].

    Returns
    -------
    float
        Impulse, J [N s].
    """
    t, f = _curve(t, f)
    with np.errstate(over="ignore", invalid="ignore"):
        J = float(integrate.trapezoid(f, t))
    if not math.isfinite(J):
        raise ValueError(f"f: the impulse overflows (|f| up to {float(np.max(np.abs(f))):.4g} N); "
                         f"is f in newtons?")
    return J


def stance_phases(t, f, threshold: float = 20.0) -> list[tuple[int, int]]:
    """Contiguous segments where the force exceeds a threshold.

    Parameters
    ----------
    t : array_like, shape (n,)
        Time, t [s], strictly increasing.
    f : array_like, shape (n,)
        Vertical ground reaction force, f [N].
    threshold : float, optional
        Force threshold, F_thr [N], default 20 N; a sample is in stance when
        ``f > threshold``.

    Returns
    -------
    list of (int, int)
        ``(i_start, i_end)`` index pairs, as slices: ``f[i_start:i_end]``
        are the samples of the segment (``i_end`` is one past the last).
        Segments touching the ends of the record are included; use
        :func:`stance_phase_times` for interpolated crossing times.
    """
    t, f = _curve(t, f)
    threshold = _finite("threshold", threshold)
    above = np.concatenate([[False], f > threshold, [False]])
    edges = np.diff(above.astype(np.int8))
    starts = np.nonzero(edges == 1)[0]
    ends = np.nonzero(edges == -1)[0]
    return [(int(a), int(b)) for a, b in zip(starts, ends)]


def _interp_crossing(t, f, i_below: int, i_above: int, level: float) -> float:
    fa, fb = f[i_below], f[i_above]
    if fb == fa:
        return float(t[i_above])
    return float(t[i_below] + (level - fa) * (t[i_above] - t[i_below]) / (fb - fa))


def stance_phase_times(t, f, threshold: float = 20.0) -> list[tuple[float, float]]:
    """Touchdown and take-off times of the segments of :func:`stance_phases`.

    The crossing of the threshold is located by linear interpolation between
    the last sample below (or at) and the first sample above it.  A segment
    touching an end of the record starts at ``t[0]`` or ends at ``t[-1]``.

    Parameters
    ----------
    t : array_like, shape (n,)
        Time, t [s], strictly increasing.
    f : array_like, shape (n,)
        Vertical ground reaction force, f [N].
    threshold : float, optional
        Force threshold, F_thr [N], default 20 N.

    Returns
    -------
    list of (float, float)
        ``(t_on, t_off)`` [s] of each segment.
    """
    t, f = _curve(t, f)
    threshold = _finite("threshold", threshold)
    out = []
    n = t.size
    for a, b in stance_phases(t, f, threshold):
        t_on = float(t[0]) if a == 0 else _interp_crossing(t, f, a - 1, a, threshold)
        t_off = float(t[-1]) if b == n else _interp_crossing(t, f, b, b - 1, threshold)
        out.append((t_on, t_off))
    return out


def stance_time(t, f, threshold: float = 20.0) -> float:
    """Contact (stance) time: duration of the longest segment above threshold.

    .. math:: t_c = t_{off} - t_{on}

    with the crossing times interpolated linearly (:func:`stance_phase_times`).

    Parameters
    ----------
    t : array_like, shape (n,)
        Time, t [s], strictly increasing.
    f : array_like, shape (n,)
        Vertical ground reaction force, f [N].
    threshold : float, optional
        Force threshold, F_thr [N], default 20 N (a common choice for force
        plates; :func:`runimpact.data.stances` uses 50 N on the noisier
        treadmill signal).

    Returns
    -------
    float
        Contact time, t_c [s]; 0.0 if the force never exceeds the threshold.
    """
    t, f = _curve(t, f)
    threshold = _finite("threshold", threshold)
    # stance_phase_times' longest segment, by the kernel shared with runimpact.sweep
    return float(_kernels.longest_above(t, f, t.size, threshold, True))


def effective_contact_time(t, f, mass: float, *, g: float = G) -> float:
    """Time during which the vertical force exceeds body weight, t_ce [s].

    From the first upward to the last downward crossing of ``m g`` (linear
    interpolation).  For a linear vertical spring--mass the force exceeds
    body weight during exactly half an oscillation period, so
    ``T = 2 t_ce`` is the period used by :func:`vertical_stiffness_cavagna`
    (Cavagna et al. 1988, "effective contact time").

    Parameters
    ----------
    t : array_like, shape (n,)
        Time, t [s], strictly increasing.
    f : array_like, shape (n,)
        Vertical ground reaction force, f [N].
    mass : float
        Body mass, m [kg].
    g : float, optional
        Gravitational acceleration, g [m/s^2].

    Returns
    -------
    float
        Effective contact time, t_ce [s]; 0.0 if ``f`` never exceeds ``m g``.
    """
    t, f = _grf(t, f)
    mass = _positive("mass", mass)
    g = _positive("g", g)
    _one_stance(t, f)
    times = stance_phase_times(t, f, mass * g)
    if not times:
        return 0.0
    return float(times[-1][1] - times[0][0])


# ---------------------------------------------------------------------------
# kinematic measures
# ---------------------------------------------------------------------------


def max_deceleration(t, a) -> Peak:
    """Peak deceleration of a body landing: the largest upward acceleration.

    A body moving down is decelerated by an upward acceleration.  With ``a``
    positive downward (the library convention, as
    ``SimulationResult.acceleration(body)`` returns it) the
    peak deceleration is ``max(-a)``, reported as a positive number.

    Parameters
    ----------
    t : array_like, shape (n,)
        Time, t [s], strictly increasing.
    a : array_like, shape (n,)
        Vertical acceleration of the body, a [m/s^2], positive downward.

    Returns
    -------
    Peak
        ``Peak(time [s], value [m/s^2], index)``; the value is positive for a
        deceleration.  Use :func:`in_g` to express it in g.
    """
    t, a = _curve(t, a, "a")
    d = -a
    i = int(np.argmax(d))
    return Peak(float(t[i]), float(d[i]), i)


def in_g(a, *, g: float = G):
    """Acceleration in multiples of g: ``a / g`` [-].

    Parameters
    ----------
    a : float or array_like
        Acceleration, a [m/s^2].
    g : float, optional
        Gravitational acceleration, g [m/s^2], default :data:`G`.

    Returns
    -------
    float or numpy.ndarray
        Acceleration [g].
    """
    g = _positive("g", g)
    try:
        a_arr = np.asarray(a, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"a must be a number or an array of numbers [m/s^2], got {a!r}") from None
    if not np.all(np.isfinite(a_arr)):
        raise ValueError("a contains NaN or infinite values")
    out = a_arr / g
    return float(out) if out.ndim == 0 else out


def max_displacement(x, *, reference: float = 0.0) -> float:
    """Largest excursion of a displacement from a reference, max |x - x_ref|.

    Parameters
    ----------
    x : array_like, shape (n,)
        Displacement, x [m] (either sign convention).
    reference : float, optional
        Reference position, x_ref [m], default 0 (the models' touchdown
        position).

    Returns
    -------
    float
        Maximum displacement [m], non-negative.
    """
    x = _array("x", x)
    reference = _finite("reference", reference)
    return float(np.max(np.abs(x - reference)))


def vibration_amplitude(
    t,
    x,
    *,
    after: float | None = None,
    before: float | None = None,
    degree: int = 2,
    cutoff: float | None = None,
) -> float:
    """Amplitude of a soft-tissue oscillation superposed on a slow motion.

    The slow part of ``x`` is removed and the amplitude is half the
    peak-to-peak range of the remainder over ``after <= t <= before``:

    .. math:: A = \\tfrac12 \\left(\\max r - \\min r\\right),
              \\quad r = x - x_{slow}.

    ``x_slow`` is a least-squares polynomial of degree ``degree`` in ``t``
    fitted on the window (default, quadratic: the stance motion of the
    skeleton over a few tens of milliseconds), or, with ``cutoff`` given, the
    output of a zero-lag 2nd-order Butterworth low-pass filter at ``cutoff``
    applied to the whole record (so ``r`` is the high-pass part).  For a
    sinusoid of amplitude A riding on a quadratic trend, the polynomial
    result is A plus the part of the sinusoid the trend absorbs: about
    +10 % with 8 periods in the window, +4 % with 20, +2 % with 40.  The
    filter has start and end transients lasting about ``1/cutoff``: exclude
    them with ``after`` and ``before``.  For a decaying oscillation the
    amplitude is about that of the first swing.

    Parameters
    ----------
    t : array_like, shape (n,)
        Time, t [s], strictly increasing (uniform when ``cutoff`` is given).
    x : array_like, shape (n,)
        Displacement, x [m] (e.g. wobbling mass relative to the bone).
    after : float or None, optional
        Start of the analysis window, t [s]; default ``t[0]``.
    before : float or None, optional
        End of the analysis window, t [s]; default ``t[-1]``.
    degree : int, optional
        Degree of the trend polynomial, default 2.
    cutoff : float or None, optional
        High-pass cutoff frequency [Hz] instead of the polynomial trend.

    Returns
    -------
    float
        Vibration amplitude, A [m].
    """
    t, x = _curve(t, x, "x")
    after = float(t[0]) if after is None else _finite("after", after)
    before = float(t[-1]) if before is None else _finite("before", before)
    mask = (t >= after) & (t <= before)
    if int(np.count_nonzero(mask)) < max(int(degree) + 2, 3):
        raise ValueError("after, before leave too few samples in the window")
    if cutoff is None:
        if int(degree) != degree or degree < 0:
            raise ValueError(f"degree must be a non-negative integer, got {degree!r}")
        tw, xw = t[mask], x[mask]
        coef = np.polynomial.polynomial.polyfit(tw - tw[0], xw, int(degree))
        r = xw - np.polynomial.polynomial.polyval(tw - tw[0], coef)
    else:
        cutoff = _positive("cutoff", cutoff)
        dt = np.diff(t)
        if not np.allclose(dt, dt.mean(), rtol=1e-6, atol=0.0):
            raise ValueError("t must be uniformly sampled when cutoff is given")
        fs = 1.0 / dt.mean()
        if cutoff >= fs / 2:
            raise ValueError(f"cutoff must be below the Nyquist frequency {fs / 2} Hz")
        sos = signal.butter(2, cutoff, btype="highpass", fs=fs, output="sos")
        r = signal.sosfiltfilt(sos, x)[mask]
    return float(0.5 * (np.max(r) - np.min(r)))


# ---------------------------------------------------------------------------
# stiffness
# ---------------------------------------------------------------------------


def com_displacement(
    t, f, mass: float, *, v0: float | None = None, flight_time: float | None = None, g: float = G
) -> COMTrajectory:
    """Vertical centre-of-mass motion by double integration of the force.

    With ``y``, ``v`` and ``a`` positive downward (the library convention)
    and the force ``f`` positive upward,

    .. math:: a = g - f/m, \\quad v(t) = v_0 + \\int_{t_0}^{t} a\\,dt,
              \\quad y(t) = \\int_{t_0}^{t} v\\,dt

    (cumulative trapezoid rule; Cavagna 1975; McMahon & Cheng 1990).  When
    the touchdown velocity ``v0`` is not given it is chosen so that the
    centre of mass is back at its touchdown height at take-off,
    ``y(t[-1]) = 0``:

    .. math:: v_0 = -\\frac{1}{T} \\int_{t_0}^{t_0+T}\\!\\int_{t_0}^{t} a\\,dt'\\,dt .

    That holds exactly for a stance symmetric in time (spring--mass running)
    and approximately for a measured stance.  For a periodic half-sine stance
    it gives ``v0 = g t_f / 2`` (the downward velocity after a flight of
    duration t_f).

    When the flight time t_f that follows the stance is given (and ``v0`` is
    not), ``v0`` is instead chosen so that the centre of mass is back at its
    touchdown height after the whole step, stance plus a ballistic flight,
    which holds for steady running without assuming a symmetric stance:

    .. math:: v_0 = -\\frac{Y + \\Delta v\\, t_f + g t_f^2 / 2}{t_c + t_f},
              \\quad Y = \\int_{t_0}^{t_0+t_c}\\!\\int_{t_0}^{t} a\\,dt'\\,dt,
              \\quad \\Delta v = \\int_{t_0}^{t_0+t_c} a\\,dt .

    On measured treadmill running the two estimates differ by about
    0.07--0.09 m/s (RBDS trials), which changes dy, and so k_vert, by 10--15 %:
    a measured stance is not symmetric in time.

    Parameters
    ----------
    t : array_like, shape (n,)
        Time, t [s], strictly increasing; ``t[0]`` is touchdown.
    f : array_like, shape (n,)
        Vertical ground reaction force, f [N].
    mass : float
        Body mass, m [kg].
    v0 : float or None, optional
        Vertical velocity at touchdown, v0 [m/s], positive downward
        (positive when landing).  Default: from ``y(t[-1]) = 0``, or from the step
        condition when ``flight_time`` is given.
    flight_time : float or None, optional
        Flight time after this stance, t_f [s], for the step condition.
    g : float, optional
        Gravitational acceleration, g [m/s^2].

    Returns
    -------
    COMTrajectory
        ``(y [m], v [m/s], v0 [m/s])``, y from the touchdown position,
        all positive downward.
    """
    t, f = _grf(t, f)
    mass = _positive("mass", mass)
    g = _positive("g", g)
    a = g - f / mass
    dv = integrate.cumulative_trapezoid(a, t, initial=0.0)
    dy = integrate.cumulative_trapezoid(dv, t, initial=0.0)
    tau = t - t[0]
    if v0 is None and flight_time is not None:
        tf = _nonnegative("flight_time", flight_time)
        v0 = float(-(dy[-1] + dv[-1] * tf + 0.5 * g * tf**2) / (tau[-1] + tf))
    elif v0 is None:
        v0 = float(-dy[-1] / tau[-1])
    else:
        v0 = _finite("v0", v0)
    return COMTrajectory(y=v0 * tau + dy, v=v0 + dv, v0=v0)


def _com_drop(t, f, mass, *, v0, flight_time, g) -> tuple[COMTrajectory, float, str]:
    """:func:`com_displacement`, its largest downward displacement dy [m] (> 0, else raise)
    and how v0 was found (``"given"``, ``"step"`` or ``"symmetric"``)."""
    traj = com_displacement(t, f, mass, v0=v0, flight_time=flight_time, g=g)
    dy = float(np.max(traj.y))
    how = "given" if v0 is not None else ("step" if flight_time is not None else "symmetric")
    if dy <= 0.0:
        raise ValueError(
            f"f gives no downward centre-of-mass displacement (largest dy = {dy:.3g} m) with "
            f"v0 = {traj.v0:.3g} m/s ({how}): no McMahon stiffness; check v0, flight_time "
            f"and mass")
    return traj, dy, how


def vertical_stiffness_mcmahon(
    t, f, mass: float, *, v0: float | None = None, flight_time: float | None = None, g: float = G
) -> float:
    """Vertical stiffness from the force, k_vert = F_max / dy (McMahon & Cheng 1990).

    .. math:: k_{vert} = F_{max} / \\Delta y, \\quad
              \\Delta y = -\\min_t y(t)

    with ``y`` the centre-of-mass height relative to touchdown from double
    integration of ``a = (F - m g)/m`` (:func:`com_displacement`, which also
    explains how ``v0`` is estimated when not given).  Exact for a linear
    vertical spring--mass and for the symmetric planar spring--mass ("SLIP")
    when v0 is exact; for measured curves it is the effective stiffness of
    the equivalent spring (Blum et al. 2009 discuss its limits).

    Parameters
    ----------
    t : array_like, shape (n,)
        Time, t [s], strictly increasing; ``t[0]`` touchdown, ``t[-1]``
        take-off.
    f : array_like, shape (n,)
        Vertical ground reaction force, f [N].
    mass : float
        Body mass, m [kg].
    v0 : float or None, optional
        Vertical touchdown velocity, v0 [m/s], positive downward
        (positive when landing).
    flight_time : float or None, optional
        Flight time after the stance, t_f [s], to estimate v0 from the step
        condition (see :func:`com_displacement`).
    g : float, optional
        Gravitational acceleration, g [m/s^2].

    Returns
    -------
    float
        Vertical stiffness, k_vert [N/m].
    """
    t, f = _grf(t, f)
    _one_stance(t, f)
    _, dy, _ = _com_drop(t, f, mass, v0=v0, flight_time=flight_time, g=g)
    return float(np.max(f)) / dy


def leg_compression(dy: float, speed: float, contact_time: float, leg_length: float) -> float:
    """Leg compression of the spring--mass model (McMahon & Cheng 1990).

    .. math:: \\Delta L = \\Delta y + L_0 (1 - \\cos\\theta), \\quad
              \\theta = \\arcsin\\frac{v\\, t_c}{2 L_0}

    where θ is half the angle swept by the leg during contact.  Equivalent
    to ``L0 - sqrt(L0^2 - (v tc / 2)^2) + dy`` (Morin et al. 2005).

    Parameters
    ----------
    dy : float
        Downward displacement of the centre of mass, dy [m].
    speed : float
        Forward running speed, v [m/s].
    contact_time : float
        Contact time, t_c [s].
    leg_length : float
        Leg length at touchdown (standing trochanter height), L0 [m].

    Returns
    -------
    float
        Leg compression, dL [m].
    """
    dy = _positive("dy", dy)
    speed = _nonnegative("speed", speed)
    contact_time = _contact_time(contact_time)
    leg_length = _positive("leg_length", leg_length)
    s = speed * contact_time / (2.0 * leg_length)
    if s >= 1.0:
        raise ValueError(
            f"speed * contact_time / (2 leg_length) must be below 1, got {s:.3g} (check units)"
        )
    theta = math.asin(s)
    return dy + leg_length * (1.0 - math.cos(theta))


def leg_stiffness_mcmahon(
    t,
    f,
    mass: float,
    speed: float,
    leg_length: float,
    *,
    v0: float | None = None,
    flight_time: float | None = None,
    contact_time: float | None = None,
    g: float = G,
) -> float:
    """Leg stiffness from the force, k_leg = F_max / dL (McMahon & Cheng 1990).

    .. math:: k_{leg} = F_{max} / \\Delta L, \\quad
              \\Delta L = \\Delta y + L_0 (1 - \\cos\\theta), \\quad
              \\theta = \\arcsin\\frac{v\\, t_c}{2 L_0}

    with dy from :func:`vertical_stiffness_mcmahon`'s double integration.
    Exact for a symmetric planar spring--mass stance when ``v`` is the mean
    forward speed over contact (then ``v tc = 2 L0 sin θ``, the maximum
    compression is at mid-stance with the leg vertical, and F_max is the leg
    force there).

    Parameters
    ----------
    t : array_like, shape (n,)
        Time, t [s], strictly increasing; ``t[0]`` touchdown, ``t[-1]``
        take-off.
    f : array_like, shape (n,)
        Vertical ground reaction force, f [N].
    mass : float
        Body mass, m [kg].
    speed : float
        Forward running speed, v [m/s].
    leg_length : float
        Leg length, L0 [m] (e.g. greater-trochanter height standing).
    v0, flight_time, g : float or None, optional
        As in :func:`vertical_stiffness_mcmahon`.
    contact_time : float or None, optional
        Contact time, t_c [s]; default ``t[-1] - t[0]``.

    Returns
    -------
    float
        Leg stiffness, k_leg [N/m].
    """
    t, f = _grf(t, f)
    _one_stance(t, f)
    _, dy, _ = _com_drop(t, f, mass, v0=v0, flight_time=flight_time, g=g)
    tc = float(t[-1] - t[0]) if contact_time is None else _positive("contact_time", contact_time)
    dL = leg_compression(dy, speed, tc, leg_length)
    return float(np.max(f)) / dL


def vertical_stiffness_cavagna(mass: float, period: float) -> float:
    """Vertical stiffness from the period of the bouncing oscillation.

    .. math:: k_{vert} = m \\left(\\frac{2\\pi}{T}\\right)^2

    (Cavagna et al. 1988).  Convention for running: Cavagna et al. take the
    half period as the **effective contact time** t_ce, the time during which
    the vertical force exceeds body weight (the lower half of the
    oscillation of the centre of mass about its equilibrium), so
    ``T = 2 t_ce`` (:func:`effective_contact_time`).  For a linear vertical
    spring--mass this is exact.  Taking ``T = 2 t_c`` with the whole contact
    time (the half-sine picture, in which the force would rise from zero
    exactly at the start of the half oscillation) overestimates the period
    and so underestimates k, by (t_ce / t_c)^2.

    Parameters
    ----------
    mass : float
        Body mass, m [kg].
    period : float
        Period of the vertical oscillation, T [s].

    Returns
    -------
    float
        Vertical stiffness, k_vert [N/m].
    """
    mass = _positive("mass", mass)
    period = _positive("period", period)
    return mass * (2.0 * math.pi / period) ** 2


def vertical_stiffness_natural_frequency(mass: float, omega0: float) -> float:
    """Vertical stiffness from the natural angular frequency of the spring--mass.

    .. math:: k_{vert} = m\\, \\omega_0^2

    (the relation ``ω0 = sqrt(k/m)`` of the spring--mass model of running;
    McMahon & Cheng 1990).

    Parameters
    ----------
    mass : float
        Body mass, m [kg].
    omega0 : float
        Natural angular frequency, ω0 [rad/s].

    Returns
    -------
    float
        Vertical stiffness, k_vert [N/m].
    """
    mass = _positive("mass", mass)
    omega0 = _positive("omega0", omega0)
    return mass * omega0**2


def morin_sine(
    mass: float,
    contact_time: float,
    flight_time: float,
    *,
    speed: float | None = None,
    leg_length: float | None = None,
    g: float = G,
) -> MorinEstimate:
    """Stiffness from contact and flight times, half-sine force model (Morin et al. 2005).

    The vertical force is modelled as a half sine over the contact time whose
    impulse balances body weight over a step (contact + flight):

    .. math::
        F_{max} = m g \\frac{\\pi}{2} \\left(\\frac{t_f}{t_c} + 1\\right), \\quad
        \\Delta y = \\frac{F_{max} t_c^2}{m \\pi^2} - \\frac{g t_c^2}{8}, \\quad
        k_{vert} = F_{max} / \\Delta y,

    and, with speed and leg length,

    .. math::
        \\Delta L = L_0 - \\sqrt{L_0^2 - (v t_c / 2)^2} + \\Delta y, \\quad
        k_{leg} = F_{max} / \\Delta L .

    For a force that *is* a half sine these equal the McMahon estimates of
    :func:`vertical_stiffness_mcmahon` and :func:`leg_stiffness_mcmahon`
    exactly; for other curves it is an approximation (Morin et al. report
    a few per cent against force-plate values).

    Parameters
    ----------
    mass : float
        Body mass, m [kg].
    contact_time : float
        Contact time, t_c [s].
    flight_time : float
        Flight time, t_f [s] (may be 0).
    speed : float or None, optional
        Forward running speed, v [m/s].
    leg_length : float or None, optional
        Leg length, L0 [m].
    g : float, optional
        Gravitational acceleration, g [m/s^2].

    Returns
    -------
    MorinEstimate
        ``(f_max [N], dy [m], k_vert [N/m], dL [m] or None, k_leg [N/m] or None)``.
    """
    mass = _positive("mass", mass)
    tc = _contact_time(contact_time)
    tf = _nonnegative("flight_time", flight_time)
    g = _positive("g", g)
    f_max = mass * g * (math.pi / 2.0) * (tf / tc + 1.0)
    dy = f_max * tc**2 / (mass * math.pi**2) - g * tc**2 / 8.0
    k_vert = f_max / dy
    if (speed is None) != (leg_length is None):
        raise ValueError("speed and leg_length must be given together")
    dL = k_leg = None
    if speed is not None:
        dL = leg_compression(dy, speed, tc, leg_length)
        k_leg = f_max / dL
    return MorinEstimate(f_max, dy, k_vert, dL, k_leg)


# ---------------------------------------------------------------------------
# summary
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class StanceMetrics:
    """All measures of one stance curve (see :func:`stance_metrics`).

    Forces in [N], times in [s], rates in [N/s], stiffness in [N/m],
    displacements in [m]; a ``*_bw`` field is the same quantity divided by
    the body weight: a force in body weights [-], a loading rate in body
    weights per second [1/s], the impulse in body-weight seconds [s].  The
    impact peak follows :func:`impact_peak`'s measured rule.  Fields that do
    not apply (no impact peak, no speed or leg length, no flight time) are
    ``None``.
    ``v0`` [m/s] is the vertical touchdown velocity, positive downward, and
    ``dy`` [m] the largest downward displacement of the centre of mass.
    """

    mass: float
    body_weight: float
    stance_time: float
    effective_contact_time: float
    impulse: float
    impulse_bw: float
    impact_peak_time: float | None
    impact_peak: float | None
    impact_peak_bw: float | None
    impact_transient_kind: str | None
    impact_transient_time: float | None
    impact_transient: float | None
    impact_transient_bw: float | None
    active_peak_time: float
    active_peak: float
    active_peak_bw: float
    loading_rate_peak: str
    loading_rate_max: float
    loading_rate_max_bw: float
    loading_rate_20_80: float
    loading_rate_20_80_bw: float
    loading_rate_20_80_transient: float | None
    loading_rate_20_80_transient_bw: float | None
    v0: float
    v0_method: str
    dy: float
    k_vert_mcmahon: float
    k_vert_cavagna: float
    dL: float | None
    k_leg_mcmahon: float | None
    morin_f_max: float | None
    morin_dy: float | None
    morin_k_vert: float | None
    morin_dL: float | None
    morin_k_leg: float | None

    def as_dict(self) -> dict:
        """The fields as a plain dict."""
        return asdict(self)


def stance_metrics(
    t,
    f,
    mass: float,
    *,
    speed: float | None = None,
    leg_length: float | None = None,
    flight_time: float | None = None,
    v0: float | None = None,
    threshold: float = 20.0,
    g: float = G,
) -> StanceMetrics:
    """Every measure of this module for one stance curve.

    The impact peak may be ``None`` (then the loading rates refer to the
    active peak, and ``loading_rate_peak`` says ``"active"``); the impact
    transient (:func:`impact_transient`, peak or shoulder) and the 20--80 %
    loading rate up to it are reported separately.  The contact time used
    for the leg stiffness and the Morin estimate is ``t[-1] - t[0]``;
    ``stance_time`` is the time above ``threshold``.  The Cavagna stiffness
    uses ``T = 2 t_ce``.  The touchdown velocity of the McMahon estimates is
    ``v0`` if given, else from the step condition when ``flight_time`` is
    given, else from the symmetric-stance condition (:func:`com_displacement`);
    ``v0_method`` says which (``"given"``, ``"step"``, ``"symmetric"``).

    Parameters
    ----------
    t : array_like, shape (n,)
        Time, t [s], strictly increasing; ``t[0]`` touchdown.
    f : array_like, shape (n,)
        Vertical ground reaction force, f [N].
    mass : float
        Body mass, m [kg].
    speed : float or None, optional
        Forward running speed, v [m/s] (with ``leg_length``: leg stiffness).
    leg_length : float or None, optional
        Leg length, L0 [m].
    flight_time : float or None, optional
        Flight time, t_f [s] (for the Morin et al. estimate).
    v0 : float or None, optional
        Vertical touchdown velocity, v0 [m/s], positive downward
        (positive when landing).
    threshold : float, optional
        Force threshold of the stance time, F_thr [N].
    g : float, optional
        Gravitational acceleration, g [m/s^2].

    Returns
    -------
    StanceMetrics

    Raises
    ------
    ValueError
        For a curve that is not a GRF (no positive force, sign flipped), a
        force that never exceeds the body weight (wrong ``mass``?) or gives
        no downward centre-of-mass displacement (no stiffness can be
        estimated), and for the parameter errors of the functions used.
    """
    t, f = _grf(t, f)
    mass = _positive("mass", mass)
    g = _positive("g", g)
    threshold = _finite("threshold", threshold)
    if (speed is None) != (leg_length is None):
        raise ValueError("speed and leg_length must be given together")
    _one_stance(t, f, threshold)
    fmax = float(np.max(f))
    if f[-1] > max(threshold, TRUNCATED_FRACTION * fmax):
        warnings.warn(
            f"stance_metrics: the stance is truncated: f ends at {float(f[-1]):.4g} N "
            f"({float(f[-1]) / fmax:.0%} of its maximum) at t = {float(t[-1]):.4g} s, before "
            f"take-off; the contact time, impulse and stiffness refer to the part recorded",
            RuntimeWarning, stacklevel=2)
    bw = mass * g
    ip = impact_peak(t, f)
    ap = active_peak(t, f, impact=ip)
    rise, which = (ip, "impact") if ip is not None else (ap, "active")
    lr_max = loading_rate_max(t, f, until=rise.time)
    lr_2080 = loading_rate_20_80(t, f, peak=rise)
    tr = impact_transient(t, f)
    lr_tr = None if tr is None else loading_rate_20_80(t, f, peak=Peak(tr.time, tr.value, tr.index))
    t_ce = effective_contact_time(t, f, mass, g=g)
    if t_ce <= 0.0:
        raise ValueError(
            f"mass = {mass:g} kg: the force never exceeds the body weight m g = {bw:.4g} N "
            f"(max f = {float(np.max(f)):.4g} N), so the stance has no effective contact time "
            f"and no stiffness; check the mass [kg] and the force [N]")
    k_cav = vertical_stiffness_cavagna(mass, 2.0 * t_ce)
    traj, dy, v0_method = _com_drop(t, f, mass, v0=v0, flight_time=flight_time, g=g)
    k_mc = float(np.max(f)) / dy
    tc = float(t[-1] - t[0])
    dL = k_leg = None
    if speed is not None:
        dL = leg_compression(dy, speed, tc, leg_length)
        k_leg = float(np.max(f)) / dL
    morin = None
    if flight_time is not None:
        morin = morin_sine(mass, tc, flight_time, speed=speed, leg_length=leg_length, g=g)
    J = impulse(t, f)
    return StanceMetrics(
        mass=mass,
        body_weight=bw,
        stance_time=stance_time(t, f, threshold),
        effective_contact_time=t_ce,
        impulse=J,
        impulse_bw=J / bw,
        impact_peak_time=None if ip is None else ip.time - float(t[0]),
        impact_peak=None if ip is None else ip.value,
        impact_peak_bw=None if ip is None else ip.value / bw,
        impact_transient_kind=None if tr is None else tr.kind,
        impact_transient_time=None if tr is None else tr.time - float(t[0]),
        impact_transient=None if tr is None else tr.value,
        impact_transient_bw=None if tr is None else tr.value / bw,
        active_peak_time=ap.time - float(t[0]),
        active_peak=ap.value,
        active_peak_bw=ap.value / bw,
        loading_rate_peak=which,
        loading_rate_max=lr_max,
        loading_rate_max_bw=lr_max / bw,
        loading_rate_20_80=lr_2080,
        loading_rate_20_80_bw=lr_2080 / bw,
        loading_rate_20_80_transient=lr_tr,
        loading_rate_20_80_transient_bw=None if lr_tr is None else lr_tr / bw,
        v0=traj.v0,
        v0_method=v0_method,
        dy=dy,
        k_vert_mcmahon=k_mc,
        k_vert_cavagna=k_cav,
        dL=dL,
        k_leg_mcmahon=k_leg,
        morin_f_max=None if morin is None else morin.f_max,
        morin_dy=None if morin is None else morin.dy,
        morin_k_vert=None if morin is None else morin.k_vert,
        morin_dL=None if morin is None else morin.dL,
        morin_k_leg=None if morin is None else morin.k_leg,
    )


def summarise(t, f, mass: float, **kwargs) -> dict:
    """:func:`stance_metrics` as a plain dict (keyword arguments passed on).

    Parameters
    ----------
    t : array_like, shape (n,)
        Time, t [s].
    f : array_like, shape (n,)
        Vertical ground reaction force, f [N].
    mass : float
        Body mass, m [kg].
    **kwargs
        ``speed`` [m/s], ``leg_length`` [m], ``flight_time`` [s], ``v0``
        [m/s], ``threshold`` [N], ``g`` [m/s^2].

    Returns
    -------
    dict
        Field name to value; see :class:`StanceMetrics` for units.
    """
    return stance_metrics(t, f, mass, **kwargs).as_dict()
