"""Bad inputs to runimpact.metrics: a clear error naming the problem, never a silent NaN.

Three kinds of bad force curve are checked for every function that measures
peaks, loading rates or stiffness of a GRF: a curve of no positive force, a
sign-flipped curve (the force negative, as a GRF read in the wrong
convention), and a curve inconsistent with the body mass given.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from runimpact import metrics as m
from runimpact.constants import G

TC = 0.25          # contact time [s]
MASS = 70.0        # body mass [kg]

#: Every function that measures a GRF curve, called with plain valid options.
GRF_FUNCS = {
    "impact_peak": lambda t, f: m.impact_peak(t, f),
    "impact_peak simulated": lambda t, f: m.impact_peak(t, f, rule="simulated"),
    "active_peak": lambda t, f: m.active_peak(t, f),
    "impact_transient": lambda t, f: m.impact_transient(t, f),
    "impact_metrics": lambda t, f: m.impact_metrics(t, f, MASS * G),
    "loading_rate_max": lambda t, f: m.loading_rate_max(t, f),
    "loading_rate_mean": lambda t, f: m.loading_rate_mean(t, f, 0.01, 0.05),
    "loading_rate_20_80": lambda t, f: m.loading_rate_20_80(t, f),
    "effective_contact_time": lambda t, f: m.effective_contact_time(t, f, MASS),
    "com_displacement": lambda t, f: m.com_displacement(t, f, MASS),
    "vertical_stiffness_mcmahon": lambda t, f: m.vertical_stiffness_mcmahon(t, f, MASS),
    "leg_stiffness_mcmahon": lambda t, f: m.leg_stiffness_mcmahon(t, f, MASS, 3.5, 0.94),
    "stance_metrics": lambda t, f: m.stance_metrics(t, f, MASS),
    "summarise": lambda t, f: m.summarise(t, f, MASS),
}
names = st.sampled_from(sorted(GRF_FUNCS))


def stance(n=1001, active=1700.0, bump=300.0, t_bump=0.03):
    """A rearfoot-strike stance: half sine (active peak) plus an impact bump [s, N]."""
    t = np.linspace(0.0, TC, n)
    f = active * np.sin(np.pi * t / TC) + bump * np.exp(-((t - t_bump) / 0.008) ** 2)
    f[0] = 0.0
    return t, f


curves = st.builds(
    stance,
    n=st.integers(200, 1500),
    active=st.floats(1200.0, 3000.0),   # 1.7-4.4 BW of a 70 kg runner
    bump=st.floats(0.0, 600.0),
    t_bump=st.floats(0.015, 0.05),
)


# ---------------------------------------------------------------------------
# the curves are fine as they are: every function answers (and no NaN)
# ---------------------------------------------------------------------------


@settings(max_examples=25, deadline=None)
@given(curve=curves)
def test_valid_stances_give_finite_metrics(curve):
    t, f = curve
    for name, call in GRF_FUNCS.items():
        call(t, f)                                   # raises nothing
    s = m.stance_metrics(t, f, MASS)
    for field, value in s.as_dict().items():
        if isinstance(value, float):
            assert math.isfinite(value), field      # None where not applicable, never NaN


# ---------------------------------------------------------------------------
# sign flipped
# ---------------------------------------------------------------------------


@settings(max_examples=60, deadline=None)
@given(name=names, curve=curves)
def test_sign_flipped_force_is_rejected(name, curve):
    t, f = curve
    with pytest.raises(ValueError, match=r"^f is mostly negative .*sign flipped"):
        GRF_FUNCS[name](t, -f)


def test_sign_flipped_force_no_longer_gives_a_positive_loading_rate():
    t, f = stance()
    assert m.loading_rate_20_80(t, f) > 0
    # a measured negative curve with a little noise: its "peak" is a sample near zero
    flipped = -f + np.where(np.arange(t.size) % 7 == 0, 2.0, 0.0)
    with pytest.raises(ValueError, match="^f is mostly negative"):
        m.loading_rate_20_80(t, flipped)


def test_small_negative_samples_of_a_filtered_curve_are_fine():
    # low-pass filtered force plates ring slightly below zero at the ends
    t, f = stance()
    f = f.copy()
    f[:5] = -8.0
    f[-5:] = -8.0
    assert m.impact_peak(t, f) is not None
    assert m.loading_rate_20_80(t, f) > 0


# ---------------------------------------------------------------------------
# no positive force
# ---------------------------------------------------------------------------


@settings(max_examples=60, deadline=None)
@given(name=names, n=st.integers(5, 500), level=st.sampled_from([0.0, -0.0]))
def test_all_zero_force_is_rejected(name, n, level):
    t = np.linspace(0.0, TC, n)
    with pytest.raises(ValueError, match=r"^f has no positive force"):
        GRF_FUNCS[name](t, np.full(n, level))


def test_all_zero_force_message_for_the_loading_rate():
    t = np.linspace(0.0, TC, 101)
    with pytest.raises(ValueError) as err:
        m.loading_rate_20_80(t, np.zeros_like(t))
    assert "no positive force" in str(err.value)
    assert "peak index" not in str(err.value)


def test_a_curve_that_only_falls_has_no_rise_to_a_peak():
    t = np.linspace(0.0, TC, 101)
    f = 1500.0 * (1.0 - t / TC)
    with pytest.raises(ValueError, match=r"^peak lies at touchdown"):
        m.loading_rate_20_80(t, f)
    with pytest.raises(ValueError, match=r"^peak \(.*\) must be higher than the force at touchdown"):
        m.loading_rate_20_80(t, f + 0.0, peak=m.Peak(float(t[50]), float(f[50]), 50))


# ---------------------------------------------------------------------------
# mass inconsistent with the force: an error, as in the single functions
# ---------------------------------------------------------------------------


@settings(max_examples=40, deadline=None)
@given(curve=curves, factor=st.floats(1.01, 50.0))
def test_stance_metrics_with_too_large_a_mass_raises_naming_mass(curve, factor):
    t, f = curve
    mass = factor * float(np.max(f)) / G          # body weight above every force sample
    with pytest.raises(ValueError, match=r"^mass = .* never exceeds the body weight"):
        m.stance_metrics(t, f, mass)
    with pytest.raises(ValueError, match=r"^mass = "):
        m.summarise(t, f, mass)
    # the single estimator refuses too (it has no effective contact time)
    assert m.effective_contact_time(t, f, mass) == 0.0
    with pytest.raises(ValueError, match=r"^period\b"):
        m.vertical_stiffness_cavagna(mass, 2.0 * m.effective_contact_time(t, f, mass))


def test_the_reported_case_mass_700():
    t, f = stance()
    with pytest.raises(ValueError, match=r"^mass = 700 kg"):
        m.stance_metrics(t, f, mass=700)


@pytest.mark.parametrize("v0", [-3.0, -10.0])
def test_no_downward_displacement_raises_in_both(v0):
    # the centre of mass thrown upward at touchdown never moves down: no McMahon stiffness
    t, f = stance()
    with pytest.raises(ValueError, match=r"^f gives no downward centre-of-mass displacement"):
        m.vertical_stiffness_mcmahon(t, f, MASS, v0=v0)
    with pytest.raises(ValueError, match=r"^f gives no downward centre-of-mass displacement"):
        m.stance_metrics(t, f, MASS, v0=v0)


# ---------------------------------------------------------------------------
# options of the impact rules
# ---------------------------------------------------------------------------


@settings(max_examples=40, deadline=None)
@given(bw=st.one_of(st.floats(max_value=0.0, allow_nan=False), st.just(math.nan),
                    st.just(math.inf)))
def test_impact_metrics_rejects_bad_body_weight(bw):
    t, f = stance()
    with pytest.raises(ValueError, match=r"^body_weight\b"):
        m.impact_metrics(t, f, bw)


@pytest.mark.parametrize("call", [
    lambda t, f: m.impact_peak(t, f, rule="strict"),
    lambda t, f: m.impact_transient(t, f, rule="above-active"),
    lambda t, f: m.impact_metrics(t, f, 700.0, rule=None),
    lambda t, f: m.active_peak(t, f, rule="any"),
])
def test_unknown_rule_is_rejected_naming_rule(call):
    t, f = stance()
    with pytest.raises(ValueError, match=r"^rule must be one of \('measured', 'simulated'\)"):
        call(t, f)


@settings(max_examples=30, deadline=None)
@given(value=st.one_of(st.floats(max_value=-1e-9, allow_nan=False), st.just(math.nan)))
def test_negative_min_force_is_rejected(value):
    t, f = stance()
    with pytest.raises(ValueError, match=r"^min_force\b"):
        m.impact_transient(t, f, min_force=value)
    with pytest.raises(ValueError, match=r"^min_force\b"):
        m.impact_metrics(t, f, 700.0, min_force=value)


# ---------------------------------------------------------------------------
# Review findings: multi-stance curves, time in ms, truncated stance, overflow
# ---------------------------------------------------------------------------

_TT = np.linspace(0.0, 1.0, 1001)
_TWO_STANCES = np.clip(2000.0 * np.sin(2 * np.pi * _TT / 0.5), 0.0, None)
_T1 = np.linspace(0.0, TC, 251)
_F1 = 2000.0 * np.sin(np.pi * _T1 / TC)


@pytest.mark.parametrize("fn", [
    lambda t, f: m.effective_contact_time(t, f, MASS),
    lambda t, f: m.stance_metrics(t, f, MASS),
    lambda t, f: m.vertical_stiffness_mcmahon(t, f, MASS),
    lambda t, f: m.leg_stiffness_mcmahon(t, f, MASS, 3.5, 0.94),
])
def test_review_two_stances_are_not_merged(fn):
    with pytest.raises(ValueError, match="more than one stance"):
        fn(_TT, _TWO_STANCES)


@pytest.mark.parametrize("fn", [
    lambda t, f: m.impact_peak(t, f),
    lambda t, f: m.stance_metrics(t, f, MASS),
    lambda t, f: m.loading_rate_20_80(t, f),
])
def test_review_time_in_milliseconds_is_rejected(fn):
    with pytest.raises(ValueError, match=r"t must be in seconds \(is it in milliseconds\?\)"):
        fn(_T1 * 1000.0, _F1)


def test_review_morin_contact_time_in_milliseconds_is_rejected():
    with pytest.raises(ValueError, match="contact_time.*milliseconds"):
        m.morin_sine(MASS, 250.0, 100.0)
    with pytest.raises(ValueError, match="contact_time.*milliseconds"):
        m.leg_compression(0.05, 3.5, 250.0, 0.94)
    assert m.morin_sine(MASS, 0.25, 0.1).k_vert > 0


def test_review_truncated_stance_warns():
    t = _T1[:201]
    with pytest.warns(RuntimeWarning, match="stance is truncated"):
        m.stance_metrics(t, _F1[:201], MASS)
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        m.stance_metrics(_T1, _F1, MASS)        # a complete stance: no warning


def test_review_overflow_raises():
    with pytest.raises(ValueError, match="^f: the loading rate overflows"):
        m.loading_rate_max(_T1, 1e308 * np.sin(np.pi * _T1 / TC))
    with pytest.raises(ValueError, match="^f: the impulse overflows"):
        m.impulse(_T1, 1e308 * np.ones(251))


def test_review_peak_and_acceleration_types():
    with pytest.raises(ValueError, match="peak must be a Peak"):
        m.loading_rate_20_80(_T1, _F1, peak=1500.0)
    with pytest.raises(ValueError, match="^a must be a number"):
        m.in_g("x")
