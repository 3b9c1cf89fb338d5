"""The reproduction scorecard: every published number the book targets, recomputed.

The targets file (``reproduction-targets.csv``, columns ``id, source, where,
quantity, published, unit, kind, note``) lists every number, range and claim
of the reproduced studies.  It is shared, read-only material beside the
repository.  Targets the project adds itself (published numbers the shared
table does not list) live in the package's own targets file,
``runimpact/book/targets.csv`` (:data:`PROJECT_TARGETS`), with the same
columns; :func:`load_targets` reads both, shared rows first, and an id may
appear only once across the two, so every published number still has one
source.  So that the scorecard and the chapters also run outside the
repository (after ``pip install`` of the package, with no ``../shared``), the
package ships a copy of the shared table, ``runimpact/book/reproduction-targets.csv``
(:data:`PACKAGED_SHARED_TARGETS`), which :func:`find_targets` falls back on;
``tests/test_scorecard.py`` checks that it agrees with the shared table row
for row (``scripts/sync-targets`` copies it).  Study functions, decorated with
:func:`reproduces`, compute the library's value of one or more targets;
:func:`compute` runs them **when the scorecard is made** (nothing reproduced
is stored) and returns one :class:`Entry` per target.

Statuses
--------
``reproduced``
    A number (or every number of a list, or both ends of a range) lies
    within the tolerance of the published value (see below).
``differs``
    The computed value lies outside the tolerance.  The note says by how
    much and gives the definitions used; the reason is investigated in the
    entry's chapter, never tuned away.
``claim-holds`` / ``claim-fails``
    A published qualitative claim, tested by an explicit computation whose
    boolean result agrees / disagrees with the published one.
``not-yet``
    No study computes the target yet (``chapter`` is the chapter planned
    for it), or a registered study ran but cannot compare with the
    published value: the published curve or the parameters behind it are
    not available.  The note then says what was computed and what is
    missing; the value computed, if any, is shown, but never judged.
``error``
    The study raised an exception (or returned a malformed result).  This
    is deliberately a sixth status and not ``not-yet``: a broken study must
    never look like work still to do.  The note starts with ``error:`` and
    gives the exception; :func:`compute` logs the traceback, and
    ``python -m runimpact scorecard`` prints the whole scorecard and then
    exits with status 1.

Inputs
------
A row of kind ``input`` is a value a paper gives as an input of its study
(a set-up parameter, a count, a model constant), not a result: the studies
read it (:func:`published`) and the chapters glue it, so it has one source,
but there is nothing to reproduce and the scorecard does not list it.

Tolerance
---------
A published number ``p`` printed with ``n`` decimals is reproduced by ``r``
when ``|r - p| <= max(rtol |p|, 0.5 10^-n)`` with ``rtol = 2 %``
(:data:`DEFAULT_RTOL`) -- 2 % of the value, or the published precision
(half a unit in the last printed digit) when that is coarser.  A study may
state a wider ``rtol`` for a value read off a plot, and must say why in its
note; a study that checks printed arithmetic states ``rtol = 0`` (the
printed precision alone).  A list of values (``50/214/400``, ``44->55``) is reproduced when
every element is; a range (``1.6-2.3``) when both of its ends are (overlap
alone is not enough; the note says whether the ranges overlap).

Honesty rules
-------------
A target counts as reproduced only with the published model, parameters
and initial conditions.  Studies never adjust a parameter to meet a
published value; conditions that would give the published numbers belong
to the chapter's investigation, labelled as such.
"""

from __future__ import annotations

import csv
import html
import importlib
import json
import logging
import math
import numbers
import os
import re
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping, Sequence

__all__ = [
    "STATUSES",
    "ERROR",
    "DEFAULT_RTOL",
    "TARGETS_FILENAME",
    "TARGETS_ENV",
    "PROJECT_TARGETS",
    "Target",
    "Outcome",
    "Entry",
    "Study",
    "REGISTRY",
    "reproduces",
    "studies",
    "find_targets",
    "load_targets",
    "target",
    "published",
    "planned_chapter",
    "parse_published",
    "INPUT",
    "tolerance",
    "judge",
    "compute",
    "summary",
    "has_errors",
    "to_json",
    "from_json",
    "to_markdown",
    "to_html",
]

