"""Tests of runimpact.data.

The RBDS files are read from the shared data directory (``$RUNIMPACT_DATA``
or ``../shared/data/rbds``); they are never copied into the repository.
Tests that need them are skipped, with the reason, when they are absent.
The filter, stance cutting and error messages are also tested on synthetic
data, without the files.
"""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from runimpact import data, metrics
from runimpact.constants import G


def _rbds_dir() -> Path | None:
    try:
        d = data.data_dir()
    except data.DataNotFoundError:
        return None
    needed = ["subjects.csv", "RBDS002runT25forces.txt", "RBDS008runT35forces.txt"]
    return d if all((d / n).is_file() for n in needed) else None


RBDS = _rbds_dir()
needs_rbds = pytest.mark.skipif(
    RBDS is None,
    reason=(
        f"RBDS files not found: set {data.ENV_VAR} to the directory of the RBDS data set "
        f"(figshare doi:{data.DATA_DOI}) or place it at ../shared/data/rbds"
    ),
)


@pytest.fixture(scope="module")
def trial008():
    return data.load_forces("RBDS008", 3.5)


@pytest.fixture(scope="module")
def trial002():
    return data.load_forces(2, 2.5)


@pytest.fixture(scope="module")
def steps008(trial008):
    return data.stances(trial008)


@pytest.fixture(scope="module")
def steps002(trial002):
    return data.stances(trial002)


# ---------------------------------------------------------------------------
# locating files and error messages (no data needed)
# ---------------------------------------------------------------------------


def test_missing_directory_error_names_it_and_the_doi(tmp_path):
    missing = tmp_path / "nowhere"
    with pytest.raises(data.DataNotFoundError) as exc:
        data.data_dir(missing)
    msg = str(exc.value)
    assert str(missing) in msg
    assert data.DATA_DOI in msg
    assert isinstance(exc.value, FileNotFoundError)


def test_missing_file_error_names_file_place_and_doi(tmp_path):
    with pytest.raises(FileNotFoundError) as exc:
        data.load_forces("RBDS008", 3.5, path=tmp_path)
    msg = str(exc.value)
    assert "RBDS008runT35forces.txt" in msg
    assert str(tmp_path) in msg
    assert data.DATA_DOI in msg


def test_environment_variable_is_used_and_checked(tmp_path, monkeypatch):
    monkeypatch.setenv(data.ENV_VAR, str(tmp_path))
    assert data.data_dir() == tmp_path.resolve()
    monkeypatch.setenv(data.ENV_VAR, str(tmp_path / "gone"))
    with pytest.raises(data.DataNotFoundError, match=data.ENV_VAR):
        data.data_dir()


def test_no_default_directory_error_mentions_the_doi(tmp_path, monkeypatch):
    monkeypatch.delenv(data.ENV_VAR, raising=False)
    monkeypatch.setattr(data, "_candidates", lambda: [tmp_path / "a", tmp_path / "b"])
    with pytest.raises(data.DataNotFoundError) as exc:
        data.data_dir()
    assert data.DATA_DOI in str(exc.value)
    assert str(tmp_path / "a") in str(exc.value)


def test_subject_and_speed_arguments_are_checked(tmp_path):
    with pytest.raises(ValueError, match="speed"):
        data.load_forces(8, 3.0, path=tmp_path)
    with pytest.raises(ValueError, match="subject"):
        data.load_forces("ABC", 3.5, path=tmp_path)
    assert data.subject_id(8) == data.subject_id("008") == data.subject_id("rbds008") == "RBDS008"
    assert data.speed_code(3.5) == data.speed_code("2.5") + 1.0 == 3.5
    with pytest.raises(ValueError, match="speed must be 2.5, 3.5 or 4.5"):
        data.speed_code(3.0)
    with pytest.raises(data.DataNotFoundError, match="RBDS002runT25forces.txt"):
        data.forces_file(2, 2.5, path=tmp_path)


# ---------------------------------------------------------------------------
# filter and stance cutting on synthetic data (no data needed)
# ---------------------------------------------------------------------------


