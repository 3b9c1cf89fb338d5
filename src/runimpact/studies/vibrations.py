"""Vibrations: the Yue & Mester platform models and soft-tissue vibration in running.

The computations of the book's chapter *Vibrations*:

* the four-body model of Yue & Mester (review Fig 5b, catalogue
  ``"yue-mester-4"``) on a vibrating platform: natural frequencies, mode
  shapes and damping ratios with the lower rigid mass ``m1`` fixed to the
  platform (:func:`platform_modes`), and transmissibilities from the
  platform to the bodies (:func:`transmissibility`);
* the review's claim that "implementing the wobbling mass in the upper body
  considerably reduces the loads sustained by the upper-body rigid mass",
  tested by comparing the four-body model with the three-body model of Yue &
  Mester (review Fig 4b, ``"yue-mester-3"``, whose upper body is one rigid
  mass ``m3 + m4``): :func:`upper_rigid_load`, :func:`wobbling_mass_claim`;
* soft-tissue vibration in running: the Liu & Nigg model (``"liu-nigg"``)
  simulated with the hard and the soft shoe, the amplitude of the lower
  wobbling mass relative to the lower rigid mass (the review's Lambda, eq 12)
  and its dominant frequency, set against the linear natural frequency of
  the wobbling-mass subsystem: :func:`soft_tissue_vibration`,
  :func:`spectrum`, :func:`dominant_frequency`, :func:`wobbling_subsystem`;
* the compute function of the chapter's explorer
  (:class:`TransmissibilityExplorer`).

Definitions
-----------
Load on the upper-body rigid mass [N per m of platform displacement]
    The force the lower body transmits to the upper-body rigid mass ``m3``:
    the sum of the forces of the elements joining it from below, springs
    ``k1`` (from ``m1``) and ``k3`` (from ``m2``) and damper ``c1``
    (:func:`runimpact.linear.element_force_response`).  The same elements,
    with the same values, join the lower body to ``m3`` in both models;
    divided by ``w^2`` it is the load per unit platform acceleration [kg].
Soft-tissue vibration amplitude, Lambda [m]
    Half the peak-to-peak range of ``r = x2 - x1`` (lower wobbling mass
    relative to the lower rigid mass) after a least-squares quadratic trend
    is removed, over the impact window ``0 <= t <= WINDOW`` after touchdown
    (:func:`runimpact.metrics.vibration_amplitude`).  The review does not
    print its authors' exact definition; the chapter shows how the window
    changes the number.
Dominant frequency [Hz]
    The frequency of the largest peak (above 0 Hz) of the zero-padded
    discrete Fourier transform of the relative acceleration ``a2 - a1``
    (mean removed) over the same window (:func:`dominant_frequency`).  The
    acceleration weights the vibration by ``w^2`` against the slow stance
    motion, so that, unlike the spectrum of ``r`` itself, the estimate
    hardly depends on the window.
Impact frequency [Hz]
    ``1 / (4 t_p)``, ``t_p`` the time of the GRF impact peak
    (:func:`runimpact.metrics.impact_peak`, ``rule="simulated"``): the frequency of
    a half-sine force pulse that peaks at ``t_p``, a measure of how fast the
    shoe and the lower rigid mass load the soft tissue.

Conventions are the library's: SI units, displacements positive downward.

References
----------
- Yue Z, Mester J (2002). A model analysis of internal loads, energetics,
  and effects of wobbling mass during the whole-body vibration. J Biomech
  35:639--647.
- Nikooyan AA, Zadpoor AA (2011). Mass-spring-damper modelling of the human
  body to study running and hopping -- an overview. Proc IMechE H
  225:1121--1135.
- Liu W, Nigg BM (2000). A mechanical model to determine the influence of
  masses and mass distribution on the impact force during running.
  J Biomech 33:219--224.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from .. import linear, metrics
from ..catalogue import model as _model
from ..constants import G
from ..simulate import SimulationResult, simulate
from ..checks import positive as _positive

__all__ = [
    "FREQUENCIES",
    "WINDOW",
    "T_END",
    "DT",
    "PLATFORM_BODY",
    "UPPER_LOAD_ELEMENTS",
    "platform_model",
    "platform_modes",
    "transmissibility",
    "upper_rigid_load",
    "WobblingClaim",
    "wobbling_mass_claim",
    "wobbling_subsystem",
    "spectrum",
    "dominant_frequency",
    "SoftTissueVibration",
    "soft_tissue_vibration",
    "TransmissibilityExplorer",
    "comparison",
]

#: Platform frequencies of the chapter's plots, f [Hz] (log-spaced, 1--100 Hz).
FREQUENCIES = np.geomspace(1.0, 100.0, 241)

#: The body fixed to the vibrating platform (the lower rigid mass).
PLATFORM_BODY = "m1"

#: Elements that join the lower body to the upper-body rigid mass m3 (both models).
UPPER_LOAD_ELEMENTS = ("k1", "c1", "k3")

#: Impact window for the soft-tissue vibration amplitude, t [s] after touchdown.
WINDOW = 0.1

#: Simulated time of the running stance, t [s] (as the Liu--Nigg chapter).
T_END = 0.25

#: Output interval of the running simulations, dt [s].
DT = 1e-4


def platform_model(bodies: int = 4, **overrides):
    """A Yue & Mester platform model.

    Parameters
    ----------
    bodies : {4, 3}
        4: ``"yue-mester-4"`` (upper rigid ``m3`` and wobbling ``m4``);
        3: ``"yue-mester-3"`` (one upper-body mass ``m34 = m3 + m4``).
    **overrides
        Parameter values in SI units (e.g. ``k2=4e3`` [N/m]).

    Returns
    -------
    runimpact.models.MSDModel
    """
    if bodies not in (3, 4):
        raise ValueError(f"bodies must be 3 or 4, got {bodies!r}")
    return _model("yue-mester-4" if bodies == 4 else "yue-mester-3", **overrides)


def platform_modes(model=None) -> linear.Modes:
    """Modes of a platform model with the lower rigid mass fixed to the platform.

    Parameters
    ----------
    model : runimpact.models.MSDModel, optional
        Default :func:`platform_model` (four bodies).

    Returns
    -------
    runimpact.linear.Modes
        Natural frequencies [Hz], mass-normalised shapes, damping ratios [-].
    """
    return linear.modes(platform_model() if model is None else model, fixed=PLATFORM_BODY)


def transmissibility(model, f=FREQUENCIES, output="m3", *, relative_to=None) -> np.ndarray:
    """Complex transmissibility X / X_p from the platform displacement [-].

    Also the acceleration transmissibility A / A_p.

    Parameters
    ----------
    model : runimpact.models.MSDModel
        A platform model (or any model with a body ``m1``).
    f : array_like
        Platform frequencies [Hz].
    output : str or sequence of str
        Body (or bodies).
    relative_to : str, optional
        Response relative to this body (e.g. ``"m1"``).

    Returns
    -------
    ndarray, complex
    """
    return linear.frequency_response(model, f, input=PLATFORM_BODY, output=output,
                                     relative_to=relative_to)


def upper_rigid_load(model, f=FREQUENCIES) -> np.ndarray:
    """Force transmitted by the lower body to the upper-body rigid mass [N/m].

    Sum of the forces of :data:`UPPER_LOAD_ELEMENTS` (compression positive)
    per unit platform displacement, complex.

    Parameters
    ----------
    model : runimpact.models.MSDModel
        A Yue & Mester platform model.
    f : array_like
        Platform frequencies [Hz].

    Returns
    -------
    ndarray, complex, shape (len(f),)
        Load per unit platform displacement [N/m].
    """
    return sum(linear.element_force_response(model, f, e, input=PLATFORM_BODY)
               for e in UPPER_LOAD_ELEMENTS)


@dataclass(frozen=True)
class WobblingClaim:
    """Four-body (upper wobbling mass) against three-body (one upper mass).

    Attributes
    ----------
    f : ndarray
        Platform frequencies [Hz].
    load4, load3 : ndarray
        |load on the upper-body rigid mass| per unit platform displacement
        [N/m] (:func:`upper_rigid_load`), four- and three-body model.
    accel4, accel3 : ndarray
        |acceleration transmissibility| of the upper-body rigid mass [-]
        (``m3`` of the four-body model, ``m34`` of the three-body model).
    ratio : ndarray
        ``load4 / load3`` [-].
    first_resonance : float
        Lowest natural frequency of the four-body model with m1 fixed [Hz].
    reduced_from : float
        Lowest frequency from which ``ratio < 1`` holds up to ``f[-1]`` [Hz]
        (NaN if the load is not reduced at ``f[-1]``).
    max_reduction : float
        ``1 - min(ratio)`` [-]; ``f_max_reduction`` is its frequency [Hz].
    f_max_reduction : float
    threshold : float
        Reduction counted as "considerable", ``1 - ratio >= threshold`` [-].
    considerable : tuple of float
        First and last frequency [Hz] of the reduction's contiguous range
        above ``threshold`` around ``f_max_reduction`` (NaNs if none).
    band : tuple of float
        Whole-body vibration training band [Hz].
    band_reduction : tuple of float
        ``1 - ratio`` at the ends of ``band`` [-].
    peak_load_per_g4, peak_load_per_g3 : float
        Largest load per unit platform acceleration over ``f`` [N per
        m/s^2 = kg], four- and three-body model.
    accel_higher_from : float
        Frequency [Hz] above which the four-body model's upper rigid mass
        accelerates more than the three-body model's upper mass (NaN if never).
    holds : bool
        The claim as tested: the reduction is at least ``threshold`` over
        the whole ``band``.
    """

    f: np.ndarray
    load4: np.ndarray
    load3: np.ndarray
    accel4: np.ndarray
    accel3: np.ndarray
    ratio: np.ndarray
    first_resonance: float
    reduced_from: float
    max_reduction: float
    f_max_reduction: float
    threshold: float
    considerable: tuple
    band: tuple
    band_reduction: tuple
    peak_load_per_g4: float
    peak_load_per_g3: float
    accel_higher_from: float
    holds: bool


def _from_where(f, mask):
    """First frequency from which ``mask`` holds up to the end (NaN if not at the end)."""
    if not mask[-1]:
        return math.nan
    k = len(f) - 1
    while k > 0 and mask[k - 1]:
        k -= 1
    return float(f[k])


def wobbling_mass_claim(f=FREQUENCIES, band=(20.0, 50.0), threshold: float = 0.10,
                        **overrides) -> WobblingClaim:
    """Test "the upper wobbling mass considerably reduces the loads on the upper rigid mass".

    The four-body Yue & Mester model (upper rigid ``m3`` = 12.58 kg on the
    lower body, upper wobbling ``m4`` = 50.34 kg on ``m3``) and the
    three-body one (one upper mass of 62.92 kg) stand with ``m1`` fixed to
    the same vibrating platform; the lower-body elements and values are the
    same.  Compared: the load the lower body transmits to the upper-body
    rigid mass (:func:`upper_rigid_load`) and its acceleration.  The review
    names neither a frequency nor a measure of load: the claim is tested as
    a reduction of at least ``threshold`` over the whole training ``band``,
    and the result reports where else it holds.

    Parameters
    ----------
    f : array_like
        Platform frequencies [Hz], increasing.
    band : (float, float)
        Frequency band [Hz] where the claim is tested (whole-body vibration
        platforms run at about 20--50 Hz).
    threshold : float
        Smallest relative reduction counted as considerable [-].
    **overrides
        Parameter values [SI] applied to both models where they exist
        (e.g. ``k2=4e3``).

    Returns
    -------
    WobblingClaim
    """
    f = np.asarray(f, dtype=float)
    if f.ndim != 1 or f.size < 2 or np.any(np.diff(f) <= 0) or f[0] <= 0:
        raise ValueError("f must be an increasing 1-D array of positive frequencies [Hz]")
    lo, hi = (float(b) for b in band)
    if not (f[0] <= lo < hi <= f[-1]):
        raise ValueError(f"band must lie within f = [{f[0]:g}, {f[-1]:g}] Hz, got {band!r}")
    threshold = _positive("threshold", threshold)
    m4 = platform_model(4, **overrides)
    common = {k: v for k, v in overrides.items() if k in platform_model(3).params}
    m3 = platform_model(3, **common)
    load4 = np.abs(upper_rigid_load(m4, f))
    load3 = np.abs(upper_rigid_load(m3, f))
    accel4 = np.abs(transmissibility(m4, f, "m3"))
    accel3 = np.abs(transmissibility(m3, f, "m3"))
    ratio = load4 / load3
    f1 = float(platform_modes(m4).frequencies[0])
    j = int(np.argmin(ratio))
    good = (1.0 - ratio) >= threshold
    if good[j]:
        a = b = j
        while a > 0 and good[a - 1]:
            a -= 1
        while b < len(f) - 1 and good[b + 1]:
            b += 1
        considerable = (float(f[a]), float(f[b]))
    else:
        considerable = (math.nan, math.nan)
    inband = (f >= lo) & (f <= hi)
    band_red = tuple(float(1.0 - np.interp(x, f, ratio)) for x in (lo, hi))
    w2 = (2 * np.pi * f) ** 2
    return WobblingClaim(
        f=f, load4=load4, load3=load3, accel4=accel4, accel3=accel3, ratio=ratio,
        first_resonance=f1, reduced_from=_from_where(f, ratio < 1.0),
        max_reduction=float(1.0 - ratio[j]), f_max_reduction=float(f[j]), threshold=threshold,
        considerable=considerable, band=(lo, hi), band_reduction=band_red,
        peak_load_per_g4=float(np.max(load4 / w2)), peak_load_per_g3=float(np.max(load3 / w2)),
        accel_higher_from=_from_where(f, accel4 > accel3),
        holds=bool(np.all(good[inband]) and min(band_red) >= threshold))


def wobbling_subsystem(model=None, wobbling: str = "m2") -> linear.Modes:
    """The wobbling mass alone, every other body held fixed.

    A one-degree-of-freedom oscillator: for the lower wobbling mass of the
    LN model, ``f = sqrt((k2 + k3) / m2) / 2 pi`` and
    ``zeta = c2 / (2 sqrt((k2 + k3) m2))``.

    Parameters
    ----------
    model : runimpact.models.MSDModel, optional
        Default the LN model (``"liu-nigg"``, hard shoe).
    wobbling : str
        The wobbling body.

    Returns
    -------
    runimpact.linear.Modes
        One mode: frequency [Hz], damping ratio [-].
    """
    m = _model("liu-nigg") if model is None else model
    if wobbling not in m.body_names:
        raise ValueError(f"wobbling: model {m.name!r} has no body {wobbling!r}; bodies are {m.body_names}")
    return linear.modes(m, fixed=[b for b in m.body_names if b != wobbling])


def spectrum(t, x, *, after: float | None = None, before: float | None = None,
             degree: int = 2, pad: int = 64) -> tuple[np.ndarray, np.ndarray]:
    """Amplitude spectrum of a detrended, zero-padded record.

    The record over ``after <= t <= before`` loses its least-squares
    polynomial trend of degree ``degree`` (as
    :func:`runimpact.metrics.vibration_amplitude`), is zero-padded to
    ``pad`` times its length and Fourier transformed, without a taper (a
    heavily damped transient lasts about one cycle).

    Parameters
    ----------
    t : array_like, shape (n,)
        Time, t [s], uniformly sampled.
    x : array_like, shape (n,)
        Signal, in its unit u (e.g. displacement [m]).
    after, before : float, optional
        Window, t [s]; default the whole record.
    degree : int
        Degree of the removed trend (0: the mean).
    pad : int
        Zero-padding factor (>= 1).

    Returns
    -------
    freq : ndarray
        Frequencies [Hz], spaced ``1 / (pad T)``, T the window length [s].
    magnitude : ndarray
        |DFT| times the sampling interval [u s] (the magnitude of the
        continuous Fourier transform of the windowed record).

    Raises
    ------
    ValueError
        For a non-uniform ``t``, too short a window, or an invalid ``degree`` or ``pad``.
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    if t.ndim != 1 or t.shape != x.shape:
        raise ValueError("t and x must be 1-D arrays of the same length")
    dt = np.diff(t)
    if dt.size == 0 or not np.allclose(dt, dt.mean(), rtol=1e-6, atol=0.0):
        raise ValueError("t must be uniformly sampled")
    if int(pad) != pad or pad < 1:
        raise ValueError(f"pad must be an integer >= 1, got {pad!r}")
    if int(degree) != degree or degree < 0:
        raise ValueError(f"degree must be a non-negative integer, got {degree!r}")
    a = t[0] if after is None else float(after)
    b = t[-1] if before is None else float(before)
    m = (t >= a) & (t <= b)
    if np.count_nonzero(m) < int(degree) + 4:
        raise ValueError("after, before leave too few samples in the window")
    tw, xw = t[m], x[m]
    coef = np.polynomial.polynomial.polyfit(tw - tw[0], xw, int(degree))
    r = xw - np.polynomial.polynomial.polyval(tw - tw[0], coef)
    n = int(pad) * len(r)
    return np.fft.rfftfreq(n, dt.mean()), np.abs(np.fft.rfft(r, n)) * dt.mean()


