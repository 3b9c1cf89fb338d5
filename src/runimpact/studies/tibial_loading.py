"""Cushioning and tibial loading (Miller & Hamill 2009): the chapter's study.

Miller & Hamill (2009) simulated two runners, a man and a woman
(:data:`SUBJECTS`; they, the impact phase and the SEC's design strain are
read from the targets table's rows of kind ``input``, :data:`INPUT_IDS`),
with a planar musculoskeletal model: Hill muscles
(Appendix B), wobbling masses (Appendix A) and three contact elements under
each foot.  This module computes

- what the paper's appendices determine without its subjects' data: the
  series elastic element's force at the paper's design strain
  (:data:`SEC_DESIGN_STRAIN`, ``mh09.muscle.sec``), with the paper's K and
  C_K (:mod:`runimpact.muscles`); the damping ratio,
  stiffness and damping of the thigh and calf wobbling masses of the two
  subjects (``mh09.wobble.thigh``, ``mh09.wobble.calf``) from the printed
  damped frequencies and damping rates, de Leva's segment masses and the
  paper's wobbling fractions (:mod:`runimpact.wobbling`);
- the softer / normal / harder shoe comparison (section 2.6 and 3.2) on any
  musculoskeletal model and initial state (:func:`shoe_comparison`): heel
  elements whose impact-test chord slopes are the published ones
  (``mh09.shoe.slopes``, :func:`heel_slopes`; :func:`heel_elements`, through
  :func:`runimpact.contact.solve_for_slope`) swapped into the model's heel
  contact while the muscle excitations stay fixed, and for each shoe the
  impact peak, the 20--80 % loading rate, the peak tibial compression and
  shear and the ankle's peak angle and angular velocity in the impact phase
  (:func:`stance_measures`); the test of ``mh09.claim.lr_better_surrogate``
  (:func:`surrogate_test`).

The tracking's designed check (:func:`designed_check`, stored result read by
:func:`load_designed_check`): a synthetic runner (:data:`DESIGNED`) is
simulated with planted excitation nodes and tracked again from flat
excitations; its GRF and joint angles come back, its excitation nodes do
not (the muscles are redundant).

The chapter (:func:`chapter_comparison`) runs the shoe comparison on the
stored full tracking fit of RBDS008's stance (:func:`tracked_setup`,
:mod:`runimpact.tracking`): a real runner in place of the paper's two, with
fallback muscle parameters, so every shoe row is ``differs``, with the
reason in its note.  :func:`untracked_setup` gives the same comparison on
constant, untracked excitations (the paper's male body and speed).

Decisions (each stated in the scorecard notes)
----------------------------------------------
- sigma is read as a decay rate in 1/s (:mod:`runimpact.wobbling` gives the
  reasons; the Hz reading is reported beside it).
- The rows carry the closed-form identification, the damping ratio of the
  under-damped theory that the paper says it used; the paper's printed
  iteration (A2 with the undamped frequency, iterated with A3) is reported
  beside it and gives a slightly lower zeta (:func:`wobble_checks`).
- Status of the wobbling rows (published value "computed", so the study
  decides by an explicit test, :func:`wobble_checks`): ``reproduced`` when
  (i) the closed-form k and c, as a free vibration, return the printed f_DN
  and sigma to 1e-9, (ii) the paper's iteration converges to the root of
  its printed system, and (iii) k and c satisfy A3, A5 and A6; otherwise
  ``differs``.  The paper prints no zeta, k or c, so "reproduced" says that
  Appendix A's computation is carried out from its printed inputs and is
  self-consistent, not that the paper's own numbers were matched.
- The heel elements keep the model's heel ``d2`` and ``c`` and have their
  force scale ``d1`` solved, in the impact test the shoes chapter assumes
  (Aerts & De Clercq's pendulum, :data:`HEEL_TEST`), with the 20--80 %
  chord as the slope: the paper gives neither the element's parameters nor
  the test nor the slope's definition.
- The impact phase is the paper's (:data:`IMPACT_PHASE`, the first part of
  stance that it analysed).  The impact peak is the paper's outcome, the largest
  vertical GRF of the impact phase; the loading rate is the paper's, the
  slope between 20 and 80 % "of the time from heel-strike to the impact
  peak" (:func:`runimpact.metrics.loading_rate_mean` over that window);
  20--80 % of the rise in force (:func:`runimpact.metrics.loading_rate_20_80`,
  the reading of the paper's source, Milner et al. 2006) is reported beside
  it.  The peak shear is the largest magnitude of the shear in the impact
  phase.  The ankle angle is dorsiflexion positive (Table 1's values and the
  Results' "more dorsiflexed"); its peak is the largest angle after the
  phase's most plantarflexed instant, and its peak velocity the largest
  dorsiflexion velocity after that instant (the paper's "speed of ankle
  dorsiflexion during impact (following the rapid plantarflexion
  immediately after heel-strike)").
- Every maximum over the phase is flagged when it is the phase's last sample
  (:data:`EDGE_MEASURES`): a force still rising at the phase's end has no
  peak there.  On the tracked model the softer heel delays the forefoot's
  landing past the phase, so its impact peak, compression and shear are such values and its
  ankle still plantarflexes; the notes say so and give the measures on the
  shortest phase that holds every shoe's impact peak
  (:func:`impact_event_window`).  :func:`window_sensitivity` gives the
  measures and the claim's conditions on other phase lengths, and
  :func:`measured_ankle` the tracked runner's own ankle from its markers.
- ``mh09.claim.lr_better_surrogate`` is decided by :data:`SURROGATE_TEST`
  (:func:`claim_test`): the compression must rank the shoes as the loading
  rate does, the impact peak must follow it less well, and the verdict must
  not rest on values at the phase's end nor change on the other phases of
  :data:`WINDOWS`.
"""

from __future__ import annotations

import functools
import math
from pathlib import Path
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

from .. import contact as _ct
from .. import metrics as _me
from .. import muscles as _mu
from .. import musculoskeletal as _ms
from .. import wobbling as _wb
from ..book import scorecard as _sc
from ..book.report import ComparisonRow
from ..book.scorecard import Outcome, reproduces
from ..constants import G

__all__ = ["CHAPTER", "SEC_ID", "WOBBLE_IDS", "INPUT_IDS", "paper_subject", "SUBJECTS", "Subject", "SEC_DESIGN_STRAIN",
           "sec_force_at_four_percent",
           "subject_wobbling", "wobble_values", "wobble_checks", "wobble_outcome", "sec_check",
           "wobbling_check", "wobble_table", "literal_eccentric_velocity", "comparison",
           "IMPACT_PHASE", "CONDITIONS", "SHOE_IDS", "CLAIM_ID", "HEEL_TEST", "SURROGATE_TEST",
           "heel_slopes", "HeelElement", "heel_element", "heel_elements", "with_heel", "stance_measures",
           "ShoeRun", "ShoeComparison", "shoe_comparison", "SurrogateTest", "surrogate_test", "Setup",
           "UNTRACKED", "untracked_setup", "fit_setup", "TRACKING_CACHE", "tracked_setup",
           "chapter_comparison", "shoe_outcomes", "shoe_check",
           "paper_surrogate_tests", "EDGE_MEASURES", "WINDOWS", "window_sensitivity",
           "ClaimVerdict", "claim_test", "impact_event_window", "measured_ankle",
           "DESIGNED", "DESIGNED_CACHE", "JOINTS", "DesignedCheck", "designed_model", "designed_truth",
           "designed_errors", "designed_check", "save_designed_check", "load_designed_check"]

#: The chapter (``book/tibial-loading.ipynb``).
CHAPTER = "tibial-loading"
SEC_ID = "mh09.muscle.sec"
WOBBLE_IDS = {"thigh": "mh09.wobble.thigh", "calf": "mh09.wobble.calf"}


@dataclass(frozen=True)
class Subject:
    """One of the paper's two runners.

    Attributes
    ----------
    label : str
    mass : float
        Body mass [kg].
    sex : str
        ``"male"`` or ``"female"`` (which half of de Leva's table).
    speed : float
        Running speed [m/s].
    stature : float
        Height [m].
    """

    label: str
    mass: float
    sex: str
    speed: float
    stature: float


#: Target ids of the paper's set-up values (rows of kind ``input``: read, glued, never scored).
#: Per subject: height (Methods 2.1) [m], body mass (2.1) [kg], running speed (2.3, the
#: self-reported 5-km training pace) [m/s]; the impact phase (2.6) [ms]; the SEC design strain
#: (Appendix B.5) [%].
INPUT_IDS = {**{(sex, k): f"mh09.subject.{sex}.{k}" for sex in ("male", "female")
                for k in ("height", "mass", "speed")},
             "impact_phase": "mh09.impact_phase", "sec_strain": "mh09.muscle.sec_strain"}


def paper_subject(sex: str) -> Subject:
    """One of the paper's subjects, read from the targets table.

    Parameters
    ----------
    sex : str
        ``"male"`` or ``"female"``.

    Returns
    -------
    Subject
        Labelled ``sex``, with body mass [kg], running speed [m/s] and stature [m]
        as Miller & Hamill give them (Methods 2.1 and 2.3).
    """
    if sex not in ("male", "female"):
        raise ValueError(f"sex must be 'male' or 'female', not {sex!r}")
    value = {k: float(_sc.published(INPUT_IDS[sex, k])) for k in ("height", "mass", "speed")}
    return Subject(sex, value["mass"], sex, value["speed"], value["height"])