def test_lowpass_passes_slow_and_removes_fast_components_without_lag():
    fs = 300.0
    t = np.arange(3000) / fs
    slow = np.sin(2 * np.pi * 3 * t)
    fast = np.sin(2 * np.pi * 120 * t)
    y = data.lowpass(slow + fast, fs, 50.0)
    core = slice(300, -300)
    assert np.max(np.abs(y[core] - slow[core])) < 2e-3
    # zero lag: cross-correlation peak at zero shift
    lags = np.arange(-5, 6)
    xc = [np.dot(y[core], np.roll(slow, k)[core]) for k in lags]
    assert lags[int(np.argmax(xc))] == 0
    with pytest.raises(ValueError, match="cutoff"):
        data.lowpass(slow, fs, 150.0)
    with pytest.raises(ValueError, match="x"):
        data.lowpass(np.r_[slow, np.nan], fs, 50.0)


def synthetic_trial(tc=0.25, tf=0.12, fmax=1800.0, n_steps=10, fs=300.0, offset=0.05):
    """Half-sine steps; the record starts and ends inside a step."""
    period = tc + tf
    t = np.arange(int((n_steps * period + 2 * offset) * fs)) / fs
    phase = np.mod(t + 0.5 * tc, period)  # starts mid-stance
    fy = np.where(phase < tc, fmax * np.sin(np.pi * phase / tc), 0.0)
    z = np.zeros_like(t)
    return data.ForceTrial("SYN", 3.5, t, z, fy, z, fs, 70.0)


def test_stances_of_a_synthetic_trial():
    tc, tf, fmax, thr = 0.25, 0.12, 1800.0, 50.0
    tr = synthetic_trial(tc, tf, fmax)
    steps = data.stances(tr, threshold=thr, cutoff=None)
    # contacts cut by the start or end of the record are dropped
    phases = metrics.stance_phases(tr.t, tr.fy, thr)
    assert phases[0][0] == 0  # the record starts inside a contact
    n_complete = sum(a > 0 and b < tr.t.size for a, b in phases)
    assert len(steps) == n_complete >= 8
    assert steps[0].i_start == phases[1][0]
    tc_thr = tc - 2 * tc / np.pi * math.asin(thr / fmax)
    for s in steps:
        assert s.t[0] == 0.0
        assert s.t[-1] == pytest.approx(s.contact_time)
        assert s.contact_time == pytest.approx(tc_thr, abs=2e-3)  # linear interpolation at 300 Hz
        assert s.f[0] == s.f[-1] == thr
        assert np.all(np.diff(s.t) > 0)
    for s in steps[:-1]:
        assert s.flight_time == pytest.approx(tf + tc - tc_thr, abs=2e-3)
    assert steps[-1].flight_time is None
    assert np.allclose(np.diff([s.t_on for s in steps]), tc + tf, atol=1e-6)
    # min_duration drops everything when too long
    assert data.stances(tr, threshold=thr, cutoff=None, min_duration=0.3) == []


