"""Tests of runimpact.metrics against answers computed independently.

Known answers:
- half sine plus a Gaussian bump: the impact peak is the root of the analytic
  derivative near the bump;
- piecewise-linear curves: loading rates are the slopes;
- half sine f = F sin(pi t / tc): closed-form centre-of-mass motion;
- linear vertical spring--mass stance (closed form) and symmetric planar
  spring--mass ("SLIP") stance (ODE integrated from mid-stance): the
  stiffness is known.  Exact estimators: McMahon k_vert (vertical model),
  McMahon k_leg (SLIP, with the mean forward speed), Cavagna with
  T = 2 t_ce (vertical model), k = m w0^2.  Approximate: Morin's half-sine
  method (within 3 % here), Cavagna with T = 2 t_c (underestimates by
  (t_ce/t_c)^2).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import integrate, optimize

from runimpact import metrics as m
from runimpact.constants import G

# ---------------------------------------------------------------------------
# synthetic curves
# ---------------------------------------------------------------------------

TC = 0.25  # contact time [s]
FA = 1800.0  # active amplitude [N]


def half_sine(n=2501, tc=TC, fmax=FA):
    t = np.linspace(0.0, tc, n)
    f = fmax * np.sin(np.pi * t / tc)
    f[-1] = 0.0
    return t, f


def sine_bump(n=2501, b=600.0, tb=0.03, sigma=0.006):
    t = np.linspace(0.0, TC, n)
    f = FA * np.sin(np.pi * t / TC) + b * np.exp(-((t - tb) ** 2) / (2 * sigma**2))
    return t, f


def sine_bump_dfdt(t, b=600.0, tb=0.03, sigma=0.006):
    return FA * np.pi / TC * np.cos(np.pi * t / TC) - b * (t - tb) / sigma**2 * np.exp(
        -((t - tb) ** 2) / (2 * sigma**2)
    )


def vertical_spring_stance(mass=70.0, k=25000.0, v=0.7, n=4001):
    """Linear vertical spring--mass landing at speed v (down), spring unloaded at touchdown."""
    w = math.sqrt(k / mass)

    def c(t):  # compression [m], closed form
        return G / w**2 * (1 - np.cos(w * t)) + v / w * np.sin(w * t)

    tc = optimize.brentq(c, math.pi / w, 2 * math.pi / w - 1e-9)
    t = np.linspace(0.0, tc, n)
    f = k * c(t)
    f[-1] = 0.0
    return t, f, tc, 2 * v / G, w


def slip_stance(mass=70.0, k=11000.0, L0=0.95, d=0.12, u=3.3, n=2001):
    """Symmetric planar spring--mass stance, integrated forward from mid-stance and mirrored."""

    def rhs(_, s):
        x, y, vx, vy = s
        L = math.hypot(x, y)
        fl = k * (L0 - L)
        return [vx, vy, fl * x / L / mass, fl * y / L / mass - G]

    def lift_off(_, s):
        return math.hypot(s[0], s[1]) - L0

    lift_off.terminal = True
    lift_off.direction = 1
    sol = integrate.solve_ivp(
        rhs, (0.0, 1.0), [0.0, L0 - d, u, 0.0], events=lift_off, rtol=1e-11, atol=1e-12, dense_output=True
    )
    half = sol.t_events[0][0]
    th = np.linspace(0.0, half, n)
    x, y, _, vy = sol.sol(th)
    L = np.hypot(x, y)
    fy = k * (L0 - L) * y / L
    fy[-1] = 0.0
    t = np.concatenate([-th[::-1], th[1:]]) + half
    f = np.concatenate([fy[::-1], fy[1:]])
    tc = 2 * half
    return dict(t=t, f=f, tc=tc, speed=2 * x[-1] / tc, vy=vy[-1], L0=L0, k=k, mass=mass, d=d)


# ---------------------------------------------------------------------------
# peaks
# ---------------------------------------------------------------------------


def test_impact_peak_of_sine_plus_bump_matches_analytic_maximum():
    t, f = sine_bump()
    t_true = optimize.brentq(sine_bump_dfdt, 0.03, 0.036)
    f_true = FA * math.sin(math.pi * t_true / TC) + 600.0 * math.exp(-((t_true - 0.03) ** 2) / (2 * 0.006**2))
    p = m.impact_peak(t, f)
    assert p is not None
    dt = t[1] - t[0]
    assert abs(p.time - t_true) <= dt
    assert p.value == pytest.approx(f_true, rel=1e-4)
    assert f[p.index] == p.value and t[p.index] == p.time
    a = m.active_peak(t, f)
    assert a.time > p.time
    assert a.value == pytest.approx(np.max(f))


def test_pure_half_sine_has_no_impact_peak():
    t, f = half_sine()
    assert m.impact_peak(t, f) is None
    assert m.impact_transient(t, f) is None
    a = m.active_peak(t, f)
    assert a.time == pytest.approx(TC / 2, abs=t[1] - t[0])
    assert a.value == pytest.approx(FA, rel=1e-6)


def test_noisy_half_sine_has_no_impact_peak_but_a_real_bump_does():
    rng = np.random.default_rng(1)
    t, f = half_sine(n=751)
    noisy = f + rng.normal(0, 2.0, f.size)  # 2 N of noise, 0.1 % of the peak
    assert m.impact_peak(t, noisy) is None
    t, f = sine_bump(n=751)
    assert m.impact_peak(t, f + rng.normal(0, 2.0, f.size)) is not None


def test_prominence_threshold_and_max_time_are_honoured():
    t, f = sine_bump(b=600.0)
    p = m.impact_peak(t, f)
    assert p is not None
    # the dip after the bump: prominence is the peak minus the following trough
    i_trough = p.index + int(np.argmin(f[p.index : int(np.argmax(f))]))
    prominence = f[p.index] - f[i_trough]
    frac = prominence / f.max()
    assert m.impact_peak(t, f, min_prominence=0.99 * frac) is not None
    assert m.impact_peak(t, f, min_prominence=1.01 * frac) is None
    assert m.impact_peak(t, f, max_time=0.9 * p.time) is None
    assert m.impact_peak(t, f, max_time=1.1 * p.time) == p


def test_impact_peak_above_active_peak_needs_the_simulated_rule():
    t = np.linspace(0, TC, 2501)
    f = FA * np.sin(np.pi * t / TC) + 3000.0 * np.exp(-((t - 0.02) ** 2) / (2 * 0.005**2))
    assert m.impact_peak(t, f) is None  # default: must lie before the global max
    assert m.impact_peak(t, f, rule="measured") is None
    p = m.impact_peak(t, f, rule="simulated")
    assert p is not None and p.time == pytest.approx(0.02, abs=2e-3)
    assert p.value == pytest.approx(f.max())
    a = m.active_peak(t, f, impact=p)
    assert a.time > 0.08
    i_late = int(np.argmax(np.where(t > 0.08, f, -np.inf)))
    assert a.index == i_late


def test_simulated_rule_is_the_measured_rule_when_that_finds_a_peak():
    t, f = sine_bump()
    assert m.impact_peak(t, f, rule="simulated") == m.impact_peak(t, f)
    # a single maximum (half sine) is no impact peak by either rule
    t, f = half_sine()
    assert m.impact_peak(t, f, rule="simulated") is None
    with pytest.raises(ValueError, match="^rule must be one of"):
        m.impact_peak(t, f, rule="allow_above_active")


def test_impact_metrics_of_a_piecewise_linear_rise():
    # 0 -> 1400 N in 20 ms (70 kN/s), dip, then the active peak: every rate is the slope
    t = np.linspace(0.0, 0.25, 2501)
    f = np.interp(t, [0.0, 0.02, 0.04, 0.12, 0.25], [0.0, 1400.0, 1100.0, 2000.0, 0.0])
    r = m.impact_metrics(t, f, 700.0)
    assert r.kind == "peak" and r.found and r.index == 200
    assert r.time == pytest.approx(0.02) and r.peak == pytest.approx(1400.0)
    assert r.loading_rate_20_80 == pytest.approx(70e3, rel=1e-9)
    assert r.loading_rate_mean == pytest.approx(70e3, rel=1e-9)
    assert r.loading_rate_max == pytest.approx(70e3, rel=1e-9)
    assert r.peak_bw == pytest.approx(2.0) and r.loading_rate_20_80_bw == pytest.approx(100.0)
    # measured from touchdown t[0]: the same curve shifted in time gives the same record
    shifted = m.impact_metrics(t + 1.5, f, 700.0)
    assert shifted.time == pytest.approx(r.time) and shifted.peak == r.peak
    # no impact: said by kind, numbers NaN
    t2, f2 = half_sine()
    none = m.impact_metrics(t2, f2, 700.0)
    assert none.kind is None and not none.found and none.index == -1
    assert all(np.isnan(v) for v in (none.peak, none.time, none.loading_rate_20_80))


def test_impact_transient_min_force_skips_an_early_shoulder():
    # a jump to 150 N in 1 ms (150 kN/s), a plateau (1.1 kN/s: an early "shoulder"),
    # a rise at 22.8 kN/s, then 11.7 kN/s to the active peak; no local maximum before it
    t = np.linspace(0.0, 0.25, 2501)
    f = np.interp(t, [0.0, 0.001, 0.01, 0.06, 0.12, 0.25], [0.0, 150.0, 160.0, 1300.0, 2000.0, 0.0])
    early = m.impact_transient(t, f)
    assert early.kind == "shoulder" and early.time <= 0.0101 and early.value < 170.0  # the plateau
    # from 500 N on, the fall from 22.8 to 11.7 kN/s (51 %) is no shoulder at 25 % ...
    assert m.impact_transient(t, f, min_force=500.0) is None
    # ... and is one at 60 %; its index counts from t[0]
    late = m.impact_transient(t, f, min_force=500.0, max_slope_fraction=0.6)
    assert late.kind == "shoulder" and late.time == pytest.approx(0.06, abs=5e-4)
    assert t[late.index] == late.time and f[late.index] == late.value
    assert m.impact_transient(t, f, min_force=5000.0) is None   # never reached
    with pytest.raises(ValueError, match="^min_force"):
        m.impact_transient(t, f, min_force=-1.0)


def test_impact_transient_finds_a_shoulder_without_a_maximum():
    # small bump: the slope dips but stays positive -> shoulder, no peak
    b, tb, sig = 170.0, 0.03, 0.006
    t = np.linspace(0, TC, 2501)
    f = FA * np.sin(np.pi * t / TC) + b * np.exp(-((t - tb) ** 2) / (2 * sig**2))
    slope = sine_bump_dfdt(t, b, tb, sig)
    assert np.all(slope[t < 0.1] > 0)  # really no local maximum
    assert m.impact_peak(t, f) is None
    tr = m.impact_transient(t, f)
    assert tr is not None and tr.kind == "shoulder"
    # independent: the local minimum of the analytic slope after its maximum
    t_min = optimize.minimize_scalar(lambda x: sine_bump_dfdt(x, b, tb, sig), bounds=(0.03, 0.06), method="bounded").x
    assert tr.time == pytest.approx(t_min, abs=2 * (t[1] - t[0]))
    t, f = sine_bump()
    assert m.impact_transient(t, f).kind == "peak"


# ---------------------------------------------------------------------------
# loading rates
# ---------------------------------------------------------------------------


def piecewise(points, n=2001):
    tp, fp = np.array(points).T
    t = np.linspace(tp[0], tp[-1], n)
    return t, np.interp(t, tp, fp)


def test_loading_rates_of_a_ramp_are_its_slope():
    s = 40000.0  # N/s
    t = np.linspace(0.0, 0.05, 501)
    f = s * t
    assert m.loading_rate_max(t, f, until=0.05) == pytest.approx(s, rel=1e-9)
    assert m.loading_rate_mean(t, f, 0.01, 0.04) == pytest.approx(s, rel=1e-9)
    assert m.loading_rate_mean(t, f, 0.0123, 0.0377) == pytest.approx(s, rel=1e-9)
    peak = m.Peak(float(t[-1]), float(f[-1]), t.size - 1)
    assert m.loading_rate_20_80(t, f, peak=peak) == pytest.approx(s, rel=1e-9)


def test_loading_rates_up_to_the_impact_peak_of_a_piecewise_linear_curve():
    # rise at 60 kN/s to an impact peak of 1500 N at 25 ms, dip, then active peak
    t, f = piecewise([(0, 0), (0.025, 1500), (0.04, 1200), (0.11, 1900), (0.25, 0)], n=2501)
    p = m.impact_peak(t, f)
    assert p is not None and p.time == pytest.approx(0.025, abs=t[1] - t[0])
    assert m.loading_rate_20_80(t, f) == pytest.approx(60000.0, rel=1e-6)
    assert m.loading_rate_max(t, f) == pytest.approx(60000.0, rel=1e-6)
    # the later, steeper-looking windows are not included
    assert m.loading_rate_mean(t, f, 0.04, 0.11) == pytest.approx(700 / 0.07, rel=1e-6)


def test_loading_rate_20_80_without_impact_peak_uses_the_active_peak():
    t, f = half_sine()
    # independent: 20 % and 80 % of FA on the rising sine
    t20 = TC / np.pi * math.asin(0.2)
    t80 = TC / np.pi * math.asin(0.8)
    assert m.loading_rate_20_80(t, f) == pytest.approx(0.6 * FA / (t80 - t20), rel=1e-4)
    assert m.loading_rate_max(t, f) == pytest.approx(FA * np.pi / TC, rel=1e-4)


# ---------------------------------------------------------------------------
# impulse and stance phases
# ---------------------------------------------------------------------------


def test_impulse_of_half_sine():
    t, f = half_sine(n=5001)
    assert m.impulse(t, f) == pytest.approx(2 * FA * TC / np.pi, rel=1e-6)


def test_stance_phases_and_interpolated_crossings():
    t = np.linspace(0.0, 1.0, 1001)
    f = np.zeros_like(t)
    f[100:400] = 500.0
    f[600:700] = 800.0
    f[990:] = 300.0  # touches the end
    phases = m.stance_phases(t, f, threshold=20.0)
    assert phases == [(100, 400), (600, 700), (990, 1001)]
    # linear ramps: crossings interpolated exactly
    t, f = piecewise([(0, 0), (0.1, 0), (0.2, 1000), (0.3, 1000), (0.4, 0), (0.5, 0)], n=5001)
    (on, off), = m.stance_phase_times(t, f, threshold=100.0)
    assert on == pytest.approx(0.11, abs=1e-9)
    assert off == pytest.approx(0.39, abs=1e-9)
    assert m.stance_time(t, f, threshold=100.0) == pytest.approx(0.28, abs=1e-9)
    assert m.stance_time(t, np.zeros_like(t)) == 0.0


def test_stance_time_of_half_sine_with_threshold():
    t, f = half_sine(n=20001)
    thr = 100.0
    expected = TC - 2 * TC / np.pi * math.asin(thr / FA)
    assert m.stance_time(t, f, thr) == pytest.approx(expected, abs=1e-7)


# ---------------------------------------------------------------------------
# kinematic measures
# ---------------------------------------------------------------------------


def test_max_deceleration_and_in_g():
    t = np.linspace(0, 0.1, 1001)
    # downward positive (library convention): free fall, then a 30 g upward push
    a = G - 30 * G * np.exp(-((t - 0.012) ** 2) / (2 * 0.002**2))
    p = m.max_deceleration(t, a)
    assert p.time == pytest.approx(0.012, abs=1e-4)
    assert m.in_g(p.value) == pytest.approx(29.0, rel=1e-6)
    assert p.value > 0 and p.value == pytest.approx(-a.min(), rel=1e-12)
    assert np.allclose(m.in_g(np.array([G, 2 * G])), [1.0, 2.0])


def test_max_displacement():
    x = np.array([0.0, 0.01, 0.025, 0.012, -0.03])
    assert m.max_displacement(x) == pytest.approx(0.03)
    assert m.max_displacement(x, reference=0.025) == pytest.approx(0.055)


def test_vibration_amplitude_of_sine_on_a_trend():
    A = 0.003
    t = np.linspace(0.0, 0.5, 20001)  # 20 periods at 40 Hz
    trend = 0.01 + 0.3 * t - 2 * t**2
    x = trend + A * np.sin(2 * np.pi * 40 * t)
    assert m.vibration_amplitude(t, A * np.sin(2 * np.pi * 40 * t), degree=0) == pytest.approx(A, rel=1e-4)
    assert m.vibration_amplitude(t, x) == pytest.approx(A, rel=0.06)
    # high-pass variant, filter transients excluded
    assert m.vibration_amplitude(t, x, cutoff=10.0, after=0.1, before=0.4) == pytest.approx(A, rel=0.01)
    # a window after the oscillation has died out sees none
    x2 = trend + A * np.sin(2 * np.pi * 40 * t) * (t < 0.2)
    assert m.vibration_amplitude(t, x2, after=0.25) < 1e-6


# ---------------------------------------------------------------------------
# stiffness
# ---------------------------------------------------------------------------


def test_mcmahon_vertical_stiffness_of_a_half_sine_equals_the_closed_form():
    mass = 70.0
    t, f = half_sine(n=5001)
    dy = FA * TC**2 / (mass * np.pi**2) - G * TC**2 / 8
    k_true = FA / dy
    v0 = FA * TC / (mass * np.pi) - G * TC / 2  # downward, landing: v0 > 0
    assert v0 > 0
    assert m.vertical_stiffness_mcmahon(t, f, mass, v0=v0) == pytest.approx(k_true, rel=1e-5)
    # v0 estimated from y(tc) = 0 (exact for the symmetric half sine)
    traj = m.com_displacement(t, f, mass)
    assert traj.v0 == pytest.approx(v0, rel=1e-5)
    assert traj.y.max() == pytest.approx(dy, rel=1e-5)
    assert m.vertical_stiffness_mcmahon(t, f, mass) == pytest.approx(k_true, rel=1e-5)
    # the same force is periodic with the flight time of the impulse balance
    tf = TC * (2 * FA / (np.pi * mass * G) - 1)
    assert v0 == pytest.approx(G * tf / 2, rel=1e-12)
    assert m.com_displacement(t, f, mass, flight_time=tf).v0 == pytest.approx(v0, rel=1e-5)
    mo = m.morin_sine(mass, TC, tf)
    assert mo.f_max == pytest.approx(FA, rel=1e-12)
    assert mo.dy == pytest.approx(dy, rel=1e-12)
    assert mo.k_vert == pytest.approx(k_true, rel=1e-12)


def test_com_displacement_follows_the_library_convention():
    """Downward positive, as the models: the closed-form 1-D hopping stance."""
    from runimpact.studies import one_body_models as st

    mass, k, v0 = 70.0, 20e3, 0.8
    t = np.linspace(0.0, st.hopping_contact_time(mass, k, v0), 4001)
    exact = st.hopping_solution(t, mass, k, v0)
    traj = m.com_displacement(t, exact.f, mass, v0=v0)
    assert traj.v0 == v0
    np.testing.assert_allclose(traj.v, exact.v, rtol=0, atol=1e-6)
    np.testing.assert_allclose(traj.y, exact.y, rtol=0, atol=1e-7)
    assert m.com_displacement(t, exact.f, mass).v0 == pytest.approx(v0, rel=1e-5)
    assert traj.y.max() > 0


@pytest.mark.parametrize("mass,k,v", [(70.0, 25000.0, 0.7), (70.0, 20000.0, 0.5), (60.0, 40000.0, 1.0)])
def test_all_estimators_on_a_vertical_spring_mass_stance(mass, k, v):
    t, f, tc, tf, w = vertical_spring_stance(mass, k, v)
    # exact (to the integration error)
    assert m.vertical_stiffness_mcmahon(t, f, mass, v0=v) == pytest.approx(k, rel=1e-5)
    assert m.vertical_stiffness_mcmahon(t, f, mass) == pytest.approx(k, rel=1e-5)
    assert m.vertical_stiffness_mcmahon(t, f, mass, flight_time=tf) == pytest.approx(k, rel=1e-5)
    t_ce = m.effective_contact_time(t, f, mass)
    assert t_ce == pytest.approx(np.pi / w, rel=1e-6)
    assert m.vertical_stiffness_cavagna(mass, 2 * t_ce) == pytest.approx(k, rel=1e-5)
    assert m.vertical_stiffness_natural_frequency(mass, w) == pytest.approx(k, rel=1e-12)
    # approximate
    k_2tc = m.vertical_stiffness_cavagna(mass, 2 * tc)
    assert k_2tc == pytest.approx(k * (t_ce / tc) ** 2, rel=1e-5)
    assert k_2tc < 0.7 * k
    assert m.morin_sine(mass, tc, tf).k_vert == pytest.approx(k, rel=0.03)


@pytest.mark.parametrize(
    "kw",
    [
        dict(k=11000.0, L0=0.95, d=0.12, u=3.3),
        dict(k=9000.0, L0=0.95, d=0.15, u=3.5),
        dict(mass=60.0, k=15000.0, L0=0.9, d=0.08, u=4.5),
    ],
)
def test_leg_stiffness_on_a_symmetric_slip_stance(kw):
    s = slip_stance(**kw)
    t, f, mass = s["t"], s["f"], s["mass"]
    # check the premise: max vertical force and lowest point at mid-stance
    assert abs(t[np.argmax(f)] - s["tc"] / 2) < 1e-9
    k_est = m.leg_stiffness_mcmahon(t, f, mass, s["speed"], s["L0"])
    assert k_est == pytest.approx(s["k"], rel=1e-5)
    assert m.leg_stiffness_mcmahon(t, f, mass, s["speed"], s["L0"], v0=s["vy"]) == pytest.approx(s["k"], rel=1e-5)
    # the leg compression is the mid-stance compression d
    dy = m.com_displacement(t, f, mass).y.max()
    assert m.leg_compression(dy, s["speed"], s["tc"], s["L0"]) == pytest.approx(s["d"], rel=1e-5)
    mo = m.morin_sine(mass, s["tc"], 2 * s["vy"] / G, speed=s["speed"], leg_length=s["L0"])
    assert mo.k_leg == pytest.approx(s["k"], rel=0.03)


def test_leg_compression_forms_agree():
    dy, v, tc, L0 = 0.06, 3.5, 0.24, 0.94
    morin_form = L0 - math.sqrt(L0**2 - (v * tc / 2) ** 2) + dy
    assert m.leg_compression(dy, v, tc, L0) == pytest.approx(morin_form, rel=1e-12)
    with pytest.raises(ValueError, match="below 1"):
        m.leg_compression(dy, 10.0, 0.3, 0.9)


def test_cavagna_and_natural_frequency_formulas():
    assert m.vertical_stiffness_cavagna(70.0, 0.4) == pytest.approx(70.0 * (2 * np.pi / 0.4) ** 2)
    assert m.vertical_stiffness_natural_frequency(70.0, 20.0) == pytest.approx(28000.0)


def test_summarise_is_none_safe_and_consistent():
    t, f = half_sine()
    d = m.summarise(t, f, 70.0)
    assert d["impact_peak"] is None and d["impact_peak_time"] is None
    assert d["loading_rate_peak"] == "active"
    assert d["k_leg_mcmahon"] is None and d["morin_k_vert"] is None
    assert d["active_peak"] == pytest.approx(FA)
    assert d["v0_method"] == "symmetric"
    assert d["v0"] > 0 and d["dy"] > 0                 # landing: moving down
    t, f = sine_bump()
    d = m.summarise(t, f, 70.0, speed=3.5, leg_length=0.94, flight_time=0.1)
    assert d["impact_peak"] == pytest.approx(m.impact_peak(t, f).value)
    assert d["loading_rate_peak"] == "impact"
    assert d["impact_transient_kind"] == "peak"
    assert d["k_leg_mcmahon"] > 0 and d["morin_k_leg"] > 0
    assert d["v0_method"] == "step"
    assert d["impulse_bw"] == pytest.approx(m.impulse(t, f) / (70.0 * G))
    assert d["loading_rate_20_80_bw"] == pytest.approx(d["loading_rate_20_80"] / (70.0 * G))
    with pytest.raises(ValueError, match="together"):
        m.summarise(t, f, 70.0, speed=3.5)


# ---------------------------------------------------------------------------
# input validation (property tests)
# ---------------------------------------------------------------------------

CURVE_FUNCS = {
    "impact_peak": lambda t, f: m.impact_peak(t, f),
    "active_peak": lambda t, f: m.active_peak(t, f),
    "loading_rate_max": lambda t, f: m.loading_rate_max(t, f),
    "loading_rate_20_80": lambda t, f: m.loading_rate_20_80(t, f),
    "impulse": lambda t, f: m.impulse(t, f),
    "stance_time": lambda t, f: m.stance_time(t, f),
    "stance_phases": lambda t, f: m.stance_phases(t, f),
    "com_displacement": lambda t, f: m.com_displacement(t, f, 70.0),
    "vertical_stiffness_mcmahon": lambda t, f: m.vertical_stiffness_mcmahon(t, f, 70.0),
    "leg_stiffness_mcmahon": lambda t, f: m.leg_stiffness_mcmahon(t, f, 70.0, 3.5, 0.94),
    "impact_transient": lambda t, f: m.impact_transient(t, f),
    "summarise": lambda t, f: m.summarise(t, f, 70.0),
}

sizes = st.integers(min_value=5, max_value=60)
funcs = st.sampled_from(sorted(CURVE_FUNCS))


def _good(n):
    t = np.linspace(0.0, TC, n)
    return t, FA * np.sin(np.pi * t / TC) + 1.0


@settings(max_examples=60, deadline=None)
@given(fname=funcs, n=sizes, data=st.data())
def test_nan_in_force_is_rejected_naming_f(fname, n, data):
    t, f = _good(n)
    i = data.draw(st.integers(0, n - 1))
    f[i] = data.draw(st.sampled_from([np.nan, np.inf, -np.inf]))
    with pytest.raises(ValueError, match=r"^f\b"):
        CURVE_FUNCS[fname](t, f)


@settings(max_examples=60, deadline=None)
@given(fname=funcs, n=sizes, data=st.data())
def test_nan_in_time_is_rejected_naming_t(fname, n, data):
    t, f = _good(n)
    t[data.draw(st.integers(0, n - 1))] = np.nan
    with pytest.raises(ValueError, match=r"^t\b"):
        CURVE_FUNCS[fname](t, f)


@settings(max_examples=60, deadline=None)
@given(fname=funcs, n=sizes, data=st.data())
def test_non_increasing_time_is_rejected(fname, n, data):
    t, f = _good(n)
    i = data.draw(st.integers(1, n - 1))
    t[i] = t[i - 1] - data.draw(st.sampled_from([0.0, 1e-6, 0.01]))  # repeat or go back
    with pytest.raises(ValueError, match=r"^t must be strictly increasing"):
        CURVE_FUNCS[fname](t, f)


@settings(max_examples=60, deadline=None)
@given(fname=funcs, n=sizes, extra=st.integers(-3, 3).filter(lambda k: k != 0))
def test_mismatched_lengths_are_rejected(fname, n, extra):
    t, _ = _good(n)
    _, f = _good(n + extra)
    with pytest.raises(ValueError, match=r"^f must have the same length as t"):
        CURVE_FUNCS[fname](t, f)


@settings(max_examples=30, deadline=None)
@given(fname=funcs, n=sizes)
def test_two_dimensional_force_is_rejected(fname, n):
    t, f = _good(n)
    with pytest.raises(ValueError, match=r"^f must be 1-D"):
        CURVE_FUNCS[fname](t, np.stack([f, f], axis=1))


bad_positive = st.one_of(
    st.floats(max_value=0.0, allow_nan=False), st.just(float("nan")), st.just(float("inf"))
)


@settings(max_examples=60, deadline=None)
@given(mass=bad_positive)
def test_bad_mass_is_rejected_naming_mass(mass):
    t, f = _good(50)
    for call in (
        lambda: m.com_displacement(t, f, mass),
        lambda: m.vertical_stiffness_mcmahon(t, f, mass),
        lambda: m.leg_stiffness_mcmahon(t, f, mass, 3.5, 0.94),
        lambda: m.effective_contact_time(t, f, mass),
        lambda: m.vertical_stiffness_cavagna(mass, 0.4),
        lambda: m.vertical_stiffness_natural_frequency(mass, 20.0),
        lambda: m.morin_sine(mass, 0.25, 0.1),
        lambda: m.summarise(t, f, mass),
    ):
        with pytest.raises(ValueError, match=r"^mass\b"):
            call()


@settings(max_examples=60, deadline=None)
@given(value=bad_positive)
def test_bad_scalars_are_rejected_naming_them(value):
    t, f = _good(50)
    cases = {
        "period": lambda: m.vertical_stiffness_cavagna(70.0, value),
        "omega0": lambda: m.vertical_stiffness_natural_frequency(70.0, value),
        "contact_time": lambda: m.morin_sine(70.0, value, 0.1),
        "leg_length": lambda: m.leg_stiffness_mcmahon(t, f, 70.0, 3.5, value),
        "g": lambda: m.com_displacement(t, f, 70.0, g=value),
    }
    for name, call in cases.items():
        with pytest.raises(ValueError, match=rf"^{name}\b"):
            call()


@settings(max_examples=40, deadline=None)
@given(value=st.one_of(st.floats(max_value=-1e-12, allow_nan=False), st.just(float("nan"))))
def test_negative_flight_time_and_speed_are_rejected(value):
    t, f = _good(50)
    with pytest.raises(ValueError, match=r"^flight_time\b"):
        m.morin_sine(70.0, 0.25, value)
    with pytest.raises(ValueError, match=r"^speed\b"):
        m.leg_stiffness_mcmahon(t, f, 70.0, value, 0.94)


def test_other_argument_errors():
    t, f = _good(50)
    with pytest.raises(ValueError, match=r"^t1 must be later"):
        m.loading_rate_mean(t, f, 0.1, 0.05)
    with pytest.raises(ValueError, match=r"^t0, t1 must lie within t"):
        m.loading_rate_mean(t, f, -0.1, 0.05)
    with pytest.raises(ValueError, match=r"^until\b"):
        m.loading_rate_max(t, f, until=-1.0)
    with pytest.raises(ValueError, match=r"^t must have at least 2"):
        m.impulse([0.0], [1.0])
    with pytest.raises(ValueError, match=r"^a\b"):
        m.max_deceleration(t, np.full(t.size, np.nan))
    with pytest.raises(ValueError, match=r"^x\b"):
        m.max_displacement([0.0, np.nan])
    with pytest.raises(ValueError, match=r"^t must be uniformly sampled"):
        m.vibration_amplitude(np.r_[0.0, 0.1, 0.3, 0.4], np.zeros(4), cutoff=1.0)