#: The paper's subjects, read from the targets table (:func:`paper_subject`): inputs of the
#: study, not results.
SUBJECTS = (paper_subject("male"), paper_subject("female"))

#: The SEC strain at which Miller & Hamill's K and C_K were chosen to give F_o [-] (Appendix B.5,
#: after Ettema & Huijing 1989), read from the targets table (printed there in %).  An input of
#: ``mh09.muscle.sec``, whose published value is the force.
SEC_DESIGN_STRAIN = float(_sc.published(INPUT_IDS["sec_strain"])) / 100.0


def sec_force_at_four_percent(k: float = _mu.SEC_K, ck: float = _mu.SEC_CK) -> float:
    """F_m / F_o of the SEC (B11--B12) at the paper's design strain :data:`SEC_DESIGN_STRAIN` [-].

    Parameters
    ----------
    k, ck : float, optional
        SEC stiffness K and scaling coefficient C_K [-] (the paper's by default).
    """
    return _mu.sec_force(1.0 + SEC_DESIGN_STRAIN, 1.0, 1.0, k, ck)


def subject_wobbling(subject: Subject, segment: str, *, sigma_unit: str = "1/s",
                     method: str = "closed-form") -> dict:
    """Both spring--dampers of a subject's thigh or calf wobbling mass (:func:`runimpact.wobbling.identify_segment`)."""
    if not isinstance(subject, Subject):
        raise ValueError(f"subject must be a Subject, got {subject!r}")
    return _wb.identify_segment(subject.mass, segment, subject.sex, sigma_unit=sigma_unit, method=method)


def wobble_values(segment: str, subjects=SUBJECTS, *, sigma_unit: str = "1/s",
                  method: str = "closed-form") -> list[float]:
    """The scorecard value of a wobbling row.

    Returns
    -------
    list of float
        For each subject in order: zeta_long, zeta_perp [-], k_long,
        k_perp [N/m], c_long, c_perp [N s/m].
    """
    out = []
    for s in subjects:
        r = subject_wobbling(s, segment, sigma_unit=sigma_unit, method=method)
        out += [r["long"].zeta, r["perp"].zeta, r["long"].k, r["perp"].k, r["long"].c, r["perp"].c]
    return out


def wobble_checks(segment: str, subjects=SUBJECTS) -> dict:
    """The explicit tests that decide a wobbling row's status (module docstring).

    Returns
    -------
    dict
        ``free_vibration`` (largest relative error of f_DN and sigma
        returned by the closed-form k, c), ``iteration`` (largest difference
        between the paper's iteration and its printed system's root),
        ``equations`` (largest relative residual of A3, A5, A6), ``passed``
        (bool), ``zeta_gap`` (largest relative difference between the
        iteration's and the closed form's zeta) and ``decay_gap`` (largest
        relative shortfall of the iteration's decay rate).
    """
    fv = it = eq = zgap = dgap = 0.0
    for s in subjects:
        closed = subject_wobbling(s, segment)
        paper = subject_wobbling(s, segment, method="paper-iteration")
        for d in _wb.DIRECTIONS:
            c, p = closed[d], paper[d]
            f, sig = _wb.free_vibration(c.mass, c.k, c.c)
            fv = max(fv, abs(f / c.f_dn - 1), abs(sig / c.sigma - 1))
            it = max(it, abs(p.zeta - _wb.damping_ratio_printed(p.f_dn, p.sigma)))
            eq = max(eq, abs(c.f_n * math.sqrt(1 - c.zeta ** 2) / c.f_dn - 1),
                     abs(c.k / (c.mass * (2 * math.pi * c.f_n) ** 2) - 1),
                     abs(c.c / (2 * c.zeta * math.sqrt(c.k * c.mass)) - 1))
            zgap = max(zgap, 1 - p.zeta / c.zeta)
            dgap = max(dgap, 1 - _wb.free_vibration(p.mass, p.k, p.c)[1] / p.sigma)
    passed = fv < 1e-9 and it < 1e-10 and eq < 1e-12
    return {"free_vibration": fv, "iteration": it, "equations": eq, "passed": passed,
            "zeta_gap": zgap, "decay_gap": dgap}


def _fmt_row(values) -> str:
    z1, z2, k1, k2, c1, c2 = values
    return (f"zeta {z1:.4f}/{z2:.4f}, k {k1 / 1e3:.1f}/{k2 / 1e3:.1f} kN/m, c {c1:.1f}/{c2:.1f} N s/m")


def wobble_outcome(segment: str, subjects=SUBJECTS) -> Outcome:
    """The scorecard outcome of ``mh09.wobble.<segment>`` (value, note, status by :func:`wobble_checks`)."""
    closed = wobble_values(segment, subjects)
    paper = wobble_values(segment, subjects, method="paper-iteration")
    hz = wobble_values(segment, subjects, sigma_unit="Hz")
    chk = wobble_checks(segment, subjects)
    f_l, s_l = _wb.MH09_VIBRATION[segment]["long"]
    f_p, s_p = _wb.MH09_VIBRATION[segment]["perp"]
    masses = ", ".join(f"{s.label} {s.mass:g} kg: {_wb.wobbling_mass(s.mass, segment, s.sex):.3f} kg"
                       for s in subjects)
    parts = []
    for i, s in enumerate(subjects):
        parts.append(f"{s.label}: {_fmt_row(closed[6 * i:6 * i + 6])}")
    paper_parts = "; ".join(f"{s.label}: {_fmt_row(paper[6 * i:6 * i + 6])}" for i, s in enumerate(subjects))
    note = (f"Value, for each subject (male, female): zeta long/perp [-], k long/perp [N/m], c long/perp "
            f"[N s/m] of the {segment} wobbling mass, from f_DN {f_l:g}/{f_p:g} Hz and sigma {s_l:g}/{s_p:g} "
            f"read as decay rates in 1/s; closed form zeta = sigma/sqrt(sigma^2 + (2 pi f_DN)^2), "
            f"f_N (A3), k (A5), c (A6). Wobbling masses = the paper's fraction "
            f"{100 * _wb.MH09_WOBBLING_FRACTIONS[segment]:.0f} % of de Leva's (1996) segment mass ({masses}). "
            + "; ".join(parts) + ". "
            f"The paper's printed iteration (A2 with f_N, iterated with A3) converges to {paper_parts}: "
            f"zeta up to {100 * chk['zeta_gap']:.1f} % lower, and its k, c decay up to "
            f"{100 * chk['decay_gap']:.1f} % slower than the printed sigma. Reading sigma in Hz "
            f"(decay 2 pi sigma) would give zeta {hz[0]:.2f}/{hz[1]:.2f}, no measurable oscillation. "
            f"Test: the closed-form k, c return f_DN and sigma (largest error {chk['free_vibration']:.1e}), "
            f"the iteration reaches its printed system's root, A3/A5/A6 hold. The paper prints no zeta, "
            f"k or c: 'reproduced' means Appendix A computed from its printed inputs, not a match of "
            f"unpublished numbers.")
    return Outcome(closed, note, status="reproduced" if chk["passed"] else "differs")


@reproduces(SEC_ID, chapter=CHAPTER)
def sec_check() -> Mapping[str, Outcome]:
    """``mh09.muscle.sec``: the SEC force at :data:`SEC_DESIGN_STRAIN` with the paper's K and C_K [F_o]."""
    value = sec_force_at_four_percent()
    note = (f"F_m/F_o = C_K (exp({SEC_DESIGN_STRAIN:g} K) - 1) with K = {_mu.SEC_K:g}, C_K = {_mu.SEC_CK:g} "
            "(B11-B12); "
            f"the strain at which F_m = F_o exactly is ln(1 + 1/C_K)/K = {100 * _mu.sec_strain_at_fo():.4f} %. "
            "Judged at the printed precision of 1.000 (half a unit in its last digit), rtol 0.")
    return {SEC_ID: Outcome(value, note, rtol=0.0)}


@reproduces(*WOBBLE_IDS.values(), chapter=CHAPTER)
def wobbling_check() -> Mapping[str, Outcome]:
    """``mh09.wobble.thigh`` and ``mh09.wobble.calf`` for the paper's two subjects (:func:`wobble_outcome`)."""
    return {WOBBLE_IDS[seg]: wobble_outcome(seg) for seg in WOBBLE_IDS}


def wobble_table(subjects=SUBJECTS) -> list[list]:
    """Rows for the chapter: subject, segment, direction, mass [kg], f_DN [Hz], sigma [1/s],
    zeta closed form, zeta paper's iteration, zeta (sigma in Hz), f_N [Hz], k [kN/m], c [N s/m]."""
    rows = []
    for s in subjects:
        for seg in ("thigh", "calf"):
            closed = subject_wobbling(s, seg)
            paper = subject_wobbling(s, seg, method="paper-iteration")
            hz = subject_wobbling(s, seg, sigma_unit="Hz")
            for d in _wb.DIRECTIONS:
                c = closed[d]
                rows.append([s.label, seg, d, c.mass, c.f_dn, c.sigma, c.zeta, paper[d].zeta, hz[d].zeta,
                             c.f_n, c.k / 1e3, c.c])
    return rows