def dominant_frequency(t, x, *, after: float | None = None, before: float | None = None,
                       degree: int = 2, pad: int = 64) -> float:
    """Frequency of the largest spectral peak of a detrended record [Hz].

    The largest local maximum above 0 Hz of :func:`spectrum`, refined by
    parabolic interpolation of the log-magnitude.  With one or two cycles in
    the window the estimate is coarse: the resolution of the unpadded
    record is ``1 / (before - after)``.

    Parameters
    ----------
    t : array_like, shape (n,)
        Time, t [s], uniformly sampled.
    x : array_like, shape (n,)
        Signal (e.g. displacement [m]).
    after, before : float, optional
        Window, t [s]; default the whole record.
    degree : int
        Degree of the removed trend.
    pad : int
        Zero-padding factor (>= 1).

    Returns
    -------
    float
        Dominant frequency [Hz].

    Raises
    ------
    ValueError
        As :func:`spectrum`, or if the spectrum has no peak above 0 Hz.
    """
    freq, spec = spectrum(t, x, after=after, before=before, degree=degree, pad=pad)
    interior = np.flatnonzero((spec[1:-1] > spec[:-2]) & (spec[1:-1] >= spec[2:])) + 1
    if interior.size == 0:
        raise ValueError("the detrended record has no spectral peak above 0 Hz")
    k = int(interior[np.argmax(spec[interior])])
    y0, y1, y2 = np.log(spec[k - 1: k + 2] + 1e-300)
    den = y0 - 2 * y1 + y2
    shift = 0.5 * (y0 - y2) / den if den != 0 else 0.0
    return float(freq[k] + shift * (freq[1] - freq[0]))