logger = logging.getLogger(__name__)

#: The regular statuses, in display order.
STATUSES = ("reproduced", "differs", "claim-holds", "claim-fails", "not-yet")
#: The status of a target whose study raised (see the module docstring).
ERROR = "error"
#: Every status an entry can have.
ALL_STATUSES = STATUSES + (ERROR,)
#: Default relative tolerance of a published number [-].
DEFAULT_RTOL = 0.02
#: Name of the targets file.
TARGETS_FILENAME = "reproduction-targets.csv"
#: Environment variable that overrides the location of the targets file.
TARGETS_ENV = "RUNIMPACT_TARGETS"
#: Columns the targets file must have.
TARGET_COLUMNS = ("id", "source", "where", "quantity", "published", "unit", "kind", "note")
#: The project's own targets file (same columns), read with the shared one.
PROJECT_TARGETS = Path(__file__).resolve().with_name("targets.csv")
#: The package's copy of the shared targets file, used where that is not found.
PACKAGED_SHARED_TARGETS = Path(__file__).resolve().with_name(TARGETS_FILENAME)
#: Kinds of target.
KINDS = ("number", "range", "claim", "curve", "input")
#: The kind of a paper's input: read and glued, never scored (see the module docstring).
INPUT = "input"

#: The study modules, imported by :func:`compute` to fill the registry.
STUDY_PACKAGE = "runimpact.studies"


# ---------------------------------------------------------------------------
# targets
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Target:
    """One row of the targets file (all fields as printed there, strings)."""

    id: str
    source: str
    where: str
    quantity: str
    published: str
    unit: str
    kind: str
    note: str


def _repo_root() -> Path:
    """The directory holding ``src/runimpact`` (the repository, in a checkout)."""
    return Path(__file__).resolve().parents[3]


def find_targets(path: str | os.PathLike | None = None, *, packaged: bool = True) -> Path:
    """Locate the targets file.

    Order: ``path`` if given; else the environment variable
    ``RUNIMPACT_TARGETS``; else ``../shared/reproduction-targets.csv``
    relative to the current directory or any of its parents; else the same
    relative to the repository root of this package or any of its parents;
    else (``packaged=True``) the package's copy of the shared table,
    :data:`PACKAGED_SHARED_TARGETS`.

    Parameters
    ----------
    path : str or path-like, optional
        Explicit location of the targets file.
    packaged : bool, optional
        Fall back on the package's copy when no shared file is found
        (default ``True``); ``False`` raises instead.

    Returns
    -------
    pathlib.Path
        The existing file.

    Raises
    ------
    FileNotFoundError
        If ``path`` or ``RUNIMPACT_TARGETS`` names a missing file, or the
        search finds none (the message lists the places searched).
    """
    for given, what in ((path, "path"), (os.environ.get(TARGETS_ENV) or None, TARGETS_ENV)):
        if given is not None:
            p = Path(given).expanduser()
            if not p.is_file():
                raise FileNotFoundError(f"targets file given by {what} does not exist: {p}")
            return p
    found, searched = find_shared(TARGETS_FILENAME)
    if found is not None:
        return found
    if packaged and PACKAGED_SHARED_TARGETS.is_file():
        return PACKAGED_SHARED_TARGETS
    raise FileNotFoundError(
        f"no targets file {TARGETS_FILENAME!r}: pass a path (--targets PATH), set "
        f"{TARGETS_ENV}, or place it in ../shared/ of the working directory or of the "
        f"repository; searched: {', '.join(searched)}")


def find_shared(*parts: str) -> tuple[Path | None, list[str]]:
    """Look for ``../shared/<parts>`` beside the working directory or the repository.

    The search goes up from the current directory, then from the repository
    root of this package: the first ``<dir>/../shared/<parts>`` that exists.

    Parameters
    ----------
    *parts : str
        Path inside the shared folder, e.g. ``"seeds", "paper.txt"``.

    Returns
    -------
    (pathlib.Path or None, list of str)
        The file found (or None) and the places searched, in order.
    """
    searched = []
    for start in (Path.cwd(), _repo_root()):
        for d in (start, *start.parents):
            candidate = d.joinpath("..", "shared", *parts).resolve()
            if candidate.is_file():
                return candidate, searched
            searched.append(str(candidate))
    return None, list(dict.fromkeys(searched))


