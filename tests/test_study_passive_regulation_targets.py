"""The passive-regulation chapter's published set-up values have one source: the targets table.

Wright et al.'s (1998) window (2.6), strip width w of eqn (2) (2.3), the
pendulum's area A_p (Fig. 2 caption) and Table 1's maximum forces are read
from the project's targets table (:data:`runimpact.studies.passive_regulation.SETUP_IDS`).
The tests fail if a value is typed again: another table gives other
constants (a fresh interpreter imports the module with it), and the printed
values do not appear as literals in the study module or the chapter.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from typed_values import last_json, number, other_targets_table, run_with_targets, typed, typed_in_text

from runimpact import contact as ct
from runimpact.book import scorecard
from runimpact.studies import passive_regulation as pr

ROOT = Path(__file__).resolve().parents[1]
FILES = (ROOT / "src/runimpact/studies/passive_regulation.py", ROOT / "book/passive-regulation.ipynb")
FORCES = "1000/801/781/1770/4401/1606/2831/631/1271/2001/2002/1016"
OTHER = {"wright98.window": "40", "wright98.sole.strip_width": "0.02", "wright98.pendulum.area": "40.5",
         "wright98.table1.max_force": FORCES, "wright98.cost.intervals": "30", "wright98.subjects": "7",
         "wright98.model.height": "170"}
#: Printed values distinctive enough to search for as literals (the window as the module's seconds too).
DISTINCT = ("wright98.pendulum.area", "wright98.table1.max_force")


def test_setup_is_the_published_one():
    assert pr.WINDOW == scorecard.published("wright98.window") / 1e3
    assert pr.STRIP_WIDTH == scorecard.published("wright98.sole.strip_width")
    assert pr.PENDULUM_AREA == scorecard.published("wright98.pendulum.area") / 1e4
    forces = dict(zip(pr.TABLE1_MUSCLES, scorecard.published("wright98.table1.max_force")))
    assert pr.table1_forces() == forces
    assert pr.WRIGHT_FORCES["glutei"] == forces["gluteus maximus"]
    assert pr.WRIGHT_FORCES["tibialis_anterior"] == forces["tibialis anterior"]
    assert pr.LUMPED == {"soleus": ("flexor digitorum", forces["flexor digitorum"]),
                         "tibialis_anterior": ("extensor digitorum", forces["extensor digitorum"])}
    # the library's own copy of the pendulum (runimpact.contact) must not drift from the table
    assert ct.WRIGHT_PENDULUM["area"] == pytest.approx(pr.PENDULUM_AREA, rel=1e-15)
    assert pr.N_INTERVALS == scorecard.published("wright98.cost.intervals")
    assert pr.N_TOUCHDOWNS == scorecard.published("wright98.subjects")
    assert sum(pr.SOLE_ROWS) == scorecard.published("wright98.sole.n_elements")
    # the paper's inputs: read here, never scored
    for tid in pr.SETUP_IDS.values():
        assert scorecard.target(tid).kind == scorecard.INPUT, tid
    listed = {e.id for e in scorecard.compute()}
    assert not listed & set(pr.SETUP_IDS.values())


def test_module_constants_follow_the_table(tmp_path):
    table = other_targets_table(tmp_path, OTHER)
    code = ("import json\n"
            "import runimpact.studies.passive_regulation as pr\n"
            "sole = pr.sole_layout(0.25)\n"
            "print(json.dumps([pr.WINDOW, pr.STRIP_WIDTH, pr.PENDULUM_AREA, pr.WRIGHT_FORCES, pr.LUMPED,\n"
            "                  sole.strip, float(sole.factors[0]), pr.N_INTERVALS, pr.N_TOUCHDOWNS,\n"
            "                  pr.LOADING_RATE_READINGS['loading_rate']]))\n")
    window, w, area, forces, lumped, strip, f0, intervals, n, reading = last_json(run_with_targets(table, code))
    assert (intervals, n) == (30, 7) and "first 40 ms" in reading
    assert (window, w, strip) == (0.04, 0.02, 0.02)
    assert area == pytest.approx(40.5e-4, rel=1e-15)
    assert forces["glutei"] == 1000.0 and forces["vasti"] == 4401.0 and forces["tibialis_anterior"] == 2001.0
    assert lumped == {"soleus": ["flexor digitorum", 631.0], "tibialis_anterior": ["extensor digitorum", 2002.0]}
    side = 0.25 / len(pr.SOLE_ROWS)
    assert f0 == pytest.approx(pr.SOLE_ROWS[0] * ct.wright_area_factor(side ** 2, Ap=40.5e-4, w=0.02),
                               rel=1e-12)


def setup_patterns() -> dict[str, list[str]]:
    """The distinctive printed set-up values (each part of a list) and the window in seconds, as
    typed in prose or code (``1000`` and ``1000.0`` alike)."""
    out = {}
    for tid in DISTINCT:
        for p in scorecard.target(tid).published.split("/"):
            out.setdefault(f"{tid} {p}", []).append(number(p, trailing_decimals=True))
    window = f"{scorecard.published('wright98.window') / 1e3:g}"
    out[f"wright98.window in s ({window})"] = [number(window, trailing_decimals=True)]
    return out


@pytest.mark.parametrize("path", FILES, ids=[p.name for p in FILES])
def test_published_setup_is_not_typed_again(path):
    pats = setup_patterns()
    hits = typed(path, pats) if path.suffix == ".ipynb" else typed_in_text(path.read_text(encoding="utf-8"), pats)
    assert not hits, (f"{path.name} types a published value again: {[str(h) for h in hits[:3]]}; read it with "
                      "scorecard.published or the module's constants, glue it with glue_targets")


def test_the_scan_finds_a_typed_setup():
    forces = scorecard.target("wright98.table1.max_force").published.split("/")
    nb = {"cells": [{"cell_type": "markdown", "metadata": {}, "source": [f"the vasti ({forces[4]} N)"]},
                    {"cell_type": "code", "metadata": {}, "source": [f"F = {forces[0]}.0\nA = 1{forces[1]}\n"]},
                    {"cell_type": "markdown", "metadata": {"mystnb": {"figure": {"caption": f"{forces[2]} N"}}},
                     "source": ["{glue:text}`wright98.table1.max_force`"]}]}
    assert [(h.where, h.typed) for h in typed(nb, setup_patterns())] == [
        ("cell 0", forces[4]), ("cell 1", forces[0]), ("cell 2", forces[2])]
    window = f"{scorecard.published('wright98.window') / 1e3:g}"
    assert [h.where for h in typed_in_text(f"WINDOW = {window}  # s\n", setup_patterns())] == ["line 1"]


def test_a_sole_that_does_not_add_up_to_the_papers_elements_is_refused(tmp_path):
    table = other_targets_table(tmp_path, {"wright98.sole.n_elements": "70"})
    out = run_with_targets(table, "import runimpact.studies.passive_regulation\n", check=False)
    assert out.returncode != 0 and "SOLE_ROWS has 66 squares, Wright's sole 70 elements" in out.stderr