def literal_eccentric_velocity(force_ratio: float, p: _mu.MuscleParameters | None = None) -> float:
    """CC velocity [m/s] of B9--B10 read literally (denominator ``F_m - C_S F_ov``) at A = 1, F_L = 1.

    Parameters
    ----------
    force_ratio : float
        F_m / F_ov [-], between 1 and C_S (a lengthening load).
    p : MuscleParameters, optional
        The muscle (default: gait10dof18musc's soleus with the fallbacks).
    """
    p = p or _mu.opensim_parameters("soleus")
    r = float(force_ratio)
    if not 1.0 < r < p.plateau:
        raise ValueError(f"force_ratio must lie between 1 and the plateau {p.plateau}, got {force_ratio!r}")
    fov = p.f_max
    a = p.a_rel * p.f_max
    b = p.b_rel * p.l_opt
    s = b * (p.plateau * fov - fov) / (fov + a)
    f = r * fov
    return s * (f - fov) / (f - p.plateau * fov)


def comparison() -> list[ComparisonRow]:
    """The chapter's checks of printed statements that have no target of their own.

    Returns
    -------
    list of ComparisonRow
        B9--B10 as printed (the sign), the unit of C_K, the printed A2 and
        its iteration, the unit of sigma.
    """
    p = _mu.opensim_parameters("soleus")
    v_lit = literal_eccentric_velocity(1.2, p)
    v_adopted = _mu.cc_velocity(1.2 * p.f_max, p.f_max, p.l_opt)
    slopes = _mu.force_velocity_slopes(p.f_max, p.l_opt)
    thigh = wobble_checks("thigh")
    calf = wobble_checks("calf")
    z_cf = [_wb.damping_ratio(*_wb.MH09_VIBRATION[s][d]) for s in _wb.MH09_VIBRATION for d in _wb.DIRECTIONS]
    z_hz = [_wb.damping_ratio(f, 2 * math.pi * sg) for s in _wb.MH09_VIBRATION
            for f, sg in _wb.MH09_VIBRATION[s].values()]
    return [
        ComparisonRow(
            "Hill muscle", "Appendix B, eqs B9-B10: eccentric force-velocity, as printed",
            "v = S (F - F_ov)/(F - C_S F_ov), S = b (C_S F_ov - F_ov)/(F_ov + a)",
            f"at F = 1.2 F_ov (soleus, A = 1): v = {v_lit / p.l_opt:.2f} L_o/s, shortening under a "
            f"lengthening load; adopted (C_S F_ov - F): v = +{v_adopted / p.l_opt:.2f} L_o/s",
            "inconsistent (sign)",
            f"the adopted reading is value- and slope-continuous at v = 0 (dv/dF = "
            f"{slopes['concentric']:.3g} m/(s N) on both sides); the literal one flips the slope's sign"),
        ComparisonRow(
            "Hill muscle", "Appendix B.5: the SEC's scaling coefficient", f"C_K = {_mu.SEC_CK:g} N",
            "C_K multiplies F_o in B12 (F_m = F_o FDL): dimensionless", "unit inconsistent",
            "the value is used as printed, without a unit"),
        ComparisonRow(
            "wobbling masses", "Appendix A, eq A2 with f_N, iterated with A3",
            "zeta approximated iteratively (values not printed)",
            f"converges to the root of the printed system; zeta {100 * thigh['zeta_gap']:.1f} % (thigh) and "
            f"{100 * calf['zeta_gap']:.1f} % (calf) below the closed form; decay {100 * thigh['decay_gap']:.1f} "
            f"and {100 * calf['decay_gap']:.1f} % slower than sigma",
            "approximate", "the chapter carries the closed form zeta = sigma/sqrt(sigma^2 + (2 pi f_DN)^2)"),
        ComparisonRow(
            "wobbling masses", "Appendix A: the damping rates' unit", "printed in Hz",
            f"read as 1/s: zeta {min(z_cf):.2f}-{max(z_cf):.2f}; read as Hz (decay 2 pi sigma): zeta "
            f"{min(z_hz):.2f}-{max(z_hz):.2f}",
            "read as 1/s",
            "A2 adds sigma^2 to (2 pi f)^2, so sigma has the unit of an angular frequency; the Hz reading "
            "leaves no measurable oscillation"),
    ]


# ====================================================================================
# The shoe comparison (sections 2.6 and 3.2): softer / normal / harder heel elements
# ====================================================================================

#: The impact phase Miller & Hamill analysed [s] (2.6: only the initial impact phase was
#: analysed), read from the targets table (printed there in ms).
IMPACT_PHASE = float(_sc.published(INPUT_IDS["impact_phase"])) / 1e3
#: Impact phases [s] over which the chapter checks how the measures and the claim's test depend on
#: the phase's length (the paper's :data:`IMPACT_PHASE` and 10 ms either side of it).
WINDOWS = (IMPACT_PHASE - 0.010, IMPACT_PHASE, IMPACT_PHASE + 0.010)
#: The three shoes, softest first.
CONDITIONS = ("softer", "normal", "harder")
#: Scorecard rows of the shoe comparison, by what they hold.
SHOE_IDS = {
    "male.impact_change": "mh09.male.impact_change", "female.impact_change": "mh09.female.impact_change",
    "male.lr": "mh09.male.lr", "female.lr": "mh09.female.lr",
    "male.compression": "mh09.male.tibial_compression_change",
    "female.compression": "mh09.female.tibial_compression_change",
    "male.shear": "mh09.male.tibial_shear_change", "female.shear": "mh09.female.tibial_shear_change",
    "ankle.angle": "mh09.ankle.angle", "ankle.velocity": "mh09.ankle.velocity",
    "contact_bw": "mh09.tibial_contact_bw",
}
CLAIM_ID = "mh09.claim.lr_better_surrogate"
#: The heel element's impact test (not stated by the paper; the shoes chapter's assumption):
#: Aerts & De Clercq's pendulum as Wright et al. (1998) give it, mass [kg] and velocity [m/s].
HEEL_TEST: Mapping[str, float] = {"mass": float(_ct.WRIGHT_PENDULUM["mass"]),
                                  "velocity": float(_ct.WRIGHT_PENDULUM["velocity"])}

#: The test of ``mh09.claim.lr_better_surrogate``, stated before it is computed.
SURROGATE_TEST = (
    f"With the paper's measures (the first {1e3 * IMPACT_PHASE:.0f} ms of stance; the loading rate between "
    "20 and 80 % of the "
    "time from heel-strike to the impact peak), over the three shoes (softer, normal, harder), the claim "
    "holds when (1) the peak tibial compression ranks the shoes in the same order as the loading rate "
    "(both rise, or both fall, from one shoe to the next), (2) the impact peak follows the compression "
    "less well than the loading rate: either it ranks the shoes in another order, or its relative change "
    "from the softer to the harder shoe is smaller in magnitude than the loading rate's, and (3) the "
    "verdict does not rest on the phase's end: no shoe's impact peak or peak compression is the last "
    "sample of the phase (a force still rising there is not a peak), and (1) and (2) give the same verdict "
    "on impact phases of "
    + " and ".join(f"{1e3 * w:.0f}" for w in WINDOWS if w != IMPACT_PHASE) + " ms. Otherwise the claim fails.")


def heel_slopes() -> dict[str, float]:
    """Miller & Hamill's heel-element impact-test slopes, softer / normal / harder [N/m].

    Read from the targets table (``mh09.shoe.slopes``, printed in kN/m).
    """
    values = _sc.published("mh09.shoe.slopes", si=True)
    return dict(zip(CONDITIONS, (float(v) for v in values)))


@dataclass(frozen=True)
class HeelElement:
    """A heel contact element with a given impact-test slope.

    Attributes
    ----------
    condition : str
        ``"softer"``, ``"normal"``, ``"harder"`` or a label.
    slope : float
        Target chord slope [N/m].
    d1 : float
        Force scale [N] (solved).
    d2 : float
        Exponential rate [1/m] (the model's).
    c : float
        Damping per unit elastic force [s/m] (the model's).
    test : runimpact.contact.ImpactTest
        Its impact test (``test.slope`` is ``slope`` to the solver's tolerance).
    """

    condition: str
    slope: float
    d1: float
    d2: float
    c: float
    test: _ct.ImpactTest = field(repr=False)


def _heel_law(model: _ms.MusculoskeletalModel):
    for cp in model.skeleton.contacts:
        if cp.name == "heel":
            law = cp.vertical
            if not {"d1", "d2", "c"} <= set(law.roles):
                raise ValueError(f"model {model.skeleton.name!r}: the heel element's law "
                                 f"{type(law).__name__} has no force scale d1 with d2 and c "
                                 f"(an Anderson--Pandy element is needed)")
            return law
    raise ValueError(f"model {model.skeleton.name!r} has no contact element named 'heel'")


def heel_element(model: _ms.MusculoskeletalModel, slope: float, condition: str = "",
                 *, test: Mapping[str, float] = HEEL_TEST) -> HeelElement:
    """The model's heel element with its force scale ``d1`` solved for an impact-test slope.

    Parameters
    ----------
    model : runimpact.musculoskeletal.MusculoskeletalModel
        Its heel element's law and ``d2``, ``c`` are kept.
    slope : float
        Target 20--80 % chord slope of the impact test [N/m], > 0.
    condition : str
        A label.
    test : mapping
        ``mass`` [kg] and ``velocity`` [m/s] of the impact test.

    Returns
    -------
    HeelElement
    """
    law = _heel_law(model)
    values = model.skeleton.values()
    vals = {law.param(r): float(values[law.param(r)]) for r in law.roles}
    d1, t = _ct.solve_for_slope(law, vals, "d1", slope, mass=test["mass"], velocity=test["velocity"])
    return HeelElement(condition, float(slope), float(d1), vals[law.param("d2")], vals[law.param("c")], t)


