"""Tests of runimpact.studies.pin_linked: Table 1 of Allen, King & Yeadon (2012)."""

from __future__ import annotations

import dataclasses
import re

import pytest

from runimpact.book import scorecard
from runimpact.studies import pin_linked as pl


def _paper():
    try:
        return pl.find_paper()
    except FileNotFoundError:
        return None


needs_paper = pytest.mark.skipif(
    _paper() is None,
    reason=f"the text of Allen, King & Yeadon (2012), {pl.PAPER_FILENAME}, is not in ../shared/seeds/: "
           "the package's copy of Table 1 cannot be checked against it")


@pytest.fixture(scope="module")
def text():
    p = _paper()
    if p is None:
        pytest.skip(f"the text of Allen, King & Yeadon (2012), {pl.PAPER_FILENAME}, is not in "
                    "../shared/seeds/")
    return p.read_text(encoding="utf-8")


@pytest.fixture(scope="module")
def table():
    return pl.restore_table1()


def _replace_row(text, phase, condition, cells):
    """The text with the cells of one row of Table 1 replaced (a corrupted copy)."""
    row = next(r for r in pl.parse_table1(text) if (r.phase, r.condition) == (phase, condition))
    lines = text.splitlines()
    old = lines[row.line - 1]
    lines[row.line - 1] = (f"{phase} " if phase in old else "") + f"{condition} {cells}"
    return "\n".join(lines) + "\n"


def _status(table):
    t = scorecard.target(pl.TOTALS_ID)
    return scorecard.judge(t, pl.totals_outcome(table))


# ------------------------------------------------------------------ the score and the rule


def test_phase_score():
    assert pl.phase_score(3.0, 3.0, 3.0, 3.0, 3.0, 3.0) == pytest.approx(3.0)
    # fx alone: RMS of (2, 0, 0, 0) is 1; tx and mx enter as their mean.
    assert pl.phase_score(2.0, 0.0, 0.0, 0.0, 0.0, 0.0) == pytest.approx(1.0)
    assert pl.phase_score(0.0, 0.0, 4.0, 0.0, 0.0, 0.0) == pytest.approx(1.0)
    assert pl.phase_score(0.0, 0.0, 0.0, 1.0, 0.0, 3.0) == pytest.approx(1.0)


def test_placements():
    assert pl.placements("274") == (274.0, 2.74, 27.4)
    assert pl.placements("17.1") == (17.1,)
    assert pl.placements("0") == (0.0,)
    with pytest.raises(ValueError):
        pl.placements("1.2.3")


def test_parse_table1(text):
    rows = pl.parse_table1(text)
    assert [(r.phase, r.condition) for r in rows] == [(p, c) for p in pl.PHASES
                                                      for c in pl.CONDITIONS]
    assert all(len(r.cells) == 6 for r in rows)
    assert any("." not in c for r in rows for c in r.cells)  # points lost: the reason for the rule
    with pytest.raises(ValueError, match="Table 1"):
        pl.parse_table1("no table here")
    short = _replace_row(text, "step", "40 mm", "171 214 227 283 2.7 17.5")
    with pytest.raises(ValueError, match="expected 7 numbers"):
        pl.parse_table1(short)


def test_restoration_unique_and_matches_all_totals(table):
    assert len(table.rows) == 9
    assert table.matched and table.unique
    for r in table.rows:
        assert len(r.matches) == 1 and r.values == r.matches[0]
        assert abs(r.score - r.total) <= r.tolerance
        assert r.tolerance == pytest.approx(0.05)
        for cell, value in zip(r.printed, r.values):
            assert value in pl.placements(cell)
    # The rule had work to do: some cells were read with a point the text lacks.
    moved = [(c, v) for r in table.rows for c, v in zip(r.printed, r.values) if float(c) != v]
    assert len(moved) >= 10
    # The rule allows two decimals (274 -> 2.74); the accepted readings have at
    # most one, like every cell printed with its point: an independent check.
    for r in table.rows:
        for v in r.values:
            assert re.fullmatch(r"\d+(\.\d)?", f"{v:g}"), (r.phase, r.condition, v)
    assert table.n_placements == sum(r.n_placements for r in table.rows) > 100


def test_printed_totals_are_the_targets(table):
    assert [r.total for r in table.rows] == scorecard.published(pl.TOTALS_ID)