def load_targets(path: str | os.PathLike | None = None, *,
                 project: bool | str | os.PathLike = True) -> list[Target]:
    """Read the targets file (located by :func:`find_targets`) and the project's.

    Parameters
    ----------
    path : str or path-like, optional
        Location of the (shared) targets file.
    project : bool or path-like, optional
        Also read the project's own targets file, :data:`PROJECT_TARGETS`
        (default ``True``); a path reads that file instead; ``False`` reads
        the shared file alone.

    Returns
    -------
    list of Target
        The rows in file order, the shared file's first.

    Raises
    ------
    FileNotFoundError
        If no file is found, or the project's file is missing.
    ValueError
        If a column is missing, an id is empty or repeated (within a file or
        across the two files), or a kind is unknown.
    """
    files = [find_targets(path)]
    if project is not False:
        own = PROJECT_TARGETS if project is True else Path(project)
        if not own.is_file():
            raise FileNotFoundError(f"project targets file does not exist: {own}")
        files.append(own)
    rows = []
    seen: dict[str, Path] = {}
    for p in files:
        with open(p, newline="", encoding="utf-8") as fh:
            reader = csv.DictReader(fh)
            missing = [c for c in TARGET_COLUMNS if c not in (reader.fieldnames or [])]
            if missing:
                raise ValueError(f"targets file {p} lacks column(s) {missing}")
            for line, row in enumerate(reader, start=2):
                t = Target(**{c: (row[c] or "").strip() for c in TARGET_COLUMNS})
                if not t.id:
                    raise ValueError(f"targets file {p}, line {line}: empty id")
                if t.id in seen:
                    where = "" if seen[t.id] == p else f" (already in {seen[t.id]})"
                    raise ValueError(f"targets file {p}, line {line}: id {t.id!r} repeated{where}")
                if t.kind not in KINDS:
                    raise ValueError(f"targets file {p}, line {line}: kind {t.kind!r} of {t.id!r} "
                                     f"is not one of {KINDS}")
                seen[t.id] = p
                rows.append(t)
    return rows


def target(target_id: str, path: str | os.PathLike | None = None) -> Target:
    """The row of one target of the targets file (:func:`load_targets`).

    Parameters
    ----------
    target_id : str
        The target's ``id``, e.g. ``"nl99.hard.impact_peak"``.
    path : str or path-like, optional
        Location of the targets file.

    Returns
    -------
    Target

    Raises
    ------
    KeyError
        If the targets file has no such id.
    """
    for t in load_targets(path):
        if t.id == target_id:
            return t
    raise KeyError(f"target_id {target_id!r} is not in the targets file {find_targets(path)}")


#: Conversions of the targets file's units to SI: unit -> (SI unit, factor).
_TO_SI = {"N/ms": ("N/s", 1e3), "kN/s": ("N/s", 1e3), "kN/m": ("N/m", 1e3), "mm": ("m", 1e-3),
          "cm": ("m", 1e-2)}


def published(target_id: str, *, si: bool = False, path: str | os.PathLike | None = None):
    """The published value of one target, read from the targets file.

    The one way a chapter or study gets a published number: the value is
    never typed a second time.

    Parameters
    ----------
    target_id : str
        The target's ``id``.
    si : bool, optional
        Convert from the unit of the targets file to SI (N/ms and kN/s to
        N/s, kN/m to N/m, mm and cm to m).  Units that are already SI or
        dimensionless ratios (N, BW, g, deg, ...) are returned unchanged.
    path : str or path-like, optional
        Location of the targets file.

    Returns
    -------
    float, list of float, tuple (low, high), bool or None
        As :func:`parse_published`.

    Raises
    ------
    KeyError
        If the targets file has no such id.
    """
    t = target(target_id, path)
    value = parse_published(t)
    if not si or t.unit not in _TO_SI or isinstance(value, bool) or value is None:
        return value
    factor = _TO_SI[t.unit][1]
    if isinstance(value, tuple):
        return tuple(factor * v for v in value)
    if isinstance(value, list):
        return [factor * v for v in value]
    return factor * value