def heel_elements(model: _ms.MusculoskeletalModel, slopes: Mapping[str, float] | None = None,
                  *, test: Mapping[str, float] = HEEL_TEST) -> dict[str, HeelElement]:
    """Heel elements for several slopes: condition -> :class:`HeelElement` (default :func:`heel_slopes`)."""
    slopes = heel_slopes() if slopes is None else dict(slopes)
    if not slopes:
        raise ValueError("parameter 'heel_slopes' must name at least one slope")
    return {name: heel_element(model, s, name, test=test) for name, s in slopes.items()}


def with_heel(model: _ms.MusculoskeletalModel, element: HeelElement) -> _ms.MusculoskeletalModel:
    """The model with its heel element replaced (controls and everything else unchanged)."""
    law = _heel_law(model)
    return model.with_params(**{law.param("d1"): element.d1, law.param("d2"): element.d2,
                                law.param("c"): element.c})


#: The measures of :func:`stance_measures` that are maxima over the impact phase; each is flagged when
#: the maximum is the phase's last sample (still rising at its end: a value at the edge, not a peak).
EDGE_MEASURES = ("impact_peak", "compression", "shear", "ankle_angle", "ankle_velocity")


def stance_measures(result: _ms.MusculoskeletalResult, *, window: float = IMPACT_PHASE) -> dict:
    """The outcome measures of one simulated stance, in the impact phase ``[0, window]``.

    The paper's definitions (section 2.6, Table 1, Discussion): the impact
    peak is the largest vertical GRF of the impact phase; the loading rate
    is the slope of the vertical GRF "between 20 and 80 % of the time from
    heel-strike to the impact peak"; the peak ankle angle and angular
    velocity are the largest dorsiflexion angle and dorsiflexion velocity
    "following the rapid plantarflexion immediately after heel-strike"
    (dorsiflexion positive, as Table 1's positive values and the Results'
    "more dorsiflexed" read).

    Parameters
    ----------
    result : runimpact.musculoskeletal.MusculoskeletalResult
        ``t[0]`` is heel-strike.
    window : float
        Length of the impact phase [s] (the paper's, :data:`IMPACT_PHASE`, by default).

    Returns
    -------
    dict
        ``impact_peak`` (:class:`runimpact.metrics.Peak`, the largest
        vertical GRF of the impact phase [N]); ``loading_rate`` [N/s] (the
        paper's: :func:`runimpact.metrics.loading_rate_mean` from 20 % to
        80 % of the time to that peak); ``loading_rate_force`` [N/s]
        (:func:`runimpact.metrics.loading_rate_20_80`, 20--80 % of the rise
        in force, Milner et al.'s reading); ``heel_transient``
        (:func:`runimpact.metrics.impact_peak` of the impact phase, or
        None); ``compression`` [N] (largest tibial compression); ``shear``
        [N] (largest magnitude of the tibial shear); ``ankle_min``
        (:class:`runimpact.metrics.Peak` of the most plantarflexed ankle
        angle of the phase [rad]); ``ankle_angle`` [rad] (largest angle
        from that instant on); ``ankle_velocity`` [rad/s] (largest
        dorsiflexion velocity from that instant on); ``ankle_dorsiflexes``
        (bool: the plantarflexion ends inside the phase; when it does not,
        ``ankle_angle`` and ``ankle_velocity`` are the phase's last
        samples, still plantarflexing, not a dorsiflexion peak); ``edge``
        (measure -> bool for :data:`EDGE_MEASURES`: the maximum is the
        phase's last sample); ``peak_at_end`` (``edge["impact_peak"]``).

    Raises
    ------
    ValueError
        If ``window`` is not positive or is longer than the simulation, or
        the force does not rise in the impact phase.
    """
    t = np.asarray(result.t)
    if not (isinstance(window, (int, float)) and math.isfinite(window) and window > 0):
        raise ValueError(f"parameter 'window' [s] must be > 0, got {window!r}")
    if window > t[-1] - t[0] + 1e-12:
        raise ValueError(f"parameter 'window' ({window} s) is longer than the simulated stance "
                         f"({t[-1] - t[0]:.4g} s)")
    w = t - t[0] <= window + 1e-12
    tw, fw = t[w], np.asarray(result.grf_z)[w]
    last = fw.size - 1
    i = int(np.argmax(fw))
    if i == 0:
        raise ValueError("the vertical GRF does not rise in the impact phase")
    peak = _me.Peak(float(tw[i]), float(fw[i]), i)
    t_p = float(tw[i] - tw[0])
    out = result.outputs
    angle = np.asarray(out["joint.ankle.angle"])[w]
    rate = np.asarray(out["joint.ankle.rate"])[w]
    comp = np.asarray(result.tibial_compression)[w]
    shear = np.abs(np.asarray(result.tibial_shear)[w])
    i_min = int(np.argmin(angle))
    i_ang = i_min + int(np.argmax(angle[i_min:]))
    i_vel = i_min + int(np.argmax(rate[i_min:]))
    i_tc, i_sh = int(np.argmax(comp)), int(np.argmax(shear))
    edge = {"impact_peak": i == last, "compression": i_tc == last, "shear": i_sh == last,
            "ankle_angle": i_ang == last, "ankle_velocity": i_vel == last}
    return {
        "impact_peak": peak,
        "loading_rate": _me.loading_rate_mean(tw, fw, tw[0] + 0.2 * t_p, tw[0] + 0.8 * t_p),
        "loading_rate_force": _me.loading_rate_20_80(tw, fw, peak=peak),
        "heel_transient": _me.impact_peak(tw, fw, rule="simulated", max_time=None),
        "compression": float(comp[i_tc]),
        "shear": float(shear[i_sh]),
        "ankle_min": _me.Peak(float(tw[i_min]), float(angle[i_min]), i_min),
        "ankle_angle": float(angle[i_ang]),
        "ankle_velocity": float(rate[i_vel]),
        "ankle_dorsiflexes": bool(i_min < last),
        "edge": {k: bool(v) for k, v in edge.items()},
        "peak_at_end": bool(edge["impact_peak"]),
    }


@dataclass(frozen=True)
class ShoeRun:
    """One shoe's stance: the heel element, the simulation and its measures (:func:`stance_measures`)."""

    element: HeelElement
    result: _ms.MusculoskeletalResult = field(repr=False)
    measures: Mapping[str, object]

    def __getitem__(self, key):
        return self.measures[key]


@dataclass(frozen=True)
class ShoeComparison:
    """The shoe comparison on one model and initial state.

    Attributes
    ----------
    runs : dict
        Condition -> :class:`ShoeRun`, in the order given.
    body_weight : float
        The model's weight [N].
    window : float
        The impact phase [s].
    model_heel_slope : float
        Impact-test chord slope of the model's own heel element [N/m].
    """

    runs: Mapping[str, ShoeRun]
    body_weight: float
    window: float
    model_heel_slope: float

    def values(self, key: str) -> list[float]:
        """A measure for every shoe, in order (a Peak's value for ``impact_peak``)."""
        out = []
        for r in self.runs.values():
            v = r.measures[key]
            out.append(float(v.value) if isinstance(v, _me.Peak) else float(v))
        return out

    def change(self, key: str, first: str = "softer", last: str = "harder") -> float:
        """``measure(last) - measure(first)``, in the measure's unit."""
        v = dict(zip(self.runs, self.values(key)))
        return v[last] - v[first]


def shoe_comparison(model: _ms.MusculoskeletalModel, simulate_kwargs: Mapping[str, object],
                    heel_slopes: Mapping[str, float] | None = None, *, window: float = IMPACT_PHASE,
                    test: Mapping[str, float] = HEEL_TEST) -> ShoeComparison:
    """Swap the heel element among shoes with given impact-test slopes, the controls held fixed.

    Parameters
    ----------
    model : runimpact.musculoskeletal.MusculoskeletalModel
        The model with its controls (excitation nodes, wobbling and joint
        parameters); only its heel element's ``d1`` changes between shoes.
    simulate_kwargs : mapping
        Keywords of :func:`runimpact.musculoskeletal.simulate`, with ``t_end``
        [s] (the initial state ``q0``, ``u0``, ``com_velocity``, ...).
    heel_slopes : mapping, optional
        Condition -> impact-test chord slope [N/m] (default
        :func:`heel_slopes`, the published slopes ``mh09.shoe.slopes``).
    window : float
        The impact phase [s].
    test : mapping
        The heel element's impact test (:data:`HEEL_TEST`).

    Returns
    -------
    ShoeComparison
    """
    kw = dict(simulate_kwargs)
    if "t_end" not in kw:
        raise ValueError("parameter 'simulate_kwargs' must give 't_end' [s], the simulated stance")
    elements = heel_elements(model, heel_slopes, test=test)
    runs = {}
    for name, el in elements.items():
        res = _ms.simulate(with_heel(model, el), **kw)
        runs[name] = ShoeRun(el, res, stance_measures(res, window=window))
    law = _heel_law(model)
    values = model.skeleton.values()
    own = _ct.impact_test(law, {law.param(r): values[law.param(r)] for r in law.roles}, **test).slope
    return ShoeComparison(runs, float(model.skeleton.total_mass() * G), float(window), float(own))