def test_corrupted_cell_is_flagged(text, table):
    # One digit changed in a copy of the text: hop 20 mm, fx 274 -> 374.
    row = table.row("hop", "20 mm")
    cells = " ".join(row.printed) + " " + row.total_printed
    bad_cells = cells.replace("274", "374", 1)
    assert bad_cells != cells
    bad = pl.restore_table1(text=_replace_row(text, "hop", "20 mm", bad_cells))
    r = bad.row("hop", "20 mm")
    assert not r.matched and not r.unique
    assert not bad.matched and not bad.unique
    assert abs(r.score - r.total) > r.tolerance
    status, _, note = _status(bad)
    assert status == "differs"
    assert "no reading reproduces" in note
    # The other rows are untouched.
    assert all(b.unique for b in bad.rows if (b.phase, b.condition) != ("hop", "20 mm"))


def test_ambiguous_row_is_flagged(text):
    # A constructed row (not from the paper) that two readings fit: mz = 11 or 1.1.
    amb = pl.restore_table1(text=_replace_row(text, "hop", "20 mm", "200 200 0 0 0 11 141.4"))
    r = amb.row("hop", "20 mm")
    assert r.matched and not r.unique and len(r.matches) == 2
    assert not amb.unique
    assert "cells not determined" in pl.totals_outcome(amb).note


def test_alternative_scores_fail(table):
    # Other combinations of the same components leave most rows without a reading.
    for name, score in pl.ALTERNATIVE_SCORES.items():
        alt = pl.restore_table1(text=None, score=score)
        assert not alt.matched, name
        assert sum(r.matched for r in alt.rows) <= 3, name


def test_misreadings_mostly_detected(table):
    check = pl.detect_misreadings(table)
    digits = sum(ch.isdigit() for r in table.rows for c in r.printed for ch in c)
    assert check.tried == 9 * digits
    assert check.detected + len(check.undetected) == check.tried
    assert check.detected > 0.7 * check.tried
    assert 0 < len(check.undetected)  # the totals do not fix every last digit


# ------------------------------------------------------------------ means and scorecard


def test_means(table):
    pub = scorecard.published(pl.OBJECTIVE_ID)
    texts = scorecard.target(pl.OBJECTIVE_ID).published.split("/")
    means = table.means()
    assert len(means) == len(pub) == 3
    for m, p, t in zip(means, pub, texts):
        assert abs(m - p) <= scorecard.tolerance(t, 0.0)
    # 20 mm > 40 mm > unrestricted, as the paper reports.
    assert means[0] > means[1] > means[2]


def test_scorecard_row():
    (e,) = scorecard.compute([pl.TOTALS_ID])
    assert e.status == "reproduced", e.note
    assert e.chapter == "pin-linked"
    assert len(e.reproduced) == 9
    assert "tolerance ±0.05" in e.note and "unique in every row" in e.note
    assert "all within the printed precision" in e.note
    assert scorecard.REGISTRY[pl.TOTALS_ID].name.endswith("pin_linked.table1_arithmetic")
    # The means' target needs the recorded triple jump: not computed by the Table 1 study; the
    # runner study computes it on a running stance and marks it "differs"
    # (tests/test_study_pin_linked_runner.py).
    assert scorecard.REGISTRY[pl.OBJECTIVE_ID].name.endswith("pin_linked.runner_study")
    assert scorecard.REGISTRY[pl.TOTALS_ID] is not scorecard.REGISTRY[pl.OBJECTIVE_ID]


def test_tolerance_is_printed_precision(table):
    # rtol 0: 2 % of 44 % (0.9 %) would accept a wrong reading; 0.05 % does not.
    t = scorecard.target(pl.TOTALS_ID)
    shifted = [s + 0.06 for s in table.scores()]
    assert scorecard.judge(t, scorecard.Outcome(shifted, "", rtol=0.0))[0] == "differs"
    assert pl.totals_outcome(table).rtol == 0.0


# ------------------------------------------------------------------ the paper's file, the package's copy


@needs_paper
def test_packaged_cells_are_the_papers(text):
    # The package's copy of Table 1 holds exactly the cells the text prints (strings, lines).
    assert pl.printed_table1() == pl.parse_table1(text)
    assert pl.restore_table1(pl.find_paper()) == dataclasses.replace(
        pl.restore_table1(), source=str(pl.find_paper()))