@dataclass(frozen=True)
class SoftTissueVibration:
    """Lower wobbling-mass vibration of one running stance.

    Attributes
    ----------
    shoe : str
        ``"hard"`` or ``"soft"``.
    result : runimpact.SimulationResult
        The stance.
    relative : ndarray
        ``x2 - x1`` [m], the lower wobbling mass relative to the lower rigid mass.
    window : float
        Impact window [s].
    amplitude : float
        Lambda [m] (definition in the module docstring).
    dominant_frequency : float
        Of ``a2 - a1`` over the window [Hz].
    impact_frequency : float
        ``1 / (4 t_p)`` [Hz], NaN without an impact peak.
    impact_time : float
        ``t_p`` [s], NaN without an impact peak.
    peak_relative : float
        ``max |x2 - x1|`` over the window [m].
    """

    shoe: str
    result: SimulationResult
    relative: np.ndarray
    window: float
    amplitude: float
    dominant_frequency: float
    impact_frequency: float
    impact_time: float
    peak_relative: float

    @property
    def t(self) -> np.ndarray:
        """Time from touchdown [s]."""
        return self.result.t


def soft_tissue_vibration(shoe: str = "hard", *, window: float = WINDOW, t_end: float = T_END,
                          dt: float = DT, **overrides) -> SoftTissueVibration:
    """Simulate the LN model and measure its lower soft-tissue vibration.

    Parameters
    ----------
    shoe : {"hard", "soft"}
        LN shoe.
    window : float
        Impact window after touchdown [s].
    t_end : float
        Simulated time [s].
    dt : float
        Output interval [s].
    **overrides
        Parameter values [SI] (e.g. ``c2=200.0``) and ``v0`` [m/s].

    Returns
    -------
    SoftTissueVibration
    """
    window = _positive("window", window)
    if window > t_end:
        raise ValueError(f"window ({window} s) must not exceed t_end ({t_end} s)")
    r = simulate(_model("liu-nigg", shoe=shoe, **overrides), t_end, dt=dt)
    if r.t[-1] < window:
        raise ValueError(f"the stance ended at {r.t[-1]:.3f} s, before the window of {window} s")
    rel = r.displacement("m2") - r.displacement("m1")
    arel = r.acceleration("m2") - r.acceleration("m1")
    amp = metrics.vibration_amplitude(r.t, rel, before=window)
    fdom = dominant_frequency(r.t, arel, before=window, degree=0)
    peak = metrics.impact_peak(r.t, r.grf, rule="simulated")
    tp = float(peak.time) if peak is not None else math.nan
    return SoftTissueVibration(shoe=shoe, result=r, relative=rel, window=window, amplitude=amp,
                               dominant_frequency=fdom, impact_frequency=1.0 / (4.0 * tp),
                               impact_time=tp,
                               peak_relative=float(np.max(np.abs(rel[r.t <= window]))))


