"""The passive-regulation chapter's published set-up values have one source: the targets table.

Wright et al.'s (1998) window (2.6), strip width w of eqn (2) (2.3), the
pendulum's area A_p (Fig. 2 caption) and Table 1's maximum forces are read
from the project's targets table (:data:`runimpact.studies.passive_regulation.SETUP_IDS`).
The tests fail if a value is typed again: another table gives other
constants (a fresh interpreter imports the module with it), and the printed
values do not appear as literals in the study module or the chapter.
"""

from __future__ import annotations

import csv
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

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


def other_table(tmp_path: Path, changes: dict[str, str]) -> Path:
    """A copy of the project's targets table with the published values of ``changes`` replaced."""
    with open(scorecard.PROJECT_TARGETS, newline="", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    assert set(changes) <= {r["id"] for r in rows}
    for r in rows:
        r["published"] = changes.get(r["id"], r["published"])
    out = tmp_path / "targets.csv"
    with open(out, "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=list(scorecard.TARGET_COLUMNS))
        w.writeheader()
        w.writerows(rows)
    return out


def literal(value: str) -> re.Pattern:
    return re.compile(r"(?<![\d.])" + re.escape(value) + r"(?!\d)")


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
    table = other_table(tmp_path, OTHER)
    code = ("import json, sys, pathlib\n"
            "import runimpact.book.scorecard as s\n"
            "s.PROJECT_TARGETS = pathlib.Path(sys.argv[1])\n"
            "import runimpact.studies.passive_regulation as pr\n"
            "sole = pr.sole_layout(0.25)\n"
            "print(json.dumps([pr.WINDOW, pr.STRIP_WIDTH, pr.PENDULUM_AREA, pr.WRIGHT_FORCES, pr.LUMPED,\n"
            "                  sole.strip, float(sole.factors[0]), pr.N_INTERVALS, pr.N_TOUCHDOWNS,\n"
            "                  pr.LOADING_RATE_READINGS['loading_rate']]))\n")
    out = subprocess.run([sys.executable, "-c", code, str(table)], capture_output=True, text=True,
                         check=True, cwd=tmp_path)
    window, w, area, forces, lumped, strip, f0, intervals, n, reading = json.loads(
        out.stdout.strip().splitlines()[-1])
    assert (intervals, n) == (30, 7) and "first 40 ms" in reading
    assert (window, w, strip) == (0.04, 0.02, 0.02)
    assert area == pytest.approx(40.5e-4, rel=1e-15)
    assert forces["glutei"] == 1000.0 and forces["vasti"] == 4401.0 and forces["tibialis_anterior"] == 2001.0
    assert lumped == {"soleus": ["flexor digitorum", 631.0], "tibialis_anterior": ["extensor digitorum", 2002.0]}
    side = 0.25 / len(pr.SOLE_ROWS)
    assert f0 == pytest.approx(pr.SOLE_ROWS[0] * ct.wright_area_factor(side ** 2, Ap=40.5e-4, w=0.02),
                               rel=1e-12)


@pytest.mark.parametrize("path", FILES, ids=[p.name for p in FILES])
def test_published_setup_is_not_typed_again(path):
    text = path.read_text(encoding="utf-8")
    printed = [scorecard.target(t).published for t in DISTINCT]
    numbers = [p for v in printed for p in v.split("/")]
    numbers.append(f"{scorecard.published('wright98.window') / 1e3:g}")      # the window in seconds
    for n in numbers:
        hits = [m.start() for m in literal(n).finditer(text)]
        assert not hits, (f"{path.name} types the published {n} again (at {hits[:3]}); read it with "
                          "scorecard.published or the module's constants, glue it with glue_targets")


def test_a_sole_that_does_not_add_up_to_the_papers_elements_is_refused(tmp_path):
    table = other_table(tmp_path, {"wright98.sole.n_elements": "70"})
    code = ("import sys, pathlib\n"
            "import runimpact.book.scorecard as s\n"
            "s.PROJECT_TARGETS = pathlib.Path(sys.argv[1])\n"
            "import runimpact.studies.passive_regulation\n")
    out = subprocess.run([sys.executable, "-c", code, str(table)], capture_output=True, text=True, cwd=tmp_path)
    assert out.returncode != 0 and "SOLE_ROWS has 66 squares, Wright's sole 70 elements" in out.stderr
