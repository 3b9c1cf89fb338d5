"""Passive regulation of impact forces (Wright et al. 1998): the chapter's study.

Wright, Neptune, van den Bogert & Nigg (1998) simulated the first 35 ms of
heel--toe running with a three-dimensional model of one leg (toes, foot,
talus, shank, patella, thigh; 12 Hill muscles with step stimulations; 66
sole elements with the Table 2 laws of a hard and a soft EVA shoe).  With
the stimulations and the nine subjects' initial conditions held fixed, the
hard shoe raised the loading rate and the rate of knee flexion in all nine
simulations, while the impact peak was higher in the hard shoe in five and
in the soft shoe in four (paired t-test: not significant).  This module
repeats the experiment on the library's planar musculoskeletal model
(:func:`runimpact.musculoskeletal.running_model`).

The reduction to the plane (stated choices)
-------------------------------------------
- **Segments and joints**: HAT (with a wobbling mass), thigh, shank and one
  rigid foot on hinge hip, knee and ankle (Miller & Hamill's planar model),
  in place of Wright's spherical hip, a knee with a moving centre, ab/adduction
  and rotation on springs, a slaved patella, and revolute talocrural and
  subtalar joints.  Lost: every frontal and transverse motion (pronation and
  supination at the subtalar joint, knee ab/adduction and rotation), the
  patella and the toes.  de Leva's segments scaled to the runner's mass and
  stature (Wright: a 180 cm, 75 kg male; RBDS008 is 180 cm and 69 kg).
- **Muscles**: 12 -> 8.  Wright's gluteus maximus, iliopsoas, rectus
  femoris, hamstrings, vasti, gastrocnemius, soleus and tibialis anterior
  are the planar model's eight, with Table 1's maximum forces
  (:data:`WRIGHT_FORCES`).  Wright gave the flexor digitorum the soleus's
  stimulation and the extensor digitorum the tibialis anterior's; in the
  plane they act as the same plantar- and dorsiflexors, so their forces are
  added to those two muscles (:data:`LUMPED`).  Tibialis posterior and the
  peroneals act mainly about the subtalar axis and are left out.  Paths,
  fibre and tendon lengths: gait10dof18musc's (:mod:`runimpact.muscles`),
  as in the planar model.
- **Sole** (:func:`sole_layout`): Wright's 66 elements become 66 squares
  in :data:`SOLE_ROWS` rows across the foot, heel to toe; a planar model
  cannot tilt the foot sideways, so the squares of a row compress alike and
  act as one planar element at the row's centre with the sum of their area
  factors (eqn (2), :func:`runimpact.contact.wright_area_factor`, with
  Wright's w and A_p read from the targets table, :data:`SETUP_IDS`).
  Every square counts its own perimeter strip, so the 66 are
  about 2.5 times as stiff as one region of the sole's whole area
  (:func:`uniform_compression`; the ratio depends on the assumed layout,
  which the paper does not print).  The sole runs from heel to toe tip of
  the model's (de Leva) foot; the shoe's extra length is ignored.  Each element has the Table 2 law
  (:class:`runimpact.contact.WrightContact`) of the hard or the soft shoe,
  and smooth Coulomb friction.
- **Stimulations**: step functions, as Wright: muscle ``m`` is stimulated
  at level ``u_m`` from ``t_m`` on.  Wright optimised the 20 onsets and
  levels by simulated annealing and did not print them; here the 16 of the
  eight muscles are fitted by a seeded differential evolution to the
  runner's mean touchdown in the soft shoe (Wright's cost I, eqn (3), with
  the vertical GRF and the hip, knee and ankle angles), stored in
  :data:`FIT_FILE` (:func:`fit_stimulation`, :func:`stored_fit`).  An onset
  before touchdown (t < 0) starts the simulation with the active state that
  the step has built by then (closed form of B5); onsets after touchdown
  are placed on the excitation grid (:data:`N_NODES` nodes over the 35 ms).
  The contractile lengths start in isometric equilibrium with that active
  state (``cc_start="isometric"``: a pre-activated muscle pulls at
  touchdown).  :func:`stimulation_variants` and
  :func:`stimulation_sensitivity` repeat the comparison with other sets.
  A designed check (:data:`PLANTED`, :func:`designed_target`,
  :data:`RECOVERY_FILE`) runs the same search on the model's own movement
  with planted stimulations.
- **Subjects**: Wright's nine subjects' averaged trials are not published.
  The nine "subject-specific" initial conditions here are nine measured
  touchdowns of one runner (RBDS008, the first nine right stances of the
  3.5 m/s trial): segment angles and rates from the markers
  (:mod:`runimpact.kinematics`), the centre of mass velocity from the force
  impulse of the step (:func:`runimpact.kinematics.impulse_velocity`).  Step
  to step variation of one runner is smaller than the variation between nine
  runners.

Measures (35 ms windows, as Wright)
-----------------------------------
- impact peak: the largest vertical GRF in the first 35 ms [N];
- loading rate: the mean rate of loading over the first 35 ms,
  ``(F(35 ms) - F(0)) / 35 ms`` [N/s] (Wright, 2.6: the only place the
  paper says how the rate was computed, so the claim is decided on it);
  beside it, not deciding, because the abstract speaks of "peak rates of
  loading" and the results of "initial rates", the largest rate in the
  window and the mean rate from touchdown to the impact peak
  (:data:`LOADING_RATE_READINGS`);
- knee-flexion rate: the mean rate of knee flexion over the first 35 ms
  [rad/s] (flexion positive); the largest rate is reported beside it.

The three claims are decided on these measures by
:func:`decide_claims`: the paired t-test (``scipy.stats.ttest_rel``, two-sided,
p < 0.05), which Wright applied to the peaks only, of the peaks, and
"higher in the hard shoe in all nine" for the two rates.

References
----------
Wright IC, Neptune RR, van den Bogert AJ, Nigg BM (1998). Passive regulation
of impact forces in heel-toe running. Clin Biomech 13:521-531.
"""

from __future__ import annotations

import functools
import json
import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from .. import contact as _ct
from .. import fit as _fit
from .. import planar as _pl
from .. import data as _dt
from .. import kinematics as _km
from .. import muscles as _mu
from .. import musculoskeletal as _ms
from ..book.scorecard import Outcome, published, reproduces

__all__ = [
    "CHAPTER", "CLAIM_IDS", "SPLIT_ID", "RUNNER", "N_TOUCHDOWNS", "WINDOW", "N_INTERVALS", "SOLE_ROWS",
    "STRIP_WIDTH", "PENDULUM_AREA", "SETUP_IDS", "TABLE1_MUSCLES", "table1_forces",
    "SHOES", "WRIGHT_FORCES", "LUMPED", "N_NODES", "ONSET_BOUNDS", "LEVEL_BOUNDS",
    "FIT_FILE", "FIT_SETTINGS", "REDUCED_SETTINGS", "ALPHA", "LOADING_RATE_READINGS", "KNEE_RATE_READINGS",
    "FAILED_COST",
    "Sole", "sole_layout", "sole_contacts", "shoe_values", "uniform_compression",
    "Touchdown", "RunnerTouchdowns", "touchdowns_from_trials", "load_touchdowns",
    "wright_model", "StepStimulation", "Impact", "impact_measures", "simulate_touchdown",
    "ShoeComparison", "compare_shoes", "paired_test", "decide_claims", "cost_terms", "stimulation_cost",
    "fit_stimulation", "stored_fit", "stimulation_from_fit", "stimulation_variants", "stimulation_sensitivity",
    "effective_mass", "contact_lost", "hardness_values", "make_stored_fit", "comparison", "PLANTED", "RECOVERY_FILE",
    "planted_stimulation", "designed_target", "make_recovery_fit",
    "shoe_hardness_study",
]