class TransmissibilityExplorer:
    """Compute function of the chapter's explorer: platform transmissibility vs k2, c2.

    Every grid point is one linear solve per frequency (no simulation), so
    the grid is computed on demand.

    Parameters
    ----------
    k2 : sequence of float
        Stiffness of the lower wobbling coupling (m1--m2) [kN/m] (the slider's unit).
    c2 : sequence of float
        Damping of the lower wobbling coupling [N s/m].
    f : array_like
        Platform frequencies [Hz].
    f_platform : float
        Platform frequency of the metrics [Hz].
    amplitude : float
        Platform displacement amplitude of the metrics [m].
    """

    #: Names of the metrics returned by :meth:`__call__`, in order.
    METRICS = ("f1 (Hz)", "f2 (Hz)", "f3 (Hz)", "wobbling subsystem f (Hz)",
               "wobbling subsystem ζ (-)", "peak |T| upper rigid m3 (-)", "at (Hz)",
               "m3 acceleration at f_p (g)", "m2 - m1 amplitude at f_p (mm)",
               "load on m3 at f_p (N)")

    def __init__(self, k2=(2.0, 3.0, 4.0, 6.0, 8.0, 10.0, 14.0, 20.0, 30.0),
                 c2=(50.0, 150.0, 300.0, 650.0, 1000.0, 1500.0, 2000.0, 3000.0), *,
                 f=np.geomspace(1.0, 100.0, 161), f_platform: float = 30.0,
                 amplitude: float = 2e-3):
        self.controls = {"k2": [float(v) for v in k2], "c2": [float(v) for v in c2]}
        self.labels = {"k2": "wobbling coupling stiffness k2 (kN/m)",
                       "c2": "wobbling coupling damping c2 (N s/m)"}
        self.f = np.asarray(f, dtype=float)
        self.f_platform = _positive("f_platform", f_platform)
        self.amplitude = _positive("amplitude", amplitude)

    def __len__(self) -> int:
        return len(list(itertools.product(*self.controls.values())))

    def __call__(self, k2: float, c2: float) -> dict:
        """The explorer's data at one grid point.

        Parameters
        ----------
        k2 : float
            Stiffness [kN/m].
        c2 : float
            Damping [N s/m].

        Returns
        -------
        dict
            ``x``: the platform frequency [Hz] (plot it on a log axis); ``curves``: |transmissibility|
            [-]; ``metrics``: :attr:`METRICS`.
        """
        m = platform_model(4, k2=1e3 * float(k2), c2=float(c2))
        T = np.abs(transmissibility(m, self.f, ["m2", "m3", "m4"]))
        Trel = np.abs(transmissibility(m, self.f, "m2", relative_to="m1"))
        md = platform_modes(m)
        sub = wobbling_subsystem(m)
        j = int(np.argmax(T[:, 1]))
        fp = np.array([self.f_platform])
        w2 = (2 * np.pi * self.f_platform) ** 2
        a3 = float(np.abs(transmissibility(m, fp, "m3"))[0]) * w2 * self.amplitude / G
        rel = float(np.abs(transmissibility(m, fp, "m2", relative_to="m1"))[0]) * self.amplitude
        load = float(np.abs(upper_rigid_load(m, fp))[0]) * self.amplitude
        return {
            "x": np.asarray(self.f, dtype=float),
            "curves": {"lower wobbling m2": T[:, 0], "upper rigid m3": T[:, 1],
                       "upper wobbling m4": T[:, 2], "m2 relative to m1": Trel},
            "metrics": dict(zip(self.METRICS, (
                *(float(v) for v in md.frequencies), float(sub.frequencies[0]),
                float(sub.damping_ratios[0]), float(T[j, 1]), float(self.f[j]), a3,
                1e3 * rel, load))),
        }


