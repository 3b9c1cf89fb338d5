"""Segment inertia parameters of the human body: de Leva (1996).

de Leva P (1996) Adjustments to Zatsiorsky--Seluyanov's segment inertia
parameters.  *J Biomech* 29(9):1223--1230, Table 4 ("Relative segment
lengths, masses, CM positions and radii of gyration"), typed once here as
:data:`DE_LEVA`.  de Leva re-expressed Zatsiorsky & Seluyanov's gamma-scanner
data (100 male, 15 female young athletes) relative to joint centres and
other landmarks that motion capture can locate; the table gives, for each
segment and sex,

- the segment mass as a fraction of body mass [-],
- the centre-of-mass (CM) position as a fraction of the segment length,
  measured from the *origin* landmark (the proximal joint centre, or the
  cranial end) [-],
- the radii of gyration about the CM as fractions of the segment length,
  about the sagittal and the transverse axis [-],
- the mean segment length of the sample [m] (mean stature 1.741 m for the
  men, 1.735 m for the women).

Which radius for a planar (sagittal-plane) model?  The table heads its
columns "sagittal", "transverse" and "longitudinal" without saying whether
"sagittal r" is *about the sagittal axis* (antero-posterior: rotation in the
frontal plane) or *for rotation in the sagittal plane*.  The trunk settles
it: it is wider than it is deep, so its moment about the antero-posterior
axis must be the larger, and the table's trunk r_sag (32.8 %) exceeds r_trans
(30.6 %); for the head, deeper than it is wide, the order flips (30.3 vs
31.5 %).  So r_sag is about the antero-posterior axis and **r_trans is about
the medio-lateral axis, the axis of rotation of a sagittal-plane model**:
:func:`segment_parameters` uses it by default (``axis="transverse"``).  The
two differ by at most 2.4 points of segment length (the hand), about 10 % in
inertia.  The longitudinal radii, which a planar model never needs, are not
typed.

Endpoints (de Leva's landmark abbreviations): VERT vertex, CERV cervicale
(C7), MIDH mid-hip (midpoint of the hip joint centres), SJC/EJC/WJC/HJC/KJC
shoulder/elbow/wrist/hip/knee joint centre, MET3 third metacarpale, LMAL
lateral malleolus, HEEL heel, TTIP tip of the longest toe.

The head and trunk rows are the table's CERV-based ones (head VERT--CERV,
trunk CERV--MIDH), the definitions a model with a head-and-trunk segment
uses.  Mass fractions sum to 100.00 % (men) and 99.99 % (women) over the
14 segments, as printed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, Sequence

__all__ = [
    "LevaSegment",
    "DE_LEVA",
    "DE_LEVA_STATURE",
    "DE_LEVA_CITATION",
    "InertialParameters",
    "segment_parameters",
    "combine",
    "mean_length",
    "mass_fraction_total",
]

DE_LEVA_CITATION = ("de Leva P (1996) Adjustments to Zatsiorsky-Seluyanov's segment inertia "
                    "parameters. J Biomech 29(9):1223-1230, Table 4")


@dataclass(frozen=True)
class LevaSegment:
    """One row of de Leva's (1996) Table 4 for one sex.

    Attributes
    ----------
    origin, other : str
        Landmarks that define the segment length (CM measured from ``origin``).
    length : float
        Mean segment length of de Leva's sample, L [m].
    mass : float
        Segment mass as a fraction of body mass [-].
    com : float
        CM distance from ``origin`` as a fraction of the segment length [-].
    r_sag, r_trans : float
        Radii of gyration about the CM, as fractions of the segment length
        [-], about the sagittal (antero-posterior) and the transverse
        (medio-lateral) axis (see the module docstring).
    """

    origin: str
    other: str
    length: float
    mass: float
    com: float
    r_sag: float
    r_trans: float


def _row(origin, other, length_mm, mass_pc, com_pc, r_sag_pc, r_trans_pc):
    return LevaSegment(origin, other, length_mm / 1000.0, mass_pc / 100.0, com_pc / 100.0,
                       r_sag_pc / 100.0, r_trans_pc / 100.0)


#: de Leva (1996) Table 4: sex -> segment -> :class:`LevaSegment`.
#: Printed values: lengths [mm], masses, CM positions and radii [% of body
#: mass or of segment length]; stored in SI fractions and metres.
DE_LEVA: Mapping[str, Mapping[str, LevaSegment]] = {
    "male": {
        "head":     _row("VERT", "CERV", 242.9, 6.94, 50.02, 30.3, 31.5),
        "trunk":    _row("CERV", "MIDH", 603.3, 43.46, 51.38, 32.8, 30.6),
        "upper_arm": _row("SJC", "EJC", 281.7, 2.71, 57.72, 28.5, 26.9),
        "forearm":  _row("EJC", "WJC", 268.9, 1.62, 45.74, 27.6, 26.5),
        "hand":     _row("WJC", "MET3", 86.2, 0.61, 79.00, 62.8, 51.3),
        "thigh":    _row("HJC", "KJC", 422.2, 14.16, 40.95, 32.9, 32.9),
        "shank":    _row("KJC", "LMAL", 434.0, 4.33, 44.59, 25.5, 24.9),
        "foot":     _row("HEEL", "TTIP", 258.1, 1.37, 44.15, 25.7, 24.5),
    },
    "female": {
        "head":     _row("VERT", "CERV", 243.7, 6.68, 48.41, 27.1, 29.5),
        "trunk":    _row("CERV", "MIDH", 614.8, 42.57, 49.64, 30.7, 29.2),
        "upper_arm": _row("SJC", "EJC", 275.1, 2.55, 57.54, 27.8, 26.0),
        "forearm":  _row("EJC", "WJC", 264.3, 1.38, 45.59, 26.1, 25.7),
        "hand":     _row("WJC", "MET3", 78.0, 0.56, 74.74, 53.1, 45.4),
        "thigh":    _row("HJC", "KJC", 368.5, 14.78, 36.12, 36.9, 36.4),
        "shank":    _row("KJC", "LMAL", 432.3, 4.81, 44.16, 27.1, 26.7),
        "foot":     _row("HEEL", "TTIP", 228.3, 1.29, 40.14, 29.9, 27.9),
    },
}

#: Mean stature of de Leva's samples [m].
DE_LEVA_STATURE: Mapping[str, float] = {"male": 1.741, "female": 1.735}

#: Segments that occur twice (left and right) in a whole body.
_BILATERAL = ("upper_arm", "forearm", "hand", "thigh", "shank", "foot")


@dataclass(frozen=True)
class InertialParameters:
    """Inertial parameters of one segment of one subject.

    Attributes
    ----------
    mass : float
        Segment mass, m [kg].
    com : float
        Distance of the CM from the segment's origin landmark along the
        segment, [m].
    inertia : float
        Moment of inertia about the CM for planar rotation, I [kg m^2].
    length : float
        Segment length, L [m].
    """

    mass: float
    com: float
    inertia: float
    length: float

    @property
    def radius_of_gyration(self) -> float:
        """sqrt(I / m) [m]."""
        return math.sqrt(self.inertia / self.mass)


def _table(sex: str) -> Mapping[str, LevaSegment]:
    if sex not in DE_LEVA:
        raise ValueError(f"sex must be one of {sorted(DE_LEVA)}, got {sex!r}")
    return DE_LEVA[sex]


def mean_length(segment: str, sex: str = "male", stature: float | None = None) -> float:
    """de Leva's mean length of ``segment`` [m], scaled to ``stature`` if given.

    Parameters
    ----------
    segment : str
        A key of :data:`DE_LEVA` (``"thigh"``, ``"shank"``, ...).
    sex : {"male", "female"}
    stature : float, optional
        Subject's stature, h [m], > 0; the length is scaled by
        h / (the sample's mean stature).  Default: the sample's mean length.

    Returns
    -------
    float
        Segment length, L [m].  Measured lengths are better: this is the
        fallback when a subject's segments were not measured.
    """
    row = _segment_row(segment, sex)
    if stature is None:
        return row.length
    if not (isinstance(stature, (int, float)) and math.isfinite(stature) and stature > 0):
        raise ValueError(f"stature must be a positive length [m], got {stature!r}")
    return row.length * stature / DE_LEVA_STATURE[sex]


def _segment_row(segment, sex):
    table = _table(sex)
    if segment not in table:
        raise ValueError(f"segment must be one of {sorted(table)}, got {segment!r}")
    return table[segment]


def segment_parameters(segment: str, body_mass: float, length: float, sex: str = "male",
                       axis: str = "transverse") -> InertialParameters:
    """de Leva's parameters of ``segment`` scaled to a subject.

    Parameters
    ----------
    segment : str
        A key of :data:`DE_LEVA` (``"head"``, ``"trunk"``, ``"upper_arm"``,
        ``"forearm"``, ``"hand"``, ``"thigh"``, ``"shank"``, ``"foot"``).
    body_mass : float
        Subject's body mass, M [kg], > 0.
    length : float
        Subject's segment length between de Leva's landmarks, L [m], > 0
        (measured, or :func:`mean_length`).
    sex : {"male", "female"}
        Which half of the table.
    axis : {"transverse", "sagittal"}
        Which radius of gyration gives the planar moment of inertia:
        ``"transverse"`` (medio-lateral axis, rotation in the sagittal plane;
        the default, see the module docstring) or ``"sagittal"``.

    Returns
    -------
    InertialParameters
        mass = fraction x M [kg]; com = fraction x L from the origin
        landmark [m]; inertia = m (r L)^2 [kg m^2]; length = L [m].
    """
    row = _segment_row(segment, sex)
    for name, value in (("body_mass", body_mass), ("length", length)):
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be positive and finite, got {value!r}")
    if axis not in ("transverse", "sagittal"):
        raise ValueError(f"axis must be 'transverse' or 'sagittal', got {axis!r}")
    r = row.r_trans if axis == "transverse" else row.r_sag
    m = row.mass * body_mass
    return InertialParameters(mass=m, com=row.com * length, inertia=m * (r * length) ** 2,
                              length=float(length))


def combine(parts: Sequence[tuple[InertialParameters, float]]) -> InertialParameters:
    """Combine collinear segments into one rigid segment (parallel-axis theorem).

    Parameters
    ----------
    parts : sequence of (InertialParameters, float)
        Each part with the distance [m], >= 0, of its origin landmark from
        the combined segment's origin, along the common axis; every part
        points the same way (its CM lies at ``offset + com``).  A head and
        trunk segment measured from the vertex:
        ``combine([(head, 0.0), (trunk, head.length)])``.

    Returns
    -------
    InertialParameters
        Total mass [kg]; CM distance from the combined origin [m]; moment of
        inertia about the combined CM [kg m^2]; length from the combined
        origin to the farthest part end [m].
    """
    if not parts:
        raise ValueError("parts must hold at least one (InertialParameters, offset) pair")
    for i, (p, off) in enumerate(parts):
        if not isinstance(p, InertialParameters):
            raise ValueError(f"parts[{i}] must be (InertialParameters, offset), got {p!r}")
        if not (isinstance(off, (int, float)) and math.isfinite(off) and off >= 0):
            raise ValueError(f"parts[{i}] offset must be a finite distance >= 0 [m], got {off!r}")
    total = sum(p.mass for p, _ in parts)
    cm = sum(p.mass * (off + p.com) for p, off in parts) / total
    inertia = sum(p.inertia + p.mass * (off + p.com - cm) ** 2 for p, off in parts)
    length = max(off + p.length for p, off in parts)
    return InertialParameters(mass=total, com=cm, inertia=inertia, length=length)


def mass_fraction_total(sex: str = "male") -> float:
    """Sum of the mass fractions of a whole body (14 segments) [-]."""
    table = _table(sex)
    return sum(row.mass * (2 if name in _BILATERAL else 1) for name, row in table.items())