#: The chapter (``book/passive-regulation.ipynb``).
CHAPTER = "passive-regulation"
#: The paper's three claims (section 3.2), by measure.
CLAIM_IDS = {"peak": "wright98.claim.peak_not_significant", "loading_rate": "wright98.claim.lr_higher_hard",
             "knee": "wright98.claim.knee_flexion_rate"}
#: The project's target: how many of the nine peaks were higher in the hard / in the soft shoe.
SPLIT_ID = "wright98.split.peak"
#: The chapter's runner (subject, speed [m/s], stance foot), passed explicitly to the study functions.
RUNNER = {"subject": "RBDS008", "speed": 3.5, "side": "R"}
#: Target ids of Wright's set-up values that the study takes as inputs, read from the targets
#: table (never typed here): the analysed window (2.6), the strip width w of eqn (2) (2.3), the
#: pendulum's area A_p of eqn (2) (Fig. 2 caption), Table 1's maximum forces, the number of sole
#: elements (2.3), the sampled intervals of eqn (3) (2.5), the number of subjects (2.4) and the
#: height and mass of the male the model represents (2.1; quoted, the model is scaled to the runner).
SETUP_IDS = {"window": "wright98.window", "strip_width": "wright98.sole.strip_width",
             "pendulum_area": "wright98.pendulum.area", "max_force": "wright98.table1.max_force",
             "n_elements": "wright98.sole.n_elements", "intervals": "wright98.cost.intervals",
             "subjects": "wright98.subjects", "height": "wright98.model.height", "mass": "wright98.model.mass"}
#: The muscles of Wright's Table 1, in its order (the order of ``SETUP_IDS["max_force"]``).
TABLE1_MUSCLES = ("gluteus maximus", "iliopsoas", "rectus femoris", "hamstrings", "vasti", "gastrocnemius",
                  "soleus", "flexor digitorum", "tibialis posterior", "tibialis anterior",
                  "extensor digitorum", "peroneals")


def table1_forces() -> dict[str, float]:
    """Wright's Table 1 maximum isometric forces [N] by muscle, read from the targets table."""
    values = published(SETUP_IDS["max_force"])
    if not isinstance(values, list) or len(values) != len(TABLE1_MUSCLES):
        raise ValueError(f"target {SETUP_IDS['max_force']!r} must list {len(TABLE1_MUSCLES)} forces "
                         f"({', '.join(TABLE1_MUSCLES)}), got {values!r}")
    return dict(zip(TABLE1_MUSCLES, (float(v) for v in values)))


def _count(key: str) -> int:
    value = published(SETUP_IDS[key])
    if not (isinstance(value, float) and value.is_integer() and value >= 1):
        raise ValueError(f"target {SETUP_IDS[key]!r} must be a whole number >= 1, got {value!r}")
    return int(value)


#: Number of subject-specific initial conditions (Wright's number of subjects, 2.4).
N_TOUCHDOWNS = _count("subjects")
#: Simulated and analysed window after touchdown [s] (Wright, 2.6; the table prints ms).
WINDOW = float(published(SETUP_IDS["window"])) / 1e3
#: Sampled intervals of the cost I over the window (Wright, eqn (3), 2.5).
N_INTERVALS = _count("intervals")
#: Squares of Wright's sole per transverse row, heel to toe (a stated layout; not printed); they
#: add up to the paper's number of elements (2.3), checked below.
SOLE_ROWS = (4, 4, 4, 5, 5, 4, 4, 5, 5, 5, 6, 6, 5, 4)
if sum(SOLE_ROWS) != _count("n_elements"):
    raise ValueError(f"SOLE_ROWS has {sum(SOLE_ROWS)} squares, Wright's sole {_count('n_elements')} elements")
#: Width of the deformed strip around each region in eqn (2), w [m] (Wright, 2.3).
STRIP_WIDTH = float(published(SETUP_IDS["strip_width"]))
#: Contact area of the pendulum, A_p of eqn (2) [m^2] (Wright, Fig. 2 caption; the table prints cm^2).
PENDULUM_AREA = float(published(SETUP_IDS["pendulum_area"])) / 1e4
#: The two shoes of Table 2 (a hard and a soft EVA midsole, Wright 2.3).
SHOES = ("hard", "soft")
_TABLE1 = table1_forces()
#: Wright's Table 1 maximum forces [N] of the planar model's eight muscles (read by
#: :func:`table1_forces`; the planar model's names -> Table 1's).
WRIGHT_FORCES = {planar: _TABLE1[paper] for planar, paper in (
    ("glutei", "gluteus maximus"), ("iliopsoas", "iliopsoas"), ("rectus_femoris", "rectus femoris"),
    ("hamstrings", "hamstrings"), ("vasti", "vasti"), ("gastrocnemius", "gastrocnemius"),
    ("soleus", "soleus"), ("tibialis_anterior", "tibialis anterior"))}
#: Table 1 muscles without a planar counterpart whose force is added to the muscle whose
#: stimulation Wright gave them (flexor digitorum -> soleus, extensor digitorum -> tibialis anterior) [N].
LUMPED = {"soleus": ("flexor digitorum", _TABLE1["flexor digitorum"]),
          "tibialis_anterior": ("extensor digitorum", _TABLE1["extensor digitorum"])}
#: Excitation nodes over the window (step stimulations: onsets after touchdown on a 2.5 ms grid).
N_NODES = 15
#: Search ranges of the step stimulations: onset [s] and level [-].
ONSET_BOUNDS = (-0.10, WINDOW)
LEVEL_BOUNDS = (0.0, 1.0)
#: The stored fit of the stimulations, next to this module.
FIT_FILE = Path(__file__).with_name("passive_regulation_stimulation_fit.json")
#: Settings of the stored fit (scipy.optimize.differential_evolution).
FIT_SETTINGS = {"popsize": 6, "maxiter": 100, "seed": 0, "mutation": (0.5, 1.0), "recombination": 0.7}
#: The reduced fit of CI: the stored fit's first generations (same population, same seed).
REDUCED_SETTINGS = {"maxiter": 2}
#: Significance level of the paired t-test (Wright: p < 0.05).
ALPHA = 0.05
#: The readings of Wright's loading rate (measure of :func:`impact_measures` -> where the paper names
#: it).  Only the methods (2.6) say how the rate was computed; the claim is decided on that measure.
LOADING_RATE_READINGS = {
    "loading_rate": f"mean rate over the first {1e3 * WINDOW:g} ms (methods, 2.6: the paper's definition; decides "
                    "the claim)",
    "rate_to_peak": "mean rate from touchdown to the impact peak (one reading of the results' 'initial rates')",
    "peak_loading_rate": "largest rate in the window (the abstract's 'peak rates of loading')",
}
#: The readings of the knee-flexion rate (the paper does not define it): measure -> description.
KNEE_RATE_READINGS = {"knee_rate": f"mean rate of knee flexion over the first {1e3 * WINDOW:g} ms (decides the "
                                   "claim)",
                      "peak_knee_rate": "largest rate of knee flexion in the window"}
