"""The equations-of-motion chapter's study module (runimpact.studies.eom): the numbers its prose pastes.

Known answers, by hand from the review's Table 2 and Liu & Nigg's values: Özgüven & Berme
m1 = 12.05 kg, m1/m2 = 12.05/63.45 = 0.19; Kim et al. k1 = 0.05 kN/m under 55 kg compresses by
55 * 9.81 / 50 = 10.8 m and the body bounces on it at sqrt(50/55)/(2 pi) = 0.15 Hz; a thousand times
k1 (50 kN/m) in series with k3 = 40.1 kN/m is 22 kN/m; LN c1 - c4 = 300 - 1900 = -1600 N s/m.
"""

import math

import pytest

from runimpact.studies import eom


def test_prose_values_by_hand():
    v = eom.prose_values()
    assert v["eom.ob_m1"] == "12.05" and v["eom.ob_ratio"] == f"{12.05 / 63.45:.2f}" == "0.19"
    assert v["eom.kim_k1"] == "0.05" and v["eom.kim_k1_1000"] == "50"
    assert float(v["eom.kim_sag"]) == pytest.approx(55 * 9.81 / 50, abs=0.5)
    assert v["eom.kim_f1"] == f"{math.sqrt(50 / 55) / (2 * math.pi):.2f}"
    assert v["eom.kim_series"] == f"{1 / (1 / 50 + 1 / 40.1):.0f}"
    assert v["eom.kim_f1_1000"] == "3"
    assert (v["eom.ln_v0"], v["eom.ln_c1"], v["eom.ln_c4"], v["eom.ln_power"]) == ("0.6", "300", "1900", "\u22121600")


def test_the_chapters_verdict_functions_are_the_errata_module_s():
    from runimpact.book import errata as er

    assert eom.verdict is er.verdict and eom.statement is er.statement and eom.reader_name is er.reader_name