# ---------------------------------------------------------------------------
# published vs reproduced
# ---------------------------------------------------------------------------


def comparison() -> list:
    """The chapter's published-vs-reproduced rows (:class:`runimpact.book.report.ComparisonRow`).

    The review reports Yue & Mester's results and those of the active
    models without numbers; each row is one of its statements, checked by
    the computations of this module: the platform models' parameters and
    natural frequencies (:func:`platform_modes`), the wobbling-mass claim
    (:func:`wobbling_mass_claim`), the dependence of the soft-tissue
    vibration on the shoe (:func:`soft_tissue_vibration`) and the damping
    of the wobbling subsystem (:func:`wobbling_subsystem`).

    Returns
    -------
    list of ComparisonRow
    """
    from ..book.report import ComparisonRow
    from ..catalogue import model as catalogue_model

    modes4, modes3 = platform_modes(platform_model(4)), platform_modes(platform_model(3))
    claim = wobbling_mass_claim()
    hard, soft = soft_tissue_vibration("hard"), soft_tissue_vibration("soft")
    sub = wobbling_subsystem(catalogue_model("liu-nigg"))
    z_sub = float(sub.damping_ratios[0])
    gain = hard.amplitude / soft.amplitude - 1
    return [
        ComparisonRow("Yue & Mester", "review 2.2.2: the LN parameter values are used",
                      "the LN values", "natural frequencies on the platform "
                      + ", ".join(f"{x:.2f}" for x in modes4.frequencies) + " Hz (four-body), "
                      + ", ".join(f"{x:.2f}" for x in modes3.frequencies) + " Hz (three-body)",
                      "computed", "no published frequency to compare with"),
        ComparisonRow("Yue & Mester", "review 2.2: the upper wobbling mass 'considerably reduces the "
                      "loads sustained by the upper-body rigid mass'", "considerable reduction",
                      f"reduced above {claim.reduced_from:.1f} Hz; ≥ {100 * claim.threshold:.0f} % only at "
                      f"{claim.considerable[0]:.1f}–{claim.considerable[1]:.1f} Hz (at most "
                      f"{100 * claim.max_reduction:.0f} %); {100 * claim.band_reduction[0]:.0f}–"
                      f"{100 * claim.band_reduction[1]:.0f} % at {claim.band[0]:g}–{claim.band[1]:g} Hz",
                      "holds" if claim.holds else "does not hold",
                      f"load: force of k1, c1, k3 on m3; tested over the training band "
                      f"{claim.band[0]:g}–{claim.band[1]:g} Hz"),
        ComparisonRow("Liu & Nigg (passive)", "review 3: a passive model's vibration level changes "
                      "significantly with the footwear", "changes with the shoe",
                      f"Λ = {1e3 * hard.amplitude:.2f} mm hard, {1e3 * soft.amplitude:.2f} mm soft "
                      f"({100 * gain:+.0f} %); dominant frequency {hard.dominant_frequency:.0f} / "
                      f"{soft.dominant_frequency:.0f} Hz", "consistent" if gain > 0.1 else "not shown",
                      f"Λ over the first {1e3 * hard.window:.0f} ms after touchdown, 0.6 m/s"),
        ComparisonRow("Liu & Nigg (passive)", "review 3: soft-tissue vibrations in running are heavily "
                      "damped", "heavily damped",
                      f"lower wobbling subsystem ζ = {z_sub:.2f}", "consistent" if z_sub > 0.5 else "not shown",
                      "overdamped already without muscle tuning" if z_sub > 1 else ""),
    ]