#: The joints whose angles enter the cost (Wright's eight less the five out of the plane).
COST_JOINTS = ("hip", "knee", "ankle")


# ============================================================================ the sole
@dataclass(frozen=True)
class Sole:
    """Wright's sole of square regions, gathered into transverse rows for a planar foot.

    Attributes
    ----------
    rows : tuple of int
        Squares per row, heel to toe.
    length : float
        Sole length, heel to toe tip [m] (the model's foot length).
    side : float
        Side of each square [m] (``length / len(rows)``).
    strip : float
        w of eqn (2) [m].
    fractions : numpy.ndarray
        Row centres as fractions of the sole length from the heel [-].
    factors : numpy.ndarray
        Area factor of each row: squares times f of one square [-].
    """

    rows: tuple
    length: float
    side: float
    strip: float
    fractions: np.ndarray = field(repr=False)
    factors: np.ndarray = field(repr=False)

    @property
    def n_elements(self) -> int:
        """Number of squares (Wright: 66)."""
        return int(sum(self.rows))

    @property
    def area(self) -> float:
        """Area of the whole sole [m^2]."""
        return self.n_elements * self.side ** 2

    @property
    def total_factor(self) -> float:
        """Sum of the area factors of every square [-]."""
        return float(np.sum(self.factors))


def sole_layout(length: float, rows: Sequence[int] = SOLE_ROWS, strip: float = STRIP_WIDTH) -> Sole:
    """The sole of square regions under a foot of ``length`` (see the module docstring).

    Parameters
    ----------
    length : float
        Sole length, heel to toe tip [m], > 0.
    rows : sequence of int
        Squares per transverse row, heel to toe, each >= 1.
    strip : float
        Width w of the deformed strip of eqn (2) [m], >= 0.

    Returns
    -------
    Sole
    """
    if not (isinstance(length, (int, float)) and math.isfinite(length) and length > 0):
        raise ValueError(f"parameter 'length' (sole length [m]) must be > 0, got {length!r}")
    rows = tuple(rows)
    if not rows or not all(isinstance(n, (int, np.integer)) and n >= 1 for n in rows):
        raise ValueError(f"parameter 'rows' must be a non-empty sequence of integers >= 1, got {rows!r}")
    side = float(length) / len(rows)
    f_one = _ct.wright_area_factor(side ** 2, Ap=PENDULUM_AREA, w=float(strip))
    fractions = (np.arange(len(rows)) + 0.5) / len(rows)
    return Sole(tuple(int(n) for n in rows), float(length), side, float(strip), fractions,
                np.array([n * f_one for n in rows], dtype=float))


def _sole_law(i) -> _ct.WrightContact:
    return _ct.WrightContact({"f": f"f_sole_{i}", "a": "a_sole", "b": "b_sole", "c": "c_sole", "d": "d_sole",
                              "e": "e_sole"})


def shoe_values(shoe) -> dict:
    """The sole's law parameters ``a_sole`` ... ``e_sole`` of a Table 2 shoe (SI units).

    Parameters
    ----------
    shoe : {"hard", "soft"} or mapping
        A Table 2 shoe, or a mapping with ``a, b, c, d, e`` (e.g. :func:`hardness_values`).
    """
    if isinstance(shoe, str):
        if shoe not in _ct.WRIGHT_SHOES:
            raise ValueError(f"parameter 'shoe' must be one of {sorted(_ct.WRIGHT_SHOES)}, got {shoe!r}")
        law = _ct.WRIGHT_SHOES[shoe]
    else:
        law = dict(shoe)
        missing = sorted({"a", "b", "c", "d", "e"} - set(law))
        if missing:
            raise ValueError(f"parameter 'shoe' misses the law parameter(s) {missing}")
    return {f"{k}_sole": float(law[k]) for k in ("a", "b", "c", "d", "e")}


def hardness_values(h: float) -> dict:
    """A shoe between Table 2's soft (``h = 0``) and hard (``h = 1``): each parameter interpolated linearly [SI]."""
    if not (isinstance(h, (int, float)) and math.isfinite(h) and 0.0 <= h <= 1.0):
        raise ValueError(f"parameter 'h' (hardness, 0 soft to 1 hard) must be in [0, 1], got {h!r}")
    s, d = _ct.WRIGHT_SHOES["soft"], _ct.WRIGHT_SHOES["hard"]
    return {k: (1 - h) * s[k] + h * d[k] for k in s}


def sole_contacts(sole: Sole, foot: _ms.FootGeometry, shoe="soft") -> tuple:
    """The sole's rows as contact elements of :func:`runimpact.musculoskeletal.running_model`.

    Row ``i`` is the element ``sole_<i>`` at its centre on the foot's sole
    line, a :class:`~runimpact.contact.WrightContact` with area factor
    ``f_sole_<i>`` and the shared shoe parameters ``a_sole`` ... ``e_sole``
    (:func:`shoe_values`), with the model's smooth Coulomb friction.
    """
    if not isinstance(sole, Sole):
        raise ValueError(f"parameter 'sole' must be a Sole (sole_layout), got {sole!r}")
    shoe_v = shoe_values(shoe)
    out = []
    for i, (fr, f) in enumerate(zip(sole.fractions, sole.factors)):
        out.append(_ms.FootContact(f"sole_{i}", foot.along_sole(float(fr)), _sole_law(i),
                                   values={f"f_sole_{i}": float(f), **shoe_v}))
    return tuple(out)


def uniform_compression(sole: Sole, x, v, shoe: str = "hard") -> dict:
    """The sole pressed down flat, by ``x`` [m] at rate ``v`` [m/s]: its rows against single elements.

    Returns
    -------
    dict
        ``sole`` (the rows summed, :class:`~runimpact.contact.SoleElements`
        with the rows' factors as weights) [N]; ``one_element`` (one
        element with the summed factor) [N]; ``whole_area`` (one element of
        the whole sole's area, eqn (2) applied once) [N]; ``ratio``
        (summed factor over the whole area's factor) [-].
    """
    law = _ct.WrightContact()
    p = _ct.WrightContact.shoe(shoe, f=1.0)
    rows = _ct.SoleElements(law, offsets=(0.0,) * len(sole.rows), weights=tuple(sole.factors))
    f_whole = _ct.wright_area_factor(sole.area, Ap=PENDULUM_AREA, w=sole.strip)
    return {"sole": rows.force(x, v, **p),
            "one_element": law.force(x, v, **{**p, "f": sole.total_factor}),
            "whole_area": law.force(x, v, **{**p, "f": f_whole}),
            "ratio": sole.total_factor / f_whole}


