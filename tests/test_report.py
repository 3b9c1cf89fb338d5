"""Tests of runimpact.book.report."""

import pytest

from runimpact.book.report import markdown_table


def test_markdown_table_layout_and_escaping():
    md = markdown_table(["a", "b (N)"], [[1, "x|y"], [2.5, "two\nlines"]]).data
    assert md.splitlines() == ["| a | b (N) |", "|---|---|", "| 1 | x\\|y |", "| 2.5 | two lines |"]


def test_markdown_table_errors_name_the_row():
    with pytest.raises(ValueError, match="row 1 has 1 cells"):
        markdown_table(["a", "b"], [[1, 2], [3]])
    with pytest.raises(ValueError, match="header"):
        markdown_table([], [])
