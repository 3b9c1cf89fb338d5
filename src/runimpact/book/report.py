"""Small display helpers shared by the book's chapters.

The chapters show their published-vs-reproduced comparisons as tables;
:func:`markdown_table` builds them the same way everywhere.

Published numbers in the prose
------------------------------
A chapter's Markdown never types a published number: a hidden code cell
(tagged ``remove-cell``) glues it from the targets table with
:func:`glue_targets`, and the Markdown pastes it with myst-nb's
``{glue:text}`` role (plain text, without the quotes of a string's repr)::

    glue_targets(["nl99.hard.impact_peak", "nl99.sweep.fzi_range"])

    ... not {glue:text}`nl99.hard.impact_peak` N; the published
    {glue:text}`nl99.sweep.fzi_range` BW ...

Each target is glued under its id (the whole value: a range as
``low–high``, a list as printed), and its parts under ``<id>.low`` /
``<id>.high`` (a range) or ``<id>.0``, ``<id>.1``, ... (a list).  The
digits are those of the targets file (its printed precision), unless a
format is given.  Numbers derived from published ones (a difference, a
ratio) are glued with :func:`glue_text`.
"""

from __future__ import annotations

import re
from typing import Any, Iterable, Sequence

__all__ = ["markdown_table", "published_text", "published_parts", "glue_targets", "glue_text",
           "RANGE_DASH"]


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


# ---------------------------------------------------------------------------
# published numbers for the prose (myst-nb glue)
# ---------------------------------------------------------------------------

#: The dash between the ends of a published range in the prose (an en dash).
RANGE_DASH = "\u2013"
#: How a list's separators read in the prose (others are kept as printed).
_PROSE_SEPARATORS = {"->": "\u2192"}

#: Characters a glue name must not contain: ``{glue:text}`` splits a format
#: spec off at the last ":"; a backtick or whitespace would end the role.
_BAD_NAME = re.compile(r"[:`\s]")


def _printed(target) -> tuple[str, list[str], list[str]]:
    """(kind, number texts as printed, separators between them) of a numeric target."""
    from runimpact.book import scorecard

    value = scorecard.parse_published(target)
    if value is None or isinstance(value, bool):
        raise ValueError(f"target {target.id!r} has no published number "
                         f"(kind {target.kind!r}, published {target.published.strip()!r})")
    # The number texts as scorecard reads them (their decimals set the tolerance).
    numbers = scorecard._published_texts(target)
    if target.kind == "range":
        return "range", numbers, [RANGE_DASH]
    if isinstance(value, list):
        seps = [sep.strip() for sep in scorecard._SPLIT.findall(target.published.strip())]
        seps = [_PROSE_SEPARATORS.get(sep, sep + " " if sep == ";" else sep) for sep in seps]
        return "list", numbers, seps
    return "number", numbers, []


def _format(value: float, fmt) -> str:
    if fmt is None:
        fmt = "g"
    if callable(fmt):
        return str(fmt(value))
    return format(value, fmt)


def published_parts(target_id: str, *, fmt=None, scale: float = 1.0, si: bool = False,
                    path=None) -> dict[str, str]:
    """The published value of a target as prose text: the whole and its parts.

    Parameters
    ----------
    target_id : str
        The target's id in the targets table (:func:`runimpact.book.scorecard.target`).
    fmt : str or callable, optional
        Format of each number: a format spec (``".0f"``) or a function of the
        value returning text.  By default the digits are those printed in the
        targets file (its precision is kept), or ``"g"`` if the value is
        scaled or converted.
    scale : float, optional
        Factor on every number, for the same value in another unit (``1e-3``
        gives kN from N).  Applied after ``si``.
    si : bool, optional
        Convert the table's unit to SI first (:func:`scorecard.published`).
    path : path-like, optional
        Location of the shared targets file.

    Returns
    -------
    dict
        ``""`` -> the whole value (a range as ``low–high`` with an en dash, a
        list with its printed separators, ``->`` as an arrow), and for a range
        ``"low"``/``"high"``, for a list ``"0"``, ``"1"``, ... -> one number.

    Raises
    ------
    KeyError
        If the table has no such id.
    ValueError
        If the target's published value is not numeric (a claim, a curve).
    """
    from runimpact.book import scorecard

    t = scorecard.target(target_id, path)
    kind, numbers, seps = _printed(t)
    if fmt is None and scale == 1.0 and not si:
        texts = numbers  # the digits as printed
    else:
        value = scorecard.published(target_id, si=si, path=path)
        values = [value] if kind == "number" else list(value)
        texts = [_format(float(v) * scale, fmt) for v in values]
    whole = texts[0]
    for sep, text in zip(seps, texts[1:]):
        whole += sep + text
    parts = {"": whole}
    if kind == "range":
        parts.update(low=texts[0], high=texts[1])
    elif kind == "list":
        parts.update({str(i): text for i, text in enumerate(texts)})
    return parts