# =================================================================== the touchdowns
@dataclass(frozen=True)
class Touchdown:
    """One measured touchdown: the initial conditions and the first 35 ms measured.

    Attributes
    ----------
    index : int
        Number of the stance in the force trial.
    q0, u0 : dict
        Model coordinates ``angle`` (HAT), ``hip``, ``knee``, ``ankle`` [rad] and their rates [rad/s].
    com_velocity : (float, float)
        Whole-body COM velocity at touchdown, forward (belt frame) and vertical [m/s].
    t : numpy.ndarray
        Sample times from touchdown [s] (``N_INTERVALS + 1`` over the window).
    grf : numpy.ndarray
        Measured vertical GRF [N] at ``t`` (low-pass filtered).
    angles : dict
        ``hip``, ``knee``, ``ankle`` measured [rad] at ``t``.
    """

    index: int
    q0: Mapping[str, float]
    u0: Mapping[str, float]
    com_velocity: tuple
    t: np.ndarray = field(repr=False)
    grf: np.ndarray = field(repr=False)
    angles: Mapping[str, np.ndarray] = field(repr=False)


@dataclass(frozen=True)
class RunnerTouchdowns:
    """A runner and the touchdowns that stand in for Wright's nine subjects.

    Attributes
    ----------
    subject : str
    speed : float
        Treadmill speed [m/s].
    side : str
    mass, height : float
        [kg], [m].
    sex : str
    touchdowns : tuple of Touchdown
    """

    subject: str
    speed: float
    side: str
    mass: float
    height: float
    sex: str
    touchdowns: tuple

    def identity(self) -> dict:
        """What identifies the runner and touchdowns in the stored fit."""
        return {"subject": self.subject, "speed": float(self.speed), "side": self.side, "mass": float(self.mass),
                "height": float(self.height), "sex": self.sex,
                "stances": [int(td.index) for td in self.touchdowns]}

    def mean(self) -> Touchdown:
        """The mean touchdown (initial conditions and curves averaged over the touchdowns)."""
        tds = self.touchdowns
        q0 = {k: float(np.mean([td.q0[k] for td in tds])) for k in tds[0].q0}
        u0 = {k: float(np.mean([td.u0[k] for td in tds])) for k in tds[0].u0}
        v = tuple(float(np.mean([td.com_velocity[i] for td in tds])) for i in range(2))
        return Touchdown(-1, q0, u0, v, tds[0].t.copy(), np.mean([td.grf for td in tds], axis=0),
                         {j: np.mean([td.angles[j] for td in tds], axis=0) for j in COST_JOINTS})

    def spread(self) -> dict:
        """Wright's normalisers: the mean over the samples of the SD across touchdowns, GRF [N] and angles [rad]."""
        tds = self.touchdowns
        out = {"grf": float(np.mean(np.std([td.grf for td in tds], axis=0, ddof=1)))}
        for j in COST_JOINTS:
            out[j] = float(np.mean(np.std([td.angles[j] for td in tds], axis=0, ddof=1)))
        return out


def touchdowns_from_trials(static, markers, forces, info, *, side: str, n: int = N_TOUCHDOWNS,
                           max_gap: float | None = 0.05) -> RunnerTouchdowns:
    """The first ``n`` touchdowns of one foot of a trial (see the module docstring).

    Parameters
    ----------
    static, markers : runimpact.data.MarkerTrial
        Static and running marker trials.
    forces : runimpact.data.ForceTrial
    info : runimpact.data.Subject
    side : {"R", "L"}
        Stance foot.
    n : int
        Touchdowns, >= 2.
    max_gap : float or None
        Longest marker gap filled [s].

    Raises
    ------
    ValueError
        If the trial holds fewer than ``n`` complete stances of that foot.
    """
    if not isinstance(n, int) or isinstance(n, bool) or n < 2:
        raise ValueError(f"parameter 'n' (number of touchdowns) must be an integer >= 2, got {n!r}")
    cal = _km.calibrate(static)
    kin = _km.track(markers, cal, max_gap=max_gap)
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*leaves the record", category=RuntimeWarning)
        stances = _km.stance_kinematics(kin, forces, side=side)
    stances = [s for s in stances if s.step.flight_time is not None]
    if len(stances) < n:
        raise ValueError(f"parameter 'n': the trial holds {len(stances)} complete stances of foot {side!r}, "
                         f"fewer than {n}")
    t_f = np.asarray(forces.t, dtype=float)
    fx = _dt.lowpass(np.asarray(forces.fx, dtype=float), forces.fs, _dt.DEFAULT_CUTOFF, 4)
    fz = _dt.lowpass(np.asarray(forces.fy, dtype=float), forces.fs, _dt.DEFAULT_CUTOFF, 4)
    mass = float(info.mass)
    tk = np.linspace(0.0, WINDOW, N_INTERVALS + 1)
    out = []
    for st in stances[:n]:
        a0 = st.evaluate(0.0)
        w0 = st.evaluate(0.0, 1)
        q0 = {"angle": float(a0["hat"]), **{j: float(a0[f"{j}_{side}"]) for j in COST_JOINTS}}
        u0 = {"angle": float(w0["hat"]), **{j: float(w0[f"{j}_{side}"]) for j in COST_JOINTS}}
        v = _km.impulse_velocity(t_f, fx, fz, st.t_on, st.t_on + st.contact_time + st.step.flight_time,
                                 mass, float(forces.speed))
        ang = st.evaluate(tk)
        out.append(Touchdown(int(st.index), q0, u0, (float(v[0]), float(v[1])), tk.copy(),
                             np.interp(st.t_on + tk, t_f, fz), {j: ang[f"{j}_{side}"] for j in COST_JOINTS}))
    sex = {"M": "male", "F": "female"}.get(str(info.sex).upper()[:1], "male")
    return RunnerTouchdowns(str(info.subject), float(forces.speed), side, mass, float(info.height), sex,
                            tuple(out))


def load_touchdowns(subject: str, speed: float, *, side: str, n: int = N_TOUCHDOWNS, path=None) -> RunnerTouchdowns:
    """:func:`touchdowns_from_trials` of an RBDS runner (:mod:`runimpact.data`).

    Raises
    ------
    runimpact.data.DataNotFoundError
        If the trials are not found.
    """
    return touchdowns_from_trials(_dt.load_static(subject, path=path), _dt.load_markers(subject, speed, path=path),
                                  _dt.load_forces(subject, speed, path=path), _dt.subject_info(subject, path=path),
                                  side=side, n=n)


# ========================================================================= the model
def wright_model(mass: float, height: float, sex: str = "male", *, rows: Sequence[int] = SOLE_ROWS,
                 shoe="soft") -> _ms.MusculoskeletalModel:
    """The planar reduction of Wright's leg (module docstring) for a subject.

    Parameters
    ----------
    mass, height : float
        Subject's mass [kg] and stature [m].
    sex : {"male", "female"}
    rows : sequence of int
        Squares per sole row (:func:`sole_layout`).
    shoe : {"hard", "soft"} or mapping
        The sole law (:func:`shoe_values`); change it later with
        ``model.with_params(**shoe_values(...))``.

    Returns
    -------
    runimpact.musculoskeletal.MusculoskeletalModel
        Step excitations (``excitation_shape="step"``) on :data:`N_NODES`
        nodes over :data:`WINDOW`, Table 1's forces (:data:`WRIGHT_FORCES`,
        :data:`LUMPED`).
    """
    return _base_model(float(mass), float(height), sex, tuple(rows)).with_params(**shoe_values(shoe))