def test_packaged_cells_written_from_the_text(tmp_path):
    # A copy written from a text (here a constructed one) reads back as its parse.
    rows = ["hop 20 mm 274 446 333 45 49.8 71.3 44.3"] + [
        f"{p if c == '20 mm' and p != 'hop' else ''} {c} 1 2 3 4 5 6 {k}.1".strip()
        for k, (p, c) in enumerate(((p, c) for p in pl.PHASES for c in pl.CONDITIONS)) if k]
    text = "\n".join(["Some prose.", "Table 1. Scores.",
                      "phase limit fx (%) fz (%) tx (%) tz (%) mx (%) mz (%) total (%)"] + rows) + "\n"
    paper = tmp_path / "paper.txt"
    paper.write_text(text, encoding="utf-8")
    out = pl.write_printed_table1(tmp_path / "cells.csv", paper)
    assert pl.printed_table1(out) == pl.parse_table1(text)
    assert pl.printed_table1(out)[0].cells == ("274", "446", "333", "45", "49.8", "71.3")


def test_packaged_cells_refused_when_malformed(tmp_path):
    good = pl.TABLE1_FILE.read_text(encoding="utf-8").splitlines()
    with pytest.raises(FileNotFoundError, match="nope.csv"):
        pl.printed_table1(tmp_path / "nope.csv")
    bad = tmp_path / "bad.csv"
    bad.write_text("\n".join([good[0].replace("fx", "fy")] + good[1:]) + "\n", encoding="utf-8")
    with pytest.raises(ValueError, match="columns"):
        pl.printed_table1(bad)
    bad.write_text("\n".join(good[:2] + [good[2].replace("152", "1x2")] + good[3:]) + "\n",
                   encoding="utf-8")
    with pytest.raises(ValueError, match="row 3"):
        pl.printed_table1(bad)
    bad.write_text("\n".join(good[:-1]) + "\n", encoding="utf-8")
    with pytest.raises(ValueError, match="phases x conditions"):
        pl.printed_table1(bad)


def test_packaged_cells_are_package_data():
    import tomllib
    from pathlib import Path
    cfg = tomllib.loads((Path(__file__).parents[1] / "pyproject.toml").read_text(encoding="utf-8"))
    globs = cfg["tool"]["setuptools"]["package-data"]["runimpact"]
    rel = pl.TABLE1_FILE.relative_to(Path(pl.__file__).parents[1]).as_posix()
    assert any(Path(rel).match(g) for g in globs), (rel, globs)


def test_missing_paper(tmp_path, monkeypatch):
    with pytest.raises(FileNotFoundError, match="nope.txt"):
        pl.find_paper(tmp_path / "nope.txt")
    with pytest.raises(FileNotFoundError, match="nope.txt"):
        pl.restore_table1(tmp_path / "nope.txt")
    monkeypatch.setenv("RUNIMPACT_TARGETS", str(scorecard.find_targets()))  # targets still found
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(scorecard, "_repo_root", lambda: tmp_path)
    # The search goes up every parent (a ../shared beside the temporary directory would
    # be found): no shared folder anywhere here.
    monkeypatch.setattr(pl, "find_shared", lambda *parts: (None, [str(tmp_path.joinpath(*parts))]))
    with pytest.raises(FileNotFoundError, match=re.escape(pl.PAPER_FILENAME)):
        pl.find_paper()
    # Without the paper's text the study runs on the package's copy of the printed cells.
    table = pl.restore_table1()
    assert table.source == str(pl.TABLE1_FILE) and table.unique
    (e,) = scorecard.compute([pl.TOTALS_ID])
    assert e.status == "reproduced", e.note
    # Without that copy either, the scorecard says which file is missing.
    monkeypatch.setattr(pl, "TABLE1_FILE", tmp_path / "gone.csv")
    (e,) = scorecard.compute([pl.TOTALS_ID])
    assert e.status == scorecard.ERROR
    assert "gone.csv" in e.note


def test_paper_found_from_shared_folder(tmp_path, monkeypatch, text):
    seeds = tmp_path / "shared" / "seeds"
    seeds.mkdir(parents=True)
    (seeds / pl.PAPER_FILENAME).write_text(text, encoding="utf-8")
    deep = tmp_path / "repo" / "book"
    deep.mkdir(parents=True)
    monkeypatch.chdir(deep)
    monkeypatch.setattr(scorecard, "_repo_root", lambda: deep)
    assert pl.find_paper() == (seeds / pl.PAPER_FILENAME).resolve()
