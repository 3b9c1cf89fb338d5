"""The chapters' published-vs-reproduced rows (study modules' comparison()), shown on the scorecard page.

The vibrations and five-body rows are computed and asserted by their chapters (nbval); here the
two- and three-body chapter's, whose verdicts the scorecard page once missed.
"""

import importlib

from runimpact.book.report import COMPARISON_MODULES, ComparisonRow
from runimpact.studies import two_three_body as tt


def test_every_registered_chapter_has_a_comparison_function():
    for doc, name in COMPARISON_MODULES.items():
        assert callable(getattr(importlib.import_module(name), "comparison", None)), doc


def test_two_three_body_verdicts():
    rows = tt.comparison()
    assert rows and all(isinstance(r, ComparisonRow) for r in rows)
    for r in rows:
        assert r.model and r.statement and r.published and r.reproduced and r.verdict, r
    v = {(r.model, r.statement): r for r in rows}
    c2 = v["Özgüven & Berme", "review eq 10: c2 with ζ = 0.5"]
    assert c2.verdict == "reproduced" and c2.published == "0.84 kN s/m"
    assert v["Kim et al.", "Table 2: k1 = 0.05 kN/m"].verdict == "implausible"
    assert v["Derrick et al.", "original: measured stance time (ms)"].verdict == "inside"
    assert v["Derrick et al.", "original: measured impact peak (BW)"].verdict == "outside"
    assert v["Mizrahi & Susak", "review 2.2.2: subject A: lower:upper = 1:6"].verdict == "inconsistent"