@functools.lru_cache(maxsize=4)
def _base_model(mass, height, sex, rows):
    # one derivation per body and sole (the model is immutable; with_params shares the compiled code)
    foot = _ms.foot_geometry(height, sex)
    sole = sole_layout(foot.length, rows)
    model = _ms.running_model(mass, height, sex, n_nodes=N_NODES, t_excitation=WINDOW,
                              contacts=sole_contacts(sole, foot, "soft"), excitation_shape="step",
                              name="wright98-planar")
    forces = {f"F_o_{m}": f + (LUMPED[m][1] if m in LUMPED else 0.0) for m, f in WRIGHT_FORCES.items()}
    return model.with_params(**forces)


@dataclass(frozen=True)
class StepStimulation:
    """Wright's step stimulations: muscle ``m`` at level ``levels[m]`` [-] from ``onsets[m]`` [s] on."""

    levels: Mapping[str, float]
    onsets: Mapping[str, float]

    def __post_init__(self):
        if set(self.levels) != set(self.onsets):
            raise ValueError("StepStimulation: 'levels' and 'onsets' must name the same muscles")
        for m, u in self.levels.items():
            if not (math.isfinite(u) and 0.0 <= u <= 1.0):
                raise ValueError(f"muscle {m!r}: stimulation level must be in [0, 1], got {u!r}")
        for m, t in self.onsets.items():
            if not math.isfinite(t):
                raise ValueError(f"muscle {m!r}: stimulation onset [s] must be finite, got {t!r}")

    @classmethod
    def from_vector(cls, x, muscles: Sequence[str] = _mu.MUSCLES) -> "StepStimulation":
        """From ``[onset_1, level_1, onset_2, level_2, ...]`` in the order of ``muscles``."""
        x = np.asarray(x, dtype=float)
        if x.shape != (2 * len(muscles),):
            raise ValueError(f"parameter 'x' must hold an onset and a level per muscle ({2 * len(muscles)} "
                             f"values), got shape {x.shape}")
        return cls({m: float(x[2 * i + 1]) for i, m in enumerate(muscles)},
                   {m: float(x[2 * i]) for i, m in enumerate(muscles)})

    def vector(self, muscles: Sequence[str] = _mu.MUSCLES) -> list:
        return [v for m in muscles for v in (self.onsets[m], self.levels[m])]

    def nodes(self, model: _ms.MusculoskeletalModel) -> dict:
        """Excitation nodes of the step model: level from the first node at or after the onset."""
        h = model.muscle_params["t_excitation"] / (model.n_nodes - 1)
        out = {}
        for m in model.muscles:
            k0 = max(0, math.ceil(self.onsets[m] / h - 1e-9))
            out[m] = [self.levels[m] if k >= k0 else 0.0 for k in range(model.n_nodes)]
        return out

    def activation0(self, model: _ms.MusculoskeletalModel) -> dict:
        """Active state at touchdown: built since an onset before t = 0 (B5 in closed form), else 0."""
        out = {}
        for m in model.muscles:
            tr, tf = model.muscle_params[f"t_R_{m}"], model.muscle_params[f"t_F_{m}"]
            lead = -self.onsets[m]
            out[m] = float(_mu.activation_step(lead, self.levels[m], 0.0, tr, tf)) if lead > 0 else 0.0
        return out


# ==================================================================== measures
@dataclass(frozen=True)
class Impact:
    """One simulated touchdown: curves and Wright's measures.

    Attributes
    ----------
    t, grf, knee_flexion : numpy.ndarray
        Time [s], vertical GRF [N], knee flexion (minus the knee angle) [rad].
    angles : dict
        ``hip``, ``knee``, ``ankle`` [rad].
    measures : dict
        :func:`impact_measures`.
    """

    t: np.ndarray = field(repr=False)
    grf: np.ndarray = field(repr=False)
    knee_flexion: np.ndarray = field(repr=False)
    angles: Mapping[str, np.ndarray] = field(repr=False)
    measures: Mapping[str, float]


def impact_measures(t, grf, knee_flexion, window: float = WINDOW) -> dict:
    """Wright's measures of the first ``window`` seconds (module docstring).

    Parameters
    ----------
    t : array_like
        Time from touchdown [s], from 0, covering ``window``.
    grf : array_like
        Vertical GRF [N].
    knee_flexion : array_like
        Knee flexion angle [rad] (flexion positive).

    Returns
    -------
    dict
        ``peak`` [N], ``t_peak`` [s], ``loading_rate`` (mean over the window)
        [N/s], ``rate_to_peak`` (mean from touchdown to the peak) [N/s],
        ``peak_loading_rate`` (the largest) [N/s], ``knee_rate`` (mean over
        the window) [rad/s], ``peak_knee_rate`` [rad/s].
    """
    t = np.asarray(t, dtype=float)
    f = np.asarray(grf, dtype=float)
    k = np.asarray(knee_flexion, dtype=float)
    if t.ndim != 1 or f.shape != t.shape or k.shape != t.shape:
        raise ValueError(f"t, grf and knee_flexion must be 1-D of one length, got {t.shape}, {f.shape}, {k.shape}")
    if not (np.all(np.isfinite(f)) and np.all(np.isfinite(k))):
        raise ValueError("grf and knee_flexion must be finite")
    if abs(t[0]) > 1e-12 or t[-1] < window - 1e-9:
        raise ValueError(f"t must run from 0 to at least the window ({window} s), got {t[0]:.4g} to {t[-1]:.4g} s")
    i = t <= window + 1e-12
    tw, fw, kw = t[i], f[i], k[i]
    j = int(np.argmax(fw))
    fe = float(np.interp(window, tw, fw))
    ke = float(np.interp(window, tw, kw))
    rate_to_peak = (fw[j] - fw[0]) / tw[j] if j > 0 else 0.0
    return {"peak": float(fw[j]), "t_peak": float(tw[j]), "loading_rate": float((fe - fw[0]) / window),
            "rate_to_peak": float(rate_to_peak),
            "peak_loading_rate": float(np.max(np.gradient(fw, tw))), "knee_rate": float((ke - kw[0]) / window),
            "peak_knee_rate": float(np.max(np.gradient(kw, tw)))}


def simulate_touchdown(model: _ms.MusculoskeletalModel, td: Touchdown, stim: StepStimulation, *,
                       shoe="soft", dt: float = 2.5e-4) -> Impact:
    """Simulate one touchdown for :data:`WINDOW` in a shoe (stimulations held fixed).

    Parameters
    ----------
    model : MusculoskeletalModel
        :func:`wright_model`.
    td : Touchdown
        Initial conditions (``touchdown=True``: the lowest sole element starts on the ground).
    stim : StepStimulation
    shoe : {"hard", "soft"} or mapping
        :func:`shoe_values`.
    dt : float
        Output interval [s].
    """
    m = model.with_params(**shoe_values(shoe)).with_excitations(stim.nodes(model))
    r = _ms.simulate(m, WINDOW, q0=td.q0, u0=td.u0, com_velocity=td.com_velocity, touchdown=True,
                     activation0=stim.activation0(model), cc_start="isometric", dt=dt)
    O = r.outputs
    angles = {j: np.asarray(O[f"joint.{j}.angle"]) for j in COST_JOINTS}
    flex = -angles["knee"]
    return Impact(r.t, np.asarray(r.grf_z), flex, angles, impact_measures(r.t, r.grf_z, flex))


