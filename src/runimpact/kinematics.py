"""Sagittal-plane kinematics of running from marker trajectories.

From a static calibration trial and a running trial (:mod:`runimpact.data`)
this module reconstructs the joint centres of both legs in every frame,
projects them onto the sagittal plane, and computes the segment and joint
angles, per stance phase, in the conventions of :mod:`runimpact.planar`, so
that an angle-driven planar model (head--arms--trunk (HAT), thighs, shanks,
feet) can follow a measured stance.

Method
------
1. **Calibration** (:func:`calibrate`, static trial).  Joint centres in the
   laboratory:

   - hip: the regression of Harrington et al. (2007) from the pelvis
     markers (default; pelvic width PW = inter-ASIS distance, pelvic depth
     PD = mid-ASIS to mid-PSIS distance, leg length LL = ASIS to medial
     malleolus of that side), or the greater trochanter marker (``hip="gtr"``);
   - knee: midpoint of the lateral and medial epicondyle markers;
   - ankle: midpoint of the lateral and medial malleolus markers;
   - foot points: ``heel`` (the heel-bottom marker, on the shoe's heel
     counter, not the sole), ``mtp`` (midpoint of the 1st and 5th metatarsal
     head markers: the metatarsophalangeal joint line), ``mt2`` (the 2nd
     metatarsal marker, static trial only, 2 cm ahead of ``mtp``).  No marker
     is on the toe tip.

2. **Tracking** (:func:`track`, running trial).  Each segment's marker
   cluster in the running frame is fitted to the same markers in the static
   trial by a least-squares rigid transformation (rotation R, translation d;
   Söderkvist & Wedin 1993, the SVD solution also known as Kabsch's; see
   :func:`rigid_fit`), which carries the static joint centres into the frame
   (the calibrated anatomical systems technique of Cappozzo et al. 1995).
   A joint centre shared by two segments is reconstructed by both clusters;
   its position is their mean and their distance (``joint_gap``) measures
   soft-tissue artefact and calibration error.

3. **Angles** (planar convention of :mod:`runimpact.planar`): the sagittal
   plane is the laboratory's X (anterior, the runner's forward direction on
   the treadmill) and Y (up); Z (to the runner's right) is dropped.  Angles
   are counter-clockwise positive seen with x to the right and z up (seen
   from the runner's right side).  Each segment's absolute angle ``phi`` is
   the rotation of its planar frame from its reference posture, computed
   from that segment's own cluster (so joint angles are relative
   orientations of two clusters, independent of the marker skin motion of a
   third):

   - ``hat``: the laboratory vertical of the static trial, carried by the
     pelvis cluster.  **There are no trunk or arm markers**: the HAT is
     assumed to move rigidly with the pelvis and to be upright in the static
     trial (``hat = 0`` standing); a forward lean of the HAT is negative.
   - ``thigh_R`` (``_L``): the hip-to-knee line, 0 when the knee is directly
     below the hip, positive when the knee is in front of it;
   - ``shank_R``: the knee-to-ankle line, as the thigh;
   - ``foot_R``: the static trial's horizontal anterior axis (the sole line:
     the sole is on the floor in standing), carried by the foot cluster;
     0 when the sole is as in standing, positive toes up.

   Joint angles are child minus parent (as :class:`runimpact.planar.Joint`):
   ``hip = thigh - hat`` (positive: flexion), ``knee = shank - thigh``
   (**negative: flexion**; knee flexion is ``-knee``), ``ankle = foot -
   shank`` (positive: dorsiflexion; zero when the knee-ankle line is
   perpendicular to the standing sole).  The standing values are in
   :attr:`Calibration.static_angles`.

4. **Stances** (:func:`stance_kinematics`): the force trial's stance phases
   (:func:`runimpact.data.stances`) are cut from the tracked kinematics on a
   time base with touchdown at t = 0, each assigned to the foot on the belt,
   with quintic splines of the angles for an angle-driven model.

5. **Whole-body centre of mass** (:func:`impulse_velocity`, force trial
   only): the COM velocity at a touchdown from the GRF impulse over the step
   that follows it, the velocity being periodic over a step of steady
   treadmill running (no trunk or arm markers, so the markers cannot give
   the whole body's COM).

Data and sampling
-----------------
Markers are sampled at 150 Hz and forces at 300 Hz over the same 30 s in
the RBDS trials; :func:`check_synchronised` refuses trials whose durations
(number of samples over rate) or time columns disagree.  Gaps (NaN, or a
sample whose three coordinates are exactly 0, the convention of some
exporters; the RBDS files use empty fields, read as NaN) raise
:class:`MarkerGapError` naming the marker and the frames, unless
``max_gap`` allows :func:`fill_gaps` to interpolate them.  Marker
trajectories are low-pass filtered (zero-lag Butterworth,
:func:`runimpact.data.lowpass`) after gap filling and before the fits.

Units: lengths [m], angles [rad], time [s].  Positions are in the laboratory
(treadmill) frame: the belt moves at ``-speed`` in x, and the stance foot
moves backward with it; see :meth:`StanceKinematics.belt_frame`.

References
----------
Cappozzo A, Catani F, Della Croce U, Leardini A (1995). Position and
orientation in space of bones during movement: anatomical frame definition
and determination. Clin Biomech 10:171-178.

Harrington ME, Zavatsky AB, Lawson SEM, Yuan Z, Theologis TN (2007).
Prediction of the hip joint centre in adults, children, and patients with
cerebral palsy based on magnetic resonance imaging. J Biomech 40:595-602.
doi:10.1016/j.jbiomech.2006.02.003.

Söderkvist I, Wedin PÅ (1993). Determining the movements of the skeleton
using well-configured markers. J Biomech 26:1473-1477.

Winter DA (2009). Biomechanics and motor control of human movement, 4th ed.,
Wiley (residual analysis for the choice of a cutoff).
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np
from scipy.interpolate import BSpline, make_interp_spline

from . import checks
from .data import ForceTrial, MarkerTrial, Step, lowpass, stances

__all__ = [
    "SIDES",
    "DEFAULT_CUTOFF",
    "SPLINE_ORDER",
    "MarkerGapError",
    "SynchronisationError",
    "default_clusters",
    "rigid_fit",
    "harrington_hip",
    "find_gaps",
    "check_gaps",
    "fill_gaps",
    "Calibration",
    "calibrate",
    "Kinematics",
    "track",
    "check_synchronised",
    "StanceKinematics",
    "stance_kinematics",
    "impulse_velocity",
]

SIDES = ("R", "L")
#: Default low-pass cutoff of the marker trajectories [Hz] (see :func:`track`).
DEFAULT_CUTOFF = 20.0
#: Order of the angle splines (quintic: degree 5), as :class:`runimpact.planar.Spline`.
SPLINE_ORDER = 6

_SEGMENTS_PER_SIDE = ("thigh", "shank", "foot")
_JOINTS_PER_SIDE = ("hip", "knee", "ankle")
_FOOT_POINTS = ("heel", "mtp", "mt2")


class MarkerGapError(ValueError):
    """Markers needed for the kinematics have missing samples (gaps).

    The message names each marker and its gaps (frames and times).
    Attributes: ``gaps``, a dict marker name -> list of ``(first, last)``
    frame indices (inclusive).
    """

    def __init__(self, message: str, gaps: Mapping[str, list] | None = None):
        super().__init__(message)
        self.gaps = dict(gaps or {})


class SynchronisationError(ValueError):
    """A marker trial and a force trial do not share a time base."""


# ---------------------------------------------------------------------------
# clusters and the rigid fit
# ---------------------------------------------------------------------------


def default_clusters(sides: Sequence[str] = SIDES) -> dict[str, tuple[str, ...]]:
    """The marker clusters of the RBDS marker set tracked by :func:`track`.

    - ``pelvis``: R/L ASIS and R/L PSIS.  The iliac-crest markers are left
      out: in RBDS008's running trial their distances to the other pelvic
      markers vary with SD up to 13 mm (skin over the crest), against 3--5
      mm between ASIS and PSIS, and including them doubles the fit residual
      (median 10 mm instead of 4.6 mm).
    - ``thigh_R``: the four thigh-plate markers (top/bottom, lateral/medial).
    - ``shank_R``: the four shank-plate markers.
    - ``foot_R``: the three heel markers (top, bottom, lateral) and the 1st
      and 5th metatarsal heads, all on the shoe.

    Parameters
    ----------
    sides : sequence of {"R", "L"}, optional
        Legs, default both.

    Returns
    -------
    dict of str to tuple of str
        Cluster name -> marker names.
    """
    out = {"pelvis": ("R.ASIS", "L.ASIS", "R.PSIS", "L.PSIS")}
    for s in _sides(sides):
        plate = [f"{a}.{b}" for a in ("Top", "Bottom") for b in ("Lateral", "Medial")]
        out[f"thigh_{s}"] = tuple(f"{s}.Thigh.{p}" for p in plate)
        out[f"shank_{s}"] = tuple(f"{s}.Shank.{p}" for p in plate)
        out[f"foot_{s}"] = (f"{s}.Heel.Top", f"{s}.Heel.Bottom", f"{s}.Heel.Lateral", f"{s}.MT1", f"{s}.MT5")
    return out


def _sides(sides) -> tuple[str, ...]:
    if isinstance(sides, str):
        sides = (sides,)
    sides = tuple(sides)
    if not sides or any(s not in SIDES for s in sides) or len(set(sides)) != len(sides):
        raise ValueError(f"sides must be distinct values of 'R' and 'L', got {sides!r}")
    return sides


def rigid_fit(reference, measured):
    """Least-squares rigid transformation of a marker cluster (Söderkvist & Wedin 1993).

    Finds the rotation R (proper, det R = +1) and translation d that
    minimise ``sum_i |R p_i + d - q_i|^2`` over the markers ``i``, for each
    frame: with the centroids removed, R = V diag(1, 1, det(V U^T)) U^T from
    the singular value decomposition U S V^T of the cross-covariance
    ``sum_i (p_i - p_mean)(q_i - q_mean)^T`` (Söderkvist & Wedin's solution,
    also known as Kabsch's algorithm), and d = q_mean - R p_mean.

    Parameters
    ----------
    reference : array_like, shape (m, 3)
        Marker positions in the reference (static) posture, p [m], m >= 3
        markers not on one line.
    measured : array_like, shape (m, 3) or (n, m, 3)
        The same markers in one or n frames, q [m].

    Returns
    -------
    R : numpy.ndarray, shape (3, 3) or (n, 3, 3)
        Rotation matrices (reference -> frame).
    d : numpy.ndarray, shape (3,) or (n, 3)
        Translations [m].
    rms : float or numpy.ndarray, shape (n,)
        Root-mean-square distance of the markers from their fitted positions
        [m]: 0 for a rigid cluster, the cluster's deformation otherwise.

    Raises
    ------
    ValueError
        For wrong shapes, fewer than three markers, markers on one line, or
        non-finite positions (gaps must be filled first).
    """
    p = np.asarray(reference, dtype=float)
    q = np.asarray(measured, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"reference must have shape (m, 3), got {p.shape}")
    single = q.ndim == 2
    if single:
        q = q[None]
    if q.ndim != 3 or q.shape[1:] != p.shape:
        raise ValueError(f"measured must have shape {p.shape} or (n, {p.shape[0]}, 3), got {np.shape(measured)}")
    if p.shape[0] < 3:
        raise ValueError(f"a rigid fit needs at least 3 markers, got {p.shape[0]}")
    if not np.all(np.isfinite(p)):
        raise ValueError("reference contains NaN or infinite positions")
    if not np.all(np.isfinite(q)):
        bad = np.flatnonzero(~np.all(np.isfinite(q), axis=(1, 2)))
        raise ValueError(f"measured contains NaN or infinite positions (frames {bad[:10].tolist()}"
                         f"{' ...' if bad.size > 10 else ''}); fill the gaps first")
    pc = p.mean(axis=0)
    p0 = p - pc
    sv = np.linalg.svd(p0, compute_uv=False)
    if sv[1] <= 1e-9 * max(sv[0], 1e-300):
        raise ValueError("the reference markers lie on one line: their rotation about it is undetermined")
    qc = q.mean(axis=1)
    h = np.einsum("ki,nkj->nij", p0, q - qc[:, None, :])
    u, _, vt = np.linalg.svd(h)
    v = np.swapaxes(vt, 1, 2)
    sign = np.sign(np.linalg.det(v @ np.swapaxes(u, 1, 2)))
    sign[sign == 0] = 1.0
    dmat = np.zeros((q.shape[0], 3, 3))
    dmat[:, 0, 0] = dmat[:, 1, 1] = 1.0
    dmat[:, 2, 2] = sign
    rot = v @ dmat @ np.swapaxes(u, 1, 2)
    d = qc - np.einsum("nij,j->ni", rot, pc)
    fitted = np.einsum("nij,kj->nki", rot, p) + d[:, None, :]
    rms = np.sqrt(np.mean(np.sum((q - fitted) ** 2, axis=2), axis=1))
    if single:
        return rot[0], d[0], float(rms[0])
    return rot, d, rms


# ---------------------------------------------------------------------------
# hip joint centre
# ---------------------------------------------------------------------------


def harrington_hip(r_asis, l_asis, r_psis, l_psis, leg_length: float, side: str) -> np.ndarray:
    """Hip joint centre by the regression of Harrington et al. (2007).

    In the pelvis frame with origin at the mid-ASIS point, z from the left
    to the right ASIS, x anterior (perpendicular to z, in the plane of the
    ASISs and the mid-PSIS point) and y = z x x superior, the hip centre is
    (equations with leg length, lengths in mm in the paper, here in m)::

        x = -0.24 PD - 0.0099
        y = -0.16 PW - 0.04 LL - 0.0071
        z = +-(0.28 PD + 0.16 PW + 0.0079)     (+ right, - left)

    with the pelvic width PW (inter-ASIS distance), pelvic depth PD (mid-ASIS
    to mid-PSIS distance) and leg length LL.  Harrington et al. report
    prediction errors of about 5 mm per axis (leave-one-out, MRI).

    Parameters
    ----------
    r_asis, l_asis, r_psis, l_psis : array_like, shape (3,)
        Marker positions [m] in a laboratory frame.
    leg_length : float
        Leg length, LL [m]: the distance from the ASIS to the medial
        malleolus of that side.
    side : {"R", "L"}
        Which hip.

    Returns
    -------
    numpy.ndarray, shape (3,)
        The hip joint centre [m] in the laboratory frame.
    """
    (side,) = _sides(side)
    ra, la, rp, lp = (np.asarray(v, dtype=float).reshape(3) for v in (r_asis, l_asis, r_psis, l_psis))
    ll = checks.positive("leg_length", leg_length)
    origin = 0.5 * (ra + la)
    mid_psis = 0.5 * (rp + lp)
    pw = float(np.linalg.norm(ra - la))
    pd = float(np.linalg.norm(origin - mid_psis))
    if pw <= 0 or pd <= 0:
        raise ValueError("the pelvis markers are degenerate (coincident ASIS or PSIS midpoints)")
    ez = (ra - la) / pw
    ax = (origin - mid_psis) - np.dot(origin - mid_psis, ez) * ez
    if np.linalg.norm(ax) < 1e-9:
        raise ValueError("the pelvis markers are degenerate: the mid-PSIS lies on the inter-ASIS line")
    ex = ax / np.linalg.norm(ax)
    ey = np.cross(ez, ex)
    x = -0.24 * pd - 0.0099
    y = -0.16 * pw - 0.04 * ll - 0.0071
    z = (0.28 * pd + 0.16 * pw + 0.0079) * (1.0 if side == "R" else -1.0)
    return origin + x * ex + y * ey + z * ez


# ---------------------------------------------------------------------------
# gaps
# ---------------------------------------------------------------------------


def _missing(xyz: np.ndarray) -> np.ndarray:
    xyz = np.asarray(xyz, dtype=float)
    return ~np.all(np.isfinite(xyz), axis=1) | np.all(xyz == 0.0, axis=1)


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    idx = np.flatnonzero(mask)
    if idx.size == 0:
        return []
    breaks = np.flatnonzero(np.diff(idx) > 1)
    starts = np.concatenate([[idx[0]], idx[breaks + 1]])
    ends = np.concatenate([idx[breaks], [idx[-1]]])
    return [(int(a), int(b)) for a, b in zip(starts, ends)]


def _marker_array(trial: MarkerTrial, name: str) -> np.ndarray:
    if name not in trial.markers:
        raise ValueError(f"the {trial.trial} trial of {trial.subject} has no marker {name!r}")
    xyz = np.asarray(trial.markers[name], dtype=float)
    if xyz.ndim != 2 or xyz.shape[1] != 3 or xyz.shape[0] != np.size(trial.t):
        raise ValueError(f"marker {name!r} must have shape ({np.size(trial.t)}, 3), got {xyz.shape}")
    return xyz


def find_gaps(trial: MarkerTrial, names: Sequence[str] | None = None) -> dict[str, list[tuple[int, int]]]:
    """Gaps of a trial's markers.

    A frame is missing when any coordinate is NaN or infinite, or when all
    three coordinates are exactly 0 (how some exporters write a lost marker;
    the RBDS files leave the fields empty, read as NaN).

    Parameters
    ----------
    trial : MarkerTrial
        The trial (:func:`runimpact.data.load_markers`).
    names : sequence of str, optional
        Markers to check, default all.

    Returns
    -------
    dict of str to list of (int, int)
        Marker name -> gaps as ``(first, last)`` frame indices (inclusive),
        only for markers with gaps.
    """
    names = list(trial.markers) if names is None else list(names)
    out = {}
    for n in names:
        runs = _runs(_missing(_marker_array(trial, n)))
        if runs:
            out[n] = runs
    return out


def _describe_gaps(gaps: Mapping[str, list], fs: float, limit: int = 6) -> str:
    parts = []
    for name, runs in gaps.items():
        n_frames = sum(b - a + 1 for a, b in runs)
        longest = max(b - a + 1 for a, b in runs)
        shown = ", ".join(
            (f"{a}" if a == b else f"{a}-{b}") + f" ({a / fs:.3f}-{(b + 1) / fs:.3f} s)" for a, b in runs[:limit]
        )
        more = f", ... ({len(runs) - limit} more)" if len(runs) > limit else ""
        parts.append(f"{name}: {len(runs)} gap(s), {n_frames} frames, longest {longest} frames "
                     f"({longest / fs * 1000:.0f} ms), at frames {shown}{more}")
    return "; ".join(parts)


def check_gaps(trial: MarkerTrial, names: Sequence[str] | None = None) -> None:
    """Raise :class:`MarkerGapError` if any of the markers has a gap.

    Parameters
    ----------
    trial : MarkerTrial
    names : sequence of str, optional
        Markers to check, default all.

    Raises
    ------
    MarkerGapError
        Naming each marker with gaps, its gap frames and times.
    """
    gaps = find_gaps(trial, names)
    if gaps:
        raise MarkerGapError(
            f"the {trial.trial} trial of {trial.subject} has marker gaps (frames at {trial.fs:g} Hz, "
            f"from 0): {_describe_gaps(gaps, trial.fs)}. Fill short gaps with max_gap= (seconds; "
            f"spline interpolation, runimpact.kinematics.fill_gaps).",
            gaps,
        )


def fill_gaps(trial: MarkerTrial, max_gap: float, names: Sequence[str] | None = None) -> MarkerTrial:
    """Fill short marker gaps by cubic-spline interpolation.

    Each coordinate of a marker with gaps is interpolated by the cubic
    interpolating spline (not-a-knot) through all of its valid samples,
    evaluated at the missing frames.  A cubic, not a quintic, because the
    fill spans a few frames and needs only a smooth (C2) join.  On RBDS008
    (3.5 m/s), 7-frame (47 ms) gaps cut into valid trajectories are filled
    with median errors of 1.2--1.6 mm (95th percentile 4 mm for a thigh-plate
    marker, 7 mm at the heel, 14 mm at the 1st metatarsal head in swing):
    keep ``max_gap`` short.

    Parameters
    ----------
    trial : MarkerTrial
        The trial.
    max_gap : float
        Longest gap filled [s]: a gap of k missing frames lasts k / fs.
        Longer gaps raise.
    names : sequence of str, optional
        Markers to fill, default all.

    Returns
    -------
    MarkerTrial
        A copy with the gaps of ``names`` filled (the other markers
        unchanged).

    Raises
    ------
    MarkerGapError
        For gaps longer than ``max_gap`` or touching the first or last frame
        (which cannot be interpolated), naming the marker and frames.
    """
    max_gap = checks.nonnegative("max_gap", max_gap)
    names = list(trial.markers) if names is None else list(names)
    gaps = find_gaps(trial, names)
    n = np.size(trial.t)
    too_long = {}
    at_edge = {}
    for name, runs in gaps.items():
        long_ = [(a, b) for a, b in runs if (b - a + 1) / trial.fs > max_gap * (1 + 1e-12)]
        edge = [(a, b) for a, b in runs if a == 0 or b == n - 1]
        if long_:
            too_long[name] = long_
        if edge:
            at_edge[name] = edge
    if too_long:
        raise MarkerGapError(
            f"the {trial.trial} trial of {trial.subject} has gaps longer than max_gap = {max_gap:g} s "
            f"({max_gap * trial.fs:.1f} frames at {trial.fs:g} Hz): {_describe_gaps(too_long, trial.fs)}",
            too_long,
        )
    if at_edge:
        raise MarkerGapError(
            f"the {trial.trial} trial of {trial.subject} has gaps at the start or end of the record, "
            f"which cannot be interpolated (trim the trial): {_describe_gaps(at_edge, trial.fs)}",
            at_edge,
        )
    markers = dict(trial.markers)
    t = np.asarray(trial.t, dtype=float)
    for name in gaps:
        xyz = np.array(markers[name], dtype=float)
        miss = _missing(xyz)
        spline = make_interp_spline(t[~miss], xyz[~miss], k=3, axis=0)
        xyz[miss] = spline(t[miss])
        markers[name] = xyz
    return dataclasses.replace(trial, markers=markers)


# ---------------------------------------------------------------------------
# calibration
# ---------------------------------------------------------------------------


def _angle(v: np.ndarray, axis: tuple[float, float]) -> np.ndarray:
    """Planar angle [rad] that turns the frame direction ``axis`` into the sagittal vector ``v``."""
    return np.arctan2(v[..., 1], v[..., 0]) - math.atan2(axis[1], axis[0])


def _wrap(a):
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


def _sag(v) -> np.ndarray:
    """Sagittal projection of laboratory vectors: (X, Y) = (anterior, up)."""
    v = np.asarray(v, dtype=float)
    return v[..., :2].copy()


@dataclass(frozen=True)
class Calibration:
    """Joint centres and marker clusters from a static trial (:func:`calibrate`).

    Attributes
    ----------
    subject : str
        Identifier, e.g. ``"RBDS008"``.
    sides : tuple of str
        Legs calibrated (``("R", "L")``).
    hip : str
        Hip-centre method: ``"harrington"`` or ``"gtr"``.
    clusters : dict of str to tuple of str
        Cluster name (``"pelvis"``, ``"thigh_R"``, ...) -> marker names.
    reference : dict of str to numpy.ndarray
        Cluster name -> static marker positions, shape (m, 3) [m]
        (laboratory frame, mean over the static frames).
    centres : dict of str to numpy.ndarray
        Point -> static position, shape (3,) [m]: ``hip_R``, ``knee_R``,
        ``ankle_R``, ``heel_R``, ``mtp_R``, ``mt2_R``, the same for ``_L``,
        and ``pelvis`` (midpoint of the hip centres).
    carriers : dict of str to tuple of str
        Point -> the clusters that carry it (two for a joint between two
        segments).
    lengths : dict of str to float
        Segment lengths from the static trial [m] (3-D distances):
        ``thigh_R`` (hip-knee), ``shank_R`` (knee-ankle), ``foot_R``
        (heel-mtp), and ``hip_width`` (between the hip centres).
    static_angles : dict of str to float
        Segment and joint angles of the standing posture [rad] (``hat`` and
        ``foot_R`` are 0 by definition).
    """

    subject: str
    sides: tuple
    hip: str
    clusters: Mapping[str, tuple] = field(repr=False)
    reference: Mapping[str, np.ndarray] = field(repr=False)
    centres: Mapping[str, np.ndarray] = field(repr=False)
    carriers: Mapping[str, tuple] = field(repr=False)
    lengths: Mapping[str, float]
    static_angles: Mapping[str, float] = field(repr=False)

    def planar_points(self) -> dict[str, dict[str, tuple[float, float]]]:
        """Points of each segment in its planar frame, for :class:`runimpact.planar.Segment`.

        The frames of the angles of :mod:`runimpact.kinematics` in their
        reference posture (all angles 0), as :mod:`runimpact.planar` wants
        them: (x forward, z up) [m].

        - ``hat``: origin at the midpoint of the hip centres; ``hip_R``,
          ``hip_L`` at their standing sagittal offsets (a few mm).
        - ``thigh_R``: origin at the hip; ``knee`` at ``(0, -L)`` with L the
          static 3-D thigh length (the segment laid into the plane).
        - ``shank_R``: origin at the knee; ``ankle`` at ``(0, -L)``.
        - ``foot_R``: origin at the ankle; ``heel``, ``mtp``, ``mt2`` at
          their standing sagittal offsets from the ankle (the sole is
          horizontal at ``foot_R = 0``).  These are marker positions on the
          shoe upper and heel counter, above the sole.

        Returns
        -------
        dict of str to dict of str to (float, float)
        """
        c = self.centres
        out = {"hat": {f"hip_{s}": tuple(_sag(c[f"hip_{s}"] - c["pelvis"])) for s in self.sides}}
        for s in self.sides:
            out[f"thigh_{s}"] = {"knee": (0.0, -self.lengths[f"thigh_{s}"])}
            out[f"shank_{s}"] = {"ankle": (0.0, -self.lengths[f"shank_{s}"])}
            out[f"foot_{s}"] = {p: tuple(_sag(c[f"{p}_{s}"] - c[f"ankle_{s}"])) for p in _FOOT_POINTS}
        return {seg: {k: (float(v[0]), float(v[1])) for k, v in pts.items()} for seg, pts in out.items()}


def _static_mean(static: MarkerTrial, name: str) -> np.ndarray:
    xyz = _marker_array(static, name)
    ok = ~_missing(xyz)
    if not np.any(ok):
        raise ValueError(f"marker {name!r} of the static trial of {static.subject} has no valid frame")
    return xyz[ok].mean(axis=0)


def _check_lab_frame(get, what: str) -> None:
    """The RBDS laboratory frame: X anterior, Y up, Z to the right."""
    ra, la, rp, lp = (get(n) for n in ("R.ASIS", "L.ASIS", "R.PSIS", "L.PSIS"))
    fwd = 0.5 * (ra + la) - 0.5 * (rp + lp)
    right = ra - la
    problems = []
    if not fwd[0] > 0:
        problems.append(f"the ASISs are not in front of the PSISs along +X (mid-ASIS minus mid-PSIS = "
                        f"{np.round(fwd, 3).tolist()} m)")
    if not right[2] > 0:
        problems.append(f"the right ASIS is not to the right (+Z) of the left ASIS (R minus L = "
                        f"{np.round(right, 3).tolist()} m)")
    if problems:
        raise ValueError(
            f"{what}: this module expects the RBDS laboratory frame (X anterior, in the runner's "
            f"direction; Y up; Z to the runner's right), but " + " and ".join(problems)
        )


def calibrate(
    static: MarkerTrial,
    *,
    hip: str = "harrington",
    sides: Sequence[str] = SIDES,
    clusters: Mapping[str, Sequence[str]] | None = None,
) -> Calibration:
    """Joint centres and cluster reference positions from a static trial.

    Marker positions are averaged over the static frames (frames with the
    marker missing are left out).  The joint centres are those of the module
    docstring; the Harrington hip uses the leg length of the same side (ASIS
    to medial malleolus, in the static trial).

    Parameters
    ----------
    static : MarkerTrial
        The static trial (:func:`runimpact.data.load_static`), in the RBDS
        laboratory frame (X anterior, Y up, Z right: checked).
    hip : {"harrington", "gtr"}, optional
        Hip joint centre: the regression of Harrington et al. (2007) from the
        ASIS and PSIS markers (default), or the greater trochanter marker
        ``R.GTR``/``L.GTR`` (on the skin over the trochanter, about 8 cm
        lateral of the joint centre; in RBDS008 its sagittal position lies
        1.0--1.3 cm behind and 1.9--2.7 cm below the Harrington centre).
    sides : sequence of {"R", "L"}, optional
        Legs, default both.
    clusters : mapping, optional
        Cluster name -> marker names, replacing :func:`default_clusters`
        (same cluster names; at least 3 markers each, not on one line).

    Returns
    -------
    Calibration

    Raises
    ------
    ValueError
        For a marker missing from the trial (naming it), an unknown ``hip``,
        a laboratory frame other than RBDS's, or a degenerate cluster.
    """
    sides = _sides(sides)
    if hip not in ("harrington", "gtr"):
        raise ValueError(f"hip must be 'harrington' or 'gtr', got {hip!r}")
    default = default_clusters(sides)
    if clusters is None:
        clusters = default
    else:
        clusters = {k: tuple(v) for k, v in clusters.items()}
        missing = sorted(set(default) - set(clusters))
        extra = sorted(set(clusters) - set(default))
        if missing or extra:
            raise ValueError(f"clusters must have exactly the clusters {sorted(default)}; "
                             f"missing {missing}, unknown {extra}")
    cache: dict[str, np.ndarray] = {}

    def get(name):
        if name not in cache:
            cache[name] = _static_mean(static, name)
        return cache[name]

    _check_lab_frame(get, f"the static trial of {static.subject}")
    reference = {}
    for cname, names in clusters.items():
        ref = np.array([get(n) for n in names])
        if ref.shape[0] < 3:
            raise ValueError(f"cluster {cname!r} needs at least 3 markers, got {list(names)}")
        sv = np.linalg.svd(ref - ref.mean(axis=0), compute_uv=False)
        if sv[1] <= 1e-6 * sv[0]:
            raise ValueError(f"the markers of cluster {cname!r} lie on one line in the static trial")
        reference[cname] = ref

    centres: dict[str, np.ndarray] = {}
    carriers: dict[str, tuple] = {}
    for s in sides:
        if hip == "harrington":
            ll = float(np.linalg.norm(get(f"{s}.ASIS") - get(f"{s}.Ankle.Medial")))
            centres[f"hip_{s}"] = harrington_hip(get("R.ASIS"), get("L.ASIS"), get("R.PSIS"), get("L.PSIS"), ll, s)
        else:
            centres[f"hip_{s}"] = get(f"{s}.GTR")
        centres[f"knee_{s}"] = 0.5 * (get(f"{s}.Knee") + get(f"{s}.Knee.Medial"))
        centres[f"ankle_{s}"] = 0.5 * (get(f"{s}.Ankle") + get(f"{s}.Ankle.Medial"))
        centres[f"heel_{s}"] = get(f"{s}.Heel.Bottom")
        centres[f"mtp_{s}"] = 0.5 * (get(f"{s}.MT1") + get(f"{s}.MT5"))
        centres[f"mt2_{s}"] = get(f"{s}.MT2")
        carriers[f"hip_{s}"] = ("pelvis", f"thigh_{s}")
        carriers[f"knee_{s}"] = (f"thigh_{s}", f"shank_{s}")
        carriers[f"ankle_{s}"] = (f"shank_{s}", f"foot_{s}")
        for p in _FOOT_POINTS:
            carriers[f"{p}_{s}"] = (f"foot_{s}",)
    centres["pelvis"] = np.mean([centres[f"hip_{s}"] for s in sides], axis=0)
    carriers["pelvis"] = ("pelvis",)

    lengths = {}
    for s in sides:
        lengths[f"thigh_{s}"] = float(np.linalg.norm(centres[f"hip_{s}"] - centres[f"knee_{s}"]))
        lengths[f"shank_{s}"] = float(np.linalg.norm(centres[f"knee_{s}"] - centres[f"ankle_{s}"]))
        lengths[f"foot_{s}"] = float(np.linalg.norm(centres[f"heel_{s}"] - centres[f"mtp_{s}"]))
    if len(sides) == 2:
        lengths["hip_width"] = float(np.linalg.norm(centres["hip_R"] - centres["hip_L"]))

    cal = Calibration(
        subject=static.subject,
        sides=sides,
        hip=hip,
        clusters=dict(clusters),
        reference=reference,
        centres=centres,
        carriers=carriers,
        lengths=lengths,
        static_angles={},
    )
    identity = {c: np.eye(3)[None] for c in clusters}
    seg = _segment_angles(cal, identity)
    angles = {k: float(v[0]) for k, v in seg.items()}
    angles.update({k: float(v[0]) for k, v in _joint_angles(seg, sides).items()})
    return dataclasses.replace(cal, static_angles=angles)


def _segment_vectors(cal: Calibration) -> dict[str, tuple[str, np.ndarray, tuple[float, float]]]:
    """Segment -> (cluster, static vector, its direction in the planar frame)."""
    c = cal.centres
    out = {"hat": ("pelvis", np.array([0.0, 1.0, 0.0]), (0.0, 1.0))}
    for s in cal.sides:
        out[f"thigh_{s}"] = (f"thigh_{s}", c[f"knee_{s}"] - c[f"hip_{s}"], (0.0, -1.0))
        out[f"shank_{s}"] = (f"shank_{s}", c[f"ankle_{s}"] - c[f"knee_{s}"], (0.0, -1.0))
        out[f"foot_{s}"] = (f"foot_{s}", np.array([1.0, 0.0, 0.0]), (1.0, 0.0))
    return out


def _segment_angles(cal: Calibration, rotations: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    out = {}
    for seg, (cluster, vec, axis) in _segment_vectors(cal).items():
        v = np.einsum("nij,j->ni", rotations[cluster], vec)
        out[seg] = np.unwrap(_wrap(_angle(_sag(v), axis)))
    return out


def _joint_angles(seg: Mapping[str, np.ndarray], sides) -> dict[str, np.ndarray]:
    out = {}
    for s in sides:
        out[f"hip_{s}"] = seg[f"thigh_{s}"] - seg["hat"]
        out[f"knee_{s}"] = seg[f"shank_{s}"] - seg[f"thigh_{s}"]
        out[f"ankle_{s}"] = seg[f"foot_{s}"] - seg[f"shank_{s}"]
    return out


# ---------------------------------------------------------------------------
# tracking
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Kinematics:
    """Kinematics of a whole marker trial (:func:`track`).

    Attributes
    ----------
    subject : str
        Identifier.
    trial : str
        ``"runT35"`` etc.
    t : numpy.ndarray, shape (n,)
        Time of the frames from the first, t [s].
    fs : float
        Frame rate [Hz].
    calibration : Calibration
        The static calibration used.
    cutoff : float or None
        Low-pass cutoff of the marker trajectories [Hz] (None: unfiltered).
    filled : dict of str to list of (int, int)
        Gaps filled by interpolation: marker -> ``(first, last)`` frames.
    segment_angles : dict of str to numpy.ndarray, shape (n,)
        ``hat``, ``thigh_R``, ``shank_R``, ``foot_R``, ... [rad] (module
        docstring: conventions).
    joint_angles : dict of str to numpy.ndarray, shape (n,)
        ``hip_R``, ``knee_R``, ``ankle_R``, ... [rad]: child minus parent.
    points : dict of str to numpy.ndarray, shape (n, 3)
        Reconstructed points in the laboratory frame [m]: ``hip_R``,
        ``knee_R``, ``ankle_R`` (mean of the two carrying clusters),
        ``heel_R``, ``mtp_R``, ``mt2_R`` (foot cluster), ``pelvis`` (midpoint
        of the hips).
    joint_gap : dict of str to numpy.ndarray, shape (n,)
        For ``hip_R``, ``knee_R``, ``ankle_R``, ...: distance between the
        positions given by the two clusters carrying the joint [m].
    residual : dict of str to numpy.ndarray, shape (n,)
        Cluster -> RMS marker residual of the rigid fit [m].
    """

    subject: str
    trial: str
    t: np.ndarray = field(repr=False)
    fs: float
    calibration: Calibration = field(repr=False)
    cutoff: float | None
    filled: Mapping[str, list] = field(repr=False)
    segment_angles: Mapping[str, np.ndarray] = field(repr=False)
    joint_angles: Mapping[str, np.ndarray] = field(repr=False)
    points: Mapping[str, np.ndarray] = field(repr=False)
    joint_gap: Mapping[str, np.ndarray] = field(repr=False)
    residual: Mapping[str, np.ndarray] = field(repr=False)

    @property
    def sagittal(self) -> dict[str, np.ndarray]:
        """The points projected onto the sagittal plane, (x, z) = (X, Y), shape (n, 2) [m]."""
        return {k: _sag(v) for k, v in self.points.items()}

    @property
    def lengths(self) -> dict[str, np.ndarray]:
        """Segment lengths in every frame from the reconstructed joint centres [m], shape (n,).

        ``thigh_R`` (hip-knee) and ``shank_R`` (knee-ankle): each joint
        centre is the mean of two clusters, so these vary with soft-tissue
        artefact; compare with :attr:`Calibration.lengths`.
        """
        p = self.points
        out = {}
        for s in self.calibration.sides:
            out[f"thigh_{s}"] = np.linalg.norm(p[f"hip_{s}"] - p[f"knee_{s}"], axis=1)
            out[f"shank_{s}"] = np.linalg.norm(p[f"knee_{s}"] - p[f"ankle_{s}"], axis=1)
        return out


def track(
    trial: MarkerTrial,
    calibration: Calibration,
    *,
    cutoff: float | None = DEFAULT_CUTOFF,
    order: int = 4,
    max_gap: float | None = None,
) -> Kinematics:
    """Joint centres and sagittal angles in every frame of a running trial.

    The cluster markers are checked for gaps (filled when ``max_gap`` is
    given, :func:`fill_gaps`), low-pass filtered (:func:`runimpact.data.lowpass`,
    zero lag, ``order`` per pass) and fitted frame by frame to their static
    positions (:func:`rigid_fit`); the static joint centres are carried into
    each frame by the fitted transformations.

    Choice of ``cutoff``.  Winter's residual analysis (Winter 2009) of
    RBDS008's cluster-marker coordinates (3.5 m/s) puts the noise at 0.1--0.4
    mm and the cutoff at 22--27 Hz; of the knee angle, at about 18 Hz (99.5 %
    of the angle's power is below 5 Hz).  The peak knee angular acceleration
    in stance no longer grows above 20 Hz (about 420 rad/s^2 at 20 and 25 Hz;
    370 at 15 Hz; 750, noise, unfiltered), while a 10 Hz inverse-dynamics
    cutoff lowers the peak knee flexion velocity from 9.6 to 7.2 rad/s.
    Hence the 20 Hz default.  Markers filtered at another cutoff than the
    forces is a choice to state in a chapter.

    Parameters
    ----------
    trial : MarkerTrial
        The running trial (:func:`runimpact.data.load_markers`), in the
        calibration's laboratory frame (checked: the ASISs in front of the
        PSISs along +X, R to the right along +Z).
    calibration : Calibration
        From :func:`calibrate` on the same subject's static trial.
    cutoff : float or None, optional
        Marker low-pass cutoff [Hz], default 20 Hz; None: unfiltered.
    order : int, optional
        Butterworth order per pass, default 4.
    max_gap : float or None, optional
        Longest marker gap filled by interpolation [s]; default None: any
        gap in a cluster marker raises.

    Returns
    -------
    Kinematics

    Raises
    ------
    MarkerGapError
        For gaps in cluster markers (all of them, or those longer than
        ``max_gap``), naming markers and frames.
    ValueError
        For a missing marker, another subject's calibration, or a
        laboratory frame other than the calibration's.
    """
    if not isinstance(trial, MarkerTrial):
        raise ValueError(f"trial must be a runimpact.data.MarkerTrial, got {type(trial).__name__}")
    if not isinstance(calibration, Calibration):
        raise ValueError(f"calibration must be a Calibration (kinematics.calibrate), got {type(calibration).__name__}")
    if trial.subject != calibration.subject:
        raise ValueError(f"the trial is of {trial.subject} but the calibration of {calibration.subject}")
    fs = checks.positive("trial.fs", trial.fs)
    t = np.asarray(trial.t, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ValueError(f"trial.t must be 1-D with at least 2 frames, got shape {t.shape}")
    names = sorted({n for ns in calibration.clusters.values() for n in ns})
    for n in names:
        _marker_array(trial, n)
    if max_gap is None:
        check_gaps(trial, names)
        filled: dict = {}
    else:
        filled = find_gaps(trial, names)
        trial = fill_gaps(trial, max_gap, names)
    if cutoff is not None:
        cutoff = checks.positive("cutoff", cutoff)
    xyz = {}
    for n in names:
        x = np.asarray(trial.markers[n], dtype=float)
        xyz[n] = lowpass(x, fs, cutoff, order) if cutoff is not None else x
    _check_lab_frame(lambda n: np.median(xyz[n], axis=0), f"the {trial.trial} trial of {trial.subject}")

    rot, disp, residual = {}, {}, {}
    for cname, mnames in calibration.clusters.items():
        q = np.stack([xyz[n] for n in mnames], axis=1)
        rot[cname], disp[cname], residual[cname] = rigid_fit(calibration.reference[cname], q)

    def carried(point, cluster):
        return np.einsum("nij,j->ni", rot[cluster], calibration.centres[point]) + disp[cluster]

    points, gap = {}, {}
    for point, clist in calibration.carriers.items():
        est = [carried(point, c) for c in clist]
        points[point] = np.mean(est, axis=0)
        if len(est) == 2:
            gap[point] = np.linalg.norm(est[0] - est[1], axis=1)
    seg = _segment_angles(calibration, rot)
    return Kinematics(
        subject=trial.subject,
        trial=trial.trial,
        t=t.copy(),
        fs=fs,
        calibration=calibration,
        cutoff=cutoff,
        filled=filled,
        segment_angles=seg,
        joint_angles=_joint_angles(seg, calibration.sides),
        points=points,
        joint_gap=gap,
        residual=residual,
    )


# ---------------------------------------------------------------------------
# synchronisation and stances
# ---------------------------------------------------------------------------


def check_synchronised(markers, forces: ForceTrial, *, tol: float | None = None) -> float:
    """Check that a marker trial and a force trial share one time base.

    Both must start at t = 0, be sampled uniformly at their stated rates
    (``t[i] = i / fs``), and last equally long: n_markers / fs_markers =
    n_forces / fs_forces within ``tol``.  (In RBDS 4500 frames at 150 Hz and
    9000 samples at 300 Hz: 30 s each; force sample 2k is marker frame k.)
    The subject and the speed must agree too.

    Parameters
    ----------
    markers : MarkerTrial or Kinematics
        The marker trial (or its tracked kinematics).
    forces : ForceTrial
        The force trial (:func:`runimpact.data.load_forces`).
    tol : float, optional
        Allowed difference of the durations [s], default one force sample
        period.

    Returns
    -------
    float
        The common duration [s].

    Raises
    ------
    SynchronisationError
        Naming the lengths, rates and durations that do not match.
    """
    if not isinstance(markers, (MarkerTrial, Kinematics)):
        raise ValueError(f"markers must be a MarkerTrial or Kinematics, got {type(markers).__name__}")
    if not isinstance(forces, ForceTrial):
        raise ValueError(f"forces must be a runimpact.data.ForceTrial, got {type(forces).__name__}")
    fm = checks.positive("markers.fs", markers.fs)
    ff = checks.positive("forces.fs", forces.fs)
    tol = 1.0 / ff if tol is None else checks.nonnegative("tol", tol)
    problems = []
    if markers.subject != forces.subject:
        problems.append(f"the markers are of {markers.subject} but the forces of {forces.subject}")
    code = f"runT{int(round(forces.speed * 10)):02d}"
    if str(markers.trial).startswith("runT") and markers.trial != code:
        problems.append(f"the markers are of trial {markers.trial} but the forces of {code} "
                        f"({forces.speed:g} m/s)")
    for what, t, fs in (("markers", markers.t, fm), ("forces", forces.t, ff)):
        t = np.asarray(t, dtype=float)
        if t.ndim != 1 or t.size < 2:
            problems.append(f"the {what}' time has shape {t.shape}")
            continue
        expected = np.arange(t.size) / fs
        err = np.max(np.abs(t - expected))
        if not np.isfinite(err) or err > 0.25 / fs:
            problems.append(f"the {what}' time is not 0, 1/{fs:g}, 2/{fs:g}, ... s "
                            f"(largest deviation {err:.3g} s): not sampled at {fs:g} Hz from 0")
    nm, nf = np.size(markers.t), np.size(forces.t)
    dm, df = nm / fm, nf / ff
    if abs(dm - df) > tol:
        problems.append(f"the markers cover {nm} frames at {fm:g} Hz ({dm:.4f} s) but the forces "
                        f"{nf} samples at {ff:g} Hz ({df:.4f} s): lengths or rates do not match")
    if problems:
        raise SynchronisationError("marker and force trials are not synchronised: " + "; ".join(problems))
    return float(dm)


@dataclass(frozen=True)
class StanceKinematics:
    """The sagittal kinematics of one stance phase, touchdown at t = 0.

    Attributes
    ----------
    index : int
        Number of the stance in the force trial (0 = first complete stance,
        as :func:`runimpact.data.stances`).
    side : str
        The foot on the belt: ``"R"`` or ``"L"``.
    step : Step
        The stance cut from the forces (vertical GRF, t_on, contact time).
    t : numpy.ndarray, shape (n,)
        Time of the marker frames from touchdown, t [s], from about ``-pad``
        to ``contact_time + pad``.
    segment_angles, joint_angles : dict of str to numpy.ndarray, shape (n,)
        As :class:`Kinematics` [rad], both legs.
    points : dict of str to numpy.ndarray, shape (n, 2)
        Sagittal positions (x anterior, z up) in the laboratory [m].
    speed : float
        Treadmill speed, v [m/s].
    """

    index: int
    side: str
    step: Step = field(repr=False)
    t: np.ndarray = field(repr=False)
    segment_angles: Mapping[str, np.ndarray] = field(repr=False)
    joint_angles: Mapping[str, np.ndarray] = field(repr=False)
    points: Mapping[str, np.ndarray] = field(repr=False)
    speed: float

    @property
    def t_on(self) -> float:
        """Touchdown time in the trial [s]."""
        return self.step.t_on

    @property
    def contact_time(self) -> float:
        """Contact time, t_c [s]."""
        return self.step.contact_time

    @property
    def angles(self) -> dict[str, np.ndarray]:
        """Segment and joint angles together [rad]."""
        return {**self.segment_angles, **self.joint_angles}

    def drive_samples(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Samples for the drives of an angle-driven planar model.

        Returns
        -------
        dict of str to (numpy.ndarray, numpy.ndarray)
            ``"hat"`` (the base angle) and every joint angle (``hip_R``,
            ``knee_R``, ``ankle_R``, ...) -> ``(t [s], angle [rad])``, ready
            for ``runimpact.planar.Spline(t, angle, name=...)``, which fits
            the same quintic interpolating spline as :meth:`splines`.
        """
        out = {"hat": (self.t.copy(), self.segment_angles["hat"].copy())}
        out.update({k: (self.t.copy(), v.copy()) for k, v in self.joint_angles.items()})
        return out

    def splines(self) -> dict[str, BSpline]:
        """Quintic interpolating splines of every angle [rad] in time [s].

        ``scipy.interpolate.make_interp_spline(t, angle, k=5)``: through every
        (already low-pass filtered) sample, with continuous derivatives up
        to the fourth, so angular velocity and acceleration (``spline(t, 1)``,
        ``spline(t, 2)``) are smooth -- what an angle-driven model's equations
        need (Allen, King & Yeadon 2012 drive their joints with quintic
        splines).  Interpolating rather than smoothing because the smoothing
        is done, with a cutoff in Hz, by the Butterworth filter of
        :func:`track`; the splines only join the samples.  Outside the
        sampled window (``t[0]`` to ``t[-1]``) the splines extrapolate: do
        not use them there.

        Returns
        -------
        dict of str to scipy.interpolate.BSpline
        """
        return {k: make_interp_spline(self.t, v, k=SPLINE_ORDER - 1) for k, v in self.angles.items()}

    def evaluate(self, t, nu: int = 0) -> dict[str, np.ndarray]:
        """The angles (or their ``nu``-th time derivatives) at times ``t`` from touchdown.

        Parameters
        ----------
        t : array_like
            Times from touchdown [s], within ``[self.t[0], self.t[-1]]``.
        nu : int, optional
            Derivative order: 0 angle [rad], 1 angular velocity [rad/s],
            2 angular acceleration [rad/s^2].

        Returns
        -------
        dict of str to numpy.ndarray
        """
        ta = np.asarray(t, dtype=float)
        if np.any(~np.isfinite(ta)) or np.any(ta < self.t[0] - 1e-12) or np.any(ta > self.t[-1] + 1e-12):
            raise ValueError(f"t must lie within the stance window [{self.t[0]:.4f}, {self.t[-1]:.4f}] s")
        if int(nu) != nu or not 0 <= nu < SPLINE_ORDER:
            raise ValueError(f"nu must be an integer from 0 to {SPLINE_ORDER - 1}, got {nu!r}")
        return {k: s(ta, int(nu)) for k, s in self.splines().items()}

    def belt_frame(self) -> dict[str, np.ndarray]:
        """Sagittal points in a frame moving with the belt (the overground equivalent) [m].

        ``x + speed * t``: the belt, and the stance foot on it, is at rest in
        this frame and the body moves forward at about ``speed``, with x the
        laboratory x at touchdown.
        """
        shift = np.column_stack([self.speed * self.t, np.zeros_like(self.t)])
        return {k: v + shift for k, v in self.points.items()}


def _stance_side(kin: Kinematics, t_mid: float, min_separation: float) -> str:
    i = int(np.clip(round(t_mid * kin.fs), 0, kin.t.size - 1))
    height = {}
    for s in kin.calibration.sides:
        height[s] = min(kin.points[f"{p}_{s}"][i, 1] for p in ("heel", "mtp"))
    if len(height) == 1:
        return next(iter(height))
    low, high = sorted(height, key=height.get)
    if height[high] - height[low] < min_separation:
        raise ValueError(f"cannot tell the stance foot at t = {t_mid:.3f} s: the lowest points of the feet "
                         f"are at {height['R']:.3f} m (R) and {height['L']:.3f} m (L)")
    return low


def stance_kinematics(
    kin: Kinematics,
    forces: ForceTrial,
    *,
    steps: Sequence[Step] | None = None,
    side: str | None = None,
    pad: float = 0.05,
) -> list[StanceKinematics]:
    """Cut the kinematics of each stance phase, touchdown at t = 0.

    The stances are those of the force trial (:func:`runimpact.data.stances`
    with its defaults, or ``steps``); each is assigned to the foot whose
    lowest point (heel or MTP) is lower at mid-stance, and the marker frames
    from ``t_on - pad`` to ``t_on + contact_time + pad`` are taken, with the
    time shifted to touchdown.  The padding lets a simulation start at t = 0
    and keeps the splines' end effects out of the stance.

    Parameters
    ----------
    kin : Kinematics
        The tracked trial (:func:`track`).
    forces : ForceTrial
        The same trial's forces (checked by :func:`check_synchronised`).
    steps : sequence of Step, optional
        Stances cut by :func:`runimpact.data.stances` with chosen settings
        (threshold, cutoff); default ``stances(forces)``.
    side : {"R", "L"} or None, optional
        Keep only the stances of that foot; default None: all.
    pad : float, optional
        Frames kept before touchdown and after take-off [s], default 0.05 s
        (at least the 3 frames a quintic spline needs to be well-defined at
        the ends).  Stances whose padded window leaves the record are left
        out with a warning.

    Returns
    -------
    list of StanceKinematics

    Raises
    ------
    SynchronisationError
        If the marker and force trials do not share a time base.
    ValueError
        If the stance foot cannot be told (both feet at similar heights).
    """
    if not isinstance(kin, Kinematics):
        raise ValueError(f"kin must be a Kinematics (kinematics.track), got {type(kin).__name__}")
    check_synchronised(kin, forces)
    if side is not None:
        (side,) = _sides(side)
        if side not in kin.calibration.sides:
            raise ValueError(f"side {side!r} was not calibrated (sides {kin.calibration.sides})")
    pad = checks.nonnegative("pad", pad)
    if pad * kin.fs < 3 - 1e-9:
        raise ValueError(f"pad must be at least 3 frames ({3 / kin.fs:.3f} s at {kin.fs:g} Hz), got {pad!r}")
    steps = stances(forces) if steps is None else list(steps)
    out = []
    t = kin.t
    for k, st in enumerate(steps):
        if not isinstance(st, Step):
            raise ValueError(f"steps must hold runimpact.data.Step objects, got {type(st).__name__}")
        lo, hi = st.t_on - pad, st.t_on + st.contact_time + pad
        if lo < t[0] or hi > t[-1]:
            warnings.warn(f"stance {k} at t = {st.t_on:.3f} s: its window [{lo:.3f}, {hi:.3f}] s leaves "
                          f"the record [{t[0]:.3f}, {t[-1]:.3f}] s; left out", RuntimeWarning, stacklevel=2)
            continue
        foot = _stance_side(kin, st.t_on + 0.5 * st.contact_time, 0.05)
        if side is not None and foot != side:
            continue
        idx = np.flatnonzero((t >= lo - 1e-9) & (t <= hi + 1e-9))
        out.append(
            StanceKinematics(
                index=k,
                side=foot,
                step=st,
                t=t[idx] - st.t_on,
                segment_angles={n: v[idx].copy() for n, v in kin.segment_angles.items()},
                joint_angles={n: v[idx].copy() for n, v in kin.joint_angles.items()},
                points={n: _sag(v[idx]) for n, v in kin.points.items()},
                speed=float(forces.speed),
            )
        )
    return out


def impulse_velocity(t, fx, fz, t_on: float, t_next: float, mass: float,
                     speed: float) -> tuple[float, float]:
    """The whole body's COM velocity at touchdown from the force impulse of one step.

    Over a step of steady treadmill running (touchdown ``t_on`` to the
    next touchdown of either foot, ``t_next``) the COM velocity is
    periodic and its mean is zero in the laboratory: the GRF, less its
    mean over the step (the body weight and the mean horizontal force the
    belt balances), divided by the mass, is integrated (trapezoidal rule)
    for the velocity change, and the constant is set by the zero mean.
    Forward velocity in the belt frame: the treadmill speed plus the
    laboratory velocity.

    Parameters
    ----------
    t : array_like
        Time of the force samples [s], increasing.
    fx, fz : array_like
        Horizontal (anterior) and vertical GRF [N], filtered, one per
        sample of ``t``.
    t_on, t_next : float
        Touchdown and the next touchdown [s], ``t_next > t_on``.
    mass : float
        Body mass, m [kg].
    speed : float
        Treadmill (belt) speed [m/s].

    Returns
    -------
    (vx, vz) : tuple of float
        Forward (belt frame) and vertical COM velocity at ``t_on`` [m/s].

    Raises
    ------
    ValueError
        If ``mass`` is not positive, ``t_next`` is not after ``t_on``,
        ``t``, ``fx`` and ``fz`` differ in shape, the step holds fewer than
        10 force samples, or a sample in the step is not finite (each
        message names the argument).
    """
    from scipy.integrate import cumulative_trapezoid

    mass = checks.positive("mass", mass)
    speed = checks.finite("speed", speed)
    t_on = checks.finite("t_on", t_on)
    t_next = checks.finite("t_next", t_next)
    if not t_next > t_on:
        raise ValueError(f"t_next must be after t_on [s], got t_on={t_on!r}, t_next={t_next!r}")
    t = np.asarray(t, dtype=float)
    fx = np.asarray(fx, dtype=float)
    fz = np.asarray(fz, dtype=float)
    if t.ndim != 1 or fx.shape != t.shape or fz.shape != t.shape:
        raise ValueError(f"t, fx and fz must be 1-D of one length, got shapes {t.shape}, "
                         f"{fx.shape}, {fz.shape}")
    i = (t >= t_on) & (t <= t_next)
    if i.sum() < 10:
        raise ValueError(f"the step {t_on:.3f}-{t_next:.3f} s holds {int(i.sum())} force samples "
                         f"(at least 10 needed)")
    tt = t[i]
    out = []
    for name, f in (("fx", fx[i]), ("fz", fz[i])):
        if not np.all(np.isfinite(f)):
            raise ValueError(f"{name} is not finite in the step {t_on:.3f}-{t_next:.3f} s")
        v = cumulative_trapezoid((f - f.mean()) / mass, tt, initial=0.0)
        v -= np.trapezoid(v, tt) / (tt[-1] - tt[0])
        out.append(float(v[0]))
    return speed + out[0], out[1]
