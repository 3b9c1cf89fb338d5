"""Cushioning and tibial loading (Miller & Hamill 2009): the chapter's study, first part.

Miller & Hamill (2009) simulated two runners -- a man of 77.1 kg and a
woman of 58.2 kg -- with a planar musculoskeletal model: Hill muscles
(Appendix B), wobbling masses (Appendix A) and three contact elements under
each foot.  This module computes what the paper's appendices determine
without its subjects' data:

- the series elastic element's force at 4 % strain (``mh09.muscle.sec``),
  with the paper's K and C_K (:mod:`runimpact.muscles`);
- the damping ratio, stiffness and damping of the thigh and calf wobbling
  masses of the two subjects (``mh09.wobble.thigh``, ``mh09.wobble.calf``)
  from the printed damped frequencies and damping rates, de Leva's segment
  masses and the paper's wobbling fractions (:mod:`runimpact.wobbling`).

The musculoskeletal running model, the tracking of a measured stance and
the softer/normal/harder shoe comparison are not here yet; their targets
stay ``not-yet``.

Decisions (each stated in the scorecard notes)
----------------------------------------------
- sigma is read as a decay rate in 1/s (:mod:`runimpact.wobbling` gives the
  reasons; the Hz reading is reported beside it).
- The rows carry the closed-form identification, the damping ratio of the
  under-damped theory that the paper says it used; the paper's printed
  iteration (A2 with the undamped frequency, iterated with A3) is reported
  beside it and differs by 2--4 % in zeta.
- Status of the wobbling rows (published value "computed", so the study
  decides by an explicit test, :func:`wobble_checks`): ``reproduced`` when
  (i) the closed-form k and c, as a free vibration, return the printed f_DN
  and sigma to 1e-9, (ii) the paper's iteration converges to the root of
  its printed system, and (iii) k and c satisfy A3, A5 and A6; otherwise
  ``differs``.  The paper prints no zeta, k or c, so "reproduced" says that
  Appendix A's computation is carried out from its printed inputs and is
  self-consistent, not that the paper's own numbers were matched.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

from .. import muscles as _mu
from .. import wobbling as _wb
from ..book.report import ComparisonRow
from ..book.scorecard import Outcome, reproduces

__all__ = ["CHAPTER", "SEC_ID", "WOBBLE_IDS", "SUBJECTS", "Subject", "sec_force_at_four_percent",
           "subject_wobbling", "wobble_values", "wobble_checks", "wobble_outcome", "sec_check",
           "wobbling_check", "wobble_table", "literal_eccentric_velocity", "comparison"]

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
    """

    label: str
    mass: float
    sex: str
    speed: float


#: The paper's subjects (Methods 2.1 and 2.2).
SUBJECTS = (Subject("male", 77.1, "male", 4.5), Subject("female", 58.2, "female", 3.1))


def sec_force_at_four_percent(k: float = _mu.SEC_K, ck: float = _mu.SEC_CK) -> float:
    """F_m / F_o of the SEC (B11--B12) at 4 % strain [-].

    Parameters
    ----------
    k, ck : float, optional
        SEC stiffness K and scaling coefficient C_K [-] (the paper's by default).
    """
    return _mu.sec_force(1.04, 1.0, 1.0, k, ck)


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
    """``mh09.muscle.sec``: the SEC force at 4 % strain with K = 92.08, C_K = 0.0258 [F_o]."""
    value = sec_force_at_four_percent()
    note = (f"F_m/F_o = C_K (exp(0.04 K) - 1) with K = {_mu.SEC_K:g}, C_K = {_mu.SEC_CK:g} (B11-B12); "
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
