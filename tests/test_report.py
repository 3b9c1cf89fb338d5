"""Tests of runimpact.book.report."""

import csv

import pytest

from runimpact.book import report, scorecard
from runimpact.book.report import (glue_targets, glue_text, markdown_table, published_parts,
                                   published_text)


def test_markdown_table_layout_and_escaping():
    md = markdown_table(["a", "b (N)"], [[1, "x|y"], [2.5, "two\nlines"]]).data
    assert md.splitlines() == ["| a | b (N) |", "|---|---|", "| 1 | x\\|y |", "| 2.5 | two lines |"]


def test_markdown_table_errors_name_the_row():
    with pytest.raises(ValueError, match="row 1 has 1 cells"):
        markdown_table(["a", "b"], [[1, 2], [3]])
    with pytest.raises(ValueError, match="header"):
        markdown_table([], [])


# ------------------------------------------------------- published numbers for the prose

ROWS = [
    ("x.peak", "1339", "N", "number"),
    ("x.rate", "90.70", "N/ms", "number"),
    ("x.range", "7.2-19.7", "mm", "range"),
    ("x.list", "50/214/400", "kN/m", "number"),
    ("x.arrow", "44->55", "kN/s", "number"),
    ("x.groups", "8.5/9.9; 7.6/9.2", "deg", "number"),
    ("x.signed", "-40", "N", "number"),
    ("x.claim", "true", "", "claim"),
    ("x.curve", "curve", "", "curve"),
]


@pytest.fixture
def table(tmp_path):
    """A shared targets file of one row per kind of published value."""
    path = tmp_path / "reproduction-targets.csv"
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(scorecard.TARGET_COLUMNS)
        for tid, pub, unit, kind in ROWS:
            w.writerow([tid, "src", "where", "quantity", pub, unit, kind, ""])
    return path


@pytest.fixture
def glued(monkeypatch):
    """Record what report glues instead of displaying it."""
    calls = []
    monkeypatch.setattr(report, "_glue", lambda name, text: calls.append((name, text)))
    return calls


def test_published_parts_keep_the_printed_digits(table):
    assert published_parts("x.peak", path=table) == {"": "1339"}
    assert published_parts("x.rate", path=table) == {"": "90.70"}  # precision as printed
    assert published_parts("x.range", path=table) == {"": "7.2\u201319.7", "low": "7.2",
                                                      "high": "19.7"}
    assert published_parts("x.list", path=table) == {"": "50/214/400", "0": "50", "1": "214",
                                                     "2": "400"}
    assert published_parts("x.arrow", path=table)[""] == "44\u219255"
    assert published_parts("x.groups", path=table)[""] == "8.5/9.9; 7.6/9.2"
    assert published_parts("x.signed", path=table) == {"": "-40"}


def test_published_parts_formats_and_converts(table):
    assert published_text("x.peak", fmt=".2f", scale=1e-3, path=table) == "1.34"  # kN
    assert published_text("x.peak", scale=1e-3, path=table) == "1.339"
    assert published_text("x.range", si=True, fmt=".4f", path=table) == "0.0072\u20130.0197"
    assert published_text("x.list", 2, si=True, fmt=".0f", path=table) == "400000"
    assert published_text("x.range", "high", fmt=lambda v: f"{v / 10:.2f} cm",
                          path=table) == "1.97 cm"


def test_published_parts_errors(table):
    for tid in ("x.claim", "x.curve"):
        with pytest.raises(ValueError, match="no published number"):
            published_parts(tid, path=table)
    with pytest.raises(KeyError, match="x.nope"):
        published_parts("x.nope", path=table)
    with pytest.raises(KeyError, match="no part 'mid'"):
        published_text("x.range", "mid", path=table)


def test_glue_targets_names_and_values(table, glued):
    out = glue_targets(["x.peak", "x.range"], path=table)
    assert out == {"x.peak": "1339", "x.range": "7.2\u201319.7", "x.range.low": "7.2",
                   "x.range.high": "19.7"}
    assert glued == list(out.items())
    glued.clear()
    assert glue_targets("x.peak", name="{id}.kN", scale=1e-3, fmt=".2f",
                        path=table) == {"x.peak.kN": "1.34"}
    assert glued == [("x.peak.kN", "1.34")]


def test_glue_targets_rejects_bad_names_before_gluing(table, glued):
    with pytest.raises(ValueError, match="glue name"):
        glue_targets(["x.peak"], name="pub:{id}", path=table)
    with pytest.raises(ValueError, match="twice"):
        glue_targets(["x.peak", "x.peak"], path=table)
    with pytest.raises(ValueError, match="no published number"):
        glue_targets(["x.peak", "x.claim"], path=table)
    assert glued == []  # nothing is half glued


def test_glue_text(glued):
    assert glue_text("gap", 1339.0 - 1187.0, ".0f") == "152"
    assert glue_text("word", "hard") == "hard"
    assert glue_text("ratio", 0.1135) == "0.1135"
    assert glued == [("gap", "152"), ("word", "hard"), ("ratio", "0.1135")]
    with pytest.raises(ValueError):
        glue_text("a b", 1.0)


def test_glue_renders_as_plain_text_in_the_book(monkeypatch):
    """What myst-nb stores for a glued string, pasted by {glue:text}, has no quotes."""
    from myst_nb.core.variables import format_plain_text
    from myst_nb.ext import glue as nb_glue

    shown = []
    monkeypatch.setattr(nb_glue, "ipy_display", lambda bundle, **kw: shown.append((bundle, kw)))
    report._glue("nl99.sweep.fzi_range", "1.6\u20132.3")
    (bundle, kw), = shown
    assert kw["metadata"]["scrapbook"] == {"name": "nl99.sweep.fzi_range",
                                           "mime_prefix": nb_glue.GLUE_PREFIX}
    plain = bundle[nb_glue.GLUE_PREFIX + "text/plain"]
    assert format_plain_text(plain, "s") == "1.6\u20132.3"


def test_glued_values_are_the_targets_table():
    """Against the real table: the glued digits are those scorecard.published reads."""
    for tid in ("nl99.hard.impact_peak", "nl99.hard.loading_rate", "mh09.shoe.slopes"):
        value = scorecard.published(tid)
        parts = published_parts(tid)
        numbers = [parts[""]] if not isinstance(value, list) else \
            [parts[str(i)] for i in range(len(value))]
        assert [float(n) for n in numbers] == ([value] if not isinstance(value, list) else value)
    low, high = scorecard.published("nl99.sweep.fzi_range")
    parts = published_parts("nl99.sweep.fzi_range")
    assert (float(parts["low"]), float(parts["high"])) == (low, high)