@dataclass(frozen=True)
class SurrogateTest:
    """The result of :data:`SURROGATE_TEST`.

    Attributes
    ----------
    holds : bool
    same_order : bool
        Condition (1): compression and loading rate rank the shoes alike.
    impact_follows : bool
        The impact peak ranks the shoes as the compression does.
    relative_change : dict
        ``"loading_rate"``, ``"impact_peak"``, ``"compression"`` -> relative
        change from the first to the last shoe [-].
    text : str
        What was found, in words.
    """

    holds: bool
    same_order: bool
    impact_follows: bool
    relative_change: Mapping[str, float]
    text: str


def _steps(v: Sequence[float]) -> tuple:
    return tuple(int(np.sign(b - a)) for a, b in zip(v[:-1], v[1:]))


def surrogate_test(loading_rate: Sequence[float], impact_peak: Sequence[float],
                   compression: Sequence[float]) -> SurrogateTest:
    """Decide :data:`SURROGATE_TEST` on one measure per shoe, softest shoe first.

    Parameters
    ----------
    loading_rate : sequence of float
        Loading rate per shoe [N/s].
    impact_peak : sequence of float
        Impact peak per shoe [N].
    compression : sequence of float
        Peak tibial compression per shoe [N].

    Returns
    -------
    SurrogateTest
    """
    lr, ip, tc = (np.asarray(v, dtype=float) for v in (loading_rate, impact_peak, compression))
    if not (lr.ndim == ip.ndim == tc.ndim == 1 and lr.size == ip.size == tc.size >= 2):
        raise ValueError("loading_rate, impact_peak and compression must be sequences of the same length, >= 2")
    if not (np.all(np.isfinite(lr)) and np.all(np.isfinite(ip)) and np.all(np.isfinite(tc))):
        raise ValueError("loading_rate, impact_peak and compression must be finite")
    s_lr, s_ip, s_tc = _steps(lr), _steps(ip), _steps(tc)
    same = s_tc == s_lr and all(s != 0 for s in s_tc)
    ip_follows = s_ip == s_tc
    rel = {"loading_rate": float(lr[-1] / lr[0] - 1), "impact_peak": float(ip[-1] / ip[0] - 1),
           "compression": float(tc[-1] / tc[0] - 1)}
    better = (not ip_follows) or abs(rel["impact_peak"]) < abs(rel["loading_rate"])
    holds = bool(same and better)
    words = {1: "rises", -1: "falls", 0: "stays"}

    def pattern(s):
        return " then ".join(words[k] for k in s)

    text = (f"tibial compression {pattern(s_tc)}, loading rate {pattern(s_lr)}, impact peak {pattern(s_ip)} "
            f"from shoe to shoe; from the first to the last shoe the compression changes by "
            f"{100 * rel['compression']:+.0f} %, the loading rate by {100 * rel['loading_rate']:+.0f} % and the "
            f"impact peak by {100 * rel['impact_peak']:+.0f} %. Condition (1) "
            f"{'holds' if same else 'fails'}; condition (2) {'holds' if better else 'fails'}.")
    return SurrogateTest(holds, bool(same), bool(ip_follows), rel, text)


def paper_surrogate_tests() -> dict[str, SurrogateTest]:
    """:data:`SURROGATE_TEST` applied to the paper's own softer and harder numbers, per subject.

    A check that the test can hold on the published result.  The paper
    prints the loading rates (softer, harder) and the changes of the impact
    peak and of the compression [N], not their levels.  The levels are taken
    as one body weight plus the change: the orders are the printed ones, and
    the impact peak's relative change is then its change in body weights
    (the percentages in the notes of the impact-change rows), an upper bound
    for a peak of at least one body weight.
    """
    out = {}
    for s in SUBJECTS:
        lr = _sc.published(f"mh09.{s.label}.lr")
        d_ip = _sc.published(f"mh09.{s.label}.impact_change")
        d_tc = _sc.published(f"mh09.{s.label}.tibial_compression_change")
        bw = s.mass * G
        # levels are not printed: any positive level gives the same orders; the impact peak's relative
        # change is bounded by its change in body weights over a peak of at least 1 BW
        ip = [bw, bw + d_ip]
        tc = [bw, bw + d_tc]
        out[s.label] = surrogate_test(lr, ip, tc)
    return out



def window_sensitivity(comp: ShoeComparison, windows: Sequence[float] = WINDOWS) -> dict:
    """The shoe measures and :data:`SURROGATE_TEST` over impact phases of several lengths.

    The simulations are not repeated: :func:`stance_measures` is applied to
    each shoe's stance with each window.

    Parameters
    ----------
    comp : ShoeComparison
        Shoes in :data:`CONDITIONS` order.
    windows : sequence of float
        Impact-phase lengths [s], each within the simulated stance.

    Returns
    -------
    dict
        window [s] -> ``{"measures": {shoe: dict of stance_measures},
        "test": SurrogateTest, "edge": list of (shoe, measure) whose maximum
        is the phase's last sample, "no_dorsiflexion": list of shoes whose
        ankle still plantarflexes at the phase's end}``.
    """
    if not windows:
        raise ValueError("parameter 'windows' must name at least one impact-phase length [s]")
    out = {}
    for win in windows:
        ms = {c: stance_measures(r.result, window=float(win)) for c, r in comp.runs.items()}
        test = surrogate_test([m["loading_rate"] for m in ms.values()],
                              [m["impact_peak"].value for m in ms.values()],
                              [m["compression"] for m in ms.values()])
        edge = [(c, k) for c, m in ms.items() for k in EDGE_MEASURES if m["edge"][k]]
        out[float(win)] = {"measures": ms, "test": test, "edge": edge,
                           "no_dorsiflexion": [c for c, m in ms.items() if not m["ankle_dorsiflexes"]]}
    return out


@dataclass(frozen=True)
class ClaimVerdict:
    """The result of :data:`SURROGATE_TEST` on one shoe comparison (:func:`claim_test`).

    Attributes
    ----------
    holds : bool
        Conditions (1), (2) and (3).
    phase : SurrogateTest
        Conditions (1) and (2) on the paper's impact phase.
    by_window : dict
        Impact phase [s] -> whether (1) and (2) hold on it.
    edge : list of str
        Shoes whose impact peak or peak compression is the phase's last sample.
    text : str
        What was found, in words.
    """

    holds: bool
    phase: SurrogateTest
    by_window: Mapping[float, bool]
    edge: Sequence[str]
    text: str


def claim_test(comp: ShoeComparison, windows: Sequence[float] = WINDOWS) -> ClaimVerdict:
    """Decide :data:`SURROGATE_TEST` on a shoe comparison, conditions (1)--(3).

    Parameters
    ----------
    comp : ShoeComparison
        Shoes softest first; its ``window`` is the impact phase of (1) and (2).
    windows : sequence of float
        The impact phases [s] of condition (3) (:data:`WINDOWS`).
    """
    sens = window_sensitivity(comp, sorted({*map(float, windows), float(comp.window)}))
    phase = sens[float(comp.window)]
    by_window = {w: d["test"].holds for w, d in sens.items()}
    edge = [c for c, m in phase["measures"].items() if m["edge"]["impact_peak"] or m["edge"]["compression"]]
    robust = len(set(by_window.values())) == 1
    holds = bool(phase["test"].holds and not edge and robust)
    per = ", ".join(f"{1e3 * w:.0f} ms {'holds' if h else 'fails'}" for w, h in by_window.items())
    why = []
    for c in edge:
        m = phase["measures"][c]
        names = [n for n, k in (("impact peak", "impact_peak"), ("peak compression", "compression")) if m["edge"][k]]
        why.append(f"in the {c} shoe the {' and the '.join(names)} {'is' if len(names) == 1 else 'are'} "
                   f"the phase's last sample")
    text = (f"{phase['test'].text[0].upper()}{phase['test'].text[1:]} By the length of the phase, (1) and (2) give: {per}. "
            f"Condition (3) {'holds' if not edge and robust else 'fails'}"
            + (f" ({'; '.join(why)}{'; ' if why and not robust else ''}"
               f"{'the verdict changes with the length of the phase' if not robust else ''})"
               if edge or not robust else "") + ".")
    return ClaimVerdict(holds, phase["test"], by_window, edge, text)


def impact_event_window(comp: ShoeComparison, *, step: float = 0.005, limit: float = 0.1) -> float | None:
    """The shortest impact phase, from the paper's on in steps, in which no shoe's impact peak is at its end.

    Parameters
    ----------
    comp : ShoeComparison
    step : float
        Step of the search [s].
    limit : float
        Longest phase tried [s] (:data:`runimpact.metrics.IMPACT_MAX_TIME`'s 0.1 s).

    Returns
    -------
    float or None
        The phase [s], or None when the vertical GRF of some shoe still
        rises at every phase up to ``limit``.
    """
    if not (step > 0 and limit >= comp.window):
        raise ValueError(f"parameters 'step' ({step!r}) must be > 0 and 'limit' ({limit!r}) >= the phase "
                         f"{comp.window!r} s")
    t_end = min(float(r.result.t[-1] - r.result.t[0]) for r in comp.runs.values())
    n = int(math.floor((min(limit, t_end) - comp.window) / step + 1e-9))
    for k in range(n + 1):
        win = comp.window + k * step
        if not any(stance_measures(r.result, window=win)["edge"]["impact_peak"] for r in comp.runs.values()):
            return float(win)
    return None