#: Planned chapter by source (prefix of the ``source`` column).
PLANNED_BY_SOURCE = {
    "nigg-liu-1999": "liu-nigg",
    "liu-nigg-2000": "liu-nigg",
    "wright-et-al-1998": "shoes",
    "miller-hamill-2009": "tibial-loading",
    "allen-king-yeadon-2012": "pin-linked",
    "farley-gonzalez-1996": "one-body",
    "morin-et-al-2005": "one-body",
}
#: Planned chapter of the review's targets, by id (the review spans chapters).
PLANNED_BY_ID = {
    "review.fig2.impact_peak": "active-models",
    "review.fig2.active_peak": "active-models",
    "review.claim.one_body_single_peak": "one-body",
    "review.claim.ln_incorrect": "liu-nigg",
    "review.claim.passive_shoe_dependent": "multi-body",
    "review.claim.active_constant_force": "active-models",
    "wright98.claim.peak_not_significant": "passive-regulation",
    "wright98.claim.lr_higher_hard": "passive-regulation",
    "wright98.claim.knee_flexion_rate": "passive-regulation",
    "wright98.split.peak": "passive-regulation",
}
_REVIEW = "nikooyan-zadpoor-2011"


def planned_chapter(target: Target) -> str:
    """The chapter planned for a target (``"unplanned"`` if none is).

    By id for the review (``nikooyan-zadpoor-2011``: ``one-body`` or
    ``multi-body``, and ``liu-nigg`` for its claim about the LN model), else
    by source: Nigg & Liu 1999 and Liu & Nigg 2000 -> ``liu-nigg``, Wright
    et al. -> ``shoes`` (its claims -> ``passive-regulation``), Miller & Hamill -> ``tibial-loading``, Allen et al.
    -> ``pin-linked``.
    """
    if target.id in PLANNED_BY_ID:
        return PLANNED_BY_ID[target.id]
    if target.source.startswith(_REVIEW):
        return "multi-body"
    for prefix, chapter in PLANNED_BY_SOURCE.items():
        if target.source.startswith(prefix):
            return chapter
    return "unplanned"


# ---------------------------------------------------------------------------
# registry of studies
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Outcome:
    """What a study computed for one target.

    Attributes
    ----------
    value : float, sequence of float, bool or None
        The reproduced value in the target's unit: a number, a list of
        numbers (in the published order), ``(low, high)`` for a range, or
        the boolean result of the computed test of a claim.
    note : str
        Definitions used (and the reason where the value differs).
    rtol : float or None
        Relative tolerance [-] if wider than :data:`DEFAULT_RTOL` (say why in
        ``note``).
    status : str or None
        Only for targets whose published value is not a number (``computed``,
        ``curve``): the status decided by the study's own explicit test.
        For a number, only ``"differs"``: the study says its value is not
        like for like (e.g. another movement than the paper's), so it is
        never ``reproduced`` whatever the tolerance rule says.
    """

    value: Any
    note: str = ""
    rtol: float | None = None
    status: str | None = None


@dataclass(frozen=True)
class Study:
    """A registered study function and the targets it fills."""

    name: str
    func: Callable[[], Mapping[str, Any]]
    ids: tuple[str, ...]
    chapter: str


#: Target id -> the study that computes it.
REGISTRY: dict[str, Study] = {}


