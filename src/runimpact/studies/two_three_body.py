"""Two- and three-body models of running impact, simulated as published.

The review (Nikooyan & Zadpoor 2011, Tables 1--2, sections 2.2 and 2.2.2)
lists three two-body models -- Mizrahi & Susak (catalogue
``"mizrahi-susak"``), Ozguven & Berme (``"ozguven-berme"``) and Derrick et
al. 2000 (``"derrick"``) -- and two three-body models -- Kim et al.
(``"kim"``) and Yue & Mester's three-body version of the Liu--Nigg model
(``"yue-mester-3"``).  Their printed parameters are incomplete or
inconsistent in four places, and this module holds the computations with
which the book's chapter "Two- and three-body models" shows what each
reading does to the vertical ground reaction force (GRF):

- Mizrahi & Susak: Table 2 puts the larger mass on the ground element,
  against the stated 1:6 lower:upper ratio (masses probably swapped), and
  the OCR of the weight vector ``W`` can be read as ``0`` (no gravity, the
  catalogue's declaration) or as ``[m1 g, m2 g]``.
  :func:`runimpact.models.with_gravity` builds the second reading;
  :func:`mizrahi_readings` simulates all four.
- Ozguven & Berme: ``c1`` is not available.  :func:`damping_from_ratio` is
  the review's eq 10, ``c = 2 zeta k / omega``; :func:`eq10_check` shows
  which ``omega`` reproduces the printed ``c2`` (the uncoupled
  ``sqrt(k2/m2)``), and :func:`ozguven_cases` simulates ``c1`` from a
  damping ratio of the lower body.
- Derrick et al.: :func:`derrick_comparison` against the original's measured
  ranges (:data:`DERRICK_MEASURED`); :func:`derrick_v1_for_impact` is an
  *investigation* (labelled as such): the lower-mass touchdown velocity that
  would put the impact peak in the measured range.
- Kim et al.: the printed ``k1 = 0.05 kN/m`` cannot carry the body
  (:func:`static_compression`); :func:`kim_k1_plausible` is a labelled
  alternative (an assumption, with its justification).
- Yue & Mester: :func:`upper_body_load` compares the three-body model with
  the four-body Liu--Nigg model it simplifies.

Then :func:`first_two_peaks` and :func:`two_peak_map` find where, as a
parameter varies, a model's GRF first shows a distinct impact peak.

Definitions
-----------
Impact peak
    :func:`runimpact.metrics.impact_peak` with ``rule="simulated"`` (simulated
    impact peaks can exceed the active peak, e.g. Ozguven & Berme's stiff
    ground contact), on the analysed window below.  A curve "makes two
    peaks" when it has one.
Active peak
    :func:`runimpact.metrics.active_peak` after that impact peak (the
    global maximum when there is none).
Analysed window
    Both peaks are looked for from touchdown to take-off or, for a passive
    landing that does not take off, to the end of its first bounce
    (:func:`first_bounce_end`: the centre of mass, having moved up, stops
    again); the damped bounces that follow have maxima of their own, which
    would otherwise pass for an active peak after an "impact peak".
Stance time
    Touchdown to take-off, :attr:`runimpact.SimulationResult.stance_time`
    (``None`` when the model does not take off within the simulated time: a
    passive model with gravity and damping landing at 0.6--1 m/s settles on
    the ground instead of bouncing off it).
Force at touchdown
    With a linear ground damper the GRF jumps at touchdown to
    ``c1 v1(0)``; it is reported because for some models it is the largest
    force of the stance (and the maximum loading rate is then a step,
    undefined, so none is reported here).

Units are SI in every function (kg, N/m, N s/m, m/s, s, N); body weights
(BW) are the model's total mass times g = 9.81 m/s^2, also for the models
declared without gravity.

References
----------
- Nikooyan AA, Zadpoor AA (2011). Mass-spring-damper modelling of the human
  body to study running and hopping -- an overview. Proc IMechE Part H
  225:1121--1135.
- Mizrahi J, Susak Z (1982). In-vivo elastic and damping response of the
  human leg to impact forces. J Biomech Eng 104:63--66.
- Ozguven HN, Berme N (1988). An experimental and analytical study of impact
  forces during human jumping. J Biomech 21:1061--1066.
- Derrick TR, Caldwell GE, Hamill J (2000). Modeling the stiffness
  characteristics of the human body while running with various stride
  lengths. J Appl Biomech 16:36--51.
- Kim W, Voloshin AS, Johnson SH (1994). Modeling of heel strike transients
  during running. Hum Mov Sci 13:221--244.
- Yue Z, Mester J (2002). A model analysis of internal loads, energetics,
  and effects of wobbling mass during the whole-body vibration. J Biomech
  35:639--647.
- Miller RH, Hamill J (2009). Computer simulation of the effects of shoe
  cushioning on internal and external loading during running impacts.
  Comput Methods Biomech Biomed Engin 12:481--490 (heel-element stiffness
  of running shoes, 50--400 kN/m).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np
from scipy import optimize

from .. import linear, metrics
from ..catalogue import model as catalogue_model
from ..constants import G
from ..book import scorecard
from ..models import MSDModel, with_gravity
from ..simulate import PhysicsWarning, SimulationResult, simulate, sweep
from ..checks import nonnegative as _nonnegative, positive as _positive

__all__ = [
    "T_END",
    "DT",
    "MODELS",
    "DERRICK_MEASURED",
    "kim_k1_plausible",
    "KIM_K1_PRINTED",
    "KIM_K1_UNIT_SLIP",
    "OZGUVEN_ZETAS",
    "GRFSummary",
    "first_bounce_end",
    "summarize",
    "run",
    "Reading",
    "mizrahi_readings",
    "mass_ratio_check",
    "TABLE2_IDS",
    "ZETA2_ID",
    "table2_statements",
    "damping_from_ratio",
    "modal_frequencies",
    "eq10_check",
    "ozguven_c1",
    "ozguven_cases",
    "derrick_comparison",
    "derrick_v1_for_impact",
    "static_compression",
    "kim_cases",
    "upper_body_load",
    "RATIO",
    "Threshold",
    "first_two_peaks",
    "KINDS",
    "TwoPeakMap",
    "two_peak_map",
    "threshold_by_touchdown",
    "LowestThreshold",
    "lowest_threshold",
    "comparison",
    "prose_values",
]

#: Simulated time after touchdown [s]: long enough for every take-off of the
#: chapter's runs (at most about 0.26 s) and for the active peak of the
#: passive landings that do not take off.
T_END = 0.6
#: Output interval [s] on which peaks are read.
DT = 1e-4

#: The chapter's models, in its order.
MODELS = ("mizrahi-susak", "ozguven-berme", "derrick", "kim", "yue-mester-3")

#: Derrick et al. (2000), measured at the preferred stride length (from the
#: original paper, ten subjects): impact peak [BW], active peak [BW],
#: stance time [s], each as (lowest, highest).
DERRICK_MEASURED: dict[str, tuple[float, float]] = {
    "impact": (1.59, 2.39),
    "active": (2.44, 2.92),
    "stance": (0.228, 0.243),
}

def kim_k1_plausible() -> float:
    """A plausible shoe--ground stiffness for Kim et al.'s model, k1 [N/m].

    An assumption, not a published value of Kim et al.: the "normal"
    heel-element stiffness of running shoes in impact tests (Miller & Hamill
    2009; the middle of target ``mh09.shoe.slopes``, softer / normal /
    harder, read from the targets file), above the ~118 kN/m that the model
    needs, with Kim et al.'s other values, to show an impact peak (the review
    says its parameters were identified from measured heel strikes).
    """
    return float(scorecard.published("mh09.shoe.slopes", si=True)[1])


#: Kim et al.'s k1 as printed (0.05 kN/m), and the same digits read in MN/m [N/m].
KIM_K1_PRINTED = 50.0
KIM_K1_UNIT_SLIP = 50.0e3

#: Damping ratios of the lower body tried for Ozguven & Berme's missing c1 [-].
OZGUVEN_ZETAS = (0.1, 0.3, 0.5)


def _total_mass(m) -> float:
    vals = m.params
    return float(sum(vals[b.mass] for b in m.bodies))


# ---------------------------------------------------------------------------
# summaries of one GRF curve
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class GRFSummary:
    """Measures of one simulated stance (definitions in the module docstring).

    Attributes
    ----------
    label : str
        What was simulated.
    body_weight : float
        Total mass times g, BW [N].
    impact : runimpact.metrics.Peak or None
        Impact peak (time [s], force [N], index), or None.
    active : runimpact.metrics.Peak
        Active peak (time [s], force [N], index).
    stance_time : float or None
        Touchdown to take-off [s]; None without take-off in the simulated time.
    touchdown_force : float
        GRF just after touchdown, F(0) = c1 v1(0) for a linear ground damper [N].
    decelerations : dict
        Body name -> peak deceleration [m/s^2] (positive; upward acceleration
        of a body moving down), :func:`runimpact.metrics.max_deceleration`.
    window : float
        End of the analysed part of the curve [s]: the take-off, or, for a
        run without take-off, the end of the first bounce (module docstring),
        or the end of the run.
    """

    label: str
    body_weight: float
    impact: metrics.Peak | None
    active: metrics.Peak
    stance_time: float | None
    touchdown_force: float
    decelerations: dict = field(default_factory=dict)
    window: float = math.nan

    @property
    def two_peaks(self) -> bool:
        """Whether the curve has an impact peak (then two peaks)."""
        return self.impact is not None

    @property
    def impact_bw(self) -> float:
        """Impact peak [BW] (NaN without one)."""
        return self.impact.value / self.body_weight if self.impact is not None else math.nan

    @property
    def impact_ms(self) -> float:
        """Time of the impact peak after touchdown [ms] (NaN without one)."""
        return 1e3 * self.impact.time if self.impact is not None else math.nan

    @property
    def active_bw(self) -> float:
        """Active peak [BW]."""
        return self.active.value / self.body_weight

    @property
    def active_ms(self) -> float:
        """Time of the active peak after touchdown [ms]."""
        return 1e3 * self.active.time

    @property
    def stance_ms(self) -> float:
        """Stance time [ms] (NaN without take-off)."""
        return 1e3 * self.stance_time if self.stance_time is not None else math.nan

    @property
    def touchdown_bw(self) -> float:
        """GRF just after touchdown [BW]."""
        return self.touchdown_force / self.body_weight

    def deceleration_g(self, body: str) -> float:
        """Peak deceleration of ``body`` in multiples of g [-]."""
        return self.decelerations[body] / G


def _bounce(m: MSDModel, values: Mapping[str, float]) -> tuple[float, float, float]:
    """(total mass [kg], g acting [m/s^2], touchdown velocity of the centre of mass [m/s])."""
    mass = float(sum(values[b.mass] for b in m.bodies))
    g = float(values.get("g", G)) if m.gravity else 0.0
    v0 = sum(values[b.mass] * values[v] for b, v in zip(m.bodies, m.touchdown_velocity)) / mass
    return mass, g, float(v0)


def first_bounce_end(t, f, mass: float, v0: float, *, g: float = G) -> int:
    """Index where the first bounce of a landing ends.

    The centre-of-mass velocity (downward positive) follows from the GRF,
    ``v(t) = v0 + int_0^t (g - F/M) dt`` (trapezoidal rule).  The first
    bounce ends when, after the centre of mass has started to move up
    (``v < 0``), it stops again (``v >= 0``, its highest point): a passive
    model that does not take off then falls back for a second bounce, whose
    maxima are not those of the first stance.  Without such a point (a
    take-off, or a centre of mass still moving) it is the last sample.

    Parameters
    ----------
    t : array_like, shape (n,)
        Time from touchdown [s].
    f : array_like, shape (n,)
        Vertical GRF [N].
    mass : float
        Total mass, M [kg].
    v0 : float
        Downward velocity of the centre of mass at touchdown [m/s].
    g : float, optional
        Gravitational acceleration acting on the model [m/s^2] (0 for a
        model without gravity).

    Returns
    -------
    int
        Index of the last sample of the first bounce.
    """
    t = np.asarray(t, dtype=float)
    f = np.asarray(f, dtype=float)
    mass = _positive("mass", mass)
    a = g - f / mass
    v = v0 + np.concatenate([[0.0], np.cumsum(0.5 * (a[1:] + a[:-1]) * np.diff(t))])
    up = np.flatnonzero(v < 0)
    if up.size == 0:
        return len(t) - 1
    back = np.flatnonzero(v[up[0]:] >= 0)
    return len(t) - 1 if back.size == 0 else int(up[0] + back[0])


def _summary_from_curve(t, f, m, values, label="", stance_time=None, decelerations=None):
    mass, g, v0 = _bounce(m, values)
    end = first_bounce_end(t, f, mass, v0, g=g) if stance_time is None else len(t) - 1
    tw, fw = t[:end + 1], f[:end + 1]
    impact = metrics.impact_peak(tw, fw, rule="simulated")
    active = metrics.active_peak(tw, fw, impact=impact)
    return GRFSummary(label=label, body_weight=mass * G, impact=impact, active=active,
                      stance_time=stance_time, touchdown_force=float(f[0]),
                      decelerations=dict(decelerations or {}), window=float(tw[-1]))


def summarize(result: SimulationResult, label: str | None = None) -> GRFSummary:
    """Measures of a simulated stance (module docstring).

    Parameters
    ----------
    result : runimpact.SimulationResult
        A run of an :class:`~runimpact.models.MSDModel` from touchdown.
    label : str, optional
        Name of the run (default: the model's title).

    Returns
    -------
    GRFSummary
    """
    dec = {b: metrics.max_deceleration(result.t, result.acceleration(b)).value
           for b in result.body_names}
    return _summary_from_curve(result.t, result.grf, result.model, result.model.values(),
                               label if label is not None else result.model.title,
                               result.stance_time, dec)


def run(m: MSDModel, label: str | None = None, *, t_end: float = T_END,
        dt: float = DT) -> tuple[SimulationResult, GRFSummary]:
    """Simulate ``m`` from touchdown and summarise its GRF.

    Parameters
    ----------
    m : runimpact.models.MSDModel
        The model, with every parameter value given.
    label : str, optional
        Name of the run (default: the model's title).
    t_end : float, optional
        Simulated time [s] (the run stops at take-off).
    dt : float, optional
        Output interval [s].

    Returns
    -------
    (runimpact.SimulationResult, GRFSummary)
    """
    r = simulate(m, t_end, dt=dt)
    return r, summarize(r, label)


# ---------------------------------------------------------------------------
# Mizrahi & Susak: masses and gravity
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Reading:
    """One reading of Mizrahi & Susak's printed model.

    Attributes
    ----------
    label : str
        E.g. ``"swapped masses, with gravity"``.
    masses : str
        ``"printed"`` (the larger mass on the ground element, as Table 2) or
        ``"swapped"`` (the smaller mass on the ground element: the stated 1:6
        lower:upper ratio).
    gravity : bool
        Whether the weights act (``W = [m1 g, m2 g]``) or not (``W = 0``).
    model : runimpact.models.MSDModel
    result : runimpact.SimulationResult
    summary : GRFSummary
    """

    label: str
    masses: str
    gravity: bool
    model: MSDModel
    result: SimulationResult
    summary: GRFSummary


def mizrahi_readings(subject: str = "A", *, t_end: float = T_END, dt: float = DT,
                     **overrides) -> list[Reading]:
    """Simulate the four readings of Mizrahi & Susak's model for one subject.

    Masses printed or swapped, times gravity off (the catalogue's
    declaration) or on (:func:`runimpact.models.with_gravity`).

    Parameters
    ----------
    subject : {'A', 'B'}
        The review's subject (Table 2).
    t_end, dt : float, optional
        Simulated time and output interval [s].
    **overrides
        Further parameter values in SI units (e.g. ``v1_0=1.5`` [m/s]),
        applied to every reading.

    Returns
    -------
    list of Reading
        In the order printed/no gravity, printed/gravity, swapped/no
        gravity, swapped/gravity.
    """
    base = catalogue_model("mizrahi-susak", subject=subject, **overrides)
    p = base.params
    out = []
    for masses in ("printed", "swapped"):
        m = base if masses == "printed" else base.with_params(m1=p["m2"], m2=p["m1"])
        for gravity in (False, True):
            mm = with_gravity(m, gravity)
            label = (f"{masses} masses (m1 = {mm.params['m1']:g} kg on the ground), "
                     + ("with gravity" if gravity else "no gravity"))
            r, s = run(mm, label, t_end=t_end, dt=dt)
            out.append(Reading(label, masses, gravity, mm, r, s))
    return out


#: Targets of the review's section 2.2.2 on Table 2 (project targets file), by model.
TABLE2_IDS = {"ozguven-berme": ("review.ozguven.mass_ratio", "review.ozguven.mean_mass"),
              "derrick": ("review.derrick.lower_share", "review.derrick.body_mass"),
              "kim": ("review.kim.total_mass",)}
#: Target of the damping ratio of Özgüven & Berme's second mode (eq 10).
ZETA2_ID = "review.ozguven.zeta2"


def mass_ratio_check() -> list[dict]:
    """The review's stated mass ratios and totals against its Table 2.

    Section 2.2.2 states: Mizrahi & Susak a 1:6 lower:upper ratio;
    Ozguven & Berme a ratio 0.19 of m1 to m2 and an average mass of
    75.5 kg; Derrick et al. a lower mass of 20 % of 76 kg; Kim et al. a total
    of about 55 kg.  All but the 1:6 are read from the targets table
    (:data:`TABLE2_IDS`).

    Returns
    -------
    list of dict
        One per statement: ``model``, ``statement``, ``stated`` (number),
        ``printed`` (the same quantity from the catalogue's Table 2 values),
        ``agrees`` (within the printed rounding: 5 % for the "about"/"≈"
        statements, 2 % otherwise) and ``note``.
    """
    rows = []
    for subject in ("A", "B"):
        p = catalogue_model("mizrahi-susak", subject=subject).params
        ratio = p["m1"] / p["m2"]
        rows.append(dict(model="mizrahi-susak", statement=f"subject {subject}: lower:upper = 1:6",
                         stated=1 / 6, printed=ratio, agrees=abs(ratio * 6 - 1) < 0.05,
                         note=f"m1/m2 = {p['m1']:g}/{p['m2']:g} on the ground element; swapped, "
                              f"m2/m1 = {p['m2'] / p['m1']:.3f} = 1/{p['m1'] / p['m2']:.1f}"))
    pub = {i: float(scorecard.published(i)) for ids in TABLE2_IDS.values() for i in ids}
    ratio, mean = (pub[i] for i in TABLE2_IDS["ozguven-berme"])
    p = catalogue_model("ozguven-berme").params
    rows.append(dict(model="ozguven-berme", statement=f"m1/m2 = {ratio:g}", stated=ratio,
                     printed=p["m1"] / p["m2"], agrees=abs(p["m1"] / p["m2"] / ratio - 1) < 0.02,
                     note="m1 is the lower body (on the ground element)"))
    rows.append(dict(model="ozguven-berme", statement=f"average mass {mean:g} kg", stated=mean,
                     printed=p["m1"] + p["m2"], agrees=abs(p["m1"] + p["m2"] - mean) < 0.02 * mean,
                     note="m1 + m2"))
    share, body = (pub[i] for i in TABLE2_IDS["derrick"])
    p = catalogue_model("derrick").params
    rows.append(dict(model="derrick", statement=f"m1 = {share:g} % of {body:g} kg", stated=share / 100 * body,
                     printed=p["m1"], agrees=abs(p["m1"] / (share / 100 * body) - 1) < 0.02,
                     note=f"m1 + m2 = {p['m1'] + p['m2']:g} kg; m1 printed rounded to {p['m1']:g} kg"))
    (total_pub,) = (pub[i] for i in TABLE2_IDS["kim"])
    p = catalogue_model("kim").params
    total = p["m1"] + p["m2"] + p["m3"]
    rows.append(dict(model="kim", statement=f"total mass about {total_pub:g} kg", stated=total_pub,
                     printed=total, agrees=abs(total / total_pub - 1) < 0.05, note="m1 + m2 + m3"))
    return rows


@scorecard.reproduces(*TABLE2_IDS["ozguven-berme"], ZETA2_ID, *TABLE2_IDS["derrick"],
                      *TABLE2_IDS["kim"], chapter="two-three-body")
def table2_statements() -> dict:
    """The review's section 2.2.2 statements recomputed from its Table 2 (the catalogue's values).

    Printed arithmetic, so the tolerance is the printed precision alone
    (``rtol = 0``): Özgüven & Berme's m1/m2 [-] and m1 + m2 [kg], the damping
    ratio that eq (10) with the uncoupled frequency sqrt(k2/m2) gives for the
    printed c2, c2 / (2 sqrt(k2 m2)) [-] (:func:`eq10_check`); Derrick et
    al.'s 100 m1/(m1 + m2) [%] and m1 + m2 [kg]; Kim et al.'s m1 + m2 + m3
    [kg].  Mizrahi & Susak's 1:6 is an erratum of the review's text
    (:func:`runimpact.book.errata.errata`), not a number of the table.

    Returns
    -------
    dict of str to runimpact.book.scorecard.Outcome
    """
    Outcome = scorecard.Outcome
    po = catalogue_model("ozguven-berme").params
    pd = catalogue_model("derrick").params
    pk = catalogue_model("kim").params
    zeta2 = po["c2"] / (2.0 * math.sqrt(po["k2"] * po["m2"]))
    ratio_id, mean_id = TABLE2_IDS["ozguven-berme"]
    share_id, body_id = TABLE2_IDS["derrick"]
    (kim_id,) = TABLE2_IDS["kim"]
    return {
        ratio_id: Outcome(po["m1"] / po["m2"], f"Table 2: m1/m2 = {po['m1']:g}/{po['m2']:g}, m1 the "
                          "lower body on the ground spring; printed precision.", rtol=0.0),
        mean_id: Outcome(po["m1"] + po["m2"], f"Table 2: m1 + m2 = {po['m1']:g} + {po['m2']:g} kg; "
                         "printed precision.", rtol=0.0),
        ZETA2_ID: Outcome(zeta2, f"Eq (10) c2 = 2 ζ2 k2/ω2 solved for ζ2 with Table 2's c2 = "
                          f"{po['c2'] / 1e3:g} kN s/m, k2 = {po['k2'] / 1e3:g} kN/m, m2 = {po['m2']:g} kg "
                          "and the uncoupled ω2 = √(k2/m2); a coupled mode of the two-body model "
                          "would give another ratio (the chapter's eq 10 table); printed precision.",
                          rtol=0.0),
        share_id: Outcome(100.0 * pd["m1"] / (pd["m1"] + pd["m2"]),
                          f"Table 2: 100 m1/(m1 + m2) with m1 = {pd['m1']:g}, m2 = {pd['m2']:g} kg; "
                          "printed precision.", rtol=0.0),
        body_id: Outcome(pd["m1"] + pd["m2"], f"Table 2: m1 + m2 = {pd['m1']:g} + {pd['m2']:g} kg; "
                         "printed precision.", rtol=0.0),
        kim_id: Outcome(pk["m1"] + pk["m2"] + pk["m3"], f"Table 2: m1 + m2 + m3 = {pk['m1']:g} + "
                        f"{pk['m2']:g} + {pk['m3']:g} kg ('about'); printed precision.", rtol=0.0),
    }


# ---------------------------------------------------------------------------
# Ozguven & Berme: the missing c1
# ---------------------------------------------------------------------------


def damping_from_ratio(zeta: float, k: float, m: float) -> float:
    """Damping coefficient from a damping ratio, the review's eq 10.

    .. math:: c = \\frac{2 \\zeta k}{\\omega}, \\qquad \\omega = \\sqrt{k/m},

    i.e. ``c = 2 zeta sqrt(k m)`` (``zeta`` times the critical damping of
    the mass ``m`` on the spring ``k``).  :func:`eq10_check` shows that this
    ``omega`` (not a mode of the coupled model) reproduces the printed c2.

    Parameters
    ----------
    zeta : float
        Damping ratio, zeta [-] (>= 0).
    k : float
        Stiffness, k [N/m] (> 0).
    m : float
        Mass, m [kg] (> 0).

    Returns
    -------
    float
        Damping coefficient, c [N s/m].
    """
    zeta = _nonnegative("zeta", zeta)
    k = _positive("k", k)
    m = _positive("m", m)
    return 2.0 * zeta * k / math.sqrt(k / m)


def modal_frequencies(m: MSDModel) -> np.ndarray:
    """Undamped natural frequencies of a linear model in stance [rad/s].

    ``2 pi`` times :attr:`runimpact.linear.Modes.frequencies`: the
    generalised eigenvalues of ``K`` and ``M`` at the model's parameter
    values.  Linear ground contacts appear in ``K``; a nonlinear one does
    not, so such a model floats freely and its lowest frequency is zero.

    Parameters
    ----------
    m : runimpact.models.MSDModel
        The model, with every parameter of ``M`` and ``K`` given.

    Returns
    -------
    numpy.ndarray
        Angular frequencies omega_i [rad/s], ascending.

    Raises
    ------
    ValueError
        For a parameter without a value (named), as
        :func:`runimpact.linear.matrices`.
    """
    return 2.0 * math.pi * np.asarray(linear.modes(m).frequencies, dtype=float)


def eq10_check(zeta2: float | None = None) -> dict:
    """Which frequency in eq 10 gives Ozguven & Berme's printed c2 = 0.84 kN s/m.

    Parameters
    ----------
    zeta2 : float, optional
        Damping ratio of the second mode [-]; default the review's
        (target ``review.ozguven.zeta2``, read from the targets table).

    Returns
    -------
    dict
        ``printed`` c2 [N s/m]; ``uncoupled``: c2 from eq 10 with
        ``omega = sqrt(k2/m2)`` [N s/m]; ``modes``: c2 with each natural
        frequency of the coupled model [N s/m]; ``omegas``: those
        frequencies [rad/s]; ``omega_uncoupled`` [rad/s].
    """
    if zeta2 is None:
        zeta2 = float(scorecard.published(ZETA2_ID))
    m = catalogue_model("ozguven-berme", c1=0.0)
    p = m.params
    w = modal_frequencies(m)
    return {"printed": p["c2"],
            "uncoupled": damping_from_ratio(zeta2, p["k2"], p["m2"]),
            "omega_uncoupled": math.sqrt(p["k2"] / p["m2"]),
            "omegas": w,
            "modes": 2.0 * zeta2 * p["k2"] / w}


def ozguven_c1(zeta1: float) -> float:
    """Ozguven & Berme's c1 from a damping ratio of the lower body [N s/m].

    Eq 10 applied as for c2 (:func:`eq10_check`): ``c1 = 2 zeta1 k1 /
    omega1`` with ``omega1 = sqrt(k1/m1)``.

    Parameters
    ----------
    zeta1 : float
        Damping ratio [-].

    Returns
    -------
    float
        c1 [N s/m].
    """
    p = catalogue_model("ozguven-berme", c1=0.0).params
    return damping_from_ratio(zeta1, p["k1"], p["m1"])


def ozguven_cases(zetas: Sequence[float] = OZGUVEN_ZETAS, *, t_end: float = T_END,
                  dt: float = DT) -> list[tuple[float, float, SimulationResult, GRFSummary]]:
    """Simulate Ozguven & Berme's model with c1 from each damping ratio.

    Parameters
    ----------
    zetas : sequence of float, optional
        Damping ratios of the lower body [-].
    t_end, dt : float, optional
        Simulated time and output interval [s].

    Returns
    -------
    list of (zeta, c1 [N s/m], SimulationResult, GRFSummary)
    """
    out = []
    for z in zetas:
        c1 = ozguven_c1(z)
        r, s = run(catalogue_model("ozguven-berme", c1=c1),
                   f"zeta1 = {z:g} (c1 = {c1:.0f} N s/m)", t_end=t_end, dt=dt)
        out.append((float(z), c1, r, s))
    return out


# ---------------------------------------------------------------------------
# Derrick et al.: the measured ranges
# ---------------------------------------------------------------------------


def derrick_comparison(m: MSDModel | None = None, *, t_end: float = T_END,
                       dt: float = DT) -> tuple[GRFSummary, list[dict]]:
    """Derrick et al.'s model against the original's measured ranges.

    Parameters
    ----------
    m : runimpact.models.MSDModel, optional
        The model (default: the catalogue's ``"derrick"``, as published).
    t_end, dt : float, optional
        Simulated time and output interval [s].

    Returns
    -------
    summary : GRFSummary
    rows : list of dict
        For impact peak [BW], active peak [BW] and stance time [ms]:
        ``quantity``, ``low``, ``high`` (measured), ``model`` (simulated;
        NaN when absent) and ``inside`` (bool).
    """
    m = catalogue_model("derrick") if m is None else m
    _, s = run(m, t_end=t_end, dt=dt)
    rows = []
    for key, name, value, scale in (("impact", "impact peak (BW)", s.impact_bw, 1.0),
                                    ("active", "active peak (BW)", s.active_bw, 1.0),
                                    ("stance", "stance time (ms)", s.stance_ms, 1e3)):
        lo, hi = (scale * v for v in DERRICK_MEASURED[key])
        rows.append(dict(quantity=name, low=lo, high=hi, model=value,
                         inside=bool(math.isfinite(value) and lo <= value <= hi)))
    return s, rows


def derrick_v1_for_impact(target_bw: float, *, lo: float = 0.8, hi: float = 3.0,
                          xtol: float = 1e-4, dt: float = DT, **overrides) -> float:
    """Lower-mass touchdown velocity giving a target impact peak (investigation).

    Not a reproduction: every other value is Derrick et al.'s, and v1(0) is
    solved for (``scipy.optimize.brentq``) so that the impact peak equals
    ``target_bw``.

    Parameters
    ----------
    target_bw : float
        Impact peak [BW].
    lo, hi : float, optional
        Bracket of v1(0) [m/s], downward; the impact peak must exist over it.
    xtol : float, optional
        Tolerance on v1(0) [m/s].
    dt : float, optional
        Output interval [s].
    **overrides
        Further parameter values (SI units), e.g. ``v2_0``.

    Returns
    -------
    float
        v1(0) [m/s].

    Raises
    ------
    ValueError
        If the target is not bracketed by [lo, hi], or the impact peak
        vanishes inside the bracket.
    """
    target_bw = _positive("target_bw", target_bw)

    def impact(v1):
        _, s = run(catalogue_model("derrick", v1_0=v1, **overrides), dt=dt)
        if s.impact is None:
            raise ValueError(f"no impact peak at v1_0 = {v1:g} m/s: choose another bracket")
        return s.impact_bw - target_bw

    flo, fhi = impact(lo), impact(hi)
    if flo * fhi > 0:
        raise ValueError(f"target_bw = {target_bw:g} BW is not bracketed by v1_0 in "
                         f"[{lo:g}, {hi:g}] m/s (impact {flo + target_bw:.3g}-{fhi + target_bw:.3g} BW)")
    return float(optimize.brentq(impact, lo, hi, xtol=xtol))


# ---------------------------------------------------------------------------
# Kim et al.: k1
# ---------------------------------------------------------------------------


def static_compression(m: MSDModel, element: str = "k1") -> float:
    """Static compression of a linear ground spring under the whole body [m].

    In a chain on one ground spring, the spring carries the total weight at
    rest: ``x = (sum m_i) g / k1``.

    Parameters
    ----------
    m : runimpact.models.MSDModel
    element : str, optional
        Name of the ground stiffness parameter [N/m].

    Returns
    -------
    float
        Compression [m].
    """
    k = _positive(element, m.params[element])
    return _total_mass(m) * m.params.get("g", G) / k


def kim_cases(k1_values: Sequence[float] | None = None, *, t_end: float = T_END,
              dt: float = DT) -> list[tuple[float, SimulationResult, GRFSummary]]:
    """Simulate Kim et al.'s model with each ground stiffness k1.

    Parameters
    ----------
    k1_values : sequence of float, optional
        k1 [N/m]; default the printed 50 N/m, the same digits in MN/m
        (50 kN/m) and :func:`kim_k1_plausible`.
    t_end, dt : float, optional
        Simulated time and output interval [s].

    Returns
    -------
    list of (k1 [N/m], SimulationResult, GRFSummary)
    """
    if k1_values is None:
        k1_values = (KIM_K1_PRINTED, KIM_K1_UNIT_SLIP, kim_k1_plausible())
    out = []
    for k1 in k1_values:
        r, s = run(catalogue_model("kim", k1=float(k1)), f"k1 = {k1 / 1e3:g} kN/m",
                   t_end=t_end, dt=dt)
        out.append((float(k1), r, s))
    return out


# ---------------------------------------------------------------------------
# Yue & Mester three-body vs Liu & Nigg four-body
# ---------------------------------------------------------------------------


def upper_body_load(shoe: str = "hard", *, t_end: float = 0.3, dt: float = DT) -> dict:
    """The upper-body rigid mass with and without an upper wobbling mass.

    Yue & Mester's three-body model (``"yue-mester-3"``) lumps the LN upper
    rigid and wobbling masses into one rigid mass; the review says the
    wobbling mass "considerably reduces the loads sustained by the
    upper-body rigid mass" (from a vibration study).  Here both models land
    with the LN shoe at the catalogue's 0.6 m/s.

    Parameters
    ----------
    shoe : {'hard', 'soft'}
        LN shoe.
    t_end, dt : float, optional
        Simulated time and output interval [s].

    Returns
    -------
    dict
        ``"yue-mester-3"`` and ``"liu-nigg"`` -> dict with ``summary``
        (GRFSummary), ``result``, ``force`` (peak force the lower body
        exerts on the upper rigid mass through k1, c1 and k3 [N]),
        ``force_time`` [s] and ``deceleration`` (peak deceleration of the
        upper rigid mass m3 [m/s^2]).
    """
    out = {}
    for name in ("yue-mester-3", "liu-nigg"):
        r, s = run(catalogue_model(name, shoe=shoe), t_end=t_end, dt=dt)
        f = r.forces["spring_k1"] + r.forces["damper_c1"] + r.forces["spring_k3"]
        i = int(np.argmax(f))
        out[name] = {"summary": s, "result": r, "force": float(f[i]), "force_time": float(r.t[i]),
                     "deceleration": s.decelerations["m3"]}
    return out


# ---------------------------------------------------------------------------
# where two peaks appear
# ---------------------------------------------------------------------------

#: Pseudo-parameter of a two-body model: lower mass over total mass, m1/(m1+m2) [-].
RATIO = "ratio"


def _grid(m: MSDModel, param: str, values) -> dict:
    """Parameter arrays for ``sweep``: ``param`` may be :data:`RATIO`."""
    values = np.atleast_1d(np.asarray(values, dtype=float))
    if param == RATIO:
        if [b.name for b in m.bodies] != ["m1", "m2"]:
            raise ValueError(f"param {RATIO!r} needs a two-body model (m1, m2), got {m.name!r}")
        if np.any((values <= 0) | (values >= 1)):
            raise ValueError(f"{RATIO} values must lie in (0, 1), got {values}")
        total = m.params["m1"] + m.params["m2"]
        return {"m1": values * total, "m2": (1.0 - values) * total}
    m.parameter(param)                          # KeyError naming the parameter
    return {param: values}


def _point_model(m: MSDModel, params: Mapping[str, float]) -> MSDModel:
    kw = {}
    for k, v in params.items():
        kw.update({n: float(a[0]) for n, a in _grid(m, k, [v]).items()})
    return m.with_params(**kw)


@dataclass(frozen=True)
class Threshold:
    """Where a model first makes two peaks as one parameter varies.

    Attributes
    ----------
    param : str
        The varied parameter (a model parameter in SI units, or ``"ratio"``,
        the lower mass over the total mass [-]).
    value : float or None
        Threshold: the smallest value (largest when scanning downward) with
        an impact peak, bisected to ``xtol``; None if no value of the scan
        has one.
    bracket : (float, float) or None
        Last value without and first value with an impact peak after
        bisection.
    scan : numpy.ndarray
        Values of the coarse scan.
    has_peak : numpy.ndarray of bool
        Whether each scanned value gives an impact peak.
    at_bound : bool
        True when the first scanned value already has an impact peak (the
        threshold lies outside the scan).
    """

    param: str
    value: float | None
    bracket: tuple | None
    scan: np.ndarray
    has_peak: np.ndarray
    at_bound: bool = False


def _has_impact(t, f, m, values, took_off) -> bool:
    return _summary_from_curve(t, f, m, values, stance_time=t[-1] if took_off else None).two_peaks


def _run_values(m: MSDModel, grid: Mapping[str, np.ndarray], i: int) -> dict:
    """Parameter values of run ``i`` of a sweep of ``m`` over ``grid``."""
    vals = m.values() if all(v is not None for v in m.params.values()) else dict(m.params)
    return {**vals, **{k: float(a[i]) for k, a in grid.items()}}


def first_two_peaks(m: MSDModel, param: str, lo: float, hi: float, *, n: int = 25,
                    log: bool = False, increasing: bool = True, xtol: float = 1e-3,
                    t_end: float = T_END, dt: float = DT, **fixed) -> Threshold:
    """Find where the GRF first shows a distinct impact peak as ``param`` varies.

    A coarse scan of ``n`` values from ``lo`` to ``hi`` (one
    :func:`runimpact.sweep`) finds the first value with an impact peak
    (module docstring); the interval between it and the previous value is
    then bisected with :func:`runimpact.simulate` to the relative tolerance
    ``xtol``.  The threshold is the first crossing met in the scan's
    direction; the scan's ``has_peak`` shows whether the peak later
    disappears again.

    Parameters
    ----------
    m : runimpact.models.MSDModel
        Model with every other value given.
    param : str
        A parameter name (SI units) or ``"ratio"`` (lower mass over total
        mass of a two-body model, total mass kept) [-].
    lo, hi : float
        Scan range (``lo < hi``), in the parameter's unit.
    n : int, optional
        Number of scanned values (>= 2).
    log : bool, optional
        Space the scan geometrically.
    increasing : bool, optional
        Scan from ``lo`` up (default) or from ``hi`` down.
    xtol : float, optional
        Relative width of the final bracket [-].
    t_end, dt : float, optional
        Simulated time and output interval [s].
    **fixed
        Other parameter values (SI units, or ``ratio``) held fixed.

    Returns
    -------
    Threshold

    Raises
    ------
    ValueError
        For a bad range, ``n`` or ``xtol``, or an unknown parameter.
    """
    lo, hi = float(lo), float(hi)
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise ValueError(f"lo and hi must be finite with lo < hi, got {lo!r}, {hi!r}")
    if int(n) < 2:
        raise ValueError(f"n must be at least 2, got {n!r}")
    xtol = _positive("xtol", xtol)
    if log and lo <= 0:
        raise ValueError(f"lo must be positive for a geometric scan, got {lo!r}")
    base = _point_model(m, fixed) if fixed else m
    values = np.geomspace(lo, hi, int(n)) if log else np.linspace(lo, hi, int(n))
    if not increasing:
        values = values[::-1]
    grid = _grid(base, param, values)
    sw = sweep(base, grid, t_end, dt=dt)
    has = np.array([_has_impact(*sw.curve(i), base, _run_values(base, grid, i), sw.status[i] == 1)
                    for i in range(len(sw))], dtype=bool)
    hits = np.flatnonzero(has)
    if hits.size == 0:
        return Threshold(param, None, None, values, has)
    i = int(hits[0])
    if i == 0:
        return Threshold(param, float(values[0]), None, values, has, at_bound=True)
    a, b = float(values[i - 1]), float(values[i])          # a: no peak, b: peak

    def peak_at(x):
        mx = _point_model(base, {param: x})
        r = simulate(mx, t_end, dt=dt)
        return _has_impact(r.t, r.grf, mx, mx.values(), r.status == 1)

    while abs(b - a) > xtol * max(abs(a), abs(b)):
        mid = math.sqrt(a * b) if log else 0.5 * (a + b)
        if peak_at(mid):
            b = mid
        else:
            a = mid
    return Threshold(param, b, (a, b), values, has)


def threshold_by_touchdown(m: MSDModel, param: str, lo: float, hi: float,
                           velocities: Sequence[float], *, n: int = 25, log: bool = True,
                           xtol: float = 1e-3, t_end: float = T_END, dt: float = DT) -> list:
    """:func:`first_two_peaks` for several touchdown velocities of the whole body.

    Every body of ``m`` starts at the same downward velocity ``v`` (the
    assumption of the catalogue's Kim et al. and Mizrahi & Susak models,
    whose papers' velocities are not in the review).

    Parameters
    ----------
    m : runimpact.models.MSDModel
    param : str
        The varied parameter (SI units).
    lo, hi : float
        Scan range of ``param``.
    velocities : sequence of float
        Touchdown velocities, downward positive [m/s].
    n, log, xtol, t_end, dt
        As :func:`first_two_peaks`.

    Returns
    -------
    list of (float, Threshold)
        ``(v, threshold)`` for each velocity.
    """
    vs = [float(v) for v in velocities]
    if not vs or any(not math.isfinite(v) or v <= 0 for v in vs):
        raise ValueError(f"velocities must be positive and finite, got {velocities!r}")
    out = []
    for v in vs:
        mv = m.with_params(**{name: v for name in m.touchdown_velocity})
        out.append((v, first_two_peaks(mv, param, lo, hi, n=n, log=log, xtol=xtol,
                                       t_end=t_end, dt=dt)))
    return out


#: Meaning of :attr:`TwoPeakMap.kind`.
KINDS = {0: "one peak", 1: "impact peak below the active peak", 2: "impact peak above the active peak",
         3: "lower mass bounces off the ground"}


@dataclass(frozen=True)
class TwoPeakMap:
    """Impact peaks over a grid of two parameters.

    Attributes
    ----------
    x_param, y_param : str
        Parameter names (``"ratio"`` or a model parameter, SI units).
    x, y : numpy.ndarray
        Grid values (``x`` along the columns, ``y`` along the rows).
    kind : numpy.ndarray of int, shape (len(y), len(x))
        0 no impact peak, 1 impact peak below the active peak, 2 impact peak
        above it, 3 the lower mass bounces off the ground: the GRF returns
        to zero within :data:`runimpact.metrics.IMPACT_MAX_TIME` (0.1 s) of
        touchdown and the run stops there (:data:`KINDS`).
    impact_bw, active_bw : numpy.ndarray
        Impact peak (NaN where none) and active peak [BW].
    impact_ms : numpy.ndarray
        Time of the impact peak [ms] (NaN where none).
    """

    x_param: str
    y_param: str
    x: np.ndarray
    y: np.ndarray
    kind: np.ndarray
    impact_bw: np.ndarray
    active_bw: np.ndarray
    impact_ms: np.ndarray

    def first_x(self) -> np.ndarray:
        """For each row, the first grid x with an impact peak (NaN if none)."""
        out = np.full(len(self.y), np.nan)
        for j in range(len(self.y)):
            hit = np.flatnonzero((self.kind[j] == 1) | (self.kind[j] == 2))
            if hit.size:
                out[j] = self.x[hit[0]]
        return out


def two_peak_map(m: MSDModel, x_param: str, x_values, y_param: str, y_values, *,
                 t_end: float = T_END, dt: float = DT) -> TwoPeakMap:
    """Classify the GRF on a grid of two parameters (one :func:`runimpact.sweep`).

    Parameters
    ----------
    m : runimpact.models.MSDModel
    x_param, y_param : str
        Parameter names (SI units) or ``"ratio"`` (two-body models).
    x_values, y_values : array_like
        Grid values.
    t_end, dt : float, optional
        Simulated time and output interval [s].

    Returns
    -------
    TwoPeakMap
    """
    x = np.asarray(x_values, dtype=float)
    y = np.asarray(y_values, dtype=float)
    if x.ndim != 1 or y.ndim != 1 or x.size == 0 or y.size == 0:
        raise ValueError("x_values and y_values must be non-empty 1-D arrays")
    if x_param == y_param:
        raise ValueError(f"x_param and y_param must differ, both are {x_param!r}")
    Y, X = np.meshgrid(y, x, indexing="ij")
    grid = {**_grid(m, x_param, X.ravel()), **_grid(m, y_param, Y.ravel())}
    sw = sweep(m, grid, t_end, dt=dt)
    kind = np.zeros(len(sw), dtype=int)
    imp = np.full(len(sw), np.nan)
    ims = np.full(len(sw), np.nan)
    act = np.full(len(sw), np.nan)
    for i in range(len(sw)):
        t, f = sw.curve(i)
        took_off = sw.status[i] == 1
        s = _summary_from_curve(t, f, m, _run_values(m, grid, i), stance_time=t[-1] if took_off else None)
        act[i] = s.active_bw
        if took_off and t[-1] - t[0] < metrics.IMPACT_MAX_TIME:
            kind[i] = 3
        elif s.impact is not None:
            imp[i], ims[i] = s.impact_bw, s.impact_ms
            kind[i] = 1 if s.impact.value < s.active.value else 2
    shape = Y.shape
    return TwoPeakMap(x_param, y_param, x, y, kind.reshape(shape), imp.reshape(shape),
                      act.reshape(shape), ims.reshape(shape))


@dataclass(frozen=True)
class LowestThreshold:
    """The smallest ``x`` at which a model makes two peaks, over a range of ``y``.

    Attributes
    ----------
    x_param, y_param : str
        Parameter names (SI units, or ``"ratio"`` [-]).
    y : float
        The row of the smallest threshold (on the refined grid).
    threshold : Threshold
        :func:`first_two_peaks` in ``x`` at that ``y``, bisected.
    coarse : TwoPeakMap
        The map over every ``y`` that located the minimum.
    fine : TwoPeakMap
        The refined map around it (rows ``y_step`` apart).
    lost_above : float or None
        At that ``y``, the first ``x`` of the coarse map above the threshold
        whose curve has no impact peak again (the condition is not monotonic
        in ``x``: on a stiff ground element the lower mass bounces off); None
        if the peak persists to the end of the map.
    """

    x_param: str
    y_param: str
    y: float
    threshold: Threshold
    coarse: TwoPeakMap
    fine: TwoPeakMap
    lost_above: float | None

    @property
    def x(self) -> float:
        """The smallest threshold [unit of ``x_param``]."""
        return self.threshold.value


def lowest_threshold(m: MSDModel, x_param: str, x_lo: float, x_hi: float, y_param: str,
                     y_values, *, n: int = 120, y_step: float | None = None, n_fine: int = 120,
                     xtol: float = 1e-3, t_end: float = T_END, dt: float = DT) -> LowestThreshold:
    """Find the smallest ``x`` (over every ``y``) at which the GRF makes two peaks.

    Three steps: a map over ``y_values`` and ``n`` geometrically spaced ``x``
    (:func:`two_peak_map`) locates the row with the smallest first two-peak
    ``x``; a second map, on rows ``y_step`` apart within one coarse row of it
    and ``n_fine`` values of ``x`` within one coarse ``x`` step of it, refines
    the row; :func:`first_two_peaks` then bisects ``x`` on that row.  The
    threshold curve has a kink at its minimum, so a coarse grid misses it
    by one grid step in ``x``.

    Parameters
    ----------
    m : runimpact.models.MSDModel
    x_param, y_param : str
        Parameter names (SI units) or ``"ratio"`` [-].
    x_lo, x_hi : float
        Range of ``x`` (positive, ``x_lo < x_hi``), its unit.
    y_values : array_like
        Coarse rows (increasing).
    n, n_fine : int, optional
        Values of ``x`` in the coarse and the fine map.
    y_step : float, optional
        Spacing of the fine rows (default a quarter of the coarse spacing).
    xtol : float, optional
        Relative width of the final bracket in ``x`` [-].
    t_end, dt : float, optional
        Simulated time and output interval [s].

    Returns
    -------
    LowestThreshold

    Raises
    ------
    ValueError
        For a bad range, or when no point of the coarse map makes two peaks.
    """
    x_lo, x_hi = float(x_lo), float(x_hi)
    if not (0 < x_lo < x_hi and math.isfinite(x_hi)):
        raise ValueError(f"x_lo and x_hi must be positive and finite with x_lo < x_hi, "
                         f"got {x_lo!r}, {x_hi!r}")
    y = np.asarray(y_values, dtype=float)
    if y.ndim != 1 or y.size < 2 or np.any(np.diff(y) <= 0):
        raise ValueError("y_values must be at least two increasing values")
    xs = np.geomspace(x_lo, x_hi, int(n))
    coarse = two_peak_map(m, x_param, xs, y_param, y, t_end=t_end, dt=dt)
    first = coarse.first_x()
    if np.all(np.isnan(first)):
        raise ValueError(f"no point of the map makes two peaks; widen the range of {x_param!r}")
    j = int(np.nanargmin(first))
    dy = float(np.min(np.diff(y)))
    step = dy / 4 if y_step is None else _positive("y_step", y_step)
    y_fine = np.arange(max(y[0], y[j] - dy), min(y[-1], y[j] + dy) + step / 2, step)
    ratio = xs[1] / xs[0]
    x_fine = np.geomspace(first[j] / ratio ** 2, first[j] * ratio, int(n_fine))
    fine = two_peak_map(m, x_param, x_fine, y_param, y_fine, t_end=t_end, dt=dt)
    ff = fine.first_x()
    if np.all(np.isnan(ff)):      # cannot happen unless the map is inconsistent
        raise RuntimeError("the refined map lost the two-peak region")
    jf = int(np.nanargmin(ff))
    y_best = float(y_fine[jf])
    th = first_two_peaks(m, x_param, float(x_fine[0]), float(x_fine[-1]), n=int(n_fine), log=True,
                         xtol=xtol, t_end=t_end, dt=dt, **{y_param: y_best})
    # Where the peak is lost again along the nearest coarse row.
    row = coarse.kind[j]
    has = (row == 1) | (row == 2)
    above = np.flatnonzero(~has & (xs > first[j]))
    lost = float(xs[above[0]]) if above.size else None
    return LowestThreshold(x_param, y_param, y_best, th, coarse, fine, lost)


# ---------------------------------------------------------------------------
# published vs reproduced
# ---------------------------------------------------------------------------

_TITLES = {"mizrahi-susak": "Mizrahi & Susak", "ozguven-berme": "Özgüven & Berme",
           "derrick": "Derrick et al.", "kim": "Kim et al.", "yue-mester-3": "Yue & Mester"}


def comparison(*, t_end: float = T_END, dt: float = DT) -> list:
    """The chapter's published-vs-reproduced rows (:class:`runimpact.book.report.ComparisonRow`).

    What the review (sections 2.2, 2.2.2, eq 10, Table 2) and Derrick et
    al.'s original quantify for these models, against the simulations of
    this module, each with its verdict: the stated mass ratios against
    Table 2 (:func:`mass_ratio_check`; Mizrahi & Susak's 1:6, Özgüven &
    Berme's lower and upper body and Kim et al.'s ``k1`` are the records of
    :func:`runimpact.book.errata.errata` listed in
    :data:`runimpact.book.errata.SHARED`, as the equations-of-motion chapter
    shows them, same verdict and evidence), Özgüven & Berme's ``c2`` from eq 10
    (:func:`eq10_check`), Derrick et al.'s measured ranges
    (:func:`derrick_comparison`), Yue & Mester's wobbling-mass statement
    (:func:`upper_body_load`, a landing) and the review's "impact and active
    peak" statement for each model as published.

    Returns
    -------
    list of ComparisonRow
    """
    from ..book import errata as er
    from ..book.report import ComparisonRow

    def shared(key):
        # A statement the equations-of-motion chapter also shows: its row, from the one record.
        rec = er.record(key)
        return er.comparison_row(rec, _TITLES[rec.model])

    rows = [shared(k) for k in er.SHARED if k.startswith("mizrahi-susak.")]
    for c in mass_ratio_check():
        if c["model"] == "mizrahi-susak":        # the 1:6 ratio: the shared rows above
            continue
        rows.append(ComparisonRow(_TITLES[c["model"]], "review 2.2.2: " + c["statement"],
                                  f"{c['stated']:.4g}", f"{c['printed']:.4g} (Table 2)",
                                  "consistent" if c["agrees"] else "inconsistent", c["note"]))
        if c["model"] == "ozguven-berme" and c["statement"].startswith("m1/m2"):
            rows.append(shared("ozguven-berme.body-labels"))
    chk = eq10_check()
    rows.append(ComparisonRow(_TITLES["ozguven-berme"],
                              f"review eq 10: c2 with ζ = {float(scorecard.published(ZETA2_ID)):g}",
                              f"{chk['printed'] / 1e3:.2f} kN s/m",
                              f"{chk['uncoupled'] / 1e3:.3f} kN s/m",
                              "reproduced" if round(chk["uncoupled"] / 1e3, 2) == chk["printed"] / 1e3
                              else "differs",
                              "with ω = √(k2/m2), not a coupled mode of the two-body model"))
    der, der_rows = derrick_comparison(t_end=t_end, dt=dt)
    for r in der_rows:
        rows.append(ComparisonRow(_TITLES["derrick"], "original: measured " + r["quantity"],
                                  f"{r['low']:g}–{r['high']:g}",
                                  format(r["model"], ".0f" if "ms" in r["quantity"] else ".2f"),
                                  "inside" if r["inside"] else "outside",
                                  "model as published (touchdown 0.73 / 0.66 m/s)"))
    kim = catalogue_model("kim")
    rows.append(shared("kim.k1"))
    upper = {shoe: upper_body_load(shoe, dt=dt) for shoe in ("hard", "soft")}
    for shoe, d in upper.items():
        d3, d4 = d["yue-mester-3"], d["liu-nigg"]
        rows.append(ComparisonRow(
            _TITLES["yue-mester-3"],
            f"review 2.2: the wobbling mass 'considerably reduces the loads' of the upper rigid mass "
            f"({shoe} shoe)", "considerable reduction",
            f"force {100 * (d4['force'] / d3['force'] - 1):+.1f} %, deceleration "
            f"{100 * (d4['deceleration'] / d3['deceleration'] - 1):+.0f} %", "partly",
            "in a landing, not the whole-body vibration of the original (see the vibrations chapter)"))
    readings = mizrahi_readings("A", t_end=t_end, dt=dt) + mizrahi_readings("B", t_end=t_end, dt=dt)
    oz = {z: s_ for z, _, _, s_ in ozguven_cases((0.3,), t_end=t_end, dt=dt)}
    with warnings.catch_warnings():
        # The printed k1 lets the body sink more than a metre: the row above says so.
        warnings.simplefilter("ignore", PhysicsWarning)
        kim_pr = run(kim, t_end=t_end, dt=dt)[1]
    two = {"Mizrahi & Susak (any reading)": any(rd.summary.two_peaks for rd in readings),
           "Özgüven & Berme (ζ1 = 0.3)": oz[0.3].two_peaks, "Derrick et al.": der.two_peaks,
           "Kim et al. (printed k1)": kim_pr.two_peaks,
           "Yue & Mester (hard shoe)": upper["hard"]["yue-mester-3"]["summary"].two_peaks}
    rows.append(ComparisonRow("all five", "review 2.2: multi-body models give an impact and an "
                              "active peak", "two peaks",
                              ", ".join(f"{k}: {'yes' if v else 'no'}" for k, v in two.items()),
                              "for every model" if all(two.values()) else "not for every model",
                              "each model as published"))
    return rows


def _one_velocity(m: MSDModel) -> float:
    vs = {float(m.params[v]) for v in m.touchdown_velocity}
    if len(vs) != 1:
        raise ValueError(f"{m.name}: the masses touch down at different velocities {sorted(vs)}")
    return vs.pop()


def prose_values() -> dict[str, str]:
    """The catalogue's numbers (and Derrick et al.'s measured ranges) that the chapter's prose quotes.

    Glue name -> text, so that the chapter's Markdown pastes them with
    ``{glue:text}`` and never types one: the Table 2 values of the five
    models as the catalogue declares them (masses [kg], stiffnesses [kN/m],
    dampings [N s/m], printed ``c2`` [kN s/m]), the touchdown velocities the
    catalogue assumes or takes from the papers [m/s], the simulated time
    :data:`T_END` [s], the impact-peak rule's prominence [%] and window [ms]
    (:mod:`runimpact.metrics`), and :data:`DERRICK_MEASURED` (impact and
    active peak [BW], stance time [ms]).

    Returns
    -------
    dict of str to str
    """
    msa = catalogue_model("mizrahi-susak", subject="A")
    msb = catalogue_model("mizrahi-susak", subject="B")
    ob = catalogue_model("ozguven-berme")
    der = catalogue_model("derrick")
    kim = catalogue_model("kim")
    ym = catalogue_model("yue-mester-3")
    pa, pb, po, pd, pk, py = (m.params for m in (msa, msb, ob, der, kim, ym))
    v_assumed = {_one_velocity(m) for m in (msa, msb, ob, kim)}
    if len(v_assumed) != 1:
        raise ValueError(f"the catalogue assumes different touchdown velocities {sorted(v_assumed)}")
    linear_k1 = [p["k1"] for p in (po, pd)]
    out = {
        "tt.p.v_assumed": f"{v_assumed.pop():.1f}",
        "tt.p.der_v1": f"{pd['v1_0']:g}", "tt.p.der_v2": f"{pd['v2_0']:g}",
        "tt.p.ym_v0": f"{_one_velocity(ym):g}",
        "tt.p.t_end": f"{T_END:g}",
        "tt.p.prominence": f"{100 * metrics.IMPACT_MIN_PROMINENCE:g}",
        "tt.p.impact_window": f"{1e3 * metrics.IMPACT_MAX_TIME:g}",
        "tt.p.g": f"{G:g}",
        "tt.p.ms_m1": f"{pa['m1']:g}", "tt.p.ms_m2": f"{pa['m2']:g}",
        "tt.p.ms_k1.A": f"{pa['k1'] / 1e3:g}", "tt.p.ms_k1.B": f"{pb['k1'] / 1e3:g}",
        "tt.p.two_k1.low": f"{min(linear_k1) / 1e3:.0f}", "tt.p.two_k1.high": f"{max(linear_k1) / 1e3:.0f}",
        "tt.p.ob_m1": f"{po['m1']:g}", "tt.p.ob_m2": f"{po['m2']:g}",
        "tt.p.ob_k1": f"{po['k1'] / 1e3:g}", "tt.p.ob_k2": f"{po['k2'] / 1e3:g}",
        "tt.p.ob_c2": f"{po['c2'] / 1e3:.2f}",
        "tt.p.der_m1": f"{pd['m1']:g}", "tt.p.der_M": f"{pd['m1'] + pd['m2']:g}",
        "tt.p.der_share": f"{pd['m1'] / (pd['m1'] + pd['m2']):.3f}",
        "tt.p.der_k1": f"{pd['k1'] / 1e3:g}", "tt.p.der_k1_N": f"{pd['k1']:g}",
        "tt.p.der_c1": f"{pd['c1']:g}", "tt.p.der_c1_double": f"{2 * pd['c1']:g}",
        "tt.p.der_k2": f"{pd['k2'] / 1e3:g}",
        "tt.p.kim_k1": f"{pk['k1'] / 1e3:g}", "tt.p.kim_k1_N": f"{pk['k1']:g}",
        "tt.p.kim_k2": f"{pk['k2'] / 1e3:g}", "tt.p.kim_k3": f"{pk['k3'] / 1e3:g}",
        "tt.p.kim_m1": f"{pk['m1']:g}", "tt.p.kim_c1v0": f"{pk['c1'] * pk['v1_0']:g}",
        "tt.p.ym_upper": f"{py['m34']:g}",
    }
    for name, (lo, hi) in DERRICK_MEASURED.items():
        scale, fmt = (1e3, "g") if name == "stance" else (1.0, "g")
        out[f"tt.p.measured_{name}.low"] = format(scale * lo, fmt)
        out[f"tt.p.measured_{name}.high"] = format(scale * hi, fmt)
    return out