def measured_ankle(runner: str, speed: float, *, side: str = "R", window: float = IMPACT_PHASE,
                   path=None) -> dict:
    """A real runner's ankle in the impact phase, from its markers, for comparison with the model's.

    Each stance of the trial on the chosen foot (as
    :meth:`runimpact.tracking.TrackingTarget.from_rbds` cuts them) gives the
    ankle angle and its rate from the kinematics' splines
    (:meth:`runimpact.kinematics.StanceKinematics.evaluate`), dorsiflexion
    positive, measured as :func:`stance_measures` measures the model's.

    Parameters
    ----------
    runner : str
        RBDS subject id, e.g. ``"RBDS008"``.
    speed : float
        Treadmill speed of the trial [m/s].
    side : {"R", "L"}
        The stance foot.
    window : float
        The impact phase [s].
    path : path-like, optional
        Data directory (:func:`runimpact.data.data_dir`).

    Returns
    -------
    dict
        ``n`` (stances) and, each as (mean, SD) over the stances:
        ``touchdown_angle`` [rad], ``min_angle`` [rad] and ``min_time`` [s]
        (the most plantarflexed instant of the phase),
        ``plantarflexion_velocity`` [rad/s] (the most negative rate of the
        phase), ``ankle_velocity`` [rad/s] (largest dorsiflexion velocity
        after the most plantarflexed instant, in the phase) and
        ``ankle_angle`` [rad] (largest angle after it, in the phase).
    """
    import warnings

    from .. import data as _dt
    from .. import kinematics as _km

    if not (isinstance(window, (int, float)) and math.isfinite(window) and window > 0):
        raise ValueError(f"parameter 'window' [s] must be > 0, got {window!r}")
    forces = _dt.load_forces(runner, speed, path=path)
    kin = _km.track(_dt.load_markers(runner, speed, path=path),
                    _km.calibrate(_dt.load_static(runner, path=path)), max_gap=0.05)
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*leaves the record", category=RuntimeWarning)
        stances = _km.stance_kinematics(kin, forces, steps=_dt.stances(forces), side=side)
    if not stances:
        raise ValueError(f"runner {runner!r} at {speed} m/s: no complete {side} stance in the trial")
    rows = []
    for st in stances:
        tt = np.linspace(0.0, min(float(window), st.contact_time), 401)
        a = st.evaluate(tt)[f"ankle_{side}"]
        w = st.evaluate(tt, 1)[f"ankle_{side}"]
        i = int(np.argmin(a))
        rows.append([a[0], a[i], tt[i], w.min(), w[i:].max(), a[i:].max()])
    r = np.asarray(rows)
    keys = ("touchdown_angle", "min_angle", "min_time", "plantarflexion_velocity", "ankle_velocity", "ankle_angle")
    sd = r.std(axis=0, ddof=1) if len(r) > 1 else np.zeros(r.shape[1])
    return {"n": len(r), **{k: (float(m), float(s)) for k, m, s in zip(keys, r.mean(axis=0), sd)}}


# ---------------------------------------------------------------------------- the chapter's setting
@dataclass(frozen=True)
class Setup:
    """A model with its controls and initial state, as the shoe comparison takes it.

    Attributes
    ----------
    model : runimpact.musculoskeletal.MusculoskeletalModel
    simulate_kwargs : dict
        Keywords of :func:`runimpact.musculoskeletal.simulate` (with ``t_end`` [s]).
    tracked : bool
        Whether the controls were tracked to a measured stance.
    label : str
        A description for notes and captions.
    """

    model: _ms.MusculoskeletalModel = field(repr=False)
    simulate_kwargs: Mapping[str, object]
    tracked: bool
    label: str


#: The untracked setting: constant excitations [-], a rearfoot touchdown posture [rad] and joint
#: rates [rad/s], the COM's vertical velocity [m/s] and the simulated time [s].  Illustrative values,
#: not fitted to any runner (those of the musculoskeletal model's tests).
UNTRACKED: Mapping[str, object] = {
    "excitations": {"vasti": 0.4, "soleus": 0.4, "gastrocnemius": 0.3, "glutei": 0.3,
                    "tibialis_anterior": 0.3, "hamstrings": 0.2, "rectus_femoris": 0.1, "iliopsoas": 0.05},
    "q0": {"angle": 0.05, "hip": 0.45, "knee": -0.35, "ankle": 0.1},
    "u0": {"hip": -3.0, "knee": -3.0},
    "vertical_velocity": -0.6,
    "t_end": 0.1,
}


def untracked_setup(subject: Subject = SUBJECTS[0], settings: Mapping[str, object] = UNTRACKED) -> Setup:
    """The running model of a subject's body with constant (untracked) excitations.

    Parameters
    ----------
    subject : Subject
        Body mass, stature, sex and running speed (the COM's horizontal
        velocity at touchdown).
    settings : mapping
        As :data:`UNTRACKED`.

    Returns
    -------
    Setup
        ``tracked`` False.
    """
    if not isinstance(subject, Subject):
        raise ValueError(f"subject must be a Subject, got {subject!r}")
    model = _ms.running_model(subject.mass, subject.stature, subject.sex, excitations=settings["excitations"])
    kw = {"t_end": float(settings["t_end"]), "q0": dict(settings["q0"]), "u0": dict(settings["u0"]),
          "com_velocity": (subject.speed, float(settings["vertical_velocity"])), "touchdown": True}
    label = (f"untracked: the paper's {subject.label} body ({subject.mass:g} kg, {subject.stature:g} m) at "
             f"{subject.speed:g} m/s with constant excitations")
    return Setup(model, kw, False, label)


def fit_setup(fit, label: str) -> Setup:
    """A tracked stance as the shoe comparison takes it.

    Parameters
    ----------
    fit : object
        With ``model`` (a tracked
        :class:`~runimpact.musculoskeletal.MusculoskeletalModel`) and
        ``simulate_kwargs`` (keywords of
        :func:`runimpact.musculoskeletal.simulate`, with ``t_end`` [s]),
        as a tracking fit has them.
    label : str
        What was tracked (runner, speed), for notes and captions.

    Returns
    -------
    Setup
        ``tracked`` True.
    """
    model = getattr(fit, "model", None)
    kw = getattr(fit, "simulate_kwargs", None)
    if not isinstance(model, _ms.MusculoskeletalModel) or not isinstance(kw, Mapping):
        raise ValueError(f"parameter 'fit' must have a MusculoskeletalModel 'model' and a mapping "
                         f"'simulate_kwargs', got {fit!r:.80}")
    if "t_end" not in kw:
        raise ValueError("parameter 'fit': its simulate_kwargs must give 't_end' [s]")
    if not isinstance(label, str) or not label:
        raise ValueError(f"parameter 'label' must be a non-empty description, got {label!r}")
    return Setup(model, dict(kw), True, f"tracked: {label}")


#: The stored tracking fits of the running model (written by ``scripts/fit-tracking``).
TRACKING_CACHE = Path(__file__).with_name("tibial_loading_tracking.json")


def tracked_setup(path=TRACKING_CACHE, which: str | None = None) -> Setup:
    """A stored tracking fit (:meth:`runimpact.tracking.TrackingFit.load`) as a :class:`Setup`.

    Parameters
    ----------
    path : path-like
        The stored fit(s).
    which : str, optional
        The fit's name in a file of several (default: ``"full"`` if there is one).

    Returns
    -------
    Setup
        ``tracked`` True; the label names the tracked target and the tracking cost.
    """
    from .. import tracking as _tr

    fit = _tr.TrackingFit.load(path, which)
    name = (fit.target or {}).get("name") or Path(path).name
    return fit_setup(fit, f"{name} (tracking cost {fit.cost:.4g})")


@functools.lru_cache(maxsize=1)
def chapter_comparison() -> tuple[Setup, ShoeComparison]:
    """The chapter's setting (:func:`tracked_setup`, the stored full fit) and its shoe comparison (computed once)."""
    setup = tracked_setup()
    return setup, shoe_comparison(setup.model, setup.simulate_kwargs)


def _reason(setup: Setup) -> str:
    controls = ("tracked controls held fixed, as in the paper" if setup.tracked else
                "untracked controls (constant excitations, not tracked to a measured stance: the stance "
                "is not a runner's, its vertical GRF peaks near 5 BW when the forefoot slaps down)")
    return (f"Not like for like: {setup.label}; {controls}; another runner than the paper's; "
            f"gait10dof18musc muscle parameters with the fallbacks W = FT = 0.5 instead of the subject's "
            f"dynamometry; stance leg only (swing leg lumped in the HAT); heel elements identified "
            f"(d1 solved for the slope, the model's d2 and c kept; Aerts & De Clercq's pendulum, 20-80 % "
            f"chord), not the paper's.")