def reproduces(*ids: str, chapter: str, registry: dict[str, Study] | None = None):
    """Register a study function that computes the targets ``ids``.

    The function takes no arguments and returns a mapping target id ->
    :class:`Outcome` (or a bare value) with one item for every id.  It is
    called once per :func:`compute`, however many of its ids are requested.

    Parameters
    ----------
    *ids : str
        Target ids (of the targets file) the study computes.
    chapter : str
        The book chapter that presents the study.
    registry : dict, optional
        Registry to add to (default :data:`REGISTRY`).

    Raises
    ------
    ValueError
        If no id is given, ``chapter`` is empty, or an id already belongs
        to another study.
    """
    reg = REGISTRY if registry is None else registry
    if not ids or not all(isinstance(i, str) and i for i in ids):
        raise ValueError("ids must be one or more non-empty target ids")
    if len(set(ids)) != len(ids):
        raise ValueError(f"ids repeated in {ids}")
    if not isinstance(chapter, str) or not chapter:
        raise ValueError("chapter must be a non-empty chapter name")

    def deco(func):
        name = f"{func.__module__}.{func.__qualname__}"
        for i in ids:
            if i in reg and reg[i].name != name:
                raise ValueError(f"target {i!r} is already computed by {reg[i].name}")
        study = Study(name, func, tuple(ids), chapter)
        for i in ids:
            reg[i] = study
        return func

    return deco


def studies(registry: Mapping[str, Study] | None = None) -> list[Study]:
    """The distinct registered studies (importing the study modules first)."""
    if registry is None:
        importlib.import_module(STUDY_PACKAGE)
        registry = REGISTRY
    return list({s.name: s for s in registry.values()}.values())


# ---------------------------------------------------------------------------
# published values and the tolerance rule
# ---------------------------------------------------------------------------

_NUM = r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?"
_RANGE = re.compile(rf"^\s*({_NUM})\s*-\s*({_NUM})\s*$")
_SPLIT = re.compile(r"\s*(?:/|->|;)\s*")


def _number(text: str) -> float | None:
    return float(text) if re.fullmatch(_NUM, text.strip()) else None


def parse_published(target: Target):
    """The published value of a target as numbers.

    Returns
    -------
    float, list of float, tuple (low, high), bool or None
        A float for a single number, a list for ``a/b/c``, ``a->b`` or
        ``a/b; c/d`` (flattened in printed order), ``(low, high)`` for a
        range, a bool for a claim, ``None`` when the published entry is not
        numeric (``computed``, ``curve``).
    """
    text = target.published.strip()
    if target.kind == "claim":
        low = text.lower()
        if low not in ("true", "false"):
            raise ValueError(f"{target.id}: published value of a claim must be true or false, "
                             f"got {text!r}")
        return low == "true"
    if target.kind == "range":
        m = _RANGE.match(text)
        if not m:
            raise ValueError(f"{target.id}: published range must read 'low-high', got {text!r}")
        return (float(m.group(1)), float(m.group(2)))
    single = _number(text)
    if single is not None:
        return single
    parts = [p for p in _SPLIT.split(text) if p]
    values = [_number(p) for p in parts]
    if len(values) > 1 and all(v is not None for v in values):
        return values
    return None


def _decimals(text: str) -> int:
    mantissa = re.split(r"[eE]", text.strip())[0]
    return len(mantissa.split(".")[1]) if "." in mantissa else 0


def _published_texts(target: Target) -> list[str]:
    text = target.published.strip()
    if target.kind == "range":
        m = _RANGE.match(text)
        return [m.group(1), m.group(2)]
    return [p for p in _SPLIT.split(text) if p]


def tolerance(published_text: str, rtol: float = DEFAULT_RTOL) -> float:
    """Absolute tolerance of one published number, ``max(rtol |p|, 0.5 10^-n)``.

    Parameters
    ----------
    published_text : str
        The number as printed (its decimals set the precision).
    rtol : float, optional
        Relative tolerance [-].

    Returns
    -------
    float
        Tolerance, in the unit of the number.
    """
    p = _number(published_text)
    if p is None:
        raise ValueError(f"published_text must be a number, got {published_text!r}")
    if not (math.isfinite(rtol) and rtol >= 0):
        raise ValueError(f"rtol must be a non-negative number, got {rtol!r}")
    return max(rtol * abs(p), 0.5 * 10.0 ** -_decimals(published_text))


def _fmt(x) -> str:
    if isinstance(x, bool):
        return "true" if x else "false"
    if isinstance(x, numbers.Real):
        return f"{float(x):.4g}"
    if isinstance(x, (list, tuple)):
        return "/".join(_fmt(v) for v in x)
    return "" if x is None else str(x)


