"""Small display helpers shared by the book's chapters.

The chapters show their published-vs-reproduced comparisons as tables;
:func:`markdown_table` builds them the same way everywhere.
"""

from __future__ import annotations

from typing import Any, Iterable, Sequence

__all__ = ["markdown_table"]


def _cell(value: Any) -> str:
    # A literal "|" would end the cell; a newline would end the row.
    return str(value).replace("|", "\\|").replace("\n", " ")


def markdown_table(header: Sequence[Any], rows: Iterable[Sequence[Any]]):
    """A Markdown table, displayable in a notebook and rendered by the book.

    Parameters
    ----------
    header : sequence
        Column titles (state units in them, e.g. ``"peak (BW)"``).
    rows : iterable of sequences
        One sequence of cells per row, as many as the header; cells are
        converted with ``str``.

    Returns
    -------
    IPython.display.Markdown

    Raises
    ------
    ValueError
        If the header is empty or a row has another number of cells (the
        message names the row).
    """
    from IPython.display import Markdown

    header = [_cell(h) for h in header]
    if not header:
        raise ValueError("header must name at least one column")
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for i, row in enumerate(rows):
        cells = [_cell(c) for c in row]
        if len(cells) != len(header):
            raise ValueError(f"row {i} has {len(cells)} cells, the header {len(header)}")
        lines.append("| " + " | ".join(cells) + " |")
    return Markdown("\n".join(lines))
