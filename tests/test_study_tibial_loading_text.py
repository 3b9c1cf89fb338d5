"""The tibial-loading chapter reads Miller & Hamill's numbers; it does not type them.

Each number of the paper that the chapter quotes has one source: a published
result or a set-up value of the paper (the subjects, the impact phase, the SEC's
design strain) is a row of the targets table (the ``mh09.*`` rows, the set-up
ones of kind ``input``, read by :mod:`runimpact.studies.tibial_loading`), a
model constant is a constant of the library (:mod:`runimpact.muscles`,
:mod:`runimpact.wobbling`, :mod:`runimpact.musculoskeletal`).  The chapter's
Markdown (prose, exercise statements, solutions, figure captions and alt
texts) pastes them with ``{glue:text}``; its code and the study module read
them.  These tests scan the committed notebook and the study module for any of
those numbers typed out, with the values taken from the sources themselves, so
a changed source changes what is looked for; and another targets table gives
the study other set-up values.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from typed_values import last_json, load_notebook, number, other_targets_table, run_with_targets, typed, typed_floats

from runimpact import muscles as mu
from runimpact import musculoskeletal as ms
from runimpact import wobbling as wb
from runimpact.book import report, scorecard
from runimpact.studies import tibial_loading as tl

NOTEBOOK = Path(__file__).resolve().parents[1] / "book" / f"{tl.CHAPTER}.ipynb"

#: Code lines whose float literal equals one of the paper's numbers by coincidence, with the reason.
ALLOWED_CODE = {
    "V_AXIS = np.linspace(-12.0, 6.0, 181)": "a CC velocity axis in L_o/s, not Table 1's ankle angle",
}


def _strip_sign(text: str) -> str:
    return text.lstrip("+-\u2212")


def paper_numbers() -> dict[str, str]:
    """Each number of Miller & Hamill (2009) the chapter may quote, as typed -> its source."""
    out: dict[str, str] = {}
    for t in scorecard.load_targets():
        if not t.source.startswith("miller-hamill-2009"):
            continue
        try:
            parts = report.published_parts(t.id)
        except ValueError:          # a claim: no number
            continue
        for text in [v for k, v in parts.items() if k] or [parts[""]]:
            out.setdefault(_strip_sign(text), f"target {t.id}")
    lib = {f"{mu.SEC_K:g}": "mu.SEC_K", f"{mu.SEC_CK:g}": "mu.SEC_CK",
           f"{mu.ECCENTRIC_PLATEAU:g}": "mu.ECCENTRIC_PLATEAU",
           f"{100 * ms.TIBIAL_FRACTION:.0f}": "ms.TIBIAL_FRACTION", f"{ms.TIBIAL_FRACTION:g}": "ms.TIBIAL_FRACTION",
           # the set-up rows as the study uses them: the phase in s, the stretch 1 + strain
           f"{scorecard.published(tl.INPUT_IDS['impact_phase']) / 1e3:g}": "target mh09.impact_phase (s)",
           f"{1 + scorecard.published(tl.INPUT_IDS['sec_strain']) / 100:g}": "target mh09.muscle.sec_strain (1 + strain)"}
    for seg, frac in wb.MH09_WOBBLING_FRACTIONS.items():
        lib[f"{100 * frac:.0f}"] = f"wb.MH09_WOBBLING_FRACTIONS[{seg!r}]"
        if frac != 0.5:             # 0.5 is also the example W and the fallback FT, not only the HAT's share
            lib[f"{frac:g}"] = f"wb.MH09_WOBBLING_FRACTIONS[{seg!r}]"
    for seg, dirs in wb.MH09_VIBRATION.items():
        for d, pair in dirs.items():
            for v in pair:
                lib[f"{v:g}"] = f"wb.MH09_VIBRATION[{seg!r}][{d!r}]"
    for text, where in lib.items():
        out.setdefault(text, where)
    return out


def text_patterns(numbers: dict[str, str]) -> dict[str, list[str]]:
    """The paper's numbers as prose prints them, standing apart from words (not the 13 of ``B13``);
    a one-digit number counts only before a % ("Table 4", "(4 + 8 FT)": not the design strain of 4 %)."""
    return {f"{n} ({where})": [number(n, apart_from_words=True, unit="%" if len(n) == 1 else None)]
            for n, where in numbers.items()}


def typed_in_text(text: str, numbers: dict[str, str]) -> list[str]:
    """The paper's numbers typed in one Markdown text (roles and directive options stripped):
    "number (source) in 'text'"."""
    nb = {"cells": [{"cell_type": "markdown", "source": [text], "metadata": {}}]}
    return [f"{h.label} in {h.typed!r}" for h in typed(nb, text_patterns(numbers), code=False)]


def _code_values(numbers: dict[str, str]) -> dict[float, str]:
    out = {}
    for text, where in numbers.items():
        v = float(text)
        if v == 1.0 or re.fullmatch(r"\d", text):
            continue                # 1 (also the printed 1.000) and one-digit integers: every code has them
        out.setdefault(v, where)
    for cond, slope in tl.heel_slopes().items():
        out.setdefault(slope, f"target mh09.shoe.slopes ({cond}, N/m)")
    return out


def typed_in_code(code: str, numbers: dict[str, str]) -> list[str]:
    """Float literals of one code cell equal to one of the paper's numbers."""
    try:
        hits = typed_floats(code, _code_values(numbers), allowed_lines=ALLOWED_CODE)
    except SyntaxError as err:
        return [str(err)]
    return [f"{h.typed} ({h.label}) in {h.where!r}" for h in hits]