def shoe_outcomes(setup: Setup, comp: ShoeComparison) -> dict[str, Outcome]:
    """The scorecard outcomes of the shoe rows and the claim, from one comparison.

    Every numerical row is ``differs`` (not like for like, the reason in the
    note); female rows compare the same single runner with the paper's
    female subject.  Each note names the values that are the impact phase's
    last sample (not peaks) and gives the measures on the shortest phase in
    which every shoe's impact peak is a peak (:func:`impact_event_window`).
    The claim is decided by :func:`claim_test`.
    """
    bw = comp.body_weight
    why = _reason(setup)
    conds = list(comp.runs)
    if conds != list(CONDITIONS):
        raise ValueError(f"the comparison must hold the shoes {CONDITIONS}, got {conds}")
    ms_ = {c: r.measures for c, r in comp.runs.items()}
    ip = comp.values("impact_peak")
    lr = comp.values("loading_rate")
    lr_f = comp.values("loading_rate_force")
    tc = comp.values("compression")
    sh = comp.values("shear")
    ang = [math.degrees(v) for v in comp.values("ankle_angle")]
    vel = [math.degrees(v) for v in comp.values("ankle_velocity")]
    times = [1e3 * r["impact_peak"].time for r in comp.runs.values()]
    phase = f"{1e3 * comp.window:.0f} ms"
    ev_win = impact_event_window(comp)
    ev = None if ev_win is None else {c: stance_measures(r.result, window=ev_win) for c, r in comp.runs.items()}
    ev_phase = None if ev_win is None else f"{1e3 * ev_win:.0f} ms"

    def per(v, unit, scale=1.0, fmt=".0f"):
        return ", ".join(f"{c} {scale * x:{fmt}}{unit}" for c, x in zip(conds, v))

    def bws(v):
        return "/".join(f"{x / bw:.2f}" for x in v)

    def edge(key, what):
        at = [c for c in conds if ms_[c]["edge"][key]]
        if not at:
            return f" In every shoe the {what} is a peak inside the phase."
        return (f" In the {', '.join(at)} shoe{'s' if len(at) > 1 else ''} the {what} is the phase's last sample "
                f"(still rising at {phase}): a value at the phase's end, not a peak.")

    def event(key, fmt):
        if ev is None:
            return " No phase up to 100 ms holds every shoe's impact peak."
        vals = [fmt(ev[c][key]) for c in conds]
        at = [c for c in conds if ev[c]["edge"][key]]
        tail = f" ({', '.join(at)}: the phase's last sample)" if at else ""
        return (f" On {ev_phase}, the shortest phase in which every shoe's vertical GRF has its impact peak: "
                f"{', '.join(f'{c} {v}' for c, v in zip(conds, vals))}{tail}.")

    one_runner = " The female row compares the same single runner with the paper's female subject."
    out = {}
    d_ip = comp.change("impact_peak")
    note_ip = (f"Impact peak = the largest vertical GRF of the first {phase} (the paper's impact phase): "
               f"{per(ip, ' N')} ({bws(ip)} BW, at {'/'.join(f'{x:.1f}' for x in times)} ms)."
               + edge("impact_peak", "largest force")
               + event("impact_peak", lambda p: f"{p.value / bw:.2f} BW at {1e3 * p.time:.1f} ms")
               + " " + why)
    out[SHOE_IDS["male.impact_change"]] = Outcome(d_ip, note_ip, status="differs")
    out[SHOE_IDS["female.impact_change"]] = Outcome(d_ip, note_ip + one_runner, status="differs")
    v_lr = [lr[0] / 1e3, lr[-1] / 1e3]
    note_lr = (f"Loading rate softer, harder [kN/s], the paper's definition: slope of the vertical GRF between "
               f"20 and 80 % of the time from heel-strike to the impact peak of the first {phase} "
               f"(metrics.loading_rate_mean); all shoes {per(lr, ' kN/s', 1e-3)}. Between 20 and 80 % of the "
               f"rise in force (metrics.loading_rate_20_80, the reading of the paper's source, Milner et al.): "
               f"{per(lr_f, ' kN/s', 1e-3)}." + edge("impact_peak", "impact peak the rate rises to")
               + " " + why)
    out[SHOE_IDS["male.lr"]] = Outcome(v_lr, note_lr, status="differs")
    out[SHOE_IDS["female.lr"]] = Outcome(v_lr, note_lr + one_runner, status="differs")
    note_tc = (f"Peak tibial compression in the first {phase}: {per(tc, ' N')} ({bws(tc)} BW)."
               + edge("compression", "largest compression")
               + event("compression", lambda x: f"{x / bw:.2f} BW") + " " + why)
    out[SHOE_IDS["male.compression"]] = Outcome(comp.change("compression"), note_tc, status="differs")
    out[SHOE_IDS["female.compression"]] = Outcome(comp.change("compression"), note_tc + one_runner,
                                                  status="differs")
    note_sh = (f"Peak tibial shear (largest magnitude) in the first {phase}: {per(sh, ' N')} ({bws(sh)} BW)."
               + edge("shear", "largest shear") + " " + why)
    out[SHOE_IDS["male.shear"]] = Outcome(comp.change("shear"), note_sh, status="differs")
    out[SHOE_IDS["female.shear"]] = Outcome(comp.change("shear"), note_sh + one_runner, status="differs")
    twice = " The same runner's three values fill the male and the female half."
    still = [c for c in conds if not ms_[c]["ankle_dorsiflexes"]]
    later = ", ".join(f"{1e3 * ev[c]['ankle_min'].time:.1f} ms" for c in still) if ev else "a later time"
    plantar = (f" In the {', '.join(still)} shoe the ankle still plantarflexes at {phase} (most plantarflexed at "
               f"{later}): its value is the phase's last sample, not a dorsiflexion peak." if still else "")
    mins = ", ".join(f"{c} {math.degrees(ms_[c]['ankle_min'].value):.1f} deg at {1e3 * ms_[c]['ankle_min'].time:.1f} ms"
                     for c in conds)
    out[SHOE_IDS["ankle.angle"]] = Outcome(
        ang + ang, f"Largest ankle dorsiflexion angle after the most plantarflexed instant of the first {phase} "
        f"(the paper's 'following the rapid plantarflexion immediately after heel-strike'; the model's joint "
        f"angle, dorsiflexion positive), softer/normal/harder [deg]; most plantarflexed: {mins}."
        + plantar + edge("ankle_angle", "largest angle") + twice + " " + why, status="differs")
    out[SHOE_IDS["ankle.velocity"]] = Outcome(
        vel + vel, f"Largest ankle dorsiflexion velocity after the most plantarflexed instant of the first {phase}, "
        f"softer/normal/harder [deg/s]." + plantar
        + event("ankle_velocity", lambda x: f"{math.degrees(x):.0f} deg/s") + twice + " " + why,
        status="differs")
    normal = comp.runs["normal"]["compression"] if "normal" in comp.runs else math.nan
    out[SHOE_IDS["contact_bw"]] = Outcome(
        [100 * normal / bw] * 2, f"Largest tibial compression of the first {phase} in the "
        f"normal shoe, in % of body weight ({normal:.0f} N over {bw:.0f} N); the paper states neither the shoe nor "
        f"the phase. The same runner's value fills the male and the female place. " + why,
        status="differs")
    verdict = claim_test(comp)
    out[CLAIM_ID] = Outcome(verdict.holds, f"Test: {SURROGATE_TEST} Found ({setup.label}): {verdict.text}")
    return out


@reproduces(*SHOE_IDS.values(), CLAIM_ID, chapter=CHAPTER)
def shoe_check() -> Mapping[str, Outcome]:
    """The shoe rows and ``mh09.claim.lr_better_surrogate`` on the chapter's setting (:func:`chapter_comparison`)."""
    setup, comp = chapter_comparison()
    return shoe_outcomes(setup, comp)


# ---------------------------------------------------------------------------- the tracking's designed check
#: The designed check's synthetic runner: a body of 69 kg and 1.80 m [kg, m] (not one of the paper's
#: subjects), a 0.24 s stance with three excitation nodes per muscle [-] planted, a rearfoot
#: touchdown posture [rad], joint rates [rad/s] and COM velocity [m/s], the SDs that normalise the
#: tracking cost [N, rad], 61 target samples, the flat start's excitation [-] and the search's budget
#: (simulations), population and random state.  The same case as ``tests/test_tracking.py``.
DESIGNED: Mapping[str, object] = {
    "body_mass": 69.0, "stature": 1.80, "sex": "male", "t_end": 0.24, "n_samples": 61,
    "planted": {"tibialis_anterior": [0.5, 0.1, 0.0], "soleus": [0.2, 0.6, 0.3],
                "gastrocnemius": [0.1, 0.4, 0.2], "vasti": [0.5, 0.4, 0.1], "glutei": [0.3, 0.3, 0.1],
                "hamstrings": [0.2, 0.1, 0.2], "rectus_femoris": [0.1, 0.1, 0.0],
                "iliopsoas": [0.0, 0.1, 0.2]},
    "initial": {"q0": {"angle": -0.18, "hip": 0.56, "knee": -0.35, "ankle": 0.276},
                "u0": {"angle": 0.0, "hip": -1.0, "knee": -3.0, "ankle": -6.0}, "com_velocity": [3.58, -0.82]},
    "sd": {"grf_z": 100.0, "grf_x": 30.0, "hip": 0.03, "knee": 0.03, "ankle": 0.03},
    "flat": 0.2, "budget": 480, "popsize": 24, "seed": 1,
}

DESIGNED_CACHE = Path(__file__).with_name("tibial_loading_designed_check.json")
JOINTS = ("hip", "knee", "ankle")