@dataclass(frozen=True)
class ShoeComparison:
    """The nine touchdowns in both shoes.

    Attributes
    ----------
    impacts : dict
        Shoe -> list of :class:`Impact`, one per touchdown.
    """

    impacts: Mapping[str, list]

    def values(self, measure: str, shoe: str) -> np.ndarray:
        """One measure of every touchdown in one shoe."""
        return np.array([imp.measures[measure] for imp in self.impacts[shoe]])


def compare_shoes(model: _ms.MusculoskeletalModel, runner: RunnerTouchdowns, stim: StepStimulation) -> ShoeComparison:
    """Every touchdown of ``runner`` in the hard and the soft shoe, with the same stimulations."""
    if not isinstance(runner, RunnerTouchdowns):
        raise ValueError(f"parameter 'runner' must be a RunnerTouchdowns (load_touchdowns), got {runner!r}")
    return ShoeComparison({s: [simulate_touchdown(model, td, stim, shoe=s) for td in runner.touchdowns]
                           for s in SHOES})


def paired_test(hard, soft) -> dict:
    """Wright's paired Student's t-test of hard against soft (``scipy.stats.ttest_rel``, two-sided).

    Returns
    -------
    dict
        ``t`` [-], ``p`` [-] (two-sided), ``mean_difference`` (hard - soft),
        ``ci95`` (its two-sided ``1 - ALPHA`` confidence interval, 95 %),
        ``hard_higher``, ``soft_higher`` (counts; ties counted in neither).

    Raises
    ------
    ValueError
        If the arrays differ in shape, hold fewer than two pairs, are not
        finite, or are identical pair by pair (t and p undefined).
    """
    from scipy import stats
    h, s = np.asarray(hard, dtype=float), np.asarray(soft, dtype=float)
    if h.shape != s.shape or h.ndim != 1 or h.size < 2:
        raise ValueError(f"hard and soft must be 1-D of one length >= 2, got {h.shape}, {s.shape}")
    d = h - s
    if not np.all(np.isfinite(d)):
        raise ValueError("hard and soft must be finite")
    if np.all(d == 0):
        raise ValueError("hard and soft are identical pair by pair: the paired t-test is undefined")
    r = stats.ttest_rel(h, s)
    half = stats.t.ppf(1 - ALPHA / 2, d.size - 1) * d.std(ddof=1) / math.sqrt(d.size)
    return {"t": float(r.statistic), "p": float(r.pvalue), "mean_difference": float(d.mean()),
            "ci95": (float(d.mean() - half), float(d.mean() + half)), "hard_higher": int(np.sum(d > 0)),
            "soft_higher": int(np.sum(d < 0))}


def decide_claims(comp: ShoeComparison) -> dict:
    """The three claims (module docstring): measure -> ``(holds, test)``.

    ``peak``: the paired t-test finds no significant difference (p >=
    :data:`ALPHA`); ``loading_rate`` and ``knee``: the hard shoe's value is
    higher in every touchdown.
    """
    out = {}
    for key, measure in (("peak", "peak"), ("loading_rate", "loading_rate"), ("knee", "knee_rate")):
        test = paired_test(comp.values(measure, "hard"), comp.values(measure, "soft"))
        n = len(comp.impacts["hard"])
        holds = test["p"] >= ALPHA if key == "peak" else test["hard_higher"] == n
        out[key] = (bool(holds), test)
    return out


def stimulation_variants(fitted: StepStimulation) -> dict:
    """Other stimulation sets for the sensitivity check: label -> :class:`StepStimulation`.

    ``fitted``; ``levels halved`` (the fitted onsets, every level halved);
    ``weak pre-activation`` (every muscle at 0.1 from 50 ms before
    touchdown); ``no stimulation`` (every level 0: the passive skeleton and
    tendons only).
    """
    ms = tuple(fitted.levels)
    return {"fitted": fitted,
            "levels halved": StepStimulation({m: 0.5 * fitted.levels[m] for m in ms}, dict(fitted.onsets)),
            "weak pre-activation": StepStimulation({m: 0.1 for m in ms}, {m: -0.05 for m in ms}),
            "no stimulation": StepStimulation({m: 0.0 for m in ms}, {m: 0.0 for m in ms})}


def stimulation_sensitivity(model, runner: RunnerTouchdowns, variants: Mapping[str, StepStimulation]) -> dict:
    """The claims' tests under several stimulation sets: label -> measure -> :func:`paired_test`.

    Measures: ``peak``, ``loading_rate``, ``rate_to_peak``, ``knee_rate``;
    besides them ``mean_peak`` (shoe -> mean impact peak [N]) and
    ``contact_lost`` (shoe -> number of touchdowns whose sole leaves the
    ground again within the window, :func:`contact_lost`).
    """
    out = {}
    for label, stim in variants.items():
        comp = compare_shoes(model, runner, stim)
        out[label] = {m: paired_test(comp.values(m, "hard"), comp.values(m, "soft"))
                      for m in ("peak", "loading_rate", "rate_to_peak", "knee_rate")}
        out[label]["mean_peak"] = {s: float(comp.values("peak", s).mean()) for s in SHOES}
        out[label]["contact_lost"] = {s: sum(contact_lost(imp) for imp in comp.impacts[s]) for s in SHOES}
    return out


def contact_lost(imp: Impact) -> bool:
    """Whether the vertical GRF returns to zero after it has first risen: the foot leaves the ground in the window."""
    f = np.asarray(imp.grf, dtype=float)
    on = np.flatnonzero(f > 0)
    return bool(on.size and np.any(f[on[0]:] <= 0))


def effective_mass(imp: Impact, vz_touchdown: float) -> float:
    """Wright's second definition: the impulse of the vertical GRF over the window over the touchdown speed [kg]."""
    if not (math.isfinite(vz_touchdown) and vz_touchdown < 0):
        raise ValueError(f"parameter 'vz_touchdown' must be a downward (negative) velocity [m/s], got {vz_touchdown!r}")
    return float(np.trapezoid(imp.grf, imp.t) / -vz_touchdown)


# ============================================================================ the fit
def cost_terms(imp: Impact, target: Touchdown, spread: Mapping[str, float]) -> dict:
    """Wright's cost I (eqn (3)) split by term, on the target's samples after touchdown."""
    ti = target.t[1:]
    out = {"grf": float(np.sum((np.interp(ti, imp.t, imp.grf) - target.grf[1:]) ** 2) / spread["grf"] ** 2)}
    for j in COST_JOINTS:
        out[j] = float(np.sum((np.interp(ti, imp.t, imp.angles[j]) - target.angles[j][1:]) ** 2) / spread[j] ** 2)
    return out


#: Cost of a candidate whose simulation fails (counted in the fit's record, never silent).
FAILED_COST = 1e9


