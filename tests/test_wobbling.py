"""Miller & Hamill's wobbling-mass identification (runimpact.wobbling).

Independent checks: the free vibration (poles of m s^2 + c s + k) returns
the inputs; the paper's iteration converges to the closed-form root of the
printed system; the masses are de Leva's fractions recomputed by hand.
"""

import math

import pytest

from runimpact import wobbling as wb
from runimpact.anthropometry import DE_LEVA

CASES = [(seg, d) for seg in ("thigh", "calf") for d in ("long", "perp")]


@pytest.mark.parametrize("seg, d", CASES)
def test_closed_form_returns_the_inputs_as_free_vibration(seg, d):
    f_dn, sigma = wb.MH09_VIBRATION[seg][d]
    r = wb.identify(3.0, f_dn, sigma)
    f, s = wb.free_vibration(r.mass, r.k, r.c)
    assert f == pytest.approx(f_dn, rel=1e-10) and s == pytest.approx(sigma, rel=1e-10)
    # k = m (omega_d^2 + sigma^2), c = 2 m sigma
    assert r.k == pytest.approx(3.0 * ((2 * math.pi * f_dn) ** 2 + sigma ** 2), rel=1e-12)
    assert r.c == pytest.approx(2 * 3.0 * sigma, rel=1e-12)


@pytest.mark.parametrize("seg, d", CASES)
def test_paper_iteration_converges_to_the_printed_systems_root(seg, d):
    f_dn, sigma = wb.MH09_VIBRATION[seg][d]
    z, n = wb.damping_ratio_iteration(f_dn, sigma)
    assert z == pytest.approx(wb.damping_ratio_printed(f_dn, sigma), abs=1e-11)
    assert 1 < n < 50
    # the printed system is self-consistent: A2 with f_N from A3
    fn = wb.natural_frequency(f_dn, z)
    assert z == pytest.approx(sigma / math.hypot(sigma, 2 * math.pi * fn), rel=1e-10)
    # it lies below the theory's damping ratio; its k, c ring at f_DN but decay 1-5 % slower
    zc = wb.damping_ratio(f_dn, sigma)
    assert 0.95 * zc < z < zc
    r = wb.identify(2.0, f_dn, sigma, method="paper-iteration")
    f, s = wb.free_vibration(r.mass, r.k, r.c)
    assert f == pytest.approx(f_dn, rel=1e-10)
    assert 0.94 * sigma < s < 0.99 * sigma


def test_published_damping_ratios_of_both_readings():
    thigh_long = wb.MH09_VIBRATION["thigh"]["long"]
    assert wb.damping_ratio(*thigh_long) == pytest.approx(0.3204, abs=1e-4)
    assert wb.damping_ratio_printed(*thigh_long) == pytest.approx(0.3064, abs=1e-4)
    hz = wb.identify(1.0, *thigh_long, sigma_unit="Hz")
    assert hz.zeta == pytest.approx(2 * math.pi * 34 / math.hypot(2 * math.pi * 34, 2 * math.pi * 16))
    for seg, d in CASES:
        z1 = wb.identify(1.0, *wb.MH09_VIBRATION[seg][d]).zeta
        z2 = wb.identify(1.0, *wb.MH09_VIBRATION[seg][d], sigma_unit="Hz").zeta
        assert 0.19 < z1 < 0.33 and 0.78 < z2 < 0.92


def test_segment_masses_are_de_leva_times_the_papers_fractions():
    assert wb.wobbling_mass(77.1, "thigh", "male") == pytest.approx(0.66 * 0.1416 * 77.1)
    assert wb.wobbling_mass(58.2, "calf", "female") == pytest.approx(0.46 * 0.0481 * 58.2)
    t = DE_LEVA["male"]
    hat = t["head"].mass + t["trunk"].mass + 2 * (t["upper_arm"].mass + t["forearm"].mass + t["hand"].mass)
    assert wb.wobbling_mass(77.1, "hat", "male") == pytest.approx(0.5 * hat * 77.1)


def test_male_thigh_values():
    r = wb.identify_segment(77.1, "thigh", "male")
    assert r["long"].k == pytest.approx(81.2e3, rel=2e-3) and r["long"].c == pytest.approx(490, rel=2e-3)
    assert r["perp"].k == pytest.approx(98.2e3, rel=2e-3) and r["perp"].c == pytest.approx(418, rel=2e-3)


@pytest.mark.parametrize("call, word", [
    (lambda: wb.identify(0, 16, 34), "mass"),
    (lambda: wb.identify(1, -16, 34), "f_dn"),
    (lambda: wb.identify(1, 16, float("nan")), "sigma"),
    (lambda: wb.identify(1, 16, 34, sigma_unit="rad"), "sigma_unit"),
    (lambda: wb.identify(1, 16, 34, method="newton"), "method"),
    (lambda: wb.identify_segment(70, "hat"), "segment"),
    (lambda: wb.segment_mass(70, "arm"), "segment"),
    (lambda: wb.segment_mass(70, "thigh", "x"), "sex"),
    (lambda: wb.natural_frequency(16, 1.0), "zeta"),
    (lambda: wb.free_vibration(1, 100, 100), "not under-damped"),
    (lambda: wb.damping_ratio_iteration(16, 34, max_iter=0), "max_iter"),
])
def test_bad_inputs_are_named(call, word):
    with pytest.raises(ValueError, match=word):
        call()


def test_iteration_that_does_not_converge_says_so():
    with pytest.raises(RuntimeError, match="did not converge"):
        wb.damping_ratio_iteration(16, 34, max_iter=2)


def test_iteration_accepts_numpy_integers_and_reports_its_last_change():
    import numpy as np

    z, n = wb.damping_ratio_iteration(16.0, 34.0, max_iter=np.int64(50))
    assert z == pytest.approx(wb.damping_ratio_printed(16.0, 34.0), abs=1e-11)
    with pytest.raises(RuntimeError, match="last change 0.3"):      # from 0 to the first iterate
        wb.damping_ratio_iteration(16.0, 34.0, max_iter=1)
    with pytest.raises(ValueError, match="max_iter must be an integer"):
        wb.damping_ratio_iteration(16.0, 34.0, max_iter=True)