def _as_floats(value, n: int, target_id: str) -> list[float]:
    if isinstance(value, bool):
        raise TypeError(f"{target_id}: expected {n} number(s), got a boolean")
    seq = [value] if isinstance(value, numbers.Real) else list(value)
    if len(seq) != n:
        raise ValueError(f"{target_id}: expected {n} value(s) like the published one, got {len(seq)}")
    out = []
    for v in seq:
        if isinstance(v, bool) or not isinstance(v, numbers.Real) or not math.isfinite(v):
            raise ValueError(f"{target_id}: reproduced values must be finite numbers, got {v!r}")
        out.append(float(v))
    return out


def judge(target: Target, outcome: Outcome) -> tuple[str, Any, str]:
    """Status of a reproduced value by the rules of the module docstring.

    Parameters
    ----------
    target : Target
    outcome : Outcome

    Returns
    -------
    status : str
    reproduced : float, list of float, bool or None
        The value normalised for the entry (lists, not tuples).
    note : str
        The study's note, preceded for numbers by the comparison made.

    Raises
    ------
    TypeError, ValueError
        If the value does not match the kind of the published value.
    """
    published = parse_published(target)
    value = outcome.value
    if outcome.status == "not-yet":
        # A study that ran but cannot compare with the published value yet
        # (the published data or parameters are missing): the note says what.
        if not outcome.note:
            raise ValueError(f"{target.id}: a not-yet outcome must say in its note what is missing")
        return "not-yet", None if value is None else _plain(value), outcome.note
    if target.kind == "claim":
        if not isinstance(value, bool):
            raise TypeError(f"{target.id}: a claim needs the boolean result of a computed test, "
                            f"got {value!r}")
        status = "claim-holds" if value == published else "claim-fails"
        return status, value, outcome.note
    if published is None:
        if outcome.status not in STATUSES:
            raise ValueError(f"{target.id}: the published value {target.published!r} is not a "
                             f"number; the study must decide the status ({STATUSES})")
        reproduced = value if isinstance(value, (bool, str)) or value is None else _plain(value)
        return outcome.status, reproduced, outcome.note
    if outcome.status not in (None, "differs"):
        raise ValueError(f"{target.id}: status is decided by the tolerance rule, not by the study "
                         f"(a study may only mark a value 'differs': not like for like)")
    rtol = DEFAULT_RTOL if outcome.rtol is None else float(outcome.rtol)
    texts = _published_texts(target)
    pub = [published] if isinstance(published, float) else list(published)
    rep = _as_floats(value, len(pub), target.id)
    tols = [tolerance(t, rtol) for t in texts]
    ok = all(abs(r - p) <= tol for r, p, tol in zip(rep, pub, tols))
    unit = f" {target.unit}" if target.unit else ""
    parts = []
    for r, p, tol, t in zip(rep, pub, tols, texts):
        rel = f", {100 * (r - p) / abs(p):+.1f} %" if p != 0 else ""
        parts.append(f"{_fmt(r)} vs {t}{unit} ({r - p:+.4g}{unit}{rel}; tolerance ±{tol:.3g})")
    compared = "; ".join(parts)
    if target.kind == "range":
        overlap = rep[0] <= pub[1] and pub[0] <= rep[1]
        compared += "; the ranges " + ("overlap" if overlap else "do not overlap")
    status = "reproduced" if ok and outcome.status is None else "differs"
    note = f"{compared}. {outcome.note}".strip() if outcome.note else compared + "."
    reproduced = rep[0] if isinstance(published, float) else rep
    return status, reproduced, note


def _plain(value):
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        return float(value)
    return value


# ---------------------------------------------------------------------------
# the scorecard
# ---------------------------------------------------------------------------


@dataclass
class Entry:
    """One line of the scorecard.

    Attributes
    ----------
    id, quantity, source, published, unit : str
        As in the targets file.
    reproduced : float, list of float, bool or None
        Computed by the study when the scorecard was made; ``None`` for
        ``not-yet`` and ``error``.
    status : str
        One of :data:`ALL_STATUSES`.
    note : str
        Definitions used, the comparison made, and the reason where it differs.
    chapter : str
        The chapter that presents the study (or the one planned for it).
    """

    id: str
    published: str
    reproduced: Any
    unit: str
    status: str
    note: str
    chapter: str
    quantity: str = ""
    source: str = ""

    def as_dict(self) -> dict:
        """The fields as a plain dict (JSON-ready)."""
        return asdict(self)