def test_mean_stance_of_identical_steps_has_zero_sd():
    tr = synthetic_trial()
    steps = data.stances(tr, cutoff=None)
    mc = data.mean_stance(steps)
    assert mc.x.shape == (101,) and mc.x[0] == 0 and mc.x[-1] == 100
    assert np.max(mc.sd) < 1.0
    assert np.max(mc.mean) == pytest.approx(1800.0, rel=2e-3)
    ab = data.mean_stance(steps, time_base="absolute")
    assert ab.x[0] == 0 and np.all(np.diff(ab.x) > 0)
    assert np.all(ab.count[: len(ab.x) // 2] == len(steps))
    with pytest.raises(ValueError):
        data.mean_stance([])
    with pytest.raises(ValueError):
        data.mean_stance(steps, time_base="weird")


# ---------------------------------------------------------------------------
# the RBDS files
# ---------------------------------------------------------------------------


@needs_rbds
def test_subjects_metadata():
    subs = data.subjects()
    s8 = subs["RBDS008"]
    assert s8.mass == 69.0 and s8.height == pytest.approx(1.80)
    assert s8.footstrike[3.5] == "Rearfoot"
    assert data.subject_info(2).footstrike[2.5] == "Midfoot"
    assert data.subject_info("002").mass == 80.0


@needs_rbds
def test_a_trial_is_read_from_the_directory_given(tmp_path, trial002):
    # a copy of RBDS002 whose subjects.csv gives another mass: each folder's own trial and mass
    src = data.data_dir()
    shutil.copyfile(src / "RBDS002runT25forces.txt", tmp_path / "RBDS002runT25forces.txt")
    rows = (src / "subjects.csv").read_text(encoding="utf-8").splitlines()
    rows = [r.replace(",80.0,", ",90.0,") if r.startswith("RBDS002") else r for r in rows]
    (tmp_path / "subjects.csv").write_text("\n".join(rows) + "\n", encoding="utf-8")
    copy = data.load_forces(2, 2.5, path=tmp_path)
    assert copy.source == data.forces_file(2, 2.5, path=tmp_path) == (tmp_path / "RBDS002runT25forces.txt").resolve()
    assert trial002.source == (src / "RBDS002runT25forces.txt").resolve()
    assert copy.mass == 90.0 and trial002.mass == 80.0
    np.testing.assert_array_equal(copy.fy, trial002.fy)


@needs_rbds
def test_force_trial_shape_and_time_base(trial008):
    tr = trial008
    assert tr.fs == 300.0 and tr.t.size == 9000
    assert tr.t[0] == 0.0 and tr.t[-1] == pytest.approx(8999 / 300)
    assert tr.mass == 69.0 and tr.speed == 3.5
    assert tr.body_weight == pytest.approx(69.0 * G)
    # the vertical force is Fy: it reaches 2-3 body weights; Fx and Fz do not
    assert 2.0 < tr.fy.max() / tr.body_weight < 3.5
    assert np.abs(tr.fx).max() < 0.8 * tr.body_weight
    assert np.abs(tr.fz).max() < 0.8 * tr.body_weight


@needs_rbds
@pytest.mark.parametrize("subject,speed", [("RBDS008", 3.5), ("RBDS002", 2.5)])
def test_mean_vertical_force_over_whole_steps_is_body_weight(subject, speed):
    tr = data.load_forces(subject, speed)
    steps = data.stances(tr)
    a, b = steps[0].i_start, steps[-1].i_start  # whole step cycles
    ratio = tr.fy[a:b].mean() / tr.body_weight
    # RBDS008: 0.990, RBDS002: 0.963 (mass in the metadata vs the treadmill)
    assert ratio == pytest.approx(1.0, abs=0.05)


@needs_rbds
def test_rbds008_steps_contact_and_cadence(trial008, steps008):
    steps = steps008
    duration = steps[-1].t_on - steps[0].t_on
    cadence = (len(steps) - 1) / duration
    assert 70 <= len(steps) <= 95
    assert 2.6 <= cadence <= 3.0  # steps per second
    tcs = np.array([s.contact_time for s in steps])
    assert 0.2 <= np.median(tcs) <= 0.3
    assert np.all((tcs > 0.2) & (tcs < 0.3))
    tfs = np.array([s.flight_time for s in steps[:-1]])
    assert np.all(tfs > 0.05)
    # each step's impulse is body weight times the step period (within 5 %)
    periods = np.diff([s.t_on for s in steps])
    imp = np.array([metrics.impulse(s.t, s.f) for s in steps[:-1]])
    assert np.median(imp / (trial008.body_weight * periods)) == pytest.approx(1.0, abs=0.05)


@needs_rbds
def test_rbds002_steps_contact_and_cadence(steps002):
    steps = steps002
    cadence = (len(steps) - 1) / (steps[-1].t_on - steps[0].t_on)
    assert 2.3 <= cadence <= 2.8  # slower running, longer steps
    tcs = np.array([s.contact_time for s in steps])
    assert 0.28 <= np.median(tcs) <= 0.34


@needs_rbds
def test_rbds008_impact_transient_of_a_rearfoot_striker(trial008, steps008):
    bw = trial008.body_weight
    tr = [metrics.impact_transient(s.t, s.f) for s in steps008]
    found = [x for x in tr if x is not None]
    assert len(found) >= 0.9 * len(steps008)
    assert 1.5 <= np.median([x.value for x in found]) / bw <= 2.2
    assert 0.02 <= np.median([x.time for x in found]) <= 0.05
    # strict impact peaks (local maxima), where present, are in the same range
    peaks = [metrics.impact_peak(s.t, s.f) for s in steps008]
    peaks = [p for p in peaks if p is not None]
    assert peaks, "no step has a strict impact peak at the 50 Hz default"
    assert all(1.4 <= p.value / bw <= 2.3 and 0.015 <= p.time <= 0.06 for p in peaks)


@needs_rbds
def test_low_cutoff_removes_impact_peaks(trial008):
    counts = {}
    for fc in (10.0, 50.0, 100.0):
        steps = data.stances(trial008, cutoff=fc)
        counts[fc] = sum(metrics.impact_peak(s.t, s.f) is not None for s in steps)
    assert counts[10.0] == 0
    assert counts[100.0] >= counts[50.0] > counts[10.0]


@needs_rbds
def test_rbds002_midfoot_has_weaker_impact_than_rbds008(trial002, steps002, trial008, steps008):
    def transient_bw(trial, steps):
        vals = [metrics.impact_transient(s.t, s.f) for s in steps]
        return np.median([v.value for v in vals if v is not None]) / trial.body_weight

    n_peaks = sum(metrics.impact_peak(s.t, s.f) is not None for s in steps002)
    assert n_peaks < 0.5 * len(steps002)
    assert transient_bw(trial002, steps002) < transient_bw(trial008, steps008) - 0.2


@needs_rbds
def test_mean_stance_of_rbds008(trial008, steps008):
    mc = data.mean_stance(steps008)
    bw = trial008.body_weight
    assert mc.mean[0] == pytest.approx(50.0, abs=1.0)  # the threshold
    assert 2.3 <= mc.mean.max() / bw <= 2.9
    assert 35 <= mc.x[np.argmax(mc.mean)] <= 50  # active peak near mid-stance
    assert np.all(mc.sd >= 0) and np.max(mc.sd) < 0.3 * bw
    ab = data.mean_stance(steps008, time_base="absolute")
    assert ab.count[0] == len(steps008) and ab.count[-1] >= 1
    assert ab.count[-1] < len(steps008)


@needs_rbds
def test_stiffness_of_rbds008_is_in_the_running_range(trial008, steps008):
    L0 = data.leg_length(8)
    s = steps008[10]
    kv = metrics.vertical_stiffness_mcmahon(s.t, s.f, trial008.mass)
    kl = metrics.leg_stiffness_mcmahon(s.t, s.f, trial008.mass, 3.5, L0)
    # human running: k_vert 15-50 kN/m, k_leg 5-20 kN/m (McMahon & Cheng 1990; Morin et al. 2005)
    assert 15e3 < kv < 50e3
    assert 5e3 < kl < 20e3
    mo = metrics.morin_sine(trial008.mass, s.contact_time, s.flight_time, speed=3.5, leg_length=L0)
    assert mo.k_vert == pytest.approx(kv, rel=0.25)


@needs_rbds
def test_markers_of_rbds008():
    if not (RBDS / "RBDS008runT35markers.txt").is_file():
        pytest.skip("RBDS008runT35markers.txt not in the data directory")
    mk = data.load_markers(8, 3.5)
    assert mk.fs == 150.0 and mk.t.size == 4500
    assert mk.t[-1] == pytest.approx(4499 / 150)
    pelvis = mk.markers["R.ASIS"]
    assert pelvis.shape == (4500, 3)
    assert 0.8 < np.nanmean(pelvis[:, 1]) < 1.2  # metres, Y vertical
    assert np.isnan(mk.markers["R.Thigh.Bottom.Medial"]).any()  # gaps kept as NaN
    assert not np.isnan(pelvis).any()


@needs_rbds
def test_leg_length_of_rbds008():
    if not (RBDS / "RBDS008static.txt").is_file():
        pytest.skip("RBDS008static.txt not in the data directory")
    L0 = data.leg_length(8)
    height = data.subject_info(8).height
    assert 0.85 < L0 < 1.0
    assert L0 == pytest.approx(0.53 * height, rel=0.05)  # Morin et al. 2005 proportion
    assert data.leg_length(8, side="R") != data.leg_length(8, side="L")
    st = data.load_static(8)
    assert "R.GTR" in st.markers and st.t.size == 150
    with pytest.raises(ValueError, match="side"):
        data.leg_length(8, side="X")


@needs_rbds
def test_missing_speed_file_error_mentions_the_doi():
    if (RBDS / "RBDS008runT45forces.txt").exists():
        pytest.skip("the full data set is present: no missing file to test")
    with pytest.raises(data.DataNotFoundError) as exc:
        data.load_forces(8, 4.5)
    assert "RBDS008runT45forces.txt" in str(exc.value)
    assert data.DATA_DOI in str(exc.value)
