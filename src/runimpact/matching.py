"""Matching a simulated ground contact to a recorded one: Allen, King & Yeadon's (2012) objective.

Allen, King & Yeadon matched an angle-driven planar model of a triple
jumper to recorded ground reaction forces (GRF) by a genetic algorithm that
minimised a score of the differences between simulated and recorded forces
plus penalties (seed text lines 200-269).  This module defines that score
and those penalties once, for :func:`runimpact.fit.fit_planar` and the
studies.  Every quantity is vectorised over runs (the first axis).

The score (paper: "percentage RMS differences ... in: time to peak force,
magnitude of peak force, and overall RMS difference between the force time
histories")
-----------------------------------------------------------------------
For one ground contact, with the simulated and recorded forces of one
direction (horizontal ``x`` or vertical ``z``) on one uniform time grid
from touchdown (``t_k = k dt``):

- the comparison window is "the greater of either the recorded ground
  contact time or the ground contact time of the simulation": ``N =
  max(n_sim, n_rec)`` samples, each force taken as 0 after its own contact
  ends (so a simulation that takes off early is charged for the force it
  misses);
- the *peak* of a curve is its sample of largest magnitude ``|F|`` (the
  first, if several), at time ``t_peak``;
- ``f = 100 RMS_{k<N}(F_sim - F_rec) / |F_rec,peak|`` [%] ("RMS differences
  between the force time histories expressed as a percentage of peak
  force": the recorded peak of the same direction);
- ``t = 100 |t_peak,sim - t_peak,rec| / t_peak,rec`` [%] ("percentage
  differences in time to peak force": relative to the recorded time to
  peak);
- ``m = 100 | |F_sim,peak| - |F_rec,peak| | / |F_rec,peak|`` [%]
  ("percentage differences in the magnitude of peak force").

The phase score is :func:`phase_score`,
``S_i = RMS(fx, fz, (tx + mx)/2, (tz + mz)/2)``, and the score of several
phases their mean (:func:`score`).  The formula is confirmed by the
paper's Table 1: its printed components give its printed totals
(:mod:`runimpact.studies.pin_linked`).

Choices the paper leaves open, stated here: which peak of the horizontal
force (braking or propulsive) -- the largest magnitude; the denominators of
``t`` and ``m`` -- the recorded values; and whether ``f`` is relative to
each direction's own peak or to the vertical one -- its own.

Trunk orientation and centre-of-mass position are *not* in the score: the
paper keeps them as independent checks of the match ("the trunk angle was
one of the degrees of freedom and was not included in the objective").
:func:`angle_rms_difference` and :func:`com_depression` compute them.

Penalties (added to the score, in %)
------------------------------------
- Foot compression (:func:`foot_penalty`):
  ``P = sum_{i in (x, z)} 1e8 (d_i - l)^2`` for ``d_i > l`` [%], with
  ``d_i`` [m] the largest displacement of any foot point in direction
  ``i`` (vertical: compression; horizontal: displacement of the point from
  where it touched down) and ``l`` the limit: 0.020 m, 0.040 m or none
  (:data:`FOOT_LIMITS`).  One millimetre beyond the limit costs 100 %.
- Wobbling masses (:func:`wobbling_penalty`): 1 % for every 10 mm by which
  the largest excursion of a wobbling mass's centre of mass exceeds its
  limit, 50, 75 and 100 mm for the shank, thigh and trunk
  (:data:`WOBBLING_LIMITS`).  The paper's "1% for every 10 mm" is read as a
  linear ramp (100 % per metre), not a staircase: a search needs a
  penalty that grows with the excess.

The objective a search minimises is ``score + foot penalty + wobbling
penalty`` (:func:`objective`).

Why a module of its own: :mod:`runimpact.metrics` computes features of one
curve; this module compares a simulation with a recorded performance and
charges a search for unrealistic motion -- one concept, used by the fit
and by every study that matches a planar model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

__all__ = [
    "FOOT_LIMITS",
    "FOOT_PENALTY_WEIGHT",
    "WOBBLING_LIMITS",
    "WOBBLING_PENALTY_RATE",
    "StanceTarget",
    "ForceDifferences",
    "Match",
    "force_differences",
    "phase_score",
    "match",
    "score",
    "foot_penalty",
    "wobbling_penalty",
    "objective",
    "angle_rms_difference",
    "com_depression",
]

#: Allen et al.'s three foot-compression conditions: name -> limit l [m] (None: unrestricted).
FOOT_LIMITS: Mapping[str, float | None] = {"20 mm": 0.020, "40 mm": 0.040, "unrestricted": None}
#: Weight of the foot-compression penalty [% per m^2]: P = 1e8 (d - l)^2.
FOOT_PENALTY_WEIGHT = 1e8
#: Allen et al.'s limits of wobbling-mass excursion by segment [m].
WOBBLING_LIMITS: Mapping[str, float] = {"shank": 0.050, "thigh": 0.075, "trunk": 0.100}
#: Wobbling penalty rate [% per m]: 1 % for every 10 mm beyond the limit.
WOBBLING_PENALTY_RATE = 100.0


def _uniform_time(t, name="t") -> float:
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < 3:
        raise ValueError(f"{name} must be a 1-D array of at least 3 times [s], got shape {t.shape}")
    if not np.all(np.isfinite(t)):
        raise ValueError(f"{name} must be finite")
    if abs(t[0]) > 1e-12:
        raise ValueError(f"{name} must start at touchdown, t[0] = 0 s, got {t[0]!r}")
    dt = (t[-1] - t[0]) / (t.size - 1)
    if not dt > 0 or np.max(np.abs(t - dt * np.arange(t.size))) > 1e-6 * dt:
        raise ValueError(f"{name} must be a uniform grid t_k = k dt from 0 (the simulation's "
                         f"output grid)")
    return float(dt)


@dataclass(frozen=True)
class StanceTarget:
    """A recorded (or designed) ground contact to match, on a uniform grid from touchdown.

    Parameters
    ----------
    t : array_like (n,)
        Time from touchdown [s], ``t_k = k dt`` (the last sample is the
        last of the contact: its length is the recorded contact time).
    grf_x, grf_z : array_like (n,)
        Horizontal (forward) and vertical (upward) GRF [N].
    trunk_angle : array_like (n,), optional
        Trunk (root segment) angle [rad], for the independent check.
    com_z : array_like (n,), optional
        Height of the whole-body centre of mass [m], for the independent
        check.
    name : str, optional
    """

    t: np.ndarray
    grf_x: np.ndarray
    grf_z: np.ndarray
    trunk_angle: np.ndarray | None = None
    com_z: np.ndarray | None = None
    name: str = ""

    def __post_init__(self):
        dt = _uniform_time(self.t)
        n = np.asarray(self.t).size
        object.__setattr__(self, "t", dt * np.arange(n))
        for attr in ("grf_x", "grf_z", "trunk_angle", "com_z"):
            v = getattr(self, attr)
            if v is None:
                continue
            a = np.asarray(v, dtype=float)
            if a.shape != (n,):
                raise ValueError(f"StanceTarget: {attr} must have the shape of t, ({n},), got {a.shape}")
            if not np.all(np.isfinite(a)):
                raise ValueError(f"StanceTarget: {attr} must be finite")
            object.__setattr__(self, attr, a.copy())
        for attr in ("grf_x", "grf_z"):
            if np.max(np.abs(getattr(self, attr))) == 0:
                raise ValueError(f"StanceTarget: {attr} is zero everywhere (no peak to compare)")

    @property
    def dt(self) -> float:
        """Sampling interval [s]."""
        return float(self.t[1] - self.t[0])

    @property
    def n(self) -> int:
        """Samples of the contact."""
        return int(self.t.size)

    @property
    def contact_time(self) -> float:
        """Recorded contact time, ``(n - 1) dt`` [s]."""
        return float(self.t[-1])


@dataclass(frozen=True)
class ForceDifferences:
    """Differences between simulated and recorded forces of one direction (per run), in %.

    Attributes
    ----------
    rms : ndarray (S,)
        RMS difference over the comparison window, % of the recorded peak.
    time_to_peak : ndarray (S,)
        Difference in time to peak, % of the recorded time to peak.
    peak : ndarray (S,)
        Difference in the magnitude of the peak, % of the recorded one.
    """

    rms: np.ndarray
    time_to_peak: np.ndarray
    peak: np.ndarray


def _padded(F, n, N):
    """Rows of F on the first N samples, 0 at and after sample n of each row."""
    S = F.shape[0]
    out = np.zeros((S, N))
    m = min(N, F.shape[1])
    k = np.arange(m)[None, :]
    block = np.where(np.isnan(F[:, :m]), 0.0, F[:, :m])
    out[:, :m] = np.where(k < np.asarray(n)[:, None], block, 0.0)
    return out


def force_differences(f_sim, f_rec, n_sim=None, n_rec: int | None = None) -> ForceDifferences:
    """Allen et al.'s RMS, time-to-peak and peak differences of one force direction.

    Parameters
    ----------
    f_sim : array_like (S, m) or (m,)
        Simulated forces [N] on the grid ``t_k = k dt`` (NaN or anything
        after a run's contact ends is ignored).
    f_rec : array_like (n,)
        Recorded force [N] on the same grid.
    n_sim : array_like (S,) of int, optional
        Samples of each simulated contact (default every column of
        ``f_sim``).
    n_rec : int, optional
        Samples of the recorded contact (default ``len(f_rec)``).

    Returns
    -------
    ForceDifferences
        Arrays (S,) (or floats for 1-D ``f_sim``) [%]; see the module
        docstring for the definitions.

    Raises
    ------
    ValueError
        If the recorded force has its peak at touchdown (no time to peak)
        or is zero, or shapes disagree.
    """
    one = np.ndim(f_sim) == 1
    F = np.atleast_2d(np.asarray(f_sim, dtype=float))
    rec = np.asarray(f_rec, dtype=float)
    if rec.ndim != 1:
        raise ValueError(f"f_rec must be 1-D, got shape {rec.shape}")
    n_rec = rec.size if n_rec is None else int(n_rec)
    if not 0 < n_rec <= rec.size:
        raise ValueError(f"n_rec must be between 1 and len(f_rec) = {rec.size}, got {n_rec}")
    S = F.shape[0]
    n_sim = np.full(S, F.shape[1]) if n_sim is None else np.broadcast_to(
        np.asarray(n_sim, dtype=np.int64), (S,))
    if np.any(n_sim > F.shape[1]) or np.any(n_sim < 0):
        raise ValueError("n_sim must lie between 0 and the number of simulated samples")
    k_rec = int(np.argmax(np.abs(rec[:n_rec])))
    p_rec = abs(float(rec[k_rec]))
    if p_rec == 0:
        raise ValueError("the recorded force is zero: no peak to compare with")
    if k_rec == 0:
        raise ValueError("the recorded force peaks at touchdown (t = 0): its time to peak is 0 and "
                         "the time-to-peak difference in % of it is undefined")
    N = int(max(n_rec, int(n_sim.max()) if S else 0))
    sim = _padded(F, n_sim, N)
    r = np.zeros(N)
    r[:n_rec] = rec[:n_rec]
    # Each run's own window N_r = max(n_rec, n_sim[r]) (zeros beyond it do not count).
    N_r = np.maximum(n_rec, n_sim)
    sq = np.sum((sim - r[None, :]) ** 2, axis=1)
    rms = 100.0 * np.sqrt(sq / N_r) / p_rec
    k_sim = np.argmax(np.abs(sim), axis=1)
    p_sim = np.abs(sim[np.arange(S), k_sim])
    tpk = 100.0 * np.abs(k_sim - k_rec) / k_rec
    pk = 100.0 * np.abs(p_sim - p_rec) / p_rec
    if one:
        return ForceDifferences(float(rms[0]), float(tpk[0]), float(pk[0]))
    return ForceDifferences(rms, tpk, pk)


def phase_score(fx, fz, tx, tz, mx, mz):
    """The score of one ground contact, ``S_i = RMS(fx, fz, (tx + mx)/2, (tz + mz)/2)`` [%].

    Parameters
    ----------
    fx, fz : float or array_like
        RMS differences of the horizontal / vertical force histories [% of peak].
    tx, tz : float or array_like
        Differences in time to peak horizontal / vertical force [%].
    mx, mz : float or array_like
        Differences in the magnitude of peak horizontal / vertical force [%].

    Returns
    -------
    float or ndarray
        S_i [%].
    """
    fx, fz, tx, tz, mx, mz = (np.asarray(v, dtype=float) for v in (fx, fz, tx, tz, mx, mz))
    out = np.sqrt((fx ** 2 + fz ** 2 + ((tx + mx) / 2) ** 2 + ((tz + mz) / 2) ** 2) / 4)
    return float(out) if out.ndim == 0 else out


@dataclass(frozen=True)
class Match:
    """The six differences and the score of one ground contact (per run), in %.

    Attributes
    ----------
    fx, fz, tx, tz, mx, mz : ndarray (S,)
        See :func:`force_differences` (x horizontal, z vertical) [%].
    score : ndarray (S,)
        :func:`phase_score` [%].
    """

    fx: np.ndarray
    fz: np.ndarray
    tx: np.ndarray
    tz: np.ndarray
    mx: np.ndarray
    mz: np.ndarray
    score: np.ndarray

    def row(self, i: int = 0) -> dict:
        """The components of run ``i`` as a dict of floats [%]."""
        return {k: float(np.atleast_1d(getattr(self, k))[i])
                for k in ("fx", "fz", "tx", "tz", "mx", "mz", "score")}


def match(grf_x, grf_z, target: StanceTarget, n_sim=None) -> Match:
    """Compare simulated GRFs with a target ground contact.

    Parameters
    ----------
    grf_x, grf_z : array_like (S, m) or (m,)
        Simulated horizontal and vertical GRF [N] on the target's grid
        (``t_k = k target.dt`` from touchdown; ``m`` may exceed the
        target's length).
    target : StanceTarget
    n_sim : array_like (S,) of int, optional
        Samples of each simulated contact (up to its take-off); default
        every column.

    Returns
    -------
    Match
    """
    dx = force_differences(grf_x, target.grf_x, n_sim, target.n)
    dz = force_differences(grf_z, target.grf_z, n_sim, target.n)
    s = phase_score(dx.rms, dz.rms, dx.time_to_peak, dz.time_to_peak, dx.peak, dz.peak)
    return Match(dx.rms, dz.rms, dx.time_to_peak, dz.time_to_peak, dx.peak, dz.peak, s)


def score(phase_scores: Sequence) -> np.ndarray | float:
    """Score of several ground contacts: the mean of their phase scores [%].

    Parameters
    ----------
    phase_scores : sequence of float or of array_like (S,)
        S_i of each phase [%].

    Returns
    -------
    float or ndarray
    """
    a = np.asarray([np.asarray(p, dtype=float) for p in phase_scores])
    if a.shape[0] == 0:
        raise ValueError("phase_scores is empty")
    out = a.mean(axis=0)
    return float(out) if np.ndim(out) == 0 else out


def _limit(limit) -> float:
    if limit is None:
        return math.inf
    if isinstance(limit, str):
        if limit not in FOOT_LIMITS:
            raise ValueError(f"limit must be a length [m], None or one of {list(FOOT_LIMITS)}, "
                             f"got {limit!r}")
        limit = FOOT_LIMITS[limit]
        return math.inf if limit is None else float(limit)
    v = float(limit)
    if not v > 0:
        raise ValueError(f"limit must be a positive length [m] (or None: unrestricted), got {limit!r}")
    return v


def foot_penalty(d_horizontal, d_vertical, limit) -> np.ndarray | float:
    """Allen et al.'s foot-compression penalty ``P = sum 1e8 (d - l)^2`` for ``d > l`` [%].

    Parameters
    ----------
    d_horizontal, d_vertical : float or array_like (S,)
        Largest horizontal and vertical displacement of any foot point [m]
        (:meth:`runimpact.planar.PlanarSweepResult.foot_displacements`).
    limit : float, str or None
        The limit l [m]; ``"20 mm"``, ``"40 mm"``, ``"unrestricted"`` (the
        keys of :data:`FOOT_LIMITS`); ``None`` or ``math.inf``: no penalty.

    Returns
    -------
    float or ndarray
        P [%] (NaN where a displacement is NaN).
    """
    lim = _limit(limit)
    dh = np.asarray(d_horizontal, dtype=float)
    dv = np.asarray(d_vertical, dtype=float)
    if math.isinf(lim):
        out = np.where(np.isnan(dh) | np.isnan(dv), np.nan, 0.0)
    else:
        out = FOOT_PENALTY_WEIGHT * (np.maximum(dh - lim, 0.0) ** 2 + np.maximum(dv - lim, 0.0) ** 2)
    return float(out) if np.ndim(out) == 0 else out


def wobbling_penalty(excursions: Mapping[str, object], limits: Mapping[str, float]) -> np.ndarray | float:
    """Allen et al.'s wobbling penalty: 1 % per 10 mm of excursion beyond the limit [%].

    Parameters
    ----------
    excursions : mapping
        Wobbling mass name -> largest excursion of its centre of mass
        from rest [m] (float or array (S,)).
    limits : mapping
        Wobbling mass name -> limit [m] (Allen et al.: shank 0.05, thigh
        0.075, trunk 0.10, :data:`WOBBLING_LIMITS`).  Every mass of
        ``excursions`` needs a limit.

    Returns
    -------
    float or ndarray
        ``sum_j 100 max(0, e_j - L_j)`` [%]; 0 for no wobbling masses.
    """
    missing = sorted(set(excursions) - set(limits))
    if missing:
        raise ValueError(f"no excursion limit for wobbling mass(es) {missing}; limits given for "
                         f"{sorted(limits)}")
    total = 0.0
    for k, e in excursions.items():
        lim = float(limits[k])
        if not lim > 0:
            raise ValueError(f"the excursion limit of {k!r} must be a positive length [m], got {lim!r}")
        total = total + WOBBLING_PENALTY_RATE * np.maximum(np.asarray(e, dtype=float) - lim, 0.0)
    return float(total) if np.ndim(total) == 0 else total


def objective(match_score, foot=0.0, wobbling=0.0):
    """What the search minimises: score + foot penalty + wobbling penalty [%]."""
    return np.asarray(match_score, dtype=float) + np.asarray(foot, dtype=float) + \
        np.asarray(wobbling, dtype=float)


def angle_rms_difference(a_sim, a_rec, n: int | None = None) -> float:
    """RMS difference of two angle histories over the first ``n`` samples [rad].

    The paper's independent check of the match: the RMS difference between
    recorded and simulated trunk angle.

    Parameters
    ----------
    a_sim, a_rec : array_like
        Angles [rad] on one grid.
    n : int, optional
        Samples compared (default the shorter record).
    """
    a = np.asarray(a_sim, dtype=float)
    b = np.asarray(a_rec, dtype=float)
    n = min(a.size, b.size) if n is None else int(n)
    if not 0 < n <= min(a.size, b.size):
        raise ValueError(f"n must lie between 1 and {min(a.size, b.size)}, got {n}")
    return float(np.sqrt(np.mean((a[:n] - b[:n]) ** 2)))


def com_depression(com_z) -> float:
    """Largest vertical depression of the centre of mass during contact, ``z(0) - min z`` [m].

    The paper compares recorded and simulated mass-centre position "at the
    time of maximum vertical depression" (the recorded one from the double
    integral of the recorded force): the difference of two such values.
    """
    z = np.asarray(com_z, dtype=float)
    if z.ndim != 1 or z.size == 0 or not np.all(np.isfinite(z)):
        raise ValueError("com_z must be a non-empty 1-D array of finite heights [m]")
    return float(z[0] - z.min())