def published_text(target_id: str, part: str | int | None = None, **options) -> str:
    """The published value of a target (or one part of it) as prose text.

    ``part`` is ``None`` for the whole value, ``"low"``/``"high"`` for an end
    of a range, an index (``0``, ``1``, ...) for an element of a list;
    ``options`` are those of :func:`published_parts`.
    """
    parts = published_parts(target_id, **options)
    key = "" if part is None else str(part)
    if key not in parts:
        raise KeyError(f"target {target_id!r} has no part {part!r}; its parts are "
                       f"{[k for k in parts if k]}")
    return parts[key]


def _check_name(name: str) -> str:
    if not isinstance(name, str) or not name or _BAD_NAME.search(name):
        raise ValueError(f"glue name must be non-empty, without ':', '`' or whitespace: {name!r}")
    return name


def _glue(name: str, text: str) -> None:
    import myst_nb

    myst_nb.glue(name, text, display=False)


def glue_text(name: str, value: Any, fmt: str | None = None) -> str:
    """Glue one text (or a number formatted with ``fmt``) for ``{glue:text}`name```.

    For numbers derived from published ones (the difference of two targets,
    say), computed from :func:`scorecard.published` in the chapter's hidden cell.

    Returns
    -------
    str
        The glued text.
    """
    _check_name(name)
    if isinstance(value, str):
        text = value if fmt is None else format(value, fmt)
    else:
        text = format(value, fmt if fmt is not None else "g")
    _glue(name, text)
    return text


def glue_targets(ids: str | Iterable[str], *, fmt=None, scale: float = 1.0, si: bool = False,
                 name: str = "{id}", path=None) -> dict[str, str]:
    """Glue the published value of each target for the chapter's prose.

    For every id, the whole value is glued under ``name.format(id=id)`` and its
    parts under that name plus ``.low``/``.high`` (a range) or ``.0``,
    ``.1``, ... (a list); Markdown pastes them with ``{glue:text}`name```.
    Call it once per notebook and id (myst-nb warns about a name glued twice).

    Parameters
    ----------
    ids : str or iterable of str
        Target ids of the targets table.
    fmt, scale, si, path
        As :func:`published_parts` (the same for every id).
    name : str, optional
        Template of the glue name; ``"{id}.kN"`` with ``scale=1e-3`` glues a
        second, converted copy beside the printed one.

    Returns
    -------
    dict
        Glue name -> glued text, in gluing order.

    Raises
    ------
    KeyError, ValueError
        As :func:`published_parts`; ``ValueError`` also for a name that
        ``{glue:text}`` cannot paste or that two ids share.
    """
    if isinstance(ids, str):
        ids = [ids]
    glued: dict[str, str] = {}
    for target_id in ids:
        base = _check_name(name.format(id=target_id))
        for part, text in published_parts(target_id, fmt=fmt, scale=scale, si=si,
                                          path=path).items():
            key = f"{base}.{part}" if part else base
            if key in glued:
                raise ValueError(f"glue name {key!r} is produced twice")
            glued[key] = text
    for key, text in glued.items():
        _glue(key, text)
    return glued