def stimulation_cost(x, model, target: Touchdown, spread, shoe="soft", failures: list | None = None) -> float:
    """I of one stimulation vector (:meth:`StepStimulation.from_vector`).

    A candidate whose simulation fails (:class:`runimpact.planar.PlanarSimulationError`)
    costs :data:`FAILED_COST`; its message is appended to ``failures`` when given.
    """
    try:
        imp = simulate_touchdown(model, target, StepStimulation.from_vector(x, tuple(model.muscles)), shoe=shoe)
    except _pl.PlanarSimulationError as exc:
        if failures is not None:
            failures.append(str(exc))
        return FAILED_COST
    return float(sum(cost_terms(imp, target, spread).values()))


def fit_stimulation(model, runner: RunnerTouchdowns, *, settings: Mapping | None = None,
                    target: Touchdown | None = None) -> dict:
    """Fit the step stimulations to the runner's mean touchdown in the soft shoe (Wright 2.5).

    ``target``: fit to this touchdown instead (e.g. :func:`designed_target`),
    still normalised by the runner's spread.

    A seeded ``scipy.optimize.differential_evolution`` over each muscle's
    onset (:data:`ONSET_BOUNDS`) and level (:data:`LEVEL_BOUNDS`), without
    polishing; the best cost of every generation is recorded, so that a
    shorter run with the same settings repeats the start of the record.

    Returns
    -------
    dict
        ``x`` (best vector), ``cost``, ``terms``, ``history`` (best cost per
        generation), ``nfev``, ``failed`` (candidates whose simulation
        failed, each costed :data:`FAILED_COST`) and ``failures`` (their first
        messages), ``settings``, ``runner`` (identity), ``muscles``,
        ``at_bound`` (variables within 1 % of a bound; a
        :class:`runimpact.fit.FitBoundWarning` names them).
    """
    from scipy.optimize import differential_evolution
    s = {**FIT_SETTINGS, **dict(settings or {})}
    target = runner.mean() if target is None else target
    spread = runner.spread()
    muscles = tuple(model.muscles)
    bounds = [b for _ in muscles for b in (ONSET_BOUNDS, LEVEL_BOUNDS)]
    history, failures = [], []

    def record(xk, convergence=None):
        history.append(stimulation_cost(xk, model, target, spread))

    res = differential_evolution(stimulation_cost, bounds, args=(model, target, spread, "soft", failures),
                                 popsize=s["popsize"],
                                 maxiter=s["maxiter"], seed=s["seed"], mutation=tuple(s["mutation"]),
                                 recombination=s["recombination"], polish=False, tol=0.0, callback=record,
                                 init="latinhypercube")
    x = [float(v) for v in res.x]
    imp = simulate_touchdown(model, target, StepStimulation.from_vector(x, muscles))
    at_bound = [f"{'onset' if i % 2 == 0 else 'level'} {muscles[i // 2]}" for i, (v, (lo, hi)) in
                enumerate(zip(x, bounds)) if min(v - lo, hi - v) < 0.01 * (hi - lo)]
    if at_bound:
        warnings.warn("stimulation fit: " + ", ".join(f"{b} = {v:.4g}" for b, v in
                                                      ((b, x[_bound_index(b, muscles)]) for b in at_bound))
                      + " ended within 1 % of a bound", _fit.FitBoundWarning, stacklevel=2)
    return {"x": x, "cost": float(res.fun), "terms": cost_terms(imp, target, spread), "history": history,
            "failed": len(failures), "failures": sorted(set(failures))[:5],
            "nfev": int(res.nfev), "settings": {k: (list(v) if isinstance(v, tuple) else v) for k, v in s.items()},
            "runner": runner.identity(), "muscles": list(muscles), "at_bound": at_bound,
            "message": str(res.message)}


#: The designed check's planted stimulations (a known truth, not a fit): onset [s], level [-] per muscle.
#: The vasti's onset lies between two nodes of the excitation grid (it acts from the next node, 10 ms).
PLANTED = {"iliopsoas": (-0.03, 0.2), "rectus_femoris": (-0.02, 0.3), "glutei": (-0.05, 0.4),
           "hamstrings": (-0.04, 0.5), "vasti": (0.009, 0.6), "gastrocnemius": (-0.06, 0.4),
           "soleus": (-0.05, 0.5), "tibialis_anterior": (-0.08, 0.3)}
#: The stored fit of the designed check, next to this module.
RECOVERY_FILE = Path(__file__).with_name("passive_regulation_recovery_fit.json")


def planted_stimulation() -> StepStimulation:
    """:data:`PLANTED` as a :class:`StepStimulation`."""
    return StepStimulation({m: u for m, (_, u) in PLANTED.items()}, {m: t for m, (t, _) in PLANTED.items()})


def designed_target(model, runner: RunnerTouchdowns, planted: StepStimulation) -> Touchdown:
    """The runner's mean touchdown with its GRF and angles replaced by the model's with ``planted`` (soft shoe).

    The truth of the designed check is known: the fit to it (:func:`fit_stimulation`
    with ``target=``) should return ``planted`` and a cost near zero.
    """
    mean = runner.mean()
    imp = simulate_touchdown(model, mean, planted)
    return Touchdown(-2, mean.q0, mean.u0, mean.com_velocity, mean.t.copy(), np.interp(mean.t, imp.t, imp.grf),
                     {j: np.interp(mean.t, imp.t, imp.angles[j]) for j in COST_JOINTS})


def make_recovery_fit(path=RECOVERY_FILE) -> dict:  # pragma: no cover - made by hand (minutes)
    """The designed check's full fit (:data:`FIT_SETTINGS`), stored at ``path`` with the planted vector."""
    runner = load_touchdowns(RUNNER["subject"], RUNNER["speed"], side=RUNNER["side"])
    model = wright_model(runner.mass, runner.height, runner.sex)
    planted = planted_stimulation()
    fit = fit_stimulation(model, runner, target=designed_target(model, runner, planted))
    fit["planted"] = planted.vector(tuple(model.muscles))
    Path(path).write_text(json.dumps(fit, indent=1) + "\n")
    return fit


def _bound_index(label: str, muscles) -> int:
    kind, m = label.split(" ", 1)
    return 2 * list(muscles).index(m) + (0 if kind == "onset" else 1)


def stored_fit(path=FIT_FILE, runner: RunnerTouchdowns | None = None) -> dict:
    """The stored fit (:func:`fit_stimulation`); with ``runner``, checked to belong to it.

    Raises
    ------
    FileNotFoundError
        If the file is missing (make it with :func:`make_stored_fit`).
    ValueError
        If ``runner`` is given and is not the runner of the stored fit.
    """
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"no stored stimulation fit at {p}; make it with "
                                f"runimpact.studies.passive_regulation.make_stored_fit()")
    fit = json.loads(p.read_text())
    if runner is not None and fit["runner"] != runner.identity():
        raise ValueError(f"the stored fit belongs to {fit['runner']}, not to {runner.identity()}")
    return fit


def stimulation_from_fit(fit: Mapping) -> StepStimulation:
    """The :class:`StepStimulation` of a stored fit."""
    return StepStimulation.from_vector(fit["x"], tuple(fit["muscles"]))