@dataclass(frozen=True)
class DesignedCheck:
    """The tracking's designed check: planted excitations, their stance, and what tracking recovers.

    Attributes
    ----------
    settings : dict
        As :data:`DESIGNED` (the inputs).
    fit : runimpact.tracking.TrackingFit
        The tracking of the planted stance from the flat start.
    planted, recovered : dict
        Muscle -> its excitation nodes [-], planted and tracked.
    rms : dict
        RMS error of the tracked stance against the planted one on the target's samples:
        ``grf_z`` [N], ``hip``, ``knee``, ``ankle`` [rad]; ``knee_torque``, ``ankle_torque``
        (net muscle torque, relative to the planted torque's RMS) [-].
    node_error : dict
        Mean absolute error of the excitation nodes against the planted ones [-]: ``recovered``
        (the tracked nodes) and ``flat`` (the flat start's).
    peaks : dict
        Peak vertical GRF and tibial compression [N], ``planted`` and ``tracked``.
    """

    settings: Mapping[str, object]
    fit: object = field(repr=False)
    planted: Mapping[str, list]
    recovered: Mapping[str, list]
    rms: Mapping[str, float]
    node_error: Mapping[str, float]
    peaks: Mapping[str, Mapping[str, float]]

    @property
    def body_weight(self) -> float:
        """The synthetic runner's body weight [N]."""
        return float(self.settings["body_mass"]) * G

    def as_dict(self) -> dict:
        """JSON-ready contents (the fit as :meth:`runimpact.tracking.TrackingFit.as_dict`)."""
        return {"settings": _json_plain(self.settings), "fit": self.fit.as_dict(),
                "planted": {k: list(v) for k, v in self.planted.items()},
                "recovered": {k: list(v) for k, v in self.recovered.items()},
                "rms": dict(self.rms), "node_error": dict(self.node_error),
                "peaks": {k: dict(v) for k, v in self.peaks.items()}}


def _json_plain(v):
    if isinstance(v, Mapping):
        return {k: _json_plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_json_plain(x) for x in v]
    return v


def designed_model(settings: Mapping[str, object] = DESIGNED) -> _ms.MusculoskeletalModel:
    """The synthetic runner's model, without its planted excitations (three nodes per muscle)."""
    n = len(next(iter(settings["planted"].values())))
    return _ms.running_model(float(settings["body_mass"]), float(settings["stature"]), str(settings["sex"]),
                             n_nodes=n, t_excitation=float(settings["t_end"]))


def designed_truth(model: _ms.MusculoskeletalModel, settings: Mapping[str, object] = DESIGNED):
    """The planted stance and its tracking target.

    Parameters
    ----------
    model : runimpact.musculoskeletal.MusculoskeletalModel
        The runner's model; ``settings["planted"]`` replaces its excitation nodes.
    settings : mapping
        As :data:`DESIGNED`.

    Returns
    -------
    (runimpact.musculoskeletal.MusculoskeletalResult, runimpact.tracking.TrackingTarget)
        The simulated stance (from the touchdown state, the initial active states at the first
        nodes) and the target sampled from it at ``n_samples`` times.
    """
    from .. import tracking as _tr

    planted = dict(settings["planted"])
    init = dict(settings["initial"])
    init["com_velocity"] = tuple(init["com_velocity"])
    t_end = float(settings["t_end"])
    truth = model.with_excitations(planted)
    r = _ms.simulate(truth, t_end, q0=init["q0"], u0=init["u0"], com_velocity=init["com_velocity"],
                     touchdown=True, activation0={m: float(v[0]) for m, v in planted.items()})
    target = _tr.TrackingTarget.from_simulation(
        r, np.linspace(0.0, t_end, int(settings["n_samples"])), sd=dict(settings["sd"]), initial=init,
        body_mass=float(settings["body_mass"]), stature=float(settings["stature"]), sex=str(settings["sex"]),
        name="planted excitations (designed)")
    return r, target


def designed_errors(result: _ms.MusculoskeletalResult, truth: _ms.MusculoskeletalResult, target) -> dict:
    """RMS errors of a stance against the planted one on the target's sample times.

    Returns
    -------
    dict
        ``grf_z`` [N]; ``hip``, ``knee``, ``ankle`` [rad]; ``knee_torque``, ``ankle_torque``: the net
        muscle torque's RMS error over the planted torque's RMS [-].
    """
    t = target.time
    out = {"grf_z": float(np.sqrt(np.mean((np.interp(t, result.t, result.grf_z) - target.grf_z) ** 2)))}
    for j in JOINTS:
        a = np.interp(t, result.t, result.outputs[f"joint.{j}.angle"])
        out[j] = float(np.sqrt(np.mean((a - target.signal(j)) ** 2)))
    for j in ("knee", "ankle"):
        a = np.interp(t, truth.t, truth.outputs[f"joint.{j}.muscle_torque"])
        b = np.interp(t, result.t, result.outputs[f"joint.{j}.muscle_torque"])
        out[f"{j}_torque"] = float(np.sqrt(np.mean((a - b) ** 2)) / np.sqrt(np.mean(a ** 2)))
    return out


def designed_check(model: _ms.MusculoskeletalModel, settings: Mapping[str, object] = DESIGNED, *,
                   workers: int = 1) -> DesignedCheck:
    """Track a synthetic runner whose excitations are known, and compare what comes back.

    The model with the planted nodes is simulated (:func:`designed_truth`); the stance is tracked
    (:func:`runimpact.tracking.track`) from flat excitations, with the touchdown state, the HAT's
    wobbling and the initial active states held at the truth, so that only the excitation nodes
    are searched.

    Parameters
    ----------
    model : runimpact.musculoskeletal.MusculoskeletalModel
        The runner's model (:func:`designed_model`), with one node per planted value.
    settings : mapping
        As :data:`DESIGNED`: ``planted`` nodes [-], touchdown ``initial``, ``sd``, ``n_samples``,
        ``flat`` start [-], ``budget`` (simulations), ``popsize``, ``seed``.
    workers : int
        Processes sharing the search.

    Returns
    -------
    DesignedCheck
    """
    from .. import tracking as _tr

    planted = {m: [float(x) for x in v] for m, v in dict(settings["planted"]).items()}
    if set(planted) != set(model.muscles) or any(len(v) != model.n_nodes for v in planted.values()):
        raise ValueError(f"parameter 'settings': 'planted' must give {model.n_nodes} nodes for each of the "
                         f"model's muscles {list(model.muscles)}")
    truth, target = designed_truth(model, settings)
    flat = float(settings["flat"])
    guess = model.with_excitations({m: flat for m in planted})
    held = {}
    for k, (lo, hi) in _tr.default_bounds(guess, target).items():
        if k.startswith(("q0_", "u0_")) or k in ("vx0", "vz0"):
            held[k] = ((lo + hi) / 2,) * 2                      # the target's touchdown, the truth
    held.update({f"A0_{m}": (v[0], v[0]) for m, v in planted.items()})
    vals = model.values()
    held.update({k: (vals[k], vals[k]) for k in ("k_long_hat", "c_long_hat", "k_perp_hat", "c_perp_hat")})
    fit = _tr.track(guess, target, bounds=held, budget=int(settings["budget"]), popsize=int(settings["popsize"]),
                    seed=int(settings["seed"]), workers=workers)
    return _designed_result(settings, fit, truth, target)


def _designed_result(settings, fit, truth, target) -> DesignedCheck:
    planted = {m: [float(x) for x in v] for m, v in dict(settings["planted"]).items()}
    n = len(next(iter(planted.values())))
    recovered = {m: [float(fit.controls[_ms.excitation_nodes_name(m, k)]) for k in range(n)] for m in planted}
    p, g = np.array(list(planted.values())), np.array(list(recovered.values()))
    r = fit.simulate()
    node_error = {"recovered": float(np.mean(np.abs(g - p))),
                  "flat": float(np.mean(np.abs(float(settings["flat"]) - p)))}
    peaks = {"planted": {"grf_z": float(truth.grf_z.max()), "tibial_compression": float(truth.tibial_compression.max())},
             "tracked": {"grf_z": float(r.grf_z.max()), "tibial_compression": float(r.tibial_compression.max())}}
    return DesignedCheck(dict(settings), fit, planted, recovered, designed_errors(r, truth, target), node_error, peaks)


def save_designed_check(check: DesignedCheck, path=DESIGNED_CACHE) -> Path:
    """Write a :class:`DesignedCheck` to JSON; returns the path."""
    import json

    p = Path(path)
    p.write_text(json.dumps(check.as_dict(), indent=1) + "\n")
    return p


def load_designed_check(path=DESIGNED_CACHE) -> DesignedCheck:
    """The stored designed check (written by :func:`save_designed_check`), without simulating."""
    import json

    from .. import tracking as _tr

    p = Path(path)
    try:
        d = json.loads(p.read_text())
    except FileNotFoundError:
        raise FileNotFoundError(f"no stored designed check at {p} (run tl.designed_check and "
                                f"tl.save_designed_check)") from None
    missing = sorted({"settings", "fit", "planted", "recovered", "rms", "node_error", "peaks"} - set(d))
    if missing:
        raise ValueError(f"the stored designed check {p} lacks {missing}")
    return DesignedCheck(d["settings"], _tr.TrackingFit.from_dict(d["fit"]), d["planted"], d["recovered"],
                         d["rms"], d["node_error"], d["peaks"])
