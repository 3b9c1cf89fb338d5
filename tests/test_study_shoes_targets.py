"""The shoes chapter's published set-up values have one source: the targets table.

Wright et al.'s (1998, Fig. 2 caption) pendulum impact test -- its mass,
velocity at first contact and contact area -- is read by
:func:`runimpact.studies.shoes.pendulum_setup` from the project's targets
table and glued into the chapter's prose.  The tests fail if a value is
typed again: (a) another targets table gives other values, in the functions
and in the module's constants (a fresh interpreter imports the module with
the other table); (b) none of the printed values appears as a literal in the
study module or the chapter.
"""

from __future__ import annotations

import csv
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from runimpact.book import scorecard
from runimpact.studies import shoes as sh

ROOT = Path(__file__).resolve().parents[1]
FILES = (ROOT / "src/runimpact/studies/shoes.py", ROOT / "book/shoes.ipynb")
#: Another value for each set-up row (none of them the published one).
OTHER = {"wright98.pendulum.mass": "12.5", "wright98.pendulum.velocity": "1.25",
         "wright98.pendulum.area": "40.5", "wright98.shoe.hardness": "70/35"}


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
    """A number as typed, not as part of a longer number."""
    return re.compile(r"(?<![\d.])" + re.escape(value) + r"(?!\d)")


def test_setup_is_the_published_one():
    setup = sh.pendulum_setup()
    assert set(sh.PENDULUM_IDS) == {"mass", "velocity", "area"}
    assert setup["mass"] == scorecard.published("wright98.pendulum.mass") == sh.PENDULUM_MASS
    assert setup["velocity"] == scorecard.published("wright98.pendulum.velocity") == sh.PENDULUM_VELOCITY
    assert setup["area"] == pytest.approx(1e-4 * scorecard.published("wright98.pendulum.area"), rel=1e-15)
    assert sh.PENDULUM_AREA == setup["area"]
    assert sh.HEEL_TEST == {"mass": setup["mass"], "velocity": setup["velocity"]}
    m = sh.pendulum_model("wright-hard")
    assert m.params["m"] == setup["mass"] and m.params["v0"] == setup["velocity"]
    for tid in sh.PENDULUM_IDS.values():
        t = scorecard.target(tid)
        assert t.source == "wright-et-al-1998" and t.where == "Fig 2 caption" and t.kind == "input"
        assert "not in the shared table" in t.note


def test_another_table_gives_another_setup(tmp_path, monkeypatch):
    table = other_table(tmp_path, OTHER)
    monkeypatch.setattr(scorecard, "PROJECT_TARGETS", table)
    assert sh.pendulum_setup() == {"mass": 12.5, "velocity": 1.25, "area": 40.5e-4}
    check = sh.pendulum_setup_check()
    assert set(check) == {"wright98.pendulum.setup"}       # the set-up rows are inputs, not scored
    assert "12.5 kg at 1.25 m/s" in check["wright98.pendulum.setup"].note


def test_module_constants_follow_the_table(tmp_path):
    """A fresh interpreter importing the module with another table gets other constants."""
    table = other_table(tmp_path, OTHER)
    code = ("import json, sys, pathlib\n"
            "import runimpact.book.scorecard as s\n"
            "s.PROJECT_TARGETS = pathlib.Path(sys.argv[1])\n"
            "import runimpact.studies.shoes as sh\n"
            "print(json.dumps([sh.PENDULUM_MASS, sh.PENDULUM_VELOCITY, sh.PENDULUM_AREA, sh.HEEL_TEST,\n"
            "                  sh.shoe('wright-hard').label, sh.shoe('wright-soft').label]))\n")
    out = subprocess.run([sys.executable, "-c", code, str(table)], capture_output=True, text=True,
                         check=True, cwd=tmp_path)
    mass, velocity, area, heel, hard, soft = json.loads(out.stdout.strip().splitlines()[-1])
    assert (hard, soft) == ("Wright hard (EVA 70 Asker C)", "Wright soft (EVA 35 Asker C)")
    assert (mass, velocity, heel) == (12.5, 1.25, {"mass": 12.5, "velocity": 1.25})
    assert area == pytest.approx(40.5e-4, rel=1e-15)


def _table2_literals() -> list[str]:
    """Wright's Table 2 damping coefficients and Liu & Nigg's hard-shoe d as they would be typed."""
    out = [f"{abs(sh.shoe(f'wright-{k}').values['c']):.0f}" for k in ("hard", "soft")]
    return out + [f"{sh.shoe('ln-hard').values['d']:g}"]


def test_table2_values_are_glued_not_typed():
    """The chapter quotes Table 2 from the library's shoes (the one copy in code), never typed."""
    text = FILES[1].read_text(encoding="utf-8")
    for n in _table2_literals():
        assert not literal(n).search(text), f"shoes.ipynb types {n} of Table 2 again"
    for path in FILES:
        for n in scorecard.published(sh.HARDNESS_ID):
            assert not re.search(rf"EVA\s+{n:g}\s+Asker", path.read_text(encoding="utf-8")), (path.name, n)
    assert "{glue:text}`sh.w.hard.c`" in text and "{glue:text}`wright98.sole.n_elements`" in text


@pytest.mark.parametrize("path", FILES, ids=[p.name for p in FILES])
def test_published_setup_is_not_typed_again(path):
    text = path.read_text(encoding="utf-8")
    for tid in sh.PENDULUM_IDS.values():
        printed = scorecard.target(tid).published
        hits = [m.start() for m in literal(printed).finditer(text)]
        assert not hits, (f"{path.name} types the published {printed} of {tid} again (at {hits[:3]}); "
                          "read it with scorecard.published / glue it with glue_targets")
