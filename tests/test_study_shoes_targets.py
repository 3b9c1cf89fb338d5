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

from pathlib import Path

import pytest
from typed_values import last_json, number, other_targets_table, run_with_targets, typed, typed_in_text

from runimpact.book import scorecard
from runimpact.studies import shoes as sh

ROOT = Path(__file__).resolve().parents[1]
FILES = (ROOT / "src/runimpact/studies/shoes.py", ROOT / "book/shoes.ipynb")
#: Another value for each set-up row (none of them the published one).
OTHER = {"wright98.pendulum.mass": "12.5", "wright98.pendulum.velocity": "1.25",
         "wright98.pendulum.area": "40.5", "wright98.shoe.hardness": "70/35"}


def typed_in(path: Path, patterns: dict[str, list[str]]) -> list[str]:
    """Where the study module or the chapter (Markdown and code) types one of ``patterns``."""
    hits = typed(path, patterns) if path.suffix == ".ipynb" else typed_in_text(path.read_text(encoding="utf-8"),
                                                                               patterns)
    return [str(h) for h in hits]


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
    table = other_targets_table(tmp_path, OTHER)
    monkeypatch.setattr(scorecard, "PROJECT_TARGETS", table)
    assert sh.pendulum_setup() == {"mass": 12.5, "velocity": 1.25, "area": 40.5e-4}
    check = sh.pendulum_setup_check()
    assert set(check) == {"wright98.pendulum.setup"}       # the set-up rows are inputs, not scored
    assert "12.5 kg at 1.25 m/s" in check["wright98.pendulum.setup"].note


def test_module_constants_follow_the_table(tmp_path):
    """A fresh interpreter importing the module with another table gets other constants."""
    table = other_targets_table(tmp_path, OTHER)
    code = ("import json\n"
            "import runimpact.studies.shoes as sh\n"
            "print(json.dumps([sh.PENDULUM_MASS, sh.PENDULUM_VELOCITY, sh.PENDULUM_AREA, sh.HEEL_TEST,\n"
            "                  sh.shoe('wright-hard').label, sh.shoe('wright-soft').label]))\n")
    mass, velocity, area, heel, hard, soft = last_json(run_with_targets(table, code))
    assert (hard, soft) == ("Wright hard (EVA 70 Asker C)", "Wright soft (EVA 35 Asker C)")
    assert (mass, velocity, heel) == (12.5, 1.25, {"mass": 12.5, "velocity": 1.25})
    assert area == pytest.approx(40.5e-4, rel=1e-15)


def _table2_literals() -> list[str]:
    """Wright's Table 2 damping coefficients and Liu & Nigg's hard-shoe d as they would be typed."""
    out = [f"{abs(sh.shoe(f'wright-{k}').values['c']):.0f}" for k in ("hard", "soft")]
    return out + [f"{sh.shoe('ln-hard').values['d']:g}"]


def test_table2_values_are_glued_not_typed():
    """The chapter quotes Table 2 from the library's shoes (the one copy in code), never typed."""
    table2 = {f"Table 2's {n}": [number(n, trailing_decimals=True)] for n in _table2_literals()}
    assert typed_in(FILES[1], table2) == [], "shoes.ipynb types Table 2 again"
    hardness = {f"hardness {n:g}": [rf"EVA\s+{n:g}\s+Asker"] for n in scorecard.published(sh.HARDNESS_ID)}
    for path in FILES:
        assert typed_in(path, hardness) == [], path.name
    text = FILES[1].read_text(encoding="utf-8")
    assert "{glue:text}`sh.w.hard.c`" in text and "{glue:text}`wright98.sole.n_elements`" in text


def setup_patterns() -> dict[str, list[str]]:
    """The pendulum's printed set-up values as typed in prose or code (``12.5`` and ``12.50`` alike)."""
    return {tid: [number(scorecard.target(tid).published, trailing_decimals=True)]
            for tid in sh.PENDULUM_IDS.values()}


@pytest.mark.parametrize("path", FILES, ids=[p.name for p in FILES])
def test_published_setup_is_not_typed_again(path):
    hits = typed_in(path, setup_patterns())
    assert not hits, (f"{path.name} types a published set-up value again: {hits[:3]}; "
                      "read it with scorecard.published / glue it with glue_targets")


def test_the_scan_finds_a_typed_setup():
    # as the chapter and module would type them: in prose, in code (also with trailing decimals), in a docstring
    mass = scorecard.target("wright98.pendulum.mass").published
    nb = {"cells": [{"cell_type": "markdown", "source": [f"a pendulum of {mass} kg"], "metadata": {}},
                    {"cell_type": "markdown", "source": ["{glue:text}`wright98.pendulum.mass` kg"], "metadata": {}},
                    {"cell_type": "code", "source": [f"m = {mass}  # kg\n"], "metadata": {}}]}
    pats = setup_patterns()
    assert [h.where for h in typed(nb, pats)] == ["cell 0", "cell 2"]
    assert [h.where for h in typed_in_text(f'"""x"""\nM = {mass}  # kg\n', pats)] == ["line 2"]
    assert not typed_in_text(f"M = 1{mass}\n", pats)
