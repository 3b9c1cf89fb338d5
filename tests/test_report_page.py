"""The scorecard page's helpers (runimpact.book.report): links, notes, chapter comparisons."""

import json
import sys
import types
from pathlib import Path

import pytest

from runimpact.book import report
from runimpact.book.report import ComparisonRow
from runimpact.book.scorecard import Entry

BOOK = Path(__file__).resolve().parents[1] / "book"


def _nb(path, *markdown):
    cells = [{"cell_type": "markdown", "metadata": {}, "source": [m]} for m in markdown]
    path.write_text(json.dumps({"cells": cells, "metadata": {}, "nbformat": 4, "nbformat_minor": 5}))


def test_chapter_page_links_to_the_labelled_section(tmp_path):
    _nb(tmp_path / "liu-nigg.ipynb", "# The Liu–Nigg model\n\ntext",
        "(liu-nigg-published-vs-reproduced)=\n## Published vs reproduced")
    _nb(tmp_path / "shoes.ipynb", "# Shoes\n")
    p = report.chapter_page("liu-nigg", tmp_path)
    assert p == {"doc": "liu-nigg", "title": "The Liu–Nigg model",
                 "href": "liu-nigg.html#liu-nigg-published-vs-reproduced"}
    assert report.chapter_page("shoes", tmp_path)["href"] == "shoes.html"      # no label: the page
    assert report.chapter_page("no-such-chapter", tmp_path) is None


def test_split_notes_keeps_the_first_sentence_and_shows_repeats_once():
    setup = "Four-body model as published (hard shoe; touchdown 0.6 m/s)."
    notes = [f"910.4 vs 1339 N (-32.0 %; tolerance ±26.8). {setup} Fzi = first maximum.",
             f"668.2 vs 1187 N (-43.7 %). {setup} Fzi = first maximum.",
             "Test: the claim holds. Its own detail."]
    common, own = report.split_notes(notes)
    assert common == [setup, "Fzi = first maximum."]
    assert own[0] == ("910.4 vs 1339 N (-32.0 %; tolerance ±26.8).", "")
    assert own[2] == ("Test: the claim holds.", "Its own detail.")


def test_scorecard_html_fits_and_links(tmp_path):
    _nb(tmp_path / "liu-nigg.ipynb", "# LN\n", "(liu-nigg-published-vs-reproduced)=\n## Published vs reproduced")
    setup = "Same set-up for both."
    entries = [Entry("a.peak", "1339", 910.4, "N", "differs", f"910.4 vs 1339 N. {setup}", "liu-nigg", "peak"),
               Entry("a.soft", "1187", 668.2, "N", "differs", f"668.2 vs 1187 N. {setup}", "liu-nigg"),
               Entry("b.x", "1", None, "", "not-yet", "no study yet", "somewhere")]
    html = report.scorecard_html(entries, book_dir=tmp_path)
    assert html.count(setup) == 1                                  # boilerplate once
    assert html.count("href='liu-nigg.html#liu-nigg-published-vs-reproduced'") == 3   # heading + 2 ids
    assert "table-layout:fixed" in html and "width:100%" in html
    assert "somewhere (chapter not written yet)" in html
    long = Entry("c.y", "2", 2.0, "", "reproduced", "x" * 400 + ". More.", "liu-nigg")
    out = report.scorecard_html([long], book_dir=tmp_path, summary_chars=50)
    assert "…<details><summary>details</summary>" in out


def test_every_comparison_chapter_has_its_label():
    for doc in report.COMPARISON_MODULES:
        page = report.chapter_page(doc, BOOK)
        assert page is not None and page["href"].endswith("#" + report.section_label(doc)), doc


def test_chapter_comparisons_collects_and_checks(monkeypatch):
    good = types.ModuleType("fake_good")
    good.comparison = lambda: [ComparisonRow("m", "s", "1", "1.0", "reproduced", "n")]
    bad = types.ModuleType("fake_bad")
    bad.comparison = lambda: [("not", "a", "row")]
    monkeypatch.setitem(sys.modules, "fake_good", good)
    monkeypatch.setitem(sys.modules, "fake_bad", bad)
    out = report.chapter_comparisons({"ch": "fake_good"})
    assert out == {"ch": [ComparisonRow("m", "s", "1", "1.0", "reproduced", "n")]}
    with pytest.raises(TypeError, match="ComparisonRow"):
        report.chapter_comparisons({"ch": "fake_bad"})
    html = report.comparisons_html(out, book_dir=BOOK)
    assert "<details><summary>reproduced</summary>n</details>" in html
    md = report.comparison_table(out["ch"]).data
    assert md.splitlines()[2] == "| m | s | 1 | 1.0 | reproduced | n |"