@pytest.fixture(scope="module")
def numbers():
    return paper_numbers()


@pytest.fixture(scope="module")
def cells():
    return load_notebook(NOTEBOOK)["cells"]


def test_the_sources_hold_the_numbers_looked_for(numbers):
    # the list is read from the sources, and holds the inputs the chapter once typed
    for text in ("92.08", "0.0258", "16", "34", "46", "58.2", "77.1", "40", "214", "1.000", "1.04", "0.04"):
        assert text in numbers, text
    assert numbers[f"{mu.SEC_K:g}"] == "mu.SEC_K"
    assert numbers["214"] == "target mh09.shoe.slopes"
    # the set-up values come from their rows of kind input
    assert numbers["58.2"] == "target mh09.subject.female.mass"
    assert numbers["1.84"] == "target mh09.subject.male.height"
    assert numbers["3.1"] == "target mh09.subject.female.speed"
    assert numbers["4"] == "target mh09.muscle.sec_strain"
    assert numbers["1.04"] == "target mh09.muscle.sec_strain (1 + strain)"
    # (40 is also a result, mh09.female.impact_change: looked for either way)


def test_no_number_of_the_paper_typed_in_the_markdown(cells, numbers):
    # prose, exercise statements and solutions, figure captions and alt texts
    hits = [str(h) for h in typed({"cells": cells}, text_patterns(numbers), code=False)]
    assert not hits, "typed instead of glued:\n" + "\n".join(hits)


def test_no_number_of_the_paper_typed_in_the_code(cells, numbers):
    hits = [f"cell {i}: {h}" for i, c in enumerate(cells) if c["cell_type"] == "code"
            for h in typed_in_code("".join(c["source"]), numbers)]
    assert not hits, "typed instead of read:\n" + "\n".join(hits)


def test_the_study_types_no_input(numbers):
    # the study reads the paper's set-up from the targets table: none of its numbers is a literal there
    code = Path(tl.__file__).read_text(encoding="utf-8")
    hits = typed_in_code(code, numbers)
    assert not hits, "typed in the study module:\n" + "\n".join(hits)


#: Other set-up values for each input row (none of them the paper's).
OTHER = {"mh09.subject.male.height": "1.9", "mh09.subject.male.mass": "80.5", "mh09.subject.male.speed": "4.2",
         "mh09.subject.female.height": "1.6", "mh09.subject.female.mass": "55.5",
         "mh09.subject.female.speed": "3.3", "mh09.impact_phase": "35", "mh09.muscle.sec_strain": "5"}