def _resolve_targets(targets) -> list[Target]:
    if targets is None or isinstance(targets, (str, os.PathLike)):
        return load_targets(targets)
    rows = list(targets)
    if not all(isinstance(t, Target) for t in rows):
        raise TypeError("targets must be a path, None, or a sequence of Target")
    return rows


def compute(ids: Iterable[str] | None = None, *, targets=None,
            registry: Mapping[str, Study] | None = None) -> list[Entry]:
    """Make the scorecard: run the studies and judge every target.

    Parameters
    ----------
    ids : iterable of str, optional
        Target ids to include (default: all, in file order).
    targets : path-like or sequence of Target, optional
        The targets file (default: located by :func:`find_targets`) or rows.
    registry : mapping, optional
        Target id -> :class:`Study` (default: :data:`REGISTRY`, filled by
        importing :mod:`runimpact.studies`).

    Returns
    -------
    list of Entry
        One entry per requested target, in file order, except the papers'
        inputs (kind ``input``), which are never scored (asked for or not).  Each study runs at
        most once.  A study that raises gives status ``error`` for all its
        targets (see the module docstring); other studies are unaffected.

    Raises
    ------
    KeyError
        If an id is not in the targets file.
    ValueError
        If a study is registered for an input.
    FileNotFoundError
        If no targets file is found.
    """
    rows = _resolve_targets(targets)
    inputs = {t.id for t in rows if t.kind == INPUT}
    if ids is not None:                 # inputs asked for are left out, like every input
        ids = [i for i in ids if i not in inputs]
    rows = [t for t in rows if t.id not in inputs]
    if registry is None:
        importlib.import_module(STUDY_PACKAGE)
        registry = REGISTRY
    if ids is not None:
        wanted = list(dict.fromkeys(ids))
        known = {t.id for t in rows}
        unknown = [i for i in wanted if i not in known]
        if unknown:
            raise KeyError(f"unknown target id(s) {unknown}; see the targets file")
        rows = [t for t in rows if t.id in set(wanted)]
    scored = [i for i in inputs if i in registry]
    if scored:
        raise ValueError(f"inputs {sorted(scored)} (kind 'input') are registered as results of "
                         f"{sorted({registry[i].name for i in scored})}: an input is read, not scored")
    results: dict[str, Mapping[str, Any] | BaseException] = {}
    entries = []
    for t in rows:
        study = registry.get(t.id)
        if study is None:
            entries.append(Entry(t.id, t.published, None, t.unit, "not-yet",
                                 f"no study yet (planned for chapter {planned_chapter(t)})",
                                 planned_chapter(t), t.quantity, t.source))
            continue
        if study.name not in results:
            results[study.name] = _run(study)
        entries.append(_entry(t, study, results[study.name]))
    return entries


def _run(study: Study):
    try:
        out = study.func()
        if not isinstance(out, Mapping):
            raise TypeError(f"study {study.name} must return a mapping id -> Outcome, "
                            f"got {type(out).__name__}")
        extra = sorted(set(out) - set(study.ids))
        if extra:
            raise ValueError(f"study {study.name} returned undeclared id(s) {extra}")
        return dict(out)
    except Exception as exc:  # noqa: BLE001 - surfaced as status "error", never hidden
        logger.error("study %s failed", study.name, exc_info=True)
        return exc