# ========================================================================= comparison
def comparison(length: float | None = None) -> list:
    """The chapter's checks of printed statements that have no target of their own.

    Parameters
    ----------
    length : float, optional
        Sole length [m] (default: the model's foot for the stature of Wright's model male).

    Returns
    -------
    list of runimpact.book.report.ComparisonRow
        Eqn (2) applied to a sole of squares (per-square strips against one
        region); eqn (2)'s denominator against its numerator's rule; the
        three names of the loading rate.
    """
    from ..book.report import ComparisonRow
    stature = float(published(SETUP_IDS["height"], si=True))          # Wright's model male [m]
    L = _ms.foot_geometry(stature).length if length is None else float(length)
    sole = sole_layout(L)
    u = uniform_compression(sole, 0.005, 0.0)
    ap, w = PENDULUM_AREA, STRIP_WIDTH
    f_sq = _ct.wright_area_factor(ap, Ap=ap, w=w)
    circle = (ap + 2 * w * math.sqrt(math.pi * ap)) / (ap + w * math.sqrt(math.pi * ap))
    return [
        ComparisonRow(
            "Wright et al. sole", f"eqn (2): each of the {_count('n_elements')} regions with its own perimeter strip w",
            f"f = (A + 4 w sqrt(A)) / (A_p + w sqrt(pi A_p)), w = {w:g} m",
            f"{sole.n_elements} squares of {1e3 * sole.side:.1f} mm: summed f = {sole.total_factor:.2f}, one region "
            "of the "
            f"whole area f = {sole.total_factor / u['ratio']:.2f} (ratio {u['ratio']:.2f})",
            "not additive",
            "adjacent squares count their shared edges twice; the chapter follows the print (the sole is "
            "stiffer than one region of its area), and without the strip (w = 0) the factors add up exactly"),
        ComparisonRow(
            "Wright et al. sole", "eqn (2): the pendulum's effective area in the denominator",
            "A_p + w sqrt(pi A_p)",
            f"the numerator's rule for a circle (area plus w times perimeter) is A_p + 2 w sqrt(pi A_p), "
            f"{circle:.3f} times the printed value; a square of the pendulum's area has f = {f_sq:.2f}",
            "inconsistent (factor 2)", "used as printed (runimpact.contact.wright_area_factor)"),
        ComparisonRow(
            "Wright et al. measures", "the loading rate: methods 2.6, abstract, results 3.2",
            f"'mean rates of loading over the first {1e3 * WINDOW:g} ms'; 'peak rates of loading'; 'initial rates "
            "of loading'",
            f"the methods alone say how the rate was computed; three readings computed: mean over {1e3 * WINDOW:g} ms "
            "(decides the claim), mean from touchdown to the peak, the largest rate",
            "named three ways, defined once",
            "the claim follows the methods' definition; the other two readings are shown beside it"),
    ]


# ========================================================================== scorecard
def _fmt_counts(test) -> str:
    return f"{test['hard_higher']} higher in the hard shoe, {test['soft_higher']} in the soft"


@reproduces(*CLAIM_IDS.values(), SPLIT_ID, chapter=CHAPTER)
def shoe_hardness_study() -> Mapping[str, Outcome]:
    """Wright's three claims and the 5/4 split on the planar model and nine touchdowns of :data:`RUNNER`."""
    runner = load_touchdowns(RUNNER["subject"], RUNNER["speed"], side=RUNNER["side"])
    model = wright_model(runner.mass, runner.height, runner.sex)
    fit = stored_fit(runner=runner)
    comp = compare_shoes(model, runner, stimulation_from_fit(fit))
    claims = decide_claims(comp)
    common = (f"Planar reduction of Wright's leg (HAT, thigh, shank, rigid foot; 8 of the 12 muscles with Table 1 "
              f"forces; {sum(SOLE_ROWS)} sole squares in {len(SOLE_ROWS)} rows with the Table 2 laws and eqn (2)); "
              f"step stimulations fitted to the runner's mean touchdown in the soft shoe (cost I = "
              f"{fit['cost']:.0f}); nine measured touchdowns of {runner.subject} at {runner.speed:g} m/s "
              f"in place of nine subjects; {1e3 * WINDOW:.0f} ms windows.")
    pk = claims["peak"][1]
    lr = claims["loading_rate"][1]
    alt = {m: paired_test(comp.values(m, "hard"), comp.values(m, "soft"))
           for m in ("rate_to_peak", "peak_loading_rate", "peak_knee_rate")}
    others = {k: v for k, v in stimulation_variants(stimulation_from_fit(fit)).items() if k != "fitted"}
    sens = stimulation_sensitivity(model, runner, others)
    sens_text = "; ".join(f"{k}: {v['peak']['hard_higher']} of {len(runner.touchdowns)} higher in the hard shoe "
                          f"({v['peak']['mean_difference']:+.0f} N, p = {v['peak']['p']:.2g})"
                          for k, v in sens.items())
    kn = claims["knee"][1]
    out = {
        CLAIM_IDS["peak"]: Outcome(claims["peak"][0], (
            f"Paired t-test of the impact peaks (largest vertical GRF in the window), hard vs soft: "
            f"t = {pk['t']:.2f}, p = {pk['p']:.3g} (not significant if p >= {ALPHA}); mean difference "
            f"{pk['mean_difference']:+.0f} N (95 % CI {pk['ci95'][0]:+.0f} to {pk['ci95'][1]:+.0f} N); "
            f"{_fmt_counts(pk)}. Other stimulations (fitted onsets with half the levels; every muscle at 0.1 "
            f"from 50 ms before touchdown; none): {sens_text}. " + common)),
        CLAIM_IDS["loading_rate"]: Outcome(claims["loading_rate"][0], (
            f"Decided on the mean loading rate over the window (the definition of Wright's methods, 2.6), "
            f"hard vs soft: {_fmt_counts(lr)}; mean difference {lr['mean_difference'] / 1e3:+.1f} kN/s. "
            f"Other readings, not deciding: mean rate from touchdown to the impact peak, "
            f"{_fmt_counts(alt['rate_to_peak'])}; largest rate (the abstract's 'peak rates'), "
            f"{_fmt_counts(alt['peak_loading_rate'])}. " + common)),
        CLAIM_IDS["knee"]: Outcome(claims["knee"][0], (
            f"Decided on the mean knee-flexion rate over the window, hard vs soft: {_fmt_counts(kn)}; mean "
            f"difference {kn['mean_difference']:+.2f} rad/s; the largest rate: "
            f"{_fmt_counts(alt['peak_knee_rate'])}. " + common)),
        SPLIT_ID: Outcome([pk["hard_higher"], pk["soft_higher"]], (
            "Touchdowns whose impact peak is higher in the hard / in the soft shoe. " + common)),
    }
    return out


def make_stored_fit(path=FIT_FILE) -> dict:  # pragma: no cover - the stored fit is made by hand (minutes)
    """Run the full stimulation fit of :data:`RUNNER` (:func:`fit_stimulation`) and store it at ``path``."""
    runner = load_touchdowns(RUNNER["subject"], RUNNER["speed"], side=RUNNER["side"])
    model = wright_model(runner.mass, runner.height, runner.sex)
    fit = fit_stimulation(model, runner)
    Path(path).write_text(json.dumps(fit, indent=1) + "\n")
    return fit