def test_the_study_follows_another_table(tmp_path):
    """A fresh interpreter importing the study with another table gets other set-up values."""
    assert set(OTHER) == set(tl.INPUT_IDS.values())
    code = ("import json\n"
            "import runimpact.studies.tibial_loading as tl\n"
            "print(json.dumps([[[s.label, s.mass, s.stature, s.speed] for s in tl.SUBJECTS],\n"
            "                  tl.IMPACT_PHASE, tl.WINDOWS, tl.SEC_DESIGN_STRAIN, tl.SURROGATE_TEST]))\n")
    subjects, phase, windows, strain, test = last_json(run_with_targets(other_targets_table(tmp_path, OTHER), code))
    assert subjects == [["male", 80.5, 1.9, 4.2], ["female", 55.5, 1.6, 3.3]]
    assert phase == pytest.approx(0.035, rel=1e-15) and strain == pytest.approx(0.05, rel=1e-15)
    assert windows == pytest.approx([0.025, 0.035, 0.045], rel=1e-12)
    assert "first 35 ms" in test


def test_the_inputs_are_rows_of_kind_input():
    for tid in tl.INPUT_IDS.values():
        t = scorecard.target(tid)
        assert t.kind == scorecard.INPUT and t.source == "miller-hamill-2009", tid
        assert "not in the shared table" in t.note and "Miller & Hamill (2009)" in t.note, tid
    assert not scorecard.compute(list(tl.INPUT_IDS.values()))        # read, never scored
    with pytest.raises(ValueError, match="sex"):
        tl.paper_subject("other")


def test_the_scan_finds_what_the_chapter_once_typed(numbers):
    # the statements and code as they were before they read their values: every number is found
    ex4 = "for the thigh along the segment ($f_{DN}$ = 16 Hz, σ = 34 s⁻¹) from"
    assert [h.split()[0] for h in typed_in_text(ex4, numbers)] == ["16", "34"]
    ex1 = "put $F_o$ at exactly 4 % strain\nwith $K$ = 92.08, `ck_exact` [-]"
    assert [h.split()[0] for h in typed_in_text(ex1, numbers)] == ["4", "92.08"]
    assert typed_in_text("a woman of 58.2 kg", numbers)
    assert typed_in_text("the first 40 ms of stance", numbers)
    assert not typed_in_text("Table 4 and ({glue:text}`tl.phase` ms, `tl.IMPACT_PHASE`) and $b_R = a_R (4 + 8 FT)$",
                             numbers)
    code = ("f_dn, sigma = 16.0, 34.0\nm_calf = 0.46 * frac * 58.2\nGRID = [50.0, 75.0, 214.0]\n"
            "l_mt = l_opt + 1.04 * l_slack\nw = r.t <= 0.04\n")
    found = [h.split()[0] for h in typed_in_code(code, numbers)]
    assert found == ["16.0", "34.0", "0.46", "58.2", "50.0", "214.0", "1.04", "0.04"]
    assert not typed_in_code("fig, ax = plt.subplots(figsize=(7.5, 4.0))\nx = 1e3 * t\nft = 0.5\n", numbers)
    assert not typed_in_code("V_AXIS = np.linspace(-12.0, 6.0, 181)\n", numbers)


def test_the_inputs_are_those_of_the_paper_text():
    # the set-up rows, as the study reads them, against the words of Methods 2.1/2.3, Appendix B.5 and 2.6
    for tid, quote in {"mh09.subject.male.height": "height 1.84 m", "mh09.subject.male.mass": "mass 77.1 kg",
                       "mh09.subject.female.height": "1.66 m", "mh09.subject.female.mass": "58.2 kg",
                       "mh09.subject.male.speed": "male: 4.5 m s-1", "mh09.subject.female.speed": "female: 3.1 m s-1",
                       "mh09.impact_phase": "(first 40 ms)", "mh09.muscle.sec_strain": "extended by 4% of"}.items():
        assert quote in scorecard.target(tid).note, tid
    male, female = tl.SUBJECTS
    assert (male.label, male.mass, male.stature, male.speed) == ("male", 77.1, 1.84, 4.5)
    assert (female.label, female.mass, female.stature, female.speed) == ("female", 58.2, 1.66, 3.1)
    assert tl.SEC_DESIGN_STRAIN == 0.04 and tl.IMPACT_PHASE == 0.040
    assert tl.WINDOWS == (0.030, 0.040, 0.050)
    assert "first 40 ms" in tl.SURROGATE_TEST and "30 and 50 ms" in tl.SURROGATE_TEST
    # the design strain is what K and C_K were chosen for: F_o there to the target's printed precision
    assert tl.sec_force_at_four_percent() == pytest.approx(scorecard.published(tl.SEC_ID), abs=5e-4)