def _brief(exc: BaseException, limit: int = 300) -> str:
    """The exception message on one line, at most ``limit`` characters."""
    text = " ".join(str(exc).split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _error(t: Target, study: Study, message: str) -> Entry:
    return Entry(t.id, t.published, None, t.unit, ERROR,
                 f"error: {message} (study {study.name})", study.chapter, t.quantity, t.source)


def _entry(t: Target, study: Study, result) -> Entry:
    if isinstance(result, BaseException):
        return _error(t, study, f"{type(result).__name__}: {_brief(result)}")
    if t.id not in result:
        return _error(t, study, f"the study returned no value for {t.id!r}")
    outcome = result[t.id]
    if not isinstance(outcome, Outcome):
        outcome = Outcome(outcome)
    try:
        status, reproduced, note = judge(t, outcome)
    except (TypeError, ValueError) as exc:
        logger.error("study %s: bad outcome for %s", study.name, t.id, exc_info=True)
        return _error(t, study, f"{type(exc).__name__}: {_brief(exc)}")
    return Entry(t.id, t.published, reproduced, t.unit, status, note, study.chapter,
                 t.quantity, t.source)


def summary(entries: Sequence[Entry]) -> dict[str, int]:
    """Number of entries of each status (every regular status, and ``error`` if any)."""
    counts = {s: 0 for s in STATUSES}
    for e in entries:
        if e.status not in ALL_STATUSES:
            raise ValueError(f"entry {e.id!r} has unknown status {e.status!r}")
        counts[e.status] = counts.get(e.status, 0) + 1
    return counts


def has_errors(entries: Sequence[Entry]) -> bool:
    """Whether any entry has status ``error``."""
    return any(e.status == ERROR for e in entries)


# ---------------------------------------------------------------------------
# renderers
# ---------------------------------------------------------------------------


def to_json(entries: Sequence[Entry], indent: int | None = 2) -> str:
    """The entries as a JSON array of objects (fields of :class:`Entry`)."""
    return json.dumps([e.as_dict() for e in entries], indent=indent, allow_nan=False)


def from_json(text: str) -> list[Entry]:
    """Entries from :func:`to_json` output."""
    data = json.loads(text)
    names = {f.name for f in fields(Entry)}
    if not isinstance(data, list):
        raise ValueError("scorecard JSON must be an array of entries")
    out = []
    for item in data:
        unknown = set(item) - names
        if unknown:
            raise ValueError(f"unknown field(s) {sorted(unknown)} in scorecard JSON")
        out.append(Entry(**item))
    return out


_COLUMNS = ("id", "chapter", "published", "reproduced", "unit", "status", "note")


def to_markdown(entries: Sequence[Entry]) -> str:
    """The entries as a Markdown (GitHub) table."""
    def cell(x):
        return _fmt(x).replace("|", "\\|").replace("\n", " ")
    lines = ["| " + " | ".join(_COLUMNS) + " |", "|" + "---|" * len(_COLUMNS)]
    for e in entries:
        lines.append("| " + " | ".join(cell(getattr(e, c)) for c in _COLUMNS) + " |")
    return "\n".join(lines) + "\n"


#: Background colours of the statuses in :func:`to_html`.
STATUS_COLOURS = {
    "reproduced": "#c8e6c9",
    "differs": "#ffe0b2",
    "claim-holds": "#c8e6c9",
    "claim-fails": "#ffcdd2",
    "not-yet": "#eeeeee",
    ERROR: "#ef9a9a",
}


def to_html(entries: Sequence[Entry]) -> str:
    """The entries as an HTML table, statuses coloured (inline styles), notes shown."""
    head = "".join(f"<th style='text-align:left'>{c}</th>" for c in _COLUMNS)
    rows = []
    for e in entries:
        cells = []
        for c in _COLUMNS:
            text = html.escape(_fmt(getattr(e, c)))
            if c == "status":
                colour = STATUS_COLOURS.get(e.status, "#ffffff")
                cells.append(f"<td class='status status-{html.escape(e.status)}' "
                             f"style='background:{colour};white-space:nowrap'>{text}</td>")
            elif c == "id":
                cells.append(f"<td style='white-space:nowrap'><code>{text}</code></td>")
            else:
                cells.append(f"<td style='text-align:left'>{text}</td>")
        rows.append(f"<tr data-status='{html.escape(e.status)}'>" + "".join(cells) + "</tr>")
    return ("<table class='runimpact-scorecard'>"
            f"<thead><tr>{head}</tr></thead><tbody>" + "".join(rows) + "</tbody></table>")
