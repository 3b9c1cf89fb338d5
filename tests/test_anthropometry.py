"""de Leva (1996) segment parameters (runimpact.anthropometry).

Table entries are checked against de Leva's Table 4 as printed (percent of
body mass, percent of segment length, millimetres), typed here again; the
scaling and combination rules against hand calculations.
"""

import math

import pytest

from runimpact import anthropometry as an


@pytest.mark.parametrize("sex, segment, length_mm, mass_pc, com_pc, r_sag_pc, r_trans_pc", [
    ("male", "thigh", 422.2, 14.16, 40.95, 32.9, 32.9),
    ("male", "shank", 434.0, 4.33, 44.59, 25.5, 24.9),
    ("male", "foot", 258.1, 1.37, 44.15, 25.7, 24.5),
    ("male", "trunk", 603.3, 43.46, 51.38, 32.8, 30.6),
    ("male", "upper_arm", 281.7, 2.71, 57.72, 28.5, 26.9),
    ("female", "thigh", 368.5, 14.78, 36.12, 36.9, 36.4),
    ("female", "shank", 432.3, 4.81, 44.16, 27.1, 26.7),
    ("female", "head", 243.7, 6.68, 48.41, 27.1, 29.5),
    ("female", "hand", 78.0, 0.56, 74.74, 53.1, 45.4),
])
def test_table_entries_as_published(sex, segment, length_mm, mass_pc, com_pc, r_sag_pc, r_trans_pc):
    row = an.DE_LEVA[sex][segment]
    assert row.length == pytest.approx(length_mm / 1000, abs=1e-12)
    assert row.mass == pytest.approx(mass_pc / 100, abs=1e-12)
    assert row.com == pytest.approx(com_pc / 100, abs=1e-12)
    assert row.r_sag == pytest.approx(r_sag_pc / 100, abs=1e-12)
    assert row.r_trans == pytest.approx(r_trans_pc / 100, abs=1e-12)


def test_mass_fractions_sum_as_printed():
    """14 segments: 100.00 % for the men, 99.99 % for the women (de Leva prints 6.68 % for the head)."""
    assert an.mass_fraction_total("male") == pytest.approx(1.0000, abs=1e-12)
    assert an.mass_fraction_total("female") == pytest.approx(0.9999, abs=1e-12)


def test_trunk_and_head_radii_order_identifies_the_axes():
    """The trunk is wider than deep, the head deeper than wide (see the module docstring)."""
    for sex in ("male", "female"):
        assert an.DE_LEVA[sex]["trunk"].r_sag > an.DE_LEVA[sex]["trunk"].r_trans
        assert an.DE_LEVA[sex]["head"].r_sag < an.DE_LEVA[sex]["head"].r_trans


def test_segment_parameters_scale_to_the_subject():
    # Allen et al.'s jumper, 72.6 kg, with a 0.45 m thigh (hand calculation).
    p = an.segment_parameters("thigh", 72.6, 0.45)
    assert p.mass == pytest.approx(0.1416 * 72.6, rel=1e-12)          # 10.280 kg
    assert p.com == pytest.approx(0.4095 * 0.45, rel=1e-12)           # 0.1843 m from the hip
    assert p.inertia == pytest.approx(0.1416 * 72.6 * (0.329 * 0.45) ** 2, rel=1e-12)   # 0.2253 kg m^2
    assert p.radius_of_gyration == pytest.approx(0.329 * 0.45, rel=1e-12)
    q = an.segment_parameters("shank", 60.0, 0.40, sex="female", axis="sagittal")
    assert q.inertia == pytest.approx(0.0481 * 60.0 * (0.271 * 0.40) ** 2, rel=1e-12)


def test_mean_length_scales_with_stature():
    assert an.mean_length("shank") == pytest.approx(0.4340)
    assert an.mean_length("shank", stature=1.82) == pytest.approx(0.4340 * 1.82 / 1.741)
    assert an.mean_length("foot", "female", stature=1.735) == pytest.approx(0.2283)


def test_combine_uses_the_parallel_axis_theorem():
    # Two halves of a uniform rod (m, L) make the rod: m L^2 / 12 about its middle.
    m, L = 4.0, 0.6
    half = an.InertialParameters(mass=m / 2, com=L / 4, inertia=(m / 2) * (L / 2) ** 2 / 12, length=L / 2)
    rod = an.combine([(half, 0.0), (half, L / 2)])
    assert rod.mass == pytest.approx(m)
    assert rod.com == pytest.approx(L / 2)
    assert rod.inertia == pytest.approx(m * L**2 / 12)
    assert rod.length == pytest.approx(L)
    # Head on top of trunk (Allen et al.'s "trunk + head"), by hand.
    head = an.segment_parameters("head", 72.6, 0.24)
    trunk = an.segment_parameters("trunk", 72.6, 0.60)
    ht = an.combine([(head, 0.0), (trunk, 0.24)])
    cm = (head.mass * head.com + trunk.mass * (0.24 + trunk.com)) / (head.mass + trunk.mass)
    inertia = (head.inertia + head.mass * (head.com - cm) ** 2
               + trunk.inertia + trunk.mass * (0.24 + trunk.com - cm) ** 2)
    assert ht.com == pytest.approx(cm) and ht.inertia == pytest.approx(inertia)
    assert ht.length == pytest.approx(0.84)


@pytest.mark.parametrize("call, match", [
    (lambda: an.segment_parameters("shin", 70.0, 0.4), "segment must be one of"),
    (lambda: an.segment_parameters("thigh", 70.0, 0.4, sex="other"), "sex must be one of"),
    (lambda: an.segment_parameters("thigh", 0.0, 0.4), "body_mass must be positive"),
    (lambda: an.segment_parameters("thigh", 70.0, -0.4), "length must be positive"),
    (lambda: an.segment_parameters("thigh", 70.0, math.nan), "length must be positive"),
    (lambda: an.segment_parameters("thigh", 70.0, 0.4, axis="frontal"), "axis must be"),
    (lambda: an.mean_length("thigh", stature=0.0), "stature must be"),
    (lambda: an.combine([]), "at least one"),
    (lambda: an.combine([(an.segment_parameters("thigh", 70.0, 0.4), -0.1)]), r"parts\[0\] offset"),
])
def test_bad_input_is_named(call, match):
    with pytest.raises(ValueError, match=match):
        call()
