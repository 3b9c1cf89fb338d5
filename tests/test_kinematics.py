"""Tests of runimpact.kinematics: joint centres and sagittal angles from markers.

Known answers: a synthetic body built here (marker positions typed in a
standing posture, each segment turned about the laboratory's medio-lateral
axis by angles chosen here, the joints kept together by construction) must
give back the joint centres and angles it was built with (to 1e-9), and
within a tolerance when 1 mm noise is added; the rigid fit is compared with
SciPy's independent ``Rotation.align_vectors``; the Harrington hip with the
regression typed in the pelvis frame.  On the RBDS008 trial (skipped when
the files are absent): segment lengths and their constancy, the fit
residuals of the rigid marker plates, the belt speed seen by the stance
foot (which checks the forward direction and the marker/force
synchronisation at once), and the knee angle in stance.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from runimpact import data
from runimpact import kinematics as km

FS = 150.0


# ----------------------------------------------------------------- synthetic body
def rz(a):
    """Rotation about the laboratory Z axis (medio-lateral) by a [rad], array (..., 3, 3)."""
    a = np.asarray(a, dtype=float)
    c, s = np.cos(a), np.sin(a)
    out = np.zeros(a.shape + (3, 3))
    out[..., 0, 0], out[..., 0, 1] = c, -s
    out[..., 1, 0], out[..., 1, 1] = s, c
    out[..., 2, 2] = 1.0
    return out


def standing_markers():
    """A standing posture in the RBDS frame (X anterior, Y up, Z right) [m].

    Returns (markers, centres): marker -> (3,), and the joint centres the
    markers imply (hip = the GTR marker, used with hip="gtr").
    """
    mk = {
        "R.ASIS": (0.11, 1.00, 0.12), "L.ASIS": (0.11, 1.00, -0.12),
        "R.PSIS": (-0.07, 1.04, 0.05), "L.PSIS": (-0.07, 1.04, -0.05),
        "R.Iliac.Crest": (0.03, 1.08, 0.15), "L.Iliac.Crest": (0.03, 1.08, -0.15),
    }
    centres = {}
    for s, sgn in (("R", 1.0), ("L", -1.0)):
        hip = np.array([0.02, 0.92, 0.09 * sgn])
        knee = np.array([0.00, 0.48, 0.10 * sgn])
        ankle = np.array([-0.02, 0.08, 0.10 * sgn])
        mk[f"{s}.GTR"] = tuple(hip)
        mk[f"{s}.Knee"] = tuple(knee + [0, 0, 0.05 * sgn])
        mk[f"{s}.Knee.Medial"] = tuple(knee - [0, 0, 0.05 * sgn])
        mk[f"{s}.Ankle"] = tuple(ankle + [0, 0, 0.035 * sgn])
        mk[f"{s}.Ankle.Medial"] = tuple(ankle - [0, 0, 0.035 * sgn])
        mk[f"{s}.Heel.Top"] = (-0.10, 0.09, 0.10 * sgn)
        mk[f"{s}.Heel.Bottom"] = (-0.11, 0.04, 0.10 * sgn)
        mk[f"{s}.Heel.Lateral"] = (-0.09, 0.06, 0.14 * sgn)
        mk[f"{s}.MT1"] = (0.12, 0.05, 0.07 * sgn)
        mk[f"{s}.MT5"] = (0.09, 0.045, 0.15 * sgn)
        mk[f"{s}.MT2"] = (0.15, 0.055, 0.10 * sgn)
        for part, y0 in (("Thigh", 0.75), ("Shank", 0.30)):
            for a, dy in (("Top", 0.05), ("Bottom", -0.06)):
                for b, dz in (("Lateral", 0.05), ("Medial", 0.0)):
                    mk[f"{s}.{part}.{a}.{b}"] = (0.01 + 0.3 * dy, y0 + dy, (0.10 + dz) * sgn + 0.02 * sgn)
        centres[f"hip_{s}"] = hip
        centres[f"knee_{s}"] = knee
        centres[f"ankle_{s}"] = ankle
        centres[f"heel_{s}"] = np.array(mk[f"{s}.Heel.Bottom"])
        centres[f"mtp_{s}"] = 0.5 * (np.array(mk[f"{s}.MT1"]) + np.array(mk[f"{s}.MT5"]))
        centres[f"mt2_{s}"] = np.array(mk[f"{s}.MT2"])
    return {k: np.array(v, dtype=float) for k, v in mk.items()}, centres


def static_trial(markers, n=30, subject="RBDS901"):
    t = np.arange(n) / FS
    return data.MarkerTrial(subject=subject, trial="static", t=t,
                            markers={k: np.tile(v, (n, 1)) for k, v in markers.items()}, fs=FS)


def planar_angle_static(centres, s):
    """Static thigh and shank angles typed from the planar convention: atan2(dx, -dy)."""
    d1 = centres[f"knee_{s}"] - centres[f"hip_{s}"]
    d2 = centres[f"ankle_{s}"] - centres[f"knee_{s}"]
    return math.atan2(d1[0], -d1[1]), math.atan2(d2[0], -d2[1])


def motion(t, s):
    """Known sagittal angles [rad] of each segment (planar convention) and the pelvis path [m]."""
    w = 2 * np.pi * 1.4
    ph = 0.0 if s == "R" else np.pi
    return dict(
        hat=np.radians(-6 + 3 * np.sin(2 * w * t)),
        thigh=np.radians(10 + 30 * np.sin(w * t + ph)),
        shank=np.radians(-20 + 35 * np.sin(w * t + ph - 1.0) + 5 * np.sin(3 * w * t)),
        foot=np.radians(8 + 20 * np.sin(w * t + ph - 1.5)),
    )


def running_trial(markers, centres, n=300, noise=0.0, seed=1, subject="RBDS901"):
    """Markers of a body whose segments follow `motion`, joints hinged exactly.

    Returns (trial, expected): expected points (n, 3) and angles (n,).
    """
    t = np.arange(n) / FS
    pelvis_s = 0.5 * (centres["hip_R"] + centres["hip_L"])
    pelvis = np.column_stack([0.5 + 0.02 * np.sin(2 * np.pi * 2.8 * t),
                              0.02 * np.cos(2 * np.pi * 2.8 * t), 0.003 * np.sin(2 * np.pi * 1.4 * t)])
    hat = motion(t, "R")["hat"]
    rp = rz(hat)

    def move(names, rot, pivot_s, pivot_t):
        for name in names:
            out[name] = np.einsum("nij,j->ni", rot, markers[name] - pivot_s) + pivot_t

    out = {}
    pel_names = [k for k in markers if "ASIS" in k or "PSIS" in k or "Iliac" in k]
    move(pel_names, rp, pelvis_s, pelvis + pelvis_s)
    exp_pts = {"pelvis": pelvis + pelvis_s}
    exp_ang = {"hat": hat}
    for s in ("R", "L"):
        m = motion(t, s)
        th0, sh0 = planar_angle_static(centres, s)
        hip = np.einsum("nij,j->ni", rp, centres[f"hip_{s}"] - pelvis_s) + pelvis + pelvis_s
        rt, rs, rf = rz(m["thigh"] - th0), rz(m["shank"] - sh0), rz(m["foot"])
        knee = np.einsum("nij,j->ni", rt, centres[f"knee_{s}"] - centres[f"hip_{s}"]) + hip
        ankle = np.einsum("nij,j->ni", rs, centres[f"ankle_{s}"] - centres[f"knee_{s}"]) + knee
        move([f"{s}.GTR"] + [k for k in markers if k.startswith(f"{s}.Thigh")], rt, centres[f"hip_{s}"], hip)
        move([f"{s}.Knee", f"{s}.Knee.Medial"] + [k for k in markers if k.startswith(f"{s}.Shank")],
             rs, centres[f"knee_{s}"], knee)
        foot = [f"{s}.Ankle", f"{s}.Ankle.Medial", f"{s}.Heel.Top", f"{s}.Heel.Bottom", f"{s}.Heel.Lateral",
                f"{s}.MT1", f"{s}.MT5", f"{s}.MT2"]
        move(foot, rf, centres[f"ankle_{s}"], ankle)
        exp_pts[f"hip_{s}"], exp_pts[f"knee_{s}"], exp_pts[f"ankle_{s}"] = hip, knee, ankle
        for p in ("heel", "mtp", "mt2"):
            exp_pts[f"{p}_{s}"] = np.einsum("nij,j->ni", rf, centres[f"{p}_{s}"] - centres[f"ankle_{s}"]) + ankle
        exp_ang.update({f"thigh_{s}": m["thigh"], f"shank_{s}": m["shank"], f"foot_{s}": m["foot"]})
        exp_ang[f"hip_{s}"] = m["thigh"] - hat
        exp_ang[f"knee_{s}"] = m["shank"] - m["thigh"]
        exp_ang[f"ankle_{s}"] = m["foot"] - m["shank"]
    if noise:
        rng = np.random.default_rng(seed)
        out = {k: v + rng.normal(0.0, noise, v.shape) for k, v in out.items()}
    trial = data.MarkerTrial(subject=subject, trial="runT35", t=t, markers=out, fs=FS)
    return trial, exp_pts, exp_ang


@pytest.fixture(scope="module")
def body():
    markers, centres = standing_markers()
    cal = km.calibrate(static_trial(markers), hip="gtr")
    return markers, centres, cal


def with_marker(trial, name, xyz):
    mk = dict(trial.markers)
    mk[name] = xyz
    return dataclasses.replace(trial, markers=mk)


# ----------------------------------------------------------------- rigid fit
def test_rigid_fit_recovers_a_random_rigid_motion_exactly():
    rng = np.random.default_rng(3)
    ref = rng.normal(0, 0.05, (5, 3))
    rots = Rotation.random(20, random_state=4).as_matrix()
    d = rng.normal(0, 1, (20, 3))
    meas = np.einsum("nij,kj->nki", rots, ref) + d[:, None, :]
    r, dd, rms = km.rigid_fit(ref, meas)
    assert np.allclose(r, rots, atol=1e-12, rtol=0)
    assert np.allclose(dd, d, atol=1e-12, rtol=0)
    assert np.all(rms < 1e-12)
    assert np.allclose(np.linalg.det(r), 1.0)


def test_rigid_fit_of_noisy_markers_matches_scipy_align_vectors():
    rng = np.random.default_rng(5)
    ref = rng.normal(0, 0.05, (4, 3))
    rot = Rotation.random(random_state=6)
    meas = rot.apply(ref) + [0.3, 1.0, -0.2] + rng.normal(0, 0.002, ref.shape)
    r, d, rms = km.rigid_fit(ref, meas)
    expected, _ = Rotation.align_vectors(meas - meas.mean(0), ref - ref.mean(0))
    assert np.allclose(r, expected.as_matrix(), atol=1e-10)
    assert np.allclose(d, meas.mean(0) - r @ ref.mean(0), atol=1e-12)
    resid = np.sqrt(np.mean(np.sum((meas - (ref @ r.T + d)) ** 2, axis=1)))
    assert rms == pytest.approx(resid, rel=1e-12)
    assert 0.0005 < rms < 0.004


def test_rigid_fit_returns_a_rotation_not_a_reflection():
    # measured = mirror image of the reference: the best proper rotation, det +1
    ref = np.array([[0, 0, 0], [0.1, 0, 0], [0, 0.1, 0], [0, 0, 0.1]], dtype=float)
    r, _, rms = km.rigid_fit(ref, ref * [1, 1, -1])
    assert np.linalg.det(r) == pytest.approx(1.0)
    assert rms > 0.01


@pytest.mark.parametrize("ref, meas, msg", [
    (np.zeros((2, 3)), np.zeros((2, 3)), "at least 3 markers"),
    (np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0.0]]), np.eye(3), "one line"),
    (np.eye(3), np.eye(4)[:3, :4], "measured must have shape"),
    (np.eye(3), np.array([[np.nan, 0, 0], [0, 1, 0], [0, 0, 1]]), "fill the gaps"),
    (np.eye(4), np.eye(4), "reference must have shape"),
])
def test_rigid_fit_rejects_bad_input(ref, meas, msg):
    with pytest.raises(ValueError, match=msg):
        km.rigid_fit(ref, meas)


# ----------------------------------------------------------------- calibration
def test_harrington_hip_in_the_pelvis_frame():
    pw, pd, ll = 0.24, 0.17, 0.93
    # pelvis frame: origin mid-ASIS, x anterior, y up, z right; then turned and moved
    local = {"R.ASIS": (0, 0, pw / 2), "L.ASIS": (0, 0, -pw / 2),
             "R.PSIS": (-pd, 0.01, 0.05), "L.PSIS": (-pd, -0.01, -0.05)}
    rot = Rotation.from_euler("xyz", [5, -20, 8], degrees=True)
    lab = {k: rot.apply(v) + [1.0, 0.9, 0.3] for k, v in local.items()}
    for side, sgn in (("R", 1), ("L", -1)):
        # Harrington et al. (2007), with leg length, mm converted to m
        exp_local = [-0.24 * pd - 0.0099, -0.16 * pw - 0.04 * ll - 0.0071, sgn * (0.28 * pd + 0.16 * pw + 0.0079)]
        got = km.harrington_hip(lab["R.ASIS"], lab["L.ASIS"], lab["R.PSIS"], lab["L.PSIS"], ll, side)
        assert np.allclose(got, rot.apply(exp_local) + [1.0, 0.9, 0.3], atol=1e-12)


def test_calibration_of_the_synthetic_body(body):
    markers, centres, cal = body
    for k, v in centres.items():
        assert np.allclose(cal.centres[k], v, atol=1e-12), k
    assert cal.lengths["thigh_R"] == pytest.approx(np.linalg.norm(centres["hip_R"] - centres["knee_R"]), abs=1e-12)
    th0, sh0 = planar_angle_static(centres, "L")
    assert cal.static_angles["thigh_L"] == pytest.approx(th0, abs=1e-12)
    assert cal.static_angles["knee_L"] == pytest.approx(sh0 - th0, abs=1e-12)
    assert cal.static_angles["hat"] == 0.0 and cal.static_angles["foot_R"] == 0.0
    pts = cal.planar_points()
    assert pts["thigh_R"]["knee"] == (0.0, -cal.lengths["thigh_R"])
    heel = centres["heel_R"] - centres["ankle_R"]
    assert pts["foot_R"]["heel"] == pytest.approx((heel[0], heel[1]), abs=1e-12)


def test_calibration_rejects_bad_input(body):
    markers, _, _ = body
    st = static_trial(markers)
    with pytest.raises(ValueError, match="hip must be 'harrington' or 'gtr'"):
        km.calibrate(st, hip="bell")
    with pytest.raises(ValueError, match="sides"):
        km.calibrate(st, sides=("X",))
    less = {k: v for k, v in markers.items() if k != "R.Knee.Medial"}
    with pytest.raises(ValueError, match="no marker 'R.Knee.Medial'"):
        km.calibrate(static_trial(less))
    # a runner facing -X: the frame is not RBDS's
    flipped = {k: v * [-1, 1, -1] for k, v in markers.items()}
    with pytest.raises(ValueError, match="X anterior"):
        km.calibrate(static_trial(flipped))
    with pytest.raises(ValueError, match="clusters must have exactly"):
        km.calibrate(st, clusters={"pelvis": ("R.ASIS", "L.ASIS", "R.PSIS")})
    gone = dict(markers)
    gone["R.MT2"] = np.full(3, np.nan)
    with pytest.raises(ValueError, match="'R.MT2' of the static trial .* no valid frame"):
        km.calibrate(static_trial(gone))


# ----------------------------------------------------------------- tracking
def test_known_rigid_motion_gives_back_joint_centres_and_angles_exactly(body):
    markers, centres, cal = body
    trial, exp_pts, exp_ang = running_trial(markers, centres)
    kin = km.track(trial, cal, cutoff=None)
    for k, v in exp_pts.items():
        assert np.max(np.abs(kin.points[k] - v)) < 1e-9, k
    for k, v in exp_ang.items():
        got = {**kin.segment_angles, **kin.joint_angles}[k]
        assert np.max(np.abs(got - v)) < 1e-9, k
    for k, v in kin.joint_gap.items():
        assert np.max(v) < 1e-9, k
    for k, v in kin.residual.items():
        assert np.max(v) < 1e-9, k
    for k, v in kin.lengths.items():
        assert np.max(np.abs(v - cal.lengths[k])) < 1e-9, k
    assert np.allclose(kin.sagittal["knee_R"], exp_pts["knee_R"][:, :2], atol=1e-9)


def test_out_of_plane_motion_gives_the_angles_of_the_projected_axes(body):
    # the whole running body turned 12 deg about the vertical and 6 deg about X:
    # each angle is that of its segment axis projected on the X-Y plane
    markers, centres, cal = body
    trial, exp_pts, exp_ang = running_trial(markers, centres, n=60)
    q = Rotation.from_euler("yx", [12, 6], degrees=True)
    turned = dataclasses.replace(trial, markers={k: q.apply(v) for k, v in trial.markers.items()})
    kin = km.track(turned, cal, cutoff=None)
    t = trial.t
    hat_axis = q.apply(np.einsum("nij,j->ni", rz(exp_ang["hat"]), [0.0, 1.0, 0.0]))
    assert np.allclose(kin.segment_angles["hat"], np.arctan2(-hat_axis[:, 0], hat_axis[:, 1]), atol=1e-9)
    thigh = q.apply(exp_pts["knee_R"] - exp_pts["hip_R"])
    assert np.allclose(kin.segment_angles["thigh_R"], np.arctan2(thigh[:, 0], -thigh[:, 1]), atol=1e-9)
    sole = q.apply(np.einsum("nij,j->ni", rz(motion(t, "L")["foot"]), [1.0, 0.0, 0.0]))
    assert np.allclose(kin.segment_angles["foot_L"], np.arctan2(sole[:, 1], sole[:, 0]), atol=1e-9)
    assert np.allclose(kin.points["mtp_L"], q.apply(exp_pts["mtp_L"]), atol=1e-9)


def test_noisy_markers_give_angles_within_tolerance(body):
    markers, centres, cal = body
    trial, exp_pts, exp_ang = running_trial(markers, centres, noise=0.001)
    kin = km.track(trial, cal)              # 20 Hz low-pass
    inner = slice(15, -15)                  # filter end effects aside
    for k in ("knee_R", "hip_L", "ankle_R", "hat"):
        err = np.degrees(kin.joint_angles.get(k, kin.segment_angles.get(k)) - exp_ang[k])[inner]
        assert np.sqrt(np.mean(err ** 2)) < 0.45, k
        assert np.max(np.abs(err)) < 1.2, k
    for k in ("hip_R", "knee_R", "ankle_L", "mtp_R"):
        assert np.max(np.linalg.norm(kin.points[k] - exp_pts[k], axis=1)[inner]) < 0.004, k
    # and unfiltered noise is larger than filtered: the filter does something
    raw = km.track(trial, cal, cutoff=None)
    e_raw = np.std(raw.joint_angles["knee_R"] - exp_ang["knee_R"])
    e_f = np.std((kin.joint_angles["knee_R"] - exp_ang["knee_R"])[inner])
    assert e_f < 0.7 * e_raw


def test_track_rejects_mismatched_inputs(body):
    markers, centres, cal = body
    trial, _, _ = running_trial(markers, centres, n=60)
    with pytest.raises(ValueError, match="RBDS902 but the calibration of RBDS901"):
        km.track(dataclasses.replace(trial, subject="RBDS902"), cal)
    with pytest.raises(ValueError, match="no marker 'L.MT5'"):
        km.track(dataclasses.replace(trial, markers={k: v for k, v in trial.markers.items() if k != "L.MT5"}), cal)
    with pytest.raises(ValueError, match="cutoff"):
        km.track(trial, cal, cutoff=-1.0)


# ----------------------------------------------------------------- gaps
def test_gap_raises_naming_marker_and_frames(body):
    markers, centres, cal = body
    trial, _, _ = running_trial(markers, centres)
    xyz = trial.markers["R.Thigh.Bottom.Medial"].copy()
    xyz[50:55] = np.nan
    xyz[120] = 0.0                           # an exporter's (0, 0, 0) is a gap too
    gappy = with_marker(trial, "R.Thigh.Bottom.Medial", xyz)
    with pytest.raises(km.MarkerGapError, match=r"R\.Thigh\.Bottom\.Medial: 2 gap\(s\), 6 frames.*50-54") as e:
        km.track(gappy, cal)
    assert e.value.gaps == {"R.Thigh.Bottom.Medial": [(50, 54), (120, 120)]}
    assert km.find_gaps(gappy) == e.value.gaps
    with pytest.raises(km.MarkerGapError, match=r"longer than max_gap = 0.02 s.*50-54"):
        km.track(gappy, cal, max_gap=0.02)


def test_short_gaps_filled_by_spline(body):
    markers, centres, cal = body
    trial, _, exp_ang = running_trial(markers, centres)
    xyz = trial.markers["R.Thigh.Bottom.Medial"].copy()
    true = xyz[50:55].copy()
    xyz[50:55] = np.nan
    gappy = with_marker(trial, "R.Thigh.Bottom.Medial", xyz)
    filled = km.fill_gaps(gappy, max_gap=5 / FS)
    assert np.max(np.abs(filled.markers["R.Thigh.Bottom.Medial"][50:55] - true)) < 2e-4
    assert np.isnan(gappy.markers["R.Thigh.Bottom.Medial"][50, 0])       # input untouched
    kin = km.track(gappy, cal, cutoff=None, max_gap=0.05)
    assert kin.filled == {"R.Thigh.Bottom.Medial": [(50, 54)]}
    assert np.max(np.abs(np.degrees(kin.joint_angles["knee_R"] - exp_ang["knee_R"]))) < 0.2


def test_gaps_at_the_ends_cannot_be_filled(body):
    markers, centres, cal = body
    trial, _, _ = running_trial(markers, centres, n=60)
    xyz = trial.markers["L.MT1"].copy()
    xyz[-2:] = np.nan
    with pytest.raises(km.MarkerGapError, match=r"start or end.*L\.MT1.*58-59"):
        km.fill_gaps(with_marker(trial, "L.MT1", xyz), max_gap=0.1)
    with pytest.raises(ValueError, match="max_gap"):
        km.fill_gaps(trial, max_gap=-1)


# ----------------------------------------------------------------- synchronisation
def forces_for(trial, n=None, fs=300.0, subject=None, speed=3.5, stance=()):
    n = 2 * trial.t.size if n is None else n
    t = np.arange(n) / fs
    fy = np.zeros(n)
    for a, b in stance:
        inside = (t > a) & (t < b)
        fy[inside] = 1500 * np.sin(np.pi * (t[inside] - a) / (b - a))
    z = np.zeros(n)
    return data.ForceTrial(subject=subject or trial.subject, speed=speed, t=t, fx=z, fy=fy, fz=z, fs=fs, mass=70.0)


def test_synchronised_trials_pass(body):
    markers, centres, _ = body
    trial, _, _ = running_trial(markers, centres)
    assert km.check_synchronised(trial, forces_for(trial)) == pytest.approx(2.0)


@pytest.mark.parametrize("kwargs, msg", [
    (dict(n=599), r"300 frames at 150 Hz \(2.0000 s\) but the forces 599 samples at 300 Hz \(1.9967 s\)"),
    (dict(fs=250.0, n=600), r"600 samples at 250 Hz \(2.4000 s\)"),
    (dict(subject="RBDS902"), "markers are of RBDS901 but the forces of RBDS902"),
    (dict(speed=4.5), "trial runT35 but the forces of runT45"),
])
def test_unsynchronised_trials_raise(body, kwargs, msg):
    markers, centres, _ = body
    trial, _, _ = running_trial(markers, centres)
    with pytest.raises(km.SynchronisationError, match=msg):
        km.check_synchronised(trial, forces_for(trial, **kwargs))


def test_a_time_column_off_its_rate_raises(body):
    markers, centres, _ = body
    trial, _, _ = running_trial(markers, centres)
    late = dataclasses.replace(trial, t=trial.t + 0.1)
    with pytest.raises(km.SynchronisationError, match="markers' time is not 0, 1/150"):
        km.check_synchronised(late, forces_for(trial))


# ----------------------------------------------------------------- stances
def test_stances_on_touchdown_time_base_with_quintic_splines(body):
    markers, centres, _ = body
    cal = km.calibrate(static_trial(markers), hip="gtr", sides=("R",))
    trial, _, exp_ang = running_trial(markers, centres)
    kin = km.track(trial, cal, cutoff=None)
    forces = forces_for(trial, stance=[(0.40, 0.65), (1.10, 1.36)])
    st = km.stance_kinematics(kin, forces, pad=0.05)
    assert [s.index for s in st] == [0, 1] and all(s.side == "R" for s in st)
    w = 2 * np.pi * 1.4
    for s in st:
        frames = np.round((s.t + s.t_on) * FS).astype(int)
        assert np.allclose(s.t, frames / FS - s.t_on, atol=1e-12)
        assert s.t[0] <= -0.05 + 1 / FS and s.t[-1] >= s.contact_time + 0.05 - 1 / FS
        assert np.allclose(s.joint_angles["knee_R"], exp_ang["knee_R"][frames], atol=1e-9)
        # quintic spline: through the samples, derivative of the known thigh motion
        spl = s.splines()
        assert spl["thigh_R"].k == 5
        assert np.allclose(spl["knee_R"](s.t), s.joint_angles["knee_R"], atol=1e-12)
        tt = np.linspace(0, s.contact_time, 40)
        dthigh = np.radians(30) * w * np.cos(w * (tt + s.t_on))
        assert np.max(np.abs(s.evaluate(tt, 1)["thigh_R"] - dthigh)) < 1e-4
        samples = s.drive_samples()
        assert set(samples) == {"hat", "hip_R", "knee_R", "ankle_R"}
        with pytest.raises(ValueError, match="within the stance window"):
            s.evaluate([s.t[-1] + 0.1])


def test_drive_samples_fit_the_planar_spline(body):
    pl = pytest.importorskip("runimpact.planar")
    if not hasattr(pl, "Spline"):
        pytest.skip("runimpact.planar has no Spline")
    markers, centres, _ = body
    cal = km.calibrate(static_trial(markers), hip="gtr", sides=("R",))
    trial, _, _ = running_trial(markers, centres)
    st = km.stance_kinematics(km.track(trial, cal), forces_for(trial, stance=[(0.40, 0.65)]))[0]
    t, knee = st.drive_samples()["knee_R"]
    drive = pl.Spline(t, knee, name="knee_R")
    tt = np.linspace(0, st.contact_time, 25)
    for nu in (0, 1, 2):
        assert np.allclose(drive(tt, nu), st.splines()["knee_R"](tt, nu), rtol=1e-9, atol=1e-9)


def test_stance_kinematics_rejects_bad_input(body):
    markers, centres, cal = body
    trial, _, _ = running_trial(markers, centres)
    kin = km.track(trial, cal)
    with pytest.raises(km.SynchronisationError):
        km.stance_kinematics(kin, forces_for(trial, n=500))
    with pytest.raises(ValueError, match="pad must be at least 3 frames"):
        km.stance_kinematics(kin, forces_for(trial), pad=0.01)
    with pytest.raises(ValueError, match="kin must be a Kinematics"):
        km.stance_kinematics(trial, forces_for(trial))


# ----------------------------------------------------------------- RBDS008
def _rbds_markers():
    try:
        d = data.data_dir()
    except data.DataNotFoundError:
        return False
    need = ["subjects.csv", "RBDS008runT35forces.txt", "RBDS008runT35markers.txt", "RBDS008static.txt"]
    return all((d / n).is_file() for n in need)


needs_rbds = pytest.mark.skipif(
    not _rbds_markers(),
    reason=f"RBDS008 marker files not found: set {data.ENV_VAR} to the RBDS data (figshare doi:{data.DATA_DOI})",
)


@pytest.fixture(scope="module")
def rbds():
    static = data.load_static("RBDS008")
    markers = data.load_markers("RBDS008", 3.5)
    forces = data.load_forces("RBDS008", 3.5)
    cal = km.calibrate(static)
    kin = km.track(markers, cal, max_gap=0.05)
    with pytest.warns(RuntimeWarning, match="leaves the record"):
        st = km.stance_kinematics(kin, forces)
    return dict(static=static, markers=markers, forces=forces, cal=cal, kin=kin, stances=st)


@needs_rbds
def test_rbds008_gaps_are_named(rbds):
    with pytest.raises(km.MarkerGapError, match=r"R\.Thigh\.Bottom\.Medial: 13 gap\(s\), 58 frames, longest 7 "
                                                 r"frames.*91-95 \(0\.607-0\.640 s\)"):
        km.track(rbds["markers"], rbds["cal"])
    assert set(rbds["kin"].filled) == {"R.Thigh.Bottom.Medial"}


@needs_rbds
def test_rbds008_segment_lengths_plausible_and_constant(rbds):
    cal, kin = rbds["cal"], rbds["kin"]
    for s in ("R", "L"):
        for seg in ("thigh", "shank"):
            L0 = cal.lengths[f"{seg}_{s}"]
            assert 0.35 < L0 < 0.50, (seg, s, L0)
            L = kin.lengths[f"{seg}_{s}"]
            assert np.std(L) < 0.006, (seg, s)           # SD 4-5 mm
            lo, hi = np.percentile(L, [1, 99])
            assert L0 - 0.012 < lo and hi < L0 + 0.012, (seg, s, lo, hi)
        # the marker plates are rigid: fit residuals of about a millimetre
        assert np.median(kin.residual[f"thigh_{s}"]) < 0.002
        assert np.median(kin.residual[f"shank_{s}"]) < 0.001
        assert np.median(kin.residual[f"foot_{s}"]) < 0.003
        # a knee centre given by the thigh and by the shank cluster: within about a centimetre
        assert np.median(kin.joint_gap[f"knee_{s}"]) < 0.015
    assert np.median(kin.residual["pelvis"]) < 0.008     # skin markers on the pelvis deform more
    assert 0.15 < cal.lengths["hip_width"] < 0.25


@needs_rbds
def test_rbds008_harrington_hip_near_the_trochanter(rbds):
    gtr = km.calibrate(rbds["static"], hip="gtr")
    for s in ("R", "L"):
        sag = np.linalg.norm((rbds["cal"].centres[f"hip_{s}"] - gtr.centres[f"hip_{s}"])[:2])
        assert sag < 0.035, s


@needs_rbds
def test_rbds008_stances_alternate_and_the_stance_foot_moves_with_the_belt(rbds):
    st = rbds["stances"]
    assert len(st) == 80
    sides = [s.side for s in st]
    assert all(a != b for a, b in zip(sides, sides[1:]))
    for s in st[:10]:
        inn = (s.t > 0.3 * s.contact_time) & (s.t < 0.6 * s.contact_time)
        # laboratory: the stance foot moves backward at the belt speed (+X is forward)
        vx = np.gradient(s.points[f"mtp_{s.side}"][:, 0], s.t)[inn]
        assert np.all(np.abs(vx + s.speed) < 0.25)
        # belt frame: the body moves forward at about the speed
        vp = np.gradient(s.belt_frame()["pelvis"][:, 0], s.t)[(s.t >= 0) & (s.t <= s.contact_time)]
        assert abs(np.mean(vp) - s.speed) < 0.2
        # touchdown from the forces is where the marker heel is lowest (synchronised)
        heel = s.points[f"heel_{s.side}"][:, 1]
        assert np.min(heel[np.abs(s.t) < 0.02]) < 0.03


@needs_rbds
def test_rbds008_knee_angle_in_stance(rbds):
    for s in rbds["stances"]:
        inn = (s.t >= 0) & (s.t <= s.contact_time)
        flexion = -np.degrees(s.joint_angles[f"knee_{s.side}"][inn])
        assert 5 < flexion[0] < 30                       # touchdown
        assert 30 < flexion.max() < 50                   # peak in mid-stance
        assert flexion.min() > -5                        # never hyperextended
        assert 0.10 < np.argmax(flexion) / flexion.size < 0.7


# ------------------------------------------------------------------ COM velocity from the force impulse


def _periodic_step(m=70.0, g=9.81, T=0.35, A=-0.8, B=0.05, C=0.02, n=1051):
    """GRF of a COM velocity known in closed form, periodic with zero mean over the step:
    vz = A cos(w t), vx_lab = B cos(w t) + C sin(w t), so F = m (dv/dt + (0, g))."""
    t = np.linspace(0.0, T, n)
    w = 2 * np.pi / T
    fz = m * (g - A * w * np.sin(w * t))
    fx = m * (-B * w * np.sin(w * t) + C * w * np.cos(w * t))
    return t, fx, fz


def test_impulse_velocity_of_a_known_motion():
    m, T, speed, A, B = 70.0, 0.35, 3.5, -0.8, 0.05
    t, fx, fz = _periodic_step(m=m, T=T, A=A, B=B)
    vx, vz = km.impulse_velocity(t, fx, fz, 0.0, T, m, speed)
    assert vz == pytest.approx(A, abs=1e-4) and vx == pytest.approx(speed + B, abs=1e-4)
    # a body weight that is not the mass's (a force plate offset) changes nothing: the mean is removed
    vx2, vz2 = km.impulse_velocity(t, fx + 30.0, fz + 30.0, 0.0, T, m, speed)
    assert (vx2, vz2) == pytest.approx((vx, vz), abs=1e-9)
    # samples outside the step are not used
    tl = np.concatenate([t - T, t[1:], t[1:] + T])
    fxl = np.concatenate([fx, fx[1:], fx[1:]]) + np.where(tl < 0, 500.0, 0.0)
    fzl = np.concatenate([fz, fz[1:], fz[1:]])
    assert km.impulse_velocity(tl, fxl, fzl, 0.0, T, m, speed) == pytest.approx((vx, vz), abs=1e-9)
    # a second method: the velocity as a periodic spline of the integrated force, mean removed
    from scipy.interpolate import make_interp_spline
    acc = make_interp_spline(t, (fz - fz.mean()) / m, k=3).antiderivative()
    v = acc(t)
    assert vz == pytest.approx(v[0] - np.mean(v[:-1]), abs=1e-3)


def test_impulse_velocity_refuses_bad_input():
    t, fx, fz = _periodic_step()
    with pytest.raises(ValueError, match="mass"):
        km.impulse_velocity(t, fx, fz, 0.0, 0.35, 0.0, 3.5)
    with pytest.raises(ValueError, match="force samples"):
        km.impulse_velocity(t, fx, fz, 0.0, 0.002, 70.0, 3.5)
    with pytest.raises(ValueError, match="t_next"):
        km.impulse_velocity(t, fx, fz, 0.3, 0.1, 70.0, 3.5)
    with pytest.raises(ValueError, match="shapes"):
        km.impulse_velocity(t, fx[:-1], fz, 0.0, 0.35, 70.0, 3.5)
    bad = fz.copy()
    bad[100] = np.nan
    with pytest.raises(ValueError, match="fz is not finite"):
        km.impulse_velocity(t, fx, bad, 0.0, 0.35, 70.0, 3.5)
    with pytest.raises(ValueError, match="speed"):
        km.impulse_velocity(t, fx, fz, 0.0, 0.35, 70.0, float("nan"))
